//! `wbc plot`'s arguments.

use std::path::PathBuf;

use crate::cli::args;

/// `wbc plot` arguments.
#[derive(clap::Args)]
pub struct PlotArgs {
    /// An MCAP file written by `wbc compile` (or `wbc play --log`).
    pub file: PathBuf,
    /// The SVG to write (atomically).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Width × height in pixels, each in [200, 8000].
    #[arg(long, default_value_t = 900, value_parser = args::count("--width", 200u32, 8000))]
    pub width: u32,
    #[arg(long, default_value_t = 900, value_parser = args::count("--height", 200u32, 8000))]
    pub height: u32,
    /// Draw the floor instead: for push and pull plans the feet, the CoM's ground track, the
    /// GZMP's path and its region at a few times (Harada et al. 2006, Figs. 10–11); for plans
    /// that walk (and their play logs) the footsteps, the CoM and the ZMP from above.
    #[arg(long)]
    pub floor: bool,
}

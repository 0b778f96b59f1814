//! Balance geometry: support polygons and the zero-moment point.

pub mod polygon;
pub mod zmp;

pub use polygon::ConvexPolygon;
pub use zmp::{Wrench, zmp_on_plane};

/// Why a balance quantity could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BalanceError {
    /// The contacts carry (almost) no vertical force, so the ZMP is undefined.
    #[error("vertical contact force {fz_n:.3} N is below {min_n:.3} N: the ZMP is undefined")]
    NoVerticalForce {
        /// Total vertical force [N].
        fz_n: f64,
        /// Smallest vertical force accepted [N].
        min_n: f64,
    },
    /// An input value is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// Fewer than three non-collinear points: no polygon with an inside.
    #[error("the support points span no area ({n} points, all collinear or coincident)")]
    DegeneratePolygon {
        /// Number of points given.
        n: usize,
    },
}

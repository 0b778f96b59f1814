//! Offscreen pictures of a scene: MuJoCo's renderer through EGL (on a CPU-only machine, Mesa's
//! software llvmpipe), a camera that frames the robot and its object, and storyboards — frames
//! side by side with their times under them, like the thesis's photo strips (Fig. 16).

use mujoco_rs::prelude::{MjData, MjModel};
use mujoco_rs::renderer::MjRenderer;
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use mujoco_rs::wrappers::mj_visualization::MjvCamera;

/// Where the camera looks from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum View {
    /// From the robot's right, level with the hands (the thesis's photos).
    #[default]
    Side,
    /// From the front left, looking back at the robot over the object.
    Front,
}

impl View {
    /// From its CLI name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "side" => Some(Self::Side),
            "front" => Some(Self::Front),
            _ => None,
        }
    }
}

/// Picture settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PictureOptions {
    /// Width [px].
    pub width: u32,
    /// Height [px].
    pub height: u32,
    /// The camera.
    pub view: View,
    /// Look from the robot's left (set by the scene: see [`camera`]).
    pub from_left: bool,
    /// Follow the robot's waist (a plan that walks: it leaves the fixed frame).
    pub follow: bool,
}

impl Default for PictureOptions {
    fn default() -> Self {
        Self {
            width: 640,
            height: 480,
            view: View::Side,
            from_left: false,
            follow: false,
        }
    }
}

/// Smallest picture side accepted [px].
pub const MIN_SIDE_PX: u32 = 16;

/// Largest picture side accepted [px].
pub const MAX_SIDE_PX: u32 = 1920;

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No OpenGL context: EGL or Mesa missing, or no usable device.
    #[error(
        "offscreen rendering needs a usable EGL device (on Debian: apt-get install libegl1 \
         libegl-mesa0 libgl1-mesa-dri): {0}"
    )]
    NoGl(String),
    /// Rendering a frame failed.
    #[error("rendering: {0}")]
    Frame(String),
    /// An option out of range.
    #[error("{field} = {value} is outside the allowed range {allowed}")]
    OutOfRange {
        /// The option as the user wrote it.
        field: &'static str,
        /// The value given.
        value: String,
        /// The range.
        allowed: &'static str,
    },
    /// Writing an output.
    #[error("{path}: {message}")]
    Write {
        /// The file or folder.
        path: String,
        /// What failed.
        message: String,
    },
}

/// The free camera for `view`, framing a robot standing at the origin and an object up to a
/// metre ahead of it; from the robot's left instead of its right when `from_left` (a door
/// hinged on the right swings open towards a camera on the right). With `track`, a body id,
/// MuJoCo's tracking camera instead: it keeps its distance and angles to that body's subtree
/// CoM as it moves.
pub fn camera(view: View, from_left: bool, track: Option<usize>) -> MjvCamera {
    let (mut azimuth, elevation, distance) = match view {
        View::Side => (90.0, -8.0, 2.7),
        View::Front => (150.0, -15.0, 2.9),
    };
    if from_left {
        azimuth = -azimuth;
    }
    let (type_, trackbodyid) = match track {
        Some(id) => (
            mujoco_rs::mujoco_c::mjtCamera_::mjCAMERA_TRACKING,
            id as i32,
        ),
        None => (mujoco_rs::mujoco_c::mjtCamera_::mjCAMERA_FREE, -1),
    };
    MjvCamera {
        type_: type_ as i32,
        fixedcamid: -1,
        trackbodyid,
        lookat: [0.3, 0.0, 0.72],
        distance,
        azimuth,
        elevation,
        orthographic: 0,
    }
}

/// Sets the model's offscreen buffer to the picture size (MuJoCo renders no larger than it) and
/// checks the size. Call before making data from the model.
pub fn prepare_model(model: &mut MjModel, opts: &PictureOptions) -> Result<(), RenderError> {
    for (field, v) in [("width", opts.width), ("height", opts.height)] {
        if !(MIN_SIDE_PX..=MAX_SIDE_PX).contains(&v) {
            return Err(RenderError::OutOfRange {
                field,
                value: format!("{v} px"),
                allowed: "[16, 1920] px",
            });
        }
    }
    let g = &mut model.vis_mut().global;
    g.offwidth = g.offwidth.max(opts.width as i32);
    g.offheight = g.offheight.max(opts.height as i32);
    Ok(())
}

/// The body a following camera tracks.
const FOLLOWED_BODY: &str = "waist";

/// Renders frames of one model.
pub struct FrameRenderer {
    renderer: MjRenderer,
    width: u32,
    height: u32,
}

impl FrameRenderer {
    /// A renderer for `model` (prepared with [`prepare_model`]).
    pub fn new(model: &MjModel, opts: &PictureOptions) -> Result<Self, RenderError> {
        let track = if opts.follow {
            model.name_to_id(mujoco_rs::prelude::MjtObjBase::mjOBJ_BODY, FOLLOWED_BODY)
        } else {
            None
        };
        let renderer = MjRenderer::builder()
            .width(opts.width)
            .height(opts.height)
            .camera(camera(opts.view, opts.from_left, track))
            .build(model)
            .map_err(|e| RenderError::NoGl(format!("{e:?}")))?;
        Ok(Self {
            renderer,
            width: opts.width,
            height: opts.height,
        })
    }

    /// Width and height [px].
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The picture of `data`'s current state: RGB, rows top to bottom.
    pub fn frame<M: ModelType>(&mut self, data: &mut MjData<M>) -> Result<&[u8], RenderError> {
        self.renderer
            .sync_data(data)
            .map_err(|e| RenderError::Frame(format!("{e:?}")))?;
        self.renderer
            .render()
            .map_err(|e| RenderError::Frame(format!("{e:?}")))?;
        self.renderer
            .rgb_flat()
            .ok_or_else(|| RenderError::Frame("no RGB buffer".into()))
    }
}

/// An RGB image, rows top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width [px].
    pub width: u32,
    /// Height [px].
    pub height: u32,
    /// 3 bytes a pixel.
    pub rgb: Vec<u8>,
}

/// Height of the label strip under each storyboard panel [px].
const LABEL_H: u32 = 30;

/// Frames side by side, each with "t = … s" under it.
pub fn storyboard(frames: &[(f64, Image)]) -> Image {
    let (w, h) = frames.first().map_or((1, 1), |(_, f)| (f.width, f.height));
    let gap = 6;
    let n = frames.len() as u32;
    let width = n * w + (n.saturating_sub(1)) * gap;
    let height = h + LABEL_H;
    let mut out = Image {
        width,
        height,
        rgb: vec![255; (width * height * 3) as usize],
    };
    for (k, (t, f)) in frames.iter().enumerate() {
        let x0 = k as u32 * (w + gap);
        for y in 0..h.min(f.height) {
            let src = (y * f.width * 3) as usize;
            let dst = ((y * width + x0) * 3) as usize;
            let len = (w.min(f.width) * 3) as usize;
            out.rgb[dst..dst + len].copy_from_slice(&f.rgb[src..src + len]);
        }
        let label = format!("t = {t:.1} s");
        let scale = 3;
        let text_w = label.len() as u32 * 6 * scale;
        let tx = x0 + w.saturating_sub(text_w) / 2;
        draw_text(&mut out, tx, h + (LABEL_H - 7 * scale) / 2, scale, &label);
    }
    out
}

/// 5 × 7 glyphs of the characters storyboard labels use; a row is 5 bits, MSB left.
fn glyph(c: char) -> [u8; 7] {
    match c {
        '0' => [0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e],
        '1' => [0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e],
        '2' => [0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f],
        '3' => [0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e],
        '4' => [0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02],
        '5' => [0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e],
        '6' => [0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e],
        '7' => [0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e],
        '9' => [0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c],
        '.' => [0, 0, 0, 0, 0, 0x0c, 0x0c],
        '=' => [0, 0, 0x1f, 0, 0x1f, 0, 0],
        '-' => [0, 0, 0, 0x1f, 0, 0, 0],
        't' => [0x08, 0x08, 0x1c, 0x08, 0x08, 0x09, 0x06],
        's' => [0, 0, 0x0e, 0x10, 0x0e, 0x01, 0x1e],
        _ => [0; 7],
    }
}

/// Draws `text` in black at (x, y) [px], each glyph pixel a `scale` × `scale` square.
fn draw_text(img: &mut Image, x: u32, y: u32, scale: u32, text: &str) {
    for (i, c) in text.chars().enumerate() {
        let g = glyph(c);
        let gx = x + i as u32 * 6 * scale;
        for (row, bits) in g.iter().enumerate() {
            for col in 0..5 {
                if bits & (0x10 >> col) == 0 {
                    continue;
                }
                for dy in 0..scale {
                    for dx in 0..scale {
                        let (px, py) = (gx + col * scale + dx, y + row as u32 * scale + dy);
                        if px < img.width && py < img.height {
                            let o = ((py * img.width + px) * 3) as usize;
                            img.rgb[o..o + 3].copy_from_slice(&[20, 20, 20]);
                        }
                    }
                }
            }
        }
    }
}

/// The PNG of `img`, compressed fast (video frames) or small (storyboards).
pub fn png_bytes(img: &Image, small: bool) -> Result<Vec<u8>, RenderError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, img.width, img.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(if small {
            png::Compression::High
        } else {
            png::Compression::Fast
        });
        let e = |x: png::EncodingError| RenderError::Frame(format!("PNG: {x}"));
        let mut w = enc.write_header().map_err(e)?;
        w.write_image_data(&img.rgb).map_err(e)?;
    }
    Ok(out)
}

/// Default storyboard times for a plan with `phases` (name, start, end) [s]: the start, the
/// contact, the start of the motion (and of a door's arc), and the end of the release — for
/// push_box_10kg the thesis's 0, 2, 4, 6 s; for a kick its start, raise, swing back, kick and end.
pub fn default_times(phases: &[(String, f64, f64)], duration: f64) -> Vec<f64> {
    let mut t = vec![0.0];
    for (name, start, end) in phases {
        match name.as_str() {
            "preload" | "move" | "arc" | "raise" | "back" => t.push(*start),
            "release" => t.push(*end),
            "kick" => t.extend([*start, *end]),
            _ => {}
        }
    }
    if t.len() < 2 {
        t.push(duration);
    }
    t.retain(|x| *x <= duration + 1e-9);
    t.sort_by(f64::total_cmp);
    t.dedup_by(|a, b| (*a - *b).abs() < 0.3);
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_times_are_the_thesis_strip_for_a_push() {
        let phases = [
            ("approach", 0.0, 2.0),
            ("preload", 2.0, 4.0),
            ("move", 4.0, 5.6),
            ("release", 5.6, 6.0),
            ("hold", 6.0, 7.0),
        ]
        .map(|(n, a, b)| (n.to_string(), a, b));
        assert_eq!(default_times(&phases, 7.0), vec![0.0, 2.0, 4.0, 6.0]);
    }

    #[test]
    fn storyboard_puts_panels_side_by_side_with_labels() {
        let f = Image {
            width: 40,
            height: 20,
            rgb: vec![100; 40 * 20 * 3],
        };
        let s = storyboard(&[(0.0, f.clone()), (2.0, f)]);
        assert_eq!((s.width, s.height), (86, 50));
        // The panels' pixels are copied, the gap stays white, the label has dark pixels.
        assert_eq!(s.rgb[0], 100);
        assert_eq!(s.rgb[(41 * 3) as usize], 255);
        let label = &s.rgb[(20 * 86 * 3) as usize..];
        assert!(label.chunks(3).any(|p| p[0] < 50));
    }
}

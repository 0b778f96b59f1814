//! Loading MJCF models into MuJoCo.

use std::cell::RefCell;
use std::path::Path;

use mujoco_rs::mujoco_c::{mj_deleteModel, mj_loadXML};
use mujoco_rs::prelude::{MjModel, MjModelError};
use mujoco_rs::wrappers::MjVfs;

use super::SimError;
use wbc_model::assets::{self, Asset};

/// MuJoCo's whole message for a model it refuses. mujoco-rs keeps only the first 99 bytes of
/// it, which cuts MuJoCo's line numbers off, so on failure we ask MuJoCo once more with room.
fn full_message(path: &Path, vfs: Option<&MjVfs>, short: &MjModelError) -> String {
    use std::ffi::{CStr, CString, c_char, c_int};
    let fallback = || match short {
        MjModelError::LoadFailed(m) => m.clone(),
        other => other.to_string(),
    };
    let Some(c_path) = path.to_str().and_then(|p| CString::new(p).ok()) else {
        return fallback();
    };
    let mut buf: [c_char; 2048] = [0; 2048];
    let vfs_ptr = vfs.map_or(std::ptr::null(), |v| v.ffi() as *const _);
    // SAFETY: a valid 0-terminated path, a VFS that outlives the call (or null), and the
    // buffer's true length; a model MuJoCo returns after all is freed at once.
    let model = unsafe {
        mj_loadXML(
            c_path.as_ptr(),
            vfs_ptr,
            buf.as_mut_ptr(),
            buf.len() as c_int,
        )
    };
    if !model.is_null() {
        unsafe { mj_deleteModel(model) };
        return fallback();
    }
    // SAFETY: MuJoCo 0-terminates the message within the buffer it was given.
    let text = unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_string_lossy()
        .into_owned();
    if text.is_empty() { fallback() } else { text }
}

/// A message on one line (MuJoCo's span several).
fn one_line(text: &str) -> String {
    text.split('\n')
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}

/// Loads an MJCF file. Includes and assets resolve against the file's folder.
pub fn load_file(path: &Path) -> Result<MjModel, SimError> {
    let shown = path.display().to_string();
    // MuJoCo's own message for a missing file is vague; the OS's is not.
    // And a device, a FIFO or a huge file is refused before MuJoCo reads it.
    wbc_model::input::check(path, wbc_model::input::MODEL).map_err(|cause| SimError::Read {
        path: shown.clone(),
        cause,
    })?;
    MjModel::from_xml(path).map_err(|e| SimError::Load {
        path: shown,
        message: one_line(&full_message(path, None, &e)),
    })
}

thread_local! {
    /// Each bundled scene this thread has compiled. A sweep's worker, or a search's, plays
    /// many plans in the same scene: each play gets a copy (`mj_copyModel`, a copy of its
    /// arrays) instead of parsing and compiling the MJCF again (about 35 ms of a 0.5 s play).
    static BUNDLED: RefCell<Vec<(&'static str, MjModel)>> = const { RefCell::new(Vec::new()) };
}

/// Loads a bundled scene (see [`wbc_model::assets`]) from memory, with the other bundled files
/// available to its `<include>`s: compiled once per thread, copied after.
pub fn load_bundled(scene: Asset) -> Result<MjModel, SimError> {
    BUNDLED.with(|cache| {
        if let Some((_, m)) = cache.borrow().iter().find(|(n, _)| *n == scene.name) {
            return Ok(m.clone());
        }
        let model = compile_bundled(scene)?;
        cache.borrow_mut().push((scene.name, model.clone()));
        Ok(model)
    })
}

/// Parses and compiles a bundled scene.
fn compile_bundled(scene: Asset) -> Result<MjModel, SimError> {
    let err = |message: String| SimError::Load {
        path: format!("bundled {}", scene.name),
        message,
    };
    let mut vfs = MjVfs::new();
    for a in assets::ALL {
        vfs.add_from_buffer(a.name, a.text.as_bytes())
            .map_err(|e| err(e.to_string()))?;
    }
    MjModel::from_xml_vfs(scene.name, &vfs).map_err(|e| {
        err(one_line(&full_message(
            Path::new(scene.name),
            Some(&vfs),
            &e,
        )))
    })
}

/// Loads `path` if given, else the bundled scene `scene` (by its CLI name).
pub fn load_scene(path: Option<&Path>, scene: &str) -> Result<MjModel, SimError> {
    match path {
        Some(p) => load_file(p),
        None => {
            let asset = assets::scene(scene).ok_or_else(|| SimError::Unknown {
                field: "--scene",
                value: scene.to_string(),
                allowed: assets::SCENE_NAMES.join(", "),
            })?;
            load_bundled(asset)
        }
    }
}

//! Writing files atomically: into a temporary file beside the target, then a rename. A failure
//! at any point leaves the target untouched and no temporary file behind.

use std::io::Write;
use std::path::Path;

pub use tempfile::{NamedTempFile, TempDir};

use super::FormatError;

/// The folder `path` goes in and its file name (`None` when it names no file).
fn split(path: &Path) -> Option<(&Path, String)> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    Some((dir, path.file_name()?.to_string_lossy().into_owned()))
}

fn builder<'a>(prefix: &'a str) -> tempfile::Builder<'a, 'static> {
    let mut b = tempfile::Builder::new();
    b.prefix(prefix).suffix(".tmp");
    b
}

fn not_a_name(path: &Path) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!("{} is not a file name", path.display()),
    )
}

/// A temporary file `.NAME.XXXXXX.tmp` in the folder of `path` (so that its rename to `path`
/// stays on one file system), readable as a file created there would be; removed when
/// dropped unless persisted.
pub fn temp_file_beside(path: &Path) -> std::io::Result<NamedTempFile> {
    let (dir, name) = split(path).ok_or_else(|| not_a_name(path))?;
    let prefix = format!(".{name}.");
    let mut b = builder(&prefix);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir)
}

/// A temporary folder `.NAME.XXXXXX.tmp` beside `path`, removed with its contents when dropped
/// unless kept.
pub fn temp_dir_beside(path: &Path) -> std::io::Result<TempDir> {
    let (dir, name) = split(path).ok_or_else(|| not_a_name(path))?;
    let prefix = format!(".{name}.");
    let mut b = builder(&prefix);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o777));
    }
    b.tempdir_in(dir)
}

/// Writes `bytes` to `path` atomically (see the module's doc).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FormatError> {
    let io = |e: std::io::Error| FormatError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut tmp = temp_file_beside(path).map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("wbc-atomic-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn entries(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn writes_replace_the_file_and_leave_nothing_else() {
        let d = scratch("ok");
        let p = d.join("out.mcap");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(entries(&d), ["out.mcap"]);
        let _ = std::fs::remove_dir_all(d);
    }

    #[test]
    fn a_failed_write_leaves_the_target_and_no_temporary_file() {
        let d = scratch("fail");
        // The target is a non-empty folder: the rename fails.
        let p = d.join("taken");
        std::fs::create_dir_all(p.join("inside")).unwrap();
        let e = write_atomic(&p, b"x").unwrap_err().to_string();
        assert!(e.contains("taken"), "{e}");
        assert_eq!(entries(&d), ["taken"]);
        assert!(write_atomic(&d.join("no/such/folder/f"), b"x").is_err());
        assert!(write_atomic(Path::new("/"), b"x").is_err());
        let _ = std::fs::remove_dir_all(d);
    }

    #[test]
    fn a_dropped_temporary_is_removed() {
        let d = scratch("drop");
        let target = d.join("frames");
        let f = temp_file_beside(&target).unwrap();
        let t = temp_dir_beside(&target).unwrap();
        assert_eq!(entries(&d).len(), 2);
        assert!(
            entries(&d)
                .iter()
                .all(|n| n.starts_with(".frames.") && n.ends_with(".tmp"))
        );
        drop((f, t));
        assert!(entries(&d).is_empty());
        let _ = std::fs::remove_dir_all(d);
    }
}

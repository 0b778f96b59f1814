//! Reading the files a user names: regular files only, and each kind up to a size cap, so that
//! `/dev/zero`, a FIFO or a runaway file is refused at once, naming the path and the limit,
//! instead of being read forever. Every input of wbc goes through here.

use std::fmt;
use std::io::Read;
use std::path::Path;

/// What a file is, and the most bytes it may have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limit {
    /// The kind of file, for messages ("a task file").
    pub what: &'static str,
    /// The largest size accepted [B].
    pub max_bytes: u64,
}

const MIB: u64 = 1 << 20;

/// A task file (TOML), a probe's `--template`: 1 MiB.
pub const TASK: Limit = Limit {
    what: "a task file",
    max_bytes: MIB,
};

/// A sweep spec (TOML): 1 MiB.
pub const SWEEP_SPEC: Limit = Limit {
    what: "a sweep spec",
    max_bytes: MIB,
};

/// A robot model or scene (MJCF XML): 64 MiB.
pub const MODEL: Limit = Limit {
    what: "a model file",
    max_bytes: 64 * MIB,
};

/// A plan or a play log (MCAP), a sweep's shard part (JSON): as large as they come, 64 GiB.
pub const DATA: Limit = Limit {
    what: "a plan, log or sweep part",
    max_bytes: 64 * 1024 * MIB,
};

/// Why a file was not read.
#[derive(Debug)]
pub enum InputError {
    /// Not a regular file (a directory, a device, a FIFO, a socket).
    NotRegular {
        /// What it is instead.
        kind: &'static str,
        /// The limit's kind of file.
        what: &'static str,
    },
    /// Larger than the limit.
    TooLarge {
        /// Its size (at least) [B].
        bytes: u64,
        /// The limit.
        limit: Limit,
    },
    /// What the OS said.
    Io(std::io::Error),
}

impl InputError {
    /// Whether the file does not exist.
    pub fn is_not_found(&self) -> bool {
        matches!(self, Self::Io(e) if e.kind() == std::io::ErrorKind::NotFound)
    }
}

/// Bytes as the largest binary unit that keeps them ≥ 1: "1 MiB", "3.2 GiB", "512 B".
pub fn format_bytes(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = bytes as f64;
    let mut unit = 0;
    while v >= 1024.0 && unit + 1 < UNITS.len() {
        v /= 1024.0;
        unit += 1;
    }
    if unit == 0 || v.fract() == 0.0 {
        format!("{v} {}", UNITS[unit])
    } else {
        format!("{v:.1} {}", UNITS[unit])
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotRegular { kind, what } => {
                write!(f, "is {kind}, not a regular file ({what} must be one)")
            }
            Self::TooLarge { bytes, limit } => write!(
                f,
                "is {} ({bytes} B), over the {} that {} may have",
                format_bytes(*bytes),
                format_bytes(limit.max_bytes),
                limit.what
            ),
            Self::Io(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for InputError {}

fn kind_of(t: std::fs::FileType) -> Option<&'static str> {
    use std::os::unix::fs::FileTypeExt;
    if t.is_file() {
        None
    } else if t.is_dir() {
        Some("a directory")
    } else if t.is_char_device() {
        Some("a character device")
    } else if t.is_block_device() {
        Some("a block device")
    } else if t.is_fifo() {
        Some("a FIFO")
    } else if t.is_socket() {
        Some("a socket")
    } else {
        Some("a special file")
    }
}

/// Checks that `path` is a regular file within `limit` without opening it (a FIFO would block
/// an open); returns its size [B]. Symbolic links are followed.
pub fn check(path: &Path, limit: Limit) -> Result<u64, InputError> {
    let meta = std::fs::metadata(path).map_err(InputError::Io)?;
    if let Some(kind) = kind_of(meta.file_type()) {
        return Err(InputError::NotRegular {
            kind,
            what: limit.what,
        });
    }
    if meta.len() > limit.max_bytes {
        return Err(InputError::TooLarge {
            bytes: meta.len(),
            limit,
        });
    }
    Ok(meta.len())
}

/// The bytes of `path`, a regular file of at most `limit.max_bytes`. A file that grows past
/// the limit while it is read is refused too.
pub fn read(path: &Path, limit: Limit) -> Result<Vec<u8>, InputError> {
    let len = check(path, limit)?;
    let file = std::fs::File::open(path).map_err(InputError::Io)?;
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(limit.max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(InputError::Io)?;
    if bytes.len() as u64 > limit.max_bytes {
        return Err(InputError::TooLarge {
            bytes: bytes.len() as u64,
            limit,
        });
    }
    Ok(bytes)
}

/// The text of `path` ([`read`]), which must be UTF-8.
pub fn read_to_string(path: &Path, limit: Limit) -> Result<String, InputError> {
    String::from_utf8(read(path, limit)?).map_err(|_| {
        InputError::Io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "stream did not contain valid UTF-8",
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_and_folders_are_refused_without_reading() {
        let e = read(Path::new("/dev/zero"), TASK).unwrap_err();
        assert_eq!(
            e.to_string(),
            "is a character device, not a regular file (a task file must be one)"
        );
        let e = read(Path::new("/"), MODEL).unwrap_err();
        assert!(e.to_string().starts_with("is a directory"), "{e}");
        assert!(
            read(Path::new("/no/such/file"), TASK)
                .unwrap_err()
                .is_not_found()
        );
    }

    #[test]
    fn files_over_the_cap_are_refused_naming_the_cap() {
        let dir = std::env::temp_dir().join(format!("wbc-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("big.toml");
        std::fs::write(&p, vec![b'#'; (MIB + 1) as usize]).unwrap();
        let e = read_to_string(&p, TASK).unwrap_err();
        assert_eq!(
            e.to_string(),
            "is 1.0 MiB (1048577 B), over the 1 MiB that a task file may have"
        );
        std::fs::write(&p, "a = 1\n").unwrap();
        assert_eq!(read_to_string(&p, TASK).unwrap(), "a = 1\n");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn sizes_print_in_binary_units() {
        assert_eq!(format_bytes(512), "512 B");
        assert_eq!(format_bytes(MIB), "1 MiB");
        assert_eq!(format_bytes(64 * MIB), "64 MiB");
        assert_eq!(format_bytes(3 * MIB + MIB / 5), "3.2 MiB");
    }
}

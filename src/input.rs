//! Reading a user's file, the one way every input is read: scene and dataset files,
//! prediction files, images, meshes, and the files of a dataset that `eval` and `verify`
//! read.
//!
//! Before anything is read, the path must name a regular file (after following symbolic
//! links): a folder, a named pipe, a device (`/dev/zero`) or a socket is bad input (exit
//! code 2), never read, so no command blocks on a pipe or reads an endless device. A file
//! larger than its kind's limit is bad input too, checked on the size the file system
//! reports and again while reading (a file that grows is cut off at the limit). The limits:
//!
//! | Input | Limit | Constant |
//! |---|---|---|
//! | scene and dataset files (TOML), prediction files (CSV, JSON), `labels.json`, manifests | 64 MiB | [`TEXT_MAX_BYTES`] |
//! | images (PNG, JPEG, EXR), meshes (OBJ, glTF) | 1 GiB | [`BINARY_MAX_BYTES`] |
//!
//! Decoded images are further bounded by the `image` crate's default allocation limit
//! (512 MiB per image).

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// Largest text input, bytes (64 MiB): scene and dataset files, prediction CSV and JSON
/// files, `labels.json`, manifests.
pub const TEXT_MAX_BYTES: u64 = 64 << 20;

/// Largest binary input, bytes (1 GiB): images (PNG, JPEG, EXR) and meshes (OBJ, glTF).
pub const BINARY_MAX_BYTES: u64 = 1 << 30;

/// What a path names when it is not a regular file, for messages.
fn file_type_name(t: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a named pipe";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() { "a folder" } else { "not a regular file" }
}

/// Checks that `path` names a regular file (following symbolic links) and returns its
/// metadata. A missing path, a folder, a pipe, a device or a socket is a usage error (exit
/// code 2) naming `what` (`"scene file"`, `"corners.csv"`); other failures (permissions)
/// are I/O errors.
pub fn check_regular_file(path: &Path, what: &str) -> Result<std::fs::Metadata> {
    let meta = std::fs::metadata(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => Error::Usage(format!("{}: {what} not found", path.display())),
        _ => Error::io(path, e),
    })?;
    let t = meta.file_type();
    if t.is_dir() {
        return Err(Error::Usage(format!("{}: is a folder, not a {what}", path.display())));
    }
    if !t.is_file() {
        return Err(Error::Usage(format!(
            "{}: is {}, not a regular file (expected a {what}); it was not read",
            path.display(),
            file_type_name(&t)
        )));
    }
    Ok(meta)
}

/// Opens the regular file `path` for reading ([`check_regular_file`] first). On Linux the
/// file is opened non-blocking, so a path swapped for a pipe after the check cannot block,
/// and the open file's type is checked again.
pub fn open_regular_file(path: &Path, what: &str) -> Result<std::fs::File> {
    check_regular_file(path, what)?;
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::fs::OpenOptionsExt;
        /// `O_NONBLOCK` on Linux (every architecture Rust supports there but Alpha,
        /// PA-RISC and SPARC, which camsim does not build for); ignored for regular files.
        const O_NONBLOCK: i32 = 0o4000;
        options.custom_flags(O_NONBLOCK);
    }
    let file = options.open(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => Error::Usage(format!("{}: {what} not found", path.display())),
        _ => Error::io(path, e),
    })?;
    let t = file.metadata().map_err(|e| Error::io(path, e))?.file_type();
    if !t.is_file() {
        return Err(Error::Usage(format!(
            "{}: is {}, not a regular file (expected a {what}); it was not read",
            path.display(),
            file_type_name(&t)
        )));
    }
    Ok(file)
}

fn too_large(path: &Path, what: &str, size: Option<u64>, max_bytes: u64) -> Error {
    let size = size.map_or_else(|| "more than that".to_string(), |s| format!("{s} bytes"));
    Error::Usage(format!(
        "{}: {size}, over the {} MiB limit for a {what} (see docs/scene-format.md, \"Input limits\")",
        path.display(),
        max_bytes >> 20
    ))
}

/// The bytes of the regular file `path`, at most `max_bytes` of them: a larger file is a
/// usage error (exit code 2), and so is anything [`check_regular_file`] refuses.
pub fn read_bytes(path: &Path, what: &str, max_bytes: u64) -> Result<Vec<u8>> {
    let file = open_regular_file(path, what)?;
    let size = file.metadata().map_err(|e| Error::io(path, e))?.len();
    if size > max_bytes {
        return Err(too_large(path, what, Some(size), max_bytes));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large(path, what, None, max_bytes));
    }
    Ok(bytes)
}

/// [`read_bytes`], with `Ok(None)` when nothing exists at `path` (an optional input such as a
/// prediction file; a broken symbolic link counts as nothing).
pub fn read_bytes_optional(path: &Path, what: &str, max_bytes: u64) -> Result<Option<Vec<u8>>> {
    if std::fs::metadata(path).is_err_and(|e| e.kind() == std::io::ErrorKind::NotFound) {
        return Ok(None);
    }
    read_bytes(path, what, max_bytes).map(Some)
}

/// `bytes`, the contents of `path`, as UTF-8 text; invalid UTF-8 is an input error located
/// at the first bad byte (exit code 2).
pub fn utf8_text(path: &Path, what: &str, bytes: Vec<u8>) -> Result<String> {
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let prefix = String::from_utf8_lossy(&e.as_bytes()[..valid]).into_owned();
        Error::at_offset(
            path,
            &prefix,
            valid,
            format!("the file is not valid UTF-8 text (a {what} is UTF-8 text)"),
        )
    })
}

/// The text of the regular file `path` ([`read_bytes`] with `max_bytes`, then
/// [`utf8_text`]).
pub fn read_text(path: &Path, what: &str, max_bytes: u64) -> Result<String> {
    utf8_text(path, what, read_bytes(path, what, max_bytes)?)
}

/// [`read_text`], with `Ok(None)` when nothing exists at `path`.
pub fn read_text_optional(path: &Path, what: &str, max_bytes: u64) -> Result<Option<String>> {
    read_bytes_optional(path, what, max_bytes)?
        .map(|b| utf8_text(path, what, b))
        .transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folders_devices_and_missing_files_are_usage_errors_never_read() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_bytes(dir.path(), "scene file", TEXT_MAX_BYTES).unwrap_err();
        assert!(matches!(e, Error::Usage(_) | Error::Input { .. }), "{e}");
        assert!(e.to_string().contains("is a folder"), "{e}");
        let e = read_bytes(&dir.path().join("none.toml"), "scene file", TEXT_MAX_BYTES).unwrap_err();
        assert!(matches!(e, Error::Usage(_) | Error::Input { .. }), "{e}");
        assert!(e.to_string().contains("scene file not found"), "{e}");
        assert!(
            read_bytes_optional(&dir.path().join("none.csv"), "corners.csv", TEXT_MAX_BYTES)
                .unwrap()
                .is_none()
        );
        #[cfg(unix)]
        {
            // /dev/zero never ends: it must be refused before a byte is read.
            let e = read_bytes(Path::new("/dev/zero"), "scene file", TEXT_MAX_BYTES).unwrap_err();
            assert!(matches!(e, Error::Usage(_) | Error::Input { .. }), "{e}");
            assert!(e.to_string().contains("a device"), "{e}");
        }
    }

    #[test]
    fn the_size_limit_is_inclusive_and_checked() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.csv");
        std::fs::write(&path, b"0123456789").unwrap();
        assert_eq!(read_bytes(&path, "corners.csv", 10).unwrap().len(), 10);
        let e = read_bytes(&path, "corners.csv", 9).unwrap_err();
        assert!(matches!(e, Error::Usage(_) | Error::Input { .. }), "{e}");
        assert!(e.to_string().contains("10 bytes"), "{e}");
    }

    #[test]
    fn invalid_utf8_is_located_at_the_first_bad_byte() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("corners.csv");
        std::fs::write(&path, b"x,y\n1,2\n3,\xff\n").unwrap();
        let e = read_text(&path, "corners.csv", TEXT_MAX_BYTES).unwrap_err();
        assert!(matches!(e, Error::Usage(_) | Error::Input { .. }), "{e}");
        let s = e.to_string();
        assert!(s.contains("corners.csv:3:3:") && s.contains("UTF-8"), "{s}");
    }
}

//! Errors of the files a scene names (images, OBJ and MTL files, glTF files with their
//! buffers): the loader shows them inside the scene's located error
//! (`FILE:LINE:COLUMN: key `path`: ...`).

/// Why a file a scene names cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum AssetError {
    /// The file could not be read at all (missing, not a regular file, over the size limit,
    /// an I/O error). Displayed as `cannot read WHAT: REASON`.
    #[error("cannot read {what}: {source}")]
    Read {
        /// What the file is, e.g. `image`, `OBJ file`, `glTF file`.
        what: &'static str,
        /// The reader's error (it names the path).
        source: Box<crate::error::Error>,
    },
    /// The file, or one it names, was read but cannot be used; the message names the file
    /// and what is wrong.
    #[error("{0}")]
    Malformed(String),
}

impl AssetError {
    /// A read failure of a `what` file.
    pub fn read(what: &'static str, source: crate::error::Error) -> Self {
        AssetError::Read {
            what,
            source: Box::new(source),
        }
    }
}

//! The crate's one error type. Scene errors carry the file, line and column, the key and
//! what was expected, so that a user can fix the file without reading the code.

use std::path::{Path, PathBuf};

/// Every failure camsim reports. The command line maps each to its exit code: 2 for bad input
/// or usage (`Input`, `Usage`, an `Io` error for a path that does not exist), 1 for runtime
/// failures (every other variant).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A problem in a scene (or other input) file, located at `line:column` (1-based).
    #[error("{}:{line}:{column}: {message}", file.display())]
    Input {
        /// The file that holds the problem.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column (in characters).
        column: usize,
        /// What is wrong: names the key and what was expected.
        message: String,
    },
    /// Bad input that has no location in a file (a flag's value, a missing scene file).
    #[error("{0}")]
    Usage(String),
    /// An I/O failure on a named path.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path being read or written.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file that exists but is not what it should be: a malformed EXR, PNG, `.flo`, JSON
    /// or manifest. Displayed as `path: message`.
    #[error("{}: {message}", path.display())]
    Format {
        /// The file (or, for an in-memory buffer, what it was meant to be, e.g. `labels.json`).
        path: PathBuf,
        /// What is wrong with it, e.g. `cannot read EXR: unexpected end of file`.
        message: String,
    },
    /// Data that could not be encoded or written in a file's format (an EXR or PNG encoder,
    /// a JSON serialiser, a plot). Displayed as `path: message`.
    #[error("{}: {message}", path.display())]
    Encode {
        /// The file being written (or its name, e.g. `camera.json`).
        path: PathBuf,
        /// What failed, e.g. `cannot encode PNG: ...`.
        message: String,
    },
    /// A dataset or frame folder that lacks what camsim needs (a truth channel, a frame's
    /// file), fails verification, or is held by another run. Displayed as `path: message`.
    #[error("{}: {message}", path.display())]
    Dataset {
        /// The dataset, frame folder or file concerned.
        path: PathBuf,
        /// What is missing or wrong.
        message: String,
    },
    /// The worker thread pool could not be started; carries the system's reason.
    #[error("cannot start worker threads: {0}")]
    Threads(String),
}

/// Result alias over [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl AsRef<Path>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.as_ref().to_path_buf(),
            source,
        }
    }

    /// An input error at byte offset `offset` of `source`, the text of `file`.
    pub fn at_offset(file: &Path, source: &str, offset: usize, message: impl Into<String>) -> Self {
        let (line, column) = line_column(source, offset);
        Error::Input {
            file: file.to_path_buf(),
            line,
            column,
            message: message.into(),
        }
    }
}

/// 1-based (line, column) of byte `offset` in `text`; the column counts characters.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let mut start = offset;
    while start > 0 && !text.is_char_boundary(start) {
        start -= 1;
    }
    let before = &text[..start];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_is_one_based() {
        let t = "a = 1\nbb = 2\n";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 6), (2, 1));
        assert_eq!(line_column(t, 11), (2, 6));
    }
}

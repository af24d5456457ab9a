//! The library's one error type. Every variant names the file, field or value at fault so that
//! a user can fix the input without reading the source.

use std::path::PathBuf;

/// Everything that can go wrong while loading a scene, computing or reading a C-space.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file at fault.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The task file is not valid TOML or does not have the expected shape.
    #[error("{}: {message}", path.display())]
    TaskSyntax {
        /// The task file.
        path: PathBuf,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A field of the task file has a value that cannot be used.
    #[error("{}: field `{field}`: {message}", path.display())]
    TaskField {
        /// The task file.
        path: PathBuf,
        /// The field at fault, e.g. `axis[2].step`.
        field: String,
        /// Why the value is refused.
        message: String,
    },
    /// The URDF file could not be parsed or describes an invalid robot.
    #[error("{}: {message}", path.display())]
    Urdf {
        /// The URDF file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The SRDF file could not be parsed or names unknown links.
    #[error("{}: {message}", path.display())]
    Srdf {
        /// The SRDF file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A mesh file could not be read or is unusable.
    #[error("{}: {message}", path.display())]
    Mesh {
        /// The mesh file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A `package://` URI names a package that is on no search path.
    #[error("{}: cannot resolve `{uri}`: {message}", urdf.display())]
    PackageNotFound {
        /// The URDF that holds the URI.
        urdf: PathBuf,
        /// The URI.
        uri: String,
        /// Where it was looked for.
        message: String,
    },
    /// The grid would need more memory than the machine has.
    #[error("the grid has {cells} cells and needs {bytes} bytes, more than the {available} bytes available")]
    GridTooLarge {
        /// Number of cells (saturated at `u64::MAX`).
        cells: u64,
        /// Bytes the occupancy array would take.
        bytes: u64,
        /// Bytes available.
        available: u64,
    },
    /// A configuration given on the command line or in a CSV file is unusable.
    #[error("{location}: {message}")]
    Config {
        /// Where the configuration came from (`--config`, `file.csv line 3`).
        location: String,
        /// What is wrong.
        message: String,
    },
    /// A C-space file is not one this version can read.
    #[error("{}: {message}", path.display())]
    CSpaceFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Shorthand for results whose error is [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

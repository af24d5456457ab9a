//! The library's one error type. Every variant names the file, field or value at fault so that
//! a user can fix the input without reading the source.

use std::path::PathBuf;

/// Everything that can go wrong while loading a scene, computing or reading a C-space.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    // The OS error is in the message and deliberately not a `#[source]`: printing the chain
    // (as `anyhow` does) would say it twice.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file at fault.
        path: PathBuf,
        /// What the operating system said.
        cause: std::io::Error,
    },
    /// An output path cannot be used: it is one of the command's inputs, or its directory
    /// does not exist or cannot be written. Checked before any work starts.
    #[error("{flag} {}: {message}", path.display())]
    Output {
        /// The output path.
        path: PathBuf,
        /// The option that named it, e.g. `--out`.
        flag: String,
        /// Why it is refused.
        message: String,
    },
    /// Work, memory or output that would exceed a limit, refused before it starts.
    #[error("{what}: {estimate}, more than the limit of {limit}; {advice}")]
    TooLarge {
        /// What would be too large, e.g. `point clouds` or `verify samples`.
        what: String,
        /// The estimate, with its unit.
        estimate: String,
        /// The limit, with its unit and where it comes from.
        limit: String,
        /// What to change.
        advice: String,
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
    /// A xacro file could not be expanded: the file and line of the element at fault (line 0
    /// when the file itself could not be read), and the macros being expanded.
    #[error("{}:{line}: {message}", path.display())]
    Xacro {
        /// The file holding the element at fault (an included file, perhaps).
        path: PathBuf,
        /// Its line, from 1.
        line: u32,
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
    /// A setting given to the library (a number of threads, a step override, a resolution,
    /// speeds, a combination of options) has a value that cannot be used.
    #[error("{setting}: {message}")]
    Setting {
        /// The setting, as the library names it (`threads`, `steps`, `dt`, `speeds of axis
        /// j1`).
        setting: String,
        /// Why the value is refused.
        message: String,
    },
    /// A configuration that must be free (a planner's start or goal) is in collision.
    #[error("{location}: {shown} is in collision{}", blocked_by(pairs))]
    Blocked {
        /// Where the configuration came from (`start`, `--goal`).
        location: String,
        /// The configuration as its source wrote it.
        shown: String,
        /// The pairs that block it, when they can be named.
        pairs: Vec<crate::scene::PairName>,
    },
    /// Two C-spaces that must share their grid do not.
    #[error("{what}: the two C-spaces have different axes or grids")]
    Mismatch {
        /// What needed them alike (`compare`).
        what: String,
    },
    /// A picture cannot be drawn as asked.
    #[error("{}: {message}", path.display())]
    Picture {
        /// The picture's file.
        path: PathBuf,
        /// What is wrong (the format, or the drawing library's message).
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
    /// The work was cancelled through [`crate::compute::ComputeOptions::cancel`] before it finished.
    #[error("interrupted")]
    Interrupted,
}

fn blocked_by(pairs: &[crate::scene::PairName]) -> String {
    if pairs.is_empty() {
        String::new()
    } else {
        let names: Vec<String> = pairs.iter().map(ToString::to_string).collect();
        format!(" ({})", names.join(", "))
    }
}

/// Shorthand for results whose error is [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            cause: source,
        }
    }
}

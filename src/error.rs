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
        /// The setting at fault.
        setting: Setting,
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

/// A setting given to the library, by the name its errors, Python's keyword arguments and the
/// viewer's queries use ([`Setting::name`]). The command line maps each to its flag in one
/// table; a program matches on the variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Setting {
    /// Worker threads.
    Threads,
    /// Steps replacing the task's.
    Steps,
    /// An earlier C-space whose factors are reused.
    Reuse,
    /// Motion certification of a C-space.
    CertifyMotion,
    /// The occupancy alone, without factors.
    OccupancyOnly,
    /// The paper's CheckLap as printed.
    PaperLiteral,
    /// A store's chunk shape.
    Chunks,
    /// A store's unit.
    Unit,
    /// A section's axes.
    Axes,
    /// A region of a C-space read.
    Region,
    /// A `.npy` export.
    Npy,
    /// A C-space's factor.
    Factor,
    /// A stored C-space given to a call.
    CSpace,
    /// A replay's resolution.
    Resolution,
    /// A motion profile's sample interval.
    Dt,
    /// A motion profile's speed limits.
    MaxSpeed,
    /// A motion profile's acceleration limits.
    MaxAccel,
    /// A planner.
    Planner,
    /// The 2-D + 2-D decomposition's axis groups.
    Order,
    /// A grid planner's neighbourhood.
    Neighbourhood,
    /// A grid planner's cost.
    Cost,
    /// Axis speeds of a path's time and of the time cost.
    Speeds,
    /// How motions are certified.
    Method,
    /// The seed of sampled plans.
    Seed,
    /// Seeds a continuous planner searches with at once.
    Seeds,
    /// Samples a continuous planner draws at most.
    MaxIterations,
    /// The longest motion a continuous planner adds at once.
    Extend,
    /// Shortcutting rounds.
    Shortcut,
    /// Cells a grid planner expands at most.
    MaxCells,
    /// Seconds a planner runs at most.
    TimeLimit,
    /// MiB a grid planner's search may take.
    MemoryLimit,
    /// MiB of a store's chunks a grid planner keeps.
    ChunkCache,
    /// Random configurations the collision matrix draws.
    Samples,
    /// The share of samples from which the collision matrix calls a pair always colliding.
    Always,
}

impl Setting {
    /// Every setting.
    pub const ALL: [Setting; 34] = [
        Setting::Threads,
        Setting::Steps,
        Setting::Reuse,
        Setting::CertifyMotion,
        Setting::OccupancyOnly,
        Setting::PaperLiteral,
        Setting::Chunks,
        Setting::Unit,
        Setting::Axes,
        Setting::Region,
        Setting::Npy,
        Setting::Factor,
        Setting::CSpace,
        Setting::Resolution,
        Setting::Dt,
        Setting::MaxSpeed,
        Setting::MaxAccel,
        Setting::Planner,
        Setting::Order,
        Setting::Neighbourhood,
        Setting::Cost,
        Setting::Speeds,
        Setting::Method,
        Setting::Seed,
        Setting::Seeds,
        Setting::MaxIterations,
        Setting::Extend,
        Setting::Shortcut,
        Setting::MaxCells,
        Setting::TimeLimit,
        Setting::MemoryLimit,
        Setting::ChunkCache,
        Setting::Samples,
        Setting::Always,
    ];

    /// Its name: Python's keyword argument (`max_iterations`, `certify_motion`).
    pub fn name(self) -> &'static str {
        match self {
            Setting::Threads => "threads",
            Setting::Steps => "steps",
            Setting::Reuse => "reuse",
            Setting::CertifyMotion => "certify_motion",
            Setting::OccupancyOnly => "occupancy_only",
            Setting::PaperLiteral => "paper_literal",
            Setting::Chunks => "chunks",
            Setting::Unit => "unit",
            Setting::Axes => "axes",
            Setting::Region => "region",
            Setting::Npy => "npy",
            Setting::Factor => "factor",
            Setting::CSpace => "cspace",
            Setting::Resolution => "resolution",
            Setting::Dt => "dt",
            Setting::MaxSpeed => "max_speed",
            Setting::MaxAccel => "max_accel",
            Setting::Planner => "planner",
            Setting::Order => "order",
            Setting::Neighbourhood => "neighbourhood",
            Setting::Cost => "cost",
            Setting::Speeds => "speeds",
            Setting::Method => "method",
            Setting::Seed => "seed",
            Setting::Seeds => "seeds",
            Setting::MaxIterations => "max_iterations",
            Setting::Extend => "extend",
            Setting::Shortcut => "shortcut",
            Setting::MaxCells => "max_cells",
            Setting::TimeLimit => "time_limit",
            Setting::MemoryLimit => "memory_limit",
            Setting::ChunkCache => "chunk_cache",
            Setting::Samples => "samples",
            Setting::Always => "always",
        }
    }

    /// The setting called `name` ([`Setting::name`]).
    pub fn from_name(name: &str) -> Option<Setting> {
        Setting::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The error refusing this setting's value, for `message`.
    pub fn refuse(self, message: impl Into<String>) -> Error {
        Error::Setting {
            setting: self,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

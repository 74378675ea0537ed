use std::path::PathBuf;

/// Every error of the core crate. Messages name the file and, for text
/// formats, the line, so that a user can find the problem.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file that cannot be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A text file (BVH) that does not parse: the file, the line and why.
    #[error("{}:{line}: {message}", path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
    /// A skeleton that breaks an invariant (parents before children, names).
    #[error("invalid skeleton: {0}")]
    Skeleton(String),
    /// A motion whose data does not fit its skeleton, or a bad frame rate.
    #[error("invalid motion: {0}")]
    Motion(String),
    /// The file is not a fingerwalk session, or its header is malformed.
    #[error("{}: {message}", path.display())]
    SessionFormat { path: PathBuf, message: String },
    /// A session file of a version this build does not read.
    #[error(
        "{}: unsupported session version {found} (this build reads versions 1 to {supported})",
        path.display()
    )]
    SessionVersion {
        path: PathBuf,
        found: u64,
        supported: u64,
    },
    /// A session file whose fields parse but break an invariant (range,
    /// order, overlap); `field` is a path such as `contacts.left[3]`.
    #[error("{}: field `{field}`: {message}", path.display())]
    SessionInvalid {
        path: PathBuf,
        field: String,
        message: String,
    },
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}

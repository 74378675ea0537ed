use std::path::PathBuf;

/// Every error of the exporters crate.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: unknown output format (expected .glb, .gltf or .bvh)", path.display())]
    UnknownFormat { path: PathBuf },
    #[error("{}: {message}", path.display())]
    Read { path: PathBuf, message: String },
    #[error("clip '{0}' has no frames: nothing to export")]
    EmptyClip(String),
    #[error(transparent)]
    Core(#[from] fingerwalk_core::Error),
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

use std::path::PathBuf;

/// Errors reading or writing SoccerNet-GSR files. Every variant names the file; JSON errors name
/// the JSON path (`annotations[12].attributes.role`).
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    #[error("{file}: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: invalid JSON at {path}: {message}")]
    Json {
        file: PathBuf,
        path: String,
        message: String,
    },
    #[error("{file}: at {path}: {reason}")]
    Invalid {
        file: PathBuf,
        path: String,
        reason: String,
    },
    #[error("{dir}: {reason}")]
    Layout { dir: PathBuf, reason: String },
}

impl DatasetError {
    pub(crate) fn io(file: impl Into<PathBuf>, source: std::io::Error) -> Self {
        DatasetError::Io {
            file: file.into(),
            source,
        }
    }

    pub(crate) fn invalid(
        file: impl Into<PathBuf>,
        path: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        DatasetError::Invalid {
            file: file.into(),
            path: path.into(),
            reason: reason.into(),
        }
    }
}

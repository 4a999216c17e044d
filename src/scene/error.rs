//! Why a scene file cannot be used: one line naming the file, the key, the value and the range.

use std::fmt;

/// A scene file that cannot be used, with the file and the key that say why.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneError {
    /// The file could not be read.
    Io { file: String, message: String },
    /// TOML syntax, a wrong type, an unknown or a missing key.
    Parse {
        file: String,
        line: usize,
        key: Option<String>,
        message: String,
    },
    /// A value outside its allowed range.
    Invalid {
        file: String,
        key: String,
        value: String,
        allowed: String,
    },
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SceneError::Io { file, message } => write!(f, "{file}: cannot read scene: {message}"),
            SceneError::Parse {
                file,
                line,
                key: Some(key),
                message,
            } => {
                write!(f, "{file}:{line}: key `{key}`: {message}")
            }
            SceneError::Parse {
                file,
                line,
                key: None,
                message,
            } => write!(f, "{file}:{line}: {message}"),
            SceneError::Invalid {
                file,
                key,
                value,
                allowed,
            } => {
                write!(f, "{file}: key `{key}` = {value}: allowed {allowed}")
            }
        }
    }
}

impl std::error::Error for SceneError {}

//! Why a scene file cannot be used: one line naming the file, the key, the value and the range.

use std::fmt;

/// A scene file that cannot be used, with the file and the key that say why.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneError {
    /// The file could not be read.
    Io {
        /// The path that was given.
        file: String,
        /// The underlying I/O error, as text.
        message: String,
    },
    /// TOML syntax, a wrong type, an unknown or a missing key.
    Parse {
        /// The scene file (its path, or the embedded scene's name).
        file: String,
        /// 1-based line of the error.
        line: usize,
        /// The key written on that line, when it reads `key = value`.
        key: Option<String>,
        /// The parser's message, on one line.
        message: String,
    },
    /// A value outside its allowed range.
    Invalid {
        /// The scene file (its path, or the embedded scene's name).
        file: String,
        /// The offending key or table, dotted from the top (e.g. `particles.spacing_m`).
        key: String,
        /// The offending value, as text.
        value: String,
        /// The allowed values or range.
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

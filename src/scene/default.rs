//! The embedded default scene: warm humid air in front of a cold vertical mirror.

/// The default scene's text (`scenes/mirror.toml`), embedded in the binary.
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/mirror.toml");
/// The name the default scene is reported under.
pub const DEFAULT_SCENE_NAME: &str = "<default scene: scenes/mirror.toml>";

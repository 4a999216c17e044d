//! Guards on scene values against typos and impossible physics.

/// Highest temperature any scene may state, °C (Magnus' fit and the air properties stop being
/// meaningful well before; this only guards against typos such as 2500).
pub const MAX_SCENE_TEMPERATURE_C: f64 = 200.0;
/// Absolute zero, °C.
pub const ABSOLUTE_ZERO_C: f64 = -273.15;
/// Largest initial speed a scene may give, m/s (weakly compressible SPH needs `|v| ≪ c`; this only
/// guards against typos).
pub const MAX_SPEED_M_PER_S: f64 = 1000.0;
/// Largest particle count a scene may build (memory guard).
pub const MAX_PARTICLES: usize = 20_000_000;

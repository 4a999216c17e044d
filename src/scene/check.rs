//! Range checks whose errors name the file, the key, the value and what is allowed.

use std::fmt;

use super::SceneError;
use super::limits::{ABSOLUTE_ZERO_C, MAX_SCENE_TEMPERATURE_C};
use crate::physics::convection::ConvectionModel;

pub(super) struct Checker<'a> {
    pub(super) file: &'a str,
}

impl Checker<'_> {
    pub(super) fn invalid(
        &self,
        key: &str,
        value: impl fmt::Display,
        allowed: impl fmt::Display,
    ) -> SceneError {
        SceneError::Invalid {
            file: self.file.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    /// `lo < v < hi` (open) or `lo <= v <= hi` per flags; always finite.
    pub(super) fn range(
        &self,
        key: &str,
        v: f64,
        lo: f64,
        lo_open: bool,
        hi: f64,
        hi_open: bool,
    ) -> Result<f64, SceneError> {
        let ok_lo = if lo_open { v > lo } else { v >= lo };
        let ok_hi = if hi_open { v < hi } else { v <= hi };
        if v.is_finite() && ok_lo && ok_hi {
            Ok(v)
        } else {
            let l = if lo_open { "(" } else { "[" };
            let r = if hi_open { ")" } else { "]" };
            let show = |x: f64| {
                if x >= f64::MAX {
                    "∞".to_string()
                } else {
                    x.to_string()
                }
            };
            Err(self.invalid(key, v, format!("{l}{}, {}{r}", show(lo), show(hi))))
        }
    }

    pub(super) fn positive(&self, key: &str, v: f64) -> Result<f64, SceneError> {
        self.range(key, v, 0.0, true, f64::MAX, true)
    }

    pub(super) fn count(&self, key: &str, v: i64, lo: i64, hi: i64) -> Result<usize, SceneError> {
        if v < lo || v > hi {
            Err(self.invalid(key, v, format!("integers in [{lo}, {hi}]")))
        } else {
            Ok(v as usize)
        }
    }

    pub(super) fn vector(&self, key: &str, v: &[f64], dim: usize) -> Result<Vec<f64>, SceneError> {
        if v.len() != dim {
            return Err(self.invalid(
                key,
                format!("{v:?}"),
                format!("a list of {dim} numbers (the scene's dimension)"),
            ));
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(self.invalid(key, x, "finite numbers"));
        }
        Ok(v.to_vec())
    }

    pub(super) fn boxed(
        &self,
        prefix: &str,
        min: &[f64],
        max: &[f64],
        dim: usize,
    ) -> Result<(Vec<f64>, Vec<f64>), SceneError> {
        let lo = self.vector(&format!("{prefix}.min_m"), min, dim)?;
        let hi = self.vector(&format!("{prefix}.max_m"), max, dim)?;
        for k in 0..dim {
            if hi[k] <= lo[k] {
                return Err(self.invalid(
                    &format!("{prefix}.max_m"),
                    format!("{hi:?}"),
                    format!("every component greater than min_m = {lo:?}"),
                ));
            }
        }
        Ok((lo, hi))
    }

    pub(super) fn temperature(
        &self,
        key: &str,
        t: f64,
        conv: &ConvectionModel,
    ) -> Result<f64, SceneError> {
        self.range(
            key,
            t,
            ABSOLUTE_ZERO_C,
            true,
            MAX_SCENE_TEMPERATURE_C,
            false,
        )?;
        match conv.check(t) {
            Ok(()) => Ok(t),
            Err(crate::physics::convection::Singularity::RestDensity { limit }) => Err(self.invalid(
                key,
                t,
                format!("above {limit} °C, the singularity of Eq. 1 (-1/convection.density_coefficient_per_c)"),
            )),
            Err(crate::physics::convection::Singularity::Buoyancy { limit }) => Err(self.invalid(
                key,
                t,
                format!("below {limit} °C, the singularity of Eq. 2 (convection.max_temperature_c)"),
            )),
        }
    }
}

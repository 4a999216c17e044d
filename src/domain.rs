//! The simulation box: its bounds and which axes are periodic.

use crate::particles::Vector;

/// An axis-aligned box `[min, max]`; each axis is open or periodic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain<const D: usize> {
    /// Lower corner of the box, m.
    pub min: Vector<D>,
    /// Upper corner of the box, m.
    pub max: Vector<D>,
    /// Per axis, whether it is periodic (wraps around) instead of open.
    pub periodic: [bool; D],
}

impl<const D: usize> Domain<D> {
    /// A box `[min, max]` with the given periodic axes.
    pub fn new(min: Vector<D>, max: Vector<D>, periodic: [bool; D]) -> Self {
        Domain { min, max, periodic }
    }

    /// A fully open box (no periodic axis).
    pub fn open(min: Vector<D>, max: Vector<D>) -> Self {
        Domain {
            min,
            max,
            periodic: [false; D],
        }
    }

    /// A fully periodic box.
    pub fn periodic(min: Vector<D>, max: Vector<D>) -> Self {
        Domain {
            min,
            max,
            periodic: [true; D],
        }
    }

    /// Edge lengths `max - min` of the box, m.
    pub fn extent(&self) -> Vector<D> {
        self.max - self.min
    }

    /// `a - b`, by the minimum image on periodic axes. Exact when `|a - b| < L/2` per axis, which the
    /// neighbour search guarantees by requiring `L ≥ 2 · support` on periodic axes.
    #[inline]
    pub fn displacement(&self, a: &Vector<D>, b: &Vector<D>) -> Vector<D> {
        let mut d = a - b;
        for k in 0..D {
            if self.periodic[k] {
                let l = self.max[k] - self.min[k];
                if d[k] > 0.5 * l {
                    d[k] -= l;
                } else if d[k] < -0.5 * l {
                    d[k] += l;
                }
            }
        }
        d
    }

    /// Maps a position back into the box along periodic axes (others are left alone).
    #[inline]
    pub fn wrap(&self, x: &mut Vector<D>) {
        for k in 0..D {
            if self.periodic[k] {
                let l = self.max[k] - self.min[k];
                let mut y = x[k] - self.min[k];
                y -= l * (y / l).floor();
                // `floor` can round `y` up to exactly `l`: fold that back to 0.
                if y >= l {
                    y = 0.0;
                }
                x[k] = self.min[k] + y;
            }
        }
    }
}

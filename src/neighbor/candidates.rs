//! The neighbour search's test of a run of candidates ([`UniformGrid::candidates`]): their
//! squared distances to the particle 16 at a time over the grid's planes of coordinates, the kept
//! ones appended in cell order. Where the build's target has AVX-512 the batch is tested and its
//! kept indices packed in AVX-512 registers; elsewhere a portable loop, which a test here holds
//! the AVX-512 form to on machines that have it. Both give the same list as testing the
//! candidates one at a time.

use super::grid::{LANES, UniformGrid};
use crate::particles::Vector;

impl<const D: usize> UniformGrid<D> {
    /// Appends to `out`, in cell order, the particles of `span` (of the cell order) closer to `x`
    /// than the support (`d² < s2`), `i` left out. The squared distances of [`LANES`] candidates
    /// are computed over the planes first, in vector registers, and the kept ones appended from a
    /// bit mask: the same list, in the same order, as testing the candidates one at a time, and
    /// the same `d²`, `(dx² + dy²) + dz²` as `norm_squared` sums it (no multiply fused with an
    /// add; nalgebra sums four or more components in another order, hence `D ≤ 3`).
    ///
    /// Where the build's target has AVX-512 the batch is tested and packed in its registers
    /// ([`candidates_avx512`]); elsewhere the portable loop below (on an AVX-512 machine the
    /// compiler built its mask lane by lane from the compares). On Part A's 100k scene, against
    /// the density pass of the same run, three runs of each build interleaved: the test in
    /// registers took the neighbour pass from 1.54–1.57 times the density pass to 1.18–1.31, the
    /// packing then from 1.27–1.35 to 0.80–0.86 (a busier stretch), and the two together, against
    /// the portable loop over 20 steps, from 1.38–1.51 to 0.81–0.85.
    #[inline]
    pub(super) fn candidates(
        &self,
        span: std::ops::Range<usize>,
        x: &Vector<D>,
        s2: f64,
        i: usize,
        out: &mut Vec<u32>,
    ) {
        const { assert!(D <= 3) };
        #[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
        // SAFETY: this build's target has AVX-512 (the `cfg` above).
        unsafe {
            candidates_avx512(self, span, x, s2, i, out)
        }
        #[cfg(not(all(target_arch = "x86_64", target_feature = "avx512f")))]
        self.candidates_portable(span, x, s2, i, out)
    }

    /// [`UniformGrid::candidates`] without AVX-512: what other targets build, and what the tests
    /// hold the AVX-512 form to on targets that have it (`tests` below).
    #[cfg_attr(
        all(target_arch = "x86_64", target_feature = "avx512f"),
        allow(dead_code)
    )]
    #[inline]
    fn candidates_portable(
        &self,
        span: std::ops::Range<usize>,
        x: &Vector<D>,
        s2: f64,
        i: usize,
        out: &mut Vec<u32>,
    ) {
        let mut k = span.start;
        while k < span.end {
            let mut d2 = [0.0f64; LANES];
            for axis in 0..D {
                let plane = &self.plane(axis)[k..k + LANES];
                let xa = x[axis];
                if axis == 0 {
                    for (d, &p) in d2.iter_mut().zip(plane) {
                        let e = xa - p;
                        *d = e * e;
                    }
                } else {
                    for (d, &p) in d2.iter_mut().zip(plane) {
                        let e = xa - p;
                        *d += e * e;
                    }
                }
            }
            let mut mask = 0u32;
            for (t, &d) in d2.iter().enumerate() {
                if d < s2 {
                    mask |= 1 << t;
                }
            }
            let take = (span.end - k).min(LANES);
            mask &= u32::MAX >> (32 - take);
            while mask != 0 {
                let j = self.sorted[k + mask.trailing_zeros() as usize];
                if j as usize != i {
                    out.push(j);
                }
                mask &= mask - 1;
            }
            k += LANES;
        }
    }
}

/// The mask of the planes' [`LANES`] = 16 candidates closer to `x` than the support, in AVX-512
/// registers: the portable loop's subtractions, products and sums in the same order, so the same
/// `d²` and the same mask, read from the compare's mask register.
#[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
#[target_feature(enable = "avx512f")]
#[inline]
fn within_avx512<const D: usize>(planes: &[&[f64]; D], x: &Vector<D>, s2: f64) -> u32 {
    use std::arch::x86_64::*;
    const { assert!(LANES == 16) };
    let (mut lo, mut hi) = (_mm512_setzero_pd(), _mm512_setzero_pd());
    for (axis, plane) in planes.iter().enumerate() {
        assert!(plane.len() >= LANES);
        let xa = _mm512_set1_pd(x[axis]);
        // SAFETY: `plane` holds at least 16 values (asserted), which the two loads of 8 read.
        let (p0, p1) = unsafe {
            (
                _mm512_loadu_pd(plane.as_ptr()),
                _mm512_loadu_pd(plane.as_ptr().add(8)),
            )
        };
        let (e0, e1) = (_mm512_sub_pd(xa, p0), _mm512_sub_pd(xa, p1));
        let (q0, q1) = (_mm512_mul_pd(e0, e0), _mm512_mul_pd(e1, e1));
        (lo, hi) = if axis == 0 {
            (q0, q1)
        } else {
            (_mm512_add_pd(lo, q0), _mm512_add_pd(hi, q1))
        };
    }
    let s = _mm512_set1_pd(s2);
    let m0 = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(lo, s);
    let m1 = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(hi, s);
    u32::from(m0) | (u32::from(m1) << 8)
}

/// [`UniformGrid::candidates`] with each batch's kept indices packed in a register (the compare's
/// mask, less `i`, compresses the batch's 16 indices to the front) and stored at once, 16 lanes
/// written past the row's end of which the kept ones are then counted in: the same indices in the
/// same order as appending them one at a time ([`UniformGrid::candidates_portable`], which the
/// tests below hold it to).
#[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
#[target_feature(enable = "avx512f")]
#[inline]
fn candidates_avx512<const D: usize>(
    grid: &UniformGrid<D>,
    span: std::ops::Range<usize>,
    x: &Vector<D>,
    s2: f64,
    i: usize,
    out: &mut Vec<u32>,
) {
    use std::arch::x86_64::*;
    const { assert!(LANES == 16) };
    let me = _mm512_set1_epi32(i as i32);
    let mut k = span.start;
    while k < span.end {
        let take = (span.end - k).min(LANES);
        let valid = (u32::MAX >> (32 - take)) as u16;
        let planes: [&[f64]; D] = std::array::from_fn(|axis| &grid.plane(axis)[k..k + LANES]);
        let near = within_avx512(&planes, x, s2) as u16 & valid;
        if near != 0 {
            // `sorted` runs 16 entries past the particles; lanes past the run are masked off.
            let batch = &grid.sorted[k..k + LANES];
            // SAFETY: `batch` holds 16 indices, which the load reads.
            let idx = unsafe { _mm512_loadu_epi32(batch.as_ptr().cast()) };
            let keep = _mm512_mask_cmpneq_epi32_mask(near, idx, me);
            let packed = _mm512_maskz_compress_epi32(keep, idx);
            out.reserve(LANES);
            let len = out.len();
            // SAFETY: `reserve` made room for 16 more entries past `len`; the first
            // `keep.count_ones()` of them are the kept indices, the rest are not counted in.
            unsafe {
                _mm512_storeu_si512(out.as_mut_ptr().add(len).cast(), packed);
                out.set_len(len + keep.count_ones() as usize);
            }
        }
        k += LANES;
    }
}

#[cfg(all(test, target_arch = "x86_64", target_feature = "avx512f"))]
mod tests {
    use super::*;
    use crate::domain::Domain;
    use crate::rng::SplitMix;

    /// Every particle's every run of candidates, through the AVX-512 form and the portable loop:
    /// the same indices in the same order. Returns how many lengths modulo 16 the runs had.
    fn agree<const D: usize>(positions: &[Vector<D>], domain: Domain<D>, support: f64) -> usize {
        let mut grid = UniformGrid::new(domain, support);
        grid.bin(positions);
        let s2 = support * support;
        let (mut fast, mut plain) = (Vec::new(), Vec::new());
        let mut lengths = std::collections::BTreeSet::new();
        for (i, x) in positions.iter().enumerate() {
            let mut xi = *x;
            domain.wrap(&mut xi);
            grid.runs(&grid.coords(&xi), &xi, |first, last, shift| {
                let span = grid.cell_start[first]..grid.cell_start[last + 1];
                lengths.insert(span.len() % LANES);
                fast.clear();
                plain.clear();
                grid.candidates(span.clone(), &(xi - shift), s2, i, &mut fast);
                grid.candidates_portable(span, &(xi - shift), s2, i, &mut plain);
                assert_eq!(fast, plain, "particle {i}");
            });
        }
        lengths.len()
    }

    /// The AVX-512 candidates are the portable loop's, in 1, 2 and 3 dimensions, periodic and
    /// open: over clustered points, whose cells hold from none to several batches (runs that end
    /// at every lane), two of them at one place (the particle and its twin in one batch), and
    /// over a lattice of the support's spacing (neighbours at exactly the support, left out).
    #[test]
    fn the_avx512_candidates_are_the_portable_loops() {
        let mut rng = SplitMix(7);
        let h = 0.1;
        let mut points: Vec<Vector<3>> = (0..3000)
            .map(|_| {
                let c = (rng.uniform() * 4.0).floor() * 0.25;
                Vector::<3>::new(
                    c + 0.2 * rng.uniform(),
                    rng.uniform(),
                    rng.uniform().powi(3),
                )
            })
            .collect();
        points[1] = points[0];
        let (lo, hi) = (Vector::<3>::zeros(), Vector::<3>::new(1.0, 1.0, 1.0));
        assert_eq!(agree(&points, Domain::periodic(lo, hi), h), LANES);
        assert_eq!(agree(&points, Domain::open(lo, hi), h), LANES);
        let lattice: Vec<Vector<3>> = (0..1000)
            .map(|k| {
                Vector::<3>::new((k % 10) as f64, ((k / 10) % 10) as f64, (k / 100) as f64) * h
            })
            .collect();
        agree(&lattice, Domain::periodic(lo, hi), h);
        let line: Vec<Vector<1>> = (0..500)
            .map(|_| Vector::<1>::new(rng.uniform().powi(2)))
            .collect();
        agree(
            &line,
            Domain::open(Vector::<1>::zeros(), Vector::<1>::new(1.0)),
            0.01,
        );
        let plane: Vec<Vector<2>> = (0..2000)
            .map(|_| Vector::<2>::new(rng.uniform(), rng.uniform().powi(2)))
            .collect();
        let (lo, hi) = (Vector::<2>::zeros(), Vector::<2>::new(1.0, 1.0));
        agree(&plane, Domain::new(lo, hi, [true, false]), 0.05);
    }
}

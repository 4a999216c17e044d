//! The pair sums' batches (`physics::Neighborhood::for_each_with`, `Kernel::w_each`,
//! `Kernel::dw_dr_each`, `physics::PairKernel`) against one pair at a time, bit for bit: every
//! pass sums what they hand it, so any difference would move every committed result.

use dewsph::domain::Domain;
use dewsph::kernel::{Kernel, KernelKind};
use dewsph::neighbor::NeighborList;
use dewsph::particles::Vector;
use dewsph::physics::brookshaw::pair_weight;
use dewsph::physics::{BATCH, Neighborhood};
use dewsph::rng::SplitMix;

/// Distances over the whole support and past it: zero, the kernels' break points, exactly the
/// support, and random ones.
fn distances(h: f64, rng: &mut SplitMix) -> Vec<f64> {
    let mut r = vec![
        0.0,
        0.5 * h,
        h,
        1.5 * h,
        2.0 * h,
        2.0 * h * (1.0 - 1e-16),
        2.5 * h,
    ];
    r.extend((0..400).map(|_| 2.2 * h * rng.uniform()));
    r
}

fn batch_forms_agree<const D: usize>() {
    let mut rng = SplitMix(7);
    for kind in KernelKind::ALL {
        for h in [0.013, 0.7] {
            let kernel = Kernel::<D>::new(kind, h);
            let r = distances(h, &mut rng);
            let mut w = vec![f64::NAN; r.len()];
            let mut dw = vec![f64::NAN; r.len()];
            kernel.w_each(&r, &mut w);
            kernel.dw_dr_each(&r, &mut dw);
            for (k, &r) in r.iter().enumerate() {
                // W of the viscosity kernel is infinite at 0 in 2D and 3D: compare the bits.
                assert_eq!(
                    w[k].to_bits(),
                    kernel.w(r).to_bits(),
                    "{kind:?} {D}D h {h}: W({r})"
                );
                assert_eq!(
                    dw[k].to_bits(),
                    kernel.dw_dr(r).to_bits(),
                    "{kind:?} {D}D h {h}: W'({r})"
                );
            }
        }
    }
}

#[test]
fn the_kernels_batch_forms_are_the_kernel_one_distance_at_a_time() {
    batch_forms_agree::<1>();
    batch_forms_agree::<2>();
    batch_forms_agree::<3>();
}

/// Random points in a box periodic along x, and rows of every length around the batch's (none,
/// one, a batch less one, a batch, one more, two and more, and the long rows of 3D), each of
/// random other particles: a row need not hold true neighbours for the walk to hand them over.
/// The first rows' neighbours are drawn from all `n` particles, so their block is kept in 32 bits;
/// the rows from particle 5000 on draw from within 1000 of themselves, a 16-bit block whose
/// smallest index is not 0. Particle 1 sits on particle 0, and each is in the other's row: a pair
/// at distance 0.
fn rows<const D: usize>(
    rng: &mut SplitMix,
    n: usize,
) -> (Vec<Vector<D>>, Domain<D>, Vec<usize>, NeighborList) {
    let extent = [0.1, 0.08, 0.06];
    let mut periodic = [false; D];
    periodic[0] = true;
    let domain = Domain::new(Vector::zeros(), Vector::from_fn(|k, _| extent[k]), periodic);
    let mut x: Vec<Vector<D>> = (0..n)
        .map(|_| Vector::from_fn(|k, _| extent[k] * rng.uniform()))
        .collect();
    x[1] = x[0];
    let lengths = [
        0,
        1,
        BATCH - 1,
        BATCH,
        BATCH + 1,
        2 * BATCH,
        2 * BATCH + 3,
        80,
        130,
    ];
    let listed: Vec<usize> = (0..200).chain(5000..5200).collect();
    let mut offsets = vec![0];
    let mut indices = Vec::new();
    for i in 0..n {
        if listed.contains(&i) {
            let (lo, hi) = if i < 5000 {
                (0, n)
            } else {
                (i - 1000, i + 1000)
            };
            for m in 0..lengths[(i + 1) % lengths.len()] {
                let j = match (i, m) {
                    (0, 0) => 1,
                    (1, 0) => 0,
                    _ => loop {
                        let j = lo + (rng.next_u64() % (hi - lo) as u64) as usize;
                        if j != i {
                            break j;
                        }
                    },
                };
                indices.push(j as u32);
            }
        }
        offsets.push(indices.len());
    }
    (
        x,
        domain,
        listed,
        NeighborList::from_rows(offsets, &indices),
    )
}

fn walk_agrees<const D: usize>() {
    let mut rng = SplitMix(11);
    let (x, domain, listed, list) = rows::<D>(&mut rng, 70_000);
    let (narrow, blocks) = list.narrow_blocks();
    assert!(
        narrow > 0 && narrow < blocks,
        "{narrow} of {blocks} blocks narrow: both forms wanted"
    );
    for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
        // A support of about a third of the box: some pairs within it, some beyond, some across
        // the periodic face.
        let kernel = Kernel::<D>::new(kind, 0.012);
        let nb = Neighborhood {
            position: &x,
            neighbors: &list,
            kernel: &kernel,
            domain: &domain,
        };
        for &i in &listed {
            let expected: Vec<u32> = list.of(i).collect();
            let (mut seen, mut seen_w, mut plain) = (Vec::new(), Vec::new(), Vec::new());
            nb.for_each_kernel(i, |j, r_ij, r, k| seen.push((j, r_ij, r, k)));
            nb.for_each_w(i, |j, r_ij, r, w| seen_w.push((j, r_ij, r, w)));
            nb.for_each(i, |j, r_ij, r| plain.push((j, r_ij, r)));
            assert_eq!(
                seen.len(),
                expected.len(),
                "{D}D row {i}: pairs handed over"
            );
            assert_eq!(
                seen_w.len(),
                expected.len(),
                "{D}D row {i}: pairs handed over with W"
            );
            assert_eq!(
                plain.len(),
                expected.len(),
                "{D}D row {i}: pairs handed over plainly"
            );
            for (m, &j) in expected.iter().enumerate() {
                let j = j as usize;
                let at = format!("{kind:?} {D}D row {i}, pair {m}");
                let r_ij = domain.displacement(&x[i], &x[j]);
                let r = r_ij.norm();
                if i < 2 && m == 0 {
                    assert_eq!(r, 0.0, "{at}: the coincident pair");
                }
                let (sj, s_rij, sr, k) = seen[m];
                assert_eq!(sj, j, "{at}: the neighbour in list order");
                assert_eq!(
                    (s_rij, sr.to_bits()),
                    (r_ij, r.to_bits()),
                    "{at}: r_ij and r"
                );
                assert_eq!(plain[m], (j, r_ij, r), "{at}: the plain walk");
                let weight = pair_weight(&kernel, r);
                assert_eq!(k.weight.to_bits(), weight.to_bits(), "{at}: F");
                let (g, expected_g) = (r_ij * k.grad, kernel.gradient(&r_ij, r));
                for a in 0..D {
                    assert_eq!(g[a].to_bits(), expected_g[a].to_bits(), "{at}: ∇W");
                }
                let (wj, w_rij, w_r, w) = seen_w[m];
                assert_eq!(
                    (wj, w_rij, w_r.to_bits()),
                    (j, r_ij, r.to_bits()),
                    "{at}: with W"
                );
                assert_eq!(w.to_bits(), kernel.w(r).to_bits(), "{at}: W");
            }
        }
    }
}

#[test]
fn a_walk_in_batches_hands_each_pair_its_own_distance_kernel_and_weight() {
    walk_agrees::<2>();
    walk_agrees::<3>();
}

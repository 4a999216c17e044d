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

/// Random points in a box periodic along x, and rows of every length around the batch's
/// (none, one, a batch less one, one, one more, two and more, and the long rows of 3D), each of
/// random other particles: a row need not hold true neighbours for the walk to hand them over.
fn rows(rng: &mut SplitMix, n: usize) -> (Vec<Vector<3>>, Domain<3>, NeighborList) {
    let domain = Domain::new(
        Vector::zeros(),
        Vector::from([0.1, 0.08, 0.06]),
        [true, false, false],
    );
    let x: Vec<Vector<3>> = (0..n)
        .map(|_| {
            Vector::from([
                0.1 * rng.uniform(),
                0.08 * rng.uniform(),
                0.06 * rng.uniform(),
            ])
        })
        .collect();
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
    let mut offsets = vec![0];
    let mut indices = Vec::new();
    for i in 0..n {
        for _ in 0..lengths[i % lengths.len()] {
            let j = loop {
                let j = (rng.next_u64() % n as u64) as u32;
                if j as usize != i {
                    break j;
                }
            };
            indices.push(j);
        }
        offsets.push(indices.len());
    }
    (x, domain, NeighborList::from_rows(offsets, &indices))
}

#[test]
fn a_walk_in_batches_hands_each_pair_its_own_distance_kernel_and_weight() {
    let mut rng = SplitMix(11);
    let (x, domain, list) = rows(&mut rng, 300);
    for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
        // A support of about a third of the box: some pairs within it, some beyond, some across
        // the periodic face.
        let kernel = Kernel::<3>::new(kind, 0.012);
        let nb = Neighborhood {
            position: &x,
            neighbors: &list,
            kernel: &kernel,
            domain: &domain,
        };
        for i in 0..x.len() {
            let expected: Vec<u32> = list.of(i).collect();
            let (mut seen, mut seen_w) = (Vec::new(), Vec::new());
            nb.for_each_kernel(i, |j, r_ij, r, k| seen.push((j, r_ij, r, k)));
            nb.for_each_w(i, |j, _, _, w| seen_w.push((j, w)));
            let mut plain = Vec::new();
            nb.for_each(i, |j, r_ij, r| plain.push((j, r_ij, r)));
            assert_eq!(seen.len(), expected.len(), "row {i}: pairs handed over");
            assert_eq!(
                seen_w.len(),
                expected.len(),
                "row {i}: pairs handed over with W"
            );
            assert_eq!(
                plain.len(),
                expected.len(),
                "row {i}: pairs handed over plainly"
            );
            for (m, &j) in expected.iter().enumerate() {
                let j = j as usize;
                let r_ij = domain.displacement(&x[i], &x[j]);
                let r = r_ij.norm();
                let (sj, s_rij, sr, k) = seen[m];
                assert_eq!(sj, j, "row {i}, pair {m}: the neighbour in list order");
                assert_eq!(
                    (s_rij, sr.to_bits()),
                    (r_ij, r.to_bits()),
                    "row {i}, pair {m}"
                );
                assert_eq!(plain[m], (j, r_ij, r), "row {i}, pair {m}: the plain walk");
                assert_eq!(
                    k.w.to_bits(),
                    pair_weight(&kernel, r).to_bits(),
                    "row {i}, pair {m}: F"
                );
                let g = r_ij * k.grad;
                let expected_g = kernel.gradient(&r_ij, r);
                for a in 0..3 {
                    assert_eq!(
                        g[a].to_bits(),
                        expected_g[a].to_bits(),
                        "row {i}, pair {m}: ∇W"
                    );
                }
                assert_eq!(seen_w[m].0, j, "row {i}, pair {m}: the neighbour, with W");
                assert_eq!(
                    seen_w[m].1.to_bits(),
                    kernel.w(r).to_bits(),
                    "row {i}, pair {m}: W"
                );
            }
        }
    }
}

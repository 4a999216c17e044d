//! The uniform grid against the brute-force oracle: random clouds, points exactly on cell faces, all
//! points in one cell, one point and none, with open and periodic boundaries, in 1D, 2D and 3D.

use dewsph::domain::Domain;
use dewsph::neighbor::{NeighborList, UniformGrid, brute_force};
use dewsph::particles::Vector;
use dewsph::rng::SplitMix;
use proptest::prelude::*;

fn sorted_rows(list: &NeighborList) -> Vec<Vec<u32>> {
    (0..list.particles())
        .map(|i| {
            let mut row: Vec<u32> = list.of(i).collect();
            row.sort_unstable();
            row
        })
        .collect()
}

fn agree<const D: usize>(
    points: &[Vector<D>],
    domain: Domain<D>,
    support: f64,
) -> Result<(), TestCaseError> {
    let slow = brute_force(points, &domain, support);
    let b = sorted_rows(&slow);
    // The search's grid (`new`, one cell per support) and finer ones: each visits only the cells
    // that come within the support, so each must still find every neighbour.
    for split in [None, Some(2), Some(3)] {
        let mut grid = match split {
            None => UniformGrid::new(domain, support),
            Some(split) => UniformGrid::with_split(domain, support, split),
        };
        grid.bin(points);
        let fast = grid.neighbors(points);
        prop_assert_eq!(fast.particles(), points.len());
        let a = sorted_rows(&fast);
        for i in 0..points.len() {
            prop_assert_eq!(
                &a[i],
                &b[i],
                "particle {} at {:?}, split {:?}: grid vs brute force",
                i,
                points[i],
                split
            );
            // No duplicates: the grid must visit each cell once even on short periodic axes.
            let mut dedup: Vec<u32> = fast.of(i).collect();
            dedup.sort_unstable();
            dedup.dedup();
            prop_assert_eq!(dedup.len(), fast.of(i).len());
        }
    }
    Ok(())
}

fn cloud<const D: usize>(coords: &[f64], lo: f64, hi: f64) -> Vec<Vector<D>> {
    coords
        .chunks_exact(D)
        .map(|c| Vector::<D>::from_fn(|k, _| lo + (hi - lo) * c[k]))
        .collect()
}

/// Points snapped to multiples of the cell width: exactly on cell faces and corners.
fn on_faces<const D: usize>(coords: &[f64], cells: usize, width: f64) -> Vec<Vector<D>> {
    coords
        .chunks_exact(D)
        .map(|c| Vector::<D>::from_fn(|k, _| (c[k] * cells as f64).floor() * width))
        .collect()
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 64,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("regressions"),
        )),
        ..ProptestConfig::default()
    }
}

macro_rules! dimension_suite {
    ($name:ident, $d:literal) => {
        mod $name {
            use super::*;
            proptest! {
                #![proptest_config(config())]

                #[test]
                fn random_clouds_open(coords in prop::collection::vec(0.0f64..1.0, 0..(300 * $d)), support in 0.05f64..0.6) {
                    let pts = cloud::<$d>(&coords, 0.0, 1.0);
                    agree(&pts, Domain::open(Vector::<$d>::zeros(), Vector::<$d>::repeat(1.0)), support)?;
                }

                #[test]
                fn random_clouds_periodic(coords in prop::collection::vec(0.0f64..1.0, 0..(300 * $d)), support in 0.05f64..0.5) {
                    let pts = cloud::<$d>(&coords, 0.0, 1.0);
                    agree(&pts, Domain::periodic(Vector::<$d>::zeros(), Vector::<$d>::repeat(1.0)), support)?;
                }

                #[test]
                fn points_outside_an_open_box(coords in prop::collection::vec(0.0f64..1.0, 0..(200 * $d)), support in 0.05f64..0.6) {
                    // Open axes clamp outside points to the border cells; the search must stay exact.
                    let pts = cloud::<$d>(&coords, -1.0, 2.0);
                    agree(&pts, Domain::open(Vector::<$d>::zeros(), Vector::<$d>::repeat(1.0)), support)?;
                }

                #[test]
                fn points_on_cell_faces(coords in prop::collection::vec(0.0f64..1.0, 0..(200 * $d)), cells in 1usize..6) {
                    let width = 1.0 / cells as f64;
                    let pts = on_faces::<$d>(&coords, cells, width);
                    // Support equal to the cell width: neighbours at exactly one width are excluded.
                    agree(&pts, Domain::open(Vector::<$d>::zeros(), Vector::<$d>::repeat(1.0)), width)?;
                    if cells >= 2 {
                        agree(&pts, Domain::periodic(Vector::<$d>::zeros(), Vector::<$d>::repeat(1.0)), 0.5 * width.max(0.5))?;
                    }
                }

                #[test]
                fn all_points_in_one_cell(coords in prop::collection::vec(0.0f64..1.0, 0..(100 * $d))) {
                    let pts = cloud::<$d>(&coords, 0.3, 0.35);
                    agree(&pts, Domain::open(Vector::<$d>::zeros(), Vector::<$d>::repeat(1.0)), 0.2)?;
                }
            }

            #[test]
            fn one_point_and_none() {
                let dom = Domain::open(Vector::<$d>::zeros(), Vector::<$d>::repeat(1.0));
                let mut grid = UniformGrid::new(dom, 0.1);
                grid.bin(&[]);
                assert_eq!(grid.neighbors(&[]).particles(), 0);
                let one = [Vector::<$d>::repeat(0.5)];
                grid.bin(&one);
                let list = grid.neighbors(&one);
                assert_eq!(list.particles(), 1);
                assert_eq!(list.of(0).len(), 0);
            }
        }
    };
}

dimension_suite!(d1, 1);
dimension_suite!(d2, 2);
dimension_suite!(d3, 3);

#[test]
fn cell_order_is_a_permutation_that_groups_cells() {
    let dom = Domain::open(Vector::<2>::zeros(), Vector::<2>::repeat(1.0));
    let pts: Vec<Vector<2>> = (0..500)
        .map(|i| {
            Vector::<2>::new(
                ((i * 37) % 100) as f64 / 100.0,
                ((i * 61) % 97) as f64 / 97.0,
            )
        })
        .collect();
    let mut grid = UniformGrid::new(dom, 0.1);
    grid.bin(&pts);
    let mut order = grid.cell_order();
    let w = grid.cell_width();
    let cells_in_order: Vec<(usize, usize)> = order
        .iter()
        .map(|&i| ((pts[i][1] / w[1]) as usize, (pts[i][0] / w[0]) as usize))
        .collect();
    assert!(
        cells_in_order.windows(2).all(|w| w[0] <= w[1]),
        "particles are not grouped by cell"
    );
    order.sort_unstable();
    assert_eq!(order, (0..500).collect::<Vec<_>>());
}

/// The order of a row, which every pair sum follows: in an open box the sweep visits the cells in
/// their linear order (rows along the last axis outermost, cells along the first innermost) and a
/// cell's particles by index, so a row is its neighbours sorted by (cell, index). Skipping the
/// cells that cannot hold a neighbour must keep that order, at every split.
#[test]
fn a_row_lists_its_neighbours_by_cell_then_index() {
    let mut rng = SplitMix(0x2545_F491_4F6C_DD1D);
    let points: Vec<Vector<3>> = (0..3000)
        .map(|_| Vector::<3>::new(rng.uniform(), rng.uniform(), 0.5 * rng.uniform()))
        .collect();
    let domain = Domain::open(Vector::<3>::zeros(), Vector::<3>::new(1.0, 1.0, 0.5));
    let support = 0.09;
    let oracle = brute_force(&points, &domain, support);
    for split in [1, 2, 3] {
        let mut grid = UniformGrid::with_split(domain, support, split);
        grid.bin(&points);
        let list = grid.neighbors(&points);
        let (cells, width) = (grid.cells(), grid.cell_width());
        let cell = |x: &Vector<3>| {
            let mut idx = 0;
            for k in (0..3).rev() {
                let c = ((x[k] / width[k]).floor()).clamp(0.0, cells[k] as f64 - 1.0) as usize;
                idx = idx * cells[k] + c;
            }
            idx
        };
        for i in 0..points.len() {
            let mut want: Vec<u32> = oracle.of(i).collect();
            want.sort_by_key(|&j| (cell(&points[j as usize]), j));
            let got: Vec<u32> = list.of(i).collect();
            assert_eq!(got, want, "row {i} at split {split}");
        }
    }
}

/// A cloud of several blocks of the list ([`dewsph::neighbor::BLOCK`] particles each, the last one
/// partial): the grid's blocked rows against the oracle's single array, row by row, and the
/// blocked list the same as one made from its rows laid end to end.
#[test]
fn a_list_of_several_blocks_agrees_with_the_oracle_row_by_row() {
    use dewsph::neighbor::BLOCK;
    let n = 2 * BLOCK + 777;
    let mut rng = SplitMix(0x9E37_79B9_7F4A_7C15);
    let mut next = || rng.uniform();
    let points: Vec<Vector<2>> = (0..n).map(|_| Vector::<2>::new(next(), next())).collect();
    let domain = Domain::new(
        Vector::<2>::zeros(),
        Vector::<2>::new(1.0, 1.0),
        [true, false],
    );
    let fast = UniformGrid::list(domain, 0.03, &points);
    let slow = brute_force(&points, &domain, 0.03);
    assert_eq!(sorted_rows(&fast), sorted_rows(&slow));
    assert_eq!(fast.pairs(), slow.pairs());
    assert!(
        fast.pairs() > 10 * n,
        "a cloud dense enough to have neighbours"
    );
    let rebuilt = NeighborList::from_rows(fast.offsets.clone(), &fast.indices());
    assert_eq!(rebuilt, fast);
    for i in [0, BLOCK - 1, BLOCK, 2 * BLOCK, n - 1] {
        assert!(rebuilt.of(i).eq(fast.of(i)));
    }
}

/// Blocks keep their rows in 16 bits, less their smallest index, where the indices span fewer
/// than 65,536 particles, and whole where they do not: four blocks, the second with one index
/// 100,000 above the rest, the third spanning exactly 65,535 and the fourth 65,536, read back
/// every row as given, in order, from two narrow blocks and two wide ones.
#[test]
fn rows_whose_indices_span_more_than_sixteen_bits_are_kept_whole() {
    use dewsph::neighbor::BLOCK;
    let n = 4 * BLOCK;
    let mut rows: Vec<Vec<u32>> = (0..n)
        .map(|i| vec![(i + 5) as u32, (i + 1) as u32])
        .collect();
    // Each block's smallest index is its first particle's + 1.
    let lo = |k: usize| (k * BLOCK + 1) as u32;
    rows[BLOCK + 3].push(lo(1) + 100_000);
    rows[2 * BLOCK + 7].push(lo(2) + 65_535);
    rows[3 * BLOCK + 7].push(lo(3) + 65_536);
    let mut offsets = vec![0];
    for r in &rows {
        offsets.push(offsets.last().unwrap() + r.len());
    }
    let list = NeighborList::from_rows(offsets, &rows.concat());
    assert_eq!(list.narrow_blocks(), (2, 4));
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(list.of(i).collect::<Vec<_>>(), *row, "row {i}");
    }
}

/// A list refilled in place ([`UniformGrid::neighbors_into`], what a run does every step) is the
/// list a fresh search makes, whatever it held before: 70,000 random points unordered (their
/// blocks' indices span more than 16 bits: wide), then in cell order (narrow), then a cloud of
/// fewer blocks, then unordered again (narrow to wide), then the first 68,000 of the
/// unordered points (wide to wide).
#[test]
fn a_list_refilled_in_place_is_the_fresh_list() {
    let mut rng = SplitMix(0x9E37_79B9_7F4A_7C15);
    let mut next = || rng.uniform();
    let domain = Domain::new(
        Vector::<2>::zeros(),
        Vector::<2>::new(1.0, 1.0),
        [true, false],
    );
    let support = 0.006;
    let unordered: Vec<Vector<2>> = (0..70_000)
        .map(|_| Vector::<2>::new(next(), next()))
        .collect();
    let mut grid = UniformGrid::new(domain, support);
    grid.bin(&unordered);
    let ordered: Vec<Vector<2>> = grid.cell_order().iter().map(|&i| unordered[i]).collect();
    let small: Vec<Vector<2>> = ordered[..5_000].to_vec();
    let mut list = NeighborList::default();
    let mut forms = Vec::new();
    for points in [
        &unordered,
        &ordered,
        &small,
        &unordered,
        &unordered[..68_000],
    ] {
        grid.bin(points);
        grid.neighbors_into(points, &mut list);
        let fresh = UniformGrid::list(domain, support, points);
        assert!(
            list == fresh,
            "{} points: the refilled list differs",
            points.len()
        );
        forms.push(list.narrow_blocks());
    }
    assert_eq!(forms[0].1, 35);
    assert!(forms[0].0 < forms[0].1, "unordered: {:?}", forms[0]);
    assert_eq!(forms[1], (35, 35));
    assert_eq!(forms[2], (3, 3));
    assert_eq!(forms[3], forms[0]);
    // Wide blocks refilled as wide ones, with fewer rows than they held.
    assert_eq!(forms[4].1, 34);
    assert!(forms[4].0 < forms[4].1, "unordered again: {:?}", forms[4]);
}

/// The pair sums' walk ([`dewsph::physics::Neighborhood::for_each`]) visits each particle's
/// row as the list holds it, in order, where the rows are narrow and their blocks' smallest index
/// is not 0: a cloud of three blocks in cell order, every row against the oracle's, at a support
/// that gives about 14 neighbours and at one that gives more than the walk's 128-entry buffer
/// holds (its rows widened on the heap).
#[test]
fn the_gather_visits_each_narrow_row_in_order() {
    use dewsph::kernel::{Kernel, KernelKind};
    use dewsph::neighbor::BLOCK;
    use dewsph::physics::Neighborhood;
    let n = 2 * BLOCK + 777;
    let mut rng = SplitMix(0x2545_F491_4F6C_DD1D);
    let mut next = || rng.uniform();
    let cloud: Vec<Vector<2>> = (0..n).map(|_| Vector::<2>::new(next(), next())).collect();
    let domain = Domain::new(
        Vector::<2>::zeros(),
        Vector::<2>::new(1.0, 1.0),
        [false, false],
    );
    for support in [0.03, 0.12] {
        let mut grid = UniformGrid::new(domain, support);
        grid.bin(&cloud);
        let points: Vec<Vector<2>> = grid.cell_order().iter().map(|&i| cloud[i]).collect();
        let list = UniformGrid::list(domain, support, &points);
        assert_eq!(list.narrow_blocks(), (3, 3));
        // The last block's smallest index, its rows' base, is far from 0.
        let base = (2 * BLOCK..n).flat_map(|i| list.of(i)).min().unwrap();
        assert!(base as usize > BLOCK, "base {base}");
        let kernel = Kernel::<2>::new(KernelKind::CubicSpline, support / 2.0);
        let nb = Neighborhood {
            position: &points,
            neighbors: &list,
            kernel: &kernel,
            domain: &domain,
        };
        let oracle = sorted_rows(&brute_force(&points, &domain, support));
        let mut longest = 0;
        for i in 0..n {
            let mut seen = Vec::new();
            nb.for_each(i, |j, _, _| seen.push(j as u32));
            assert_eq!(seen, list.of(i).collect::<Vec<_>>(), "row {i}");
            seen.sort_unstable();
            assert_eq!(seen, oracle[i], "row {i} against the oracle");
            longest = longest.max(seen.len());
        }
        assert!(
            (support > 0.1) == (longest > 128),
            "support {support}: longest row {longest}"
        );
    }
}

//! The kd-tree and cell-grid searches against an independent `O(N^2)`
//! oracle and against each other, edge cases, errors, thread-count
//! determinism and the Verlet rebuild policy.

mod oracle;

use oracle::{Case, Oracle};
use proptest::prelude::*;
use sph_core::{Boundary, Domain, Vector};
use sph_neighbours::{
    BruteForce, CellGridSearch, KdTreeSearch, ListKind, NeighbourError, NeighbourList,
    NeighbourSearch, VerletLists,
};

/// Every list of `list` against the oracle, for one kind.
fn check_against_oracle<const D: usize>(
    case: &Case<D>,
    oracle: &Oracle<'_, D>,
    kind: ListKind,
    list: &NeighbourList,
) {
    assert_eq!(list.len(), case.positions.len());
    for i in 0..list.len() {
        let found: Vec<u32> = list.neighbours(i).collect();
        assert!(
            found.windows(2).all(|w| w[0] < w[1]),
            "row {i} not sorted or has duplicates"
        );
        assert!(!found.contains(&(i as u32)), "row {i} contains itself");
        oracle.check_row(i, kind, &found);
        // Separations: the list's minimum image against the oracle's shortest
        // image, to round-off.
        for (j, dx) in list.separations(i, &case.domain, &case.positions) {
            let expected = oracle.shortest_image(i, j);
            let err = (dx - expected).norm();
            assert!(
                err <= 1e-12 * case.scale(),
                "pair ({i}, {j}): {dx:?} vs {expected:?}"
            );
        }
    }
}

/// Every search against the oracle, and the fast searches against
/// [`BruteForce`] entry for entry: the trait asks for exactly its lists,
/// boundary pairs included, so that the choice of search changes no bit of a
/// run.
fn check_case<const D: usize>(case: &Case<D>) {
    let oracle = Oracle::new(case);
    for kind in [ListKind::Gather, ListKind::Symmetric] {
        let exact = BruteForce
            .build(kind, &case.domain, &case.positions, &case.radii)
            .unwrap();
        check_against_oracle(case, &oracle, kind, &exact);
        for search in [&KdTreeSearch as &dyn NeighbourSearch<D>, &CellGridSearch] {
            let list = search
                .build(kind, &case.domain, &case.positions, &case.radii)
                .unwrap();
            check_against_oracle(case, &oracle, kind, &list);
            assert_eq!(list, exact, "{kind:?} lists differ from brute force");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn kd_tree_matches_brute_force_in_1d(seed: u64, n in 1usize..300, clustered: bool, periodic: u8, spread in 1.0f64..100.0) {
        check_case(&Case::<1>::random(seed, n, clustered, periodic, spread));
    }

    #[test]
    fn kd_tree_matches_brute_force_in_2d(seed: u64, n in 1usize..300, clustered: bool, periodic: u8, spread in 1.0f64..100.0) {
        check_case(&Case::<2>::random(seed, n, clustered, periodic, spread));
    }

    #[test]
    fn kd_tree_matches_brute_force_in_3d(seed: u64, n in 1usize..300, clustered: bool, periodic: u8, spread in 1.0f64..100.0) {
        check_case(&Case::<3>::random(seed, n, clustered, periodic, spread));
    }
}

fn unit_box<const D: usize>(boundary: Boundary) -> Domain<D> {
    Domain::new(Vector::ZERO, Vector::splat(1.0), [boundary; D]).unwrap()
}

#[test]
fn a_single_particle_has_no_neighbours() {
    for boundary in [Boundary::Open, Boundary::Periodic] {
        let domain = unit_box::<3>(boundary);
        let list = KdTreeSearch
            .symmetric(&domain, &[Vector([0.5; 3])], &[0.4])
            .unwrap();
        assert_eq!(list.len(), 1);
        assert_eq!(list.count(0), 0);
    }
}

#[test]
fn coincident_particles_see_each_other() {
    let domain = unit_box::<2>(Boundary::Periodic);
    let mut positions = vec![Vector([0.25, 0.75]); 10];
    positions.push(Vector([0.9, 0.1]));
    let radii = vec![0.05; positions.len()];
    let case = Case {
        domain,
        positions,
        radii,
    };
    check_case(&case);
    let list = KdTreeSearch
        .gather(&case.domain, &case.positions, &case.radii)
        .unwrap();
    for i in 0..10 {
        assert_eq!(list.count(i), 9);
    }
    assert_eq!(list.count(10), 0);
}

#[test]
fn particles_on_a_periodic_face_find_neighbours_across_it() {
    let domain = Domain::new(
        Vector([-1.0, 0.0]),
        Vector([1.0, 1.0]),
        [Boundary::Periodic, Boundary::Open],
    )
    .unwrap();
    // On the lower face, on the upper face (the same place), just inside the
    // upper face, and outside the box (an unwrapped position).
    let positions = vec![
        Vector([-1.0, 0.5]),
        Vector([1.0, 0.5]),
        Vector([0.999, 0.5]),
        Vector([2.998, 0.5]),
        Vector([0.0, 0.5]),
    ];
    let radii = vec![0.01; 5];
    let case = Case {
        domain,
        positions,
        radii,
    };
    check_case(&case);
    let list = KdTreeSearch
        .gather(&case.domain, &case.positions, &case.radii)
        .unwrap();
    assert_eq!(list.neighbours(0).collect::<Vec<_>>(), [1, 2, 3]);
    let dx: Vec<_> = list.separations(0, &case.domain, &case.positions).collect();
    assert_eq!(dx[0].1, Vector([0.0, 0.0]));
    assert!((dx[1].1[0] - 0.001).abs() < 1e-12);
    assert!((dx[2].1[0] - 0.002).abs() < 1e-12);
    assert_eq!(list.count(4), 0);
    // Open axes do not wrap.
    let open = unit_box::<2>(Boundary::Open);
    let list = KdTreeSearch
        .gather(
            &open,
            &[Vector([0.0, 0.5]), Vector([0.999, 0.5])],
            &[0.01, 0.01],
        )
        .unwrap();
    assert_eq!(list.total(), 0);
}

#[test]
fn a_periodic_lattice_has_the_exact_neighbour_count() {
    // 10^3 lattice of spacing 0.1, radius 1.5 spacings: the 6 face and 12 edge
    // neighbours (distances 1 and sqrt 2), not the 8 corners (sqrt 3).
    let domain = unit_box::<3>(Boundary::Periodic);
    let mut positions = Vec::new();
    for a in 0..10 {
        for b in 0..10 {
            for c in 0..10 {
                positions.push(Vector([a, b, c].map(|k| 0.1 * k as f64)));
            }
        }
    }
    let radii = vec![0.15; positions.len()];
    let case = Case {
        domain,
        positions,
        radii,
    };
    for search in [&KdTreeSearch as &dyn NeighbourSearch<3>, &CellGridSearch] {
        let list = search
            .gather(&case.domain, &case.positions, &case.radii)
            .unwrap();
        assert!((0..list.len()).all(|i| list.count(i) == 18));
        check_against_oracle(&case, &Oracle::new(&case), ListKind::Gather, &list);
    }
}

#[test]
fn equal_and_wildly_different_smoothing_lengths() {
    for (spread, seed) in [(1.0, 1), (1e4, 2)] {
        let case = Case::<3>::random(seed, 600, true, 0b101, spread);
        check_case(&case);
    }
    // Equal radii: gather and symmetric lists coincide.
    let mut case = Case::<2>::random(3, 500, false, 0b11, 1.0);
    case.radii.fill(0.08);
    let gather = KdTreeSearch
        .gather(&case.domain, &case.positions, &case.radii)
        .unwrap();
    let symmetric = KdTreeSearch
        .symmetric(&case.domain, &case.positions, &case.radii)
        .unwrap();
    assert_eq!(gather, symmetric);
}

#[test]
fn one_ball_spanning_the_box_among_small_ones() {
    // The grid's symmetric lists then come from the gather lists and their
    // transpose (the direct queries would all scan the whole box); the
    // lists are the same either way.
    for periodic in [0b111, 0b000] {
        let mut case = Case::<3>::random(8, 1500, false, periodic, 1.0);
        let small = case.radii.iter().copied().fold(f64::INFINITY, f64::min);
        case.radii.fill(small);
        let side = (0..3)
            .map(|a| case.domain.size()[a])
            .fold(f64::INFINITY, f64::min);
        case.radii[700] = 0.5 * side;
        check_case(&case);
    }
}

#[test]
fn bad_inputs_are_reported_not_panicked_on() {
    let domain = unit_box::<2>(Boundary::Periodic);
    let p = [Vector([0.1, 0.2]), Vector([0.3, 0.4])];
    for search in [&KdTreeSearch as &dyn NeighbourSearch<2>, &CellGridSearch] {
        assert_eq!(search.gather(&domain, &[], &[]), Err(NeighbourError::Empty));
        assert!(matches!(
            search.gather(&domain, &p, &[0.1]),
            Err(NeighbourError::LengthMismatch {
                positions: 2,
                radii: 1
            })
        ));
        assert!(matches!(
            search.gather(&domain, &[p[0], Vector([f64::NAN, 0.0])], &[0.1, 0.1]),
            Err(NeighbourError::NonFinitePosition {
                index: 1,
                axis: 0,
                ..
            })
        ));
        assert!(matches!(
            search.gather(&domain, &p, &[0.1, 0.0]),
            Err(NeighbourError::InvalidRadius { index: 1, .. })
        ));
        assert!(matches!(
            search.gather(&domain, &p, &[0.1, f64::INFINITY]),
            Err(NeighbourError::InvalidRadius { index: 1, .. })
        ));
        let err = search.gather(&domain, &p, &[0.5, 0.51]).unwrap_err();
        assert!(matches!(
            err,
            NeighbourError::RadiusExceedsHalfPeriod {
                index: 1,
                axis: 0,
                ..
            }
        ));
        assert!(err.to_string().contains("half the periodic box"), "{err}");
        // The same radius is fine on open axes.
        let open = unit_box::<2>(Boundary::Open);
        assert!(search.gather(&open, &p, &[0.5, 5.0]).is_ok());
    }
}

#[test]
fn lists_do_not_depend_on_the_number_of_threads() {
    let case = Case::<3>::random(11, 6000, true, 0b011, 30.0);
    for search in [&KdTreeSearch as &dyn NeighbourSearch<3>, &CellGridSearch] {
        let build = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    let g = search
                        .gather(&case.domain, &case.positions, &case.radii)
                        .unwrap();
                    let s = search
                        .symmetric(&case.domain, &case.positions, &case.radii)
                        .unwrap();
                    (g, s)
                })
        };
        let one = build(1);
        assert_eq!(one, build(2));
        assert_eq!(one, build(5));
    }
}

#[test]
fn verlet_lists_stay_complete_until_the_skin_is_used_up() {
    let mut case = Case::<3>::random(5, 800, false, 0b111, 3.0);
    let mut verlet = VerletLists::new(ListKind::Symmetric, 0.2);
    assert!(
        verlet
            .update(&KdTreeSearch, &case.domain, &case.positions, &case.radii)
            .unwrap()
    );
    let r_min = case.radii.iter().copied().fold(f64::INFINITY, f64::min);
    // Each move is 0.02 r_min: the skin (0.2 R_i >= 0.2 r_min) allows
    // 2 d_max <= 0.2 r_min, i.e. five such moves in a random walk whose
    // largest displacement grows at most linearly.
    let mut rng = oracle::rng(99);
    let mut steps_without_rebuild = 0;
    for step in 0..40 {
        oracle::jiggle(&mut rng, &mut case.positions, 0.02 * r_min);
        let rebuilt = verlet
            .update(&KdTreeSearch, &case.domain, &case.positions, &case.radii)
            .unwrap();
        if !rebuilt {
            steps_without_rebuild += 1;
        }
        // Whether rebuilt or not, every current neighbour is in the lists.
        Oracle::new(&case).check_superset(verlet.list(), ListKind::Symmetric);
        if step < 4 {
            assert!(!rebuilt, "step {step}: rebuilt before the skin was used up");
        }
    }
    assert!(verlet.rebuilds() > 1, "never rebuilt in 40 steps");
    assert!(steps_without_rebuild >= 4);
    // A radius that grows past the skin forces a rebuild.
    case.radii[17] *= 1.5;
    assert!(
        verlet
            .update(&KdTreeSearch, &case.domain, &case.positions, &case.radii)
            .unwrap()
    );
    // With no skin, any motion rebuilds.
    let mut exact = VerletLists::new(ListKind::Gather, 0.0);
    assert!(
        exact
            .update(&KdTreeSearch, &case.domain, &case.positions, &case.radii)
            .unwrap()
    );
    assert!(
        !exact
            .update(&KdTreeSearch, &case.domain, &case.positions, &case.radii)
            .unwrap()
    );
    case.positions[0][0] += 1e-9;
    assert!(
        exact
            .update(&KdTreeSearch, &case.domain, &case.positions, &case.radii)
            .unwrap()
    );
}

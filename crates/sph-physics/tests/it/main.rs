//! The density pass: `h` consistent with `rho` to the tolerance on random
//! and lattice sets in 1D, 2D, 3D; the fixed-neighbour mode; errors.

mod correction;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sph_core::{Domain, Particles, Vector};
use sph_kernels::{CubicSpline, Kernel, QuinticSpline, WendlandC2};
use sph_neighbours::{KdTreeSearch, NeighbourSearch};
use sph_physics::{
    DensityError, DensityParameters, DensitySum, Derived, SmoothingLength, density_pass,
};

/// The density pass with the kd-tree search and no candidate lists.
fn density<K: Kernel, const D: usize>(
    p: &mut Particles<D>,
    derived: &mut Derived,
    domain: &Domain<D>,
    kernel: K,
    parameters: &DensityParameters,
) -> Result<sph_physics::DensityStats, DensityError> {
    density_pass(
        kernel,
        &KdTreeSearch,
        domain,
        p,
        derived,
        parameters,
        DensitySum::Mass,
        None,
    )
}

fn random_set<const D: usize>(seed: u64, n: usize) -> (Particles<D>, Domain<D>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let domain = Domain::periodic(Vector::ZERO, Vector::splat(1.0)).unwrap();
    let mut p = Particles::new();
    for k in 0..n {
        // Half uniform, half in a dense clump: densities over a factor ~10.
        let x = if k % 2 == 0 {
            Vector(core::array::from_fn(|_| rng.random::<f64>()))
        } else {
            Vector(core::array::from_fn(|_| {
                0.5 + 0.15 * (rng.random::<f64>() - 0.5)
            }))
        };
        // A deliberately poor first guess of h.
        p.push(
            x,
            Vector::ZERO,
            1.0 / n as f64,
            1.0,
            0.05 * rng.random_range(0.2..5.0),
        );
    }
    (p, domain)
}

fn consistent<K: Kernel, const D: usize>(kernel: K, seed: u64, n: usize) {
    let (mut p, domain) = random_set::<D>(seed, n);
    let mut derived = Derived::new(n);
    let eta = kernel.recommended_eta();
    let parameters = DensityParameters::from_eta(eta);
    density(&mut p, &mut derived, &domain, kernel, &parameters).unwrap();
    // Independent check: rho by brute force at the returned h, and the h-rho relation.
    let radii: Vec<f64> = p.smoothing_length.iter().map(|h| K::SUPPORT * h).collect();
    let list = sph_neighbours::BruteForce
        .gather(&domain, &p.position, &radii)
        .unwrap();
    for i in 0..n {
        let h = p.smoothing_length[i];
        let mut rho = p.mass[i] * kernel.w::<D>(0.0, h);
        for (j, dx) in list.separations(i, &domain, &p.position) {
            rho += p.mass[j] * kernel.w::<D>(dx.norm(), h);
        }
        assert!(
            (rho - p.density[i]).abs() <= 1e-12 * rho,
            "{D}D particle {i}: {rho} vs {}",
            p.density[i]
        );
        let target = eta * (p.mass[i] / rho).powf(1.0 / D as f64);
        assert!(
            (h - target).abs() <= 1e-8 * h,
            "{D}D particle {i}: h {h} vs eta (m/rho)^(1/D) {target}"
        );
        assert!(derived.omega[i] > 0.0 && derived.omega[i].is_finite());
    }
}

/// Started at its own root, the iteration stops at the first evaluation's
/// Newton step (below the tolerance): at the root `g(h)` rounds to either
/// side of zero, and taking that as a bracket end to bisect from cost up to
/// 20 more evaluations for about one particle in ten before the convergence
/// test came first.
#[test]
fn an_iteration_started_at_its_root_stops_at_once() {
    fn check<K: Kernel, const D: usize>(kernel: K, n: usize) {
        let (mut p, domain) = random_set::<D>(7, n);
        let mut derived = Derived::new(n);
        let parameters = DensityParameters::from_eta(kernel.recommended_eta());
        density(&mut p, &mut derived, &domain, kernel, &parameters).unwrap();
        let solved = p.smoothing_length.clone();
        let stats = density(&mut p, &mut derived, &domain, kernel, &parameters).unwrap();
        assert!(
            stats.max_iterations <= 2,
            "{} {D}D: {} iterations from the root",
            K::NAME,
            stats.max_iterations
        );
        for (h, h0) in p.smoothing_length.iter().zip(&solved) {
            assert!(
                (h - h0).abs() <= 1e-10 * h0,
                "{D}D: h moved from {h0} to {h}"
            );
        }
    }
    check::<_, 1>(CubicSpline, 300);
    check::<_, 2>(WendlandC2, 600);
    check::<_, 3>(QuinticSpline, 1500);
    check::<_, 3>(CubicSpline, 1500);
}

#[test]
fn smoothing_length_is_consistent_with_density_in_every_dimension() {
    for seed in 0..3 {
        consistent::<_, 1>(CubicSpline, seed, 300);
        consistent::<_, 2>(WendlandC2, seed, 600);
        consistent::<_, 3>(QuinticSpline, seed, 1500);
    }
}

#[test]
fn on_a_lattice_the_grad_h_factor_is_near_one_and_the_density_exact() {
    let side = 16;
    let dx = 1.0 / side as f64;
    let domain = Domain::<2>::periodic(Vector::ZERO, Vector::splat(1.0)).unwrap();
    let mut p = Particles::new();
    for a in 0..side {
        for b in 0..side {
            p.push(
                Vector([(a as f64 + 0.5) * dx, (b as f64 + 0.5) * dx]),
                Vector::ZERO,
                dx * dx,
                1.0,
                dx,
            );
        }
    }
    let mut derived = Derived::new(p.len());
    let eta = QuinticSpline.recommended_eta();
    density(
        &mut p,
        &mut derived,
        &domain,
        QuinticSpline,
        &DensityParameters::from_eta(eta),
    )
    .unwrap();
    for i in 0..p.len() {
        assert!((p.density[i] - 1.0).abs() < 2e-4, "{}", p.density[i]);
        assert!((p.smoothing_length[i] - eta * dx).abs() < 1e-4 * dx);
        assert!(
            (derived.omega[i] - 1.0).abs() < 0.05,
            "{}",
            derived.omega[i]
        );
    }
}

#[test]
fn fixed_neighbour_mode_puts_exactly_that_many_inside_the_support() {
    let (mut p, domain) = random_set::<3>(7, 2000);
    let mut derived = Derived::new(p.len());
    let parameters = DensityParameters {
        smoothing_length: SmoothingLength::FixedNeighbours { count: 50 },
        ..DensityParameters::from_eta(1.2)
    };
    density(&mut p, &mut derived, &domain, CubicSpline, &parameters).unwrap();
    let radii: Vec<f64> = p
        .smoothing_length
        .iter()
        .map(|h| CubicSpline::SUPPORT * h)
        .collect();
    let list = KdTreeSearch.gather(&domain, &p.position, &radii).unwrap();
    assert!((0..p.len()).all(|i| list.count(i) == 50));
}

#[test]
fn impossible_parameters_are_reported() {
    let (mut p, domain) = random_set::<1>(1, 50);
    let mut derived = Derived::new(p.len());
    // sigma_1 f(0) = 2/3 for M4: eta must exceed it.
    let err = density(
        &mut p,
        &mut derived,
        &domain,
        CubicSpline,
        &DensityParameters::from_eta(0.6),
    )
    .unwrap_err();
    assert!(matches!(err, DensityError::EtaTooSmall { .. }), "{err}");
    let parameters = DensityParameters {
        smoothing_length: SmoothingLength::FixedNeighbours { count: 60 },
        ..DensityParameters::from_eta(1.2)
    };
    let err = density(&mut p, &mut derived, &domain, CubicSpline, &parameters).unwrap_err();
    assert!(
        matches!(
            err,
            DensityError::TooFewParticles {
                count: 60,
                particles: 50
            }
        ),
        "{err}"
    );
    // Too few particles across a periodic box for the support.
    let (mut p, domain) = random_set::<3>(1, 20);
    let mut derived = Derived::new(p.len());
    let err = density(
        &mut p,
        &mut derived,
        &domain,
        CubicSpline,
        &DensityParameters::from_eta(1.2),
    )
    .unwrap_err();
    assert!(matches!(err, DensityError::SupportTooLarge { .. }), "{err}");
}

//! Time integration of `gradh-sph` and `disph`: without viscosity their
//! equations conserve total energy exactly in continuous time, so the energy
//! error of the kick-drift-kick leapfrog is the integrator's, and it falls as
//! dt^2.
//!
//! The smooth problem: a standing sound wave in a periodic box (velocity
//! `A sin(2 pi x)` on a uniform lattice, 1D and 2D), integrated over the same
//! time (100 steps of 0.3 h/c) with 100, 200 and 400 fixed steps in 1D, and
//! with 400, 800 and 1600 in 2D, where the asymptotic regime starts later.

use sph_core::{Domain, IdealGas, Particles, Vector};
use sph_kernels::{CubicSpline, Kernel};
use sph_physics::scheme::{Disph, GradhSph};
use sph_physics::timestep::TimeStepParameters;
use sph_physics::{CflLength, DensityParameters, Dissipation, Scheme, SmoothingLength};
use sph_sim::{Integrator, Simulation, SimulationParameters};

fn sound_wave<const D: usize>(side: usize) -> (Particles<D>, Domain<D>) {
    let domain = Domain::periodic(Vector::ZERO, Vector::splat(1.0)).unwrap();
    let dx = 1.0 / side as f64;
    let mut p = Particles::new();
    for cell in 0..side.pow(D as u32) {
        let mut x = Vector::ZERO;
        let mut rest = cell;
        for a in 0..D {
            x[a] = ((rest % side) as f64 + 0.5) * dx;
            rest /= side;
        }
        let mut v = Vector::ZERO;
        v[0] = 0.05 * (2.0 * std::f64::consts::PI * x[0]).sin();
        p.push(x, v, dx.powi(D as i32), 1.5, 1.2 * dx);
    }
    (p, domain)
}

/// The largest `|E(t) - E(0)|` over `steps` steps of `total / steps`.
fn energy_error<const D: usize, S: Scheme<D>>(side: usize, total: f64, steps: usize) -> f64 {
    let (particles, domain) = sound_wave::<D>(side);
    let parameters = SimulationParameters {
        eos: IdealGas::new(5.0 / 3.0).unwrap(),
        density: DensityParameters {
            smoothing_length: SmoothingLength::FromDensity {
                eta: CubicSpline.recommended_eta(),
            },
            tolerance: 1e-13,
            search_margin: 0.25,
            velocity_gradients: false,
            gradient_correction: false,
        },
        dissipation: Dissipation::NONE,
        time_step: TimeStepParameters::default(),
        cfl_length: CflLength::SmoothingLength,
        integrator: Integrator::Leapfrog,
        skin: 0.1,
        reorder: true,
        search: sph_neighbours::Search::default(),
    };
    let mut sim =
        Simulation::new(CubicSpline, S::default(), particles, domain, parameters).unwrap();
    let energy = |s: &Simulation<D, CubicSpline, S>| {
        s.particles.kinetic_energy() + s.particles.thermal_energy()
    };
    let e0 = energy(&sim);
    let dt = total / steps as f64;
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        sim.advance(dt).unwrap();
        worst = worst.max((energy(&sim) - e0).abs());
    }
    worst
}

fn check_second_order<const D: usize, S: Scheme<D>>(side: usize, steps: [usize; 3]) {
    // 100 steps at about 0.3 h / c (c = sqrt(gamma (gamma - 1) u) = 1.05).
    let total = 100.0 * 0.3 * (1.2 / side as f64) / 1.05;
    let errors: Vec<f64> = steps
        .iter()
        .map(|&n| energy_error::<D, S>(side, total, n))
        .collect();
    println!(
        "{} {D}D energy errors at dt, dt/2, dt/4: {errors:?}",
        S::NAME
    );
    // Second order: every measured order is near 2, and the finest one
    // within 0.15 of it. (Measured: 1D 2.05 and 2.02; 2D 2.21 and 2.12,
    // approaching 2 from above as a higher-order term fades.)
    let orders: Vec<f64> = errors.windows(2).map(|p| (p[0] / p[1]).log2()).collect();
    println!("{D}D orders: {orders:?}");
    assert!(
        orders.iter().all(|o| (1.8..2.3).contains(o)),
        "{D}D: orders {orders:?} from {errors:?}"
    );
    assert!(
        (orders[1] - 2.0).abs() < 0.15,
        "{D}D: finest order {} from {errors:?}",
        orders[1]
    );
}

#[test]
fn leapfrog_energy_error_of_gradh_sph_falls_as_dt_squared_in_1d() {
    check_second_order::<1, GradhSph>(64, [100, 200, 400]);
}

#[test]
fn leapfrog_energy_error_of_gradh_sph_falls_as_dt_squared_in_2d() {
    check_second_order::<2, GradhSph>(24, [400, 800, 1600]);
}

#[test]
fn leapfrog_energy_error_of_disph_falls_as_dt_squared_in_1d() {
    check_second_order::<1, Disph>(64, [100, 200, 400]);
}

#[test]
fn leapfrog_energy_error_of_disph_falls_as_dt_squared_in_2d() {
    check_second_order::<2, Disph>(24, [400, 800, 1600]);
}

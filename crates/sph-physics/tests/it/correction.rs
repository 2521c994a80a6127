//! The kernel-gradient correction: on a close-packed lattice stretched along
//! x, as Sod's rarefaction leaves it in a 2D tube, the pressure force of
//! standard SPH falls short of `-grad P / rho` by the lattice's moment error;
//! with the correction it is exact to the interpolation error.

use sph_core::{Domain, IdealGas, Particles, Vector};
use sph_kernels::{Kernel, QuinticSpline};
use sph_neighbours::{KdTreeSearch, NeighbourSearch};
use sph_physics::scheme::StandardSph;
use sph_physics::{
    CflLength, DensityParameters, DensitySum, Derived, Dissipation, density_pass, force_pass,
};
use std::f64::consts::PI;

/// The largest error of `a_x` against `-dP/dx / rho` over the particles,
/// relative to the largest `|dP/dx / rho|`, for `P = 1 + 0.01 sin(2 pi x /
/// L_x)` on a hexagonal lattice (rows along y) stretched `stretch` times
/// along x, M6 at `eta = 1`.
fn force_error(stretch: f64, correct: bool) -> f64 {
    let (layers, per_row) = (96, 16);
    let a = 1.0 / per_row as f64;
    let layer = stretch * a * 3f64.sqrt() / 2.0;
    let (lx, ly) = (layers as f64 * layer, 1.0);
    let domain = Domain::<2>::periodic(Vector::ZERO, Vector([lx, ly])).unwrap();
    let mass = lx * ly / (layers * per_row) as f64;
    let mut p = Particles::new();
    for i in 0..layers {
        for j in 0..per_row {
            let shift = if i % 2 == 0 { 0.25 } else { 0.75 };
            let x = Vector([(i as f64 + 0.5) * layer, (j as f64 + shift) * a]);
            p.push(x, Vector::ZERO, mass, 1.0, mass.sqrt());
        }
    }
    let kernel = QuinticSpline;
    let mut derived = Derived::new(p.len());
    let parameters = DensityParameters {
        gradient_correction: correct,
        ..DensityParameters::from_eta(1.0)
    };
    density_pass(
        kernel,
        &KdTreeSearch,
        &domain,
        &mut p,
        &mut derived,
        &parameters,
        DensitySum::Mass,
        None,
    )
    .unwrap();
    let eos = IdealGas::new(5.0 / 3.0).unwrap();
    let k = 2.0 * PI / lx;
    for i in 0..p.len() {
        let pressure = 1.0 + 0.01 * (k * p.position[i][0]).sin();
        p.internal_energy[i] = pressure / ((eos.gamma() - 1.0) * p.density[i]);
    }
    p.apply_eos(&eos);
    let radii: Vec<f64> = p
        .smoothing_length
        .iter()
        .map(|h| QuinticSpline::SUPPORT * h)
        .collect();
    let list = KdTreeSearch
        .symmetric(&domain, &p.position, &radii)
        .unwrap();
    force_pass(
        &StandardSph,
        kernel,
        &Dissipation::NONE,
        CflLength::SmoothingLength,
        &domain,
        &mut p,
        &derived,
        None,
        &list,
    );
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for i in 0..p.len() {
        let exact = -0.01 * k * (k * p.position[i][0]).cos() / p.density[i];
        worst = worst.max((p.acceleration[i][0] - exact).abs());
        scale = scale.max(exact.abs());
    }
    worst / scale
}

#[test]
fn on_a_stretched_lattice_the_corrected_pressure_force_is_exact() {
    let (plain, corrected) = (force_error(2.35, false), force_error(2.35, true));
    println!("stretched 2.35: plain {plain:.3e}, corrected {corrected:.3e}");
    // The lattice's moment error, M_xx = 0.915 (sph-kernels'
    // deformed_lattice test): measured 9.5% short.
    assert!(plain > 0.09, "plain: {plain}");
    // What is left is the kernel's smoothing of the sine, of order (k h)^2
    // (measured 7.1e-4; the undeformed lattice, with a shorter wavelength in
    // units of h, 1.5e-3 plain and 1.2e-3 corrected).
    assert!(corrected < 1e-3, "corrected: {corrected}");
    let (plain, corrected) = (force_error(1.0, false), force_error(1.0, true));
    println!("undeformed: plain {plain:.3e}, corrected {corrected:.3e}");
    assert!(plain < 2e-3 && corrected < 2e-3, "{plain}, {corrected}");
}

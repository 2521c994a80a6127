//! Conservation by the force pass: for random particle sets in 1D, 2D and 3D
//! (random positions in a periodic box, velocities, internal energies,
//! smoothing lengths over a factor 3, grad-h factors), the schemes whose pair
//! forces are antisymmetric change the total momentum by round-off only, and
//! their total energy rate `sum_i m_i (du_i/dt + v_i . dv_i/dt)` vanishes to
//! round-off (energy is conserved by the time-continuous equations), with
//! every dissipation component: constant and time-dependent viscosity
//! (per-particle alpha) and artificial conduction with either signal speed,
//! and with the kernel-gradient correction;
//! `sph-antisymmetric` is shown not to conserve momentum.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sph_core::{Domain, IdealGas, Particles, Vector};
use sph_kernels::{CubicSpline, Kernel, WendlandC4};
use sph_neighbours::{KdTreeSearch, NeighbourSearch};
use sph_physics::conduction::{ConductionSignal, Price2008Conduction};
use sph_physics::riemann::RiemannSolverKind;
use sph_physics::scheme::{
    AntisymmetricSph, Disph, GodunovSph, GradhSph, Reconstruction, RiemannInterface,
    SchemeParameters, StandardSph, VolumeInterpolation,
};
use sph_physics::viscosity::{ArtificialViscosity, Monaghan1988Viscosity, Monaghan1997Viscosity};
use sph_physics::viscosity_switch::{
    CullenDehnen2010Switch, MorrisMonaghan1997Switch, VISCOSITY_ALPHA, ViscositySwitch,
};
use sph_physics::{
    CflLength, Derived, Dissipation, Scheme, force_pass, gradient_correction_pass, gradient_pass,
};

/// `n` particles with random state; densities and DISPH's energy densities
/// are the SPH sums at the random `h` (so they are consistent with the
/// positions), pressures from an ideal gas, and a random per-particle
/// viscosity coefficient in `[0.1, 1.5]`.
fn random_set<const D: usize, K: Kernel>(
    seed: u64,
    n: usize,
    kernel: K,
) -> (Particles<D>, Domain<D>, Derived) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let domain = Domain::periodic(Vector::ZERO, Vector::splat(1.0)).unwrap();
    let spacing = (1.0 / n as f64).powf(1.0 / D as f64);
    let mut p = Particles::new();
    for _ in 0..n {
        let x = Vector(core::array::from_fn(|_| rng.random::<f64>()));
        let v = Vector(core::array::from_fn(|_| rng.random_range(-1.0..1.0)));
        // Capped so that the support stays below half the periodic box.
        let h = (spacing * rng.random_range(0.8..2.4)).min(0.49 / K::SUPPORT);
        p.push(
            x,
            v,
            rng.random_range(0.5..2.0) / n as f64,
            rng.random_range(0.1..3.0),
            h,
        );
    }
    let radii: Vec<f64> = p.smoothing_length.iter().map(|h| K::SUPPORT * h).collect();
    let gather = KdTreeSearch.gather(&domain, &p.position, &radii).unwrap();
    let mut derived = Derived::new(n);
    derived.energy_density = vec![0.0; n];
    derived.energy_density_dh = vec![0.0; n];
    for i in 0..n {
        let h = p.smoothing_length[i];
        let x_i = p.mass[i] * p.internal_energy[i];
        let mut rho = p.mass[i] * kernel.w::<D>(0.0, h);
        let mut q = x_i * kernel.w::<D>(0.0, h);
        let mut dq = x_i * kernel.dw_dh::<D>(0.0, h);
        for (j, dx) in gather.separations(i, &domain, &p.position) {
            let x_j = p.mass[j] * p.internal_energy[j];
            rho += p.mass[j] * kernel.w::<D>(dx.norm(), h);
            q += x_j * kernel.w::<D>(dx.norm(), h);
            dq += x_j * kernel.dw_dh::<D>(dx.norm(), h);
        }
        p.density[i] = rho;
        derived.energy_density[i] = q;
        derived.energy_density_dh[i] = dq;
    }
    p.apply_eos(&IdealGas::new(5.0 / 3.0).unwrap());
    for i in 0..n {
        derived.omega[i] = rng.random_range(0.7..1.3);
        derived.div_v[i] = rng.random_range(-1.0..1.0);
        derived.curl_v[i] = rng.random_range(0.0..1.0);
    }
    let alpha = sph_core::FieldSpec {
        name: VISCOSITY_ALPHA,
        description: "alpha",
        unit: sph_core::UnitExponents::NONE,
        initial: 1.0,
        written: true,
    };
    p.extra.declare(&alpha, n);
    for a in p.extra.get_mut(VISCOSITY_ALPHA).unwrap() {
        *a = rng.random_range(0.1..1.5);
    }
    (p, domain, derived)
}

/// `(|sum m a| / sum |m a|, |dE/dt| / sum |m (du + v.a)|)` after one force
/// pass of the default-configured scheme.
fn balance<const D: usize, S: Scheme<D>, K: Kernel>(seed: u64, n: usize, kernel: K) -> (f64, f64) {
    balance_of::<D, S, K>(S::default(), &balsara(), seed, n, kernel)
}

/// Monaghan (1988) viscosity, alpha 1, beta 2, with the Balsara switch.
fn balsara() -> Dissipation {
    Dissipation::viscosity(ArtificialViscosity::Monaghan1988(Monaghan1988Viscosity {
        alpha: 1.0,
        beta: 2.0,
        balsara: true,
    }))
}

/// The dissipation cases: a time-dependent switch (0: Morris & Monaghan
/// with Monaghan 1988 viscosity, 1: Cullen & Dehnen with Monaghan 1997 and
/// Balsara) and conduction (none, or either signal speed).
fn dissipation(switch: usize, conduction: usize) -> Dissipation {
    let (viscosity, switch) = if switch == 0 {
        (
            ArtificialViscosity::Monaghan1988(Monaghan1988Viscosity {
                alpha: 1.5,
                beta: 3.0,
                balsara: false,
            }),
            ViscositySwitch::MorrisMonaghan1997(MorrisMonaghan1997Switch {
                alpha_min: 0.1,
                alpha_max: 1.5,
                decay: 0.2,
            }),
        )
    } else {
        (
            ArtificialViscosity::Monaghan1997(Monaghan1997Viscosity {
                alpha: 2.0,
                beta: 3.0,
                balsara: true,
            }),
            ViscositySwitch::CullenDehnen2010(CullenDehnen2010Switch {
                alpha_min: 0.0,
                alpha_max: 2.0,
                decay: 0.05,
                support: 2.0,
            }),
        )
    };
    let signal = [ConductionSignal::Pressure, ConductionSignal::Velocity];
    Dissipation {
        viscosity,
        switch,
        conduction: (conduction > 0).then(|| Price2008Conduction {
            alpha: 1.0,
            signal: signal[conduction - 1],
        }),
    }
}

fn balance_of<const D: usize, S: Scheme<D>, K: Kernel>(
    scheme: S,
    dissipation: &Dissipation,
    seed: u64,
    n: usize,
    kernel: K,
) -> (f64, f64) {
    balance_with(scheme, dissipation, seed, n, kernel, false)
}

/// [`balance_of`], with the kernel-gradient correction if `correct`.
fn balance_with<const D: usize, S: Scheme<D>, K: Kernel>(
    scheme: S,
    dissipation: &Dissipation,
    seed: u64,
    n: usize,
    kernel: K,
    correct: bool,
) -> (f64, f64) {
    let (mut p, domain, mut derived) = random_set::<D, K>(seed, n, kernel);
    let radii: Vec<f64> = p.smoothing_length.iter().map(|h| K::SUPPORT * h).collect();
    let list = KdTreeSearch
        .symmetric(&domain, &p.position, &radii)
        .unwrap();
    if correct {
        // No contrast limit: the random densities span far more than a
        // flow's support would, and conservation holds for any C.
        derived.gradient_correction =
            gradient_correction_pass(kernel, &domain, &p, &list, f64::INFINITY);
        let corrected = derived
            .gradient_correction
            .iter()
            .filter(|c| (0..D * D).any(|k| c[k] != f64::from(u8::from(k % (D + 1) == 0))))
            .count();
        assert!(
            corrected > 0,
            "no particle corrected: the test would be vacuous"
        );
    }
    let gradients = S::NEEDS_GRADIENTS.then(|| gradient_pass(kernel, &domain, &p, &derived, &list));
    if S::DENSITY_SUM == sph_physics::DensitySum::MassAndEnergy {
        scheme.end_density(&IdealGas::new(5.0 / 3.0).unwrap(), &mut p, &derived);
    }
    force_pass(
        &scheme,
        kernel,
        dissipation,
        CflLength::SmoothingLength,
        &domain,
        &mut p,
        &derived,
        gradients.as_ref(),
        &list,
    );
    let mut momentum = Vector::<D>::ZERO;
    let mut scale = 0.0;
    let (mut power, mut power_scale) = (0.0, 0.0);
    for i in 0..n {
        momentum += p.acceleration[i] * p.mass[i];
        scale += p.mass[i] * p.acceleration[i].norm();
        let (work, heat) = (
            p.mass[i] * p.velocity[i].dot(p.acceleration[i]),
            p.mass[i] * p.internal_energy_rate[i],
        );
        power += work + heat;
        power_scale += work.abs() + heat.abs();
    }
    assert!(scale > 0.0, "no forces at all: the test would be vacuous");
    (momentum.norm() / scale, power.abs() / power_scale)
}

/// Parameters for schemes that read only `gamma`.
fn gsph_parameters() -> SchemeParameters {
    SchemeParameters {
        gamma: 1.4,
        riemann_solver: RiemannSolverKind::Exact,
        reconstruction: Reconstruction::Muscl,
        interpolation: VolumeInterpolation::Cubic,
        interface: RiemannInterface::Midpoint,
        kernel_variance: 0.5,
    }
}

macro_rules! conservation_properties {
    ($name:ident, $d:literal) => {
        mod $name {
            use super::*;
            proptest! {
                #![proptest_config(ProptestConfig::with_cases(24))]

                #[test]
                fn momentum_and_energy_are_conserved_by_the_force_pass_of_sph(seed: u64, n in 20usize..160) {
                    let (p, e) = balance::<$d, StandardSph, _>(seed, n, CubicSpline);
                    prop_assert!(p <= 1e-12, "momentum: {p:e}");
                    prop_assert!(e <= 1e-12, "energy: {e:e}");
                }

                #[test]
                fn momentum_and_energy_are_conserved_by_the_force_pass_of_gradh_sph(seed: u64, n in 20usize..160) {
                    let (p, e) = balance::<$d, GradhSph, _>(seed, n, WendlandC4);
                    prop_assert!(p <= 1e-12, "momentum: {p:e}");
                    prop_assert!(e <= 1e-12, "energy: {e:e}");
                }

                #[test]
                fn momentum_and_energy_are_conserved_by_the_force_pass_of_disph(seed: u64, n in 20usize..160) {
                    let scheme = <Disph as Scheme<$d>>::configured(&SchemeParameters {
                        gamma: 5.0 / 3.0,
                        ..gsph_parameters()
                    });
                    let (p, e) = balance_of::<$d, Disph, _>(scheme, &balsara(), seed, n, WendlandC4);
                    prop_assert!(p <= 1e-12, "momentum: {p:e}");
                    prop_assert!(e <= 1e-12, "energy: {e:e}");
                }

                #[test]
                fn momentum_and_energy_are_conserved_with_switches_and_conduction(seed: u64, n in 20usize..160, switch in 0usize..2, conduction in 0usize..3, scheme in 0usize..3) {
                    let d = dissipation(switch, conduction);
                    let (p, e) = match scheme {
                        0 => balance_of::<$d, StandardSph, _>(StandardSph, &d, seed, n, CubicSpline),
                        1 => balance_of::<$d, GradhSph, _>(GradhSph, &d, seed, n, WendlandC4),
                        _ => balance_of::<$d, Disph, _>(Disph::default(), &d, seed, n, CubicSpline),
                    };
                    prop_assert!(p <= 1e-12, "momentum: {p:e}");
                    prop_assert!(e <= 1e-12, "energy: {e:e}");
                }

                #[test]
                // n from 100: enough neighbours that some M_i are within the
                // correction limit (the test asserts it), also in 3D.
                fn momentum_and_energy_are_conserved_with_the_gradient_correction(seed: u64, n in 100usize..400, switch in 0usize..2, conduction in 0usize..3, scheme in 0usize..3) {
                    let d = dissipation(switch, conduction);
                    let (p, e) = match scheme {
                        0 => balance_with::<$d, StandardSph, _>(StandardSph, &d, seed, n, CubicSpline, true),
                        1 => balance_with::<$d, GradhSph, _>(GradhSph, &d, seed, n, WendlandC4, true),
                        _ => balance_with::<$d, Disph, _>(Disph::default(), &d, seed, n, CubicSpline, true),
                    };
                    prop_assert!(p <= 1e-12, "momentum: {p:e}");
                    prop_assert!(e <= 1e-12, "energy: {e:e}");
                }

                #[test]
                fn momentum_is_conserved_by_the_force_pass_of_gsph(seed: u64, n in 20usize..160, muscl: bool, hllc: bool, volumes in 0usize..3, shifted: bool) {
                    let scheme = <GodunovSph as Scheme<$d>>::configured(&SchemeParameters {
                        gamma: 5.0 / 3.0,
                        riemann_solver: if hllc { RiemannSolverKind::Hllc } else { RiemannSolverKind::Exact },
                        reconstruction: if muscl { Reconstruction::Muscl } else { Reconstruction::FirstOrder },
                        interpolation: [VolumeInterpolation::Delta, VolumeInterpolation::Linear, VolumeInterpolation::Cubic][volumes],
                        interface: if shifted { RiemannInterface::Shifted } else { RiemannInterface::Midpoint },
                        kernel_variance: CubicSpline.variance::<$d>(),
                    });
                    // (Its energy rate has the dt term; energy is tested over steps.)
                    let (p, _) = balance_of::<$d, GodunovSph, _>(scheme, &balsara(), seed, n, CubicSpline);
                    prop_assert!(p <= 1e-12, "momentum: {p:e}");
                }

                #[test]
                fn momentum_is_not_conserved_by_the_anti_symmetric_form(seed: u64, n in 20usize..160) {
                    let (p, _) = balance::<$d, AntisymmetricSph, _>(seed, n, CubicSpline);
                    // Its pressure forces are equal, not opposite, for each
                    // pair, so sum m a is the discretisation error of the
                    // integral of grad P over the periodic box: not round-off,
                    // but it can be small. 1e-8 sits four orders above the
                    // conserving schemes' round-off (1e-12) and below the
                    // smallest imbalance in 9,000 random cases (1.4e-5, 1D);
                    // 1e-4 was inside that spread and failed by chance.
                    prop_assert!(p > 1e-8, "momentum imbalance only {p:e}");
                }
            }
        }
    };
}

conservation_properties!(one_dimension, 1);
conservation_properties!(two_dimensions, 2);
conservation_properties!(three_dimensions, 3);

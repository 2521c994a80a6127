//! The force pass, written once for every scheme.

use crate::conduction::ConductionPair;
use crate::gradients::Gradients;
use crate::scheme::{PairGeometry, ParticleView, Scheme};
use crate::viscosity::ViscosityPair;
use crate::{Derived, Dissipation};
use rayon::prelude::*;
use sph_core::{Domain, Particles, Vector};
use sph_kernels::Kernel;
use sph_neighbours::NeighbourList;

/// How the CFL condition measures the pair's length scale (lecture notes,
/// "CFL Condition").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CflLength {
    /// `min(h_i, h_j)` (default; robust to close pairs).
    SmoothingLength,
    /// `|x_i - x_j|`, as in the notes' first form.
    Separation,
}

/// Per-particle results of a force pass besides `dv/dt` and `du/dt`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForceOutput {
    /// `min_j L_ij / v_sig,ij` over the neighbours ([`Scheme::signal_speed`]; and
    /// `h_i / c_i` for the particle alone): the CFL time scale before the
    /// Courant factor.
    pub cfl_time: Vec<f64>,
}

/// The state of particle `k` as the pair interaction reads it. Always
/// inlined into the pair loop, so that the fields a scheme does not read are
/// never loaded (a call per pair that fills the whole view cost about a
/// fifth of the pass).
#[inline(always)]
fn particle_view<const D: usize, P: Copy>(
    p: &Particles<D>,
    derived: &Derived,
    gradients: Option<&Gradients<D>>,
    prepared: &[P],
    k: usize,
) -> ParticleView<D, P> {
    ParticleView {
        velocity: p.velocity[k],
        mass: p.mass[k],
        density: p.density[k],
        pressure: p.pressure[k],
        internal_energy: p.internal_energy[k],
        sound_speed: p.sound_speed[k],
        smoothing_length: p.smoothing_length[k],
        omega: derived.omega[k],
        grad_density: gradients.map_or(Vector::ZERO, |g| g.density[k]),
        grad_pressure: gradients.map_or(Vector::ZERO, |g| g.pressure[k]),
        grad_velocity: gradients.map_or([Vector::ZERO; D], |g| g.velocity[k]),
        prepared: prepared[k],
    }
}

/// Computes `dv_i/dt` and `du_i/dt` of every particle with scheme `S`
/// (`gradients` must be given if `S::NEEDS_GRADIENTS`) and, if the scheme
/// uses them, the dissipation components, from the symmetric neighbour
/// lists `list` (which may include candidates beyond the support: pairs
/// with `|x_ij| >= zeta max(h_i, h_j)` are skipped). The scheme's
/// per-particle factors are computed first ([`Scheme::prepare_force`]).
/// Results are written to `particles.acceleration` and
/// `particles.internal_energy_rate`.
///
/// Each particle sums over its own neighbours in list order (no writes to
/// `j`), so the pass needs no locks and gives the same bits for any number of
/// threads.
#[allow(clippy::too_many_arguments)]
pub fn force_pass<S: Scheme<D>, K: Kernel, const D: usize>(
    scheme: &S,
    kernel: K,
    dissipation: &Dissipation,
    cfl_length: CflLength,
    domain: &Domain<D>,
    particles: &mut Particles<D>,
    derived: &Derived,
    gradients: Option<&Gradients<D>>,
    list: &NeighbourList,
) -> ForceOutput {
    assert!(
        !S::NEEDS_GRADIENTS || gradients.is_some(),
        "scheme {} needs gradients in its force pass",
        S::NAME
    );
    let p = &*particles;
    let dissipation = if S::USES_DISSIPATION {
        *dissipation
    } else {
        Dissipation::NONE
    };
    let strength = dissipation.viscosity_strengths(p, derived);
    let prepared: Vec<S::Prepared> = (0..p.len())
        .into_par_iter()
        .map(|i| scheme.prepare_force(i, p, derived))
        .collect();
    let support = K::SUPPORT;
    let results: Vec<(Vector<D>, f64, f64)> = (0..p.len())
        .into_par_iter()
        .map(|i| {
            let vi = particle_view(p, derived, gradients, &prepared, i);
            let mut acceleration = Vector::ZERO;
            let mut du = 0.0;
            let mut cfl = vi.smoothing_length / vi.sound_speed;
            for (j, dx) in list.separations(i, domain, &p.position) {
                let vj = particle_view(p, derived, gradients, &prepared, j);
                let r = dx.norm();
                if r >= support * vi.smoothing_length.max(vj.smoothing_length) {
                    continue;
                }
                let dv = vi.velocity - vj.velocity;
                let length = match cfl_length {
                    CflLength::SmoothingLength => vi.smoothing_length.min(vj.smoothing_length),
                    CflLength::Separation => r,
                };
                if r == 0.0 {
                    // Coincident particles exert no pressure force on each other.
                    cfl = cfl.min(length / (vi.sound_speed + dv.norm()));
                    continue;
                }
                let unit = dx / r;
                let geometry = PairGeometry {
                    dx,
                    r,
                    dv,
                    grad_w_i: unit * kernel.dw_dr::<D>(r, vi.smoothing_length),
                    grad_w_j: unit * kernel.dw_dr::<D>(r, vj.smoothing_length),
                };
                cfl = cfl.min(length / scheme.signal_speed(&vi, &vj, &geometry));
                let pi = dissipation.viscosity.pi(&ViscosityPair {
                    dx,
                    r,
                    dv,
                    rho: [vi.density, vj.density],
                    c: [vi.sound_speed, vj.sound_speed],
                    h: [vi.smoothing_length, vj.smoothing_length],
                    strength: [strength[i], strength[j]],
                });
                let (a, e) = scheme.pair(&vi, &vj, &geometry, pi);
                acceleration += a;
                du += e;
                if let Some(conduction) = &dissipation.conduction {
                    du += vj.mass
                        * conduction.du(&ConductionPair {
                            dx,
                            r,
                            dv,
                            mean_gradient: geometry.mean_gradient(),
                            rho: [vi.density, vj.density],
                            p: [vi.pressure, vj.pressure],
                            u: [vi.internal_energy, vj.internal_energy],
                        });
                }
            }
            (acceleration, du, cfl)
        })
        .collect();
    let mut output = ForceOutput {
        cfl_time: Vec::with_capacity(results.len()),
    };
    for (i, (a, du, cfl)) in results.into_iter().enumerate() {
        particles.acceleration[i] = a;
        particles.internal_energy_rate[i] = du;
        output.cfl_time.push(cfl);
    }
    output
}

//! Grad-h SPH (Springel & Hernquist 2002; Price 2012).

use super::{PairGeometry, ParticleView, Scheme};
use crate::Derived;
use sph_core::{Particles, Vector};

/// SPH derived from a Lagrangian with `h_i = eta (m_i/rho_i)^(1/D)`
/// (Springel & Hernquist 2002, eq. 7; Price 2012, eqs. 36-37), with the
/// grad-h factor `Omega_i` from the density pass:
///
/// ```text
/// dv_i/dt = -sum_j m_j [ P_i/(Omega_i rho_i^2) grad_i W(x_ij, h_i)
///                      + P_j/(Omega_j rho_j^2) grad_i W(x_ij, h_j)
///                      + Pi_ij (grad_i W(h_i) + grad_i W(h_j)) / 2 ]
/// du_i/dt =  sum_j m_j [ P_i/(Omega_i rho_i^2) (v_i - v_j) . grad_i W(x_ij, h_i)
///                      + Pi_ij/2 (v_i - v_j) . (grad_i W(h_i) + grad_i W(h_j))/2 ]
/// ```
///
/// Momentum and (without viscosity, in the time-continuous limit) total
/// energy are conserved exactly with variable `h`: the `Omega` terms are
/// what the `h`-dependence of the density contributes to the forces.
/// `P_i/(Omega_i rho_i^2)` is computed once per particle
/// ([`Scheme::prepare_force`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct GradhSph;

impl<const D: usize> Scheme<D> for GradhSph {
    const NAME: &'static str = "gradh-sph";
    const CONSERVES_MOMENTUM: bool = true;
    /// `P_i / (Omega_i rho_i^2)`.
    type Prepared = f64;
    type Shared = ();

    fn prepare_force(&self, i: usize, p: &Particles<D>, derived: &Derived) -> f64 {
        p.pressure[i] / (derived.omega[i] * p.density[i] * p.density[i])
    }

    #[inline]
    fn pair(
        &self,
        i: &ParticleView<D, f64>,
        j: &ParticleView<D, f64>,
        g: &PairGeometry<D>,
        pi: f64,
        _shared: &(),
    ) -> (Vector<D>, f64) {
        let (f_i, f_j) = (i.prepared, j.prepared);
        let mean = g.mean_gradient();
        let acceleration =
            -(g.grad_w_i * (j.mass * f_i) + g.grad_w_j * (j.mass * f_j) + mean * (j.mass * pi));
        let du = j.mass * (f_i * g.dv.dot(g.grad_w_i) + 0.5 * pi * g.dv.dot(mean));
        (acceleration, du)
    }
}

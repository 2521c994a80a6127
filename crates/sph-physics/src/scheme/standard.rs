//! Standard SPH with variable `h` (the lecture notes' form).

use super::{PairGeometry, ParticleView, Scheme};
use crate::Derived;
use sph_core::{Particles, Vector};

/// The lecture notes' "SPH equations with variable h and artificial
/// viscosity":
///
/// ```text
/// dv_i/dt = -sum_j m_j [ (P_i/rho_i^2 + Pi_ij/2) grad_i W(x_ij, h_i)
///                      + (P_j/rho_j^2 + Pi_ij/2) grad_i W(x_ij, h_j) ]
/// du_i/dt =  sum_j m_j (P_i/rho_i^2 + Pi_ij/2) (v_i - v_j) . grad_i W(x_ij, h_i)
/// ```
///
/// The pair force is antisymmetric, so momentum is conserved to round-off;
/// total energy is conserved by the time-continuous equations, not by their
/// time integration (the notes' "Energy Equation" slide). `P_i/rho_i^2` is
/// computed once per particle ([`Scheme::prepare_force`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct StandardSph;

impl<const D: usize> Scheme<D> for StandardSph {
    const NAME: &'static str = "sph";
    const CONSERVES_MOMENTUM: bool = true;
    /// `P_i / rho_i^2`.
    type Prepared = f64;
    type Shared = ();

    fn prepare_force(&self, i: usize, p: &Particles<D>, _derived: &Derived) -> f64 {
        p.pressure[i] / (p.density[i] * p.density[i])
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
        let a_i = i.prepared + 0.5 * pi;
        let a_j = j.prepared + 0.5 * pi;
        let acceleration = -(g.grad_w_i * (j.mass * a_i) + g.grad_w_j * (j.mass * a_j));
        (acceleration, j.mass * a_i * g.dv.dot(g.grad_w_i))
    }
}

//! Density-independent SPH in its pressure-energy form (Saitoh & Makino
//! 2013; Hopkins 2013, section 2.2.2).

use super::{PairGeometry, ParticleView, Scheme, SchemeParameters};
use crate::{DensitySum, Derived};
use sph_core::{IdealGas, Particles, Vector};

/// DISPH: the pressure is the smoothed energy density,
///
/// ```text
/// q_i = sum_j m_j u_j W_ij(h_i),    P_i = (gamma - 1) q_i
/// ```
///
/// (Saitoh & Makino 2013, eqs. 12-13), and each particle's volume element is
/// `m_j u_j / q_j` instead of `m_j / rho_j`, so `P` is smooth where `rho`
/// and `u` jump at a contact discontinuity while `rho u` does not. With
/// `h_i = eta (m_i / rho_i)^(1/D)` and the weights `x_j = m_j u_j` held fixed,
/// the Lagrangian `L = sum m v^2/2 - sum m u` gives (Hopkins 2013,
/// eqs. 9-10 with `x_j = m_j u_j`, `x~_j = m_j`; `docs/theory/disph.md`
/// derives it)
///
/// ```text
/// dv_i/dt = -(gamma-1) sum_j m_j [ u_i (u_j - C_i)/q_i grad_i W_ij(h_i)
///                                + u_j (u_i - C_j)/q_j grad_i W_ij(h_j) ]
///           - sum_j m_j Pi_ij (grad_i W(h_i) + grad_i W(h_j)) / 2
/// du_i/dt =  (gamma-1) u_i/q_i sum_j m_j (u_j - C_i) v_ij . grad_i W_ij(h_i)
///           + sum_j m_j Pi_ij/2 v_ij . (grad_i W(h_i) + grad_i W(h_j))/2
/// C_i     =  h_i (dq_i/dh_i) / (D rho_i Omega_i)
/// ```
///
/// `C_i` is the grad-h term: `m_j (u_j - C_i) = m_j u_j f_ij` with Hopkins'
/// `f_ij = 1 - (h_i/(D rho_i)) (dq_i/dh_i) / (u_j Omega_i)` (0 when `h` does
/// not follow the density). For uniform `rho` and `u` it reduces to grad-h
/// SPH. The pair force is antisymmetric (momentum to round-off) and the
/// energy rate is the work of the same pair terms (total energy to
/// round-off in the force pass). The sound speed is `sqrt(gamma P_i/rho_i)`.
///
/// Where `u` is tiny beside hot gas, `q_i` of the cold particle is set by
/// its hot neighbours: its pressure is the hot gas's (the intended
/// smoothing) but its force factor `u_i / q_i` vanishes, and `u_j - C_i`
/// can change sign across a large jump in `u`; `docs/theory/disph.md`
/// records what that does. A particle whose `q_i` is not positive (every
/// neighbour at `u = 0`) gets no pressure force.
#[derive(Clone, Copy, Debug)]
pub struct Disph {
    gamma: f64,
}

impl Default for Disph {
    fn default() -> Self {
        Self { gamma: 5.0 / 3.0 }
    }
}

/// DISPH's per-particle factors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DisphFactors {
    /// `(gamma - 1) u_i / q_i` (0 where `q_i <= 0`).
    pub pressure_factor: f64,
    /// The grad-h term `C_i = h_i (dq_i/dh_i) / (D rho_i Omega_i)`.
    pub grad_h: f64,
}

impl<const D: usize> Scheme<D> for Disph {
    const NAME: &'static str = "disph";
    const CONSERVES_MOMENTUM: bool = true;
    const DENSITY_SUM: DensitySum = DensitySum::MassAndEnergy;
    type Prepared = DisphFactors;
    type Shared = ();

    fn configured(p: &SchemeParameters) -> Self {
        Self { gamma: p.gamma }
    }

    /// `P_i = (gamma - 1) q_i`, `c_i = sqrt(gamma P_i / rho_i)`.
    fn end_density(&self, eos: &IdealGas, p: &mut Particles<D>, derived: &Derived) {
        let gamma = eos.gamma();
        for i in 0..p.len() {
            let pressure = (gamma - 1.0) * derived.energy_density[i].max(0.0);
            p.pressure[i] = pressure;
            p.sound_speed[i] = (gamma * pressure / p.density[i]).sqrt();
        }
    }

    fn prepare_force(&self, i: usize, p: &Particles<D>, derived: &Derived) -> DisphFactors {
        let q = derived.energy_density[i];
        if !(q > 0.0) {
            return DisphFactors::default();
        }
        DisphFactors {
            pressure_factor: (self.gamma - 1.0) * p.internal_energy[i] / q,
            grad_h: p.smoothing_length[i] * derived.energy_density_dh[i]
                / (D as f64 * p.density[i] * derived.omega[i]),
        }
    }

    #[inline]
    fn pair(
        &self,
        i: &ParticleView<D, DisphFactors>,
        j: &ParticleView<D, DisphFactors>,
        g: &PairGeometry<D>,
        pi: f64,
        _shared: &(),
    ) -> (Vector<D>, f64) {
        let f_i = i.prepared.pressure_factor * (j.internal_energy - i.prepared.grad_h);
        let f_j = j.prepared.pressure_factor * (i.internal_energy - j.prepared.grad_h);
        let mean = g.mean_gradient();
        let acceleration =
            -(g.grad_w_i * (j.mass * f_i) + g.grad_w_j * (j.mass * f_j) + mean * (j.mass * pi));
        let du = j.mass * (f_i * g.dv.dot(g.grad_w_i) + 0.5 * pi * g.dv.dot(mean));
        (acceleration, du)
    }
}

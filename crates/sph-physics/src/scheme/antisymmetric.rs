//! SPH with the anti-symmetric pressure gradient.

use super::{PairGeometry, ParticleView, Scheme};
use sph_core::Vector;

/// The lecture notes' EOM "derived from the anti-symmetric formula":
///
/// ```text
/// dv_i/dt = -sum_j m_j/(rho_i rho_j) (P_j - P_i) grad_i W(x_ij, h_i)
///           -sum_j m_j Pi_ij (grad_i W(x_ij, h_i) + grad_i W(x_ij, h_j)) / 2
/// du_i/dt =  sum_j m_j [ P_i/rho_i^2 (v_i - v_j) . grad_i W(x_ij, h_i)
///                      + Pi_ij/2 (v_i - v_j) . (grad_i W(h_i) + grad_i W(h_j))/2 ]
/// ```
///
/// (the notes give only the EOM; the energy equation is the standard one).
/// The pressure gradient vanishes exactly for uniform pressure, which
/// removes the pressure "blip" at contact discontinuities, but the pair
/// force is not antisymmetric: **total momentum is not conserved**
/// (`F_{i<-j} = F_{j<-i}` for the pressure part; see the notes' "Let Us Check
/// Momentum Conservation"), and the tests show it.
#[derive(Clone, Copy, Debug, Default)]
pub struct AntisymmetricSph;

impl<const D: usize> Scheme<D> for AntisymmetricSph {
    const NAME: &'static str = "sph-antisymmetric";
    const CONSERVES_MOMENTUM: bool = false;
    type Prepared = ();
    type Shared = ();

    #[inline]
    fn pair(
        &self,
        i: &ParticleView<D>,
        j: &ParticleView<D>,
        g: &PairGeometry<D>,
        pi: f64,
        _shared: &(),
    ) -> (Vector<D>, f64) {
        let mean = g.mean_gradient();
        let pressure = g.grad_w_i * (j.mass * (j.pressure - i.pressure) / (i.density * j.density));
        let acceleration = -(pressure + mean * (j.mass * pi));
        let du = j.mass
            * (i.pressure / (i.density * i.density) * g.dv.dot(g.grad_w_i)
                + 0.5 * pi * g.dv.dot(mean));
        (acceleration, du)
    }
}

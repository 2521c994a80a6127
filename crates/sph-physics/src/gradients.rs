//! SPH gradient estimates of density, pressure and velocity, for the MUSCL
//! reconstruction of Godunov SPH.

use crate::{Derived, distance_within};
use rayon::prelude::*;
use sph_core::{Domain, Particles, Vector};
use sph_kernels::Kernel;
use sph_neighbours::NeighbourList;

/// One particle's gradients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleGradients<const D: usize> {
    /// `grad rho_i`.
    pub density: Vector<D>,
    /// `grad P_i`.
    pub pressure: Vector<D>,
    /// `grad v_i`: `velocity[a]` is the gradient of the component `v_a`.
    pub velocity: [Vector<D>; D],
}

/// Per-particle gradients, one record per particle (by particle index): the
/// force pass reads a neighbour's gradients as one record (120 bytes in 3D)
/// instead of from three arrays.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Gradients<const D: usize> {
    /// The gradients of particle `i` at `particles[i]`.
    pub particles: Vec<ParticleGradients<D>>,
}

/// The gradients by the difference form (lecture notes, "Anti-symmetric
/// Form"; exact for a constant field), with the grad-h factor:
///
/// ```text
/// grad q_i = 1 / (Omega_i rho_i) sum_j m_j (q_j - q_i) grad_i W(x_ij, h_i)
/// ```
///
/// unlimited: Godunov SPH limits each slope per pair in its MUSCL step
/// (van Leer's harmonic mean with the pair's difference), and its cubic
/// volume interpolation uses the unlimited density gradient.
///
/// `list` may hold candidates beyond the support (their kernel gradient is 0).
pub fn gradient_pass<K: Kernel, const D: usize>(
    kernel: K,
    domain: &Domain<D>,
    p: &Particles<D>,
    derived: &Derived,
    list: &NeighbourList,
) -> Gradients<D> {
    let particles = (0..p.len())
        .into_par_iter()
        .map(|i| {
            let mut g_rho = Vector::ZERO;
            let mut g_p = Vector::ZERO;
            let mut g_v = [Vector::ZERO; D];
            let h = p.smoothing_length[i];
            for (j, dx) in list.separations(i, domain, &p.position) {
                let Some(r) = distance_within(dx.norm_squared(), K::SUPPORT * h) else {
                    continue;
                };
                if r == 0.0 {
                    continue;
                }
                let grad_w = dx * (kernel.dw_dr::<D>(r, h) / r);
                let m = p.mass[j];
                g_rho += grad_w * (m * (p.density[j] - p.density[i]));
                g_p += grad_w * (m * (p.pressure[j] - p.pressure[i]));
                let dv = p.velocity[j] - p.velocity[i];
                for a in 0..D {
                    g_v[a] += grad_w * (m * dv[a]);
                }
            }
            let norm = 1.0 / (derived.omega[i] * p.density[i]);
            ParticleGradients {
                density: g_rho * norm,
                pressure: g_p * norm,
                velocity: g_v.map(|g| g * norm),
            }
        })
        .collect();
    Gradients { particles }
}

//! SPH gradient estimates of density, pressure and velocity, for the MUSCL
//! reconstruction of Godunov SPH.

use crate::{Derived, distance_within};
use rayon::prelude::*;
use sph_core::{Domain, Particles, Vector};
use sph_kernels::Kernel;
use sph_neighbours::NeighbourList;

/// One particle's gradients, stored in single precision: 60 bytes in 3D
/// (120 in double precision).
///
/// The force pass reads a record for every listed neighbour, so the records
/// must exist for all particles at once: in double precision they were a
/// fifth of `gsph`'s peak memory at 10^6 particles (docs/performance.md).
/// Single precision changes a reconstructed state by a relative 6e-8 of
/// its slope's share, far below the reconstruction's own error (second
/// order in the particle spacing); SWIFT keeps its particles' hydrodynamic
/// fields in single precision for the same reason. The gradients are
/// computed in double precision and rounded once, when stored; both sides
/// of a pair read the same record, so the pair terms stay antisymmetric.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleGradients<const D: usize> {
    density: [f32; D],
    pressure: [f32; D],
    velocity: [[f32; D]; D],
}

impl<const D: usize> ParticleGradients<D> {
    /// The record of `grad rho`, `grad P` and `grad v` (`velocity[a]` the
    /// gradient of the component `v_a`), each component rounded to the
    /// nearest `f32`.
    pub fn new(density: Vector<D>, pressure: Vector<D>, velocity: [Vector<D>; D]) -> Self {
        let single = |v: Vector<D>| v.0.map(|c| c as f32);
        Self {
            density: single(density),
            pressure: single(pressure),
            velocity: velocity.map(single),
        }
    }

    /// `grad rho_i`.
    #[inline(always)]
    pub fn density(&self) -> Vector<D> {
        double(self.density)
    }

    /// `grad P_i`.
    #[inline(always)]
    pub fn pressure(&self) -> Vector<D> {
        double(self.pressure)
    }

    /// `grad v_i`: element `a` is the gradient of the component `v_a`.
    #[inline(always)]
    pub fn velocity(&self) -> [Vector<D>; D] {
        self.velocity.map(double)
    }
}

/// A stored vector back in double precision (exact).
#[inline(always)]
fn double<const D: usize>(v: [f32; D]) -> Vector<D> {
    Vector(v.map(f64::from))
}

/// Per-particle gradients, one record per particle (by particle index): the
/// force pass reads a neighbour's gradients as one record (60 bytes in 3D)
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
            ParticleGradients::new(g_rho * norm, g_p * norm, g_v.map(|g| g * norm))
        })
        .collect();
    Gradients { particles }
}

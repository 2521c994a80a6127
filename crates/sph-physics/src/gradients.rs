//! SPH gradient estimates of density, pressure and velocity, for the MUSCL
//! reconstruction of Godunov SPH.

use crate::{Derived, distance_within};
use rayon::prelude::*;
use sph_core::{Domain, Particles, Vector};
use sph_kernels::Kernel;
use sph_neighbours::NeighbourList;

/// One particle's gradients, stored in single precision with a power-of-two
/// scale per field: 68 bytes in 3D (120 in double precision).
///
/// The force pass reads a record for every listed neighbour, so the records
/// must exist for all particles at once: in double precision they were a
/// fifth of `gsph`'s peak memory at 10^6 particles (docs/performance.md).
/// Single precision changes a reconstructed state by a relative 6e-8 of
/// its slope's share, far below the reconstruction's own error (second
/// order in the particle spacing); SWIFT keeps its particles' hydrodynamic
/// fields in single precision too. Each field (`grad rho`, `grad P`,
/// `grad v`) is stored as `f32` multiples of a power of two of its own,
/// its largest component's binary exponent, so that any system of units
/// keeps the 24 bits (a density gradient in cgs units, 1e-24 g cm^-3 over
/// a parsec, is 3e-43: below the smallest normal `f32`). The gradients are
/// computed in double precision and rounded once, when stored; both sides
/// of a pair read the same record, so the pair terms stay antisymmetric.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleGradients<const D: usize> {
    density: [f32; D],
    pressure: [f32; D],
    velocity: [[f32; D]; D],
    /// The binary exponents of the density's, the pressure's and the
    /// velocity's scales.
    exponents: [i16; 3],
}

impl<const D: usize> ParticleGradients<D> {
    /// The record of `grad rho`, `grad P` and `grad v` (`velocity[a]` the
    /// gradient of the component `v_a`), each field scaled by a power of
    /// two that brings its largest component into `[0.5, 1)` and rounded to
    /// `f32`.
    pub fn new(density: Vector<D>, pressure: Vector<D>, velocity: [Vector<D>; D]) -> Self {
        let largest = |v: &[Vector<D>]| {
            v.iter()
                .flat_map(|v| v.0)
                .fold(0.0f64, |m, c| m.max(c.abs()))
        };
        let exponents = [
            binary_exponent(largest(&[density])),
            binary_exponent(largest(&[pressure])),
            binary_exponent(largest(&velocity)),
        ];
        let single = |v: Vector<D>, exponent: i16| {
            let scale = power_of_two(-exponent);
            v.0.map(|c| (c * scale) as f32)
        };
        Self {
            density: single(density, exponents[0]),
            pressure: single(pressure, exponents[1]),
            velocity: velocity.map(|v| single(v, exponents[2])),
            exponents,
        }
    }

    /// `grad rho_i`.
    #[inline(always)]
    pub fn density(&self) -> Vector<D> {
        double(self.density, self.exponents[0])
    }

    /// `grad P_i`.
    #[inline(always)]
    pub fn pressure(&self) -> Vector<D> {
        double(self.pressure, self.exponents[1])
    }

    /// `grad v_i`: element `a` is the gradient of the component `v_a`.
    #[inline(always)]
    pub fn velocity(&self) -> [Vector<D>; D] {
        self.velocity.map(|v| double(v, self.exponents[2]))
    }
}

/// The scales' exponents are kept to `[-MAX_EXPONENT, MAX_EXPONENT]`, where
/// `2^e` is a normal `f64` either way (a field beyond `2^±1000` keeps what
/// the `f32` range leaves it, 38 more decades).
const MAX_EXPONENT: i16 = 1000;

/// `e` with `x = m 2^e`, `m` in `[0.5, 1)` (C's `frexp`), for a positive
/// finite `x`, within `±MAX_EXPONENT` (a subnormal `x` takes the lower
/// bound); 0 for zero or a non-finite `x` (whose `f32` values then show as
/// they are: zeros, infinities or NaNs).
fn binary_exponent(x: f64) -> i16 {
    if !(x.is_finite() && x > 0.0) {
        return 0;
    }
    let biased = ((x.to_bits() >> 52) & 0x7ff) as i16;
    (biased - 1022).clamp(-MAX_EXPONENT, MAX_EXPONENT)
}

/// `2^e` for `|e| <= MAX_EXPONENT`, exactly.
#[inline(always)]
fn power_of_two(e: i16) -> f64 {
    f64::from_bits(((i64::from(e) + 1023) as u64) << 52)
}

/// A stored field back in double precision: the `f32` values times their
/// power of two (both exact).
#[inline(always)]
fn double<const D: usize>(v: [f32; D], exponent: i16) -> Vector<D> {
    let scale = power_of_two(exponent);
    Vector(v.map(|c| f64::from(c) * scale))
}

/// Per-particle gradients, one record per particle (by particle index): the
/// force pass reads a neighbour's gradients as one record (68 bytes in 3D)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Each field comes back to 24 significant bits of its largest
    /// component whatever its magnitude (cgs-sized density gradients, far
    /// below the smallest normal `f32`, and fields far above the largest),
    /// zeros and signs exactly, and the fields' scales independent.
    #[test]
    fn records_keep_single_precision_at_any_scale() {
        for scale in [3e-43, 1e-30, 1.0, 7.5, 1e30, 1e45, 1e-310, 1e305] {
            let density = Vector([1.0, -0.3, 0.0]) * scale;
            let pressure = Vector([2.0, 1e-3, -5.0]);
            let velocity = [
                Vector([0.5, 0.0, -0.25]) * scale,
                Vector([0.0; 3]),
                Vector([1e-9, 3.0, 1.0]) * scale,
            ];
            let record = ParticleGradients::new(density, pressure, velocity);
            let close = |got: Vector<3>, want: Vector<3>, largest: f64| {
                for a in 0..3 {
                    assert_eq!(got[a] == 0.0, want[a] == 0.0, "{got:?} {want:?}");
                    assert!(
                        (got[a] - want[a]).abs() <= largest * 2f64.powi(-24),
                        "scale {scale:e}: {got:?} against {want:?}"
                    );
                    assert!(got[a].signum() == want[a].signum() || want[a] == 0.0);
                }
            };
            close(record.density(), density, scale);
            close(record.pressure(), pressure, 5.0);
            for (got, want) in record.velocity().into_iter().zip(velocity) {
                close(got, want, 3.0 * scale);
            }
        }
        let zero =
            ParticleGradients::new(Vector([0.0; 2]), Vector([0.0; 2]), [Vector([0.0; 2]); 2]);
        assert_eq!(zero.density(), Vector([0.0; 2]));
    }
}

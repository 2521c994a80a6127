//! The force pass, written once for every scheme.

use crate::conduction::ConductionPair;
use crate::gradients::{Gradients, ParticleGradients};
use crate::scheme::{PairGeometry, ParticleView, Scheme};
use crate::viscosity::ViscosityPair;
use crate::{Derived, Dissipation, distance_within};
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
    /// `drho_i/dt = (1/Omega_i) sum_j m_j (v_i - v_j) . grad_i W_ij(h_i)`:
    /// the time derivative of the density sum (Price 2012, section 2.5;
    /// Monaghan 2005, section 2.4), from the pairs the pass visits anyway.
    /// What the next density pass's `h` iteration starts from
    /// (`dh/dt = -h drho/dt / (D rho)`); not used in the equations.
    pub density_rate: Vec<f64>,
}

/// The per-particle arrays that the pair interaction reads, each cut to the
/// number of particles and tested once against a neighbour's index, which
/// lets the compiler drop the per-field bounds checks where it sees the
/// equal lengths (the loop had about a dozen compares and branches per pair;
/// with the root skipped beyond the support the force pass took 13% less
/// time, docs/performance.md).
struct Columns<'a, const D: usize, P> {
    n: usize,
    velocity: &'a [Vector<D>],
    mass: &'a [f64],
    density: &'a [f64],
    pressure: &'a [f64],
    internal_energy: &'a [f64],
    sound_speed: &'a [f64],
    smoothing_length: &'a [f64],
    omega: &'a [f64],
    gradients: Option<GradientColumns<'a, D>>,
    prepared: &'a [P],
}

/// The density, pressure and velocity gradients (one record per particle),
/// cut like [`Columns`].
type GradientColumns<'a, const D: usize> = &'a [ParticleGradients<D>];

impl<'a, const D: usize, P: Copy> Columns<'a, D, P> {
    fn new(
        p: &'a Particles<D>,
        derived: &'a Derived,
        gradients: Option<&'a Gradients<D>>,
        prepared: &'a [P],
    ) -> Self {
        let n = p.len();
        Self {
            n,
            velocity: &p.velocity[..n],
            mass: &p.mass[..n],
            density: &p.density[..n],
            pressure: &p.pressure[..n],
            internal_energy: &p.internal_energy[..n],
            sound_speed: &p.sound_speed[..n],
            smoothing_length: &p.smoothing_length[..n],
            omega: &derived.omega[..n],
            gradients: gradients.map(|g| &g.particles[..n]),
            prepared: &prepared[..n],
        }
    }

    /// The state of particle `k` as the pair interaction reads it. Always
    /// inlined into the pair loop, so that the fields a scheme does not read
    /// are never loaded (a call per pair that fills the whole view cost
    /// about a fifth of the pass).
    #[inline(always)]
    fn view(&self, k: usize) -> ParticleView<D, P> {
        assert!(k < self.n, "neighbour index {k} out of range");
        ParticleView {
            velocity: self.velocity[k],
            mass: self.mass[k],
            density: self.density[k],
            pressure: self.pressure[k],
            internal_energy: self.internal_energy[k],
            sound_speed: self.sound_speed[k],
            smoothing_length: self.smoothing_length[k],
            omega: self.omega[k],
            grad_density: self.gradients.map_or(Vector::ZERO, |g| g[k].density()),
            grad_pressure: self.gradients.map_or(Vector::ZERO, |g| g[k].pressure()),
            grad_velocity: self
                .gradients
                .map_or([Vector::ZERO; D], |g| g[k].velocity()),
            prepared: self.prepared[k],
        }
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
    // The pass writes these and reads neither: out of the particles while
    // the pair loop borrows them, written in place (no array of results to
    // copy, 48 bytes per particle in 3D).
    let mut acceleration = std::mem::take(&mut particles.acceleration);
    let mut energy_rate = std::mem::take(&mut particles.internal_energy_rate);
    let p = &*particles;
    let dissipation = if S::USES_DISSIPATION {
        *dissipation
    } else {
        Dissipation::NONE
    };
    let strength = dissipation.viscosity_strengths(p, derived);
    let strength_of = |k: usize| {
        if strength.is_empty() {
            1.0
        } else {
            strength[k]
        }
    };
    let prepared: Vec<S::Prepared> = (0..p.len())
        .into_par_iter()
        .map(|i| scheme.prepare_force(i, p, derived))
        .collect();
    let columns = Columns::new(p, derived, gradients, &prepared);
    let support = K::SUPPORT;
    let geometer = Geometer {
        kernel,
        correction: &derived.gradient_correction,
    };
    let sums = |i: usize| {
        let vi = columns.view(i);
        let mut acceleration = Vector::ZERO;
        let mut du = 0.0;
        let mut cfl = vi.smoothing_length / vi.sound_speed;
        let mut density_rate = 0.0;
        for (j, dx) in list.separations(i, domain, &p.position) {
            let reach = support * vi.smoothing_length.max(columns.smoothing_length[j]);
            let Some(r) = distance_within(dx.norm_squared(), reach) else {
                continue;
            };
            let vj = columns.view(j);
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
            let geometry = geometer.pair(
                [i, j],
                [vi.smoothing_length, vj.smoothing_length],
                dv,
                dx,
                r,
            );
            density_rate += vj.mass * dv.dot(geometry.grad_w_i);
            cfl = cfl.min(length / scheme.signal_speed(&vi, &vj, &geometry));
            let pi = dissipation.viscosity.pi(&ViscosityPair {
                dx,
                r,
                dv,
                rho: [vi.density, vj.density],
                c: [vi.sound_speed, vj.sound_speed],
                h: [vi.smoothing_length, vj.smoothing_length],
                strength: [strength_of(i), strength_of(j)],
            });
            // In the frame of the lower index from both sides, so that both
            // see the same bits.
            let pair_shared = if !S::SHARES_PAIRS {
                S::Shared::default()
            } else if i < j {
                scheme.pair_shared(&vi, &vj, &geometry)
            } else {
                scheme.mirror_shared(scheme.pair_shared(&vj, &vi, &geometry.mirrored()))
            };
            let (a, e) = scheme.pair(&vi, &vj, &geometry, pi, &pair_shared);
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
        (acceleration, du, cfl, density_rate / vi.omega)
    };
    let n = p.len();
    let mut output = ForceOutput {
        cfl_time: vec![0.0; n],
        density_rate: vec![0.0; n],
    };
    acceleration
        .par_iter_mut()
        .zip(energy_rate.par_iter_mut())
        .zip(output.cfl_time.par_iter_mut())
        .zip(output.density_rate.par_iter_mut())
        .enumerate()
        .for_each(|(i, (((a, du), cfl), rate))| {
            (*a, *du, *cfl, *rate) = sums(i);
        });
    particles.acceleration = acceleration;
    particles.internal_energy_rate = energy_rate;
    output
}

/// Builds each pair's [`PairGeometry`] from its separation, with the
/// kernel-gradient correction if the density pass computed it: each side's
/// gradient is multiplied by its own `C`, so that the pair terms keep
/// their antisymmetry (momentum and energy are conserved as before).
struct Geometer<'a, K> {
    kernel: K,
    /// Row-major `D x D` per particle, or empty.
    correction: &'a [[f64; 9]],
}

impl<K: Kernel> Geometer<'_, K> {
    /// `C_k g`, or `g` without the correction.
    #[inline(always)]
    fn corrected<const D: usize>(&self, k: usize, g: Vector<D>) -> Vector<D> {
        if self.correction.is_empty() {
            return g;
        }
        let c = &self.correction[k];
        let mut out = Vector::ZERO;
        for a in 0..D {
            out[a] = (0..D).map(|b| c[a * D + b] * g[b]).sum();
        }
        out
    }

    /// The pair `[i, j]` with smoothing lengths `h`, `dv = v_i - v_j`,
    /// `dx = x_i - x_j` and `r = |dx| > 0`, as seen from `i`.
    #[inline(always)]
    fn pair<const D: usize>(
        &self,
        [i, j]: [usize; 2],
        h: [f64; 2],
        dv: Vector<D>,
        dx: Vector<D>,
        r: f64,
    ) -> PairGeometry<D> {
        let unit = dx / r;
        PairGeometry {
            dx,
            r,
            dv,
            grad_w_i: self.corrected(i, unit * self.kernel.dw_dr::<D>(r, h[0])),
            grad_w_j: self.corrected(j, unit * self.kernel.dw_dr::<D>(r, h[1])),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use sph_kernels::CubicSpline;

    /// The geometry that the force pass builds from `j`'s side is the one
    /// from `i`'s side mirrored ([`PairGeometry::mirrored`]), to the bit
    /// but for the sign of a zero, across periodic images and with the
    /// kernel-gradient correction: what lets `gsph` pose each pair's
    /// Riemann problem in its lower index's frame from both sides.
    #[test]
    fn the_geometry_from_the_other_side_is_the_mirrored_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let domain = Domain::<3>::periodic(Vector::ZERO, Vector([1.0, 0.7, 1.3])).unwrap();
        let correction: Vec<[f64; 9]> = (0..2)
            .map(|_| std::array::from_fn(|_| rng.random_range(-2.0..2.0)))
            .collect();
        for correction in [&correction[..], &[]] {
            let geometer = Geometer {
                kernel: CubicSpline,
                correction,
            };
            for _ in 0..5000 {
                let point = |rng: &mut ChaCha8Rng| -> Vector<3> {
                    Vector(std::array::from_fn(|a| {
                        rng.random_range(0.0..1.0) * domain.size()[a]
                    }))
                };
                let (x_i, x_j) = (point(&mut rng), point(&mut rng));
                let (v_i, v_j) = (point(&mut rng), point(&mut rng));
                let h = [rng.random_range(0.05..0.5), rng.random_range(0.05..0.5)];
                let dx = domain.separation(x_i, x_j);
                let r = dx.norm_squared().sqrt();
                let from_i = geometer.pair([0, 1], h, v_i - v_j, dx, r);
                let from_j = geometer.pair(
                    [1, 0],
                    [h[1], h[0]],
                    v_j - v_i,
                    domain.separation(x_j, x_i),
                    r,
                );
                let mirrored = from_i.mirrored();
                assert_eq!(from_j.r.to_bits(), mirrored.r.to_bits());
                for (a, b) in [
                    (from_j.dx, mirrored.dx),
                    (from_j.dv, mirrored.dv),
                    (from_j.grad_w_i, mirrored.grad_w_i),
                    (from_j.grad_w_j, mirrored.grad_w_j),
                ] {
                    assert_eq!(a, b, "{x_i:?} {x_j:?} {h:?}");
                }
            }
        }
    }
}

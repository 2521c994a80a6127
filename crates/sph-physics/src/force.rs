//! The force pass, written once for every scheme.

use crate::conduction::ConductionPair;
use crate::gradients::{Gradients, ParticleGradients};
use crate::scheme::{PairGeometry, ParticleView, Scheme};
use crate::viscosity::ViscosityPair;
use crate::{Derived, Dissipation, distance_within};
use rayon::prelude::*;
use sph_core::{Domain, Particles, Vector};
use sph_kernels::Kernel;
use sph_neighbours::{NeighbourList, PairIndex, row_blocks};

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
            grad_density: self.gradients.map_or(Vector::ZERO, |g| g[k].density),
            grad_pressure: self.gradients.map_or(Vector::ZERO, |g| g[k].pressure),
            grad_velocity: self.gradients.map_or([Vector::ZERO; D], |g| g[k].velocity),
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
    scratch: &mut ForceScratch<S::Shared>,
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
    let prepared: Vec<S::Prepared> = (0..p.len())
        .into_par_iter()
        .map(|i| scheme.prepare_force(i, p, derived))
        .collect();
    let columns = Columns::new(p, derived, gradients, &prepared);
    let support = K::SUPPORT;
    // The kernel-gradient correction, if the density pass computed it: each
    // side's gradient is multiplied by its own C, so that the pair terms
    // keep their antisymmetry (momentum and energy are conserved as before).
    let correction = &derived.gradient_correction;
    let corrected = |k: usize, g: Vector<D>| -> Vector<D> {
        if correction.is_empty() {
            return g;
        }
        let c = &correction[k];
        let mut out = Vector::ZERO;
        for a in 0..D {
            out[a] = (0..D).map(|b| c[a * D + b] * g[b]).sum();
        }
        out
    };
    let geometry_of = |i: usize,
                       j: usize,
                       vi: &ParticleView<D, S::Prepared>,
                       vj: &ParticleView<D, S::Prepared>,
                       dx: Vector<D>,
                       r: f64| {
        let unit = dx / r;
        PairGeometry {
            dx,
            r,
            dv: vi.velocity - vj.velocity,
            grad_w_i: corrected(i, unit * kernel.dw_dr::<D>(r, vi.smoothing_length)),
            grad_w_j: corrected(j, unit * kernel.dw_dr::<D>(r, vj.smoothing_length)),
        }
    };
    // Schemes that share a pair's work: computed once, from the side of the
    // lower index, for every pair inside the support.
    let shared = S::SHARES_PAIRS
        .then(|| {
            SharedStore::new(
                list,
                |i, j, dx: Vector<D>| {
                    let reach =
                        support * columns.smoothing_length[i].max(columns.smoothing_length[j]);
                    let Some(r) = distance_within(dx.norm_squared(), reach) else {
                        return S::Shared::default();
                    };
                    if r == 0.0 {
                        return S::Shared::default();
                    }
                    let (vi, vj) = (columns.view(i), columns.view(j));
                    scheme.pair_shared(&vi, &vj, &geometry_of(i, j, &vi, &vj, dx, r))
                },
                domain,
                &p.position,
                &mut scratch.shared,
            )
        })
        .flatten();
    let sums = |i: usize| {
        let vi = columns.view(i);
        let mut acceleration = Vector::ZERO;
        let mut du = 0.0;
        let mut cfl = vi.smoothing_length / vi.sound_speed;
        let mut density_rate = 0.0;
        for (t, (j, dx)) in list.separations(i, domain, &p.position).enumerate() {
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
            let geometry = geometry_of(i, j, &vi, &vj, dx, r);
            density_rate += vj.mass * dv.dot(geometry.grad_w_i);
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
            let pair_shared = match &shared {
                Some(store) => match store.get(i, t, j) {
                    (value, true) => scheme.mirror_shared(value),
                    (value, false) => value,
                },
                // Not a symmetric list: each side computes it.
                None if S::SHARES_PAIRS => scheme.pair_shared(&vi, &vj, &geometry),
                None => S::Shared::default(),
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

/// What a force pass leaves for the next one: the buffer of the per-pair
/// values ([`Scheme::Shared`]), reused so that a pass writes into memory
/// already mapped instead of faulting in fresh pages (for `gsph`, 8 bytes
/// per list entry in every pass).
#[derive(Debug, Default)]
pub struct ForceScratch<T> {
    shared: Vec<T>,
}

/// A value per pair `(i, j)` with `i < j` of a symmetric neighbour list, at
/// the pair's number in the list's [`PairIndex`].
struct SharedStore<'a, T> {
    index: &'a PairIndex,
    values: &'a [T],
}

/// Rows per parallel work item (fixed, so that nothing depends on the
/// number of threads).
const ROWS_PER_TASK: usize = 256;

impl<'a, T: Copy + Default + Send + Sync> SharedStore<'a, T> {
    /// `value(i, j, x_i - x_j)` for every listed pair with `i < j`, in
    /// parallel (each value depends only on its pair, so the store is the
    /// same for any number of threads), written into `buffer`; `None`,
    /// before any value is computed, if the list is not symmetric (or too
    /// long for `u32` indices).
    fn new<const D: usize>(
        list: &'a NeighbourList,
        value: impl Fn(usize, usize, Vector<D>) -> T + Sync,
        domain: &Domain<D>,
        positions: &[Vector<D>],
        buffer: &'a mut Vec<T>,
    ) -> Option<Self> {
        let index = list.pair_index()?;
        buffer.clear();
        buffer.resize(index.len(), T::default());
        row_blocks(index.offsets(), buffer, ROWS_PER_TASK)
            .into_par_iter()
            .for_each(|(rows, block)| {
                let mut k = 0;
                for i in rows {
                    let x_i = positions[i];
                    for j in index.upper(list, i) {
                        let j = j as usize;
                        block[k] = value(i, j, domain.separation(x_i, positions[j]));
                        k += 1;
                    }
                }
            });
        Some(Self {
            index,
            values: buffer,
        })
    }

    /// The value of the pair of row `i`'s entry `t`, neighbour `j`, and
    /// whether it was stored from `j`'s side (`j < i`).
    #[inline(always)]
    fn get(&self, i: usize, t: usize, j: usize) -> (T, bool) {
        let (k, mirrored) = self.index.get(i, t, j);
        (self.values[k], mirrored)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use sph_neighbours::{BruteForce, NeighbourSearch};

    #[test]
    fn the_shared_store_gives_each_pair_one_value_from_both_sides() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let domain = Domain::<2>::periodic(Vector::ZERO, Vector::splat(1.0)).unwrap();
        let x: Vec<Vector<2>> = (0..300)
            .map(|_| Vector([rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)]))
            .collect();
        let radii: Vec<f64> = (0..x.len()).map(|_| rng.random_range(0.05..0.15)).collect();
        let list = BruteForce.symmetric(&domain, &x, &radii).unwrap();
        // A buffer left by an earlier pass, longer than this one needs.
        let mut buffer = vec![(7, 7, 7.0); list.total()];
        let store = SharedStore::new(
            &list,
            |i, j, dx: Vector<2>| (i, j, dx[0]),
            &domain,
            &x,
            &mut buffer,
        )
        .unwrap();
        let mut pairs = 0;
        for i in 0..list.len() {
            for (t, (j, dx)) in list.separations(i, &domain, &x).enumerate() {
                let ((a, b, stored_dx), mirrored) = store.get(i, t, j);
                assert_eq!(mirrored, j < i);
                assert_eq!((a, b), (i.min(j), i.max(j)));
                // Stored from the lower index's side: x_a - x_b.
                let expected = if mirrored { -dx[0] } else { dx[0] };
                assert_eq!(stored_dx, expected);
                pairs += 1;
            }
        }
        assert_eq!(pairs, list.total());
        assert_eq!(store.values.len(), list.total() / 2);
        // Gather lists with unequal radii are not symmetric: no store.
        let gather = BruteForce.gather(&domain, &x, &radii).unwrap();
        let mut buffer = Vec::new();
        assert!(
            SharedStore::new(&gather, |_, _, _: Vector<2>| 0.0, &domain, &x, &mut buffer).is_none()
        );
    }
}

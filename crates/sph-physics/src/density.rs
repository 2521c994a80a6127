//! Density by gather summation with a smoothing length consistent with it.
//!
//! For each particle the density and smoothing length solve together
//! (lecture notes, "Smoothing length consistent with density"; Price 2012,
//! section 2.5):
//!
//! ```text
//! rho_i = sum_j m_j W(|x_i - x_j|, h_i)        (j includes i: the self term m_i W(0, h_i))
//! h_i   = eta (m_i / rho_i)^(1/D)
//! ```
//!
//! i.e. the root of `g(h) = rho(h) - m_i (eta / h)^D`, found by
//! Newton-Raphson with `g'(h) = sum_j m_j dW/dh + D m_i eta^D / h^(D+1)`,
//! safeguarded by bisection on a bracket (`g < 0` for small `h`, where the
//! self term alone falls short of `m_i (eta/h)^D`; `g >= 0` at the largest
//! `h` the neighbour list covers). The grad-h factor (Price 2012, eq. 27)
//!
//! ```text
//! Omega_i = 1 - (dh_i/drho_i) sum_j m_j dW_ij/dh_i = 1 + h_i / (D rho_i) sum_j m_j dW_ij/dh_i
//! ```
//!
//! comes out of the same sums. The alternative mode fixes the number of
//! neighbours instead: `h_i` puts the support radius half-way between the
//! `N`-th and `(N+1)`-th nearest neighbour (then `Omega_i = 1`: `h` does not
//! follow `rho`).
//!
//! A scheme may ask for a second sum over the same neighbours at the solved
//! `h` ([`DensitySum`]): DISPH's energy density
//! `q_i = sum_j m_j u_j W(|x_i - x_j|, h_i)` and its derivative `dq_i/dh_i`
//! (Saitoh & Makino 2013, eq. 12; Hopkins 2013, section 2.2.2).

use crate::{Derived, distance_within, surely_beyond};
use rayon::prelude::*;
use sph_core::{Domain, Particles, Vector};
use sph_kernels::Kernel;
use sph_neighbours::{NeighbourError, NeighbourList, NeighbourSearch};

/// How the smoothing length is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SmoothingLength {
    /// `h_i = eta (m_i / rho_i)^(1/D)`, solved with the density.
    FromDensity {
        /// `eta` (see the kernel's recommended value).
        eta: f64,
    },
    /// `h_i` such that exactly `count` neighbours lie inside the support.
    FixedNeighbours {
        /// The number of neighbours (the particle itself not counted).
        count: usize,
    },
}

/// What the density loop sums besides the mass density (the scheme's choice,
/// [`crate::Scheme::DENSITY_SUM`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DensitySum {
    /// `rho_i = sum_j m_j W_ij(h_i)` only.
    Mass,
    /// Also the energy density `q_i = sum_j m_j u_j W_ij(h_i)` and
    /// `dq_i/dh_i` ([`Derived::energy_density`], [`Derived::energy_density_dh`];
    /// the derivative is 0 when `h` does not follow the density).
    MassAndEnergy,
}

/// Parameters of the density pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DensityParameters {
    /// The mode for `h`.
    pub smoothing_length: SmoothingLength,
    /// Relative tolerance on `h` (default 1e-10; the issue's minimum is 1e-6).
    pub tolerance: f64,
    /// Relative margin by which the neighbour search radius exceeds the
    /// support of the current `h`, so that `h` can grow without a new search
    /// (default 0.25).
    pub search_margin: f64,
    /// Whether to compute `div v`, `|curl v|` and the shear
    /// ([`Derived::div_v`], [`Derived::curl_v`], [`Derived::shear_v`]),
    /// which only the Balsara factor and the viscosity switches read
    /// ([`crate::Dissipation::needs_velocity_gradients`]); without them
    /// the pass skips a loop over the neighbours and empties those fields.
    pub velocity_gradients: bool,
    /// Whether to compute the kernel-gradient correction
    /// ([`Derived::gradient_correction`]) that the force pass applies to
    /// every `grad W`: the inverse of
    ///
    /// ```text
    /// M_i = sum_j (m_j / rho_j) (x_j - x_i) ⊗ grad_i W(x_ij, h_i),
    /// ```
    ///
    /// which makes the gradient of a linear field exact on any particle
    /// arrangement (Bonet & Lok 1999, eq. 45); not where a shock or a
    /// contact lies in the support ([`CORRECTION_CONTRAST`]). On a lattice deformed along
    /// one axis, as in a planar shock tube in 2D or 3D, `M` is not the
    /// identity (M6 at `eta = 1` on a close-packed lattice stretched 2.35
    /// times: `M_xx = 0.91`) and the uncorrected pressure force is that much
    /// too weak (docs/validation/findings.md).
    pub gradient_correction: bool,
}

impl DensityParameters {
    /// Density-consistent `h` with the given `eta`, tolerance 1e-10, margin
    /// 0.25, with the velocity gradients.
    pub fn from_eta(eta: f64) -> Self {
        Self {
            smoothing_length: SmoothingLength::FromDensity { eta },
            tolerance: 1e-10,
            search_margin: 0.25,
            velocity_gradients: true,
            gradient_correction: false,
        }
    }
}

/// Why the density pass failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DensityError {
    /// The neighbour search refused its input.
    #[error(transparent)]
    Neighbours(#[from] NeighbourError),
    /// Newton-Raphson with bisection did not reach the tolerance.
    #[error("the smoothing length of particle {id} did not converge (last h = {h})")]
    NoConvergence {
        /// Stable id of the particle.
        id: u64,
        /// The last iterate.
        h: f64,
    },
    /// `eta` is too small for any `h` to satisfy `h = eta (m/rho)^(1/D)`:
    /// the self-contribution alone exceeds the target.
    #[error(
        "eta = {eta} is too small for this kernel in {dimension}D: it must exceed {minimum:.4} \
         (the particle's own kernel contribution alone exceeds m (eta/h)^D)"
    )]
    EtaTooSmall {
        /// The value given.
        eta: f64,
        /// The dimension.
        dimension: usize,
        /// The smallest valid value, `(sigma_D f(0))^(1/D)`.
        minimum: f64,
    },
    /// There are not enough particles for the neighbour number asked.
    #[error("{count} neighbours were asked for, but there are only {particles} particles")]
    TooFewParticles {
        /// The neighbour number asked for.
        count: usize,
        /// The number of particles.
        particles: usize,
    },
    /// The smoothing length would need a support larger than half a periodic
    /// box (too few particles across it).
    #[error(
        "particle {id} needs a smoothing length whose support exceeds half the periodic box; \
         use more particles across the box or a smaller eta"
    )]
    SupportTooLarge {
        /// Stable id of the particle.
        id: u64,
    },
}

/// What a density pass reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DensityStats {
    /// Rounds of solving (1 unless some `h` outgrew its neighbour list).
    pub searches: usize,
    /// Neighbour searches made (0 when the candidate lists covered every `h`).
    pub searches_made: usize,
    /// The largest number of iterations any particle needed.
    pub max_iterations: usize,
}

/// Where the solve of one particle stands in [`density_pass`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Status {
    /// To be solved in this round.
    Pending,
    /// Solved.
    Done,
    /// The root lies beyond the listed neighbours.
    NeedsLarger,
    /// The iteration failed.
    Failed,
}

enum Solve {
    Done {
        h: f64,
        rho: f64,
        omega: f64,
        iterations: usize,
    },
    /// The root lies beyond the listed neighbours: search again with at
    /// least this `h`.
    NeedsLarger(f64),
    Failed(f64),
}

/// Computes `rho_i`, `h_i` and `Omega_i` of every particle, then the
/// velocity divergence, curl and shear at the new `h` and, if `sum` asks for
/// it, the energy density (written to `derived`); the EOS is not applied
/// here.
///
/// `candidates`, if given, are lists that hold every neighbour of `i` within
/// `covered[i]` (e.g. Verlet lists, `sph_neighbours::VerletLists::coverage`):
/// particles whose `h` they cover need no new search.
#[allow(clippy::too_many_arguments)]
pub fn density_pass<K: Kernel, S: NeighbourSearch<D>, const D: usize>(
    kernel: K,
    search: &S,
    domain: &Domain<D>,
    particles: &mut Particles<D>,
    derived: &mut Derived,
    parameters: &DensityParameters,
    sum: DensitySum,
    candidates: Option<(&NeighbourList, &[f64])>,
) -> Result<DensityStats, DensityError> {
    let n = particles.len();
    if let SmoothingLength::FromDensity { eta } = parameters.smoothing_length {
        let minimum = kernel.minimum_eta::<D>();
        if !(eta > minimum) {
            return Err(DensityError::EtaTooSmall {
                eta,
                dimension: D,
                minimum,
            });
        }
    }
    if let SmoothingLength::FixedNeighbours { count } = parameters.smoothing_length
        && count + 1 >= n
    {
        return Err(DensityError::TooFewParticles {
            count,
            particles: n,
        });
    }
    let half_period = (0..D)
        .filter_map(|a| domain.period(a))
        .fold(f64::INFINITY, f64::min)
        * 0.5;
    let support = K::SUPPORT;
    // Per particle, through the rounds: the guess for `h`, replaced by the
    // solution once found (and by the next guess where the list fell
    // short), the density found, and where its solve stands. Written in
    // place by the parallel solve: 17 bytes per particle (an array of
    // results per round, the pending indices and the radii of the given
    // lists were 96).
    let mut h_new: Vec<f64> = particles.smoothing_length.clone();
    let mut rho_new: Vec<f64> = vec![0.0; n];
    let mut status = vec![Status::Pending; n];
    derived.omega.resize(n, 1.0);
    let mut pending = n;
    let mut stats = DensityStats::default();
    let mut list = NeighbourList::default();
    let mut searched: Vec<f64> = Vec::new();
    while pending > 0 {
        stats.searches += 1;
        if stats.searches > 30 {
            let i = status
                .iter()
                .position(|&s| s == Status::Pending)
                .unwrap_or(0);
            return Err(DensityError::NoConvergence {
                id: particles.id[i],
                h: h_new[i],
            });
        }
        let given = candidates.filter(|_| stats.searches == 1);
        if given.is_none() {
            stats.searches_made += 1;
            // The particles already solved are searched at their solved
            // `h`, so that the last lists cover every particle's `h` (the
            // passes after the solve read them).
            searched = h_new
                .iter()
                .map(|&h| (support * h * (1.0 + parameters.search_margin)).min(half_period))
                .collect();
            list = search.gather(domain, &particles.position, &searched)?;
        }
        // The radius that the lists of this round cover around `i`.
        let radius = |i: usize| match given {
            Some((_, covered)) => covered[i].min(half_period),
            None => searched[i],
        };
        let p = &*particles;
        let current: &NeighbourList = given.map_or(&list, |(l, _)| l);
        let iterations = h_new
            .par_iter_mut()
            .zip(rho_new.par_iter_mut())
            .zip(derived.omega.par_iter_mut())
            .zip(status.par_iter_mut())
            .enumerate()
            .filter(|(_, (_, status))| **status == Status::Pending)
            .map_init(
                Candidates::default,
                |pairs, (i, (((h, rho), omega), status))| {
                    let h_max = radius(i) / support;
                    match solve_one::<K, D>(domain, p, current, i, h_max, *h, parameters, pairs) {
                        Solve::Done {
                            h: solved,
                            rho: density,
                            omega: factor,
                            iterations,
                        } => {
                            (*h, *rho, *omega, *status) = (solved, density, factor, Status::Done);
                            iterations
                        }
                        Solve::NeedsLarger(larger) => {
                            (*h, *status) = (larger, Status::NeedsLarger);
                            0
                        }
                        Solve::Failed(last) => {
                            (*h, *status) = (last, Status::Failed);
                            0
                        }
                    }
                },
            )
            .max()
            .unwrap_or(0);
        stats.max_iterations = stats.max_iterations.max(iterations);
        // In index order, as the errors were always reported.
        pending = 0;
        for (i, s) in status.iter_mut().enumerate() {
            match *s {
                Status::NeedsLarger => {
                    if given.is_none() && radius(i) >= half_period {
                        // The search already covers half the box.
                        return Err(DensityError::SupportTooLarge {
                            id: particles.id[i],
                        });
                    }
                    *s = Status::Pending;
                    pending += 1;
                }
                Status::Failed => {
                    return Err(DensityError::NoConvergence {
                        id: particles.id[i],
                        h: h_new[i],
                    });
                }
                Status::Pending | Status::Done => {}
            }
        }
    }
    drop(status);
    drop(searched);
    particles.smoothing_length = h_new;
    particles.density = rho_new;
    // The last lists used cover every particle's h: the given ones if no
    // search was needed, else the last search (made with every solved h).
    let last: &NeighbourList = match candidates {
        Some((l, _)) if stats.searches_made == 0 => l,
        _ => &list,
    };
    let h_follows_density = matches!(
        parameters.smoothing_length,
        SmoothingLength::FromDensity { .. }
    );
    if parameters.velocity_gradients {
        velocity_gradients(kernel, domain, particles, derived, last);
    } else {
        // Nothing reads them then; released rather than kept stale (24
        // bytes per particle in 3D).
        derived.div_v = Vec::new();
        derived.curl_v = Vec::new();
        derived.shear_v = Vec::new();
    }
    if parameters.gradient_correction {
        derived.gradient_correction =
            gradient_correction_pass(kernel, domain, particles, last, CORRECTION_CONTRAST);
    } else {
        derived.gradient_correction.clear();
    }
    match sum {
        DensitySum::Mass => {
            derived.energy_density.clear();
            derived.energy_density_dh.clear();
        }
        DensitySum::MassAndEnergy => {
            energy_density(kernel, domain, particles, derived, last, h_follows_density);
        }
    }
    Ok(stats)
}

/// The candidates of one particle's density sum, as two arrays (scratch
/// space reused between particles).
#[derive(Default)]
struct Candidates {
    distance: Vec<f64>,
    mass: Vec<f64>,
}

/// Independent partial sums of [`Candidates::sums`]: the additions of one
/// lane do not wait for the others' (3% fewer instructions than one sum;
/// the compiler packs only part of the loop into vector instructions). The
/// lanes are fixed, so the result does not depend on the number of threads.
const LANES: usize = 4;

impl Candidates {
    #[inline]
    fn clear(&mut self) {
        self.distance.clear();
        self.mass.clear();
    }

    #[inline]
    fn push(&mut self, r: f64, m: f64) {
        self.distance.push(r);
        self.mass.push(m);
    }

    /// `sum_j m_j f(q_j)` and `sum_j m_j (D f + q f')(q_j)` with
    /// `q_j = r_j / h` ([`Kernel::density_terms`]), in [`LANES`] partial
    /// sums added at the end.
    #[inline(always)]
    fn sums<K: Kernel, const D: usize>(&self, inv_h: f64) -> (f64, f64) {
        let mut f = [0.0; LANES];
        let mut g = [0.0; LANES];
        let r = self.distance.chunks_exact(LANES);
        let m = self.mass.chunks_exact(LANES);
        let (r_rest, m_rest) = (r.remainder(), m.remainder());
        for (r, m) in r.zip(m) {
            for k in 0..LANES {
                let (fk, gk) = K::density_terms::<D>(r[k] * inv_h);
                f[k] += m[k] * fk;
                g[k] += m[k] * gk;
            }
        }
        for (k, (&r, &m)) in r_rest.iter().zip(m_rest).enumerate() {
            let (fk, gk) = K::density_terms::<D>(r * inv_h);
            f[k] += m * fk;
            g[k] += m * gk;
        }
        ((f[0] + f[1]) + (f[2] + f[3]), (g[0] + g[1]) + (g[2] + g[3]))
    }
}

/// Solves for `h_i` using the neighbours of `i` in `list`, which cover every
/// `j` within `support * h_max`; `pairs` is scratch space (reused between
/// particles, so that the pass does not allocate per particle).
#[allow(clippy::too_many_arguments)]
fn solve_one<K: Kernel, const D: usize>(
    domain: &Domain<D>,
    p: &Particles<D>,
    list: &NeighbourList,
    i: usize,
    h_max: f64,
    h_guess: f64,
    parameters: &DensityParameters,
    pairs: &mut Candidates,
) -> Solve {
    if !(h_max > 0.0) {
        // The list covers nothing around i (e.g. a candidate list whose
        // coverage is used up): search.
        return Solve::NeedsLarger(h_guess);
    }
    let m_i = p.mass[i];
    // Only the candidates inside the largest support the list covers can
    // contribute (the margin keeps every pair whose kernel is not exactly
    // zero, whatever the rounding of r^2).
    let reach2 = (K::SUPPORT * h_max).powi(2) * (1.0 + 1e-9);
    pairs.clear();
    for (j, dx) in list.separations(i, domain, &p.position) {
        let r2 = dx.norm_squared();
        if r2 < reach2 {
            pairs.push(r2.sqrt(), p.mass[j]);
        }
    }
    let pairs = &*pairs;
    // rho(h) and d rho / dh, self term included.
    // rho(h) = sigma/h^D sum_j m_j f(q_j) and
    // d rho/dh = -sigma/h^(D+1) sum_j m_j (D f + q f')(q_j), self term
    // included: one shape evaluation per neighbour, the factors once.
    let sums = |h: f64| {
        let inv_h = 1.0 / h;
        let (sum_f, sum_g) = pairs.sums::<K, D>(inv_h);
        let (f0, g0) = K::density_terms::<D>(0.0);
        let scale = K::scale::<D>(h);
        (
            scale * (m_i * f0 + sum_f),
            -scale * inv_h * (m_i * g0 + sum_g),
        )
    };
    match parameters.smoothing_length {
        SmoothingLength::FixedNeighbours { count } => {
            let mut distances: Vec<f64> = pairs.distance.clone();
            // The list holds every j within support * h_max; if fewer than
            // count + 1 are that close, the (count+1)-th nearest may be farther.
            let inside = distances
                .iter()
                .filter(|&&r| r < K::SUPPORT * h_max)
                .count();
            if inside < count + 1 {
                return Solve::NeedsLarger(h_max * 1.5);
            }
            distances.sort_unstable_by(f64::total_cmp);
            let h = 0.5 * (distances[count - 1] + distances[count]) / K::SUPPORT;
            let (rho, _) = sums(h);
            Solve::Done {
                h,
                rho,
                omega: 1.0,
                iterations: 1,
            }
        }
        SmoothingLength::FromDensity { eta } => {
            let eta_d = eta.powi(D as i32);
            let g = |h: f64| {
                let (rho, drho) = sums(h);
                let target = m_i * eta_d / h.powi(D as i32);
                (rho - target, drho + D as f64 * target / h, rho, drho)
            };
            // The root is bracketed by (0, h_max) if g(h_max) >= 0; that is
            // checked only when an iterate would leave the bracket upwards
            // (where the root may lie beyond what the list covers), which a
            // guess from the last step rarely does.
            let mut max_checked = false;
            let (mut lo, mut hi) = (0.0f64, h_max);
            let mut h = h_guess.clamp(1e-3 * h_max, h_max);
            for iteration in 1..=200 {
                let (gh, dg, rho, drho) = g(h);
                if gh < 0.0 {
                    lo = h;
                } else {
                    hi = h;
                }
                let mut next = h - gh / dg;
                // A Newton step below the tolerance is convergence, tested
                // before the bracket: at the root, g may round to either
                // side of zero, so the step can land on the end of the
                // bracket just set to h, which is no reason to bisect (that
                // took up to 20 more evaluations for one particle in ten).
                let converged = (next - h).abs() <= parameters.tolerance * h;
                let inside = next > lo && next < hi;
                if !(converged || inside) {
                    if hi == h_max && !max_checked {
                        max_checked = true;
                        let below = if h == h_max {
                            gh < 0.0
                        } else {
                            g(h_max).0 < 0.0
                        };
                        if below {
                            return Solve::NeedsLarger(h_max * 1.5);
                        }
                    }
                    next = 0.5 * (lo + hi);
                }
                if converged || (next - h).abs() <= parameters.tolerance * h {
                    let omega = 1.0 + h / (D as f64 * rho) * drho;
                    return Solve::Done {
                        h,
                        rho,
                        omega,
                        iterations: iteration,
                    };
                }
                h = next;
            }
            Solve::Failed(h)
        }
    }
}

/// `q_i = sum_j m_j u_j W_ij(h_i)` (self term included) and
/// `dq_i/dh_i = sum_j m_j u_j dW_ij/dh_i` (0 unless `h` follows the density,
/// where it enters DISPH's grad-h terms).
fn energy_density<K: Kernel, const D: usize>(
    kernel: K,
    domain: &Domain<D>,
    p: &Particles<D>,
    derived: &mut Derived,
    list: &NeighbourList,
    h_follows_density: bool,
) {
    let n = p.len();
    derived.energy_density.resize(n, 0.0);
    derived.energy_density_dh.resize(n, 0.0);
    derived
        .energy_density
        .par_iter_mut()
        .zip(derived.energy_density_dh.par_iter_mut())
        .enumerate()
        .for_each(|(i, (q_i, dq_i))| {
            let h = p.smoothing_length[i];
            let x_i = p.mass[i] * p.internal_energy[i];
            let mut q = x_i * kernel.w::<D>(0.0, h);
            let mut dq = x_i * kernel.dw_dh::<D>(0.0, h);
            for (j, dx) in list.separations(i, domain, &p.position) {
                let Some(r) = distance_within(dx.norm_squared(), K::SUPPORT * h) else {
                    continue;
                };
                let x_j = p.mass[j] * p.internal_energy[j];
                q += x_j * kernel.w::<D>(r, h);
                dq += x_j * kernel.dw_dh::<D>(r, h);
            }
            (*q_i, *dq_i) = (q, if h_follows_density { dq } else { 0.0 });
        });
}

/// `div v_i`, `|curl v_i|` and the norm of the shear from the velocity
/// The neighbours `j` of `i` in `list` inside `i`'s support, other than
/// those at `i`'s position, with `x_i - x_j`, `r` and `dW/dr(r, h_i)`: the
/// loop of the passes that sum over `grad_i W(x_ij, h_i)`.
fn kernel_slopes<'a, K: Kernel, const D: usize>(
    kernel: K,
    domain: &'a Domain<D>,
    p: &'a Particles<D>,
    list: &'a NeighbourList,
    i: usize,
) -> impl Iterator<Item = (usize, Vector<D>, f64, f64)> + 'a {
    let h = p.smoothing_length[i];
    list.separations(i, domain, &p.position)
        .filter_map(move |(j, dx)| {
            // Beyond the support dW/dr is 0: those are dropped below anyway.
            let r2 = dx.norm_squared();
            if surely_beyond(r2, K::SUPPORT * h) {
                return None;
            }
            let r = r2.sqrt();
            if r == 0.0 {
                return None;
            }
            let dw = kernel.dw_dr::<D>(r, h);
            (dw != 0.0).then_some((j, dx, r, dw))
        })
}

/// The largest correction the force pass applies: where `M_i` has a
/// diagonal entry outside `[1/LIMIT, LIMIT]` or a determinant below
/// `LIMIT^-D` (a particle near a vacuum or a free surface, whose
/// neighbours lie on one side), `C_i` is the identity instead. In the bulk
/// of a flow `M_i` is within 15% of the identity (docs/kernels.md).
pub const CORRECTION_LIMIT: f64 = 2.0;

/// Where the densities of a particle's neighbours span more than this
/// factor (a shock or a contact inside its support), its `C_i` is the
/// identity: there `M_i` measures the jump, not the particles'
/// arrangement, and correcting it made strong shocks worse, in 1D too
/// (the 1D blast at 200 with `sph`: L1(rho) 0.246 corrected everywhere,
/// 0.160 with this limit, 0.161 uncorrected), while 2D Sod, whose
/// rarefaction is smooth, keeps the gain (L1(rho) at 400: 1.62e-3 with
/// the limit, 2.05e-3 without, 4.99e-3 uncorrected;
/// docs/validation/findings.md).
pub const CORRECTION_CONTRAST: f64 = 1.5;

/// `C_i = M_i^-1` with `M_i = sum_j V_j (x_j - x_i) ⊗ grad_i W(x_ij, h_i)`,
/// `V_j = m_j / rho_j` ([`DensityParameters::gradient_correction`]), for
/// [`Derived::gradient_correction`]; the identity where `M_i` is far from
/// it ([`CORRECTION_LIMIT`]) or where the densities of `i` and its
/// neighbours span more than `contrast` (the density pass passes
/// [`CORRECTION_CONTRAST`]). `M_i` is symmetric (`grad_i W` is along
/// `x_i - x_j`). The density pass calls it after the densities are final;
/// `list` may hold candidates beyond the support.
pub fn gradient_correction_pass<K: Kernel, const D: usize>(
    kernel: K,
    domain: &Domain<D>,
    p: &Particles<D>,
    list: &NeighbourList,
    contrast: f64,
) -> Vec<[f64; 9]> {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let mut m = [[0.0; D]; D];
            let (mut lowest, mut highest) = (p.density[i], p.density[i]);
            for (j, dx, r, dw) in kernel_slopes(kernel, domain, p, list, i) {
                lowest = lowest.min(p.density[j]);
                highest = highest.max(p.density[j]);
                // (x_j - x_i)_a (grad_i W)_b = -dx_a dx_b dW/dr / r.
                let weight = -p.mass[j] / p.density[j] * dw / r;
                for a in 0..D {
                    for b in 0..D {
                        m[a][b] += weight * dx[a] * dx[b];
                    }
                }
            }
            // Padded to 3 x 3 with the identity: the same determinant and the
            // same inverse in the D x D block.
            let mut padded = padded_identity();
            for a in 0..D {
                padded[a][..D].copy_from_slice(&m[a]);
            }
            let usable = (0..D)
                .all(|a| (1.0 / CORRECTION_LIMIT..=CORRECTION_LIMIT).contains(&m[a][a]))
                && determinant(&padded) >= CORRECTION_LIMIT.powi(-(D as i32))
                && highest <= contrast * lowest;
            let c = invert(&padded)
                .filter(|_| usable)
                .unwrap_or_else(padded_identity);
            let mut out = [0.0; 9];
            for a in 0..D {
                out[a * D..(a + 1) * D].copy_from_slice(&c[a][..D]);
            }
            out
        })
        .collect()
}

fn padded_identity() -> [[f64; 3]; 3] {
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
}

/// The determinant of a 3 x 3 matrix.
fn determinant(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// The inverse of a 3 x 3 matrix by cofactors; `None` if it is singular or
/// not finite.
fn invert(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let det = determinant(m);
    if !det.is_finite() || det == 0.0 {
        return None;
    }
    let mut c = [[0.0; 3]; 3];
    for (a, row) in c.iter_mut().enumerate() {
        for (b, entry) in row.iter_mut().enumerate() {
            // The cofactor of m[b][a] (the adjugate is the transposed
            // cofactor matrix); the cyclic indices carry its sign.
            let (r0, r1) = ((b + 1) % 3, (b + 2) % 3);
            let (c0, c1) = ((a + 1) % 3, (a + 2) % 3);
            *entry = (m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]) / det;
        }
    }
    Some(c)
}

/// gradient `dv_a/dx_b = 1/(Omega_i rho_i) sum_j m_j (v_j - v_i)_a d_b W_ij(h_i)`
/// (Price 2012, eq. 33 with the grad-h factor), for the Balsara and
/// Cullen & Dehnen switches. The shear is the traceless symmetric part
/// `S_ab = (d_b v_a + d_a v_b)/2 - delta_ab div v / D`, its norm
/// `sqrt(sum_ab S_ab^2)`.
fn velocity_gradients<K: Kernel, const D: usize>(
    kernel: K,
    domain: &Domain<D>,
    p: &Particles<D>,
    derived: &mut Derived,
    list: &NeighbourList,
) {
    let n = p.len();
    let Derived {
        omega,
        div_v,
        curl_v,
        shear_v,
        ..
    } = derived;
    div_v.resize(n, 0.0);
    curl_v.resize(n, 0.0);
    shear_v.resize(n, 0.0);
    // Written in place (an array of the results was 24 bytes per particle
    // beside the lists).
    div_v
        .par_iter_mut()
        .zip(curl_v.par_iter_mut())
        .zip(shear_v.par_iter_mut())
        .enumerate()
        .for_each(|(i, ((div, curl), shear))| {
            let mut gradient = [[0.0; D]; D];
            for (j, dx, r, dw) in kernel_slopes(kernel, domain, p, list, i) {
                let grad_w: Vector<D> = dx * (dw / r);
                let dv = p.velocity[j] - p.velocity[i];
                for a in 0..D {
                    for b in 0..D {
                        gradient[a][b] += p.mass[j] * dv[a] * grad_w[b];
                    }
                }
            }
            let norm = 1.0 / (omega[i] * p.density[i]);
            let divergence = (0..D).map(|a| gradient[a][a]).sum::<f64>() * norm;
            let mut curl2 = 0.0;
            for a in 0..D {
                for b in a + 1..D {
                    curl2 += (gradient[b][a] - gradient[a][b]).powi(2);
                }
            }
            let mut shear2 = 0.0;
            for a in 0..D {
                for b in 0..D {
                    let mut s = 0.5 * (gradient[a][b] + gradient[b][a]) * norm;
                    if a == b {
                        s -= divergence / D as f64;
                    }
                    shear2 += s * s;
                }
            }
            (*div, *curl, *shear) = (divergence, curl2.sqrt() * norm, shear2.sqrt());
        });
}

#[cfg(test)]
mod correction_tests {
    use super::{determinant, invert};

    #[test]
    fn the_inverse_times_the_matrix_is_the_identity() {
        let m = [[2.0, 0.3, -0.1], [0.3, 1.1, 0.2], [-0.1, 0.2, 0.7]];
        let c = invert(&m).unwrap();
        for a in 0..3 {
            for b in 0..3 {
                let product: f64 = (0..3).map(|k| c[a][k] * m[k][b]).sum();
                let expected = if a == b { 1.0 } else { 0.0 };
                assert!((product - expected).abs() < 1e-14, "({a}, {b}): {product}");
            }
        }
        // A 2 x 2 block padded with the identity keeps its own inverse.
        let padded = [[2.0, 1.0, 0.0], [1.0, 3.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(determinant(&padded), 5.0);
        let c = invert(&padded).unwrap();
        assert!((c[0][0] - 0.6).abs() < 1e-15 && (c[0][1] + 0.2).abs() < 1e-15);
        assert!((c[1][1] - 0.4).abs() < 1e-15 && c[2][2] == 1.0);
        assert!(invert(&[[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]]).is_none());
    }
}

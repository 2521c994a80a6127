//! Glass-like particle arrangements for a prescribed density: the
//! `problem.lattice = "glass"` start.
//!
//! A lattice imprints its axes on a flow (the Sedov shock runs ahead along
//! them, `docs/validation/findings.md`); a glass has no preferred
//! direction. The glass is made the classic way, by moving the particles
//! with SPH pressure forces alone and keeping no velocity from one step to
//! the next (an overdamped evolution: the "glass" of cosmological initial
//! conditions, White 1996; reviewed by Diehl et al. 2015, PASA 32, e048,
//! sect. 3; with a pseudo-pressure for a prescribed density as in the
//! particle packing of Colagrossi et al. 2012, Comput. Phys. Commun. 183,
//! 1641), under the pseudo-pressure
//!
//! ```text
//! P_i = rho_i / rho_t(x_i),        a_i = -sum_j m_j [P_i/(Omega_i rho_i^2) grad W_ij(h_i)
//!                                                 + P_j/(Omega_j rho_j^2) grad W_ij(h_j)],
//! x_i <- x_i + (C^2 / 2) s_i^2 rho_t(x_i) a_i,        s_i = h_i / eta = (m / rho_i)^(1/D),
//! ```
//!
//! with `rho_t` the target density and `rho_i` the SPH density (grad-h
//! form, [`sph_physics::scheme::GradhSph`]'s force pass). The shift is
//! `a dt^2 / 2` for the Courant step `dt = C s / c` of the sound speed
//! `c^2 = P_i / rho_i = 1 / rho_t`, over the local spacing `s` rather than
//! `h`: the stiffest modes are at the spacing, and a step in `h` would be
//! `eta^2` times larger for the wide kernels. `P` is uniform only where `rho_i =
//! rho_t(x_i)`, so the particles settle where the SPH density is the
//! target; what force is left is SPH's zeroth-order error, which the
//! settling also minimises: the particles end in a disordered, nearly
//! force-free arrangement, a glass.
//!
//! The start is the problem's own lattice (so the mass per region is the
//! problem's), each point displaced by a uniform random amount of up to
//! half its local spacing `(m / rho_t)^(1/D)` along each axis, far enough
//! that the lattice's order is gone (a lattice is itself force-free and
//! would not move; in the pairing study, `docs/validation/pairing.md`, the
//! Wendland kernels keep a lattice displaced by 0.05 spacings at 0.83-0.99
//! spacings apart).
//!
//! Relaxing is slow next to the set-up (hundreds of density and force
//! passes), so each glass is written to a cache directory and read back
//! when the same inputs come again: the file name holds the region, the
//! dimension, the kernel, the particle count and a 64-bit FNV-1a hash of
//! everything the relaxation reads (its settings, `eta`, the mass, the
//! box, the start points and the target density there).

use crate::uniform::uniform_pm1;
use crate::{Definition, SetupError};
use sph_core::{Domain, Particles, Vector};
use sph_kernels::Kernel;
use sph_neighbours::{NeighbourSearch, Search};
use sph_physics::density::DensityParameters;
use sph_physics::scheme::GradhSph;
use sph_physics::viscosity::ArtificialViscosity;
use sph_physics::{CflLength, DensitySum, Derived, Dissipation, density_pass, force_pass};
use std::path::{Path, PathBuf};

/// One region of a problem to arrange: equal-mass particles filling a
/// periodic box (the problem's box, or one side of a tube or contact) at a
/// target density.
pub struct Region<'a, const D: usize> {
    /// A short name for the cache file (`sedov`, `shock_tube-left`).
    pub name: &'static str,
    /// The lattice points, the start.
    pub points: Vec<Vector<D>>,
    /// The particle mass.
    pub mass: f64,
    /// The periodic box the points fill.
    pub domain: Domain<D>,
    /// The target density `rho_t(x)`.
    pub density: &'a (dyn Fn(Vector<D>) -> f64 + Sync),
}

/// How a problem's points are laid out: each problem builds its lattice
/// and hands every region to [`Arrange::arrange`], which gives the points
/// the particles are put at.
pub trait Arrange<const D: usize> {
    /// The points for `region`.
    fn arrange(&mut self, region: Region<'_, D>) -> Result<Vec<Vector<D>>, SetupError>;

    /// Whether the points are the lattice's (the problems that cannot be
    /// arranged otherwise accept only this).
    fn is_lattice(&self) -> bool {
        false
    }
}

/// The `problem.lattice` value of the glass start.
pub const GLASS: &str = "glass";

/// `Ok(())` if `place` keeps the lattice, else the error that `P` has no
/// other start ([`Definition::NO_GLASS`]).
pub(crate) fn only_lattice<P: Definition, const D: usize>(
    place: &impl Arrange<D>,
) -> Result<(), SetupError> {
    match P::NO_GLASS {
        Some(why) if !place.is_lattice() => Err(SetupError::NoGlass {
            problem: P::KIND,
            why,
        }),
        _ => Ok(()),
    }
}

/// The lattice itself: [`Arrange`] that returns the points unchanged.
#[derive(Clone, Copy, Debug, Default)]
pub struct LatticeStart;

impl<const D: usize> Arrange<D> for LatticeStart {
    fn arrange(&mut self, region: Region<'_, D>) -> Result<Vec<Vector<D>>, SetupError> {
        Ok(region.points)
    }

    fn is_lattice(&self) -> bool {
        true
    }
}

/// The relaxation's numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlassSettings {
    /// The most relaxation steps.
    pub max_steps: usize,
    /// The Courant number `C` of the shift.
    pub courant: f64,
    /// The largest shift in one step, in local spacings `h / eta`.
    pub max_shift: f64,
    /// The relaxation stops when the density scatter
    /// ([`GlassReport::scatter`]) has fallen by less than this fraction over
    /// [`window`](Self::window) steps.
    pub plateau: f64,
    /// Steps over which the plateau is judged.
    pub window: usize,
    /// The seed of the start's displacements.
    pub seed: u64,
}

impl Default for GlassSettings {
    /// 500 steps at most, `C = 0.7`, shifts of at most 0.1 spacings,
    /// stopping when 25 steps lower the density scatter by less than 1%.
    /// Measured with the quintic spline (`docs/validation/glass.md`): on
    /// the uniform boxes the scatter falls from 0.24 to 8.8e-4 (2D, 100^2)
    /// and 3.6e-4 (3D, 32^3) in the 500 steps; on Kelvin-Helmholtz's
    /// layers it stops at 1.0e-2 (64) and 3.6e-3 (128) after 70 and 185.
    /// `C = 1.04` diverged (the Wendland C4 at `eta = 1.3`); `C = 0.5` took
    /// 120 steps to settle the 3D cubic-spline box of 16^3, 0.7 took 73
    /// (with the scatter then taken about 1; about its mean, 96).
    fn default() -> Self {
        Self {
            max_steps: 500,
            courant: 0.7,
            max_shift: 0.1,
            plateau: 0.01,
            window: 25,
            seed: 0x091a_55e5,
        }
    }
}

/// What relaxing one region did.
#[derive(Clone, Debug, PartialEq)]
pub struct GlassReport {
    /// The region's name.
    pub name: &'static str,
    /// Its particles.
    pub particles: usize,
    /// Relaxation steps taken (when the glass was made, if it came from
    /// the cache).
    pub steps: usize,
    /// The density scatter at the displaced start and at the end: the
    /// standard deviation of `rho_i / rho_t(x_i)` over its mean (about the
    /// mean, so that the kernel's own bias of the density sum, +6% for
    /// the Wendland C6 on a 3D lattice, is not counted as disorder).
    pub scatter: (f64, f64),
    /// The cache file, if there is a cache.
    pub cache: Option<PathBuf>,
    /// Whether the glass was read from the cache.
    pub cached: bool,
}

/// [`Arrange`] into a glass relaxed with kernel `K` at `eta`, cached in
/// `cache` if given; the report of each region is kept in
/// [`reports`](Self::reports).
pub struct Glass<K: Kernel> {
    /// The kernel of the run (the glass is one for this kernel).
    pub kernel: K,
    /// `eta` of the run.
    pub eta: f64,
    /// The relaxation's numbers.
    pub settings: GlassSettings,
    /// The cache directory.
    pub cache: Option<PathBuf>,
    /// What each region's relaxation did, in order.
    pub reports: Vec<GlassReport>,
}

impl<K: Kernel> Glass<K> {
    /// A glass for `kernel` at `eta` with the default settings.
    pub fn new(kernel: K, eta: f64, cache: Option<PathBuf>) -> Self {
        Self {
            kernel,
            eta,
            settings: GlassSettings::default(),
            cache,
            reports: Vec::new(),
        }
    }
}

impl<K: Kernel, const D: usize> Arrange<D> for Glass<K> {
    fn arrange(&mut self, region: Region<'_, D>) -> Result<Vec<Vector<D>>, SetupError> {
        // A 1D lattice of equal masses at a uniform density is its own
        // glass: every spacing equal, every force zero.
        if D == 1 {
            return Ok(region.points);
        }
        let key = self.key(&region);
        let file = self.cache.as_ref().map(|dir| {
            dir.join(format!(
                "glass-{}-{D}d-{}-{}-{key:016x}.bin",
                region.name,
                K::NAME,
                region.points.len()
            ))
        });
        let cached = file
            .as_deref()
            .and_then(|f| read_glass::<D>(f, key))
            .filter(|r| r.points.len() == region.points.len());
        let hit = cached.is_some();
        let relaxed = match cached {
            Some(r) => r,
            None => {
                let r = relax(self.kernel, self.eta, &self.settings, &region)?;
                if let Some(f) = &file {
                    // A cache that cannot be written costs time, not the run.
                    let _ = write_glass(f, key, &r);
                }
                r
            }
        };
        self.reports.push(GlassReport {
            name: region.name,
            particles: relaxed.points.len(),
            steps: relaxed.steps,
            scatter: relaxed.scatter,
            cache: file,
            cached: hit,
        });
        Ok(relaxed.points)
    }
}

impl<K: Kernel> Glass<K> {
    /// The FNV-1a hash of everything the relaxation of `region` reads.
    fn key<const D: usize>(&self, region: &Region<'_, D>) -> u64 {
        let mut h = Fnv::default();
        h.bytes(b"sph glass v2");
        h.bytes(region.name.as_bytes());
        h.bytes(K::NAME.as_bytes());
        h.u64(D as u64);
        let s = &self.settings;
        h.u64(s.max_steps as u64);
        h.u64(s.window as u64);
        h.u64(s.seed);
        for v in [self.eta, s.courant, s.max_shift, s.plateau, region.mass] {
            h.f64(v);
        }
        for a in 0..D {
            h.f64(region.domain.lower()[a]);
            h.f64(region.domain.upper()[a]);
        }
        for &x in &region.points {
            for a in 0..D {
                h.f64(x[a]);
            }
            h.f64((region.density)(x));
        }
        h.0
    }
}

/// What [`relax`] gives.
struct Relaxed<const D: usize> {
    points: Vec<Vector<D>>,
    steps: usize,
    /// The density scatter at the start and the end.
    scatter: (f64, f64),
}

/// The overdamped relaxation of the module's notes.
fn relax<K: Kernel, const D: usize>(
    kernel: K,
    eta: f64,
    settings: &GlassSettings,
    region: &Region<'_, D>,
) -> Result<Relaxed<D>, SetupError> {
    let n = region.points.len();
    let domain = &region.domain;
    let target = region.density;
    let mut p = Particles::with_capacity(n);
    for (i, &x) in region.points.iter().enumerate() {
        let spacing = (region.mass / target(x)).powf(1.0 / D as f64);
        let shift = Vector(core::array::from_fn(|a| {
            0.5 * spacing * uniform_pm1(settings.seed, (D * i + a) as u64)
        }));
        p.push(
            domain.wrap(x + shift),
            Vector::ZERO,
            region.mass,
            1.0,
            eta * spacing,
        );
    }
    let mut derived = Derived::new(n);
    let parameters = DensityParameters {
        velocity_gradients: false,
        ..DensityParameters::from_eta(eta)
    };
    let search = Search::default();
    let none = Dissipation::viscosity(ArtificialViscosity::None);
    let failed = |e: String| SetupError::Glass(format!("{}: {e}", region.name));
    let mut history: Vec<f64> = Vec::new();
    let mut steps = 0;
    loop {
        density_pass(
            kernel,
            &search,
            domain,
            &mut p,
            &mut derived,
            &parameters,
            DensitySum::Mass,
            None,
        )
        .map_err(|e| failed(e.to_string()))?;
        let (mut sum, mut squares) = (0.0, 0.0);
        for i in 0..n {
            let ratio = p.density[i] / target(p.position[i]);
            sum += ratio;
            squares += ratio * ratio;
            p.pressure[i] = ratio;
            p.sound_speed[i] = (ratio / p.density[i]).sqrt();
        }
        // About the mean: the kernel's own bias of the density sum (the
        // Wendland kernels' +6% on a 3D lattice at their eta) is no disorder.
        let mean = sum / n as f64;
        history.push((squares / n as f64 - mean * mean).max(0.0).sqrt() / mean);
        let w = settings.window;
        let settled = history.len() > w
            && history[history.len() - 1]
                > (1.0 - settings.plateau) * history[history.len() - 1 - w];
        if settled || steps == settings.max_steps {
            break;
        }
        let radii: Vec<f64> = p.smoothing_length.iter().map(|h| K::SUPPORT * h).collect();
        let list = search
            .symmetric(domain, &p.position, &radii)
            .map_err(|e| failed(e.to_string()))?;
        force_pass(
            &GradhSph,
            kernel,
            &none,
            CflLength::SmoothingLength,
            domain,
            &mut p,
            &derived,
            None,
            &list,
        );
        let factor = 0.5 * settings.courant * settings.courant;
        for i in 0..n {
            // The local spacing (m / rho)^(1/D) = h / eta: the relaxation's
            // stiffest modes are at the spacing, whatever the kernel's width.
            let spacing = p.smoothing_length[i] / eta;
            let mut shift =
                p.acceleration[i] * (factor * spacing * spacing * target(p.position[i]));
            let length = shift.norm();
            if length > settings.max_shift * spacing {
                shift *= settings.max_shift * spacing / length;
            }
            p.position[i] = domain.wrap(p.position[i] + shift);
        }
        steps += 1;
    }
    Ok(Relaxed {
        points: p.position,
        steps,
        scatter: (history[0], *history.last().expect("one density pass")),
    })
}

/// FNV-1a, 64 bits (Fowler, Noll & Vo): a hash that is the same on every
/// machine and in every Rust version, for the cache's file names.
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
}

/// The cache file's first bytes.
const MAGIC: &[u8; 8] = b"SPHGLAS2";

/// The cache file's header: the magic bytes, then as little-endian words the
/// key, `D`, the count, the steps and the two scatters' bits.
const HEADER_WORDS: usize = 7;

/// Writes a relaxed glass with its key, through a temporary file and a
/// rename, so that a reader never sees half a file.
fn write_glass<const D: usize>(path: &Path, key: u64, glass: &Relaxed<D>) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let points = &glass.points;
    let mut bytes = Vec::with_capacity(8 * (HEADER_WORDS + D * points.len()));
    bytes.extend_from_slice(MAGIC);
    for word in [
        key,
        D as u64,
        points.len() as u64,
        glass.steps as u64,
        glass.scatter.0.to_bits(),
        glass.scatter.1.to_bits(),
    ] {
        bytes.extend_from_slice(&word.to_le_bytes());
    }
    for x in points {
        for a in 0..D {
            bytes.extend_from_slice(&x[a].to_le_bytes());
        }
    }
    let temporary = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&temporary, bytes)?;
    std::fs::rename(&temporary, path)
}

/// The glass of a cache file, if it is whole and holds `key`.
fn read_glass<const D: usize>(path: &Path, key: u64) -> Option<Relaxed<D>> {
    let bytes = std::fs::read(path).ok()?;
    let word = |k: usize| -> Option<u64> {
        let b = bytes.get(8 * k..8 * k + 8)?;
        Some(u64::from_le_bytes(b.try_into().ok()?))
    };
    if bytes.get(..8)? != MAGIC || word(1)? != key || word(2)? != D as u64 {
        return None;
    }
    let n = usize::try_from(word(3)?).ok()?;
    if bytes.len() != 8 * (HEADER_WORDS + D * n) {
        return None;
    }
    let points = (0..n)
        .map(|i| {
            Vector(core::array::from_fn(|a| {
                f64::from_bits(word(HEADER_WORDS + D * i + a).unwrap())
            }))
        })
        .collect();
    Some(Relaxed {
        points,
        steps: usize::try_from(word(4)?).ok()?,
        scatter: (f64::from_bits(word(5)?), f64::from_bits(word(6)?)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_kernels::WendlandC4;

    fn uniform_region<const D: usize>(n: usize) -> (Vec<Vector<D>>, f64, Domain<D>) {
        let points: Vec<Vector<D>> =
            crate::lattice::lattice::<D>(n, -0.5, 1.0 / n as f64).collect();
        let mass = 1.0 / points.len() as f64;
        let domain = Domain::periodic(Vector::splat(-0.5), Vector::splat(0.5)).unwrap();
        (points, mass, domain)
    }

    #[test]
    fn a_uniform_box_relaxes_to_the_target_density_and_loses_the_lattice() {
        let (points, mass, domain) = uniform_region::<2>(24);
        let density = |_: Vector<2>| 1.0;
        let region = Region {
            name: "test",
            points: points.clone(),
            mass,
            domain,
            density: &density,
        };
        let mut glass = Glass::new(WendlandC4, 1.3, None);
        let relaxed = glass.arrange(region).unwrap();
        let report = &glass.reports[0];
        assert!(report.steps > 10 && report.steps < 500, "{report:?}");
        // The displaced start's scatter falls tenfold.
        assert!(report.scatter.1 < 0.1 * report.scatter.0, "{report:?}");
        // No point is left on its lattice site.
        let moved = points
            .iter()
            .zip(&relaxed)
            .filter(|(a, b)| domain.separation(**a, **b).norm() > 0.01 / 24.0)
            .count();
        assert!(moved > 550, "{moved} of 576 moved");
    }

    #[test]
    fn each_side_of_a_tube_keeps_its_particles_and_a_profile_follows_the_glass() {
        use crate::{KelvinHelmholtz, Problem, Setup, ShockTube, TubeLattice};
        use sph_core::IdealGas;
        use sph_physics::riemann::PrimitiveState;
        let eos = IdealGas::new(1.4).unwrap();
        let tube = Problem::ShockTube(ShockTube {
            left: PrimitiveState::new(1.0, 0.0, 1.0),
            right: PrimitiveState::new(0.25, 0.0, 0.1),
            gamma: 1.4,
            resolution: 24.0,
            t_end: 0.05,
            width: None,
            lattice: TubeLattice::ClosePacked,
        });
        let lattice = tube.build::<2>(&eos, 1.3, 2.0).unwrap();
        let mut glass = Glass::new(WendlandC4, 1.3, None);
        let relaxed = tube.build_with::<2>(&eos, 1.3, 2.0, &mut glass).unwrap();
        assert_eq!(glass.reports.len(), 2);
        let (a, b) = (&lattice.particles, &relaxed.particles);
        assert_eq!(a.len(), b.len());
        for i in 0..a.len() {
            // The same side, mass, state.
            assert_eq!(a.position[i][0] < 0.0, b.position[i][0] < 0.0, "{i}");
            assert_eq!(a.internal_energy[i], b.internal_energy[i]);
            assert_eq!(a.mass[i], b.mass[i]);
        }
        assert_ne!(a.position, b.position);
        // Kelvin-Helmholtz: the velocities are the profile's where the
        // particles end up.
        let kh = Problem::KelvinHelmholtz(KelvinHelmholtz {
            resolution: 24.0,
            gamma: 5.0 / 3.0,
            t_end: 0.1,
        });
        let eos = IdealGas::new(5.0 / 3.0).unwrap();
        let mut glass = Glass::new(WendlandC4, 1.3, None);
        let p = kh
            .build_with::<2>(&eos, 1.3, 2.0, &mut glass)
            .unwrap()
            .particles;
        let lattice = kh.build::<2>(&eos, 1.3, 2.0).unwrap().particles;
        assert_eq!(p.len(), lattice.len());
        for i in 0..p.len() {
            let (x, y) = (p.position[i][0] + 0.5, p.position[i][1] + 0.5);
            assert!((p.velocity[i][0] - crate::kelvin_helmholtz::x_velocity(y)).abs() < 1e-12);
            let seed = 0.01 * (4.0 * core::f64::consts::PI * x).sin();
            assert!((p.velocity[i][1] - seed).abs() < 1e-12);
        }
    }

    #[test]
    fn the_problems_without_a_periodic_box_refuse_the_glass_by_name() {
        use crate::{Noh, Problem, Setup};
        use sph_core::IdealGas;
        let noh = Problem::Noh(Noh {
            gamma: 5.0 / 3.0,
            resolution: 30.0,
            density: 1.0,
            pressure: 1e-6,
            speed: 1.0,
            t_end: 0.1,
        });
        let eos = IdealGas::new(5.0 / 3.0).unwrap();
        let mut glass = Glass::new(WendlandC4, 1.3, None);
        let err = noh
            .build_with::<2>(&eos, 1.3, 2.0, &mut glass)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("problem.lattice") && err.contains("noh"),
            "{err}"
        );
        assert!(noh.build::<2>(&eos, 1.3, 2.0).is_ok());
    }

    #[test]
    fn a_cached_glass_is_read_back_bit_for_bit_and_a_changed_input_is_not() {
        let dir = std::env::temp_dir().join(format!("sph-glass-test-{}", std::process::id()));
        let (points, mass, domain) = uniform_region::<2>(12);
        let density = |_: Vector<2>| 1.0;
        let region = |points: Vec<Vector<2>>| Region {
            name: "test",
            points,
            mass,
            domain,
            density: &density,
        };
        let mut glass = Glass::new(WendlandC4, 1.3, Some(dir.clone()));
        let first = glass.arrange(region(points.clone())).unwrap();
        let second = glass.arrange(region(points.clone())).unwrap();
        assert!(!glass.reports[0].cached && glass.reports[1].cached);
        assert_eq!(first, second);
        // The cached report says how the glass was made.
        assert_eq!(glass.reports[0].steps, glass.reports[1].steps);
        assert_eq!(glass.reports[0].scatter, glass.reports[1].scatter);
        assert!(glass.reports[1].cache.as_ref().unwrap().exists());
        // Another eta is another glass.
        glass.eta = 1.4;
        glass.arrange(region(points)).unwrap();
        assert!(!glass.reports[2].cached);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

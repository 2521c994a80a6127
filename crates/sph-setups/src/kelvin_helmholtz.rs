//! The well-posed Kelvin-Helmholtz test of McNally, Lyra & Passy (2012,
//! ApJS 201, 18): two shear layers with smooth (exponential) profiles and a
//! single-mode seed, whose growth converges with resolution, so that a run
//! can be measured against the authors' reference solution (the Pencil
//! Code at 4096^2) instead of by the look of its vortices.

use crate::glass::{Arrange, Region};
use crate::lattice::UnitBox;
use crate::parameters::{Key, Parameters};
use crate::{Definition, ExactState, InitialConditions, Measure, Profile, Setup, SetupError};
use core::f64::consts::PI;
use sph_core::{Domain, EquationOfState, Particles, Vector};

/// The density of the outer stream, `rho_1`.
const RHO_1: f64 = 1.0;
/// The density of the middle stream, `rho_2`.
const RHO_2: f64 = 2.0;
/// `rho_m = (rho_1 - rho_2) / 2`.
const RHO_M: f64 = 0.5 * (RHO_1 - RHO_2);
/// The x-velocity of the outer stream, `U_1`.
const U_1: f64 = 0.5;
/// The x-velocity of the middle stream, `U_2`.
const U_2: f64 = -0.5;
/// `U_m = (U_1 - U_2) / 2`.
const U_M: f64 = 0.5 * (U_1 - U_2);
/// The width of the profiles, `L`.
const WIDTH: f64 = 0.025;
/// The uniform pressure.
pub const KH_PRESSURE: f64 = 2.5;
/// The adiabatic index the reference solution is for.
pub const KH_GAMMA: f64 = 5.0 / 3.0;
/// The amplitude of the seed `v_y = A sin(4 pi x)`.
const SEED: f64 = 0.01;
/// The last time of the reference solution.
pub const KH_REFERENCE_END: f64 = 1.5;

/// The reference mode amplitude, `t M dM` per line (McNally et al. 2012,
/// fig. 4; `crates/sph-setups/data/`).
const MODE_REFERENCE: &str = include_str!("../data/mcnally2012_kh_mode.txt");
/// The reference maximum of `rho v_y^2 / 2`, `t E` per line (their fig. 8).
const ENERGY_REFERENCE: &str = include_str!("../data/mcnally2012_kh_energy.txt");

/// McNally, Lyra & Passy's (2012) Kelvin-Helmholtz problem in the periodic
/// unit box `[-1/2, 1/2]^2` (2D only). In the paper's coordinates
/// `X = x + 1/2`, `Y = y + 1/2` in `[0, 1)` (their eqs. 1-4):
///
/// ```text
/// rho(Y) = rho_1 - rho_m e^((Y - 1/4)/L)     0   <= Y < 1/4
///          rho_2 + rho_m e^((1/4 - Y)/L)     1/4 <= Y < 1/2
///          rho_2 + rho_m e^((Y - 3/4)/L)     1/2 <= Y < 3/4
///          rho_1 - rho_m e^((3/4 - Y)/L)     3/4 <= Y < 1
/// ```
///
/// with `rho_1 = 1`, `rho_2 = 2`, `rho_m = (rho_1 - rho_2)/2`, `L = 0.025`;
/// `v_x` the same with `U_1 = 1/2`, `U_2 = -1/2`; `v_y = 0.01 sin(4 pi X)`
/// (`= 0.01 sin(4 pi x)`); `P = 2.5` and `gamma = 5/3`. So the middle band
/// `|y| < 1/4` has density 2 and moves at `-1/2`, the outer one density 1 at
/// `+1/2`, and the interfaces `y = -1/4, 1/4` lie at density 1.5 and rest.
///
/// The particles have equal masses, so the density profile is carried by
/// their spacing: rows along x, `n_k = round(n sqrt(rho / rho_1))` evenly
/// spaced particles in row `k` (`n = problem.resolution`, the particles per
/// unit length of the outer stream), each row owning the strip of the
/// column mass `mu(Y) = int_0^Y rho dY` that its particles carry, and
/// placed at the strip's mass midpoint. The strips of the lower half are
/// laid from `Y = 0` up to `Y = 1/2` and the upper half is their mirror
/// image (the profile is symmetric about `Y = 1/2`), so the mean density of
/// every strip is the profile's exactly and the set is symmetric; the mass
/// is `mu(1/2) / (particles in the lower half)`, close to `rho_1 / n^2`.
///
/// The measures compare the run with the reference solution, which exists
/// for these values only, so the parameters are fixed (except the
/// resolution) and the run may not go past its end, `t = 1.5`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KelvinHelmholtz {
    /// Particles per unit length in the outer stream (`problem.resolution`).
    pub resolution: f64,
    /// The adiabatic index of the run (`eos.gamma`; must be 5/3).
    pub gamma: f64,
    /// The end time (`time.t_end`; at most 1.5).
    pub t_end: f64,
}

/// The rows of the lower half: how many particles each holds, and the mass
/// of one particle.
#[derive(Clone, Debug)]
struct Rows {
    counts: Vec<usize>,
    mass: f64,
}

/// The density profile at the paper's `Y` in `[0, 1)`.
fn density(y: f64) -> f64 {
    profile(y, RHO_1, RHO_2, RHO_M)
}

/// The x-velocity profile at `Y`.
pub(crate) fn x_velocity(y: f64) -> f64 {
    profile(y, U_1, U_2, U_M)
}

/// The paper's profile of `f` (outer value `f_1`, middle `f_2`, `f_m =
/// (f_1 - f_2)/2`) at `Y` in `[0, 1)`, written for the lower half and
/// mirrored (`f(Y) = f(1 - Y)`, which is the paper's third and fourth
/// piece).
fn profile(y: f64, f_1: f64, f_2: f64, f_m: f64) -> f64 {
    let y = if y < 0.5 { y } else { 1.0 - y };
    if y < 0.25 {
        f_1 - f_m * ((y - 0.25) / WIDTH).exp()
    } else {
        f_2 + f_m * ((0.25 - y) / WIDTH).exp()
    }
}

/// The column mass `mu(Y) = int_0^Y rho dY'` for `Y` in `[0, 1/2]`.
fn column_mass(y: f64) -> f64 {
    let e0 = (-0.25 / WIDTH).exp();
    let quarter = RHO_1 * 0.25 - RHO_M * WIDTH * (1.0 - e0);
    if y < 0.25 {
        RHO_1 * y - RHO_M * WIDTH * (((y - 0.25) / WIDTH).exp() - e0)
    } else {
        quarter + RHO_2 * (y - 0.25) + RHO_M * WIDTH * (1.0 - ((0.25 - y) / WIDTH).exp())
    }
}

/// The `Y` in `[0, 1/2]` with `mu(Y) = mu`, by bisection (mu is increasing;
/// 60 halvings reach the rounding of `Y`).
fn column_position(mu: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 0.5f64);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if column_mass(mid) < mu {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The weight `exp(-4 pi |Y - 1/4|)` below `Y = 1/2` and `exp(-4 pi |(1 -
/// Y) - 1/4|)` above, which picks out each interface's displacement (the
/// paper's eqs. 6-8).
fn interface_weight(y: f64) -> f64 {
    let d = if y < 0.5 { y - 0.25 } else { (1.0 - y) - 0.25 };
    (-4.0 * PI * d.abs()).exp()
}

/// The paper's coordinate in `[0, 1)` of a coordinate of the box
/// `[-1/2, 1/2)` (wrapped, for particles that crossed the boundary).
fn paper_coordinate(x: f64) -> f64 {
    (x + 0.5).rem_euclid(1.0)
}

/// A reference table's `(t, value)` lines.
fn table(text: &str) -> Vec<(f64, f64)> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let mut fields = l
                .split_whitespace()
                .map(|f| f.parse::<f64>().expect("a number"));
            (fields.next().expect("t"), fields.next().expect("value"))
        })
        .collect()
}

/// A reference table's value at `t`, linear in `ln` of the value between
/// its lines (both references grow nearly exponentially); `None` outside
/// the table.
fn reference_at(table: &str, t: f64) -> Option<f64> {
    let points = self::table(table);
    let k = points.windows(2).position(|w| t >= w[0].0 && t <= w[1].0)?;
    let ((t0, a), (t1, b)) = (points[k], points[k + 1]);
    if t == t0 || t == t1 {
        // The table's own values at its times (an output lands on them).
        return Some(if t == t0 { a } else { b });
    }
    let s = (t - t0) / (t1 - t0);
    Some((a.ln() + s * (b.ln() - a.ln())).exp())
}

/// What the growth of a run is at one time: the paper's mode amplitude and
/// the maximum of `rho v_y^2 / 2`, with the reference's values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Growth {
    /// The mode amplitude `M` (the paper's eq. 9).
    pub mode: f64,
    /// The reference's `M` at this time (`None` after `t = 1.5`).
    pub mode_reference: Option<f64>,
    /// The largest `rho v_y^2 / 2` of a particle.
    pub energy: f64,
    /// The reference's largest `rho v_y^2 / 2`.
    pub energy_reference: Option<f64>,
}

impl KelvinHelmholtz {
    fn rows<const D: usize>(&self) -> Result<Rows, SetupError> {
        crate::defined_in::<Self>(D)?;
        crate::positive("problem.resolution", self.resolution)?;
        if (self.gamma - KH_GAMMA).abs() > 1e-12 {
            return Err(SetupError::Invalid {
                key: "eos.gamma",
                value: self.gamma,
                requirement: "must be 5/3 (1.6666666666666667): kelvin_helmholtz is McNally et \
                              al.'s set-up, whose reference solution is for gamma = 5/3"
                    .into(),
            });
        }
        if !(self.t_end > 0.0 && self.t_end <= KH_REFERENCE_END) {
            return Err(SetupError::Invalid {
                key: "time.t_end",
                value: self.t_end,
                requirement: format!(
                    "must be in (0, {KH_REFERENCE_END}]: the reference solution ends there"
                ),
            });
        }
        let n = crate::lattice::points_along(self.resolution, 1.0);
        // Fewer rows than this leave a stream with no particles of its own
        // (each stream is half the box, its profile 0.025 wide).
        if n < 8 {
            return Err(SetupError::Invalid {
                key: "problem.resolution",
                value: self.resolution,
                requirement: "must be at least 8: each stream must span a few particle rows".into(),
            });
        }
        crate::count_limit(n.saturating_mul(n).saturating_mul(3))?;
        let m0 = RHO_1 / (n * n) as f64;
        let half = column_mass(0.5);
        let count = |mu: f64| {
            let rho = density(column_position(mu.min(half)));
            ((n as f64 * (rho / RHO_1).sqrt()).round() as usize).max(1)
        };
        let mut counts = Vec::new();
        let mut mu = 0.0;
        loop {
            // The row's count from the density at its estimated midpoint.
            let first = count(mu);
            let k = count(mu + 0.5 * first as f64 * m0);
            let strip = k as f64 * m0;
            // A row whose midpoint would lie beyond the half's mass is left
            // out, so the rows end within half a row of it (the mass is then
            // rescaled to fill the half exactly).
            if mu + 0.5 * strip > half {
                break;
            }
            counts.push(k);
            mu += strip;
        }
        let total: usize = counts.iter().sum();
        Ok(Rows {
            counts,
            mass: half / total as f64,
        })
    }

    /// The growth of `particles` at time `t`: the mode amplitude of the
    /// paper's eqs. 6-9 in particle form, with the volumes `m_i / rho_i`,
    ///
    /// ```text
    /// s = sum_i V_i v_y,i sin(4 pi X_i) e(Y_i),   c = sum_i V_i v_y,i cos(4 pi X_i) e(Y_i),
    /// d = sum_i V_i e(Y_i),                       M = 2 sqrt((s/d)^2 + (c/d)^2),
    /// ```
    ///
    /// (`e` the interface weight, so that `M = 0.01` for the seed), and the
    /// largest `rho_i v_y,i^2 / 2`; with the reference's values at `t`.
    pub fn growth<const D: usize>(particles: &Particles<D>, t: f64) -> Growth {
        let (mut s, mut c, mut d, mut energy) = (0.0, 0.0, 0.0, 0.0f64);
        for i in 0..particles.len() {
            let x = paper_coordinate(particles.position[i][0]);
            let y = paper_coordinate(particles.position[i][1]);
            let rho = particles.density[i];
            let volume = particles.mass[i] / rho;
            let v_y = particles.velocity[i][1];
            let e = interface_weight(y);
            let phase = 4.0 * PI * x;
            s += volume * v_y * phase.sin() * e;
            c += volume * v_y * phase.cos() * e;
            d += volume * e;
            energy = energy.max(0.5 * rho * v_y * v_y);
        }
        Growth {
            mode: 2.0 * ((s / d).powi(2) + (c / d).powi(2)).sqrt(),
            mode_reference: reference_at(MODE_REFERENCE, t),
            energy,
            energy_reference: reference_at(ENERGY_REFERENCE, t),
        }
    }

    /// The reference mode amplitude `(t, M)` every 0.02 from 0 to 1.5
    /// (McNally et al. 2012, fig. 4).
    pub fn reference_mode() -> Vec<(f64, f64)> {
        table(MODE_REFERENCE)
    }
}

impl Definition for KelvinHelmholtz {
    const KIND: &'static str = "kelvin_helmholtz";
    const DIMENSIONS: &'static [usize] = &[2];
    const PROFILE: Profile = Profile::Layers;
    /// No exact solution in closed form: the profiles are drawn against the
    /// initial one, and the growth is measured against the reference's
    /// tables.
    const EXACT_LABEL: &'static str = "initial profile";
    type Solution = ();
    const KEYS: &'static [Key] = &[];

    fn from_parameters(p: &Parameters) -> Result<Self, SetupError> {
        Ok(Self {
            resolution: p.resolution,
            gamma: p.gamma,
            t_end: p.t_end,
        })
    }

    fn title(&self) -> String {
        "Kelvin-Helmholtz instability (McNally, Lyra & Passy 2012)".to_owned()
    }

    fn solution(&self, _dimension: usize) -> Result<(), SetupError> {
        Ok(())
    }

    /// The initial profile at `y` in `[-1/2, 1/2)` (the unperturbed layers,
    /// which the flow leaves as they roll up; `v` is `v_x`).
    fn exact_at(&self, _: &(), y: f64, _t: f64) -> ExactState {
        let y = paper_coordinate(y);
        ExactState {
            rho: density(y),
            v: x_velocity(y),
            p: KH_PRESSURE,
        }
    }

    /// How many particles [`Setup::build`] would make.
    fn particle_count<const D: usize>(&self, _eta: f64, _zeta: f64) -> Result<usize, SetupError> {
        let rows = self.rows::<D>()?;
        Ok(2 * rows.counts.iter().sum::<usize>())
    }

    /// The periodic unit box.
    fn domain<const D: usize>(&self, _eta: f64, _zeta: f64) -> Result<Domain<D>, SetupError> {
        self.rows::<D>()?;
        Ok(UnitBox::domain())
    }

    /// The errors of `particles` at time `t` (at most 1.5) against the
    /// reference solution: the mode amplitude's `|ln(M / M_ref)|` (which,
    /// unlike the relative error `|M / M_ref - 1|` beside it, has no ceiling
    /// when the mode fails to grow, so that a threshold on it can fail) and
    /// the largest `rho v_y^2 / 2`'s `|ln(E_y / E_y,ref)|`.
    fn measure<const D: usize>(
        &self,
        _: &(),
        particles: &Particles<D>,
        t: f64,
    ) -> Result<Vec<Measure>, SetupError> {
        let g = Self::growth(particles, t);
        let (Some(m), Some(e)) = (g.mode_reference, g.energy_reference) else {
            return Err(SetupError::Invalid {
                key: "time.t_end",
                value: t,
                requirement: format!(
                    "must be at most {KH_REFERENCE_END}: the reference solution ends there"
                ),
            });
        };
        Ok(vec![
            Measure {
                name: "mode",
                label: "|ln(M / M_ref)|",
                value: (g.mode / m).ln().abs(),
            },
            Measure {
                name: "mode_relative",
                label: "|M / M_ref - 1|",
                value: (g.mode / m - 1.0).abs(),
            },
            Measure {
                name: "energy",
                label: "|ln(E_y / E_y,ref)|",
                value: (g.energy / e).ln().abs(),
            },
        ])
    }

    /// The mode amplitude and the largest `rho v_y^2 / 2`, with the
    /// reference's (NaN where the reference has ended).
    fn history<const D: usize>(
        &self,
        particles: &Particles<D>,
        t: f64,
    ) -> Option<Vec<(&'static str, f64)>> {
        let g = Self::growth(particles, t);
        Some(vec![
            ("mode", g.mode),
            ("mode_reference", g.mode_reference.unwrap_or(f64::NAN)),
            ("energy", g.energy),
            ("energy_reference", g.energy_reference.unwrap_or(f64::NAN)),
        ])
    }
}

impl Setup for KelvinHelmholtz {
    /// Builds the particles (2D only): the rows of the lower half, then
    /// their mirror images, at the points `place` gives for them (in the
    /// paper's coordinates, the periodic box `[0, 1]^2`); the velocities
    /// and energies are the profile's where the points end up. `eos` gives
    /// the internal energies from the pressure and the profile's density,
    /// `eta` (in `h = eta (m/rho)^(1/D)`) the first guess of `h`.
    fn build_with<const D: usize>(
        &self,
        eos: &impl EquationOfState,
        eta: f64,
        _zeta: f64,
        place: &mut impl Arrange<D>,
    ) -> Result<InitialConditions<D>, SetupError> {
        let rows = self.rows::<D>()?;
        let mut points = Vec::with_capacity(2 * rows.counts.iter().sum::<usize>());
        for mirrored in [false, true] {
            let mut below = 0usize;
            for &k in &rows.counts {
                let mu = rows.mass * (below as f64 + 0.5 * k as f64);
                below += k;
                let lower = column_position(mu);
                let y = if mirrored { 1.0 - lower } else { lower };
                for i in 0..k {
                    let mut point = Vector::ZERO;
                    point[0] = (i as f64 + 0.5) / k as f64;
                    point[1] = y;
                    points.push(point);
                }
            }
        }
        let paper_box = Domain::periodic(Vector::ZERO, Vector::splat(1.0)).expect("a unit box");
        let points = place.arrange(Region {
            name: "kelvin_helmholtz",
            points,
            mass: rows.mass,
            domain: paper_box,
            density: &|point: Vector<D>| density(point[1]),
        })?;
        let mut particles = Particles::with_capacity(points.len());
        for point in points {
            let (x, y) = (point[0], point[1]);
            let rho = density(y);
            let u = eos.internal_energy(rho, KH_PRESSURE);
            let h = eta * (rows.mass / rho).sqrt();
            let mut position = Vector::ZERO;
            position[0] = x - 0.5;
            position[1] = y - 0.5;
            let mut velocity = Vector::ZERO;
            velocity[0] = x_velocity(y);
            velocity[1] = SEED * (4.0 * PI * x).sin();
            particles.push(position, velocity, rows.mass, u, h);
        }
        Ok(InitialConditions {
            particles,
            domain: UnitBox::domain(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::IdealGas;

    fn problem(resolution: f64) -> KelvinHelmholtz {
        KelvinHelmholtz {
            resolution,
            gamma: KH_GAMMA,
            t_end: 1.5,
        }
    }

    #[test]
    fn the_profiles_are_the_papers() {
        // The interfaces at the mean state, the streams at theirs.
        assert_eq!(density(0.25), 1.5);
        assert_eq!(density(0.75), 1.5);
        assert_eq!(x_velocity(0.25), 0.0);
        assert!((density(0.0) - 1.0).abs() < 1e-4 && (density(0.5) - 2.0).abs() < 1e-4);
        assert!((x_velocity(0.0) - 0.5).abs() < 1e-4 && (x_velocity(0.5) + 0.5).abs() < 1e-4);
        // The paper's third and fourth pieces, written out.
        for y in [0.55, 0.7, 0.8, 0.95] {
            let paper = if y < 0.75 {
                RHO_2 + RHO_M * ((y - 0.75) / WIDTH).exp()
            } else {
                RHO_1 - RHO_M * ((0.75 - y) / WIDTH).exp()
            };
            assert!((density(y) - paper).abs() < 1e-15, "{y}");
        }
        // The column mass is the integral of the density (Simpson's rule).
        for y in [0.1, 0.25, 0.3, 0.5] {
            let n = 2000;
            let step = y / n as f64;
            let simpson: f64 = (0..=n)
                .map(|k| {
                    let w = if k == 0 || k == n {
                        1.0
                    } else if k % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    w * density(k as f64 * step)
                })
                .sum::<f64>()
                * step
                / 3.0;
            assert!((column_mass(y) - simpson).abs() < 1e-9, "{y}");
            assert!((column_position(column_mass(y)) - y).abs() < 1e-14);
        }
    }

    #[test]
    fn the_set_carries_the_profile_with_equal_masses() {
        let eos = IdealGas::new(KH_GAMMA).unwrap();
        let kh = problem(64.0);
        let ic = kh.build::<2>(&eos, 1.2, 2.0).unwrap();
        let p = &ic.particles;
        assert_eq!(p.len(), kh.particle_count::<2>(1.2, 2.0).unwrap());
        // The mass is the box's: mu(1) = 3/2.
        let total: f64 = p.mass.iter().sum();
        assert!((total - 1.5).abs() < 1e-12, "{total}");
        assert!(p.mass.iter().all(|&m| m == p.mass[0]));
        // About 64 per row in the outer stream, 64 sqrt(2) in the middle.
        let row_at = |y: f64| {
            let nearest = p
                .position
                .iter()
                .map(|x| x[1])
                .min_by(|a, b| (a - y).abs().total_cmp(&(b - y).abs()))
                .unwrap();
            p.position.iter().filter(|x| x[1] == nearest).count()
        };
        assert_eq!(row_at(-0.45), 64);
        assert_eq!(row_at(0.1), 90); // 64 sqrt(1.9988)
        // Mirror symmetric about y = 0, and inside the box.
        let mut ys: Vec<f64> = p.position.iter().map(|x| x[1]).collect();
        ys.sort_by(f64::total_cmp);
        for (a, b) in ys.iter().zip(ys.iter().rev()) {
            assert!((a + b).abs() < 1e-12);
        }
        assert!(
            p.position
                .iter()
                .all(|x| x[0].abs() < 0.5 && x[1].abs() < 0.5)
        );
    }

    #[test]
    fn the_seed_has_the_papers_mode_amplitude() {
        let eos = IdealGas::new(KH_GAMMA).unwrap();
        let ic = problem(64.0).build::<2>(&eos, 1.2, 2.0).unwrap();
        let mut p = ic.particles;
        // The profile's density in place of the density pass's.
        for i in 0..p.len() {
            p.density[i] = density(paper_coordinate(p.position[i][1]));
        }
        let g = KelvinHelmholtz::growth(&p, 0.0);
        // M(0) = 0.01 to round-off: evenly spaced points sum sin^2 to half
        // their number exactly, and the weights cancel in s/d.
        assert!((g.mode - 0.01).abs() < 1e-15, "{}", g.mode);
        assert_eq!(g.mode_reference, Some(0.01));
        // max rho v_y^2 / 2 = 2 * 0.01^2 / 2 at the middle stream's crests,
        // less what the rows miss of both: the densest row's rho (1.9994 at
        // n = 64) and the crest between two points (3e-8 in all, measured).
        assert!(
            g.energy < 1e-4 && g.energy > 1e-4 * (1.0 - 1e-3),
            "{}",
            g.energy
        );
        let measures = problem(64.0).measure(&(), &p, 0.0).unwrap();
        assert!(
            measures[0].value < 1e-13 && measures[1].value < 1e-13,
            "{measures:?}"
        );
        assert!(measures[2].value < 1e-3, "{measures:?}");
    }

    #[test]
    fn the_reference_is_read_and_interpolated() {
        let close = |t: f64, value: f64| {
            let r = reference_at(MODE_REFERENCE, t).unwrap();
            assert!((r / value - 1.0).abs() < 1e-14, "{t}: {r}");
        };
        close(1.5, 1.4794632471e-01);
        close(1.0, 4.7485221908e-02);
        let between = reference_at(MODE_REFERENCE, 1.01).unwrap();
        assert!(
            between > 4.7485221908e-02 && between < reference_at(MODE_REFERENCE, 1.02).unwrap()
        );
        assert_eq!(reference_at(MODE_REFERENCE, 1.6), None);
        assert!(reference_at(ENERGY_REFERENCE, 0.0).unwrap() > 9.9e-5);
    }

    #[test]
    fn other_parameters_than_the_references_are_refused() {
        let eos = IdealGas::new(1.4).unwrap();
        let gamma = KelvinHelmholtz {
            gamma: 1.4,
            ..problem(64.0)
        };
        assert!(
            gamma
                .build::<2>(&eos, 1.2, 2.0)
                .unwrap_err()
                .to_string()
                .contains("eos.gamma")
        );
        let late = KelvinHelmholtz {
            t_end: 2.0,
            ..problem(64.0)
        };
        assert!(
            late.particle_count::<2>(1.2, 2.0)
                .unwrap_err()
                .to_string()
                .contains("time.t_end")
        );
        let coarse = problem(4.0).particle_count::<2>(1.2, 2.0).unwrap_err();
        assert!(
            coarse.to_string().contains("problem.resolution"),
            "{coarse}"
        );
        let three = problem(64.0).particle_count::<3>(1.2, 2.0).unwrap_err();
        assert!(three.to_string().contains("problem.dimension"), "{three}");
    }
}

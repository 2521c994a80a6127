//! A uniform gas in the periodic box, its lattice points displaced and its
//! particles given random velocities: the problem of the end-to-end
//! benchmark (every particle active in every step, a nearly static flow)
//! and of the pairing test (a perturbed lattice left to settle).

use crate::glass::Arrange;
use crate::lattice::UnitBox;
use crate::parameters::{Key, KeyDefault, Parameters};
use crate::{Definition, ExactState, InitialConditions, Measure, Profile, Setup, SetupError};
use sph_core::{Domain, EquationOfState, Particles, Vector};
use sph_neighbours::{KdTreeSearch, NeighbourSearch};

/// A uniform gas of density `density` and pressure `pressure` in the
/// periodic box `[-1/2, 1/2]^D`, on a cubic lattice of `resolution` points
/// per unit length. Every coordinate of every point is moved by a number
/// uniform in `[-jitter, jitter]` lattice spacings, and every velocity
/// component drawn uniform in `[-velocity_jitter, velocity_jitter]` times
/// the sound speed. The draws come from a counter-based generator
/// (SplitMix64, Steele, Lea & Flood 2014) keyed by `seed`, the particle and
/// the axis, so the set is the same on every machine and thread count.
///
/// The expected solution is the uniform state itself; with velocities or
/// displacements it is so only on average, and the measures say how far the
/// particles are from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uniform {
    /// Particles per unit length.
    pub resolution: f64,
    /// Density.
    pub density: f64,
    /// Pressure.
    pub pressure: f64,
    /// Adiabatic index (for the sound speed `sqrt(gamma P / rho)`).
    pub gamma: f64,
    /// Largest displacement of a coordinate, in lattice spacings, in `[0, 1/2)`.
    pub jitter: f64,
    /// Largest velocity component, in units of the sound speed, `>= 0`.
    pub velocity_jitter: f64,
    /// The random stream.
    pub seed: u64,
}

/// SplitMix64's output for `state` (Steele, Lea & Flood 2014): a
/// well-mixed 64-bit number for every input, used here as a counter-based
/// generator.
fn splitmix64(state: u64) -> u64 {
    let mut z = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A number uniform in `[-1, 1)` for stream `seed`, draw `k`.
pub(crate) fn uniform_pm1(seed: u64, k: u64) -> f64 {
    let bits = splitmix64(splitmix64(seed) ^ k);
    // 53 random bits: a uniform double in [0, 1).
    let unit = (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    2.0 * unit - 1.0
}

impl Uniform {
    fn check<const D: usize>(&self) -> Result<UnitBox, SetupError> {
        let lattice = UnitBox::new::<D>(self.resolution)?;
        crate::positive("problem.density", self.density)?;
        crate::positive("problem.pressure", self.pressure)?;
        if !(self.jitter >= 0.0 && self.jitter < 0.5) {
            return Err(SetupError::Invalid {
                key: "problem.jitter",
                value: self.jitter,
                requirement: "must be in [0, 0.5) lattice spacings (so that no two points \
                              can coincide)"
                    .into(),
            });
        }
        if !(self.velocity_jitter >= 0.0 && self.velocity_jitter.is_finite()) {
            return Err(SetupError::Invalid {
                key: "problem.velocity_jitter",
                value: self.velocity_jitter,
                requirement: "must be a finite number >= 0 (in units of the sound speed)".into(),
            });
        }
        Ok(lattice)
    }

    /// The sound speed of the uniform state, `sqrt(gamma P / rho)`.
    pub fn sound_speed(&self) -> f64 {
        (self.gamma * self.pressure / self.density).sqrt()
    }
}

impl Definition for Uniform {
    const KIND: &'static str = "uniform";
    const PROFILE: Profile = Profile::Tube;
    /// The state stays uniform.
    type Solution = ();
    const KEYS: &'static [Key] = &[
        Key::new("density", KeyDefault::Number(1.0)),
        Key::new("pressure", KeyDefault::Number(1.0)),
        Key::new("jitter", KeyDefault::Number(0.0)),
        Key::new("velocity_jitter", KeyDefault::Number(0.0)),
        Key::new("seed", KeyDefault::Integer(1)),
    ];

    fn from_parameters(p: &Parameters) -> Result<Self, SetupError> {
        Ok(Self {
            resolution: p.resolution,
            density: p.positive("density")?,
            pressure: p.positive("pressure")?,
            gamma: p.gamma,
            jitter: p.number("jitter")?,
            velocity_jitter: p.number("velocity_jitter")?,
            seed: p.integer("seed")?,
        })
    }

    fn title(&self) -> String {
        format!(
            "uniform gas, rho = {}, P = {}, jitter {}, velocity jitter {} c_s",
            self.density, self.pressure, self.jitter, self.velocity_jitter
        )
    }

    fn solution(&self, _dimension: usize) -> Result<(), SetupError> {
        Ok(())
    }

    /// The uniform state.
    fn exact_at(&self, _: &(), _x: f64, _t: f64) -> ExactState {
        ExactState {
            rho: self.density,
            v: 0.0,
            p: self.pressure,
        }
    }

    /// The errors of `particles`: the mean `|rho - rho_0| / rho_0`, the
    /// root-mean-square velocity in units of the sound speed, the smallest
    /// distance between two particles in lattice spacings (the pairing
    /// instability drives it towards 0; a lattice has 1), and the fraction
    /// of the particles closer than [`PAIRED_SEPARATION`] spacings to another.
    fn measure<const D: usize>(
        &self,
        _: &(),
        particles: &Particles<D>,
        _t: f64,
    ) -> Result<Vec<Measure>, SetupError> {
        let n = particles.len().max(1) as f64;
        let rho = particles
            .density
            .iter()
            .map(|r| (r - self.density).abs())
            .sum::<f64>()
            / (n * self.density);
        let c = self.sound_speed();
        let v_rms = (particles
            .velocity
            .iter()
            .map(|v| v.norm_squared())
            .sum::<f64>()
            / n)
            .sqrt()
            / c;
        let dx = 1.0 / crate::lattice::points_along(self.resolution, 1.0) as f64;
        let nearest = nearest_separations(&UnitBox::domain::<D>(), &particles.position, dx);
        let (smallest, paired) = match &nearest {
            Some(d) => (
                d.iter().copied().fold(dx, f64::min),
                d.iter().filter(|&&r| r < PAIRED_SEPARATION * dx).count() as f64 / n,
            ),
            None => (f64::NAN, f64::NAN),
        };
        Ok(vec![
            Measure {
                name: "rho",
                label: "L1(rho)/rho_0",
                value: rho,
            },
            Measure {
                name: "v_rms",
                label: "v_rms / c_s",
                value: v_rms,
            },
            Measure {
                name: "min_separation",
                label: "smallest separation / dx",
                value: smallest / dx,
            },
            Measure {
                name: "paired",
                label: "fraction closer than 0.1 dx to another",
                value: paired,
            },
        ])
    }

    /// How many particles [`Setup::build`] would make.
    fn particle_count<const D: usize>(&self, _eta: f64, _zeta: f64) -> Result<usize, SetupError> {
        Ok(self.check::<D>()?.count)
    }

    /// The periodic box.
    fn domain<const D: usize>(&self, _eta: f64, _zeta: f64) -> Result<Domain<D>, SetupError> {
        self.check::<D>()?;
        Ok(UnitBox::domain())
    }
}

impl Setup for Uniform {
    /// Builds the particles at the points `place` gives for the lattice,
    /// displaced by the jitter; `eta` gives the first guess of `h`.
    fn build_with<const D: usize>(
        &self,
        eos: &impl EquationOfState,
        eta: f64,
        _zeta: f64,
        place: &mut impl Arrange<D>,
    ) -> Result<InitialConditions<D>, SetupError> {
        let lattice = self.check::<D>()?;
        let dx = lattice.dx;
        let mass = lattice.mass::<D>(self.density);
        let u = eos.internal_energy(self.density, self.pressure);
        let speed = self.velocity_jitter * self.sound_speed();
        let domain = UnitBox::domain::<D>();
        let points = lattice.arrange(place, "uniform", self.density)?;
        let mut particles = Particles::with_capacity(lattice.count);
        for (i, x) in points.into_iter().enumerate() {
            // Draws 2 D i + axis (positions) and 2 D i + D + axis (velocities).
            let draw = |k: usize| uniform_pm1(self.seed, (2 * D * i + k) as u64);
            let shift = Vector(core::array::from_fn(|a| self.jitter * dx * draw(a)));
            let v = Vector(core::array::from_fn(|a| speed * draw(D + a)));
            particles.push(domain.wrap(x + shift), v, mass, u, eta * dx);
        }
        Ok(InitialConditions { particles, domain })
    }
}

/// The separation, in lattice spacings, below which a particle counts as
/// paired: a tenth of the mean spacing (issue 16's measure of the pairing
/// instability; a jittered lattice has none so close).
pub const PAIRED_SEPARATION: f64 = 0.1;

/// Each particle's minimum-image distance to its nearest neighbour among
/// `positions` in the `domain`, or `cell` if none is closer than that,
/// from the gather lists of radius `cell` (the project's neighbour search;
/// `None` if it refuses the positions).
fn nearest_separations<const D: usize>(
    domain: &Domain<D>,
    positions: &[Vector<D>],
    cell: f64,
) -> Option<Vec<f64>> {
    let radii = vec![cell; positions.len()];
    let list = KdTreeSearch.gather(domain, positions, &radii).ok()?;
    Some(
        (0..positions.len())
            .map(|i| {
                list.separations(i, domain, positions)
                    .map(|(_, dx)| dx.norm())
                    .fold(cell, f64::min)
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::IdealGas;

    fn uniform(jitter: f64, velocity_jitter: f64) -> Uniform {
        Uniform {
            resolution: 10.0,
            density: 2.0,
            pressure: 3.0,
            gamma: 5.0 / 3.0,
            jitter,
            velocity_jitter,
            seed: 7,
        }
    }

    #[test]
    fn the_draws_are_uniform_in_minus_one_to_one() {
        let draws: Vec<f64> = (0..100_000).map(|k| uniform_pm1(3, k)).collect();
        assert!(draws.iter().all(|d| (-1.0..1.0).contains(d)));
        let mean = draws.iter().sum::<f64>() / draws.len() as f64;
        let var = draws.iter().map(|d| d * d).sum::<f64>() / draws.len() as f64;
        // Mean 0 and variance 1/3, within 4 standard errors (1/sqrt(3 n) for
        // the mean, sqrt(4/45 / n) for the variance).
        assert!(mean.abs() < 4.0 * (1.0 / 300_000f64).sqrt(), "mean {mean}");
        assert!(
            (var - 1.0 / 3.0).abs() < 4.0 * (4.0 / 45.0 / 100_000.0f64).sqrt(),
            "var {var}"
        );
    }

    #[test]
    fn a_perturbed_box_keeps_its_mass_and_bounds() {
        let eos = IdealGas::new(5.0 / 3.0).unwrap();
        let ic = uniform(0.3, 0.1).build::<3>(&eos, 1.2, 2.0).unwrap();
        let p = &ic.particles;
        assert_eq!(p.len(), 1000);
        let mass: f64 = p.mass.iter().sum();
        assert!((mass - 2.0).abs() < 1e-12);
        let c = uniform(0.0, 0.0).sound_speed();
        assert!((c - eos.sound_speed(2.0, eos.internal_energy(2.0, 3.0))).abs() < 1e-14);
        for i in 0..p.len() {
            assert!(p.position[i].0.iter().all(|x| (-0.5..0.5).contains(x)));
            assert!(p.velocity[i].0.iter().all(|v| v.abs() <= 0.1 * c));
        }
        // The same seed gives the same set.
        let again = uniform(0.3, 0.1).build::<3>(&eos, 1.2, 2.0).unwrap();
        assert_eq!(again.particles.position, p.position);
        // The smallest separation of a lattice is one spacing; a jitter of
        // 0.3 spacings brings two points at most 0.6 spacings closer.
        let lattice = uniform(0.0, 0.0).build::<3>(&eos, 1.2, 2.0).unwrap();
        let m = uniform(0.0, 0.0)
            .measure(&(), &lattice.particles, 0.0)
            .unwrap();
        assert!((m[2].value - 1.0).abs() < 1e-12, "{m:?}");
        let m = uniform(0.3, 0.1).measure(&(), p, 0.0).unwrap();
        assert!(m[2].value >= 0.4 - 1e-12 && m[2].value < 1.0, "{m:?}");
        assert!(m[1].value > 0.0 && m[1].value < 0.1 * 3f64.sqrt());
        assert_eq!(m[3].name, "paired");
        assert_eq!(m[3].value, 0.0);
    }

    #[test]
    fn the_smallest_separation_is_that_of_brute_force() {
        let eos = IdealGas::new(1.4).unwrap();
        let ic = uniform(0.45, 0.0).build::<2>(&eos, 1.2, 2.0).unwrap();
        let x = &ic.particles.position;
        let mut brute = f64::INFINITY;
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                brute = brute.min(ic.domain.separation(x[i], x[j]).norm());
            }
        }
        let nearest = nearest_separations(&ic.domain, x, 0.1).unwrap();
        let searched = nearest.iter().copied().fold(0.1, f64::min);
        assert_eq!(searched, brute.min(0.1));
        // Each particle's nearest, as brute force finds it.
        for i in [0, 17, x.len() - 1] {
            let own = (0..x.len())
                .filter(|&j| j != i)
                .map(|j| ic.domain.separation(x[i], x[j]).norm())
                .fold(0.1, f64::min);
            assert_eq!(nearest[i], own);
        }
    }

    #[test]
    fn bad_jitters_are_refused_by_name() {
        for (jitter, velocity, key) in [
            (0.5, 0.0, "problem.jitter"),
            (-0.1, 0.0, "problem.jitter"),
            (f64::NAN, 0.0, "problem.jitter"),
            (0.0, -1.0, "problem.velocity_jitter"),
            (0.0, f64::INFINITY, "problem.velocity_jitter"),
        ] {
            let err = uniform(jitter, velocity)
                .particle_count::<2>(1.2, 2.0)
                .unwrap_err();
            assert!(
                matches!(err, SetupError::Invalid { key: k, .. } if k == key),
                "{err}"
            );
        }
    }
}

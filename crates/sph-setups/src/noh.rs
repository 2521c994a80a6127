//! Noh's (1987) implosion: cold gas streaming radially inwards at a uniform
//! speed, stopped by an outgoing shock. A test of shock capturing in
//! strongly converging flow, and of "wall heating", the spurious excess of
//! internal energy (deficit of density) that schemes leave at the centre.

use crate::glass::{Arrange, only_lattice};
use crate::parameters::{Key, KeyDefault, Parameters};
use crate::radial::{density_l1, shell_means, shock_radius};
use crate::{Definition, ExactState, InitialConditions, Measure, Profile, Setup, SetupError};
use sph_core::{Domain, EquationOfState, Particles, Vector};

/// Noh's problem in `D` dimensions (planar, cylindrical, spherical): the
/// particles of a lattice with `resolution` points per unit length inside
/// a ball, with density `density`, pressure `pressure` (negligible; the
/// exact solution has none) and velocity `-speed` along the radius.
///
/// The exact solution (Noh 1987, section 5; Liska & Wendroff 2003, section
/// 4.5), with `v0 = speed` and `rho0 = density`: a shock leaves the centre
/// at speed `v_s = (gamma - 1) v0 / 2` (1/3 for gamma = 5/3). Behind it the
/// gas is at rest with
///
/// ```text
/// rho_2 = rho0 ((gamma + 1)/(gamma - 1))^D,    u_2 = v0^2 / 2,    P_2 = (gamma - 1) rho_2 u_2
/// ```
///
/// (16 and 16/3 in 2D with gamma = 5/3); ahead of it the gas still streams
/// in, compressed by the convergence alone: `rho = rho0 (1 + v0 t / r)^(D-1)`.
///
/// The ball has an open (free) surface. It is large enough that nothing
/// from it reaches the measured region (`r < 2 R_s(t_end)`) by `t_end`: the
/// particles starting there are cold and stream inwards at `v0`, so the
/// surface's disturbance travels with them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noh {
    /// Adiabatic index.
    pub gamma: f64,
    /// Particles per unit length.
    pub resolution: f64,
    /// Density of the inflow at t = 0.
    pub density: f64,
    /// Pressure of the inflow.
    pub pressure: f64,
    /// Inflow speed.
    pub speed: f64,
    /// End time.
    pub t_end: f64,
}

impl Noh {
    /// The shock's speed, `(gamma - 1) v0 / 2`.
    pub fn shock_speed(&self) -> f64 {
        0.5 * (self.gamma - 1.0) * self.speed
    }

    /// The exact state at radius `r` and time `t` in `dimension` dimensions; `v` is
    /// the radial velocity.
    pub fn state_at(&self, r: f64, t: f64, dimension: usize) -> ExactState {
        let g = self.gamma;
        if r < self.shock_speed() * t {
            let rho = self.density * ((g + 1.0) / (g - 1.0)).powi(dimension as i32);
            ExactState {
                rho,
                v: 0.0,
                p: (g - 1.0) * rho * 0.5 * self.speed * self.speed,
            }
        } else {
            let compression = self.compression(r, t, dimension);
            ExactState {
                rho: self.density * compression,
                v: -self.speed,
                // Adiabatic compression of the (negligible) initial pressure.
                p: self.pressure * compression.powf(g),
            }
        }
    }

    /// The compression of the inflow by convergence alone at radius `r` and
    /// time `t`, `(1 + v0 t / r)^(D-1)` (the exact solution ahead of the
    /// shock).
    pub fn compression(&self, r: f64, t: f64, dimension: usize) -> f64 {
        (1.0 + self.speed * t / r.max(f64::MIN_POSITIVE)).powi(dimension as i32 - 1)
    }

    /// The radius within which errors are measured at time `t`: twice the
    /// shock's.
    pub fn region(&self, t: f64) -> f64 {
        2.0 * self.shock_speed() * t
    }

    /// The initial ball's radius: the measured region plus the distance the
    /// inflow travels by `t_end`, plus four kernel supports of the lattice.
    fn radius(&self, support: f64) -> f64 {
        self.region(self.t_end) + self.speed * self.t_end + 4.0 * support / self.resolution
    }

    fn check<const D: usize>(&self) -> Result<(), SetupError> {
        for (key, value) in [
            ("problem.resolution", self.resolution),
            ("problem.density", self.density),
            ("problem.pressure", self.pressure),
            ("problem.speed", self.speed),
            ("time.t_end", self.t_end),
        ] {
            crate::positive(key, value)?;
        }
        // The post-shock gas, compressed to rho_2, is measured inside the
        // shock (and its centre inside a quarter of it).
        let dimension = D;
        let rho_2 = self.state_at(0.0, self.t_end, dimension).rho;
        let spacing = (self.density / rho_2).powf(1.0 / dimension as f64) / self.resolution;
        crate::measurable(
            self.resolution,
            0.25 * self.shock_speed() * self.t_end,
            spacing,
            "the central quarter of the shocked region at t_end",
        )
    }

    /// The ball's lattice points, row by row along the last axis: for each
    /// cell of the other axes (the row's point with last coordinate 0), the
    /// range of indices `k` along the last axis whose points lie within the
    /// ball. Counting and building both read these ranges, so they agree,
    /// and counting takes `n^(D-1)` steps, not `n^D`.
    fn rows<const D: usize>(
        &self,
        support: f64,
    ) -> Result<impl Iterator<Item = (Vector<D>, std::ops::Range<usize>)>, SetupError> {
        self.check::<D>()?;
        let dx = 1.0 / self.resolution;
        let radius = self.radius(support);
        let cells = 2.0 * (radius / dx).ceil();
        // The cube's count bounds the ball's.
        crate::count_limit(cells.powi(D as i32).min(1e18) as usize)?;
        let n = cells as usize;
        let lower = -0.5 * cells * dx;
        let coordinate = move |k: usize| lower + (k as f64 + 0.5) * dx;
        let prefixes = n.pow(D as u32 - 1);
        Ok((0..prefixes).filter_map(move |cell| {
            let mut x = Vector::<D>::ZERO;
            let mut rest = cell;
            for axis in 0..D - 1 {
                x[axis] = coordinate(rest % n);
                rest /= n;
            }
            let room = radius * radius - x.norm_squared();
            if room < 0.0 {
                return None;
            }
            let w = room.sqrt();
            let first = ((-w - lower) / dx - 0.5).ceil().max(0.0) as usize;
            let last = ((w - lower) / dx - 0.5).floor();
            if last < 0.0 {
                return None;
            }
            let end = (last as usize + 1).min(n);
            (first < end).then_some((x, first..end))
        }))
    }
}

impl Definition for Noh {
    const KIND: &'static str = "noh";
    const NO_GLASS: Option<&'static str> =
        Some("its gas is a ball of particles with a free edge, not a periodic box");
    const PROFILE: Profile = Profile::Radial;
    /// The dimension (the solution is in closed form).
    type Solution = usize;
    const KEYS: &'static [Key] = &[
        Key::new("density", KeyDefault::Number(1.0)),
        // The exact solution takes the inflow as cold.
        Key::new("pressure", KeyDefault::Number(1e-6)),
        Key::new("speed", KeyDefault::Number(1.0)),
    ];

    fn from_parameters(p: &Parameters) -> Result<Self, SetupError> {
        Ok(Self {
            gamma: p.gamma,
            resolution: p.resolution,
            density: p.positive("density")?,
            pressure: p.positive("pressure")?,
            speed: p.positive("speed")?,
            t_end: p.t_end,
        })
    }

    fn title(&self) -> String {
        format!(
            "Noh implosion, inflow speed {}, rho = {}",
            self.speed, self.density
        )
    }

    fn solution(&self, dimension: usize) -> Result<usize, SetupError> {
        Ok(dimension)
    }

    /// From the centre over the measured region ([`Noh::region`]).
    fn profile_range(&self, _dimension: &usize, t: f64) -> (f64, f64) {
        (0.0, self.region(t).max(0.05))
    }

    fn exact_at(&self, dimension: &usize, r: f64, t: f64) -> ExactState {
        self.state_at(r, t, *dimension)
    }

    /// How many particles [`Setup::build`] would make: a ball four kernel
    /// supports (`eta zeta` spacings each) wider than what the inflow and
    /// the measured region cover by `t_end`.
    fn particle_count<const D: usize>(&self, eta: f64, zeta: f64) -> Result<usize, SetupError> {
        Ok(self.rows::<D>(eta * zeta)?.map(|(_, k)| k.len()).sum())
    }

    /// The box: open, the cube around the initial ball.
    fn domain<const D: usize>(&self, eta: f64, zeta: f64) -> Result<Domain<D>, SetupError> {
        self.check::<D>()?;
        let radius = self.radius(eta * zeta);
        Ok(Domain::open(Vector::splat(-radius), Vector::splat(radius)).expect("radius > 0"))
    }

    /// The errors of `particles` at time `t`:
    ///
    /// - `shock`: `|R / R_exact - 1|`, the shock radius `R` from the radial
    ///   density profile (where it falls half-way from its peak to the
    ///   exact pre-shock density), against `R_exact = v_s t`: the error of
    ///   the mean shock speed;
    /// - `rho2`: `|<rho> / rho_2 - 1|`, the mean density of the particles
    ///   with `0.5 R_exact < r < 0.9 R_exact` against the exact
    ///   post-shock density;
    /// - `wall`: `|1 - <rho> / rho_2|`, the same for `r < 0.25 R_exact`: the
    ///   density deficit of wall heating at the centre;
    /// - `rho`: L1 of the density over `r < 2 R_exact`.
    fn measure<const D: usize>(
        &self,
        _dimension: &usize,
        particles: &Particles<D>,
        t: f64,
    ) -> Result<Vec<Measure>, SetupError> {
        let exact_shock = self.shock_speed() * t;
        let rho_2 = self.state_at(0.0, t, D).rho;
        let mean_in = |lo: f64, hi: f64| {
            let (sum, n) = (0..particles.len())
                .filter(|&i| (lo..hi).contains(&particles.position[i].norm()))
                .fold((0.0, 0usize), |(s, n), i| (s + particles.density[i], n + 1));
            if n > 0 { sum / n as f64 } else { f64::NAN }
        };
        // Shells of half the post-shock spacing.
        let dr = 0.5 / self.resolution * (self.density / rho_2).powf(1.0 / D as f64);
        let profile = shell_means(particles, dr, self.region(t), |i| particles.density[i]);
        // Half-way to the inflow's density where the shock is (not to the
        // exact post-shock density inside the exact shock radius).
        let radius = shock_radius(&profile, |r| self.density * self.compression(r, t, D));
        let l1 = density_l1(particles, self.region(t), |r| self.state_at(r, t, D).rho);
        Ok(vec![
            Measure {
                name: "shock",
                label: "shock radius error",
                value: radius.map_or(f64::NAN, |r| (r / exact_shock - 1.0).abs()),
            },
            Measure {
                name: "rho2",
                label: "post-shock rho error",
                value: (mean_in(0.5 * exact_shock, 0.9 * exact_shock) / rho_2 - 1.0).abs(),
            },
            Measure {
                name: "wall",
                label: "central rho deficit",
                value: (1.0 - mean_in(0.0, 0.25 * exact_shock) / rho_2).abs(),
            },
            Measure {
                name: "rho",
                label: "L1(rho)",
                value: l1,
            },
        ])
    }
}

impl Setup for Noh {
    /// Builds the particles on the lattice (Noh's has no other start);
    /// `eta` gives the first guess of `h`, `eta` times the kernel's support
    /// `zeta` the margin of [`particle_count`](Definition::particle_count).
    fn build_with<const D: usize>(
        &self,
        eos: &impl EquationOfState,
        eta: f64,
        zeta: f64,
        place: &mut impl Arrange<D>,
    ) -> Result<InitialConditions<D>, SetupError> {
        only_lattice::<Self, D>(place)?;
        let support = eta * zeta;
        let dx = 1.0 / self.resolution;
        let mass = self.density * dx.powi(D as i32);
        let u = eos.internal_energy(self.density, self.pressure);
        let mut particles = Particles::with_capacity(self.particle_count::<D>(eta, zeta)?);
        let cells = 2.0 * (self.radius(support) / dx).ceil();
        let lower = -0.5 * cells * dx;
        for (row, range) in self.rows::<D>(support)? {
            for k in range {
                let mut x = row;
                x[D - 1] = lower + (k as f64 + 0.5) * dx;
                let v = x * (-self.speed / x.norm());
                particles.push(x, v, mass, u, eta * dx);
            }
        }
        Ok(InitialConditions {
            particles,
            domain: self.domain::<D>(eta, zeta)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::IdealGas;

    fn noh() -> Noh {
        Noh {
            gamma: 5.0 / 3.0,
            resolution: 50.0,
            density: 1.0,
            pressure: 1e-6,
            speed: 1.0,
            t_end: 0.6,
        }
    }

    #[test]
    fn the_exact_solution_has_noh_s_values() {
        let n = noh();
        assert!((n.shock_speed() - 1.0 / 3.0).abs() < 1e-15);
        // 2D: 16 behind the shock, 4 just ahead of it at t = 0.6 (r = 0.2).
        let behind = n.state_at(0.199, 0.6, 2);
        assert!((behind.rho - 16.0).abs() < 1e-12);
        assert!((behind.p - 16.0 / 3.0).abs() < 1e-12);
        assert!((n.state_at(0.2 + 1e-12, 0.6, 2).rho - 4.0).abs() < 1e-9);
        // 3D: 64 and (1 + 3)^2 = 16; 1D: 4 and 1.
        assert!((n.state_at(0.1, 0.6, 3).rho - 64.0).abs() < 1e-12);
        assert!((n.state_at(0.2 + 1e-12, 0.6, 3).rho - 16.0).abs() < 1e-9);
        assert!((n.state_at(0.1, 0.6, 1).rho - 4.0).abs() < 1e-12);
        assert!((n.state_at(0.3, 0.6, 1).rho - 1.0).abs() < 1e-12);
        // Mass: what streamed through r = R in [0, t] is what is behind it.
        // In 2D, 2 pi R rho_2 R / 2... checked as the flux balance
        // rho_2 v_s = rho_ahead (v0 + v_s) at the shock (Rankine-Hugoniot).
        let ahead = n.state_at(0.2 + 1e-12, 0.6, 2).rho;
        assert!((16.0 * n.shock_speed() - ahead * (1.0 + n.shock_speed())).abs() < 1e-9);
    }

    #[test]
    fn the_ball_is_counted_as_built_in_every_dimension() {
        let eos = IdealGas::new(5.0 / 3.0).unwrap();
        let n = Noh {
            resolution: 20.0,
            ..noh()
        };
        fn check<const D: usize>(n: &Noh, eos: &IdealGas) {
            let ic = n.build::<D>(eos, 1.0, 2.0).unwrap();
            let p = &ic.particles;
            assert_eq!(p.len(), n.particle_count::<D>(1.0, 2.0).unwrap(), "{D}D");
            let radius = n.radius(2.0);
            assert!(
                p.position
                    .iter()
                    .all(|x| x.norm() <= radius * (1.0 + 1e-12))
            );
            // The ball's volume, to the lattice's resolution.
            let volume = sph_core::unit_ball_volume::<D>() * radius.powi(D as i32);
            let expected = volume * n.resolution.powi(D as i32);
            let rel = (p.len() as f64 / expected - 1.0).abs();
            assert!(rel < 0.05, "{D}D: {} vs {expected}", p.len());
            let centre: Vector<D> = p.position.iter().copied().sum();
            assert!(centre.norm() < 1e-9 * p.len() as f64, "{D}D: {centre:?}");
        }
        check::<1>(&n, &eos);
        check::<2>(&n, &eos);
        check::<3>(&n, &eos);
        // An absurd resolution is refused before anything is counted.
        let huge = Noh {
            resolution: 1e7,
            ..noh()
        };
        assert!(matches!(
            huge.particle_count::<3>(1.0, 2.0),
            Err(SetupError::TooManyParticles(_))
        ));
    }

    #[test]
    fn the_ball_streams_inwards_and_the_exact_state_measures_zero() {
        let eos = IdealGas::new(5.0 / 3.0).unwrap();
        let n = noh();
        let ic = n.build::<2>(&eos, 1.0, 3.0).unwrap();
        let p = &ic.particles;
        assert_eq!(p.len(), n.particle_count::<2>(1.0, 3.0).unwrap());
        // The ball reaches 0.4 + 0.6 + 4 supports = 1.24.
        let r_max = p.position.iter().map(|x| x.norm()).fold(0.0, f64::max);
        assert!(r_max > 1.2 && r_max <= 1.24, "{r_max}");
        for i in 0..p.len() {
            let radial = p.velocity[i].dot(p.position[i]) / p.position[i].norm();
            assert!((radial + 1.0).abs() < 1e-12);
        }
        // The exact solution put on the particles measures no error.
        let mut q = p.clone();
        for i in 0..q.len() {
            q.density[i] = n.state_at(q.position[i].norm(), 0.6, 2).rho;
        }
        let m = n.measure(&2, &q, 0.6).unwrap();
        assert!(m[1].value < 1e-12 && m[2].value.abs() < 1e-12 && m[3].value < 1e-12);
        assert!(m[0].value < 0.02, "{m:?}");
    }
}

//! The hydrostatic equilibrium test of Saitoh & Makino (2013, ApJ 768, 44;
//! the test of that name among their numerical tests): a dense square in
//! pressure equilibrium with lighter surroundings. Nothing should happen; in
//! standard SPH the spurious surface tension at the density jump
//! (the notes' `A_i != 0`) rounds the square off and mixes its edge, while
//! density-independent SPH keeps it square.

use crate::glass::{Arrange, only_lattice};
use crate::lattice::{UnitBox, lattice, points_along};
use crate::parameters::{Key, KeyDefault, Parameters};
use crate::{Definition, ExactState, InitialConditions, Measure, Profile, Setup, SetupError};
use sph_core::{Domain, EquationOfState, Particles, Vector};

/// Half the side of the dense square.
pub const SQUARE_HALF_WIDTH: f64 = 0.25;

/// Saitoh & Makino's hydrostatic square in the periodic unit box
/// `[-1/2, 1/2]^2` (2D only): density `rho_inside` for `|x|, |y| < 1/4`
/// and `rho_outside` elsewhere, uniform pressure `P0`, and the bulk
/// velocity `v0` everywhere, so that the exact solution is the square
/// carried along (periodically):
///
/// ```text
/// rho(x, t) = rho_inside  if |x - v0 t|, |y - v0 t| < 1/4 (minimum image),  else rho_outside;
/// v = v0;  P = P0.
/// ```
///
/// Saitoh & Makino take density 4 inside and 1 outside, `P0 = 2.5`, `gamma
/// = 5/3`, at rest, with equal-mass particles on lattices: 64^2 points
/// outside (less those of the square) and 4096 inside.
///
/// The particles have equal masses, `m = rho_outside dx^2`:
///
/// - outside, the points of a square lattice with `n` points per unit
///   length, `n = resolution` rounded to the nearest multiple of 4 (so that
///   the square's edges lie half-way between its rows), spacing `dx = 1/n`,
///   less the `(n/2)^2` inside the square;
/// - inside, a square lattice filling the square, `n_in = round((n/2)
///   (rho_inside/rho_outside)^(1/2))` points along each side, spacing
///   `1/(2 n_in)` (`dx/2` for the density ratio 4), its edges also half-way
///   between rows.
///
/// The square's density is then `rho_outside (2 n_in / n)^2`: `rho_inside`
/// exactly when `(n/2) (rho_inside/rho_outside)^(1/2)` is a whole number
/// (the ratios 4 and 9 at every `n`), within about `1/n_in` of it
/// otherwise; the exact solution
/// ([`HydrostaticSquareSolution`]) uses that realised density. The inner
/// particles come first, ids `0..n_in^2`, so a measure can tell them by
/// id wherever a reordering puts them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HydrostaticSquare {
    /// Density inside the square (`problem.rho_inside`; 4 in the paper).
    pub rho_inside: f64,
    /// Density outside (`problem.rho_outside`; 1).
    pub rho_outside: f64,
    /// The pressure `P0` everywhere (`problem.pressure`; 2.5).
    pub pressure: f64,
    /// The bulk velocity `v0` (`problem.velocity`; at rest in the paper).
    pub velocity: [f64; 2],
    /// Adiabatic index of the ideal gas (`eos.gamma`; 5/3); the equilibrium
    /// holds for any, the internal energies come from the equation of state.
    pub gamma: f64,
    /// Points per unit length of the outer lattice (`problem.resolution`).
    pub resolution: f64,
    /// End time (`time.t_end`).
    pub t_end: f64,
}

/// The exact solution of a [`HydrostaticSquare`]: the square, with its
/// realised density, carried along at the bulk velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HydrostaticSquareSolution {
    /// The square's density as its lattice realises it.
    pub rho_inside: f64,
    /// Density outside.
    pub rho_outside: f64,
    /// The uniform pressure.
    pub pressure: f64,
    /// The bulk velocity.
    pub velocity: [f64; 2],
    /// How many particles start in the square (ids `0..inner`).
    pub inner: usize,
}

/// The two lattices.
#[derive(Clone, Copy, Debug)]
struct Layout {
    /// Outer lattice points per unit length.
    n: usize,
    /// Inner lattice points along a side of the square.
    n_inner: usize,
    /// Particles in the square, `n_inner^2`.
    inner: usize,
    /// Particles outside, `n^2 - (n/2)^2`.
    outer: usize,
}

impl HydrostaticSquare {
    fn layout<const D: usize>(&self) -> Result<Layout, SetupError> {
        crate::defined_in::<Self>(D)?;
        for (key, value) in [
            ("problem.rho_inside", self.rho_inside),
            ("problem.rho_outside", self.rho_outside),
            ("problem.pressure", self.pressure),
            ("problem.resolution", self.resolution),
            ("time.t_end", self.t_end),
        ] {
            crate::positive(key, value)?;
        }
        if let Some(&v) = self.velocity.iter().find(|v| !v.is_finite()) {
            return Err(SetupError::Invalid {
                key: "problem.velocity",
                value: v,
                requirement: "must be two finite numbers".into(),
            });
        }
        if !(self.gamma.is_finite() && self.gamma > 1.0) {
            return Err(SetupError::Invalid {
                key: "eos.gamma",
                value: self.gamma,
                requirement: "must be a finite number > 1".into(),
            });
        }
        // Saturating: an absurd resolution must give an error, not overflow.
        let n = points_along(self.resolution / 4.0, 1.0).saturating_mul(4);
        let ratio = self.rho_inside / self.rho_outside;
        let n_inner = (((n / 2) as f64 * ratio.sqrt()).round() as usize).max(1);
        let inner = n_inner.saturating_mul(n_inner);
        let outer = n
            .saturating_mul(n)
            .saturating_sub((n / 2).saturating_mul(n / 2));
        crate::count_limit(inner.saturating_add(outer))?;
        Ok(Layout {
            n,
            n_inner,
            inner,
            outer,
        })
    }
}

impl Definition for HydrostaticSquare {
    const KIND: &'static str = "hydrostatic_square";
    const DIMENSIONS: &'static [usize] = &[2];
    const NO_GLASS: Option<&'static str> =
        Some("its ambient gas fills a periodic box with a square hole");
    const PROFILE: Profile = Profile::Tube;
    type Solution = HydrostaticSquareSolution;
    const KEYS: &'static [Key] = &[
        Key::new("rho_inside", KeyDefault::Number(4.0)),
        Key::new("rho_outside", KeyDefault::Number(1.0)),
        Key::new("pressure", KeyDefault::Number(2.5)),
        Key::new("velocity", KeyDefault::Numbers(&[0.0, 0.0])),
    ];

    fn from_parameters(p: &Parameters) -> Result<Self, SetupError> {
        let v = p.numbers("velocity", 2, "must be [vx, vy], two finite numbers")?;
        Ok(Self {
            rho_inside: p.positive("rho_inside")?,
            rho_outside: p.positive("rho_outside")?,
            pressure: p.positive("pressure")?,
            velocity: [v[0], v[1]],
            gamma: p.gamma,
            resolution: p.resolution,
            t_end: p.t_end,
        })
    }

    fn title(&self) -> String {
        format!(
            "hydrostatic square, rho {} in {}, P = {}, v = {:?}",
            self.rho_inside, self.rho_outside, self.pressure, self.velocity
        )
    }

    /// The exact solution (2D only), or why the problem is invalid.
    fn solution(&self, dimension: usize) -> Result<HydrostaticSquareSolution, SetupError> {
        crate::defined_in::<Self>(dimension)?;
        let layout = self.layout::<2>()?;
        let side = 2 * layout.n_inner;
        Ok(HydrostaticSquareSolution {
            // Whole numbers below 2^53, so exact where the ratio is.
            rho_inside: self.rho_outside * (side as f64 * side as f64)
                / (layout.n as f64 * layout.n as f64),
            rho_outside: self.rho_outside,
            pressure: self.pressure,
            velocity: self.velocity,
            inner: layout.inner,
        })
    }

    /// How many particles [`Setup::build`] would make.
    fn particle_count<const D: usize>(&self, _eta: f64, _zeta: f64) -> Result<usize, SetupError> {
        let layout = self.layout::<D>()?;
        Ok(layout.inner + layout.outer)
    }

    /// The periodic unit box.
    fn domain<const D: usize>(&self, _eta: f64, _zeta: f64) -> Result<Domain<D>, SetupError> {
        self.layout::<D>()?;
        Ok(UnitBox::domain())
    }

    fn exact_at(&self, solution: &HydrostaticSquareSolution, x: f64, t: f64) -> ExactState {
        solution.exact_at(x, t)
    }

    /// [`HydrostaticSquareSolution::measure`].
    fn measure<const D: usize>(
        &self,
        solution: &HydrostaticSquareSolution,
        particles: &Particles<D>,
        t: f64,
    ) -> Result<Vec<Measure>, SetupError> {
        solution.measure(particles, t)
    }
}

impl HydrostaticSquareSolution {
    /// The offset of `x` from the square's centre at time `t`, `x - v0 t`
    /// as the minimum image in the unit box.
    fn offset(&self, x: f64, axis: usize, t: f64) -> f64 {
        let d = x - self.velocity[axis] * t;
        d - d.round()
    }

    /// Whether the point `(x, y)` is inside the moved square at time `t`.
    pub fn inside(&self, x: f64, y: f64, t: f64) -> bool {
        self.offset(x, 0, t).abs() < SQUARE_HALF_WIDTH
            && self.offset(y, 1, t).abs() < SQUARE_HALF_WIDTH
    }

    /// The exact density at `(x, y)` and time `t`.
    pub fn density(&self, x: f64, y: f64, t: f64) -> f64 {
        if self.inside(x, y, t) {
            self.rho_inside
        } else {
            self.rho_outside
        }
    }

    /// The exact state at `x` on the line along x through the square's
    /// centre at time `t` (a [`Profile::Tube`](crate::Profile::Tube)
    /// profile; `v` is the velocity along x).
    pub fn exact_at(&self, x: f64, t: f64) -> ExactState {
        ExactState {
            rho: self.density(x, self.velocity[1] * t, t),
            v: self.velocity[0],
            p: self.pressure,
        }
    }

    /// The errors of `particles` at time `t` (2D only):
    ///
    /// - `outside`: the fraction of the square's particles (ids
    ///   `0..inner`) that are not inside the moved square (0 is perfect);
    /// - `rho_l1`: `mean_i |rho_i - rho(x_i, t)| / rho_outside` over every
    ///   particle, against the moved square.
    pub fn measure<const D: usize>(
        &self,
        particles: &Particles<D>,
        t: f64,
    ) -> Result<Vec<Measure>, SetupError> {
        crate::defined_in::<HydrostaticSquare>(D)?;
        let mut escaped = 0usize;
        let mut rho_sum = 0.0;
        for i in 0..particles.len() {
            let x = particles.position[i];
            let inside = self.inside(x[0], x[1], t);
            if particles.id[i] < self.inner as u64 && !inside {
                escaped += 1;
            }
            let exact = if inside {
                self.rho_inside
            } else {
                self.rho_outside
            };
            rho_sum += (particles.density[i] - exact).abs();
        }
        Ok(vec![
            Measure {
                name: "outside",
                label: "fraction of the square's particles outside it",
                value: escaped as f64 / self.inner.max(1) as f64,
            },
            Measure {
                name: "rho_l1",
                label: "L1(rho) / rho_out",
                value: rho_sum / (particles.len().max(1) as f64 * self.rho_outside),
            },
        ])
    }
}

impl Setup for HydrostaticSquare {
    /// Builds the particles (2D only): the square's first, then the
    /// surroundings'. `eos` gives the internal energies from the pressure,
    /// `eta` (in `h = eta (m/rho)^(1/D)`) the first guess of `h`. Only on
    /// the lattice.
    fn build_with<const D: usize>(
        &self,
        eos: &impl EquationOfState,
        eta: f64,
        _zeta: f64,
        place: &mut impl Arrange<D>,
    ) -> Result<InitialConditions<D>, SetupError> {
        only_lattice::<Self, D>(place)?;
        let layout = self.layout::<D>()?;
        let solution = self.solution(D)?;
        let dx = 1.0 / layout.n as f64;
        let dx_inner = 2.0 * SQUARE_HALF_WIDTH / layout.n_inner as f64;
        let mass = self.rho_outside * dx * dx;
        let mut velocity = Vector::ZERO;
        velocity[0] = self.velocity[0];
        velocity[1] = self.velocity[1];
        let mut particles = Particles::with_capacity(layout.inner + layout.outer);
        let u = eos.internal_energy(solution.rho_inside, self.pressure);
        for x in lattice::<D>(layout.n_inner, -SQUARE_HALF_WIDTH, dx_inner) {
            particles.push(x, velocity, mass, u, eta * dx_inner);
        }
        let u = eos.internal_energy(self.rho_outside, self.pressure);
        for x in lattice::<D>(layout.n, -0.5, dx) {
            if !(x[0].abs() < SQUARE_HALF_WIDTH && x[1].abs() < SQUARE_HALF_WIDTH) {
                particles.push(x, velocity, mass, u, eta * dx);
            }
        }
        debug_assert_eq!(particles.len(), layout.inner + layout.outer);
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

    fn square() -> HydrostaticSquare {
        HydrostaticSquare {
            rho_inside: 4.0,
            rho_outside: 1.0,
            pressure: 2.5,
            velocity: [0.0, 0.0],
            gamma: 5.0 / 3.0,
            resolution: 64.0,
            t_end: 8.0,
        }
    }

    fn eos() -> IdealGas {
        IdealGas::new(5.0 / 3.0).unwrap()
    }

    fn value(measures: &[Measure], name: &str) -> f64 {
        measures.iter().find(|m| m.name == name).unwrap().value
    }

    fn exact_density(p: &mut Particles<2>, solution: &HydrostaticSquareSolution, t: f64) {
        for i in 0..p.len() {
            let x = p.position[i];
            p.density[i] = solution.density(x[0], x[1], t);
        }
        p.apply_eos(&eos());
    }

    #[test]
    fn an_absurd_resolution_is_refused_not_overflowed() {
        for resolution in [1e12, 1e300] {
            let s = HydrostaticSquare {
                resolution,
                ..square()
            };
            assert!(matches!(
                s.particle_count::<2>(1.2, 2.0),
                Err(SetupError::TooManyParticles(_))
            ));
        }
    }

    #[test]
    fn the_paper_s_square_has_4096_inner_and_3072_outer_particles_of_equal_mass() {
        let s = square();
        let ic = s.build::<2>(&eos(), 1.2, 2.0).unwrap();
        let p = &ic.particles;
        p.validate().unwrap();
        assert_eq!(p.len(), 4096 + 3072);
        assert_eq!(s.particle_count::<2>(1.2, 2.0).unwrap(), 7168);
        assert!(p.mass.iter().all(|&m| m == 1.0 / 4096.0));
        let solution = s.solution(2).unwrap();
        assert_eq!(solution.rho_inside, 4.0);
        assert_eq!(solution.inner, 4096);
        // The inner particles come first: ids 0..4096, inside the square,
        // spacing 1/128, half a spacing from its edges.
        assert!((0..4096).all(
            |i| p.id[i] == i as u64 && solution.inside(p.position[i][0], p.position[i][1], 0.0)
        ));
        assert_eq!(p.position[0], Vector([-0.25 + 0.5 / 128.0; 2]));
        assert_eq!(p.position[1][0] - p.position[0][0], 1.0 / 128.0);
        assert!((4096..p.len()).all(|i| !solution.inside(p.position[i][0], p.position[i][1], 0.0)));
        // The outer lattice's nearest rows are half a spacing outside.
        let nearest = (4096..p.len())
            .map(|i| p.position[i][0].abs().min(p.position[i][1].abs()))
            .filter(|&d| d > 0.25)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(nearest, 0.25 + 0.5 / 64.0);
        // u = P / ((gamma - 1) rho): 0.9375 inside, 3.75 outside.
        assert!((p.internal_energy[0] - 0.9375).abs() < 1e-12);
        assert!((p.internal_energy[4096] - 3.75).abs() < 1e-12);
        assert!(p.position.iter().all(|&x| ic.domain.contains(x)));
        assert!(ic.domain.is_periodic(0) && ic.domain.is_periodic(1));
    }

    #[test]
    fn the_initial_and_the_moved_state_measure_zero() {
        let s = HydrostaticSquare {
            velocity: [0.3, -0.2],
            ..square()
        };
        let solution = s.solution(2).unwrap();
        let ic = s.build::<2>(&eos(), 1.2, 2.0).unwrap();
        let mut p = ic.particles.clone();
        exact_density(&mut p, &solution, 0.0);
        let m = solution.measure(&p, 0.0).unwrap();
        assert_eq!(m.len(), 2);
        assert!(m.iter().all(|m| m.value == 0.0), "{m:?}");

        // Moved with the flow for t = 2.5 (across the seams), wrapped and
        // reordered: still zero.
        let t = 2.5;
        let mut p = ic.particles;
        for i in 0..p.len() {
            p.position[i] = ic.domain.wrap(p.position[i] + p.velocity[i] * t);
        }
        let order: Vec<usize> = (0..p.len()).rev().collect();
        p.permute(&order);
        exact_density(&mut p, &solution, t);
        let m = solution.measure(&p, t).unwrap();
        assert!(m.iter().all(|m| m.value == 0.0), "{m:?}");
        let e = solution.exact_at(0.75 - 0.1, t);
        assert_eq!((e.rho, e.v, e.p), (4.0, 0.3, 2.5));
        assert_eq!(solution.exact_at(0.75 - 0.26 - 1.0, t).rho, 1.0);
    }

    #[test]
    fn particles_left_behind_by_the_moved_square_are_counted() {
        // The square moves by 8 inner spacings (1/16) along x; the particles
        // stay put with their initial densities.
        let s = HydrostaticSquare {
            velocity: [1.0 / 16.0, 0.0],
            ..square()
        };
        let solution = s.solution(2).unwrap();
        let mut p = s.build::<2>(&eos(), 1.2, 2.0).unwrap().particles;
        exact_density(&mut p, &solution, 0.0);
        let m = solution.measure(&p, 1.0).unwrap();
        // 8 of the square's 64 columns are outside it now.
        assert!((value(&m, "outside") - 0.125).abs() < 1e-15, "{m:?}");
        // 8 x 64 inner particles (4 where 1 is exact) and 4 outer columns of
        // 32 in x in (1/4, 5/16) (1 where 4 is): 640 errors of 3.
        assert!((value(&m, "rho_l1") - 640.0 * 3.0 / 7168.0).abs() < 1e-12);
    }

    #[test]
    fn other_resolutions_and_ratios() {
        // 50 points per unit length become 52 (a multiple of 4); ratio 2
        // gives round(26 sqrt 2) = 37 points along the square's side, and
        // density (74/52)^2 = 2.025.
        let s = HydrostaticSquare {
            rho_inside: 2.0,
            resolution: 50.0,
            ..square()
        };
        let solution = s.solution(2).unwrap();
        assert_eq!(solution.inner, 37 * 37);
        assert!((solution.rho_inside - (74.0f64 / 52.0).powi(2)).abs() < 1e-14);
        let ic = s.build::<2>(&eos(), 1.2, 2.0).unwrap();
        assert_eq!(ic.particles.len(), 37 * 37 + 52 * 52 - 26 * 26);
        // Particles per area give the densities.
        let p = &ic.particles;
        let inner = p
            .position
            .iter()
            .filter(|x| x[0].abs() < 0.25 && x[1].abs() < 0.25);
        assert!((inner.count() as f64 * p.mass[0] / 0.25 - solution.rho_inside).abs() < 1e-12);
    }

    #[test]
    fn the_problem_answers_for_the_square() {
        use crate::{Problem, Profile, Solution};
        let problem = Problem::HydrostaticSquare(square());
        assert_eq!(problem.kind(), "hydrostatic_square");
        assert_eq!(problem.profile(), Profile::Tube);
        let err = problem.solution(3).unwrap_err();
        assert!(err.to_string().contains("problem.dimension"), "{err}");
        let solution = problem.solution(2).unwrap();
        assert_eq!(problem.profile_range(&solution, 1.0), (-0.5, 0.5));
        assert_eq!(problem.exact_at(&solution, 0.2, 1.0).rho, 4.0);
        assert_eq!(problem.exact_at(&solution, 0.3, 1.0).rho, 1.0);
        assert_eq!(problem.particle_count::<2>(1.2, 2.0).unwrap(), 7168);
        assert!(problem.domain::<2>(1.2, 2.0).unwrap().is_periodic(1));
        let mut p = problem.build::<2>(&eos(), 1.2, 2.0).unwrap().particles;
        let Solution::HydrostaticSquare(exact) = solution else {
            panic!("{solution:?}")
        };
        exact_density(&mut p, &exact, 0.0);
        let m = problem.measure(&solution, &p, 0.0).unwrap();
        let names: Vec<_> = m.iter().map(|m| m.name).collect();
        assert_eq!(names, ["outside", "rho_l1"]);
        assert!(m.iter().all(|m| m.value == 0.0), "{m:?}");
    }

    #[test]
    fn other_dimensions_and_bad_parameters_are_refused() {
        let eos = eos();
        let err = square().build::<3>(&eos, 1.2, 2.0).unwrap_err();
        assert!(err.to_string().contains("problem.dimension"), "{err}");
        assert!(matches!(
            square().particle_count::<1>(1.2, 2.0),
            Err(SetupError::Dimension { dimension: 1, .. })
        ));
        let p = Particles::<3>::new();
        let solution = square().solution(2).unwrap();
        assert!(solution.measure(&p, 0.0).is_err());
        for (s, key) in [
            (
                HydrostaticSquare {
                    rho_inside: -4.0,
                    ..square()
                },
                "problem.rho_inside",
            ),
            (
                HydrostaticSquare {
                    velocity: [0.0, f64::INFINITY],
                    ..square()
                },
                "problem.velocity",
            ),
            (
                HydrostaticSquare {
                    resolution: f64::NAN,
                    ..square()
                },
                "problem.resolution",
            ),
        ] {
            let err = s.build::<2>(&eos, 1.2, 2.0).unwrap_err();
            assert!(err.to_string().contains(key), "{err}");
        }
    }
}

//! The Sedov-Taylor point explosion (Sedov 1959; Taylor 1950): energy
//! released at a point in a cold uniform gas drives a self-similar blast
//! wave. The test of a scheme's strong shocks and of its energy
//! conservation, against [`SedovTaylor`]'s exact solution.

use crate::glass::Arrange;
use crate::lattice::UnitBox;
use crate::parameters::{Key, KeyDefault, Parameters};
use crate::radial::{density_l1, shell_means, shell_means_of, shock_radius};
use crate::sedov_taylor::SedovTaylor;
use crate::{Definition, ExactState, InitialConditions, Measure, Profile, Setup, SetupError};
use sph_core::{Domain, EquationOfState, Particles, Vector};

/// A Sedov-Taylor blast in the periodic box `[-1/2, 1/2]^D`: a lattice of
/// `resolution` points per unit length with density `density` and pressure
/// `pressure` (negligible; the exact solution has none), and the energy
/// `energy` (per unit length in 2D, per unit area in 1D) added as internal
/// energy to the particles within two lattice spacings of the centre,
/// weighted by `(1 - r^2 / (2 dx)^2)^2`. The same deposit serves every
/// kernel, and its size shrinks with the spacing.
///
/// The shock reaches `R(t) = xi_0 (E t^2 / rho_0)^(1/(D+2))`; `t_end` must
/// leave it inside `r = 0.4`, so that it meets none of its periodic images.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sedov {
    /// Adiabatic index.
    pub gamma: f64,
    /// Particles per unit length.
    pub resolution: f64,
    /// The energy of the explosion.
    pub energy: f64,
    /// Density of the ambient gas.
    pub density: f64,
    /// Pressure of the ambient gas.
    pub pressure: f64,
    /// End time.
    pub t_end: f64,
}

/// The largest shock radius allowed at `t_end`.
pub const SEDOV_MAX_RADIUS: f64 = 0.4;

impl Sedov {
    fn check<const D: usize>(&self) -> Result<UnitBox, SetupError> {
        let lattice = UnitBox::new::<D>(self.resolution)?;
        for (key, value) in [
            ("problem.energy", self.energy),
            ("problem.density", self.density),
            ("problem.pressure", self.pressure),
            ("time.t_end", self.t_end),
        ] {
            crate::positive(key, value)?;
        }
        let solution = self.solution(D)?;
        let radius = solution.shock_radius(self.energy, self.density, self.t_end);
        if !(radius <= SEDOV_MAX_RADIUS) {
            // R(t) = R_max at t = sqrt((R_max / xi_0)^(D+2) rho_0 / E).
            let latest = ((SEDOV_MAX_RADIUS / solution.xi0()).powi(D as i32 + 2) * self.density
                / self.energy)
                .sqrt();
            return Err(SetupError::Invalid {
                key: "time.t_end",
                value: self.t_end,
                requirement: format!(
                    "the shock would reach r = {radius:.3} by then, beyond {SEDOV_MAX_RADIUS} \
                     (the box is [-0.5, 0.5]^{D}); take time.t_end <= {latest:.3e}, or lower \
                     problem.energy or raise problem.density"
                ),
            });
        }
        crate::measurable(
            self.resolution,
            radius,
            1.0 / self.resolution,
            "the blast's radius at t_end",
        )?;
        Ok(lattice)
    }
}

impl Definition for Sedov {
    const KIND: &'static str = "sedov";
    const PROFILE: Profile = Profile::Radial;
    type Solution = SedovTaylor;
    const KEYS: &'static [Key] = &[
        Key::new("energy", KeyDefault::Number(1.0)),
        Key::new("density", KeyDefault::Number(1.0)),
        // The exact solution takes the gas as cold.
        Key::new("pressure", KeyDefault::Number(1e-6)),
    ];

    fn from_parameters(p: &Parameters) -> Result<Self, SetupError> {
        Ok(Self {
            gamma: p.gamma,
            resolution: p.resolution,
            energy: p.positive("energy")?,
            density: p.positive("density")?,
            pressure: p.positive("pressure")?,
            t_end: p.t_end,
        })
    }

    fn title(&self) -> String {
        format!(
            "Sedov-Taylor blast, E = {}, rho = {}",
            self.energy, self.density
        )
    }

    /// The exact solution in `dimension` dimensions.
    fn solution(&self, dimension: usize) -> Result<SedovTaylor, SetupError> {
        SedovTaylor::new(self.gamma, dimension).map_err(|e| SetupError::Invalid {
            key: "eos.gamma",
            value: self.gamma,
            requirement: e.to_string(),
        })
    }

    /// The exact state at radius `r` and time `t`; `v` is the radial
    /// velocity.
    fn exact_at(&self, solution: &SedovTaylor, r: f64, t: f64) -> ExactState {
        let s = solution.sample(r, t, self.energy, self.density);
        ExactState {
            rho: s.rho,
            v: s.v,
            p: s.p,
        }
    }

    /// From the centre to 1.25 times the shock radius at `t`.
    fn profile_range(&self, solution: &SedovTaylor, t: f64) -> (f64, f64) {
        (
            0.0,
            1.25 * solution
                .shock_radius(self.energy, self.density, t)
                .max(1e-3),
        )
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

    /// The errors of `particles` at time `t`:
    ///
    /// - `shock`: `|R / R(t) - 1|`, the shock radius `R` from the radial
    ///   density profile (where it falls half-way from its peak to the
    ///   ambient density) against the exact one;
    /// - `rho`: L1 of the density over `r < 1.2 R(t)`, the mean of
    ///   `|rho_i - rho_exact(r_i)|`.
    fn measure<const D: usize>(
        &self,
        solution: &SedovTaylor,
        particles: &Particles<D>,
        t: f64,
    ) -> Result<Vec<Measure>, SetupError> {
        let exact_radius = solution.shock_radius(self.energy, self.density, t);
        let compression = (self.gamma + 1.0) / (self.gamma - 1.0);
        // Shells of half the post-shock spacing.
        let dr = 0.5 / self.resolution * compression.powf(-1.0 / D as f64);
        let region = 1.2 * exact_radius;
        let profile = shell_means(particles, dr, region, |i| particles.density[i]);
        let radius = shock_radius(&profile, |_| self.density);
        let l1 = density_l1(particles, region, |r| self.exact_at(solution, r, t).rho);
        Ok(vec![
            Measure {
                name: "shock",
                label: "shock radius error",
                value: radius.map_or(f64::NAN, |r| (r / exact_radius - 1.0).abs()),
            },
            Measure {
                name: "rho",
                label: "L1(rho)",
                value: l1,
            },
        ])
    }
}

impl Setup for Sedov {
    /// Builds the particles at the points `place` gives for the lattice;
    /// `eta` gives the first guess of `h`. The deposit is weighted over the
    /// particles where they end up.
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
        let ambient = eos.internal_energy(self.density, self.pressure);
        let deposit = 2.0 * dx;
        let weight = |x: Vector<D>| {
            (1.0 - x.norm_squared() / (deposit * deposit))
                .max(0.0)
                .powi(2)
        };
        let points = lattice.arrange(place, "sedov", self.density)?;
        let mut particles = Particles::with_capacity(lattice.count);
        for x in points {
            particles.push(x, Vector::ZERO, mass, ambient, eta * dx);
        }
        let total: f64 = particles.position.iter().map(|&x| mass * weight(x)).sum();
        for i in 0..particles.len() {
            particles.internal_energy[i] += self.energy * weight(particles.position[i]) / total;
        }
        Ok(InitialConditions {
            particles,
            domain: UnitBox::domain(),
        })
    }
}

/// The directions [`Sedov::shock_anisotropy`] reads the shock radius in: in
/// 2D every 15 degrees from the x axis (24); in 3D the 26 directions of a
/// cubic lattice's neighbours (6 axes, 12 face diagonals, 8 body
/// diagonals). Each particle counts for the direction nearest its own.
fn directions<const D: usize>() -> Vec<Vector<D>> {
    let mut out = Vec::new();
    if D == 2 {
        for k in 0..24 {
            let phi = f64::from(k) * core::f64::consts::TAU / 24.0;
            let mut n = Vector::ZERO;
            n[0] = phi.cos();
            n[1] = phi.sin();
            out.push(n);
        }
    } else if D == 3 {
        for k in 0..27usize {
            let c = [k % 3, (k / 3) % 3, k / 9].map(|i| i as f64 - 1.0);
            if c != [0.0; 3] {
                let mut n = Vector::ZERO;
                for a in 0..3 {
                    n[a] = c[a];
                }
                out.push(n * (1.0 / n.norm()));
            }
        }
    }
    out
}

/// How the shock radius varies with direction ([`Sedov::shock_anisotropy`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShockAnisotropy {
    /// The standard deviation of the radii over their mean.
    pub scatter: f64,
    /// How far the shock is ahead along the lattice axes of where it is
    /// along the diagonals, over the mean radius: the least-squares fit of
    /// the radii to `R (1 + a (f(n) - <f>))`, `f(n) = sum_k n_k^4` (the
    /// lowest harmonic with a cube's symmetry), times `f(axis) -
    /// f(diagonal)` (1/2 in 2D, 2/3 in 3D).
    pub axis_excess: f64,
}

impl Sedov {
    /// The shock radius with direction at time `t`: read as in
    /// [`measure`](Self::measure), but from the particles nearest each
    /// direction of `directions` alone (24 in 2D, 26 in 3D). A lattice
    /// start lets the shock run ahead along its axes; a glass has no
    /// preferred direction. `None` in 1D, or where fewer than half the
    /// directions have a shock.
    pub fn shock_anisotropy<const D: usize>(
        &self,
        particles: &Particles<D>,
        t: f64,
    ) -> Option<ShockAnisotropy> {
        let directions = directions::<D>();
        if directions.is_empty() {
            return None;
        }
        let solution = self.solution(D).ok()?;
        let exact_radius = solution.shock_radius(self.energy, self.density, t);
        let compression = (self.gamma + 1.0) / (self.gamma - 1.0);
        let dr = 0.5 / self.resolution * compression.powf(-1.0 / D as f64);
        let nearest: Vec<usize> = particles
            .position
            .iter()
            .map(|&x| {
                (0..directions.len())
                    .max_by(|&a, &b| x.dot(directions[a]).total_cmp(&x.dot(directions[b])))
                    .expect("directions")
            })
            .collect();
        let quartic = |n: Vector<D>| (0..D).map(|a| n[a].powi(4)).sum::<f64>();
        let radii: Vec<(f64, f64)> = (0..directions.len())
            .filter_map(|k| {
                let profile = shell_means_of(
                    particles,
                    dr,
                    1.2 * exact_radius,
                    |i| particles.density[i],
                    |i| nearest[i] == k,
                );
                shock_radius(&profile, |_| self.density).map(|r| (quartic(directions[k]), r))
            })
            .collect();
        if 2 * radii.len() < directions.len() {
            return None;
        }
        let n = radii.len() as f64;
        let mean = radii.iter().map(|r| r.1).sum::<f64>() / n;
        let f_mean = radii.iter().map(|r| r.0).sum::<f64>() / n;
        let variance = radii.iter().map(|r| (r.1 - mean).powi(2)).sum::<f64>() / n;
        let (mut covariance, mut spread) = (0.0, 0.0);
        for &(f, r) in &radii {
            covariance += (f - f_mean) * (r / mean - 1.0);
            spread += (f - f_mean).powi(2);
        }
        let axis_minus_diagonal = 1.0 - 1.0 / D as f64;
        Some(ShockAnisotropy {
            scatter: variance.sqrt() / mean,
            axis_excess: covariance / spread * axis_minus_diagonal,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::IdealGas;

    fn sedov() -> Sedov {
        Sedov {
            gamma: 5.0 / 3.0,
            resolution: 40.0,
            energy: 1.0,
            density: 1.0,
            pressure: 1e-5,
            t_end: 0.1,
        }
    }

    #[test]
    fn the_deposit_holds_the_energy_and_sits_at_the_centre() {
        let eos = IdealGas::new(5.0 / 3.0).unwrap();
        let s = sedov();
        let ic = s.build::<2>(&eos, 1.0, 2.0).unwrap();
        let p = &ic.particles;
        assert_eq!(p.len(), 1600);
        let ambient = eos.internal_energy(1.0, 1e-5);
        let excess: f64 = (0..p.len())
            .map(|i| p.mass[i] * (p.internal_energy[i] - ambient))
            .sum();
        assert!((excess - 1.0).abs() < 1e-12, "{excess}");
        let heated = (0..p.len())
            .filter(|&i| p.internal_energy[i] > ambient)
            .count();
        // The 12 lattice points within 2 dx of the centre (cell-centred).
        assert_eq!(heated, 12);
        assert!(
            p.position
                .iter()
                .zip(&p.internal_energy)
                .all(|(x, &u)| { u == ambient || x.norm() < 2.0 / 40.0 })
        );
    }

    #[test]
    fn a_round_shock_has_no_anisotropy_and_a_square_one_is_ahead_along_the_axes() {
        // At 100 per unit length (at 40 the lattice's own sampling of a
        // round step reads 1.3% of scatter and 2.3% of axis excess).
        let s = Sedov {
            resolution: 100.0,
            ..sedov()
        };
        let solution = s.solution(2).unwrap();
        let eos = IdealGas::new(5.0 / 3.0).unwrap();
        let mut p = s.build::<2>(&eos, 1.0, 2.0).unwrap().particles;
        let radius = solution.shock_radius(s.energy, s.density, 0.1);
        let mut shaped = |norm: &dyn Fn(Vector<2>) -> f64| {
            for i in 0..p.len() {
                p.density[i] = if norm(p.position[i]) < radius {
                    4.0
                } else {
                    1.0
                };
            }
            s.shock_anisotropy(&p, 0.1).unwrap()
        };
        let round = shaped(&|x| x.norm());
        // The floor of the measure: a sharp round step read off the
        // lattice's particles gives 0.31% of scatter and -0.69% of excess.
        assert!(
            round.scatter < 0.005 && round.axis_excess.abs() < 0.01,
            "{round:?}"
        );
        // A diamond |x| + |y| < 1.1 R, its corners on the axes at 1.1 R
        // (within the 1.2 R read), its edges' midpoints on the diagonals
        // at 0.78 R: (1.1 - 0.78) / 0.93 = 0.35 ahead along the axes, of
        // which the lowest cubic harmonic holds 0.24.
        let diamond = shaped(&|x| (x[0].abs() + x[1].abs()) / 1.1);
        assert!((diamond.axis_excess - 0.24).abs() < 0.02, "{diamond:?}");
        // A square is ahead along the diagonals: 0.8 R on the axes, 1.13 R
        // on the diagonals.
        let square = shaped(&|x| x[0].abs().max(x[1].abs()) / 0.8);
        assert!(square.axis_excess < -0.2, "{square:?}");
    }

    #[test]
    fn a_shock_beyond_the_box_is_refused_with_the_key() {
        let mut s = sedov();
        s.t_end = 1.0;
        let err = s.particle_count::<2>(1.2, 2.0).unwrap_err().to_string();
        assert!(err.contains("time.t_end"), "{err}");
        // The largest t_end it names is accepted.
        let latest: f64 = err
            .split("time.t_end <= ")
            .nth(1)
            .and_then(|rest| rest.split(',').next())
            .unwrap()
            .parse()
            .unwrap();
        s.t_end = latest * (1.0 - 1e-3);
        assert!(s.particle_count::<2>(1.2, 2.0).is_ok(), "{latest}");
        s.t_end = 0.1;
        s.pressure = -1.0;
        let err = s.particle_count::<3>(1.2, 2.0).unwrap_err().to_string();
        assert!(err.contains("problem.pressure"), "{err}");
    }

    #[test]
    fn the_exact_profile_measures_no_error() {
        let s = sedov();
        let solution = s.solution(2).unwrap();
        let eos = IdealGas::new(5.0 / 3.0).unwrap();
        let mut p = s.build::<2>(&eos, 1.0, 2.0).unwrap().particles;
        for i in 0..p.len() {
            p.density[i] = s.exact_at(&solution, p.position[i].norm(), 0.1).rho;
        }
        let m = s.measure(&solution, &p, 0.1).unwrap();
        assert!(m[1].value < 1e-12, "{m:?}");
        // The sharp exact jump is found within a shell.
        assert!(m[0].value < 0.03, "{m:?}");
    }
}

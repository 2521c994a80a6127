//! Shock tubes: two uniform states meeting at x = 0.

use crate::{ExactState, InitialConditions, Measure, SetupError};
use sph_core::{Boundary, Domain, EquationOfState, Particles, Vector};
use sph_physics::riemann::{ExactRiemann, PrimitiveState, RiemannSolution};

/// The numbers [`ShockTube::build`] lays its lattices out with.
struct Layout {
    mass: f64,
    width: f64,
    n_left: usize,
    n_right: usize,
    dy_left: f64,
    dy_right: f64,
    dx_l: f64,
    dx_r: f64,
    x_min: f64,
    x_max: f64,
    layers_left: usize,
    layers_right: usize,
    total: usize,
}

/// L1 errors of a shock tube against its exact solution: the mean over the
/// particles with `|x| <= 0.45` of `|q_i - q_exact(x_i)|` (every particle,
/// in 2D and 3D tubes, by its x), for density, velocity along x and pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct L1Errors {
    /// L1 of the density.
    pub rho: f64,
    /// L1 of the velocity along x.
    pub v: f64,
    /// L1 of the pressure.
    pub p: f64,
    /// How many particles were measured.
    pub count: usize,
}

/// Half-width of the region where shock-tube errors are measured.
pub const L1_REGION: f64 = 0.45;

/// A shock tube: state `left` for x < 0 and `right` for x > 0, velocities
/// along x.
///
/// The tube is periodic along x as well as across: it runs from `x_min < 0`
/// to `x_max > 0`, where the right state meets the left one again in a
/// second Riemann problem (right | left). Its length is chosen so that
/// neither the waves of that second interface nor anything else reaches
/// [-0.5, 0.5] before `t_end` (the outermost waves of both exact solutions,
/// with 10% and four kernel supports to spare). So there are no free ends to
/// expand into vacuum, and mass, momentum and energy are conserved by the
/// schemes that conserve them. Errors are measured in [-0.45, 0.45].
///
/// Particles have equal masses. In 1D they are evenly spaced, `1/resolution`
/// apart on the left. In 2D and 3D each side is a lattice: the left lattice
/// has spacing `1/resolution` in every direction, the right one the nearest
/// spacing across the tube that fits the tube's width a whole number of
/// times, and the spacing along x that gives the right density with the
/// common mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShockTube {
    /// State for x < 0 (`u` is the velocity along x).
    pub left: PrimitiveState,
    /// State for x > 0.
    pub right: PrimitiveState,
    /// Adiabatic index of the ideal gas.
    pub gamma: f64,
    /// Particles per unit length along x in the left state.
    pub resolution: f64,
    /// The time the tube must stay undisturbed by its ends until.
    pub t_end: f64,
    /// Width of the tube across (2D, 3D); `None` for the narrowest that keeps
    /// every kernel support below half the width.
    pub width: Option<f64>,
}

impl ShockTube {
    /// The exact solution (Toro's exact Riemann solver).
    pub fn exact(&self) -> Result<RiemannSolution, SetupError> {
        Ok(ExactRiemann::new(self.gamma)?.solve(self.left, self.right)?)
    }

    /// The exact state at `x` and time `t > 0`.
    pub fn exact_at(solution: &RiemannSolution, x: f64, t: f64) -> PrimitiveState {
        solution.sample(x / t)
    }

    /// The L1 errors of `particles` at time `t` (see [`L1Errors`]).
    pub fn l1_errors<const D: usize>(
        solution: &RiemannSolution,
        particles: &Particles<D>,
        t: f64,
    ) -> L1Errors {
        let mut sums = [0.0; 3];
        let mut count = 0;
        for i in 0..particles.len() {
            let x = particles.position[i][0];
            if x.abs() > L1_REGION {
                continue;
            }
            let exact = Self::exact_at(solution, x, t);
            sums[0] += (particles.density[i] - exact.rho).abs();
            sums[1] += (particles.velocity[i][0] - exact.u).abs();
            sums[2] += (particles.pressure[i] - exact.p).abs();
            count += 1;
        }
        let mean = |s: f64| {
            if count > 0 {
                s / count as f64
            } else {
                f64::NAN
            }
        };
        L1Errors {
            rho: mean(sums[0]),
            v: mean(sums[1]),
            p: mean(sums[2]),
            count,
        }
    }

    /// The L1 errors as [`Measure`]s: `rho`, `v` and `p`.
    pub fn measure<const D: usize>(
        solution: &RiemannSolution,
        particles: &Particles<D>,
        t: f64,
    ) -> Vec<Measure> {
        let l1 = Self::l1_errors(solution, particles, t);
        vec![
            Measure {
                name: "rho",
                label: "L1(rho)",
                value: l1.rho,
            },
            Measure {
                name: "v",
                label: "L1(v)",
                value: l1.v,
            },
            Measure {
                name: "p",
                label: "L1(P)",
                value: l1.p,
            },
        ]
    }

    /// The exact state at `x` and time `t > 0` as an [`ExactState`] (`v`
    /// along x).
    pub fn exact_state(solution: &RiemannSolution, x: f64, t: f64) -> ExactState {
        let s = Self::exact_at(solution, x, t);
        ExactState {
            rho: s.rho,
            v: s.u,
            p: s.p,
        }
    }

    fn check(&self) -> Result<(), SetupError> {
        use crate::positive;
        positive("problem.resolution", self.resolution)?;
        positive("time.t_end", self.t_end)?;
        if let Some(w) = self.width {
            positive("problem.width", w)?;
        }
        Ok(())
    }

    /// The lattice layout of [`build`](Self::build): spacings, counts and
    /// the box.
    fn layout<const D: usize>(&self, eta: f64, zeta: f64) -> Result<Layout, SetupError> {
        let support = eta * zeta;
        self.check()?;
        let dx_left = 1.0 / self.resolution;
        let mass = self.left.rho * dx_left.powi(D as i32);
        // The right state's isotropic spacing for the same mass.
        let dx_right_iso = (mass / self.right.rho).powf(1.0 / D as f64);

        // Across the tube: wide enough that the support at the lowest density
        // anywhere in the exact solutions (the initial states and the star
        // states of both interfaces), with 20% to spare for the smoothed
        // numerical profile, stays below half the width.
        let first = self.exact()?;
        let second = ExactRiemann::new(self.gamma)?.solve(self.right, self.left)?;
        let (a, b) = first.star_densities();
        let (c, d) = second.star_densities();
        let rho_min = [self.left.rho, self.right.rho, a, b, c, d]
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        let coarsest = (mass / rho_min).powf(1.0 / D as f64) * 1.2;
        let width = match self.width {
            Some(w) => w,
            None => (2.5 * support).ceil().max(4.0) * coarsest,
        };
        let across = |spacing: f64| ((width / spacing).round() as usize).max(1);
        let (n_left, n_right) = (across(dx_left), across(dx_right_iso));
        let dy_left = width / n_left as f64;
        let dy_right = width / n_right as f64;
        // Along x: the spacing that gives each side its density.
        let layer = |dy: f64| dy.powi(D as i32 - 1);
        let dx_l = mass / (self.left.rho * layer(dy_left));
        let dx_r = mass / (self.right.rho * layer(dy_right));
        crate::measurable(
            self.resolution,
            L1_REGION,
            dx_l.max(dx_r),
            "each half of |x| <= 0.45, where the L1 errors are measured,",
        )?;

        // Along the tube: [-0.5, 0.5] plus the distance the waves of the
        // second interface (at x_min = x_max) travel into each side by t_end.
        let (into_right, into_left) = second.extreme_speeds();
        let reach_left = into_left.max(0.0) * self.t_end * 1.1;
        let reach_right = (-into_right).max(0.0) * self.t_end * 1.1;
        let x_min = -(0.5 + reach_left + 4.0 * support * dx_l);
        let x_max = 0.5 + reach_right + 4.0 * support * dx_r;
        let layers_left = (-x_min / dx_l).ceil() as usize;
        let layers_right = (x_max / dx_r).ceil() as usize;
        // The box ends exactly on the lattices, so the spacing across the
        // periodic face is the mean of the two, as at the interface.
        let (x_min, x_max) = (-(layers_left as f64) * dx_l, layers_right as f64 * dx_r);
        // Saturating: an absurd resolution must give an error, not overflow.
        let per_layer = |n: usize| n.saturating_pow(D as u32 - 1);
        let total = crate::count_limit(
            layers_left
                .saturating_mul(per_layer(n_left))
                .saturating_add(layers_right.saturating_mul(per_layer(n_right))),
        )?;
        Ok(Layout {
            mass,
            width,
            n_left,
            n_right,
            dy_left,
            dy_right,
            dx_l,
            dx_r,
            x_min,
            x_max,
            layers_left,
            layers_right,
            total,
        })
    }

    /// How many particles [`build`](Self::build) would make (without
    /// making them), or why it would fail.
    pub fn particle_count<const D: usize>(&self, eta: f64, zeta: f64) -> Result<usize, SetupError> {
        Ok(self.layout::<D>(eta, zeta)?.total)
    }

    /// Builds the particles. `eos` gives the internal energy from the
    /// pressure; `eta` (in `h = eta (m/rho)^(1/D)`) and the kernel's support
    /// `zeta` (in units of `h`) give the first guess of `h` and the tube's
    /// smallest width.
    pub fn build<const D: usize>(
        &self,
        eos: &impl EquationOfState,
        eta: f64,
        zeta: f64,
    ) -> Result<InitialConditions<D>, SetupError> {
        let Layout {
            mass,
            width,
            n_left,
            n_right,
            dy_left,
            dy_right,
            dx_l,
            dx_r,
            x_min,
            x_max,
            layers_left,
            layers_right,
            total,
        } = self.layout::<D>(eta, zeta)?;
        let mut particles = Particles::with_capacity(total);
        let mut add_side = |state: &PrimitiveState,
                            layers: usize,
                            dx: f64,
                            sign: f64,
                            n_across: usize,
                            dy: f64| {
            let u = eos.internal_energy(state.rho, state.p);
            // First guess of h, refined by the density pass.
            let h = eta * (mass / state.rho).powf(1.0 / D as f64);
            for layer in 0..layers {
                let x = sign * (layer as f64 + 0.5) * dx;
                for cell in 0..n_across.pow(D as u32 - 1) {
                    let mut position = Vector::ZERO;
                    position[0] = x;
                    let mut rest = cell;
                    for axis in 1..D {
                        position[axis] = -0.5 * width + ((rest % n_across) as f64 + 0.5) * dy;
                        rest /= n_across;
                    }
                    let mut velocity = Vector::ZERO;
                    velocity[0] = state.u;
                    particles.push(position, velocity, mass, u, h);
                }
            }
        };
        add_side(&self.left, layers_left, dx_l, -1.0, n_left, dy_left);
        add_side(&self.right, layers_right, dx_r, 1.0, n_right, dy_right);

        let domain = Self::periodic_box(x_min, x_max, width)?;
        Ok(InitialConditions { particles, domain })
    }

    /// The periodic box [`build`](Self::build) puts the particles in,
    /// without making them.
    pub fn domain<const D: usize>(&self, eta: f64, zeta: f64) -> Result<Domain<D>, SetupError> {
        let layout = self.layout::<D>(eta, zeta)?;
        Self::periodic_box(layout.x_min, layout.x_max, layout.width)
    }

    /// `[x_min, x_max]` along the tube, `[-width/2, width/2]` across,
    /// periodic in every direction.
    fn periodic_box<const D: usize>(
        x_min: f64,
        x_max: f64,
        width: f64,
    ) -> Result<Domain<D>, SetupError> {
        let mut lower = Vector::splat(-0.5 * width);
        let mut upper = Vector::splat(0.5 * width);
        lower[0] = x_min;
        upper[0] = x_max;
        Domain::new(lower, upper, [Boundary::Periodic; D]).map_err(|_| SetupError::Invalid {
            key: "problem.width",
            value: width,
            requirement: "must be a finite number > 0".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::IdealGas;

    #[test]
    fn l1_of_the_exact_solution_is_zero_and_of_a_known_offset_is_that_offset() {
        let tube = sod();
        let solution = tube.exact().unwrap();
        let mut p = Particles::<1>::new();
        for k in 0..90 {
            let x = -0.445 + 0.01 * k as f64;
            let e = ShockTube::exact_at(&solution, x, 0.2);
            let id = p.push(Vector([x]), Vector([e.u + 0.5]), 1.0, 1.0, 0.01);
            p.density[id as usize] = e.rho;
            p.pressure[id as usize] = e.p - 0.25;
        }
        // A particle outside |x| <= 0.45 is not measured.
        p.push(Vector([0.47]), Vector([100.0]), 1.0, 1.0, 0.01);
        let l1 = ShockTube::l1_errors(&solution, &p, 0.2);
        assert_eq!(l1.count, 90);
        assert!(l1.rho.abs() < 1e-15);
        assert!((l1.v - 0.5).abs() < 1e-12);
        assert!((l1.p - 0.25).abs() < 1e-12);
    }

    fn sod() -> ShockTube {
        ShockTube {
            left: PrimitiveState::new(1.0, 0.0, 1.0),
            right: PrimitiveState::new(0.125, 0.0, 0.1),
            gamma: 1.4,
            resolution: 100.0,
            t_end: 0.2,
            width: None,
        }
    }

    fn check_densities<const D: usize>() {
        let eos = IdealGas::new(1.4).unwrap();
        let ic = sod().build::<D>(&eos, 1.2, 2.0).unwrap();
        let p = &ic.particles;
        p.validate().unwrap();
        // Equal masses, and the number per volume on each side gives its
        // density (to one layer of particles across the tube).
        assert!(p.mass.iter().all(|&m| m == p.mass[0]));
        let size = ic.domain.size();
        let cross: f64 = (1..D).map(|a| size[a]).product();
        for (lo, hi, rho) in [(-0.4, -0.1, 1.0), (0.1, 0.4, 0.125)] {
            let inside: Vec<_> = p
                .position
                .iter()
                .filter(|x| x[0] >= lo && x[0] < hi)
                .collect();
            let layer = inside.iter().filter(|x| x[0] == inside[0][0]).count() as f64;
            let expected = rho * (hi - lo) * cross / p.mass[0];
            assert!(
                (inside.len() as f64 - expected).abs() <= layer,
                "{D}D: {} vs {expected}",
                inside.len()
            );
        }
        // The second interface is far enough: its mirrored waves are the
        // shock (speed 1.75) into the left side and the rarefaction head
        // (speed 1.18) into the right side.
        assert!(ic.domain.lower()[0] < -0.5 - 1.75 * 0.2);
        assert!(ic.domain.upper()[0] > 0.5 + 1.18 * 0.2);
        assert!((0..D).all(|a| ic.domain.is_periodic(a)));
        // Left internal energy from P = (gamma - 1) rho u.
        assert!((p.internal_energy[0] - 2.5).abs() < 1e-12);
    }

    #[test]
    fn tubes_have_the_right_densities_in_every_dimension() {
        check_densities::<1>();
        check_densities::<2>();
        check_densities::<3>();
    }

    #[test]
    fn bad_parameters_are_named() {
        let mut t = sod();
        t.resolution = 0.0;
        let err = t
            .build::<1>(&IdealGas::new(1.4).unwrap(), 1.2, 2.0)
            .unwrap_err();
        assert!(err.to_string().contains("problem.resolution"), "{err}");
    }
}

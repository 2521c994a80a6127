//! A contact discontinuity in pressure equilibrium: two uniform states of
//! different density at one pressure, moving together. The exact solution
//! is the initial state carried along by the flow; the test measures what
//! a scheme's zeroth-order error at the density jump does to it (the
//! "pressure blip" and the spurious forces of standard SPH; lecture notes,
//! "Behaviors Around Contact Discontinuities"; Price 2008, J. Comput.
//! Phys. 227, 10040; Saitoh & Makino 2013, ApJ 768, 44).

use crate::glass::{Arrange, Region};
use crate::lattice::{periodic_slab, points_along};
use crate::parameters::{Key, KeyDefault, Parameters};
use crate::{Definition, ExactState, InitialConditions, Measure, Profile, Setup, SetupError};
use sph_core::{Domain, EquationOfState, Particles, Vector};

/// The fewest lattice spacings of the coarser side across the box (2D,
/// 3D): the largest kernel support of the recommended `eta` of every kernel
/// here is `2 x 2.05 = 4.1` coarse spacings (Wendland C6), and the
/// neighbour search refuses a support above half the period, so 12 keeps
/// every support below 0.35 of the width, with room for `h` to grow by 40%
/// where the density pass smooths the jump.
pub const CONTACT_MIN_ACROSS: f64 = 12.0;

/// The largest denominator `q` tried for the ratio `p/q` of the two
/// lattices' counts across (see [`Contact`]).
const MAX_DENOMINATOR: usize = 12;

/// The largest aspect ratio (either way) of the dense lattice's cells.
const MAX_ASPECT: f64 = 1.1;

/// A contact discontinuity in the periodic box `[-1/2, 1/2]` along x (and
/// `[-w/2, w/2]` across, in 2D and 3D): density `rho_left` for `x < 0` and
/// `rho_right` for `x > 0`, the same pressure `P0` everywhere, and the same
/// velocity `v0` along x, so that the Euler equations hold with
///
/// ```text
/// rho(x, t) = rho_0(x - v0 t)    (periodic, period 1),    v = (v0, 0, 0),    P = P0:
/// ```
///
/// the two contacts, at `x = 0` and at the periodic seam `x = +-1/2`, move
/// with the flow and nothing else happens. Every particle has the internal
/// energy that gives `P0` at its side's density, `u = P0 / ((gamma - 1)
/// rho)` for the ideal gas.
///
/// In standard SPH at rest, with uniform pressure and no viscosity, the
/// acceleration is `a_i = -P0 A_i` with the notes' zeroth-order error
/// `A_i = sum_j m_j (1/rho_i^2 + 1/rho_j^2) dW_ij/dx_i`, which vanishes in
/// the continuum but not at a density jump; the measure `a_max` is
/// `max_i |A_i|` read that way.
///
/// The particles have equal masses, `m = rho_left dx^D`. Each side is a
/// lattice that tiles its half of the box exactly, so the box continues
/// itself across every face and both contacts see the same arrangement:
///
/// - the left lattice is cubic, `n_l = round(resolution / 2)` layers in
///   `x < 0`, spacing `dx = 1 / (2 n_l)` (`1/resolution` for an even
///   resolution) in every direction;
/// - the right lattice has `p` points across for every `q` of the left
///   (the width is a whole number `k q` of left spacings), and the `n_r`
///   layers along x that come nearest to `rho_right` with the common mass;
///   its cells are then `dx q/p` across and `1/(2 n_r)` along x. Of the
///   ratios `p/q` with `q <= 12`, `p = round(q (rho_right/rho_left)^(1/D))`
///   and cells within 10% of cubic, the one whose density comes nearest is
///   taken (the smallest `q` among equals). In 1D `n_r =
///   round(n_l rho_right/rho_left)`.
///
/// The right side's density is then `rho_left (n_r / n_l) (p/q)^(D-1)`:
/// `rho_right` exactly where whole numbers allow it (the defaults, 1 and 4:
/// in 1D and 2D at every resolution, in 3D with `p/q = 8/5` at every
/// resolution that is a multiple of 32), and otherwise within about `1 /
/// (2 n_r)` of it (1.0e-4 in 3D at resolution 100). The exact solution ([`ContactSolution`]) uses that
/// realised density, so the initial state is exact and in equilibrium.
///
/// The width across is the smallest multiple of `q` left spacings that is
/// at least [`CONTACT_MIN_ACROSS`] spacings of the coarser side and at least
/// 2.5 kernel supports (`eta zeta` spacings of the coarser side, the rule of
/// [`ShockTube`](crate::ShockTube)): 12 left spacings in 2D and 15 (for
/// `p/q = 8/5`) in 3D for the defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Density for `x < 0` (`problem.rho_left`).
    pub rho_left: f64,
    /// Density for `x > 0` (`problem.rho_right`); the realised one may
    /// differ slightly (see above).
    pub rho_right: f64,
    /// The pressure `P0` of both sides (`problem.pressure`).
    pub pressure: f64,
    /// The bulk velocity `v0` along x (`problem.velocity`); 0 for a
    /// contact at rest.
    pub velocity: f64,
    /// Adiabatic index of the ideal gas (`eos.gamma`); the equilibrium holds
    /// for any, the internal energies come from the equation of state.
    pub gamma: f64,
    /// Particles per unit length of the left state (`problem.resolution`).
    pub resolution: f64,
    /// End time (`time.t_end`).
    pub t_end: f64,
}

/// The exact solution of a [`Contact`] in one dimension: its two realised
/// densities carried along at the bulk velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSolution {
    /// Density of the left state.
    pub rho_left: f64,
    /// Density of the right state as the lattice realises it (see
    /// [`Contact`]).
    pub rho_right: f64,
    /// The uniform pressure `P0`.
    pub pressure: f64,
    /// The bulk velocity along x.
    pub velocity: f64,
}

/// The two lattices of one dimension, whatever the width.
#[derive(Clone, Copy, Debug)]
struct Lattices {
    /// Layers along x in `[-1/2, 0)`.
    n_left: usize,
    /// Layers along x in `(0, 1/2]`.
    n_right: usize,
    /// Points across on the right for every `q` on the left.
    p: usize,
    /// See `p`.
    q: usize,
    /// The realised density on the right.
    rho_right: f64,
}

/// Everything [`Contact::build`] lays out.
#[derive(Clone, Copy, Debug)]
struct Layout {
    lattices: Lattices,
    /// The left spacing (in every direction).
    dx_left: f64,
    /// The right spacing along x.
    dx_right: f64,
    /// Width across.
    width: f64,
    /// Points across on the left and on the right, per axis.
    across_left: usize,
    across_right: usize,
    /// The common mass.
    mass: f64,
    /// Particles in all.
    total: usize,
}

impl Contact {
    fn check(&self, dimension: usize) -> Result<(), SetupError> {
        crate::defined_in::<Self>(dimension)?;
        for (key, value) in [
            ("problem.rho_left", self.rho_left),
            ("problem.rho_right", self.rho_right),
            ("problem.pressure", self.pressure),
            ("problem.resolution", self.resolution),
            ("time.t_end", self.t_end),
        ] {
            crate::positive(key, value)?;
        }
        if !self.velocity.is_finite() {
            return Err(SetupError::Invalid {
                key: "problem.velocity",
                value: self.velocity,
                requirement: "must be a finite number".into(),
            });
        }
        if !(self.gamma.is_finite() && self.gamma > 1.0) {
            return Err(SetupError::Invalid {
                key: "eos.gamma",
                value: self.gamma,
                requirement: "must be a finite number > 1".into(),
            });
        }
        Ok(())
    }

    /// The lattices in `dimension` dimensions (see [`Contact`]).
    fn lattices(&self, dimension: usize) -> Result<Lattices, SetupError> {
        self.check(dimension)?;
        let n_left = points_along(self.resolution, 0.5);
        let ratio = self.rho_right / self.rho_left;
        let layers = |across: f64| ((n_left as f64 * ratio / across).round() as usize).max(1);
        if dimension == 1 {
            let n_right = layers(1.0);
            return Ok(Lattices {
                n_left,
                n_right,
                p: 1,
                q: 1,
                rho_right: self.rho_left * n_right as f64 / n_left as f64,
            });
        }
        let isotropic = ratio.powf(1.0 / dimension as f64);
        let sides = dimension as i32 - 1;
        // (aspect outside the limit, its size or the density's mismatch, lattices)
        let mut best: Option<(bool, f64, Lattices)> = None;
        for q in 1..=MAX_DENOMINATOR {
            let p = ((q as f64 * isotropic).round() as usize).max(1);
            let across = (p as f64 / q as f64).powi(sides);
            let n_right = layers(across);
            // Products of small whole numbers: exact in f64 below 2^53.
            let rho_right = self.rho_left * (n_right as f64 * (p as f64).powi(sides))
                / (n_left as f64 * (q as f64).powi(sides));
            let mismatch = (rho_right / self.rho_right - 1.0).abs();
            // The right cell's length along x over its width across.
            let aspect = ((n_left as f64 * p as f64) / (n_right as f64 * q as f64))
                .ln()
                .abs();
            let skewed = aspect > MAX_ASPECT.ln();
            let score = if skewed { aspect } else { mismatch };
            let candidate = Lattices {
                n_left,
                n_right,
                p,
                q,
                rho_right,
            };
            let better = match best {
                None => true,
                Some((best_skewed, best_score, _)) => {
                    (best_skewed && !skewed)
                        || (best_skewed == skewed && score < best_score - 1e-12)
                }
            };
            if better {
                best = Some((skewed, score, candidate));
            }
        }
        Ok(best.expect("q = 1 is always tried").2)
    }

    /// The layout in `dimension` dimensions; `support` is `eta zeta`.
    fn layout(&self, dimension: usize, support: f64) -> Result<Layout, SetupError> {
        let lattices = self.lattices(dimension)?;
        let Lattices {
            n_left,
            n_right,
            p,
            q,
            ..
        } = lattices;
        let dx_left = 0.5 / n_left as f64;
        let dx_right = 0.5 / n_right as f64;
        let mass = self.rho_left * dx_left.powi(dimension as i32);
        let (width, across_left, across_right) = if dimension == 1 {
            (1.0, 1, 1)
        } else {
            let dy_right = dx_left * q as f64 / p as f64;
            let coarsest = dx_left.max(dx_right).max(dy_right);
            let spacings = CONTACT_MIN_ACROSS.max(2.5 * support);
            let unit = q as f64 * dx_left;
            // The 1e-9 keeps an exact multiple from rounding up to the next.
            let k = ((spacings * coarsest / unit - 1e-9).ceil() as usize).max(1);
            (k as f64 * unit, k * q, k * p)
        };
        let sides = dimension as u32 - 1;
        let total = crate::count_limit(
            n_left
                .saturating_mul(across_left.saturating_pow(sides))
                .saturating_add(n_right.saturating_mul(across_right.saturating_pow(sides))),
        )?;
        Ok(Layout {
            lattices,
            dx_left,
            dx_right,
            width,
            across_left,
            across_right,
            mass,
            total,
        })
    }

    /// [`domain`](Definition::domain)'s box for `width`.
    fn periodic_box<const D: usize>(width: f64) -> Domain<D> {
        periodic_slab(-0.5, 0.5, width).expect("a box of positive size")
    }
}

impl Definition for Contact {
    const KIND: &'static str = "contact";
    const PROFILE: Profile = Profile::Tube;
    type Solution = ContactSolution;
    const KEYS: &'static [Key] = &[
        Key::new("rho_left", KeyDefault::Number(1.0)),
        Key::new("rho_right", KeyDefault::Number(4.0)),
        Key::new("pressure", KeyDefault::Number(2.5)),
        Key::new("velocity", KeyDefault::Numbers(&[0.0])),
    ];

    fn from_parameters(p: &Parameters) -> Result<Self, SetupError> {
        let velocity = p.numbers(
            "velocity",
            1,
            "must be [vx], one finite number: the contact moves along x",
        )?;
        Ok(Self {
            rho_left: p.positive("rho_left")?,
            rho_right: p.positive("rho_right")?,
            pressure: p.positive("pressure")?,
            velocity: velocity[0],
            gamma: p.gamma,
            resolution: p.resolution,
            t_end: p.t_end,
        })
    }

    fn title(&self) -> String {
        format!(
            "contact, rho {} | {}, P = {}, v = {:?}",
            self.rho_left,
            self.rho_right,
            self.pressure,
            [self.velocity]
        )
    }

    /// The exact solution in `dimension` dimensions (the right state's
    /// density is the lattice's), or why the problem is invalid.
    fn solution(&self, dimension: usize) -> Result<ContactSolution, SetupError> {
        let lattices = self.lattices(dimension)?;
        Ok(ContactSolution {
            rho_left: self.rho_left,
            rho_right: lattices.rho_right,
            pressure: self.pressure,
            velocity: self.velocity,
        })
    }

    /// How many particles [`Setup::build`] would make, without making
    /// them; `eta` and `zeta` as there.
    fn particle_count<const D: usize>(&self, eta: f64, zeta: f64) -> Result<usize, SetupError> {
        Ok(self.layout(D, eta * zeta)?.total)
    }

    /// The periodic box: `[-1/2, 1/2]` along x, `[-w/2, w/2]` across.
    fn domain<const D: usize>(&self, eta: f64, zeta: f64) -> Result<Domain<D>, SetupError> {
        let layout = self.layout(D, eta * zeta)?;
        Ok(Self::periodic_box(layout.width))
    }

    fn exact_at(&self, solution: &ContactSolution, x: f64, t: f64) -> ExactState {
        solution.exact_at(x, t)
    }

    /// [`ContactSolution::measure`].
    fn measure<const D: usize>(
        &self,
        solution: &ContactSolution,
        particles: &Particles<D>,
        t: f64,
    ) -> Result<Vec<Measure>, SetupError> {
        Ok(solution.measure(particles, t))
    }
}

impl ContactSolution {
    /// Where the point `x` started: `x - v0 t` in `[-1/2, 1/2)`.
    fn origin(&self, x: f64, t: f64) -> f64 {
        let x0 = x - self.velocity * t;
        x0 - (x0 + 0.5).floor()
    }

    /// The exact density at `x` and time `t`.
    pub fn density(&self, x: f64, t: f64) -> f64 {
        if self.origin(x, t) < 0.0 {
            self.rho_left
        } else {
            self.rho_right
        }
    }

    /// The exact state at `x` and time `t` (`v` along x).
    pub fn exact_at(&self, x: f64, t: f64) -> ExactState {
        ExactState {
            rho: self.density(x, t),
            v: self.velocity,
            p: self.pressure,
        }
    }

    /// The errors of `particles` at time `t`, over every particle:
    ///
    /// - `p_max`: `max_i |P_i - P0| / P0`, the pressure blip;
    /// - `p_l1`: `mean_i |P_i - P0| / P0`;
    /// - `a_max`: `max_i |a_i| / P0`, from `particles.acceleration`: the
    ///   notes' `max_i |A_i|` for standard SPH with uniform pressure and no
    ///   viscosity (any viscosity or other term is counted too);
    /// - `rho_l1`: `mean_i |rho_i - rho(x_i, t)|` against the moved exact
    ///   profile.
    pub fn measure<const D: usize>(&self, particles: &Particles<D>, t: f64) -> Vec<Measure> {
        let p0 = self.pressure;
        let (mut p_max, mut p_sum, mut a_max, mut rho_sum) = (0.0f64, 0.0, 0.0f64, 0.0);
        for i in 0..particles.len() {
            let dp = (particles.pressure[i] - p0).abs() / p0;
            p_max = p_max.max(dp);
            p_sum += dp;
            a_max = a_max.max(particles.acceleration[i].norm() / p0);
            rho_sum += (particles.density[i] - self.density(particles.position[i][0], t)).abs();
        }
        let mean = |s: f64| s / particles.len().max(1) as f64;
        vec![
            Measure {
                name: "p_max",
                label: "max |P - P0| / P0",
                value: p_max,
            },
            Measure {
                name: "p_l1",
                label: "L1(P) / P0",
                value: mean(p_sum),
            },
            Measure {
                name: "a_max",
                label: "max |a| / P0",
                value: a_max,
            },
            Measure {
                name: "rho_l1",
                label: "L1(rho)",
                value: mean(rho_sum),
            },
        ]
    }
}

impl Setup for Contact {
    /// Builds the particles: the left lattice first, then the right, layer
    /// by layer along x. `eos` gives the internal energies from the
    /// pressure; `eta` (in `h = eta (m/rho)^(1/D)`) gives the first guess
    /// of `h`, and `eta` times the kernel's support `zeta` the narrowest
    /// width allowed. `place` lays out each side's points in the periodic
    /// box of that side alone (`[-1/2, 0]` or `[0, 1/2]` along x), so that
    /// each side keeps its particles and its density.
    fn build_with<const D: usize>(
        &self,
        eos: &impl EquationOfState,
        eta: f64,
        zeta: f64,
        place: &mut impl Arrange<D>,
    ) -> Result<InitialConditions<D>, SetupError> {
        let layout = self.layout(D, eta * zeta)?;
        let Layout {
            lattices,
            dx_left,
            dx_right,
            width,
            across_left,
            across_right,
            mass,
            total,
        } = layout;
        let mut particles = Particles::with_capacity(total);
        let mut side =
            |name: &'static str, rho: f64, first: f64, layers: usize, dx: f64, across: usize| {
                let u = eos.internal_energy(rho, self.pressure);
                let h = eta * (mass / rho).powf(1.0 / D as f64);
                let dy = width / across as f64;
                let mut velocity = Vector::ZERO;
                velocity[0] = self.velocity;
                let mut points = Vec::with_capacity(layers * across.pow(D as u32 - 1));
                for layer in 0..layers {
                    for cell in 0..across.pow(D as u32 - 1) {
                        let mut x = Vector::ZERO;
                        x[0] = first + (layer as f64 + 0.5) * dx;
                        let mut rest = cell;
                        for axis in 1..D {
                            x[axis] = -0.5 * width + ((rest % across) as f64 + 0.5) * dy;
                            rest /= across;
                        }
                        points.push(x);
                    }
                }
                for x in place.arrange(Region {
                    name,
                    points,
                    mass,
                    domain: periodic_slab(first, first + 0.5, width).expect("half the box"),
                    density: &|_| rho,
                })? {
                    particles.push(x, velocity, mass, u, h);
                }
                Ok::<(), SetupError>(())
            };
        side(
            "contact-left",
            self.rho_left,
            -0.5,
            lattices.n_left,
            dx_left,
            across_left,
        )?;
        side(
            "contact-right",
            lattices.rho_right,
            0.0,
            lattices.n_right,
            dx_right,
            across_right,
        )?;
        Ok(InitialConditions {
            particles,
            domain: Self::periodic_box(width),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::IdealGas;

    fn contact() -> Contact {
        Contact {
            rho_left: 1.0,
            rho_right: 4.0,
            pressure: 2.5,
            velocity: 0.0,
            gamma: 5.0 / 3.0,
            resolution: 64.0,
            t_end: 1.0,
        }
    }

    fn eos() -> IdealGas {
        IdealGas::new(5.0 / 3.0).unwrap()
    }

    fn value(measures: &[Measure], name: &str) -> f64 {
        measures.iter().find(|m| m.name == name).unwrap().value
    }

    /// Sets density and pressure to the exact ones, as a perfect density
    /// pass would.
    fn exact_density<const D: usize>(p: &mut Particles<D>, solution: &ContactSolution, t: f64) {
        for i in 0..p.len() {
            p.density[i] = solution.density(p.position[i][0], t);
        }
        p.apply_eos(&eos());
    }

    /// Particles of each side per unit volume, times the mass, in slabs
    /// away from the contacts.
    fn densities<const D: usize>(ic: &InitialConditions<D>) -> (f64, f64) {
        let p = &ic.particles;
        let size = ic.domain.size();
        let cross: f64 = (1..D).map(|a| size[a]).product();
        let slab = |lo: f64, hi: f64| {
            let n = p
                .position
                .iter()
                .filter(|x| x[0] >= lo && x[0] < hi)
                .count();
            n as f64 * p.mass[0] / ((hi - lo) * cross)
        };
        (slab(-0.5, 0.0), slab(0.0, 0.5))
    }

    #[test]
    fn the_1d_and_2d_lattices_give_the_densities_exactly() {
        let c = contact();
        // 1D: 32 + 128 particles, spacings 1/64 and 1/256.
        let ic = c.build::<1>(&eos(), 1.2, 2.0).unwrap();
        let p = &ic.particles;
        assert_eq!(p.len(), 160);
        assert_eq!(c.particle_count::<1>(1.2, 2.0).unwrap(), 160);
        assert!(p.mass.iter().all(|&m| m == 1.0 / 64.0));
        assert_eq!(p.position[0][0], -0.5 + 0.5 / 64.0);
        assert_eq!(p.position[32][0], 0.5 / 256.0);
        assert_eq!(p.position[159][0], 0.5 - 0.5 / 256.0);
        assert_eq!(densities(&ic), (1.0, 4.0));
        assert_eq!(c.solution(1).unwrap().rho_right, 4.0);

        // 2D: 12 left spacings across (12 coarse spacings), 12 and 24 points
        // across, 32 and 64 layers.
        let ic = c.build::<2>(&eos(), 1.2, 2.0).unwrap();
        let p = &ic.particles;
        assert_eq!(p.len(), 32 * 12 + 64 * 24);
        assert_eq!(c.particle_count::<2>(1.2, 2.0).unwrap(), p.len());
        assert_eq!(ic.domain.size()[1], 12.0 / 64.0);
        assert_eq!(ic.domain.size()[0], 1.0);
        assert!((0..2).all(|a| ic.domain.is_periodic(a)));
        assert!(p.mass.iter().all(|&m| m == p.mass[0]));
        assert_eq!(p.mass[0], 1.0 / 4096.0);
        let (left, right) = densities(&ic);
        assert!((left - 1.0).abs() < 1e-12 && (right - 4.0).abs() < 1e-12);
        // u = P / ((gamma - 1) rho): 3.75 on the left, 0.9375 on the right.
        assert!((p.internal_energy[0] - 3.75).abs() < 1e-12);
        assert!((p.internal_energy[p.len() - 1] - 0.9375).abs() < 1e-12);
        // Every particle lies inside the box, so it continues periodically.
        assert!(p.position.iter().all(|&x| ic.domain.contains(x)));
    }

    #[test]
    fn the_3d_contact_takes_eight_fifths_across() {
        let c = Contact {
            resolution: 32.0,
            ..contact()
        };
        let solution = c.solution(3).unwrap();
        assert_eq!(solution.rho_right, 4.0);
        let ic = c.build::<3>(&eos(), 1.2, 2.0).unwrap();
        let p = &ic.particles;
        // p/q = 8/5: 15 left spacings across (the first multiple of 5 from
        // 12), 15^2 and 24^2 points per layer, 16 and 25 layers.
        assert_eq!(p.len(), 16 * 225 + 25 * 576);
        assert_eq!(c.particle_count::<3>(1.2, 2.0).unwrap(), p.len());
        let size = ic.domain.size();
        assert!((size[1] - 15.0 / 32.0).abs() < 1e-15 && size[1] == size[2]);
        assert!(p.mass.iter().all(|&m| m == p.mass[0]));
        let (left, right) = densities(&ic);
        assert!((left - 1.0).abs() < 1e-12 && (right - 4.0).abs() < 1e-12);
        // The right cells: 0.02 along x, 0.01953 across (2.4% from cubic).
        let first_right = 16 * 225;
        assert!((p.position[first_right][0] - 0.01).abs() < 1e-15);
        assert!((p.position[first_right + 576][0] - 0.03).abs() < 1e-15);
        assert!(
            (p.position[first_right + 1][1] - p.position[first_right][1] - 15.0 / 32.0 / 24.0)
                .abs()
                < 1e-15
        );

        // The initial state with exact densities measures zero.
        let mut p = ic.particles;
        exact_density(&mut p, &solution, 0.0);
        let m = solution.measure(&p, 0.0);
        assert_eq!(m.len(), 4);
        assert!(m.iter().all(|m| m.value < 1e-14), "{m:?}");
    }

    #[test]
    fn a_density_ratio_whole_numbers_cannot_give_is_realised_nearby() {
        // 1D: 32 * 3.3 = 105.6 layers, so 106: density 106/32 = 3.3125.
        let c = Contact {
            rho_right: 3.3,
            ..contact()
        };
        let solution = c.solution(1).unwrap();
        assert_eq!(solution.rho_right, 3.3125);
        let ic = c.build::<1>(&eos(), 1.2, 2.0).unwrap();
        assert_eq!(ic.particles.len(), 32 + 106);
        assert_eq!(densities(&ic).1, 3.3125);
        // 3D at resolution 100 (50 layers on the left): no p/q with q <= 12
        // is exact, 11/7 comes nearest (14 and 22 points across, 81 layers),
        // 1.0e-4 above 4.
        let c = Contact {
            resolution: 100.0,
            ..contact()
        };
        let solution = c.solution(3).unwrap();
        assert_eq!(solution.rho_right, 4.0 * 81.0 * 121.0 / (4.0 * 50.0 * 49.0));
        assert!((solution.rho_right / 4.0 - 1.0).abs() < 1.1e-4);
        let ic = c.build::<3>(&eos(), 1.2, 2.0).unwrap();
        assert_eq!(ic.particles.len(), 50 * 14 * 14 + 81 * 22 * 22);
        let (left, right) = densities(&ic);
        assert!((left - 1.0).abs() < 1e-12);
        assert!((right - solution.rho_right).abs() < 1e-12);
        // A lighter right side is the coarser one: p/q = 8/11 (cells 5.8%
        // longer along x than across) gives 0.5 exactly with 22 layers, and
        // 12 of its spacings across (11/8 left spacings each) take 2 x 11
        // left spacings.
        let c = Contact {
            rho_right: 0.5,
            ..contact()
        };
        assert_eq!(c.solution(2).unwrap().rho_right, 0.5);
        let ic = c.build::<2>(&eos(), 1.2, 2.0).unwrap();
        assert_eq!(ic.domain.size()[1], 22.0 / 64.0);
        assert_eq!(ic.particles.len(), 32 * 22 + 22 * 16);
        let (left, right) = densities(&ic);
        assert!((left - 1.0).abs() < 1e-12 && (right - 0.5).abs() < 1e-12);
        // A large eta zeta widens the box to 2.5 supports: 2.5 x 6 = 15.
        let c = contact();
        assert_eq!(c.domain::<2>(2.0, 3.0).unwrap().size()[1], 15.0 / 64.0);
    }

    #[test]
    fn a_moving_contact_is_measured_against_the_moved_profile() {
        let c = Contact {
            velocity: 0.25,
            ..contact()
        };
        let solution = c.solution(1).unwrap();
        let ic = c.build::<1>(&eos(), 1.2, 2.0).unwrap();
        assert!(ic.particles.velocity.iter().all(|v| v[0] == 0.25));
        let t = 0.4;

        // Particles left where they started: the profile has moved by 0.1,
        // so the 26 right particles in [0, 0.1) and the 6 left ones in
        // [-0.5, -0.4) have density 4 and 1 where it is 1 and 4.
        let mut p = ic.particles.clone();
        for i in 0..p.len() {
            p.density[i] = solution.density(p.position[i][0], 0.0);
        }
        p.apply_eos(&eos());
        let m = solution.measure(&p, t);
        assert!(
            (value(&m, "rho_l1") - 32.0 * 3.0 / 160.0).abs() < 1e-12,
            "{m:?}"
        );
        assert!(value(&m, "p_max") < 1e-14 && value(&m, "p_l1") < 1e-14);

        // Moved with the flow (and wrapped), they measure zero.
        let mut p = ic.particles;
        for i in 0..p.len() {
            p.position[i] = ic.domain.wrap(p.position[i] + p.velocity[i] * t);
        }
        exact_density(&mut p, &solution, t);
        let m = solution.measure(&p, t);
        assert!(m.iter().all(|m| m.value < 1e-14), "{m:?}");
        let e = solution.exact_at(-0.45, t);
        assert_eq!((e.rho, e.v, e.p), (4.0, 0.25, 2.5));
        assert_eq!(solution.exact_at(0.05, t).rho, 1.0);
        assert_eq!(solution.exact_at(0.2, t).rho, 4.0);
    }

    #[test]
    fn pressure_and_acceleration_errors_are_relative_to_p0() {
        let c = contact();
        let solution = c.solution(2).unwrap();
        let mut p = c.build::<2>(&eos(), 1.2, 2.0).unwrap().particles;
        exact_density(&mut p, &solution, 0.0);
        // A blip of +0.25 (10%) on one particle, -0.05 (2%) on another, and
        // an acceleration (3, 4) on a third.
        p.pressure[10] += 0.25;
        p.pressure[20] -= 0.05;
        p.acceleration[30] = Vector([3.0, 4.0]);
        let m = solution.measure(&p, 0.0);
        let n = p.len() as f64;
        assert!((value(&m, "p_max") - 0.1).abs() < 1e-12);
        assert!((value(&m, "p_l1") - 0.12 / n).abs() < 1e-12);
        assert!((value(&m, "a_max") - 2.0).abs() < 1e-12);
        assert!(value(&m, "rho_l1") < 1e-15);
    }

    #[test]
    fn the_problem_answers_for_the_contact() {
        use crate::{Problem, Profile, Solution};
        let problem = Problem::Contact(contact());
        assert_eq!(problem.kind(), "contact");
        assert_eq!(problem.profile(), Profile::Tube);
        let solution = problem.solution(2).unwrap();
        assert_eq!(problem.profile_range(&solution, 0.5), (-0.5, 0.5));
        assert_eq!(problem.exact_at(&solution, 0.1, 0.5).rho, 4.0);
        assert_eq!(
            problem.particle_count::<2>(1.2, 2.0).unwrap(),
            32 * 12 + 64 * 24
        );
        let mut p = problem.build::<2>(&eos(), 1.2, 2.0).unwrap().particles;
        let Solution::Contact(exact) = solution else {
            panic!("{solution:?}")
        };
        exact_density(&mut p, &exact, 0.0);
        let m = problem.measure(&solution, &p, 0.0).unwrap();
        let names: Vec<_> = m.iter().map(|m| m.name).collect();
        assert_eq!(names, ["p_max", "p_l1", "a_max", "rho_l1"]);
        assert!(m.iter().all(|m| m.value < 1e-14), "{m:?}");
    }

    #[test]
    fn bad_parameters_are_named() {
        let eos = eos();
        let bad = [
            (
                Contact {
                    rho_right: 0.0,
                    ..contact()
                },
                "problem.rho_right",
            ),
            (
                Contact {
                    pressure: -1.0,
                    ..contact()
                },
                "problem.pressure",
            ),
            (
                Contact {
                    velocity: f64::NAN,
                    ..contact()
                },
                "problem.velocity",
            ),
            (
                Contact {
                    gamma: 1.0,
                    ..contact()
                },
                "eos.gamma",
            ),
            (
                Contact {
                    resolution: 0.0,
                    ..contact()
                },
                "problem.resolution",
            ),
        ];
        for (c, key) in bad {
            let err = c.build::<2>(&eos, 1.2, 2.0).unwrap_err();
            assert!(err.to_string().contains(key), "{err}");
        }
        let err = contact().solution(4).unwrap_err();
        assert!(err.to_string().contains("problem.dimension"), "{err}");
        let err = Contact {
            resolution: 1e7,
            ..contact()
        }
        .particle_count::<3>(1.2, 2.0)
        .unwrap_err();
        assert!(matches!(err, SetupError::TooManyParticles(_)), "{err}");
    }
}

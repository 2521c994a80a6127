//! Shock tubes: two uniform states meeting at x = 0.

use crate::glass::{Arrange, Region};
use crate::lattice::periodic_slab;
use crate::parameters::{Key, KeyDefault, Parameters};
use crate::{Definition, ExactState, InitialConditions, Measure, Profile, Setup, SetupError};
use sph_core::{Domain, EquationOfState, Particles, Vector};
use sph_physics::riemann::{ExactRiemann, PrimitiveState, RiemannSolution};

/// The numbers [`ShockTube::build`] lays its lattices out with.
struct Layout {
    mass: f64,
    width: f64,
    left: Side,
    right: Side,
    x_min: f64,
    x_max: f64,
    total: usize,
}

/// One side's lattice: layers `dx` apart along x, each on a grid of `n`
/// cells of `dy` across (per transverse axis); [`TubeLattice`] says which
/// cells hold a particle.
struct Side {
    n: usize,
    dy: f64,
    dx: f64,
    layers: usize,
}

impl Side {
    /// Particles in one layer.
    fn per_layer<const D: usize>(&self, lattice: TubeLattice) -> usize {
        let cells = self.n.saturating_pow(D as u32 - 1);
        match lattice {
            TubeLattice::Cubic => cells,
            TubeLattice::ClosePacked if D > 1 => cells / 2,
            TubeLattice::ClosePacked => cells,
        }
    }
}

/// How the particles of a 2D or 3D tube are arranged (1D tubes are evenly
/// spaced either way).
///
/// The arrangement matters because a planar wave compresses or stretches
/// the lattice along x only. On a cubic lattice the layers stay aligned
/// across the tube, so a particle behind a shock that compresses 6 times
/// still sees its neighbours across at the spacing of the pre-shock state,
/// while its `h ∝ rho^(-1/D)` has shrunk: the kernel no longer samples the
/// rows across, and the density sum is biased (+88% on a quintic-spline 2D
/// lattice compressed 6 times; see `docs/validation/findings.md`). On a
/// close-packed lattice every other layer is shifted by half a spacing
/// across, so compressed layers interleave into rows twice as dense, and the
/// bias stays below 0.2% at the same compression.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TubeLattice {
    /// Layers of a hexagonal lattice (2D) or of a face-centred cubic one
    /// with a cube axis along x (3D): on a grid of spacing `d` across, the
    /// cells whose indices sum, with the layer's, to an even number. The
    /// layers are `sqrt(3) d` (2D) or `d` (3D) apart in the uniform states,
    /// so that each side is a regular lattice.
    #[default]
    ClosePacked,
    /// Layers of a square (2D) or cubic (3D) lattice, all aligned.
    Cubic,
}

impl TubeLattice {
    /// The configuration name.
    pub fn name(self) -> &'static str {
        match self {
            TubeLattice::ClosePacked => "close-packed",
            TubeLattice::Cubic => "cubic",
        }
    }

    /// Every lattice, for messages.
    pub const ALL: [TubeLattice; 2] = [TubeLattice::ClosePacked, TubeLattice::Cubic];

    /// The spacing `d` of the grid across for a regular lattice of mean
    /// volume `v` per particle in `D` dimensions, and the ratio of the
    /// layers' spacing to it.
    fn regular<const D: usize>(self, v: f64) -> (f64, f64) {
        match (self, D) {
            (_, 1) | (TubeLattice::Cubic, _) => (v.powf(1.0 / D as f64), 1.0),
            // 2 d * sqrt(3) d = v.
            (TubeLattice::ClosePacked, 2) => ((v / (2.0 * 3f64.sqrt())).sqrt(), 3f64.sqrt()),
            // 2 d^2 * d = v.
            (TubeLattice::ClosePacked, _) => ((0.5 * v).cbrt(), 1.0),
        }
    }

    /// Whether grid cell `index` across (its indices' sum) holds a particle
    /// in layer `layer`.
    fn holds<const D: usize>(self, layer: usize, index_sum: usize) -> bool {
        D == 1 || self == TubeLattice::Cubic || (layer + index_sum).is_multiple_of(2)
    }
}

impl std::str::FromStr for TubeLattice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| "must be \"close-packed\" or \"cubic\"".to_owned())
    }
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
/// Particles have equal masses, `m = rho_left / resolution^D`: the mean
/// spacing `(m/rho)^(1/D)` of the left state is `1/resolution` in every
/// dimension, so `h` is the same in 1D, 2D and 3D at the same resolution.
/// In 1D they are evenly spaced. In 2D and 3D each side is a lattice of
/// layers across the tube ([`TubeLattice`]; close-packed by default): the
/// grid across nearest to the side's regular lattice that fits the tube's
/// width a whole number of times, and the spacing of the layers along x that
/// gives the side's density with the common mass.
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
    /// The arrangement of the particles in 2D and 3D.
    pub lattice: TubeLattice,
}

impl ShockTube {
    /// The exact solution (Toro's exact Riemann solver).
    pub fn exact(&self) -> Result<RiemannSolution, SetupError> {
        Ok(ExactRiemann::new(self.gamma)?.solve(self.left, self.right)?)
    }

    /// The exact state at `x` and time `t > 0`.
    pub fn primitive_at(solution: &RiemannSolution, x: f64, t: f64) -> PrimitiveState {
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
            let exact = Self::primitive_at(solution, x, t);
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

    /// The shocks of the exact solution, each with its position measured on
    /// `particles` at time `t`.
    ///
    /// A front's position is where the density first rises above the mean of
    /// the pre-shock and post-shock densities, coming from the undisturbed
    /// side, linearly interpolated between the two particles on either side
    /// of that level. In 2D and 3D the tube is cut across into columns about
    /// two pre-shock spacings wide; `position` is the mean of the columns'
    /// fronts and `spread` their range (largest minus smallest) in units of
    /// the pre-shock spacing `(m/rho)^(1/D)`. A front that cannot be found (no
    /// particle above the level) is NaN.
    pub fn shock_fronts<const D: usize>(
        solution: &RiemannSolution,
        particles: &Particles<D>,
        t: f64,
    ) -> Vec<ShockFront> {
        let (rho_left, rho_right) = solution.star_densities();
        let (speed_left, speed_right) = solution.extreme_speeds();
        let mut fronts = Vec::new();
        for (ahead, behind, speed, sign) in [
            (solution.left, rho_left, speed_left, -1.0),
            (solution.right, rho_right, speed_right, 1.0),
        ] {
            if solution.p_star <= ahead.p || particles.is_empty() {
                continue;
            }
            let level = 0.5 * (ahead.rho + behind);
            let spacing = (particles.mass[0] / ahead.rho).powf(1.0 / D as f64);
            let exact = speed * t;
            let columns = Columns::new(particles, 2.0 * spacing);
            // Per column, the particles between the contact and the end of
            // the measured region, as (distance from the undisturbed end,
            // density).
            let mut points: Vec<Vec<(f64, f64)>> = vec![Vec::new(); columns.count()];
            let contact = sign * solution.u_star * t;
            for i in 0..particles.len() {
                let s = sign * particles.position[i][0];
                if s > contact && s <= 0.5 {
                    points[columns.of(&particles.position[i])]
                        .push((0.5 - s, particles.density[i]));
                }
            }
            let found: Vec<f64> = points
                .iter_mut()
                .filter(|p| !p.is_empty())
                .map(|p| sign * (0.5 - first_crossing(p, level)))
                .collect();
            let n = found.len() as f64;
            let position = found.iter().sum::<f64>() / n;
            let (lo, hi) = found
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                    (lo.min(x), hi.max(x))
                });
            fronts.push(ShockFront {
                exact,
                position,
                spread: (hi - lo) / spacing,
            });
        }
        fronts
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
        let mass = self.left.rho / self.resolution.powi(D as i32);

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
        // Each side: the grid across nearest to its regular lattice that
        // fits the width a whole number of times (an even number for the
        // close-packed one), then the layers' spacing that gives its density.
        let lattice = self.lattice;
        let side = |rho: f64| {
            let (d, _) = lattice.regular::<D>(mass / rho);
            let n = if D > 1 && lattice == TubeLattice::ClosePacked {
                ((width / (2.0 * d)).round() as usize)
                    .max(1)
                    .saturating_mul(2)
            } else {
                ((width / d).round() as usize).max(1)
            };
            let dy = width / n as f64;
            let mut side = Side {
                n,
                dy,
                dx: 0.0,
                layers: 0,
            };
            let per_layer = side.per_layer::<D>(lattice) as f64;
            side.dx = mass * per_layer / (rho * width.powi(D as i32 - 1));
            side
        };
        let (mut left, mut right) = (side(self.left.rho), side(self.right.rho));
        crate::measurable(
            self.resolution,
            L1_REGION,
            left.dx.max(right.dx),
            "each half of |x| <= 0.45, where the L1 errors are measured,",
        )?;

        // Along the tube: [-0.5, 0.5] plus the distance the waves of the
        // second interface (at x_min = x_max) travel into each side by t_end.
        let (into_right, into_left) = second.extreme_speeds();
        let reach_left = into_left.max(0.0) * self.t_end * 1.1;
        let reach_right = (-into_right).max(0.0) * self.t_end * 1.1;
        let x_min = -(0.5 + reach_left + 4.0 * support * left.dx);
        let x_max = 0.5 + reach_right + 4.0 * support * right.dx;
        // An even number of layers, so that a close-packed lattice
        // continues across the periodic face.
        // (Saturating: an absurd resolution is refused by the count below.)
        let layers =
            |length: f64, dx: f64| ((length / (2.0 * dx)).ceil() as usize).saturating_mul(2);
        left.layers = layers(-x_min, left.dx);
        right.layers = layers(x_max, right.dx);
        // The box ends exactly on the lattices, so the spacing across the
        // periodic face is the mean of the two, as at the interface.
        let (x_min, x_max) = (
            -(left.layers as f64) * left.dx,
            right.layers as f64 * right.dx,
        );
        // Saturating: an absurd resolution must give an error, not overflow.
        let total = crate::count_limit(
            left.layers
                .saturating_mul(left.per_layer::<D>(lattice))
                .saturating_add(right.layers.saturating_mul(right.per_layer::<D>(lattice))),
        )?;
        Ok(Layout {
            mass,
            width,
            left,
            right,
            x_min,
            x_max,
            total,
        })
    }

    /// `[x_min, x_max]` along the tube, `[-width/2, width/2]` across,
    /// periodic in every direction.
    fn periodic_box<const D: usize>(
        x_min: f64,
        x_max: f64,
        width: f64,
    ) -> Result<Domain<D>, SetupError> {
        periodic_slab(x_min, x_max, width).ok_or_else(|| SetupError::Invalid {
            key: "problem.width",
            value: width,
            requirement: "must be a finite number > 0".into(),
        })
    }
}

impl Definition for ShockTube {
    const KIND: &'static str = "shock_tube";
    const PROFILE: Profile = Profile::Tube;
    /// [`TubeLattice`]'s names; close-packed by default.
    const LATTICES: &'static [&'static str] = &["close-packed", "cubic"];
    type Solution = RiemannSolution;
    const KEYS: &'static [Key] = &[
        Key::new("left", KeyDefault::Required),
        Key::new("right", KeyDefault::Required),
        Key::new("width", KeyDefault::Chosen),
    ];

    fn from_parameters(p: &Parameters) -> Result<Self, SetupError> {
        let lattice = match p.lattice {
            None | Some(crate::glass::GLASS) => TubeLattice::default(),
            Some(name) => name.parse().map_err(|e: String| SetupError::Parameter {
                key: "problem.lattice".into(),
                value: format!("{name:?}"),
                requirement: e,
            })?,
        };
        Ok(Self {
            left: p.state("left")?,
            right: p.state("right")?,
            gamma: p.gamma,
            resolution: p.resolution,
            t_end: p.t_end,
            width: p.optional_positive("width")?,
            lattice,
        })
    }

    fn title(&self) -> String {
        let (l, r) = (self.left, self.right);
        format!(
            "shock tube (rho, v, P) = ({}, {}, {}) | ({}, {}, {})",
            l.rho, l.u, l.p, r.rho, r.u, r.p
        )
    }

    /// The exact solution (Toro's exact Riemann solver), the same in every
    /// dimension.
    fn solution(&self, _dimension: usize) -> Result<RiemannSolution, SetupError> {
        self.exact()
    }

    /// The exact state at `x` and time `t > 0` (`v` along x).
    fn exact_at(&self, solution: &RiemannSolution, x: f64, t: f64) -> ExactState {
        let s = Self::primitive_at(solution, x, t);
        ExactState {
            rho: s.rho,
            v: s.u,
            p: s.p,
        }
    }

    /// The L1 errors and the shock positions as [`Measure`]s: `rho`, `v` and
    /// `p` (see [`L1Errors`]); where the exact solution has a shock, `shock`,
    /// the relative error of its position (the worst of two shocks); and in
    /// 2D and 3D `spread`, how far the front's position differs across the
    /// tube, in pre-shock particle spacings (see [`ShockTube::shock_fronts`]).
    fn measure<const D: usize>(
        &self,
        solution: &RiemannSolution,
        particles: &Particles<D>,
        t: f64,
    ) -> Result<Vec<Measure>, SetupError> {
        let l1 = ShockTube::l1_errors(solution, particles, t);
        let fronts = ShockTube::shock_fronts(solution, particles, t);
        let mut measures = vec![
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
        ];
        if !fronts.is_empty() {
            let worst = |f: fn(&ShockFront) -> f64| {
                fronts.iter().map(f).fold(f64::NEG_INFINITY, |a, b| {
                    if a.is_nan() || b.is_nan() {
                        f64::NAN
                    } else {
                        a.max(b)
                    }
                })
            };
            measures.push(Measure {
                name: "shock",
                label: "shock position error",
                value: worst(|f| (f.position / f.exact - 1.0).abs()),
            });
            if D > 1 {
                measures.push(Measure {
                    name: "spread",
                    label: "shock spread (spacings)",
                    value: worst(|f| f.spread),
                });
            }
        }
        Ok(measures)
    }

    /// How many particles [`Setup::build`] would make (without
    /// making them), or why it would fail.
    fn particle_count<const D: usize>(&self, eta: f64, zeta: f64) -> Result<usize, SetupError> {
        Ok(self.layout::<D>(eta, zeta)?.total)
    }

    /// The periodic box [`Setup::build`] puts the particles in,
    /// without making them.
    fn domain<const D: usize>(&self, eta: f64, zeta: f64) -> Result<Domain<D>, SetupError> {
        let layout = self.layout::<D>(eta, zeta)?;
        Self::periodic_box(layout.x_min, layout.x_max, layout.width)
    }
}

impl Setup for ShockTube {
    /// Builds the particles. `eos` gives the internal energy from the
    /// pressure; `eta` (in `h = eta (m/rho)^(1/D)`) and the kernel's support
    /// `zeta` (in units of `h`) give the first guess of `h` and the tube's
    /// smallest width. `place` lays out each side's points in the periodic
    /// box of that side alone (`[x_min, 0]` or `[0, x_max]` along x), so
    /// that each side keeps its particles and its density.
    fn build_with<const D: usize>(
        &self,
        eos: &impl EquationOfState,
        eta: f64,
        zeta: f64,
        place: &mut impl Arrange<D>,
    ) -> Result<InitialConditions<D>, SetupError> {
        let Layout {
            mass,
            width,
            left,
            right,
            x_min,
            x_max,
            total,
        } = self.layout::<D>(eta, zeta)?;
        let lattice = self.lattice;
        let mut particles = Particles::with_capacity(total);
        let mut add_side = |state: &PrimitiveState, side: &Side, sign: f64| {
            let u = eos.internal_energy(state.rho, state.p);
            // First guess of h, refined by the density pass.
            let h = eta * (mass / state.rho).powf(1.0 / D as f64);
            let cells = side.n.pow(D as u32 - 1);
            let mut points = Vec::new();
            for layer in 0..side.layers {
                let x = sign * (layer as f64 + 0.5) * side.dx;
                for cell in 0..cells {
                    let mut position = Vector::ZERO;
                    position[0] = x;
                    let (mut rest, mut index_sum) = (cell, 0);
                    for axis in 1..D {
                        let k = rest % side.n;
                        position[axis] = -0.5 * width + (k as f64 + 0.5) * side.dy;
                        index_sum += k;
                        rest /= side.n;
                    }
                    if lattice.holds::<D>(layer, index_sum) {
                        points.push(position);
                    }
                }
            }
            let (name, lower, upper) = if sign < 0.0 {
                ("shock_tube-left", x_min, 0.0)
            } else {
                ("shock_tube-right", 0.0, x_max)
            };
            let points = place.arrange(Region {
                name,
                points,
                mass,
                domain: Self::periodic_box(lower, upper, width)?,
                density: &|_| state.rho,
            })?;
            for position in points {
                let mut velocity = Vector::ZERO;
                velocity[0] = state.u;
                particles.push(position, velocity, mass, u, h);
            }
            Ok::<(), SetupError>(())
        };
        add_side(&self.left, &left, -1.0)?;
        add_side(&self.right, &right, 1.0)?;
        debug_assert_eq!(particles.len(), total);

        let domain = Self::periodic_box(x_min, x_max, width)?;
        Ok(InitialConditions { particles, domain })
    }
}

/// A shock front of a shock tube: where the exact solution has it and where
/// the particles do ([`ShockTube::shock_fronts`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShockFront {
    /// The exact position, `x = S t`.
    pub exact: f64,
    /// The measured position: the mean over the tube's columns.
    pub position: f64,
    /// Largest minus smallest column position, in pre-shock spacings (0 in
    /// 1D).
    pub spread: f64,
}

/// The distance `s` at which the density first rises above `level`, in
/// `points` of (distance from the undisturbed end, density), interpolated
/// linearly from the point before; NaN if it never does. Sorts `points`.
fn first_crossing(points: &mut [(f64, f64)], level: f64) -> f64 {
    points.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    match points.iter().position(|&(_, rho)| rho > level) {
        None => f64::NAN,
        Some(0) => points[0].0,
        Some(k) => {
            let ((s0, r0), (s1, r1)) = (points[k - 1], points[k]);
            s0 + (level - r0) / (r1 - r0) * (s1 - s0)
        }
    }
}

/// Columns along x of a tube's cross-section: a grid of cells of about
/// `size` across on the particles' extent in y (and z). One column in 1D.
struct Columns {
    lower: [f64; 2],
    cell: [f64; 2],
    n: [usize; 2],
}

impl Columns {
    fn new<const D: usize>(particles: &Particles<D>, size: f64) -> Self {
        let mut columns = Columns {
            lower: [0.0; 2],
            cell: [1.0; 2],
            n: [1; 2],
        };
        for axis in 1..D {
            let (lo, hi) = particles
                .position
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x[axis]), hi.max(x[axis]))
                });
            // The extent of a periodic lattice is its width less a spacing;
            // `size / 2` stands for that spacing.
            let width = hi - lo + 0.5 * size;
            let n = ((width / size).round() as usize).max(1);
            columns.lower[axis - 1] = lo - 0.25 * size;
            columns.cell[axis - 1] = width / n as f64;
            columns.n[axis - 1] = n;
        }
        columns
    }

    fn count(&self) -> usize {
        self.n[0] * self.n[1]
    }

    fn of<const D: usize>(&self, x: &Vector<D>) -> usize {
        let mut index = 0;
        for axis in (1..D).rev() {
            let k = ((x[axis] - self.lower[axis - 1]) / self.cell[axis - 1]).floor();
            let k = (k.max(0.0) as usize).min(self.n[axis - 1] - 1);
            index = index * self.n[axis - 1] + k;
        }
        index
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
            let e = ShockTube::primitive_at(&solution, x, 0.2);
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
            lattice: TubeLattice::ClosePacked,
        }
    }

    fn check_densities<const D: usize>(lattice: TubeLattice) {
        let eos = IdealGas::new(1.4).unwrap();
        let ic = ShockTube { lattice, ..sod() }
            .build::<D>(&eos, 1.2, 2.0)
            .unwrap();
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
        // The second interface (right | left, at the periodic face) is far
        // enough: its waves are a shock (speed 1.75) into the right state
        // and a rarefaction (head speed 1.18) into the left one.
        assert!(ic.domain.lower()[0] < -0.5 - 1.18 * 0.2);
        assert!(ic.domain.upper()[0] > 0.5 + 1.75 * 0.2);
        assert!((0..D).all(|a| ic.domain.is_periodic(a)));
        // Left internal energy from P = (gamma - 1) rho u.
        assert!((p.internal_energy[0] - 2.5).abs() < 1e-12);
    }

    #[test]
    fn tubes_have_the_right_densities_in_every_dimension() {
        for lattice in TubeLattice::ALL {
            check_densities::<1>(lattice);
            check_densities::<2>(lattice);
            check_densities::<3>(lattice);
        }
    }

    /// For a particle of the left state far from the interface: the
    /// distance of its `nearest`-th nearest neighbour and of the next one,
    /// in units of the nearest distance.
    fn shells<const D: usize>(nearest: usize) -> (f64, f64) {
        let eos = IdealGas::new(1.4).unwrap();
        let ic = sod().build::<D>(&eos, 1.2, 2.0).unwrap();
        let p = &ic.particles;
        let i = (0..p.len())
            .find(|&i| (p.position[i][0] + 0.25).abs() < 0.01)
            .unwrap();
        let mut d: Vec<f64> = (0..p.len())
            .filter(|&j| j != i)
            .map(|j| ic.domain.separation(p.position[i], p.position[j]).norm())
            .collect();
        d.sort_by(f64::total_cmp);
        (d[nearest - 1] / d[0], d[nearest] / d[0])
    }

    #[test]
    fn close_packed_tubes_are_hexagonal_in_2d_and_face_centred_in_3d() {
        // The width fits the regular spacing to within the rounding of the
        // count across: the nearest shell (6 in 2D, 12 in 3D) is equal to a
        // few percent, and the next one is where the regular lattice has it
        // (sqrt(3) and sqrt(2) times farther).
        for (dimension, (shell, next), expected) in [
            (2, shells::<2>(6), 3f64.sqrt()),
            (3, shells::<3>(12), 2f64.sqrt()),
        ] {
            assert!(shell < 1.05, "{dimension}D: nearest shell spread {shell}");
            assert!(
                (next / expected - 1.0).abs() < 0.06,
                "{dimension}D: next shell at {next}"
            );
        }
    }

    /// Particles along x in `rows` rows across (2D), with a density that
    /// ramps linearly from `behind` to `ahead` over `[x0 - 0.02, x0 + 0.02]`
    /// (`x0` per row) and a mass that makes the pre-shock spacing 0.01.
    fn ramp(x0: impl Fn(usize) -> f64, rows: usize, ahead: f64, behind: f64) -> Particles<2> {
        let mut p = Particles::new();
        for row in 0..rows {
            for k in 0..200 {
                let x = -0.4975 + 0.005 * k as f64;
                let y = (row as f64 + 0.5) * 0.005;
                let f = ((x0(row) + 0.02 - x) / 0.04).clamp(0.0, 1.0);
                let id = p.push(Vector([x, y]), Vector::ZERO, ahead * 1e-4, 1.0, 0.01);
                p.density[id as usize] = ahead + (behind - ahead) * f;
            }
        }
        p
    }

    #[test]
    fn shock_fronts_are_found_where_the_density_crosses_mid_jump() {
        let solution = sod().exact().unwrap();
        let t = 0.2;
        let (_, behind) = solution.star_densities();
        let (_, speed) = solution.extreme_speeds();
        let exact = speed * t;
        // A plane front 1% ahead of the exact shock.
        let plane = ramp(|_| 1.01 * exact, 20, 0.125, behind);
        let fronts = ShockTube::shock_fronts(&solution, &plane, t);
        assert_eq!(fronts.len(), 1, "Sod has one shock");
        assert!((fronts[0].exact - exact).abs() < 1e-15);
        assert!(
            (fronts[0].position - 1.01 * exact).abs() < 1e-12,
            "{fronts:?}"
        );
        assert!(fronts[0].spread.abs() < 1e-12);
        let m = sod().measure(&solution, &plane, t).unwrap();
        let shock = m.iter().find(|m| m.name == "shock").unwrap().value;
        assert!((shock - 0.01).abs() < 1e-10, "{shock}");
        // The upper half of the rows 0.002 ahead: a spread of 0.2 pre-shock
        // spacings (0.01), with the mean between the two.
        let stepped = ramp(
            |row| exact + if row >= 10 { 0.002 } else { 0.0 },
            20,
            0.125,
            behind,
        );
        let f = ShockTube::shock_fronts(&solution, &stepped, t)[0];
        assert!((f.spread - 0.2).abs() < 1e-9, "{f:?}");
        assert!(f.position > exact && f.position < exact + 0.002, "{f:?}");
    }

    #[test]
    fn a_shock_moving_left_and_a_solution_without_shocks_are_measured() {
        // Toro's test 4 has its shock moving left; test 2, none.
        let left_shock = ExactRiemann::new(1.4)
            .unwrap()
            .solve(
                PrimitiveState::new(1.0, 0.0, 0.01),
                PrimitiveState::new(1.0, 0.0, 100.0),
            )
            .unwrap();
        let (behind, _) = left_shock.star_densities();
        let (speed, _) = left_shock.extreme_speeds();
        assert!(speed < 0.0);
        let t = 0.035;
        let mut p = Particles::<1>::new();
        for k in 0..200 {
            let x = -0.4975 + 0.005 * k as f64;
            let f = ((x - speed * t + 0.02) / 0.04).clamp(0.0, 1.0);
            let id = p.push(Vector([x]), Vector::ZERO, 0.01, 1.0, 0.01);
            p.density[id as usize] = 1.0 + (behind - 1.0) * f;
        }
        let fronts = ShockTube::shock_fronts(&left_shock, &p, t);
        assert_eq!(fronts.len(), 1);
        assert!(
            (fronts[0].position / (speed * t) - 1.0).abs() < 1e-12,
            "{fronts:?}"
        );
        let none = ExactRiemann::new(1.4)
            .unwrap()
            .solve(
                PrimitiveState::new(1.0, -2.0, 0.4),
                PrimitiveState::new(1.0, 2.0, 0.4),
            )
            .unwrap();
        assert!(ShockTube::shock_fronts(&none, &p, 0.15).is_empty());
        let names: Vec<_> = sod()
            .measure(&none, &p, 0.15)
            .unwrap()
            .iter()
            .map(|m| m.name)
            .collect();
        assert_eq!(names, ["rho", "v", "p"]);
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

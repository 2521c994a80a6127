//! Initial conditions of the standard problems, with their exact solutions
//! and the errors of a run against them.
//!
//! - [`ShockTube`]: a Riemann problem along x in 1D, 2D or 3D (a tube of
//!   lattice particles, periodic across it), equal-mass particles, with the
//!   exact solution from [`sph_physics::riemann`].
//! - [`Sedov`]: the Sedov-Taylor point explosion in 1D, 2D or 3D, with the
//!   self-similar solution of [`SedovTaylor`].
//! - [`Gresho`]: the Gresho-Chan vortex (2D), a steady solution.
//! - [`Noh`]: Noh's implosion in 1D, 2D or 3D.
//! - [`Contact`]: a contact discontinuity in pressure equilibrium, moving
//!   with the flow, in 1D, 2D or 3D (a periodic box of two equal-mass
//!   lattices), with the moved initial state as its exact solution and the
//!   pressure blip and the notes' zeroth-order error `A_i` as its errors.
//! - [`HydrostaticSquare`]: Saitoh & Makino's (2013) dense square in
//!   pressure equilibrium (2D), with the fraction of its particles that
//!   leave it as the error.
//! - [`KelvinHelmholtz`]: McNally, Lyra & Passy's (2012) well-posed
//!   Kelvin-Helmholtz instability (2D), with their reference solution's
//!   mode amplitude as the measure.
//! - [`Uniform`]: a uniform gas with a perturbed lattice and random
//!   velocities (the end-to-end benchmark, the pairing test).
//!
//! Each problem implements [`Definition`] in its own file: its name and
//! `[problem]` keys ([`parameters`]), its set-up ([`Setup`]), its exact
//! solution and the [`Measure`]s of a run. [`Problem`], generated from one
//! list (the `problems!` registry below), holds any of them and answers for
//! all.

mod contact;
pub mod glass;
mod gresho;
mod hydrostatic_square;
mod kelvin_helmholtz;
mod lattice;
mod noh;
pub mod parameters;
mod radial;
mod sedov;
mod sedov_taylor;
mod shock_tube;
mod uniform;

pub use contact::{CONTACT_MIN_ACROSS, Contact, ContactSolution};
pub use gresho::{GRESHO_REGION, Gresho};
pub use hydrostatic_square::{HydrostaticSquare, HydrostaticSquareSolution, SQUARE_HALF_WIDTH};
pub use kelvin_helmholtz::{Growth, KH_GAMMA, KH_PRESSURE, KH_REFERENCE_END, KelvinHelmholtz};
pub use noh::Noh;
pub use sedov::{SEDOV_MAX_RADIUS, Sedov, ShockAnisotropy};
pub use sedov_taylor::{SedovError, SedovState, SedovTaylor};
pub use shock_tube::{L1_REGION, L1Errors, ShockFront, ShockTube, TubeLattice};
pub use uniform::{PAIRED_SEPARATION, Uniform};

use glass::{Arrange, LatticeStart};
use parameters::{Key, Parameters};
use sph_core::{Domain, EquationOfState, Particles};
use sph_physics::riemann::RiemannError;

/// Particles and the domain they live in, ready for the first density pass.
#[derive(Clone, Debug)]
pub struct InitialConditions<const D: usize> {
    /// The particles (density and pressure are set by the first density
    /// pass; the smoothing lengths hold a first guess).
    pub particles: Particles<D>,
    /// The domain.
    pub domain: Domain<D>,
}

/// Why a set of initial conditions could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// The Riemann problem has no exact solution here (vacuum, bad states).
    #[error("problem.left, problem.right (and eos.gamma): {0}")]
    Riemann(#[from] RiemannError),
    /// A parameter is out of range.
    #[error("{key} = {value} is invalid: {requirement}")]
    Invalid {
        /// The configuration key.
        key: &'static str,
        /// The value given.
        value: f64,
        /// What would be valid.
        requirement: String,
    },
    /// The problem does not exist in this dimension.
    #[error("problem.dimension = {dimension}: {problem} is defined in {valid}D only")]
    Dimension {
        /// The problem.
        problem: &'static str,
        /// The dimension asked for.
        dimension: usize,
        /// The dimensions it has.
        valid: String,
    },
    /// A key of `[problem]` has a value of the wrong type or range.
    #[error("{key} = {value} is invalid: {requirement}")]
    Parameter {
        /// The full key, e.g. `problem.left.rho`.
        key: String,
        /// The value given, as written.
        value: String,
        /// What would be valid.
        requirement: String,
    },
    /// The glass relaxation failed (its density pass did not converge).
    #[error("problem.lattice = \"glass\": the relaxation failed in {0}")]
    Glass(String),
    /// The problem has no glass start.
    #[error("problem.lattice = \"glass\" is not available for {problem}: {why}; use \"cubic\"")]
    NoGlass {
        /// The problem.
        problem: &'static str,
        /// Why.
        why: &'static str,
    },
    /// The set would be too large to be sensible on one machine.
    #[error("the problem would have {0} particles (more than 2^31); lower problem.resolution")]
    TooManyParticles(usize),
}

/// `Ok(())` for a finite `value > 0`, else the error naming `key`.
pub(crate) fn positive(key: &'static str, value: f64) -> Result<(), SetupError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SetupError::Invalid {
            key,
            value,
            requirement: "must be a finite number > 0".into(),
        })
    }
}

/// The fewest particle spacings a measured region must span: one, so that
/// it holds a particle whatever the lattice's offset (a measure over no
/// particles is NaN). Coarse but meaningful runs pass (Sod in 1D at
/// resolution 30 spans 1.7 right-state spacings in each half of its
/// window, and its L1 errors are within 25% of 2D and 3D tubes').
pub(crate) const MIN_SPACINGS_MEASURED: f64 = 1.0;

/// Refuses a `problem.resolution` that gives a measured region of `extent`
/// fewer than [`MIN_SPACINGS_MEASURED`] spacings of `spacing`; `what` names
/// the region. The smallest resolution that passes scales as `1/spacing`.
pub(crate) fn measurable(
    resolution: f64,
    extent: f64,
    spacing: f64,
    what: &str,
) -> Result<(), SetupError> {
    let spacings = extent / spacing;
    if spacings >= MIN_SPACINGS_MEASURED {
        return Ok(());
    }
    let least = resolution * MIN_SPACINGS_MEASURED / spacings;
    Err(SetupError::Invalid {
        key: "problem.resolution",
        value: resolution,
        requirement: format!(
            "too coarse to measure: {what} spans {spacings:.2} particle spacings, fewer than \
             {MIN_SPACINGS_MEASURED}; take problem.resolution >= {:.3}",
            least.max(resolution).ceil().max(1.0)
        ),
    })
}

/// `Ok(count)` for a count a machine can hold, before anything is
/// allocated.
pub(crate) fn count_limit(count: usize) -> Result<usize, SetupError> {
    if count > (1 << 31) {
        Err(SetupError::TooManyParticles(count))
    } else {
        Ok(count)
    }
}

/// One error of a run against its problem's exact solution. Every measure
/// is an error: zero for the exact solution, lower is better.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measure {
    /// A short key (`rho`, `shock`, ...), unique within the problem.
    pub name: &'static str,
    /// What it is, for tables (`L1(rho)`, `shock radius error`).
    pub label: &'static str,
    /// The value.
    pub value: f64,
}

/// A state of the exact solution along a problem's profile coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactState {
    /// Density.
    pub rho: f64,
    /// The velocity component of the profile ([`Profile::velocity`]).
    pub v: f64,
    /// Pressure.
    pub p: f64,
}

/// What a problem's profiles are drawn against, and with which velocity
/// component.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    /// Along x, with `v_x` (shock tubes, the contact, the hydrostatic
    /// square).
    Tube,
    /// Along the radius, with the radial velocity (Sedov, Noh).
    Radial,
    /// Along the radius, with the azimuthal velocity (Gresho).
    Azimuthal,
    /// Across shear layers along y, with `v_x` (Kelvin-Helmholtz).
    Layers,
}

impl Profile {
    /// The profile coordinate of a particle at `x` with velocity `v` (the
    /// first `D` components of each), and its velocity component.
    pub fn project(self, x: &[f64], v: &[f64]) -> (f64, f64) {
        let r = x.iter().map(|c| c * c).sum::<f64>().sqrt();
        match self {
            Profile::Tube => (x[0], v[0]),
            Profile::Radial => {
                let radial = x.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
                (r, if r > 0.0 { radial / r } else { 0.0 })
            }
            Profile::Azimuthal => Gresho::project(x, v),
            Profile::Layers => (x[1], v[0]),
        }
    }

    /// The coordinate's name.
    pub fn coordinate(self) -> &'static str {
        match self {
            Profile::Tube => "x",
            Profile::Layers => "y",
            Profile::Radial | Profile::Azimuthal => "r",
        }
    }

    /// The velocity component's name.
    pub fn velocity(self) -> &'static str {
        match self {
            Profile::Tube | Profile::Layers => "v_x",
            Profile::Radial => "v_r",
            Profile::Azimuthal => "v_phi",
        }
    }
}

/// What a problem is, in one file: its name in `problem.kind`, the
/// dimensions it exists in, its set-up ([`Setup`]), its exact solution and
/// the errors of a run against it ([`Measure`]s). A problem is added by
/// implementing this trait and naming its type once in the registry
/// ([`Problem`]); everything that takes "any problem" dispatches through it.
pub trait Definition: Setup {
    /// The name in `problem.kind`.
    const KIND: &'static str;
    /// The dimensions the problem is defined in.
    const DIMENSIONS: &'static [usize] = &[1, 2, 3];
    /// How its profiles are drawn.
    const PROFILE: Profile;
    /// What [`exact_at`](Self::exact_at) is, for a plot's legend.
    const EXACT_LABEL: &'static str = "exact";
    /// Its own arrangements, the values of `problem.lattice` besides
    /// `"glass"` (the first is the default).
    const LATTICES: &'static [&'static str] = &["cubic"];
    /// Why it has no glass start, if it has none (`"glass"` is then
    /// refused).
    const NO_GLASS: Option<&'static str> = None;
    /// Its own keys of `[problem]`, besides `kind`, `dimension`,
    /// `resolution` and `lattice`, with their defaults.
    const KEYS: &'static [Key];
    /// The exact solution, prepared once for a dimension.
    type Solution: Clone + std::fmt::Debug;

    /// The problem from the run's settings and its keys as given (each
    /// read through `parameters`, which checks its type and, where the
    /// problem asks, its range).
    fn from_parameters(parameters: &Parameters) -> Result<Self, SetupError>
    where
        Self: Sized;

    /// The problem in a plot's title: its name and parameters.
    fn title(&self) -> String;

    /// The exact solution in `dimension` dimensions (one of
    /// [`DIMENSIONS`](Self::DIMENSIONS)), or why there is none.
    fn solution(&self, dimension: usize) -> Result<Self::Solution, SetupError>;

    /// The range of the profile coordinate the exact solution is compared
    /// on at time `t`; the whole box along x, `|x| <= 1/2`, unless the
    /// problem says otherwise.
    fn profile_range(&self, solution: &Self::Solution, t: f64) -> (f64, f64) {
        let _ = (solution, t);
        (-0.5, 0.5)
    }

    /// The exact state at profile coordinate `s` and time `t > 0`.
    fn exact_at(&self, solution: &Self::Solution, s: f64, t: f64) -> ExactState;

    /// The errors of `particles` at time `t` against the exact solution.
    fn measure<const D: usize>(
        &self,
        solution: &Self::Solution,
        particles: &Particles<D>,
        t: f64,
    ) -> Result<Vec<Measure>, SetupError>;

    /// The history written at every output time to `growth.csv` (name and
    /// value pairs), if the problem has one.
    fn history<const D: usize>(
        &self,
        particles: &Particles<D>,
        t: f64,
    ) -> Option<Vec<(&'static str, f64)>> {
        let _ = (particles, t);
        None
    }

    /// How many particles [`Setup::build`] would make, or why it would
    /// fail, without making them; `eta` and the kernel's support `zeta` as
    /// in [`Setup::build_with`].
    fn particle_count<const D: usize>(&self, eta: f64, zeta: f64) -> Result<usize, SetupError>;

    /// The box [`Setup::build`] puts the particles in.
    fn domain<const D: usize>(&self, eta: f64, zeta: f64) -> Result<Domain<D>, SetupError>;
}

/// `Ok(())` if `lattice` (`problem.lattice`, as given) is one of `P`'s
/// arrangements or a glass it allows, else the error that says which are.
fn lattice_of<P: Definition>(lattice: Option<&str>) -> Result<(), SetupError> {
    let Some(l) = lattice else { return Ok(()) };
    if P::LATTICES.contains(&l) || (l == glass::GLASS && P::NO_GLASS.is_none()) {
        return Ok(());
    }
    let valid: Vec<String> = P::LATTICES.iter().map(|l| format!("{l:?}")).collect();
    let requirement = match P::NO_GLASS {
        Some(why) => format!(
            "must be {} for {}: {why}, so no periodic glass fits",
            valid.join(" or "),
            P::KIND
        ),
        None => format!("must be {} or {:?}", valid.join(", "), glass::GLASS),
    };
    Err(SetupError::Parameter {
        key: "problem.lattice".into(),
        value: format!("{l:?}"),
        requirement,
    })
}

/// `Err(SetupError::Dimension)` unless `dimension` is one of `P`'s.
fn defined_in<P: Definition>(dimension: usize) -> Result<(), SetupError> {
    if P::DIMENSIONS.contains(&dimension) {
        return Ok(());
    }
    let valid: Vec<String> = P::DIMENSIONS.iter().map(usize::to_string).collect();
    Err(SetupError::Dimension {
        problem: P::KIND,
        dimension,
        valid: valid.join(", "),
    })
}

/// The registry: [`Problem`], any of the listed problems, and its
/// [`Solution`], each dispatching to the problem's [`Definition`].
macro_rules! problems {
    ($($(#[$doc:meta])* $name:ident,)+) => {
        /// Any of the built-in problems.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub enum Problem {
            $($(#[$doc])* $name($name),)+
        }

        /// A problem's exact solution, prepared once for a dimension.
        #[derive(Clone, Debug)]
        pub enum Solution {
            $($(#[$doc])* $name(<$name as Definition>::Solution),)+
        }

        impl Problem {
            /// Every problem's `problem.kind`, in the registry's order.
            pub const KINDS: &'static [&'static str] = &[$($name::KIND,)+];

            /// The keys of the problem named `kind` ([`Definition::KEYS`]),
            /// or `None` for no such problem.
            pub fn keys(kind: &str) -> Option<&'static [Key]> {
                $(if kind == $name::KIND {
                    return Some($name::KEYS);
                })+
                None
            }

            /// The problem named `kind` from the run's settings and the
            /// problem's keys as `given` ([`Definition::from_parameters`]),
            /// after its `problem.lattice`; [`Problem::unknown`] for no such
            /// problem.
            pub fn from_parameters(
                kind: &str,
                resolution: f64,
                gamma: f64,
                t_end: f64,
                lattice: Option<&str>,
                given: &toml::Table,
            ) -> Result<Problem, SetupError> {
                $(if kind == $name::KIND {
                    lattice_of::<$name>(lattice)?;
                    let p = Parameters::new::<$name>(resolution, gamma, t_end, lattice, given);
                    return $name::from_parameters(&p).map(Problem::$name);
                })+
                Err(Problem::unknown(kind))
            }

            /// The problem in a plot's title ([`Definition::title`]).
            pub fn title(&self) -> String {
                match self {
                    $(Problem::$name(p) => p.title(),)+
                }
            }

            /// The problem's name, as in `problem.kind`.
            pub fn kind(&self) -> &'static str {
                match self {
                    $(Problem::$name(_) => $name::KIND,)+
                }
            }

            /// The dimensions it is defined in.
            pub fn dimensions(&self) -> &'static [usize] {
                match self {
                    $(Problem::$name(_) => $name::DIMENSIONS,)+
                }
            }

            /// Its own arrangements and why it has no glass, if it has none
            /// ([`Definition::LATTICES`], [`Definition::NO_GLASS`]).
            pub fn lattices(&self) -> (&'static [&'static str], Option<&'static str>) {
                match self {
                    $(Problem::$name(_) => ($name::LATTICES, $name::NO_GLASS),)+
                }
            }

            /// How its profiles are drawn.
            pub fn profile(&self) -> Profile {
                match self {
                    $(Problem::$name(_) => $name::PROFILE,)+
                }
            }

            /// What [`exact_at`](Self::exact_at) is, for a plot's legend.
            pub fn exact_label(&self) -> &'static str {
                match self {
                    $(Problem::$name(_) => $name::EXACT_LABEL,)+
                }
            }

            /// The exact solution in `dimension` dimensions, or why there is
            /// none (the problem's states or dimension are invalid).
            pub fn solution(&self, dimension: usize) -> Result<Solution, SetupError> {
                match self {
                    $(Problem::$name(p) => {
                        defined_in::<$name>(dimension)?;
                        Ok(Solution::$name(p.solution(dimension)?))
                    })+
                }
            }

            /// The range of the profile coordinate the exact solution is
            /// compared on at time `t`.
            pub fn profile_range(&self, solution: &Solution, t: f64) -> (f64, f64) {
                match (self, solution) {
                    $((Problem::$name(p), Solution::$name(s)) => p.profile_range(s, t),)+
                    _ => self.mismatch(),
                }
            }

            /// The exact state at profile coordinate `s` and time `t > 0`.
            pub fn exact_at(&self, solution: &Solution, s: f64, t: f64) -> ExactState {
                match (self, solution) {
                    $((Problem::$name(p), Solution::$name(e)) => p.exact_at(e, s, t),)+
                    _ => self.mismatch(),
                }
            }

            /// The errors of `particles` at time `t` against the exact
            /// solution.
            pub fn measure<const D: usize>(
                &self,
                solution: &Solution,
                particles: &Particles<D>,
                t: f64,
            ) -> Result<Vec<Measure>, SetupError> {
                match (self, solution) {
                    $((Problem::$name(p), Solution::$name(s)) => p.measure(s, particles, t),)+
                    _ => self.mismatch(),
                }
            }

            /// The problem's history at time `t` ([`Definition::history`]).
            pub fn history<const D: usize>(
                &self,
                particles: &Particles<D>,
                t: f64,
            ) -> Option<Vec<(&'static str, f64)>> {
                match self {
                    $(Problem::$name(p) => p.history(particles, t),)+
                }
            }

            /// How many particles [`build`](Setup::build) would make, or why
            /// it would fail, without making them.
            pub fn particle_count<const D: usize>(
                &self,
                eta: f64,
                zeta: f64,
            ) -> Result<usize, SetupError> {
                match self {
                    $(Problem::$name(p) => p.particle_count::<D>(eta, zeta),)+
                }
            }

            /// The box [`build`](Setup::build) puts the particles in.
            pub fn domain<const D: usize>(
                &self,
                eta: f64,
                zeta: f64,
            ) -> Result<Domain<D>, SetupError> {
                match self {
                    $(Problem::$name(p) => p.domain::<D>(eta, zeta),)+
                }
            }
        }

        impl Setup for Problem {
            /// The problem's own [`Setup::build_with`].
            fn build_with<const D: usize>(
                &self,
                eos: &impl EquationOfState,
                eta: f64,
                zeta: f64,
                place: &mut impl Arrange<D>,
            ) -> Result<InitialConditions<D>, SetupError> {
                match self {
                    $(Problem::$name(p) => p.build_with(eos, eta, zeta, place),)+
                }
            }
        }
    };
}

problems! {
    /// A shock tube.
    ShockTube,
    /// The Sedov-Taylor blast.
    Sedov,
    /// The Gresho-Chan vortex.
    Gresho,
    /// Noh's implosion.
    Noh,
    /// A contact discontinuity in pressure equilibrium.
    Contact,
    /// Saitoh & Makino's hydrostatic square.
    HydrostaticSquare,
    /// McNally et al.'s Kelvin-Helmholtz instability.
    KelvinHelmholtz,
    /// A uniform gas, perturbed.
    Uniform,
}

impl Problem {
    /// The error for a `problem.kind` that names no problem.
    pub fn unknown(kind: &str) -> SetupError {
        SetupError::Parameter {
            key: "problem.kind".into(),
            value: format!("{kind:?}"),
            requirement: format!("must be one of {}", Problem::KINDS.join(", ")),
        }
    }

    /// A solution of another problem passed in: a caller's error.
    fn mismatch(&self) -> ! {
        panic!("a {} problem with another problem's solution", self.kind())
    }
}

/// What every problem does to set itself up: build its particles, on its
/// lattice or laid out by an [`Arrange`] (the glass start).
pub trait Setup {
    /// Builds the particles at the points `place` gives for the problem's
    /// lattice. `eos` gives the internal energy from the pressure; `eta`
    /// (in `h = eta (m/rho)^(1/D)`) and the kernel's support `zeta` (in
    /// units of `h`) give the first guess of `h` and the margins the
    /// problem keeps from its boundaries.
    fn build_with<const D: usize>(
        &self,
        eos: &impl EquationOfState,
        eta: f64,
        zeta: f64,
        place: &mut impl Arrange<D>,
    ) -> Result<InitialConditions<D>, SetupError>;

    /// Builds the particles on the lattice.
    fn build<const D: usize>(
        &self,
        eos: &impl EquationOfState,
        eta: f64,
        zeta: f64,
    ) -> Result<InitialConditions<D>, SetupError> {
        self.build_with(eos, eta, zeta, &mut LatticeStart)
    }
}

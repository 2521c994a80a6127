//! The SPH formulations ("schemes") behind one trait, and their registry.
//!
//! Every scheme provides the hooks of one step, after SWIFT's hydro
//! schemes: what the density loop sums ([`Scheme::DENSITY_SUM`]), the end of
//! the density pass (its equation of state, [`Scheme::end_density`]), a
//! prepare-force step that computes per-particle factors once per pass
//! ([`Scheme::prepare_force`]), the pair interaction of the force pass
//! ([`Scheme::pair`]: given both particles' state, their separation, the
//! kernel gradients at `h_i` and `h_j` and the viscosity `Pi_ij`, the
//! contribution of `j` to `dv_i/dt` and `du_i/dt`; what both sides of a pair
//! share, such as Godunov SPH's star state, may be computed once per pair,
//! [`Scheme::pair_shared`]), the end of the force
//! pass ([`Scheme::finish_energy_rate`]) and the signal speed of the time
//! step. A scheme may keep per-particle fields of its own
//! ([`Scheme::fields`]), which the driver stores, permutes, checkpoints and
//! writes; whether it takes the dissipation components (artificial
//! viscosity and conduction) is its property ([`Scheme::USES_DISSIPATION`]).
//! The loops, threading and neighbour lists are written once
//! ([`crate::density_pass`], [`crate::force_pass`]). Adding a scheme is one
//! file here and one line in [`scheme_registry!`](crate::scheme_registry).

mod antisymmetric;
mod disph;
mod gradh;
mod gsph;
mod standard;

pub use antisymmetric::AntisymmetricSph;
pub use disph::Disph;
pub use gradh::GradhSph;
pub use gsph::GodunovSph;
pub use standard::StandardSph;

use crate::riemann::RiemannSolverKind;
use crate::{DensitySum, Derived};
use sph_core::{FieldSpec, IdealGas, Particles, Vector};

/// How Godunov SPH forms the states of each pair's Riemann problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reconstruction {
    /// The particles' own states (first order).
    FirstOrder,
    /// MUSCL: states extrapolated from each particle to the pair's midpoint
    /// with its SPH gradient, limited pairwise (van Leer) so that they create
    /// no new extrema (second order in space).
    Muscl,
}

/// How Godunov SPH approximates the specific-volume integral
/// `V_ij^2 = ∫ (1/rho(x))^2 W(x - x_i, h) W(x - x_j, h) dx / W(x_ij, h)` of its
/// equation of motion (Inutsuka 2002, section 3; `docs/theory/gsph.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VolumeInterpolation {
    /// The lecture notes' simplest form, the kernel product taken as delta
    /// functions: `1/rho_i^2` with `h_i` and `1/rho_j^2` with `h_j`.
    Delta,
    /// `1/rho` linear between the particles: `V_ij^2 = C^2 s_h^2 + D^2`
    /// (`s_h^2` the spread of the kernel product about the midpoint).
    Linear,
    /// `1/rho` a cubic (Hermite) polynomial matching the values and the SPH
    /// density gradients at both particles.
    Cubic,
}

/// Where Godunov SPH places each pair's Riemann problem, the point its
/// MUSCL states are extrapolated to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RiemannInterface {
    /// The pair's midpoint (as PySPH's and GANDALF's GSPH do): the two
    /// states are extrapolated equally far, matching the symmetric force.
    Midpoint,
    /// Inutsuka's (2002) `s*_ij`, the `V^2`-weighted mean position along
    /// the pair of the interpolated volumes (midpoint with `Delta`), the
    /// states kept between the pair's values.
    Shifted,
}

/// What a scheme may be configured with (schemes that need nothing ignore
/// it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SchemeParameters {
    /// Adiabatic index of the ideal gas (for the Riemann solvers).
    pub gamma: f64,
    /// The Riemann solver of Godunov SPH.
    pub riemann_solver: RiemannSolverKind,
    /// The reconstruction of Godunov SPH.
    pub reconstruction: Reconstruction,
    /// The volume integral of Godunov SPH.
    pub interpolation: VolumeInterpolation,
    /// Where Godunov SPH's Riemann problems sit.
    pub interface: RiemannInterface,
    /// The kernel's second moment along one axis in units of `h^2`
    /// ([`sph_kernels::Kernel::variance`]), for the interpolated volumes.
    pub kernel_variance: f64,
}

/// One particle's state as the pair interaction reads it, with the
/// scheme's per-particle factors `P` from [`Scheme::prepare_force`].
#[derive(Clone, Copy, Debug)]
pub struct ParticleView<const D: usize, P = ()> {
    /// Velocity `v`.
    pub velocity: Vector<D>,
    /// Mass `m`.
    pub mass: f64,
    /// Density `rho`.
    pub density: f64,
    /// Pressure `P`.
    pub pressure: f64,
    /// Specific internal energy `u`.
    pub internal_energy: f64,
    /// Sound speed `c`.
    pub sound_speed: f64,
    /// Smoothing length `h`.
    pub smoothing_length: f64,
    /// The grad-h factor `Omega` (1 where `h` does not follow `rho`).
    pub omega: f64,
    /// `grad rho` (zero unless the scheme asks for gradients).
    pub grad_density: Vector<D>,
    /// `grad P` (likewise).
    pub grad_pressure: Vector<D>,
    /// `grad v_a` for each component `a` (likewise).
    pub grad_velocity: [Vector<D>; D],
    /// The scheme's factors of this particle ([`Scheme::prepare_force`]).
    pub prepared: P,
}

/// The geometry of a pair `(i, j)` as seen from `i`.
#[derive(Clone, Copy, Debug)]
pub struct PairGeometry<const D: usize> {
    /// `x_i - x_j` (minimum image).
    pub dx: Vector<D>,
    /// `|x_i - x_j|` (> 0).
    pub r: f64,
    /// `v_i - v_j`.
    pub dv: Vector<D>,
    /// `grad_i W(|x_i - x_j|, h_i)`.
    pub grad_w_i: Vector<D>,
    /// `grad_i W(|x_i - x_j|, h_j)`.
    pub grad_w_j: Vector<D>,
}

impl<const D: usize> PairGeometry<D> {
    /// The mean gradient `(grad_w_i + grad_w_j) / 2`, symmetric in `i <-> j`
    /// up to sign, as the viscous terms use it.
    #[inline]
    pub fn mean_gradient(&self) -> Vector<D> {
        (self.grad_w_i + self.grad_w_j) * 0.5
    }

    /// The same pair as `j` sees it: `x_j - x_i`, `v_j - v_i` and the
    /// gradients at `h_j` and `h_i` with respect to `x_j`. Each is the exact
    /// negation of a vector here (IEEE rounding is symmetric about zero, so
    /// `a - b = -(b - a)` and `(-a) b = -(a b)` to the bit, the minimum
    /// image included), which is what the force pass would compute from
    /// `j`'s side, up to the sign of a zero component.
    #[inline]
    pub fn mirrored(&self) -> Self {
        Self {
            dx: -self.dx,
            r: self.r,
            dv: -self.dv,
            grad_w_i: -self.grad_w_j,
            grad_w_j: -self.grad_w_i,
        }
    }
}

/// An SPH formulation: what its density loop sums, its equation of state,
/// and the pair terms of its equations of motion and energy.
pub trait Scheme<const D: usize>: Default + Send + Sync + 'static {
    /// The configuration name (`scheme.kind`).
    const NAME: &'static str;
    /// Whether the force pass conserves total momentum to round-off
    /// (pairwise antisymmetric forces).
    const CONSERVES_MOMENTUM: bool;
    /// Whether the force pass reads [`ParticleView`]'s gradients (computed by
    /// [`crate::gradient_pass`] only then).
    const NEEDS_GRADIENTS: bool = false;
    /// Whether the energy equation is built for the update
    /// `v += a dt; u += du dt` (the lecture notes' steps), with which it
    /// conserves total energy to round-off; the driver then uses that update.
    const GODUNOV_UPDATE: bool = false;
    /// Whether the equations take the dissipation components (artificial
    /// viscosity and conduction, [`crate::Dissipation`]); Godunov SPH's
    /// dissipation comes from its Riemann solver instead.
    const USES_DISSIPATION: bool = true;
    /// What the density loop sums besides `rho` (by default nothing).
    const DENSITY_SUM: DensitySum = DensitySum::Mass;

    /// The per-particle factors that [`prepare_force`](Self::prepare_force)
    /// computes once per force pass and the pair terms read.
    type Prepared: Copy + Default + Send + Sync;

    /// What the two sides of a pair share (Godunov SPH's star state), which
    /// [`pair_shared`](Self::pair_shared) computes where
    /// [`SHARES_PAIRS`](Self::SHARES_PAIRS) is set; `()` for the others.
    type Shared: Copy + Default + Send + Sync;

    /// Whether the force pass computes [`pair_shared`](Self::pair_shared)
    /// in the frame of the pair's lower index, from both sides (the higher
    /// index mirrors the pair, [`PairGeometry::mirrored`], and turns the
    /// value into its own frame by [`mirror_shared`](Self::mirror_shared)),
    /// instead of [`pair`](Self::pair) deriving it from each side's own
    /// frame: the two sides see the same bits whatever the rounding of the
    /// value's formulas, so the pair terms are exactly antisymmetric. (Each
    /// pair is computed twice; storing it per pair to compute it once cost
    /// 20 bytes per pair, 0.8 kB per particle in 3D, for 9% of `gsph`'s
    /// instructions: `docs/performance.md`.)
    const SHARES_PAIRS: bool = false;

    /// The scheme for these parameters (by default the parameters are not
    /// needed).
    fn configured(_parameters: &SchemeParameters) -> Self {
        Self::default()
    }

    /// The per-particle fields the scheme keeps between steps (the driver
    /// stores, permutes, checkpoints and writes them as
    /// [`Particles::extra`]); none by default.
    fn fields(&self) -> Vec<FieldSpec> {
        Vec::new()
    }

    /// The end of the density pass: pressure and sound speed of every
    /// particle from the density pass's sums; by default the ideal gas of
    /// `rho` and `u`. Also called after the last kick of a step (with the
    /// sums of the step's density pass), so that the snapshot's pressure
    /// goes with the final `u`.
    fn end_density(&self, eos: &IdealGas, particles: &mut Particles<D>, _derived: &Derived) {
        particles.apply_eos(eos);
    }

    /// The per-particle factors of particle `i` for this force pass (after
    /// [`end_density`](Self::end_density)); by default none.
    fn prepare_force(
        &self,
        _i: usize,
        _particles: &Particles<D>,
        _derived: &Derived,
    ) -> Self::Prepared {
        Self::Prepared::default()
    }

    /// What the pair `(i, j)` shares, in the frame of `i` (`pair.dx` is
    /// `x_i - x_j`); by default nothing.
    #[inline]
    fn pair_shared(
        &self,
        _i: &ParticleView<D, Self::Prepared>,
        _j: &ParticleView<D, Self::Prepared>,
        _pair: &PairGeometry<D>,
    ) -> Self::Shared {
        Self::Shared::default()
    }

    /// [`pair_shared`](Self::pair_shared) of `(i, j)` as `j` sees it (the
    /// quantities along `e_ij` change sign); by default unchanged.
    #[inline]
    fn mirror_shared(&self, shared: Self::Shared) -> Self::Shared {
        shared
    }

    /// The contribution of `j` to `(dv_i/dt, du_i/dt)`, with `pi` the
    /// artificial viscosity `Pi_ij` and `shared` the pair's
    /// [`pair_shared`](Self::pair_shared) in the frame of `i` (the default
    /// value unless [`SHARES_PAIRS`](Self::SHARES_PAIRS)).
    fn pair(
        &self,
        i: &ParticleView<D, Self::Prepared>,
        j: &ParticleView<D, Self::Prepared>,
        pair: &PairGeometry<D>,
        pi: f64,
        shared: &Self::Shared,
    ) -> (Vector<D>, f64);

    /// The signal speed of the pair for the CFL condition,
    /// `dt_i = C_cfl min_j L_ij / v_sig,ij`; by default the lecture notes'
    /// `c_i + |v_i - v_j|`.
    #[inline]
    fn signal_speed(
        &self,
        i: &ParticleView<D, Self::Prepared>,
        _j: &ParticleView<D, Self::Prepared>,
        pair: &PairGeometry<D>,
    ) -> f64 {
        i.sound_speed + pair.dv.norm()
    }

    /// The time step the next force pass is for (the driver's best estimate:
    /// the last step), for schemes whose pair terms depend on it.
    fn set_time_step(&mut self, _dt: f64) {}

    /// The final `du_i/dt` for a step of `dt`, from the pair sum `du` and
    /// the total acceleration (for energy equations with a `dt` term).
    #[inline]
    fn finish_energy_rate(&self, du: f64, _acceleration: Vector<D>, _dt: f64) -> f64 {
        du
    }
}

/// Generic code run with a concrete scheme type (see [`SchemeKind::visit`]).
pub trait SchemeVisitor<const D: usize> {
    /// What the visit returns.
    type Output;
    /// Runs with the scheme chosen.
    fn visit<S: Scheme<D>>(self) -> Self::Output;
}

/// A scheme name that is not registered.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown scheme \"{0}\"; valid schemes are: {names}", names = SchemeKind::names().join(", "))]
pub struct UnknownScheme(pub String);

/// Declares the registry: one line per scheme, `Variant => Type, "name"`.
#[macro_export]
#[doc(hidden)]
macro_rules! scheme_registry {
    ($($variant:ident => $scheme:ty, $name:literal;)*) => {
        /// A scheme chosen by its configuration name (`scheme.kind`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum SchemeKind {
            $(
                #[doc = concat!("`\"", $name, "\"`")]
                $variant,
            )*
        }

        impl SchemeKind {
            /// Every registered scheme.
            pub const ALL: &'static [SchemeKind] = &[$(SchemeKind::$variant),*];

            /// The configuration name.
            pub fn name(self) -> &'static str {
                match self {
                    $(SchemeKind::$variant => $name,)*
                }
            }

            /// Calls `visitor` with the concrete scheme type.
            pub fn visit<const D: usize, V: SchemeVisitor<D>>(self, visitor: V) -> V::Output {
                match self {
                    $(SchemeKind::$variant => visitor.visit::<$scheme>(),)*
                }
            }
        }
    };
}

scheme_registry! {
    Sph => StandardSph, "sph";
    SphAntisymmetric => AntisymmetricSph, "sph-antisymmetric";
    GradhSph => GradhSph, "gradh-sph";
    Gsph => GodunovSph, "gsph";
    Disph => Disph, "disph";
}

impl SchemeKind {
    /// The names of all schemes.
    pub fn names() -> Vec<&'static str> {
        Self::ALL.iter().map(|k| k.name()).collect()
    }

    /// Whether the scheme conserves momentum to round-off (in `D`).
    pub fn conserves_momentum<const D: usize>(self) -> bool {
        struct Conserves;
        impl<const D: usize> SchemeVisitor<D> for Conserves {
            type Output = bool;
            fn visit<S: Scheme<D>>(self) -> bool {
                S::CONSERVES_MOMENTUM
            }
        }
        self.visit::<D, _>(Conserves)
    }

    /// Whether the scheme needs the Godunov update (see
    /// [`Scheme::GODUNOV_UPDATE`]); the same in every dimension.
    pub fn needs_godunov_update(self) -> bool {
        struct Godunov;
        impl SchemeVisitor<1> for Godunov {
            type Output = bool;
            fn visit<S: Scheme<1>>(self) -> bool {
                S::GODUNOV_UPDATE
            }
        }
        self.visit::<1, _>(Godunov)
    }

    /// Whether the scheme takes the dissipation components (see
    /// [`Scheme::USES_DISSIPATION`]); the same in every dimension.
    pub fn uses_dissipation(self) -> bool {
        struct Uses;
        impl SchemeVisitor<1> for Uses {
            type Output = bool;
            fn visit<S: Scheme<1>>(self) -> bool {
                S::USES_DISSIPATION
            }
        }
        self.visit::<1, _>(Uses)
    }
}

impl core::fmt::Display for SchemeKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

impl core::str::FromStr for SchemeKind {
    type Err = UnknownScheme;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .iter()
            .copied()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownScheme(s.to_owned()))
    }
}

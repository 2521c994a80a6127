//! The run configuration: TOML read with serde, unknown keys rejected, every
//! value checked with a message that names the key and what is valid.

use serde::{Deserialize, Serialize};
use sph_kernels::KernelKind;
use sph_physics::SchemeKind;
use sph_setups::{Problem, SetupError};

/// A configuration that cannot be used: which key, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// The document is not valid TOML, has an unknown key, or a value of the
    /// wrong type (the message from the TOML reader names the key and line).
    #[error("invalid configuration: {0}")]
    Parse(String),
    /// A value is out of its range.
    #[error("invalid configuration: {key} = {value}: {requirement}")]
    Invalid {
        /// The full key, e.g. `eos.gamma`.
        key: String,
        /// The value given, as written.
        value: String,
        /// What would be valid.
        requirement: String,
    },
    /// A `--set` argument is malformed.
    #[error("invalid --set {argument:?}: {reason}")]
    Override {
        /// The argument.
        argument: String,
        /// What is wrong.
        reason: String,
    },
}

/// A problem's refusal of its keys ([`Config::problem`]) as the error of
/// the key it names (an error that names none is given against `problem`,
/// with the kind as its value, as before the problems read their own keys).
fn problem_error(kind: &str, e: SetupError) -> ConfigError {
    match e {
        SetupError::Parameter {
            key,
            value,
            requirement,
        } => ConfigError::Invalid {
            key,
            value,
            requirement,
        },
        SetupError::Invalid {
            key,
            value,
            requirement,
        } => invalid(key, value, requirement),
        other => invalid("problem", format!("{kind:?}"), other),
    }
}

fn invalid(key: &str, value: impl ToString, requirement: impl ToString) -> ConfigError {
    ConfigError::Invalid {
        key: key.to_owned(),
        value: value.to_string(),
        requirement: requirement.to_string(),
    }
}

/// The whole configuration of a run. Two are equal when they describe the
/// same run, however they were written ([`Config::given`] is not compared).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// What to simulate.
    pub problem: ProblemConfig,
    /// The equation of state.
    pub eos: EosConfig,
    /// The SPH formulation and its components.
    pub scheme: SchemeConfig,
    /// Time integration.
    pub time: TimeConfig,
    /// Neighbour search.
    #[serde(default)]
    pub neighbours: NeighbourConfig,
    /// Output files.
    #[serde(default)]
    pub output: OutputConfig,
    /// The document as it was given (the preset or file, with the `--set`
    /// overrides merged in), which the HDF5 snapshots record in
    /// `/Parameters` ([`crate::parameter_record`]); set by
    /// [`parse_config`], never serialised.
    #[serde(skip)]
    pub given: Option<toml::Table>,
}

impl PartialEq for Config {
    fn eq(&self, other: &Self) -> bool {
        self.problem == other.problem
            && self.eos == other.eos
            && self.scheme == other.scheme
            && self.time == other.time
            && self.neighbours == other.neighbours
            && self.output == other.output
    }
}

/// `[problem]`: `kind`, `dimension`, `resolution` and `lattice`, and the
/// keys of that kind, which the problem declares
/// ([`sph_setups::Definition::KEYS`]); a key of another kind is an error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProblemConfig {
    /// The problem kind: one of [`sph_setups::Problem::KINDS`].
    pub kind: String,
    /// 1, 2 or 3.
    pub dimension: usize,
    /// Particles per unit length (shock tubes: along x in the left state).
    pub resolution: f64,
    /// The arrangement of the particles: `"cubic"` (the default, and for
    /// `shock_tube` in 2D and 3D also `"close-packed"`, its default:
    /// [`sph_setups::TubeLattice`]), or `"glass"`, that lattice relaxed into a
    /// glass for the run's kernel ([`sph_setups::glass`]; not for `noh` and
    /// `hydrostatic_square`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lattice: Option<String>,
    /// The kind's own keys as given (`left`, `energy`, ...; the user guide
    /// lists them, and each problem's file declares them).
    #[serde(flatten)]
    pub keys: toml::Table,
}

impl ProblemConfig {
    /// Whether `problem.lattice = "glass"`.
    pub fn glass(&self) -> bool {
        self.lattice.as_deref() == Some(sph_setups::glass::GLASS)
    }
}

/// `[eos]`: the ideal gas.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EosConfig {
    /// Adiabatic index, > 1.
    pub gamma: f64,
}

/// How `h` is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SmoothingLengthMode {
    /// `h = eta (m/rho)^(1/D)`, solved with the density.
    Density,
    /// A fixed number of neighbours (`scheme.neighbours`).
    Neighbours,
}

/// `[scheme]`: the formulation, its kernel and smoothing length, and the
/// tables of its components: `[scheme.viscosity]` and `[scheme.conduction]`
/// for the schemes that take dissipation, `[scheme.gsph]` for Godunov SPH.
/// A table that the chosen scheme does not use is refused by name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SchemeConfig {
    /// `sph`, `sph-antisymmetric`, `gradh-sph`, `disph` or `gsph`.
    pub kind: String,
    /// The kernel name.
    pub kernel: String,
    /// How `h` is chosen.
    #[serde(default = "default_smoothing_length")]
    pub smoothing_length: SmoothingLengthMode,
    /// `eta`; default: the kernel's recommended value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eta: Option<f64>,
    /// Neighbour number for `smoothing_length = "neighbours"`; default: the
    /// mean number at the kernel's recommended `eta`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neighbours: Option<usize>,
    /// Relative tolerance of the `h` iteration.
    #[serde(default = "default_h_tolerance")]
    pub h_tolerance: f64,
    /// Whether the kernel gradients of the force pass are corrected by the
    /// inverse of their particle's moment matrix (exact gradients of linear
    /// fields on any arrangement; not where the neighbours' densities span
    /// more than 1.5; default `false`).
    #[serde(default)]
    pub gradient_correction: bool,
    /// Artificial viscosity (schemes that take dissipation; default:
    /// Monaghan 1988, alpha 1, beta 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscosity: Option<ViscosityConfig>,
    /// Artificial conduction (Price 2008); off unless the table is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub conduction: Option<ConductionConfig>,
    /// Godunov SPH's options (`gsph` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gsph: Option<GsphConfig>,
}

/// `[scheme.gsph]`: Godunov SPH's options, each with its default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GsphConfig {
    /// The Riemann solver, `"exact"` (default) or `"hllc"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub riemann_solver: Option<RiemannSolverConfig>,
    /// `"muscl"` (default; second order in space) or `"first_order"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reconstruction: Option<ReconstructionConfig>,
    /// The specific-volume integral, `"delta"` (the lecture notes' form),
    /// `"linear"` or `"cubic"` (default; Inutsuka 2002).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interpolation: Option<InterpolationConfig>,
    /// Where each pair's Riemann problem sits, `"midpoint"` (default) or
    /// `"shifted"` (Inutsuka's `s*_ij`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interface: Option<InterfaceConfig>,
}

impl GsphConfig {
    /// Every option given, defaults filled in.
    pub fn resolved(&self) -> Self {
        Self {
            riemann_solver: Some(self.riemann_solver.unwrap_or(RiemannSolverConfig::Exact)),
            // Second order: lower L1 errors than first order on every shock
            // tube measured (docs/theory/gsph.md).
            reconstruction: Some(self.reconstruction.unwrap_or(ReconstructionConfig::Muscl)),
            // The most accurate (docs/theory/gsph.md, "Measured accuracy").
            interpolation: Some(self.interpolation.unwrap_or(InterpolationConfig::Cubic)),
            // Lower L1 errors on every shock tube measured (docs/theory/gsph.md).
            interface: Some(self.interface.unwrap_or(InterfaceConfig::Midpoint)),
        }
    }
}

/// The Riemann solver of Godunov SPH.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RiemannSolverConfig {
    /// Toro's exact solver.
    Exact,
    /// HLLC.
    Hllc,
}

/// The reconstruction of Godunov SPH.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReconstructionConfig {
    /// The particles' own states.
    FirstOrder,
    /// MUSCL with limited SPH gradients.
    Muscl,
}

/// The specific-volume integral of Godunov SPH.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InterpolationConfig {
    /// Delta functions: `1/rho_i^2`, `1/rho_j^2`.
    Delta,
    /// `1/rho` linear between the particles.
    Linear,
    /// `1/rho` cubic (Hermite) between the particles.
    Cubic,
}

/// Where Godunov SPH places each pair's Riemann problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InterfaceConfig {
    /// The pair's midpoint.
    Midpoint,
    /// Inutsuka's (2002) `s*_ij`.
    Shifted,
}

fn default_smoothing_length() -> SmoothingLengthMode {
    SmoothingLengthMode::Density
}
fn default_h_tolerance() -> f64 {
    1e-10
}

/// The artificial viscosity forms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViscosityKind {
    /// Monaghan (1988).
    Monaghan1988,
    /// Monaghan (1997), signal velocity.
    Monaghan1997,
    /// No viscosity.
    None,
}

/// How the viscosity coefficient is chosen per particle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViscositySwitchConfig {
    /// `alpha` everywhere.
    None,
    /// Morris & Monaghan (1997), `alpha_i` in `[alpha_min, alpha_max]`.
    MorrisMonaghan,
    /// Cullen & Dehnen (2010), `alpha_i` in `[alpha_min, alpha_max]`.
    CullenDehnen,
}

impl ViscositySwitchConfig {
    /// The name in `scheme.viscosity.switch`.
    pub fn name(self) -> &'static str {
        match self {
            ViscositySwitchConfig::None => "none",
            ViscositySwitchConfig::MorrisMonaghan => "morris_monaghan",
            ViscositySwitchConfig::CullenDehnen => "cullen_dehnen",
        }
    }

    /// The defaults of `(alpha_min, alpha_max, decay)`: Morris & Monaghan
    /// 1997's floor 0.1 and decay `l = 0.2` with Rosswog et al. 2000's
    /// ceiling 1.5; Cullen & Dehnen 2010's floor 0 and `l = 0.05` with the
    /// ceiling 1.5 (CD10 take 2, which broadens Sod's shock so much that
    /// L1(v) at resolution 400 is 16% above constant alpha = 1's; with 1.5
    /// it is 4% above, and the blast's errors are within 1%:
    /// docs/theory/contact.md).
    pub fn defaults(self) -> Option<(f64, f64, f64)> {
        match self {
            ViscositySwitchConfig::None => None,
            ViscositySwitchConfig::MorrisMonaghan => Some((0.1, 1.5, 0.2)),
            ViscositySwitchConfig::CullenDehnen => Some((0.0, 1.5, 0.05)),
        }
    }
}

/// `[scheme.viscosity]`: every key optional, with the defaults that
/// [`ViscosityConfig::resolved`] writes out.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViscosityConfig {
    /// The form (default `"monaghan1988"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<ViscosityKind>,
    /// Linear coefficient with a constant coefficient (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// Quadratic coefficient (Monaghan 1988, default 2) or the signal
    /// velocity's (Monaghan 1997, default 3); with a switch, its value at
    /// `alpha_max` (it scales with `alpha_i`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// Balsara (1995) switch (default false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub balsara: Option<bool>,
    /// A time-dependent coefficient: `"none"` (default), `"morris_monaghan"`
    /// or `"cullen_dehnen"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub switch: Option<ViscositySwitchConfig>,
    /// With a switch: the floor of `alpha_i`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_min: Option<f64>,
    /// With a switch: the ceiling of `alpha_i` (and its starting value).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_max: Option<f64>,
    /// With a switch: `l` of the decay time (`h / (l c)` for Morris &
    /// Monaghan, `H / (2 l c)` for Cullen & Dehnen).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decay: Option<f64>,
}

impl ViscosityConfig {
    /// The keys given, by name.
    fn given(&self) -> Vec<&'static str> {
        [
            ("kind", self.kind.is_some()),
            ("alpha", self.alpha.is_some()),
            ("beta", self.beta.is_some()),
            ("balsara", self.balsara.is_some()),
            ("switch", self.switch.is_some()),
            ("alpha_min", self.alpha_min.is_some()),
            ("alpha_max", self.alpha_max.is_some()),
            ("decay", self.decay.is_some()),
        ]
        .into_iter()
        .filter_map(|(k, given)| given.then_some(k))
        .collect()
    }

    /// The form, resolved.
    pub fn kind(&self) -> ViscosityKind {
        self.kind.unwrap_or(ViscosityKind::Monaghan1988)
    }

    /// The switch, resolved.
    pub fn switch(&self) -> ViscositySwitchConfig {
        self.switch.unwrap_or(ViscositySwitchConfig::None)
    }

    /// `beta`, resolved to its form's default.
    pub fn beta(&self) -> f64 {
        self.beta.unwrap_or(match self.kind() {
            ViscosityKind::Monaghan1997 => 3.0,
            _ => 2.0,
        })
    }

    /// Every key that applies written out with its default, the others
    /// left out.
    pub fn resolved(&self) -> Self {
        let kind = self.kind();
        if kind == ViscosityKind::None {
            return Self {
                kind: Some(kind),
                ..Self::default()
            };
        }
        let switch = self.switch();
        let mut r = Self {
            kind: Some(kind),
            beta: Some(self.beta()),
            balsara: Some(self.balsara.unwrap_or(false)),
            switch: Some(switch),
            ..Self::default()
        };
        match switch.defaults() {
            None => r.alpha = Some(self.alpha.unwrap_or(1.0)),
            Some((min, max, decay)) => {
                r.alpha_min = Some(self.alpha_min.unwrap_or(min));
                r.alpha_max = Some(self.alpha_max.unwrap_or(max));
                r.decay = Some(self.decay.unwrap_or(decay));
            }
        }
        r
    }

    fn validate(&self) -> Result<(), ConfigError> {
        let kind = self.kind();
        let switch = self.switch();
        let allowed: &[&str] = match (kind, switch.defaults()) {
            (ViscosityKind::None, _) => &["kind"],
            (_, None) => &["kind", "alpha", "beta", "balsara", "switch"],
            (_, Some(_)) => &[
                "kind",
                "beta",
                "balsara",
                "switch",
                "alpha_min",
                "alpha_max",
                "decay",
            ],
        };
        if let Some(key) = self.given().into_iter().find(|k| !allowed.contains(k)) {
            let why = if kind == ViscosityKind::None {
                "is not used with scheme.viscosity.kind = \"none\"".to_owned()
            } else if switch.defaults().is_some() {
                format!(
                    "is not used with scheme.viscosity.switch = \"{}\" (alpha_i lies in \
                     [alpha_min, alpha_max]); its keys are {}",
                    switch.name(),
                    allowed.join(", ")
                )
            } else {
                format!(
                    "needs a time-dependent switch (scheme.viscosity.switch = \"morris_monaghan\" \
                     or \"cullen_dehnen\"); with a constant coefficient the keys are {}",
                    allowed.join(", ")
                )
            };
            return Err(invalid(&format!("scheme.viscosity.{key}"), "(given)", why));
        }
        let non_negative = |key: &str, v: Option<f64>| match v {
            Some(v) if !(v.is_finite() && v >= 0.0) => Err(invalid(
                &format!("scheme.viscosity.{key}"),
                v,
                "must be a finite number >= 0",
            )),
            _ => Ok(()),
        };
        non_negative("alpha", self.alpha)?;
        non_negative("beta", self.beta)?;
        non_negative("alpha_min", self.alpha_min)?;
        let r = self.resolved();
        if let (Some(min), Some(max)) = (r.alpha_min, r.alpha_max)
            && !(max.is_finite() && max > 0.0 && max >= min)
        {
            return Err(invalid(
                "scheme.viscosity.alpha_max",
                max,
                format!("must be a finite number > 0 and >= alpha_min = {min}"),
            ));
        }
        if let Some(decay) = self.decay
            && !(decay.is_finite() && decay > 0.0)
        {
            return Err(invalid(
                "scheme.viscosity.decay",
                decay,
                "must be a finite number > 0 (0.2 for morris_monaghan, 0.05 for cullen_dehnen)",
            ));
        }
        Ok(())
    }
}

/// The signal speed of artificial conduction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConductionSignalConfig {
    /// `sqrt(|P_i - P_j| / rho_ij)` (Price 2008).
    Pressure,
    /// `|v_ij . x_ij| / |x_ij|` (for flows with gravity).
    Velocity,
}

/// `[scheme.conduction]`: artificial conduction (Price 2008), on when the
/// table is given.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConductionConfig {
    /// `alpha_u` (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// The signal speed, `"pressure"` (default) or `"velocity"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub signal: Option<ConductionSignalConfig>,
}

impl ConductionConfig {
    /// Both keys written out with their defaults.
    pub fn resolved(&self) -> Self {
        Self {
            alpha: Some(self.alpha.unwrap_or(1.0)),
            signal: Some(self.signal.unwrap_or(ConductionSignalConfig::Pressure)),
        }
    }
}

/// The time integrators.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Kick-drift-kick leapfrog (default).
    Leapfrog,
    /// The lecture notes' procedure, steps 1-8.
    Notes,
}

/// `[time]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeConfig {
    /// End time, > 0.
    pub t_end: f64,
    /// Courant factor, in (0, 1].
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Factor of the acceleration criterion, > 0.
    #[serde(default = "default_acceleration")]
    pub acceleration: f64,
    /// Length in the CFL condition: `"smoothing_length"` (min(h_i, h_j)) or
    /// `"separation"` (|x_i - x_j|).
    #[serde(default = "default_cfl_length")]
    pub cfl_length: CflLengthConfig,
    /// The integrator; default: `"leapfrog"`, or `"notes"` for `gsph`, whose
    /// energy equation is built for that update.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrator: Option<Integrator>,
    /// The run stops with an error after this many steps.
    #[serde(default = "default_max_steps")]
    pub max_steps: u64,
}

/// The length in the CFL condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CflLengthConfig {
    /// `min(h_i, h_j)`.
    SmoothingLength,
    /// `|x_i - x_j|`.
    Separation,
}

fn default_cfl() -> f64 {
    0.3
}
fn default_acceleration() -> f64 {
    0.25
}
fn default_cfl_length() -> CflLengthConfig {
    CflLengthConfig::SmoothingLength
}
fn default_max_steps() -> u64 {
    10_000_000
}

/// `[neighbours]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NeighbourConfig {
    /// Relative Verlet skin (see `sph_neighbours::VerletLists`), >= 0.
    #[serde(default = "default_skin")]
    pub skin: f64,
    /// Sort the particles along a space-filling curve at each rebuild of
    /// the lists, so that neighbours are near in memory (results move by
    /// round-off; off by default: it breaks the exact symmetry of the
    /// summation order across a plane tube, see docs/neighbours.md).
    #[serde(default = "default_reorder")]
    pub reorder: bool,
    /// How the lists are searched: `"grid"` (cells of about a search
    /// radius, the default) or `"kdtree"` (kiddo's kd-tree). Both give the
    /// same lists entry for entry, so the choice changes no result, only the
    /// time.
    #[serde(default)]
    pub search: SearchConfig,
}

/// The neighbour search (`neighbours.search`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchConfig {
    /// `sph_neighbours::CellGridSearch`.
    #[default]
    Grid,
    /// `sph_neighbours::KdTreeSearch`.
    Kdtree,
}

fn default_skin() -> f64 {
    0.1
}

fn default_reorder() -> bool {
    false
}

impl Default for NeighbourConfig {
    fn default() -> Self {
        Self {
            skin: default_skin(),
            reorder: default_reorder(),
            search: SearchConfig::default(),
        }
    }
}

/// Snapshot formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Format {
    /// `snapshot_NNNN.h5` (Gadget/SWIFT layout).
    Hdf5,
    /// `snapshot_NNNN.csv`.
    Csv,
    /// `snapshot_NNNN.vtu` (ParaView, meshio).
    Vtu,
}

/// `[output]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// Output directory; default `out/<problem>` (or `--out`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dir: Option<String>,
    /// Snapshot interval in simulation time; default: only the start and `t_end`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub every: Option<f64>,
    /// Snapshot formats.
    #[serde(default = "default_formats")]
    pub formats: Vec<Format>,
    /// How often to write a checkpoint (besides the one at the end).
    #[serde(default)]
    pub checkpoint_every: CheckpointEvery,
}

/// `output.checkpoint_every`: `{ steps = N }` or `{ minutes = M }` (wall
/// clock); exactly one of the two.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointEvery {
    /// Every `N` steps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<u64>,
    /// Every `M` minutes of wall-clock time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub minutes: Option<f64>,
}

impl Default for CheckpointEvery {
    /// Every 10 minutes of wall-clock time.
    fn default() -> Self {
        Self {
            steps: None,
            minutes: Some(10.0),
        }
    }
}

fn default_formats() -> Vec<Format> {
    vec![Format::Hdf5, Format::Csv]
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            dir: None,
            every: None,
            formats: default_formats(),
            checkpoint_every: CheckpointEvery::default(),
        }
    }
}

/// The dotted key of the line holding byte `at` of a TOML document: `key`
/// under the last `[table]` header before it, or the header itself.
fn key_at(text: &str, at: usize) -> Option<String> {
    let at = at.min(text.len());
    let line_start = text[..at].rfind('\n').map_or(0, |k| k + 1);
    let line = text[line_start..].lines().next()?.trim();
    let header = |l: &str| {
        l.strip_prefix('[')
            .and_then(|l| l.split(']').next())
            .map(|h| h.trim().to_owned())
    };
    if line.starts_with('[') {
        return header(line);
    }
    let key = line.split('=').next()?.trim().trim_matches('"');
    if key.is_empty() || !line.contains('=') {
        return None;
    }
    let table = text[..line_start]
        .lines()
        .rev()
        .find_map(|l| header(l.trim()).filter(|_| l.trim().starts_with('[')));
    Some(match table {
        Some(t) => format!("{t}.{key}"),
        None => key.to_owned(),
    })
}

/// Parses and checks a configuration document.
pub fn parse_config(text: &str) -> Result<Config, ConfigError> {
    let config: Config = toml::from_str(text).map_err(|e| {
        let key = e.span().and_then(|span| key_at(text, span.start));
        ConfigError::Parse(match key {
            // Name the key: a line number means little after --set merged
            // the overrides into the document.
            Some(key) => format!("{key}: {}", e.message().trim_end()),
            None => e.to_string(),
        })
    })?;
    config.validate()?;
    let mut config = config;
    for key in Problem::keys(&config.problem.kind).expect("validated") {
        if let Some(value) = config.problem.keys.get_mut(key.name) {
            key.normalise(value);
        }
    }
    Ok(Config {
        given: text.parse().ok(),
        ..config
    })
}

/// Applies one `--set KEY=VALUE` to a parsed TOML document. `VALUE` is TOML
/// (`1e-3`, `"gsph"`, `[1, 2]`, `{ rho = 1 }`); a value that is not valid
/// TOML is taken as a string, so that `--set scheme.kind=gsph` works after the
/// shell has removed the quotes.
pub fn apply_override(document: &mut toml::Table, argument: &str) -> Result<(), ConfigError> {
    let fail = |reason: &str| ConfigError::Override {
        argument: argument.to_owned(),
        reason: reason.to_owned(),
    };
    let (key, value) = argument
        .split_once('=')
        .ok_or_else(|| fail("expected KEY=VALUE, e.g. time.t_end=0.25"))?;
    let key = key.trim();
    let path: Vec<&str> = key.split('.').collect();
    if path.iter().any(|p| p.is_empty()) {
        return Err(fail("the key has an empty part"));
    }
    let value = value.trim();
    let parsed = format!("v = {value}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_owned()));
    let mut table = document;
    for (depth, part) in path[..path.len() - 1].iter().enumerate() {
        let entry = table
            .entry((*part).to_owned())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        table = entry.as_table_mut().ok_or_else(|| {
            fail(&format!(
                "`{}` is a value, not a table",
                path[..=depth].join(".")
            ))
        })?;
    }
    table.insert(path[path.len() - 1].to_owned(), parsed);
    Ok(())
}

impl Config {
    /// The kernel.
    pub fn kernel(&self) -> KernelKind {
        self.scheme.kernel.parse().expect("validated")
    }

    /// The problem `[problem]` describes, with `eos.gamma` and
    /// `time.t_end` ([`sph_setups::Problem::from_parameters`]); an error
    /// names a key of the problem's with a value of the wrong type or range
    /// (a validated configuration has none).
    pub fn problem(&self) -> Result<Problem, SetupError> {
        let p = &self.problem;
        Problem::from_parameters(
            &p.kind,
            p.resolution,
            self.eos.gamma,
            self.time.t_end,
            p.lattice.as_deref(),
            &p.keys,
        )
    }

    /// The scheme.
    pub fn scheme_kind(&self) -> SchemeKind {
        self.scheme.kind.parse().expect("validated")
    }

    /// `eta`, resolved to the kernel's recommended value if not given.
    pub fn eta(&self) -> f64 {
        self.scheme
            .eta
            .unwrap_or_else(|| self.kernel().recommended_eta())
    }

    /// `[scheme.viscosity]` with every default written out, or `None` for a
    /// scheme that takes no dissipation.
    pub fn viscosity(&self) -> Option<ViscosityConfig> {
        self.scheme_kind()
            .uses_dissipation()
            .then(|| self.scheme.viscosity.unwrap_or_default().resolved())
    }

    /// `[scheme.conduction]` with its defaults, if given (and used).
    pub fn conduction(&self) -> Option<ConductionConfig> {
        self.scheme
            .conduction
            .filter(|_| self.scheme_kind().uses_dissipation())
            .map(|c| c.resolved())
    }

    /// `[scheme.gsph]` with its defaults (for `gsph`; the defaults for any
    /// other scheme, which does not read them).
    pub fn gsph(&self) -> GsphConfig {
        self.scheme.gsph.unwrap_or_default().resolved()
    }

    /// The integrator, resolved to the scheme's default.
    pub fn integrator(&self) -> Integrator {
        self.time
            .integrator
            .unwrap_or(if self.scheme_kind().needs_godunov_update() {
                Integrator::Notes
            } else {
                Integrator::Leapfrog
            })
    }

    /// The configuration with every default written out (what `config.toml`
    /// in the output directory holds).
    pub fn resolved(&self) -> Config {
        let mut c = self.clone();
        let p = &mut c.problem;
        for key in Problem::keys(&p.kind).unwrap_or_default() {
            if let Some(value) = key.default_value() {
                p.keys.entry(key.name).or_insert(value);
            }
        }
        c.scheme.eta = Some(self.eta());
        c.time.integrator = Some(self.integrator());
        c.scheme.viscosity = self.viscosity();
        c.scheme.conduction = self.conduction();
        c.scheme.gsph = (self.scheme_kind() == SchemeKind::Gsph).then(|| self.gsph());
        c
    }

    /// Checks every value; the error names the key and what is valid.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let finite_positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(key, v, "must be a finite number > 0"))
            }
        };
        let p = &self.problem;
        if !(1..=3).contains(&p.dimension) {
            return Err(invalid(
                "problem.dimension",
                p.dimension,
                "must be 1, 2 or 3",
            ));
        }
        finite_positive("problem.resolution", p.resolution)?;
        let Some(keys) = Problem::keys(&p.kind) else {
            return Err(problem_error(&p.kind, Problem::unknown(&p.kind)));
        };
        for given in p.keys.keys() {
            if !keys.iter().any(|k| k.name == given) {
                let mut valid = vec!["kind", "dimension", "resolution", "lattice"];
                valid.extend(keys.iter().map(|k| k.name));
                return Err(invalid(
                    &format!("problem.{given}"),
                    "(given)",
                    format!(
                        "is not a key of problem.kind = \"{}\"; its keys are {}",
                        p.kind,
                        valid.join(", ")
                    ),
                ));
            }
        }
        for key in keys.iter().filter(|k| k.required()) {
            if !p.keys.contains_key(key.name) {
                return Err(invalid(
                    &format!("problem.{}", key.name),
                    "(missing)",
                    format!("is required by problem.kind = \"{}\"", p.kind),
                ));
            }
        }
        // The problem reads its own keys and its lattice: their types and
        // ranges.
        if let Err(e) = self.problem() {
            return Err(problem_error(&p.kind, e));
        }
        if !(self.eos.gamma.is_finite() && self.eos.gamma > 1.0) {
            return Err(invalid(
                "eos.gamma",
                self.eos.gamma,
                "must be a finite number > 1 (5/3 for a monatomic gas)",
            ));
        }
        let s = &self.scheme;
        if let Err(e) = s.kind.parse::<SchemeKind>() {
            return Err(invalid("scheme.kind", format!("{:?}", s.kind), e));
        }
        let kernel = match s.kernel.parse::<KernelKind>() {
            Ok(k) => k,
            Err(e) => return Err(invalid("scheme.kernel", format!("{:?}", s.kernel), e)),
        };
        if let Some(eta) = s.eta {
            finite_positive("scheme.eta", eta)?;
            // Below this, no h satisfies h = eta (m/rho)^(1/D).
            let minimum = kernel.minimum_eta(self.problem.dimension);
            if !(eta > minimum) {
                return Err(invalid(
                    "scheme.eta",
                    eta,
                    format!(
                        "must exceed {minimum:.4} for {} in {}D",
                        kernel, self.problem.dimension
                    ),
                ));
            }
        }
        if let Some(n) = s.neighbours
            && n == 0
        {
            return Err(invalid("scheme.neighbours", n, "must be at least 1"));
        }
        if !(s.h_tolerance.is_finite() && s.h_tolerance > 0.0 && s.h_tolerance <= 1e-6) {
            return Err(invalid(
                "scheme.h_tolerance",
                s.h_tolerance,
                "must be in (0, 1e-6]",
            ));
        }
        let kind = self.scheme_kind();
        if !kind.uses_dissipation() {
            // An empty viscosity table (`--set scheme.viscosity={}`) is no
            // key; a conduction table, even empty, turns conduction on.
            let given = [
                (
                    "viscosity",
                    s.viscosity.and_then(|v| v.given().first().copied()),
                ),
                ("conduction", s.conduction.map(|_| "")),
            ];
            for (table, key) in given {
                if let Some(key) = key {
                    let key = if key.is_empty() {
                        String::new()
                    } else {
                        format!(".{key}")
                    };
                    return Err(invalid(
                        &format!("scheme.{table}{key}"),
                        "(given)",
                        format!(
                            "is not used by scheme.kind = \"{}\", whose dissipation comes from \
                             its Riemann solver; remove [scheme.{table}]{}",
                            s.kind,
                            if table == "viscosity" {
                                " (on the command line: --set scheme.viscosity={})"
                            } else {
                                ""
                            }
                        ),
                    ));
                }
            }
        }
        if kind != SchemeKind::Gsph && s.gsph.is_some_and(|g| g != GsphConfig::default()) {
            return Err(invalid(
                "scheme.gsph",
                "(given)",
                format!(
                    "holds options of scheme.kind = \"gsph\" only, not of \"{}\"; remove it \
                     (on the command line: --set scheme.gsph={{}})",
                    s.kind
                ),
            ));
        }
        if let Some(v) = &s.viscosity {
            v.validate()?;
        }
        if let Some(alpha) = s.conduction.and_then(|c| c.alpha)
            && !(alpha.is_finite() && alpha >= 0.0)
        {
            return Err(invalid(
                "scheme.conduction.alpha",
                alpha,
                "must be a finite number >= 0 (1 is standard)",
            ));
        }
        let t = &self.time;
        if self.scheme_kind().needs_godunov_update() && t.integrator == Some(Integrator::Leapfrog) {
            return Err(invalid(
                "time.integrator",
                "\"leapfrog\"",
                format!(
                    "{} conserves energy only with the update v += a dt, u += du dt: use \"notes\" (its default)",
                    s.kind
                ),
            ));
        }
        finite_positive("time.t_end", t.t_end)?;
        if !(t.cfl > 0.0 && t.cfl <= 1.0) {
            return Err(invalid(
                "time.cfl",
                t.cfl,
                "must be in (0, 1]; 0.3 is typical",
            ));
        }
        finite_positive("time.acceleration", t.acceleration)?;
        if t.max_steps == 0 {
            return Err(invalid("time.max_steps", t.max_steps, "must be at least 1"));
        }
        if !(self.neighbours.skin.is_finite()
            && self.neighbours.skin >= 0.0
            && self.neighbours.skin <= 1.0)
        {
            return Err(invalid(
                "neighbours.skin",
                self.neighbours.skin,
                "must be in [0, 1]; 0.1 is typical",
            ));
        }
        if let Some(every) = self.output.every {
            finite_positive("output.every", every)?;
        }
        let every = self.output.checkpoint_every;
        match (every.steps, every.minutes) {
            (Some(0), _) => {
                return Err(invalid(
                    "output.checkpoint_every.steps",
                    "0",
                    "must be a whole number of steps >= 1",
                ));
            }
            (Some(_), None) => {}
            (None, Some(m)) => finite_positive("output.checkpoint_every.minutes", m)?,
            _ => {
                return Err(invalid(
                    "output.checkpoint_every",
                    format!("{every:?}"),
                    "must give exactly one of steps = N or minutes = M, e.g. { steps = 500 }",
                ));
            }
        }
        if self.output.formats.is_empty() {
            return Err(invalid(
                "output.formats",
                "[]",
                "must name at least one format: \"hdf5\", \"csv\" or \"vtu\"",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::PRESETS;

    #[test]
    fn every_preset_parses_and_validates() {
        for p in PRESETS {
            let c = parse_config(p.toml).unwrap_or_else(|e| panic!("{}: {e}", p.name));
            // The resolved form round-trips through TOML.
            let text = toml::to_string(&c.resolved()).unwrap();
            assert_eq!(parse_config(&text).unwrap(), c.resolved());
        }
    }

    /// The message with which Sod with `sets` is refused.
    fn refused(sets: &[&str]) -> String {
        sod_with(sets).unwrap_err().to_string()
    }

    fn sod_with(sets: &[&str]) -> Result<Config, ConfigError> {
        let mut doc: toml::Table = crate::presets::preset("sod").unwrap().toml.parse().unwrap();
        for s in sets {
            apply_override(&mut doc, s)?;
        }
        parse_config(&toml::to_string(&doc).unwrap())
    }

    #[test]
    fn overrides_take_toml_values_and_bare_strings() {
        let c = sod_with(&[
            "time.t_end=0.25",
            "scheme.kind=gradh-sph",
            "problem.left.p=1000",
            "scheme.kernel=\"wendland-c4\"",
        ])
        .unwrap();
        assert_eq!(c.time.t_end, 0.25);
        assert_eq!(c.scheme.kind, "gradh-sph");
        let Ok(sph_setups::Problem::ShockTube(tube)) = c.problem() else {
            panic!("sod is a shock tube")
        };
        assert_eq!(tube.left.p, 1000.0);
        assert_eq!(c.kernel(), KernelKind::WendlandC4);
        assert_eq!(c.eta(), 1.8);
    }

    fn preset_with(name: &str, sets: &[&str]) -> Result<Config, ConfigError> {
        let mut doc: toml::Table = crate::presets::preset(name).unwrap().toml.parse().unwrap();
        for s in sets {
            apply_override(&mut doc, s)?;
        }
        parse_config(&toml::to_string(&doc).unwrap())
    }

    #[test]
    fn the_lattice_is_cubic_or_glass_and_each_kind_says_which_it_takes() {
        for name in ["sedov", "gresho", "contact", "kelvin_helmholtz", "uniform"] {
            for lattice in ["cubic", "glass"] {
                let c = preset_with(name, &[&format!("problem.lattice=\"{lattice}\"")])
                    .unwrap_or_else(|e| panic!("{name} {lattice}: {e}"));
                assert_eq!(c.problem.glass(), lattice == "glass");
            }
            let err = preset_with(name, &["problem.lattice=\"close-packed\""])
                .unwrap_err()
                .to_string();
            assert!(
                err.contains("problem.lattice") && err.contains("\"glass\""),
                "{name}: {err}"
            );
        }
        // The tube: its two lattices, or a glass of its default one.
        let glass = sod_with(&["problem.lattice=glass"]).unwrap();
        assert!(glass.problem.glass());
        let lattice = |c: Config| match c.problem() {
            Ok(sph_setups::Problem::ShockTube(tube)) => tube.lattice,
            other => panic!("sod is a shock tube: {other:?}"),
        };
        assert_eq!(lattice(glass), sph_setups::TubeLattice::ClosePacked);
        assert_eq!(
            lattice(sod_with(&["problem.lattice=cubic"]).unwrap()),
            sph_setups::TubeLattice::Cubic
        );
        assert!(refused(&["problem.lattice=hexagonal"]).contains("\"close-packed\", \"cubic\""));
        // No glass where there is no periodic box to relax it in.
        for name in ["noh", "hydrostatic_square"] {
            assert!(preset_with(name, &["problem.lattice=cubic"]).is_ok());
            let err = preset_with(name, &["problem.lattice=glass"])
                .unwrap_err()
                .to_string();
            assert!(
                err.contains("problem.lattice") && err.contains("no periodic glass"),
                "{name}: {err}"
            );
        }
    }

    #[test]
    fn each_problem_kind_takes_its_own_keys_only() {
        let err = refused(&["problem.energy=2"]);
        assert!(
            err.contains("problem.energy") && err.contains("shock_tube") && err.contains("left"),
            "{err}"
        );
        let err = preset_with("sedov", &["problem.left={ rho = 1, v = 0, p = 1 }"])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("problem.left") && err.contains("energy"),
            "{err}"
        );
        let err = preset_with("gresho", &["problem.density=2"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("problem.density"), "{err}");
        let err = preset_with("noh", &["problem.speed=-1"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("problem.speed"), "{err}");
        // A shock tube without its right state.
        let mut doc: toml::Table = crate::presets::preset("sod").unwrap().toml.parse().unwrap();
        doc["problem"].as_table_mut().unwrap().remove("right");
        let err = parse_config(&toml::to_string(&doc).unwrap())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("problem.right") && err.contains("required"),
            "{err}"
        );
        // The resolved configuration writes the kind's defaults out, and only
        // those.
        let mut noh = preset_with("noh", &[]).unwrap();
        noh.problem.keys.remove("speed");
        let resolved = noh.resolved();
        assert_eq!(
            resolved.problem.keys.get("speed"),
            Some(&toml::Value::Float(1.0))
        );
        assert_eq!(resolved.problem.keys.get("energy"), None);
    }

    #[test]
    fn a_problem_key_of_the_wrong_type_or_range_and_an_unknown_kind_are_named() {
        for (set, key, says) in [
            (
                "problem.energy=\"big\"",
                "problem.energy",
                "finite number > 0",
            ),
            ("problem.energy=0", "problem.energy", "finite number > 0"),
            ("problem.density=nan", "problem.density", "finite number"),
        ] {
            let err = preset_with("sedov", &[set]).unwrap_err().to_string();
            assert!(err.contains(key) && err.contains(says), "{set}: {err}");
        }
        let err = refused(&["problem.left.rho=-1"]);
        assert!(
            err.contains("problem.left.rho") && err.contains("> 0"),
            "{err}"
        );
        let err = refused(&["problem.left.q=1"]);
        assert!(
            err.contains("problem.left.q") && err.contains("rho, v and p"),
            "{err}"
        );
        let err = refused(&["problem.right=2"]);
        assert!(
            err.contains("problem.right") && err.contains("table"),
            "{err}"
        );
        let err = preset_with("uniform", &["problem.seed=-3"])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("problem.seed") && err.contains("whole number"),
            "{err}"
        );
        let err = preset_with("hydrostatic_square", &["problem.velocity=[1]"])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("problem.velocity") && err.contains("[vx, vy]"),
            "{err}"
        );
        let err = refused(&["problem.kind=vortex"]);
        assert!(
            err.contains("problem.kind") && err.contains("kelvin_helmholtz, uniform"),
            "{err}"
        );
    }

    #[test]
    fn a_whole_number_and_its_float_give_the_same_configuration() {
        let whole = preset_with("sedov", &["problem.energy=2", "problem.density=1"]).unwrap();
        let float = preset_with("sedov", &["problem.energy=2.0", "problem.density=1.0"]).unwrap();
        assert_eq!(whole, float);
        let seeded = preset_with("uniform", &["problem.seed=7"]).unwrap();
        assert_eq!(seeded.problem.keys["seed"], toml::Value::Integer(7));
    }

    #[test]
    fn every_preset_round_trips_through_its_resolved_configuration() {
        // What `config.toml` in a run's directory holds parses back to the
        // same run, with the problem's defaults written out.
        for preset in crate::presets::PRESETS {
            let config = parse_config(preset.toml).unwrap();
            let resolved = config.resolved();
            let text = toml::to_string(&resolved).unwrap();
            let back = parse_config(&text).unwrap();
            assert_eq!(back, resolved, "{}", preset.name);
            assert_eq!(
                back.problem().unwrap(),
                config.problem().unwrap(),
                "{}",
                preset.name
            );
            for key in sph_setups::Problem::keys(&config.problem.kind).unwrap() {
                assert_eq!(
                    resolved.problem.keys.contains_key(key.name),
                    key.default_value().is_some() || config.problem.keys.contains_key(key.name),
                    "{}: problem.{}",
                    preset.name,
                    key.name
                );
            }
        }
    }

    #[test]
    fn a_table_the_scheme_does_not_use_is_refused_by_name() {
        let err = refused(&["scheme.kind=gsph", "scheme.viscosity.alpha=2"]);
        assert!(
            err.contains("scheme.viscosity.alpha") && err.contains("Riemann"),
            "{err}"
        );
        let err = refused(&["scheme.kind=gsph", "scheme.conduction={}"]);
        assert!(err.contains("scheme.conduction"), "{err}");
        let err = refused(&["scheme.gsph.interface=shifted"]);
        assert!(
            err.contains("scheme.gsph") && err.contains("\"sph\""),
            "{err}"
        );
        // An empty viscosity table is no key; gsph's own table is taken.
        let c = sod_with(&[
            "scheme.kind=gsph",
            "scheme.viscosity={}",
            "scheme.gsph.riemann_solver=hllc",
        ])
        .unwrap();
        assert_eq!(c.viscosity(), None);
        assert_eq!(c.gsph().riemann_solver, Some(RiemannSolverConfig::Hllc));
        // The old place of the gsph keys is an unknown key.
        assert!(sod_with(&["scheme.kind=gsph", "scheme.reconstruction=muscl"]).is_err());
    }

    #[test]
    fn a_viscosity_switch_takes_its_own_keys_and_defaults() {
        let c = sod_with(&["scheme.viscosity.switch=cullen_dehnen"]).unwrap();
        let v = c.viscosity().unwrap();
        assert_eq!(
            (v.alpha_min, v.alpha_max, v.decay),
            (Some(0.0), Some(1.5), Some(0.05))
        );
        assert_eq!(v.alpha, None);
        let err = refused(&[
            "scheme.viscosity.switch=morris_monaghan",
            "scheme.viscosity.alpha=1",
        ]);
        assert!(
            err.contains("scheme.viscosity.alpha") && err.contains("alpha_max"),
            "{err}"
        );
        let err = refused(&["scheme.viscosity.alpha_min=0.1"]);
        assert!(
            err.contains("scheme.viscosity.alpha_min") && err.contains("switch"),
            "{err}"
        );
        let err = refused(&[
            "scheme.viscosity.switch=morris_monaghan",
            "scheme.viscosity.alpha_min=2",
            "scheme.viscosity.alpha_max=1",
        ]);
        assert!(err.contains("scheme.viscosity.alpha_max"), "{err}");
        let c = sod_with(&["scheme.conduction.signal=velocity"]).unwrap();
        assert_eq!(c.conduction().unwrap().alpha, Some(1.0));
        let err = refused(&["scheme.conduction.alpha=-1"]);
        assert!(err.contains("scheme.conduction.alpha"), "{err}");
    }

    #[test]
    fn errors_name_the_key_and_what_is_valid() {
        let cases: &[(&str, &str)] = &[
            ("eos.gamma=1.0", "eos.gamma"),
            ("problem.left.rho=0", "problem.left.rho"),
            ("problem.right.p=-1", "problem.right.p"),
            ("time.t_end=0", "time.t_end"),
            ("scheme.kind=gsph2", "sph-antisymmetric"),
            ("scheme.kernel=cubic", "wendland-c6"),
            ("problem.dimension=4", "problem.dimension"),
            ("time.cfl=2", "time.cfl"),
            ("scheme.bogus=1", "bogus"),
            ("time.t_end=\"soon\"", "t_end"),
        ];
        for (set, expected) in cases {
            let err = refused(&[set]);
            assert!(err.contains(expected), "--set {set}: {err}");
        }
        assert!(matches!(
            sod_with(&["no-equals-sign"]),
            Err(ConfigError::Override { .. })
        ));
        assert!(matches!(
            sod_with(&["eos.gamma.x=1"]),
            Err(ConfigError::Override { .. })
        ));
    }
}

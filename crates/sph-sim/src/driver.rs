//! From a configuration to a finished run: setup, time loop, output
//! schedule, diagnostics, and the comparison with the exact solution.

use crate::checkpoint::Checkpoint;
use crate::simulation::{Integrator, PhaseTimes, SimError, Simulation, SimulationParameters};
use sph_core::{EquationOfState, IdealGas, unit_ball_volume};
use sph_io::{
    CflLengthConfig, ConductionSignalConfig, Config, DiagnosticsRow, DiagnosticsWriter, Format,
    MetaValue, SearchConfig, SmoothingLengthMode, SnapshotInfo, ViscosityKind,
    ViscositySwitchConfig, flatten_parameters, parameter_record, write_atomically,
    write_csv_snapshot, write_hdf5_snapshot, write_vtu_snapshot,
};
use sph_kernels::{Kernel, KernelVisitor};
use sph_physics::conduction::{ConductionSignal, Price2008Conduction};
use sph_physics::riemann::RiemannSolverKind;
use sph_physics::scheme::{
    Reconstruction, RiemannInterface, SchemeParameters, VolumeInterpolation,
};
use sph_physics::timestep::{Limiter, TimeStepParameters};
use sph_physics::viscosity::{ArtificialViscosity, Monaghan1988Viscosity, Monaghan1997Viscosity};
use sph_physics::viscosity_switch::{
    CullenDehnen2010Switch, MorrisMonaghan1997Switch, ViscositySwitch,
};
use sph_physics::{
    CflLength, DensityParameters, Dissipation, ParticleGradients, Scheme, SchemeVisitor,
    SmoothingLength,
};
use sph_setups::Setup as _;
use sph_setups::glass::{Glass, GlassReport};
use sph_setups::{InitialConditions, L1Errors, Measure, Problem, SetupError, ShockTube, Solution};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Progress of a run, as the driver reports it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// Steps taken.
    pub step: u64,
    /// Simulation time reached.
    pub time: f64,
    /// The step just taken.
    pub dt: f64,
    /// The end time.
    pub t_end: f64,
    /// What limited the step.
    pub limiter: Limiter,
}

/// What a caller sees of a run while it goes.
pub trait Observer {
    /// The run is set up: `particles` particles in `dimension` D.
    fn started(&mut self, _particles: usize, _dimension: usize) {}
    /// A step was taken.
    fn step(&mut self, _report: &StepReport) {}
    /// A snapshot was written.
    fn snapshot(&mut self, _path: &Path, _time: f64) {}
    /// A checkpoint was written.
    fn checkpoint(&mut self, _path: &Path, _time: f64) {}
    /// The run continues from the checkpoint `path` (step, time).
    fn resumed(&mut self, _path: &Path, _step: u64, _time: f64) {}
    /// A region of the initial conditions was relaxed into a glass, or
    /// read from the glass cache (`problem.lattice = "glass"`).
    fn glass(&mut self, _report: &GlassReport) {}
}

impl Observer for () {}

/// What a finished run reports.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// The output directory.
    pub out_dir: PathBuf,
    /// Particles.
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock seconds of the time loop (setup included).
    pub wall_seconds: f64,
    /// The errors against the problem's exact solution at the end
    /// ([`Problem::measure`]).
    pub measures: Vec<Measure>,
    /// The L1 errors of a shock tube (the same as its `measures`).
    pub l1: Option<L1Errors>,
    /// Relative change of the total energy over the run.
    pub energy_change: f64,
    /// Change of the total momentum along x over the run, relative to the
    /// total of `m |v|` at the end.
    pub momentum_change: f64,
    /// The time spent in each part of the steps (of this process: a
    /// restarted run counts from the restart).
    pub phase_times: PhaseTimes,
    /// The problem's growth history ([`Problem::history`]) at every output
    /// time, as `growth.csv` holds it (with the rows before a restart):
    /// empty for problems without one.
    pub growth: Vec<GrowthRow>,
}

/// One row of `growth.csv`: the time and the named values.
#[derive(Clone, Debug, PartialEq)]
pub struct GrowthRow {
    /// The output time.
    pub time: f64,
    /// The values by column name (`mode`, `mode_reference`, ...).
    pub values: Vec<(String, f64)>,
}

impl GrowthRow {
    /// The value of column `name`.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.values.iter().find(|(n, _)| n == name).map(|&(_, v)| v)
    }
}

/// Why a run did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The configuration or initial conditions are unusable (exit status 2).
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// The first density or force pass refused the initial conditions
    /// (exit status 2).
    #[error("the initial conditions cannot be evolved: {0}")]
    Initial(SimError),
    /// The run failed on the way (exit status 1); the state at the failure
    /// was written to `snapshot`.
    #[error("{error}; the state at the failure is in {}", snapshot.display())]
    Failed {
        /// What went wrong.
        error: SimError,
        /// The final snapshot written.
        snapshot: PathBuf,
    },
    /// A throughput run ([`crate::throughput`]), which writes nothing,
    /// failed on the way (exit status 1).
    #[error("{0} (a throughput run: no state was written)")]
    Stopped(SimError),
    /// No usable checkpoint or configuration to restart from (exit status 2).
    #[error("cannot restart: {0}")]
    Restart(String),
    /// The run would not fit in the memory this machine has (exit status 2).
    #[error(
        "problem.resolution = {resolution} gives {particles} particles, which need about {} of \
         memory, more than the {} this machine has available; lower problem.resolution",
        bytes_text(*needed), bytes_text(*available)
    )]
    Memory {
        /// The resolution given.
        resolution: f64,
        /// The particles it gives.
        particles: usize,
        /// The estimated peak memory, bytes (the driver's `memory_estimate`).
        needed: f64,
        /// The memory available, bytes.
        available: f64,
    },
    /// The output directory names something that is not a directory
    /// (exit status 2).
    #[error("--out/output.dir {}: exists and is not a directory; name a directory", .0.display())]
    OutputNotDirectory(PathBuf),
    /// A file could not be written (exit status 1).
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

impl RunError {
    /// True for errors of the input (exit status 2), false for failures of the
    /// run (exit status 1).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            RunError::Setup(_)
                | RunError::Initial(_)
                | RunError::Restart(_)
                | RunError::Memory { .. }
                | RunError::OutputNotDirectory(_)
        )
    }
}

/// `1.5 GB`, `230 MB`.
fn bytes_text(bytes: f64) -> String {
    let (value, unit) = [(1e12, "TB"), (1e9, "GB"), (1e6, "MB"), (1e3, "kB")]
        .into_iter()
        .find(|&(scale, _)| bytes >= scale)
        .map_or((bytes, "B"), |(scale, unit)| (bytes / scale, unit));
    format!("{value:.3} {unit}")
}

/// The mean number of neighbours inside a particle's support in `D`
/// dimensions: `scheme.neighbours` where it is fixed, else
/// `V_D (zeta eta)^D` for the kernel's support `zeta` (the number of lattice
/// points in the support ball).
fn expected_neighbours<const D: usize>(config: &Config) -> f64 {
    match config.scheme.neighbours {
        Some(n) => n as f64,
        None => unit_ball_volume::<D>() * (config.kernel().support() * config.eta()).powi(D as i32),
    }
}

/// The peak memory of a run of `particles` particles, in bytes: a model of
/// the peak resident memory measured on this code (2026-12-25, 3D at 10^6
/// particles, `docs/performance.md`: `sph`, `gradh-sph` and `disph` 430-514
/// B per particle with the cubic spline at 77 list entries, `sph` 505 B
/// with the quintic at 150; `gsph`, with its gradient records in single
/// precision, 461-486 B and 569 B, measured with 60-byte records before
/// their fields' scales added 8 B), an upper bound on all of them by 17-49%.
/// It is 450 B of particle state and work arrays, plus 2 B per entry of the
/// neighbour lists (1.25 B stored, and what a rebuild's growing rows and the
/// allocator add), which hold the neighbours inside the support enlarged by
/// the Verlet skin; plus what the scheme keeps
/// ([`SchemeMemory`]) and, with the kd-tree search, the gather lists and
/// their transpose at a rebuild (2.5 B per entry: 611 MB against 455 MB
/// with the grid at 10^6); plus 20 MB for the program itself.
pub(crate) fn memory_estimate(config: &Config, particles: usize) -> f64 {
    let d = config.problem.dimension;
    let kind = config.scheme_kind();
    let (neighbours, scheme_per_particle) = match d {
        1 => (
            expected_neighbours::<1>(config),
            kind.visit::<1, _>(SchemeMemory),
        ),
        2 => (
            expected_neighbours::<2>(config),
            kind.visit::<2, _>(SchemeMemory),
        ),
        _ => (
            expected_neighbours::<3>(config),
            kind.visit::<3, _>(SchemeMemory),
        ),
    };
    let entries = neighbours * (1.0 + config.neighbours.skin).powi(d as i32);
    let search = match config.neighbours.search {
        SearchConfig::Grid => 0.0,
        SearchConfig::Kdtree => 2.5,
    };
    let per_particle = 450.0 + scheme_per_particle + (2.0 + search) * entries;
    20e6 + particles as f64 * per_particle
}

/// What a scheme adds to [`memory_estimate`], in bytes per particle: its
/// gradient records if its force pass reads them.
struct SchemeMemory;

impl<const D: usize> SchemeVisitor<D> for SchemeMemory {
    type Output = f64;

    fn visit<S: Scheme<D>>(self) -> f64 {
        if S::NEEDS_GRADIENTS {
            size_of::<ParticleGradients<D>>() as f64
        } else {
            0.0
        }
    }
}

/// The memory this machine has available for a new process, in bytes
/// (`MemAvailable` of `/proc/meminfo`), if it says.
fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_owned(),
        source,
    }
}

/// Runs the simulation `config` describes, writing `config.toml`,
/// snapshots, checkpoints and `diagnostics.csv` into `out_dir`.
pub fn run(
    config: &Config,
    out_dir: &Path,
    observer: &mut dyn Observer,
) -> Result<RunSummary, RunError> {
    dispatch(config, out_dir, observer, false)
}

/// Continues the run in `out_dir` from its newest checkpoint, with the
/// configuration in `out_dir/config.toml` (which the checkpoint must match),
/// to the end: the snapshots, diagnostics and final state are bit for bit
/// those of a run that never stopped.
pub fn restart(out_dir: &Path, observer: &mut dyn Observer) -> Result<RunSummary, RunError> {
    let path = out_dir.join("config.toml");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| RunError::Restart(format!("{}: {e}", path.display())))?;
    let config = sph_io::parse_config(&text)
        .map_err(|e| RunError::Restart(format!("{}: {e}", path.display())))?;
    dispatch(&config, out_dir, observer, true)
}

/// Checks everything about `config` that `run` checks before its first
/// pass, without making particles: the problem's states and exact solution
/// and the particle count (an absurd resolution is refused here, before any
/// memory is asked for). Returns the particle count.
pub fn check_input(config: &Config) -> Result<usize, RunError> {
    let problem = problem(config);
    let (eta, zeta) = (config.eta(), config.kernel().support());
    let count = match config.problem.dimension {
        1 => problem
            .solution(1)
            .and_then(|_| problem.particle_count::<1>(eta, zeta)),
        2 => problem
            .solution(2)
            .and_then(|_| problem.particle_count::<2>(eta, zeta)),
        3 => problem
            .solution(3)
            .and_then(|_| problem.particle_count::<3>(eta, zeta)),
        d => unreachable!("dimension {d} passed validation"),
    };
    let count = count?;
    // Refused before anything is allocated: a resolution that cannot fit
    // would otherwise end in the allocator's abort.
    let needed = memory_estimate(config, count);
    if let Some(available) = available_memory()
        && needed > available
    {
        return Err(RunError::Memory {
            resolution: config.problem.resolution,
            particles: count,
            needed,
            available,
        });
    }
    Ok(count)
}

fn dispatch(
    config: &Config,
    out_dir: &Path,
    observer: &mut dyn Observer,
    resume: bool,
) -> Result<RunSummary, RunError> {
    check_input(config)?;
    if out_dir.exists() && !out_dir.is_dir() {
        return Err(RunError::OutputNotDirectory(out_dir.to_owned()));
    }
    dispatch_job(
        config,
        RunJob {
            out_dir,
            observer,
            resume,
        },
    )
}

/// Work to do with a simulation once its dimension, kernel and scheme are
/// chosen: [`dispatch_job`] turns the configuration's names into the types
/// and calls [`Job::run`] with them.
pub(crate) trait Job {
    /// What the work gives.
    type Output;
    /// Does the work with kernel `K` and scheme `S` in `D` dimensions.
    fn run<const D: usize, K: Kernel, S: Scheme<D>>(
        self,
        kernel: K,
        scheme: S,
        config: &Config,
    ) -> Self::Output;
}

/// Calls `job` with the dimension, kernel and scheme `config` names (the
/// configuration is validated).
pub(crate) fn dispatch_job<J: Job>(config: &Config, job: J) -> J::Output {
    match config.problem.dimension {
        1 => dispatch_in::<1, J>(config, job),
        2 => dispatch_in::<2, J>(config, job),
        3 => dispatch_in::<3, J>(config, job),
        d => unreachable!("dimension {d} passed validation"),
    }
}

fn dispatch_in<const D: usize, J: Job>(config: &Config, job: J) -> J::Output {
    struct WithKernel<'a, J> {
        config: &'a Config,
        job: J,
    }
    impl<J: Job> WithKernel<'_, J> {
        fn visit_in<const D: usize, K: Kernel>(self, kernel: K) -> J::Output {
            struct WithScheme<'a, K, J> {
                kernel: K,
                config: &'a Config,
                job: J,
            }
            impl<K: Kernel, J: Job, const D: usize> SchemeVisitor<D> for WithScheme<'_, K, J> {
                type Output = J::Output;
                fn visit<S: Scheme<D>>(self) -> Self::Output {
                    let scheme = S::configured(&scheme_parameters::<K, D>(self.config));
                    self.job.run::<D, K, S>(self.kernel, scheme, self.config)
                }
            }
            self.config.scheme_kind().visit::<D, _>(WithScheme {
                kernel,
                config: self.config,
                job: self.job,
            })
        }
    }
    struct InDimension<'a, J, const D: usize>(WithKernel<'a, J>);
    impl<J: Job, const D: usize> KernelVisitor for InDimension<'_, J, D> {
        type Output = J::Output;
        fn visit<K: Kernel>(self, kernel: K) -> Self::Output {
            self.0.visit_in::<D, K>(kernel)
        }
    }
    config
        .kernel()
        .visit(InDimension::<J, D>(WithKernel { config, job }))
}

/// A run that writes the output contract's files.
struct RunJob<'a> {
    out_dir: &'a Path,
    observer: &'a mut dyn Observer,
    resume: bool,
}

impl Job for RunJob<'_> {
    type Output = Result<RunSummary, RunError>;
    fn run<const D: usize, K: Kernel, S: Scheme<D>>(
        self,
        kernel: K,
        scheme: S,
        config: &Config,
    ) -> Self::Output {
        run_with::<D, K, S>(
            kernel,
            scheme,
            config,
            self.out_dir,
            self.observer,
            self.resume,
        )
    }
}

/// The scheme parameters a configuration describes, for kernel `K` in `D`
/// dimensions.
///
/// This and [`simulation_parameters`] are the one place where the
/// configuration becomes physics types.
pub fn scheme_parameters<K: Kernel, const D: usize>(config: &Config) -> SchemeParameters {
    let gsph = config.gsph();
    SchemeParameters {
        gamma: config.eos.gamma,
        riemann_solver: match gsph.riemann_solver.expect("resolved") {
            sph_io::RiemannSolverConfig::Exact => RiemannSolverKind::Exact,
            sph_io::RiemannSolverConfig::Hllc => RiemannSolverKind::Hllc,
        },
        reconstruction: match gsph.reconstruction.expect("resolved") {
            sph_io::ReconstructionConfig::FirstOrder => Reconstruction::FirstOrder,
            sph_io::ReconstructionConfig::Muscl => Reconstruction::Muscl,
        },
        interpolation: match gsph.interpolation.expect("resolved") {
            sph_io::InterpolationConfig::Delta => VolumeInterpolation::Delta,
            sph_io::InterpolationConfig::Linear => VolumeInterpolation::Linear,
            sph_io::InterpolationConfig::Cubic => VolumeInterpolation::Cubic,
        },
        interface: match gsph.interface.expect("resolved") {
            sph_io::InterfaceConfig::Midpoint => RiemannInterface::Midpoint,
            sph_io::InterfaceConfig::Shifted => RiemannInterface::Shifted,
        },
        kernel_variance: K::default().variance::<D>(),
    }
}

/// The dissipation components a configuration describes (none for a scheme
/// that takes none).
pub fn dissipation(config: &Config) -> Dissipation {
    let Some(v) = config.viscosity() else {
        return Dissipation::NONE;
    };
    let switch = match (v.switch(), v.alpha_min, v.alpha_max, v.decay) {
        (ViscositySwitchConfig::MorrisMonaghan, Some(alpha_min), Some(alpha_max), Some(decay)) => {
            ViscositySwitch::MorrisMonaghan1997(MorrisMonaghan1997Switch {
                alpha_min,
                alpha_max,
                decay,
            })
        }
        (ViscositySwitchConfig::CullenDehnen, Some(alpha_min), Some(alpha_max), Some(decay)) => {
            ViscositySwitch::CullenDehnen2010(CullenDehnen2010Switch {
                alpha_min,
                alpha_max,
                decay,
                support: config.kernel().support(),
            })
        }
        _ => ViscositySwitch::Constant,
    };
    // With a switch the form's alpha is its value at full strength.
    let alpha = switch.alpha_max().or(v.alpha).unwrap_or(1.0);
    let (beta, balsara) = (v.beta(), v.balsara.unwrap_or(false));
    let viscosity = match v.kind() {
        ViscosityKind::None => ArtificialViscosity::None,
        ViscosityKind::Monaghan1988 => ArtificialViscosity::Monaghan1988(Monaghan1988Viscosity {
            alpha,
            beta,
            balsara,
        }),
        ViscosityKind::Monaghan1997 => ArtificialViscosity::Monaghan1997(Monaghan1997Viscosity {
            alpha,
            beta,
            balsara,
        }),
    };
    let conduction = config.conduction().map(|c| Price2008Conduction {
        alpha: c.alpha.expect("resolved"),
        signal: match c.signal.expect("resolved") {
            ConductionSignalConfig::Pressure => ConductionSignal::Pressure,
            ConductionSignalConfig::Velocity => ConductionSignal::Velocity,
        },
    });
    Dissipation {
        viscosity,
        switch: if viscosity == ArtificialViscosity::None {
            ViscositySwitch::Constant
        } else {
            switch
        },
        conduction,
    }
}

/// The physics parameters a configuration describes.
pub fn simulation_parameters<const D: usize>(config: &Config) -> SimulationParameters {
    let eta = config.eta();
    let smoothing_length = match config.scheme.smoothing_length {
        SmoothingLengthMode::Density => SmoothingLength::FromDensity { eta },
        SmoothingLengthMode::Neighbours => SmoothingLength::FixedNeighbours {
            count: expected_neighbours::<D>(config).round() as usize,
        },
    };
    SimulationParameters {
        eos: IdealGas::new(config.eos.gamma).expect("validated"),
        density: DensityParameters {
            smoothing_length,
            tolerance: config.scheme.h_tolerance,
            search_margin: 0.25,
            // The simulation turns them on where its dissipation reads them.
            velocity_gradients: false,
            gradient_correction: config.scheme.gradient_correction,
        },
        dissipation: dissipation(config),
        time_step: TimeStepParameters {
            cfl: config.time.cfl,
            acceleration: config.time.acceleration,
        },
        cfl_length: match config.time.cfl_length {
            CflLengthConfig::SmoothingLength => CflLength::SmoothingLength,
            CflLengthConfig::Separation => CflLength::Separation,
        },
        integrator: match config.integrator() {
            sph_io::Integrator::Leapfrog => Integrator::Leapfrog,
            sph_io::Integrator::Notes => Integrator::Notes,
        },
        skin: config.neighbours.skin,
        reorder: config.neighbours.reorder,
        search: match config.neighbours.search {
            sph_io::SearchConfig::Grid => sph_neighbours::Search::CellGrid,
            sph_io::SearchConfig::Kdtree => sph_neighbours::Search::KdTree,
        },
    }
}

/// Appends a row `time,<measures>` to `measures.csv` (the errors against
/// the exact solution at each snapshot after the first), with a header of
/// the measures' names when the file is new.
fn append_measures(path: &Path, time: f64, measures: &[Measure]) -> std::io::Result<()> {
    let row: Vec<(&str, f64)> = measures.iter().map(|m| (m.name, m.value)).collect();
    append_row(path, time, &row)
}

/// Appends a row `time,<values>` to the CSV file at `path`, with a header
/// of the names when the file is new.
fn append_row(path: &Path, time: f64, row: &[(&str, f64)]) -> std::io::Result<()> {
    let new = !path.exists();
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)?;
    let mut text = String::new();
    if new {
        let names: Vec<&str> = row.iter().map(|&(name, _)| name).collect();
        text.push_str(&format!("time,{}\n", names.join(",")));
    }
    let values: Vec<String> = row.iter().map(|(_, value)| format!("{value:e}")).collect();
    text.push_str(&format!("{time:e},{}\n", values.join(",")));
    file.write_all(text.as_bytes())
}

/// The rows of the `growth.csv` at `path` that a run writes
/// ([`Problem::history`]; none if the file does not exist).
pub fn read_growth(path: &Path) -> std::io::Result<Vec<GrowthRow>> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e),
    };
    let mut lines = text.lines();
    let names: Vec<&str> = lines.next().unwrap_or("").split(',').skip(1).collect();
    Ok(lines
        .filter_map(|line| {
            let mut fields = line.split(',').map(|f| f.parse::<f64>().ok());
            let time = fields.next()??;
            let values = names
                .iter()
                .zip(fields)
                .map(|(n, v)| ((*n).to_owned(), v.unwrap_or(f64::NAN)))
                .collect();
            Some(GrowthRow { time, values })
        })
        .collect())
}

/// Drops the rows of `measures.csv` (or `growth.csv`) later than `time` (a
/// restart writes them again).
fn truncate_measures(path: &Path, time: f64) -> std::io::Result<()> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(());
    };
    let kept: Vec<&str> = text
        .lines()
        .enumerate()
        .filter(|(k, line)| {
            *k == 0
                || line
                    .split(',')
                    .next()
                    .and_then(|t| t.parse::<f64>().ok())
                    .is_some_and(|t| t <= time)
        })
        .map(|(_, line)| line)
        .collect();
    write_atomically(path, |f| {
        for line in kept {
            writeln!(f, "{line}")?;
        }
        Ok(())
    })
}

/// The environment variable that names the glass cache's directory (an
/// empty value turns the cache off).
pub const GLASS_CACHE_VARIABLE: &str = "SPH_GLASS_CACHE";

/// Where relaxed glasses are kept: `$SPH_GLASS_CACHE` if set (no cache if
/// it is empty), else `$XDG_CACHE_HOME/sph/glass`, else
/// `$HOME/.cache/sph/glass`, else none.
pub fn glass_cache_dir() -> Option<PathBuf> {
    let variable = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty());
    if let Some(dir) = std::env::var_os(GLASS_CACHE_VARIABLE) {
        return (!dir.is_empty()).then(|| PathBuf::from(dir));
    }
    variable("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| variable("HOME").map(|home| PathBuf::from(home).join(".cache")))
        .map(|cache| cache.join("sph").join("glass"))
}

/// The initial conditions of `config`'s problem for `kernel`: on its
/// lattice, or relaxed into a glass (`problem.lattice = "glass"`, each
/// region reported to `observer`).
pub(crate) fn initial_conditions<const D: usize, K: Kernel>(
    config: &Config,
    eos: &impl EquationOfState,
    kernel: K,
    observer: &mut (impl Observer + ?Sized),
) -> Result<InitialConditions<D>, SetupError> {
    let problem = problem(config);
    if !config.problem.glass() {
        return problem.build::<D>(eos, config.eta(), K::SUPPORT);
    }
    let mut glass = Glass::new(kernel, config.eta(), glass_cache_dir());
    let ic = problem.build_with::<D>(eos, config.eta(), K::SUPPORT, &mut glass)?;
    for report in &glass.reports {
        observer.glass(report);
    }
    Ok(ic)
}

/// The problem a configuration describes ([`Config::problem`]).
pub fn problem(config: &Config) -> Problem {
    config
        .problem()
        .expect("a parsed configuration names a valid problem")
}

/// Everything an HDF5 snapshot of a run records besides the particles and
/// the time (see [`sph_io::write_hdf5_snapshot`]).
struct SnapshotTemplate(SnapshotInfo);

impl SnapshotTemplate {
    /// The record of a run: its box in SWIFT's frame, `/HydroScheme` and
    /// `/Parameters` (from the `resolved` configuration and the document as
    /// `given`, TOML text).
    fn new<const D: usize, K: Kernel>(
        config: &Config,
        resolved: &str,
        given: &str,
        domain: sph_core::Domain<D>,
    ) -> Self {
        let resolved: toml::Table = resolved.parse().expect("the resolved TOML parses");
        let given: Option<toml::Table> = given.parse().ok();
        let (lower, size) = (domain.lower(), domain.size());
        let (box_size, shift) = SnapshotInfo::frame(&lower.0, &size.0);
        let periodic = core::array::from_fn(|a| a >= D || domain.is_periodic(a));
        Self(SnapshotInfo {
            time: 0.0,
            run_name: config.problem.kind.clone(),
            box_size,
            shift,
            periodic,
            hydro_scheme: hydro_scheme_record::<D, K>(config, &resolved),
            parameters: parameter_record(&resolved, given.as_ref()),
        })
    }

    /// The record at time `t`.
    fn at(&self, t: f64) -> SnapshotInfo {
        SnapshotInfo {
            time: t,
            ..self.0.clone()
        }
    }
}

/// `/HydroScheme` of a snapshot: SWIFT's names for what SWIFT also records
/// (the scheme, the kernel and its neighbour number, `eta`, the `h`
/// tolerance, gamma, the CFL number, the viscosity's and conduction's
/// coefficients), the kernel's support in units of `h`, then every
/// `scheme.*` key of the resolved configuration as it stands there.
fn hydro_scheme_record<const D: usize, K: Kernel>(
    config: &Config,
    resolved: &toml::Table,
) -> Vec<(String, MetaValue)> {
    let eta = config.eta();
    let neighbours = expected_neighbours::<D>(config);
    let mut record = vec![
        (
            "Scheme".to_owned(),
            MetaValue::Text(config.scheme.kind.clone()),
        ),
        (
            "Kernel function".to_owned(),
            MetaValue::Text(config.scheme.kernel.clone()),
        ),
        (
            "Kernel support in units of h".to_owned(),
            MetaValue::Number(K::SUPPORT),
        ),
        ("Kernel eta".to_owned(), MetaValue::Number(eta)),
        (
            "Kernel target N_ngb".to_owned(),
            MetaValue::Number(neighbours),
        ),
        (
            "Smoothing length tolerance".to_owned(),
            MetaValue::Number(config.scheme.h_tolerance),
        ),
        (
            "Adiabatic index".to_owned(),
            MetaValue::Number(config.eos.gamma),
        ),
        (
            "CFL parameter".to_owned(),
            MetaValue::Number(config.time.cfl),
        ),
    ];
    let dissipation = dissipation(config);
    let coefficients = match dissipation.viscosity {
        ArtificialViscosity::None => None,
        ArtificialViscosity::Monaghan1988(v) => Some((v.alpha, v.beta)),
        ArtificialViscosity::Monaghan1997(v) => Some((v.alpha, v.beta)),
    };
    if let Some((alpha, beta)) = coefficients {
        record.push(("Viscosity alpha".to_owned(), MetaValue::Number(alpha)));
        record.push(("Viscosity beta".to_owned(), MetaValue::Number(beta)));
    }
    if let Some(c) = dissipation.conduction {
        record.push(("Conduction alpha".to_owned(), MetaValue::Number(c.alpha)));
    }
    for (key, value) in flatten_parameters(resolved) {
        if !key.starts_with("scheme.") {
            continue;
        }
        let value = match value {
            toml::Value::String(s) => MetaValue::Text(s),
            toml::Value::Float(v) => MetaValue::Number(v),
            toml::Value::Integer(v) => match i32::try_from(v) {
                Ok(v) => MetaValue::Integer(v),
                Err(_) => MetaValue::Number(v as f64),
            },
            toml::Value::Boolean(b) => MetaValue::Integer(i32::from(b)),
            other => MetaValue::Text(other.to_string()),
        };
        record.push((key, value));
    }
    record
}

fn run_with<const D: usize, K: Kernel, S: Scheme<D>>(
    kernel: K,
    scheme: S,
    config: &Config,
    out_dir: &Path,
    observer: &mut dyn Observer,
    resume: bool,
) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    let parameters = simulation_parameters::<D>(config);
    let problem = problem(config);
    let solution = problem.solution(D)?;

    std::fs::create_dir_all(out_dir).map_err(io_error(out_dir))?;
    let resolved = toml::to_string(&config.resolved()).expect("a configuration serialises");
    let t_end = config.time.t_end;
    let every = config.output.every;
    // A restart continues from the newest checkpoint, which also keeps the
    // document as the user gave it (for the snapshots' `/Parameters`).
    let checkpoint = if resume {
        let (path, c) =
            Checkpoint::<D>::newest(out_dir).map_err(|e| RunError::Restart(e.to_string()))?;
        Some((path, c))
    } else {
        None
    };
    let given = match &checkpoint {
        Some((_, c)) => c.given.clone(),
        None => config
            .given
            .as_ref()
            .map(|g| toml::to_string(g).expect("a TOML table serialises"))
            .unwrap_or_default(),
    };
    // The box from the layout alone: no particles are made.
    let domain = problem.domain::<D>(config.eta(), K::SUPPORT)?;
    let snapshot_info = SnapshotTemplate::new::<D, K>(config, &resolved, &given, domain);
    let write_snapshot = |sim: &Simulation<D, K, S>, index: usize, observer: &mut dyn Observer| {
        let mut last = None;
        for format in &config.output.formats {
            let extension = match format {
                Format::Hdf5 => "h5",
                Format::Csv => "csv",
                Format::Vtu => "vtu",
            };
            let path = out_dir.join(format!("snapshot_{index:04}.{extension}"));
            let written = match format {
                Format::Hdf5 => {
                    write_hdf5_snapshot(&path, &sim.particles, &snapshot_info.at(sim.time))
                }
                Format::Csv => write_csv_snapshot(&path, &sim.particles),
                Format::Vtu => write_vtu_snapshot(&path, &sim.particles, sim.time),
            };
            written.map_err(io_error(&path))?;
            observer.snapshot(&path, sim.time);
            last = Some(path);
        }
        Ok::<_, RunError>(last.expect("at least one format"))
    };
    let diagnostics_path = out_dir.join("diagnostics.csv");
    let measures_path = out_dir.join("measures.csv");
    let growth_path = out_dir.join("growth.csv");
    let append_growth = |sim: &Simulation<D, K, S>| match problem.history(&sim.particles, sim.time)
    {
        Some(row) => append_row(&growth_path, sim.time, &row).map_err(io_error(&growth_path)),
        None => Ok(()),
    };
    let (mut sim, first, mut diagnostics, mut snapshot_index, mut next_output) =
        if let Some((path, c)) = checkpoint {
            if c.config != resolved {
                return Err(RunError::Restart(format!(
                    "{} was written with another configuration than {}",
                    path.display(),
                    out_dir.join("config.toml").display()
                )));
            }
            let count = problem.particle_count::<D>(config.eta(), K::SUPPORT)?;
            if c.particles.len() != count || c.cfl_time.len() != c.particles.len() {
                return Err(RunError::Restart(format!(
                    "{} holds {} particles; the configuration gives {}",
                    path.display(),
                    c.particles.len(),
                    count
                )));
            }
            let mut sim = Simulation::resume(
                kernel,
                scheme,
                c.particles,
                domain,
                parameters,
                c.cfl_time,
                c.time,
                c.step,
            );
            sim.restore_lists(c.lists)
                .map_err(|e| RunError::Restart(format!("{}: {e}", path.display())))?;
            observer.resumed(&path, c.step, c.time);
            // Rows written after the checkpoint are written again.
            truncate_measures(&measures_path, c.time).map_err(io_error(&measures_path))?;
            truncate_measures(&growth_path, c.time).map_err(io_error(&growth_path))?;
            let diagnostics = DiagnosticsWriter::resume(&diagnostics_path, c.diagnostics);
            (
                sim,
                c.initial,
                diagnostics,
                c.snapshot_index as usize,
                c.next_output,
            )
        } else {
            let config_path = out_dir.join("config.toml");
            write_atomically(&config_path, |f| f.write_all(resolved.as_bytes()))
                .map_err(io_error(&config_path))?;
            let _ = std::fs::remove_file(&measures_path);
            let _ = std::fs::remove_file(&growth_path);
            let ic = initial_conditions(config, &parameters.eos, kernel, observer)?;
            let sim = Simulation::new(kernel, scheme, ic.particles, ic.domain, parameters)
                .map_err(RunError::Initial)?;
            let mut diagnostics = DiagnosticsWriter::new(&diagnostics_path);
            let first = DiagnosticsRow::of(0, 0.0, 0.0, &sim.particles);
            diagnostics.push(&first);
            write_snapshot(&sim, 0, observer)?;
            append_growth(&sim)?;
            (
                sim,
                first,
                diagnostics,
                1,
                every.map_or(t_end, |e| e.min(t_end)),
            )
        };
    observer.started(sim.particles.len(), D);
    let checkpoint_every = config.output.checkpoint_every;
    let mut last_checkpoint = Instant::now();
    let write_checkpoint = |sim: &Simulation<D, K, S>,
                            snapshot_index: usize,
                            next_output: f64,
                            diagnostics: &DiagnosticsWriter| {
        let checkpoint = Checkpoint {
            particles: sim.particles.clone(),
            cfl_time: sim.cfl_time().to_vec(),
            lists: sim.list_state(),
            time: sim.time,
            step: sim.step,
            snapshot_index: snapshot_index as u64,
            next_output,
            initial: first,
            diagnostics: diagnostics.text().to_owned(),
            config: resolved.clone(),
            given: given.clone(),
        };
        checkpoint.write(out_dir).map_err(io_error(out_dir))
    };

    let fail = |sim: &Simulation<D, K, S>,
                error: SimError,
                index: usize,
                diagnostics: &DiagnosticsWriter,
                observer: &mut dyn Observer| {
        let _ = diagnostics.flush();
        match write_snapshot(sim, index, observer) {
            Ok(snapshot) => RunError::Failed { error, snapshot },
            Err(e) => e,
        }
    };

    while sim.time < t_end {
        if sim.step >= config.time.max_steps {
            let error = SimError::TooManySteps {
                step: sim.step,
                time: sim.time,
            };
            return Err(fail(&sim, error, snapshot_index, &diagnostics, observer));
        }
        let allowed = sim.allowed_dt();
        let (mut dt, limiter) = (allowed.dt, allowed.limiter);
        if !(dt > 1e-14 * t_end) {
            let error = sim.collapsed(&allowed);
            return Err(fail(&sim, error, snapshot_index, &diagnostics, observer));
        }
        // Land exactly on the next output time (never overshoot it, never
        // leave a sliver of a step before it).
        let remaining = next_output - sim.time;
        let hits_output = dt >= remaining * (1.0 - 1e-9);
        if hits_output {
            dt = remaining;
        } else if dt > 0.5 * remaining {
            dt = 0.5 * remaining;
        }
        if let Err(error) = sim.advance(dt) {
            return Err(fail(&sim, error, snapshot_index, &diagnostics, observer));
        }
        if hits_output {
            sim.time = next_output;
        }
        diagnostics.push(&DiagnosticsRow::of(sim.step, sim.time, dt, &sim.particles));
        observer.step(&StepReport {
            step: sim.step,
            time: sim.time,
            dt,
            t_end,
            limiter,
        });
        if hits_output {
            write_snapshot(&sim, snapshot_index, observer)?;
            // (A measure that cannot be taken this early is left out.)
            if let Ok(measures) = problem.measure(&solution, &sim.particles, sim.time) {
                append_measures(&measures_path, sim.time, &measures)
                    .map_err(io_error(&measures_path))?;
            }
            append_growth(&sim)?;
            snapshot_index += 1;
            diagnostics.flush().map_err(io_error(&diagnostics_path))?;
            next_output = match every {
                Some(e) => (next_output + e).min(t_end),
                None => t_end,
            };
            // Output times are k * every: recompute to avoid accumulating round-off.
            if let Some(e) = every {
                let k = (sim.time / e).round() + 1.0;
                next_output = (k * e).min(t_end);
                if next_output <= sim.time {
                    next_output = t_end;
                }
            }
        }
        let due = match (checkpoint_every.steps, checkpoint_every.minutes) {
            (Some(n), _) => sim.step % n == 0,
            (None, Some(m)) => last_checkpoint.elapsed().as_secs_f64() >= 60.0 * m,
            (None, None) => false,
        };
        if due && sim.time < t_end {
            let path = write_checkpoint(&sim, snapshot_index, next_output, &diagnostics)?;
            observer.checkpoint(&path, sim.time);
            last_checkpoint = Instant::now();
        }
    }
    diagnostics.flush().map_err(io_error(&diagnostics_path))?;
    let path = write_checkpoint(&sim, snapshot_index, next_output, &diagnostics)?;
    observer.checkpoint(&path, sim.time);

    let last = DiagnosticsRow::of(sim.step, sim.time, 0.0, &sim.particles);
    let scale: f64 = sim
        .particles
        .mass
        .iter()
        .zip(&sim.particles.velocity)
        .map(|(m, v)| m * v.norm())
        .sum();
    let measures = problem.measure(&solution, &sim.particles, sim.time)?;
    let l1 = match &solution {
        Solution::ShockTube(riemann) => {
            Some(ShockTube::l1_errors(riemann, &sim.particles, sim.time))
        }
        _ => None,
    };
    Ok(RunSummary {
        out_dir: out_dir.to_owned(),
        measures,
        particles: sim.particles.len(),
        steps: sim.step,
        wall_seconds: started.elapsed().as_secs_f64(),
        l1,
        energy_change: (last.total_energy() - first.total_energy()) / first.total_energy(),
        momentum_change: (last.momentum[0] - first.momentum[0]) / scale.max(f64::MIN_POSITIVE),
        phase_times: sim.phase_times(),
        growth: read_growth(&growth_path).map_err(io_error(&growth_path))?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform_3d(overrides: &[&str]) -> Config {
        let mut document: toml::Table = sph_io::presets::preset("uniform")
            .unwrap()
            .toml
            .parse()
            .unwrap();
        for o in ["problem.dimension=3"].iter().chain(overrides) {
            sph_io::apply_override(&mut document, o).unwrap();
        }
        sph_io::parse_config(&toml::to_string(&document).unwrap()).unwrap()
    }

    /// The peaks measured at 10^6 particles in 3D (the harness, 2 threads,
    /// 2026-12-25, docs/performance.md), in bytes per particle: the model
    /// must not fall below any (a run it lets start must fit), nor exceed
    /// one by more than half (it would refuse runs that fit).
    #[test]
    fn the_memory_model_bounds_the_measured_peaks_from_above() {
        let cubic = ["scheme.kernel=\"cubic-spline\"", "scheme.eta=1.2"];
        let quintic = ["scheme.kernel=\"quintic-spline\"", "scheme.eta=1.0"];
        let cases: [(&str, &[&str], &str, f64); 7] = [
            ("sph", &cubic, "grid", 470.0),
            ("gradh-sph", &cubic, "grid", 481.0),
            ("disph", &cubic, "grid", 514.0),
            ("sph", &quintic, "grid", 505.0),
            ("gsph", &cubic, "grid", 461.0),
            ("gsph", &quintic, "grid", 569.0),
            ("sph", &cubic, "kdtree", 611.0),
        ];
        for (scheme, kernel, search, measured) in cases {
            let kind = format!("scheme.kind=\"{scheme}\"");
            let search = format!("neighbours.search=\"{search}\"");
            let mut overrides = vec![kind.as_str(), search.as_str()];
            overrides.extend_from_slice(kernel);
            let config = uniform_3d(&overrides);
            let model = (memory_estimate(&config, 1_000_000) - 20e6) / 1e6;
            assert!(
                model >= measured && model <= 1.5 * measured,
                "{overrides:?}: model {model:.0} B against {measured} B measured"
            );
        }
    }
}

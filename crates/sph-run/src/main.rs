//! `sph-run`: the command line of the SPH workspace. It parses arguments,
//! reads a configuration, hands it to `sph_sim::run` and shows progress; it
//! holds no physics.
//!
//! Exit status: 0 done; 2 bad input (arguments, configuration, initial
//! conditions); 1 a run that failed on the way (after writing its state).

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use sph_io::{Config, ConfigError, apply_override, parse_config, presets};
use sph_sim::{Observer, RunError, StepReport};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

// kiddo allocates per query; glibc malloc serialises that across threads.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(
    name = "sph-run",
    version,
    about = "Smoothed Particle Hydrodynamics: run the standard problems and your own"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The built-in problems, one line each.
    List,
    /// Print the full TOML of a built-in problem.
    Show {
        /// A name from `sph-run list`.
        problem: String,
    },
    /// Run a built-in problem or a configuration file, or continue a run
    /// from its newest checkpoint with --restart DIR.
    Run {
        /// A name from `sph-run list`, or a path to a .toml file (not with --restart).
        #[arg(required_unless_present = "restart", conflicts_with = "restart")]
        problem: Option<String>,
        /// Continue the run in DIR from its newest checkpoint (with DIR/config.toml).
        #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "set"])]
        restart: Option<PathBuf>,
        /// Output directory (default: output.dir, else out/<problem>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a configuration key with a TOML value, e.g.
        /// --set scheme.kind=gradh-sph --set time.t_end=0.25 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Number of threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar, only the summary.
        #[arg(long)]
        quiet: bool,
        /// Also plot the last snapshot (DIR/plot_NNNN.png, as `sph-run plot`).
        #[arg(long)]
        plot: bool,
    },
    /// Plot a run's snapshot to PNG: in 1D the profiles of rho, v, P and u
    /// along x, with the exact solution where the problem has one; in 2D a
    /// density map (in 3D the slice z = 0) above the density profile.
    /// Several run directories are overlaid as profiles, one colour each (at
    /// most four).
    Plot {
        /// Run output directories (the first one's problem gives the exact solution).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The snapshot index (default: the last).
        #[arg(long)]
        snapshot: Option<usize>,
        /// Legend labels, one per directory (default: what differs between
        /// the runs' configurations, e.g. `kind gsph`; runs of different
        /// problems are refused).
        #[arg(long = "label")]
        labels: Vec<String>,
        /// The PNG to write (default: FIRST_DIR/plot_NNNN.png).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// An error with its exit status.
struct Failure {
    status: u8,
    message: String,
}

impl From<ConfigError> for Failure {
    fn from(e: ConfigError) -> Self {
        Failure {
            status: 2,
            message: e.to_string(),
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let status = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(status);
        }
    };
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.status)
        }
    }
}

fn execute(command: Command) -> Result<(), Failure> {
    match command {
        Command::List => {
            let width = presets::PRESETS
                .iter()
                .map(|p| p.name.len())
                .max()
                .unwrap_or(0);
            for p in presets::PRESETS {
                println!("{:<width$} {}", p.name, p.description);
            }
            Ok(())
        }
        Command::Show { problem } => {
            let preset = presets::preset(&problem).ok_or_else(|| unknown_problem(&problem))?;
            print!("{}", preset.toml);
            Ok(())
        }
        Command::Run {
            problem,
            restart,
            out,
            set,
            threads,
            quiet,
            plot: with_plot,
        } => {
            set_threads(threads)?;
            let dir = match (problem, restart) {
                (_, Some(dir)) => resume(&dir, quiet)?,
                (Some(problem), None) => run(&problem, out, &set, quiet)?,
                (None, None) => unreachable!("clap requires PROBLEM or --restart"),
            };
            if with_plot {
                plot(&[dir], None, &[], None)?;
            }
            Ok(())
        }
        Command::Plot {
            dirs,
            snapshot,
            labels,
            out,
        } => plot(&dirs, snapshot, &labels, out),
    }
}

/// Plots snapshot `snapshot` of each run in `dirs` into one PNG.
fn plot(
    dirs: &[PathBuf],
    snapshot: Option<usize>,
    labels: &[String],
    out: Option<PathBuf>,
) -> Result<(), Failure> {
    let bad = |e: sph_plot::PlotError| Failure {
        status: match e {
            sph_plot::PlotError::Draw(_) => 1,
            _ => 2,
        },
        message: e.to_string(),
    };
    if dirs.len() > 4 || (!labels.is_empty() && labels.len() != dirs.len()) {
        return Err(Failure {
            status: 2,
            message: format!(
                "plot: give at most 4 directories ({} given) and either no --label or one per directory ({} given)",
                dirs.len(),
                labels.len()
            ),
        });
    }
    let mut runs = Vec::new();
    for dir in dirs {
        runs.push(sph_plot::RunSnapshot::load(dir, snapshot, "").map_err(bad)?);
    }
    let configs: Vec<(&Path, &Config)> = dirs
        .iter()
        .zip(&runs)
        .map(|(d, r)| (d.as_path(), &r.config))
        .collect();
    let mut defaults = sph_plot::overlay_labels(&configs).map_err(bad)?;
    if runs.len() == 1 {
        let c = &runs[0].config;
        defaults = vec![format!("{} ({})", c.scheme.kind, c.scheme.kernel)];
    }
    for (k, run) in runs.iter_mut().enumerate() {
        run.label = labels
            .get(k)
            .cloned()
            .unwrap_or_else(|| defaults[k].clone());
    }
    let out = out.unwrap_or_else(|| dirs[0].join(format!("plot_{:04}.png", runs[0].index)));
    if runs.len() == 1 && runs[0].config.problem.dimension >= 2 {
        sph_plot::plot_map(&runs[0], &out).map_err(bad)?;
    } else {
        sph_plot::plot_profiles(&runs, &out).map_err(bad)?;
    }
    println!("plot: wrote {}", out.display());
    // A Kelvin-Helmholtz run's M(t) against the reference, beside it.
    if runs
        .iter()
        .all(|r| r.config.problem.kind == "kelvin_helmholtz")
    {
        let stem = out
            .file_stem()
            .map_or_else(|| "plot".to_owned(), |s| s.to_string_lossy().into_owned());
        let growth = out.with_file_name(format!("{stem}_growth.png"));
        let curves: Vec<(String, PathBuf)> = runs
            .iter()
            .zip(dirs)
            .map(|(r, d)| (r.label.clone(), d.clone()))
            .collect();
        sph_plot::plot_mode_growth(
            "Kelvin-Helmholtz: the mode amplitude M(t)",
            &curves,
            &growth,
        )
        .map_err(bad)?;
        println!("plot: wrote {}", growth.display());
    }
    Ok(())
}

fn unknown_problem(name: &str) -> Failure {
    let names: Vec<&str> = presets::PRESETS.iter().map(|p| p.name).collect();
    Failure {
        status: 2,
        message: format!(
            "unknown problem \"{name}\": give a built-in problem ({}) or a path to a .toml file",
            names.join(", ")
        ),
    }
}

/// Reads the configuration named by `problem` (a preset or a file) with the
/// overrides applied, and the name for the default output directory.
fn load(problem: &str, set: &[String]) -> Result<(Config, String), Failure> {
    let (text, name) = if let Some(p) = presets::preset(problem) {
        (p.toml.to_owned(), p.name.to_owned())
    } else if problem.ends_with(".toml") || Path::new(problem).exists() {
        let text = std::fs::read_to_string(problem).map_err(|e| Failure {
            status: 2,
            message: format!("cannot read {problem}: {e}"),
        })?;
        let stem = Path::new(problem)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("run")
            .to_owned();
        (text, stem)
    } else {
        return Err(unknown_problem(problem));
    };
    let mut document: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ConfigError::Parse(e.to_string()))?;
    for s in set {
        apply_override(&mut document, s)?;
    }
    let merged = toml::to_string(&document).map_err(|e| ConfigError::Parse(e.to_string()))?;
    Ok((parse_config(&merged)?, name))
}

/// Sets the worker threads (default: all cores).
fn set_threads(threads: Option<usize>) -> Result<(), Failure> {
    if let Some(n) = threads {
        if n == 0 {
            return Err(Failure {
                status: 2,
                message: "--threads must be at least 1".to_owned(),
            });
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| Failure {
                status: 2,
                message: format!("--threads {n}: {e}"),
            })?;
    }
    Ok(())
}

fn run(
    problem: &str,
    out: Option<PathBuf>,
    set: &[String],
    quiet: bool,
) -> Result<PathBuf, Failure> {
    let (config, name) = load(problem, set)?;
    let out_dir = out
        .or_else(|| config.output.dir.as_ref().map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("out").join(&name));
    println!(
        "sph-run: {name}: {}D {}, scheme {}, kernel {}, resolution {}, t_end {}",
        config.problem.dimension,
        config.problem.kind.replace('_', " "),
        config.scheme.kind,
        config.scheme.kernel,
        config.problem.resolution,
        config.time.t_end
    );
    let mut progress = Progress::new(quiet);
    let result = sph_sim::run(&config, &out_dir, &mut progress);
    progress.finish();
    report(result)
}

/// Continues the run in `dir` from its newest checkpoint.
fn resume(dir: &Path, quiet: bool) -> Result<PathBuf, Failure> {
    println!("sph-run: continuing the run in {}", dir.display());
    let mut progress = Progress::new(quiet);
    let result = sph_sim::restart(dir, &mut progress);
    progress.finish();
    report(result)
}

/// Prints a run's summary, or turns its error into a failure.
fn report(result: Result<sph_sim::RunSummary, RunError>) -> Result<PathBuf, Failure> {
    match result {
        Ok(summary) => {
            println!(
                "done: {} particles, {} steps in {:.2} s; output in {}",
                summary.particles,
                summary.steps,
                summary.wall_seconds,
                summary.out_dir.display()
            );
            let t = summary.phase_times;
            if t.total > 0.0 {
                let share = |x: f64| 100.0 * x / t.total;
                println!(
                    "time in the steps: {:.2} s, {:.0}% neighbour lists, {:.0}% density, {:.0}% forces, {:.0}% the rest",
                    t.total,
                    share(t.neighbours),
                    share(t.density),
                    share(t.force),
                    share(t.other())
                );
            }
            println!(
                "conservation: total energy changed by {:+.3e} (relative), momentum by {:+.3e} (of sum m|v|)",
                summary.energy_change, summary.momentum_change
            );
            if let Some(l1) = summary.l1 {
                println!(
                    "\nL1 errors against the exact solution ({} particles with |x| <= 0.45):",
                    l1.count
                );
                println!("  {:<10} {:>12}", "quantity", "L1");
                println!("  {:<10} {:>12.4e}", "density", l1.rho);
                println!("  {:<10} {:>12.4e}", "velocity", l1.v);
                println!("  {:<10} {:>12.4e}", "pressure", l1.p);
                // The shock measures, if any (the L1 ones are above).
                for m in summary
                    .measures
                    .iter()
                    .filter(|m| !matches!(m.name, "rho" | "v" | "p"))
                {
                    println!("{}: {:.4e}", m.label, m.value);
                }
            } else if !summary.growth.is_empty() {
                print_growth(&summary.growth);
            } else if !summary.measures.is_empty() {
                println!(
                    "\nerrors against the exact solution (docs/user-guide.md says how each is measured):"
                );
                for m in &summary.measures {
                    println!("  {:<22} {:>12.4e}", m.label, m.value);
                }
            }
            Ok(summary.out_dir)
        }
        Err(e) => Err(Failure {
            status: if e.is_bad_input() { 2 } else { 1 },
            message: match &e {
                RunError::Failed { .. } => format!("the run failed: {e}"),
                _ => e.to_string(),
            },
        }),
    }
}

/// The progress bar: simulation time against `t_end`, with step, time step
/// and the estimated time left. Where stderr is not a terminal (a batch job
/// writing to a log file) the bar cannot draw, so the same news goes there
/// as plain lines: the start, each snapshot and checkpoint, and the step
/// every [`LOG_INTERVAL`].
struct Progress {
    bar: Option<ProgressBar>,
    /// The plain-line log and when it last printed a step.
    log: Option<Instant>,
}

const TICKS: u64 = 10_000;

/// How often the plain-line log reports the step.
const LOG_INTERVAL: Duration = Duration::from_secs(30);

impl Progress {
    fn new(quiet: bool) -> Self {
        let log = !quiet && !std::io::stderr().is_terminal();
        Self {
            bar: (!quiet && !log).then(ProgressBar::hidden),
            log: log.then(Instant::now),
        }
    }

    fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }

    /// A line in the plain-line log, if that is where progress goes.
    fn log(&self, line: impl FnOnce() -> String) {
        if self.log.is_some() {
            eprintln!("{}", line());
        }
    }
}

impl Observer for Progress {
    fn started(&mut self, particles: usize, dimension: usize) {
        self.log(|| format!("{particles} particles in {dimension}D"));
        if let Some(bar) = &mut self.bar {
            *bar = ProgressBar::new(TICKS);
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:30} {percent:>3}% | {msg} | {elapsed_precise} elapsed, ~{eta} left",
                )
                .expect("a valid template"),
            );
            bar.enable_steady_tick(Duration::from_millis(250));
            bar.println(format!("{particles} particles in {dimension}D"));
        }
    }

    fn step(&mut self, r: &StepReport) {
        if let Some(last) = &mut self.log
            && last.elapsed() >= LOG_INTERVAL
        {
            *last = Instant::now();
            eprintln!(
                "t = {:.4e} / {:.4e} ({:.1}%), step {}, dt = {:.3e} ({:?})",
                r.time,
                r.t_end,
                100.0 * r.time / r.t_end,
                r.step,
                r.dt,
                r.limiter
            );
        }
        if let Some(bar) = &self.bar {
            bar.set_position(((r.time / r.t_end) * TICKS as f64) as u64);
            bar.set_message(format!(
                "t = {:.4e} / {:.4e}, step {}, dt = {:.3e} ({:?})",
                r.time, r.t_end, r.step, r.dt, r.limiter
            ));
        }
    }

    fn snapshot(&mut self, path: &Path, time: f64) {
        self.log(|| format!("t = {time:.4e}: wrote {}", path.display()));
        if let Some(bar) = &self.bar {
            bar.println(format!("t = {time:.4e}: wrote {}", path.display()));
        }
    }

    fn checkpoint(&mut self, path: &Path, time: f64) {
        self.log(|| format!("t = {time:.4e}: checkpoint {}", path.display()));
        if let Some(bar) = &self.bar {
            bar.println(format!("t = {time:.4e}: checkpoint {}", path.display()));
        }
    }

    fn glass(&mut self, r: &sph_sim::GlassReport) {
        let cache = r
            .cache
            .as_ref()
            .map_or("no cache".to_owned(), |f| f.display().to_string());
        if r.cached {
            println!(
                "glass {}: {} particles read from {cache} (relaxed in {} steps, density scatter {:.2e})",
                r.name, r.particles, r.steps, r.scatter.1
            );
        } else {
            println!(
                "glass {}: {} particles relaxed in {} steps, density scatter {:.2e} -> {:.2e} ({cache})",
                r.name, r.particles, r.steps, r.scatter.0, r.scatter.1
            );
        }
    }

    fn resumed(&mut self, path: &Path, step: u64, time: f64) {
        println!(
            "resumed from {} (step {step}, t = {time:e})",
            path.display()
        );
    }
}

/// The growth of the mode against the reference solution at the times the
/// Kelvin-Helmholtz comparison is quoted at (t = 1 and the reference's end,
/// 1.5), where the run reached them (`growth.csv` has every output time).
fn print_growth(rows: &[sph_sim::GrowthRow]) {
    println!(
        "\nmode amplitude M against the reference (McNally, Lyra & Passy 2012; growth.csv has every output):"
    );
    println!(
        "  {:>6} {:>12} {:>12} {:>16}",
        "t", "M", "M_ref", "|M/M_ref - 1|"
    );
    for t in [1.0, 1.5] {
        let Some(row) = rows.iter().find(|r| (r.time - t).abs() < 1e-9) else {
            continue;
        };
        let (Some(m), Some(reference)) = (row.get("mode"), row.get("mode_reference")) else {
            continue;
        };
        println!(
            "  {:>6} {:>12.4e} {:>12.4e} {:>16.4e}",
            t,
            m,
            reference,
            (m / reference - 1.0).abs()
        );
    }
}

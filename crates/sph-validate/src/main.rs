//! `sph-validate [--quick | --full] [--record]`: every scheme against the
//! exact solutions of the shock-tube problems, at three resolutions and with
//! two kernels; L1 errors, convergence orders and wall times; a failure when
//! an error crosses its recorded threshold; and a Markdown report with plots.
//!
//! - `--quick` (default; part of `cargo xtask test-suite`): resolutions 100,
//!   200, 400; the report goes to `target/validation/quick/`.
//! - `--full`: resolutions 200, 400, 800 and the Sod tube in 3D; the report
//!   goes to `docs/validation/` (committed).
//! - `--record`: writes the measured errors times the margin (1.15) into
//!   `docs/validation/thresholds.toml` for every case run, instead of
//!   checking them.
//!
//! Run it through `cargo xtask validate`, which builds it in release mode.

use mimalloc::MiMalloc;
use sph_io::{Config, apply_override, parse_config, presets};
use sph_plot::{RunSnapshot, Series, plot_convergence, plot_profiles};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[global_allocator]
static GLOBAL: MiMalloc = MiMalloc;

/// The margin between a recorded threshold and the value it was measured
/// at. The runs are deterministic, so it only absorbs round-off-level
/// changes (summation order, tolerances), not a loss of accuracy.
const MARGIN: f64 = 1.15;

/// A shock tube: Sod (1978), and Toro's (2009, table 4.1) tests 1 to 5;
/// test 3 is the lecture notes' blast wave.
struct Problem {
    name: &'static str,
    title: &'static str,
    left: [f64; 3],
    right: [f64; 3],
    t_end: f64,
}

const PROBLEMS: &[Problem] = &[
    Problem {
        name: "sod",
        title: "Sod",
        left: [1.0, 0.0, 1.0],
        right: [0.125, 0.0, 0.1],
        t_end: 0.2,
    },
    Problem {
        name: "toro1",
        title: "Toro test 1 (modified Sod)",
        left: [1.0, 0.75, 1.0],
        right: [0.125, 0.0, 0.1],
        t_end: 0.2,
    },
    Problem {
        name: "toro2",
        title: "Toro test 2 (123 problem, near vacuum)",
        left: [1.0, -2.0, 0.4],
        right: [1.0, 2.0, 0.4],
        t_end: 0.15,
    },
    Problem {
        name: "blast",
        title: "Blast wave (Toro test 3)",
        left: [1.0, 0.0, 1000.0],
        right: [1.0, 0.0, 0.01],
        t_end: 0.012,
    },
    Problem {
        name: "toro4",
        title: "Toro test 4",
        left: [1.0, 0.0, 0.01],
        right: [1.0, 0.0, 100.0],
        t_end: 0.035,
    },
    Problem {
        name: "toro5",
        title: "Toro test 5 (colliding shocks)",
        left: [5.99924, 19.5975, 460.894],
        right: [5.99242, -6.19633, 46.0950],
        t_end: 0.035,
    },
];

const SCHEMES: &[&str] = &["sph", "sph-antisymmetric", "gradh-sph", "gsph"];
const KERNELS: &[&str] = &["quintic-spline", "cubic-spline"];

/// One run of the suite.
#[derive(Clone, Debug)]
struct Case {
    problem: &'static str,
    dimension: usize,
    scheme: &'static str,
    kernel: &'static str,
    resolution: u32,
}

impl Case {
    fn key(&self) -> String {
        format!(
            "{}/{}D/{}/{}/{}",
            self.problem, self.dimension, self.scheme, self.kernel, self.resolution
        )
    }

    fn config(&self) -> Result<Config, String> {
        let problem = PROBLEMS.iter().find(|p| p.name == self.problem).unwrap();
        let mut doc: toml::Table = presets::preset("sod").unwrap().toml.parse().unwrap();
        let state = |s: [f64; 3]| format!("{{ rho = {:e}, v = {:e}, p = {:e} }}", s[0], s[1], s[2]);
        for set in [
            format!("problem.left={}", state(problem.left)),
            format!("problem.right={}", state(problem.right)),
            format!("problem.dimension={}", self.dimension),
            format!("problem.resolution={}", self.resolution),
            format!("time.t_end={:e}", problem.t_end),
            format!("output.every={:e}", problem.t_end),
            "output.formats=[\"csv\"]".to_owned(),
            format!("scheme.kind=\"{}\"", self.scheme),
            format!("scheme.kernel=\"{}\"", self.kernel),
        ] {
            apply_override(&mut doc, &set).map_err(|e| e.to_string())?;
        }
        parse_config(&toml::to_string(&doc).unwrap()).map_err(|e| e.to_string())
    }
}

/// What a case measured.
#[derive(Clone, Debug)]
struct Outcome {
    case: Case,
    rho: f64,
    v: f64,
    p: f64,
    wall: f64,
    dir: PathBuf,
    /// Why the run stopped before `t_end`, if it did (then the L1 errors are
    /// NaN).
    failed: Option<String>,
}

/// `[cases."KEY"] rho = ..., v = ..., p = ...` in the thresholds file, or
/// `fails = true` for a case known to break down (recorded, so that it is
/// reported and a change of it noticed).
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Limits {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rho: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    v: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    p: Option<f64>,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    fails: bool,
}

#[derive(Debug, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Thresholds {
    /// How the limits were set.
    margin: f64,
    cases: BTreeMap<String, Limits>,
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn cases(full: bool) -> Vec<Case> {
    let resolutions: &[u32] = if full {
        &[200, 400, 800]
    } else {
        &[100, 200, 400]
    };
    let mut all = Vec::new();
    for problem in PROBLEMS {
        for &scheme in SCHEMES {
            for &kernel in KERNELS {
                for &resolution in resolutions {
                    all.push(Case {
                        problem: problem.name,
                        dimension: 1,
                        scheme,
                        kernel,
                        resolution,
                    });
                }
            }
        }
    }
    if full {
        // Sod as a 3D tube, every scheme, the cubic spline (fewer neighbours).
        for &scheme in SCHEMES {
            for resolution in [25, 50] {
                all.push(Case {
                    problem: "sod",
                    dimension: 3,
                    scheme,
                    kernel: "cubic-spline",
                    resolution,
                });
            }
        }
    }
    all
}

/// `(L1_coarse / L1_fine)` as an order for a doubling of resolution.
fn order(coarse: f64, fine: f64) -> f64 {
    (coarse / fine).log2()
}

/// Rounds `x` up to three significant digits.
fn round_up(x: f64) -> f64 {
    let scale = 10f64.powf(x.abs().log10().floor() - 2.0);
    (x / scale).ceil() * scale
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let full = args.iter().any(|a| a == "--full");
    let record = args.iter().any(|a| a == "--record");
    if let Some(bad) = args
        .iter()
        .find(|a| !["--full", "--quick", "--record"].contains(&a.as_str()))
    {
        eprintln!(
            "sph-validate: unknown argument {bad:?}; valid: --quick (default), --full, --record"
        );
        return ExitCode::from(2);
    }
    let size = if full { "full" } else { "quick" };
    let work = root().join("target").join("validation").join(size);
    let report_dir = if full {
        root().join("docs/validation")
    } else {
        work.clone()
    };
    let thresholds_path = root().join("docs/validation/thresholds.toml");
    let mut thresholds: Thresholds = match std::fs::read_to_string(&thresholds_path) {
        Ok(text) => match toml::from_str(&text) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("sph-validate: {}: {e}", thresholds_path.display());
                return ExitCode::from(2);
            }
        },
        Err(_) if record => Thresholds::default(),
        Err(e) => {
            eprintln!(
                "sph-validate: {}: {e} (record it with --record)",
                thresholds_path.display()
            );
            return ExitCode::from(2);
        }
    };

    let all = cases(full);
    let started = std::time::Instant::now();
    let mut outcomes = Vec::new();
    for (k, case) in all.iter().enumerate() {
        let config = match case.config() {
            Ok(c) => c,
            Err(e) => {
                eprintln!("sph-validate: {}: {e}", case.key());
                return ExitCode::from(2);
            }
        };
        let dir = work.join("runs").join(case.key().replace('/', "_"));
        let _ = std::fs::remove_dir_all(&dir);
        match sph_sim::run(&config, &dir, &mut ()) {
            Ok(summary) => {
                let l1 = summary.l1.expect("shock tubes have an exact solution");
                println!(
                    "[{:>3}/{}] {:<45} L1 rho {:.3e} v {:.3e} P {:.3e}  {:.2} s",
                    k + 1,
                    all.len(),
                    case.key(),
                    l1.rho,
                    l1.v,
                    l1.p,
                    summary.wall_seconds
                );
                outcomes.push(Outcome {
                    case: case.clone(),
                    rho: l1.rho,
                    v: l1.v,
                    p: l1.p,
                    wall: summary.wall_seconds,
                    dir,
                    failed: None,
                });
            }
            Err(e) if !e.is_bad_input() => {
                let message = e.to_string();
                let reason = message.split("; the state").next().unwrap_or(&message);
                println!(
                    "[{:>3}/{}] {:<45} broke down: {reason}",
                    k + 1,
                    all.len(),
                    case.key()
                );
                outcomes.push(Outcome {
                    case: case.clone(),
                    rho: f64::NAN,
                    v: f64::NAN,
                    p: f64::NAN,
                    wall: 0.0,
                    dir,
                    failed: Some(reason.to_owned()),
                });
            }
            Err(e) => {
                eprintln!("sph-validate: {}: {e}", case.key());
                return ExitCode::from(2);
            }
        }
    }

    let mut failures = Vec::new();
    if record {
        thresholds.margin = MARGIN;
        for o in &outcomes {
            let limits = match o.failed {
                Some(_) => Limits {
                    rho: None,
                    v: None,
                    p: None,
                    fails: true,
                },
                None => Limits {
                    rho: Some(round_up(o.rho * MARGIN)),
                    v: Some(round_up(o.v * MARGIN)),
                    p: Some(round_up(o.p * MARGIN)),
                    fails: false,
                },
            };
            thresholds.cases.insert(o.case.key(), limits);
        }
        let text = format!(
            "# L1 thresholds of the validation suite (sph-validate), one table per case\n\
             # \"problem/dimension/scheme/kernel/resolution\": the measured L1 errors times\n\
             # the margin, rounded up to three digits. Regenerate with\n\
             # `cargo xtask validate --quick --record` (and --full --record) after a change\n\
             # of the physics, and say why in the commit.\n{}",
            toml::to_string(&thresholds).expect("thresholds serialise")
        );
        let _ = std::fs::create_dir_all(thresholds_path.parent().expect("docs/validation"));
        if let Err(e) = sph_io::write_atomically(&thresholds_path, |f| {
            std::io::Write::write_all(f, text.as_bytes())
        }) {
            eprintln!("sph-validate: {}: {e}", thresholds_path.display());
            return ExitCode::FAILURE;
        }
        println!(
            "recorded {} thresholds in {}",
            outcomes.len(),
            thresholds_path.display()
        );
    } else {
        for o in &outcomes {
            let key = o.case.key();
            let Some(limit) = thresholds.cases.get(&key) else {
                failures.push(format!("{key}: no threshold recorded (run with --record)"));
                continue;
            };
            match (&o.failed, limit.fails) {
                (Some(reason), false) => {
                    failures.push(format!("{key}: the run failed: {reason}"));
                    continue;
                }
                (None, true) => {
                    failures.push(format!(
                        "{key}: recorded as failing but now runs (L1 rho {:.4e}): record it",
                        o.rho
                    ));
                    continue;
                }
                (Some(_), true) => continue,
                (None, false) => {}
            }
            for (name, value, max) in [
                ("rho", o.rho, limit.rho),
                ("v", o.v, limit.v),
                ("P", o.p, limit.p),
            ] {
                let max = max.unwrap_or(f64::NAN);
                if !(value <= max) {
                    failures.push(format!(
                        "{key}: L1({name}) = {value:.4e} exceeds its threshold {max:.4e} by {:.1}%",
                        100.0 * (value / max - 1.0)
                    ));
                }
            }
        }
    }

    if let Err(e) = report(
        &outcomes,
        &report_dir,
        size,
        started.elapsed().as_secs_f64(),
        &failures,
    ) {
        eprintln!("sph-validate: writing the report: {e}");
        return ExitCode::FAILURE;
    }
    println!(
        "report: {} ({} cases in {:.0} s)",
        report_dir.join("report.md").display(),
        outcomes.len(),
        started.elapsed().as_secs_f64()
    );
    if failures.is_empty() {
        println!(
            "validation: all {} cases within their thresholds",
            outcomes.len()
        );
        ExitCode::SUCCESS
    } else {
        for f in &failures {
            eprintln!("FAIL {f}");
        }
        eprintln!("validation: {} of the checks failed", failures.len());
        ExitCode::FAILURE
    }
}

/// Writes `report.md` with one table per problem and the plots.
fn report(
    outcomes: &[Outcome],
    dir: &Path,
    size: &str,
    seconds: f64,
    failures: &[String],
) -> Result<(), String> {
    let figures = dir.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| e.to_string())?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Validation report ({size})\n\nWritten by `cargo xtask validate --{size}` \
         ({} cases, {seconds:.0} s). Every scheme on Sod's shock tube and Toro's (2009, table 4.1) \
         five tests, in 1D with the quintic and the cubic spline at three resolutions \
         (particles per unit length of the left state), against the exact solution: L1 errors \
         over `|x| <= 0.45` (DESIGN.md), the order of convergence of L1(rho) from the \
         resolution before, and the wall time of the run. Thresholds: \
         `docs/validation/thresholds.toml` (measured values times {MARGIN}).\n",
        outcomes.len()
    );
    if failures.is_empty() {
        let _ = writeln!(md, "All cases are within their thresholds.\n");
    } else {
        let _ = writeln!(md, "**Failures:**\n");
        for f in failures {
            let _ = writeln!(md, "- {f}");
        }
        md.push('\n');
    }
    let mut problems: Vec<(&str, usize)> = Vec::new();
    for o in outcomes {
        let id = (o.case.problem, o.case.dimension);
        if !problems.contains(&id) {
            problems.push(id);
        }
    }
    for (name, dimension) in problems {
        let problem = PROBLEMS.iter().find(|p| p.name == name).unwrap();
        let rows: Vec<&Outcome> = outcomes
            .iter()
            .filter(|o| o.case.problem == name && o.case.dimension == dimension)
            .collect();
        let _ = writeln!(
            md,
            "## {} ({dimension}D)\n\nLeft (rho, v, P) = ({}, {}, {}), right = ({}, {}, {}), t = {}.\n",
            problem.title,
            problem.left[0],
            problem.left[1],
            problem.left[2],
            problem.right[0],
            problem.right[1],
            problem.right[2],
            problem.t_end
        );
        let _ = writeln!(
            md,
            "| scheme | kernel | resolution | L1(rho) | L1(v) | L1(P) | order(rho) | wall s |\n\
             | --- | --- | --- | --- | --- | --- | --- | --- |"
        );
        let mut series: Vec<Series> = Vec::new();
        for o in &rows {
            let previous = rows.iter().rfind(|q| {
                q.case.scheme == o.case.scheme
                    && q.case.kernel == o.case.kernel
                    && q.case.resolution * 2 == o.case.resolution
            });
            if let Some(reason) = &o.failed {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | failed: {reason} | | | | |",
                    o.case.scheme, o.case.kernel, o.case.resolution
                );
                continue;
            }
            let ord = previous
                .filter(|q| q.failed.is_none())
                .map_or(String::new(), |q| format!("{:.2}", order(q.rho, o.rho)));
            let _ = writeln!(
                md,
                "| {} | {} | {} | {:.3e} | {:.3e} | {:.3e} | {ord} | {:.2} |",
                o.case.scheme, o.case.kernel, o.case.resolution, o.rho, o.v, o.p, o.wall
            );
            let label = format!("{} ({})", o.case.scheme, o.case.kernel);
            match series.iter_mut().find(|s| s.label == label) {
                Some(s) => s.points.push((f64::from(o.case.resolution), o.rho)),
                None => series.push(Series {
                    label,
                    points: vec![(f64::from(o.case.resolution), o.rho)],
                }),
            }
        }
        let stem = format!("{name}_{dimension}d");
        let convergence = figures.join(format!("{stem}_convergence.png"));
        plot_convergence(
            &format!("{}: L1(rho) against resolution", problem.title),
            &series,
            &convergence,
        )
        .map_err(|e| e.to_string())?;
        // Profiles of every scheme at the finest resolution, quintic spline
        // (the cubic in 3D).
        let finest = rows.iter().map(|o| o.case.resolution).max().unwrap();
        let kernel = if dimension == 1 {
            "quintic-spline"
        } else {
            "cubic-spline"
        };
        let runs: Vec<RunSnapshot> = rows
            .iter()
            .filter(|o| {
                o.case.resolution == finest && o.case.kernel == kernel && o.failed.is_none()
            })
            .map(|o| RunSnapshot::load(&o.dir, None, o.case.scheme))
            .collect::<Result<_, _>>()
            .map_err(|e| e.to_string())?;
        let profiles = figures.join(format!("{stem}_profiles.png"));
        if !runs.is_empty() {
            plot_profiles(&runs, &profiles).map_err(|e| e.to_string())?;
        }
        let _ = writeln!(
            md,
            "\n![{0}: profiles at resolution {finest}](figures/{stem}_profiles.png)\n\n\
             ![{0}: convergence](figures/{stem}_convergence.png)\n",
            problem.title
        );
    }
    sph_io::write_atomically(&dir.join("report.md"), |f| {
        std::io::Write::write_all(f, md.as_bytes())
    })
    .map_err(|e| e.to_string())
}

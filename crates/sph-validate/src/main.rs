//! `sph-validate [--quick | --full] [--record]`: every scheme against the
//! exact solutions of the shock tubes (1D, two kernels, three resolutions;
//! Sod and the blast also in 2D and 3D, with their ratio to 1D), the
//! Sedov-Taylor blast (2D, 3D), the Gresho-Chan vortex and Noh's
//! implosion (2D); errors, convergence orders and wall times; a failure
//! when an error crosses its recorded threshold; and a Markdown report with
//! plots.
//!
//! - `--quick` (default; part of `cargo xtask test-suite`): tube
//!   resolutions 100, 200, 400 (2D: 100, 200; 3D: 25, 50) and two resolutions
//!   of the others; the report goes to `target/validation/quick/`.
//! - `--full`: tube resolutions 200, 400, 800 (2D: 100, 200, 400; 3D: 25,
//!   50, 100; the 3D blast 25, 50), three of the others; the report goes to `docs/validation/`
//!   (committed).
//! - `--record`: writes the measured errors times the margin (1.03) into
//!   `docs/validation/thresholds.toml` for every case run, instead of
//!   checking them.
//! - `--new`: runs only the cases that have no threshold yet, and the 1D
//!   counterparts of new 2D and 3D tubes, for their ratio (with
//!   `--record`, to record them without running the rest again).
//!
//! Run it through `cargo xtask validate`, which builds it in release mode.

use mimalloc::MiMalloc;
use sph_core::{Particles, Vector};
use sph_io::{Config, apply_override, parse_config, presets};
use sph_plot::{
    RunSnapshot, Series, plot_convergence, plot_lines, plot_mode_growth, plot_profiles,
};
use sph_setups::{Measure, Sedov, ShockAnisotropy};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[global_allocator]
static GLOBAL: MiMalloc = MiMalloc;

/// The margin between a recorded threshold and the value it was measured
/// at. The runs are deterministic (the same bits for any thread count), so
/// it only absorbs round-off-level changes (summation order, tolerances):
/// 3%, so that a loss of accuracy of a few percent fails
/// (docs/validation/rules.md).
const MARGIN: f64 = 1.03;

/// The least order of convergence of a shock tube's L1(rho) between the two
/// finest resolutions of a series: a conservative scheme converges to the
/// weak solution (Lax & Wendroff 1960), and with discontinuities of width
/// O(h) its L1 error falls as h^1; 0.8 allows for the approach to that
/// order. Series below it are recorded with their own order (less a
/// round-off margin, [`ORDER_SLACK`]), so that they cannot fall further
/// unnoticed, and listed in the report (docs/validation/rules.md).
const MIN_ORDER: f64 = 0.8;

/// What a recorded order below [`MIN_ORDER`] may lose: round-off.
const ORDER_SLACK: f64 = 0.01;

/// The smallest threshold of a shock front's spread across a tube, in
/// pre-shock spacings. A front that stays plane has a spread of round-off
/// (1e-15 to 1e-11), and a threshold there would fail on a change of
/// summation order; 1e-3 is still a thousandth of the goal of one spacing.
const SPREAD_FLOOR: f64 = 1e-3;

/// The smallest threshold of the fraction of the hydrostatic square's
/// particles outside it: the criterion (99% inside at t = 8). A
/// scheme that keeps every particle inside measures 0, and a threshold of
/// 0 would fail on the first particle that a change of summation order
/// moves across the edge.
const OUTSIDE_FLOOR: f64 = 1e-2;

/// What a problem of the suite is.
enum Setup {
    /// A shock tube from the `sod` preset with these states (rho, v, P).
    Tube { left: [f64; 3], right: [f64; 3] },
    /// A built-in problem's preset, as it is.
    Preset(&'static str),
}

/// A problem of the suite: shock tubes (Sod 1978, and Toro's 2009, table
/// 4.1, tests 1 to 5; test 3 is the lecture notes' blast wave), the
/// Sedov-Taylor blast, the Gresho-Chan vortex and Noh's implosion.
struct Problem {
    name: &'static str,
    title: &'static str,
    setup: Setup,
    t_end: f64,
    /// The measure whose convergence is tabulated and plotted.
    primary: &'static str,
    /// Whether theory gives an order for `primary` ([`MIN_ORDER`]).
    ordered: bool,
}

const fn tube(
    name: &'static str,
    title: &'static str,
    left: [f64; 3],
    right: [f64; 3],
    t_end: f64,
) -> Problem {
    Problem {
        name,
        title,
        setup: Setup::Tube { left, right },
        t_end,
        primary: "rho",
        ordered: true,
    }
}

const PROBLEMS: &[Problem] = &[
    tube("sod", "Sod", [1.0, 0.0, 1.0], [0.125, 0.0, 0.1], 0.2),
    tube(
        "toro1",
        "Toro test 1 (modified Sod)",
        [1.0, 0.75, 1.0],
        [0.125, 0.0, 0.1],
        0.2,
    ),
    tube(
        "toro2",
        "Toro test 2 (123 problem, near vacuum)",
        [1.0, -2.0, 0.4],
        [1.0, 2.0, 0.4],
        0.15,
    ),
    tube(
        "blast",
        "Blast wave (Toro test 3)",
        [1.0, 0.0, 1000.0],
        [1.0, 0.0, 0.01],
        0.012,
    ),
    tube(
        "toro4",
        "Toro test 4",
        [1.0, 0.0, 0.01],
        [1.0, 0.0, 100.0],
        0.035,
    ),
    tube(
        "toro5",
        "Toro test 5 (colliding shocks)",
        [5.99924, 19.5975, 460.894],
        [5.99242, -6.19633, 46.0950],
        0.035,
    ),
    Problem {
        name: "sedov",
        title: "Sedov-Taylor blast",
        setup: Setup::Preset("sedov"),
        t_end: 0.1,
        primary: "rho",
        ordered: false,
    },
    Problem {
        name: "gresho",
        title: "Gresho-Chan vortex",
        setup: Setup::Preset("gresho"),
        t_end: 1.0,
        primary: "vphi",
        ordered: false,
    },
    Problem {
        name: "noh",
        title: "Noh implosion",
        setup: Setup::Preset("noh"),
        t_end: 0.6,
        primary: "rho",
        ordered: false,
    },
    Problem {
        name: "contact",
        title: "Contact discontinuity in pressure equilibrium",
        setup: Setup::Preset("contact"),
        t_end: 1.0,
        primary: "p_max",
        ordered: false,
    },
    Problem {
        name: "hydrostatic_square",
        title: "Hydrostatic square (Saitoh & Makino 2013)",
        setup: Setup::Preset("hydrostatic_square"),
        t_end: 8.0,
        primary: "outside",
        ordered: false,
    },
    Problem {
        name: "kelvin_helmholtz",
        title: "Kelvin-Helmholtz instability (McNally, Lyra & Passy 2012)",
        setup: Setup::Preset("kelvin_helmholtz"),
        t_end: 1.5,
        primary: "mode",
        ordered: false,
    },
];

/// What the Kelvin-Helmholtz cases start from before their scheme's and
/// variant's settings: the signal-velocity viscosity with a constant
/// coefficient and no kernel-gradient correction (the preset, the best of
/// them, has Balsara's switch and the correction), so that `sph` is
/// constant alpha and each variant adds its components alone.
const KH_BASE: &[&str] = &[
    "scheme.viscosity={kind=\"monaghan1997\"}",
    "scheme.gradient_correction=false",
];

/// The times of the Kelvin-Helmholtz cases' outputs, for their `M(t)`.
const KH_OUTPUT_EVERY: f64 = 0.1;

const SCHEMES: &[&str] = &["sph", "sph-antisymmetric", "gradh-sph", "gsph", "disph"];

/// The schemes run with dissipation components other than their defaults:
/// the name in the suite, the scheme, and the `--set`s that add the
/// components (Morris & Monaghan's and Cullen & Dehnen's time-dependent
/// viscosity, Price's conduction). The switches and their reference,
/// `sph+const` (alpha = 1 everywhere), run without the Balsara switch (the
/// Gresho preset turns it on): the comparison is of the coefficients alone.
const VARIANTS: &[(&str, &str, &[&str])] = &[
    ("sph+const", "sph", &["scheme.viscosity.balsara=false"]),
    (
        "sph+mm",
        "sph",
        &[
            "scheme.viscosity.switch=\"morris_monaghan\"",
            "scheme.viscosity.balsara=false",
        ],
    ),
    (
        "sph+cd",
        "sph",
        &[
            "scheme.viscosity.switch=\"cullen_dehnen\"",
            "scheme.viscosity.balsara=false",
        ],
    ),
    ("sph+cond", "sph", &["scheme.conduction={}"]),
    // The Balsara switch alone (Kelvin-Helmholtz, where the base has it off).
    ("sph+balsara", "sph", &["scheme.viscosity.balsara=true"]),
    (
        "sph+balsara+gc",
        "sph",
        &[
            "scheme.viscosity.balsara=true",
            "scheme.gradient_correction=true",
        ],
    ),
    (
        "sph+cd+cond",
        "sph",
        &[
            "scheme.viscosity.switch=\"cullen_dehnen\"",
            "scheme.viscosity.balsara=false",
            "scheme.conduction={}",
        ],
    ),
    (
        "gradh-sph+cd",
        "gradh-sph",
        &[
            "scheme.viscosity.switch=\"cullen_dehnen\"",
            "scheme.viscosity.balsara=false",
        ],
    ),
    (
        "gradh-sph+cd+cond",
        "gradh-sph",
        &[
            "scheme.viscosity.switch=\"cullen_dehnen\"",
            "scheme.viscosity.balsara=false",
            "scheme.conduction={}",
        ],
    ),
    // The kernel-gradient correction (issue 15) on the planar tubes.
    ("sph+gc", "sph", &["scheme.gradient_correction=true"]),
    ("gsph+gc", "gsph", &["scheme.gradient_correction=true"]),
];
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

    fn problem(&self) -> &'static Problem {
        PROBLEMS
            .iter()
            .find(|p| p.name == self.problem)
            .expect("cases are made from PROBLEMS")
    }

    /// The end time: the problem's, but a 3D Sedov blast stops at 0.05, when
    /// its shock is where the 2D one's is at 0.1 (r = 0.35).
    fn t_end(&self) -> f64 {
        match (self.problem, self.dimension) {
            ("sedov", 3) => 0.05,
            _ => self.problem().t_end,
        }
    }

    fn config(&self) -> Result<Config, String> {
        let problem = self.problem();
        let state = |s: [f64; 3]| format!("{{ rho = {:e}, v = {:e}, p = {:e} }}", s[0], s[1], s[2]);
        let (preset, mut sets) = match &problem.setup {
            Setup::Tube { left, right } => (
                "sod",
                vec![
                    format!("problem.left={}", state(*left)),
                    format!("problem.right={}", state(*right)),
                ],
            ),
            Setup::Preset("kelvin_helmholtz") => (
                "kelvin_helmholtz",
                KH_BASE.iter().map(|s| (*s).to_owned()).collect(),
            ),
            Setup::Preset(name) => (*name, Vec::new()),
        };
        let t_end = self.t_end();
        if !matches!(problem.setup, Setup::Tube { .. }) {
            // About five times the steps that sph takes: a collapsing time
            // step is a breakdown, reported as such, not an hour of
            // computing.
            // (The hydrostatic square runs to t = 8: ten times longer.)
            let steps = if problem.name == "hydrostatic_square" {
                20000
            } else {
                2000
            };
            sets.push(format!("time.max_steps={}", steps * self.resolution / 32));
        }
        let (kind, components) = VARIANTS
            .iter()
            .find(|(name, ..)| *name == self.scheme)
            .map_or((self.scheme, &[][..]), |(_, kind, sets)| (*kind, *sets));
        sets.extend([
            format!("problem.dimension={}", self.dimension),
            format!("problem.resolution={}", self.resolution),
            format!("time.t_end={t_end:e}"),
            format!(
                "output.every={:e}",
                if problem.name == "kelvin_helmholtz" {
                    KH_OUTPUT_EVERY
                } else {
                    t_end
                }
            ),
            "output.formats=[\"csv\"]".to_owned(),
            format!("scheme.kind=\"{kind}\""),
            format!("scheme.kernel=\"{}\"", self.kernel),
        ]);
        if kind == "gsph" {
            // Its dissipation is its Riemann solver's (the Gresho preset
            // has a viscosity table).
            sets.push("scheme.viscosity={}".to_owned());
        }
        sets.extend(components.iter().map(|s| (*s).to_owned()));
        preset_config(preset, &sets)
    }
}

/// The configuration of the preset `name` with the overrides `sets`
/// (`KEY=VALUE`, as `sph-run run --set` takes them).
fn preset_config(name: &str, sets: &[String]) -> Result<Config, String> {
    let mut doc: toml::Table = presets::preset(name)
        .ok_or_else(|| format!("no preset {name}"))?
        .toml
        .parse()
        .map_err(|e| format!("{e}"))?;
    for set in sets {
        apply_override(&mut doc, set).map_err(|e| e.to_string())?;
    }
    parse_config(&toml::to_string(&doc).expect("a table serialises")).map_err(|e| e.to_string())
}

/// What a case measured.
#[derive(Clone, Debug)]
struct Outcome {
    case: Case,
    /// The problem's measures (`name`, `label`, value); empty when the run
    /// failed.
    measures: Vec<Measure>,
    wall: f64,
    dir: PathBuf,
    /// Why the run stopped before `t_end`, if it did.
    failed: Option<String>,
}

impl Outcome {
    fn value(&self, name: &str) -> Option<f64> {
        value_of(&self.measures, name)
    }
}

/// The value of the measure `name` among `measures`.
fn value_of(measures: &[Measure], name: &str) -> Option<f64> {
    measures.iter().find(|m| m.name == name).map(|m| m.value)
}

/// `[cases."KEY"] rho = ..., v = ..., p = ...` (one bound per measure of
/// the problem) in the thresholds file, or `fails = true` for a case known
/// to break down (recorded, so that it is reported and a change of it
/// noticed).
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
struct Limits {
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    fails: bool,
    /// On the finest case of a series with an order ([`MIN_ORDER`]): the
    /// least order of the primary measure from the next coarser case.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    order: Option<f64>,
    #[serde(flatten)]
    bounds: BTreeMap<String, f64>,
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
    let tube_resolutions: &[u32] = if full {
        &[200, 400, 800]
    } else {
        &[100, 200, 400]
    };
    let mut all: Vec<Case> = Vec::new();
    let mut add = |problem, dimension, kernel, schemes: &[&'static str], resolutions: &[u32]| {
        for &scheme in schemes {
            for &resolution in resolutions {
                let case = Case {
                    problem,
                    dimension,
                    scheme,
                    kernel,
                    resolution,
                };
                if !all.iter().any(|c| c.key() == case.key()) {
                    all.push(case);
                }
            }
        }
    };
    for problem in PROBLEMS
        .iter()
        .filter(|p| matches!(p.setup, Setup::Tube { .. }))
    {
        for &kernel in KERNELS {
            add(problem.name, 1, kernel, SCHEMES, tube_resolutions);
        }
    }
    // The multi-dimensional problems with the quintic spline in 2D and the
    // cubic spline (fewer neighbours) in 3D. The anti-symmetric scheme's
    // time step collapses on the blasts (a step limit stops it), so it runs
    // only at the two coarsest resolutions of the full size.
    let schemes: &[&str] = &["sph", "gradh-sph", "gsph"];
    let (sedov_2d, sedov_3d, gresho, noh): (&[u32], &[u32], &[u32], &[u32]) = if full {
        (&[32, 64, 128], &[16, 32], &[32, 64, 128], &[20, 40, 80])
    } else {
        (&[32, 64], &[16], &[32, 64], &[20, 40])
    };
    for (problem, dimension, kernel, resolutions) in [
        ("sedov", 2, "quintic-spline", sedov_2d),
        ("sedov", 3, "cubic-spline", sedov_3d),
        ("gresho", 2, "quintic-spline", gresho),
        ("noh", 2, "quintic-spline", noh),
    ] {
        add(problem, dimension, kernel, schemes, resolutions);
        if full {
            let coarsest = &resolutions[..resolutions.len().min(2)];
            add(problem, dimension, kernel, &["sph-antisymmetric"], coarsest);
        }
    }
    // Sod and the blast as planar problems in 2D and 3D (issue 15), at the
    // same resolution along x as 1D and with the 1D case of the same
    // resolution beside each, for the ratio of their L1(rho). The 3D tubes
    // stop at 100 (37,000 particles for Sod, one to three minutes a scheme
    // on two cores; 200 is eight times that), the 3D blast at 50 (at 100 it
    // takes 4 to 14 minutes a scheme). `sph-antisymmetric` breaks down on
    // the 1D blast; the full size adds `disph`.
    let (tube_2d, tube_3d): (&[u32], &[u32]) = if full {
        (&[100, 200, 400], &[25, 50, 100])
    } else {
        (&[100, 200], &[25, 50])
    };
    let schemes_md: &[&str] = if full {
        &["sph", "gradh-sph", "gsph", "disph"]
    } else {
        schemes
    };
    for (problem, dimension, resolutions) in [
        ("sod", 2, tube_2d),
        ("blast", 2, tube_2d),
        ("sod", 3, tube_3d),
        ("blast", 3, &tube_3d[..2]),
    ] {
        add(
            problem,
            dimension,
            "quintic-spline",
            schemes_md,
            resolutions,
        );
        add(problem, 1, "quintic-spline", schemes_md, resolutions);
    }
    // The kernel-gradient correction, which removes the lattice's moment
    // error behind Sod's rarefaction in 2D, and Wendland C4, which has a
    // smaller moment error and no pairing of the compressed layers behind
    // the blast's shock (docs/validation/findings.md), on both 2D tubes,
    // and C4 on the 3D tubes at 25 and 50 (the quick size: 25; at 50 the
    // three schemes take two minutes a tube).
    let c4_3d: &[u32] = if full { &[25, 50] } else { &[25] };
    for problem in ["sod", "blast"] {
        for dimension in [3, 1] {
            add(problem, dimension, "wendland-c4", schemes, c4_3d);
        }
        for dimension in [2, 1] {
            add(problem, dimension, "wendland-c4", schemes, tube_2d);
            add(
                problem,
                dimension,
                "quintic-spline",
                &["sph+gc", "gsph+gc"],
                tube_2d,
            );
        }
    }
    // The cures for the contact discontinuity (issue 12): shocks are still
    // captured with the time-dependent viscosity and with conduction, the
    // shear viscosity falls in the Gresho vortex, the pressure blip at a
    // contact and the surface tension of the hydrostatic square.
    let cures: &[&str] = &["sph+mm", "sph+cd", "sph+cond"];
    for problem in ["sod", "blast"] {
        add(problem, 1, "quintic-spline", cures, tube_resolutions);
    }
    // (At 128 a Gresho run takes minutes; the switches' effect is plain at
    // 32 and 64, and at 32 alone in the quick size, which saves a minute.)
    let gresho: &[u32] = if full { &[32, 64] } else { &[32] };
    add(
        "gresho",
        2,
        "quintic-spline",
        &["disph", "sph+const", "sph+mm", "sph+cd"],
        gresho,
    );
    let contact_schemes: &[&str] = &["sph", "gradh-sph", "disph", "gsph", "sph+cond"];
    let (contact_1d, contact_2d): (&[u32], &[u32]) = if full {
        (&[100, 200, 400], &[32, 64])
    } else {
        (&[100, 200], &[32])
    };
    add("contact", 1, "quintic-spline", contact_schemes, contact_1d);
    add("contact", 2, "quintic-spline", contact_schemes, contact_2d);
    // The square runs to t = 8: at 64 a run takes 6 to 20 minutes on two
    // cores, so both sizes run it at 32 (docs/theory/contact.md has the
    // 64 x 64 results), and the full size disph alone at 64, where the
    // issue's criterion (99% inside) is set. The quick size keeps the
    // contrast, sph's surface tension against disph; gsph (the costliest
    // case at 32, 75 s) and sph with conduction only in the full size.
    let square: &[&str] = if full {
        &["sph", "disph", "gsph", "sph+cond"]
    } else {
        &["sph", "disph"]
    };
    add("hydrostatic_square", 2, "quintic-spline", square, &[32]);
    if full {
        add("hydrostatic_square", 2, "quintic-spline", &["disph"], &[64]);
    }
    // The Kelvin-Helmholtz growth (issue 16) for every scheme and the cures:
    // at 64 a case takes 5-25 s on two cores, at 128 eight times that, at
    // 256 sixty-four times (7-30 minutes a case). The quick size runs 64
    // with the quintic spline; the full size both kernels at 64 and 128,
    // and at 256 the preset's configuration and Cullen & Dehnen's switch
    // (about 20 minutes together).
    let kh_schemes: &[&str] = &[
        "sph",
        "sph+balsara",
        "sph+balsara+gc",
        "sph+cd",
        "sph+cd+cond",
        "gradh-sph",
        "gradh-sph+cd",
        "gradh-sph+cd+cond",
        "disph",
        "gsph",
    ];
    if full {
        for kernel in ["quintic-spline", "wendland-c4"] {
            add("kelvin_helmholtz", 2, kernel, kh_schemes, &[64, 128]);
        }
        add(
            "kelvin_helmholtz",
            2,
            "quintic-spline",
            &["sph+balsara+gc", "sph+cd"],
            &[256],
        );
    } else {
        add("kelvin_helmholtz", 2, "quintic-spline", kh_schemes, &[64]);
    }
    all
}

/// The order of the primary measure between the two finest resolutions of
/// each series (problem, dimension, scheme, kernel) of a problem with an
/// order ([`Problem::ordered`]), by the finest case's key; not for
/// `sph-antisymmetric`, which is not conservative (so Lax & Wendroff's
/// theorem does not hold for it), nor for a series with a failed run.
fn finest_orders(outcomes: &[Outcome]) -> BTreeMap<String, f64> {
    let mut orders = BTreeMap::new();
    for o in outcomes {
        let c = &o.case;
        if !c.problem().ordered || c.scheme == "sph-antisymmetric" || o.failed.is_some() {
            continue;
        }
        let series = |q: &&Outcome| {
            (
                q.case.problem,
                q.case.dimension,
                q.case.scheme,
                q.case.kernel,
            ) == (c.problem, c.dimension, c.scheme, c.kernel)
        };
        let finest = outcomes
            .iter()
            .filter(series)
            .all(|q| q.case.resolution <= c.resolution);
        let coarser = outcomes
            .iter()
            .filter(series)
            .find(|q| q.case.resolution * 2 == c.resolution && q.failed.is_none());
        let primary = c.problem().primary;
        if let (true, Some(q), Some(fine)) = (finest, coarser, o.value(primary))
            && let Some(coarse) = q.value(primary)
        {
            orders.insert(c.key(), order(coarse, fine));
        }
    }
    orders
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

/// Runs case `k` of `all` in `work/runs` and prints its line: the outcome
/// (a breakdown is an outcome, compared with the thresholds), or the
/// message of a configuration the run refused (a defect of the suite).
fn run_case(k: usize, all: &[Case], work: &Path) -> Result<Outcome, String> {
    let case = &all[k];
    let config = case.config().map_err(|e| format!("{}: {e}", case.key()))?;
    let dir = work.join("runs").join(case.key().replace('/', "_"));
    let _ = std::fs::remove_dir_all(&dir);
    match sph_sim::run(&config, &dir, &mut ()) {
        Ok(summary) => {
            let values: Vec<String> = summary
                .measures
                .iter()
                .map(|m| format!("{} {:.3e}", m.name, m.value))
                .collect();
            println!(
                "[{:>3}/{}] {:<45} {}  {:.2} s",
                k + 1,
                all.len(),
                case.key(),
                values.join(" "),
                summary.wall_seconds
            );
            Ok(Outcome {
                case: case.clone(),
                measures: summary.measures,
                wall: summary.wall_seconds,
                dir,
                failed: None,
            })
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
            Ok(Outcome {
                case: case.clone(),
                measures: Vec::new(),
                wall: 0.0,
                dir,
                failed: Some(reason.to_owned()),
            })
        }
        Err(e) => Err(format!("{}: {e}", case.key())),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    for (flag, study) in [
        ("--pairing", pairing as fn() -> Result<(), String>),
        ("--glass", glass_study),
    ] {
        if !args.iter().any(|a| a == flag) {
            continue;
        }
        if let Some(bad) = args.iter().find(|a| *a != flag) {
            eprintln!("sph-validate: {flag} takes no other argument (got {bad:?})");
            return ExitCode::from(2);
        }
        return match study() {
            Ok(()) => ExitCode::SUCCESS,
            Err(message) => {
                eprintln!("sph-validate: {}: {message}", &flag[2..]);
                ExitCode::FAILURE
            }
        };
    }
    let full = args.iter().any(|a| a == "--full");
    let record = args.iter().any(|a| a == "--record");
    // `--only sod,sedov`: a subset of the problems (for work on one of them;
    // the report then holds only those).
    let only: Option<Vec<String>> = args.iter().position(|a| a == "--only").map(|k| {
        args.get(k + 1)
            .map(|list| list.split(',').map(str::to_owned).collect())
            .unwrap_or_default()
    });
    let names: Vec<&str> = PROBLEMS.iter().map(|p| p.name).collect();
    if let Some(only) = &only
        && (only.is_empty() || only.iter().any(|n| !names.contains(&n.as_str())))
    {
        eprintln!(
            "sph-validate: --only takes a comma-separated list of problems from {}",
            names.join(", ")
        );
        return ExitCode::from(2);
    }
    let value_of_only = args.iter().position(|a| a == "--only").map(|k| k + 1);
    if let Some((_, bad)) = args.iter().enumerate().find(|(k, a)| {
        !["--full", "--quick", "--record", "--only", "--new"].contains(&a.as_str())
            && Some(*k) != value_of_only
    }) {
        eprintln!(
            "sph-validate: unknown argument {bad:?}; valid: --quick (default), --full, --record, \
             --new, --only PROBLEM[,PROBLEM...], or --pairing or --glass alone"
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

    let new_only = args.iter().any(|a| a == "--new");
    let chosen: Vec<Case> = cases(full)
        .into_iter()
        .filter(|c| {
            only.as_ref()
                .is_none_or(|o| o.iter().any(|n| n == c.problem))
        })
        .collect();
    // With --new, the cases without a threshold, and the 1D counterparts of
    // the new 2D and 3D tubes (their ratio to 1D needs them).
    let is_new = |c: &Case| !thresholds.cases.contains_key(&c.key());
    let all: Vec<Case> = chosen
        .iter()
        .filter(|c| {
            !new_only
                || is_new(c)
                || (c.dimension == 1
                    && chosen.iter().any(|m| {
                        m.dimension > 1
                            && is_new(m)
                            && (m.problem, m.scheme, m.kernel, m.resolution)
                                == (c.problem, c.scheme, c.kernel, c.resolution)
                    }))
        })
        .cloned()
        .collect();
    let started = std::time::Instant::now();
    // The 1D cases (a few hundred particles: two threads share one such run
    // badly) run two at a time, one thread each; the 2D and 3D cases, which
    // use both threads well, one at a time. The results do not depend on the
    // number of threads (tests/tests/shock_tubes.rs), only the wall times do.
    let (one_d, rest): (Vec<usize>, Vec<usize>) =
        (0..all.len()).partition(|&k| all[k].dimension == 1);
    let mut slots: Vec<Option<Result<Outcome, String>>> = vec![None; all.len()];
    {
        let next = std::sync::atomic::AtomicUsize::new(0);
        let done = std::sync::Mutex::new(&mut slots);
        let workers = rayon::current_num_threads().clamp(1, 2);
        std::thread::scope(|scope| {
            for _ in 0..workers {
                scope.spawn(|| {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(1)
                        .build()
                        .expect("a one-thread pool");
                    loop {
                        let n = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(&k) = one_d.get(n) else { break };
                        let outcome = pool.install(|| run_case(k, &all, &work));
                        done.lock().expect("no worker panics")[k] = Some(outcome);
                    }
                });
            }
        });
    }
    for &k in &rest {
        slots[k] = Some(run_case(k, &all, &work));
    }
    let mut outcomes = Vec::new();
    for slot in slots {
        match slot.expect("every case ran") {
            Ok(outcome) => outcomes.push(outcome),
            Err(message) => {
                eprintln!("sph-validate: {message}");
                return ExitCode::from(2);
            }
        }
    }

    add_ratios(&mut outcomes);

    let finest_orders = finest_orders(&outcomes);
    let mut failures = Vec::new();
    if record {
        thresholds.margin = MARGIN;
        for o in &outcomes {
            let limits = Limits {
                fails: o.failed.is_some(),
                // A case that is the finest of its series at the other size
                // (the quick size's 400 is the full size's middle) keeps the
                // order recorded there.
                order: match finest_orders.get(&o.case.key()) {
                    Some(&order) if order >= MIN_ORDER => Some(MIN_ORDER),
                    // Three decimals, rounded down.
                    Some(&order) => Some(((order - ORDER_SLACK) * 1e3).floor() / 1e3),
                    None => thresholds.cases.get(&o.case.key()).and_then(|l| l.order),
                },
                bounds: o
                    .measures
                    .iter()
                    .map(|m| {
                        let floor = match m.name {
                            "spread" => SPREAD_FLOOR,
                            "outside" => OUTSIDE_FLOOR,
                            _ => 0.0,
                        };
                        (m.name.to_owned(), round_up((m.value * MARGIN).max(floor)))
                    })
                    .collect(),
            };
            thresholds.cases.insert(o.case.key(), limits);
        }
        let text = format!(
            "# Thresholds of the validation suite (sph-validate), one table per case\n\
             # \"problem/dimension/scheme/kernel/resolution\": each measured error times\n\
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
                        "{key}: recorded as failing but now runs: record it"
                    ));
                    continue;
                }
                (Some(_), true) => continue,
                (None, false) => {}
            }
            if let (Some(&order), Some(least)) = (finest_orders.get(&key), limit.order) {
                if !(order >= least) {
                    failures.push(format!(
                        "{key}: the order of {} from the resolution below is {order:.3}, \
                         below its recorded {least:.3}",
                        o.case.problem().primary
                    ));
                } else if least < MIN_ORDER && order >= MIN_ORDER {
                    failures.push(format!(
                        "{key}: now converges at order {order:.3} >= {MIN_ORDER}: record it"
                    ));
                }
            }
            for m in &o.measures {
                let Some(&max) = limit.bounds.get(m.name) else {
                    failures.push(format!(
                        "{key}: {} has no threshold recorded (record the case)",
                        m.label
                    ));
                    continue;
                };
                // A measure that was undefined when recorded (a shock that the
                // run did not form, so no radius: NaN) passes while it stays
                // undefined; one that becomes defined asks to be recorded.
                if max.is_nan() {
                    if !m.value.is_nan() {
                        failures.push(format!(
                            "{key}: {} = {:.4e} was undefined when recorded: record it",
                            m.label, m.value
                        ));
                    }
                    continue;
                }
                if !(m.value <= max) {
                    failures.push(format!(
                        "{key}: {} = {:.4e} exceeds its threshold {max:.4e} by {:.1}%",
                        m.label,
                        m.value,
                        100.0 * (m.value / max - 1.0)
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
        &finest_orders,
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

/// The ratio of a 2D or 3D shock tube's L1(rho) to that of the 1D tube of
/// the same problem, scheme, kernel and resolution along x (issue 15: the
/// goal is 1.3 at most), as the measure `ratio` of the multi-dimensional
/// case, checked against its threshold like the others. A case whose 1D
/// counterpart did not run (`--only`, `--new`) or failed has none.
fn add_ratios(outcomes: &mut [Outcome]) {
    for k in 0..outcomes.len() {
        let case = &outcomes[k].case;
        if case.dimension == 1 || !matches!(case.problem().setup, Setup::Tube { .. }) {
            continue;
        }
        let reference = outcomes
            .iter()
            .find(|q| {
                q.case.dimension == 1
                    && q.case.problem == case.problem
                    && q.case.scheme == case.scheme
                    && q.case.kernel == case.kernel
                    && q.case.resolution == case.resolution
            })
            .and_then(|q| q.value("rho"));
        if let (Some(one_d), Some(rho)) = (reference, outcomes[k].value("rho")) {
            outcomes[k].measures.push(Measure {
                name: "ratio",
                label: "L1(rho) / 1D",
                value: rho / one_d,
            });
        }
    }
}

/// The goal of a multi-dimensional tube's ratio to 1D (issue 15); the
/// report marks the cases above it.
const RATIO_GOAL: f64 = 1.3;

/// A sentence on what the problem is and how it is measured.
fn describe(problem: &Problem, dimension: usize, t_end: f64) -> String {
    match (&problem.setup, problem.name) {
        (Setup::Tube { left, right }, _) => {
            let mut text = format!(
                "Left (rho, v, P) = ({}, {}, {}), right = ({}, {}, {}), t = {t_end}. L1 errors \
                 over `|x| <= 0.45` (DESIGN.md); resolution: particles per unit length of the \
                 left state. Shock position error: `|x/x(t) - 1|`, x where the density first \
                 rises above the mean of the pre- and post-shock densities, coming from the \
                 undisturbed side (the worst of the shocks present).",
                left[0], left[1], left[2], right[0], right[1], right[2]
            );
            if dimension > 1 {
                let _ = write!(
                    text,
                    " A close-packed lattice (hexagonal in 2D, face-centred cubic in 3D), the \
                     same resolution along x as in 1D. The shock is found in columns about two \
                     pre-shock spacings wide across the tube: its position is their mean, its \
                     spread their range in pre-shock spacings `(m/rho)^(1/D)`. `L1(rho) / 1D`: \
                     the ratio to the 1D case of the same scheme, kernel and resolution; a \
                     ratio above the goal of {RATIO_GOAL} is in bold."
                );
            }
            text
        }
        (_, "sedov") => format!(
            "E = 1 in cold gas (rho = 1, P = 1e-6), gamma 5/3, in the periodic box \
             [-0.5, 0.5]^{dimension}, t = {t_end}, against the self-similar solution \
             (Sedov 1959; Kamm & Timmes 2007). Shock radius error: `|R/R(t) - 1|`, R where the \
             radial density profile falls half-way from its peak to the ambient density; \
             L1(rho) over r < 1.2 R(t). Resolution: particles per unit length."
        ),
        (_, "gresho") => format!(
            "The steady vortex of Gresho & Chan (1990), gamma 5/3, t = {t_end}; Balsara's switch \
             on. L1 of the azimuthal velocity and of the pressure over r < 0.5. Resolution: \
             particles per unit length of the square lattice."
        ),
        (_, "kelvin_helmholtz") => format!(
            "The well-posed Kelvin-Helmholtz problem of McNally, Lyra & Passy (2012): streams \
             of density 1 and 2 at +0.5 and -0.5 with exponential profiles 0.025 wide, P = 2.5, \
             gamma 5/3, seeded with v_y = 0.01 sin(4 pi x), t = {t_end}; equal-mass particles \
             in rows that carry the density profile. Measures: the relative error of the mode \
             amplitude M (their eq. 9, particle volumes m/rho) and of the largest rho v_y^2 / 2 \
             against the authors' reference solution (the Pencil Code at 4096^2). `sph` has \
             the signal-velocity viscosity at constant alpha = 1, `+balsara` Balsara's switch \
             on it, `+cd` Cullen & Dehnen's switch, `+cond` Price's conduction, `+gc` the \
             kernel-gradient correction (the preset is sph+balsara+gc). Resolution: particles \
             per unit length of the outer stream."
        ),
        _ => format!(
            "Inflow at speed 1 into the centre (rho = 1, P = 1e-6), gamma 5/3, t = {t_end}: the \
             shock is at r = t/3 with rho = 16 behind it. Shock radius error as for Sedov \
             (half-way to the exact pre-shock density); post-shock rho error: the mean density \
             in 0.5 R < r < 0.9 R against 16; central rho deficit: `|1 - <rho>/16|` for \
             r < 0.25 R, the wall heating; L1(rho) over r < 2 R. Resolution: particles per unit \
             length of the lattice."
        ),
    }
}

/// Writes `report.md` with one table per problem and the plots.
fn report(
    outcomes: &[Outcome],
    dir: &Path,
    size: &str,
    seconds: f64,
    failures: &[String],
    orders: &BTreeMap<String, f64>,
) -> Result<(), String> {
    let figures = dir.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| e.to_string())?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Validation report ({size})\n\nWritten by `cargo xtask validate --{size}` \
         ({} cases, {seconds:.0} s). Every scheme against the exact solution of Sod's shock \
         tube and Toro's (2009, table 4.1) five tests, in 1D with the quintic and the cubic \
         spline at three resolutions, Sod and the blast as planar problems in 2D and 3D with \
         their ratio to 1D, and of the Sedov-Taylor blast, the Gresho-Chan vortex and Noh's \
         implosion in 2D (and Sedov in 3D): the errors, the order of convergence of the \
         first error in the table from the resolution before, and the wall time of the run \
         (a 1D run on one thread, two such runs at a time; 2D and 3D on two). \
         Thresholds: `docs/validation/thresholds.toml` (measured values times {MARGIN}; \
         the rules are in `docs/validation/rules.md`).\n",
        outcomes.len()
    );
    let slow: Vec<String> = orders
        .iter()
        .filter(|&(_, &order)| order < MIN_ORDER)
        .map(|(key, order)| format!("`{key}` ({order:.2})"))
        .collect();
    let _ = writeln!(
        md,
        "Orders of convergence: {} series of the shock tubes (all but the non-conservative \
         `sph-antisymmetric`) reach an L1(rho) order of at least {MIN_ORDER} between their two \
         finest resolutions; {} do not, and are held at their own order: {}.\n",
        orders.len() - slow.len(),
        slow.len(),
        if slow.is_empty() {
            "none".to_owned()
        } else {
            slow.join(", ")
        }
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
        let mut rows: Vec<&Outcome> = outcomes
            .iter()
            .filter(|o| o.case.problem == name && o.case.dimension == dimension)
            .collect();
        // Each scheme and kernel's rows together, by resolution (the 1D
        // references of the multi-dimensional tubes come last in the runs).
        let mut groups: Vec<(&str, &str)> = Vec::new();
        for o in &rows {
            if !groups.contains(&(o.case.scheme, o.case.kernel)) {
                groups.push((o.case.scheme, o.case.kernel));
            }
        }
        rows.sort_by_key(|o| {
            let group = groups
                .iter()
                .position(|g| *g == (o.case.scheme, o.case.kernel));
            (group, o.case.resolution)
        });
        let problem = rows[0].case.problem();
        let _ = writeln!(
            md,
            "## {} ({dimension}D)\n\n{}\n",
            problem.title,
            describe(problem, dimension, rows[0].case.t_end())
        );
        // The columns: every measure of any run, in the order the runs give
        // them.
        let mut columns: Vec<Measure> = Vec::new();
        for m in rows.iter().flat_map(|o| &o.measures) {
            if !columns.iter().any(|c| c.name == m.name) {
                columns.push(*m);
            }
        }
        let primary = columns
            .iter()
            .find(|m| m.name == problem.primary)
            .map_or("error", |m| m.label);
        let header: Vec<&str> = columns.iter().map(|m| m.label).collect();
        let _ = writeln!(
            md,
            "| scheme | kernel | resolution | {} | order of {primary} | wall s |\n|{}",
            header.join(" | "),
            " --- |".repeat(columns.len() + 5)
        );
        let mut series: Vec<Series> = Vec::new();
        for o in &rows {
            if let Some(reason) = &o.failed {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | failed: {reason} |{}",
                    o.case.scheme,
                    o.case.kernel,
                    o.case.resolution,
                    " |".repeat(columns.len() + 1)
                );
                continue;
            }
            let previous = rows.iter().rfind(|q| {
                q.case.scheme == o.case.scheme
                    && q.case.kernel == o.case.kernel
                    && q.case.resolution * 2 == o.case.resolution
            });
            let value = |o: &Outcome| o.value(problem.primary).unwrap_or(f64::NAN);
            let ord = previous
                .filter(|q| q.failed.is_none())
                .map_or(String::new(), |q| {
                    format!("{:.2}", order(value(q), value(o)))
                });
            let values: Vec<String> = columns
                .iter()
                .map(|c| match o.value(c.name) {
                    None => String::new(),
                    Some(v) if c.name == "ratio" && v > RATIO_GOAL => format!("**{v:.2}**"),
                    Some(v) if c.name == "ratio" => format!("{v:.2}"),
                    Some(v) => format!("{v:.3e}"),
                })
                .collect();
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {ord} | {:.2} |",
                o.case.scheme,
                o.case.kernel,
                o.case.resolution,
                values.join(" | "),
                o.wall
            );
            let label = format!("{} ({})", o.case.scheme, o.case.kernel);
            let point = (f64::from(o.case.resolution), value(o));
            match series.iter_mut().find(|s| s.label == label) {
                Some(s) => s.points.push(point),
                None => series.push(Series {
                    label,
                    points: vec![point],
                }),
            }
        }
        let stem = format!("{name}_{dimension}d");
        let convergence = figures.join(format!("{stem}_convergence.png"));
        plot_convergence(
            &format!("{}: {primary} against resolution", problem.title),
            primary,
            &series,
            &convergence,
        )
        .map_err(|e| e.to_string())?;
        // Profiles of every scheme at the finest resolution, with the
        // kernel of the problem's first case.
        let finest = rows.iter().map(|o| o.case.resolution).max().unwrap();
        let kernel = rows[0].case.kernel;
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
        if name == "kelvin_helmholtz" {
            let growth = figures.join(format!("{stem}_growth.png"));
            draw_mode_growth(&rows, finest, kernel, &growth)?;
            let _ = writeln!(
                md,
                "![{}: M(t) at resolution {finest}](figures/{stem}_growth.png)\n",
                problem.title
            );
        }
    }
    sph_io::write_atomically(&dir.join("report.md"), |f| {
        std::io::Write::write_all(f, md.as_bytes())
    })
    .map_err(|e| e.to_string())
}

/// The mode amplitude `M(t)` of every scheme's Kelvin-Helmholtz run at
/// resolution `finest` with `kernel` (from the runs' `growth.csv`), with
/// the reference solution, into the PNG `out`.
fn draw_mode_growth(
    rows: &[&Outcome],
    finest: u32,
    kernel: &str,
    out: &Path,
) -> Result<(), String> {
    let runs: Vec<(String, PathBuf)> = rows
        .iter()
        .filter(|o| o.case.resolution == finest && o.case.kernel == kernel && o.failed.is_none())
        .map(|o| (o.case.scheme.to_owned(), o.dir.clone()))
        .collect();
    plot_mode_growth(
        &format!("Kelvin-Helmholtz: M(t), {kernel}, {finest} per unit length"),
        &runs,
        out,
    )
    .map_err(|e| e.to_string())
}

/// The neighbour numbers of the pairing study, from below the cubic
/// spline's usual 58 to about nine times it (each kernel from its smallest
/// stable `eta` on).
const PAIRING_NEIGHBOURS: &[f64] = &[40.0, 60.0, 100.0, 150.0, 230.0, 350.0, 500.0];
/// The pairing study's lattice: 16^3 = 4096 particles.
const PAIRING_RESOLUTION: u32 = 16;
/// How long the pairing study's lattices settle (about 200 sound crossings
/// of a lattice spacing): the cubic spline pairs by t = 3 at 195 neighbours
/// but only by t = 6-8 at 350, where `h` is larger and the growth slower
/// (its smallest separation 0.90, 0.70, 0.50, 0.23, 0.03, 0.007 dx at t =
/// 1, 3, 4, 5, 6, 7).
const PAIRING_T_END: f64 = 10.0;
/// The pairing study's random displacement of the lattice points, in
/// spacings (no random velocities).
const PAIRING_JITTER: f64 = 0.05;

/// `sph-validate --pairing` (issue 16): a 3D periodic lattice of the
/// `uniform` problem, its points moved at random by up to 0.05 spacings and
/// at rest, run with `sph` to t = 4 for every kernel at a growing number of
/// neighbours `N = (4 pi / 3) (zeta eta)^3`; after it has settled, the
/// smallest separation of two particles and the fraction of the particles
/// closer than 0.1 spacings to another. Writes `docs/validation/pairing.md`
/// (the table) and `docs/validation/figures/pairing.png` (the smallest
/// separation against `N`), which `docs/kernels.md` shows.
fn pairing() -> Result<(), String> {
    let work = root().join("target/validation/pairing");
    let docs = root().join("docs/validation");
    std::fs::create_dir_all(docs.join("figures")).map_err(|e| e.to_string())?;
    let started = std::time::Instant::now();
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for kernel in sph_kernels::KernelKind::ALL {
        let mut points = Vec::new();
        for &neighbours in PAIRING_NEIGHBOURS {
            let eta = (neighbours / (4.0 / 3.0 * core::f64::consts::PI)).cbrt() / kernel.support();
            if eta < kernel.minimum_eta(3) {
                continue;
            }
            let config = preset_config(
                "uniform",
                &[
                    format!("problem.resolution={PAIRING_RESOLUTION}"),
                    format!("problem.jitter={PAIRING_JITTER:e}"),
                    "problem.velocity_jitter=0.0".to_owned(),
                    format!("scheme.kernel=\"{}\"", kernel.name()),
                    format!("scheme.eta={eta:e}"),
                    format!("time.t_end={PAIRING_T_END:e}"),
                    format!("output.every={PAIRING_T_END:e}"),
                    "output.formats=[\"csv\"]".to_owned(),
                ],
            )?;
            let dir = work.join(format!("{}_{neighbours}", kernel.name()));
            let summary = sph_sim::run(&config, &dir, &mut ()).map_err(|e| e.to_string())?;
            let value = |name: &str| value_of(&summary.measures, name).unwrap_or(f64::NAN);
            let (smallest, paired) = (value("min_separation"), value("paired"));
            println!(
                "{:<16} N = {neighbours:>3} (eta {eta:.3}): smallest separation {smallest:.3} dx, \
                 {:.1}% paired  {:.1} s",
                kernel.name(),
                100.0 * paired,
                summary.wall_seconds
            );
            rows.push((kernel.name(), neighbours, eta, smallest, paired));
            points.push((neighbours, smallest));
        }
        series.push(Series {
            label: kernel.name().to_owned(),
            points,
        });
    }
    plot_lines(
        "Pairing: the smallest separation at t = 10 (3D lattice, jitter 0.05 dx)",
        ("neighbours N", "smallest separation / dx"),
        &series,
        None,
        &docs.join("figures/pairing.png"),
    )
    .map_err(|e| e.to_string())?;
    let mut md = format!(
        "# The pairing test\n\nWritten by `cargo xtask validate --pairing` ({:.0} s). A 3D \
         periodic lattice of {PAIRING_RESOLUTION}^3 particles (the `uniform` problem), its \
         points moved at random by up to {PAIRING_JITTER} spacings and at rest, run with `sph` \
         (the Monaghan 1988 viscosity) to t = {PAIRING_T_END} for every kernel at a growing \
         neighbour number `N = (4 pi / 3) (zeta eta)^3`: the smallest separation of two \
         particles in lattice spacings `dx` (0.9 at the start) and the fraction of the \
         particles closer than {} dx to another. See [kernels](../kernels.md).\n\n\
         | kernel | N | eta | smallest separation / dx | fraction paired |\n\
         | --- | --- | --- | --- | --- |\n",
        started.elapsed().as_secs_f64(),
        sph_setups::PAIRED_SEPARATION
    );
    for (kernel, n, eta, smallest, paired) in rows {
        let _ = writeln!(
            md,
            "| {kernel} | {n} | {eta:.3} | {smallest:.2e} | {:.1}% |",
            100.0 * paired
        );
    }
    md.push_str("\n![The smallest separation against N](figures/pairing.png)\n");
    sph_io::write_atomically(&docs.join("pairing.md"), |f| {
        std::io::Write::write_all(f, md.as_bytes())
    })
    .map_err(|e| e.to_string())?;
    println!("pairing: wrote {}", docs.join("pairing.md").display());
    Ok(())
}

/// The glass study's cases: a preset, the overrides, and what it is called.
const GLASS_CASES: &[(&str, &[&str], &str)] = &[
    ("sedov", &[], "Sedov 2D, 100^2"),
    (
        "sedov",
        &[
            "problem.dimension=3",
            "problem.resolution=32",
            "time.t_end=0.05",
        ],
        "Sedov 3D, 32^3",
    ),
    ("gresho", &[], "Gresho 2D, 64^2"),
    ("kelvin_helmholtz", &["problem.resolution=64"], "KH 2D, 64"),
    ("kelvin_helmholtz", &[], "KH 2D, 128"),
];

/// `sph-validate --glass` (issue 16, point 3): each case of
/// [`GLASS_CASES`] from its lattice and from the glass
/// (`problem.lattice = "glass"`), with the problem's measures and, for
/// Sedov, the scatter of the shock radius with direction
/// ([`Sedov::shock_scatter`], from the last snapshot). Writes
/// `docs/validation/glass.md`.
fn glass_study() -> Result<(), String> {
    let work = root().join("target/validation/glass");
    let docs = root().join("docs/validation");
    std::fs::create_dir_all(&docs).map_err(|e| e.to_string())?;
    let started = std::time::Instant::now();
    let mut md = String::new();
    for &(preset, sets, title) in GLASS_CASES {
        let _ = writeln!(md, "\n## {title}\n");
        let mut header = false;
        for lattice in ["cubic", "glass"] {
            let mut all: Vec<String> = sets.iter().map(|s| (*s).to_owned()).collect();
            all.push(format!("problem.lattice=\"{lattice}\""));
            all.push("output.formats=[\"csv\"]".to_owned());
            let config = preset_config(preset, &all)?;
            let dir = work.join(format!(
                "{preset}_{}_{lattice}",
                title.replace([' ', ',', '^'], "")
            ));
            let mut reports = GlassLog::default();
            let summary = sph_sim::run(&config, &dir, &mut reports).map_err(|e| e.to_string())?;
            let mut measures: Vec<(String, f64)> = summary
                .measures
                .iter()
                .map(|m| (m.label.to_owned(), m.value))
                .collect();
            if let sph_setups::Problem::Sedov(sedov) = sph_sim::problem(&config) {
                let a =
                    sedov_anisotropy(&sedov, &dir, config.problem.dimension, config.time.t_end)?;
                measures.push(("shock radius scatter".to_owned(), a.scatter));
                measures.push(("ahead along the axes".to_owned(), a.axis_excess));
            }
            if !header {
                header = true;
                let _ = writeln!(
                    md,
                    "| start | {} | relaxation | run |",
                    measures
                        .iter()
                        .map(|m| m.0.replace('|', "\\|"))
                        .collect::<Vec<_>>()
                        .join(" | ")
                );
                let _ = writeln!(md, "|{}", " --- |".repeat(measures.len() + 3));
            }
            let _ = writeln!(
                md,
                "| {lattice} | {} | {} | {:.0} s |",
                measures
                    .iter()
                    .map(|m| format!("{:.3e}", m.1))
                    .collect::<Vec<_>>()
                    .join(" | "),
                reports.describe(),
                summary.wall_seconds
            );
            println!(
                "{title:<18} {lattice:<6} {}  {}  {:.1} s",
                measures
                    .iter()
                    .map(|m| format!("{} {:.3e}", m.0, m.1))
                    .collect::<Vec<_>>()
                    .join(", "),
                reports.describe(),
                summary.wall_seconds
            );
        }
    }
    let text = format!(
        "# The glass start\n\nWritten by `cargo xtask validate --glass` ({:.0} s). Each \
         problem from its lattice (`problem.lattice = \"cubic\"`) and from that lattice \
         relaxed into a glass for the run's kernel (`\"glass\"`, \
         [user guide](../user-guide.md#glass)), with the presets' schemes. \"relaxation\" \
         gives the relaxation's steps and the density scatter at its end (the standard \
         deviation of `rho / rho_target` over its mean). For Sedov, the shock radius is \
         read in 24 directions (2D, every 15 degrees) or the 26 of a cubic lattice's \
         neighbours (3D), from the particles nearest each; \"shock radius scatter\" is \
         the standard deviation of those radii over their mean, \"ahead along the axes\" \
         how far the shock is ahead along the lattice axes of where it is along the \
         diagonals, over the mean radius (the fit of the lowest harmonic with a cube's \
         symmetry, `Sedov::shock_anisotropy`). Read off a sharp round step on the \
         lattice, they are 0.3% and -0.7% in 2D at 100, 0.2% and 0.3% in 3D at 32: the \
         floor of the measure. See [findings](findings.md) for what the numbers \
         mean.\n{md}",
        started.elapsed().as_secs_f64()
    );
    sph_io::write_atomically(&docs.join("glass.md"), |f| {
        std::io::Write::write_all(f, text.as_bytes())
    })
    .map_err(|e| e.to_string())?;
    println!("glass: wrote {}", docs.join("glass.md").display());
    Ok(())
}

/// The glass reports of a run, for the study's table.
#[derive(Default)]
struct GlassLog(Vec<sph_sim::GlassReport>);

impl sph_sim::Observer for GlassLog {
    fn glass(&mut self, report: &sph_sim::GlassReport) {
        self.0.push(report.clone());
    }
}

impl GlassLog {
    fn describe(&self) -> String {
        if self.0.is_empty() {
            return "-".to_owned();
        }
        self.0
            .iter()
            .map(|r| format!("{} steps, {:.1e}", r.steps, r.scatter.1))
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// [`Sedov::shock_anisotropy`] of the last snapshot in `dir`.
fn sedov_anisotropy(
    sedov: &Sedov,
    dir: &Path,
    dimension: usize,
    t: f64,
) -> Result<ShockAnisotropy, String> {
    let mut snapshots: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("snapshot_") && n.ends_with(".csv"))
        })
        .collect();
    snapshots.sort();
    let last = snapshots.last().ok_or("no snapshot")?;
    let table = sph_plot::SnapshotTable::read(last).map_err(|e| e.to_string())?;
    let column = |name: &str| table.column(name).ok_or(format!("no column {name}"));
    let rho = column("rho")?;
    let axes = ["x", "y", "z"][..dimension]
        .iter()
        .map(|a| column(a))
        .collect::<Result<Vec<_>, _>>()?;
    fn read<const D: usize>(
        sedov: &Sedov,
        axes: &[Vec<f64>],
        rho: &[f64],
        t: f64,
    ) -> Result<ShockAnisotropy, String> {
        let mut p = Particles::<D>::with_capacity(rho.len());
        for (i, &r) in rho.iter().enumerate() {
            let x = Vector(core::array::from_fn(|a| axes[a][i]));
            let id = p.push(x, Vector::ZERO, 1.0, 1.0, 1.0) as usize;
            p.density[id] = r;
        }
        sedov
            .shock_anisotropy(&p, t)
            .ok_or_else(|| "no shock in most directions".to_owned())
    }
    match dimension {
        2 => read::<2>(sedov, &axes, &rho, t),
        3 => read::<3>(sedov, &axes, &rho, t),
        _ => Err("Sedov's anisotropy is read in 2D and 3D".to_owned()),
    }
}

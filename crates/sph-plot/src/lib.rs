//! PNG plots of snapshots, drawn with plotters' bitmap backend: the
//! profiles of `rho`, `v_x`, `P` and `u` along `x`, one colour per run, with
//! the exact solution overlaid where the problem has one (shock tubes, in
//! any dimension).
//!
//! The text uses DejaVu Sans, embedded in the crate (`fonts/`, with its
//! licence), so plotting needs no system font library.

mod map;

pub use map::{Grid, density_grid, plot_map};

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use sph_io::{Config, parse_config};
use sph_setups::{Problem, Solution};
use std::path::{Path, PathBuf};

static FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Why a plot could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file is not what a run writes.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The directory has no snapshots.
    #[error("{0}: no snapshot_NNNN.csv or .h5 here (is it a run's output directory?)")]
    NoSnapshot(PathBuf),
    /// The snapshot asked for does not exist.
    #[error("{dir}: there is no snapshot {index}; valid are 0 to {last}")]
    MissingSnapshot {
        /// The run directory.
        dir: PathBuf,
        /// The index asked for.
        index: usize,
        /// The last index there is.
        last: usize,
    },
    /// Runs of different problems were given to overlay.
    #[error(
        "runs of different problems cannot share axes: {first} has {key} = {a}, {other} has {b}; \
         plot them separately"
    )]
    DifferentProblems {
        /// The first run's directory.
        first: PathBuf,
        /// The run that differs.
        other: PathBuf,
        /// The first key that differs.
        key: String,
        /// Its value in the first run.
        a: String,
        /// Its value in the other.
        b: String,
    },
    /// plotters failed.
    #[error("drawing failed: {0}")]
    Draw(String),
}

/// The legend labels of runs overlaid on one plot, after checking that
/// they are runs of one problem.
///
/// Runs of one problem agree on every `problem.*` key but the resolution,
/// and on the dimension; otherwise [`PlotError::DifferentProblems`] names
/// the first key that differs. Each run is labelled by the keys of its
/// resolved configuration that differ between the runs (outside `output.*`),
/// as `key value` with the section left out (`kind gsph, resolution 400`;
/// keys that only some runs have, such as the gsph table, follow from
/// another and are left out); runs that differ in nothing are numbered.
pub fn overlay_labels(runs: &[(&Path, &Config)]) -> Result<Vec<String>, PlotError> {
    let flat: Vec<Vec<(String, String)>> = runs
        .iter()
        .map(|(_, c)| {
            let table = toml::Table::try_from(c.resolved()).expect("a configuration serialises");
            sph_io::parameter_record(&table, None)
        })
        .collect();
    let value = |k: usize, key: &str| -> Option<String> {
        flat[k]
            .iter()
            .find(|(name, _)| name == key)
            .map(|(_, v)| v.clone())
    };
    let shown = |v: Option<String>| v.unwrap_or_else(|| "(not set)".to_owned());
    let mut keys: Vec<String> = flat.iter().flatten().map(|(k, _)| k.clone()).collect();
    keys.sort();
    keys.dedup();
    for key in &keys {
        let same_problem = key.starts_with("problem.") && key != "problem.resolution";
        if !same_problem {
            continue;
        }
        if let Some(k) = (1..runs.len()).find(|&k| value(k, key) != value(0, key)) {
            return Err(PlotError::DifferentProblems {
                first: runs[0].0.to_owned(),
                other: runs[k].0.to_owned(),
                key: key.clone(),
                a: shown(value(0, key)),
                b: shown(value(k, key)),
            });
        }
    }
    // Keys that some run lacks follow from one that differs (the gsph
    // table from `scheme.kind`), so only keys of every run are shown.
    let differing: Vec<&String> = keys
        .iter()
        .filter(|key| !key.starts_with("output."))
        .filter(|key| (0..runs.len()).all(|k| value(k, key).is_some()))
        .filter(|key| (1..runs.len()).any(|k| value(k, key) != value(0, key)))
        .collect();
    Ok((0..runs.len())
        .map(|k| {
            if differing.is_empty() {
                return format!("run {}", k + 1);
            }
            differing
                .iter()
                .map(|key| {
                    let short = key.split_once('.').map_or(key.as_str(), |(_, rest)| rest);
                    format!("{short} {}", shown(value(k, key)))
                })
                .collect::<Vec<_>>()
                .join(", ")
        })
        .collect())
}

fn draw_error(e: impl std::fmt::Display) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Makes the embedded font the one plotters draws text with (registering it
/// again is harmless).
fn register() -> Result<(), PlotError> {
    register_font(FAMILY, FontStyle::Normal, FONT).map_err(|_| draw_error("bad font"))
}

/// The name a PNG is drawn under before it is renamed to `out` (plotters
/// picks the format by the extension, so it must end in `.png`).
fn temporary_name(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plot.png".into());
    out.with_file_name(format!(".{name}.tmp.png"))
}

/// Moves the finished `temporary` PNG to `out`.
fn rename_into_place(temporary: &Path, out: &Path) -> Result<(), PlotError> {
    std::fs::rename(temporary, out).map_err(|source| PlotError::Io {
        path: out.to_owned(),
        source,
    })
}

/// The problem in a title: its kind and parameters.
fn problem_title(config: &Config) -> String {
    sph_sim::problem(config).title()
}

/// A snapshot read back as a table: the CSV snapshot's column names
/// (`id,x[,y,z],vx[,vy,vz],mass,rho,u,p,h`) and one row per particle.
#[derive(Clone, Debug, PartialEq)]
pub struct SnapshotTable {
    /// The header.
    pub columns: Vec<String>,
    /// One row per particle, in the header's order.
    pub rows: Vec<Vec<f64>>,
}

impl SnapshotTable {
    /// Reads a snapshot written by [`sph_io::write_csv_snapshot`].
    pub fn read(path: &Path) -> Result<Self, PlotError> {
        let text = std::fs::read_to_string(path).map_err(|source| PlotError::Io {
            path: path.to_owned(),
            source,
        })?;
        let format = |message: String| PlotError::Format {
            path: path.to_owned(),
            message,
        };
        let mut lines = text.lines();
        let columns: Vec<String> = lines
            .next()
            .ok_or_else(|| format("empty file".into()))?
            .split(',')
            .map(str::to_owned)
            .collect();
        let mut rows = Vec::new();
        for (k, line) in lines.enumerate() {
            let row = line
                .split(',')
                .map(|v| v.parse::<f64>())
                .collect::<Result<Vec<f64>, _>>()
                .map_err(|e| format(format!("line {}: {e}", k + 2)))?;
            if row.len() != columns.len() {
                return Err(format(format!(
                    "line {}: {} values for {} columns",
                    k + 2,
                    row.len(),
                    columns.len()
                )));
            }
            rows.push(row);
        }
        Ok(Self { columns, rows })
    }

    /// Reads an HDF5 snapshot of a `dimension`-D run (written by
    /// [`sph_io::write_hdf5_snapshot`]) into the CSV snapshot's columns.
    pub fn read_hdf5(path: &Path, dimension: usize) -> Result<Self, PlotError> {
        let format = |e: hdf5_pure::Error| PlotError::Format {
            path: path.to_owned(),
            message: e.to_string(),
        };
        let file = hdf5_pure::File::open(path).map_err(format)?;
        let f64s = |name: &str| {
            file.dataset(&format!("PartType0/{name}"))
                .and_then(|d| d.read_f64())
                .map_err(format)
        };
        let ids = file
            .dataset("PartType0/ParticleIDs")
            .and_then(|d| d.read_u64())
            .map_err(format)?;
        let (mut x, v) = (f64s("Coordinates")?, f64s("Velocities")?);
        // Back from SWIFT's frame, [0, BoxSize), to the problem's.
        let header = file
            .group("Header")
            .and_then(|g| g.attrs())
            .map_err(format)?;
        if let Some(hdf5_pure::AttrValue::F64Array(shift)) = header.get("Shift") {
            for (k, c) in x.iter_mut().enumerate() {
                *c -= shift.get(k % 3).copied().unwrap_or(0.0);
            }
        }
        let scalars = [
            "Masses",
            "Densities",
            "InternalEnergies",
            "Pressures",
            "SmoothingLengths",
        ]
        .map(f64s);
        let scalars: Vec<Vec<f64>> = scalars.into_iter().collect::<Result<_, _>>()?;
        let n = ids.len();
        if x.len() != 3 * n || v.len() != 3 * n || scalars.iter().any(|c| c.len() != n) {
            return Err(PlotError::Format {
                path: path.to_owned(),
                message: "datasets of different lengths".into(),
            });
        }
        const AXES: [&str; 3] = ["x", "y", "z"];
        let mut columns = vec!["id".to_owned()];
        columns.extend(AXES[..dimension].iter().map(|a| (*a).to_owned()));
        columns.extend(AXES[..dimension].iter().map(|a| format!("v{a}")));
        columns.extend(["mass", "rho", "u", "p", "h"].map(str::to_owned));
        let rows = (0..n)
            .map(|k| {
                let mut row = vec![ids[k] as f64];
                row.extend_from_slice(&x[3 * k..3 * k + dimension]);
                row.extend_from_slice(&v[3 * k..3 * k + dimension]);
                row.extend(scalars.iter().map(|c| c[k]));
                row
            })
            .collect();
        Ok(Self { columns, rows })
    }

    /// The values of column `name`, if there is one.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }
}

/// One run's snapshot, ready to plot.
#[derive(Clone, Debug)]
pub struct RunSnapshot {
    /// The legend entry.
    pub label: String,
    /// The run's resolved configuration (`config.toml`).
    pub config: Config,
    /// The snapshot.
    pub snapshot: SnapshotTable,
    /// Its index (`snapshot_NNNN.csv`).
    pub index: usize,
    /// Its simulation time: `min(k every, t_end)`; the last one's from the
    /// last step in `diagnostics.csv` (`t_end`, or where a failed run stopped).
    pub time: f64,
}

impl RunSnapshot {
    /// Loads snapshot `index` (default: the last) of the run in `dir`.
    pub fn load(dir: &Path, index: Option<usize>, label: &str) -> Result<Self, PlotError> {
        let config_path = dir.join("config.toml");
        let text = std::fs::read_to_string(&config_path).map_err(|source| PlotError::Io {
            path: config_path.clone(),
            source,
        })?;
        let config = parse_config(&text).map_err(|e| PlotError::Format {
            path: config_path,
            message: e.to_string(),
        })?;
        let entries = std::fs::read_dir(dir).map_err(|source| PlotError::Io {
            path: dir.to_owned(),
            source,
        })?;
        // Snapshots in CSV or HDF5 (CSV preferred where both exist).
        let mut indices: Vec<usize> = entries
            .filter_map(|e| e.ok())
            .filter_map(|e| {
                let name = e.file_name().into_string().ok()?;
                let rest = name.strip_prefix("snapshot_")?;
                rest.strip_suffix(".csv")
                    .or_else(|| rest.strip_suffix(".h5"))?
                    .parse()
                    .ok()
            })
            .collect();
        indices.sort_unstable();
        indices.dedup();
        let last = *indices
            .last()
            .ok_or_else(|| PlotError::NoSnapshot(dir.to_owned()))?;
        let index = index.unwrap_or(last);
        if !indices.contains(&index) {
            return Err(PlotError::MissingSnapshot {
                dir: dir.to_owned(),
                index,
                last,
            });
        }
        let csv = dir.join(format!("snapshot_{index:04}.csv"));
        let snapshot = if csv.exists() {
            SnapshotTable::read(&csv)?
        } else {
            let h5 = dir.join(format!("snapshot_{index:04}.h5"));
            SnapshotTable::read_hdf5(&h5, config.problem.dimension)?
        };
        let t_end = config.time.t_end;
        let time = match config.output.every {
            Some(every) if index < last => (index as f64 * every).min(t_end),
            _ if index == 0 && last > 0 => 0.0,
            // The last snapshot is at the time of the last step: t_end, or
            // where a failed run stopped.
            _ => last_step_time(dir).unwrap_or(t_end),
        };
        Ok(Self {
            label: label.to_owned(),
            config,
            snapshot,
            index,
            time,
        })
    }
}

/// `t` with at most six decimals and no trailing zeros (below 1e-4 in
/// scientific notation).
fn short(t: f64) -> String {
    let text = format!("{t:.6}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if t != 0.0 && t.abs() < 1e-4 {
        format!("{t:.5e}")
    } else {
        text.to_owned()
    }
}

/// The time of the last row of the run's `diagnostics.csv`, if it has one.
fn last_step_time(dir: &Path) -> Option<f64> {
    let diagnostics = SnapshotTable::read(&dir.join("diagnostics.csv")).ok()?;
    diagnostics.column("time")?.last().copied()
}

/// The quantities plotted: their column and axis label (the velocity's
/// component is the problem's, [`Profile::velocity`]).
const PANELS: [(&str, &str); 4] = [
    ("rho", "density"),
    ("v", "velocity"),
    ("p", "pressure"),
    ("u", "internal energy"),
];

const COLOURS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// The run's problem, and its exact solution where the problem and time
/// have one.
fn problem_of(run: &RunSnapshot) -> (Problem, Option<Solution>) {
    let problem = sph_sim::problem(&run.config);
    let solution = problem.solution(run.config.problem.dimension).ok();
    (problem, solution.filter(|_| run.time > 0.0))
}

/// Every particle of the run along its problem's profile: `(s, rho, v, p,
/// u)`, with `s` and `v` from [`Profile::project`].
fn profile_points(run: &RunSnapshot) -> Vec<[f64; 5]> {
    let profile = sph_sim::problem(&run.config).profile();
    let d = run.config.problem.dimension;
    let column = |name: &str| run.snapshot.column(name).unwrap_or_default();
    let axes = ["x", "y", "z"];
    let x: Vec<Vec<f64>> = axes[..d].iter().map(|a| column(a)).collect();
    let v: Vec<Vec<f64>> = axes[..d].iter().map(|a| column(&format!("v{a}"))).collect();
    let (rho, p, u) = (column("rho"), column("p"), column("u"));
    (0..rho.len())
        .map(|k| {
            let xk: Vec<f64> = x.iter().map(|c| c[k]).collect();
            let vk: Vec<f64> = v.iter().map(|c| c[k]).collect();
            let (s, vs) = profile.project(&xk, &vk);
            [s, rho[k], vs, p[k], u[k]]
        })
        .collect()
}

/// The range of the profile coordinate to plot: the problem's (the main
/// interface's waves of a shock tube, the measured radius otherwise), or
/// every particle's where there is no exact solution.
fn profile_range(run: &RunSnapshot, points: &[[f64; 5]]) -> (f64, f64) {
    match problem_of(run) {
        (problem, Some(solution)) => problem.profile_range(&solution, run.time),
        (Problem::ShockTube(_), None) => (-0.5, 0.5),
        _ => {
            let lo = points.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
            let hi = points
                .iter()
                .map(|p| p[0])
                .fold(f64::NEG_INFINITY, f64::max);
            (lo.min(0.0), hi)
        }
    }
}

/// The exact profile of one quantity at points of `[s0, s1]`, if the
/// problem has an exact solution.
fn exact_profile(run: &RunSnapshot, column: &str, s0: f64, s1: f64) -> Option<Vec<(f64, f64)>> {
    let (problem, solution) = problem_of(run);
    let solution = solution?;
    let gamma = run.config.eos.gamma;
    let n = 2000;
    Some(
        (0..=n)
            .map(|k| {
                let s = s0 + (s1 - s0) * k as f64 / n as f64;
                let e = problem.exact_at(&solution, s, run.time);
                let value = match column {
                    "rho" => e.rho,
                    "v" => e.v,
                    "p" => e.p,
                    _ => e.p / ((gamma - 1.0) * e.rho),
                };
                (s, value)
            })
            // The exact internal energy is infinite at a Sedov blast's
            // centre.
            .filter(|p| p.1.is_finite())
            .collect(),
    )
}

/// The y range of a panel: the particles' values, widened to the exact
/// solution's where it does not reach far beyond them (the exact internal
/// energy of a Sedov blast diverges at the centre), with 5% to spare.
fn value_range(points: &[(f64, f64)], exact: Option<&[(f64, f64)]>) -> (f64, f64) {
    let bounds = |p: &mut dyn Iterator<Item = f64>| {
        p.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
    };
    let (mut lo, mut hi) = bounds(&mut points.iter().map(|p| p.1));
    if let Some(exact) = exact {
        let (elo, ehi) = bounds(&mut exact.iter().map(|p| p.1));
        let span = if hi > lo { hi - lo } else { ehi - elo };
        lo = lo.min(elo.max(lo - span));
        hi = hi.max(ehi.min(hi + span));
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-12 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

/// Plots the profiles of `runs` (overlaid, one colour each, at most four)
/// against `x` into the PNG `out`: four panels, `rho`, `v_x`, `P` and `u`,
/// with the first run's exact solution as a black line. For shock tubes the
/// plot shows `|x| <= 0.5`, the region of the main interface's waves.
/// Written under a temporary name and renamed into place.
pub fn plot_profiles(runs: &[RunSnapshot], out: &Path) -> Result<(), PlotError> {
    let first = runs
        .first()
        .ok_or_else(|| PlotError::Draw("no runs".into()))?;
    register()?;
    let points: Vec<Vec<[f64; 5]>> = runs.iter().map(profile_points).collect();
    let (x0, x1) = profile_range(first, &points[0]);
    let profile = sph_sim::problem(&first.config).profile();
    let temporary = temporary_name(out);
    {
        let root = BitMapBackend::new(&temporary, (1400, 1000)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let title = format!(
            "{}, {}D, t = {}",
            problem_title(&first.config),
            first.config.problem.dimension,
            short(first.time)
        );
        let root = root.titled(&title, (FAMILY, 30)).map_err(draw_error)?;
        for (panel, (area, (column, label))) in
            root.split_evenly((2, 2)).iter().zip(PANELS).enumerate()
        {
            let label = if column == "v" {
                format!("{label} {}", profile.velocity())
            } else {
                label.to_owned()
            };
            let series: Vec<Vec<(f64, f64)>> = points
                .iter()
                .map(|run| {
                    run.iter()
                        .map(|p| (p[0], p[panel + 1]))
                        .filter(|&(x, _)| x >= x0 && x <= x1)
                        .collect()
                })
                .collect();
            let exact = exact_profile(first, column, x0, x1);
            let all: Vec<(f64, f64)> = series.iter().flatten().copied().collect();
            let (lo, hi) = value_range(&all, exact.as_deref());
            let mut chart = ChartBuilder::on(area)
                .margin(15)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, lo..hi)
                .map_err(draw_error)?;
            chart
                .configure_mesh()
                .x_desc(profile.coordinate())
                .y_desc(label)
                .label_style((FAMILY, 16))
                .axis_desc_style((FAMILY, 18))
                .draw()
                .map_err(draw_error)?;
            if let Some(exact) = exact {
                chart
                    .draw_series(LineSeries::new(exact, BLACK.stroke_width(2)))
                    .map_err(draw_error)?
                    .label(problem_of(first).0.exact_label())
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
            }
            for (k, (run, points)) in runs.iter().zip(series).enumerate() {
                let colour = COLOURS[k % COLOURS.len()];
                chart
                    .draw_series(
                        points
                            .into_iter()
                            .map(move |p| Circle::new(p, 2, colour.filled())),
                    )
                    .map_err(draw_error)?
                    .label(run.label.as_str())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
            }
            chart
                .configure_series_labels()
                .label_font((FAMILY, 16))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(draw_error)?;
        }
        root.present().map_err(draw_error)?;
    }
    crate::rename_into_place(&temporary, out)
}

/// The colours of the lines of a plot, in order.
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// A chart of the line plots: `f64` coordinates on both axes.
type LineChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// One series as a line with a filled circle of `radius` pixels at each
/// point, entered in the legend as `label`.
fn draw_marked_line(
    chart: &mut LineChart,
    points: Vec<(f64, f64)>,
    label: &str,
    colour: RGBColor,
    radius: i32,
) -> Result<(), PlotError> {
    chart
        .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))
        .map_err(draw_error)?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
    chart
        .draw_series(
            points
                .into_iter()
                .map(move |p| Circle::new(p, radius, colour.filled())),
        )
        .map_err(draw_error)?;
    Ok(())
}

/// The legend of a line plot, at `position`.
fn draw_legend<'b: 'a, 'a>(
    chart: &mut LineChart<'a, 'b>,
    position: SeriesLabelPosition,
) -> Result<(), PlotError> {
    chart
        .configure_series_labels()
        .label_font((FAMILY, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(draw_error)
}

/// A quantity against a linear `x` (from 0), on a log axis, one line per
/// series of `(x, value)` points, with the `reference` (if any) as a black
/// line, into the PNG `out`: the Kelvin-Helmholtz mode amplitude against
/// time beside McNally et al.'s reference solution, the pairing test's
/// smallest separation against the neighbour number.
pub fn plot_lines(
    title: &str,
    (x_label, quantity): (&str, &str),
    series: &[Series],
    reference: Option<&Series>,
    out: &Path,
) -> Result<(), PlotError> {
    register()?;
    let all = series.iter().chain(reference).flat_map(|s| s.points.iter());
    let (mut t1, mut y0, mut y1) = (0.0f64, f64::INFINITY, 0.0f64);
    for &(t, y) in all.filter(|p| p.1 > 0.0) {
        (t1, y0, y1) = (t1.max(t), y0.min(y), y1.max(y));
    }
    if !(t1 > 0.0 && y1 > 0.0) {
        return Err(PlotError::Draw("no positive points to plot".into()));
    }
    let temporary = temporary_name(out);
    {
        let root = BitMapBackend::new(&temporary, (1000, 750)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let (ly0, ly1) = ((y0 / 1.3).log10(), (y1 * 1.3).log10());
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FAMILY, 24))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..t1, ly0..ly1)
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .x_labels(10)
            .y_labels(10)
            .y_label_formatter(&|y| format!("{:.2e}", 10f64.powf(*y)))
            .x_desc(x_label)
            .y_desc(format!("{quantity} (log scale)"))
            .label_style((FAMILY, 15))
            .axis_desc_style((FAMILY, 17))
            .draw()
            .map_err(draw_error)?;
        let log = |s: &Series| -> Vec<(f64, f64)> {
            s.points
                .iter()
                .filter(|p| p.1 > 0.0)
                .map(|&(t, y)| (t, y.log10()))
                .collect()
        };
        if let Some(reference) = reference {
            chart
                .draw_series(LineSeries::new(log(reference), BLACK.stroke_width(3)))
                .map_err(draw_error)?
                .label(reference.label.as_str())
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        }
        for (k, s) in series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            draw_marked_line(&mut chart, log(s), &s.label, colour, 3)?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        root.present().map_err(draw_error)?;
    }
    crate::rename_into_place(&temporary, out)
}

/// The mode amplitude `M(t)` of Kelvin-Helmholtz runs, each a legend label
/// and the run's directory (its `growth.csv`), with McNally et al.'s
/// reference solution, into the PNG `out`.
pub fn plot_mode_growth(
    title: &str,
    runs: &[(String, PathBuf)],
    out: &Path,
) -> Result<(), PlotError> {
    let mut series = Vec::new();
    for (label, dir) in runs {
        let path = dir.join("growth.csv");
        let rows = sph_sim::read_growth(&path).map_err(|source| PlotError::Io {
            path: path.clone(),
            source,
        })?;
        let points: Option<Vec<(f64, f64)>> = rows
            .iter()
            .map(|r| Some((r.time, r.get("mode")?)))
            .collect();
        let Some(points) = points.filter(|p| !p.is_empty()) else {
            return Err(PlotError::Format {
                path,
                message: "no rows with a column `mode` (is it a kelvin_helmholtz run's \
                          growth.csv?)"
                    .into(),
            });
        };
        series.push(Series {
            label: label.clone(),
            points,
        });
    }
    let reference = Series {
        label: "reference (McNally et al. 2012: Pencil Code, 4096^2)".to_owned(),
        points: sph_setups::KelvinHelmholtz::reference_mode(),
    };
    plot_lines(
        title,
        ("t", "mode amplitude M"),
        &series,
        Some(&reference),
        out,
    )
}

/// One line of a convergence plot: a label and `(resolution, error)` points.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The legend entry.
    pub label: String,
    /// `(resolution, L1 error)`, in order of resolution.
    pub points: Vec<(f64, f64)>,
}

/// Error against resolution on log-log axes, one line per series (with a
/// first-order slope for reference), into the PNG `out`; `quantity` names
/// the error on the y axis.
pub fn plot_convergence(
    title: &str,
    quantity: &str,
    series: &[Series],
    out: &Path,
) -> Result<(), PlotError> {
    register()?;
    let all = series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for &(x, y) in all.filter(|p| p.0 > 0.0 && p.1 > 0.0) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !(x1 > 0.0 && y1 > 0.0) {
        return Err(PlotError::Draw("no positive points to plot".into()));
    }
    let temporary = temporary_name(out);
    {
        let root = BitMapBackend::new(&temporary, (1000, 750)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        // Drawn in log10 coordinates on linear axes, labelled with the values
        // (plotters' log axes label a range within one decade too sparsely).
        let (lx0, lx1) = ((x0 / 1.2).log10(), (x1 * 1.2).log10());
        let (ly0, ly1) = ((y0 / 1.5).log10(), (y1 * 1.5).log10());
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FAMILY, 24))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(lx0..lx1, ly0..ly1)
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .x_labels(8)
            .y_labels(10)
            .x_label_formatter(&|x| format!("{:.0}", 10f64.powf(*x)))
            .y_label_formatter(&|y| format!("{:.2e}", 10f64.powf(*y)))
            .x_desc("resolution (particles per unit length; log scale)")
            .y_desc(format!("{quantity} (log scale)"))
            .label_style((FAMILY, 15))
            .axis_desc_style((FAMILY, 17))
            .draw()
            .map_err(draw_error)?;
        let log = |(x, y): (f64, f64)| (x.log10(), y.log10());
        // First order through the first series' first point.
        if let Some(&(xa, ya)) = series.first().and_then(|s| s.points.first()) {
            let slope = [log((xa, ya * 1.3)), log((x1, ya * 1.3 * xa / x1))];
            chart
                .draw_series(LineSeries::new(slope, BLACK.mix(0.5).stroke_width(1)))
                .map_err(draw_error)?
                .label("first order")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.5)));
        }
        for (k, s) in series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            let points: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0 > 0.0 && p.1 > 0.0)
                .map(log)
                .collect();
            draw_marked_line(&mut chart, points, &s.label, colour, 4)?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        root.present().map_err(draw_error)?;
    }
    crate::rename_into_place(&temporary, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sod(sets: &[&str]) -> Config {
        let mut doc: toml::Table = sph_io::presets::preset("sod")
            .unwrap()
            .toml
            .parse()
            .unwrap();
        for s in sets {
            sph_io::apply_override(&mut doc, s).unwrap();
        }
        parse_config(&toml::to_string(&doc).unwrap()).unwrap()
    }

    #[test]
    fn overlaid_runs_are_labelled_by_what_differs() {
        let (a, b) = (
            sod(&[]),
            sod(&["scheme.kind=\"gsph\"", "problem.resolution=200"]),
        );
        let (pa, pb) = (Path::new("a"), Path::new("b"));
        let labels = overlay_labels(&[(pa, &a), (pb, &b)]).unwrap();
        // (gsph's default integrator is the notes' one: a difference too.)
        assert_eq!(
            labels,
            [
                "resolution 400.0, kind sph, integrator leapfrog",
                "resolution 200.0, kind gsph, integrator notes"
            ]
        );
        assert_eq!(
            overlay_labels(&[(pa, &a), (pb, &a)]).unwrap(),
            ["run 1", "run 2"]
        );
    }

    #[test]
    fn runs_of_different_problems_are_not_overlaid() {
        let (a, b) = (sod(&[]), sod(&["problem.left.p=2"]));
        let e = overlay_labels(&[(Path::new("a"), &a), (Path::new("b"), &b)]).unwrap_err();
        assert!(e.to_string().contains("problem.left.p"), "{e}");
    }

    #[test]
    fn times_are_printed_short() {
        assert_eq!(short(0.2), "0.2");
        assert_eq!(short(0.012), "0.012");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(5.736644753619517e-2), "0.057366");
        assert_eq!(short(3.0e-6), "3.00000e-6");
    }
}

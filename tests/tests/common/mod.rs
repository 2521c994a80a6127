//! Helpers shared by the end-to-end tests: a preset with `--set`-style
//! overrides, run through `sph_sim::run` as `sph-run run` does.

use sph_io::{Config, apply_override, parse_config, presets};
use std::path::PathBuf;

/// The preset `problem` with the overrides `sets` (`KEY=VALUE`, TOML values).
pub(crate) fn config<S: AsRef<str>>(problem: &str, sets: &[S]) -> Config {
    let mut doc: toml::Table = presets::preset(problem).unwrap().toml.parse().unwrap();
    for s in sets {
        apply_override(&mut doc, s.as_ref()).unwrap();
    }
    parse_config(&toml::to_string(&doc).unwrap()).unwrap()
}

/// A fresh output directory for this test process, named after the run.
pub(crate) fn out_dir(name: &str) -> PathBuf {
    let name = name.replace(['=', '.', '"', '{', '}', '[', ']', ',', ' '], "_");
    let dir = std::env::temp_dir().join(format!("sph-tests-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs `problem` with `sets` into a fresh directory.
pub(crate) fn run<S: AsRef<str>>(
    problem: &str,
    sets: &[S],
) -> (Config, PathBuf, sph_sim::RunSummary) {
    let joined: Vec<&str> = sets.iter().map(AsRef::as_ref).collect();
    let dir = out_dir(&format!("{problem}-{}", joined.join("-")));
    let config = config(problem, sets);
    let summary = sph_sim::run(&config, &dir, &mut ()).unwrap();
    (config, dir, summary)
}

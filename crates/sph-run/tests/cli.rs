//! The command-line contract: `list`, `show`, `run`, exit statuses and
//! messages.

use std::path::PathBuf;
use std::process::{Command, Output};

fn sph_run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sph-run"))
        .args(args)
        .output()
        .unwrap()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sph-run-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn list_names_every_preset() {
    let out = sph_run(&["list"]);
    assert!(out.status.success());
    let stdout = text(&out.stdout);
    for p in sph_io::presets::PRESETS {
        assert!(stdout.contains(p.name), "{stdout}");
    }
}

#[test]
fn show_prints_a_document_that_run_accepts_unchanged() {
    let dir = temp("show");
    std::fs::create_dir_all(&dir).unwrap();
    let out = sph_run(&["show", "sod"]);
    assert!(out.status.success());
    let file = dir.join("mysod.toml");
    std::fs::write(&file, &out.stdout).unwrap();
    let run = sph_run(&[
        "run",
        file.to_str().unwrap(),
        "--set",
        "problem.resolution=50",
        "--quiet",
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let stdout = text(&run.stdout);
    assert!(stdout.contains("L1 errors"), "{stdout}");
    assert!(
        stdout.contains("density") && stdout.contains("pressure"),
        "{stdout}"
    );
    assert!(dir.join("out/config.toml").exists());
}

#[test]
fn a_run_with_threads_and_overrides_finishes() {
    let dir = temp("threads");
    let out = sph_run(&[
        "run",
        "blast",
        "--set",
        "problem.resolution=60",
        "--set",
        "scheme.kind=\"gradh-sph\"",
        "--threads",
        "1",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("scheme gradh-sph"));
}

#[test]
fn plot_draws_the_last_snapshot_and_rejects_a_missing_one() {
    let dir = temp("plot");
    let out = sph_run(&[
        "run",
        "sod",
        "--set",
        "problem.resolution=50",
        "--quiet",
        "--plot",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let png = std::fs::read(dir.join("plot_0004.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "a PNG file");
    assert!(png.len() > 20_000, "a drawn figure, not a blank one");
    let overlay = dir.join("both.png");
    let out = sph_run(&[
        "plot",
        dir.to_str().unwrap(),
        dir.to_str().unwrap(),
        "--snapshot",
        "2",
        "--label",
        "a",
        "--label",
        "b",
        "--out",
        overlay.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(overlay.exists());
    let out = sph_run(&["plot", dir.to_str().unwrap(), "--snapshot", "9"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("no snapshot 9; valid are 0 to 4"),
        "{}",
        text(&out.stderr)
    );
}

/// Bad input: status 2, a message naming the problem, no panic.
fn assert_bad_input(args: &[&str], expected: &str) {
    let out = sph_run(args);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(stderr.contains(expected), "{args:?}: {stderr}");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"),
        "{args:?}: {stderr}"
    );
}

#[test]
fn bad_input_exits_with_status_2_and_names_the_key() {
    assert_bad_input(&["run", "nosuchproblem"], "sod");
    assert_bad_input(&["show", "nosuchproblem"], "blast");
    assert_bad_input(&["run", "sod", "--set", "eos.gamma=1"], "eos.gamma");
    assert_bad_input(
        &["run", "sod", "--set", "problem.left.rho=-1"],
        "problem.left.rho",
    );
    assert_bad_input(
        &["run", "sod", "--set", "scheme.kernel=cubic"],
        "wendland-c2",
    );
    assert_bad_input(&["run", "sod", "--set", "scheme.kind=sph2"], "gradh-sph");
    assert_bad_input(&["run", "sod", "--set", "scheme.colour=1"], "colour");
    assert_bad_input(&["run", "sod", "--set", "time.t_end=\"x\""], "t_end");
    assert_bad_input(&["run", "sod", "--set", "garbage"], "KEY=VALUE");
    assert_bad_input(&["run", "sod", "--threads", "0"], "--threads");
    assert_bad_input(&["run", "/nonexistent/file.toml"], "cannot read");
    assert_bad_input(&["frobnicate"], "frobnicate");
}

#[test]
fn a_failed_run_exits_with_status_1_after_writing_its_state() {
    // Without viscosity at the largest Courant factor the blast's particles
    // interpenetrate and the time step collapses within a few steps.
    let dir = temp("fail");
    let out = sph_run(&[
        "run",
        "blast",
        "--set",
        "time.cfl=1",
        "--set",
        "scheme.viscosity.kind=none",
        "--set",
        "problem.right.p=0",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("step") && stderr.contains("snapshot_0001.csv"),
        "{stderr}"
    );
    assert!(dir.join("snapshot_0001.csv").exists());
}

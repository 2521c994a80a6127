//! `cargo xtask bench`: the end-to-end throughput benchmark and the
//! criterion benchmarks of every crate.
//!
//! - `bench throughput [OPTIONS]`: particle-updates per second of whole
//!   steps (`crates/sph-sim/benches/throughput.rs`, whose options pass
//!   through: `--quick`, `--problems`, `--schemes`, `--kernels`, `--sizes`,
//!   `--threads`, `--steps`, `--markdown FILE`).
//! - `bench criterion [--quick] [FILTER]`: the kernel, neighbour-search and
//!   pass benchmarks.
//! - `bench [--quick]`: both.

use crate::cargo;

const THROUGHPUT: [&str; 6] = [
    "bench",
    "--locked",
    "-p",
    "sph-sim",
    "--bench",
    "throughput",
];

pub(crate) fn run(args: &[String]) -> Result<(), String> {
    match args.first().map(String::as_str) {
        Some("throughput") => throughput(&args[1..]),
        Some("criterion") => criterion(&args[1..]),
        _ => {
            for arg in args {
                if arg != "--quick" {
                    return Err(format!(
                        "bench: unknown option `{arg}` (valid: --quick; or `bench throughput \
                         [OPTIONS]`, `bench criterion [--quick] [FILTER]`)"
                    ));
                }
            }
            throughput(args)?;
            criterion(args)
        }
    }
}

fn throughput(args: &[String]) -> Result<(), String> {
    let mut cmd: Vec<&str> = THROUGHPUT.to_vec();
    cmd.push("--");
    cmd.extend(args.iter().map(String::as_str));
    cargo(&cmd)
}

fn criterion(args: &[String]) -> Result<(), String> {
    let mut quick = false;
    let mut filter = None;
    for arg in args {
        match arg.as_str() {
            "--quick" => quick = true,
            s if s.starts_with('-') => {
                return Err(format!(
                    "bench criterion: unknown option `{s}` (valid: --quick, a name filter)"
                ));
            }
            s => filter = Some(s),
        }
    }
    // The throughput harness is not a criterion benchmark: its package is
    // left out here.
    let mut cmd = vec![
        "bench",
        "--workspace",
        "--exclude",
        "sph-sim",
        "--locked",
        "--",
    ];
    if quick {
        cmd.extend(["--warm-up-time", "0.5", "--measurement-time", "2"]);
    }
    if let Some(f) = filter {
        cmd.push(f);
    }
    cargo(&cmd)
}

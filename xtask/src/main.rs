//! Project automation, run as `cargo xtask <command>` (matklad's xtask pattern).
//!
//! - `test-suite`: every check CI runs: formatting, clippy with warnings as
//!   errors, and every test of the workspace.
//! - `bench`: the end-to-end throughput benchmark and the criterion
//!   benchmarks.
//! - `validate`: the validation suite (`crates/sph-validate`), release build.

mod bench;
mod test_suite;
mod validate;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

const HELP: &str = "\
cargo xtask <command>

commands:
  test-suite                      format check, clippy -D warnings, all tests,
                                  the benchmarks' correctness checks
  bench [--quick]                 the throughput benchmark, then the criterion ones
  bench throughput [OPTIONS]      particle-updates per second of whole 3D steps, per
                                  scheme, size and thread count (--quick: N up to 1e5;
                                  --problems, --schemes, --kernels, --sizes, --threads,
                                  --steps, --markdown FILE)
  bench criterion [--quick] [FILTER]
                                  kernel, neighbour-search and pass benchmarks
  bench --peer pysph [OPTIONS]    this code and PySPH (installed into target/pysph-env)
                                  on the same particles of the 3D uniform box, side by
                                  side (--quick: N 1e4; --sizes, --threads, --steps,
                                  --repeats, --markdown FILE)
  validate [--quick|--full] [--record]
                                  every scheme against exact solutions, with
                                  thresholds and a report (quick: in test-suite;
                                  full: writes docs/validation/)
  help                            this message
";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("test-suite") => test_suite::run(&args[1..]),
        Some("bench") => bench::run(&args[1..]),
        Some("validate") => validate::run(&args[1..]),
        Some("help" | "--help" | "-h") | None => {
            print!("{HELP}");
            Ok(())
        }
        Some(other) => Err(format!("unknown command `{other}`\n\n{HELP}")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("xtask: {message}");
            ExitCode::FAILURE
        }
    }
}

/// The workspace root (the parent of this crate's folder).
fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_path_buf()
}

/// Runs `cargo <args>` in the workspace root, echoing the command; an error
/// names the step that failed.
fn cargo(args: &[&str]) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    println!("\n==> cargo {}", args.join(" "));
    let status = Command::new(&cargo)
        .args(args)
        .current_dir(project_root())
        .status()
        .map_err(|e| format!("could not start `{cargo}`: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("`cargo {}` failed ({status})", args.join(" ")))
    }
}

//! `cargo xtask test-suite`: the one command that checks everything.

use crate::cargo;

pub(crate) fn run(args: &[String]) -> Result<(), String> {
    if let Some(other) = args.first() {
        return Err(format!(
            "test-suite: unknown option `{other}` (it takes none yet)"
        ));
    }
    let started = std::time::Instant::now();
    cargo(&["fmt", "--all", "--", "--check"])?;
    cargo(&[
        "clippy",
        "--workspace",
        "--all-targets",
        "--locked",
        "--",
        "-D",
        "warnings",
    ])?;
    cargo(&["test", "--workspace", "--locked"])?;
    // The benchmarks must keep compiling and their correctness checks hold:
    // `cargo test --benches` runs each benchmark once, without timing.
    cargo(&["test", "--workspace", "--locked", "--benches"])?;
    // The validation suite at its quick size, in release mode.
    crate::validate::run(&["--quick".to_owned()])?;
    println!(
        "\ntest-suite: all checks passed in {:.0} s",
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

//! `cargo xtask validate [--quick | --full] [--record]`: builds and runs
//! `sph-validate` in release mode (the validation runs are long in debug).

use crate::cargo;

pub(crate) fn run(args: &[String]) -> Result<(), String> {
    for a in args {
        if !["--quick", "--full", "--record"].contains(&a.as_str()) {
            return Err(format!(
                "validate: unknown option `{a}`; valid: --quick (default), --full, --record"
            ));
        }
    }
    let mut command = vec!["run", "--release", "--locked", "-p", "sph-validate", "--"];
    command.extend(args.iter().map(String::as_str));
    cargo(&command)
}

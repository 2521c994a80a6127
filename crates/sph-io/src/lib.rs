//! Input and output: the run configuration (TOML, every value checked), the
//! built-in problems, `--set` overrides, and the files of the output
//! contract (`config.toml`, `snapshot_NNNN.csv`, `.vtu`, and `.h5` in
//! SWIFT's layout, `diagnostics.csv`), each
//! written under a temporary name and renamed into place.

mod config;
mod output;
pub mod presets;
mod swift;

pub use config::{
    CflLengthConfig, CheckpointEvery, ConductionConfig, ConductionSignalConfig, Config,
    ConfigError, EosConfig, Format, GsphConfig, Integrator, InterfaceConfig, InterpolationConfig,
    NeighbourConfig, OutputConfig, ProblemConfig, ReconstructionConfig, RiemannSolverConfig,
    SchemeConfig, SearchConfig, SmoothingLengthMode, TimeConfig, ViscosityConfig, ViscosityKind,
    ViscositySwitchConfig, apply_override, parse_config,
};
pub use output::{
    DiagnosticsRow, DiagnosticsWriter, flatten_parameters, parameter_record, write_atomically,
    write_csv_snapshot, write_vtu_snapshot,
};
pub use swift::{MetaValue, SnapshotInfo, write_hdf5_snapshot};

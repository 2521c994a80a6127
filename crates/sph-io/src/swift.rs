//! `snapshot_NNNN.h5` in SWIFT's snapshot layout (Schaller et al. 2024,
//! ApJS 271, 1; the layout of its `io_write_*` routines, as swiftsimio, yt
//! and pynbody read it), so that those readers open a snapshot with no
//! arguments (`tests/tests/interop.rs` loads each).
//!
//! The code units are cgs with every unit 1 (`U_L = 1 cm`, `U_M = 1 g`,
//! `U_t = 1 s`, `U_I = 1 A`, `U_T = 1 K`): the built-in problems are
//! dimensionless, so a reader shows their numbers unchanged, labelled `cm`,
//! `g`, `s`; a value read back converts to itself exactly.

use crate::output::{camel_case, id_order, write_atomically};
use hdf5_pure::{AttrValue, DatasetBuilder, FileBuilder, GroupBuilder};
use sph_core::{Particles, UnitExponents};
use std::io::{self, Write};
use std::path::Path;

/// SWIFT's particle types, gas first: the header's per-type arrays have
/// one entry each.
const PARTICLE_TYPES: [&str; 7] = [
    "Gas",
    "DarkMatter",
    "DarkMatterBackground",
    "Sinks",
    "Stars",
    "BlackHoles",
    "Neutrinos",
];

/// SWIFT's five unit names, in cgs.
const UNIT_NAMES: [&str; 5] = [
    "Unit mass in cgs (U_M)",
    "Unit length in cgs (U_L)",
    "Unit time in cgs (U_t)",
    "Unit current in cgs (U_I)",
    "Unit temperature in cgs (U_T)",
];

/// A value of a metadata record (`/HydroScheme`).
#[derive(Clone, Debug, PartialEq)]
pub enum MetaValue {
    /// A string attribute.
    Text(String),
    /// A length-1 `f64` array, as SWIFT writes numbers.
    Number(f64),
    /// A length-1 `i32` array.
    Integer(i32),
}

/// What a snapshot records besides the particles.
#[derive(Clone, Debug, PartialEq)]
pub struct SnapshotInfo {
    /// Simulation time.
    pub time: f64,
    /// The problem's name (`Header/RunName`).
    pub run_name: String,
    /// The box per axis, three values, none zero ([`SnapshotInfo::frame`]).
    pub box_size: [f64; 3],
    /// What is added to the problem's positions to put the box at
    /// `[0, BoxSize)` (`Header/Shift`; 0 on the unused axes).
    pub shift: [f64; 3],
    /// Whether each axis wraps (the unused ones count as periodic);
    /// positions on periodic axes are written wrapped into `[0, BoxSize)`.
    pub periodic: [bool; 3],
    /// The scheme's record for `/HydroScheme`: the scheme, the kernel, `eta`
    /// and the dissipation parameters.
    pub hydro_scheme: Vec<(String, MetaValue)>,
    /// The run's configuration as dotted keys and TOML values, as given
    /// (`/Parameters`; [`crate::flatten_parameters`]).
    pub parameters: Vec<(String, String)>,
}

impl SnapshotInfo {
    /// The box and the shift of a `D`-axis domain with these lower corners
    /// and sizes: the box has the domain's sizes on the used axes and the
    /// largest of them on the unused ones (readers that wrap coordinates
    /// periodically divide by every side), and the shift is `-lower` on the
    /// used axes.
    pub fn frame(lower: &[f64], size: &[f64]) -> ([f64; 3], [f64; 3]) {
        let largest = size.iter().copied().fold(0.0, f64::max);
        let mut box_size = [largest; 3];
        let mut shift = [0.0; 3];
        for (axis, (&lo, &side)) in lower.iter().zip(size).take(3).enumerate() {
            box_size[axis] = side;
            shift[axis] = -lo;
        }
        (box_size, shift)
    }
}

/// SWIFT's per-dataset attributes: the unit exponents (the `a` and `h`
/// exponents are 0, a run without cosmology), conversion factors of 1 (the
/// code units are cgs), the description and the unit expression.
fn dataset_attrs(ds: &mut DatasetBuilder, u: UnitExponents, description: &str) {
    let mut set = |name: &str, value| {
        ds.set_attr(name, value);
    };
    for (name, exponent) in [
        ("U_M exponent", u.mass),
        ("U_L exponent", u.length),
        ("U_t exponent", u.time),
        ("U_I exponent", 0),
        ("U_T exponent", 0),
        ("a-scale exponent", 0),
        ("h-scale exponent", 0),
    ] {
        set(name, AttrValue::F32Array(vec![f32::from(exponent)]));
    }
    for name in [
        "Conversion factor to CGS (not including cosmological corrections)",
        "Conversion factor to physical CGS (including cosmological corrections)",
    ] {
        set(name, AttrValue::F64Array(vec![1.0]));
    }
    set("Description", text(description));
    set(
        "Expression for physical CGS units",
        AttrValue::AsciiString(unit_expression(u)),
    );
    set(
        "Lossy compression filter",
        AttrValue::AsciiString("None".into()),
    );
    set("Value stored as physical", AttrValue::I32Array(vec![1]));
    set(
        "Property can be converted to comoving",
        AttrValue::I32Array(vec![0]),
    );
}

/// `U_M U_L^-3  [ g cm^-3 ]`, as SWIFT writes the unit of a density.
fn unit_expression(u: UnitExponents) -> String {
    let mut symbolic = Vec::new();
    let mut cgs = Vec::new();
    for (code, unit, e) in [
        ("U_M", "g", u.mass),
        ("U_L", "cm", u.length),
        ("U_t", "s", u.time),
    ] {
        match e {
            0 => {}
            1 => {
                symbolic.push(code.to_owned());
                cgs.push(unit.to_owned());
            }
            e => {
                symbolic.push(format!("{code}^{e}"));
                cgs.push(format!("{unit}^{e}"));
            }
        }
    }
    if symbolic.is_empty() {
        "[ - ] ".to_owned()
    } else {
        format!("{}  [ {} ] ", symbolic.join(" "), cgs.join(" "))
    }
}

/// An attribute holding one value in a length-1 array, as SWIFT writes
/// every number.
fn one_f64(v: f64) -> AttrValue {
    AttrValue::F64Array(vec![v])
}

fn one_i32(v: i32) -> AttrValue {
    AttrValue::I32Array(vec![v])
}

fn text(s: &str) -> AttrValue {
    AttrValue::AsciiString(s.to_owned())
}

fn group(file: &mut FileBuilder, name: &str, fill: impl FnOnce(&mut GroupBuilder)) {
    let mut g = file.create_group(name);
    fill(&mut g);
    file.add_group(g.finish());
}

/// `snapshot_NNNN.h5` in SWIFT's layout (see the module's documentation and
/// `docs/reading-snapshots.md`):
///
/// - `/Header`: `BoxSize` (3 values), `Time`, `Dimension`, `Redshift` 0,
///   `Scale-factor` 1, `Shift`, `Code` (`SWIFT`: the layout readers look
///   for), `RunName`, the per-type counts over SWIFT's seven particle types
///   (gas only), `MassTable` (zeros: masses are per particle),
///   `NumFilesPerSnapshot` 1, `OutputType` `FullVolume`; numbers as
///   length-1 arrays;
/// - `/Code` (`Code`, and `Code Version`: this program's), `/Units` and
///   `/InternalCodeUnits` (the five units, all 1: cgs), `/Cosmology`
///   (`Cosmological run` 0), `/Policy` (hydrodynamics only), `/HydroScheme`
///   ([`SnapshotInfo::hydro_scheme`]), `/Parameters` (the configuration, and
///   `InitialConditions:periodic`, SWIFT's name for whether the box wraps),
///   empty `/SubgridScheme`, `/GravityScheme` and `/StarsScheme`, and
///   `/Cells` describing one top-level cell that holds every particle;
/// - `/PartType0`: `Coordinates` (shifted by `Shift`, wrapped into the box
///   on periodic axes) and `Velocities` (N x 3, zero-padded below 3D),
///   `Masses`, `Densities`, `InternalEnergies`, `Pressures`,
///   `SmoothingLengths` (f64) and `ParticleIDs` (u64), in id order, then
///   the fields the scheme and its components declared
///   ([`Particles::extra`], in CamelCase: `viscosity_alpha` as
///   `ViscosityAlpha`); each with SWIFT's unit-exponent, conversion and
///   description attributes. In `D` dimensions a density is mass per
///   length^D and a pressure energy per length^D.
///
/// Written with the pure-Rust `hdf5-pure`, into memory, then atomically.
/// Nothing in the file depends on the wall clock, so a restarted run writes
/// the same bytes.
pub fn write_hdf5_snapshot<const D: usize>(
    path: &Path,
    particles: &Particles<D>,
    info: &SnapshotInfo,
) -> io::Result<()> {
    let order = id_order(particles);
    let n = order.len() as u64;
    let mut file = FileBuilder::new();
    let types = PARTICLE_TYPES.len();
    let per_type = |first: u64| -> Vec<u64> {
        let mut v = vec![0; types];
        v[0] = first;
        v
    };
    let low = |v: u64| (v & 0xffff_ffff) as u32;
    let high = |v: u64| (v >> 32) as u32;
    let dimension = D as i32;
    let periodic = info.periodic.iter().take(D).all(|&p| p);

    group(&mut file, "Header", |h| {
        h.set_attr("BoxSize", AttrValue::F64Array(info.box_size.to_vec()));
        h.set_attr("Time", one_f64(info.time));
        h.set_attr("Dimension", one_i32(dimension));
        h.set_attr("Redshift", one_f64(0.0));
        h.set_attr("Scale-factor", one_f64(1.0));
        h.set_attr("Shift", AttrValue::F64Array(info.shift.to_vec()));
        h.set_attr("Code", text("SWIFT"));
        h.set_attr("RunName", text(&info.run_name));
        h.set_attr(
            "NumPart_ThisFile",
            AttrValue::I64Array(per_type(n).iter().map(|&v| v as i64).collect()),
        );
        h.set_attr(
            "NumPart_Total",
            AttrValue::U32Array(per_type(n).into_iter().map(low).collect()),
        );
        h.set_attr(
            "NumPart_Total_HighWord",
            AttrValue::U32Array(per_type(n).into_iter().map(high).collect()),
        );
        h.set_attr("MassTable", AttrValue::F64Array(vec![0.0; types]));
        h.set_attr("Flag_Entropy_ICs", AttrValue::I32Array(vec![0; types]));
        h.set_attr("NumPartTypes", one_i32(types as i32));
        h.set_attr(
            "PartTypeNames",
            AttrValue::AsciiStringArray(PARTICLE_TYPES.map(str::to_owned).to_vec()),
        );
        h.set_attr(
            "CanHaveTypes",
            AttrValue::I32Array(per_type(1).iter().map(|&v| v as i32).collect()),
        );
        h.set_attr("NumFilesPerSnapshot", one_i32(1));
        h.set_attr("ThisFile", one_i32(0));
        h.set_attr("Virtual", one_i32(0));
        h.set_attr("OutputType", text("FullVolume"));
        h.set_attr("SelectOutput", text("Default"));
    });
    group(&mut file, "Code", |c| {
        c.set_attr("Code", text("SWIFT"));
        c.set_attr(
            "Code Version",
            text(&format!(
                "sph-run {} (SWIFT's snapshot layout)",
                env!("CARGO_PKG_VERSION")
            )),
        );
    });
    for name in ["Units", "InternalCodeUnits"] {
        group(&mut file, name, |u| {
            for unit in UNIT_NAMES {
                u.set_attr(unit, one_f64(1.0));
            }
        });
    }
    group(&mut file, "Cosmology", |c| {
        c.set_attr("Cosmological run", one_i32(0));
        c.set_attr("Redshift", one_f64(0.0));
        c.set_attr("Scale-factor", one_f64(1.0));
    });
    group(&mut file, "Policy", |p| {
        for (name, on) in [
            ("hydro", 1),
            ("self gravity", 0),
            ("external potential", 0),
            ("cosmological integration", 0),
        ] {
            p.set_attr(name, one_i32(on));
        }
    });
    group(&mut file, "HydroScheme", |s| {
        s.set_attr("Dimension", one_i32(dimension));
        for (name, value) in &info.hydro_scheme {
            s.set_attr(
                name,
                match value {
                    MetaValue::Text(t) => text(t),
                    MetaValue::Number(v) => one_f64(*v),
                    MetaValue::Integer(v) => one_i32(*v),
                },
            );
        }
    });
    group(&mut file, "Parameters", |p| {
        for (key, value) in &info.parameters {
            p.set_attr(key, text(value));
        }
        p.set_attr(
            "InitialConditions:periodic",
            text(if periodic { "1" } else { "0" }),
        );
    });
    for name in ["SubgridScheme", "GravityScheme", "StarsScheme"] {
        group(&mut file, name, |_| {});
    }
    // One top-level cell holding every particle, for readers that select
    // regions by cell (swiftsimio's masks, pynbody's regions).
    let mut cells = file.create_group("Cells");
    cells
        .create_dataset("Centres")
        .with_f64_data(&info.box_size.map(|s| 0.5 * s))
        .with_shape(&[1, 3]);
    let mut meta = cells.create_group("Meta-data");
    meta.set_attr("dimension", AttrValue::I32Array(vec![1, 1, 1]));
    meta.set_attr("size", AttrValue::F64Array(info.box_size.to_vec()));
    meta.set_attr("nr_cells", one_i32(1));
    cells.add_group(meta.finish());
    for (name, value) in [("Counts", n as i64), ("OffsetsInFile", 0)] {
        let mut g = cells.create_group(name);
        g.create_dataset("PartType0").with_i64_data(&[value]);
        cells.add_group(g.finish());
    }
    let mut files = cells.create_group("Files");
    files.create_dataset("PartType0").with_i32_data(&[0]);
    cells.add_group(files.finish());
    file.add_group(cells.finish());

    let position = |i: usize, a: usize| -> f64 {
        if a >= D {
            return 0.0;
        }
        let x = particles.position[i][a] + info.shift[a];
        let side = info.box_size[a];
        match info.periodic[a] {
            // x was in [lower, upper); the sum may round onto either end.
            true if x >= side => x - side,
            true if x < 0.0 => x + side,
            _ => x,
        }
    };
    let coordinates: Vec<f64> = order
        .iter()
        .flat_map(|&i| (0..3).map(move |a| position(i, a)))
        .collect();
    let velocities: Vec<f64> = order
        .iter()
        .flat_map(|&i| (0..3).map(move |a| if a < D { particles.velocity[i][a] } else { 0.0 }))
        .collect();
    let scalar = |v: &[f64]| -> Vec<f64> { order.iter().map(|&i| v[i]).collect() };
    let d = D as i8;
    let dims = UnitExponents::new;
    let mut gas = file.create_group("PartType0");
    for (name, values, (unit, description)) in [
        (
            "Coordinates",
            &coordinates,
            (
                dims(0, 1, 0),
                "Positions of the particles, shifted by Header/Shift into the box [0, BoxSize); the problem's frame is Coordinates - Shift",
            ),
        ),
        (
            "Velocities",
            &velocities,
            (dims(0, 1, -1), "Velocities of the particles"),
        ),
    ] {
        let ds = gas
            .create_dataset(name)
            .with_f64_data(values)
            .with_shape(&[n, 3]);
        dataset_attrs(ds, unit, description);
    }
    for (name, values, (unit, description)) in [
        (
            "Masses",
            &particles.mass,
            (dims(1, 0, 0), "Masses of the particles"),
        ),
        (
            "Densities",
            &particles.density,
            (
                dims(1, -d, 0),
                "SPH densities (mass per length^D in D dimensions)",
            ),
        ),
        (
            "InternalEnergies",
            &particles.internal_energy,
            (dims(0, 2, -2), "Specific internal energies u"),
        ),
        (
            "Pressures",
            &particles.pressure,
            (
                dims(1, 2 - d, -2),
                "Pressures (energy per length^D in D dimensions)",
            ),
        ),
        (
            "SmoothingLengths",
            &particles.smoothing_length,
            (
                dims(0, 1, 0),
                "Smoothing lengths h; the kernel's support radius is h times HydroScheme/Kernel support in units of h",
            ),
        ),
    ] {
        let ds = gas.create_dataset(name).with_f64_data(&scalar(values));
        dataset_attrs(ds, unit, description);
    }
    for field in particles.extra.written() {
        let ds = gas
            .create_dataset(&camel_case(&field.name))
            .with_f64_data(&scalar(&field.values));
        dataset_attrs(ds, field.unit, &field.description);
    }
    let ids: Vec<u64> = order.iter().map(|&i| particles.id[i]).collect();
    let ds = gas.create_dataset("ParticleIDs").with_u64_data(&ids);
    dataset_attrs(
        ds,
        UnitExponents::NONE,
        "Unique identifiers of the particles",
    );
    file.add_group(gas.finish());

    let bytes = file
        .finish()
        .map_err(|e| io::Error::other(format!("HDF5 encoding failed: {e}")))?;
    write_atomically(path, |out| out.write_all(&bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frame_puts_the_box_at_the_origin_with_no_zero_side() {
        let (box_size, shift) = SnapshotInfo::frame(&[-0.5, -0.25], &[1.0, 0.5]);
        assert_eq!(box_size, [1.0, 0.5, 1.0]);
        assert_eq!(shift, [0.5, 0.25, 0.0]);
    }

    #[test]
    fn unit_expressions_read_as_swift_writes_them() {
        assert_eq!(
            unit_expression(UnitExponents::new(1, -3, 0)),
            "U_M U_L^-3  [ g cm^-3 ] "
        );
        assert_eq!(unit_expression(UnitExponents::NONE), "[ - ] ");
        assert_eq!(
            unit_expression(UnitExponents::new(0, 1, -1)),
            "U_L U_t^-1  [ cm s^-1 ] "
        );
    }
}

//! The files of the output contract, written atomically.

use sph_core::Particles;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// Writes `path` by writing `path.tmp` first and renaming it into place, so
/// that no reader ever sees half a file.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    {
        let mut out = BufWriter::new(File::create(&tmp)?);
        write(&mut out)?;
        out.flush()?;
        out.get_ref().sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// The particle indices in id order (every snapshot format lists them so).
pub(crate) fn id_order<const D: usize>(particles: &Particles<D>) -> Vec<usize> {
    let mut order: Vec<usize> = (0..particles.len()).collect();
    order.sort_unstable_by_key(|&i| particles.id[i]);
    order
}

/// A TOML document as `(dotted key, TOML value)` pairs, tables flattened,
/// in key order: `("scheme.kind", "gsph")`, `("time.t_end", 0.2)`.
pub fn flatten_parameters(table: &toml::Table) -> Vec<(String, toml::Value)> {
    fn walk(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
        for (key, value) in table {
            let name = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            match value {
                toml::Value::Table(inner) => walk(&name, inner, out),
                other => out.push((name, other.clone())),
            }
        }
    }
    let mut out = Vec::new();
    walk("", table, &mut out);
    out
}

/// The record of a configuration that the HDF5 snapshots keep in
/// `/Parameters`: every key of the `resolved` configuration (defaults
/// included), each with its value as `given` where the user's document set
/// it (`resolution = 16` stays `16`, not the resolved `16.0`), written as
/// in a parameter file: strings without quotes, everything else in TOML
/// (`"gsph"` as `gsph`, `[1.0, 0.0]` as `[1.0, 0.0]`).
pub fn parameter_record(
    resolved: &toml::Table,
    given: Option<&toml::Table>,
) -> Vec<(String, String)> {
    let given: std::collections::HashMap<String, toml::Value> = given
        .map(|g| flatten_parameters(g).into_iter().collect())
        .unwrap_or_default();
    flatten_parameters(resolved)
        .into_iter()
        .map(|(key, value)| {
            let value = given.get(&key).unwrap_or(&value);
            let text = match value {
                toml::Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            (key, text)
        })
        .collect()
}

/// `snapshot_NNNN.vtu`: a VTK XML unstructured grid (ASCII) for ParaView and
/// meshio, one vertex cell per particle, in id order: points (zero-padded
/// to 3D) and the point data `Velocity` (3 components), `Mass`, `Density`,
/// `InternalEnergy`, `Pressure`, `SmoothingLength`, the declared fields (in
/// CamelCase) and `ParticleID`, with the time as the field `TIME`. Values are written with round-trip precision.
pub fn write_vtu_snapshot<const D: usize>(
    path: &Path,
    particles: &Particles<D>,
    time: f64,
) -> io::Result<()> {
    let order = id_order(particles);
    let n = order.len();
    write_atomically(path, |out| {
        let vectors = |out: &mut BufWriter<File>, v: &[sph_core::Vector<D>]| -> io::Result<()> {
            for &i in &order {
                let c = |a: usize| if a < D { v[i][a] } else { 0.0 };
                writeln!(out, "{:e} {:e} {:e}", c(0), c(1), c(2))?;
            }
            Ok(())
        };
        writeln!(out, r#"<?xml version="1.0"?>"#)?;
        writeln!(
            out,
            r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#
        )?;
        writeln!(out, "<UnstructuredGrid>")?;
        writeln!(
            out,
            r#"<FieldData><DataArray type="Float64" Name="TIME" NumberOfTuples="1" format="ascii">{time:e}</DataArray></FieldData>"#
        )?;
        writeln!(out, r#"<Piece NumberOfPoints="{n}" NumberOfCells="{n}">"#)?;
        writeln!(
            out,
            r#"<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">"#
        )?;
        vectors(out, &particles.position)?;
        writeln!(out, "</DataArray></Points>")?;
        writeln!(out, "<Cells>")?;
        writeln!(
            out,
            r#"<DataArray type="Int64" Name="connectivity" format="ascii">"#
        )?;
        for k in 0..n {
            writeln!(out, "{k}")?;
        }
        writeln!(out, "</DataArray>")?;
        writeln!(
            out,
            r#"<DataArray type="Int64" Name="offsets" format="ascii">"#
        )?;
        for k in 1..=n {
            writeln!(out, "{k}")?;
        }
        writeln!(out, "</DataArray>")?;
        // VTK_VERTEX = 1.
        writeln!(
            out,
            r#"<DataArray type="UInt8" Name="types" format="ascii">"#
        )?;
        for _ in 0..n {
            writeln!(out, "1")?;
        }
        writeln!(out, "</DataArray>")?;
        writeln!(out, "</Cells>")?;
        writeln!(out, "<PointData>")?;
        writeln!(
            out,
            r#"<DataArray type="Float64" Name="Velocity" NumberOfComponents="3" format="ascii">"#
        )?;
        vectors(out, &particles.velocity)?;
        writeln!(out, "</DataArray>")?;
        let fixed = [
            ("Mass", &particles.mass),
            ("Density", &particles.density),
            ("InternalEnergy", &particles.internal_energy),
            ("Pressure", &particles.pressure),
            ("SmoothingLength", &particles.smoothing_length),
        ]
        .map(|(name, values)| (name.to_owned(), values));
        let declared = particles
            .extra
            .written()
            .map(|f| (camel_case(&f.name), &f.values));
        for (name, values) in fixed.into_iter().chain(declared) {
            writeln!(
                out,
                r#"<DataArray type="Float64" Name="{name}" format="ascii">"#
            )?;
            for &i in &order {
                writeln!(out, "{:e}", values[i])?;
            }
            writeln!(out, "</DataArray>")?;
        }
        writeln!(
            out,
            r#"<DataArray type="Int64" Name="ParticleID" format="ascii">"#
        )?;
        for &i in &order {
            writeln!(out, "{}", particles.id[i])?;
        }
        writeln!(out, "</DataArray>")?;
        writeln!(out, "</PointData>")?;
        writeln!(out, "</Piece>")?;
        writeln!(out, "</UnstructuredGrid>")?;
        writeln!(out, "</VTKFile>")
    })
}

/// `snapshot_NNNN.csv`: a header line, then
/// `id,x[,y,z],vx[,vy,vz],mass,rho,u,p,h` and the declared fields
/// ([`Particles::extra`], by name) per particle, in id order.
pub fn write_csv_snapshot<const D: usize>(path: &Path, particles: &Particles<D>) -> io::Result<()> {
    const AXES: [&str; 3] = ["x", "y", "z"];
    write_atomically(path, |out| {
        let mut header = vec!["id".to_owned()];
        header.extend(AXES[..D].iter().map(|a| (*a).to_owned()));
        header.extend(AXES[..D].iter().map(|a| format!("v{a}")));
        header.extend(["mass", "rho", "u", "p", "h"].map(str::to_owned));
        header.extend(particles.extra.written().map(|f| f.name.clone()));
        writeln!(out, "{}", header.join(","))?;
        for i in id_order(particles) {
            write!(out, "{}", particles.id[i])?;
            for a in 0..D {
                write!(out, ",{:e}", particles.position[i][a])?;
            }
            for a in 0..D {
                write!(out, ",{:e}", particles.velocity[i][a])?;
            }
            write!(
                out,
                ",{:e},{:e},{:e},{:e},{:e}",
                particles.mass[i],
                particles.density[i],
                particles.internal_energy[i],
                particles.pressure[i],
                particles.smoothing_length[i]
            )?;
            for field in particles.extra.written() {
                write!(out, ",{:e}", field.values[i])?;
            }
            writeln!(out)?;
        }
        Ok(())
    })
}

/// `viscosity_alpha` as `ViscosityAlpha`: the dataset name of a declared
/// field in the HDF5 and VTU snapshots.
pub(crate) fn camel_case(name: &str) -> String {
    name.split('_')
        .map(|part| {
            let mut chars = part.chars();
            chars.next().map_or(String::new(), |first| {
                first.to_uppercase().chain(chars).collect()
            })
        })
        .collect()
}

/// One row of `diagnostics.csv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiagnosticsRow {
    /// Step number (0 for the initial state).
    pub step: u64,
    /// Simulation time.
    pub time: f64,
    /// The step that led here (0 for the initial state).
    pub dt: f64,
    /// Total mass.
    pub mass: f64,
    /// Total momentum, zero-padded to three components.
    pub momentum: [f64; 3],
    /// Total kinetic energy.
    pub kinetic: f64,
    /// Total internal energy.
    pub internal: f64,
}

impl DiagnosticsRow {
    /// The totals of a particle set.
    pub fn of<const D: usize>(step: u64, time: f64, dt: f64, p: &Particles<D>) -> Self {
        Self {
            step,
            time,
            dt,
            mass: p.total_mass(),
            momentum: p.total_momentum().to_padded3(),
            kinetic: p.kinetic_energy(),
            internal: p.thermal_energy(),
        }
    }

    /// Kinetic plus internal energy.
    pub fn total_energy(&self) -> f64 {
        self.kinetic + self.internal
    }
}

/// `diagnostics.csv`: `step,time,dt,mass,px,py,pz,e_kin,e_int,e_tot`, one row
/// per step. Rows are kept and the whole file is rewritten atomically on
/// [`flush`](Self::flush) (at outputs and at the end), so a reader always
/// sees complete rows.
#[derive(Debug)]
pub struct DiagnosticsWriter {
    path: std::path::PathBuf,
    text: String,
}

impl DiagnosticsWriter {
    /// A writer for `path` (nothing is written until the first flush).
    pub fn new(path: &Path) -> Self {
        Self {
            path: path.to_owned(),
            text: "step,time,dt,mass,px,py,pz,e_kin,e_int,e_tot\n".to_owned(),
        }
    }

    /// A writer that continues `text`, the rows a run had written (from a
    /// checkpoint).
    pub fn resume(path: &Path, text: String) -> Self {
        Self {
            path: path.to_owned(),
            text,
        }
    }

    /// The header and every row so far.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Appends a row.
    pub fn push(&mut self, r: &DiagnosticsRow) {
        use std::fmt::Write as _;
        let _ = writeln!(
            self.text,
            "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            r.step,
            r.time,
            r.dt,
            r.mass,
            r.momentum[0],
            r.momentum[1],
            r.momentum[2],
            r.kinetic,
            r.internal,
            r.total_energy()
        );
    }

    /// Writes every row so far.
    pub fn flush(&self) -> io::Result<()> {
        write_atomically(&self.path, |out| out.write_all(self.text.as_bytes()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parameter_record_keeps_given_values_and_every_resolved_key() {
        let given: toml::Table = "[problem]\nresolution = 16\nkind = \"sedov\"\n"
            .parse()
            .unwrap();
        let resolved: toml::Table =
            "[problem]\nresolution = 16.0\nkind = \"sedov\"\npressure = 1e-6\n[output]\nformats = [\"csv\"]\n"
                .parse()
                .unwrap();
        let record = parameter_record(&resolved, Some(&given));
        let get = |k: &str| {
            record
                .iter()
                .find(|(key, _)| key == k)
                .map(|(_, v)| v.as_str())
        };
        assert_eq!(get("problem.resolution"), Some("16"));
        assert_eq!(get("problem.kind"), Some("sedov"));
        // A default, not given: as the resolved configuration writes it.
        assert_eq!(get("problem.pressure"), Some("0.000001"));
        assert_eq!(get("output.formats"), Some("[\"csv\"]"));
        assert_eq!(record.len(), 4);
    }
}

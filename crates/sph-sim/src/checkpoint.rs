//! Checkpoints: everything a run needs to continue exactly as if it had
//! not stopped.
//!
//! A checkpoint holds the particles with every stored field (the leapfrog
//! kick reads the accelerations of the last force pass, and the next `h`
//! iteration starts from the stored `h`, so nothing is recomputed on
//! restart) and the per-particle fields that the scheme and its
//! dissipation declared (a time-dependent viscosity coefficient, ...), the
//! CFL time scales of the last force pass, time and step, the
//! output schedule, the diagnostics rows so far, the totals at the start,
//! and the resolved configuration it belongs to, and what decides the
//! neighbour lists ([`VerletState`]: the positions and radii of their last
//! build). The lists themselves are not stored but rebuilt from that state
//! on restart; without it a restart would rebuild them at once, from the
//! current positions, and the candidates (their order, and which particles
//! the density pass searches afresh) would differ, which changes the last
//! bits of the sums in 2D and 3D and then the next rebuild steps.
//!
//! File `checkpoint_SSSSSSSSSS.bin` (`S` the step), little-endian: the magic
//! `SPHCKPT4`, then the fields in [`Checkpoint::encode`]'s order, then an
//! FNV-1a 64-bit hash of everything before it. It is written under a
//! temporary name and renamed into place; the newest two are kept, so a
//! damaged newest file (a disk error) still leaves one to restart from.

use sph_core::{ExtraField, Particles, UnitExponents, Vector};
use sph_io::DiagnosticsRow;
use sph_neighbours::VerletState;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"SPHCKPT4";

/// A run's state between two steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint<const D: usize> {
    /// The particles, every field.
    pub particles: Particles<D>,
    /// The CFL time scales of the last force pass.
    pub cfl_time: Vec<f64>,
    /// The state of the force lists ([`crate::Simulation::list_state`]).
    pub lists: VerletState<D>,
    /// Simulation time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// The index of the next snapshot.
    pub snapshot_index: u64,
    /// The time of the next snapshot.
    pub next_output: f64,
    /// The totals at the start of the run (for the conservation summary).
    pub initial: DiagnosticsRow,
    /// `diagnostics.csv` up to this step.
    pub diagnostics: String,
    /// The resolved configuration of the run (`config.toml`).
    pub config: String,
    /// The configuration document as the user gave it (what the snapshots
    /// record in `/Parameters`), so that a restart writes the same.
    pub given: String,
}

/// Why a checkpoint could not be read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// Reading failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not a whole checkpoint of this kind.
    #[error("{path}: {reason}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The directory has none.
    #[error("{0}: no checkpoint_*.bin here to restart from")]
    None(PathBuf),
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

struct Writer(Vec<u8>);

impl Writer {
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64s(&mut self, v: &[f64]) {
        v.iter().for_each(|&x| self.f64(x));
    }
    fn vectors<const D: usize>(&mut self, v: &[Vector<D>]) {
        v.iter().for_each(|x| self.f64s(&x.0));
    }
    fn text(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| "truncated".to_owned())?;
        let slice = &self.bytes[self.at..end];
        self.at = end;
        Ok(slice)
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn len(&mut self) -> Result<usize, String> {
        let n = self.u64()?;
        usize::try_from(n)
            .ok()
            .filter(|&n| n <= self.bytes.len())
            .ok_or_else(|| format!("implausible length {n}"))
    }
    fn f64s(&mut self, n: usize) -> Result<Vec<f64>, String> {
        (0..n).map(|_| self.f64()).collect()
    }
    fn vectors<const D: usize>(&mut self, n: usize) -> Result<Vec<Vector<D>>, String> {
        (0..n)
            .map(|_| {
                let mut v = Vector::ZERO;
                for a in 0..D {
                    v[a] = self.f64()?;
                }
                Ok(v)
            })
            .collect()
    }
    fn text(&mut self) -> Result<String, String> {
        let n = self.len()?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|e| e.to_string())
    }
}

impl<const D: usize> Checkpoint<D> {
    /// The file's bytes, hash included.
    pub fn encode(&self) -> Vec<u8> {
        let p = &self.particles;
        let mut w = Writer(Vec::with_capacity(p.len() * (8 * (4 * D + 8)) + 1024));
        w.0.extend_from_slice(MAGIC);
        w.u64(D as u64);
        w.u64(p.len() as u64);
        w.f64(self.time);
        w.u64(self.step);
        w.u64(self.snapshot_index);
        w.f64(self.next_output);
        let r = &self.initial;
        w.u64(r.step);
        w.f64s(&[r.time, r.dt, r.mass]);
        w.f64s(&r.momentum);
        w.f64s(&[r.kinetic, r.internal]);
        p.id.iter().for_each(|&id| w.u64(id));
        w.vectors(&p.position);
        w.vectors(&p.velocity);
        for field in [
            &p.mass,
            &p.density,
            &p.internal_energy,
            &p.pressure,
            &p.sound_speed,
            &p.smoothing_length,
        ] {
            w.f64s(field);
        }
        w.vectors(&p.acceleration);
        w.f64s(&p.internal_energy_rate);
        // The declared fields: count, then name, description, unit
        // exponents, initial value, whether snapshots write it (one byte)
        // and N values each.
        w.u64(p.extra.len() as u64);
        for field in p.extra.iter() {
            w.text(&field.name);
            w.text(&field.description);
            let u = field.unit;
            w.0.extend_from_slice(&[u.mass, u.length, u.time].map(|e| e as u8));
            w.f64(field.initial);
            w.0.push(u8::from(field.written));
            w.f64s(&field.values);
        }
        w.u64(self.cfl_time.len() as u64);
        w.f64s(&self.cfl_time);
        let lists = &self.lists;
        w.u64(lists.rebuilds as u64);
        w.u64(lists.built_positions.len() as u64);
        w.vectors(&lists.built_positions);
        w.u64(lists.built_radii.len() as u64);
        w.f64s(&lists.built_radii);
        w.text(&self.diagnostics);
        w.text(&self.config);
        w.text(&self.given);
        let hash = fnv1a(&w.0);
        w.u64(hash);
        w.0
    }

    /// Reads back what [`encode`](Self::encode) wrote, checking the magic,
    /// the dimension and the hash.
    pub fn decode(bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() < MAGIC.len() + 8 || &bytes[..MAGIC.len()] != MAGIC {
            return Err("not a checkpoint (bad magic)".into());
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        if fnv1a(body) != u64::from_le_bytes(tail.try_into().expect("8 bytes")) {
            return Err("damaged (hash mismatch)".into());
        }
        let mut r = Reader {
            bytes: body,
            at: MAGIC.len(),
        };
        let dimension = r.u64()?;
        if dimension != D as u64 {
            return Err(format!("a {dimension}D checkpoint, not {D}D"));
        }
        let n = r.len()?;
        let time = r.f64()?;
        let step = r.u64()?;
        let snapshot_index = r.u64()?;
        let next_output = r.f64()?;
        let initial = DiagnosticsRow {
            step: r.u64()?,
            time: r.f64()?,
            dt: r.f64()?,
            mass: r.f64()?,
            momentum: [r.f64()?, r.f64()?, r.f64()?],
            kinetic: r.f64()?,
            internal: r.f64()?,
        };
        let id: Vec<u64> = (0..n).map(|_| r.u64()).collect::<Result<_, _>>()?;
        if id.iter().any(|&i| i >= n as u64) {
            return Err("particle ids are not 0..N".into());
        }
        // Pushed, so that the set's own bookkeeping (the next id) is that of
        // N particles; then every field as stored.
        let mut p = Particles::with_capacity(n);
        for _ in 0..n {
            p.push(Vector::ZERO, Vector::ZERO, 0.0, 0.0, 0.0);
        }
        p.id = id;
        p.position = r.vectors(n)?;
        p.velocity = r.vectors(n)?;
        p.mass = r.f64s(n)?;
        p.density = r.f64s(n)?;
        p.internal_energy = r.f64s(n)?;
        p.pressure = r.f64s(n)?;
        p.sound_speed = r.f64s(n)?;
        p.smoothing_length = r.f64s(n)?;
        p.acceleration = r.vectors(n)?;
        p.internal_energy_rate = r.f64s(n)?;
        let fields = r.len()?;
        for _ in 0..fields {
            let name = r.text()?;
            let description = r.text()?;
            let e = r.take(3)?;
            let unit = UnitExponents::new(e[0] as i8, e[1] as i8, e[2] as i8);
            let initial = r.f64()?;
            let written = r.take(1)?[0] != 0;
            let values = r.f64s(n)?;
            p.extra.insert(ExtraField {
                name,
                description,
                unit,
                initial,
                written,
                values,
            });
        }
        let m = r.len()?;
        let cfl_time = r.f64s(m)?;
        let rebuilds = r.u64()?;
        let built = r.len()?;
        let built_positions = r.vectors(built)?;
        let built = r.len()?;
        let built_radii = r.f64s(built)?;
        if built_radii.len() != built_positions.len()
            || !(built_positions.is_empty() || built_positions.len() == n)
        {
            return Err(format!(
                "neighbour-list state for {} positions and {} radii, with {n} particles",
                built_positions.len(),
                built_radii.len()
            ));
        }
        let lists = VerletState {
            built_positions,
            built_radii,
            rebuilds: usize::try_from(rebuilds).map_err(|e| e.to_string())?,
        };
        let diagnostics = r.text()?;
        let config = r.text()?;
        let given = r.text()?;
        if r.at != body.len() {
            return Err("trailing bytes".into());
        }
        Ok(Self {
            particles: p,
            cfl_time,
            lists,
            time,
            step,
            snapshot_index,
            next_output,
            initial,
            diagnostics,
            config,
            given,
        })
    }

    /// Writes `dir/checkpoint_SSSSSSSSSS.bin` atomically and removes all
    /// but the newest two checkpoints. Returns the path.
    pub fn write(&self, dir: &Path) -> std::io::Result<PathBuf> {
        let path = dir.join(format!("checkpoint_{:010}.bin", self.step));
        let bytes = self.encode();
        // A test hook: a pause halfway through the write, so that a test can
        // kill the process in the middle of it (tests/cli.rs).
        let pause = std::env::var("SPH_TEST_CHECKPOINT_PAUSE_MS")
            .ok()
            .and_then(|v| v.parse::<u64>().ok());
        sph_io::write_atomically(&path, |out| {
            use std::io::Write as _;
            let half = bytes.len() / 2;
            out.write_all(&bytes[..half])?;
            if let Some(ms) = pause {
                out.flush()?;
                std::thread::sleep(std::time::Duration::from_millis(ms));
            }
            out.write_all(&bytes[half..])
        })?;
        let mut all = checkpoints(dir)?;
        all.pop();
        all.pop();
        for old in all {
            let _ = std::fs::remove_file(old);
        }
        Ok(path)
    }

    /// The newest readable checkpoint in `dir` (an unreadable newer one is
    /// reported on stderr and skipped).
    pub fn newest(dir: &Path) -> Result<(PathBuf, Self), CheckpointError> {
        let io = |source| CheckpointError::Io {
            path: dir.to_owned(),
            source,
        };
        let all = checkpoints(dir).map_err(io)?;
        let mut last_error = None;
        for path in all.into_iter().rev() {
            let bytes = std::fs::read(&path).map_err(|source| CheckpointError::Io {
                path: path.clone(),
                source,
            })?;
            match Self::decode(&bytes) {
                Ok(c) => return Ok((path, c)),
                Err(reason) => {
                    eprintln!("warning: skipping {}: {reason}", path.display());
                    last_error = Some(CheckpointError::Invalid { path, reason });
                }
            }
        }
        Err(last_error.unwrap_or_else(|| CheckpointError::None(dir.to_owned())))
    }
}

/// The complete checkpoint files in `dir`, oldest first.
fn checkpoints(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut all: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("checkpoint_") && n.ends_with(".bin"))
        })
        .collect();
    all.sort();
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Checkpoint<2> {
        let mut p = Particles::<2>::new();
        for k in 0..5 {
            let x = Vector([k as f64 * 0.1, -0.3]);
            p.push(x, Vector([1.0, -2.0]), 0.5, 2.5 + k as f64, 0.2);
        }
        p.density = vec![1.0, 1.1, 1.2, 1.3, f64::MIN_POSITIVE];
        p.acceleration[2] = Vector([3.0, -0.0]);
        p.extra.insert(ExtraField {
            name: "viscosity_alpha".into(),
            description: "alpha".into(),
            unit: UnitExponents::PER_TIME,
            initial: 1.0,
            written: false,
            values: vec![0.1, 0.2, 0.3, 0.4, f64::NAN],
        });
        Checkpoint {
            cfl_time: vec![0.01; 5],
            lists: VerletState {
                built_positions: p.position.clone(),
                built_radii: vec![0.25; 5],
                rebuilds: 7,
            },
            time: 0.125,
            step: 42,
            snapshot_index: 3,
            next_output: 0.15,
            initial: DiagnosticsRow::of(0, 0.0, 0.0, &p),
            diagnostics: "step,time\n0,0e0\n".into(),
            config: "[problem]\n".into(),
            given: "[problem]\nresolution = 16\n".into(),
            particles: p,
        }
    }

    #[test]
    fn a_checkpoint_reads_back_bit_for_bit() {
        let c = sample();
        let back = Checkpoint::<2>::decode(&c.encode()).unwrap();
        // (NaN != NaN: the declared field is compared by bits.)
        let bits = |c: &Checkpoint<2>| -> Vec<u64> {
            c.particles
                .extra
                .get("viscosity_alpha")
                .unwrap()
                .iter()
                .map(|v| v.to_bits())
                .collect()
        };
        assert_eq!(bits(&back), bits(&c));
        let mut same = back.clone();
        same.particles.extra = c.particles.extra.clone();
        assert_eq!(bits(&same), bits(&c));
        let without = |mut c: Checkpoint<2>| {
            c.particles.extra = Default::default();
            c
        };
        assert_eq!(without(back.clone()), without(c.clone()));
        assert_eq!(
            back.particles.acceleration[2][1].to_bits(),
            (-0.0f64).to_bits()
        );
    }

    #[test]
    fn damaged_truncated_and_foreign_files_are_refused() {
        let bytes = sample().encode();
        let mut flipped = bytes.clone();
        flipped[100] ^= 1;
        assert!(
            Checkpoint::<2>::decode(&flipped)
                .unwrap_err()
                .contains("damaged")
        );
        assert!(Checkpoint::<2>::decode(&bytes[..bytes.len() / 2]).is_err());
        assert!(Checkpoint::<3>::decode(&bytes).unwrap_err().contains("2D"));
        assert!(Checkpoint::<2>::decode(b"hello").is_err());
    }

    #[test]
    fn the_newest_two_are_kept_and_a_damaged_newest_is_skipped() {
        let dir = std::env::temp_dir().join(format!("sph-ckpt-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let mut c = sample();
        for step in [10, 20, 30] {
            c.step = step;
            c.write(&dir).unwrap();
        }
        let names: Vec<PathBuf> = checkpoints(&dir).unwrap();
        assert_eq!(names.len(), 2);
        assert!(names[0].ends_with("checkpoint_0000000020.bin"));
        let newest = &names[1];
        let bytes = std::fs::read(newest).unwrap();
        std::fs::write(newest, &bytes[..bytes.len() - 3]).unwrap();
        let (path, back) = Checkpoint::<2>::newest(&dir).unwrap();
        assert_eq!(back.step, 20);
        assert_eq!(path, names[0]);
    }
}

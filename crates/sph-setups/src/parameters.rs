//! A problem's own keys of `[problem]` ([`Definition::KEYS`]): what each
//! is called and its default, and [`Parameters`], which reads them as given
//! with the settings every problem has. The configuration check refuses a
//! key that the problem does not declare, and writes the defaults out in the
//! resolved configuration, from the same list.

use crate::{Definition, SetupError};
use sph_physics::riemann::PrimitiveState;

/// The default of a problem's key.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KeyDefault {
    /// None: the key must be given.
    Required,
    /// None, and none written out: the problem chooses (the shock tube's
    /// width).
    Chosen,
    /// A number.
    Number(f64),
    /// A list of numbers (a velocity).
    Numbers(&'static [f64]),
    /// A whole number (a seed).
    Integer(u64),
}

/// One key of `[problem]` that a problem reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    /// The name after `problem.`.
    pub name: &'static str,
    /// Its default.
    pub default: KeyDefault,
}

impl Key {
    /// A key with this default.
    pub const fn new(name: &'static str, default: KeyDefault) -> Self {
        Self { name, default }
    }

    /// Whether the key must be given.
    pub fn required(&self) -> bool {
        self.default == KeyDefault::Required
    }

    /// `value` as the key's canonical TOML: the numbers of a key that is
    /// not a whole number as floats (`1` and `1.0` give the same run, and
    /// so the same configuration).
    pub fn normalise(&self, value: &mut toml::Value) {
        fn floats(value: &mut toml::Value) {
            match value {
                toml::Value::Integer(n) => *value = toml::Value::Float(*n as f64),
                toml::Value::Array(items) => items.iter_mut().for_each(floats),
                toml::Value::Table(table) => table.iter_mut().for_each(|(_, v)| floats(v)),
                _ => {}
            }
        }
        if !matches!(self.default, KeyDefault::Integer(_)) {
            floats(value);
        }
    }

    /// The default as a TOML value, where there is one to write out.
    pub fn default_value(&self) -> Option<toml::Value> {
        match self.default {
            KeyDefault::Required | KeyDefault::Chosen => None,
            KeyDefault::Number(x) => Some(toml::Value::Float(x)),
            KeyDefault::Numbers(xs) => Some(toml::Value::Array(
                xs.iter().map(|&x| toml::Value::Float(x)).collect(),
            )),
            KeyDefault::Integer(n) => Some(toml::Value::Integer(n as i64)),
        }
    }
}

/// What a problem is built from: the settings of every run and its own keys
/// of `[problem]` as given.
#[derive(Clone, Copy, Debug)]
pub struct Parameters<'a> {
    /// `problem.resolution`.
    pub resolution: f64,
    /// `eos.gamma`.
    pub gamma: f64,
    /// `time.t_end`.
    pub t_end: f64,
    /// `problem.lattice`, as given.
    pub lattice: Option<&'a str>,
    /// The keys the problem declares.
    keys: &'static [Key],
    /// The keys given besides `kind`, `dimension`, `resolution` and
    /// `lattice`.
    given: &'a toml::Table,
}

/// The error for `problem.{name}` given as `value`.
fn bad(name: &str, value: impl std::fmt::Display, requirement: impl Into<String>) -> SetupError {
    SetupError::Parameter {
        key: format!("problem.{name}"),
        value: value.to_string(),
        requirement: requirement.into(),
    }
}

/// A TOML number (an integer is taken as the float it names).
fn as_number(value: &toml::Value) -> Option<f64> {
    match value {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(n) => Some(*n as f64),
        _ => None,
    }
}

impl<'a> Parameters<'a> {
    /// The parameters of problem `P` from the common settings and the keys
    /// `given`.
    pub fn new<P: Definition>(
        resolution: f64,
        gamma: f64,
        t_end: f64,
        lattice: Option<&'a str>,
        given: &'a toml::Table,
    ) -> Self {
        Self {
            resolution,
            gamma,
            t_end,
            lattice,
            keys: P::KEYS,
            given,
        }
    }

    fn key(&self, name: &str) -> &'static Key {
        self.keys
            .iter()
            .find(|k| k.name == name)
            .unwrap_or_else(|| panic!("problem.{name} is read but not declared in KEYS"))
    }

    /// `problem.{name}`, a finite number, or its default.
    pub fn number(&self, name: &str) -> Result<f64, SetupError> {
        self.read(name, "must be a finite number", |_| true)
    }

    /// `problem.{name}`, a finite number `> 0`, or its default.
    pub fn positive(&self, name: &str) -> Result<f64, SetupError> {
        self.read(name, "must be a finite number > 0", |x| x > 0.0)
    }

    /// `problem.{name}` or its default, a finite number for which `valid`
    /// holds, else the error with `requirement`.
    fn read(
        &self,
        name: &str,
        requirement: &str,
        valid: fn(f64) -> bool,
    ) -> Result<f64, SetupError> {
        match self.given.get(name) {
            None => match self.key(name).default {
                KeyDefault::Number(x) => Ok(x),
                d => panic!("problem.{name} has no default number: {d:?}"),
            },
            Some(v) => match as_number(v) {
                Some(x) if x.is_finite() && valid(x) => Ok(x),
                _ => Err(bad(name, v, requirement)),
            },
        }
    }

    /// `problem.{name}`, a finite number `> 0`, if given.
    pub fn optional_positive(&self, name: &str) -> Result<Option<f64>, SetupError> {
        self.key(name);
        self.given
            .contains_key(name)
            .then(|| self.positive(name))
            .transpose()
    }

    /// `problem.{name}`, a list of `n` finite numbers, or its default;
    /// `requirement` says what it must be.
    pub fn numbers(&self, name: &str, n: usize, requirement: &str) -> Result<Vec<f64>, SetupError> {
        let Some(v) = self.given.get(name) else {
            return match self.key(name).default {
                KeyDefault::Numbers(xs) => Ok(xs.to_vec()),
                d => panic!("problem.{name} has no default list: {d:?}"),
            };
        };
        let numbers: Option<Vec<f64>> =
            v.as_array().and_then(|a| a.iter().map(as_number).collect());
        match numbers {
            Some(xs) if xs.len() == n && xs.iter().all(|x| x.is_finite()) => Ok(xs),
            _ => Err(bad(name, v, requirement)),
        }
    }

    /// `problem.{name}`, a whole number `>= 0`, or its default.
    pub fn integer(&self, name: &str) -> Result<u64, SetupError> {
        match self.given.get(name) {
            None => match self.key(name).default {
                KeyDefault::Integer(n) => Ok(n),
                d => panic!("problem.{name} has no default integer: {d:?}"),
            },
            Some(toml::Value::Integer(n)) if *n >= 0 => Ok(*n as u64),
            Some(v) => Err(bad(name, v, "must be a whole number >= 0")),
        }
    }

    /// `problem.{name}`, a state `{ rho, v, p }` with `rho > 0` and
    /// `p >= 0`: a required key.
    pub fn state(&self, name: &str) -> Result<PrimitiveState, SetupError> {
        debug_assert!(self.key(name).required());
        let example = "e.g. { rho = 1.0, v = 0.0, p = 1.0 }";
        let Some(v) = self.given.get(name) else {
            return Err(bad(name, "(missing)", "is required, ".to_owned() + example));
        };
        let Some(table) = v.as_table() else {
            return Err(bad(name, v, format!("must be a table {example}")));
        };
        if let Some(other) = table
            .keys()
            .find(|k| !["rho", "v", "p"].contains(&k.as_str()))
        {
            return Err(bad(
                &format!("{name}.{other}"),
                "(given)",
                "is not a key of a state; its keys are rho, v and p",
            ));
        }
        let component = |c: &str, requirement: &str, valid: fn(f64) -> bool| {
            let key = format!("{name}.{c}");
            match table.get(c) {
                None => Err(bad(&key, "(missing)", format!("is required, {example}"))),
                Some(v) => match as_number(v) {
                    Some(x) if x.is_finite() && valid(x) => Ok(x),
                    _ => Err(bad(&key, v, requirement)),
                },
            }
        };
        Ok(PrimitiveState::new(
            component("rho", "must be a finite number > 0", |x| x > 0.0)?,
            component("v", "must be a finite number", |_| true)?,
            component("p", "must be a finite number >= 0", |x| x >= 0.0)?,
        ))
    }
}

#[cfg(test)]
mod tests {
    use crate::Problem;

    #[test]
    fn every_problem_is_registered_once_and_builds_from_its_defaults() {
        let mut kinds = Problem::KINDS.to_vec();
        kinds.sort_unstable();
        kinds.dedup();
        assert_eq!(
            kinds.len(),
            Problem::KINDS.len(),
            "a kind is registered twice"
        );
        let state = toml::Value::Table(
            [("rho", 1.0), ("v", 0.0), ("p", 1.0)]
                .into_iter()
                .map(|(k, x)| (k.to_owned(), toml::Value::Float(x)))
                .collect(),
        );
        for &kind in Problem::KINDS {
            let keys = Problem::keys(kind).unwrap();
            // The required keys given, every other key at its default.
            let given: toml::Table = keys
                .iter()
                .filter(|k| k.required())
                .map(|k| (k.name.to_owned(), state.clone()))
                .collect();
            let problem = Problem::from_parameters(kind, 32.0, 5.0 / 3.0, 0.1, None, &given)
                .unwrap_or_else(|e| panic!("{kind}: {e}"));
            assert_eq!(problem.kind(), kind);
            assert!(!problem.title().is_empty());
            // Each default, written out, reads back as the same problem.
            let written: toml::Table = keys
                .iter()
                .filter_map(|k| Some((k.name.to_owned(), k.default_value()?)))
                .chain(given.clone())
                .collect();
            let again =
                Problem::from_parameters(kind, 32.0, 5.0 / 3.0, 0.1, None, &written).unwrap();
            assert_eq!(again, problem, "{kind}");
            // Its lattices and (unless it has none) the glass are taken; any
            // other value is refused, naming the valid ones.
            let build = |lattice| {
                Problem::from_parameters(kind, 32.0, 5.0 / 3.0, 0.1, Some(lattice), &given)
            };
            let (lattices, no_glass) = problem.lattices();
            for &lattice in lattices {
                assert!(build(lattice).is_ok(), "{kind}: {lattice}");
            }
            let glass = build(crate::glass::GLASS);
            assert_eq!(glass.is_ok(), no_glass.is_none(), "{kind}: {glass:?}");
            let err = build("hexagonal").unwrap_err().to_string();
            assert!(
                err.contains("problem.lattice") && lattices.iter().all(|l| err.contains(l)),
                "{kind}: {err}"
            );
        }
        assert!(Problem::keys("vortex").is_none());
        assert!(
            Problem::from_parameters("vortex", 32.0, 1.4, 0.1, None, &toml::Table::new())
                .unwrap_err()
                .to_string()
                .contains("kelvin_helmholtz, uniform")
        );
    }
}

//! Time-dependent artificial viscosity: a coefficient `alpha_i` per
//! particle, large in shocks and decaying to `alpha_min` elsewhere.
//!
//! Each switch keeps `alpha_i` as a per-particle field
//! ([`VISCOSITY_ALPHA`]), evolved once per step before the force pass
//! ([`ViscositySwitch::evolve`]) from the velocity divergence of that
//! step's density pass; the viscosity's strength is then
//! `alpha_i / alpha_max` ([`crate::viscosity`]). The fields are
//! checkpointed with the particles, so a restart continues them exactly.

use crate::Derived;
use sph_core::{FieldSpec, Particles, UnitExponents};

/// The name of the per-particle viscosity coefficient `alpha_i`.
pub const VISCOSITY_ALPHA: &str = "viscosity_alpha";
/// The name of the velocity divergence of the previous step, kept by
/// [`CullenDehnen2010Switch`] for the time derivative of `div v`.
pub const PREVIOUS_DIV_V: &str = "previous_div_v";

/// Morris & Monaghan (1997): `alpha_i` relaxes to `alpha_min` on the time
/// scale `tau_i = h_i / (l c_i)` and grows in compression,
///
/// ```text
/// d alpha_i/dt = -(alpha_i - alpha_min) / tau_i + max(-div v_i, 0) (alpha_max - alpha_i)
/// ```
///
/// (Morris & Monaghan 1997, eq. 9, with the source factor
/// `(alpha_max - alpha_i)` of Rosswog et al. 2000 that keeps `alpha_i <=
/// alpha_max`). Over a step of `dt` the equation is linear in `alpha_i`
/// with constant coefficients, so it is integrated exactly:
/// `alpha(dt) = alpha_eq + (alpha - alpha_eq) exp(-B dt)` with
/// `B = 1/tau + S`, `alpha_eq = (alpha_min/tau + S alpha_max) / B`; `alpha_i`
/// stays in `[alpha_min, alpha_max]` for any `dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MorrisMonaghan1997Switch {
    /// The floor `alpha_min` (0.1 in Morris & Monaghan 1997).
    pub alpha_min: f64,
    /// The ceiling `alpha_max`.
    pub alpha_max: f64,
    /// `l` in the decay time `tau = h / (l c)`: the number of smoothing
    /// lengths a sound wave crosses while `alpha` decays by `e` is `1/l`.
    pub decay: f64,
}

/// Cullen & Dehnen (2010): `alpha_i` jumps to the local value that the
/// rate of increase of compression asks for, and decays from it,
///
/// ```text
/// A_i       = xi_i max(-d(div v_i)/dt, 0)
/// alpha_loc = alpha_max H_i^2 A_i / (c_i^2 + H_i^2 A_i)
/// alpha_i   = alpha_loc                                          if alpha_i < alpha_loc
///           = alpha_loc + (alpha_i - alpha_loc) exp(-dt / tau_i)   otherwise
/// tau_i     = H_i / (2 l c_i)
/// xi_i      = (2 div v_i)^2 / ((2 div v_i)^2 + |S_i|^2)
/// ```
///
/// (Cullen & Dehnen 2010, eqs. 12-16 and 18), with `H_i` the kernel's
/// support radius, `alpha_i` then kept at or above `alpha_min`. Two
/// simplifications, as SWIFT's SPHENIX makes the first (Borrow et al. 2022):
/// `d(div v)/dt` is the difference of the SPH `div v` of two consecutive
/// steps over the step (not CD10's matrix estimate), and the signal speed
/// is the particle's sound speed. The limiter `xi_i` is CD10's with their
/// `R_i` (the fraction of neighbours in compression) set to 0: the shear
/// `|S_i|` (the traceless symmetric velocity gradient, [`Derived::shear_v`])
/// against the divergence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CullenDehnen2010Switch {
    /// The floor `alpha_min`.
    pub alpha_min: f64,
    /// The ceiling `alpha_max`.
    pub alpha_max: f64,
    /// `l` in the decay time `tau = H / (2 l c)` (CD10: 0.05).
    pub decay: f64,
    /// The kernel's support radius in units of `h` (`H_i = support h_i`).
    pub support: f64,
}

/// How the viscosity coefficient is chosen per particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ViscositySwitch {
    /// The same `alpha` everywhere (the viscosity's own).
    Constant,
    /// [`MorrisMonaghan1997Switch`].
    MorrisMonaghan1997(MorrisMonaghan1997Switch),
    /// [`CullenDehnen2010Switch`].
    CullenDehnen2010(CullenDehnen2010Switch),
}

impl ViscositySwitch {
    /// `alpha_max` of a time-dependent switch (the viscosity's `alpha` at
    /// full strength), or `None` for [`ViscositySwitch::Constant`].
    pub fn alpha_max(&self) -> Option<f64> {
        match self {
            ViscositySwitch::Constant => None,
            ViscositySwitch::MorrisMonaghan1997(s) => Some(s.alpha_max),
            ViscositySwitch::CullenDehnen2010(s) => Some(s.alpha_max),
        }
    }

    /// The per-particle fields the switch keeps: `alpha_i`, starting at
    /// `alpha_max` (so that a discontinuity in the initial conditions is
    /// treated as a shock from the first step), and for Cullen & Dehnen the
    /// previous `div v`.
    pub fn fields(&self) -> Vec<FieldSpec> {
        let alpha = |initial| FieldSpec {
            name: VISCOSITY_ALPHA,
            description: "artificial viscosity coefficient alpha_i (time-dependent switch)",
            unit: UnitExponents::NONE,
            initial,
            written: true,
        };
        match self {
            ViscositySwitch::Constant => Vec::new(),
            ViscositySwitch::MorrisMonaghan1997(s) => vec![alpha(s.alpha_max)],
            ViscositySwitch::CullenDehnen2010(s) => vec![
                alpha(s.alpha_max),
                FieldSpec {
                    name: PREVIOUS_DIV_V,
                    description: "velocity divergence of the previous step (1/time)",
                    unit: UnitExponents::PER_TIME,
                    initial: f64::NAN,
                    written: true,
                },
            ],
        }
    }

    /// Advances `alpha_i` of every particle over the step `dt` that led to
    /// the state of `derived` (the step's density pass); `dt = 0` (the
    /// first force pass) leaves `alpha` as it is but records `div v`.
    ///
    /// # Panics
    ///
    /// If the fields of [`fields`](Self::fields) are not declared.
    pub fn evolve<const D: usize>(&self, p: &mut Particles<D>, derived: &Derived, dt: f64) {
        match *self {
            ViscositySwitch::Constant => {}
            ViscositySwitch::MorrisMonaghan1997(s) => {
                if dt <= 0.0 {
                    return;
                }
                let alpha = p
                    .extra
                    .get_mut(VISCOSITY_ALPHA)
                    .expect("the switch's fields are declared");
                for (i, a) in alpha.iter_mut().enumerate() {
                    let inverse_tau = s.decay * p.sound_speed[i] / p.smoothing_length[i];
                    let source = (-derived.div_v[i]).max(0.0);
                    let rate = inverse_tau + source;
                    if !(rate > 0.0) {
                        continue;
                    }
                    let equilibrium = (s.alpha_min * inverse_tau + source * s.alpha_max) / rate;
                    *a = (equilibrium + (*a - equilibrium) * (-rate * dt).exp())
                        .clamp(s.alpha_min, s.alpha_max);
                }
            }
            ViscositySwitch::CullenDehnen2010(s) => {
                let mut previous = std::mem::take(
                    p.extra
                        .get_mut(PREVIOUS_DIV_V)
                        .expect("the switch's fields are declared"),
                );
                if dt > 0.0 {
                    let alpha = p
                        .extra
                        .get_mut(VISCOSITY_ALPHA)
                        .expect("the switch's fields are declared");
                    for (i, a) in alpha.iter_mut().enumerate() {
                        let div = derived.div_v[i];
                        let rate = if previous[i].is_finite() {
                            (-(div - previous[i]) / dt).max(0.0)
                        } else {
                            0.0
                        };
                        let compression = (2.0 * div) * (2.0 * div);
                        let shear = derived.shear_v.get(i).copied().unwrap_or(0.0);
                        let limiter = if compression > 0.0 {
                            compression / (compression + shear * shear)
                        } else {
                            0.0
                        };
                        let h = s.support * p.smoothing_length[i];
                        let c = p.sound_speed[i];
                        let a_h2 = h * h * limiter * rate;
                        let local = if a_h2 > 0.0 {
                            s.alpha_max * a_h2 / (c * c + a_h2)
                        } else {
                            0.0
                        };
                        let next = if *a < local {
                            local
                        } else {
                            let tau = h / (2.0 * s.decay * c);
                            local + (*a - local) * (-dt / tau).exp()
                        };
                        *a = next.clamp(s.alpha_min, s.alpha_max);
                    }
                }
                previous.clear();
                previous.extend_from_slice(&derived.div_v);
                *p.extra
                    .get_mut(PREVIOUS_DIV_V)
                    .expect("the switch's fields are declared") = previous;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::Vector;

    fn one_particle(switch: &ViscositySwitch) -> Particles<1> {
        let mut p = Particles::new();
        for spec in switch.fields() {
            p.extra.declare(&spec, 0);
        }
        p.push(Vector([0.0]), Vector([0.0]), 1.0, 1.0, 0.1);
        p.sound_speed[0] = 1.0;
        p
    }

    fn derived(div_v: f64) -> Derived {
        let mut d = Derived::new(1);
        d.div_v[0] = div_v;
        d
    }

    #[test]
    fn morris_monaghan_decays_to_alpha_min_and_grows_in_compression() {
        let switch = ViscositySwitch::MorrisMonaghan1997(MorrisMonaghan1997Switch {
            alpha_min: 0.1,
            alpha_max: 1.5,
            decay: 0.1,
        });
        let mut p = one_particle(&switch);
        assert_eq!(p.extra.get(VISCOSITY_ALPHA).unwrap(), &[1.5]);
        // tau = h / (l c) = 1: after one tau the excess is down by e.
        switch.evolve(&mut p, &derived(0.0), 1.0);
        let alpha = p.extra.get(VISCOSITY_ALPHA).unwrap()[0];
        assert!(
            (alpha - (0.1 + 1.4 / std::f64::consts::E)).abs() < 1e-14,
            "{alpha}"
        );
        // Strong compression drives it to alpha_max, never beyond.
        switch.evolve(&mut p, &derived(-1e3), 1.0);
        let alpha = p.extra.get(VISCOSITY_ALPHA).unwrap()[0];
        assert!(alpha <= 1.5 && alpha > 1.49, "{alpha}");
        // Expansion is no source.
        switch.evolve(&mut p, &derived(5.0), 100.0);
        let alpha = p.extra.get(VISCOSITY_ALPHA).unwrap()[0];
        assert!((alpha - 0.1).abs() < 1e-12, "{alpha}");
    }

    #[test]
    fn cullen_dehnen_jumps_when_compression_grows_and_decays_otherwise() {
        let switch = ViscositySwitch::CullenDehnen2010(CullenDehnen2010Switch {
            alpha_min: 0.0,
            alpha_max: 2.0,
            decay: 0.05,
            support: 2.0,
        });
        let mut p = one_particle(&switch);
        p.extra.get_mut(VISCOSITY_ALPHA).unwrap()[0] = 0.0;
        // The first call records div v only.
        switch.evolve(&mut p, &derived(0.0), 0.0);
        assert_eq!(p.extra.get(PREVIOUS_DIV_V).unwrap(), &[0.0]);
        // div v falls from 0 to -10 in 0.01: A = 1000, H = 0.2, H^2 A = 40,
        // alpha_loc = 2 * 40 / (1 + 40).
        switch.evolve(&mut p, &derived(-10.0), 0.01);
        let alpha = p.extra.get(VISCOSITY_ALPHA).unwrap()[0];
        assert!((alpha - 80.0 / 41.0).abs() < 1e-12, "{alpha}");
        // Steady compression: no source, decay over tau = H / (2 l c) = 2.
        switch.evolve(&mut p, &derived(-10.0), 2.0);
        let alpha = p.extra.get(VISCOSITY_ALPHA).unwrap()[0];
        assert!(
            (alpha - 80.0 / 41.0 / std::f64::consts::E).abs() < 1e-12,
            "{alpha}"
        );
        // Pure shear is no source even as div v falls.
        let mut shear = derived(-20.0);
        shear.shear_v[0] = 1e9;
        switch.evolve(&mut p, &shear, 1e-3);
        let before = 80.0 / 41.0 / std::f64::consts::E;
        let alpha = p.extra.get(VISCOSITY_ALPHA).unwrap()[0];
        assert!(alpha < before && alpha > 0.99 * before, "{alpha}");
    }
}

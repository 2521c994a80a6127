//! The dissipation components a scheme may take: artificial viscosity with
//! its switches, and artificial conduction.

use crate::Derived;
use crate::conduction::Price2008Conduction;
use crate::viscosity::{ArtificialViscosity, balsara_switch};
use crate::viscosity_switch::{VISCOSITY_ALPHA, ViscositySwitch};
use sph_core::{FieldSpec, Particles};

/// The dissipation of a run: the viscosity form, how its coefficient is
/// chosen per particle, and optional conduction. Schemes whose
/// [`crate::Scheme::USES_DISSIPATION`] is false ignore it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dissipation {
    /// The viscosity form; with a time-dependent switch its `alpha` is the
    /// switch's `alpha_max`.
    pub viscosity: ArtificialViscosity,
    /// The per-particle coefficient.
    pub switch: ViscositySwitch,
    /// Artificial conduction, if any.
    pub conduction: Option<Price2008Conduction>,
}

impl Dissipation {
    /// No dissipation at all.
    pub const NONE: Self = Self {
        viscosity: ArtificialViscosity::None,
        switch: ViscositySwitch::Constant,
        conduction: None,
    };

    /// Viscosity of constant coefficient, no conduction.
    pub fn viscosity(viscosity: ArtificialViscosity) -> Self {
        Self {
            viscosity,
            switch: ViscositySwitch::Constant,
            conduction: None,
        }
    }

    /// Whether the components read the velocity gradients of the density
    /// pass (`div v`, `|curl v|`, the shear): the Balsara factor and the
    /// time-dependent switches do.
    pub fn needs_velocity_gradients(&self) -> bool {
        self.viscosity.uses_balsara() || self.switch != ViscositySwitch::Constant
    }

    /// The per-particle fields the components keep.
    pub fn fields(&self) -> Vec<FieldSpec> {
        self.switch.fields()
    }

    /// The strength `s_i` in `[0, 1]` of the viscosity of every particle:
    /// the Balsara factor (if on) times `alpha_i / alpha_max` (with a
    /// time-dependent switch); empty where every particle's is 1 (neither
    /// is on), so that nothing is stored for a constant.
    pub fn viscosity_strengths<const D: usize>(
        &self,
        p: &Particles<D>,
        derived: &Derived,
    ) -> Vec<f64> {
        if !self.needs_velocity_gradients() {
            return Vec::new();
        }
        let alpha = self
            .switch
            .alpha_max()
            .map(|max| (p.extra.get(VISCOSITY_ALPHA).expect("declared"), max));
        assert!(
            !self.viscosity.uses_balsara() || derived.div_v.len() == p.len(),
            "the Balsara factor needs the density pass's velocity gradients \
             (DensityParameters::velocity_gradients)"
        );
        (0..p.len())
            .map(|i| {
                let mut s = if self.viscosity.uses_balsara() {
                    balsara_switch(
                        derived.div_v[i],
                        derived.curl_v[i],
                        p.sound_speed[i],
                        p.smoothing_length[i],
                    )
                } else {
                    1.0
                };
                if let Some((alpha, max)) = alpha {
                    s *= if max > 0.0 { alpha[i] / max } else { 0.0 };
                }
                s
            })
            .collect()
    }
}

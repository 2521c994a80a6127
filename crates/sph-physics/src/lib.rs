//! The physics of SPH, generic over the dimension D = 1, 2, 3:
//!
//! - [`density`]: density by gather summation with a smoothing length
//!   consistent with it (Newton-Raphson with bisection), the grad-h factor
//!   and the velocity divergence and curl;
//! - [`scheme`]: the formulations behind one [`Scheme`] trait and their
//!   registry ([`SchemeKind`]): `sph`, `sph-antisymmetric`, `gradh-sph`,
//!   `gsph`, `disph`;
//! - [`Dissipation`], the components a scheme may take:
//!   [`viscosity`] (Monaghan 1988 and Monaghan 1997 artificial viscosity,
//!   with an optional Balsara switch), [`viscosity_switch`] (the
//!   time-dependent coefficients of Morris & Monaghan 1997 and Cullen &
//!   Dehnen 2010) and [`conduction`] (Price 2008);
//! - [`force_pass`]: the force loop written once for every scheme;
//! - [`timestep`]: the CFL and acceleration criteria;
//! - [`riemann`]: the exact Riemann solver for an ideal gas.
//!
//! Invariant: this crate never calls kiddo; it reads neighbours through
//! `sph_neighbours::NeighbourSearch` and `NeighbourList`.

pub mod conduction;
pub mod density;
mod dissipation;
mod force;
mod gradients;
pub mod riemann;
pub mod scheme;
pub mod timestep;
pub mod viscosity;
pub mod viscosity_switch;

pub use density::{
    CORRECTION_CONTRAST, CORRECTION_LIMIT, DensityError, DensityParameters, DensityStats,
    DensitySum, SmoothingLength, density_pass, gradient_correction_pass,
};
pub use dissipation::Dissipation;
pub use force::{CflLength, ForceOutput, force_pass};
pub use gradients::{Gradients, ParticleGradients, gradient_pass};
pub use scheme::{Scheme, SchemeKind, SchemeVisitor};

/// Per-particle quantities that the density pass derives and the force pass
/// reads, kept beside [`sph_core::Particles`] and indexed the same way.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Derived {
    /// The grad-h factor `Omega_i` (Price 2012, eq. 27); 1 where `h` does not
    /// follow the density.
    pub omega: Vec<f64>,
    /// `div v_i`.
    pub div_v: Vec<f64>,
    /// `|curl v_i|` (0 in 1D).
    pub curl_v: Vec<f64>,
    /// The norm of the traceless symmetric velocity gradient (the shear),
    /// `sqrt(sum_ab S_ab^2)`.
    pub shear_v: Vec<f64>,
    /// DISPH's energy density `q_i = sum_j m_j u_j W_ij(h_i)` (empty unless
    /// the scheme's [`DensitySum`] asks for it).
    pub energy_density: Vec<f64>,
    /// `dq_i/dh_i` (likewise; 0 where `h` does not follow the density).
    pub energy_density_dh: Vec<f64>,
    /// The kernel-gradient correction `C_i = M_i^-1` of
    /// [`DensityParameters::gradient_correction`], row-major `D x D` in the
    /// first `D^2` entries; empty when the correction is off.
    pub gradient_correction: Vec<[f64; 9]>,
}

impl Derived {
    /// Storage for `n` particles (`Omega = 1`, no velocity gradients).
    pub fn new(n: usize) -> Self {
        Self {
            omega: vec![1.0; n],
            div_v: vec![0.0; n],
            curl_v: vec![0.0; n],
            shear_v: vec![0.0; n],
            energy_density: Vec::new(),
            energy_density_dh: Vec::new(),
            gradient_correction: Vec::new(),
        }
    }

    /// Reorders every non-empty array as `Particles::permute` does the
    /// particles: the values of index `order[k]` move to index `k`.
    pub fn permute(&mut self, order: &[usize]) {
        fn gather<T: Copy>(values: &mut Vec<T>, order: &[usize]) {
            if !values.is_empty() {
                sph_core::reorder_values(values, order);
            }
        }
        gather(&mut self.omega, order);
        gather(&mut self.div_v, order);
        gather(&mut self.curl_v, order);
        gather(&mut self.shear_v, order);
        gather(&mut self.energy_density, order);
        gather(&mut self.energy_density_dh, order);
        gather(&mut self.gradient_correction, order);
    }
}

/// True if a pair at squared separation `r2` surely lies at or beyond
/// `reach`: `sqrt(r2) >= reach` whatever the rounding (the product's and the
/// root's roundings are each below one part in 2^52). The pair loops skip
/// such candidates of the Verlet skin (a quarter of the list in 3D) before
/// taking a root, and decide the others on `r = sqrt(r2)` as before, so no
/// result changes.
#[inline(always)]
pub(crate) fn surely_beyond(r2: f64, reach: f64) -> bool {
    r2 >= reach * reach * (1.0 + 4.0 * f64::EPSILON)
}

/// The test of a candidate at squared separation `r2` in the pair loops:
/// `Some(r)`, `r = sqrt(r2)`, unless `r >= reach`, with the root skipped for
/// the candidates [`surely_beyond`] `reach`. (A NaN `r` is kept, so that a
/// broken state shows in the results rather than being dropped.)
#[inline(always)]
pub(crate) fn distance_within(r2: f64, reach: f64) -> Option<f64> {
    if surely_beyond(r2, reach) {
        return None;
    }
    let r = r2.sqrt();
    (!(r >= reach)).then_some(r)
}

//! The cubic B-spline (M4) kernel.

use crate::{Kernel, per_dimension, pow};
use core::f64::consts::PI;

/// The cubic B-spline M4 (Monaghan & Lattanzio 1985; Monaghan 1992, eq. 2.6),
/// support `2h`:
///
/// ```text
/// f(q) = 1 - 3/2 q^2 + 3/4 q^3    0 <= q < 1
///        1/4 (2 - q)^3            1 <= q < 2
///        0                        q >= 2
/// sigma_D = 2/3, 10/(7 pi), 1/pi    (D = 1, 2, 3)
/// ```
///
/// The most common SPH kernel; prone to the pairing instability above about
/// 60 neighbours in 3D (Dehnen & Aly 2012). Recommended `eta = 1.2`
/// (Price 2012, section 2.6): 58 neighbours in 3D.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CubicSpline;

impl Kernel for CubicSpline {
    const NAME: &'static str = "cubic-spline";
    const SUPPORT: f64 = 2.0;
    const RECOMMENDED_ETA: f64 = 1.2;

    #[inline(always)]
    fn normalisation<const D: usize>() -> f64 {
        per_dimension::<D>([2.0 / 3.0, 10.0 / (7.0 * PI), 1.0 / PI])
    }

    #[inline(always)]
    fn shape<const D: usize>(q: f64) -> (f64, f64) {
        if q < 1.0 {
            (1.0 - 1.5 * q * q + 0.75 * q * q * q, q * (-3.0 + 2.25 * q))
        } else {
            let t = 2.0 - q;
            (0.25 * pow(t, 3), -0.75 * t * t)
        }
    }
}

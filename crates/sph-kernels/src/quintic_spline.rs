//! The quintic B-spline (M6) kernel.

use crate::{Kernel, per_dimension, pow};
use core::f64::consts::PI;

/// The quintic B-spline M6 (Morris 1996; Price 2012, eq. 11), support `3h`:
///
/// ```text
/// f(q) = (3 - q)^5 - 6 (2 - q)^5 + 15 (1 - q)^5,   each term only where its base is > 0
/// sigma_D = 1/120, 7/(478 pi), 1/(120 pi)           (D = 1, 2, 3)
/// ```
///
/// Smoother than M4 and closer to the Gaussian. Recommended `eta = 1.0`
/// (Price 2012): 113 neighbours in 3D.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct QuinticSpline;

impl Kernel for QuinticSpline {
    const NAME: &'static str = "quintic-spline";
    const SUPPORT: f64 = 3.0;
    const RECOMMENDED_ETA: f64 = 1.0;

    #[inline(always)]
    fn normalisation<const D: usize>() -> f64 {
        per_dimension::<D>([1.0 / 120.0, 7.0 / (478.0 * PI), 1.0 / (120.0 * PI)])
    }

    #[inline(always)]
    fn shape<const D: usize>(q: f64) -> (f64, f64) {
        let t3 = 3.0 - q;
        let mut f = pow(t3, 5);
        let mut df = -5.0 * pow(t3, 4);
        if q < 2.0 {
            let t2 = 2.0 - q;
            f -= 6.0 * pow(t2, 5);
            df += 30.0 * pow(t2, 4);
        }
        if q < 1.0 {
            let t1 = 1.0 - q;
            f += 15.0 * pow(t1, 5);
            df -= 75.0 * pow(t1, 4);
        }
        (f, df)
    }
}

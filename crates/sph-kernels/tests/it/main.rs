//! Properties every kernel must have, checked for all six kernels in 1D, 2D
//! and 3D.

mod deformed_lattice;
mod properties;

use sph_kernels::{CubicSpline, Gaussian, QuinticSpline, WendlandC2, WendlandC4, WendlandC6};

/// One module per kernel, with every property in every dimension.
macro_rules! kernel_properties {
    ($module:ident, $kernel:ident) => {
        mod $module {
            use super::properties;
            use super::$kernel;
            use proptest::prelude::*;

            #[test]
            fn integral_over_space_is_one() {
                properties::integral_is_one::<$kernel, 1>();
                properties::integral_is_one::<$kernel, 2>();
                properties::integral_is_one::<$kernel, 3>();
            }

            #[test]
            fn vanishes_at_the_support_radius() {
                properties::vanishes_at_support::<$kernel, 1>();
                properties::vanishes_at_support::<$kernel, 2>();
                properties::vanishes_at_support::<$kernel, 3>();
            }

            proptest! {
                #[test]
                fn is_non_negative_and_compact(q in 0.0f64..20.0, log_h in -3.0f64..3.0) {
                    let h = 10f64.powf(log_h);
                    properties::non_negative_and_compact::<$kernel, 1>(q, h)?;
                    properties::non_negative_and_compact::<$kernel, 2>(q, h)?;
                    properties::non_negative_and_compact::<$kernel, 3>(q, h)?;
                }

                #[test]
                fn is_non_increasing_in_r(q1 in 0.0f64..4.0, q2 in 0.0f64..4.0, log_h in -3.0f64..3.0) {
                    let h = 10f64.powf(log_h);
                    properties::non_increasing::<$kernel, 1>(q1, q2, h)?;
                    properties::non_increasing::<$kernel, 2>(q1, q2, h)?;
                    properties::non_increasing::<$kernel, 3>(q1, q2, h)?;
                }

                #[test]
                fn derivatives_match_finite_differences(fraction in 0.0f64..1.0, log_h in -3.0f64..3.0) {
                    let h = 10f64.powf(log_h);
                    properties::derivatives_match_finite_differences::<$kernel, 1>(fraction, h)?;
                    properties::derivatives_match_finite_differences::<$kernel, 2>(fraction, h)?;
                    properties::derivatives_match_finite_differences::<$kernel, 3>(fraction, h)?;
                }
            }
        }
    };
}

kernel_properties!(gaussian, Gaussian);
kernel_properties!(cubic_spline, CubicSpline);
kernel_properties!(quintic_spline, QuinticSpline);
kernel_properties!(wendland_c2, WendlandC2);
kernel_properties!(wendland_c4, WendlandC4);
kernel_properties!(wendland_c6, WendlandC6);

#[test]
fn gaussian_stays_within_its_documented_distance_of_the_notes_formula() {
    use sph_kernels::Kernel;
    // The notes: W = (sqrt(pi) h)^-D exp(-(r/h)^2). Ours differs by the shift
    // and the renormalisation: by at most 3.2e-4, 1.1e-3, 2.9e-3 of W(0) in
    // 1D, 2D, 3D (see its docs).
    fn check<const D: usize>(bound: f64) {
        let h = 0.7;
        let w0 = Gaussian.w::<D>(0.0, h);
        for k in 0..300 {
            let r = 3.0 * h * k as f64 / 300.0;
            let notes =
                (core::f64::consts::PI.sqrt() * h).powi(-(D as i32)) * (-(r / h).powi(2)).exp();
            let diff = (Gaussian.w::<D>(r, h) - notes).abs();
            assert!(diff < bound * w0, "D={D} r={r}: {diff:e}");
        }
    }
    check::<1>(3.2e-4);
    check::<2>(1.12e-3);
    check::<3>(2.85e-3);
}

#[test]
fn central_values_are_the_published_ones() {
    use core::f64::consts::PI;
    use sph_kernels::Kernel;
    // W(0, h = 1) = sigma_D f(0): M4 3D 1/pi (Monaghan 1992); M6 3D 66/(120 pi)
    // (f(0) = 243 - 192 + 15 = 66); Wendland C2 3D at H = 2h = 1 is 21/(2 pi)
    // (Dehnen & Aly 2012), so at h = 1/2.
    assert!((CubicSpline.w::<3>(0.0, 1.0) - 1.0 / PI).abs() < 1e-15);
    assert!((CubicSpline.w::<1>(0.0, 1.0) - 2.0 / 3.0).abs() < 1e-15);
    assert!((QuinticSpline.w::<3>(0.0, 1.0) - 66.0 / (120.0 * PI)).abs() < 1e-15);
    assert!((WendlandC2.w::<3>(0.0, 0.5) - 21.0 / (2.0 * PI)).abs() < 1e-13);
    assert!((WendlandC4.w::<2>(0.0, 0.5) - 9.0 / PI).abs() < 1e-13);
    assert!((WendlandC6.w::<1>(0.0, 0.5) - 55.0 / 32.0).abs() < 1e-13);
}

/// The axis variance against values worked out by hand: `h^2/3` for the
/// cubic spline in 1D (`2 [∫_0^1 x^2 (2/3)(1 - 3x^2/2 + 3x^3/4) dx +
/// ∫_1^2 x^2 (2 - x)^3/6 dx] = 1/3`), `h^2/2` for the Gaussian in every
/// dimension (less the truncation at 3h, below 1e-2), and the same second
/// moment from a direct sum over a fine 2D grid.
#[test]
fn variance_matches_hand_computed_values() {
    use sph_kernels::Kernel;
    let m4 = CubicSpline.variance::<1>();
    assert!((m4 - 1.0 / 3.0).abs() < 1e-9, "M4 1D variance {m4}");
    for v in [
        Gaussian.variance::<1>(),
        Gaussian.variance::<2>(),
        Gaussian.variance::<3>(),
    ] {
        assert!(v < 0.5 && v > 0.49, "Gaussian variance {v}");
    }
    let n = 1200;
    let step = 2.0 * QuinticSpline::SUPPORT / n as f64;
    let mut sum = 0.0;
    for a in 0..n {
        for b in 0..n {
            let x = -QuinticSpline::SUPPORT + (a as f64 + 0.5) * step;
            let y = -QuinticSpline::SUPPORT + (b as f64 + 0.5) * step;
            sum += x * x * QuinticSpline.w::<2>((x * x + y * y).sqrt(), 1.0) * step * step;
        }
    }
    let v = QuinticSpline.variance::<2>();
    assert!(
        (v - sum).abs() < 1e-5 * v,
        "M6 2D variance {v} vs grid {sum}"
    );
}

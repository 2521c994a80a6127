//! Smoothing kernels for SPH in one, two and three dimensions.
//!
//! # Convention
//!
//! Every kernel is written as
//!
//! ```text
//! W(r, h) = sigma_D / h^D * f_D(q),    q = r / h,    f_D(q) = 0 for q >= zeta,
//! ```
//!
//! so its support radius is `zeta h` ([`Kernel::support`]): zeta = 2 for the
//! cubic spline and the Wendland functions, 3 for the quintic spline and the
//! truncated Gaussian. `h` is the smoothing length of the lecture notes (for the
//! Gaussian, `W ∝ exp(-(r/h)^2)`), not the support radius `H = zeta h` of
//! Dehnen & Aly (2012).
//!
//! The smoothing length follows the density as `h = eta (m / rho)^(1/D)`; each
//! kernel recommends an `eta` ([`Kernel::recommended_eta`]) that gives the
//! usual number of neighbours inside the support, `N = V_D (zeta eta)^D`
//! (`V_D` the volume of the unit ball). See `docs/kernels.md` for the table.
//!
//! # Evaluation
//!
//! [`Kernel::evaluate`] returns `W` and `dW/dr` together (the pair loops need
//! both); [`Kernel::w`], [`Kernel::dw_dr`] and [`Kernel::dw_dh`] are the
//! single quantities. The gradient with respect to `x_i` of `W(|x_i - x_j|, h)`
//! is `dW/dr * (x_i - x_j) / r`. Kernels are zero-sized types used as type
//! parameters, so the shape and its normalisation are inlined into the loops;
//! [`KernelKind`] chooses one at run time by its configuration name and hands
//! it to generic code through a [`KernelVisitor`].

mod cubic_spline;
mod gaussian;
mod kind;
mod quintic_spline;
mod wendland;

pub use cubic_spline::CubicSpline;
pub use gaussian::Gaussian;
pub use kind::{KernelKind, KernelVisitor, UnknownKernel};
pub use quintic_spline::QuinticSpline;
pub use wendland::{WendlandC2, WendlandC4, WendlandC6};

/// `W` and `dW/dr` at one separation, computed together.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KernelValue {
    /// The kernel `W(r, h)`, in units of 1 / length^D.
    pub w: f64,
    /// Its radial derivative `dW/dr` (<= 0 for every kernel here).
    pub dw_dr: f64,
}

/// A radially symmetric smoothing kernel `W(r, h) = sigma_D / h^D f_D(q)`.
///
/// Implementors give the dimensionless shape `f_D(q)` with its derivative, the
/// normalisation `sigma_D` and the support `zeta`; the physical quantities are
/// provided. Only D = 1, 2, 3 compile.
pub trait Kernel: Copy + Default + Send + Sync + core::fmt::Debug + 'static {
    /// The configuration name (`scheme.kernel`), e.g. `"cubic-spline"`.
    const NAME: &'static str;

    /// Support radius in units of `h`: `W = 0` for `r >= zeta h`.
    const SUPPORT: f64;

    /// The `eta` in `h = eta (m / rho)^(1/D)` that gives this kernel's usual
    /// neighbour number (see the crate documentation).
    const RECOMMENDED_ETA: f64;

    /// The normalisation `sigma_D`, chosen so that `∫ W d^D x = 1`.
    fn normalisation<const D: usize>() -> f64;

    /// The shape `f_D(q)` and its derivative `df_D/dq`, for `0 <= q < zeta`.
    /// (Callers handle `q >= zeta`; implementations need not.)
    fn shape<const D: usize>(q: f64) -> (f64, f64);

    /// The configuration name.
    #[inline]
    fn name(&self) -> &'static str {
        Self::NAME
    }

    /// Support radius in units of `h` (`zeta`).
    #[inline]
    fn support(&self) -> f64 {
        Self::SUPPORT
    }

    /// Recommended `eta` (see [`Kernel::RECOMMENDED_ETA`]).
    #[inline]
    fn recommended_eta(&self) -> f64 {
        Self::RECOMMENDED_ETA
    }

    /// The smallest `eta` for which `h = eta (m/rho)^(1/D)` has a solution:
    /// `(sigma_D f(0))^(1/D)`, where a particle's own contribution
    /// `m W(0, h)` alone equals `m (eta/h)^D`.
    #[inline]
    fn minimum_eta<const D: usize>(&self) -> f64 {
        self.w::<D>(0.0, 1.0).powf(1.0 / D as f64)
    }

    /// The second moment of `W` along one axis, in units of `h^2`:
    /// `sigma^2 = (1/D) ∫ r^2 W(r, 1) d^D x` (for the Gaussian `1/2`, less
    /// the truncation). Godunov SPH's interpolated volume integrals use it to
    /// treat a kernel as the Gaussian of the same width (Inutsuka 2002,
    /// whose equations are exact for the Gaussian). Computed by Simpson's
    /// rule on 2048 intervals: not for inner loops.
    fn variance<const D: usize>(&self) -> f64 {
        const N: usize = 2048;
        let step = Self::SUPPORT / N as f64;
        let integrand = |k: usize| {
            let r = k as f64 * step;
            r.powi(D as i32 + 1) * self.w::<D>(r, 1.0)
        };
        let mut sum = integrand(0) + integrand(N);
        for k in 1..N {
            sum += integrand(k) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        // (1/D) ∫ r^2 W d^D x = V_D ∫ r^(D+1) W dr, V_D the unit ball volume.
        sph_core::unit_ball_volume::<D>() * sum * step / 3.0
    }

    /// `W(r, h)` and `dW/dr` at separation `r >= 0` for smoothing length `h > 0`.
    #[inline(always)]
    fn evaluate<const D: usize>(&self, r: f64, h: f64) -> KernelValue {
        let inv_h = 1.0 / h;
        let q = r * inv_h;
        if q >= Self::SUPPORT {
            return KernelValue { w: 0.0, dw_dr: 0.0 };
        }
        let norm = Self::normalisation::<D>() * inv_h_pow::<D>(inv_h);
        let (f, df) = Self::shape::<D>(q);
        KernelValue {
            w: norm * f,
            dw_dr: norm * df * inv_h,
        }
    }

    /// `sigma_D / h^D`, the factor of `W(r, h) = sigma_D / h^D f_D(r/h)`.
    #[inline(always)]
    fn scale<const D: usize>(h: f64) -> f64 {
        Self::normalisation::<D>() * inv_h_pow::<D>(1.0 / h)
    }

    /// `f_D(q)` and `D f_D(q) + q f_D'(q)` at `q = r/h` (both 0 for
    /// `q >= zeta`): a neighbour's terms in
    /// `sum_j m_j W(r_j, h) = sigma_D/h^D sum_j m_j f_D(q_j)` and
    /// `sum_j m_j dW/dh = -sigma_D/h^(D+1) sum_j m_j (D f_D + q f_D')(q_j)`
    /// (from [`dw_dh`](Self::dw_dh)), so that a density loop evaluates the
    /// shape once per neighbour and applies the factors once per sum.
    #[inline(always)]
    fn density_terms<const D: usize>(q: f64) -> (f64, f64) {
        if q >= Self::SUPPORT {
            return (0.0, 0.0);
        }
        let (f, df) = Self::shape::<D>(q);
        (f, D as f64 * f + q * df)
    }

    /// `W(r, h)`.
    #[inline(always)]
    fn w<const D: usize>(&self, r: f64, h: f64) -> f64 {
        self.evaluate::<D>(r, h).w
    }

    /// `dW/dr (r, h)`.
    #[inline(always)]
    fn dw_dr<const D: usize>(&self, r: f64, h: f64) -> f64 {
        self.evaluate::<D>(r, h).dw_dr
    }

    /// `dW/dh (r, h) = -(D W + r dW/dr) / h`, which follows from the scaling
    /// `W = h^-D w(r/h)`; it enters the grad-h term `Omega_i` (Price 2012,
    /// eq. 30).
    #[inline(always)]
    fn dw_dh<const D: usize>(&self, r: f64, h: f64) -> f64 {
        let KernelValue { w, dw_dr } = self.evaluate::<D>(r, h);
        -(D as f64 * w + r * dw_dr) / h
    }
}

/// `h^-D` for D = 1, 2, 3 as straight multiplications.
#[inline(always)]
fn inv_h_pow<const D: usize>(inv_h: f64) -> f64 {
    sph_core::assert_supported_dimension::<D>();
    match D {
        1 => inv_h,
        2 => inv_h * inv_h,
        _ => inv_h * inv_h * inv_h,
    }
}

/// Picks the per-dimension value of a table `[1D, 2D, 3D]` at compile time.
#[inline(always)]
const fn per_dimension<const D: usize>(values: [f64; 3]) -> f64 {
    sph_core::assert_supported_dimension::<D>();
    values[D - 1]
}

/// `x^n` for a small constant `n`, by repeated multiplication (unrolled once
/// inlined; `powi` makes no promise about how it rounds).
#[inline(always)]
fn pow(x: f64, n: u32) -> f64 {
    let mut p = 1.0;
    for _ in 0..n {
        p *= x;
    }
    p
}

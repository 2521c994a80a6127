//! The simulation box: its extent and, per axis, an open or periodic boundary.

use crate::Vector;

/// The boundary condition of one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Boundary {
    /// Nothing wraps: particles may leave the nominal extent, and pairs across
    /// it do not interact.
    Open,
    /// The axis wraps with period `upper - lower`; separations use the minimum
    /// image.
    Periodic,
}

/// Why a [`Domain`] could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DomainError {
    /// A bound is NaN or infinite.
    #[error("domain bound on axis {axis} is not finite (lower {lower}, upper {upper})")]
    NotFinite {
        /// The axis, 0-based.
        axis: usize,
        /// The lower bound given.
        lower: f64,
        /// The upper bound given.
        upper: f64,
    },
    /// `upper <= lower` on some axis.
    #[error("domain axis {axis} is empty: upper bound {upper} must exceed lower bound {lower}")]
    Empty {
        /// The axis, 0-based.
        axis: usize,
        /// The lower bound given.
        lower: f64,
        /// The upper bound given.
        upper: f64,
    },
}

/// An axis-aligned box `[lower, upper)` with a boundary condition per axis.
///
/// On an open axis the bounds only describe where the particles started (they
/// are written to snapshots as `BoxSize`); on a periodic axis they are the
/// period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain<const D: usize> {
    lower: Vector<D>,
    upper: Vector<D>,
    boundary: [Boundary; D],
    /// `upper - lower` on periodic axes, 0 on open ones (so that the minimum
    /// image is one fused expression per axis).
    period: Vector<D>,
    inverse_period: Vector<D>,
}

impl<const D: usize> Domain<D> {
    /// A box with the given boundary per axis.
    pub fn new(
        lower: Vector<D>,
        upper: Vector<D>,
        boundary: [Boundary; D],
    ) -> Result<Self, DomainError> {
        crate::assert_supported_dimension::<D>();
        let mut period = Vector::ZERO;
        let mut inverse_period = Vector::ZERO;
        for axis in 0..D {
            let (lo, up) = (lower[axis], upper[axis]);
            if !lo.is_finite() || !up.is_finite() {
                return Err(DomainError::NotFinite {
                    axis,
                    lower: lo,
                    upper: up,
                });
            }
            if up <= lo {
                return Err(DomainError::Empty {
                    axis,
                    lower: lo,
                    upper: up,
                });
            }
            if boundary[axis] == Boundary::Periodic {
                period[axis] = up - lo;
                inverse_period[axis] = 1.0 / (up - lo);
            }
        }
        Ok(Self {
            lower,
            upper,
            boundary,
            period,
            inverse_period,
        })
    }

    /// A box open on every axis.
    pub fn open(lower: Vector<D>, upper: Vector<D>) -> Result<Self, DomainError> {
        Self::new(lower, upper, [Boundary::Open; D])
    }

    /// A box periodic on every axis.
    pub fn periodic(lower: Vector<D>, upper: Vector<D>) -> Result<Self, DomainError> {
        Self::new(lower, upper, [Boundary::Periodic; D])
    }

    /// The lower corner.
    #[inline]
    pub fn lower(&self) -> Vector<D> {
        self.lower
    }

    /// The upper corner.
    #[inline]
    pub fn upper(&self) -> Vector<D> {
        self.upper
    }

    /// The extent `upper - lower` on every axis.
    #[inline]
    pub fn size(&self) -> Vector<D> {
        self.upper - self.lower
    }

    /// The boundary condition of every axis.
    #[inline]
    pub fn boundaries(&self) -> [Boundary; D] {
        self.boundary
    }

    /// True if `axis` is periodic.
    #[inline]
    pub fn is_periodic(&self, axis: usize) -> bool {
        self.boundary[axis] == Boundary::Periodic
    }

    /// True if any axis is periodic.
    #[inline]
    pub fn any_periodic(&self) -> bool {
        self.boundary.contains(&Boundary::Periodic)
    }

    /// The period of `axis`, or `None` if it is open.
    #[inline]
    pub fn period(&self, axis: usize) -> Option<f64> {
        self.is_periodic(axis).then(|| self.period[axis])
    }

    /// The minimum image of a separation `dx = x_i - x_j`: on each periodic
    /// axis of period `L`, `dx - L round(dx / L)`, so that `|dx| <= L / 2`.
    /// Open axes are returned unchanged.
    #[inline]
    pub fn minimum_image(&self, dx: Vector<D>) -> Vector<D> {
        let mut out = dx;
        for axis in 0..D {
            // period = 0 on open axes, so this is the identity there. The
            // nearest whole number of periods is sign(s) trunc(|s| + 1/2)
            // (`f64::round` is a libm call on baseline x86_64, too slow for
            // the inner loop of every pass). Between particles inside the
            // box |s| < 1, so the truncation is 0 or 1: a comparison, not a
            // conversion (which also tests for NaN and overflow); the cast
            // is left for separations of a period or more.
            let s = dx[axis] * self.inverse_period[axis];
            let t = s.abs() + 0.5;
            let whole = if t < 2.0 {
                f64::from(u8::from(t >= 1.0))
            } else {
                t as i64 as f64
            };
            out[axis] = dx[axis] - self.period[axis] * whole.copysign(s);
        }
        out
    }

    /// The separation `x_i - x_j` under the minimum-image convention.
    #[inline]
    pub fn separation(&self, x_i: Vector<D>, x_j: Vector<D>) -> Vector<D> {
        self.minimum_image(x_i - x_j)
    }

    /// Maps a position into `[lower, upper)` on every periodic axis; open axes
    /// are left alone.
    #[inline]
    pub fn wrap(&self, x: Vector<D>) -> Vector<D> {
        let mut out = x;
        for axis in 0..D {
            if self.is_periodic(axis) {
                let (lo, l) = (self.lower[axis], self.period[axis]);
                let mut y = x[axis] - l * ((x[axis] - lo) * self.inverse_period[axis]).floor();
                // Rounding can land exactly on the upper face (or a hair below
                // the lower one); fold those onto the half-open interval.
                if y >= self.upper[axis] {
                    y -= l;
                }
                if y < lo {
                    y = lo;
                }
                out[axis] = y;
            }
        }
        out
    }

    /// True if `x` lies in `[lower, upper)` on every axis.
    #[inline]
    pub fn contains(&self, x: Vector<D>) -> bool {
        (0..D).all(|axis| x[axis] >= self.lower[axis] && x[axis] < self.upper[axis])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn mixed() -> Domain<3> {
        Domain::new(
            Vector([-0.5, 0.0, 1.0]),
            Vector([0.5, 2.0, 4.0]),
            [Boundary::Open, Boundary::Periodic, Boundary::Periodic],
        )
        .unwrap()
    }

    #[test]
    fn empty_and_non_finite_boxes_are_rejected() {
        assert!(matches!(
            Domain::<2>::open(Vector([0.0, 1.0]), Vector([1.0, 1.0])),
            Err(DomainError::Empty { axis: 1, .. })
        ));
        assert!(matches!(
            Domain::<1>::open(Vector([f64::NAN]), Vector([1.0])),
            Err(DomainError::NotFinite { axis: 0, .. })
        ));
        assert!(matches!(
            Domain::<1>::periodic(Vector([0.0]), Vector([f64::INFINITY])),
            Err(DomainError::NotFinite { axis: 0, .. })
        ));
    }

    /// The comparison gives the same bits as the truncation by a cast
    /// that it replaces, `sign(s) trunc(|s| + 1/2)`, at the thresholds and
    /// beyond a period.
    #[test]
    fn minimum_image_rounds_as_the_cast_does() {
        let domain = Domain::<1>::periodic(Vector([-0.5]), Vector([0.7])).unwrap();
        let l = domain.size()[0];
        let cast = |dx: f64| {
            let s = dx * (1.0 / l);
            dx - l * ((s.abs() + 0.5) as i64 as f64).copysign(s)
        };
        let mut cases = vec![0.0, -0.0, 1e-300, f64::NAN, 1e300, -1e300];
        for k in [0.5, 1.5, 2.5, 1.0, 3.0] {
            for sign in [1.0, -1.0] {
                let x: f64 = sign * k * l;
                cases.extend([x, x.next_up(), x.next_down(), x.next_up().next_up()]);
            }
        }
        let mut state = 7u64;
        for _ in 0..10_000 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
            cases.push(((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 8.0 * l);
        }
        for dx in cases {
            let ours = domain.minimum_image(Vector([dx]))[0];
            assert!(
                ours.to_bits() == cast(dx).to_bits() || (ours.is_nan() && cast(dx).is_nan()),
                "dx = {dx:e}: {ours:e} against {:e}",
                cast(dx)
            );
        }
    }

    #[test]
    fn minimum_image_only_touches_periodic_axes() {
        let d = mixed();
        let dx = d.minimum_image(Vector([0.9, 1.9, -2.9]));
        assert_eq!(dx[0], 0.9);
        assert!((dx[1] - (-0.1)).abs() < 1e-15);
        assert!((dx[2] - 0.1).abs() < 1e-15);
        assert_eq!(d.period(0), None);
        assert_eq!(d.period(2), Some(3.0));
    }

    #[test]
    fn wrap_puts_points_on_the_half_open_interval() {
        let d = mixed();
        let x = d.wrap(Vector([7.0, 2.0, 0.999_999_999]));
        assert_eq!(x[0], 7.0);
        assert_eq!(x[1], 0.0);
        assert!(x[2] >= 1.0 && x[2] < 4.0);
        // The face itself belongs to the lower side.
        assert_eq!(d.wrap(Vector([0.0, 2.0, 4.0]))[2], 1.0);
    }

    proptest! {
        #[test]
        fn minimum_image_is_the_shortest_image(
            a in prop::array::uniform3(-10.0f64..10.0),
            b in prop::array::uniform3(-10.0f64..10.0),
        ) {
            let d = mixed();
            let dx = d.separation(Vector(a), Vector(b));
            for axis in 1..3 {
                let l = d.period(axis).unwrap();
                prop_assert!(dx[axis].abs() <= 0.5 * l * (1.0 + 1e-12));
                // It is an image: it differs from the raw separation by a whole number of periods.
                let k = (a[axis] - b[axis] - dx[axis]) / l;
                prop_assert!((k - k.round()).abs() < 1e-9);
            }
            prop_assert_eq!(dx[0], a[0] - b[0]);
        }

        #[test]
        fn wrapped_points_are_inside_and_equivalent(x in prop::array::uniform3(-100.0f64..100.0)) {
            let d = mixed();
            let w = d.wrap(Vector(x));
            for axis in 1..3 {
                prop_assert!(w[axis] >= d.lower()[axis] && w[axis] < d.upper()[axis]);
                prop_assert!(d.separation(w, Vector(x))[axis].abs() < 1e-9);
            }
        }
    }
}

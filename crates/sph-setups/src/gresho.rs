//! The Gresho-Chan vortex (Gresho & Chan 1990; Liska & Wendroff 2003,
//! section 4.4): a steady, differentially rotating flow held by its pressure
//! gradient, the standard test of how much a scheme's dissipation and its
//! zeroth-order errors disturb a smooth shear flow.

use crate::glass::Arrange;
use crate::lattice::UnitBox;
use crate::parameters::{Key, Parameters};
use crate::{Definition, ExactState, InitialConditions, Measure, Profile, Setup, SetupError};
use sph_core::{Domain, EquationOfState, Particles, Vector};

/// The Gresho-Chan vortex in the periodic box `[-1/2, 1/2]^2`: density 1 and
/// the azimuthal velocity and pressure
///
/// ```text
/// v_phi(r) = 5 r          P(r) = 5 + 25/2 r^2                        r < 0.2
///          = 2 - 5 r             9 + 25/2 r^2 - 20 r + 4 ln(5 r)     0.2 <= r < 0.4
///          = 0                   3 + 4 ln 2                          r >= 0.4
/// ```
///
/// which satisfy `dP/dr = rho v_phi^2 / r`, so the flow is an exact steady
/// solution of the Euler equations for every `gamma` (Liska & Wendroff
/// 2003, eqs. 4.5-4.6). Particles start on a square lattice of
/// `resolution` points per unit length, with the exact velocities and the
/// internal energies of the exact pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gresho {
    /// Particles per unit length.
    pub resolution: f64,
}

/// The radius inside which the errors are measured: the vortex and its
/// still surroundings, out to the largest circle inside the box.
pub const GRESHO_REGION: f64 = 0.5;

impl Gresho {
    /// The exact azimuthal velocity at radius `r`.
    pub fn azimuthal_velocity(r: f64) -> f64 {
        if r < 0.2 {
            5.0 * r
        } else if r < 0.4 {
            2.0 - 5.0 * r
        } else {
            0.0
        }
    }

    /// The exact pressure at radius `r`.
    pub fn pressure(r: f64) -> f64 {
        if r < 0.2 {
            5.0 + 12.5 * r * r
        } else if r < 0.4 {
            9.0 + 12.5 * r * r - 20.0 * r + 4.0 * (5.0 * r).ln()
        } else {
            3.0 + 4.0 * 2f64.ln()
        }
    }

    fn check<const D: usize>(&self) -> Result<UnitBox, SetupError> {
        crate::defined_in::<Self>(D)?;
        UnitBox::new::<D>(self.resolution)
    }

    /// The particle's radius and azimuthal velocity.
    pub fn project(x: &[f64], v: &[f64]) -> (f64, f64) {
        let r = x[0].hypot(x[1]);
        let v_phi = if r > 0.0 {
            (x[0] * v[1] - x[1] * v[0]) / r
        } else {
            0.0
        };
        (r, v_phi)
    }
}

impl Definition for Gresho {
    const KIND: &'static str = "gresho";
    const DIMENSIONS: &'static [usize] = &[2];
    const PROFILE: Profile = Profile::Azimuthal;
    /// The initial state: the flow is steady.
    type Solution = ();
    const KEYS: &'static [Key] = &[];

    fn from_parameters(p: &Parameters) -> Result<Self, SetupError> {
        Ok(Self {
            resolution: p.resolution,
        })
    }

    fn title(&self) -> String {
        "Gresho-Chan vortex".to_owned()
    }

    fn solution(&self, _dimension: usize) -> Result<(), SetupError> {
        Ok(())
    }

    /// Out to [`GRESHO_REGION`].
    fn profile_range(&self, _: &(), _t: f64) -> (f64, f64) {
        (0.0, GRESHO_REGION)
    }

    /// The exact state at radius `r` (at any time: the flow is steady); `v`
    /// is the azimuthal velocity.
    fn exact_at(&self, _: &(), r: f64, _t: f64) -> ExactState {
        ExactState {
            rho: 1.0,
            v: Self::azimuthal_velocity(r),
            p: Self::pressure(r),
        }
    }

    /// How many particles [`Setup::build`] would make.
    fn particle_count<const D: usize>(&self, _eta: f64, _zeta: f64) -> Result<usize, SetupError> {
        Ok(self.check::<D>()?.count)
    }

    /// The periodic box.
    fn domain<const D: usize>(&self, _eta: f64, _zeta: f64) -> Result<Domain<D>, SetupError> {
        self.check::<D>()?;
        Ok(UnitBox::domain())
    }

    /// The errors of `particles`: L1 of the azimuthal velocity and of the
    /// pressure over the particles with `r < 0.5` (mean of `|q_i -
    /// q_exact(r_i)|`).
    fn measure<const D: usize>(
        &self,
        _: &(),
        particles: &Particles<D>,
        _t: f64,
    ) -> Result<Vec<Measure>, SetupError> {
        let mut sums = [0.0; 2];
        let mut count = 0usize;
        for i in 0..particles.len() {
            let (r, v_phi) = Self::project(&particles.position[i].0, &particles.velocity[i].0);
            if r >= GRESHO_REGION {
                continue;
            }
            sums[0] += (v_phi - Self::azimuthal_velocity(r)).abs();
            sums[1] += (particles.pressure[i] - Self::pressure(r)).abs();
            count += 1;
        }
        let mean = |s: f64| s / count.max(1) as f64;
        Ok(vec![
            Measure {
                name: "vphi",
                label: "L1(v_phi)",
                value: mean(sums[0]),
            },
            Measure {
                name: "p",
                label: "L1(P)",
                value: mean(sums[1]),
            },
        ])
    }
}

impl Setup for Gresho {
    /// Builds the particles (2D only) at the points `place` gives for the
    /// lattice, with the vortex's velocity and pressure there; `eta` gives
    /// the first guess of `h`.
    fn build_with<const D: usize>(
        &self,
        eos: &impl EquationOfState,
        eta: f64,
        _zeta: f64,
        place: &mut impl Arrange<D>,
    ) -> Result<InitialConditions<D>, SetupError> {
        let lattice = self.check::<D>()?;
        let dx = lattice.dx;
        let mass = lattice.mass::<D>(1.0);
        let points = lattice.arrange(place, "gresho", 1.0)?;
        let mut particles = Particles::with_capacity(lattice.count);
        for x in points {
            let r = x.norm();
            let speed = Self::azimuthal_velocity(r);
            let mut v = Vector::ZERO;
            if r > 0.0 {
                // e_phi = (-y, x) / r.
                v[0] = -speed * x[1] / r;
                v[1] = speed * x[0] / r;
            }
            let u = eos.internal_energy(1.0, Self::pressure(r));
            particles.push(x, v, mass, u, eta * dx);
        }
        Ok(InitialConditions {
            particles,
            domain: UnitBox::domain(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sph_core::IdealGas;

    #[test]
    fn the_pressure_balances_the_centrifugal_force() {
        // dP/dr = v_phi^2 / r, by central differences, in each ring.
        for k in 1..60 {
            let r = 0.005 + 0.0075 * k as f64;
            if (r - 0.2).abs() < 0.01 || (r - 0.4).abs() < 0.01 {
                continue;
            }
            let d = 1e-6;
            let dp = (Gresho::pressure(r + d) - Gresho::pressure(r - d)) / (2.0 * d);
            let v = Gresho::azimuthal_velocity(r);
            assert!(
                (dp - v * v / r).abs() < 1e-6,
                "r = {r}: {dp} vs {}",
                v * v / r
            );
        }
        // Continuous at the ring edges.
        for r in [0.2, 0.4] {
            assert!((Gresho::pressure(r - 1e-12) - Gresho::pressure(r)).abs() < 1e-9);
            assert!(
                (Gresho::azimuthal_velocity(r - 1e-12) - Gresho::azimuthal_velocity(r)).abs()
                    < 1e-9
            );
        }
    }

    #[test]
    fn the_initial_state_measures_zero_error_and_other_dimensions_are_refused() {
        let eos = IdealGas::new(5.0 / 3.0).unwrap();
        let ic = Gresho { resolution: 40.0 }
            .build::<2>(&eos, 1.0, 2.0)
            .unwrap();
        assert_eq!(ic.particles.len(), 1600);
        let mut p = ic.particles;
        p.density.fill(1.0);
        p.apply_eos(&eos);
        let m = Gresho { resolution: 40.0 }.measure(&(), &p, 0.0).unwrap();
        assert!(m.iter().all(|m| m.value < 1e-12), "{m:?}");
        let err = Gresho { resolution: 40.0 }
            .build::<3>(&eos, 1.0, 2.0)
            .unwrap_err();
        assert!(err.to_string().contains("problem.dimension"), "{err}");
    }
}

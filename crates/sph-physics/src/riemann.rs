//! The exact Riemann solver for an ideal gas (Toro 2009, chapter 4).
//!
//! Two constant states meet at `x = 0` at `t = 0`; the solution is
//! self-similar in `xi = x / t`: a left wave (shock or rarefaction), a contact
//! and a right wave, with the star region between them at pressure `p*` and
//! velocity `u*`. `p*` is the root of the pressure function (Toro eq. 4.5)
//!
//! ```text
//! f(p) = f_L(p) + f_R(p) + (u_R - u_L),
//! f_K(p) = (p - p_K) sqrt(A_K / (p + B_K))                       p > p_K (shock)
//!        = 2 c_K / (gamma - 1) ((p / p_K)^((gamma-1)/(2 gamma)) - 1)   p <= p_K (rarefaction)
//! A_K = 2 / ((gamma + 1) rho_K),   B_K = (gamma - 1) / (gamma + 1) p_K,
//! ```
//!
//! found by Newton-Raphson from Toro's adaptive guess (the linearised, the
//! two-rarefaction or the two-shock value: eqs. 9.20, 4.46, 4.47),
//! and `u* = (u_L + u_R)/2 + (f_R(p*) - f_L(p*))/2` (eq. 4.9).

/// A primitive state: density, velocity along the normal, pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimitiveState {
    /// Density `rho`.
    pub rho: f64,
    /// Velocity `u` along the axis of the problem.
    pub u: f64,
    /// Pressure `p`.
    pub p: f64,
}

impl PrimitiveState {
    /// A state from density, velocity and pressure.
    pub const fn new(rho: f64, u: f64, p: f64) -> Self {
        Self { rho, u, p }
    }
}

/// Why a Riemann problem has no solution of the kind this solver gives.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RiemannError {
    /// A state is unphysical.
    #[error(
        "invalid {side} state (rho = {rho}, u = {u}, p = {p}): need rho > 0, p >= 0, all finite"
    )]
    InvalidState {
        /// `"left"` or `"right"`.
        side: &'static str,
        /// Density.
        rho: f64,
        /// Velocity.
        u: f64,
        /// Pressure.
        p: f64,
    },
    /// The states separate so fast that a vacuum forms between them
    /// (Toro eq. 4.40: `2 (c_L + c_R) / (gamma - 1) <= u_R - u_L`).
    #[error(
        "the states generate a vacuum: u_R - u_L = {velocity_difference} >= 2 (c_L + c_R) / (gamma - 1) \
         = {critical}; the exact solver here does not treat vacuum"
    )]
    Vacuum {
        /// `u_R - u_L`.
        velocity_difference: f64,
        /// The pressure-positivity limit `2 (c_L + c_R) / (gamma - 1)`.
        critical: f64,
    },
    /// The adiabatic index is not above 1.
    #[error("gamma = {0} is invalid for the exact Riemann solver: it must be > 1")]
    InvalidGamma(f64),
    /// Newton's iteration did not converge (should not happen for valid states).
    #[error("the exact Riemann solver did not converge in {0} iterations")]
    NoConvergence(usize),
}

/// The solution of one Riemann problem: the star state and everything
/// needed to sample the whole fan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RiemannSolution {
    /// The left state.
    pub left: PrimitiveState,
    /// The right state.
    pub right: PrimitiveState,
    /// Pressure in the star region `p*`.
    pub p_star: f64,
    /// Velocity in the star region `u*` (the contact's speed).
    pub u_star: f64,
    gamma: f64,
}

/// The exact solver for an ideal gas of adiabatic index `gamma`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactRiemann {
    gamma: f64,
}

const MAX_ITERATIONS: usize = 100;
/// The relative step of Newton's iteration at which it stops, returning the
/// iterate it has just stepped to. The aim is `p*` to about 1e-14 relative
/// (Toro stops at 1e-6): the iteration converges quadratically
/// (`e_{k+1} ~ K e_k^2`, `K = p f''/(2 f')` of order 1), so after a step of
/// 1e-7 the new iterate is already within about 1e-14, and the step that
/// would confirm it (a third of the solver's cost for the close states of
/// most pairs, each rarefaction side a power) changes nothing that matters.
/// The residual test below checks `f(p*) = 0` to 1e-12 of its terms over
/// thirty thousand random problems; stopping at 1e-4 fails it.
const STEP_TOLERANCE: f64 = 1e-7;

impl ExactRiemann {
    /// A solver for adiabatic index `gamma > 1`.
    pub fn new(gamma: f64) -> Result<Self, RiemannError> {
        if gamma.is_finite() && gamma > 1.0 {
            Ok(Self { gamma })
        } else {
            Err(RiemannError::InvalidGamma(gamma))
        }
    }

    /// The adiabatic index.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    fn sound_speed(&self, s: &PrimitiveState) -> f64 {
        (self.gamma * s.p / s.rho).sqrt()
    }

    /// `f_K(p)` and `f_K'(p)` (Toro eqs. 4.6, 4.7, 4.37) for the side `s`
    /// with sound speed `c`. One power per rarefaction: `f_K'` uses
    /// `(p/p_K)^(-(gamma+1)/(2 gamma)) = (p/p_K)^z / (p/p_K)`, `z = (gamma-1)/(2 gamma)`.
    #[inline]
    fn pressure_function(&self, p: f64, s: &PrimitiveState, c: f64) -> (f64, f64) {
        let g = self.gamma;
        if p > s.p {
            let a = 2.0 / ((g + 1.0) * s.rho);
            let b = (g - 1.0) / (g + 1.0) * s.p;
            let q = (a / (p + b)).sqrt();
            ((p - s.p) * q, q * (1.0 - 0.5 * (p - s.p) / (p + b)))
        } else {
            let ratio = p / s.p;
            let power = ratio.powf((g - 1.0) / (2.0 * g));
            let derivative = if ratio > 0.0 {
                power / (ratio * s.rho * c)
            } else {
                f64::INFINITY
            };
            (2.0 * c / (g - 1.0) * (power - 1.0), derivative)
        }
    }

    /// Solves the Riemann problem between `left` and `right`.
    pub fn solve(
        &self,
        left: PrimitiveState,
        right: PrimitiveState,
    ) -> Result<RiemannSolution, RiemannError> {
        for (side, s) in [("left", &left), ("right", &right)] {
            if !(s.rho > 0.0
                && s.p >= 0.0
                && s.rho.is_finite()
                && s.u.is_finite()
                && s.p.is_finite())
            {
                return Err(RiemannError::InvalidState {
                    side,
                    rho: s.rho,
                    u: s.u,
                    p: s.p,
                });
            }
        }
        let g = self.gamma;
        let (c_l, c_r) = (self.sound_speed(&left), self.sound_speed(&right));
        let du = right.u - left.u;
        let critical = 2.0 * (c_l + c_r) / (g - 1.0);
        if critical <= du {
            return Err(RiemannError::Vacuum {
                velocity_difference: du,
                critical,
            });
        }
        let p_min = left.p.min(right.p);
        let p_max = left.p.max(right.p);
        // Toro's adaptive choice of the starting guess (section 9.5.1, with
        // his Q_user = 2): the primitive-variable guess (eq. 9.20) between
        // close pressures, which costs no power and is second-order
        // accurate there; below both pressures the two-rarefaction guess
        // (eq. 4.46), exact when both waves are rarefactions; otherwise the
        // two-shock guess (eq. 4.47), which costs roots, not powers (the
        // two-rarefaction guess took three powers for every approaching
        // pair: a quarter of the solver's cost in a smooth flow, where
        // nearly every pair falls outside the first case because its two
        // pressures are nearly equal). Newton's iteration then converges to
        // the same root either way; only the number of iterations differs.
        let p_pv = 0.5 * (left.p + right.p) - 0.125 * du * (left.rho + right.rho) * (c_l + c_r);
        let z = (g - 1.0) / (2.0 * g);
        let mut p = if p_min > 0.0 && p_max < 2.0 * p_min && p_min <= p_pv && p_pv <= p_max {
            p_pv
        } else if p_pv < p_min && p_min > 0.0 {
            ((c_l + c_r - 0.5 * (g - 1.0) * du) / (c_l / left.p.powf(z) + c_r / right.p.powf(z)))
                .powf(1.0 / z)
        } else if p_pv > 0.0 {
            // g_K(p) = sqrt(A_K / (p + B_K)) at the linearised guess.
            let g_k = |s: &PrimitiveState| {
                (2.0 / ((g + 1.0) * s.rho) / (p_pv + (g - 1.0) / (g + 1.0) * s.p)).sqrt()
            };
            let (g_l, g_r) = (g_k(&left), g_k(&right));
            (g_l * left.p + g_r * right.p - du) / (g_l + g_r)
        } else {
            0.5 * (left.p + right.p)
        };
        if !(p > 0.0) || !p.is_finite() {
            p = 1e-300_f64.max(0.5 * (left.p + right.p));
        }
        for _ in 0..MAX_ITERATIONS {
            let (f_l, df_l) = self.pressure_function(p, &left, c_l);
            let (f_r, df_r) = self.pressure_function(p, &right, c_r);
            let mut next = p - (f_l + f_r + du) / (df_l + df_r);
            if !(next > 0.0) {
                // Newton overshot below zero: halve towards zero instead.
                next = 0.5 * p;
            }
            let change = 2.0 * (next - p).abs() / (next + p);
            if change < STEP_TOLERANCE {
                // `f_K(p*)` from the last evaluation, moved to `p*` along
                // its tangent: the step is below 1e-7 relative, so the
                // neglected `f'' dp^2 / 2` is about 1e-14 relative. Where
                // `f'` is infinite (a vanishing pressure ratio near vacuum)
                // the move is not finite: `f_K(p*)` is evaluated instead.
                let dp = next - p;
                let (mut f_l, mut f_r) = (f_l + df_l * dp, f_r + df_r * dp);
                if !(f_l.is_finite() && f_r.is_finite()) {
                    f_l = self.pressure_function(next, &left, c_l).0;
                    f_r = self.pressure_function(next, &right, c_r).0;
                }
                return Ok(RiemannSolution {
                    left,
                    right,
                    p_star: next,
                    u_star: 0.5 * (left.u + right.u) + 0.5 * (f_r - f_l),
                    gamma: g,
                });
            }
            p = next;
        }
        Err(RiemannError::NoConvergence(MAX_ITERATIONS))
    }
}

impl RiemannSolution {
    /// The state at `xi = x / t` (Toro section 4.5, Fig. 4.14).
    pub fn sample(&self, xi: f64) -> PrimitiveState {
        let g = self.gamma;
        let (p_star, u_star) = (self.p_star, self.u_star);
        let gm = (g - 1.0) / (g + 1.0);
        if xi <= u_star {
            let s = self.left;
            let c = (g * s.p / s.rho).sqrt();
            if p_star > s.p {
                // Left shock.
                let ratio = p_star / s.p;
                let speed =
                    s.u - c * ((g + 1.0) / (2.0 * g) * ratio + (g - 1.0) / (2.0 * g)).sqrt();
                if xi <= speed {
                    s
                } else {
                    PrimitiveState::new(s.rho * (ratio + gm) / (gm * ratio + 1.0), u_star, p_star)
                }
            } else {
                // Left rarefaction.
                let c_star = c * (p_star / s.p).powf((g - 1.0) / (2.0 * g));
                let (head, tail) = (s.u - c, u_star - c_star);
                if xi <= head {
                    s
                } else if xi >= tail {
                    PrimitiveState::new(s.rho * (p_star / s.p).powf(1.0 / g), u_star, p_star)
                } else {
                    let f = 2.0 / (g + 1.0) + gm / c * (s.u - xi);
                    PrimitiveState::new(
                        s.rho * f.powf(2.0 / (g - 1.0)),
                        2.0 / (g + 1.0) * (c + 0.5 * (g - 1.0) * s.u + xi),
                        s.p * f.powf(2.0 * g / (g - 1.0)),
                    )
                }
            }
        } else {
            let s = self.right;
            let c = (g * s.p / s.rho).sqrt();
            if p_star > s.p {
                // Right shock.
                let ratio = p_star / s.p;
                let speed =
                    s.u + c * ((g + 1.0) / (2.0 * g) * ratio + (g - 1.0) / (2.0 * g)).sqrt();
                if xi >= speed {
                    s
                } else {
                    PrimitiveState::new(s.rho * (ratio + gm) / (gm * ratio + 1.0), u_star, p_star)
                }
            } else {
                // Right rarefaction.
                let c_star = c * (p_star / s.p).powf((g - 1.0) / (2.0 * g));
                let (head, tail) = (s.u + c, u_star + c_star);
                if xi >= head {
                    s
                } else if xi <= tail {
                    PrimitiveState::new(s.rho * (p_star / s.p).powf(1.0 / g), u_star, p_star)
                } else {
                    let f = 2.0 / (g + 1.0) - gm / c * (s.u - xi);
                    PrimitiveState::new(
                        s.rho * f.powf(2.0 / (g - 1.0)),
                        2.0 / (g + 1.0) * (-c + 0.5 * (g - 1.0) * s.u + xi),
                        s.p * f.powf(2.0 * g / (g - 1.0)),
                    )
                }
            }
        }
    }

    /// The densities of the star region left and right of the contact,
    /// `(rho*_L, rho*_R)`: behind a shock (Toro eq. 4.50) or at the tail of a
    /// rarefaction (eq. 4.53). With the initial densities they bound the
    /// density everywhere in the solution.
    pub fn star_densities(&self) -> (f64, f64) {
        let g = self.gamma;
        let gm = (g - 1.0) / (g + 1.0);
        let star = |s: &PrimitiveState| {
            let ratio = self.p_star / s.p;
            if self.p_star > s.p {
                s.rho * (ratio + gm) / (gm * ratio + 1.0)
            } else {
                s.rho * ratio.powf(1.0 / g)
            }
        };
        (star(&self.left), star(&self.right))
    }

    /// The speeds of the outermost wave fronts, `(leftmost, rightmost)`: a
    /// shock's speed or a rarefaction head's. Nothing outside them has moved.
    pub fn extreme_speeds(&self) -> (f64, f64) {
        let g = self.gamma;
        let speed = |s: &PrimitiveState, sign: f64| {
            let c = (g * s.p / s.rho).sqrt();
            if self.p_star > s.p {
                let ratio = self.p_star / s.p;
                s.u + sign * c * ((g + 1.0) / (2.0 * g) * ratio + (g - 1.0) / (2.0 * g)).sqrt()
            } else {
                s.u + sign * c
            }
        };
        (speed(&self.left, -1.0), speed(&self.right, 1.0))
    }
}

/// Which Riemann solver gives the star state of a pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RiemannSolverKind {
    /// [`ExactRiemann`] (Toro chapter 4).
    Exact,
    /// HLLC (Toro chapter 10) with Davis wave-speed estimates.
    Hllc,
}

/// The star pressure and velocity `(p*, u*)` of the problem `left | right`
/// by the chosen solver. Where the two states separate into vacuum (no star
/// region), the result is `p* = 0`, `u* = (u_L + u_R)/2`: the pair exerts no
/// force, as two particles flying apart should not.
pub fn star_state(
    kind: RiemannSolverKind,
    gamma: f64,
    left: PrimitiveState,
    right: PrimitiveState,
) -> (f64, f64) {
    match kind {
        RiemannSolverKind::Exact => match (ExactRiemann { gamma }).solve(left, right) {
            Ok(s) => (s.p_star, s.u_star),
            Err(_) => (0.0, 0.5 * (left.u + right.u)),
        },
        RiemannSolverKind::Hllc => hllc_star(gamma, left, right),
    }
}

/// The linearised (primitive-variable) star pressure,
/// `(p_L + p_R)/2 - (u_R - u_L)(rho_L + rho_R)(c_L + c_R)/8`, clipped at zero
/// (Toro 2009, eq. 9.20); `c_L`, `c_R` the sound speeds.
pub fn pvrs_pressure(left: PrimitiveState, right: PrimitiveState, c_l: f64, c_r: f64) -> f64 {
    (0.5 * (left.p + right.p) - 0.125 * (right.u - left.u) * (left.rho + right.rho) * (c_l + c_r))
        .max(0.0)
}

/// The factor `q_K` of the wave speed `u_K -/+ c_K q_K` on side `K` for a
/// star pressure `p_star`: `sqrt(1 + (gamma+1)/(2 gamma) (p*/p_K - 1))` for a
/// shock (`p* > p_K`) and 1 for a rarefaction (Toro 2009, eq. 9.44).
pub fn shock_speed_factor(gamma: f64, p_star: f64, p_k: f64) -> f64 {
    if p_star > p_k && p_k > 0.0 {
        (1.0 + (gamma + 1.0) / (2.0 * gamma) * (p_star / p_k - 1.0)).sqrt()
    } else {
        1.0
    }
}

/// The HLLC star state (Toro 2009, section 10.4) with the pressure-based
/// wave-speed estimates of Toro section 10.5.2 (eqs. 10.59-10.62), from the
/// star-pressure guess `p_0` of the adaptive noniterative solver (Toro
/// section 9.5.2: the linearised PVRS value where the states are close, the
/// two-rarefaction value where it falls below both pressures, the two-shock
/// value otherwise): `S_L = u_L - c_L q_L`, `S_R = u_R + c_R q_R` with
/// `q_K = sqrt(1 + (gamma + 1)/(2 gamma) (p_0/p_K - 1))` where `p_0 > p_K`
/// (a shock) and 1 otherwise; the contact speed (eq. 10.37)
///
/// ```text
/// S* = (p_R - p_L + rho_L u_L (S_L - u_L) - rho_R u_R (S_R - u_R)) / (rho_L (S_L - u_L) - rho_R (S_R - u_R))
/// ```
///
/// and the star pressure as the mean of its left and right expressions
/// (eq. 10.42), symmetric in the two sides. Exact for an isolated contact;
/// approximate otherwise (for Sod, `p*` 0.243 and `u*` 0.640 against the
/// exact 0.303 and 0.927).
pub fn hllc_star(gamma: f64, left: PrimitiveState, right: PrimitiveState) -> (f64, f64) {
    let c_l = (gamma * left.p / left.rho).sqrt();
    let c_r = (gamma * right.p / right.rho).sqrt();
    let du = right.u - left.u;
    let p_pvrs = pvrs_pressure(left, right, c_l, c_r);
    let (p_min, p_max) = (left.p.min(right.p), left.p.max(right.p));
    let p_0 = if p_max <= 2.0 * p_min && p_min <= p_pvrs && p_pvrs <= p_max || p_min <= 0.0 {
        p_pvrs
    } else if p_pvrs < p_min {
        // Two rarefactions (Toro eq. 9.32).
        let z = (gamma - 1.0) / (2.0 * gamma);
        ((c_l + c_r - 0.5 * (gamma - 1.0) * du) / (c_l / left.p.powf(z) + c_r / right.p.powf(z)))
            .powf(1.0 / z)
    } else {
        // Two shocks (Toro eq. 9.42), linearised about the PVRS value.
        let g_k = |s: &PrimitiveState| {
            let a = 2.0 / ((gamma + 1.0) * s.rho);
            let b = (gamma - 1.0) / (gamma + 1.0) * s.p;
            (a / (p_pvrs + b)).sqrt()
        };
        let (g_l, g_r) = (g_k(&left), g_k(&right));
        ((g_l * left.p + g_r * right.p - du) / (g_l + g_r)).max(0.0)
    };
    let s_l = left.u - c_l * shock_speed_factor(gamma, p_0, left.p);
    let s_r = right.u + c_r * shock_speed_factor(gamma, p_0, right.p);
    let q_l = left.rho * (s_l - left.u);
    let q_r = right.rho * (s_r - right.u);
    let denominator = q_l - q_r;
    if !(denominator.abs() > 0.0) {
        return (0.5 * (left.p + right.p), 0.5 * (left.u + right.u));
    }
    let s_star = (right.p - left.p + left.u * q_l - right.u * q_r) / denominator;
    let p_star = 0.5 * ((left.p + q_l * (s_star - left.u)) + (right.p + q_r * (s_star - right.u)));
    (p_star.max(0.0), s_star)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solve(l: [f64; 3], r: [f64; 3]) -> RiemannSolution {
        ExactRiemann::new(1.4)
            .unwrap()
            .solve(
                PrimitiveState::new(l[0], l[1], l[2]),
                PrimitiveState::new(r[0], r[1], r[2]),
            )
            .unwrap()
    }

    #[test]
    fn toro_table_4_3_star_states() {
        // Toro (2009), Table 4.3: p* and u* of the five tests of Table 4.1.
        // Expected values as Toro prints them, compared to 5 significant
        // digits (the 6th is not reliable: test 5 starts from states rounded
        // to 6 digits, and the table truncates 1691.647 to 1691.64), or to the
        // digits printed where fewer (p* = 0.00189 of test 2).
        let cases = [
            ([1.0, 0.0, 1.0], [0.125, 0.0, 0.1], "0.30313", "0.92745"),
            ([1.0, -2.0, 0.4], [1.0, 2.0, 0.4], "0.00189", "0.00000"),
            ([1.0, 0.0, 1000.0], [1.0, 0.0, 0.01], "460.894", "19.5975"),
            ([1.0, 0.0, 0.01], [1.0, 0.0, 100.0], "46.0950", "-6.19633"),
            (
                [5.99924, 19.5975, 460.894],
                [5.99242, -6.19633, 46.0950],
                "1691.64",
                "8.68975",
            ),
        ];
        for (l, r, p, u) in cases {
            let s = solve(l, r);
            let digits = |x: f64, printed: &str| {
                let e: f64 = printed.parse().unwrap();
                let decimals = printed.split('.').nth(1).map_or(0, str::len) as i32;
                let fifth_digit = if e == 0.0 {
                    0.0
                } else {
                    10f64.powi(e.abs().log10().floor() as i32 - 4)
                };
                let unit = fifth_digit.max(10f64.powi(-decimals));
                assert!((x - e).abs() <= 0.5 * unit, "{x} vs {printed}");
            };
            digits(s.p_star, p);
            digits(s.u_star, u);
        }
    }

    /// The star pressure is a root of `f_L(p) + f_R(p) + u_R - u_L` to
    /// 1e-12 of the scale of its terms, over random problems: close states
    /// (most of a simulation's pairs), strong shocks and rarefactions, and
    /// pressure ratios up to 1e8 (the stopping rule returns after a step of
    /// 1e-7 relative, expecting quadratic convergence to have done the rest).
    #[test]
    fn the_star_pressure_is_a_root_to_round_off() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for gamma in [1.4, 5.0 / 3.0, 1.1] {
            let solver = ExactRiemann::new(gamma).unwrap();
            for _ in 0..10_000 {
                let spread: f64 = [1e-3, 0.3, 8.0][rng.random_range(0..3)];
                let state = |rng: &mut rand_chacha::ChaCha8Rng| {
                    PrimitiveState::new(
                        10f64.powf(rng.random_range(-spread..spread).min(4.0)),
                        rng.random_range(-1.0..1.0) * spread.min(2.0),
                        10f64.powf(rng.random_range(-spread..spread)),
                    )
                };
                let (l, r) = (state(&mut rng), state(&mut rng));
                let Ok(s) = solver.solve(l, r) else {
                    continue;
                };
                let c = |s: &PrimitiveState| (gamma * s.p / s.rho).sqrt();
                let (f_l, _) = solver.pressure_function(s.p_star, &l, c(&l));
                let (f_r, _) = solver.pressure_function(s.p_star, &r, c(&r));
                let residual = f_l + f_r + (r.u - l.u);
                let scale = f_l.abs() + f_r.abs() + (r.u - l.u).abs() + c(&l) + c(&r);
                assert!(
                    residual.abs() <= 1e-12 * scale,
                    "{l:?} {r:?}: p* {} leaves {residual:e} of {scale:e}",
                    s.p_star
                );
            }
        }
    }

    #[test]
    fn star_densities_of_sod() {
        // Toro (2009), Table 4.3, test 1: rho*_L = 0.42632, rho*_R = 0.26557.
        let s = solve([1.0, 0.0, 1.0], [0.125, 0.0, 0.1]);
        let (l, r) = s.star_densities();
        assert!((l - 0.42632).abs() < 0.5e-5 && (r - 0.26557).abs() < 0.5e-5);
        assert!((s.sample(s.u_star - 1e-9).rho - 0.42632).abs() < 0.5e-5);
        assert!((s.sample(s.u_star + 1e-9).rho - 0.26557).abs() < 0.5e-5);
    }

    #[test]
    fn sampled_fans_conserve_mass_momentum_and_energy() {
        // Over an interval wider than the fan, the integrals of rho, rho u and
        // E = p/(gamma-1) + rho u^2/2 at t = 1 differ from those at t = 0 only
        // by the fluxes through the (unchanged) ends.
        let g: f64 = 1.4;
        let cases = [
            ([1.0, 0.0, 1.0], [0.125, 0.0, 0.1]),
            ([1.0, -2.0, 0.4], [1.0, 2.0, 0.4]),
            ([1.0, 0.0, 1000.0], [1.0, 0.0, 0.01]),
            ([1.0, 0.0, 0.01], [1.0, 0.0, 100.0]),
            ([5.99924, 19.5975, 460.894], [5.99242, -6.19633, 46.0950]),
        ];
        for (l, r) in cases {
            let s = solve(l, r);
            let (lo, hi) = s.extreme_speeds();
            let x = 2.0 * lo.abs().max(hi.abs()) + 1.0;
            let n = 400_000;
            let mut integral = [0.0; 3];
            for k in 0..n {
                let xi = -x + (k as f64 + 0.5) * 2.0 * x / n as f64;
                let q = s.sample(xi);
                let dx = 2.0 * x / n as f64;
                integral[0] += q.rho * dx;
                integral[1] += q.rho * q.u * dx;
                integral[2] += (q.p / (g - 1.0) + 0.5 * q.rho * q.u * q.u) * dx;
            }
            let flux = |q: [f64; 3]| {
                let e = q[2] / (g - 1.0) + 0.5 * q[0] * q[1] * q[1];
                [q[0] * q[1], q[0] * q[1] * q[1] + q[2], (e + q[2]) * q[1]]
            };
            let cons = |q: [f64; 3]| {
                [
                    q[0],
                    q[0] * q[1],
                    q[2] / (g - 1.0) + 0.5 * q[0] * q[1] * q[1],
                ]
            };
            let (fl, fr, ul, ur) = (flux(l), flux(r), cons(l), cons(r));
            for k in 0..3 {
                let expected = x * (ul[k] + ur[k]) + (fl[k] - fr[k]);
                let scale = x * (ul[k].abs() + ur[k].abs()) + fl[k].abs() + fr[k].abs();
                assert!(
                    (integral[k] - expected).abs() < 1e-4 * scale,
                    "{l:?} {r:?} component {k}: {} vs {expected}",
                    integral[k]
                );
            }
        }
    }

    #[test]
    fn hllc_is_exact_for_contacts_symmetric_and_near_the_exact_star_state() {
        // An isolated contact (equal u and p) is resolved exactly.
        let (p, u) = hllc_star(
            1.4,
            PrimitiveState::new(1.0, 0.3, 0.7),
            PrimitiveState::new(0.1, 0.3, 0.7),
        );
        assert!(
            (p - 0.7).abs() < 1e-14 && (u - 0.3).abs() < 1e-14,
            "{p} {u}"
        );
        // Mirror symmetry: (right | left) with velocities negated gives (p*, -u*).
        let l = PrimitiveState::new(1.0, 0.3, 1.0);
        let r = PrimitiveState::new(0.125, -0.1, 0.1);
        let (p, u) = hllc_star(1.4, l, r);
        let mirror = |s: PrimitiveState| PrimitiveState::new(s.rho, -s.u, s.p);
        let (pm, um) = hllc_star(1.4, mirror(r), mirror(l));
        assert!((pm - p).abs() <= 1e-14 * p && (um + u).abs() <= 1e-14 * u.abs());
        // An approximate solver: for a shock-rarefaction pair (Sod; Toro's
        // tests 3 and 4) the star pressure lies between the two pressures and
        // the contact moves towards the low-pressure side, as in the exact
        // solution. (Measured for Sod: p* 0.243 against 0.303, u* 0.640
        // against 0.927: HLL's single averaged star state under-estimates a
        // strong rarefaction's push; the exact solver is the default.)
        for (l, r) in [
            ([1.0, 0.0, 1.0], [0.125, 0.0, 0.1]),
            ([1.0, 0.0, 1000.0], [1.0, 0.0, 0.01]),
            ([1.0, 0.0, 0.01], [1.0, 0.0, 100.0]),
        ] {
            let exact = solve(l, r);
            let (p, u) = hllc_star(
                1.4,
                PrimitiveState::new(l[0], l[1], l[2]),
                PrimitiveState::new(r[0], r[1], r[2]),
            );
            let (lo, hi) = (l[2].min(r[2]), l[2].max(r[2]));
            assert!(lo < p && p < hi, "{l:?} {r:?}: p* {p} outside ({lo}, {hi})");
            assert!(
                u * exact.u_star > 0.0,
                "{l:?} {r:?}: u* {u} vs exact {}",
                exact.u_star
            );
        }
    }

    #[test]
    fn star_state_falls_back_to_no_force_in_vacuum() {
        let l = PrimitiveState::new(1.0, -5.0, 0.4);
        let r = PrimitiveState::new(1.0, 5.0, 0.4);
        assert_eq!(star_state(RiemannSolverKind::Exact, 1.4, l, r), (0.0, 0.0));
    }

    #[test]
    fn vacuum_and_bad_states_are_reported() {
        let solver = ExactRiemann::new(1.4).unwrap();
        let err = solver
            .solve(
                PrimitiveState::new(1.0, -5.0, 0.4),
                PrimitiveState::new(1.0, 5.0, 0.4),
            )
            .unwrap_err();
        assert!(matches!(err, RiemannError::Vacuum { .. }), "{err}");
        assert!(matches!(
            solver.solve(
                PrimitiveState::new(0.0, 0.0, 1.0),
                PrimitiveState::new(1.0, 0.0, 1.0)
            ),
            Err(RiemannError::InvalidState { side: "left", .. })
        ));
        assert!(ExactRiemann::new(1.0).is_err());
    }
}

//! The SPH gradient's normalisation on a close-packed lattice deformed along
//! one axis, the situation of a planar shock tube in 2D and 3D.
//!
//! The SPH estimate of a linear field's gradient, `sum_j V_j (f_j - f_i)
//! grad_i W_ij`, is exact when `M_ab = sum_j V_j (x_j - x_i)_a dW_ij/dx_i,b`
//! is the identity. On a lattice
//! stretched along x (Sod's rarefaction expands the left state 2.35 times) the
//! layers are far apart compared with `h`, which follows the mean spacing, and
//! `M_xx` falls short: 8.5% in 2D and 8.6% in 3D for M6 at `eta = 1`. That
//! error does not shrink with resolution; it is what leaves 2D Sod with an
//! error floor (issue 15, docs/validation/findings.md).

use sph_kernels::{Kernel, KernelKind, KernelVisitor, QuinticSpline};

/// The worst `|M_dd - 1|` over the axes `d` at particle 0 of a lattice of unit
/// density whose x coordinates are scaled by `stretch` (the density becomes
/// `1 / stretch`), with `h = eta (1/rho)^(1/D)`.
fn normalisation_error<K: Kernel, const D: usize>(kernel: K, eta: f64, stretch: f64) -> f64 {
    let rho = 1.0 / stretch;
    let h = eta * (1.0 / rho).powf(1.0 / D as f64);
    let reach = K::SUPPORT * h;
    let mut m = [0.0; D];
    for site in close_packed::<D>(reach / stretch, reach) {
        let mut x = site;
        x[0] *= stretch;
        let r = x.iter().map(|c| c * c).sum::<f64>().sqrt();
        if r == 0.0 || r >= reach {
            continue;
        }
        // grad_i W(|x_i - x_j|) with x_i = 0 is dW/dr (-x_j) / r.
        let g = kernel.dw_dr::<D>(r, h) / r;
        for (d, md) in m.iter_mut().enumerate() {
            *md -= x[d] * g * x[d] / rho;
        }
    }
    m.iter().map(|md| (md - 1.0).abs()).fold(0.0, f64::max)
}

/// The sites of a close-packed lattice of unit number density within `along`
/// of the origin along x and `across` in the other directions (and a few
/// more): hexagonal in 2D with rows across x, face-centred cubic with a cube
/// axis along x in 3D, the layout of `problem.lattice = "close-packed"`.
fn close_packed<const D: usize>(along: f64, across: f64) -> Vec<[f64; D]> {
    let mut sites = Vec::new();
    match D {
        2 => {
            let a = (2.0 / 3f64.sqrt()).sqrt();
            let layer = a * 3f64.sqrt() / 2.0;
            let (ni, nj) = (
                (along / layer).ceil() as i64 + 1,
                (across / a).ceil() as i64 + 1,
            );
            for i in -ni..=ni {
                for j in -nj..=nj {
                    let shift = if i % 2 == 0 { 0.0 } else { 0.5 };
                    let mut s = [0.0; D];
                    s[0] = i as f64 * layer;
                    s[1] = (j as f64 + shift) * a;
                    sites.push(s);
                }
            }
        }
        3 => {
            let c = 4f64.powf(1.0 / 3.0);
            let basis = [
                [0.0, 0.0, 0.0],
                [0.5, 0.5, 0.0],
                [0.5, 0.0, 0.5],
                [0.0, 0.5, 0.5],
            ];
            let (ni, nj) = (
                (along / c).ceil() as i64 + 1,
                (across / c).ceil() as i64 + 1,
            );
            for i in -ni..=ni {
                for j in -nj..=nj {
                    for k in -nj..=nj {
                        for b in basis {
                            let mut s = [0.0; D];
                            s[0] = (i as f64 + b[0]) * c;
                            s[1] = (j as f64 + b[1]) * c;
                            s[2] = (k as f64 + b[2]) * c;
                            sites.push(s);
                        }
                    }
                }
            }
        }
        _ => unreachable!("2D and 3D only"),
    }
    sites
}

/// The worst error over Sod's expansion (2.35) and the strong-shock
/// compression of gamma 1.4 (6).
fn worst<K: Kernel, const D: usize>(kernel: K, eta: f64) -> f64 {
    [2.35, 1.0 / 6.0]
        .map(|s| normalisation_error::<K, D>(kernel, eta, s))
        .into_iter()
        .fold(0.0, f64::max)
}

/// Prints every kernel's error at its recommended `eta` and 0.2 above it.
struct Table<const D: usize>;

impl<const D: usize> KernelVisitor for Table<D> {
    type Output = ();
    fn visit<K: Kernel>(self, kernel: K) {
        let eta = kernel.recommended_eta();
        println!(
            "{D}D {}: {:.4} at eta {eta}, {:.4} at {}",
            K::NAME,
            worst::<K, D>(kernel, eta),
            worst::<K, D>(kernel, eta + 0.2),
            eta + 0.2
        );
    }
}

#[test]
fn on_a_deformed_lattice_the_gradient_falls_short_by_a_lattice_error_that_more_neighbours_remove() {
    for kind in KernelKind::ALL {
        kind.visit(Table::<2>);
        kind.visit(Table::<3>);
    }
    let m6 = QuinticSpline;
    // Undeformed, the lattice is isotropic enough: the error is below 1e-3.
    assert!(normalisation_error::<_, 2>(m6, 1.0, 1.0) < 1e-3);
    assert!(normalisation_error::<_, 3>(m6, 1.0, 1.0) < 1e-3);
    // Deformed, at the recommended eta (measured 0.0851 and 0.1058).
    let (e2, e3) = (worst::<_, 2>(m6, 1.0), worst::<_, 3>(m6, 1.0));
    assert!(e2 > 0.08 && e3 > 0.10, "M6 at eta 1: {e2}, {e3}");
    // A lattice error, not the kernel's: it goes with more neighbours
    // (measured 3.3e-4 and 8.5e-4 at eta 1.3).
    let (e2, e3) = (worst::<_, 2>(m6, 1.3), worst::<_, 3>(m6, 1.3));
    assert!(e2 < 1e-3 && e3 < 2e-3, "M6 at eta 1.3: {e2}, {e3}");
}

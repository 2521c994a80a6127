//! Random particle sets and an independent `O(N^2)` oracle that finds the
//! shortest periodic image by trying every image, not by the minimum-image
//! formula the library uses.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sph_core::{Boundary, Domain, Vector};
use sph_neighbours::{ListKind, NeighbourList};

pub(crate) fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Positions, radii and the domain of one test.
pub(crate) struct Case<const D: usize> {
    pub(crate) domain: Domain<D>,
    pub(crate) positions: Vec<Vector<D>>,
    pub(crate) radii: Vec<f64>,
}

impl<const D: usize> Case<D> {
    /// `n` particles in a box with unequal sides and an off-origin corner,
    /// uniform or in a few tight Gaussian clusters, periodic on the axes whose
    /// bit is set in `periodic`, with radii log-uniform over a factor
    /// `spread` (the largest below half the smallest period). On periodic
    /// axes some positions are shifted by whole periods, so the search must
    /// wrap them itself.
    pub(crate) fn random(seed: u64, n: usize, clustered: bool, periodic: u8, spread: f64) -> Self {
        let mut rng = rng(seed);
        let lower = Vector(core::array::from_fn(|a| [-0.5, 0.1, 2.0][a % 3]));
        let size = Vector(core::array::from_fn(|a| [1.0, 0.7, 1.3][a % 3]));
        let boundary = core::array::from_fn(|a| {
            if periodic & (1 << a) != 0 {
                Boundary::Periodic
            } else {
                Boundary::Open
            }
        });
        let domain = Domain::new(lower, lower + size, boundary).unwrap();
        let centres: Vec<Vector<D>> = (0..3)
            .map(|_| {
                Vector(core::array::from_fn(|a| {
                    lower[a] + rng.random::<f64>() * size[a]
                }))
            })
            .collect();
        let positions = (0..n)
            .map(|_| {
                let mut x = if clustered {
                    let c = centres[rng.random_range(0..centres.len())];
                    // Sum of uniforms: a cheap, bounded stand-in for a Gaussian.
                    Vector(core::array::from_fn(|a| {
                        c[a] + 0.02
                            * size[a]
                            * (0..4).map(|_| rng.random::<f64>() - 0.5).sum::<f64>()
                    }))
                } else {
                    Vector(core::array::from_fn(|a| {
                        lower[a] + rng.random::<f64>() * size[a]
                    }))
                };
                for a in 0..D {
                    if boundary[a] == Boundary::Periodic && rng.random_bool(0.1) {
                        x[a] += size[a] * rng.random_range(-2i32..=2) as f64;
                    }
                }
                x
            })
            .collect();
        // The largest radius is 0.45 of the smallest period (or side).
        let r_max = 0.45 * (0..D).map(|a| size[a]).fold(f64::INFINITY, f64::min);
        let r_min = r_max / spread;
        let radii = (0..n)
            .map(|_| r_min * spread.powf(rng.random::<f64>()))
            .collect();
        Self {
            domain,
            positions,
            radii,
        }
    }

    /// A length scale of the box, for round-off tolerances.
    pub(crate) fn scale(&self) -> f64 {
        let s = self.domain.size();
        (0..D).map(|a| s[a]).fold(0.0, f64::max)
            + self.positions.iter().map(|x| x.norm()).fold(0.0, f64::max)
    }
}

/// Moves every particle by a random vector of length up to `step`.
pub(crate) fn jiggle<const D: usize>(rng: &mut ChaCha8Rng, positions: &mut [Vector<D>], step: f64) {
    for x in positions {
        let mut d = Vector(core::array::from_fn(|_| rng.random::<f64>() - 0.5));
        let norm = d.norm();
        if norm > 0.0 {
            d *= step * rng.random::<f64>() / norm;
        }
        *x += d;
    }
}

/// The reference answers for one case: every pair's shortest image,
/// computed once.
pub(crate) struct Oracle<'a, const D: usize> {
    case: &'a Case<D>,
    /// `separations[i * n + j] = x_i - x_j` at the nearest image.
    separations: Vec<Vector<D>>,
}

impl<'a, const D: usize> Oracle<'a, D> {
    /// Wraps each position into the box by whole periods (repeated
    /// subtraction), then takes, for every pair, the shortest of the raw
    /// separation shifted by -1, 0 or +1 periods on each periodic axis.
    pub(crate) fn new(case: &'a Case<D>) -> Self {
        let d = &case.domain;
        let wrapped: Vec<Vector<D>> = case
            .positions
            .iter()
            .map(|&x| {
                let mut y = x;
                for a in 0..D {
                    if let Some(l) = d.period(a) {
                        while y[a] >= d.upper()[a] {
                            y[a] -= l;
                        }
                        while y[a] < d.lower()[a] {
                            y[a] += l;
                        }
                    }
                }
                y
            })
            .collect();
        let n = wrapped.len();
        let combos = 3usize.pow(D as u32);
        let mut separations = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                let raw = wrapped[i] - wrapped[j];
                let mut best = raw;
                for combo in 0..combos {
                    let mut dx = raw;
                    let mut rest = combo;
                    let mut valid = true;
                    for a in 0..D {
                        let k = (rest % 3) as f64 - 1.0;
                        rest /= 3;
                        match d.period(a) {
                            Some(l) => dx[a] -= k * l,
                            None if k != 0.0 => valid = false,
                            None => {}
                        }
                    }
                    if valid && dx.norm_squared() < best.norm_squared() {
                        best = dx;
                    }
                }
                separations.push(best);
            }
        }
        Self { case, separations }
    }

    /// `x_i - x_j` at the image of `x_j` nearest to `x_i`.
    pub(crate) fn shortest_image(&self, i: usize, j: usize) -> Vector<D> {
        self.separations[i * self.case.positions.len() + j]
    }

    fn radius(&self, kind: ListKind, i: usize, j: usize) -> f64 {
        match kind {
            ListKind::Gather => self.case.radii[i],
            ListKind::Symmetric => self.case.radii[i].max(self.case.radii[j]),
        }
    }

    /// The row of `i` holds exactly the oracle's neighbours, but for pairs
    /// within round-off (1e-12 relative) of the radius, where either answer
    /// is right.
    pub(crate) fn check_row(&self, i: usize, kind: ListKind, found: &[u32]) {
        for j in 0..self.case.positions.len() {
            if j == i {
                continue;
            }
            let r = self.shortest_image(i, j).norm();
            let radius = self.radius(kind, i, j);
            let listed = found.binary_search(&(j as u32)).is_ok();
            let boundary = (r - radius).abs() <= 1e-12 * radius;
            assert!(
                listed == (r < radius) || boundary,
                "{kind:?} row {i}: j = {j} at r = {r} (radius {radius}) listed = {listed}"
            );
        }
    }

    /// Every current neighbour is in `list` (which may hold more).
    pub(crate) fn check_superset(&self, list: &NeighbourList, kind: ListKind) {
        for i in 0..self.case.positions.len() {
            for j in 0..self.case.positions.len() {
                if j != i
                    && self.shortest_image(i, j).norm() < self.radius(kind, i, j) * (1.0 - 1e-12)
                {
                    assert!(
                        list.neighbours(i).any(|k| k == j as u32),
                        "{kind:?}: neighbour {j} of {i} missing"
                    );
                }
            }
        }
    }
}

//! Neighbour search on a grid of cells (cell-linked lists), with periodic
//! images.
//!
//! The particles are binned into cells about one search radius wide and
//! sorted by cell (a counting sort, `O(N)`); a query then scans the cells
//! that its ball overlaps. Cells that are neighbours along the first axis
//! are neighbours in memory too, so a query streams through a few runs of
//! consecutive positions instead of descending a tree: the classic
//! linked-cell method of molecular dynamics (Allen & Tildesley 1987, section
//! 5.3.2; Hockney & Eastwood 1988), which SWIFT (Schaller et al. 2016) and
//! Gadget-4 also use for their short-range pairs.
//!
//! Symmetric lists (`|x_ij| < max(R_i, R_j)`) are built directly, without
//! the gather lists' transpose: every particle `j` first marks the cells that
//! its ball `R_j` overlaps with its radius (the largest radius marked on a
//! cell is its *reach*), and a particle `i` then queries the radius
//! `max(R_i, reach of its cell)`, which holds every `j` whose ball contains
//! `i`.
//!
//! The distances of the scan are computed from the positions wrapped into
//! the box and shifted by whole periods, which can round differently from
//! the minimum image of [`Domain::separation`] by a few units in the last
//! place of the box's coordinates. A candidate that close to its radius is
//! decided by the minimum image itself, so the lists are exactly those of
//! [`crate::BruteForce`].

use crate::{NeighbourError, NeighbourList, NeighbourSearch, validate_inputs};
use rayon::prelude::*;
use sph_core::{Domain, Vector};
use std::sync::atomic::{AtomicU64, Ordering};

/// At most this many cells per particle (plus a few): where the particles
/// cluster in a small part of their bounding box, cells of the radius would
/// be mostly empty, and their count is bounded by enlarging them instead.
const CELLS_PER_PARTICLE: usize = 2;

/// Above this mean ratio of the volumes that the symmetric lists' direct
/// queries would scan to the gather queries', the symmetric lists are built
/// from the gather lists and their transpose ([`CellGrid::symmetric`]).
/// Measured at the list builds of whole runs: 1.00-1.08 on the benchmark's
/// jittered 3D lattice and in the first steps of the 3D blast at 46^3,
/// 1.8-2.3 in the 2D hydrostatic square at 32 (densities 4 and 1), 5.3 in
/// the 2D blast at 100 by t = 0.1 (the hot centre's `h` several times the
/// shell's).
const MAX_INFLATION: f64 = 2.0;

/// Neighbour search on a grid of cells of about the median search radius,
/// rebuilt for every search (`O(N)`).
///
/// Gives the same lists as [`crate::KdTreeSearch`] and [`crate::BruteForce`]
/// (sorted rows, the minimum-image distance compared strictly below the
/// radius), whatever the number of threads.
#[derive(Clone, Copy, Debug, Default)]
pub struct CellGridSearch;

/// One axis of the grid: `cells` cells of width `width` from `origin`; on a
/// periodic axis they tile one period exactly.
#[derive(Clone, Copy, Debug)]
struct Axis {
    origin: f64,
    width: f64,
    inverse_width: f64,
    cells: usize,
    /// The period, on a periodic axis.
    period: Option<f64>,
}

impl Axis {
    /// The cell coordinate of `y` (clamped into the grid).
    #[inline(always)]
    fn cell(&self, y: f64) -> usize {
        let k = ((y - self.origin) * self.inverse_width).floor();
        if k <= 0.0 {
            0
        } else {
            (k as usize).min(self.cells - 1)
        }
    }

    /// The unclamped cell coordinate of `y`, which may lie outside the grid
    /// (an image across a periodic face, or beyond an open axis's ends).
    #[inline(always)]
    fn unclamped(&self, y: f64) -> i64 {
        ((y - self.origin) * self.inverse_width).floor() as i64
    }

    /// The range of cell coordinates that `[y - reach, y + reach]` overlaps:
    /// unwrapped on a periodic axis (a coordinate `k` stands for the cell
    /// `k mod cells`, shifted by `floor(k / cells)` periods), clamped to the
    /// grid on an open one (possibly empty).
    #[inline(always)]
    fn span(&self, y: f64, reach: f64) -> (i64, i64) {
        let (lo, hi) = (self.unclamped(y - reach), self.unclamped(y + reach));
        match self.period {
            Some(_) => (lo, hi),
            None => (lo.max(0), hi.min(self.cells as i64 - 1)),
        }
    }

    /// The cell and the shift of its image for an unwrapped coordinate `k`.
    #[inline(always)]
    fn wrap(&self, k: i64) -> (usize, f64) {
        match self.period {
            Some(period) => {
                let n = self.cells as i64;
                let periods = k.div_euclid(n);
                ((k - periods * n) as usize, periods as f64 * period)
            }
            None => (k as usize, 0.0),
        }
    }
}

/// The particles of one set of positions binned into cells, ready for
/// queries.
pub struct CellGrid<'a, const D: usize> {
    domain: &'a Domain<D>,
    positions: &'a [Vector<D>],
    axes: [Axis; D],
    /// The positions wrapped into the box, in cell order.
    points: Vec<Vector<D>>,
    /// The particle index of each entry of `points`.
    index: Vec<u32>,
    /// Cell `c` (axis 0 fastest) holds `points[start[c]..start[c + 1]]`.
    start: Vec<usize>,
    /// The cell of each particle, by particle index.
    cell_of: Vec<u32>,
    /// An upper bound on the difference between a scan's distance and the
    /// minimum image (see the module docs).
    slop: f64,
    /// The narrowest cell's width.
    min_width: f64,
}

impl CellGridSearch {
    /// Bins the positions into cells of about `width` (validated inputs:
    /// finite positions, a positive finite width).
    pub fn grid<'a, const D: usize>(
        &self,
        domain: &'a Domain<D>,
        positions: &'a [Vector<D>],
        width: f64,
    ) -> CellGrid<'a, D> {
        CellGrid::new(domain, positions, width)
    }
}

impl<'a, const D: usize> CellGrid<'a, D> {
    fn new(domain: &'a Domain<D>, positions: &'a [Vector<D>], width: f64) -> Self {
        let n = positions.len();
        let wrapped: Vec<Vector<D>> = positions.par_iter().map(|&x| domain.wrap(x)).collect();
        let mut lower = [f64::INFINITY; D];
        let mut upper = [f64::NEG_INFINITY; D];
        for w in &wrapped {
            for a in 0..D {
                lower[a] = lower[a].min(w[a]);
                upper[a] = upper[a].max(w[a]);
            }
        }
        let mut scale: f64 = positions
            .iter()
            .flat_map(|x| x.0)
            .fold(0.0, |s, c| s.max(c.abs()));
        for a in 0..D {
            scale = scale.max(lower[a].abs()).max(upper[a].abs());
            if let Some(period) = domain.period(a) {
                scale = scale
                    .max(domain.lower()[a].abs())
                    .max(domain.upper()[a].abs())
                    .max(period);
            }
        }
        let axes_for = |width: f64| -> [Axis; D] {
            core::array::from_fn(|a| match domain.period(a) {
                Some(period) => {
                    let cells = ((period / width).floor() as usize).max(1);
                    let width = period / cells as f64;
                    Axis {
                        origin: domain.lower()[a],
                        width,
                        inverse_width: 1.0 / width,
                        cells,
                        period: Some(period),
                    }
                }
                None => {
                    let extent = upper[a] - lower[a];
                    // (Bounded before the cast; the loop below enlarges
                    // the cells until their count is reasonable.)
                    let cells = (extent / width).floor().min(1e12) as usize + 1;
                    Axis {
                        origin: lower[a],
                        width,
                        inverse_width: 1.0 / width,
                        cells,
                        period: None,
                    }
                }
            })
        };
        let limit = CELLS_PER_PARTICLE * n + 64;
        let mut width = width;
        let mut axes = axes_for(width);
        loop {
            let total = axes
                .iter()
                .try_fold(1usize, |t, axis| t.checked_mul(axis.cells));
            match total {
                Some(total) if total <= limit => break,
                _ => {
                    let ratio = total.map_or(f64::INFINITY, |t| t as f64 / limit as f64);
                    width *= ratio.powf(1.0 / D as f64).clamp(1.1, 1e6);
                    axes = axes_for(width);
                }
            }
        }
        let cell_index = |w: &Vector<D>| -> usize {
            let mut c = 0;
            for a in (0..D).rev() {
                c = c * axes[a].cells + axes[a].cell(w[a]);
            }
            c
        };
        let cells: usize = axes.iter().map(|axis| axis.cells).product();
        let cell_of: Vec<u32> = wrapped.par_iter().map(|w| cell_index(w) as u32).collect();
        // Counting sort by cell; particles of a cell stay in index order.
        let mut start = vec![0usize; cells + 1];
        for &c in &cell_of {
            start[c as usize + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut points = vec![Vector::ZERO; n];
        let mut index = vec![0u32; n];
        for (i, &c) in cell_of.iter().enumerate() {
            let slot = &mut fill[c as usize];
            points[*slot] = wrapped[i];
            index[*slot] = i as u32;
            *slot += 1;
        }
        Self {
            domain,
            positions,
            axes,
            points,
            index,
            start,
            cell_of,
            min_width: axes.iter().map(|a| a.width).fold(f64::INFINITY, f64::min),
            // Each wrapped coordinate and each shift is within an ulp or two
            // of `scale`; a separation within a few of those per axis.
            slop: 16.0 * (D as f64).sqrt() * f64::EPSILON * scale,
        }
    }

    /// Per axis, the range of cell coordinates that `[w - reach, w + reach]`
    /// overlaps ([`Axis::span`]); `None` if it misses the grid on an axis.
    #[inline(always)]
    fn spans(&self, w: Vector<D>, reach: f64) -> Option<[(i64, i64); D]> {
        let spans: [(i64, i64); D] = core::array::from_fn(|a| self.axes[a].span(w[a], reach));
        spans.iter().all(|(lo, hi)| lo <= hi).then_some(spans)
    }

    /// Calls `visit(first, points, q)` for each run of consecutive cells
    /// that the cube of half-side `reach` around `w` overlaps (each image
    /// once): `points` are the run's wrapped positions, from slot `first`
    /// on, and `q` is `w` shifted into the frame of their image (so that
    /// `q - p` is the separation from an image at `p`).
    #[inline(always)]
    fn runs(
        &self,
        w: Vector<D>,
        reach: f64,
        mut visit: impl FnMut(usize, &[Vector<D>], Vector<D>),
    ) {
        let Some(spans) = self.spans(w, reach) else {
            return;
        };
        let combinations: usize = spans[1..]
            .iter()
            .map(|(lo, hi)| (hi - lo + 1) as usize)
            .product();
        let first = self.axes[0];
        for combination in 0..combinations {
            // The cell of every axis but the first, and the position of the
            // query relative to the image of those cells.
            let mut rest = combination;
            let mut base = 0usize;
            let mut stride = first.cells;
            let mut shifted = w;
            for a in 1..D {
                let (lo, hi) = spans[a];
                let count = (hi - lo + 1) as usize;
                let (cell, shift) = self.axes[a].wrap(lo + (rest % count) as i64);
                rest /= count;
                base += cell * stride;
                stride *= self.axes[a].cells;
                shifted[a] -= shift;
            }
            // Along the first axis: runs of consecutive cells with one shift.
            let (mut k, hi) = spans[0];
            while k <= hi {
                let (cell, shift) = first.wrap(k);
                let last = (cell + (hi - k) as usize).min(first.cells - 1);
                let mut q = shifted;
                q[0] -= shift;
                let (from, to) = (self.start[base + cell], self.start[base + last + 1]);
                visit(from, &self.points[from..to], q);
                k += (last - cell + 1) as i64;
            }
        }
    }

    /// The bounds on a scan's squared distance below which a pair surely
    /// lies inside `radius`, and at or above which it surely lies outside.
    #[inline(always)]
    fn bounds(&self, radius: f64) -> (f64, f64) {
        let margin = self.slop + 1e-12 * radius;
        let inside = (radius - margin).max(0.0);
        (inside * inside, (radius + margin) * (radius + margin))
    }

    /// The exact test of [`crate::BruteForce`]: `|x_i - x_j| < radius` by
    /// the minimum image.
    #[inline(always)]
    fn exactly_within(&self, i: usize, j: usize, radius: f64) -> bool {
        self.domain
            .separation(self.positions[i], self.positions[j])
            .norm_squared()
            < radius * radius
    }

    /// The wrapped position of particle `i` and the reach of a scan for a
    /// query of `radius` (wide enough for the scan's rounding).
    #[inline(always)]
    fn query(&self, i: usize, radius: f64) -> (Vector<D>, f64) {
        let w = self.domain.wrap(self.positions[i]);
        (w, radius + 2.0 * self.slop + 1e-6 * self.min_width)
    }

    /// Gather lists for the given radii (validated by the caller).
    pub fn gather(&self, radii: &[f64]) -> NeighbourList {
        NeighbourList::from_rows(self.positions.len(), |i, out| {
            let radius = radii[i];
            let (inside, outside) = self.bounds(radius);
            let (w, reach) = self.query(i, radius);
            self.runs(w, reach, |first, points, q| {
                for (t, p) in points.iter().enumerate() {
                    let r2 = (q - *p).norm_squared();
                    if r2 < outside {
                        let j = self.index[first + t];
                        if j as usize != i
                            && (r2 < inside || self.exactly_within(i, j as usize, radius))
                        {
                            out.push(j);
                        }
                    }
                }
            });
        })
    }

    /// Symmetric lists for the given radii (validated by the caller), built
    /// directly: see the module docs.
    ///
    /// Where a few large balls would inflate many queries (one particle
    /// whose radius spans the box marks every cell, and every query would
    /// then scan the whole box), the lists are the gather lists and their
    /// transpose instead, as [`NeighbourList::symmetrised`] builds them:
    /// the same lists, at the kd-tree's cost.
    pub fn symmetric(&self, radii: &[f64]) -> NeighbourList {
        let reach = self.reach(radii);
        // The volume the direct queries would scan, over the gather
        // queries' (a serial sum: the same decision for any number of
        // threads, though either choice gives the same lists).
        let inflation: f64 = radii
            .iter()
            .zip(&self.cell_of)
            .map(|(&r, &c)| (reach[c as usize].max(r) / r).powi(D as i32))
            .sum::<f64>()
            / radii.len() as f64;
        if inflation > MAX_INFLATION {
            drop(reach);
            return self.gather(radii).symmetrised();
        }
        // The radii in cell order, read with the positions.
        let ordered: Vec<f64> = self.index.par_iter().map(|&j| radii[j as usize]).collect();
        NeighbourList::from_rows(self.positions.len(), |i, out| {
            let r_i = radii[i];
            let query = r_i.max(reach[self.cell_of[i] as usize]);
            let (w, scan_reach) = self.query(i, query);
            let (_, outside) = self.bounds(query);
            let margin = self.slop + 1e-12 * query;
            self.runs(w, scan_reach, |first, points, q| {
                let radii = &ordered[first..first + points.len()];
                for (t, (p, &r_j)) in points.iter().zip(radii).enumerate() {
                    let r2 = (q - *p).norm_squared();
                    if r2 < outside {
                        let j = self.index[first + t];
                        let radius = r_i.max(r_j);
                        let inside = (radius - margin).max(0.0);
                        if j as usize != i
                            && r2 < (radius + margin) * (radius + margin)
                            && (r2 < inside * inside || self.exactly_within(i, j as usize, radius))
                        {
                            out.push(j);
                        }
                    }
                }
            });
        })
    }

    /// For each cell, the largest radius of the particles whose ball
    /// overlaps it (0 where none does), widened like a query's scan so that
    /// no rounding loses a cell. Radii are positive, and positive `f64`s
    /// order like their bits, so an atomic maximum of the bits gives the
    /// same result in any order.
    fn reach(&self, radii: &[f64]) -> Vec<f64> {
        let cells = self.start.len() - 1;
        let marks: Vec<AtomicU64> = (0..cells).map(|_| AtomicU64::new(0)).collect();
        (0..self.positions.len()).into_par_iter().for_each(|j| {
            let (w, reach) = self.query(j, radii[j]);
            let bits = radii[j].to_bits();
            let Some(mut spans) = self.spans(w, reach) else {
                return;
            };
            for (span, axis) in spans.iter_mut().zip(&self.axes) {
                if span.1 - span.0 + 1 > axis.cells as i64 {
                    // Every cell of a periodic axis once (an open axis's
                    // span is already clamped to its cells).
                    *span = (0, axis.cells as i64 - 1);
                }
            }
            let combinations: usize = spans
                .iter()
                .map(|(lo, hi)| (hi - lo + 1) as usize)
                .product();
            for combination in 0..combinations {
                let mut rest = combination;
                let mut cell = 0usize;
                let mut stride = 1usize;
                for a in 0..D {
                    let (lo, hi) = spans[a];
                    let count = (hi - lo + 1) as usize;
                    let (k, _) = self.axes[a].wrap(lo + (rest % count) as i64);
                    rest /= count;
                    cell += k * stride;
                    stride *= self.axes[a].cells;
                }
                marks[cell].fetch_max(bits, Ordering::Relaxed);
            }
        });
        marks
            .into_iter()
            .map(|m| f64::from_bits(m.into_inner()))
            .collect()
    }
}

/// The median of the radii: the grid's cell width.
fn median(radii: &[f64]) -> f64 {
    let mut sorted = radii.to_vec();
    let middle = sorted.len() / 2;
    *sorted.select_nth_unstable_by(middle, f64::total_cmp).1
}

impl CellGridSearch {
    /// The inputs checked, then the grid of cells of the median radius.
    fn validated_grid<'a, const D: usize>(
        &self,
        domain: &'a Domain<D>,
        positions: &'a [Vector<D>],
        radii: &[f64],
    ) -> Result<CellGrid<'a, D>, NeighbourError> {
        validate_inputs(domain, positions, radii)?;
        Ok(self.grid(domain, positions, median(radii)))
    }
}

impl<const D: usize> NeighbourSearch<D> for CellGridSearch {
    fn gather(
        &self,
        domain: &Domain<D>,
        positions: &[Vector<D>],
        radii: &[f64],
    ) -> Result<NeighbourList, NeighbourError> {
        Ok(self.validated_grid(domain, positions, radii)?.gather(radii))
    }

    fn symmetric(
        &self,
        domain: &Domain<D>,
        positions: &[Vector<D>],
        radii: &[f64],
    ) -> Result<NeighbourList, NeighbourError> {
        Ok(self
            .validated_grid(domain, positions, radii)?
            .symmetric(radii))
    }
}

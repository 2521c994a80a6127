//! Compressed neighbour lists.

use crate::search::CHUNK;
use core::ops::Range;
use rayon::prelude::*;
use sph_core::{Domain, Vector};
use std::sync::OnceLock;

/// Chunks of rows computed at once in [`NeighbourList::from_rows`]: enough
/// work items to keep the threads busy, few enough rows to be a small
/// part of the lists (64 x 512 particles).
const CHUNKS_PER_BATCH: usize = 64;

/// Neighbour lists of `n` particles in compressed sparse rows: the neighbours
/// of `i` are `indices[offsets[i]..offsets[i + 1]]`, sorted ascending, never
/// containing `i` itself.
///
/// A pass reads them sequentially; the separations are recomputed from the
/// current positions ([`NeighbourList::separations`]).
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    offsets: Vec<usize>,
    indices: Vec<u32>,
    /// Where each pair of symmetric lists is stored ([`PairIndex`]),
    /// computed at its first use and kept with the lists, so that the
    /// passes between two rebuilds share it.
    pairs: OnceLock<Option<PairIndex>>,
}

/// Lists are equal when their rows are ([`NeighbourList::pair_index`] is
/// derived from them).
impl PartialEq for NeighbourList {
    fn eq(&self, other: &Self) -> bool {
        self.offsets == other.offsets && self.indices == other.indices
    }
}

impl Eq for NeighbourList {}

impl NeighbourList {
    /// Builds lists by running `row(i, &mut out)` for every particle in
    /// parallel; `row` appends the neighbours of `i` to `out` in any order,
    /// possibly with duplicates, which are sorted and removed here.
    pub(crate) fn from_rows(n: usize, row: impl Fn(usize, &mut Vec<u32>) + Sync) -> Self {
        Self::from_sorted_rows(n, |i, out| {
            let start = out.len();
            row(i, out);
            out[start..].sort_unstable();
            let mut kept = start;
            for k in start..out.len() {
                if kept == start || out[k] != out[kept - 1] {
                    out[kept] = out[k];
                    kept += 1;
                }
            }
            out.truncate(kept);
        })
    }

    /// As [`from_rows`](Self::from_rows), for a `row` that appends the
    /// neighbours of `i` already sorted and unique.
    ///
    /// The rows are computed in parallel in fixed chunks of [`CHUNK`]
    /// particles, [`CHUNKS_PER_BATCH`] chunks at a time, and each batch is
    /// appended to the one array and dropped before the next: the rows
    /// never exist twice in full (the chunks and the joined array were
    /// about 600 bytes per particle together at 77 neighbours). The array's
    /// capacity is reserved from the first batch's mean row with a margin;
    /// pages reserved but never written cost no memory.
    fn from_sorted_rows(n: usize, row: impl Fn(usize, &mut Vec<u32>) + Sync) -> Self {
        let chunks = n.div_ceil(CHUNK);
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0usize);
        let mut indices: Vec<u32> = Vec::new();
        for first in (0..chunks).step_by(CHUNKS_PER_BATCH) {
            let batch: Vec<(Vec<usize>, Vec<u32>)> = (first
                ..(first + CHUNKS_PER_BATCH).min(chunks))
                .into_par_iter()
                .map(|c| {
                    let range = c * CHUNK..((c + 1) * CHUNK).min(n);
                    let mut counts = Vec::with_capacity(range.len());
                    let mut rows = Vec::new();
                    for i in range {
                        let start = rows.len();
                        row(i, &mut rows);
                        counts.push(rows.len() - start);
                    }
                    (counts, rows)
                })
                .collect();
            if first == 0 {
                let rows: usize = batch.iter().map(|(counts, _)| counts.len()).sum();
                let entries: usize = batch.iter().map(|(_, idx)| idx.len()).sum();
                let mean = entries as f64 / rows.max(1) as f64;
                indices.reserve((1.25 * mean * n as f64) as usize + 1024);
            }
            for (counts, rows) in batch {
                for c in counts {
                    offsets.push(offsets[offsets.len() - 1] + c);
                }
                indices.extend_from_slice(&rows);
            }
        }
        Self {
            offsets,
            indices,
            pairs: OnceLock::new(),
        }
    }

    /// Number of particles (rows).
    #[inline]
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// True if the lists hold no particle.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Total number of (directed) pairs `(i, j)`.
    #[inline]
    pub fn total(&self) -> usize {
        self.indices.len()
    }

    /// The neighbours of `i`, sorted ascending.
    #[inline]
    pub fn neighbours(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i]..self.offsets[i + 1]]
    }

    /// The number of neighbours of `i`.
    #[inline]
    pub fn count(&self, i: usize) -> usize {
        self.offsets[i + 1] - self.offsets[i]
    }

    /// The row offsets (`len() + 1` entries) and the concatenated indices, for
    /// code that walks the arrays itself.
    #[inline]
    pub fn as_csr(&self) -> (&[usize], &[u32]) {
        (&self.offsets, &self.indices)
    }

    /// The neighbours of `i` with their minimum-image separations
    /// `x_i - x_j`, from the given positions.
    #[inline]
    pub fn separations<'a, const D: usize>(
        &'a self,
        i: usize,
        domain: &'a Domain<D>,
        positions: &'a [Vector<D>],
    ) -> Separations<'a, D> {
        Separations {
            neighbours: self.neighbours(i).iter(),
            x_i: positions[i],
            domain,
            positions,
        }
    }

    /// The union of these lists and their transpose: `j` is a neighbour of
    /// `i` in the result if `j` was one of `i` or `i` one of `j`. Applied to
    /// gather lists (`r < R_i`) it gives the symmetric lists
    /// (`r < max(R_i, R_j)`).
    ///
    /// Written straight into one array: the merged rows are counted first
    /// (a merge of two sorted rows costs little next to the search), then
    /// filled in parallel, so that besides these lists only their transpose
    /// and the result exist at once (one list fewer than building the rows
    /// in pieces and joining them).
    pub fn symmetrised(&self) -> NeighbourList {
        let n = self.len();
        // Transpose by counting sort; walking i in order keeps each transposed
        // row sorted.
        let mut t_offsets = vec![0usize; n + 1];
        for &j in &self.indices {
            t_offsets[j as usize + 1] += 1;
        }
        for k in 0..n {
            t_offsets[k + 1] += t_offsets[k];
        }
        let mut fill = t_offsets.clone();
        let mut t_indices = vec![0u32; self.indices.len()];
        for i in 0..n {
            for &j in self.neighbours(i) {
                t_indices[fill[j as usize]] = i as u32;
                fill[j as usize] += 1;
            }
        }
        drop(fill);
        // The two sorted rows of i, whose merge is its row of the result.
        let rows = |i: usize| {
            (
                self.neighbours(i),
                &t_indices[t_offsets[i]..t_offsets[i + 1]],
            )
        };
        let counts: Vec<usize> = (0..n)
            .into_par_iter()
            .map(|i| {
                let (a, b) = rows(i);
                let mut count = 0;
                merge_sorted(a, b, |_| count += 1);
                count
            })
            .collect();
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        for c in counts {
            offsets.push(offsets[offsets.len() - 1] + c);
        }
        let mut indices = vec![0u32; offsets[n]];
        row_blocks(&offsets, &mut indices, CHUNK)
            .into_par_iter()
            .for_each(|(range, block)| {
                let mut k = 0;
                for i in range {
                    let (a, b) = rows(i);
                    merge_sorted(a, b, |j| {
                        block[k] = j;
                        k += 1;
                    });
                }
            });
        NeighbourList {
            offsets,
            indices,
            pairs: OnceLock::new(),
        }
    }

    /// Where each pair of these lists is stored in an array of one value
    /// per pair ([`PairIndex`]); `None` if the lists are not symmetric (or
    /// have more pairs than `u32` indices reach). Computed at the first
    /// call and kept with the lists.
    pub fn pair_index(&self) -> Option<&PairIndex> {
        self.pairs.get_or_init(|| PairIndex::new(self)).as_ref()
    }
}

/// The pairs `(i, j)`, `i < j`, of symmetric lists, numbered row by row:
/// row `i`'s entries above the diagonal (a suffix, since rows are sorted)
/// in order; and, for each entry below the diagonal, the number of the
/// same pair. A pass that computes a value once per pair stores it at the
/// pair's number, and both sides read it there (Godunov SPH's star states).
#[derive(Clone, Debug)]
pub struct PairIndex {
    /// For each row, where its entries above the diagonal start, within
    /// the row.
    upper_start: Vec<u32>,
    /// For each row, the number of its first pair (the pairs above the
    /// diagonal of the rows before it); one more entry, the total.
    offsets: Vec<usize>,
    /// For the entries below the diagonal, row by row, the number of the
    /// same pair.
    lower: Vec<u32>,
}

impl PairIndex {
    fn new(list: &NeighbourList) -> Option<Self> {
        let n = list.len();
        let upper_start: Vec<u32> = (0..n)
            .into_par_iter()
            .map(|i| list.neighbours(i).partition_point(|&j| (j as usize) <= i) as u32)
            .collect();
        let mut offsets = Vec::with_capacity(n + 1);
        let mut total = 0usize;
        for i in 0..n {
            offsets.push(total);
            total += list.count(i) - upper_start[i] as usize;
        }
        offsets.push(total);
        u32::try_from(total).ok()?;
        // Walking the rows in order, the pair (i, j) with j > i is the next
        // entry below the diagonal of row j (row j lists its lower
        // neighbours in increasing order).
        let lower_offset = |i: usize| list.offsets[i] - offsets[i];
        let mut lower = vec![u32::MAX; list.total() - total];
        let mut fill: Vec<usize> = (0..n).map(lower_offset).collect();
        for i in 0..n {
            let row = list.neighbours(i);
            for (t, &j) in row[upper_start[i] as usize..].iter().enumerate() {
                let j = j as usize;
                let slot = fill[j];
                let at = slot - lower_offset(j);
                if at >= upper_start[j] as usize || list.neighbours(j)[at] as usize != i {
                    return None;
                }
                lower[slot] = (offsets[i] + t) as u32;
                fill[j] += 1;
            }
        }
        Some(Self {
            upper_start,
            offsets,
            lower,
        })
    }

    /// The number of pairs.
    pub fn len(&self) -> usize {
        self.offsets[self.offsets.len() - 1]
    }

    /// True if there are no pairs.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// For each row, the number of its first pair, and the total: the
    /// offsets of the pairs stored row by row (for [`row_blocks`]).
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// The neighbours of `i` above it, whose pairs row `i` stores.
    #[inline]
    pub fn upper<'a>(&self, list: &'a NeighbourList, i: usize) -> &'a [u32] {
        &list.neighbours(i)[self.upper_start[i] as usize..]
    }

    /// The number of the pair of row `i`'s entry `t` (neighbour `j`), and
    /// whether it is stored from `j`'s side (`j < i`).
    #[inline(always)]
    pub fn get(&self, list: &NeighbourList, i: usize, t: usize, j: usize) -> (usize, bool) {
        if j > i {
            let start = self.upper_start[i] as usize;
            return (self.offsets[i] + t - start, false);
        }
        let k = self.lower[list.offsets[i] - self.offsets[i] + t];
        (k as usize, true)
    }
}

/// Splits `values`, stored row by row (row `i` at
/// `offsets[i]..offsets[i + 1]`, `offsets[0] = 0`), into disjoint slices of
/// `rows_per_block` rows each, with their rows: work items that fill the
/// rows in parallel, fixed by the rows alone (not by the number of threads).
pub fn row_blocks<'a, T>(
    offsets: &[usize],
    values: &'a mut [T],
    rows_per_block: usize,
) -> Vec<(Range<usize>, &'a mut [T])> {
    let n = offsets.len().saturating_sub(1);
    let mut blocks = Vec::with_capacity(n.div_ceil(rows_per_block));
    let mut rest = values;
    for b in 0..n.div_ceil(rows_per_block) {
        let rows = b * rows_per_block..((b + 1) * rows_per_block).min(n);
        let (block, tail) = rest.split_at_mut(offsets[rows.end] - offsets[rows.start]);
        blocks.push((rows, block));
        rest = tail;
    }
    blocks
}

/// Calls `out` with each entry of the union of two sorted rows without
/// duplicates, in increasing order (an entry in both rows once).
#[inline]
fn merge_sorted(mut a: &[u32], mut b: &[u32], mut out: impl FnMut(u32)) {
    while let (Some(&x), Some(&y)) = (a.first(), b.first()) {
        out(x.min(y));
        if x <= y {
            a = &a[1..];
        }
        if y <= x {
            b = &b[1..];
        }
    }
    a.iter().chain(b).for_each(|&j| out(j));
}

/// The neighbours of one particle with their separations `x_i - x_j`
/// (minimum image), from [`NeighbourList::separations`].
#[derive(Clone, Debug)]
pub struct Separations<'a, const D: usize> {
    neighbours: core::slice::Iter<'a, u32>,
    x_i: Vector<D>,
    domain: &'a Domain<D>,
    positions: &'a [Vector<D>],
}

impl<const D: usize> Iterator for Separations<'_, D> {
    type Item = (usize, Vector<D>);

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        let j = *self.neighbours.next()? as usize;
        Some((j, self.domain.separation(self.x_i, self.positions[j])))
    }

    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        self.neighbours.size_hint()
    }
}

impl<const D: usize> ExactSizeIterator for Separations<'_, D> {}

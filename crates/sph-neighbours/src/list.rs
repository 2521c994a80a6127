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

/// A row whose neighbours all lie within this span of its smallest one is
/// stored as 16-bit offsets from that one ([`NeighbourList`]).
const NARROW_SPAN: u32 = 1 << 16;

/// The base that marks a row stored as whole 32-bit indices.
const WIDE: u32 = u32::MAX;

/// Neighbour lists of `n` particles in compressed sparse rows: the neighbours
/// of `i` ([`NeighbourList::neighbours`]), sorted ascending, never
/// containing `i` itself.
///
/// Each row is stored in 16-bit units, `units[offsets[i]..offsets[i + 1]]`,
/// in one of two ways. A *narrow* row, whose neighbours all lie within
/// 2^16 of its smallest one, `base[i]`, holds one unit per neighbour, its
/// offset from the base. Along the space-filling curve that the particles
/// are ordered by, nearly every row is narrow (96% of the rows of a
/// 3D lattice of 10^6 particles, 91% at 10^5), so the lists take about
/// 2 bytes per entry instead of 4 (docs/performance.md). A *wide* row
/// (`base[i]` is `u32::MAX`) holds each index whole, as two units, low
/// half first.
///
/// A pass reads them sequentially; the separations are recomputed from the
/// current positions ([`NeighbourList::separations`]).
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    offsets: Vec<usize>,
    base: Vec<u32>,
    units: Vec<u16>,
    /// The number of entries (directed pairs).
    total: usize,
    /// Where each pair of symmetric lists is stored ([`PairIndex`]),
    /// computed at its first use and kept with the lists, so that the
    /// passes between two rebuilds share it.
    pairs: OnceLock<Option<PairIndex>>,
}

/// Lists are equal when their rows are (each row has one encoding, and
/// [`NeighbourList::pair_index`] is derived from the rows).
impl PartialEq for NeighbourList {
    fn eq(&self, other: &Self) -> bool {
        self.offsets == other.offsets && self.base == other.base && self.units == other.units
    }
}

impl Eq for NeighbourList {}

/// The rows of one chunk of particles, encoded ([`encode_row`]).
struct Chunk {
    /// Each row's number of units.
    lengths: Vec<usize>,
    /// Each row's base.
    base: Vec<u32>,
    units: Vec<u16>,
    /// The number of entries.
    entries: usize,
}

/// Appends the sorted row `row` to `units` in its encoding and returns its
/// base ([`NeighbourList`]).
fn encode_row(row: &[u32], units: &mut Vec<u16>) -> u32 {
    match (row.first(), row.last()) {
        (Some(&first), Some(&last)) if first != WIDE && last - first < NARROW_SPAN => {
            units.extend(row.iter().map(|&j| (j - first) as u16));
            first
        }
        (None, _) | (_, None) => 0,
        _ => {
            units.extend(row.iter().flat_map(|&j| [j as u16, (j >> 16) as u16]));
            WIDE
        }
    }
}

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
    /// The rows are computed and encoded in parallel in fixed chunks of
    /// [`CHUNK`] particles, [`CHUNKS_PER_BATCH`] chunks at a time, and each
    /// batch is appended to the one array and dropped before the next: the
    /// rows never exist twice in full (the chunks and the joined array were
    /// about 600 bytes per particle together at 77 neighbours). The array's
    /// capacity is reserved from the first batch's mean row with a margin;
    /// pages reserved but never written cost no memory.
    fn from_sorted_rows(n: usize, row: impl Fn(usize, &mut Vec<u32>) + Sync) -> Self {
        let chunks = n.div_ceil(CHUNK);
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0usize);
        let mut base = Vec::with_capacity(n);
        let mut units: Vec<u16> = Vec::new();
        let mut total = 0;
        for first in (0..chunks).step_by(CHUNKS_PER_BATCH) {
            let batch: Vec<Chunk> = (first..(first + CHUNKS_PER_BATCH).min(chunks))
                .into_par_iter()
                .map(|c| {
                    let range = c * CHUNK..((c + 1) * CHUNK).min(n);
                    let mut chunk = Chunk {
                        lengths: Vec::with_capacity(range.len()),
                        base: Vec::with_capacity(range.len()),
                        units: Vec::new(),
                        entries: 0,
                    };
                    let mut row_buffer = Vec::new();
                    for i in range {
                        row_buffer.clear();
                        row(i, &mut row_buffer);
                        let start = chunk.units.len();
                        chunk.base.push(encode_row(&row_buffer, &mut chunk.units));
                        chunk.lengths.push(chunk.units.len() - start);
                        chunk.entries += row_buffer.len();
                    }
                    chunk
                })
                .collect();
            if first == 0 {
                let rows: usize = batch.iter().map(|c| c.lengths.len()).sum();
                let used: usize = batch.iter().map(|c| c.units.len()).sum();
                let mean = used as f64 / rows.max(1) as f64;
                units.reserve((1.25 * mean * n as f64) as usize + 1024);
            }
            for chunk in batch {
                for length in chunk.lengths {
                    offsets.push(offsets[offsets.len() - 1] + length);
                }
                base.extend_from_slice(&chunk.base);
                units.extend_from_slice(&chunk.units);
                total += chunk.entries;
            }
        }
        Self {
            offsets,
            base,
            units,
            total,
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
        self.total
    }

    /// The neighbours of `i`, in ascending order.
    #[inline]
    pub fn neighbours(&self, i: usize) -> Row<'_> {
        self.neighbours_from(i, 0)
    }

    /// The neighbours of `i` from its `start`-th on (`start <= count(i)`).
    #[inline]
    pub fn neighbours_from(&self, i: usize, start: usize) -> Row<'_> {
        let base = self.base[i];
        let skip = if base == WIDE { 2 * start } else { start };
        Row {
            base,
            units: self.units[self.offsets[i] + skip..self.offsets[i + 1]].iter(),
        }
    }

    /// The number of neighbours of `i`.
    #[inline]
    pub fn count(&self, i: usize) -> usize {
        let units = self.offsets[i + 1] - self.offsets[i];
        if self.base[i] == WIDE {
            units / 2
        } else {
            units
        }
    }

    /// The bytes the rows take (offsets, bases and entries), for the
    /// memory accounting of docs/performance.md.
    pub fn bytes(&self) -> usize {
        self.offsets.len() * size_of::<usize>()
            + self.base.len() * size_of::<u32>()
            + self.units.len() * size_of::<u16>()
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
            neighbours: self.neighbours(i),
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
    /// The merged rows are appended batch by batch
    /// ([`from_sorted_rows`](Self::from_sorted_rows)), so that besides these
    /// lists only their transpose and the result exist at once.
    pub fn symmetrised(&self) -> NeighbourList {
        let n = self.len();
        // Transpose by counting sort; walking i in order keeps each transposed
        // row sorted.
        let mut t_offsets = vec![0usize; n + 1];
        for i in 0..n {
            for j in self.neighbours(i) {
                t_offsets[j as usize + 1] += 1;
            }
        }
        for k in 0..n {
            t_offsets[k + 1] += t_offsets[k];
        }
        let mut fill = t_offsets.clone();
        let mut t_indices = vec![0u32; self.total];
        for i in 0..n {
            for j in self.neighbours(i) {
                t_indices[fill[j as usize]] = i as u32;
                fill[j as usize] += 1;
            }
        }
        drop(fill);
        NeighbourList::from_sorted_rows(n, |i, out| {
            merge_sorted(
                self.neighbours(i),
                t_indices[t_offsets[i]..t_offsets[i + 1]].iter().copied(),
                |j| out.push(j),
            );
        })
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
    /// For each row, where its entries below the diagonal start in
    /// `lower`.
    lower_offsets: Vec<usize>,
    /// For the entries below the diagonal, row by row, the number of the
    /// same pair.
    lower: Vec<u32>,
}

impl PairIndex {
    fn new(list: &NeighbourList) -> Option<Self> {
        let n = list.len();
        let upper_start: Vec<u32> = (0..n)
            .into_par_iter()
            .map(|i| {
                list.neighbours(i)
                    .take_while(|&j| (j as usize) <= i)
                    .count() as u32
            })
            .collect();
        let mut offsets = Vec::with_capacity(n + 1);
        let mut lower_offsets = Vec::with_capacity(n + 1);
        let (mut total, mut below) = (0usize, 0usize);
        for i in 0..n {
            offsets.push(total);
            lower_offsets.push(below);
            total += list.count(i) - upper_start[i] as usize;
            below += upper_start[i] as usize;
        }
        offsets.push(total);
        lower_offsets.push(below);
        u32::try_from(total).ok()?;
        if below != total {
            return None;
        }
        // Walking the rows in order, the pair (i, j) with j > i is the next
        // entry below the diagonal of row j (row j lists its lower
        // neighbours in increasing order).
        let mut lower = vec![u32::MAX; below];
        let mut fill: Vec<usize> = lower_offsets[..n].to_vec();
        for i in 0..n {
            let row = list.neighbours_from(i, upper_start[i] as usize);
            for (t, j) in row.enumerate() {
                let j = j as usize;
                let slot = fill[j];
                let at = slot - lower_offsets[j];
                if at >= upper_start[j] as usize
                    || list.neighbours_from(j, at).next() != Some(i as u32)
                {
                    return None;
                }
                lower[slot] = (offsets[i] + t) as u32;
                fill[j] += 1;
            }
        }
        Some(Self {
            upper_start,
            offsets,
            lower_offsets,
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
    pub fn upper<'a>(&self, list: &'a NeighbourList, i: usize) -> Row<'a> {
        list.neighbours_from(i, self.upper_start[i] as usize)
    }

    /// The number of the pair of row `i`'s entry `t` (neighbour `j`), and
    /// whether it is stored from `j`'s side (`j < i`).
    #[inline(always)]
    pub fn get(&self, i: usize, t: usize, j: usize) -> (usize, bool) {
        if j > i {
            let start = self.upper_start[i] as usize;
            return (self.offsets[i] + t - start, false);
        }
        let k = self.lower[self.lower_offsets[i] + t];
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
fn merge_sorted(
    a: impl Iterator<Item = u32>,
    b: impl Iterator<Item = u32>,
    mut out: impl FnMut(u32),
) {
    let (mut a, mut b) = (a.peekable(), b.peekable());
    while let (Some(&x), Some(&y)) = (a.peek(), b.peek()) {
        out(x.min(y));
        if x <= y {
            a.next();
        }
        if y <= x {
            b.next();
        }
    }
    a.chain(b).for_each(out);
}

/// The neighbours of one particle in ascending order, decoded from its row
/// ([`NeighbourList::neighbours`]).
#[derive(Clone, Debug)]
pub struct Row<'a> {
    base: u32,
    units: core::slice::Iter<'a, u16>,
}

impl Iterator for Row<'_> {
    type Item = u32;

    #[inline]
    fn next(&mut self) -> Option<u32> {
        let low = u32::from(*self.units.next()?);
        if self.base == WIDE {
            let high = u32::from(*self.units.next()?);
            Some(low | high << 16)
        } else {
            Some(self.base + low)
        }
    }

    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        let units = self.units.len();
        let count = if self.base == WIDE { units / 2 } else { units };
        (count, Some(count))
    }
}

impl ExactSizeIterator for Row<'_> {}

/// The neighbours of one particle with their separations `x_i - x_j`
/// (minimum image), from [`NeighbourList::separations`].
#[derive(Clone, Debug)]
pub struct Separations<'a, const D: usize> {
    neighbours: Row<'a>,
    x_i: Vector<D>,
    domain: &'a Domain<D>,
    positions: &'a [Vector<D>],
}

impl<const D: usize> Iterator for Separations<'_, D> {
    type Item = (usize, Vector<D>);

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        let j = self.neighbours.next()? as usize;
        Some((j, self.domain.separation(self.x_i, self.positions[j])))
    }

    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        self.neighbours.size_hint()
    }
}

impl<const D: usize> ExactSizeIterator for Separations<'_, D> {}

#[cfg(test)]
mod tests {
    use super::*;

    /// Particles on a ring of `N` (each the neighbour of the next), and the
    /// first `FAR` of them also paired with the one `SPAN` places on: the
    /// rows at the ends of the ring and those of the far pairs span more
    /// than 2^16 indices (wide), the others less (narrow).
    const N: usize = 70_000;
    const FAR: usize = 4_000;
    const SPAN: usize = 66_000;

    fn forward(i: usize) -> Vec<u32> {
        let mut row = vec![((i + 1) % N) as u32];
        if i < FAR {
            row.push((i + SPAN) as u32);
        }
        row.sort_unstable();
        row
    }

    fn both_ways(i: usize) -> Vec<u32> {
        let mut row = forward(i);
        row.push(((i + N - 1) % N) as u32);
        if (SPAN..SPAN + FAR).contains(&i) {
            row.push((i - SPAN) as u32);
        }
        row.sort_unstable();
        row
    }

    #[test]
    fn wide_and_narrow_rows_give_back_what_was_stored() {
        let list = NeighbourList::from_sorted_rows(N, |i, out| out.extend(both_ways(i)));
        assert_eq!(list.len(), N);
        let mut total = 0;
        for i in 0..N {
            let row = both_ways(i);
            assert_eq!(list.neighbours(i).collect::<Vec<_>>(), row, "row {i}");
            assert_eq!(list.neighbours(i).len(), row.len());
            assert_eq!(list.count(i), row.len());
            for start in 0..=row.len() {
                assert_eq!(
                    list.neighbours_from(i, start).collect::<Vec<_>>(),
                    row[start..]
                );
            }
            total += row.len();
        }
        assert_eq!(list.total(), total);
        let wide = list.base.iter().filter(|&&b| b == WIDE).count();
        // Both sides of each far pair (which include the ring's ends, rows
        // 0 and N - 1).
        assert_eq!(wide, 2 * FAR);
        assert_eq!(
            list.bytes(),
            8 * (N + 1) + 4 * N + 2 * list.units.len(),
            "offsets, bases and units"
        );
        // 1 unit per entry in the narrow rows, 2 in the wide.
        let narrow_entries: usize = (0..N)
            .filter(|&i| list.base[i] != WIDE)
            .map(|i| list.count(i))
            .sum();
        assert_eq!(
            list.units.len(),
            narrow_entries + 2 * (total - narrow_entries)
        );
    }

    #[test]
    fn the_union_with_the_transpose_and_its_pair_index_read_across_wide_rows() {
        let gather = NeighbourList::from_sorted_rows(N, |i, out| out.extend(forward(i)));
        assert!(
            gather.pair_index().is_none(),
            "gather lists are not symmetric"
        );
        let symmetric = gather.symmetrised();
        let expected = NeighbourList::from_sorted_rows(N, |i, out| out.extend(both_ways(i)));
        assert_eq!(symmetric, expected);
        let index = symmetric.pair_index().expect("symmetric lists are indexed");
        assert_eq!(index.len(), symmetric.total() / 2);
        let mut seen = vec![None; index.len()];
        for i in 0..N {
            for (t, j) in symmetric.neighbours(i).enumerate() {
                let j = j as usize;
                let (k, mirrored) = index.get(i, t, j);
                assert_eq!(mirrored, j < i);
                let pair = (i.min(j), i.max(j));
                assert_eq!(*seen[k].get_or_insert(pair), pair, "pair number {k}");
            }
            let upper: Vec<u32> = index.upper(&symmetric, i).collect();
            assert!(upper.iter().all(|&j| j as usize > i));
            assert_eq!(
                upper.len(),
                both_ways(i).iter().filter(|&&j| j as usize > i).count()
            );
        }
        assert!(seen.iter().all(Option::is_some));
    }
}

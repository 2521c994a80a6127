//! Compressed neighbour lists.

use crate::search::CHUNK;
use rayon::prelude::*;
use sph_core::{Domain, Vector};

/// Chunks of rows computed at once in [`NeighbourList::from_rows`]: enough
/// work items to keep the threads busy, few enough rows to be a small
/// part of the lists (64 x 512 particles).
const CHUNKS_PER_BATCH: usize = 64;

/// The byte that stands for "a whole index follows" in a row
/// ([`NeighbourList`]); a gap is never 0, since rows hold no duplicates.
const ESCAPE: u8 = 0;

/// Neighbour lists of `n` particles in compressed sparse rows: the neighbours
/// of `i` ([`NeighbourList::neighbours`]), sorted ascending, never
/// containing `i` itself.
///
/// Row `i` is stored as bytes, `bytes[offsets[i]..offsets[i + 1]]`: each
/// neighbour as its gap from the one before it, one byte, where that gap
/// is below 256; otherwise (and for the row's first neighbour) the byte 0
/// followed by the index whole, four bytes little-endian. Along the
/// space-filling curve that the particles are ordered by, neighbours come
/// in runs of nearby indices: on a 3D lattice of 10^6 particles 95% of the
/// gaps are below 256, so the lists take about 1.25 bytes per entry instead
/// of 4 (docs/neighbours.md). The rows are decoded in order as the passes
/// read them ([`Row`]).
///
/// A pass reads them sequentially; the separations are recomputed from the
/// current positions ([`NeighbourList::separations`]).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct NeighbourList {
    offsets: Vec<usize>,
    bytes: Vec<u8>,
    /// The number of entries (directed pairs).
    total: usize,
}

/// The rows of one chunk of particles, encoded ([`encode_row`]).
struct Chunk {
    /// Each row's number of bytes.
    lengths: Vec<usize>,
    bytes: Vec<u8>,
    /// The number of entries.
    entries: usize,
}

/// The encoding of entry `j` of a row after the entry `previous` (`None`
/// for the row's first), and its length: the gap in one byte where it is
/// below 256, else [`ESCAPE`] and `j` whole ([`NeighbourList`]).
#[inline]
fn encode_entry(previous: Option<u32>, j: u32) -> ([u8; 5], usize) {
    match previous.map(|p| j - p) {
        Some(gap @ 1..=255) => ([gap as u8, 0, 0, 0, 0], 1),
        _ => {
            let [a, b, c, d] = j.to_le_bytes();
            ([ESCAPE, a, b, c, d], 5)
        }
    }
}

/// Appends the sorted row `row` to `bytes` ([`NeighbourList`]).
fn encode_row(row: &[u32], bytes: &mut Vec<u8>) {
    let mut previous = None;
    for &j in row {
        let (code, length) = encode_entry(previous, j);
        bytes.extend_from_slice(&code[..length]);
        previous = Some(j);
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
        let mut bytes: Vec<u8> = Vec::new();
        let mut total = 0;
        for first in (0..chunks).step_by(CHUNKS_PER_BATCH) {
            let batch: Vec<Chunk> = (first..(first + CHUNKS_PER_BATCH).min(chunks))
                .into_par_iter()
                .map(|c| {
                    let range = c * CHUNK..((c + 1) * CHUNK).min(n);
                    let mut chunk = Chunk {
                        lengths: Vec::with_capacity(range.len()),
                        bytes: Vec::new(),
                        entries: 0,
                    };
                    let mut row_buffer = Vec::new();
                    for i in range {
                        row_buffer.clear();
                        row(i, &mut row_buffer);
                        let start = chunk.bytes.len();
                        encode_row(&row_buffer, &mut chunk.bytes);
                        chunk.lengths.push(chunk.bytes.len() - start);
                        chunk.entries += row_buffer.len();
                    }
                    chunk
                })
                .collect();
            if first == 0 {
                let rows: usize = batch.iter().map(|c| c.lengths.len()).sum();
                let used: usize = batch.iter().map(|c| c.bytes.len()).sum();
                let mean = used as f64 / rows.max(1) as f64;
                bytes.reserve((1.25 * mean * n as f64) as usize + 1024);
            }
            for chunk in batch {
                for length in chunk.lengths {
                    offsets.push(offsets[offsets.len() - 1] + length);
                }
                bytes.extend_from_slice(&chunk.bytes);
                total += chunk.entries;
            }
        }
        Self {
            offsets,
            bytes,
            total,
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
        Row::new(&self.bytes[self.offsets[i]..self.offsets[i + 1]])
    }

    /// The number of neighbours of `i` (the row decoded).
    #[inline]
    pub fn count(&self, i: usize) -> usize {
        self.neighbours(i).count()
    }

    /// The bytes the rows take (offsets and entries), for the memory
    /// accounting of docs/performance.md.
    pub fn bytes(&self) -> usize {
        self.offsets.len() * size_of::<usize>() + self.bytes.len()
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
    /// The merged rows are appended batch by batch, as a search appends
    /// its rows, so that besides these lists only their transpose and the
    /// result exist at once.
    pub fn symmetrised(&self) -> NeighbourList {
        let n = self.len();
        // The transpose, encoded as the rows are (about 1.25 bytes per entry
        // instead of a `u32`): walking i in order appends i to the row of
        // each of its neighbours j, so each transposed row comes sorted, and
        // the gap of each entry follows from the row's last one (`last`).
        // A first walk counts each transposed row's bytes, a second writes
        // them; a row is empty so far where its write position is its start.
        let mut t_offsets = vec![0usize; n + 1];
        let mut last = vec![0u32; n];
        for i in 0..n {
            for j in self.neighbours(i) {
                let j = j as usize;
                let previous = (t_offsets[j + 1] > 0).then_some(last[j]);
                t_offsets[j + 1] += encode_entry(previous, i as u32).1;
                last[j] = i as u32;
            }
        }
        for k in 0..n {
            t_offsets[k + 1] += t_offsets[k];
        }
        let mut fill = t_offsets.clone();
        let mut t_bytes = vec![0u8; t_offsets[n]];
        for i in 0..n {
            for j in self.neighbours(i) {
                let j = j as usize;
                let previous = (fill[j] > t_offsets[j]).then_some(last[j]);
                let (code, length) = encode_entry(previous, i as u32);
                t_bytes[fill[j]..fill[j] + length].copy_from_slice(&code[..length]);
                fill[j] += length;
                last[j] = i as u32;
            }
        }
        drop(fill);
        drop(last);
        NeighbourList::from_sorted_rows(n, |i, out| {
            let transposed = Row::new(&t_bytes[t_offsets[i]..t_offsets[i + 1]]);
            merge_sorted(self.neighbours(i), transposed, |j| out.push(j));
        })
    }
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
    bytes: core::slice::Iter<'a, u8>,
    previous: u32,
}

impl<'a> Row<'a> {
    /// The row encoded in `bytes` ([`NeighbourList`]).
    #[inline]
    fn new(bytes: &'a [u8]) -> Self {
        Self {
            bytes: bytes.iter(),
            previous: 0,
        }
    }
}

impl Iterator for Row<'_> {
    type Item = u32;

    #[inline]
    fn next(&mut self) -> Option<u32> {
        let gap = *self.bytes.next()?;
        let j = if gap == ESCAPE {
            let rest = self.bytes.as_slice();
            let (whole, rest) = rest.split_first_chunk::<4>()?;
            self.bytes = rest.iter();
            u32::from_le_bytes(*whole)
        } else {
            self.previous + u32::from(gap)
        };
        self.previous = j;
        Some(j)
    }

    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        let bytes = self.bytes.len();
        (bytes.div_ceil(5), Some(bytes))
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    /// Particles on a ring of `N` (each the neighbour of the next), and the
    /// first `FAR` of them also paired with the one `SPAN` places on: gaps
    /// of 1, of more than 2^16 and, at the ring's ends, nearly `N`.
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

    /// Rows with every kind of gap: 1, 254, 255 (the largest in one
    /// byte), 256, 2^16 and more, up to the largest index.
    fn assorted(i: usize) -> Vec<u32> {
        let first = (i as u32).wrapping_mul(2_654_435_761) % 1000;
        let gaps = [1, 254, 255, 256, 1, 65_536, 3, 1_000_000];
        let mut row = vec![first];
        for k in 0..i % 9 {
            row.push(row[row.len() - 1] + gaps[(i + k) % gaps.len()]);
        }
        if i.is_multiple_of(5) {
            row.push(u32::MAX);
        }
        row
    }

    #[test]
    fn rows_with_every_kind_of_gap_give_back_what_was_stored() {
        let n = 3_000;
        let list = NeighbourList::from_sorted_rows(n, |i, out| out.extend(assorted(i)));
        assert_eq!(list.len(), n);
        let mut total = 0;
        let mut escapes = 0;
        for i in 0..n {
            let row = assorted(i);
            assert_eq!(list.neighbours(i).collect::<Vec<_>>(), row, "row {i}");
            assert_eq!(list.count(i), row.len());
            let (low, high) = list.neighbours(i).size_hint();
            assert!(low <= row.len() && high >= Some(row.len()));
            // Decoding resumes correctly after any number of entries.
            for start in 0..=row.len() {
                assert_eq!(
                    list.neighbours(i).skip(start).collect::<Vec<_>>(),
                    row[start..]
                );
            }
            total += row.len();
            escapes += row.len().min(1) + row.windows(2).filter(|w| w[1] - w[0] > 255).count();
        }
        assert_eq!(list.total(), total);
        // One byte per entry, four more for each escaped one.
        assert_eq!(list.bytes(), 8 * (n + 1) + total + 4 * escapes);
    }

    #[test]
    fn the_union_with_the_transpose_reads_across_long_gaps() {
        let gather = NeighbourList::from_sorted_rows(N, |i, out| out.extend(forward(i)));
        let symmetric = gather.symmetrised();
        let expected = NeighbourList::from_sorted_rows(N, |i, out| out.extend(both_ways(i)));
        assert_eq!(symmetric, expected);
        for i in 0..N {
            assert_eq!(symmetric.neighbours(i).collect::<Vec<_>>(), both_ways(i));
        }
    }
}

//! Neighbour search for SPH, generic over the dimension D = 1, 2, 3.
//!
//! Given positions `x_i` and search radii `R_i` (in SPH, `R_i = zeta h_i`, the
//! kernel support), this crate builds:
//!
//! - **gather lists**: for each `i`, every `j != i` with `|x_i - x_j| < R_i`
//!   (the density sum `rho_i = sum_j m_j W(x_ij, h_i)` reads these);
//! - **symmetric lists**: every `j != i` with `|x_i - x_j| < max(R_i, R_j)`, so
//!   that a variable-h force loop sees every pair from both sides.
//!
//! Separations use the minimum image on periodic axes ([`Domain`]); a particle
//! near a periodic face finds its neighbours across it.
//!
//! Lists are stored compactly ([`NeighbourList`]: offsets and `u32` indices,
//! compressed sparse rows), sorted by neighbour index, and identical for any
//! number of threads. Separations are not stored: a pass recomputes
//! `x_i - x_j` from the current positions ([`NeighbourList::separations`]),
//! which keeps the lists valid while particles move within a Verlet skin
//! ([`VerletLists`]) and costs one subtraction per axis.
//!
//! Three implementations of the [`NeighbourSearch`] trait, which all give the
//! same lists entry for entry: [`CellGridSearch`] (cells of about a search
//! radius, `O(N)`, symmetric lists without a transpose), [`KdTreeSearch`]
//! (the kiddo kd-tree, `O(N log N)`) and [`BruteForce`] (`O(N^2)`, the test
//! oracle). [`Search`] picks one of the first two at run time.
//!
//! # Allocator
//!
//! kiddo returns each query's result in a new vector. Under glibc's `malloc`
//! those allocations contend between threads (measured here: two threads
//! slower than one); with mimalloc the search scales with the thread count.
//! The workspace's binaries and benchmarks therefore set
//! `#[global_allocator] static A: mimalloc::MiMalloc = mimalloc::MiMalloc;`,
//! and programs that use this crate with many threads should do the same.
//!
//! Invariant: this is the only crate that calls kiddo; the physics sees the
//! [`NeighbourSearch`] trait and [`NeighbourList`].
//!
//! [`Domain`]: sph_core::Domain

mod brute_force;
mod error;
mod grid;
mod kdtree;
mod list;
mod order;
mod search;
mod verlet;

pub use brute_force::BruteForce;
pub use error::NeighbourError;
pub use grid::{CellGrid, CellGridSearch};
pub use kdtree::{KdTreeSearch, PeriodicKdTree};
pub use list::{NeighbourList, Row, Separations};
pub use order::space_filling_order;
pub use search::{ListKind, NeighbourSearch, Search, validate_inputs};
pub use verlet::{VerletLists, VerletState};

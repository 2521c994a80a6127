//! The neighbour-search trait and the checks every implementation shares.

use crate::{NeighbourError, NeighbourList};
use sph_core::{Domain, Vector};

/// Which pairs a list holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ListKind {
    /// `j != i` with `|x_i - x_j| < R_i`.
    Gather,
    /// `j != i` with `|x_i - x_j| < max(R_i, R_j)`.
    Symmetric,
}

/// A neighbour search: builds [`NeighbourList`]s from positions and radii.
///
/// Implementations must return exactly the pairs of the definitions (with the
/// distance `|domain.separation(x_i, x_j)|` compared strictly below the
/// radius), each list sorted by neighbour index, whatever the number of
/// threads.
pub trait NeighbourSearch<const D: usize>: Send + Sync {
    /// Gather lists: for each `i`, every `j != i` with `|x_i - x_j| < R_i`.
    fn gather(
        &self,
        domain: &Domain<D>,
        positions: &[Vector<D>],
        radii: &[f64],
    ) -> Result<NeighbourList, NeighbourError>;

    /// Symmetric lists: every `j != i` with `|x_i - x_j| < max(R_i, R_j)`.
    ///
    /// By default the union of the gather lists and their transpose (`j`
    /// gathers `i`), which needs no search beyond the gather one.
    fn symmetric(
        &self,
        domain: &Domain<D>,
        positions: &[Vector<D>],
        radii: &[f64],
    ) -> Result<NeighbourList, NeighbourError> {
        Ok(self.gather(domain, positions, radii)?.symmetrised())
    }

    /// The lists of the given kind.
    fn build(
        &self,
        kind: ListKind,
        domain: &Domain<D>,
        positions: &[Vector<D>],
        radii: &[f64],
    ) -> Result<NeighbourList, NeighbourError> {
        match kind {
            ListKind::Gather => self.gather(domain, positions, radii),
            ListKind::Symmetric => self.symmetric(domain, positions, radii),
        }
    }
}

/// Checks the inputs of a search: at least one particle, one radius per
/// particle, finite coordinates, finite positive radii, and no radius above
/// half the period of a periodic axis.
pub fn validate_inputs<const D: usize>(
    domain: &Domain<D>,
    positions: &[Vector<D>],
    radii: &[f64],
) -> Result<(), NeighbourError> {
    if positions.is_empty() {
        return Err(NeighbourError::Empty);
    }
    if positions.len() != radii.len() {
        return Err(NeighbourError::LengthMismatch {
            positions: positions.len(),
            radii: radii.len(),
        });
    }
    if u32::try_from(positions.len()).is_err() {
        return Err(NeighbourError::TooManyParticles(positions.len()));
    }
    let half_periods: Vec<(usize, f64)> = (0..D)
        .filter_map(|axis| domain.period(axis).map(|l| (axis, l)))
        .collect();
    for (index, (x, &radius)) in positions.iter().zip(radii).enumerate() {
        if let Some(axis) = (0..D).find(|&a| !x[a].is_finite()) {
            return Err(NeighbourError::NonFinitePosition {
                index,
                axis,
                value: x[axis],
            });
        }
        if !(radius.is_finite() && radius > 0.0) {
            return Err(NeighbourError::InvalidRadius {
                index,
                value: radius,
            });
        }
        for &(axis, period) in &half_periods {
            if radius > 0.5 * period {
                return Err(NeighbourError::RadiusExceedsHalfPeriod {
                    index,
                    radius,
                    axis,
                    period,
                });
            }
        }
    }
    Ok(())
}

/// Particles per parallel work item. Fixed, so that the split (and therefore
/// nothing at all) depends on the number of threads.
pub(crate) const CHUNK: usize = 512;

/// One of this crate's fast searches, chosen at run time (the
/// configuration's `neighbours.search`). Both give the same lists, entry for
/// entry ([`NeighbourSearch`]'s contract), so the choice changes only the
/// time a search takes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Search {
    /// [`crate::CellGridSearch`]: cells of about the median radius (the
    /// default; 1.25 to 1.4 times kiddo's speed on a 3D lattice of 10^5
    /// particles, see docs/neighbours.md).
    #[default]
    CellGrid,
    /// [`crate::KdTreeSearch`]: kiddo's kd-tree.
    KdTree,
}

impl<const D: usize> NeighbourSearch<D> for Search {
    fn gather(
        &self,
        domain: &Domain<D>,
        positions: &[Vector<D>],
        radii: &[f64],
    ) -> Result<NeighbourList, NeighbourError> {
        match self {
            Search::CellGrid => crate::CellGridSearch.gather(domain, positions, radii),
            Search::KdTree => crate::KdTreeSearch.gather(domain, positions, radii),
        }
    }

    fn symmetric(
        &self,
        domain: &Domain<D>,
        positions: &[Vector<D>],
        radii: &[f64],
    ) -> Result<NeighbourList, NeighbourError> {
        match self {
            Search::CellGrid => crate::CellGridSearch.symmetric(domain, positions, radii),
            Search::KdTree => crate::KdTreeSearch.symmetric(domain, positions, radii),
        }
    }
}

//! When to rebuild the neighbour lists: Verlet lists with a skin.

use crate::{ListKind, NeighbourError, NeighbourList, NeighbourSearch, validate_inputs};
use rayon::prelude::*;
use sph_core::{Domain, Vector};

/// Neighbour lists that are rebuilt only when they may have become
/// incomplete.
///
/// At a rebuild every radius is enlarged by the relative `skin`:
/// `R_i^list = (1 + skin) R_i`. Since then, if no particle has moved farther
/// than `d_max` (minimum image), every pair now closer than `R_i` was closer
/// than `R_i + 2 d_max` at the rebuild. So the lists still hold every current
/// neighbour as long as, for every `i`,
///
/// ```text
/// R_i(now) + 2 d_max <= R_i^list
/// ```
///
/// which [`VerletLists::update`] checks, rebuilding when it fails (and when
/// the number of particles changed). The lists are then a *superset*: they
/// also hold candidates out to the skin, for which the kernel is zero, so the
/// pair loops must (and do, through the kernel) test the distance.
///
/// The trade-off: a skin of `s` makes every pass visit about `(1 + s)^D` times
/// as many pairs (1.33x in 3D at `s = 0.1`), and saves the tree build and
/// query on the steps in between. With `skin = 0` the lists are rebuilt
/// whenever anything moved or any radius grew, i.e. every step, and hold
/// exactly the current neighbours. SPH particles move about `C_cfl h` per
/// step, so with `s = 0.1` and `C_cfl = 0.3` a rebuild is due every step or
/// two where the flow is fast and rarely where it is quiet.
#[derive(Clone, Debug)]
pub struct VerletLists<const D: usize> {
    kind: ListKind,
    skin: f64,
    list: NeighbourList,
    built_positions: Vec<Vector<D>>,
    built_radii: Vec<f64>,
    rebuilds: usize,
    /// The largest displacement since the build at the positions of the
    /// last [`update`](Self::update) (what [`coverage`](Self::coverage)
    /// reads).
    displacement: f64,
}

impl<const D: usize> VerletLists<D> {
    /// Lists of the given kind with a relative `skin >= 0` (finite); nothing
    /// is built until the first [`update`](Self::update).
    ///
    /// # Panics
    /// If `skin` is negative or not finite (a programming error: the driver
    /// validates the configuration value).
    pub fn new(kind: ListKind, skin: f64) -> Self {
        assert!(
            skin.is_finite() && skin >= 0.0,
            "the Verlet skin must be finite and >= 0, got {skin}"
        );
        Self {
            kind,
            skin,
            list: NeighbourList::default(),
            built_positions: Vec::new(),
            built_radii: Vec::new(),
            rebuilds: 0,
            displacement: 0.0,
        }
    }

    /// The current lists (a superset of the neighbours at the radii of the
    /// last [`update`](Self::update)).
    #[inline]
    pub fn list(&self) -> &NeighbourList {
        &self.list
    }

    /// How many times the lists were built.
    #[inline]
    pub fn rebuilds(&self) -> usize {
        self.rebuilds
    }

    /// The relative skin.
    #[inline]
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// The state that decides the lists and their next rebuild (what a
    /// checkpoint keeps).
    pub fn state(&self) -> VerletState<D> {
        VerletState {
            built_positions: self.built_positions.clone(),
            built_radii: self.built_radii.clone(),
            rebuilds: self.rebuilds,
        }
    }

    /// Lists as [`state`](Self::state) described them: rebuilt with
    /// `search` from the stored positions and radii, as they were when they
    /// were built (a state from before the first build gives empty lists).
    pub fn restore(
        &mut self,
        search: &impl NeighbourSearch<D>,
        domain: &Domain<D>,
        state: VerletState<D>,
    ) -> Result<(), NeighbourError> {
        self.list = if state.built_positions.is_empty() {
            NeighbourList::default()
        } else {
            validate_inputs(domain, &state.built_positions, &state.built_radii)?;
            search.build(
                self.kind,
                domain,
                &state.built_positions,
                &state.built_radii,
            )?
        };
        self.built_positions = state.built_positions;
        self.built_radii = state.built_radii;
        self.rebuilds = state.rebuilds;
        self.displacement = 0.0;
        Ok(())
    }

    /// The largest distance any particle has moved since the last build
    /// (the root of the largest squared distance: one root, not one per
    /// particle; a NaN position gives NaN).
    fn max_displacement(&self, domain: &Domain<D>, positions: &[Vector<D>]) -> f64 {
        // The largest of a set is the same whatever the order of the
        // comparisons, so the parallel reduction gives the same bits for any
        // number of threads.
        let larger = |a: f64, b: f64| if b > a || b.is_nan() { b } else { a };
        positions
            .par_iter()
            .zip(&self.built_positions)
            .map(|(&now, &then)| domain.separation(now, then).norm_squared())
            .reduce(|| 0.0, larger)
            .sqrt()
    }

    /// For each particle, the radius within which the lists hold every
    /// neighbour at the positions of the last [`update`](Self::update),
    /// `R_i^list - 2 d_max` (possibly 0); `None` before the first build.
    pub fn coverage(&self) -> Option<Vec<f64>> {
        if self.built_positions.is_empty() {
            return None;
        }
        let d_max = self.displacement;
        Some(
            self.built_radii
                .iter()
                .map(|&r| (r - 2.0 * d_max).max(0.0))
                .collect(),
        )
    }

    /// Drops the lists, so that the next [`update`](Self::update) rebuilds
    /// them (after the particles were reordered, say); the count of builds
    /// stays.
    pub fn invalidate(&mut self) {
        self.list = NeighbourList::default();
        self.built_positions.clear();
        self.built_radii.clear();
        self.displacement = 0.0;
    }

    /// True if the lists may miss a neighbour at these positions and radii.
    pub fn needs_rebuild(
        &self,
        domain: &Domain<D>,
        positions: &[Vector<D>],
        radii: &[f64],
    ) -> bool {
        if self.built_positions.len() != positions.len() || radii.len() != positions.len() {
            return true;
        }
        !self.covers(radii, self.max_displacement(domain, positions))
    }

    /// True if every radius fits its list after moves of up to `d_max`.
    fn covers(&self, radii: &[f64], d_max: f64) -> bool {
        // Written so that a NaN anywhere forces a rebuild (which reports it).
        radii
            .iter()
            .zip(&self.built_radii)
            .all(|(&r, &built)| r + 2.0 * d_max <= built)
    }

    /// Makes the lists valid for these positions and radii, rebuilding them
    /// with `search` if needed. Returns whether they were rebuilt.
    pub fn update(
        &mut self,
        search: &impl NeighbourSearch<D>,
        domain: &Domain<D>,
        positions: &[Vector<D>],
        radii: &[f64],
    ) -> Result<bool, NeighbourError> {
        if self.built_positions.len() == positions.len() && radii.len() == positions.len() {
            let d_max = self.max_displacement(domain, positions);
            if self.covers(radii, d_max) {
                self.displacement = d_max;
                return Ok(false);
            }
        }
        validate_inputs(domain, positions, radii)?;
        let inflated: Vec<f64> = radii.iter().map(|r| r * (1.0 + self.skin)).collect();
        // The inflated radii must also respect the half-period limit; if the
        // skin pushes a radius past it, the skin is clipped there.
        let inflated = clip_to_half_period(domain, radii, inflated);
        // The old lists, positions and radii go before the new ones are
        // built, so that the two never exist at once (until the build
        // succeeds the lists are empty and marked as never built).
        self.list = NeighbourList::default();
        self.built_positions = Vec::new();
        self.built_radii = Vec::new();
        self.list = search.build(self.kind, domain, positions, &inflated)?;
        self.built_positions = positions.to_vec();
        self.built_radii = inflated;
        self.rebuilds += 1;
        self.displacement = 0.0;
        Ok(true)
    }
}

/// What decides a [`VerletLists`]' contents and its next rebuild: the
/// positions and inflated radii of the last build, and the count of builds.
/// The lists themselves follow from the first two (the search is
/// deterministic), so a checkpoint stores this and
/// [`VerletLists::restore`] rebuilds the very same lists: the sums then run
/// over the same candidates in the same order, and the next rebuild comes
/// at the same step, as if the run had not stopped.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VerletState<const D: usize> {
    /// The positions at the last build (empty before the first).
    pub built_positions: Vec<Vector<D>>,
    /// The inflated radii `(1 + skin) R_i` (clipped) of the last build.
    pub built_radii: Vec<f64>,
    /// How many times the lists were built.
    pub rebuilds: usize,
}

/// Limits each inflated radius to half the smallest period (never below the
/// radius itself, which [`validate_inputs`] has already checked).
fn clip_to_half_period<const D: usize>(
    domain: &Domain<D>,
    radii: &[f64],
    mut inflated: Vec<f64>,
) -> Vec<f64> {
    let half = (0..D)
        .filter_map(|axis| domain.period(axis))
        .fold(f64::INFINITY, f64::min)
        * 0.5;
    for (r_list, &r) in inflated.iter_mut().zip(radii) {
        *r_list = r_list.min(half).max(r);
    }
    inflated
}

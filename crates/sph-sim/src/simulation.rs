//! The state of a run and one time step.

use sph_core::{
    Domain, EquationOfState, FieldSpec, IdealGas, ParticleError, Particles, UnitExponents, Vector,
    reorder_values,
};
use sph_kernels::Kernel;
use sph_neighbours::{
    ListKind, NeighbourError, Search, VerletLists, VerletState, space_filling_order,
};
use sph_physics::timestep::{Limiter, TimeStep, TimeStepParameters, time_step};
use sph_physics::{
    CflLength, DensityError, DensityParameters, Derived, Dissipation, Gradients, Scheme,
    SmoothingLength, density_pass, force_pass, gradient_pass,
};
use std::time::Instant;

/// `dh/dt` of the last force pass, the start of the next `h` iteration
/// (kept per particle, so that a restart starts it from the same value).
pub(crate) const SMOOTHING_LENGTH_RATE: FieldSpec = FieldSpec {
    name: "smoothing_length_rate",
    description: "dh/dt from the continuity equation at the last force pass: the start of the next h iteration",
    unit: UnitExponents::new(0, 1, -1),
    initial: 0.0,
    written: false,
};

/// The time integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Kick-drift-kick leapfrog: `v += a dt/2; x += v dt; (forces); v += a dt/2`,
    /// with `u` kicked like `v`, and the forces evaluated at the predicted
    /// `v_n + a_n dt`, `u_n + du_n dt`. Second order, time-reversible without
    /// viscosity.
    Leapfrog,
    /// The lecture notes' procedure: `v += a dt; u += du dt;
    /// x += (v_old + v_new)/2 dt`, then density, pressure, forces (steps 1-8).
    /// With Godunov SPH's energy equation it conserves total energy to
    /// round-off.
    Notes,
}

/// Why a simulation could not go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The density pass failed.
    #[error(transparent)]
    Density(#[from] DensityError),
    /// The neighbour search failed.
    #[error(transparent)]
    Neighbours(#[from] NeighbourError),
    /// A particle's state became unphysical.
    #[error("step {step}, t = {time:e}: particle {id} has {quantity} = {value} ({requirement})")]
    Unphysical {
        /// The step that produced it.
        step: u64,
        /// The time reached.
        time: f64,
        /// Stable id of the first such particle.
        id: u64,
        /// The quantity.
        quantity: &'static str,
        /// Its value.
        value: f64,
        /// What it should be.
        requirement: &'static str,
    },
    /// The time step fell to zero or below round-off of the time.
    #[error(
        "step {step}, t = {time:e}: the time step collapsed to {dt:e}, set by particle {id} \
         ({limiter:?} criterion); particles may be interpenetrating (is the viscosity off?)"
    )]
    TimeStepCollapsed {
        /// The step.
        step: u64,
        /// The time.
        time: f64,
        /// The step size.
        dt: f64,
        /// The criterion that set it.
        limiter: Limiter,
        /// Stable id of the particle that set it.
        id: u64,
    },
    /// The run took more steps than allowed.
    #[error("step {step}, t = {time:e}: time.max_steps = {step} reached before t_end")]
    TooManySteps {
        /// The step.
        step: u64,
        /// The time.
        time: f64,
    },
}

/// Wall-clock seconds spent in the parts of the steps, summed since the
/// simulation was made (the first passes of [`Simulation::new`] included).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Building and checking the neighbour lists.
    pub neighbours: f64,
    /// The density pass (with its `h` iteration and the searches it makes
    /// for particles whose `h` outgrew the lists), the pressure and the
    /// dissipation switches.
    pub density: f64,
    /// The gradient and force passes.
    pub force: f64,
    /// Everything: the three above, the integration, the time step and the
    /// state check.
    pub total: f64,
}

impl core::ops::Sub for PhaseTimes {
    type Output = Self;
    /// The time spent between two readings (`later - earlier`).
    fn sub(self, earlier: Self) -> Self {
        Self {
            neighbours: self.neighbours - earlier.neighbours,
            density: self.density - earlier.density,
            force: self.force - earlier.force,
            total: self.total - earlier.total,
        }
    }
}

impl PhaseTimes {
    /// What is not neighbours, density or force: the integration, the time
    /// step, the state check.
    pub fn other(&self) -> f64 {
        (self.total - self.neighbours - self.density - self.force).max(0.0)
    }
}

/// Everything a [`Simulation`] needs besides the particles, kernel and scheme.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationParameters {
    /// The equation of state.
    pub eos: IdealGas,
    /// The density and `h` solve (its velocity gradients are turned on
    /// where the dissipation reads them).
    pub density: DensityParameters,
    /// The dissipation components (used if the scheme takes them,
    /// [`Scheme::USES_DISSIPATION`]).
    pub dissipation: Dissipation,
    /// The time-step criteria.
    pub time_step: TimeStepParameters,
    /// The length in the CFL condition.
    pub cfl_length: CflLength,
    /// The integrator.
    pub integrator: Integrator,
    /// The relative Verlet skin of the force lists.
    pub skin: f64,
    /// Whether the particles are sorted along a space-filling curve before
    /// each rebuild of the lists ([`space_filling_order`]), which keeps
    /// neighbours near in memory. It changes the order of the sums over neighbours,
    /// so results move by round-off, not more.
    pub reorder: bool,
    /// The neighbour search (the same lists whichever is chosen).
    pub search: Search,
}

/// A running simulation in `D` dimensions with kernel `K` and scheme `S`.
#[derive(Debug)]
pub struct Simulation<const D: usize, K: Kernel, S: Scheme<D>> {
    kernel: K,
    scheme: S,
    /// The particles.
    pub particles: Particles<D>,
    /// The domain.
    pub domain: Domain<D>,
    /// Grad-h factors and velocity gradients of the last density pass.
    pub derived: Derived,
    parameters: SimulationParameters,
    lists: VerletLists<D>,
    cfl_time: Vec<f64>,
    /// The length of the step being taken (0 before the first), over which
    /// the time-dependent dissipation coefficients are advanced.
    step_dt: f64,
    /// Simulation time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    times: PhaseTimes,
    /// The leapfrog's half-step velocities and energies during a step
    /// (kept between steps only to reuse their storage).
    half_velocity: Vec<Vector<D>>,
    half_energy: Vec<f64>,
}

/// Seconds since `start`.
fn seconds(start: Instant) -> f64 {
    start.elapsed().as_secs_f64()
}

impl<const D: usize, K: Kernel, S: Scheme<D>> Simulation<D, K, S> {
    /// A simulation from initial conditions: runs the first density and
    /// force passes (so `particles` holds densities, pressures and
    /// accelerations afterwards).
    pub fn new(
        kernel: K,
        scheme: S,
        particles: Particles<D>,
        domain: Domain<D>,
        parameters: SimulationParameters,
    ) -> Result<Self, SimError> {
        let start = Instant::now();
        let mut sim = Self::resume(
            kernel,
            scheme,
            particles,
            domain,
            parameters,
            Vec::new(),
            0.0,
            0,
        );
        sim.compute_forces()?;
        // Schemes whose pair terms depend on the step (Godunov SPH's
        // time-centred MUSCL states) get the first step's estimate and the
        // forces again.
        let dt = sim.allowed_dt().dt;
        if dt.is_finite() {
            sim.scheme.set_time_step(dt);
            sim.compute_forces()?;
        }
        sim.check()?;
        sim.times.total += seconds(start);
        Ok(sim)
    }

    /// A simulation continued from a checkpoint's state, exactly as it
    /// stood: no pass is rerun (see [`crate::Checkpoint`]). `cfl_time` is
    /// the last force pass's ([`Self::cfl_time`]).
    #[allow(clippy::too_many_arguments)]
    pub fn resume(
        kernel: K,
        scheme: S,
        particles: Particles<D>,
        domain: Domain<D>,
        parameters: SimulationParameters,
        cfl_time: Vec<f64>,
        time: f64,
        step: u64,
    ) -> Self {
        let n = particles.len();
        let mut parameters = parameters;
        // The Balsara factor and the switches read the velocity gradients.
        parameters.density.velocity_gradients |=
            S::USES_DISSIPATION && parameters.dissipation.needs_velocity_gradients();
        let mut sim = Self {
            kernel,
            scheme,
            particles,
            domain,
            derived: Derived::new(n),
            parameters,
            lists: VerletLists::new(ListKind::Symmetric, parameters.skin),
            cfl_time,
            step_dt: 0.0,
            time,
            step,
            times: PhaseTimes::default(),
            half_velocity: Vec::new(),
            half_energy: Vec::new(),
        };
        // Fields a checkpoint holds already keep their values.
        for spec in sim.fields() {
            sim.particles.extra.declare(&spec, n);
        }
        sim
    }

    /// The per-particle fields of the scheme and of the dissipation it
    /// takes, and `SMOOTHING_LENGTH_RATE` where `h` follows the density,
    /// which the particles carry in [`Particles::extra`].
    pub fn fields(&self) -> Vec<FieldSpec> {
        let mut fields = self.scheme.fields();
        if S::USES_DISSIPATION {
            fields.extend(self.parameters.dissipation.fields());
        }
        if self.h_follows_density() {
            fields.push(SMOOTHING_LENGTH_RATE);
        }
        fields
    }

    fn h_follows_density(&self) -> bool {
        matches!(
            self.parameters.density.smoothing_length,
            SmoothingLength::FromDensity { .. }
        )
    }

    /// Moves each `h` along its `dh/dt` of the last force pass over the step
    /// being taken, as the start of the next `h` iteration (SWIFT and
    /// Gadget drift `h` likewise): Newton-Raphson then starts closer to the
    /// root (on the jittered `uniform` box about 2e-4 away instead of
    /// 1.5e-3). The relative change is limited to 1/2 (a guess only: the
    /// iteration finds the same root from any start in its bracket).
    fn predict_smoothing_lengths(&mut self) {
        let dt = self.step_dt;
        let p = &mut self.particles;
        let Some(rate) = p.extra.get(SMOOTHING_LENGTH_RATE.name) else {
            return;
        };
        if dt == 0.0 {
            return;
        }
        for (h, &rate) in p.smoothing_length.iter_mut().zip(rate) {
            let change = rate * dt / *h;
            if change.is_finite() {
                *h *= 1.0 + change.clamp(-0.5, 0.5);
            }
        }
    }

    /// Stores `dh/dt = -h drho/dt / (D rho)` (from `h = eta (m/rho)^(1/D)`)
    /// of the force pass just made.
    fn store_smoothing_length_rates(&mut self, density_rate: &[f64]) {
        let p = &mut self.particles;
        let (h, rho) = (&p.smoothing_length, &p.density);
        if let Some(rate) = p.extra.get_mut(SMOOTHING_LENGTH_RATE.name) {
            for (i, out) in rate.iter_mut().enumerate() {
                *out = -h[i] * density_rate[i] / (D as f64 * rho[i]);
            }
        }
    }

    /// The CFL time scales of the last force pass (what a checkpoint keeps).
    pub fn cfl_time(&self) -> &[f64] {
        &self.cfl_time
    }

    /// The parameters.
    pub fn parameters(&self) -> &SimulationParameters {
        &self.parameters
    }

    /// The state of the force lists (what a checkpoint keeps, so that a
    /// restart sees the same lists and rebuilds them at the same steps).
    pub fn list_state(&self) -> VerletState<D> {
        self.lists.state()
    }

    /// Restores the force lists of a checkpoint's [`list_state`]
    /// (after [`resume`](Self::resume)); without it the lists are rebuilt at
    /// the next step, which changes the last bits of the sums in 2D and 3D.
    ///
    /// [`list_state`]: Self::list_state
    pub fn restore_lists(&mut self, state: VerletState<D>) -> Result<(), SimError> {
        self.lists
            .restore(&self.parameters.search, &self.domain, state)?;
        Ok(())
    }

    /// The time spent in each part of the steps so far.
    pub fn phase_times(&self) -> PhaseTimes {
        self.times
    }

    /// How many times the force lists were rebuilt.
    pub fn list_rebuilds(&self) -> usize {
        self.lists.rebuilds()
    }

    /// Makes the force lists valid for these support radii.
    fn update_lists(&mut self, radii: &[f64]) -> Result<(), NeighbourError> {
        self.lists.update(
            &self.parameters.search,
            &self.domain,
            &self.particles.position,
            radii,
        )?;
        Ok(())
    }

    /// Density, `h`, pressure and sound speed, then the forces, at the
    /// current positions, velocities and energies.
    pub fn compute_forces(&mut self) -> Result<(), SimError> {
        let support_radii = |p: &Particles<D>| -> Vec<f64> {
            p.smoothing_length.iter().map(|h| K::SUPPORT * h).collect()
        };
        // The force lists at the current h double as the density pass's
        // candidates: where they cover the new h, it needs no search.
        let start = Instant::now();
        self.predict_smoothing_lengths();
        let mut radii = support_radii(&self.particles);
        if self.parameters.reorder
            && self
                .lists
                .needs_rebuild(&self.domain, &self.particles.position, &radii)
        {
            self.reorder_along_curve();
            radii = support_radii(&self.particles);
        }
        self.update_lists(&radii)?;
        // Dropped as soon as they are used, like `covered` below: each is 8
        // bytes per particle that would otherwise live through the passes.
        drop(radii);
        let covered = self.lists.coverage();
        self.times.neighbours += seconds(start);
        let start = Instant::now();
        density_pass(
            self.kernel,
            &self.parameters.search,
            &self.domain,
            &mut self.particles,
            &mut self.derived,
            &self.parameters.density,
            S::DENSITY_SUM,
            covered.as_deref().map(|c| (self.lists.list(), c)),
        )?;
        drop(covered);
        self.scheme
            .end_density(&self.parameters.eos, &mut self.particles, &self.derived);
        if S::USES_DISSIPATION {
            // The time-dependent coefficients, over the step just taken, from
            // this state's velocity divergence.
            self.parameters.dissipation.switch.evolve(
                &mut self.particles,
                &self.derived,
                self.step_dt,
            );
        }
        self.times.density += seconds(start);
        // Rebuilt only if the new h outgrew the skin.
        let start = Instant::now();
        self.update_lists(&support_radii(&self.particles))?;
        self.times.neighbours += seconds(start);
        let start = Instant::now();
        let gradients: Option<Gradients<D>> = S::NEEDS_GRADIENTS.then(|| {
            gradient_pass(
                self.kernel,
                &self.domain,
                &self.particles,
                &self.derived,
                self.lists.list(),
            )
        });
        // The last pass's CFL times are replaced by this one's: freed first,
        // so that the two never exist at once (8 bytes per particle).
        self.cfl_time = Vec::new();
        let out = force_pass(
            &self.scheme,
            self.kernel,
            &self.parameters.dissipation,
            self.parameters.cfl_length,
            &self.domain,
            &mut self.particles,
            &self.derived,
            gradients.as_ref(),
            self.lists.list(),
        );
        self.cfl_time = out.cfl_time;
        self.store_smoothing_length_rates(&out.density_rate);
        self.times.force += seconds(start);
        Ok(())
    }

    /// Sorts the particles, and everything the simulation keeps per
    /// particle, along the space-filling curve of their positions, and drops the
    /// lists (their indices are the old ones), for a rebuild that is due
    /// anyway.
    fn reorder_along_curve(&mut self) {
        let order = space_filling_order(&self.particles.position);
        self.particles.permute(&order);
        self.derived.permute(&order);
        // Held only part of the time: reordered where they are.
        let n = order.len();
        if self.cfl_time.len() == n {
            reorder_values(&mut self.cfl_time, &order);
        }
        if self.half_velocity.len() == n {
            reorder_values(&mut self.half_velocity, &order);
            reorder_values(&mut self.half_energy, &order);
        }
        self.lists.invalidate();
    }

    /// The time step the criteria allow now, which one set it and for which
    /// particle.
    pub fn allowed_dt(&self) -> TimeStep {
        time_step(&self.parameters.time_step, &self.particles, &self.cfl_time)
    }

    /// The error for an `allowed` step too small to take, naming the step,
    /// the time, the criterion and the particle.
    pub fn collapsed(&self, allowed: &TimeStep) -> SimError {
        SimError::TimeStepCollapsed {
            step: self.step,
            time: self.time,
            dt: allowed.dt,
            limiter: allowed.limiter,
            id: self.particles.id[allowed.particle],
        }
    }

    /// Advances by `dt` with the configured integrator, then checks the
    /// state.
    pub fn advance(&mut self, dt: f64) -> Result<(), SimError> {
        let start = Instant::now();
        let result = self.advance_unmeasured(dt);
        self.times.total += seconds(start);
        result
    }

    fn advance_unmeasured(&mut self, dt: f64) -> Result<(), SimError> {
        // The forces computed in this step are for the next one, whose length
        // is not known yet: this one is the estimate.
        self.scheme.set_time_step(dt);
        self.step_dt = dt;
        let p = &mut self.particles;
        match self.parameters.integrator {
            Integrator::Leapfrog => {
                let n = p.len();
                let mut v_half = std::mem::take(&mut self.half_velocity);
                let mut u_half = std::mem::take(&mut self.half_energy);
                v_half.clear();
                u_half.clear();
                for i in 0..n {
                    let vh = p.velocity[i] + p.acceleration[i] * (0.5 * dt);
                    let uh = p.internal_energy[i] + p.internal_energy_rate[i] * (0.5 * dt);
                    p.position[i] = self.domain.wrap(p.position[i] + vh * dt);
                    // Predicted state for the force evaluation.
                    p.velocity[i] = vh + p.acceleration[i] * (0.5 * dt);
                    p.internal_energy[i] = uh + p.internal_energy_rate[i] * (0.5 * dt);
                    v_half.push(vh);
                    u_half.push(uh);
                }
                // The force computation may reorder the particles: it
                // reorders the half-step values with them.
                self.half_velocity = v_half;
                self.half_energy = u_half;
                self.compute_forces()?;
                let p = &mut self.particles;
                for i in 0..n {
                    p.velocity[i] = self.half_velocity[i] + p.acceleration[i] * (0.5 * dt);
                    p.internal_energy[i] =
                        self.half_energy[i] + p.internal_energy_rate[i] * (0.5 * dt);
                }
                self.scheme
                    .end_density(&self.parameters.eos, p, &self.derived);
            }
            Integrator::Notes => {
                for i in 0..p.len() {
                    // The scheme's dt-dependent part of du/dt (Godunov SPH's
                    // -|a|^2 dt/2), for this very step.
                    let du = self.scheme.finish_energy_rate(
                        p.internal_energy_rate[i],
                        p.acceleration[i],
                        dt,
                    );
                    p.internal_energy_rate[i] = du;
                    let v_new = p.velocity[i] + p.acceleration[i] * dt;
                    p.internal_energy[i] += du * dt;
                    p.position[i] = self
                        .domain
                        .wrap(p.position[i] + (p.velocity[i] + v_new) * (0.5 * dt));
                    p.velocity[i] = v_new;
                }
                self.compute_forces()?;
            }
        }
        self.time += dt;
        self.step += 1;
        self.check()
    }

    /// The first particle (in index order) whose state is unphysical (see
    /// [`Particles::check_state`]), as an error naming the step and time.
    pub fn check(&self) -> Result<(), SimError> {
        match self.particles.check_state(true) {
            Ok(()) => Ok(()),
            Err(ParticleError::InvalidValue {
                id,
                field,
                value,
                requirement,
                ..
            }) => Err(SimError::Unphysical {
                step: self.step,
                time: self.time,
                id,
                quantity: field,
                value,
                requirement,
            }),
            Err(other) => unreachable!("check_state reports values only: {other}"),
        }
    }

    /// The equation of state.
    pub fn eos(&self) -> &impl EquationOfState {
        &self.parameters.eos
    }
}

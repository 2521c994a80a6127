//! The density pass (h iteration included, neighbour search included) and
//! the force pass of every scheme (on given symmetric lists), for a jittered
//! periodic 3D lattice of 20^3 particles with the cubic spline at eta = 1.2
//! (58 neighbours). Throughput is in particles per second.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sph_core::{Domain, IdealGas, Particles, Vector};
use sph_kernels::{CubicSpline, Kernel};
use sph_neighbours::{KdTreeSearch, NeighbourSearch};
use sph_physics::scheme::{AntisymmetricSph, Disph, GodunovSph, GradhSph, StandardSph};
use sph_physics::viscosity::{ArtificialViscosity, Monaghan1988Viscosity};
use sph_physics::{
    CflLength, DensityParameters, DensitySum, Derived, Dissipation, Scheme, density_pass,
    force_pass, gradient_pass,
};
use std::hint::black_box;

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

const SIDE: usize = 20;

fn lattice() -> (Particles<3>, Domain<3>) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let dx = 1.0 / SIDE as f64;
    let mut p = Particles::new();
    for a in 0..SIDE {
        for b in 0..SIDE {
            for c in 0..SIDE {
                let x =
                    Vector([a, b, c].map(|k| (k as f64 + 0.5 + rng.random_range(-0.2..0.2)) * dx));
                let v = Vector([(); 3].map(|_| rng.random_range(-0.1..0.1)));
                p.push(x, v, dx * dx * dx, 1.5, 1.2 * dx);
            }
        }
    }
    (
        p,
        Domain::periodic(Vector::ZERO, Vector::splat(1.0)).unwrap(),
    )
}

fn bench_force<S: Scheme<3>>(
    c: &mut Criterion,
    p: &Particles<3>,
    domain: &Domain<3>,
    derived: &Derived,
) {
    let radii: Vec<f64> = p
        .smoothing_length
        .iter()
        .map(|h| CubicSpline::SUPPORT * h)
        .collect();
    let list = KdTreeSearch.symmetric(domain, &p.position, &radii).unwrap();
    let gradients =
        S::NEEDS_GRADIENTS.then(|| gradient_pass(CubicSpline, domain, p, derived, &list));
    let viscosity =
        Dissipation::viscosity(ArtificialViscosity::Monaghan1988(Monaghan1988Viscosity {
            alpha: 1.0,
            beta: 2.0,
            balsara: false,
        }));
    let scheme = S::default();
    let pass = |work: &mut Particles<3>| {
        force_pass(
            black_box(&scheme),
            CubicSpline,
            &viscosity,
            CflLength::SmoothingLength,
            domain,
            work,
            derived,
            gradients.as_ref(),
            &list,
        )
    };
    let mut work = p.clone();
    // Correctness before timing: the pass conserves momentum.
    pass(&mut work);
    let momentum: Vector<3> = (0..work.len())
        .map(|i| work.acceleration[i] * work.mass[i])
        .sum();
    let scale: f64 = (0..work.len())
        .map(|i| work.mass[i] * work.acceleration[i].norm())
        .sum();
    assert!(
        momentum.norm() <= 1e-12 * scale || !S::CONSERVES_MOMENTUM,
        "{}",
        S::NAME
    );
    let mut group = c.benchmark_group("force-pass-3d");
    group.throughput(Throughput::Elements(p.len() as u64));
    group.sample_size(20);
    group.bench_function(S::NAME, |b| b.iter(|| pass(&mut work)));
    group.finish();
}

fn passes(c: &mut Criterion) {
    let (mut p, domain) = lattice();
    let mut derived = Derived::new(p.len());
    let parameters = DensityParameters::from_eta(1.2);
    density_pass(
        CubicSpline,
        &KdTreeSearch,
        &domain,
        &mut p,
        &mut derived,
        &parameters,
        // (DISPH's energy density too, for its force pass.)
        DensitySum::MassAndEnergy,
        None,
    )
    .unwrap();
    // Correctness before timing: the jittered lattice has density near 1.
    let mean = p.density.iter().sum::<f64>() / p.len() as f64;
    assert!((mean - 1.0).abs() < 0.02, "mean density {mean}");
    p.apply_eos(&IdealGas::new(5.0 / 3.0).unwrap());

    let mut group = c.benchmark_group("density-pass-3d");
    group.throughput(Throughput::Elements(p.len() as u64));
    group.sample_size(20);
    group.bench_function("cubic-spline", |b| {
        b.iter(|| {
            let mut work = p.clone();
            let mut d = derived.clone();
            density_pass(
                CubicSpline,
                &KdTreeSearch,
                &domain,
                black_box(&mut work),
                &mut d,
                &parameters,
                DensitySum::Mass,
                None,
            )
            .unwrap()
        })
    });
    group.finish();

    bench_force::<StandardSph>(c, &p, &domain, &derived);
    bench_force::<AntisymmetricSph>(c, &p, &domain, &derived);
    bench_force::<GradhSph>(c, &p, &domain, &derived);
    bench_force::<GodunovSph>(c, &p, &domain, &derived);
    bench_force::<Disph>(c, &p, &domain, &derived);
}

criterion_group!(benches, passes);
criterion_main!(benches);

//! Tree build, gather lists and symmetric lists for 10^4 and 10^5 particles
//! on a jittered periodic 3D lattice with about 58 neighbours each (the cubic
//! spline at eta = 1.2). Throughput is in particles per second.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sph_core::{Domain, Vector, unit_ball_volume};
use sph_neighbours::{CellGridSearch, KdTreeSearch, NeighbourSearch};
use std::hint::black_box;

// As every binary of the workspace does: see the crate documentation.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// `side^3` particles on a lattice in the unit box, each moved by up to 0.3
/// spacings per axis, with search radius 2 * 1.2 spacings.
fn jittered_lattice(side: usize) -> (Domain<3>, Vec<Vector<3>>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let dx = 1.0 / side as f64;
    let mut positions = Vec::with_capacity(side.pow(3));
    for a in 0..side {
        for b in 0..side {
            for c in 0..side {
                let x =
                    Vector([a, b, c].map(|k| (k as f64 + 0.5 + rng.random_range(-0.3..0.3)) * dx));
                positions.push(x);
            }
        }
    }
    let radii = vec![2.0 * 1.2 * dx; positions.len()];
    (
        Domain::periodic(Vector::ZERO, Vector::splat(1.0)).unwrap(),
        positions,
        radii,
    )
}

fn neighbours(c: &mut Criterion) {
    let mut group = c.benchmark_group("neighbours-3d");
    group.sample_size(10);
    for side in [22usize, 46] {
        // 10 648 and 97 336 particles: the nearest cubes to 10^4 and 10^5.
        let (domain, positions, radii) = jittered_lattice(side);
        let n = positions.len();

        // Correctness before timing: the mean count is the expected number in
        // the support ball, 4/3 pi 2.4^3 = 57.9, and gather = symmetric for
        // equal radii.
        let gather = KdTreeSearch.gather(&domain, &positions, &radii).unwrap();
        let mean = gather.total() as f64 / n as f64;
        let expected = unit_ball_volume::<3>() * 2.4f64.powi(3);
        assert!(
            (mean - expected).abs() < 0.02 * expected,
            "mean {mean} vs {expected}"
        );
        assert_eq!(
            gather,
            KdTreeSearch.symmetric(&domain, &positions, &radii).unwrap()
        );

        group.throughput(Throughput::Elements(n as u64));
        group.bench_function(BenchmarkId::new("tree-build", n), |b| {
            b.iter(|| KdTreeSearch.tree(black_box(&domain), black_box(&positions)))
        });
        group.bench_function(BenchmarkId::new("gather", n), |b| {
            b.iter(|| {
                KdTreeSearch.gather(black_box(&domain), black_box(&positions), black_box(&radii))
            })
        });
        group.bench_function(BenchmarkId::new("symmetric", n), |b| {
            b.iter(|| {
                KdTreeSearch.symmetric(black_box(&domain), black_box(&positions), black_box(&radii))
            })
        });
        assert_eq!(
            gather,
            CellGridSearch.gather(&domain, &positions, &radii).unwrap()
        );
        group.bench_function(BenchmarkId::new("grid-gather", n), |b| {
            b.iter(|| {
                CellGridSearch.gather(black_box(&domain), black_box(&positions), black_box(&radii))
            })
        });
        group.bench_function(BenchmarkId::new("grid-symmetric", n), |b| {
            b.iter(|| {
                CellGridSearch.symmetric(
                    black_box(&domain),
                    black_box(&positions),
                    black_box(&radii),
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, neighbours);
criterion_main!(benches);

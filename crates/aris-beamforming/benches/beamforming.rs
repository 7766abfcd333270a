//! Criterion benchmarks of zero forcing with water-filling, and of the water-filling solvers.

use aris_beamforming::{PowerSolver, ZfOptions, ZfWorkspace, water_filling, water_filling_bisection};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use num_complex::Complex64 as C;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use std::hint::black_box;

fn channel(k: usize, m: usize) -> DMatrix<C> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    DMatrix::from_fn(k, m, |_, _| {
        let re: f64 = StandardNormal.sample(&mut rng);
        let im: f64 = StandardNormal.sample(&mut rng);
        C::new(re, im) * 1e-5
    })
}

fn bench(c: &mut Criterion) {
    let v = channel(8, 8);
    let covered = [true; 8];
    for (name, solver) in [
        ("exact", PowerSolver::Exact),
        ("bisection", PowerSolver::Bisection { tol: 1e-12 }),
    ] {
        let mut ws = ZfWorkspace::new(ZfOptions {
            solver,
            ..Default::default()
        });
        c.bench_function(&format!("beamforming/zf_wf_{name}/K8_M8"), |b| {
            b.iter(|| black_box(ws.solve(&v, &covered, 1e-12, 20.0).unwrap().sum_rate))
        });
    }
    let floors = [0.3, 1.2, 0.01, 4.0, 0.7, 2.2, 0.05, 9.0];
    c.bench_function("beamforming/water_filling_exact/K8", |b| {
        b.iter(|| black_box(water_filling(&floors, 20.0).unwrap()))
    });
    c.bench_function("beamforming/water_filling_bisection/K8", |b| {
        b.iter(|| black_box(water_filling_bisection(&floors, 20.0, 1e-12).unwrap()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

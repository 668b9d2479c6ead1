//! Trajectories (warm-started steps along a smooth helix) and parallel batches of independent
//! goals, per goal.
//!
//! History (median, 2-core dev machine,
//! `cargo bench -p trunk-kinematics-benches --bench trajectory`):
//! - (first run; figures filled in by the run that added this bench)

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use trunk_kinematics::{SolveOptions, Vec3};
use trunk_kinematics_benches::{SIZES, problems, robot};

/// Two turns of a helix at 57 % to 74 % of the reach of `n` unit links.
fn helix(n: usize, steps: usize) -> Vec<Vec3> {
    let r = n as f64;
    (0..steps)
        .map(|k| {
            let s = k as f64 / steps as f64;
            let a = s * 4.0 * std::f64::consts::PI;
            Vec3::new(0.35 * r * a.cos(), 0.35 * r * a.sin(), r * (0.45 + 0.2 * s))
        })
        .collect()
}

fn bench_trajectory(c: &mut Criterion) {
    let mut group = c.benchmark_group("trajectory");
    group.sample_size(10);
    let opts = SolveOptions::default();
    for n in SIZES {
        let robot = robot(n);
        let steps = 20_000 / n;
        let goals = helix(n, steps);
        let start = vec![[0.0; 3]; n];
        group.throughput(Throughput::Elements(steps as u64));
        group.bench_with_input(BenchmarkId::new("solve_trajectory", n), &n, |b, _| {
            b.iter(|| {
                robot
                    .solve_trajectory(black_box(&goals), None, &start, &opts)
                    .unwrap()
            })
        });
        let goals: Vec<Vec3> = problems(&robot, steps, 7)
            .into_iter()
            .map(|p| p.goal)
            .collect();
        group.bench_with_input(BenchmarkId::new("solve_batch", n), &n, |b, _| {
            b.iter(|| {
                robot
                    .solve_batch(black_box(&goals), None, &start, &opts)
                    .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_trajectory);
criterion_main!(benches);

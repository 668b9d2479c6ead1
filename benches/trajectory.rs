//! Trajectories and batches with default options, in throughput per step or goal:
//! `solve_trajectory` (warm-started steps along `trunk_kinematics::helix`, two turns at 57 % to
//! 74 % of the reach, 20,000 / n steps from the zero start), `solve_trajectories` (the same
//! steps as the helix's two halves, two trajectories side by side) and `solve_batch` (as many
//! independent reachable goals, FK of random angles with seed 7, from the zero start, in
//! parallel).
//!
//! Robot: the benchmark robot of `lib.rs` (n straight unit links, link 1 inverse), n = 6, 24,
//! 100.
//!
//! Run: `cargo bench -p trunk-kinematics-benches --bench trajectory`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use trunk_kinematics::data::helix;
use trunk_kinematics::{SolveOptions, Vec3};
use trunk_kinematics_benches::{SIZES, problems, robot};

fn bench_trajectory(c: &mut Criterion) {
    let mut group = c.benchmark_group("trajectory");
    group.sample_size(10);
    let opts = SolveOptions::default();
    for n in SIZES {
        let robot = robot(n);
        let steps = 20_000 / n;
        let goals = helix(n as f64, steps).unwrap();
        let start = vec![[0.0; 3]; n];
        group.throughput(Throughput::Elements(steps as u64));
        group.bench_with_input(BenchmarkId::new("solve_trajectory", n), &n, |b, _| {
            b.iter(|| {
                trunk_kinematics::run::Runner::new(&robot, &opts)
                    .trajectory(black_box(&goals), None, &start)
                    .unwrap()
            })
        });
        // The same steps as two independent trajectories (the two halves of the helix), side
        // by side on two threads.
        let half = steps / 2;
        group.throughput(Throughput::Elements(2 * half as u64));
        group.bench_with_input(BenchmarkId::new("solve_trajectories", n), &n, |b, _| {
            b.iter(|| {
                trunk_kinematics::run::Runner::new(&robot, &opts)
                    .trajectories(black_box(&goals[..2 * half]), half, None, &start)
                    .unwrap()
            })
        });
        group.throughput(Throughput::Elements(steps as u64));
        let goals: Vec<Vec3> = problems(&robot, steps, 7)
            .into_iter()
            .map(|p| p.goal)
            .collect();
        group.bench_with_input(BenchmarkId::new("solve_batch", n), &n, |b, _| {
            b.iter(|| {
                trunk_kinematics::run::Runner::new(&robot, &opts)
                    .batch(black_box(&goals), None, &start)
                    .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_trajectory);
criterion_main!(benches);

//! `Robot::solve` with the three methods `geometric` (the default), `rm` and `dls`, default
//! options.
//!
//! Robot: the benchmark robot of `lib.rs` (n straight unit links, link 1 inverse), n = 6, 24,
//! 100. Input: 64 reachable goals (FK of random angles, seed 1) from random starts, cycled.
//!
//! Run: `cargo bench -p trunk-kinematics-benches --bench solve`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use trunk_kinematics::{Method, SolveOptions};
use trunk_kinematics_benches::{problems, robot};

fn solve(c: &mut Criterion) {
    let mut group = c.benchmark_group("solve");
    for n in [6, 24, 100] {
        let robot = robot(n);
        let set = problems(&robot, 64, 1);
        for method in [
            Method::Geometric,
            Method::ResolvedMotion,
            Method::DampedLeastSquares,
        ] {
            let options = SolveOptions {
                method,
                ..SolveOptions::default()
            };
            let mut k = 0;
            group.bench_function(BenchmarkId::new(method.as_str(), n), |b| {
                b.iter(|| {
                    let p = &set[k % set.len()];
                    k += 1;
                    black_box(robot.solve(black_box(&p.goal), &p.start, &options))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, solve);
criterion_main!(benches);

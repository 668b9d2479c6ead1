//! Criterion benchmarks of `Robot::solve` for the three methods at n = 6, 24, 100, on 64
//! reachable goals (FK of random angles, seed 1) from random starts, cycled.
//!
//! Run: `cargo bench -p trunk-kinematics-benches --bench solve`.
//!
//! Measured figures (criterion point estimate per solve, release, fat LTO; 2-core machine shared
//! with other builds, load average about 3, so inflated — see docs/experiment.md):
//!
//! | method    | n = 6   | n = 24  | n = 100  |
//! |-----------|---------|---------|----------|
//! | geometric | 9.6 us  | 55.6 us | 201.7 us |
//! | rm        | 35.9 us | 62.3 us | 347.7 us |
//! | dls       | 21.6 us | 78.0 us | 282.9 us |
//!
//! History (criterion medians, `--warm-up-time 1 --measurement-time 3`):
//! - 2026-12-13, branch `perf` (faster FK and geometric step)
//!   (2-core machine shared with another developer's builds: `before` ran at load average
//!   ~2.5, `after` at ~5, so the time medians are not comparable one to one; the callgrind
//!   instruction counts per call, a plain loop over the same inputs, are exact):
//!   geometric/6 7.37 -> 7.25 us (43035 -> 30599 instructions per solve; min of 5 interleaved
//!   runs at equal load 14.8 -> 7.2 us), /24 52.97 -> 50.54 us, /100 372.2 -> 145.7 us;
//!   rm/6 30.07 -> 18.18 us; dls/6 21.06 -> 16.06 us.
//! - 2026-12-13, main after the merges, machine otherwise idle (`--measurement-time 2`):
//!   geometric/6 7.024 us, /24 33.41 us, /100 113.7 us; rm/6 21.71 us, /24 71.12 us,
//!   /100 251.3 us; dls/6 16.32 us, /24 59.35 us, /100 205.8 us.
//! - 2026-12-13, session 2 (the FK and geometric-step work above), previous main and this one
//!   alternately, `--measurement-time 4`: geometric/6 4.739 -> 3.506 us (27400 -> 20204
//!   instructions per solve), /24 17.38 -> 15.89 us, /100 85.80 -> 58.14 us; rm/6 14.67 -> 14.72
//!   us, /24 43.17 -> 35.57 us, /100 158.5 -> 120.8 us; dls/6 10.30 -> 10.33 us, /24 37.77 ->
//!   31.18 us, /100 189.0 -> 135.1 us. Earlier the same day, machine idle: geometric/6 2.82 us.
//! - 2026-12-14, session 13 (no change to the code), criterion between quiet probes (50-58
//!   ns): geometric/6 2.15 us, /24 5.94 us, /100 35.6 us; rm/6 11.1 us, /24 27.1 us, /100
//!   99.5 us; dls/6 7.38 us, /24 22.4 us, /100 105 us.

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

//! Trajectories (warm-started steps along the smooth helix of `trunk_kinematics::helix`, two
//! turns at 57 % to 74 % of the reach) and parallel batches of independent goals, per goal.
//!
//! History (median, 2-core dev machine,
//! `cargo bench -p trunk-kinematics-benches --bench trajectory`):
//! - 2026-12-13, session 2, previous main and this one alternately, `--measurement-time 4`,
//!   throughput medians: solve_trajectory/6 230 k -> 443 k steps/s (17.8 k instructions per
//!   warm-started step), /24 66 -> 105 k, /100 15 -> 28 k; solve_batch/6 352 k -> 672 k,
//!   /24 90 -> 170 k, /100 16 -> 26 k problems/s (two threads).
//! - 2026-12-13, session 3 (trajectory plumbing: one `SolveWorkspace` per trajectory or task,
//!   options checked once, the next step's backbone starting from the link ends the previous
//!   measurement walked): callgrind, 5000-step helix, six links, 18.5 k -> 15.0 k instructions
//!   per warm-started step, no allocation per step; of the 15.0 k the geometric step
//!   (`correct_into`) is ~11.1 k, the measurement's FK walk ~1.25 k, FABRIK ~2 k. Criterion on
//!   a host loaded by two other builds (load ~4.5 on two cores; four alternating runs each,
//!   `--measurement-time 4`, medians): solve_trajectory/6 213 k -> 271 k steps/s,
//!   solve_batch/6 193 k -> 327 k problems/s; the instruction counts are the reliable figure.
//! - 2026-12-13, end of session 3 (with the geometric-step and FK changes too): 18.5 k -> 12.2 k
//!   instructions per warm-started six-link step. `018d9fb` and this one alternately,
//!   `--measurement-time 3`, throughput medians: solve_trajectory/6 266 k -> 391 k steps/s, /24
//!   98-104 k -> 125-137 k, /100 23 k -> 29-33 k; solve_batch/6 362-464 k -> 536-580 k, /24
//!   128-132 k -> 160-178 k, /100 25 k -> 25-30 k problems/s.
//! - 2026-12-13, backbone-speed (FABRIK and measurement plumbing): callgrind, 12.4 k -> 11.3 k
//!   instructions per warm-started six-link step (all but the geometric step and the FK walk:
//!   2.9 k -> 1.8 k), 43.1 k -> 39.8 k for 24 links; criterion within the noise of a loaded host.
//! - 2026-12-13, end of session 4 (with the geometric-step and FK changes too): callgrind, warm
//!   helix steps (4000-step difference of two runs), `a8a4841` -> this: six links 12.38 k ->
//!   9.84 k instructions per step (-21 %), 24 links 42.5 k -> 33.7 k, 100 links 171.6 k ->
//!   136.2 k. Wall clock on a host about 1.5-2x slower than in session 3 (criterion fk_into/6
//!   at 205-230 ns for code that measured 100 ns then): the best of 15 helix runs of 20,000
//!   steps, old and new interleaved, 3.47-3.75 -> 3.20-3.23 us per step (-7 to -15 %): the
//!   step's time falls more slowly than its instruction count.
//! - 2026-12-14, session 5 (the geometric step's pass after its chain made lane-wise, see
//!   `correct.rs`): callgrind six links 9856 -> 9959 instructions per warm helix step, but the
//!   best of 15 helix runs of 20,000 steps, old (`459eae0`) and new interleaved on a quiet
//!   moment, 1751 -> 1541 ns per step (-12 %, about 650 k steps/s).
//! - 2026-12-14, session 7: new `solve_trajectories` rows (the helix's two halves as two
//!   trajectories, side by side). Batch tasks are now grouped by steps times links (a batch of
//!   200 hundred-link problems had been one task): quiet phase (`end_effector`/6 at 66 ns
//!   before and after), solve_trajectory/6 599 k steps/s, solve_trajectories/6 1.007 M,
//!   solve_batch/6 707 k; /24 188 k, 273 k, 245 k; /100 44.8 k, 77.7 k, 63.5 k (solve_batch/100
//!   was 36-42 k before the grouping, in a slower phase).
//! - 2026-12-14, session 9 (closures of the nearest-turn unwrapping no longer out of line;
//!   shorter chains of dependent square roots and divisions in the geometric step's turns and
//!   in FABRIK's normalisations; see `docs/performance.md`): callgrind, warm six-link helix
//!   step 9978 -> 9173 instructions. The best of ten 20,000-step helix runs, `c4b2616` and this
//!   one interleaved: 1695-1775 -> 1551-1606 ns (medium phase), 1425 -> 1335 ns (another),
//!   1281-1317 ns at the end in a quiet phase. Criterion (a changing phase, the samples of
//!   /6 spread over +-7 %): solve_trajectory/6 629 k steps/s, solve_trajectories/6 952 k,
//!   solve_batch/6 686 k; /24 178 k, 275 k, 231 k; /100 43.4 k, 64.6 k, 64.8 k.
//! - 2026-12-14, session 10 (the measuring walk's sines handed to the next geometric step, the
//!   chain's scratch kept in the workspace, a start cache for batches, `atan2` two registers
//!   at a time, `C A` as two turns of rows; see `docs/performance.md`): callgrind, warm helix
//!   step six links 9173 -> 8372 instructions, 24 links 31.1 k -> 28.6 k, 100 links 124.4 k ->
//!   114.6 k; an independent six-link problem of `solve_batch` 11.3 k -> 10.4 k. The best of
//!   ten 20,000-step helix runs, `99f02b9` and this one interleaved: 1674 -> 1435 ns (medium
//!   phase, -14 %). Criterion in a medium-to-slow phase: solve_trajectory/6 659 k steps/s,
//!   solve_trajectories/6 836 k, solve_batch/6 668 k; /24 165 k, 226 k, 220 k; /100 40.7 k,
//!   54.9 k, 59.0 k (the batch rows below session 7's quiet ones: the phase, not the code, as
//!   the instruction counts say).
//! - 2026-12-14, session 11 (`Nearest`'s bound and decomposition arguments out of the links'
//!   chain, into one lane-wise pass per block; fewer spills; see `docs/performance.md`):
//!   callgrind, warm helix step six links 8364 -> 7489 instructions, 24 links 28.7 k -> 24.7 k,
//!   100 links 115.3 k -> 98.7 k. The best of ten 20,000-step helix runs, `9813aa8` and this
//!   one interleaved in a quiet phase: 1008-1054 -> 901-974 ns. Criterion in that phase
//!   (`end_effector`/6 at 55-58 ns before and after): solve_trajectory/6 1.069 M steps/s,
//!   solve_trajectories/6 1.363 M, solve_batch/6 964 k; /24 247 k, 384 k, 329 k; /100 59.9 k,
//!   96.1 k, 93.1 k.
//! - 2026-12-14, session 13 (no change to the code; quieter quiet phases, the probe at
//!   50-58 ns). Criterion, each run between quiet probes: solve_trajectory/6 1.091-1.146 M
//!   steps/s in five runs, 1.015 M in the table's run, 0.945 and 0.957 M in two at the end
//!   of a quiet minute. The table's runs: solve_trajectory/6 1.015 M, solve_trajectories/6
//!   1.389 M, solve_batch/6 916 k; /24 318 k, 438 k, 387 k; /100 79.4 k, 143 k, 122 k.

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
                robot
                    .solve_trajectory(black_box(&goals), None, &start, &opts)
                    .unwrap()
            })
        });
        // The same steps as two independent trajectories (the two halves of the helix), side
        // by side on two threads.
        let half = steps / 2;
        group.throughput(Throughput::Elements(2 * half as u64));
        group.bench_with_input(BenchmarkId::new("solve_trajectories", n), &n, |b, _| {
            b.iter(|| {
                robot
                    .solve_trajectories(black_box(&goals[..2 * half]), half, None, &start, &opts)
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

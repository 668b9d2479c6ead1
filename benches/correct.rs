//! One geometric IK step (`Robot::correct`), every policy, and `correct_all` for two links.
//!
//! History (median, 2-core dev machine, `cargo bench -p trunk-kinematics-benches --bench correct`):
//! - (first run; figures below filled in by the run that added this bench)
//! - 2026-12-13, branch `perf` (vectorised sin_cos, atan2 only for the output candidate, sqrt for
//!   hypot, exact fast round, no candidate copies)
//!   (2-core machine shared with another developer's builds: `before` ran at load average
//!   ~2.5, `after` at ~5, so the time medians are not comparable one to one; the callgrind
//!   instruction counts per call, a plain loop over the same inputs, are exact):
//!   smallest/6 4.52 -> 2.85 us (22893 -> 15844 instructions), /24 17.94 -> 15.37 us,
//!   /100 72.46 -> 47.49 us; nearest/6 5.99 -> 4.91 us (31528 -> 21754 instructions),
//!   /24 26.15 -> 29.68 us, /100 98.73 -> 96.41 us; correct_all/2 6.57 -> 8.40 us.
//! - 2026-12-13, main after the merges, machine otherwise idle (`--measurement-time 2`):
//!   smallest/6 1.959 us, /24 15.62 us, /100 50.19 us; nearest/6 4.588 us, /24 17.22 us,
//!   /100 70.56 us; correct_all/2 5.140 us.
//! - 2026-12-13, session 2 (candidates carry only their turns, trace and C in closed form; fast
//!   branch-free atan2; nearest turn without clamps; local rotations a block at a time in the
//!   dispatched clone; Nearest skips candidates ruled out by the L1 bound), previous main and this
//!   one alternately, `--measurement-time 4`: smallest/6 1.859 -> 1.534 us, /24 7.277 -> 5.735 us,
//!   /100 32.15 -> 24.62 us; nearest/6 2.552 -> 1.901 us, /24 10.76 -> 7.626 us, /100 44.71 ->
//!   31.70 us; correct_all/2 3.560 -> 2.710 us. Callgrind, 6 links: smallest 17558 -> 10739,
//!   nearest 21754 -> 14152 instructions per call.
//! - 2026-12-13, session 3 (the whole chain in the dispatched clone; correction angles and
//!   decompositions deferred to one vectorised `atan2` pass per block of 8 links, bit for bit the
//!   scalar `atan2`; `Nearest` decided by an upper bound on the distance when it can be proven;
//!   one reciprocal per turn; explicit 3x3 products; cached link lengths). `018d9fb` and this one
//!   alternately, `--measurement-time 3` on a shared host (medians moved 10-30 % between runs):
//!   smallest/6 1.704 -> 1.217 us (into a reused Step 1.185 us), /24 7.720 -> 4.606 us, /100
//!   27.46 -> 19.83 us; nearest/6 2.271 -> 2.169 us, /24 8.612 -> 8.678 us, /100 44.18 -> 36.02
//!   us; correct_all/2 3.461 -> 3.151 us. Callgrind, 6 links: smallest 10739 -> 8400, nearest
//!   (random start and goal, the bound rarely decides) 14400 -> 14800, nearest with a 0.01 rad
//!   step 12500 -> 10600 instructions per call. The minimum over 300 batches of a plain loop,
//!   old and new interleaved: smallest/6 1.27-1.58 -> 1.06-1.30 us, nearest/6 (random) 1.61-1.79
//!   -> 1.93-2.11 us: fewer instructions but a lower IPC on that path (not understood; no
//!   hardware counters in this VM).
//! - 2026-12-13, session 4 (one compiled chain per policy; the geometric step on activation
//!   matrices, `C A` for either action, no transposes; both roots' four turns in one vectorised
//!   pass; a straight link's projection as one column; inputs checked for finiteness inside the
//!   clone; 3x3 products fused in the FMA clone, `correct_all` in the same clone so that
//!   `correct` stays one of its branches bit for bit). Callgrind instructions per call, six
//!   links, `a8a4841` -> this: smallest 8420 -> 6977 (into a reused Step 7726 -> 6271; /24
//!   28.8 k -> 23.0 k, /100 118.8 k -> 94.4 k), nearest with random start and goal 14276 ->
//!   12721, nearest with a 0.01 rad step into a reused Step 9896 -> 8420. Wall clock: the host
//!   ran about 1.5-2x slower than in session 3 all session (criterion smallest/6 for the
//!   unchanged `a8a4841` at 1.58-1.91 us, 1.22 us then), so medians are not comparable with
//!   the lines above; at the one quiet moment, the best of 300 batches interleaved: into a
//!   reused Step 1.29 -> 1.18 us (-9 %); under load the two were within noise of each other.
//!   Instructions fell by a fifth, time by a tenth at best: the step is not bound by its
//!   instruction count (without hardware counters the limit could not be identified).
//! - 2026-12-14, session 5 (the work after the chain made lane-wise: the block's Euler
//!   unwrapping in lanes of links, `near_from_xyz`; the projection lengths and rescale factors
//!   of a block in lanes before its chain; the four-lane `atan2` with masks instead of blends;
//!   scalar `near_from` through the branch-free lane form; the dispatch decided once). Found by
//!   ablation (timing the step with one piece removed, in one process): the pass after the
//!   chain (`atan2` of 30 values, the unwrapping, the stores) was 40 % of a six-link step, its
//!   scalar unwrapping alone a fifth. Instructions went *up* a little (callgrind, six links,
//!   `459eae0` -> this: smallest 6942 -> 7020, into a reused Step 6236 -> 6316, nearest random
//!   12739 -> 13419, nearest 0.01 rad into 8437 -> 8668) while time fell. Best of 300 batches,
//!   old and new interleaved six times on a quiet moment (`end_effector`/6 at 63-65 ns):
//!   smallest/6 1105 -> 884 ns (-20 %), nearest (random) 1772 -> 1677 ns, nearest with a 0.01
//!   rad step 1373 -> 1151 ns (-16 %). The host alternated between that speed and a phase
//!   1.6-1.8x slower all session. Criterion (`--measurement-time 2`) in a quiet stretch
//!   (`end_effector`/6 at 62-68 ns before and after each run), five consecutive runs:
//!   smallest/6 medians 968, 972, 986, 980, 982 ns; smallest_into/6 911, 866, 887, 925, 867
//!   ns. In slow stretches smallest/6 1.3-1.47 us, /24 4.94 us, /100 19.2 us (linear in n).
//! - 2026-12-14, session 9 (a turn's normalisation from squared lengths, off the chain of
//!   links; the nearest-turn unwrapping no longer out of line; the Nearest bound's quotients
//!   in one pass): a plain loop, the best of 300 batches, `c4b2616` and this one interleaved
//!   (not criterion): smallest/6 1061-1134 -> 966-1024 ns, nearest/6 2050-2063 -> 1919-1926 ns,
//!   nearest/6 for a small change 1398-1417 -> 1288-1346 ns. Criterion in a changing phase:
//!   smallest/6 1.161 us (into a Step 1.022 us), nearest/6 2.168 us (1.973 us), /24 3.10 us
//!   (into), 7.66 us, /100 15.3 us (into), 31.4 us; correct_all/2 4.47 us.
//! - 2026-12-14, session 11 (`Nearest`'s bound out of the chain of links, into a lane-wise
//!   pass per block, with a fallback that computes a link's candidates again and reruns the
//!   chain after it when another candidate is nearer): callgrind, six links, `9813aa8` -> this:
//!   nearest random 11.8 k -> 14.2 k instructions (the fallback, frequent for such steps),
//!   nearest 0.01 rad 7.9 k -> 7.5 k, smallest 5.9 k -> 6.1 k (the larger scratch a
//!   one-off call initialises). The best of 100 batches, interleaved: nearest random
//!   1386-1530 -> 1528-1543 ns, nearest 0.01 rad 868-924 -> 831-877 ns, smallest 703-812 ->
//!   703-752 ns.
//! - 2026-12-14, session 13 (no change to the code), criterion between quiet probes (50-58
//!   ns): smallest/6 690 ns (into a `Step` 680 ns), nearest/6 1.62 us (1.50 us); /24 2.44
//!   (2.41) us, 6.31 (6.28) us; /100 9.87 (9.86) us, 26.2 (27.0) us.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use trunk_kinematics::{Policy, Step};
use trunk_kinematics_benches::{SIZES, angles, projections, robot};

fn bench_correct(c: &mut Criterion) {
    let mut group = c.benchmark_group("correct");
    for n in SIZES {
        let robot = robot(n);
        let start = angles(n, 1);
        let goal = angles(n, 2);
        let target = projections(&robot, &goal);
        for (name, policy) in [("smallest", Policy::Smallest), ("nearest", Policy::Nearest)] {
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| {
                    robot
                        .correct(black_box(&start), black_box(&target), policy)
                        .unwrap()
                })
            });
            // Into a reused `Step` (what trajectories do): no allocation.
            let mut step = Step::with_links(n);
            group.bench_with_input(BenchmarkId::new(format!("{name}_into"), n), &n, |b, _| {
                b.iter(|| {
                    robot
                        .correct_into(black_box(&start), black_box(&target), policy, &mut step)
                        .unwrap()
                })
            });
        }
    }
    let robot = robot(2);
    let (start, goal) = (angles(2, 1), angles(2, 2));
    let target = projections(&robot, &goal);
    group.bench_function("correct_all/2", |b| {
        b.iter(|| {
            robot
                .correct_all(black_box(&start), black_box(&target))
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench_correct);
criterion_main!(benches);

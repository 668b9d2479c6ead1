//! Forward kinematics: full pose into a reusable workspace, and the end effector only.
//!
//! History (median, 2-core dev machine, `cargo bench -p trunk-kinematics-benches --bench fk`):
//! - (first run; figures below filled in by the run that added this bench)
//! - 2026-12-13, branch `perf` (vectorised sin_cos, two links per batch)
//!   (2-core machine shared with another developer's builds: `before` ran at load average
//!   ~2.5, `after` at ~5, so the time medians are not comparable one to one; the callgrind
//!   instruction counts per call, a plain loop over the same inputs, are exact):
//!   fk_into/6 837.7 ns -> 572.5 ns (4045 -> 2748 instructions), /24 2.51 -> 2.24 us,
//!   /100 10.53 -> 9.36 us; end_effector/6 529.3 -> 532.5 ns (3695 -> 2486 instructions;
//!   min of 5 interleaved runs at equal load 523 -> 343 ns), /24 2.25 -> 2.28 us,
//!   /100 9.11 -> 8.38 us.
//! - 2026-12-13, main after the merges, machine otherwise idle (`--measurement-time 2`):
//!   fk_into/6 417.8 ns, /24 1.553 us, /100 7.241 us; end_effector/6 474.3 ns, /24 1.857 us,
//!   /100 6.157 us.
//! - 2026-12-13, session 2 (AVX2 + FMA clone chosen at run time: four-lane sin/cos in intrinsics,
//!   frame columns as AVX lanes, vectorised finiteness check), the previous main (`ef64480`) and
//!   this one run alternately, `--measurement-time 4`: fk_into/6 356.6 -> 127.7 ns, /24 1.430 ->
//!   0.483 us, /100 5.878 -> 2.036 us; end_effector/6 315.7 -> 100.7 ns, /24 1.294 -> 0.372 us,
//!   /100 5.144 -> 1.376 us. Callgrind, end_effector/6: 2486 -> 1171 instructions per call.
//! - 2026-12-13, branch `fk-speed` (the frame turned by three elementary rotations of column
//!   pairs instead of a product with the built matrix, straight lines projected with one mul,
//!   the finiteness check inside the clone). Callgrind instructions per call (exact; plain loop
//!   over the same inputs, `fe1ecce` -> this): end_effector/6 1146 -> 892, /24 3780 -> 2589,
//!   /100 15060 -> 9922; fk_into/6 1534 -> 1416, /24 5209 -> 4541, /100 20889 -> 17919.
//!   Times at load average ~3 (two other developers' builds on the 2 cores): criterion medians
//!   swung 10-100 % between alternate runs and are not worth quoting; the minimum over 300
//!   batches of a plain loop, two interleaved runs each, old -> new: end_effector/6 90.8 ->
//!   75.9-78.7 ns, /24 331 -> 266 ns, /100 1.31-1.36 -> 1.16-1.19 us; fk_into/6 116.4 ->
//!   102.5-106.9 ns, /24 414 -> 356-366 ns, /100 1.67-1.69 -> 1.52-1.54 us.
//!   Criterion, the session's start (`018d9fb`) and its end alternately, `--measurement-time 3`:
//!   fk_into/6 116.8 (one run 158) -> 99.8 ns, /24 0.471 -> 0.347 us, /100 1.658 -> 1.536 us;
//!   end_effector/6 93.1 -> 74.6 ns, /24 0.329 -> 0.268 us, /100 1.292 -> 1.134 us.
//! - 2026-12-13, branch `fk-speed` (session 4: one range check of all angles instead of the
//!   finiteness check plus `sin_cos_into`'s own, three lanes of sines in lockstep per group of
//!   four links, the block's sines before its chain). Callgrind instructions per call (plain
//!   loop, `a8a4841` -> this): end_effector/6 894 -> 781, /24 2607 -> 2438, /100 10011 ->
//!   9624; fk_into/6 1414 -> 1337, /24 4540 -> 4487, /100 17923 -> 17999. Walking each
//!   group right after its sines reached end_effector/6 653 and fk_into/6 1200 instructions
//!   but cost time (fk_into/6 ~111 -> ~131 ns): fewer instructions, a longer exposed chain.
//!   Load average ~3 (two other agents' builds on the 2 cores): criterion medians ran at 2-3x
//!   the figures above and swung +-50 % between alternate runs (fk_into/6 291-349 -> 286-372
//!   ns, end_effector/6 199-235 -> 131-238 ns), not worth a ratio. Minimum over 500 batches
//!   of a plain loop, two interleaved runs, old -> new: end_effector/6 84.9-88.7 -> 79.2-83.4
//!   ns, /24 296-299 -> 267-285 ns, /100 1.23-1.39 -> 1.08-1.20 us; fk_into/6 116.6-119.9 ->
//!   105.0-110.0 ns, /24 398-405 -> 416-475 ns, /100 1.67-2.09 -> 1.50-1.95 us.
//! - 2026-12-14, session 6 (`dispatch` inlined with the baseline clone a function of its own;
//!   robots whose links are all straight without end faces walk without looking at each link's
//!   kind; a batch of walks in one dispatch). Callgrind instructions per call (`f71c23e` ->
//!   `089383e`): fk_into/6 1356 -> 1229, end_effector/6 794 -> 738, a `fk_batch`
//!   configuration -94. Best of 300 batches, `4d88d25` and `089383e` (the straight walk)
//!   interleaved in quiet phases: fk_into/6 96-103 -> 92-96 ns, positions_into/6 70-71 -> 63-67 ns, end_effector/6 unchanged (66-69
//!   ns). Criterion at the end, in a quiet phase: fk_into/6 99.2 ns, /24 318 ns, /100 1.33 us;
//!   end_effector/6 67.9 ns, /24 259 ns, /100 1.00 us.
//! - 2026-12-14, session 8 (a `Pose` written in four-lane stores through flat views of its
//!   vectors, the fourth lane overwritten by the next value; the local rotation's columns
//!   written out in lanes instead of nine scalar products; blocks of eight links instead of
//!   sixteen). Callgrind (`2a195e0` -> `06a4a51` -> this): fk_into/6 1229 -> 1095 -> 1065
//!   instructions; end_effector/6 738 unchanged. Best of 300 batches in quiet phases, old and
//!   new interleaved: fk_into/6 88-94 -> 81-84 ns (another phase: 97-101 -> 89-90 ns), /24
//!   310-313 -> 288 ns, /100 1.29-1.32 -> 1.19-1.21 us; end_effector and positions_into
//!   unchanged. Criterion in a quiet phase (probe 71.5 ns before, 68.0 after): fk_into/6
//!   89.3 ns, end_effector/6 67.4 ns. Tried and dropped: the block's sines and cosines built
//!   as whole values instead of into zeroed arrays (end_effector/6 738 -> 676 instructions,
//!   but 5 ns slower: the values then went through shuffles instead of memory); the pose's
//!   vectors sliced inside the clone instead of before it (more instructions).
//! - 2026-12-14, session 13 (no change to the code: the host's quiet phases are quieter, the
//!   probe at 50-58 ns instead of session 8's 62-73). Criterion, each run between quiet
//!   probes: fk_into/6 72.9, 76.0-77.5 (five runs), 80.4 and once 88.6 ns; the table's run:
//!   fk_into/6 76.0 ns, /24 259 ns, /100 1.05 us; end_effector/6 58.2 ns, /24 211 ns, /100
//!   806 ns. Callgrind: fk_into/6 1060 instructions. An experiment with the pose's stores
//!   unchecked (one `unsafe` block instead of four bounds tests a link): 1060 -> 1020
//!   instructions and no faster (best of 300 batches, interleaved), so dropped.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use trunk_kinematics::Pose;
use trunk_kinematics_benches::{SIZES, angles, robot};

fn bench_fk(c: &mut Criterion) {
    let mut group = c.benchmark_group("fk");
    for n in SIZES {
        let robot = robot(n);
        let a = angles(n, 1);
        let mut pose = Pose::with_links(n);
        group.bench_with_input(BenchmarkId::new("fk_into", n), &n, |b, _| {
            b.iter(|| robot.fk_into(black_box(&a), &mut pose).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("end_effector", n), &n, |b, _| {
            b.iter(|| robot.end_effector(black_box(&a)).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench_fk);
criterion_main!(benches);

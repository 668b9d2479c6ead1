//! Forward kinematics: the full `Pose` into a reused one (`fk_into`) and the end effector only
//! (`end_effector`).
//!
//! Robot: the benchmark robot of `lib.rs` (n straight unit links, link 1 inverse), n = 6, 24,
//! 100. Input: random angles (seed 1).
//!
//! Run: `cargo bench -p trunk-kinematics-benches --bench fk`

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use trunk_kinematics::fk::Pose;
use trunk_kinematics_benches::{SIZES, angles, robot};

fn bench_fk(c: &mut Criterion) {
    let mut group = c.benchmark_group("fk");
    for n in SIZES {
        let robot = robot(n);
        let a = angles(n, 1);
        let mut pose = Pose::with_links(n);
        group.bench_with_input(BenchmarkId::new("fk_into", n), &n, |b, _| {
            b.iter(|| trunk_kinematics::fk::fk_into(&robot, black_box(&a), &mut pose).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("end_effector", n), &n, |b, _| {
            b.iter(|| robot.end_effector(black_box(&a)).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench_fk);
criterion_main!(benches);

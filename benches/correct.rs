//! One geometric IK step (`Robot::correct`), every policy, and `correct_all` for two links.
//!
//! History (median, 2-core dev machine, `cargo bench -p trunk-kinematics-benches --bench correct`):
//! - (first run; figures below filled in by the run that added this bench)

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use trunk_kinematics::Policy;
use trunk_kinematics_benches::{SIZES, angles, robot};

fn bench_correct(c: &mut Criterion) {
    let mut group = c.benchmark_group("correct");
    for n in SIZES {
        let robot = robot(n);
        let start = angles(n, 1);
        let goal = angles(n, 2);
        let target: Vec<[f64; 3]> = robot
            .fk(&goal)
            .unwrap()
            .projections
            .iter()
            .map(|p| [p.x, p.y, p.z])
            .collect();
        for (name, policy) in [("smallest", Policy::Smallest), ("nearest", Policy::Nearest)] {
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| {
                    robot
                        .correct(black_box(&start), black_box(&target), policy)
                        .unwrap()
                })
            });
        }
    }
    let robot = robot(2);
    let (start, goal) = (angles(2, 1), angles(2, 2));
    let target: Vec<[f64; 3]> = robot
        .fk(&goal)
        .unwrap()
        .projections
        .iter()
        .map(|p| [p.x, p.y, p.z])
        .collect();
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

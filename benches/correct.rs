//! The paper's geometric IK step, `Robot::correct`, with the `smallest` and `nearest` policies,
//! into a new `Step` and into a reused one (`correct_into`), and `correct_all` (every branch
//! combination) for two links.
//!
//! Robot: the benchmark robot of `lib.rs` (n straight unit links, link 1 inverse), n = 6, 24,
//! 100. Input: random start angles (seed 1) and the projections of other random angles
//! (seed 2) as the target.
//!
//! Run: `cargo bench -p trunk-kinematics-benches --bench correct`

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
            // Into a reused `Step`, as a solver's workspace holds it: no allocation.
            let mut step = Step::with_links(n);
            group.bench_with_input(BenchmarkId::new(format!("{name}_into"), n), &n, |b, _| {
                b.iter(|| {
                    trunk_kinematics::geometric::correct_into(
                        &robot,
                        black_box(&start),
                        black_box(&target),
                        policy,
                        &mut step,
                    )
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
            trunk_kinematics::geometric::correct_all(&robot, black_box(&start), black_box(&target))
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench_correct);
criterion_main!(benches);

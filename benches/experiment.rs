//! Geometric IK against the Jacobian baselines (resolved motion, damped least squares): the
//! table of `docs/experiment.md`. Each method solves the same 1,000 reachable goals per n from
//! a random start and from the straight (singular, all-zero) start; prints a Markdown table.
//!
//! Robot: the benchmark robot of `lib.rs` (n straight unit links, link 1 inverse), n = 6, 24,
//! 100. Goals: FK of random angles, seed `2024 + n`.
//!
//! Success means status `converged` *and* an independent FK check of the returned angles within
//! the tolerance (`1e-9 * total_length`). Errors are relative to the total length. Times are
//! wall-clock per `Robot::solve` call (one thread, `Instant` around each call).
//!
//! Run: `cargo run --release -p trunk-kinematics-benches --bin experiment`

use std::time::Instant;

use trunk_kinematics::{Method, SolveOptions, Status};
use trunk_kinematics_benches::{problems, robot};

const GOALS: usize = 1000;
const SEED: u64 = 2024;

fn quantile(sorted: &[f64], q: f64) -> f64 {
    let k = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[k]
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// Seconds to a short human string in microseconds.
fn us(s: f64) -> String {
    let v = s * 1e6;
    if v < 10.0 {
        format!("{v:.2} us")
    } else if v < 1000.0 {
        format!("{v:.1} us")
    } else {
        format!("{:.2} ms", v / 1000.0)
    }
}

fn main() {
    println!(
        "| n | start | method | success | median error | p95 error | median time | p95 time | median iterations |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for n in [6, 24, 100] {
        let robot = robot(n);
        let total = robot.total_length();
        let set = problems(&robot, GOALS, SEED + n as u64);
        for straight in [false, true] {
            for method in [
                Method::Geometric,
                Method::ResolvedMotion,
                Method::DampedLeastSquares,
            ] {
                let options = SolveOptions {
                    method,
                    ..SolveOptions::default()
                };
                let zero = vec![[0.0; 3]; n];
                // One untimed pass first (caches, branch predictors, the CPU's clock), as
                // criterion warms up: the timed pass then measures the steady state.
                for p in &set {
                    let start = if straight { &zero } else { &p.start };
                    std::hint::black_box(robot.solve(&p.goal, start, &options).expect("valid"));
                }
                let mut ok = 0;
                let mut errors = Vec::with_capacity(GOALS);
                let mut times = Vec::with_capacity(GOALS);
                let mut iterations = Vec::with_capacity(GOALS);
                for p in &set {
                    let start = if straight { &zero } else { &p.start };
                    let t0 = Instant::now();
                    let sol = robot.solve(&p.goal, start, &options).expect("valid input");
                    times.push(t0.elapsed().as_secs_f64());
                    let end = robot.end_effector(&sol.angles).expect("valid angles");
                    let err = (end - p.goal).norm();
                    if sol.status == Status::Converged && err <= 1e-9 * total {
                        ok += 1;
                    }
                    errors.push(err / total);
                    iterations.push(sol.iterations as f64);
                }
                let (errors, times, iterations) =
                    (sorted(errors), sorted(times), sorted(iterations));
                println!(
                    "| {n} | {} | {} | {:.1}% | {:.1e} | {:.1e} | {} | {} | {} |",
                    if straight { "straight" } else { "random" },
                    method.as_str(),
                    100.0 * ok as f64 / GOALS as f64,
                    quantile(&errors, 0.5),
                    quantile(&errors, 0.95),
                    us(quantile(&times, 0.5)),
                    us(quantile(&times, 0.95)),
                    quantile(&iterations, 0.5),
                );
            }
        }
    }
}

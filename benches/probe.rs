//! The host probe: how fast this machine runs right now, to tell a shared host's quiet phases
//! from its slow ones before and after a benchmark (the figures in the README were measured
//! between quiet probes; see `benches/quiet.sh`).
//!
//! Prints the six-link `end_effector` in ns per call: the best of `ROUNDS` (default 200)
//! batches of 10,000 calls, about 0.1 s. On the project's 2-core machine it reads 50-58 ns in
//! a quiet phase and 75-100 ns in a slow one.
//!
//! Run: `cargo run --release -q -p trunk-kinematics-benches --bin probe [ROUNDS]`

use std::hint::black_box;
use std::time::Instant;

use trunk_kinematics_benches::{angles, robot};

fn main() {
    let rounds = match std::env::args().nth(1).map(|a| a.parse::<usize>()) {
        None => 200,
        Some(Ok(r)) if r > 0 => r,
        Some(_) => {
            eprintln!("usage: probe [ROUNDS > 0]");
            std::process::exit(2);
        }
    };
    let robot = robot(6);
    let a = angles(6, 1);
    let calls = 10_000;
    let mut best = f64::INFINITY;
    for _ in 0..rounds {
        let t0 = Instant::now();
        for _ in 0..calls {
            black_box(robot.end_effector(black_box(&a)).expect("finite angles"));
        }
        best = best.min(t0.elapsed().as_secs_f64());
    }
    println!("{:.2}", best / calls as f64 * 1e9);
}

//! Checks how fast the machine runs right now, before and after a measurement: prints the
//! six-link `end_effector` (the benchmark robot of `lib.rs`, random angles, seed 1) in ns per
//! call, the best of `ROUNDS` (default 200) batches of 10,000 calls, about 0.1 s. The reading
//! rises when other work competes for the cores or the clock drops; `benches/when_unloaded.sh` uses it
//! to run a benchmark only while the reading is low (the machine unloaded).
//!
//! Run: `cargo run --release -q -p trunk-kinematics-benches --bin reference_timing [ROUNDS]`

use std::hint::black_box;
use std::time::Instant;

use trunk_kinematics_benches::{angles, robot};

fn main() {
    let rounds = match std::env::args().nth(1).map(|a| a.parse::<usize>()) {
        None => 200,
        Some(Ok(r)) if r > 0 => r,
        Some(_) => {
            eprintln!("usage: reference_timing [ROUNDS > 0]");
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

//! Shared inputs of the criterion benchmarks of trunk-kinematics (the bench targets are
//! `fk.rs`, `correct.rs`, ...; run them with `cargo bench -p trunk-kinematics-benches`).

use trunk_kinematics::{Action, Link, Robot};

/// A robot of `n` links of length 1, alternating direct and inverse actions.
pub fn robot(n: usize) -> Robot {
    Robot::new(
        (0..n)
            .map(|i| {
                let action = if i % 2 == 0 {
                    Action::Direct
                } else {
                    Action::Inverse
                };
                Link::straight(1.0).with_action(action)
            })
            .collect(),
    )
    .expect("valid robot")
}

/// Deterministic pseudo-random angles in [-1.5, 1.5) (a tiny LCG, so that benches need no RNG crate).
pub fn angles(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 3.0 - 1.5
    };
    (0..n).map(|_| [next(), next(), next()]).collect()
}

/// The link counts every bench measures.
pub const SIZES: [usize; 3] = [6, 24, 100];

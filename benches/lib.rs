//! What the benchmarks of trunk-kinematics share: a seeded generator, the benchmark robot and
//! its problems, so that every figure is reproducible. The criterion benches are this crate's
//! bench targets (`fk`, `correct`, `solve`, `trajectory`); the `experiment` binary compares the
//! IK methods and the `reference_timing` binary times a reference call, to
//! check the machine's load before and after a measurement.
//!
//! Run: `cargo bench -p trunk-kinematics-benches` (all benches)

use trunk_kinematics::{Action, Robot, Vec3};

/// The crate's seeded generator (SplitMix64), so that every problem is reproducible.
pub use trunk_kinematics::data::SplitMix64 as Rng;

/// The benchmark robot: `n` straight links of length 1, link 1 with an inverse action (as in
/// the paper's Fig. 6), the others direct.
pub fn robot(n: usize) -> Robot {
    let mut actions = vec![Action::Direct; n];
    actions[0] = Action::Inverse;
    let links = actions
        .into_iter()
        .map(|a| trunk_kinematics::Link::straight(1.0).with_action(a))
        .collect();
    Robot::new(links).expect("valid robot")
}

/// One benchmark problem: a reachable goal (FK of random angles) and a random start.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The goal for `p_n`.
    pub goal: Vec3,
    /// A random start configuration.
    pub start: Vec<[f64; 3]>,
}

/// `count` problems for `robot`, from `seed`.
pub fn problems(robot: &Robot, count: usize, seed: u64) -> Vec<Problem> {
    let mut rng = Rng::new(seed);
    (0..count)
        .map(|_| {
            let goal = robot
                .end_effector(&rng.angles(robot.len()))
                .expect("valid angles");
            Problem {
                goal,
                start: rng.angles(robot.len()),
            }
        })
        .collect()
}

/// `n` rows of random activation angles from `seed` (shorthand for the FK and step benches).
pub fn angles(n: usize, seed: u64) -> Vec<[f64; 3]> {
    Rng::new(seed).angles(n)
}

/// The global projections of `robot` at `angles`, as the rows `Robot::correct` takes.
pub fn projections(robot: &Robot, angles: &[[f64; 3]]) -> Vec<[f64; 3]> {
    robot.fk(angles).expect("valid angles").projection_rows()
}

/// The link counts every bench measures.
pub const SIZES: [usize; 3] = [6, 24, 100];

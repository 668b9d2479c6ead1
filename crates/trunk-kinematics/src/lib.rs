//! Kinematics of trunk-like (hyper-redundant, snake-like) robots whose links are joined by
//! spherical piezo actuators: forward kinematics of an n-link chain (roll-pitch-yaw activation
//! angles, direct- or inverse-action actuators, straight or curved links), the geometric
//! inverse-kinematics step of *"Kinematics of trunk-like robots with piezo actuators"* with
//! every branch enumerable, end-effector solvers whose status is measured by forward
//! kinematics, warm-started trajectories and parallel batches.
//!
//! # Example
//!
//! ```
//! use trunk_kinematics::{SolveOptions, Solver, Status, Vec3, data};
//!
//! // The paper's six-link robot of Table 1: six straight unit links, direct action.
//! let robot = data::paper_six_link(1.0)?;
//! let start = [[0.0; 3]; 6];
//! let options = SolveOptions::default();
//!
//! // One end-effector goal: the backbone of least bending, then the paper's step per link.
//! let goal = Vec3::new(1.5, -2.0, 3.0);
//! let sol = robot.solve(&goal, &start, &options)?;
//! assert_eq!(sol.status, Status::Converged);
//! assert!((robot.end_effector(&sol.angles)? - goal).norm() <= 1e-9 * robot.total_length());
//!
//! // Beyond reach is a status, not an error.
//! let far = robot.solve(&Vec3::new(0.0, 0.0, 10.0), &start, &options)?;
//! assert_eq!(far.status, Status::Unreachable);
//!
//! // Repeated solves on reused buffers: a `Solver` allocates nothing once sized.
//! let mut solver = Solver::new(&robot);
//! let again = solver.solve(&goal, &start, &options)?;
//! assert_eq!(again.angles, sol.angles);
//!
//! // A warm-started trajectory along the helix of the tests and benchmarks.
//! let goals = data::helix(robot.total_length(), 200)?;
//! let traj = trunk_kinematics::run::Runner::new(&robot, &options).trajectory(&goals, None, &start)?;
//! assert_eq!(traj.angles.len(), 200 * robot.len());
//! assert!(traj.all_converged());
//! # Ok::<(), trunk_kinematics::Error>(())
//! ```
//!
//! [`Vec3`] and [`Mat3`] are `nalgebra` types (`Vector3<f64>`, `Matrix3<f64>`), and the crate
//! re-exports [`nalgebra`] itself, so that code using this crate needs no `nalgebra` line of
//! its own in `Cargo.toml` (and cannot end up with a second, mismatched version of it):
//!
//! ```
//! use trunk_kinematics::nalgebra::{Rotation3, Vector3};
//! use trunk_kinematics::{Mat3, Vec3, data};
//!
//! let robot = data::paper_six_link(1.0)?;
//! let tip: Vec3 = robot.fk(&data::table1_angles())?.end(); // the tightened position
//! let turn: Mat3 = *Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5).matrix();
//! assert!(((turn * tip).norm() - tip.norm()).abs() < 1e-12);
//! # Ok::<(), trunk_kinematics::Error>(())
//! ```
//!
//! # Feature flags
//!
//! - `rayon` (on by default): the parallel batch APIs (`par_fk_batch`, [`Runner::batch`](crate::run::Runner::batch),
//!   [`Runner::trajectories`](crate::run::Runner::trajectories), ...) on rayon's thread pool; results are the same bits
//!   whatever the number of threads. Without it they run on the calling thread.
//! - `serde` (on by default): robot description files in TOML and JSON ([`load`](crate::io::format::load),
//!   [`save`](crate::io::format::save) and friends; the schema is
//!   <https://github.com/trunk-kinematics/trunk-kinematics/blob/main/docs/robot-format.md>).
//!
//! The conventions (frames, activation orders, actions) are fixed in
//! <https://github.com/trunk-kinematics/trunk-kinematics/blob/main/docs/kinematics.md>.
//!
#![warn(missing_docs)]
//!
//! # Crate layout
//! One concept per module:
//! - [`model`]: elementary rotations, activation orders, Euler decomposition, a link (its
//!   actuator's action, its limits) and the validated chain ([`Robot`]);
//! - [`fk`]: forward kinematics;
//! - [`geometric`]: the paper's geometric IK step (correction angles and axis sequence per
//!   link, every branch);
//! - [`ik`]: [`Robot::solve`] and its measured status, the default
//!   method's backbone of least bending ([`bending`](ik::step_one)) and placement with a chosen
//!   roll ([`roll`](ik::step_two)), FABRIK ([`backbone`](ik::fabrik)), the Jacobian
//!   ([`jacobian`](ik::jacobian)) and the iterative baselines ([`baselines`](ik::baselines));
//! - [`run`]: warm-started trajectories, batches in parallel (feature `rayon`, on by
//!   default), their threads and output buffers;
//! - [`body`]: whole-body motion: the trunk fitted to a curve ([`fit_curve`](body::fit_curve))
//!   and fed through a port following the leader ([`follow_the_leader`](body::follow_the_leader));
//! - [`reach`]: the sampled workspace and the reachability of goal sets;
//! - [`margins`]: how far configurations are from the limits and from obstacles (bends,
//!   distances of the angles to their bounds, nearness to a limit, clearances), batched;
//! - [`io`]: robot files in TOML and JSON (feature `serde`, on by default), URDF and MJCF
//!   export;
//! - [`data`]: the paper's robot and the helix path of the examples and tests;
//! - the root: the crate's types ([`Robot`], [`SolveOptions`], [`Solution`], [`Trajectory`],
//!   ...) and [`Error`], the one error type; each item has one path.

/// The `nalgebra` crate this crate is built on (its [`Vec3`] and [`Mat3`] are `nalgebra`
/// types): `use trunk_kinematics::nalgebra;` gives the same version without a dependency of
/// your own.
pub use nalgebra;

/// The examples of the crate's README (`README.md`), compiled and run
/// by `cargo test --doc`.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExamples;

pub mod body;
pub mod data;
mod error;
pub mod fk;
pub mod geometric;
pub mod ik;
pub mod io;
pub mod margins;
mod math;
pub mod model;
pub mod reach;
pub mod run;
mod simd;

// The crate's vocabulary, each at the root only: the modules that define these are private,
// or keep them crate-private (`tools/public_paths.py` checks that no item has two paths).
pub use error::{Error, MAX_MAGNITUDE, MAX_TOTAL_LENGTH, MIN_LENGTH, MIN_RELATIVE_LENGTH, Result};
pub use geometric::correction::{Correction, Policy, Sequence, Step};
pub use ik::problem::{Method, Solution, SolveOptions, Sphere, Status};
pub use ik::solve::Solver;
pub use model::feed::Feed;
pub use model::link::{Action, Link, Vec3};
pub use model::robot::Robot;
pub use model::rotation::{ActivationOrder, Axis, Mat3};
pub use run::output::{
    BatchPart, COLUMN_COUNT, COLUMNS, Column, ColumnMut, Element, NO_SEQUENCE, STATUS_NAMES,
    Trajectory, TrajectoryBuffers, TrajectoryOut,
};

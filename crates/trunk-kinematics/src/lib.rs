#![doc = include_str!("../../../README.md")]
#![warn(missing_docs)]
//!
//! # Crate layout
//! One concept per module:
//! - [`model`]: [`rotation`](mod@model::rotation) (elementary rotations, activation orders, Euler
//!   decomposition), [`link`](model::link) (a link, its actuator's action, its limits),
//!   [`robot`](model::robot) (the validated chain);
//! - [`fk`]: forward kinematics;
//! - [`geometric`]: the paper's geometric IK step (correction angles and axis sequence per
//!   link, every branch);
//! - [`ik`]: [`Robot::solve`] and its measured status ([`solve`](ik::solve)), the default
//!   method's backbone of least bending ([`bending`](ik::bending)) and placement with a chosen
//!   roll ([`roll`](ik::roll)), FABRIK ([`backbone`](ik::backbone)), the Jacobian
//!   ([`jacobian`](ik::jacobian)) and the iterative baselines ([`baselines`](ik::baselines));
//! - [`run`]: warm-started trajectories, batches in parallel (feature `rayon`, on by
//!   default), their threads and output buffers;
//! - [`reach`]: the sampled workspace and the reachability of goal sets;
//! - [`io`]: robot files in TOML and JSON (feature `serde`, on by default) and URDF export;
//! - [`data`]: the paper's robot and the helix path of the examples and tests;
//! - [`error`]: the one error type.

pub mod data;
pub mod error;
pub mod fk;
pub mod geometric;
pub mod ik;
pub mod io;
mod math;
pub mod model;
pub mod reach;
pub mod run;
mod simd;

pub use error::{Error, MAX_MAGNITUDE, MIN_LENGTH, Result};
pub use fk::Pose;
pub use geometric::{Correction, Policy, Sequence, Step};
pub use ik::solve::{Method, Solution, SolveOptions, Solver, Sphere, Status};
pub use model::{Action, ActivationOrder, Axis, Link, Mat3, Robot, Vec3};
pub use reach::Workspace;
pub use run::{BatchPart, STATUS_NAMES, Trajectory, TrajectoryOut, status_code};

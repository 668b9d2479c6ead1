#![doc = include_str!("../../../README.md")]
#![warn(missing_docs)]
//!
//! # Crate layout
//! One concept per module: [`rotation`] (elementary rotations, activation sequences, Euler
//! decomposition), [`robot`] (links, actions, limits), [`fk`] (forward kinematics),
//! [`geometric`] (the paper's geometric IK step), [`bending`] (step I of the default method:
//! the backbone of least bending), [`roll`] (its step II: each link placed with its roll
//! chosen), [`backbone`] (step I by FABRIK: the paper's method, obstacles), [`jacobian`] (the analytic end-effector Jacobian), [`baselines`] (the
//! Jacobian methods the paper argues against), [`solve`] (the full IK entry point
//! [`Robot::solve`], its options and honest status), [`error`] (the one error type),
//! [`format`](mod@format) (robot description files in TOML and JSON, feature `serde`, on by default),
//! [`urdf`] (export to URDF), [`batch`] (many configurations at once, in parallel with the
//! `rayon` feature, on by default), [`trajectory`] (warm-started trajectories and parallel
//! batches of goals), [`workspace`] (sampled workspace and reachability of goal sets).

pub mod backbone;
pub mod baselines;
pub mod batch;
pub mod bending;
pub mod error;
pub mod fk;
#[cfg(feature = "serde")]
pub mod format;
pub mod geometric;
pub mod jacobian;
mod math;
pub mod robot;
pub mod roll;
pub mod rotation;
mod simd;
pub mod solve;
pub mod trajectory;
pub mod urdf;
pub mod workspace;

pub use error::{Error, MAX_MAGNITUDE, MIN_LENGTH, Result};
pub use fk::Pose;
pub use geometric::{Correction, Policy, Sequence, Step};
pub use robot::{Action, Link, Robot, Vec3};
pub use rotation::{ActivationOrder, Axis, Mat3};
pub use solve::{Method, Solution, SolveOptions, Sphere, Status};
pub use trajectory::{BatchPart, STATUS_NAMES, Trajectory, TrajectoryOut, helix, status_code};
pub use workspace::Workspace;

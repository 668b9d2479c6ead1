//! Inverse kinematics: the entry point [`Robot::solve`](crate::Robot::solve) ([`solve`]), its
//! options, problem and measured status ([`problem`]); the default method's step I, the backbone of least bending
//! ([`bending`]), and its step II, each link placed with its roll chosen ([`roll`]); for
//! robots with locked axes, braked joints or uneven ranges, steps I and II in one, Newton
//! steps in the free angles inside their ranges (`tracking.rs`); FABRIK, the paper's method's
//! step I and the solver for obstacles ([`backbone`]); the analytic Jacobian ([`jacobian`])
//! and the iterative methods the paper argues against ([`baselines`]).

pub mod backbone;
pub mod baselines;
pub mod bending;
pub mod jacobian;
pub mod problem;
pub mod roll;
pub mod solve;
pub(crate) mod tracking;

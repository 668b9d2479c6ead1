//! Inverse kinematics: the entry point [`Robot::solve`](crate::Robot::solve) and the reusable
//! [`Solver`](crate::Solver) ([`solve`]); the options, the problem and the measured status
//! ([`problem`], `measure.rs`); the methods, each a value behind one trait (`method.rs`):
//!
//! - the default method (`default_method.rs`): step I, the directions of the links, by the
//!   backbone of least bending ([`step_one`]); step II, each link turned onto its direction
//!   with its roll chosen, and the correction table ([`step_two`]); for robots with locked
//!   axes, braked joints or uneven ranges, steps I and II in one, Newton steps in the free
//!   angles inside their ranges (`tracking.rs`);
//! - the paper's method: FABRIK ([`fabrik`], also the default method's solver around
//!   obstacles), then the paper's step ([`crate::geometric`]);
//! - the iterative methods the paper argues against ([`baselines`]), on the analytic Jacobian
//!   ([`jacobian`]).

pub mod baselines;
pub(crate) mod default_method;
pub mod fabrik;
pub mod jacobian;
pub(crate) mod measure;
pub(crate) mod method;
pub(crate) mod paper_method;
pub mod problem;
pub mod solve;
pub mod step_one;
pub mod step_two;
pub(crate) mod tracking;

//! Inverse kinematics: the entry point [`Robot::solve`](crate::Robot::solve) and the reusable
//! [`Solver`](crate::Solver) (`solve.rs`); the options, the problem and the measured status
//! (`problem.rs`, `measure.rs`); the methods, each a value behind one trait (`method.rs`):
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
//!
//! # How the status is measured
//! [`Robot::solve`](crate::Robot::solve) decides the [`Status`](crate::Status) by *measuring*
//! forward kinematics of the returned angles against the goal, never by trusting the method's
//! own bookkeeping:
//!
//! * `error = |FK(angles).end - goal|`, plus `r_n |u_n - direction|` when a goal direction is
//!   given (`u_n` the unit direction of the last link's kinematic line, `r_n` its length, so
//!   that both terms are lengths and one tolerance applies);
//! * [`Status::Blocked`](crate::Status::Blocked) if any link segment `p_{i-1} p_i` enters an obstacle (segment–sphere
//!   distance below the radius), whatever the error;
//! * else, if `error <= tol`, [`Status::Converged`](crate::Status::Converged) when every angle and bend lies within the
//!   robot's limits, [`Status::OutsideLimits`](crate::Status::OutsideLimits) when one does not;
//! * else [`Status::Unreachable`](crate::Status::Unreachable) iff the goal is provably out of reach by more than `tol`:
//!   farther than the total length, or closer than the chain's inner radius
//!   `max(0, 2 r_max - sum r)` (with a direction, the same bounds for `goal - r_n direction`
//!   and the first `n - 1` links), or inside an obstacle by more than `tol`; bend limits and
//!   obstacles between base and goal are not part of this proof;
//! * else [`Status::MaxIter`](crate::Status::MaxIter).

pub mod baselines;
pub(crate) mod default_method;
pub mod fabrik;
pub mod jacobian;
pub(crate) mod measure;
pub(crate) mod method;
pub(crate) mod paper_method;
pub(crate) mod problem;
pub(crate) mod solve;

pub use problem::{DEFAULT_MAX_ITER, DEFAULT_RELATIVE_TOL};
pub use solve::{correction_table, within_limits};
pub mod step_one;
pub mod step_two;
pub(crate) mod tracking;

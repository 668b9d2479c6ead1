//! Whole-body motion: the trunk laid along a curve, and fed through a port with every link
//! following the tip.
//!
//! - [`curve`]: the polyline through a curve's samples, where a sphere about a point of it
//!   first leaves it;
//! - [`fit`]: [`fit_curve`], every link end placed on the curve in order along it, the links
//!   turned onto the chords by step II of the default method, the result measured;
//! - [`feed`]: the feed axis (a linear stage pushing the robot through a port at the origin
//!   along `z`) and [`follow_the_leader`], a fit for every feed depth, warm-started from the
//!   depth before.

pub mod curve;
pub mod feed;
pub mod fit;

pub use feed::{
    Follow, base_at, check_batch_depths, depth_range, end_effector_at, fk_batch_at,
    follow_the_leader, follow_the_leader_batch_into, follow_the_leader_into, pose_at, positions_at,
};
pub use fit::{Failure, Fit, FitScratch, Reason, fit_curve, fit_curve_into, fit_curves_into};

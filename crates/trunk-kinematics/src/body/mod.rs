//! Whole-body motion: the trunk laid along a curve, and fed through a port with every link
//! following the tip.
//!
//! [`curve`] holds the polyline through a curve's samples and where a sphere about a point of
//! it first leaves it.
//!
//! # The trunk on a curve
//!
//! From the base, each link end is the first point of the rest of the curve at the link's
//! chord length from the link's start ([`curve::sphere_exit`]): the chord, not the link's shape,
//! joins one joint centre to the next, so straight and curved links (and either action) are
//! placed alike. The links are then turned onto the chord directions by step II of the
//! default method (`Robot::place_links`, [`crate::ik::step_two`]), with each roll chosen as
//! that method chooses it: the least turn from the start's angles, within the angle limits
//! where some roll fits them.
//!
//! The result is measured, not assumed: the link ends by forward kinematics, their distances
//! to the places found on the curve, every angle and bend against the robot's limits. Its
//! [`Status`](crate::Status) is [`Converged`](crate::Status::Converged) only when every link end lies within `1e-9`
//! of the reach of its place and every limit holds; [`Unreachable`](crate::Status::Unreachable) when
//! the curve ends before a link end can be placed (the rest of the chain then points at the
//! curve's end, straight); [`OutsideLimits`](crate::Status::OutsideLimits) when the ends lie on the
//! curve but a joint cannot make the bend within its angle limits or bend cone. [`Failure`]
//! says which link, why, and by how much.
//!
//! # The feed axis
//!
//! A linear stage pushes the robot through a port at the origin along the `z` axis: at feed
//! position `depth` (from 0, the tip at the port, to the total length `L`, the base at the
//! port) the robot's base sits at `(0, 0, depth - L)` ([`base_at`]), its frame otherwise the
//! base frame's. Forward kinematics at a depth is the robot's, translated by the base
//! ([`positions_at`], [`pose_at`], [`fk_batch_at`]). A robot may declare its feed axis
//! ([`Robot::with_feed`](crate::Robot::with_feed), the `feed` key of robot files): its stage's travel
//! ([`depth_range`]) then bounds every depth; without one, depths lie in `[0, L]`.
//!
//! [`follow_the_leader`] moves the robot along a path that leaves the port: for each depth the
//! robot is fitted (as [`fit_curve`] fits) to the curve made of the `-z` axis from its base to
//! the port and then the path. Every link end past the port lies on the path, the tip leading;
//! the link ends still behind the port lie on the axis, the links there straight along it. Each
//! depth is warm-started from the depth before (from the start angles for the first), so that
//! the roll of every link is the least turn from where it was, and the angles move
//! continuously as the depth does. [`follow_the_leader_batch_into`] follows many paths at
//! once, in parallel on the crate's thread pool, each exactly as alone.

pub mod curve;
mod feed;
mod fit;

pub(crate) use feed::check_depth;
pub use feed::{
    Follow, base_at, check_batch_depths, depth_range, end_effector_at, fk_batch_at,
    follow_the_leader, follow_the_leader_batch_into, follow_the_leader_into, pose_at, positions_at,
};
pub use fit::{Failure, Fit, FitScratch, Reason, fit_curve, fit_curve_into, fit_curves_into};

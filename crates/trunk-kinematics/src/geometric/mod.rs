//! The paper's geometric inverse-kinematics step (section 4, eqs. 4-29, step II).
//!
//! From the current activation angles and the desired global projections `T_1^0 .. T_n^0`,
//! each link, base first, gets correction angles `(fx, fy)` about its parent's x and y axes and
//! an axis sequence S:
//!
//! * S = 1 ([`Sequence::XY`]): `C = Ry(fy) Rx(fx)` (paper eq. 4),
//! * S = 2 ([`Sequence::YX`]): `C = Rx(fx) Ry(fy)` (paper eq. 7).
//!
//! A direct action updates `R_i^{i-1} <- C R_i^{i-1}` so that `C T_F = T_D` (eqs. 28-29); an
//! inverse action updates `R_i^{i-1} <- R_i^{i-1} C^T` so that the link's kinematic line
//! points along `T_D` (eqs. 15-26). Both reduce to one problem, "turn vector `a` onto vector `b`
//! of the same length with `C_S`", solved (`solve_pair`) with two roots per sequence.
//!
//! # Which sequence, which root
//! Every candidate is available through [`correct_all`]. [`Robot::correct`] picks one
//! per link, base first, with a [`Policy`]. All policies follow the paper's rule for the
//! sequence: S = 1 whenever eq. 6 has a root, S = 2 only when it has none (eq. 9, where
//! the paper proves S = 2 always has one). The one exception is [`Policy::Limits`], which takes an
//! S = 2 root when no S = 1 root fits the joint limits.
//!
//! # How `correct` computes it
//! The chain (`Robot::chain`) runs in the clone that `simd::dispatch` picks for the CPU,
//! links in blocks of eight: one vectorised pass of the sines and cosines of the current angles
//! (`OldRotations`; a solver's step takes them from the FK walk that measured those angles,
//! through `Robot::correct_with`, and keeps the chain's scratch arrays in its workspace), then
//! per link the candidates (only `(sin, cos)` pairs, no angles), the
//! choice, the new local rotation and the child frame; the angles — every correction's `fx`,
//! `fy` and the decomposition of every new rotation into activation angles — are left to one
//! four-lane `atan2` pass per block (`Deferred`). Under [`Policy::Nearest`]
//! (`Robot::chain_nearest`) the links' chain takes the smallest rotation, and a pass over the
//! block afterwards, lane by lane, bounds the angle distance of each: the bound usually
//! proves it the nearest without decomposing any candidate; otherwise that link's candidates
//! are decomposed and compared (`Robot::nearest`), and if another is nearer the chain runs
//! again from the next link. Every shortcut gives the exhaustive result bit for bit (tests:
//! `correct` is one branch of [`correct_all`]; `chain_nearest_changes_nothing`).
//!
//! # Files
//! * this file: the entry points [`Robot::correct`], [`correct_into`];
//! * `correction.rs`: the public types ([`Sequence`], [`Correction`], [`Policy`], [`Step`]);
//! * `pair.rs`: the two roots of one sequence for one link (`solve_pair`), as `(sin, cos)`
//!   pairs, and a link's candidates (`Candidate`, `Candidates`: which are preferred);
//! * `candidates.rs`: the checks a candidate must pass (length, bend cone, angle limits);
//! * `block.rs`: a block of links in lanes: the old rotations' sines in one pass, the
//!   deferred `atan2` pass, the link's frames;
//! * `chain.rs`: the links base first in blocks, the policies' choice;
//! * `nearest.rs`: [`Policy::Nearest`]'s bound and comparison;
//! * `branches.rs`: every combination of candidates ([`correct_all`]), on an explicit
//!   stack.

mod block;
mod branches;
mod candidates;
mod chain;
pub(crate) mod correction;
mod nearest;
mod pair;

pub(crate) use block::ChainScratch;
pub use branches::{correct_all, correct_all_bounded, correct_all_with};
use chain::Chain;
pub(crate) use correction::NO_CORRECTION;
pub(crate) use correction::{Correction, Policy, Sequence, Step};
pub use correction::{DEFAULT_MAX_BRANCHES, LENGTH_TOLERANCE};
pub(crate) use pair::correction_onto;

/// [`Robot::correct`] into a reusable [`Step`] (its vectors are cleared and
/// refilled, so a step kept across calls allocates nothing). On error `step` holds no
/// meaningful result.
pub fn correct_into(
    robot: &Robot,
    angles: &[[f64; 3]],
    projections: &[[f64; 3]],
    policy: Policy,
    step: &mut Step,
) -> Result<()> {
    robot.correct_into(angles, projections, policy, step)
}

#[cfg(test)]
mod tests;

use crate::error::Result;
use crate::model::Robot;
use crate::simd;

impl Robot {
    /// One geometric IK step (paper step II): from the current activation `angles` to the
    /// desired global `projections` (`T_i^0`, one per link), picking one branch per link with
    /// `policy`.
    ///
    /// ```
    /// use trunk_kinematics::{Action, Link, Policy, Robot};
    /// // Paper Table 2, row 1: link 1 inverse, link 2 direct, from the zero configuration.
    /// let r1 = 300f64.sqrt();
    /// let r2 = 675f64.sqrt();
    /// let robot = Robot::new(vec![
    ///     Link::straight(r1).with_action(Action::Inverse),
    ///     Link::straight(r2),
    /// ]).unwrap();
    /// let step = robot
    ///     .correct(&[[0.0; 3]; 2], &[[10.0, 10.0, 10.0], [15.0, 15.0, 15.0]], Policy::Smallest)
    ///     .unwrap();
    /// assert!((step.corrections[0].fx - 0.785).abs() < 1e-3);
    /// assert!((step.corrections[0].fy + 0.616).abs() < 1e-3);
    /// let pose = robot.fk(&step.angles).unwrap();
    /// assert!((pose.end() - trunk_kinematics::Vec3::new(25.0, 25.0, 25.0)).norm() < 1e-12);
    /// ```
    pub fn correct(
        &self,
        angles: &[[f64; 3]],
        projections: &[[f64; 3]],
        policy: Policy,
    ) -> Result<Step> {
        let mut step = Step::with_links(self.len());
        self.correct_into(angles, projections, policy, &mut step)?;
        Ok(step)
    }

    /// The body of [`geometric::correct_into`](crate::geometric::correct_into).
    pub(crate) fn correct_into(
        &self,
        angles: &[[f64; 3]],
        projections: &[[f64; 3]],
        policy: Policy,
        step: &mut Step,
    ) -> Result<()> {
        self.correct_with(
            angles,
            projections,
            policy,
            step,
            &mut ChainScratch::new(),
            None,
        )
    }

    /// [`correct_into`](crate::geometric::correct_into) with the chain's `scratch` kept by the caller, and the sines
    /// and cosines of `angles` (three per link in whole blocks, [`crate::fk::sines_len`] long,
    /// x-y-z order only) if the caller has them: they must be what
    /// `simd::sin_cos_into` gives for `angles`, bit for bit (what
    /// [`Robot::walk_keeping_sines`] keeps), and then the result is `correct_into`'s bit for
    /// bit.
    pub(crate) fn correct_with(
        &self,
        angles: &[[f64; 3]],
        projections: &[[f64; 3]],
        policy: Policy,
        step: &mut Step,
        scratch: &mut ChainScratch,
        sines: Option<(&[f64], &[f64])>,
    ) -> Result<()> {
        if angles.len() != self.len() || projections.len() != self.len() {
            // The error (the finiteness of the inputs is checked in the chain).
            self.check_rows("angles", angles)?;
            self.check_rows("projections", projections)?;
        }
        debug_assert!(sines.is_none_or(|(s, c)| {
            let len = crate::fk::sines_len(self.len());
            self.order().is_xyz() && s.len() == len && c.len() == len
        }));
        simd::dispatch(Chain {
            robot: self,
            angles,
            projections,
            policy,
            bound: true,
            step,
            scratch,
            sines,
        })
    }
}

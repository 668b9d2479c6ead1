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
//! Every candidate is available through [`Robot::correct_all`]. [`Robot::correct`] picks one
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
//! `correct` is one branch of [`Robot::correct_all`]; `chain_nearest_changes_nothing`).
//!
//! # Files
//! * this file: the public types ([`Sequence`], [`Correction`], [`Policy`], [`Step`]) and the
//!   entry points [`Robot::correct`], [`Robot::correct_into`];
//! * `pair.rs`: the two roots of one sequence for one link (`solve_pair`), as `(sin, cos)`
//!   pairs;
//! * `candidates.rs`: a link's candidates, which of them are preferred, and the checks a
//!   candidate must pass (length, bend cone, angle limits);
//! * `chain.rs`: the links base first in blocks, the policies' choice, the deferred `atan2`
//!   pass;
//! * `nearest.rs`: [`Policy::Nearest`]'s bound and comparison;
//! * `branches.rs`: every combination of candidates ([`Robot::correct_all`]), on an explicit
//!   stack.

mod branches;
mod candidates;
mod chain;
mod nearest;
mod pair;

use chain::Chain;
pub(crate) use chain::ChainScratch;

#[cfg(test)]
mod tests;

use crate::error::{Error, Result};
use crate::model::Robot;
use crate::model::rotation::{Mat3, rot_x, rot_y};
use crate::simd;

/// Relative tolerance on `|T_i^0| = |T_i^pr|` (paper eq. 11); above it is an error.
pub const LENGTH_TOLERANCE: f64 = 1e-9;

/// Default bound on the number of branch combinations [`Robot::correct_all`] returns (4^6,
/// every combination of the paper's six-link robot).
pub const DEFAULT_MAX_BRANCHES: usize = 4096;

/// Axis sequence of a correction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Sequence {
    /// S = 1: x first, then y: `C = Ry(fy) Rx(fx)`.
    XY,
    /// S = 2: y first, then x: `C = Rx(fx) Ry(fy)`.
    YX,
}

impl Sequence {
    /// The paper's index S: 1 or 2.
    pub fn index(self) -> u8 {
        match self {
            Sequence::XY => 1,
            Sequence::YX => 2,
        }
    }

    /// The sequence of the paper's index S (1 or 2; `None` for any other number).
    ///
    /// ```
    /// use trunk_kinematics::Sequence;
    /// for s in [Sequence::XY, Sequence::YX] {
    ///     assert_eq!(Sequence::from_index(s.index()), Some(s));
    /// }
    /// assert_eq!(Sequence::from_index(0), None);
    /// ```
    pub fn from_index(index: u8) -> Option<Sequence> {
        match index {
            1 => Some(Sequence::XY),
            2 => Some(Sequence::YX),
            _ => None,
        }
    }
}

/// One link's correction: angles about the parent's x and y axes and their sequence, and the
/// roll about the link's own line applied after them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correction {
    /// Correction about x (radians).
    pub fx: f64,
    /// Correction about y (radians).
    pub fy: f64,
    /// Axis sequence S.
    pub sequence: Sequence,
    /// Turn (radians) about the link's kinematic line after `C`: always 0 in the paper's step
    /// ([`Robot::correct`]), which carries the old roll along; the roll that the default solver
    /// chose in a solve's table (see [`crate::ik::roll`]).
    pub roll: f64,
}

/// The correction of a link that does not move.
pub(crate) const NO_CORRECTION: Correction = Correction {
    fx: 0.0,
    fy: 0.0,
    sequence: Sequence::XY,
    roll: 0.0,
};

impl Correction {
    /// The correction rotation `C`.
    pub fn matrix(&self) -> Mat3 {
        match self.sequence {
            Sequence::XY => rot_y(self.fy) * rot_x(self.fx),
            Sequence::YX => rot_x(self.fx) * rot_y(self.fy),
        }
    }
}

/// How [`Robot::correct`] picks one candidate per link (see the module docs for the sequence
/// rule that all of them share).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Policy {
    /// The root whose correction `C` has the smallest rotation angle.
    #[default]
    Smallest,
    /// The root whose new activation angles are nearest (sum of squared differences, angles
    /// compared modulo 2 pi) to the current ones: the choice for smooth trajectories.
    Nearest,
    /// A root whose new activation angles fit the link's angle limits (smallest rotation among
    /// those, S = 1 preferred); when none fits, the smallest root and
    /// [`Step::within_limits`] `= false`. Links without limits behave as `Smallest`.
    Limits,
}

impl std::str::FromStr for Policy {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "smallest" => Ok(Policy::Smallest),
            "nearest" => Ok(Policy::Nearest),
            "limits" => Ok(Policy::Limits),
            _ => Err(Error::InvalidArgument {
                name: "policy",
                what: format!("expected \"smallest\", \"nearest\" or \"limits\", got {s:?}"),
            }),
        }
    }
}

/// The result of one geometric step: the paper's n x 3 correction table and the new joint state.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// One correction per link (the paper's result matrix: fx, fy, S).
    pub corrections: Vec<Correction>,
    /// Local rotations `R_i^{i-1}` after the correction.
    pub local: Vec<Mat3>,
    /// Activation angles after the correction, in the robot's activation sequence (inverse
    /// actions decompose the transpose), each shifted by whole turns to the representative
    /// nearest to the previous angles (or inside the limits under [`Policy::Limits`]).
    pub angles: Vec<[f64; 3]>,
    /// Whether every link's new angles lie within its angle limits and every bend within its
    /// bend limit (always `true` for a robot without limits).
    pub within_limits: bool,
}

impl Step {
    /// An empty step with room for `n` links.
    pub fn with_links(n: usize) -> Step {
        Step {
            corrections: Vec::with_capacity(n),
            local: Vec::with_capacity(n),
            angles: Vec::with_capacity(n),
            within_limits: true,
        }
    }

    /// Sized for `n` links (contents to be overwritten).
    #[inline]
    fn reset(&mut self, n: usize) {
        let zero = Correction {
            fx: 0.0,
            fy: 0.0,
            sequence: Sequence::XY,
            roll: 0.0,
        };
        if self.corrections.len() != n || self.local.len() != n || self.angles.len() != n {
            self.corrections.clear();
            self.local.clear();
            self.angles.clear();
            self.corrections.extend(std::iter::repeat_n(zero, n));
            self.local.extend(std::iter::repeat_n(Mat3::zeros(), n));
            self.angles.extend(std::iter::repeat_n([0.0; 3], n));
        }
        self.within_limits = true;
    }
}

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

    /// [`correct`](Self::correct) into a reusable [`Step`] (its vectors are cleared and
    /// refilled, so a step kept across calls allocates nothing). On error `step` holds no
    /// meaningful result.
    pub fn correct_into(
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

    /// [`Robot::correct_into`] with the chain's `scratch` kept by the caller, and the sines
    /// and cosines of `angles` (three per link in whole blocks, [`crate::fk::sines_len`] long,
    /// x-y-z order only) if the caller has them: they must be what
    /// [`math::sin_cos_into`](crate::math::sin_cos_into) gives for `angles`, bit for bit (what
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

    /// [`Robot::check_rows`] of both inputs: the error for a non-finite value (out of line:
    /// the chain's own check only says whether there is one).
    #[cold]
    #[inline(never)]
    fn check_inputs(&self, angles: &[[f64; 3]], projections: &[[f64; 3]]) -> Result<()> {
        self.check_rows("angles", angles)?;
        self.check_rows("projections", projections)
    }
}

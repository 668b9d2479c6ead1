//! The public types of the paper's step: a link's [`Correction`] and its [`Sequence`], the
//! [`Policy`] that picks one root per link, and a whole [`Step`].

use crate::error::{Error, Result};
use crate::model::rotation::{Mat3, rot_x, rot_y};

/// Relative tolerance on `|T_i^0| = |T_i^pr|` (paper eq. 11); above it is an error.
pub const LENGTH_TOLERANCE: f64 = 1e-9;

/// Default bound on the number of branch combinations [`correct_all`](crate::geometric::correct_all) returns (4^6,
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
    /// ([`Robot::correct`](crate::Robot::correct)), which carries the old roll along; the roll that the default solver
    /// chose in a solve's table (see [`crate::ik::step_two`]).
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

/// How [`Robot::correct`](crate::Robot::correct) picks one candidate per link (see the module docs for the sequence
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
    pub(super) fn reset(&mut self, n: usize) {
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

//! A link of the chain: its kinematic line, the action of the actuator that drives it, its
//! end face and its limits.

use nalgebra::Vector3;

use crate::error::{Error, MAX_MAGNITUDE, MIN_LENGTH, Result};
use crate::model::rotation::{Axis, Mat3};

/// 3-vector of `f64`.
pub type Vec3 = Vector3<f64>;

/// Which way a spherical actuator drives its link (paper section 4, Fig. 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Action {
    /// The tube of link i-1 drives the ball of link i: `R_i^{i-1} = A(t_i)`.
    #[default]
    Direct,
    /// The tube at the start of link i drives against the ball of link i-1, so the link turns
    /// the opposite way: `R_i^{i-1} = A(t_i)^T`.
    Inverse,
}

impl Action {
    /// The local rotation `R_i^{i-1}` of a joint with this action and activation matrix `a`
    /// (`a` itself or its transpose); the same map takes a local rotation back to its
    /// activation matrix, since it is its own inverse.
    #[inline(always)]
    pub(crate) fn orient(self, a: &Mat3) -> Mat3 {
        match self {
            Action::Direct => *a,
            Action::Inverse => a.transpose(),
        }
    }

    /// `"direct"` or `"inverse"`.
    pub fn name(self) -> &'static str {
        match self {
            Action::Direct => "direct",
            Action::Inverse => "inverse",
        }
    }
}

impl std::str::FromStr for Action {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "direct" => Ok(Action::Direct),
            "inverse" => Ok(Action::Inverse),
            _ => Err(Error::InvalidArgument {
                name: "actions",
                what: format!("expected \"direct\" or \"inverse\", got {s:?}"),
            }),
        }
    }
}

/// Slack (radians) of [`Link::bend_fits`]: a bend this far past its limit still fits, so that
/// an answer placed on the cone's boundary is not refused for its rounding.
pub const BEND_SLACK: f64 = 1e-9;

/// The angle (radians, in `[0, pi]`) between two non-zero vectors.
#[inline]
pub fn bend_angle(a: &Vec3, b: &Vec3) -> f64 {
    (a.dot(b) / (a.norm() * b.norm())).clamp(-1.0, 1.0).acos()
}

/// One link: its kinematic line, actuator action, optional end-face rotation and limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    line: Vec3,
    /// `|line|`, kept (the geometric step needs it for every link).
    length: f64,
    /// The length given to [`Link::straight`], kept to reject negative lengths.
    straight: Option<f64>,
    end_face: Option<Mat3>,
    action: Action,
    bend_limit: Option<f64>,
    angle_limits: Option<[[f64; 2]; 3]>,
}

impl Link {
    /// A straight link of length `length` along its local z axis, direct action.
    pub fn straight(length: f64) -> Link {
        Link {
            straight: Some(length),
            ..Link::curved(Vec3::new(0.0, 0.0, length))
        }
    }

    /// A curved link whose kinematic line (chord) is the fixed vector `line` in its own frame.
    pub fn curved(line: Vec3) -> Link {
        Link {
            line,
            length: line.norm(),
            straight: None,
            end_face: None,
            action: Action::Direct,
            bend_limit: None,
            angle_limits: None,
        }
    }

    /// The same link with another actuator action.
    pub fn with_action(mut self, action: Action) -> Link {
        self.action = action;
        self
    }

    /// The same link with a tilted end face: the fixed rotation `E_i` in
    /// `M_i^{i-1} = [R E | R T^pr]`. Must be a rotation matrix.
    pub fn with_end_face(mut self, end_face: Mat3) -> Link {
        self.end_face = Some(end_face);
        self
    }

    /// The same link with a bend limit: the largest angle (radians, in `[0, pi]`) between the
    /// direction of link i-1 (the base z axis for link 1) and the direction of this link.
    pub fn with_bend_limit(mut self, limit: f64) -> Link {
        self.bend_limit = Some(limit);
        self
    }

    /// The same link with bounds `[lower, upper]` on each activation angle `(tx, ty, tz)`.
    pub fn with_angle_limits(mut self, limits: [[f64; 2]; 3]) -> Link {
        self.angle_limits = Some(limits);
        self
    }

    /// The same link with activation angle `axis` locked at `value`: its range becomes
    /// `[value, value]`, the other angles keep their limits (or stay unbounded,
    /// `[-inf, inf]`, if the link had none). A lock is nothing but an angle range with
    /// `lo == hi`, so [`Link::angle_limits`] shows it and every solver honours it.
    ///
    /// The value must be finite; [`Robot::new`](crate::Robot::new) rejects the link with
    /// [`Error::InvalidLimit`] otherwise.
    ///
    /// ```
    /// use trunk_kinematics::{Axis, Link};
    /// let link = Link::straight(1.0)
    ///     .with_angle_limits([[-0.8, 0.8]; 3])
    ///     .with_locked_axis(Axis::Z, 0.25);
    /// assert_eq!(link.locked_axes(), [None, None, Some(0.25)]);
    /// assert_eq!(link.angle_limits(), Some(&[[-0.8, 0.8], [-0.8, 0.8], [0.25, 0.25]]));
    /// assert_eq!(link.free_axes(), 2);
    /// ```
    pub fn with_locked_axis(mut self, axis: Axis, value: f64) -> Link {
        let limits = self
            .angle_limits
            .get_or_insert([[f64::NEG_INFINITY, f64::INFINITY]; 3]);
        limits[axis.index()] = [value, value];
        self
    }

    /// The same link with a braked joint: all three activation angles `(tx, ty, tz)` locked
    /// at `angles` (the paper's braking by vacuum, "to lock the joints with passive links").
    /// The link is then rigidly attached to its parent. Equal to three
    /// [`Link::with_locked_axis`]; the angles must be finite.
    ///
    /// ```
    /// use trunk_kinematics::Link;
    /// let link = Link::straight(1.0).with_brake([0.1, -0.2, 0.0]);
    /// assert!(link.is_braked());
    /// assert_eq!(link.locked_axes(), [Some(0.1), Some(-0.2), Some(0.0)]);
    /// assert_eq!(link.free_axes(), 0);
    /// ```
    pub fn with_brake(mut self, angles: [f64; 3]) -> Link {
        self.angle_limits = Some(angles.map(|v| [v, v]));
        self
    }

    /// Why `value` cannot lock `axis` on top of this link's limits: it lies outside that
    /// angle's range (a value that is not finite is left to the robot's validation, which
    /// names it as such). `None` if it fits, or the link has no limits.
    pub(crate) fn lock_outside(&self, axis: Axis, value: f64) -> Option<String> {
        let [lo, hi] = self.angle_limits?[axis.index()];
        (value.is_finite() && !(lo <= value && value <= hi)).then(|| {
            format!(
                "t{} is locked at {value}, outside its angle_limits [{lo}, {hi}]",
                axis.letter()
            )
        })
    }

    /// Kinematic line `T_i^pr` in the link's own frame.
    pub fn line(&self) -> &Vec3 {
        &self.line
    }

    /// Whether the kinematic line lies along the link's local z (every straight link), where
    /// products with it reduce to one column times `line.z`.
    #[inline]
    pub(crate) fn along_z(&self) -> bool {
        self.line.x == 0.0 && self.line.y == 0.0
    }

    /// Length `r_i` of the kinematic line.
    #[inline]
    pub fn length(&self) -> f64 {
        self.length
    }

    /// End-face rotation `E_i`, if the link has one.
    pub fn end_face(&self) -> Option<&Mat3> {
        self.end_face.as_ref()
    }

    /// Actuator action.
    pub fn action(&self) -> Action {
        self.action
    }

    /// Whether the link was made by [`Link::straight`] (its length is then kept as given, and
    /// a non-positive one is rejected as such). A curved link whose chord happens to lie on z
    /// is not straight in this sense.
    pub fn is_straight(&self) -> bool {
        self.straight.is_some()
    }

    /// Bend limit, if any.
    pub fn bend_limit(&self) -> Option<f64> {
        self.bend_limit
    }

    /// Activation-angle limits `[[lo, hi]; 3]`, if any.
    pub fn angle_limits(&self) -> Option<&[[f64; 2]; 3]> {
        self.angle_limits.as_ref()
    }

    /// The locked activation angles `(tx, ty, tz)`: `Some(v)` where the angle's range is
    /// `[v, v]` (see [`Link::with_locked_axis`]), `None` where it is free.
    pub fn locked_axes(&self) -> [Option<f64>; 3] {
        match &self.angle_limits {
            Some(limits) => limits.map(|[lo, hi]| (lo == hi).then_some(lo)),
            None => [None; 3],
        }
    }

    /// Whether all three activation angles are locked (a braked joint, [`Link::with_brake`]).
    pub fn is_braked(&self) -> bool {
        self.locked_axes().iter().all(Option::is_some)
    }

    /// How many activation angles are free: 3 minus the locked ones (2 for a 2-DOF actuator,
    /// 0 for a braked joint).
    pub fn free_axes(&self) -> usize {
        self.locked_axes().iter().filter(|v| v.is_none()).count()
    }

    /// Whether the bend from `parent`, the direction of the parent's kinematic line (the base z
    /// axis for the first link), to `projection`, this link's, fits the link's bend limit (to
    /// [`BEND_SLACK`]); `true` without a limit. The one bend test of the crate: the solvers'
    /// candidates, the measured status and the workspace sampler all use it.
    #[inline]
    pub fn bend_fits(&self, parent: &Vec3, projection: &Vec3) -> bool {
        self.bend_limit
            .is_none_or(|limit| bend_angle(parent, projection) <= limit + BEND_SLACK)
    }

    /// The frame of the next link from this link's frame `turned` (its parent's frame times its
    /// local rotation): `turned` times the end face, if any.
    #[inline(always)]
    pub fn child_frame(&self, turned: &Mat3) -> Mat3 {
        match &self.end_face {
            Some(e) => turned * e,
            None => *turned,
        }
    }

    pub(crate) fn validate(&self, link: usize) -> Result<()> {
        let bad = |what: String| Error::InvalidLink { link, what };
        if !self.line.iter().all(|v| v.is_finite()) {
            return Err(bad(format!(
                "kinematic line {:?} is not finite",
                self.line.as_slice()
            )));
        }
        if let Some(r) = self.straight.filter(|r| r.is_nan() || *r <= 0.0) {
            let hint = if r == 0.0 {
                " (a length below about 1e-308, such as 1e-400, is read as 0)"
            } else {
                ""
            };
            return Err(bad(format!("length must be positive, got {r}{hint}")));
        }
        let length = crate::error::robust_norm(&self.line);
        if !(length > 0.0 && length.is_finite()) {
            return Err(bad(format!(
                "kinematic line must have a positive length, got {length}"
            )));
        }
        if !(MIN_LENGTH..=MAX_MAGNITUDE).contains(&length) {
            return Err(bad(format!(
                "length must be between {MIN_LENGTH:e} and {MAX_MAGNITUDE:e}, got {length:e}"
            )));
        }
        if let Some(e) = &self.end_face {
            let orthogonal = (e.transpose() * e - Mat3::identity()).abs().max() < 1e-9;
            if !e.iter().all(|v| v.is_finite()) || !orthogonal || e.determinant() < 0.0 {
                return Err(bad("end face is not a rotation matrix".into()));
            }
        }
        let limit = |what: String| Error::InvalidLimit { link, what };
        if let Some(b) = self
            .bend_limit
            .filter(|b| !(0.0..=std::f64::consts::PI).contains(b))
        {
            return Err(limit(format!("bend limit must be in [0, pi], got {b}")));
        }
        if let Some(lims) = &self.angle_limits {
            for (axis, [lo, hi]) in ['x', 'y', 'z'].iter().zip(lims) {
                // A lock (lo == hi, or the same NaN twice as `with_locked_axis` writes it).
                if (lo == hi || (lo.is_nan() && hi.is_nan())) && !lo.is_finite() {
                    let why = if lo.is_nan() {
                        ""
                    } else {
                        " (angle limits must contain a finite angle)"
                    };
                    return Err(limit(format!(
                        "t{axis} is locked at {lo}: a lock value must be finite{why}"
                    )));
                }
                if lo.is_nan() || hi.is_nan() || lo > hi {
                    return Err(limit(format!(
                        "angle limits of t{axis} must satisfy lower <= upper, got [{lo}, {hi}]"
                    )));
                }
                // [inf, inf] and [-inf, -inf] hold no angle at all.
                if *lo == f64::INFINITY || *hi == f64::NEG_INFINITY {
                    return Err(limit(format!(
                        "angle limits of t{axis} must contain a finite angle, got [{lo}, {hi}]"
                    )));
                }
            }
        }
        Ok(())
    }
}

//! The robot: a validated chain of links joined by spherical actuators.

use nalgebra::Vector3;

use crate::error::{Error, MAX_MAGNITUDE, MIN_LENGTH, Result};
use crate::rotation::{ActivationOrder, Mat3};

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

    fn validate(&self, link: usize) -> Result<()> {
        let bad = |what: String| Error::InvalidLink { link, what };
        if !self.line.iter().all(|v| v.is_finite()) {
            return Err(bad(format!(
                "kinematic line {:?} is not finite",
                self.line.as_slice()
            )));
        }
        if let Some(r) = self.straight.filter(|r| r.is_nan() || *r <= 0.0) {
            return Err(bad(format!("length must be positive, got {r}")));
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

/// A trunk-like robot: links 1..n joined by spherical actuators, validated on construction.
///
/// ```
/// use trunk_kinematics::{Action, Link, Robot};
/// let robot = Robot::new(vec![
///     Link::straight(10.0).with_action(Action::Inverse),
///     Link::straight(15.0),
/// ]).unwrap();
/// assert_eq!(robot.len(), 2);
/// assert_eq!(robot.total_length(), 25.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    links: Vec<Link>,
    order: ActivationOrder,
    name: Option<String>,
    units: Option<String>,
    /// Every link's line along its local z and no end face (straight links, the common case):
    /// FK then walks without looking at each link's kind.
    along_z: bool,
    /// Some link has a bend limit (the geometric step checks its desired projections then).
    any_bend_limit: bool,
}

impl Robot {
    /// A robot with the default x-y-z activation sequence.
    pub fn new(links: Vec<Link>) -> Result<Robot> {
        Robot::with_order(links, ActivationOrder::default())
    }

    /// A robot with the given activation sequence (shared by every actuator).
    pub fn with_order(links: Vec<Link>, order: ActivationOrder) -> Result<Robot> {
        if links.is_empty() {
            return Err(Error::NoLinks);
        }
        for (i, link) in links.iter().enumerate() {
            link.validate(i + 1)?;
        }
        let along_z = links.iter().all(|l| l.along_z() && l.end_face().is_none());
        let any_bend_limit = links.iter().any(|l| l.bend_limit().is_some());
        Ok(Robot {
            links,
            order,
            name: None,
            units: None,
            along_z,
            any_bend_limit,
        })
    }

    /// Whether every link's line lies along its local z and no link has an end face (every
    /// robot of straight links; a curved link whose line happens to lie on z counts too).
    #[inline]
    pub(crate) fn all_along_z(&self) -> bool {
        self.along_z
    }

    /// Whether some link has a bend limit.
    #[inline]
    pub(crate) fn any_bend_limit(&self) -> bool {
        self.any_bend_limit
    }

    /// The same robot with a name (metadata only, written to and read from robot files).
    pub fn with_name(mut self, name: impl Into<String>) -> Robot {
        self.name = Some(name.into());
        self
    }

    /// The same robot with a unit of length for its link lengths (metadata only: nothing is
    /// converted; `"m"` is the convention when none is given).
    pub fn with_units(mut self, units: impl Into<String>) -> Robot {
        self.units = Some(units.into());
        self
    }

    /// The robot's name, if it has one.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The unit of length of the link lengths, if one was given (`"m"` by convention otherwise).
    pub fn units(&self) -> Option<&str> {
        self.units.as_deref()
    }

    /// Straight links of the given lengths, all with the same action.
    pub fn straight(lengths: &[f64], action: Action) -> Result<Robot> {
        Robot::new(
            lengths
                .iter()
                .map(|&r| Link::straight(r).with_action(action))
                .collect(),
        )
    }

    /// The paper's six-link robot (Table 1) with equal straight links of length `length`.
    /// Use [`Robot::table1_angles`] for its tightened position.
    pub fn paper_six_link(length: f64) -> Result<Robot> {
        Robot::straight(&[length; 6], Action::Direct)
    }

    /// The tightened position of paper Table 1 (radians): x-angles 77, -154, 154, -154, 154,
    /// -154 degrees, all other angles zero.
    pub fn table1_angles() -> [[f64; 3]; 6] {
        let deg = [77.0f64, -154.0, 154.0, -154.0, 154.0, -154.0];
        deg.map(|d| [d.to_radians(), 0.0, 0.0])
    }

    /// Number of links `n`.
    pub fn len(&self) -> usize {
        self.links.len()
    }

    /// Always `false`: a robot has at least one link.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The links, base first.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// The activation sequence.
    pub fn order(&self) -> ActivationOrder {
        self.order
    }

    /// Sum of the link lengths (the reach of the straight chain).
    pub fn total_length(&self) -> f64 {
        self.links.iter().map(Link::length).sum()
    }

    /// Local rotation `R_i^{i-1}` of link `i` (0-based index) for activation angles `t`.
    #[inline]
    pub fn local_rotation(&self, index: usize, t: &[f64; 3]) -> Mat3 {
        self.links[index].action.orient(&self.order.matrix(t))
    }

    /// Activation angles of link `i` (0-based) that give the local rotation `r`
    /// (inverse actions decompose the transpose).
    pub fn activation_angles(&self, index: usize, r: &Mat3) -> [f64; 3] {
        self.order.decompose(&self.links[index].action.orient(r))
    }

    /// Check that `rows` has one finite row per link.
    pub(crate) fn check_rows(&self, name: &'static str, rows: &[[f64; 3]]) -> Result<()> {
        if rows.len() != self.len() {
            return Err(Error::WrongLength {
                name,
                expected: self.len(),
                got: rows.len(),
            });
        }
        crate::error::check_finite_rows(name, rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn construction_validates() {
        assert_eq!(Robot::new(vec![]), Err(Error::NoLinks));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let err = Robot::straight(&[1.0, bad], Action::Direct).unwrap_err();
            assert!(matches!(err, Error::InvalidLink { link: 2, .. }), "{err}");
        }
        let err = Robot::new(vec![Link::curved(Vec3::new(1.0, f64::NAN, 0.0))]).unwrap_err();
        assert!(err.to_string().contains("link 1"), "{err}");
        let err = Robot::new(vec![Link::straight(1.0).with_bend_limit(-0.1)]).unwrap_err();
        assert!(matches!(err, Error::InvalidLimit { link: 1, .. }));
        let lims = [[1.0, -1.0], [0.0, 0.0], [0.0, 0.0]];
        let err = Robot::new(vec![Link::straight(1.0).with_angle_limits(lims)]).unwrap_err();
        assert!(err.to_string().contains("lower <= upper"), "{err}");
        let skew = Mat3::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert!(Robot::new(vec![Link::straight(1.0).with_end_face(skew)]).is_err());
    }

    #[test]
    fn metadata_is_kept_and_compared() {
        let plain = Robot::paper_six_link(1.0).unwrap();
        assert_eq!((plain.name(), plain.units()), (None, None));
        let named = plain.clone().with_name("six").with_units("mm");
        assert_eq!((named.name(), named.units()), (Some("six"), Some("mm")));
        assert_ne!(plain, named);
        assert_eq!(named, plain.with_name("six").with_units("mm"));
        assert!(Link::straight(1.0).is_straight());
        assert!(!Link::curved(Vec3::new(0.0, 0.0, 1.0)).is_straight());
    }

    #[test]
    fn inverse_action_is_transpose() {
        let t = [0.3, -0.7, 1.9];
        let robot = Robot::new(vec![
            Link::straight(1.0),
            Link::straight(1.0).with_action(Action::Inverse),
        ])
        .unwrap();
        let d = robot.local_rotation(0, &t);
        let i = robot.local_rotation(1, &t);
        assert!((d.transpose() - i).abs().max() < 1e-15);
        let back = robot.activation_angles(1, &i);
        assert!((robot.local_rotation(1, &back) - i).abs().max() < 1e-14);
    }
}

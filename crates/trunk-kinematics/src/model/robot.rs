//! The robot: a validated chain of links joined by spherical actuators.

use crate::error::{Error, Result};
use crate::model::feed::Feed;
use crate::model::link::{Action, Link};
use crate::model::rotation::{ActivationOrder, Axis, Mat3};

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
    /// The feed axis the robot is pushed along, if it has one.
    feed: Option<Feed>,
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
        let total: f64 = links.iter().map(Link::length).sum();
        if total > crate::error::MAX_TOTAL_LENGTH {
            return Err(Error::ReachTooLarge {
                links: links.len(),
                total,
                limit: crate::error::MAX_TOTAL_LENGTH,
            });
        }
        let ratio = crate::error::MIN_RELATIVE_LENGTH;
        if let Some((i, link)) = links
            .iter()
            .enumerate()
            .find(|(_, l)| l.length() < ratio * total)
        {
            return Err(Error::LinkTooShort {
                link: i + 1,
                length: link.length(),
                total,
                ratio,
            });
        }
        let along_z = links.iter().all(|l| l.along_z() && l.end_face().is_none());
        let any_bend_limit = links.iter().any(|l| l.bend_limit().is_some());
        Ok(Robot {
            links,
            order,
            name: None,
            units: None,
            feed: None,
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

    /// The same robot on a feed axis (a linear stage along `z` through a port at the origin,
    /// [`Feed`]). Errors ([`Error::InvalidArgument`] naming `feed.range`) for a travel that is
    /// not finite or does not lie within `[0, L]`. A range of the whole `[0, L]` is the
    /// same as none ([`Feed::new`]).
    pub fn with_feed(mut self, feed: Feed) -> Result<Robot> {
        let total = self.total_length();
        feed.validate(total)?;
        self.feed = Some(match feed.range() {
            Some([lo, hi]) if lo == 0.0 && hi == total => Feed::new(),
            _ => feed,
        });
        Ok(self)
    }

    /// The robot's feed axis, if it has one.
    pub fn feed(&self) -> Option<Feed> {
        self.feed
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

    /// The body of [`robot::two_dof_axis`](crate::model::robot::two_dof_axis).
    pub(crate) fn two_dof_axis(&self) -> Axis {
        self.order.axes()[2]
    }

    /// The same robot with the actuators of `links` (0-based indices) made 2-DOF: the last
    /// angle of the activation order ([`two_dof_axis`]) locked at `value` (usually 0),
    /// the other angles keeping their limits. The paper lets an actuator drop from 3 to 2
    /// degrees of freedom "to facilitate the evaluation of inverse kinematics"; the lock is
    /// the angle range `[value, value]` ([`Link::with_locked_axis`]), which every solver
    /// honours. The same as [`Robot::with_locks`] with that axis.
    ///
    /// ```
    /// use trunk_kinematics::{Action, Axis, Robot};
    /// let robot = Robot::straight(&[1.0; 4], Action::Direct)
    ///     .unwrap()
    ///     .with_two_dof(&[0, 1, 2, 3], 0.0)
    ///     .unwrap();
    /// assert_eq!(trunk_kinematics::model::two_dof_axis(&robot), Axis::Z);
    /// assert_eq!(robot.links()[2].locked_axes(), [None, None, Some(0.0)]);
    /// assert_eq!(trunk_kinematics::model::free_angles(&robot), 8);
    /// // Solutions keep tz at 0 (a solve of a reachable point).
    /// let goal = robot.end_effector(&[[0.3, -0.2, 0.0]; 4]).unwrap();
    /// let sol = robot.solve(&goal, &[[0.0; 3]; 4], &Default::default()).unwrap();
    /// assert!(sol.angles.iter().all(|t| t[2] == 0.0));
    /// ```
    pub fn with_two_dof(self, links: &[usize], value: f64) -> Result<Robot> {
        let mut lock = [None; 3];
        lock[self.two_dof_axis().index()] = Some(value);
        let locks: Vec<(usize, [Option<f64>; 3])> = links.iter().map(|&i| (i, lock)).collect();
        self.with_locks(&locks)
    }

    /// The same robot with activation angles locked: for each `(index, values)` (0-based link
    /// index), the angles `(tx, ty, tz)` given `Some(v)` locked at `v`
    /// ([`Link::with_locked_axis`]), the others keeping their limits. Entries apply in turn,
    /// and a lock applies on top of what the link already has: its value must lie within the
    /// angle's current range (so it can only narrow a range, and a second lock of the same
    /// angle must repeat the first's value).
    ///
    /// Errors: [`Error::InvalidArgument`] for an index out of range; [`Error::InvalidLimit`]
    /// (naming the link) for a value that is not finite or lies outside the angle's range.
    ///
    /// ```
    /// use trunk_kinematics::{Action, Robot};
    /// let robot = Robot::straight(&[1.0; 3], Action::Direct)
    ///     .unwrap()
    ///     .with_locks(&[(0, [Some(0.5), None, None])])
    ///     .unwrap()
    ///     .with_brakes(&[(2, [0.1, 0.2, 0.0])])
    ///     .unwrap();
    /// assert_eq!(robot.links()[0].locked_axes(), [Some(0.5), None, None]);
    /// assert!(robot.links()[2].is_braked());
    /// assert_eq!(trunk_kinematics::model::free_angles(&robot), 2 + 3);
    /// ```
    pub fn with_locks(self, locks: &[(usize, [Option<f64>; 3])]) -> Result<Robot> {
        let n = self.len();
        let Robot {
            links: mut all,
            order,
            name,
            units,
            feed,
            ..
        } = self;
        for &(i, values) in locks {
            if i >= n {
                return Err(Error::InvalidArgument {
                    name: "links",
                    what: format!("link index {i} is out of range for {n} links (0-based)"),
                });
            }
            for (axis, value) in Axis::ALL.into_iter().zip(values) {
                let Some(value) = value else { continue };
                if let Some(what) = all[i].lock_outside(axis, value) {
                    return Err(Error::InvalidLimit { link: i + 1, what });
                }
                all[i] = all[i].clone().with_locked_axis(axis, value);
            }
        }
        let mut robot = Robot::with_order(all, order)?;
        robot.name = name;
        robot.units = units;
        robot.feed = feed;
        Ok(robot)
    }

    /// The same robot with braked joints: for each `(index, angles)` (0-based link index), all
    /// three activation angles locked at `angles` (the paper's braking by vacuum, "to lock the
    /// joints with passive links"); the same as [`Robot::with_locks`] with the three angles.
    pub fn with_brakes(self, brakes: &[(usize, [f64; 3])]) -> Result<Robot> {
        let locks: Vec<(usize, [Option<f64>; 3])> =
            brakes.iter().map(|&(i, t)| (i, t.map(Some))).collect();
        self.with_locks(&locks)
    }

    /// The body of [`robot::free_angles`](crate::model::robot::free_angles).
    pub(crate) fn free_angles(&self) -> usize {
        self.links.iter().map(Link::free_axes).sum()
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

    /// The body of [`robot::local_rotation`](crate::model::robot::local_rotation).
    #[inline]
    pub(crate) fn local_rotation(&self, index: usize, t: &[f64; 3]) -> Mat3 {
        self.links[index].action().orient(&self.order.matrix(t))
    }

    /// The body of [`robot::activation_angles`](crate::model::robot::activation_angles).
    pub(crate) fn activation_angles(&self, index: usize, r: &Mat3) -> [f64; 3] {
        self.order.decompose(&self.links[index].action().orient(r))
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

/// Local rotation `R_i^{i-1}` of link `i` (0-based index) for activation angles `t`.
pub fn local_rotation(robot: &Robot, index: usize, t: &[f64; 3]) -> Mat3 {
    robot.local_rotation(index, t)
}

/// Activation angles of link `i` (0-based) that give the local rotation `r`
/// (inverse actions decompose the transpose).
pub fn activation_angles(robot: &Robot, index: usize, r: &Mat3) -> [f64; 3] {
    robot.activation_angles(index, r)
}

/// The axis a 2-DOF actuator of this robot locks: the last of its activation order
/// (`z` for the default x-y-z, so `tz`). See [`Robot::with_two_dof`].
pub fn two_dof_axis(robot: &Robot) -> Axis {
    robot.two_dof_axis()
}

/// The number of free activation angles of the chain: `3 n` minus the locked ones
/// ([`Link::free_axes`] summed).
pub fn free_angles(robot: &Robot) -> usize {
    robot.free_angles()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Vec3;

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
        // Each length within range, but their sum (the reach) too large to square.
        let err = Robot::straight(&[1e150; 13_500], Action::Direct).unwrap_err();
        assert!(
            matches!(err, Error::ReachTooLarge { links: 13_500, .. }),
            "{err}"
        );
        assert!(err.to_string().starts_with("link lengths: "), "{err}");
        assert!(Robot::straight(&[1e150; 6], Action::Direct).is_ok());
        // A link below a billionth of the reach: its direction is lost in the rounding of the
        // link ends (a solve of this robot had NaN angles).
        let err = Robot::straight(&[3.513671875, 7.3e-38], Action::Direct).unwrap_err();
        assert!(matches!(err, Error::LinkTooShort { link: 2, .. }), "{err}");
        assert!(
            err.to_string()
                .starts_with("link 2: length 7.3e-38 is below 1e-9"),
            "{err}"
        );
        let robot = Robot::straight(&[1.0, 2e-9], Action::Direct).unwrap();
        let sol = robot
            .solve(&Vec3::zeros(), &[[0.0; 3]; 2], &Default::default())
            .unwrap();
        assert!(sol.angles.iter().flatten().all(|t| t.is_finite()) && sol.error.is_finite());
        let skew = Mat3::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert!(Robot::new(vec![Link::straight(1.0).with_end_face(skew)]).is_err());
    }

    #[test]
    fn metadata_is_kept_and_compared() {
        let plain = crate::data::paper_six_link(1.0).unwrap();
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

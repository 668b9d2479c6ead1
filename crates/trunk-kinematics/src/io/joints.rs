//! How an exported model turns each actuator into simulator joints: one ball joint, or one
//! hinge per free activation angle, with locked angles folded into a fixed rotation.
//!
//! The local rotation of actuator i is a product of three elementary rotations, nearest the
//! parent first. With activation order `a-b-c`:
//!
//! - direct action, `R = A = R_c(t_c) R_b(t_b) R_a(t_a)`: factors `Rot(+c, t_c)`,
//!   `Rot(+b, t_b)`, `Rot(+a, t_a)`;
//! - inverse action, `R = A^T = R_a(-t_a) R_b(-t_b) R_c(-t_c)`: factors `Rot(-a, t_a)`,
//!   `Rot(-b, t_b)`, `Rot(-c, t_c)` (the axis negated, so that a hinge's angle is the
//!   activation angle itself).
//!
//! A simulator cannot hold an angle range `[v, v]` as a joint (MuJoCo refuses a range with
//! `lo == hi`, and a limit is a soft constraint there anyway), so a locked angle is no joint:
//! its factor `C = Rot(w, v)` is a constant, moved to the front of the product by
//! `J C = C (C^T J C)`, which turns the axis `w'` of every free factor `J` before it into
//! `C^T w'`. The actuator becomes `R = P J_1 .. J_m`: a fixed rotation `P` (the product of the
//! locked factors in their order) followed by the free angles' hinges about fixed axes of the
//! link's frame. `P` goes into the body's fixed orientation, after the parent's end face; the
//! body's frame and each hinge's angle stay what they are without locks. A braked joint (every
//! angle locked) has no joint at all: its link is rigid on its parent.
//!
//! A ball joint is used only where it is exact: an actuator whose three angles are free. An
//! actuator with one or two locked angles has no ball (a ball would free its locked angles):
//! its free angles are hinges, as with [`JointKind::Hinge`].

use std::f64::consts::TAU;

use nalgebra::{Rotation3, Unit, UnitQuaternion};

use crate::error::{Error, Result};
use crate::model::rotation::{Axis, Mat3, rot};
use crate::model::{Action, Link, Robot, Vec3};

/// The joints an exported model gives an actuator with three free angles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum JointKind {
    /// One ball (spherical) joint per actuator, its position a unit quaternion.
    #[default]
    Ball,
    /// One hinge (revolute) joint per activation angle, in the order of the activation
    /// sequence from the parent (see [`crate::io::joints`]), its position the angle itself.
    Hinge,
}

impl JointKind {
    /// `"ball"` or `"hinge"`.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Ball => "ball",
            JointKind::Hinge => "hinge",
        }
    }
}

impl std::str::FromStr for JointKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "ball" => Ok(JointKind::Ball),
            "hinge" => Ok(JointKind::Hinge),
            _ => Err(Error::InvalidArgument {
                name: "joints",
                what: format!("expected \"ball\" or \"hinge\", got {s:?}"),
            }),
        }
    }
}

/// One hinge of an actuator: the activation angle it carries, unchanged, and its axis in the
/// link's frame after the fixed rotation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Hinge {
    pub axis: Axis,
    pub direction: Vec3,
    /// Finite `[lo, hi]` with `lo < hi`, or `None` for an unlimited angle.
    pub range: Option<[f64; 2]>,
}

/// The joints of one actuator.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Joints {
    /// One ball joint (three free angles, [`JointKind::Ball`]).
    Ball,
    /// Hinges of the free angles, nearest the parent first (none for a braked joint).
    Hinges(Vec<Hinge>),
}

/// An actuator as simulator joints: `R_i^{i-1} = fixed * (joints)`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Plan {
    pub fixed: Mat3,
    pub joints: Joints,
}

impl Plan {
    /// The number of `qpos` entries of the actuator (4 for a ball, 1 per hinge).
    pub fn nq(&self) -> usize {
        match &self.joints {
            Joints::Ball => 4,
            Joints::Hinges(h) => h.len(),
        }
    }
}

/// The range of a free angle as a hinge range: finite bounds as they are, an infinite one
/// replaced by a bound `4 pi` from the other (the same as the URDF export's), no range when
/// both are infinite or the link has no limits.
fn hinge_range(limits: Option<[f64; 2]>) -> Option<[f64; 2]> {
    let [lo, hi] = limits?;
    match (lo.is_finite(), hi.is_finite()) {
        (true, true) => Some([lo, hi]),
        (true, false) => Some([lo, lo + 2.0 * TAU]),
        (false, true) => Some([hi - 2.0 * TAU, hi]),
        (false, false) => None,
    }
}

/// The factors of actuator `link`'s local rotation, nearest the parent first: each axis with
/// the sign of its rotation.
pub(crate) fn factors(robot: &Robot, link: &Link) -> [(Axis, f64); 3] {
    let [a, b, c] = robot.order().axes();
    match link.action() {
        Action::Direct => [(c, 1.0), (b, 1.0), (a, 1.0)],
        Action::Inverse => [(a, -1.0), (b, -1.0), (c, -1.0)],
    }
}

/// The joints of actuator `link` of `robot` for joint kind `kind` (see the module's text).
pub(crate) fn plan(robot: &Robot, link: &Link, kind: JointKind) -> Plan {
    let locked = link.locked_axes();
    if kind == JointKind::Ball && locked.iter().all(Option::is_none) {
        return Plan {
            fixed: Mat3::identity(),
            joints: Joints::Ball,
        };
    }
    let mut fixed = Mat3::identity();
    let mut hinges: Vec<Hinge> = Vec::with_capacity(3);
    for (axis, sign) in factors(robot, link) {
        let mut direction = Vec3::zeros();
        direction[axis.index()] = sign;
        match locked[axis.index()] {
            Some(v) => {
                let c = rot(axis, sign * v);
                fixed *= c;
                for h in &mut hinges {
                    h.direction = c.transpose() * h.direction;
                }
            }
            None => hinges.push(Hinge {
                axis,
                direction,
                range: hinge_range(link.angle_limits().map(|l| l[axis.index()])),
            }),
        }
    }
    Plan {
        fixed,
        joints: Joints::Hinges(hinges),
    }
}

/// The plans of every actuator of `robot`.
pub(crate) fn plans(robot: &Robot, kind: JointKind) -> Vec<Plan> {
    robot
        .links()
        .iter()
        .map(|link| plan(robot, link, kind))
        .collect()
}

/// The unit quaternion `(w, x, y, z)` of the local rotation `R_i^{i-1}` of actuator `link`
/// with activation angles `t`, `w >= 0`: the product of the quaternions of its three
/// elementary rotations (not a decomposition of the matrix).
pub(crate) fn local_quaternion(robot: &Robot, link: &Link, t: &[f64; 3]) -> [f64; 4] {
    let mut q = UnitQuaternion::identity();
    for (axis, sign) in factors(robot, link) {
        let mut direction = Vec3::zeros();
        direction[axis.index()] = 1.0;
        q *= UnitQuaternion::from_axis_angle(
            &Unit::new_unchecked(direction),
            sign * t[axis.index()],
        );
    }
    let q = q.into_inner();
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    [s * q.w, s * q.i, s * q.j, s * q.k]
}

/// The unit quaternion `(w, x, y, z)` of a rotation matrix, `w >= 0`.
pub(crate) fn quaternion(m: &Mat3) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*m));
    let q = q.into_inner();
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    [s * q.w, s * q.i, s * q.j, s * q.k]
}

/// The travel of `robot`'s feed axis as the `z` of its base, `[min - L, max - L]` (the base
/// sits at `depth - L`, see [`crate::body`]), or `None` without a feed axis.
pub(crate) fn base_travel(robot: &Robot) -> Option<[f64; 2]> {
    let total = robot.total_length();
    robot.feed().map(|f| f.travel(total).map(|d| d - total))
}

/// Whether the exported model of `robot` has the slide joint `feed` (a feed axis whose travel
/// is more than one depth).
pub(crate) fn has_slide(robot: &Robot) -> bool {
    base_travel(robot).is_some_and(|[lo, hi]| lo < hi)
}

impl Robot {
    /// The body of [`joints::mjcf_nq`](crate::io::joints::mjcf_nq).
    pub(crate) fn mjcf_nq(&self, joints: JointKind) -> usize {
        usize::from(has_slide(self)) + plans(self, joints).iter().map(Plan::nq).sum::<usize>()
    }

    /// The `qpos` of a batch of configurations (`angles`, whole configurations of `n` rows),
    /// with the feed depth of each (`depths`, named by the argument it came from) for a robot
    /// with a feed axis.
    pub(crate) fn mjcf_qpos_batch(
        &self,
        angles: &[[f64; 3]],
        depths: Option<(&'static str, &[f64])>,
        joints: JointKind,
    ) -> Result<Vec<f64>> {
        let n = self.len();
        if angles.is_empty() || !angles.len().is_multiple_of(n) {
            return Err(Error::InvalidArgument {
                name: "angles",
                what: format!(
                    "expected a whole number of configurations of {n} rows, got {} rows",
                    angles.len()
                ),
            });
        }
        crate::error::check_finite_rows("angles", angles)?;
        let count = angles.len() / n;
        let depths = match (depths, self.feed()) {
            (None, None) => None,
            (None, Some(_)) => {
                return Err(Error::InvalidArgument {
                    name: "depths",
                    what: "the robot has a feed axis: its model's qpos holds the slide joint \
                           feed (the base's z), so every configuration needs its feed depth"
                        .into(),
                });
            }
            (Some((name, _)), None) => {
                return Err(Error::InvalidArgument {
                    name,
                    what: "the robot has no feed axis (its model has no slide joint)".into(),
                });
            }
            (Some((name, depths)), Some(_)) => {
                if depths.len() != count {
                    return Err(Error::WrongLength {
                        name,
                        expected: count,
                        got: depths.len(),
                    });
                }
                for (k, &d) in depths.iter().enumerate() {
                    crate::body::check_depth(self, name, (count > 1).then_some(k), d)?;
                }
                Some(depths)
            }
        };
        let slide = has_slide(self);
        let plans = plans(self, joints);
        let nq = usize::from(slide) + plans.iter().map(Plan::nq).sum::<usize>();
        let mut out = Vec::new();
        out.try_reserve_exact(nq * count)
            .map_err(|_| Error::InvalidArgument {
                name: "angles",
                what: format!("cannot allocate the qpos of {count} configurations"),
            })?;
        for (k, config) in angles.chunks_exact(n).enumerate() {
            if let (true, Some(depths)) = (slide, depths) {
                out.push(crate::body::base_at(self, depths[k]).z);
            }
            for (i, ((link, plan), t)) in self.links().iter().zip(&plans).zip(config).enumerate() {
                for (axis, lock) in Axis::ALL.into_iter().zip(link.locked_axes()) {
                    if let Some(v) = lock.filter(|v| *v != t[axis.index()]) {
                        let at = if count == 1 {
                            String::new()
                        } else {
                            format!("configuration {k}: ")
                        };
                        return Err(Error::InvalidArgument {
                            name: "angles",
                            what: format!(
                                "{at}link {}: t{} is locked at {v}, got {} (a locked angle has \
                                 no joint in the model)",
                                i + 1,
                                axis.letter(),
                                t[axis.index()]
                            ),
                        });
                    }
                }
                match &plan.joints {
                    Joints::Ball => out.extend(local_quaternion(self, link, t)),
                    Joints::Hinges(hinges) => out.extend(hinges.iter().map(|h| t[h.axis.index()])),
                }
            }
        }
        Ok(out)
    }
}

/// The MuJoCo `qpos` of activation angles `angles` (one row per link) for the model of
/// [`to_mjcf`](crate::io::mjcf::to_mjcf) with joints of kind `joints`: per link in order, a ball joint's unit
/// quaternion `(w, x, y, z)` of `R_i^{i-1}` (`w >= 0`), or its hinges' angles in the order
/// of its joints (the activation angles unchanged; see [`crate::io::joints`]). Locked
/// angles have no entry. For a robot with a feed axis, see [`mjcf_qpos_at`].
///
/// Errors: [`Error::WrongLength`] / [`Error::NotFinite`] for `angles`;
/// [`Error::InvalidArgument`] naming `angles` when a locked angle differs from its lock
/// (the model cannot take it), naming `depths` for a robot with a feed axis (its model's
/// `qpos` needs the depth).
///
/// ```
/// use trunk_kinematics::io::joints::JointKind;
/// use trunk_kinematics::{Action, Robot};
/// let robot = Robot::straight(&[1.0, 1.0], Action::Direct).unwrap();
/// let qpos = trunk_kinematics::io::joints::mjcf_qpos(&robot, &[[0.0, 0.0, 0.5], [0.0; 3]], JointKind::Ball).unwrap();
/// let (s, c) = 0.25f64.sin_cos();
/// assert_eq!(qpos.len(), 8);
/// assert!((qpos[0] - c).abs() < 1e-16 && (qpos[3] - s).abs() < 1e-16);
/// // Hinges of a direct x-y-z actuator: z, y, x from the parent.
/// let qpos = trunk_kinematics::io::joints::mjcf_qpos(&robot, &[[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]], JointKind::Hinge).unwrap();
/// assert_eq!(qpos, [0.3, 0.2, 0.1, 0.6, 0.5, 0.4]);
/// ```
pub fn mjcf_qpos(robot: &Robot, angles: &[[f64; 3]], joints: JointKind) -> Result<Vec<f64>> {
    robot.mjcf_qpos_batch(angles, None, joints)
}

/// [`mjcf_qpos`] of a robot with a [feed axis](crate::Feed) at feed depth `depth`: the slide
/// joint `feed`'s position first, the base's `z`, `depth - L` (`L` the robot's total length;
/// no entry when the travel is a single depth, which has no joint), then the actuators'
/// entries of [`mjcf_qpos`].
///
/// Errors: those of [`mjcf_qpos`]; [`Error::InvalidArgument`] naming `depth` for a depth that
/// is not finite or lies outside the feed axis's travel, or for a robot without a feed axis.
///
/// ```
/// use trunk_kinematics::io::joints::JointKind;
/// use trunk_kinematics::{Action, Feed, Robot};
/// let robot = Robot::straight(&[1.0, 1.0], Action::Direct)?.with_feed(Feed::with_range(0.5, 2.0))?;
/// let qpos = trunk_kinematics::io::joints::mjcf_qpos_at(&robot, &[[0.1, 0.2, 0.3]; 2], 1.5, JointKind::Hinge)?;
/// // The base half a link below the port, then the hinges.
/// assert_eq!(qpos, [-0.5, 0.3, 0.2, 0.1, 0.3, 0.2, 0.1]);
/// assert!(trunk_kinematics::io::joints::mjcf_qpos_at(&robot, &[[0.0; 3]; 2], 0.2, JointKind::Ball).is_err());
/// # Ok::<(), trunk_kinematics::Error>(())
/// ```
pub fn mjcf_qpos_at(
    robot: &Robot,
    angles: &[[f64; 3]],
    depth: f64,
    joints: JointKind,
) -> Result<Vec<f64>> {
    robot.check_rows("angles", angles)?;
    robot.mjcf_qpos_batch(angles, Some(("depth", &[depth])), joints)
}

/// [`mjcf_qpos`] of a batch: `angles` holds `T` configurations of `n` rows each,
/// one after the other; the result holds their `T` `qpos` vectors, each
/// [`mjcf_nq`] long, one after the other.
pub fn mjcf_qpos_batch(robot: &Robot, angles: &[[f64; 3]], joints: JointKind) -> Result<Vec<f64>> {
    robot.mjcf_qpos_batch(angles, None, joints)
}

/// [`mjcf_qpos_at`] of a batch: `T` configurations of `n` rows each in `angles`, one after
/// the other, at the `T` feed depths `depths`; the result holds their `T` `qpos` vectors, each
/// [`mjcf_nq`] long. Errors name `depths` (and the index of a depth outside the travel).
pub fn mjcf_qpos_batch_at(
    robot: &Robot,
    angles: &[[f64; 3]],
    depths: &[f64],
    joints: JointKind,
) -> Result<Vec<f64>> {
    robot.mjcf_qpos_batch(angles, Some(("depths", depths)), joints)
}

/// The length of [`mjcf_qpos`] for joints of kind `joints`: 4 per ball joint, 1 per
/// hinge (locked angles have none), and 1 for the slide joint of a feed axis.
pub fn mjcf_nq(robot: &Robot, joints: JointKind) -> usize {
    robot.mjcf_nq(joints)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ActivationOrder;

    /// `fixed * prod Rot(direction, t)` of a plan.
    fn rebuild(plan: &Plan, t: &[f64; 3]) -> Mat3 {
        let Joints::Hinges(hinges) = &plan.joints else {
            panic!("a ball")
        };
        hinges.iter().fold(plan.fixed, |m, h| {
            m * Rotation3::from_axis_angle(&Unit::new_normalize(h.direction), t[h.axis.index()])
                .into_inner()
        })
    }

    #[test]
    fn hinges_with_folded_locks_give_the_local_rotation() {
        let t = [0.7, -1.2, 2.1];
        for order in ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"] {
            let order: ActivationOrder = order.parse().unwrap();
            for action in [Action::Direct, Action::Inverse] {
                for mask in 0..8u8 {
                    let mut link = Link::straight(1.0).with_action(action);
                    for axis in Axis::ALL {
                        if mask & (1 << axis.index()) != 0 {
                            link = link.with_locked_axis(axis, t[axis.index()]);
                        }
                    }
                    let robot = Robot::with_order(vec![link.clone()], order).unwrap();
                    let plan = plan(&robot, &link, JointKind::Hinge);
                    let Joints::Hinges(h) = &plan.joints else {
                        panic!()
                    };
                    assert_eq!(h.len(), 3 - mask.count_ones() as usize);
                    let want = robot.local_rotation(0, &t);
                    let got = rebuild(&plan, &t);
                    assert!(
                        (got - want).abs().max() < 1e-14,
                        "{order} {action:?} {mask}"
                    );
                    // A ball only where every angle is free.
                    let ball = super::plan(&robot, &link, JointKind::Ball);
                    assert_eq!(ball.joints == Joints::Ball, mask == 0);
                }
            }
        }
    }

    #[test]
    fn quaternions_are_the_local_rotation() {
        let t = [0.3, 2.9, -2.5];
        for order in ["xyz", "zxy", "yxz"] {
            for action in [Action::Direct, Action::Inverse] {
                let link = Link::straight(1.0).with_action(action);
                let robot = Robot::with_order(vec![link.clone()], order.parse().unwrap()).unwrap();
                let q = local_quaternion(&robot, &link, &t);
                assert!(q[0] >= 0.0);
                let m = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                    q[0], q[1], q[2], q[3],
                ))
                .to_rotation_matrix()
                .into_inner();
                assert!((m - robot.local_rotation(0, &t)).abs().max() < 1e-15);
                let back = quaternion(&m);
                assert!(back.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-15));
            }
        }
    }

    #[test]
    fn a_feed_axis_puts_the_base_z_first() {
        use crate::Feed;
        let plain = Robot::straight(&[1.0, 2.0, 0.5], Action::Inverse).unwrap();
        let total = plain.total_length();
        let angles = [[0.3, -0.2, 0.1], [0.0, 0.4, -0.6], [1.0, 0.5, -0.5]];
        let depths = [0.75, 1.5, 3.5];
        let fed = plain.clone().with_feed(Feed::with_range(0.5, 3.5)).unwrap();
        for kind in [JointKind::Ball, JointKind::Hinge] {
            assert_eq!(mjcf_nq(&fed, kind), mjcf_nq(&plain, kind) + 1);
            let rest = mjcf_qpos(&plain, &angles, kind).unwrap();
            for d in depths {
                let q = mjcf_qpos_at(&fed, &angles, d, kind).unwrap();
                assert_eq!(q[0], d - total);
                assert_eq!(q[1..], rest[..]);
            }
            let all: Vec<[f64; 3]> = angles.iter().copied().cycle().take(9).collect();
            let batch = mjcf_qpos_batch_at(&fed, &all, &depths, kind).unwrap();
            for (k, q) in batch.chunks_exact(mjcf_nq(&fed, kind)).enumerate() {
                assert_eq!(q, mjcf_qpos_at(&fed, &angles, depths[k], kind).unwrap());
            }
            let names = |e: Error| e.to_string();
            let missing = names(mjcf_qpos(&fed, &angles, kind).unwrap_err());
            assert!(
                missing.starts_with("depths: the robot has a feed axis"),
                "{missing}"
            );
            let none = names(mjcf_qpos_at(&plain, &angles, 1.0, kind).unwrap_err());
            assert!(
                none.starts_with("depth: the robot has no feed axis"),
                "{none}"
            );
            let out = names(mjcf_qpos_at(&fed, &angles, 0.25, kind).unwrap_err());
            assert!(
                out.starts_with("depth: depth is 0.25, outside [0.5, 3.5]"),
                "{out}"
            );
            let late = names(mjcf_qpos_batch_at(&fed, &all, &[1.0, 4.0, 1.0], kind).unwrap_err());
            assert!(late.starts_with("depths: depth 1 is 4"), "{late}");
            let short = mjcf_qpos_batch_at(&fed, &all, &[1.0], kind).unwrap_err();
            assert!(
                matches!(short, Error::WrongLength { name: "depths", .. }),
                "{short}"
            );
            // A travel of one depth has no joint: no entry, the depth still checked.
            let fixed = plain.clone().with_feed(Feed::with_range(1.0, 1.0)).unwrap();
            assert_eq!(mjcf_nq(&fixed, kind), mjcf_nq(&plain, kind));
            assert_eq!(mjcf_qpos_at(&fixed, &angles, 1.0, kind).unwrap(), rest);
            assert!(mjcf_qpos_at(&fixed, &angles, 1.5, kind).is_err());
        }
    }

    #[test]
    fn ranges_are_finite_and_ordered() {
        assert_eq!(hinge_range(None), None);
        assert_eq!(hinge_range(Some([-1.0, 2.0])), Some([-1.0, 2.0]));
        assert_eq!(
            hinge_range(Some([1.0, f64::INFINITY])),
            Some([1.0, 1.0 + 2.0 * TAU])
        );
        assert_eq!(
            hinge_range(Some([f64::NEG_INFINITY, -3.0])),
            Some([-3.0 - 2.0 * TAU, -3.0])
        );
        assert_eq!(hinge_range(Some([f64::NEG_INFINITY, f64::INFINITY])), None);
        "Ball".parse::<JointKind>().unwrap();
        let err = "spherical".parse::<JointKind>().unwrap_err();
        assert!(err.to_string().starts_with("joints: "), "{err}");
    }
}

//! Export to URDF, for viewers, simulators and ROS tooling.
//!
//! Standard URDF has no spherical joint, so every actuator becomes a chain of three revolute joints
//! joined by massless intermediate links. Joint `j{i}_{x|y|z}` (i from 1) carries the activation
//! angle `t_x`, `t_y` or `t_z` of actuator i **unchanged**: give each URDF joint the angle of the
//! same name and the URDF chain has the pose of [`Robot::fk`].
//!
//! URDF composes a child frame as `parent * origin * Rot(axis, q)`, so the joint nearest the
//! parent is the leftmost factor. With activation order `a-b-c`:
//!
//! - direct action, `R_i^{i-1} = A = R_c(t_c) R_b(t_b) R_a(t_a)`: joints `j{i}_c`, `j{i}_b`,
//!   `j{i}_a` from parent to child, axes `+c`, `+b`, `+a`;
//! - inverse action, `R_i^{i-1} = A^T = R_a(-t_a) R_b(-t_b) R_c(-t_c)`: joints `j{i}_a`, `j{i}_b`,
//!   `j{i}_c`, axes `-a`, `-b`, `-c` (so that the angle itself stays unchanged).
//!
//! Links and frames:
//!
//! - `base` is frame 0;
//! - `link{i}_{axis}` is the massless link after joint `j{i}_{axis}`, for the first two joints
//!   of actuator i;
//! - `link{i}` is link i, its frame the rotation `R_i^0` at the link's start `p_{i-1}`; its
//!   visual is a cylinder along the kinematic line `T_i^pr` of radius 5 % of its length;
//! - the next actuator's first joint (or the fixed joint `tip_joint` to the end-effector link
//!   `tip` after the last link) has the origin `xyz = T_i^pr`, `rpy` = the end face `E_i`
//!   (URDF's `rpy` is `Rz(yaw) Ry(pitch) Rx(roll)`, the decomposition of
//!   [`rpy_decompose`]), which is `M_i^{i-1} = [R E | R T^pr]`.
//!
//! Joint limits are the link's `angle_limits` (an infinite bound is replaced by one 4 pi from
//! the other bound, or by `+-2 pi`), otherwise `[-2 pi, 2 pi]`. A locked angle (a 2-DOF
//! actuator's, a braked joint's: a range `[v, v]`, see [`crate::Link::with_locked_axis`]) keeps
//! its revolute joint, with `lower == upper == v`: the joints and their names stay those of
//! every other actuator, and the URDF's pose at the angles with `t = v` is [`Robot::fk`]'s.
//! Masses and inertias are
//! placeholders (unit mass for a link, `1e-6` for the intermediate links): the model is
//! kinematic. Numbers are written in full precision, so the URDF's forward kinematics agree with
//! [`Robot::fk`] to rounding.
//!
//! A robot with a [feed axis](crate::Feed) has the fixed root link `port` (the world frame,
//! the port at its origin) and the prismatic joint `feed` along `z` from `port` to `base`: its
//! position is the base's `z`, `depth - L` at feed depth `depth` (`L` the robot's total length,
//! see [`crate::body`]), its limits the stage's travel `[min, max]` mapped the same way,
//! `[min - L, max - L]`; `base` then has a placeholder mass (`1e-6`) as the intermediate links.
//! Without a feed axis `base` is the root.
//!
//! [`to_urdf_spherical`] writes the variant with MuJoCo's `spherical` joint (not in the
//! URDF standard; MuJoCo reads it, Pinocchio does not): the joints of [`crate::io::joints`],
//! the same links, frames and `tip`.

use std::f64::consts::{PI, TAU};
use std::fmt::Write;

use nalgebra::Rotation3;

use crate::io::joints::{self, JointKind, Joints, factors};
use crate::model::rotation::{Mat3, rot_x, rpy_decompose};
use crate::model::{Link, Robot, Vec3};

/// A number in full precision (shortest representation that reads back exactly).
pub(crate) fn num(x: f64) -> String {
    // `+ 0.0` writes -0.0 as 0.0.
    format!("{:?}", x + 0.0)
}

pub(crate) fn vec3(v: &Vec3) -> String {
    format!("{} {} {}", num(v.x), num(v.y), num(v.z))
}

/// `rpy="roll pitch yaw"` of a rotation, `R = Rz(yaw) Ry(pitch) Rx(roll)`.
fn rpy_attr(m: &Mat3) -> String {
    let [r, p, y] = rpy_decompose(m);
    format!("{} {} {}", num(r), num(p), num(y))
}

/// Whether XML 1.0 forbids the character (control characters other than tab, line feed and
/// carriage return, and U+FFFE, U+FFFF).
pub(crate) fn is_xml_forbidden(c: char) -> bool {
    (c < ' ' && !matches!(c, '\t' | '\n' | '\r')) || matches!(c, '\u{FFFE}' | '\u{FFFF}')
}

/// `s` as XML attribute text: specials escaped, characters XML cannot hold replaced by U+FFFD.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Kept through attribute-value normalization, which turns them into spaces.
            '\t' | '\n' | '\r' => out.push_str(&format!("&#{};", u32::from(c))),
            // Characters XML 1.0 does not allow at all, not even as references.
            c if is_xml_forbidden(c) => out.push(char::REPLACEMENT_CHARACTER),
            _ => out.push(c),
        }
    }
    out
}

/// Finite `[lower, upper]` for a revolute joint from a (validated, possibly infinite) limit.
fn finite_limits(limits: Option<[f64; 2]>) -> [f64; 2] {
    match limits {
        None => [-TAU, TAU],
        Some([lo, hi]) => match (lo.is_finite(), hi.is_finite()) {
            (true, true) => [lo, hi],
            (true, false) => [lo, lo + 2.0 * TAU],
            (false, true) => [hi - 2.0 * TAU, hi],
            (false, false) => [-TAU, TAU],
        },
    }
}

/// The rotation that turns the z axis onto `u` (a unit vector).
fn z_onto(u: &Vec3) -> Mat3 {
    Rotation3::rotation_between(&Vec3::z(), u)
        .map(|r| *r.matrix())
        .unwrap_or_else(|| rot_x(PI))
}

fn inertial(out: &mut String, mass: f64, xyz: &Vec3, rpy: &str, diag: [f64; 3]) {
    let [ixx, iyy, izz] = diag.map(num);
    let _ = writeln!(
        out,
        "    <inertial>\n      <origin xyz=\"{}\" rpy=\"{rpy}\"/>\n      <mass value=\"{}\"/>\n      \
         <inertia ixx=\"{ixx}\" ixy=\"0.0\" ixz=\"0.0\" iyy=\"{iyy}\" iyz=\"0.0\" izz=\"{izz}\"/>\n    </inertial>",
        vec3(xyz),
        num(mass),
    );
}

fn massless_link(out: &mut String, name: &str) {
    let _ = writeln!(out, "  <link name=\"{name}\">");
    inertial(out, 1e-6, &Vec3::zeros(), "0 0 0", [1e-9; 3]);
    out.push_str("  </link>\n");
}

/// One URDF joint of an actuator: its name's suffix (`_x`, or nothing for a spherical or
/// fixed joint), type, axis and limits.
struct UrdfJoint {
    suffix: String,
    kind: &'static str,
    axis: Vec3,
    limits: Option<[f64; 2]>,
}

impl Robot {
    /// The body of [`urdf::to_urdf`](crate::io::urdf::to_urdf).
    pub(crate) fn to_urdf(&self, name: &str) -> String {
        self.urdf(name, false)
    }

    /// The body of [`urdf::to_urdf_spherical`](crate::io::urdf::to_urdf_spherical).
    pub(crate) fn to_urdf_spherical(&self, name: &str) -> String {
        self.urdf(name, true)
    }

    fn urdf(&self, name: &str, spherical: bool) -> String {
        let mut out = String::new();
        out.push_str("<?xml version=\"1.0\"?>\n");
        if spherical {
            out.push_str(
                "<!-- Generated by trunk-kinematics. Joint j{i} (spherical) turns link i by \
                 actuator i's rotation; j{i}_{x|y|z} takes the activation angle t_{x|y|z} of \
                 actuator i unchanged; link{i} is link i, tip the end effector. -->\n",
            );
        } else {
            out.push_str(
                "<!-- Generated by trunk-kinematics. Joint j{i}_{x|y|z} takes the activation angle \
                 t_{x|y|z} of actuator i unchanged; link{i} is link i, tip the end effector. -->\n",
            );
            if self.feed().is_some() {
                out.push_str(FEED_COMMENT);
            }
        }
        let _ = writeln!(out, "<robot name=\"{}\">", escape(name));
        if spherical {
            out.push_str("  <mujoco>\n    <compiler fusestatic=\"false\"/>\n  </mujoco>\n");
        }
        match joints::base_travel(self) {
            None => out.push_str("  <link name=\"base\"/>\n"),
            Some([lo, hi]) => feed_joint(&mut out, lo, hi, spherical),
        }

        let mut parent = "base".to_string();
        // Origin of the next joint: the previous link's kinematic line and end face.
        let mut origin = (Vec3::zeros(), Mat3::identity());
        for (index, link) in self.links().iter().enumerate() {
            let i = index + 1;
            let (fixed, chain) = if spherical {
                spherical_chain(self, link)
            } else {
                (Mat3::identity(), revolute_chain(self, link))
            };
            let last = chain.len() - 1;
            for (k, joint) in chain.into_iter().enumerate() {
                let child = if k < last {
                    format!("link{i}{}", joint.suffix)
                } else {
                    format!("link{i}")
                };
                let (xyz, rpy) = if k == 0 {
                    (vec3(&origin.0), rpy_attr(&(origin.1 * fixed)))
                } else {
                    ("0 0 0".to_string(), "0 0 0".to_string())
                };
                let _ = write!(
                    out,
                    "  <joint name=\"j{i}{}\" type=\"{}\">\n    <parent link=\"{parent}\"/>\n    \
                     <child link=\"{child}\"/>\n    <origin xyz=\"{xyz}\" rpy=\"{rpy}\"/>\n",
                    joint.suffix, joint.kind,
                );
                if joint.kind == "revolute" {
                    let _ = writeln!(out, "    <axis xyz=\"{}\"/>", vec3(&joint.axis));
                }
                if let Some([lower, upper]) = joint.limits {
                    let _ = writeln!(
                        out,
                        "    <limit lower=\"{}\" upper=\"{}\" effort=\"1.0\" velocity=\"1.0\"/>",
                        num(lower),
                        num(upper),
                    );
                }
                out.push_str("  </joint>\n");
                if k < last {
                    massless_link(&mut out, &child);
                }
                parent = child;
            }
            link_body(&mut out, i, link.line());
            origin = (
                *link.line(),
                link.end_face().copied().unwrap_or_else(Mat3::identity),
            );
        }
        let _ = writeln!(
            out,
            "  <joint name=\"tip_joint\" type=\"fixed\">\n    <parent link=\"{parent}\"/>\n    \
             <child link=\"tip\"/>\n    <origin xyz=\"{}\" rpy=\"{}\"/>\n  </joint>",
            vec3(&origin.0),
            rpy_attr(&origin.1),
        );
        massless_link(&mut out, "tip");
        out.push_str("</robot>\n");
        out
    }
}

const FEED_COMMENT: &str = "<!-- Prismatic joint feed (position depth - total length) \
                            carries link base, the robot's base, along z from link port. -->\n";

/// The feed axis: the fixed link `port`, then joint `feed` moving `base` along `z` by the
/// base's `z` (`depth - L`) within `[lo, hi]`, a prismatic joint (fixed at `z = lo` when
/// `lo == hi` in the spherical variant, which MuJoCo reads: it refuses an empty range).
fn feed_joint(out: &mut String, lo: f64, hi: f64, spherical: bool) {
    out.push_str("  <link name=\"port\"/>\n");
    if spherical && lo >= hi {
        let _ = writeln!(
            out,
            "  <joint name=\"feed\" type=\"fixed\">\n    <parent link=\"port\"/>\n    \
             <child link=\"base\"/>\n    <origin xyz=\"0 0 {}\" rpy=\"0 0 0\"/>\n  </joint>",
            num(lo)
        );
    } else {
        let _ = writeln!(
            out,
            "  <joint name=\"feed\" type=\"prismatic\">\n    <parent link=\"port\"/>\n    \
             <child link=\"base\"/>\n    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n    \
             <axis xyz=\"0 0 1\"/>\n    <limit lower=\"{}\" upper=\"{}\" effort=\"1.0\" \
             velocity=\"1.0\"/>\n  </joint>",
            num(lo),
            num(hi)
        );
    }
    massless_link(out, "base");
}

/// The three revolute joints of an actuator, every angle a joint (a locked one with
/// `lower == upper`).
fn revolute_chain(robot: &Robot, link: &Link) -> Vec<UrdfJoint> {
    factors(robot, link)
        .into_iter()
        .map(|(axis, sign)| {
            let mut direction = Vec3::zeros();
            direction[axis.index()] = sign;
            UrdfJoint {
                suffix: format!("_{}", axis.letter()),
                kind: "revolute",
                axis: direction,
                limits: Some(finite_limits(link.angle_limits().map(|l| l[axis.index()]))),
            }
        })
        .collect()
}

/// The joints of an actuator in the spherical variant, after its fixed rotation.
fn spherical_chain(robot: &Robot, link: &Link) -> (Mat3, Vec<UrdfJoint>) {
    let plan = joints::plan(robot, link, JointKind::Ball);
    let joint = |suffix: String, kind, axis, limits| UrdfJoint {
        suffix,
        kind,
        axis,
        limits,
    };
    let chain = match plan.joints {
        Joints::Ball => vec![joint(String::new(), "spherical", Vec3::zeros(), None)],
        Joints::Hinges(h) if h.is_empty() => {
            vec![joint(String::new(), "fixed", Vec3::zeros(), None)]
        }
        Joints::Hinges(h) => h
            .into_iter()
            .map(|h| {
                let limits = finite_limits(h.range);
                joint(
                    format!("_{}", h.axis.letter()),
                    "revolute",
                    h.direction,
                    Some(limits),
                )
            })
            .collect(),
    };
    (plan.fixed, chain)
}

/// `link{i}`: a cylinder along the kinematic line, with a placeholder unit mass.
fn link_body(out: &mut String, i: usize, line: &Vec3) {
    let length = line.norm();
    let radius = 0.05 * length;
    let center = line * 0.5;
    let rpy = rpy_attr(&z_onto(&(line / length)));
    let _ = writeln!(out, "  <link name=\"link{i}\">");
    let _ = writeln!(
        out,
        "    <visual>\n      <origin xyz=\"{}\" rpy=\"{rpy}\"/>\n      <geometry>\n        \
         <cylinder radius=\"{}\" length=\"{}\"/>\n      </geometry>\n    </visual>",
        vec3(&center),
        num(radius),
        num(length),
    );
    let across = (3.0 * radius * radius + length * length) / 12.0;
    inertial(
        out,
        1.0,
        &center,
        &rpy,
        [across, across, radius * radius / 2.0],
    );
    out.push_str("  </link>\n");
}

/// The robot as a URDF document named `name` (see [`crate::io::urdf`] for the mapping). The
/// name is escaped; characters XML cannot hold (control characters other than tab and
/// line breaks) become U+FFFD, so that the document is always well-formed.
///
/// ```
/// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
/// let urdf = trunk_kinematics::io::urdf::to_urdf(&robot, "six");
/// assert!(urdf.contains(r#"<robot name="six">"#));
/// assert!(urdf.contains(r#"<joint name="j6_z" type="revolute">"#));
/// // On a feed axis of travel [1, 5] (L = 6): the prismatic joint's limits are depth - L.
/// let fed = robot.with_feed(trunk_kinematics::Feed::with_range(1.0, 5.0)).unwrap();
/// let urdf = trunk_kinematics::io::urdf::to_urdf(&fed, "six");
/// assert!(urdf.contains(r#"<joint name="feed" type="prismatic">"#));
/// assert!(urdf.contains(r#"<limit lower="-5.0" upper="-1.0""#));
/// ```
pub fn to_urdf(robot: &Robot, name: &str) -> String {
    robot.to_urdf(name)
}

/// The robot as a URDF document with MuJoCo's `spherical` joints (an extension of URDF
/// that MuJoCo's URDF reader takes, and Pinocchio's does not): joint `j{i}` of type
/// `spherical` per actuator whose three angles are free, without limits (its position the
/// rotation `R_i^{i-1}`, the quaternion of [`mjcf_qpos`](crate::io::joints::mjcf_qpos) with
/// [`JointKind::Ball`]); an actuator with locked angles as the
/// revolute joints `j{i}_{x|y|z}` of its free angles, the locked ones folded into the
/// origin of the first (see [`crate::io::joints`]; MuJoCo refuses a range with
/// `lower == upper`), a braked one as the fixed joint `j{i}`. Links, frames, visuals and
/// the `tip` are those of [`to_urdf`]; a `<mujoco>` element keeps MuJoCo from
/// fusing the fixed `tip` (and braked links) into their parents.
///
/// ```
/// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
/// let urdf = trunk_kinematics::io::urdf::to_urdf_spherical(&robot, "six");
/// assert!(urdf.contains(r#"<joint name="j6" type="spherical">"#));
/// ```
pub fn to_urdf_spherical(robot: &Robot, name: &str) -> String {
    robot.to_urdf_spherical(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_onto_turns_z_onto_the_direction() {
        for u in [
            Vec3::z(),
            -Vec3::z(),
            Vec3::x(),
            Vec3::new(1.0, -2.0, 0.5).normalize(),
        ] {
            assert!((z_onto(&u) * Vec3::z() - u).norm() < 1e-15, "{u}");
        }
    }

    #[test]
    fn infinite_limits_become_finite() {
        assert_eq!(finite_limits(None), [-TAU, TAU]);
        assert_eq!(finite_limits(Some([-1.0, 2.0])), [-1.0, 2.0]);
        assert_eq!(
            finite_limits(Some([f64::NEG_INFINITY, -20.0])),
            [-20.0 - 2.0 * TAU, -20.0]
        );
        assert_eq!(
            finite_limits(Some([1.0, f64::INFINITY])),
            [1.0, 1.0 + 2.0 * TAU]
        );
        assert_eq!(
            finite_limits(Some([f64::NEG_INFINITY, f64::INFINITY])),
            [-TAU, TAU]
        );
    }

    #[test]
    fn escape_covers_xml_specials() {
        assert_eq!(escape("a<&\"'>b"), "a&lt;&amp;&quot;&apos;&gt;b");
        assert_eq!(
            escape("a\u{0}b\u{1f}\u{FFFF}"),
            "a\u{FFFD}b\u{FFFD}\u{FFFD}"
        );
        assert_eq!(escape("a\tb\n"), "a&#9;b&#10;");
    }
}

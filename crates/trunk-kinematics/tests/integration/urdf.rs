//! URDF export: parse the document back and run an independent URDF forward kinematics
//! (`parent * origin * Rot(axis, q)` per joint, nalgebra's own rotations) against `Robot::fk`.

use std::collections::{HashMap, HashSet};

use crate::common::*;
use nalgebra::{Isometry3, Rotation3, Unit, UnitQuaternion, Vector3};
use proptest::prelude::*;
use trunk_kinematics::{Link, Robot, Vec3};

struct Joint {
    name: String,
    kind: String,
    parent: String,
    origin: Isometry3<f64>,
    axis: Vector3<f64>,
    limits: Option<(f64, f64)>,
}

struct Urdf {
    name: String,
    links: HashSet<String>,
    /// Joints by child link.
    joints: HashMap<String, Joint>,
}

fn child<'a, 'input>(
    node: roxmltree::Node<'a, 'input>,
    tag: &str,
) -> Option<roxmltree::Node<'a, 'input>> {
    node.children().find(|c| c.has_tag_name(tag))
}

fn parse(text: &str) -> Urdf {
    let doc = roxmltree::Document::parse(text).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "robot");
    let mut links = HashSet::new();
    let mut joints = HashMap::new();
    for node in root.children().filter(|n| n.is_element()) {
        match node.tag_name().name() {
            "link" => {
                let name = node.attribute("name").unwrap().to_string();
                assert!(links.insert(name.clone()), "duplicate link {name}");
            }
            "joint" => {
                let link_of = |tag| {
                    child(node, tag)
                        .unwrap()
                        .attribute("link")
                        .unwrap()
                        .to_string()
                };
                let limits = child(node, "limit").map(|l| {
                    let get = |a| l.attribute(a).unwrap().parse::<f64>().unwrap();
                    assert!(get("effort") > 0.0 && get("velocity") > 0.0);
                    (get("lower"), get("upper"))
                });
                let joint = Joint {
                    name: node.attribute("name").unwrap().to_string(),
                    kind: node.attribute("type").unwrap().to_string(),
                    parent: link_of("parent"),
                    origin: origin(child(node, "origin")),
                    axis: child(node, "axis")
                        .map(|a| vector(a.attribute("xyz").unwrap()))
                        .unwrap_or(Vector3::x()),
                    limits,
                };
                let previous = joints.insert(link_of("child"), joint);
                assert!(previous.is_none(), "a link with two parent joints");
            }
            other => panic!("unexpected element {other}"),
        }
    }
    Urdf {
        name: root.attribute("name").unwrap().to_string(),
        links,
        joints,
    }
}

impl Urdf {
    /// Frame of `link` in `base` for the activation angles, joint `j{i}_{a}` taking `t_a` of
    /// actuator i; every joint on the way is checked.
    fn frame(&self, link: &str, angles: &[[f64; 3]]) -> Isometry3<f64> {
        let mut chain = vec![];
        let mut at = link;
        while at != "base" {
            let joint = &self.joints[at];
            chain.push(joint);
            at = &joint.parent;
        }
        let mut frame = Isometry3::identity();
        for joint in chain.into_iter().rev() {
            frame *= joint.origin;
            match joint.kind.as_str() {
                "fixed" => {}
                "revolute" => {
                    let (i, axis) = joint.name[1..].split_once('_').unwrap();
                    let i: usize = i.parse().unwrap();
                    let a = ["x", "y", "z"].iter().position(|l| *l == axis).unwrap();
                    let q = angles[i - 1][a];
                    let axis = Unit::new_normalize(joint.axis);
                    frame *=
                        UnitQuaternion::from_rotation_matrix(&Rotation3::from_axis_angle(&axis, q));
                }
                other => panic!("unexpected joint type {other}"),
            }
        }
        frame
    }
}

fn check(robot: &Robot, angles: &[[f64; 3]]) -> Result<(), TestCaseError> {
    let text = trunk_kinematics::io::urdf::to_urdf(robot, "trunk");
    let urdf = parse(&text);
    prop_assert_eq!(&urdf.name, "trunk");
    let n = robot.len();
    // Structure: base, three revolute joints per actuator, massless links, link{i}, tip.
    prop_assert_eq!(urdf.links.len(), 3 * n + 2);
    prop_assert_eq!(urdf.joints.len(), 3 * n + 1);
    prop_assert!(urdf.links.contains("base") && urdf.links.contains("tip"));
    for (child, joint) in &urdf.joints {
        prop_assert!(urdf.links.contains(child) && urdf.links.contains(&joint.parent));
    }
    for (i, link) in robot.links().iter().enumerate() {
        for (a, letter) in ["x", "y", "z"].iter().enumerate() {
            let name = format!("j{}_{letter}", i + 1);
            let joint = urdf.joints.values().find(|j| j.name == name);
            let joint = joint.ok_or_else(|| TestCaseError::fail(format!("no joint {name}")))?;
            prop_assert_eq!(&joint.kind, "revolute");
            let (lo, hi) = joint.limits.unwrap();
            match link.angle_limits() {
                Some(l) => prop_assert_eq!((lo, hi), (l[a][0], l[a][1])),
                None => prop_assert_eq!((lo, hi), (-std::f64::consts::TAU, std::f64::consts::TAU)),
            }
        }
    }

    let pose = robot.fk(angles).unwrap();
    let tol = 1e-12 * robot.total_length();
    for i in 0..n {
        let frame = urdf.frame(&format!("link{}", i + 1), angles);
        let at: Vec3 = frame.translation.vector;
        prop_assert!(
            (at - pose.positions[i]).norm() < tol,
            "link{} at {} vs {}",
            i + 1,
            at,
            pose.positions[i]
        );
    }
    let tip = urdf.frame("tip", angles);
    let end = pose.end();
    prop_assert!(
        (tip.translation.vector - end).norm() < tol,
        "tip {} vs fk {}",
        tip.translation.vector,
        end
    );
    let rotation = tip.rotation.to_rotation_matrix().into_inner();
    prop_assert!((rotation - pose.rotations[n - 1]).abs().max() < 1e-12);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(192))]

    #[test]
    fn urdf_fk_matches_robot_fk((robot, angles, _) in arb_problem(8)) {
        check(&robot, &angles)?;
    }

    #[test]
    fn urdf_with_limits_matches_robot_fk(
        (robot, angles, _) in arb_problem(5),
        lims in prop::array::uniform3((-4.0f64..0.0, 0.0f64..4.0)),
    ) {
        let links = robot.links().iter().cloned()
            .map(|l| l.with_angle_limits(lims.map(|(lo, hi)| [lo, hi])))
            .collect();
        let robot = Robot::with_order(links, robot.order()).unwrap();
        check(&robot, &angles)?;
    }
}

#[test]
fn table2_robot_with_paper_angles() {
    // Paper Table 2, row 2: both links at (30, 30, 30) degrees; link 1 inverse.
    let robot = Robot::new(vec![
        Link::straight(300f64.sqrt()).with_action(trunk_kinematics::Action::Inverse),
        Link::straight(675f64.sqrt()),
    ])
    .unwrap();
    let t = 30f64.to_radians();
    check(&robot, &[[t, t, t], [t, t, t]]).unwrap();
}

#[test]
fn joint_order_follows_the_action() {
    let robot = Robot::with_order(
        vec![
            Link::straight(1.0),
            Link::straight(1.0).with_action(trunk_kinematics::Action::Inverse),
        ],
        "yzx".parse().unwrap(),
    )
    .unwrap();
    let text = trunk_kinematics::io::urdf::to_urdf(&robot, "r");
    let position = |name: &str| text.find(&format!("<joint name=\"{name}\"")).unwrap();
    // Direct, order y-z-x: A = Rx Rz Ry, so x nearest the parent; inverse: y first, negated.
    assert!(position("j1_x") < position("j1_z") && position("j1_z") < position("j1_y"));
    assert!(position("j2_y") < position("j2_z") && position("j2_z") < position("j2_x"));
    let j2_y = &text[position("j2_y")..];
    assert!(j2_y[..j2_y.find("</joint>").unwrap()].contains("<axis xyz=\"0.0 -1.0 0.0\"/>"));
}

#[test]
fn infinite_limits_and_odd_names_still_give_valid_urdf() {
    let lims = [
        [f64::NEG_INFINITY, 1.0],
        [-1.0, f64::INFINITY],
        [f64::NEG_INFINITY, f64::INFINITY],
    ];
    let robot = Robot::new(vec![
        Link::straight(1e-2).with_angle_limits(lims),
        Link::curved(Vec3::new(0.0, 0.0, -2.0)).with_end_face(rotation([
            0.0,
            std::f64::consts::FRAC_PI_2,
            0.3,
        ])),
        Link::curved(Vec3::new(1e6, 0.0, 0.0)),
    ])
    .unwrap();
    let text = trunk_kinematics::io::urdf::to_urdf(&robot, "a<&\"b'>--c");
    let lower = text.to_ascii_lowercase();
    assert!(!lower.contains("inf") && !lower.contains("nan"), "{text}");
    let urdf = parse(&text);
    assert_eq!(urdf.name, "a<&\"b'>--c");
    let angles = [[0.3, -0.2, 0.1], [1.0, 2.0, 3.0], [-0.5, 0.5, 0.0]];
    let tip = urdf.frame("tip", &angles).translation.vector;
    let end = robot.fk(&angles).unwrap().end();
    assert!(
        (tip - end).norm() < 1e-12 * robot.total_length(),
        "{tip} vs {end}"
    );
}

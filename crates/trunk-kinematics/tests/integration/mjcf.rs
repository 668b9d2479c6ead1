//! MJCF export: parse the document back and run an independent MuJoCo-style forward kinematics
//! (each body `parent * (pos, quat)`, then its joints in order: a hinge `Rot(axis, qpos)`, a
//! ball the quaternion `qpos`) against `Robot::fk`, with `qpos` from `io::joints::mjcf_qpos`; the
//! joints' names, kinds, axes and ranges against the robot's activation angles and limits.
//! Also the spherical URDF variant, its spherical joint turned by the local rotation built
//! from elementary rotations.

use crate::common::*;
use nalgebra::{Isometry3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};
use proptest::prelude::*;
use trunk_kinematics::io::joints::JointKind;
use trunk_kinematics::{Action, Axis, Link, Mat3, Robot, Vec3};

fn unit_quaternion(v: &[f64]) -> UnitQuaternion<f64> {
    assert_eq!(v.len(), 4, "{v:?}");
    UnitQuaternion::from_quaternion(Quaternion::new(v[0], v[1], v[2], v[3]))
}

#[derive(Debug)]
struct Joint {
    name: String,
    kind: String,
    axis: Vector3<f64>,
    range: Option<(f64, f64)>,
}

#[derive(Debug)]
struct Body {
    name: String,
    place: Isometry3<f64>,
    joints: Vec<Joint>,
    /// `fromto` of its capsule and the radius.
    capsule: (Vec<f64>, f64),
    /// The `tip` site's placement, in the body that has it.
    tip: Option<Isometry3<f64>>,
}

fn place(node: roxmltree::Node) -> Isometry3<f64> {
    let pos = node.attribute("pos").map(vector).unwrap_or_default();
    let quat = node
        .attribute("quat")
        .map(|q| unit_quaternion(&numbers(q)))
        .unwrap_or_else(UnitQuaternion::identity);
    Isometry3::from_parts(Translation3::from(pos), quat)
}

/// The bodies from the world body down, each the child of the one before (the chain).
fn parse(text: &str) -> (String, Vec<Body>) {
    let doc = roxmltree::Document::parse(text).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "mujoco");
    let compiler = root
        .children()
        .find(|c| c.has_tag_name("compiler"))
        .unwrap();
    assert_eq!(compiler.attribute("angle"), Some("radian"));
    let world = root
        .children()
        .find(|c| c.has_tag_name("worldbody"))
        .unwrap();
    let mut bodies = vec![];
    let mut at = world;
    loop {
        let inner: Vec<_> = at.children().filter(|c| c.has_tag_name("body")).collect();
        assert!(inner.len() <= 1, "a chain has one child body");
        let Some(node) = inner.first().copied() else {
            break;
        };
        let mut joints = vec![];
        let mut capsule = None;
        let mut tip = None;
        for c in node.children().filter(|c| c.is_element()) {
            match c.tag_name().name() {
                "joint" => {
                    let range = c.attribute("range").map(|r| {
                        let v = numbers(r);
                        assert_eq!(c.attribute("limited"), Some("true"));
                        (v[0], v[1])
                    });
                    joints.push(Joint {
                        name: c.attribute("name").unwrap().to_string(),
                        kind: c.attribute("type").unwrap().to_string(),
                        axis: c.attribute("axis").map(vector).unwrap_or_default(),
                        range,
                    });
                }
                "geom" => {
                    assert_eq!(c.attribute("type"), Some("capsule"));
                    assert!(capsule.is_none(), "one geom a link");
                    let size = numbers(c.attribute("size").unwrap());
                    capsule = Some((numbers(c.attribute("fromto").unwrap()), size[0]));
                }
                "site" => {
                    assert_eq!(c.attribute("name"), Some("tip"));
                    tip = Some(place(c));
                }
                "body" => {}
                other => panic!("unexpected element {other}"),
            }
        }
        bodies.push(Body {
            name: node.attribute("name").unwrap().to_string(),
            place: place(node),
            joints,
            capsule: capsule.expect("a capsule"),
            tip,
        });
        at = node;
    }
    (root.attribute("model").unwrap().to_string(), bodies)
}

/// Body frames and the tip's frame for `qpos`, as MuJoCo composes them.
fn frames(bodies: &[Body], qpos: &[f64]) -> (Vec<Isometry3<f64>>, Isometry3<f64>) {
    let mut frame = Isometry3::identity();
    let mut q = qpos.iter().copied();
    let mut out = vec![];
    let mut tip = None;
    for body in bodies {
        frame *= body.place;
        for joint in &body.joints {
            let turn = match joint.kind.as_str() {
                "hinge" => UnitQuaternion::from_axis_angle(
                    &Unit::new_normalize(joint.axis),
                    q.next().unwrap(),
                ),
                "ball" => {
                    let v: Vec<f64> = q.by_ref().take(4).collect();
                    unit_quaternion(&v)
                }
                other => panic!("unexpected joint type {other}"),
            };
            frame *= turn;
        }
        out.push(frame);
        if let Some(t) = body.tip {
            tip = Some(frame * t);
        }
    }
    assert!(q.next().is_none(), "qpos longer than the joints");
    (out, tip.expect("a tip site"))
}

/// The local rotation of link `i` from elementary rotations (the design page's definition).
fn local(robot: &Robot, i: usize, t: &[f64; 3]) -> Mat3 {
    let mut a = Mat3::identity();
    for axis in robot.order().axes() {
        let h = h_rot(axis.index(), t[axis.index()]);
        a = h.fixed_view::<3, 3>(0, 0) * a;
    }
    match robot.links()[i].action() {
        Action::Direct => a,
        Action::Inverse => a.transpose(),
    }
}

fn check(robot: &Robot, angles: &[[f64; 3]], kind: JointKind) -> Result<(), TestCaseError> {
    let n = robot.len();
    let text = trunk_kinematics::io::mjcf::to_mjcf(robot, "trunk", kind);
    let (model, bodies) = parse(&text);
    prop_assert_eq!(model, "trunk");
    prop_assert_eq!(bodies.len(), n);
    let mut nq = 0;
    for (i, (body, link)) in bodies.iter().zip(robot.links()).enumerate() {
        prop_assert_eq!(&body.name, &format!("link{}", i + 1));
        let locked = link.locked_axes();
        let free: Vec<Axis> = Axis::ALL
            .into_iter()
            .filter(|a| locked[a.index()].is_none())
            .collect();
        if kind == JointKind::Ball && free.len() == 3 {
            prop_assert_eq!(body.joints.len(), 1);
            prop_assert_eq!(&body.joints[0].name, &format!("j{}", i + 1));
            prop_assert_eq!(&body.joints[0].kind, "ball");
            prop_assert_eq!(body.joints[0].range, None);
            nq += 4;
            continue;
        }
        // One hinge per free angle, named by its axis, the range its limits.
        prop_assert_eq!(body.joints.len(), free.len());
        let mut names: Vec<&str> = body.joints.iter().map(|j| j.name.as_str()).collect();
        names.sort();
        let mut want: Vec<String> = free
            .iter()
            .map(|a| format!("j{}_{}", i + 1, a.letter()))
            .collect();
        want.sort();
        prop_assert_eq!(names, want);
        for joint in &body.joints {
            prop_assert_eq!(&joint.kind, "hinge");
            prop_assert!((joint.axis.norm() - 1.0).abs() < 1e-15);
            let a = ["x", "y", "z"]
                .iter()
                .position(|l| joint.name.ends_with(&format!("_{l}")))
                .unwrap();
            match link.angle_limits().map(|l| l[a]) {
                Some([lo, hi]) if lo.is_finite() && hi.is_finite() => {
                    prop_assert_eq!(joint.range, Some((lo, hi)));
                    prop_assert!(lo < hi);
                }
                Some([lo, hi]) if lo.is_finite() || hi.is_finite() => {
                    let (l, h) = joint.range.unwrap();
                    prop_assert!(l == lo || h == hi);
                    prop_assert!((h - l - 4.0 * std::f64::consts::PI).abs() < 1e-12);
                }
                _ => prop_assert_eq!(joint.range, None),
            }
        }
        nq += free.len();
    }
    prop_assert_eq!(trunk_kinematics::io::joints::mjcf_nq(robot, kind), nq);

    let qpos = trunk_kinematics::io::joints::mjcf_qpos(robot, angles, kind).unwrap();
    prop_assert_eq!(qpos.len(), nq);
    let (got, tip) = frames(&bodies, &qpos);
    let pose = robot.fk(angles).unwrap();
    let reference = reference_positions(robot, angles);
    let tol = 1e-12 * robot.total_length();
    let mut frame = Mat3::identity();
    for i in 0..n {
        // Body i: at the link's start, turned by the actuator, before its own end face.
        let turned = frame * local(robot, i, &angles[i]);
        let body = &got[i];
        prop_assert!(
            (body.translation.vector - reference[i]).norm() < tol,
            "link{} at {} vs {}",
            i + 1,
            body.translation.vector,
            reference[i]
        );
        let r = body.rotation.to_rotation_matrix().into_inner();
        prop_assert!((r - turned).abs().max() < 1e-12, "link{} turned", i + 1);
        frame = match robot.links()[i].end_face() {
            Some(e) => turned * e,
            None => turned,
        };
    }
    prop_assert!((tip.translation.vector - reference[n]).norm() < tol);
    prop_assert!((tip.translation.vector - pose.end()).norm() < tol);
    let r = tip.rotation.to_rotation_matrix().into_inner();
    prop_assert!((r - pose.rotations[n - 1]).abs().max() < 1e-12);
    prop_assert!((r - frame).abs().max() < 1e-12);

    // Capsules along the kinematic lines, none touching the link after next when straight.
    for (i, (body, link)) in bodies.iter().zip(robot.links()).enumerate() {
        let (fromto, radius) = &body.capsule;
        prop_assert_eq!(&fromto[..3], &[0.0; 3]);
        prop_assert_eq!(Vec3::new(fromto[3], fromto[4], fromto[5]), *link.line());
        prop_assert!(*radius > 0.0 && *radius <= 0.05 * link.length());
        if i + 2 < n {
            let next = robot.links()[i + 1].length();
            prop_assert!(radius + bodies[i + 2].capsule.1 < next);
        }
    }
    Ok(())
}

/// Angles with every locked angle at its value.
fn at_locks(robot: &Robot, angles: &[[f64; 3]]) -> Vec<[f64; 3]> {
    robot
        .links()
        .iter()
        .zip(angles)
        .map(|(link, t)| {
            let mut t = *t;
            for (k, v) in link.locked_axes().into_iter().enumerate() {
                if let Some(v) = v {
                    t[k] = v;
                }
            }
            t
        })
        .collect()
}

prop_compose! {
    /// A robot of random links with random limits, locks and brakes on some of them.
    fn arb_constrained()(
        (robot, angles, _) in arb_problem(7),
        seeds in prop::collection::vec((0u8..8, prop::array::uniform3(-2.0f64..2.0), 0u8..4), 7),
    ) -> (Robot, Vec<[f64; 3]>) {
        let links: Vec<Link> = robot.links().iter().zip(&seeds).map(|(link, (mask, v, limits))| {
            let mut link = link.clone();
            let inf = f64::INFINITY;
            link = match limits {
                0 => link,
                1 => link.with_angle_limits([[-2.5, 2.5], [-1.0, 3.0], [-3.0, 0.5]]),
                2 => link.with_angle_limits([[-inf, 2.5], [-1.0, inf], [-inf, inf]]),
                _ => link.with_bend_limit(1.0),
            };
            for axis in Axis::ALL {
                if mask & (1 << axis.index()) != 0 {
                    link = link.with_locked_axis(axis, v[axis.index()].clamp(-0.5, 0.5));
                }
            }
            link
        }).collect();
        let robot = Robot::with_order(links, robot.order()).unwrap();
        let angles = at_locks(&robot, &angles);
        (robot, angles)
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(160))]

    #[test]
    fn mjcf_fk_matches_robot_fk((robot, angles, _) in arb_problem(8)) {
        check(&robot, &angles, JointKind::Ball)?;
        check(&robot, &angles, JointKind::Hinge)?;
    }

    #[test]
    fn mjcf_of_constrained_robots_matches_robot_fk((robot, angles) in arb_constrained()) {
        check(&robot, &angles, JointKind::Ball)?;
        check(&robot, &angles, JointKind::Hinge)?;
    }

    #[test]
    fn spherical_urdf_matches_robot_fk((robot, angles) in arb_constrained()) {
        check_spherical_urdf(&robot, &angles)?;
    }
}

#[test]
fn hinge_qpos_follows_the_joint_order_of_each_action() {
    let robot = Robot::with_order(
        vec![
            Link::straight(1.0),
            Link::straight(1.0).with_action(Action::Inverse),
        ],
        "yzx".parse().unwrap(),
    )
    .unwrap();
    let text = trunk_kinematics::io::mjcf::to_mjcf(&robot, "r", JointKind::Hinge);
    let at = |name: &str| text.find(&format!("<joint name=\"{name}\"")).unwrap();
    // Direct y-z-x: A = Rx Rz Ry, x nearest the parent; inverse: y first, about -y.
    assert!(at("j1_x") < at("j1_z") && at("j1_z") < at("j1_y"));
    assert!(at("j2_y") < at("j2_z") && at("j2_z") < at("j2_x"));
    assert!(text.contains(r#"<joint name="j2_y" type="hinge" axis="0.0 -1.0 0.0"/>"#));
    let qpos = trunk_kinematics::io::joints::mjcf_qpos(
        &robot,
        &[[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]],
        JointKind::Hinge,
    )
    .unwrap();
    assert_eq!(qpos, [0.1, 0.3, 0.2, 0.5, 0.6, 0.4]);
}

#[test]
fn locked_angles_have_no_joint_and_must_be_at_their_value() {
    let robot = Robot::straight(&[1.0; 3], Action::Direct)
        .unwrap()
        .with_two_dof(&[0], 0.25)
        .unwrap()
        .with_brakes(&[(2, [0.1, 0.2, 0.3])])
        .unwrap();
    for kind in [JointKind::Ball, JointKind::Hinge] {
        let text = trunk_kinematics::io::mjcf::to_mjcf(&robot, "r", kind);
        assert!(!text.contains("j1_z") && text.contains("j1_x") && text.contains("j1_y"));
        assert!(!text.contains("\"j3"), "{text}");
        assert_eq!(
            text.contains(r#"<joint name="j2" type="ball"/>"#),
            kind == JointKind::Ball
        );
    }
    assert_eq!(
        trunk_kinematics::io::joints::mjcf_nq(&robot, JointKind::Ball),
        2 + 4
    );
    assert_eq!(
        trunk_kinematics::io::joints::mjcf_nq(&robot, JointKind::Hinge),
        2 + 3
    );
    let mut angles = [[0.5, -0.5, 0.25], [0.0; 3], [0.1, 0.2, 0.3]];
    assert!(trunk_kinematics::io::joints::mjcf_qpos(&robot, &angles, JointKind::Hinge).is_ok());
    angles[2][1] = 0.0;
    let err =
        trunk_kinematics::io::joints::mjcf_qpos(&robot, &angles, JointKind::Ball).unwrap_err();
    assert_eq!(
        err.to_string(),
        "angles: link 3: ty is locked at 0.2, got 0 (a locked angle has no joint in the model)"
    );
    // Batches: whole configurations only, the bad one named.
    let mut batch = vec![[0.5, -0.5, 0.25], [0.0; 3], [0.1, 0.2, 0.3]];
    batch.extend(angles);
    let err =
        trunk_kinematics::io::joints::mjcf_qpos_batch(&robot, &batch, JointKind::Ball).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("angles: configuration 1: link 3"),
        "{err}"
    );
    let err = trunk_kinematics::io::joints::mjcf_qpos_batch(&robot, &batch[..4], JointKind::Ball)
        .unwrap_err();
    assert!(
        err.to_string()
            .contains("whole number of configurations of 3 rows"),
        "{err}"
    );
    let err = trunk_kinematics::io::joints::mjcf_qpos(
        &robot,
        &[[f64::NAN, 0.0, 0.25], [0.0; 3], [0.1, 0.2, 0.3]],
        JointKind::Ball,
    )
    .unwrap_err();
    assert!(
        err.to_string().starts_with("angles: value at row 0"),
        "{err}"
    );
}

#[test]
fn batches_are_their_configurations_in_turn() {
    let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    let a = trunk_kinematics::data::table1_angles();
    let b: Vec<[f64; 3]> = a.iter().map(|t| t.map(|v| -0.5 * v + 0.1)).collect();
    for kind in [JointKind::Ball, JointKind::Hinge] {
        let both = trunk_kinematics::io::joints::mjcf_qpos_batch(
            &robot,
            &[a.as_slice(), &b].concat(),
            kind,
        )
        .unwrap();
        let nq = trunk_kinematics::io::joints::mjcf_nq(&robot, kind);
        assert_eq!(
            both[..nq],
            trunk_kinematics::io::joints::mjcf_qpos(&robot, &a, kind).unwrap()
        );
        assert_eq!(
            both[nq..],
            trunk_kinematics::io::joints::mjcf_qpos(&robot, &b, kind).unwrap()
        );
    }
}

#[test]
fn names_and_units_are_well_formed() {
    let robot = Robot::straight(&[1.0, 2.0], Action::Direct)
        .unwrap()
        .with_units("m--m-");
    let text = trunk_kinematics::io::mjcf::to_mjcf(&robot, "a<&\"b'>--c\u{1}", JointKind::Ball);
    let (name, bodies) = parse(&text);
    assert_eq!(name, "a<&\"b'>--c\u{FFFD}");
    assert_eq!(bodies.len(), 2);
    assert!(text.contains("Lengths in m- -m-. -->"), "{text}");
}

// --- the spherical URDF ---------------------------------------------------------------------

fn check_spherical_urdf(robot: &Robot, angles: &[[f64; 3]]) -> Result<(), TestCaseError> {
    let text = trunk_kinematics::io::urdf::to_urdf_spherical(robot, "trunk");
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    let root = doc.root_element();
    let child = |node: roxmltree::Node, tag: &str| {
        node.children()
            .find(|c| c.has_tag_name(tag))
            .and_then(|c| c.attribute("link"))
            .unwrap()
            .to_string()
    };
    let joints: Vec<_> = root
        .children()
        .filter(|c| c.has_tag_name("joint"))
        .collect();
    let n = robot.len();
    let mut frame = Isometry3::identity();
    let mut parent = "base".to_string();
    let mut k = 0;
    let pose = robot.fk(angles).unwrap();
    let tol = 1e-12 * robot.total_length();
    for (i, link) in robot.links().iter().enumerate() {
        let free = link.free_axes();
        let count = match free {
            3 => 1,
            0 => 1,
            m => m,
        };
        for joint in &joints[k..k + count] {
            prop_assert_eq!(child(*joint, "parent"), parent.clone());
            frame *= origin(joint.children().find(|c| c.has_tag_name("origin")));
            let name = joint.attribute("name").unwrap();
            match joint.attribute("type").unwrap() {
                "spherical" => {
                    prop_assert_eq!(free, 3);
                    prop_assert_eq!(name, format!("j{}", i + 1));
                    let r = local(robot, i, &angles[i]);
                    frame *= UnitQuaternion::from_matrix(&r);
                }
                "fixed" => {
                    prop_assert_eq!(free, 0);
                    prop_assert_eq!(name, format!("j{}", i + 1));
                }
                "revolute" => {
                    let (_, letter) = name.split_once('_').unwrap();
                    let a = ["x", "y", "z"].iter().position(|l| *l == letter).unwrap();
                    prop_assert!(link.locked_axes()[a].is_none());
                    let axis = joint.children().find(|c| c.has_tag_name("axis")).unwrap();
                    let axis = Unit::new_normalize(vector(axis.attribute("xyz").unwrap()));
                    let limit = joint.children().find(|c| c.has_tag_name("limit")).unwrap();
                    let lower: f64 = limit.attribute("lower").unwrap().parse().unwrap();
                    let upper: f64 = limit.attribute("upper").unwrap().parse().unwrap();
                    prop_assert!(lower < upper);
                    frame *= UnitQuaternion::from_axis_angle(&axis, angles[i][a]);
                }
                other => panic!("unexpected joint type {other}"),
            }
            parent = child(*joint, "child");
        }
        k += count;
        prop_assert_eq!(&parent, &format!("link{}", i + 1));
        prop_assert!((frame.translation.vector - pose.positions[i]).norm() < tol);
    }
    let tip = joints[k];
    prop_assert_eq!(tip.attribute("name"), Some("tip_joint"));
    prop_assert_eq!(joints.len(), k + 1);
    frame *= origin(tip.children().find(|c| c.has_tag_name("origin")));
    prop_assert!((frame.translation.vector - pose.end()).norm() < tol);
    let r = frame.rotation.to_rotation_matrix().into_inner();
    prop_assert!((r - pose.rotations[n - 1]).abs().max() < 1e-12);
    Ok(())
}

#[test]
fn revolute_urdf_is_unchanged_by_the_spherical_variant() {
    let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    let revolute = trunk_kinematics::io::urdf::to_urdf(&robot, "six");
    assert_eq!(revolute.matches("type=\"revolute\"").count(), 18);
    assert!(!revolute.contains("spherical") && !revolute.contains("<mujoco>"));
    let spherical = trunk_kinematics::io::urdf::to_urdf_spherical(&robot, "six");
    assert_eq!(spherical.matches("type=\"spherical\"").count(), 6);
    assert!(!spherical.contains("revolute") && spherical.contains("fusestatic=\"false\""));
}

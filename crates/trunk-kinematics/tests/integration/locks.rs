//! Locked axes, 2-DOF actuators and braked joints: one representation (an angle range with
//! `lo == hi`), its getters, its checks, and its robot files.

use crate::common::*;
use proptest::prelude::*;
use trunk_kinematics::{Action, ActivationOrder, Axis, Error, Link, Robot};

const INF: f64 = f64::INFINITY;
const AXES: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

#[test]
fn a_lock_is_an_angle_range_with_equal_bounds() {
    let link = Link::straight(1.0).with_locked_axis(Axis::Y, 0.3);
    assert_eq!(
        link.angle_limits(),
        Some(&[[-INF, INF], [0.3, 0.3], [-INF, INF]])
    );
    assert_eq!(link.locked_axes(), [None, Some(0.3), None]);
    assert_eq!((link.free_axes(), link.is_braked()), (2, false));
    // Other limits are kept; a later lock replaces the range of its axis only.
    let link = Link::straight(1.0)
        .with_angle_limits([[-1.0, 1.0], [-2.0, 2.0], [0.5, 0.5]])
        .with_locked_axis(Axis::X, -0.25);
    assert_eq!(
        link.angle_limits(),
        Some(&[[-0.25, -0.25], [-2.0, 2.0], [0.5, 0.5]])
    );
    assert_eq!(link.locked_axes(), [Some(-0.25), None, Some(0.5)]);
    assert_eq!(link.free_axes(), 1);
    // The same thing written as angle limits is the same link.
    assert_eq!(
        Link::straight(1.0).with_locked_axis(Axis::Z, 0.0),
        Link::straight(1.0).with_angle_limits([[-INF, INF], [-INF, INF], [0.0, 0.0]])
    );
    let braked = Link::straight(1.0).with_brake([0.1, 0.2, 0.3]);
    assert!(braked.is_braked());
    assert_eq!(braked.free_axes(), 0);
    assert_eq!(
        braked,
        Link::straight(1.0)
            .with_locked_axis(Axis::X, 0.1)
            .with_locked_axis(Axis::Y, 0.2)
            .with_locked_axis(Axis::Z, 0.3)
    );
    let free = Link::straight(1.0);
    assert_eq!((free.locked_axes(), free.free_axes()), ([None; 3], 3));
}

#[test]
fn two_dof_locks_the_last_axis_of_the_order() {
    for (order, axis) in [("xyz", Axis::Z), ("zyx", Axis::X), ("xzy", Axis::Y)] {
        let order: ActivationOrder = order.parse().unwrap();
        let links = vec![Link::straight(1.0).with_angle_limits([[-0.8, 0.8]; 3]); 3];
        let robot = Robot::with_order(links, order)
            .unwrap()
            .with_name("r")
            .with_units("mm")
            .with_two_dof(&[0, 2], 0.0)
            .unwrap();
        assert_eq!(trunk_kinematics::model::two_dof_axis(&robot), axis);
        assert_eq!((robot.name(), robot.units()), (Some("r"), Some("mm")));
        let mut expected = [None; 3];
        expected[axis.index()] = Some(0.0);
        assert_eq!(robot.links()[0].locked_axes(), expected);
        assert_eq!(robot.links()[1].locked_axes(), [None; 3]);
        assert_eq!(robot.links()[2].locked_axes(), expected);
        let other = (axis.index() + 1) % 3;
        assert_eq!(robot.links()[2].angle_limits().unwrap()[other], [-0.8, 0.8]);
        assert_eq!(trunk_kinematics::model::free_angles(&robot), 7);
    }
    let robot = Robot::straight(&[1.0; 2], Action::Direct).unwrap();
    let err = robot.clone().with_two_dof(&[2], 0.0).unwrap_err();
    assert!(
        matches!(err, Error::InvalidArgument { name: "links", .. }),
        "{err}"
    );
    for bad in [f64::NAN, INF, -INF] {
        let err = robot.clone().with_two_dof(&[1], bad).unwrap_err();
        assert!(matches!(err, Error::InvalidLimit { link: 2, .. }), "{err}");
        assert!(err.to_string().contains("must be finite"), "{err}");
    }
}

#[test]
fn lock_values_must_be_finite() {
    for bad in [f64::NAN, INF, -INF] {
        let err = Robot::new(vec![
            Link::straight(1.0),
            Link::straight(1.0).with_locked_axis(Axis::Y, bad),
        ])
        .unwrap_err();
        assert!(matches!(err, Error::InvalidLimit { link: 2, .. }), "{err}");
        assert!(err.to_string().contains("ty is locked at"), "{err}");
        let err = Robot::new(vec![Link::straight(1.0).with_brake([0.0, 0.0, bad])]).unwrap_err();
        assert!(err.to_string().contains("tz is locked at"), "{err}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The FK of a chain with braked joints is the FK of their brake angles (checked against
    /// the independent product of 4x4 matrices).
    #[test]
    fn fk_of_braked_links_is_fk_of_their_angles(
        robot in (2usize..=6).prop_flat_map(|n| (
            prop::collection::vec(arb_link(), n),
            arb_order(),
        )),
        angles in arb_angles(6),
        braked in prop::collection::vec(any::<bool>(), 6),
    ) {
        let (links, order) = robot;
        let n = links.len();
        let angles = &angles[..n];
        let links = links
            .into_iter()
            .zip(angles)
            .zip(&braked)
            .map(|((l, t), &b)| if b { l.with_brake(*t) } else { l })
            .collect();
        let robot = Robot::with_order(links, order).unwrap();
        for (link, (t, &b)) in robot.links().iter().zip(angles.iter().zip(&braked)) {
            prop_assert_eq!(link.is_braked(), b);
            if b {
                prop_assert_eq!(link.locked_axes(), t.map(Some));
            }
        }
        let pose = robot.fk(angles).unwrap();
        let reference = reference_positions(&robot, angles);
        let scale = robot.total_length();
        for (p, q) in pose.positions.iter().zip(&reference) {
            prop_assert!((p - q).norm() <= 1e-12 * scale, "{p} vs {q}");
        }
    }
}

/// A link with random limits, locks and brakes.
fn arb_locked_link() -> impl Strategy<Value = Link> {
    (
        arb_link(),
        prop::option::of(prop::array::uniform3((-4.0f64..0.0, 0.0f64..4.0))),
        prop::array::uniform3(prop::option::of(-4.0f64..4.0)),
        prop::option::of(prop::array::uniform3(-4.0f64..4.0)),
        any::<bool>(),
    )
        .prop_map(|(mut link, limits, locks, brake, two_dof)| {
            if let Some(l) = limits {
                link = link.with_angle_limits(l.map(|(lo, hi)| [lo, hi]));
            }
            for (axis, lock) in AXES.into_iter().zip(locks) {
                if let Some(v) = lock {
                    link = link.with_locked_axis(axis, v);
                }
            }
            if two_dof {
                link = link.with_locked_axis(Axis::Z, 0.0);
            }
            if let Some(b) = brake {
                link = link.with_brake(b);
            }
            link
        })
}

#[cfg(feature = "serde")]
proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn locks_and_brakes_round_trip_exactly(
        links in prop::collection::vec(arb_locked_link(), 1..=6),
        order in arb_order(),
    ) {
        let robot = Robot::with_order(links, order).unwrap();
        let toml = trunk_kinematics::io::format::to_toml_string(&robot).unwrap();
        prop_assert_eq!(&trunk_kinematics::io::format::from_toml_str(&toml).unwrap(), &robot, "{}", toml);
        // JSON holds every lock; it refuses only a free angle with an infinite bound.
        let unbounded = robot.links().iter().any(|l| {
            let locked = l.locked_axes();
            l.angle_limits().is_some_and(|lims| {
                let ranged = (0..3).any(|k| locked[k].is_none() && lims[k] != [-INF, INF]);
                ranged && (0..3).any(|k| lims[k].iter().any(|v| !v.is_finite()))
            })
        });
        match trunk_kinematics::io::format::to_json_string(&robot) {
            Ok(json) => prop_assert_eq!(&trunk_kinematics::io::format::from_json_str(&json).unwrap(), &robot, "{}", json),
            Err(e) => prop_assert!(unbounded, "{}", e),
        }
    }
}

#[cfg(feature = "serde")]
#[test]
fn files_read_naturally() {
    let robot = Robot::new(vec![
        Link::straight(1.0)
            .with_angle_limits([[-0.8, 0.8]; 3])
            .with_locked_axis(Axis::Z, 0.0),
        Link::straight(1.0).with_locked_axis(Axis::Z, 0.0),
        Link::straight(1.0).with_locked_axis(Axis::X, 0.5),
        Link::straight(1.0).with_brake([0.1, 0.2, 0.3]),
        Link::straight(1.0),
    ])
    .unwrap();
    let toml = trunk_kinematics::io::format::to_toml_string(&robot).unwrap();
    let links: Vec<&str> = toml.split("[[links]]").skip(1).collect();
    assert_eq!(links.len(), 5, "{toml}");
    assert!(links[0].contains("dof = 2"), "{toml}");
    assert!(links[0].contains("[0.0, 0.0]"), "{toml}");
    assert!(
        links[1].contains("dof = 2") && !links[1].contains("angle_limits"),
        "{toml}"
    );
    assert!(
        links[2].contains("x = 0.5") && !links[2].contains("angle_limits"),
        "{toml}"
    );
    assert!(links[3].contains("brake = [0.1, 0.2, 0.3]"), "{toml}");
    assert!(!links[3].contains("angle_limits"), "{toml}");
    assert!(
        !links[4].contains("angle_limits") && !links[4].contains("dof"),
        "{toml}"
    );
    let json = trunk_kinematics::io::format::to_json_string(&robot).unwrap();
    assert_eq!(
        trunk_kinematics::io::format::from_json_str(&json).unwrap(),
        robot
    );
    assert!(
        json.contains("\"brake\"") && json.contains("\"lock\""),
        "{json}"
    );
    // `dof = 2` follows the order; `dof = 3` locks nothing.
    let zyx = trunk_kinematics::io::format::from_toml_str(
        "order = \"zyx\"\n[[links]]\nlength = 1.0\ndof = 2\n",
    )
    .unwrap();
    assert_eq!(zyx.links()[0].locked_axes(), [Some(0.0), None, None]);
    let three =
        trunk_kinematics::io::format::from_toml_str("[[links]]\nlength = 1.0\ndof = 3\n").unwrap();
    assert_eq!(three.links()[0].angle_limits(), None);
    // A lock inside a range given by angle_limits.
    let text = "[[links]]\nlength = 1.0\nangle_limits = [[-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0]]\n\
                lock = { y = 0.5 }\n";
    let robot = trunk_kinematics::io::format::from_toml_str(text).unwrap();
    assert_eq!(
        robot.links()[0].angle_limits(),
        Some(&[[-1.0, 1.0], [0.5, 0.5], [-1.0, 1.0]])
    );
}

#[cfg(feature = "serde")]
fn toml_error(link: &str) -> String {
    let text = format!("[[links]]\nlength = 1.0\n\n[[links]]\nlength = 1.0\n{link}\n");
    trunk_kinematics::io::format::from_toml_str(&text)
        .unwrap_err()
        .to_string()
}

#[cfg(feature = "serde")]
#[test]
fn bad_locks_are_refused_naming_the_link() {
    for (link, parts) in [
        (
            "lock = { z = nan }",
            &["link 2", "tz is locked at NaN", "finite"][..],
        ),
        ("lock = { x = inf }", &["link 2", "tx is locked at inf"]),
        (
            "brake = [0.0, nan, 0.0]",
            &["link 2", "ty is locked at NaN"],
        ),
        (
            "lock = { w = 0.0 }",
            &[
                "unknown field `w`",
                "expected one of `x`, `y`, `z`",
                "line 6",
            ],
        ),
        ("lock = { z = \"0\" }", &["invalid type"]),
        ("brake = [0.0, 0.0]", &["invalid length 2", "exactly 3"]),
        ("brake = [0.0, 0.0, 0.0, 0.0]", &["invalid length 4"]),
        (
            "angle_limits = [[-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0]]\nlock = { z = 1.5 }",
            &[
                "link 2",
                "tz is locked at 1.5, outside its angle_limits [-1, 1]",
            ],
        ),
        (
            "angle_limits = [[-1.0, 1.0], [-1.0, 1.0], [0.5, 1.0]]\ndof = 2",
            &["link 2", "tz is locked at 0, outside"],
        ),
        (
            "angle_limits = [[-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0]]\nbrake = [0.0, 2.0, 0.0]",
            &["link 2", "ty is locked at 2, outside"],
        ),
        (
            "brake = [0.0, 0.0, 0.0]\nlock = { z = 0.0 }",
            &["link 2", "`brake`", "not both"],
        ),
        (
            "brake = [0.0, 0.0, 0.0]\ndof = 2",
            &["link 2", "`brake`", "not both"],
        ),
        (
            "dof = 2\nlock = { x = 0.0 }",
            &["link 2", "`dof = 2`", "not both"],
        ),
        ("dof = 1", &["link 2", "`dof` must be 2", "got 1"]),
        ("dof = -1", &["invalid value"]),
        (
            "angle_limits = [[0.0, 0.0], [-1.0, 1.0], [-1.0, 1.0]]\ndof = 3",
            &["link 2", "`dof = 3` but 2 of its angles are free"],
        ),
        (
            "angle_limits = [[0.0, 0.0], [-1.0, 1.0], [-1.0, 1.0]]\ndof = 2",
            &["link 2", "`dof = 2` but 1 of its angles are free"],
        ),
    ] {
        let message = toml_error(link);
        for part in parts {
            assert!(message.contains(part), "{link}: {part:?} not in: {message}");
        }
    }
    let json = r#"{"links": [{"length": 1.0, "lock": {"z": null}}]}"#;
    // `null` is no value: the key is as good as absent.
    assert!(trunk_kinematics::io::format::from_json_str(json).is_ok());
    let json = r#"{"links": [{"length": 1.0, "brake": [0.0, 0.0]}]}"#;
    let message = trunk_kinematics::io::format::from_json_str(json)
        .unwrap_err()
        .to_string();
    assert!(message.contains("invalid length 2"), "{message}");
}

#[test]
fn urdf_keeps_a_locked_angle_as_a_revolute_joint_without_range() {
    let robot = Robot::new(vec![
        Link::straight(1.0)
            .with_angle_limits([[-0.8, 0.8]; 3])
            .with_locked_axis(Axis::Z, 0.0),
        Link::straight(1.0).with_brake([0.3, -0.1, 0.2]),
    ])
    .unwrap();
    let urdf = trunk_kinematics::io::urdf::to_urdf(&robot, "locked");
    let joint = |name: &str| {
        let start = urdf
            .find(&format!("<joint name=\"{name}\" type=\"revolute\">"))
            .unwrap_or_else(|| panic!("no revolute {name} in {urdf}"));
        let end = start + urdf[start..].find("</joint>").unwrap();
        urdf[start..end].to_string()
    };
    assert!(joint("j1_z").contains("lower=\"0.0\" upper=\"0.0\""));
    assert!(joint("j1_x").contains("lower=\"-0.8\" upper=\"0.8\""));
    assert!(joint("j2_x").contains("lower=\"0.3\" upper=\"0.3\""));
    assert!(joint("j2_y").contains("lower=\"-0.1\" upper=\"-0.1\""));
    assert!(joint("j2_z").contains("lower=\"0.2\" upper=\"0.2\""));
}

#[cfg(feature = "serde")]
#[test]
fn example_files_with_locks() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    if !dir.join("two_dof.toml").is_file() {
        eprintln!("example_files_with_locks: skipped, no repository robots/ next to this crate");
        return;
    }
    let tilts = [[-0.8, 0.8], [-0.8, 0.8], [-INF, INF]];
    let two_dof = Robot::new(vec![Link::straight(1.0).with_angle_limits(tilts); 8])
        .unwrap()
        .with_two_dof(&[0, 1, 2, 3, 4, 5, 6, 7], 0.0)
        .unwrap()
        .with_name("two-dof")
        .with_units("m");
    assert_eq!(
        trunk_kinematics::io::format::load(dir.join("two_dof.toml")).unwrap(),
        two_dof
    );
    assert_eq!(trunk_kinematics::model::free_angles(&two_dof), 16);
    let braked = trunk_kinematics::io::format::load(dir.join("braked.toml")).unwrap();
    let mut links = two_dof.links().to_vec();
    links[3] = Link::straight(1.0).with_brake([0.3, 0.0, 0.0]);
    assert_eq!(
        braked,
        Robot::new(links)
            .unwrap()
            .with_name("two-dof-braked")
            .with_units("m")
    );
    assert_eq!(trunk_kinematics::model::free_angles(&braked), 14);
    // Both read back from their own writing, TOML and JSON.
    for robot in [two_dof, braked] {
        let json = trunk_kinematics::io::format::to_json_string(&robot).unwrap();
        assert_eq!(
            trunk_kinematics::io::format::from_json_str(&json).unwrap(),
            robot
        );
    }
}

#[test]
fn robot_locks_apply_on_top_of_the_limits() {
    let limited = Link::straight(1.0).with_angle_limits([[-1.0, 1.0]; 3]);
    let robot = Robot::new(vec![limited.clone(), Link::straight(1.0)])
        .unwrap()
        .with_name("r");
    let locked = robot
        .clone()
        .with_locks(&[(0, [None, Some(0.5), None]), (1, [Some(2.0), None, None])])
        .unwrap();
    assert_eq!(
        locked.links()[0].angle_limits(),
        Some(&[[-1.0, 1.0], [0.5, 0.5], [-1.0, 1.0]])
    );
    assert_eq!(locked.links()[1].locked_axes(), [Some(2.0), None, None]);
    assert_eq!(locked.name(), Some("r"));
    // The same lock twice is fine, another value is not.
    assert!(
        locked
            .clone()
            .with_locks(&[(0, [None, Some(0.5), None])])
            .is_ok()
    );
    let err = locked.with_brakes(&[(0, [0.0, 0.4, 0.0])]).unwrap_err();
    assert!(matches!(err, Error::InvalidLimit { link: 1, .. }), "{err}");
    assert!(
        err.to_string()
            .contains("ty is locked at 0.4, outside its angle_limits [0.5, 0.5]"),
        "{err}"
    );
    let err = robot.clone().with_two_dof(&[0], 1.5).unwrap_err();
    assert!(
        err.to_string()
            .contains("link 1: tz is locked at 1.5, outside its angle_limits [-1, 1]"),
        "{err}"
    );
    let err = robot.clone().with_brakes(&[(5, [0.0; 3])]).unwrap_err();
    assert!(
        err.to_string()
            .contains("link index 5 is out of range for 2 links"),
        "{err}"
    );
    let err = robot.with_brakes(&[(1, [0.0, f64::NAN, 0.0])]).unwrap_err();
    assert!(
        err.to_string().contains("link 2: ty is locked at NaN"),
        "{err}"
    );
}

//! Forward kinematics against independent computations (paper eqs. 1-2, 4x4 products).

use crate::common::*;
use nalgebra::Vector3;
use proptest::prelude::*;
use trunk_kinematics::{Action, Link, Robot, Vec3};

/// Paper eq. 2, typed in entry by entry: `M_1^0` of one straight link of length r.
fn eq2(t: [f64; 3], r: f64) -> ([[f64; 3]; 3], [f64; 3]) {
    let (s1, c1) = t[0].sin_cos();
    let (s2, c2) = t[1].sin_cos();
    let (s3, c3) = t[2].sin_cos();
    let rot = [
        [c3 * c2, c3 * s2 * s1 - s3 * c1, c3 * s2 * c1 + s3 * s1],
        [s3 * c2, s3 * s2 * s1 + c3 * c1, s3 * s2 * c1 - c3 * s1],
        [-s2, c2 * s1, c2 * c1],
    ];
    let p = [
        r * (c3 * s2 * c1 + s3 * s1),
        r * (s3 * s2 * c1 - c3 * s1),
        r * (c2 * c1),
    ];
    (rot, p)
}

proptest! {
    #[test]
    fn one_link_matches_eq_2(t in prop::array::uniform3(-7.0f64..7.0), r in 0.01f64..100.0) {
        let robot = Robot::straight(&[r], Action::Direct).unwrap();
        let pose = robot.fk(&[t]).unwrap();
        let (rot, p) = eq2(t, r);
        for (i, row) in rot.iter().enumerate() {
            for (j, want) in row.iter().enumerate() {
                prop_assert!((pose.rotations[0][(i, j)] - want).abs() < 1e-14);
            }
            prop_assert!((pose.positions[1][i] - p[i]).abs() < 1e-13 * r);
        }
        prop_assert_eq!(pose.positions[0], Vec3::zeros());
    }

    #[test]
    fn chain_matches_4x4_product((robot, angles, _) in arb_problem(12)) {
        let pose = robot.fk(&angles).unwrap();
        let reference = reference_positions(&robot, &angles);
        let scale = robot.total_length();
        for (p, q) in pose.positions.iter().zip(&reference) {
            prop_assert!((p - q).norm() < 1e-12 * scale, "{} vs {}", p, q);
        }
        for i in 0..robot.len() {
            let t = pose.positions[i + 1] - pose.positions[i];
            prop_assert!((pose.projections[i] - t).norm() < 1e-12 * scale);
            // |T_i^0| = |T_i^pr| (eq. 11)
            prop_assert!((pose.projections[i].norm() - robot.links()[i].length()).abs() < 1e-12 * scale);
        }
        prop_assert!((robot.end_effector(&angles).unwrap() - pose.end()).norm() == 0.0);
    }

    #[test]
    fn inverse_action_is_the_transpose(t in prop::array::uniform3(-4.0f64..4.0), r in 0.1f64..10.0) {
        let direct = Robot::straight(&[r], Action::Direct).unwrap();
        let inverse = Robot::straight(&[r], Action::Inverse).unwrap();
        let d = direct.fk(&[t]).unwrap();
        let i = inverse.fk(&[t]).unwrap();
        prop_assert!((d.rotations[0].transpose() - i.rotations[0]).abs().max() < 1e-15);
        // The inverse link's end is the transpose's third column times r.
        let expected = d.rotations[0].transpose().column(2) * r;
        prop_assert!((i.end() - expected).norm() < 1e-14 * r);
    }
}

#[test]
fn curved_link_uses_its_vector() {
    let v = Vector3::new(1.0, -2.0, 3.0);
    let robot = Robot::new(vec![Link::curved(v), Link::straight(2.0)]).unwrap();
    // Zero angles: the chord as given, then the straight link along z.
    let pose = robot.fk(&[[0.0; 3]; 2]).unwrap();
    assert!((pose.positions[1] - v).norm() < 1e-15);
    assert!((pose.positions[2] - (v + Vector3::new(0.0, 0.0, 2.0))).norm() < 1e-15);
    // A quarter turn about z rotates the chord: (1, -2, 3) -> (2, 1, 3).
    let pose = robot
        .fk(&[[0.0, 0.0, std::f64::consts::FRAC_PI_2], [0.0; 3]])
        .unwrap();
    assert!((pose.positions[1] - Vector3::new(2.0, 1.0, 3.0)).norm() < 1e-14);
}

#[test]
fn tilted_end_face_turns_the_children() {
    let face = crate::common::rotation([std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
    let robot = Robot::new(vec![
        Link::straight(1.0).with_end_face(face),
        Link::straight(1.0),
    ])
    .unwrap();
    let pose = robot.fk(&[[0.0; 3]; 2]).unwrap();
    // Rx(pi/2) sends z to -y: the second link points along -y.
    assert!((pose.positions[2] - Vector3::new(0.0, -1.0, 1.0)).norm() < 1e-15);
}

#[test]
fn table1_pose_two_ways() {
    for length in [1.0, 10.0, 37.5] {
        let robot = trunk_kinematics::data::paper_six_link(length).unwrap();
        let angles = trunk_kinematics::data::table1_angles();
        let pose = robot.fk(&angles).unwrap();
        let reference = reference_positions(&robot, &angles);
        for (p, q) in pose.positions.iter().zip(&reference) {
            assert!((p - q).norm() < 1e-12 * length, "{p} vs {q}");
        }
        // Rotations about x only: the chain folds in the y-z plane.
        assert!(pose.positions.iter().all(|p| p.x.abs() < 1e-15));
        // Link 1 at 77 degrees about x: p_1 = r (0, -sin 77, cos 77).
        let a = 77f64.to_radians();
        assert!(
            (pose.positions[1] - Vector3::new(0.0, -a.sin(), a.cos()) * length).norm()
                < 1e-14 * length
        );
    }
}

#[test]
fn bad_angles_are_errors() {
    let robot = Robot::straight(&[1.0, 2.0], Action::Direct).unwrap();
    let err = robot.fk(&[[0.0; 3]]).unwrap_err();
    assert!(err.to_string().contains("expected 2 rows"), "{err}");
    let err = robot.fk(&[[0.0; 3], [0.0, f64::NAN, 0.0]]).unwrap_err();
    assert!(err.to_string().contains("row 1, column 1"), "{err}");
    let mut out = vec![Vec3::zeros(); 2];
    assert!(trunk_kinematics::fk::positions_into(&robot, &[[0.0; 3]; 2], &mut out).is_err());
}

//! The geometric IK step (paper section 4) against Table 2 and FK round trips.
// Table 2 prints 3.142: the paper's digits, not an approximation of pi.
#![allow(clippy::approx_constant)]

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use crate::common::*;
use nalgebra::Vector3;
use proptest::prelude::*;
use trunk_kinematics::{Action, Error, Link, Policy, Robot, Sequence, Step, Vec3};

fn deg(v: [f64; 3]) -> [f64; 3] {
    v.map(f64::to_radians)
}

/// The two-link robot of Table 2 with link lengths equal to the desired projections.
fn table2_robot(p1: [f64; 3], p2: [f64; 3]) -> Robot {
    let l1 = Vector3::from(p1).norm();
    let l2 = Vector3::from(p2).norm();
    Robot::new(vec![
        Link::straight(l1).with_action(Action::Inverse),
        Link::straight(l2),
    ])
    .unwrap()
}

/// Same angle modulo 2 pi, to `tol`. The table prints 3 decimals and is not always rounded to
/// nearest (row 1 prints -0.616 for -atan(1/sqrt 2) = -0.61548), so one unit of the last
/// printed digit is allowed.
fn same_angle(a: f64, b: f64, tol: f64) -> bool {
    let d = (a - b).rem_euclid(TAU);
    d < tol || TAU - d < tol
}

fn lands(robot: &Robot, step: &Step, projections: &[[f64; 3]], tol: f64) -> Result<(), String> {
    let pose = robot.fk(&step.angles).map_err(|e| e.to_string())?;
    for (i, (got, want)) in pose.projections.iter().zip(projections).enumerate() {
        let want = Vector3::from(*want);
        let err = (got - want).norm() / robot.links()[i].length();
        if err.is_nan() || err > tol {
            return Err(format!(
                "link {}: got {got}, want {want}, rel err {err:e}",
                i + 1
            ));
        }
    }
    // The stored local rotations are the ones FK computes from the angles.
    for (i, r) in step.local.iter().enumerate() {
        let again = trunk_kinematics::model::local_rotation(robot, i, &step.angles[i]);
        if (r - again).abs().max() > 1e-12 {
            return Err(format!(
                "link {}: angles do not reproduce the rotation",
                i + 1
            ));
        }
    }
    Ok(())
}

/// (row, initial link 1, initial link 2 (deg), desired T1, T2, expected (S, fx, fy) per link)
type Row = (
    usize,
    [f64; 3],
    [f64; 3],
    [f64; 3],
    [f64; 3],
    [(u8, f64, f64); 2],
);
const TABLE2: [Row; 3] = [
    (
        1,
        [0., 0., 0.],
        [0., 0., 0.],
        [10., 10., 10.],
        [15., 15., 15.],
        [(1, 0.785, -0.616), (1, 3.142, 3.142)],
    ),
    (
        2,
        [30., 30., 30.],
        [30., 30., 30.],
        [5., 10., 15.],
        [5., 10., 15.],
        [(1, 0.530, -0.626), (1, -0.281, 5.608)],
    ),
    (
        5,
        [30., -30., 30.],
        [45., 45., 45.],
        [10., 10., 15.],
        [10., 10., 15.],
        [(1, 0.041, 0.042), (1, 2.857, 4.164)],
    ),
];

#[test]
fn table2_rows_are_among_the_branches() {
    for (row, a1, a2, p1, p2, expected) in TABLE2 {
        let robot = table2_robot(p1, p2);
        let angles = [deg(a1), deg(a2)];
        let steps = trunk_kinematics::geometric::correct_all(&robot, &angles, &[p1, p2]).unwrap();
        assert!(
            steps.len() >= 2 && steps.len() <= 16,
            "row {row}: {} branches",
            steps.len()
        );
        for step in &steps {
            lands(&robot, step, &[p1, p2], 1e-12).unwrap_or_else(|e| panic!("row {row}: {e}"));
        }
        let found = steps.iter().any(|step| {
            step.corrections
                .iter()
                .zip(&expected)
                .all(|(c, &(s, fx, fy))| {
                    c.sequence.index() == s
                        && same_angle(c.fx, fx, 1e-3)
                        && same_angle(c.fy, fy, 1e-3)
                })
        });
        let table: Vec<_> = steps
            .iter()
            .map(|s| {
                s.corrections
                    .iter()
                    .map(|c| (c.sequence.index(), c.fx, c.fy))
                    .collect::<Vec<_>>()
            })
            .collect();
        assert!(found, "row {row}: paper's result not among {table:?}");
    }
}

#[test]
fn table2_row1_default_policy_takes_the_smaller_root() {
    let (_, a1, a2, p1, p2, _) = TABLE2[0];
    let robot = table2_robot(p1, p2);
    let step = robot
        .correct(&[deg(a1), deg(a2)], &[p1, p2], Policy::Smallest)
        .unwrap();
    // Link 2 already points along T_D: (0, 0) beats the paper's (pi, pi).
    assert_eq!(step.corrections[1].sequence, Sequence::XY);
    assert!(step.corrections[1].fx.abs() < 1e-12 && step.corrections[1].fy.abs() < 1e-12);
    lands(&robot, &step, &[p1, p2], 1e-12).unwrap();
}

#[test]
fn s2_is_chosen_exactly_when_eq9_holds() {
    // Direct link, parent = base. T_F = R T^pr along x: y_F = z_F = 0. Any T_D with y_D != 0
    // makes eq. 6 unsolvable (eq. 9: sqrt(y_F^2 + z_F^2) = 0 < |y_D|), so S = 2 must be used.
    let robot = Robot::straight(&[2.0], Action::Direct).unwrap();
    let start = [[0.0, FRAC_PI_2, 0.0]]; // Ry(pi/2) turns z onto x
    let pose = robot.fk(&start).unwrap();
    assert!((pose.projections[0] - Vec3::new(2.0, 0.0, 0.0)).norm() < 1e-15);
    let mut rng_cases = 0;
    for k in 0..200 {
        let a = k as f64 * 0.37;
        let b = k as f64 * 0.11;
        let target = Vec3::new(a.cos() * b.cos(), a.sin() * b.cos(), b.sin()) * 2.0;
        let t_f = pose.projections[0];
        let eq9 = (t_f.y.powi(2) + t_f.z.powi(2)).sqrt() < target.y.abs();
        for policy in [Policy::Smallest, Policy::Nearest, Policy::Limits] {
            let step = robot.correct(&start, &[target.into()], policy).unwrap();
            let s = step.corrections[0].sequence;
            assert_eq!(s == Sequence::YX, eq9, "target {target}, {policy:?}");
            lands(&robot, &step, &[target.into()], 1e-12).unwrap();
        }
        rng_cases += eq9 as usize;
    }
    assert!(
        rng_cases > 100,
        "the construction exercises eq. 9 ({rng_cases} cases)"
    );

    // A general case: T_F with small y-z part, T_D with a large y component.
    let robot = Robot::new(vec![Link::curved(Vec3::new(3.0, 0.1, 0.2))]).unwrap();
    let r = robot.links()[0].length();
    let target = Vec3::new(0.3, 2.9, 0.0).normalize() * r;
    let step = robot
        .correct(&[[0.0; 3]], &[target.into()], Policy::Smallest)
        .unwrap();
    assert_eq!(step.corrections[0].sequence, Sequence::YX);
    lands(&robot, &step, &[target.into()], 1e-12).unwrap();
    // And with a target that eq. 6 can reach, S = 1.
    let target = Vec3::new(2.9, 0.1, 0.3).normalize() * r;
    let step = robot
        .correct(&[[0.0; 3]], &[target.into()], Policy::Smallest)
        .unwrap();
    assert_eq!(step.corrections[0].sequence, Sequence::XY);
}

#[test]
fn degenerate_geometry_is_exact() {
    let r = 1.5;
    let dirs = [
        Vec3::x(),
        -Vec3::x(),
        Vec3::y(),
        -Vec3::y(),
        Vec3::z(),
        -Vec3::z(),
        Vec3::new(1.0, 1.0, 0.0).normalize(),
        Vec3::new(0.0, 1.0, -1.0).normalize(),
    ];
    for action in [Action::Direct, Action::Inverse] {
        let robot = Robot::straight(&[r], action).unwrap();
        // Starting orientations that put T_F on each axis (y_F = z_F = 0 among them).
        let starts = [
            [0.0, 0.0, 0.0],
            [0.0, FRAC_PI_2, 0.0],
            [FRAC_PI_2, 0.0, 0.0],
            [PI, 0.0, 0.0],
            [0.0, -FRAC_PI_2, 0.3],
        ];
        for start in starts {
            let t_f = robot.fk(&[start]).unwrap().projections[0];
            let mut targets: Vec<Vec3> = dirs.iter().map(|d| d * r).collect();
            targets.push(t_f); // matches to rounding
            targets.push(-t_f); // anti-parallel
            targets.push((t_f + Vec3::new(1e-13, -1e-13, 0.0)).normalize() * r); // nearly parallel
            for target in targets {
                let steps =
                    trunk_kinematics::geometric::correct_all(&robot, &[start], &[target.into()])
                        .unwrap();
                assert!(!steps.is_empty());
                for step in &steps {
                    assert!(step.angles[0].iter().all(|v| v.is_finite()));
                    lands(&robot, step, &[target.into()], 1e-12).unwrap_or_else(|e| {
                        panic!("{action:?} start {start:?} target {target}: {e}")
                    });
                }
                for policy in [Policy::Smallest, Policy::Nearest, Policy::Limits] {
                    let step = robot.correct(&[start], &[target.into()], policy).unwrap();
                    lands(&robot, &step, &[target.into()], 1e-12).unwrap();
                }
            }
        }
    }
}

#[test]
fn parallel_target_needs_no_rotation() {
    let robot = Robot::straight(&[1.0, 2.0, 3.0], Action::Direct).unwrap();
    let angles = [[0.3, -0.2, 0.1], [1.0, 0.5, -0.5], [-2.0, 0.1, 0.0]];
    let pose = robot.fk(&angles).unwrap();
    let proj = pose.projection_rows();
    let step = robot.correct(&angles, &proj, Policy::Smallest).unwrap();
    for (c, (new, old)) in step.corrections.iter().zip(step.angles.iter().zip(&angles)) {
        assert!(c.fx.abs() < 1e-12 && c.fy.abs() < 1e-12, "{c:?}");
        for k in 0..3 {
            assert!((new[k] - old[k]).abs() < 1e-12);
        }
    }
}

#[test]
fn inverse_action_at_cos_fy_zero() {
    // Inverse straight link: (-sin fy, sin fx cos fy, cos fx cos fy) = R^T d. With d along +-x
    // from the zero configuration, cos fy = 0 and fx is free.
    let robot = Robot::straight(&[1.0], Action::Inverse).unwrap();
    for target in [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]] {
        for step in
            trunk_kinematics::geometric::correct_all(&robot, &[[0.0; 3]], &[target]).unwrap()
        {
            lands(&robot, &step, &[target], 1e-12).unwrap();
            if step.corrections[0].sequence == Sequence::XY {
                assert!((step.corrections[0].fy.abs() - FRAC_PI_2).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn length_mismatch_names_link_and_lengths() {
    let robot = Robot::straight(&[1.0, 2.0], Action::Direct).unwrap();
    let err = robot
        .correct(
            &[[0.0; 3]; 2],
            &[[0.0, 0.0, 1.0], [0.0, 0.0, 2.1]],
            Policy::Smallest,
        )
        .unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("link 2") && msg.contains("2.1") && msg.contains('2'),
        "{msg}"
    );
    // Within 1e-9 relative is accepted and the direction is hit.
    let ok = robot.correct(
        &[[0.0; 3]; 2],
        &[[0.0, 0.0, 1.0], [0.0, 2.0 * (1.0 + 5e-10), 0.0]],
        Policy::Smallest,
    );
    assert!(ok.is_ok());
    let err = robot
        .correct(
            &[[0.0; 3]; 2],
            &[[0.0, 0.0, 0.0], [0.0, 0.0, 2.0]],
            Policy::Smallest,
        )
        .unwrap_err();
    assert!(err.to_string().contains("link 1"));
    let err = robot
        .correct(
            &[[0.0; 3]; 2],
            &[[0.0, 0.0, f64::NAN], [0.0, 0.0, 2.0]],
            Policy::Smallest,
        )
        .unwrap_err();
    assert!(err.to_string().contains("projections"));
    let err = robot
        .correct(
            &[[0.0; 3]; 1],
            &[[0.0, 0.0, 1.0], [0.0, 0.0, 2.0]],
            Policy::Smallest,
        )
        .unwrap_err();
    assert!(err.to_string().contains("angles"));
}

/// Lengths are checked a block of links at a time: the error still names the first link
/// that is off, in any block and at any place in it, with its own length, for every policy
/// and for `correct_all`; a projection off by just under the tolerance is accepted.
#[test]
fn length_mismatch_names_the_first_link_in_any_block() {
    let n = 20;
    let lengths: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * i as f64).collect();
    let robot = Robot::straight(&lengths, Action::Inverse).unwrap();
    let start = vec![[0.1, -0.2, 0.3]; n];
    let target: Vec<[f64; 3]> = lengths.iter().map(|&r| [0.0, r * 0.6, r * 0.8]).collect();
    for policy in [Policy::Smallest, Policy::Nearest, Policy::Limits] {
        assert!(robot.correct(&start, &target, policy).is_ok());
        for off in [[0].as_slice(), &[7], &[8], &[3, 12], &[19], &[9, 17, 18]] {
            let mut bad = target.clone();
            for &i in off {
                bad[i][2] *= 1.001;
            }
            let err = robot.correct(&start, &bad, policy).unwrap_err();
            let first = off[0];
            let Error::ProjectionLength {
                link,
                expected,
                got,
                ..
            } = err
            else {
                panic!("{err}")
            };
            assert_eq!((link, expected), (first + 1, lengths[first]), "{off:?}");
            assert!(
                (got - Vector3::from(bad[first]).norm()).abs() < 1e-15,
                "{got}"
            );
            if policy == Policy::Smallest {
                let all =
                    trunk_kinematics::geometric::correct_all(&robot, &start, &bad[..]).unwrap_err();
                assert_eq!(all, err, "{off:?}");
            }
        }
        let mut close = target.clone();
        close[13] = [0.0, 0.0, lengths[13] * (1.0 - 9e-10)];
        assert!(robot.correct(&start, &close, policy).is_ok());
    }
}

#[test]
fn too_many_branches_is_refused() {
    let robot = Robot::straight(&[1.0; 8], Action::Direct).unwrap();
    let angles = vec![[0.1, 0.2, 0.3]; 8];
    let targets: Vec<[f64; 3]> = (0..8)
        .map(|i| [0.6 * (i as f64).cos(), 0.6 * (i as f64).sin(), 0.8])
        .collect();
    let err = trunk_kinematics::geometric::correct_all(&robot, &angles, &targets).unwrap_err();
    assert!(err.to_string().contains("4096"), "{err}");
    let steps = trunk_kinematics::geometric::correct_all_bounded(&robot, &angles, &targets, 70_000)
        .unwrap();
    assert!(steps.len() > 4096);
}

#[test]
fn limits_policy_respects_or_reports() {
    // One direct link from zero; the target needs a rotation whose smallest root has fx < 0.
    let target = Vec3::new(0.0, -0.6, 0.8);
    let free = Robot::straight(&[1.0], Action::Direct).unwrap();
    let all =
        trunk_kinematics::geometric::correct_all(&free, &[[0.0; 3]], &[target.into()]).unwrap();
    assert!(all.len() >= 2);
    // Limits that admit exactly the branches whose angles fit: check each decision independently.
    let lims = [[0.0, PI], [-PI, PI], [-PI, PI]];
    let robot = Robot::new(vec![Link::straight(1.0).with_angle_limits(lims)]).unwrap();
    let step = robot
        .correct(&[[0.0; 3]], &[target.into()], Policy::Limits)
        .unwrap();
    lands(&robot, &step, &[target.into()], 1e-12).unwrap();
    let t = step.angles[0];
    let inside = (0..3).all(|k| t[k] >= lims[k][0] - 1e-12 && t[k] <= lims[k][1] + 1e-12);
    assert_eq!(inside, step.within_limits);
    assert!(
        step.within_limits,
        "a rotation about x by +pi - 0.64 with y, z turns fits: {t:?}"
    );
    // Impossible limits: nothing fits, the step says so and still lands.
    let tight = [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]];
    let robot = Robot::new(vec![Link::straight(1.0).with_angle_limits(tight)]).unwrap();
    let step = robot
        .correct(&[[0.0; 3]], &[target.into()], Policy::Limits)
        .unwrap();
    assert!(!step.within_limits);
    lands(&robot, &step, &[target.into()], 1e-12).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn correct_lands_on_fk_targets((robot, start, goal) in arb_problem(64)) {
        let target = robot.fk(&goal).unwrap();
        let proj = target.projection_rows();
        for policy in [Policy::Smallest, Policy::Nearest, Policy::Limits] {
            let step = robot.correct(&start, &proj, policy).unwrap();
            prop_assert_eq!(step.corrections.len(), robot.len());
            lands(&robot, &step, &proj, 1e-10).map_err(TestCaseError::fail)?;
        }
    }

    #[test]
    fn every_branch_lands((robot, start, goal) in arb_problem(4)) {
        let target = robot.fk(&goal).unwrap();
        let proj = target.projection_rows();
        let steps = trunk_kinematics::geometric::correct_all(&robot, &start, &proj).unwrap();
        prop_assert!(!steps.is_empty());
        prop_assert!(steps.len() <= 4usize.pow(robot.len() as u32));
        for step in &steps {
            lands(&robot, step, &proj, 1e-10).map_err(TestCaseError::fail)?;
        }
        // The default policy's answer is one of the branches.
        let best = robot.correct(&start, &proj, Policy::Smallest).unwrap();
        prop_assert!(steps.iter().any(|s| s.corrections == best.corrections));
    }

    #[test]
    fn nearest_policy_is_nearest_among_s1(start in prop::array::uniform3(-3.0f64..3.0), goal in prop::array::uniform3(-3.0f64..3.0)) {
        let robot = Robot::straight(&[1.0], Action::Direct).unwrap();
        let proj: [f64; 3] = robot.fk(&[goal]).unwrap().projections[0].into();
        let near = robot.correct(&[start], &[proj], Policy::Nearest).unwrap();
        let all = trunk_kinematics::geometric::correct_all(&robot, &[start], &[proj]).unwrap();
        let d = |s: &Step| (0..3).map(|k| (s.angles[0][k] - start[k]).powi(2)).sum::<f64>();
        let s1: Vec<&Step> = all.iter().filter(|s| s.corrections[0].sequence == Sequence::XY).collect();
        let pool: Vec<&Step> = if s1.is_empty() { all.iter().collect() } else { s1 };
        let best = pool.iter().map(|s| d(s)).fold(f64::INFINITY, f64::min);
        prop_assert!(d(&near) <= best + 1e-9);
    }
}

/// `correct_into` rejects what `correct` rejects (wrong row counts, non-finite numbers, a
/// projection of the wrong length), and a step reused across calls, even one left by an error
/// or sized for another robot, gives `correct`'s answer exactly.
#[test]
fn correct_into_checks_its_inputs_and_reuses_its_step() {
    use trunk_kinematics::Error;
    let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    let start = trunk_kinematics::data::table1_angles();
    let goal = [[0.1, -0.2, 0.3]; 6];
    let target = robot.fk(&goal).unwrap().projection_rows();
    let mut step = Step::with_links(2);
    for policy in [Policy::Smallest, Policy::Nearest, Policy::Limits] {
        let err = trunk_kinematics::geometric::correct_into(
            &robot,
            &start[..5],
            &target,
            policy,
            &mut step,
        )
        .unwrap_err();
        assert!(
            matches!(err, Error::WrongLength { name: "angles", .. }),
            "{err}"
        );
        let err = trunk_kinematics::geometric::correct_into(
            &robot,
            &start,
            &target[..5],
            policy,
            &mut step,
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                Error::WrongLength {
                    name: "projections",
                    ..
                }
            ),
            "{err}"
        );
        let mut bad = start;
        bad[3][1] = f64::NAN;
        let err =
            trunk_kinematics::geometric::correct_into(&robot, &bad, &target, policy, &mut step)
                .unwrap_err();
        assert!(
            matches!(
                err,
                Error::NotFinite {
                    name: "angles",
                    row: 3,
                    col: 1,
                    ..
                }
            ),
            "{err}"
        );
        // Both non-finite: the angles are named first; then each projection value in turn.
        let mut bad_target = target.clone();
        bad_target[0][0] = f64::INFINITY;
        let err =
            trunk_kinematics::geometric::correct_into(&robot, &bad, &bad_target, policy, &mut step)
                .unwrap_err();
        assert!(
            matches!(err, Error::NotFinite { name: "angles", .. }),
            "{err}"
        );
        for (row, col) in [(0, 0), (3, 1), (5, 2)] {
            let mut bad_target = target.clone();
            bad_target[row][col] = f64::NEG_INFINITY;
            let err = trunk_kinematics::geometric::correct_into(
                &robot,
                &start,
                &bad_target,
                policy,
                &mut step,
            )
            .unwrap_err();
            assert_eq!(
                err,
                Error::NotFinite {
                    name: "projections",
                    row,
                    col,
                    value: f64::NEG_INFINITY
                },
                "{err}"
            );
        }
        let mut long = target.clone();
        long[4] = [2.0, 0.0, 0.0];
        let err =
            trunk_kinematics::geometric::correct_into(&robot, &start, &long, policy, &mut step)
                .unwrap_err();
        assert!(
            matches!(err, Error::ProjectionLength { link: 5, .. }),
            "{err}"
        );
        trunk_kinematics::geometric::correct_into(&robot, &start, &target, policy, &mut step)
            .unwrap();
        assert_eq!(
            step,
            robot.correct(&start, &target, policy).unwrap(),
            "{policy:?}"
        );
    }
}

/// Every branch is walked on an explicit stack: 100,000 links on a thread with a 256 KB stack
/// (a common size for worker threads) end with their branches or at the bound, never in a
/// stack overflow.
#[test]
fn correct_all_of_a_long_chain_runs_on_a_small_stack() {
    let n = 100_000;
    let robot = Robot::straight(&vec![1.0; n], Action::Direct).unwrap();
    let angles = vec![[0.0; 3]; n];
    let mut projections = vec![[0.0, 0.0, 1.0]; n];
    projections[n - 1] = [0.0, 0.6, 0.8];
    let result = std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(move || {
            trunk_kinematics::geometric::correct_all_bounded(&robot, &angles, &projections, 3)
        })
        .unwrap()
        .join()
        .expect("no panic");
    match result {
        Ok(steps) => assert!(!steps.is_empty() && steps.iter().all(|s| s.angles.len() == n)),
        Err(e) => assert!(
            matches!(e, trunk_kinematics::Error::TooManyBranches { limit: 3 }),
            "{e}"
        ),
    }
}

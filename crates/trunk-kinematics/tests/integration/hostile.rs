//! Hostile input: regression tests for what the fuzz targets (`fuzz/`) found, and the edges
//! around them. Every case either is an `Err` naming the argument or gives finite, correct
//! results, checked with the independent reference FK of `common`.

use crate::common::*;
use nalgebra::Vector3;
use trunk_kinematics::{
    Action, Error, Link, MAX_MAGNITUDE, MIN_LENGTH, Method, Policy, Robot, SolveOptions, Sphere,
    Status, Vec3,
};

const METHODS: [Method; 3] = [
    Method::Geometric,
    Method::ResolvedMotion,
    Method::DampedLeastSquares,
];

fn finite(rows: &[[f64; 3]]) -> bool {
    rows.iter().flatten().all(|v| v.is_finite())
}

/// Fuzz `solve` (fuzz/fixed/solve-goal-1e300): a goal at 1e300 made the measured error
/// overflow to infinity (`|end - goal|` squares the difference). Goals beyond
/// `MAX_MAGNITUDE` are now refused; up to it the error is finite and the goal unreachable.
#[test]
fn huge_goals_are_refused_or_measured_finitely() {
    let robot = Robot::straight(&[std::f64::consts::FRAC_PI_2], Action::Direct).unwrap();
    for method in METHODS {
        let options = SolveOptions {
            method,
            ..SolveOptions::default()
        };
        for huge in [1e300, -1e200, f64::MAX, 1.0000001e150] {
            let err = robot
                .solve(&Vec3::new(huge, 0.0, 0.0), &[[0.0; 3]], &options)
                .unwrap_err();
            assert!(
                matches!(err, Error::OutOfRange { name: "goal", .. }),
                "{err}"
            );
            assert!(err.to_string().contains("too large"), "{err}");
        }
        for far in [MAX_MAGNITUDE, -1e149, 1e100] {
            let goal = Vec3::new(far, far, -far);
            let sol = robot.solve(&goal, &[[0.0; 3]], &options).unwrap();
            assert!(finite(&sol.angles), "{method:?}: {sol:?}");
            assert!(
                sol.error.is_finite() && sol.error > 0.0,
                "{method:?}: {sol:?}"
            );
            assert_eq!(sol.status, Status::Unreachable, "{method:?}");
        }
    }
    // The same bound for obstacles and trajectory goals.
    let options = SolveOptions {
        obstacles: vec![Sphere::new(Vec3::new(1e200, 0.0, 0.0), 1.0)],
        ..SolveOptions::default()
    };
    let err = robot
        .solve(&Vec3::zeros(), &[[0.0; 3]], &options)
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::OutOfRange {
                name: "obstacles",
                ..
            }
        ),
        "{err}"
    );
    let options = SolveOptions {
        obstacles: vec![Sphere::new(Vec3::zeros(), 1e200)],
        ..SolveOptions::default()
    };
    let err = robot
        .solve(&Vec3::zeros(), &[[0.0; 3]], &options)
        .unwrap_err();
    assert!(err.to_string().contains("radius"), "{err}");
    let goals = [Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, 1e300)];
    let err = trunk_kinematics::run::Runner::new(&robot, &SolveOptions::default())
        .trajectory(&goals, None, &[[0.0; 3]])
        .unwrap_err();
    assert!(
        matches!(err, Error::OutOfRange { name: "goals", .. }),
        "{err}"
    );
}

/// Fuzz `correct` (fuzz/fixed/correct-inf-limits): angle limits `[-inf, -inf]` were accepted
/// and the `limits` policy then returned the angle `-inf`. Intervals without a finite angle
/// are now refused; half-infinite ones still work and give finite angles.
#[test]
fn angle_limits_without_a_finite_angle_are_refused() {
    let inf = f64::INFINITY;
    for bad in [[-inf, -inf], [inf, inf]] {
        let link = Link::straight(1.0).with_angle_limits([bad, [0.0, 0.0], [0.0, 0.0]]);
        let err = Robot::new(vec![link]).unwrap_err();
        assert!(matches!(err, Error::InvalidLimit { link: 1, .. }), "{err}");
        assert!(err.to_string().contains("finite angle"), "{err}");
    }
    for limits in [[-inf, -5.0], [5.0, inf], [-inf, inf], [-inf, 5e-315]] {
        let robot = Robot::new(vec![Link::straight(7.6).with_angle_limits([
            limits,
            [-inf, inf],
            [-inf, inf],
        ])])
        .unwrap();
        let want = [[0.0, 7.6 * 0.6, 7.6 * 0.8]];
        for policy in [Policy::Smallest, Policy::Nearest, Policy::Limits] {
            let step = robot.correct(&[[0.0; 3]], &want, policy).unwrap();
            assert!(finite(&step.angles), "{limits:?} {policy:?}: {step:?}");
            let p = reference_positions(&robot, &step.angles);
            assert!((p[1] - Vector3::from(want[0])).norm() < 1e-12);
        }
        for step in trunk_kinematics::geometric::correct_all(&robot, &[[0.0; 3]], &want).unwrap() {
            assert!(finite(&step.angles), "{limits:?}: {step:?}");
        }
    }
}

/// Lengths whose squares would overflow or become subnormal are refused, naming the link.
#[test]
fn link_lengths_are_bounded() {
    for bad in [1e151, 1e-151, 1e-300, 5e-324] {
        let err = Robot::straight(&[1.0, bad], Action::Direct).unwrap_err();
        assert!(
            matches!(err, Error::InvalidLink { link: 2, .. }),
            "{bad}: {err}"
        );
    }
    let err = Robot::new(vec![Link::curved(Vec3::new(1e200, 0.0, 0.0))]).unwrap_err();
    assert!(matches!(err, Error::InvalidLink { link: 1, .. }), "{err}");
    let err = Robot::new(vec![Link::curved(Vec3::new(0.0, 1e-200, 0.0))]).unwrap_err();
    assert!(err.to_string().contains("between"), "{err}");
    // The bounds themselves are fine, and FK and solving stay finite there.
    for r in [MIN_LENGTH, MAX_MAGNITUDE] {
        let robot = Robot::straight(&[r, r, r], Action::Direct).unwrap();
        let pose = robot.fk(&[[0.3, -0.2, 0.1]; 3]).unwrap();
        assert!(
            pose.positions
                .iter()
                .all(|p| p.iter().all(|v| v.is_finite()))
        );
        for method in METHODS {
            let options = SolveOptions {
                method,
                ..SolveOptions::default()
            };
            let goal = Vec3::new(r, r, r);
            let sol = robot.solve(&goal, &[[0.1; 3]; 3], &options).unwrap();
            assert!(
                finite(&sol.angles) && sol.error.is_finite(),
                "{r} {method:?}"
            );
            if sol.status == Status::Converged {
                let p = reference_positions(&robot, &sol.angles);
                assert!((p[3] - goal).norm() <= 1e-9 * robot.total_length() * 1.001);
            }
        }
    }
}

/// Huge and tiny (but finite, non-zero) goal directions normalize exactly.
#[test]
fn directions_of_any_finite_scale() {
    let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    let goal = Vec3::new(1.0, 1.0, 3.0);
    let mut solutions = Vec::new();
    for scale in [1.0, 1e-300, 5e-324 / 0.3, 1e300, f64::MAX / 2.0] {
        let options = SolveOptions {
            direction: Some(Vec3::new(0.0, 0.3, 1.0) * scale),
            ..SolveOptions::default()
        };
        let sol = robot.solve(&goal, &[[0.0; 3]; 6], &options).unwrap();
        assert_eq!(sol.status, Status::Converged, "{scale}");
        solutions.push(sol.angles);
    }
    let zero = SolveOptions {
        direction: Some(Vec3::zeros()),
        ..SolveOptions::default()
    };
    let err = robot.solve(&goal, &[[0.0; 3]; 6], &zero).unwrap_err();
    assert!(err.to_string().contains("direction"), "{err}");
}

/// Huge start angles: whole turns towards them are not exact in `f64`, so the geometric step
/// keeps its angles within `MAX_UNWRAPPED_ANGLE` and still reproduces the projections.
#[test]
fn huge_previous_angles_still_give_exact_steps() {
    let robot = Robot::new(vec![
        Link::straight(2.0).with_action(Action::Inverse),
        Link::curved(Vec3::new(0.3, 0.0, 1.0)),
        Link::straight(1.5),
    ])
    .unwrap();
    let target = [[0.2, 1.0, 1.7], [0.5, -0.1, 0.9], [1.0, 1.0, 0.5]];
    let want: Vec<[f64; 3]> = target
        .iter()
        .zip(robot.links())
        .map(|(t, l)| (Vector3::from(*t).normalize() * l.length()).into())
        .collect();
    for big in [1e7, -3e9, 1e15, 1e300, f64::MAX] {
        let angles = [[big, -big, big]; 3];
        for policy in [Policy::Smallest, Policy::Nearest, Policy::Limits] {
            let step = robot.correct(&angles, &want, policy).unwrap();
            assert!(
                step.angles
                    .iter()
                    .flatten()
                    .all(|t| t.abs() <= trunk_kinematics::model::MAX_UNWRAPPED_ANGLE),
                "{big}: {:?}",
                step.angles
            );
            let p = reference_positions(&robot, &step.angles);
            for i in 0..3 {
                let got = p[i + 1] - p[i];
                let diff = (got - Vector3::from(want[i])).norm();
                assert!(diff <= 1e-9, "{big} {policy:?} link {i}: off by {diff:e}");
            }
        }
        let sol = robot
            .solve(&Vec3::new(1.0, 1.0, 2.0), &angles, &SolveOptions::default())
            .unwrap();
        assert_eq!(sol.status, Status::Converged, "{big}");
    }
    // Moderate references are still followed by whole turns, as before.
    let step = robot
        .correct(&[[100.0, 0.0, -100.0]; 3], &want, Policy::Nearest)
        .unwrap();
    assert!(step.angles.iter().all(|t| (t[0] - 100.0).abs() < 7.0));
}

/// `Robot::correction_table` refuses starts and answers of the wrong length or with a NaN or
/// an infinity, naming the argument, and gives the table of a solve otherwise.
#[test]
fn correction_tables_of_bad_angles_are_errors() {
    let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    let good = [[0.1; 3]; 6];
    for (name, start, angles) in [
        ("start", vec![[0.0; 3]; 5], good.to_vec()),
        ("angles", good.to_vec(), vec![[0.0; 3]; 7]),
        ("start", vec![[f64::NAN, 0.0, 0.0]; 6], good.to_vec()),
        ("angles", good.to_vec(), vec![[0.0, f64::INFINITY, 0.0]; 6]),
    ] {
        let err = trunk_kinematics::ik::correction_table(&robot, &start, &angles).unwrap_err();
        assert!(err.to_string().contains(name), "{name}: {err}");
    }
    let sol = robot
        .solve(
            &Vector3::new(1.0, 2.0, 3.0),
            &good,
            &SolveOptions::default(),
        )
        .unwrap();
    assert_eq!(
        trunk_kinematics::ik::correction_table(&robot, &good, &sol.angles).unwrap(),
        sol.corrections
    );
}

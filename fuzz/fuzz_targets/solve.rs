//! Arbitrary robots, goals, start angles and options -> `Robot::solve` with every method.
//! Errors are fine; a panic is not; an `Ok` must be finite, and `Converged` must be true when
//! measured independently.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use nalgebra::Vector3;
use trunk_kinematics::{Method, SolveOptions, Sphere, Status};
use trunk_kinematics_fuzz::{Num, RobotIn, all_finite, reference_positions, v3};

#[derive(Debug, Arbitrary)]
struct Input {
    robot: RobotIn,
    goal: [Num; 3],
    /// Used only when `wrong_start`; otherwise the start has one row per link.
    start: Vec<[Num; 3]>,
    wrong_start: bool,
    tol: Option<Num>,
    max_iter: Option<u16>,
    direction: Option<[Num; 3]>,
    obstacles: Vec<([Num; 3], Num)>,
}

fuzz_target!(|input: Input| {
    let Some(robot) = input.robot.build() else {
        return;
    };
    let n = robot.len();
    let mut start: Vec<[f64; 3]> = input.start.iter().map(v3).collect();
    if !input.wrong_start {
        start.resize(n, [0.0; 3]);
    }
    let goal = Vector3::from(v3(&input.goal));
    for method in [
        Method::Geometric,
        Method::Paper,
        Method::ResolvedMotion,
        Method::DampedLeastSquares,
    ] {
        let options = SolveOptions {
            tol: input.tol.map(|t| t.0),
            max_iter: input.max_iter.map(|m| usize::from(m % 512)),
            direction: input.direction.as_ref().map(|d| Vector3::from(v3(d))),
            obstacles: input
                .obstacles
                .iter()
                .take(4)
                .map(|(c, r)| Sphere::new(Vector3::from(v3(c)), r.0))
                .collect(),
            method,
        };
        let Ok(sol) = robot.solve(&goal, &start, &options) else {
            continue;
        };
        assert_eq!(sol.angles.len(), n);
        assert!(
            all_finite(&sol.angles),
            "{method:?}: angles not finite: {sol:?}"
        );
        assert!(
            sol.error.is_finite() && sol.error >= 0.0,
            "{method:?}: bad error {}",
            sol.error
        );
        if sol.status == Status::Converged {
            let total = robot.total_length();
            let tol = options.tol.unwrap_or(1e-9 * total);
            assert!(
                sol.error <= tol,
                "{method:?}: converged with error {} > tol {tol}",
                sol.error
            );
            let p = reference_positions(&robot, &sol.angles);
            let mut error = (p[n] - goal).norm();
            if let Some(d) = &options.direction {
                let last = p[n] - p[n - 1];
                error += robot.links()[n - 1].length() * (last / last.norm() - d / d.norm()).norm();
            }
            // Two FK implementations differ by rounding, a few ulps of the reach.
            let slack = 1e-12 * (total + goal.norm());
            assert!(
                error <= tol + slack,
                "{method:?}: converged, but the independent error is {error} > {tol} (+{slack})"
            );
        }
    }
});

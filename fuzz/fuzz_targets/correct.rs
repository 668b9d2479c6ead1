//! Arbitrary robots, angles and projections -> `Robot::correct` (every policy),
//! `geometric::correct_all_bounded` (small bound) and `geometric::correct_all_with` stopped at its
//! first check. Errors are fine; a panic is not; an `Ok` must
//! have finite angles, and when the inputs are moderate the angles must reproduce the desired
//! projections (independent FK) to 1e-9 of each link's length.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use nalgebra::Vector3;
use trunk_kinematics::{Policy, Robot, Step};
use trunk_kinematics_fuzz::{Num, RobotIn, all_finite, reference_fk, v3};

#[derive(Debug, Arbitrary)]
struct Input {
    robot: RobotIn,
    angles: Vec<[Num; 3]>,
    /// Directions of the desired projections, scaled to each link's length unless `raw`.
    directions: Vec<[Num; 3]>,
    raw: bool,
    max_branches: u8,
}

fn check(robot: &Robot, angles: &[[f64; 3]], projections: &[[f64; 3]], step: &Step, what: &str) {
    assert_eq!(step.angles.len(), robot.len());
    assert!(
        all_finite(&step.angles),
        "{what}: angles not finite: {step:?}"
    );
    let moderate = angles.iter().flatten().all(|t| t.abs() <= 1e3)
        && robot
            .links()
            .iter()
            .all(|l| (1e-6..=1e6).contains(&l.length()));
    if !moderate {
        return;
    }
    let (_, got) = reference_fk(robot, &step.angles);
    for (i, (link, want)) in robot.links().iter().zip(projections).enumerate() {
        let got = got[i];
        let diff = (got - Vector3::from(*want)).norm();
        assert!(
            diff <= 1e-9 * link.length(),
            "{what}: link {}: projection {got:?}, wanted {want:?} (off by {diff:e}, length {})",
            i + 1,
            link.length()
        );
    }
}

fuzz_target!(|input: Input| {
    let Some(robot) = input.robot.build() else {
        return;
    };
    let n = robot.len();
    let mut angles: Vec<[f64; 3]> = input.angles.iter().map(v3).collect();
    angles.resize(n, [0.0; 3]);
    let mut projections: Vec<[f64; 3]> = input.directions.iter().map(v3).collect();
    projections.resize(n, [0.0, 0.0, 1.0]);
    if !input.raw {
        for (p, link) in projections.iter_mut().zip(robot.links()) {
            let v = Vector3::from(*p);
            let norm = v.norm();
            if norm > 0.0 && norm.is_finite() {
                let scaled = v * (link.length() / norm);
                *p = [scaled.x, scaled.y, scaled.z];
            }
        }
    }
    for policy in [Policy::Smallest, Policy::Nearest, Policy::Limits] {
        if let Ok(step) = robot.correct(&angles, &projections, policy) {
            check(&robot, &angles, &projections, &step, &format!("{policy:?}"));
        }
    }
    let bound = usize::from(input.max_branches % 64);
    let all = trunk_kinematics::geometric::correct_all_bounded(&robot, &angles, &projections, bound);
    if let Ok(steps) = &all {
        assert!(steps.len() <= bound);
        for (k, step) in steps.iter().enumerate() {
            check(&robot, &angles, &projections, step, &format!("branch {k}"));
        }
    }
    // Interrupted at its first check: what it returns is a prefix of the whole answer.
    let mut calls = 0usize;
    let stopped = trunk_kinematics::geometric::correct_all_with(&robot, &angles, &projections, bound, || {
        calls += 1;
        std::ops::ControlFlow::Break(())
    });
    match (&all, stopped) {
        (Ok(whole), Ok(part)) => {
            assert!(part.len() <= whole.len());
            assert!(whole.iter().zip(&part).all(|(a, b)| a.angles == b.angles));
            assert!(calls <= 1);
        }
        (Err(_), _) | (Ok(_), Err(_)) => {}
    }
});

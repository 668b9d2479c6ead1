//! The quick start of the README: `cargo run -p trunk-kinematics --example quick_start`.

use trunk_kinematics::{SolveOptions, Status, Vec3, data};

fn main() -> Result<(), trunk_kinematics::Error> {
    // The paper's six-link robot of Table 1: six straight unit links, direct action.
    let robot = data::paper_six_link(1.0)?;
    let pose = robot.fk(&[[0.0; 3]; 6])?; // activation angles (tx, ty, tz) per joint, radians
    assert!((pose.end() - Vec3::new(0.0, 0.0, 6.0)).norm() < 1e-12);

    let goal = Vec3::new(1.5, -2.0, 3.0);
    let sol = robot.solve(&goal, &[[0.0; 3]; 6], &SolveOptions::default())?;
    assert_eq!(sol.status, Status::Converged);
    assert!((robot.end_effector(&sol.angles)? - goal).norm() <= 1e-9 * robot.total_length());
    println!(
        "{} after {} iterations",
        sol.status.as_str(),
        sol.iterations
    );
    for (i, t) in sol.angles.iter().enumerate() {
        println!(
            "joint {}: tx {:+.4}, ty {:+.4}, tz {:+.4} rad",
            i + 1,
            t[0],
            t[1],
            t[2]
        );
    }
    Ok(())
}

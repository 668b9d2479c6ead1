//! Trajectories and batches: equal to step-by-step solves, continuous, deterministic. The goal
//! path is [`helix`]: two turns at 57 % to 74 % of the reach of `n` unit links.

use trunk_kinematics::data::helix;
use trunk_kinematics::model::rotation_angle;
use trunk_kinematics::{Action, Link, Method, Robot, SolveOptions, Status, Vec3};

fn robot(n: usize) -> Robot {
    let mut links: Vec<Link> = (0..n).map(|_| Link::straight(1.0)).collect();
    links[0] = Link::straight(1.0).with_action(Action::Inverse);
    Robot::new(links).unwrap()
}

#[test]
fn trajectory_equals_step_by_step_solves() {
    for method in [Method::Geometric, Method::DampedLeastSquares] {
        let robot = robot(6);
        let goals = helix(6.0, 200).unwrap();
        let opts = SolveOptions {
            method,
            ..SolveOptions::default()
        };
        let start = vec![[0.1, 0.2, 0.3]; 6];
        let traj = trunk_kinematics::run::Runner::new(&robot, &opts)
            .trajectory(&goals, None, &start)
            .unwrap();
        let mut previous = start.clone();
        for (k, goal) in goals.iter().enumerate() {
            let sol = robot.solve(goal, &previous, &opts).unwrap();
            assert_eq!(
                &traj.angles[k * 6..(k + 1) * 6],
                sol.angles.as_slice(),
                "step {k}"
            );
            assert_eq!(traj.error[k], sol.error);
            assert_eq!(traj.status[k], sol.status);
            assert_eq!(traj.iterations[k] as usize, sol.iterations);
            match traj.step_corrections(k) {
                Some(table) => assert_eq!(table.collect::<Vec<_>>(), sol.corrections),
                None => {
                    assert!(!matches!(method, Method::Geometric | Method::Paper));
                    assert!(sol.corrections.is_empty());
                }
            }
            previous = sol.angles;
        }
    }
}

#[test]
fn smooth_path_stays_on_one_branch() {
    for n in [6, 24] {
        let robot = robot(n);
        let goals = helix(n as f64, 4000).unwrap();
        let traj = trunk_kinematics::run::Runner::new(&robot, &SolveOptions::default())
            .trajectory(&goals, None, &vec![[0.0; 3]; n])
            .unwrap();
        assert!(traj.all_converged(), "all converge");
        let step_goal = goals
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .fold(0.0, f64::max);
        assert!(step_goal < 0.02 * n as f64, "a smooth path: {step_goal}");
        // Per step and joint: the rotation of the joint (geodesic angle between its local
        // rotations), and the change of each activation angle away from gimbal lock of the
        // activation sequence (|cos ty| > 0.2), where Euler angles are well conditioned.
        let (mut worst_rotation, mut worst_angle): (f64, f64) = (0.0, 0.0);
        for k in 1..goals.len() {
            for i in 0..n {
                let (a, b) = (traj.angles[(k - 1) * n + i], traj.angles[k * n + i]);
                let (ra, rb) = (
                    trunk_kinematics::model::local_rotation(&robot, i, &a),
                    trunk_kinematics::model::local_rotation(&robot, i, &b),
                );
                worst_rotation = worst_rotation.max(rotation_angle(&(ra.transpose() * rb)));
                if a[1].cos().abs() > 0.2 && b[1].cos().abs() > 0.2 {
                    for j in 0..3 {
                        worst_angle = worst_angle.max((a[j] - b[j]).abs());
                    }
                }
            }
        }
        // No 2 pi wraps and no jumps to a mirrored branch: every joint turns by less than
        // 0.5 rad per step of ~0.01 link lengths (a mirrored root is ~pi away).
        assert!(
            worst_rotation < 0.5,
            "n = {n}: largest joint rotation per step {worst_rotation}"
        );
        assert!(
            worst_angle < 0.5,
            "n = {n}: largest activation-angle step {worst_angle}"
        );
        eprintln!(
            "n = {n}: largest per-step joint rotation {worst_rotation:.3} rad, angle step {worst_angle:.3} rad"
        );
    }
}

#[test]
fn batch_equals_loop_and_threads_do_not_matter() {
    let robot = robot(6);
    let goals = helix(6.0, 1000).unwrap();
    let start = vec![[0.0; 3]; 6];
    let opts = SolveOptions::default();
    let batch = trunk_kinematics::run::Runner::new(&robot, &opts)
        .batch(&goals, None, &start)
        .unwrap();
    for (k, goal) in goals.iter().enumerate().step_by(37) {
        let sol = robot.solve(goal, &start, &opts).unwrap();
        assert_eq!(&batch.angles[k * 6..(k + 1) * 6], sol.angles.as_slice());
    }
    let trajs = trunk_kinematics::run::Runner::new(&robot, &opts)
        .trajectories(&goals, 100, None, &start)
        .unwrap();
    for b in 0..10 {
        let one = trunk_kinematics::run::Runner::new(&robot, &opts)
            .trajectory(&goals[b * 100..(b + 1) * 100], None, &start)
            .unwrap();
        assert_eq!(&trajs.angles[b * 600..(b + 1) * 600], one.angles.as_slice());
    }
    // (Without the `rayon` feature everything runs on the calling thread.)
    #[cfg(feature = "rayon")]
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let again = pool
            .install(|| {
                trunk_kinematics::run::Runner::new(&robot, &opts).batch(&goals, None, &start)
            })
            .unwrap();
        assert_eq!(again, batch, "{threads} threads");
        let again = pool
            .install(|| {
                trunk_kinematics::run::Runner::new(&robot, &opts)
                    .trajectories(&goals, 100, None, &start)
            })
            .unwrap();
        assert_eq!(again, trajs, "{threads} threads");
    }
}

#[test]
fn directions_per_step_and_bad_input() {
    let robot = robot(6);
    let goals = helix(6.0, 20).unwrap();
    let dirs: Vec<Vec3> = (0..20).map(|_| Vec3::new(0.0, 0.0, 1.0)).collect();
    let start = vec![[0.0; 3]; 6];
    let traj = trunk_kinematics::run::Runner::new(&robot, &SolveOptions::default())
        .trajectory(&goals, Some(&dirs), &start)
        .unwrap();
    for k in 0..20 {
        let pose = robot.fk(&traj.angles[k * 6..(k + 1) * 6]).unwrap();
        if traj.status[k] == Status::Converged {
            let last = pose.projections[5].normalize();
            assert!((last - Vec3::z()).norm() < 1e-8);
        }
    }
    let opts = SolveOptions::default();
    assert!(
        trunk_kinematics::run::Runner::new(&robot, &opts)
            .trajectory(&goals, Some(&dirs[..3]), &start)
            .is_err()
    );
    let mut bad = goals.clone();
    bad[7].y = f64::NAN;
    let err = trunk_kinematics::run::Runner::new(&robot, &opts)
        .trajectory(&bad, None, &start)
        .unwrap_err();
    assert!(
        err.to_string().contains("goals") && err.to_string().contains("row 7"),
        "{err}"
    );
    assert!(
        trunk_kinematics::run::Runner::new(&robot, &opts)
            .batch(&bad, None, &start)
            .is_err()
    );
    assert!(
        trunk_kinematics::run::Runner::new(&robot, &opts)
            .trajectories(&goals, 3, None, &start)
            .is_err()
    );
    assert!(
        trunk_kinematics::run::Runner::new(&robot, &opts)
            .trajectory(&goals, None, &start[..2])
            .is_err()
    );
    let bad_tol = SolveOptions {
        tol: Some(-1.0),
        ..SolveOptions::default()
    };
    assert!(
        trunk_kinematics::run::Runner::new(&robot, &bad_tol)
            .batch(&goals, None, &start)
            .is_err()
    );
    assert_eq!(
        trunk_kinematics::run::Runner::new(&robot, &opts)
            .batch(&[], None, &start)
            .unwrap()
            .error
            .len(),
        0
    );
}

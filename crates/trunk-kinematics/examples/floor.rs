use std::time::Instant;
use trunk_kinematics::{Method, Robot, SolveOptions, Solver, Vec3};
fn main() {
    let robot = Robot::straight(&[1.0; 6], trunk_kinematics::Action::Direct).unwrap();
    let z = [[0.0; 3]; 6];
    let g0 = robot.end_effector(&z).unwrap();
    let mut st = 7u64;
    let mut u = || {
        st ^= st << 13;
        st ^= st >> 7;
        st ^= st << 17;
        (st >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let goals: Vec<Vec3> = (0..60)
        .map(|_| {
            let a: Vec<[f64; 3]> = (0..6).map(|_| [u(), u(), u()]).collect();
            robot.end_effector(&a).unwrap()
        })
        .collect();
    for m in [Method::Geometric, Method::DampedLeastSquares, Method::Paper] {
        let opts = SolveOptions {
            method: m,
            ..SolveOptions::default()
        };
        let mut s = Solver::new(&robot);
        let reps = 20000;
        let t = Instant::now();
        for _ in 0..reps {
            s.solve_without_table(&g0, &z, &opts).unwrap();
        }
        let floor = t.elapsed().as_secs_f64() / reps as f64 * 1e9;
        let t = Instant::now();
        let mut it = 0;
        for _ in 0..reps / 60 {
            for g in &goals {
                it += s.solve_without_table(g, &z, &opts).unwrap().iterations;
            }
        }
        let cold = t.elapsed().as_secs_f64() / (reps / 60 * 60) as f64 * 1e9;
        println!(
            "{m:?}: floor {floor:.0} ns, cold {cold:.0} ns, iters {:.1}",
            it as f64 / (reps / 60 * 60) as f64
        );
    }
}

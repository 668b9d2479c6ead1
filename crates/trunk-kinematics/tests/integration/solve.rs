//! Full inverse kinematics (`Robot::solve`): the geometric backbone solver, the Jacobian and
//! the baselines. Every claim is checked independently of the solver: positions from the 4x4
//! reference FK of `common`, bends from consecutive projections, segment-sphere distances
//! computed here.

use crate::common::*;
use nalgebra::Vector3;
use proptest::prelude::*;
use trunk_kinematics::data::SplitMix64;
use trunk_kinematics::{
    Action, ActivationOrder, Error, Link, Method, Robot, SolveOptions, Sphere, Status, Vec3,
};

const METHODS: [Method; 3] = [
    Method::Geometric,
    Method::ResolvedMotion,
    Method::DampedLeastSquares,
];

/// Random robots and configurations from the crate's seeded generator, so that every loop
/// below is reproducible.
struct Rng(SplitMix64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(SplitMix64::new(seed))
    }
    fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.uniform(lo, hi)
    }
    fn coin(&mut self) -> bool {
        self.next_u64() & 1 == 1
    }
    fn angles(&mut self, n: usize) -> Vec<[f64; 3]> {
        (0..n)
            .map(|_| [0; 3].map(|_| self.uniform(-3.2, 3.2)))
            .collect()
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            );
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }
    /// A robot of `n` links: random lengths, actions, curved chords and tilted end faces, and a
    /// random activation order.
    fn robot(&mut self, n: usize) -> Robot {
        let orders = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"];
        let order: ActivationOrder = orders[(self.next_u64() % 6) as usize].parse().unwrap();
        let links = (0..n)
            .map(|_| {
                let length = self.uniform(0.3, 2.0);
                let link = if self.coin() {
                    Link::straight(length)
                } else {
                    let chord = Link::curved(self.unit() * length);
                    if self.coin() {
                        let t = [0; 3].map(|_| self.uniform(-3.0, 3.0));
                        chord.with_end_face(rotation(t))
                    } else {
                        chord
                    }
                };
                link.with_action(if self.coin() {
                    Action::Inverse
                } else {
                    Action::Direct
                })
            })
            .collect();
        Robot::with_order(links, order).unwrap()
    }
}

/// Independent end effector (4x4 reference product).
fn reference_end(robot: &Robot, angles: &[[f64; 3]]) -> Vector3<f64> {
    *reference_positions(robot, angles).last().unwrap()
}

/// Largest bend excess over the limits, from consecutive reference projections.
fn bend_excess(robot: &Robot, angles: &[[f64; 3]]) -> f64 {
    let p = reference_positions(robot, angles);
    let mut prev = Vector3::z();
    let mut worst = f64::NEG_INFINITY;
    for (i, link) in robot.links().iter().enumerate() {
        let t = p[i + 1] - p[i];
        if let Some(limit) = link.bend_limit() {
            let angle = (prev.dot(&t) / (prev.norm() * t.norm()))
                .clamp(-1.0, 1.0)
                .acos();
            worst = worst.max(angle - limit);
        }
        prev = t;
    }
    worst
}

/// Smallest (distance - radius) over all segments and spheres.
fn clearance(robot: &Robot, angles: &[[f64; 3]], spheres: &[Sphere]) -> f64 {
    let p = reference_positions(robot, angles);
    let mut worst = f64::INFINITY;
    for w in p.windows(2) {
        let (a, b) = (w[0], w[1]);
        for s in spheres {
            let ab = b - a;
            let t = ((s.centre - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            worst = worst.min((a + ab * t - s.centre).norm() - s.radius);
        }
    }
    worst
}

fn opts(method: Method) -> SolveOptions {
    SolveOptions {
        method,
        ..SolveOptions::default()
    }
}

#[test]
fn geometric_reaches_random_reachable_goals_every_time() {
    let mut rng = Rng::new(2024);
    for (n, cases) in [(2, 400), (6, 400), (24, 120), (100, 40)] {
        for case in 0..cases {
            let robot = rng.robot(n);
            let goal = robot.end_effector(&rng.angles(n)).unwrap();
            let start = if case % 2 == 0 {
                vec![[0.0; 3]; n]
            } else {
                rng.angles(n)
            };
            let sol = robot
                .solve(&goal, &start, &SolveOptions::default())
                .unwrap();
            let tol = 1e-9 * robot.total_length();
            let err = (reference_end(&robot, &sol.angles) - goal).norm();
            assert_eq!(sol.status, Status::Converged, "n {n} case {case}: {sol:?}");
            assert!(err <= tol, "n {n} case {case}: independent error {err:e}");
            assert!(
                (err - sol.error).abs() <= 1e-3 * tol,
                "reported error is measured"
            );
            assert_eq!(sol.corrections.len(), n);
            assert!(sol.within_limits);
        }
    }
}

#[test]
fn geometric_reaches_goal_with_direction() {
    let mut rng = Rng::new(7);
    for (n, cases) in [(3, 200), (6, 200), (24, 60)] {
        let mut converged = 0;
        for _ in 0..cases {
            let robot = rng.robot(n);
            let target = rng.angles(n);
            let pose = robot.fk(&target).unwrap();
            let direction = pose.projections[n - 1] * 3.0;
            let options = SolveOptions {
                direction: Some(direction),
                ..SolveOptions::default()
            };
            let sol = robot.solve(&pose.end(), &rng.angles(n), &options).unwrap();
            let p = reference_positions(&robot, &sol.angles);
            let last = (p[n] - p[n - 1]).normalize();
            let r_n = robot.links()[n - 1].length();
            let err = (p[n] - pose.end()).norm() + r_n * (last - direction.normalize()).norm();
            assert!((err - sol.error).abs() <= 1e-12 * robot.total_length());
            if sol.status == Status::Converged {
                converged += 1;
                assert!(err <= 1e-9 * robot.total_length());
            }
        }
        assert_eq!(
            converged, cases,
            "n {n}: every direction goal from FK is reachable"
        );
    }
}

#[test]
fn straight_out_for_a_goal_beyond_reach() {
    let mut rng = Rng::new(11);
    for n in [1, 2, 6, 24, 100] {
        for _ in 0..10 {
            let robot = rng.robot(n);
            let total = robot.total_length();
            let dir = rng.unit();
            for method in METHODS {
                let sol = robot
                    .solve(&(dir * 2.0 * total), &rng.angles(n), &opts(method))
                    .unwrap();
                assert_eq!(sol.status, Status::Unreachable, "{} n {n}", method.as_str());
                if method == Method::Geometric {
                    let end = reference_end(&robot, &sol.angles);
                    assert!((end - dir * total).norm() <= 1e-9 * total, "n {n}: {end}");
                    assert!((sol.error - total).abs() <= 1e-9 * total);
                    // Every link aligned with the goal direction.
                    let p = reference_positions(&robot, &sol.angles);
                    for w in p.windows(2) {
                        assert!(((w[1] - w[0]).normalize() - dir).norm() < 1e-9);
                    }
                } else {
                    assert!(sol.error >= total * (1.0 - 1e-9));
                }
            }
        }
    }
}

#[test]
fn goal_exactly_at_full_reach_and_at_the_base() {
    let mut rng = Rng::new(5);
    for n in [2, 6, 24] {
        let robot = Robot::straight(&vec![1.0; n], Action::Direct).unwrap();
        let total = robot.total_length();
        let tol = 1e-9 * total;
        for start in [vec![[0.0; 3]; n], rng.angles(n)] {
            let goal = rng.unit() * total;
            let sol = robot
                .solve(&goal, &start, &SolveOptions::default())
                .unwrap();
            assert_eq!(sol.status, Status::Converged, "full reach n {n}");
            assert!((reference_end(&robot, &sol.angles) - goal).norm() <= tol);
            let origin = Vec3::zeros();
            let sol = robot
                .solve(&origin, &start, &SolveOptions::default())
                .unwrap();
            assert_eq!(sol.status, Status::Converged, "base n {n}: {sol:?}");
            assert!(reference_end(&robot, &sol.angles).norm() <= tol);
        }
    }
    // Unequal two-link chain: the base lies in the hole of radius r1 - r2.
    let robot = Robot::straight(&[2.0, 0.5], Action::Direct).unwrap();
    let sol = robot
        .solve(
            &Vec3::zeros(),
            &[[0.3, 0.2, 0.1]; 2],
            &SolveOptions::default(),
        )
        .unwrap();
    assert_eq!(sol.status, Status::Unreachable);
    assert!((sol.error - 1.5).abs() < 1e-9, "{sol:?}");
    assert!((reference_end(&robot, &sol.angles).norm() - 1.5).abs() < 1e-9);
}

#[test]
fn goal_on_the_axis_from_the_straight_start() {
    // FABRIK alone cannot leave the line of a collinear chain; the solver bends it first.
    let robot = Robot::straight(&[1.0; 6], Action::Direct).unwrap();
    for z in [0.5, 3.3, -2.0, 5.999] {
        let goal = Vec3::new(0.0, 0.0, z);
        let sol = robot
            .solve(&goal, &[[0.0; 3]; 6], &SolveOptions::default())
            .unwrap();
        assert_eq!(sol.status, Status::Converged, "z {z}");
    }
}

/// A reachable goal of a bend-limited chain: the end of a random chain whose every direction
/// lies inside its cone.
fn limited_goal(rng: &mut Rng, robot: &Robot) -> Vec3 {
    let mut prev = Vec3::z();
    let mut p = Vec3::zeros();
    for link in robot.links() {
        let limit = link.bend_limit().unwrap_or(std::f64::consts::PI);
        let u = loop {
            let u = rng.unit();
            if prev.dot(&u).clamp(-1.0, 1.0).acos() <= limit {
                break u;
            }
        };
        p += u * link.length();
        prev = u;
    }
    p
}

#[test]
fn bend_limits_hold_in_the_result() {
    let mut rng = Rng::new(99);
    for (n, limit, cases) in [(6, 0.8, 200), (12, 0.5, 100), (24, 0.3, 40)] {
        let mut converged = 0;
        for _ in 0..cases {
            let links = (0..n)
                .map(|_| Link::straight(rng.uniform(0.5, 1.5)).with_bend_limit(limit))
                .collect();
            let robot = Robot::new(links).unwrap();
            let goal = limited_goal(&mut rng, &robot);
            let sol = robot
                .solve(&goal, &vec![[0.0; 3]; n], &SolveOptions::default())
                .unwrap();
            assert!(bend_excess(&robot, &sol.angles) <= 1e-9, "n {n}: {sol:?}");
            assert!(sol.within_limits);
            if sol.status == Status::Converged {
                converged += 1;
                assert!(
                    (reference_end(&robot, &sol.angles) - goal).norm()
                        <= 1e-9 * robot.total_length()
                );
            } else {
                eprintln!(
                    "n {n}: {} after {} iterations, error {:e}",
                    sol.status,
                    sol.iterations,
                    sol.error / robot.total_length()
                );
                assert_eq!(sol.status, Status::MaxIter, "never a false claim");
            }
        }
        // FABRIK with cones is not complete (one miss in 340 at the time of writing, n = 24
        // with 0.3 rad cones): the rate it must keep.
        assert!(
            converged * 100 >= cases * 95,
            "n {n}: converged {converged}/{cases}"
        );
    }
}

#[test]
fn obstacles_are_avoided_or_reported() {
    let mut rng = Rng::new(31);
    let mut converged = 0;
    let cases = 200;
    for _ in 0..cases {
        let n = 8;
        let robot = Robot::straight(&vec![1.0; n], Action::Direct).unwrap();
        let goal = robot.end_effector(&rng.angles(n)).unwrap();
        // Two spheres that keep clear of the base and the goal.
        let mut spheres = Vec::new();
        while spheres.len() < 2 {
            let c = rng.unit() * rng.uniform(1.5, 5.0);
            let r = rng.uniform(0.3, 1.0);
            if c.norm() > r + 0.2 && (c - goal).norm() > r + 0.2 {
                spheres.push(Sphere::new(c, r));
            }
        }
        let options = SolveOptions {
            obstacles: spheres.clone(),
            ..SolveOptions::default()
        };
        let sol = robot.solve(&goal, &vec![[0.0; 3]; n], &options).unwrap();
        let gap = clearance(&robot, &sol.angles, &spheres);
        match sol.status {
            Status::Blocked => assert!(gap < 1e-12),
            status => {
                assert!(
                    gap >= -1e-12,
                    "{status:?} but a segment enters a sphere by {gap}"
                );
                if status == Status::Converged {
                    converged += 1;
                }
            }
        }
    }
    assert!(
        converged * 100 >= cases * 95,
        "converged {converged}/{cases}"
    );
}

#[test]
fn obstacle_on_the_goal_is_blocked() {
    let robot = Robot::straight(&[1.0; 4], Action::Direct).unwrap();
    let goal = Vec3::new(1.0, 1.0, 2.0);
    let options = SolveOptions {
        obstacles: vec![Sphere::new(goal, 0.3)],
        ..SolveOptions::default()
    };
    for method in METHODS {
        let sol = robot
            .solve(
                &goal,
                &[[0.0; 3]; 4],
                &SolveOptions {
                    method,
                    ..options.clone()
                },
            )
            .unwrap();
        // The geometric solver keeps out of the sphere, so the goal inside it is provably
        // unreachable; the baselines ignore obstacles and go in.
        let want = match method {
            Method::Geometric => Status::Unreachable,
            _ => Status::Blocked,
        };
        assert_eq!(sol.status, want, "{}", method.as_str());
        if method == Method::Geometric {
            assert!(clearance(&robot, &sol.angles, &options.obstacles) >= 0.0);
            assert!(sol.error >= 0.3 - 1e-9);
        }
    }
}

#[test]
fn angle_limits_are_used_and_reported() {
    let mut rng = Rng::new(3);
    let lims = [[-1.0, 1.0], [-1.0, 1.0], [-0.5, 0.5]];
    for _ in 0..100 {
        let n = 6;
        let robot = Robot::new(
            (0..n)
                .map(|_| Link::straight(1.0).with_angle_limits(lims))
                .collect(),
        )
        .unwrap();
        let target: Vec<[f64; 3]> = (0..n)
            .map(|_| [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), 0.0])
            .collect();
        let goal = robot.end_effector(&target).unwrap();
        for method in METHODS {
            let sol = robot
                .solve(&goal, &vec![[0.0; 3]; n], &opts(method))
                .unwrap();
            let inside = sol.angles.iter().all(|t| {
                t.iter()
                    .zip(&lims)
                    .all(|(v, [lo, hi])| *v >= lo - 1e-9 && *v <= hi + 1e-9)
            });
            assert_eq!(inside, sol.within_limits, "{}", method.as_str());
            if method != Method::Geometric {
                assert!(inside, "baselines clamp into the limits");
            }
        }
    }
}

#[test]
fn baselines_converge_on_easy_problems() {
    let mut rng = Rng::new(17);
    for n in [2, 6, 24] {
        for _ in 0..40 {
            let robot = rng.robot(n);
            let start = rng.angles(n);
            let near: Vec<[f64; 3]> = start
                .iter()
                .map(|t| t.map(|v| v + rng.uniform(-0.1, 0.1)))
                .collect();
            let goal = robot.end_effector(&near).unwrap();
            for method in [Method::ResolvedMotion, Method::DampedLeastSquares] {
                let sol = robot.solve(&goal, &start, &opts(method)).unwrap();
                assert_eq!(sol.status, Status::Converged, "{} n {n}", method.as_str());
                let err = (reference_end(&robot, &sol.angles) - goal).norm();
                assert!(err <= 1e-9 * robot.total_length());
                assert!(sol.corrections.is_empty());
            }
        }
    }
}

#[test]
fn baselines_support_direction_goals() {
    let mut rng = Rng::new(23);
    for _ in 0..40 {
        let n = 6;
        let robot = rng.robot(n);
        let start = rng.angles(n);
        let near: Vec<[f64; 3]> = start
            .iter()
            .map(|t| t.map(|v| v + rng.uniform(-0.1, 0.1)))
            .collect();
        let pose = robot.fk(&near).unwrap();
        for method in [Method::ResolvedMotion, Method::DampedLeastSquares] {
            let options = SolveOptions {
                method,
                direction: Some(pose.projections[n - 1]),
                ..SolveOptions::default()
            };
            let sol = robot.solve(&pose.end(), &start, &options).unwrap();
            assert_eq!(sol.status, Status::Converged, "{}", method.as_str());
            let p = reference_positions(&robot, &sol.angles);
            let dir = pose.projections[n - 1].normalize();
            let r_n = robot.links()[n - 1].length();
            let turn = ((p[n] - p[n - 1]).normalize() - dir).norm();
            assert!(turn * r_n <= 1e-9 * robot.total_length());
        }
    }
}

#[test]
fn rm_at_the_straight_singularity_reports_honestly() {
    // From the straight chain a goal along its own axis needs motion the Jacobian cannot
    // express (its rows along z vanish): whatever happens, the status must be measured.
    let robot = Robot::straight(&[1.0; 6], Action::Direct).unwrap();
    for method in METHODS {
        let sol = robot
            .solve(&Vec3::new(0.0, 0.0, 3.0), &[[0.0; 3]; 6], &opts(method))
            .unwrap();
        let err = (reference_end(&robot, &sol.angles) - Vec3::new(0.0, 0.0, 3.0)).norm();
        assert!((err - sol.error).abs() < 1e-12);
        assert_eq!(
            sol.status == Status::Converged,
            err <= 6e-9,
            "{}",
            method.as_str()
        );
    }
}

#[test]
fn solve_is_deterministic() {
    let mut rng = Rng::new(8);
    let robot = rng.robot(12);
    let goal = robot.end_effector(&rng.angles(12)).unwrap();
    let start = rng.angles(12);
    for method in METHODS {
        let a = robot.solve(&goal, &start, &opts(method)).unwrap();
        let b = robot.solve(&goal, &start, &opts(method)).unwrap();
        assert_eq!(a, b);
    }
}

#[test]
fn bad_inputs_are_errors() {
    let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    let start = [[0.0; 3]; 6];
    let goal = Vec3::new(1.0, 1.0, 1.0);
    let d = SolveOptions::default();
    let err = robot
        .solve(&Vec3::new(f64::NAN, 0.0, 0.0), &start, &d)
        .unwrap_err();
    assert!(
        matches!(err, Error::NotFinite { name: "goal", .. }),
        "{err}"
    );
    let err = robot.solve(&goal, &start[..5], &d).unwrap_err();
    assert!(matches!(
        err,
        Error::WrongLength {
            name: "start",
            expected: 6,
            got: 5
        }
    ));
    let mut bad_start = start;
    bad_start[2][1] = f64::INFINITY;
    assert!(matches!(
        robot.solve(&goal, &bad_start, &d).unwrap_err(),
        Error::NotFinite {
            name: "start",
            row: 2,
            col: 1,
            ..
        }
    ));
    for tol in [0.0, -1.0, f64::NAN] {
        let o = SolveOptions {
            tol: Some(tol),
            ..SolveOptions::default()
        };
        assert!(matches!(
            robot.solve(&goal, &start, &o).unwrap_err(),
            Error::InvalidArgument { name: "tol", .. }
        ));
    }
    let o = SolveOptions {
        direction: Some(Vec3::zeros()),
        ..SolveOptions::default()
    };
    assert!(matches!(
        robot.solve(&goal, &start, &o).unwrap_err(),
        Error::InvalidArgument {
            name: "direction",
            ..
        }
    ));
    let o = SolveOptions {
        obstacles: vec![Sphere::new(Vec3::x(), -0.1)],
        ..SolveOptions::default()
    };
    let err = robot.solve(&goal, &start, &o).unwrap_err();
    assert!(err.to_string().contains("radius"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn jacobian_matches_central_differences((robot, angles, _) in arb_problem(10)) {
        let j = robot.jacobian(&angles).unwrap();
        let jd = trunk_kinematics::ik::jacobian::direction_jacobian(&robot, &angles).unwrap();
        let h = 1e-6;
        let scale = robot.total_length();
        for i in 0..robot.len() {
            for k in 0..3 {
                let mut plus = angles.clone();
                let mut minus = angles.clone();
                plus[i][k] += h;
                minus[i][k] -= h;
                let pp = reference_positions(&robot, &plus);
                let pm = reference_positions(&robot, &minus);
                let n = robot.len();
                let fd = (pp[n] - pm[n]) / (2.0 * h);
                let col = j.column(3 * i + k);
                prop_assert!((col - fd).norm() <= 1e-6 * scale, "joint {i} angle {k}: {col} vs {fd}");
                let dir = |p: &[Vector3<f64>]| (p[n] - p[n - 1]).normalize();
                let fdd = (dir(&pp) - dir(&pm)) / (2.0 * h);
                prop_assert!((jd.column(3 * i + k) - fdd).norm() <= 1e-6);
            }
        }
    }

    /// Over every method, random goals (reachable or not, with or without a direction,
    /// obstacles and a small iteration cap): a status is never a false claim.
    #[test]
    fn status_is_never_false(
        (robot, angles, start) in arb_problem(8),
        method in prop::sample::select(METHODS.to_vec()),
        scale in prop::sample::select(vec![0.0, 0.5, 1.0, 1.5, 3.0]),
        with_direction in any::<bool>(),
        obstacle in proptest::option::of((prop::array::uniform3(-5.0f64..5.0), 0.0f64..1.5)),
        max_iter in prop::sample::select(vec![0usize, 1, 3, 200]),
    ) {
        let n = robot.len();
        let pose = robot.fk(&angles).unwrap();
        let goal = if scale == 1.0 { pose.end() } else { pose.end() * scale * 2.0 };
        let options = SolveOptions {
            method,
            max_iter: Some(max_iter),
            direction: with_direction.then_some(pose.projections[n - 1]),
            obstacles: obstacle.map(|(c, r)| Sphere::new(Vector3::from(c), r)).into_iter().collect(),
            ..SolveOptions::default()
        };
        let sol = robot.solve(&goal, &start, &options).unwrap();
        let tol = 1e-9 * robot.total_length();
        let p = reference_positions(&robot, &sol.angles);
        let mut err = (p[n] - goal).norm();
        if let Some(d) = &options.direction {
            err += robot.links()[n - 1].length() * ((p[n] - p[n - 1]).normalize() - d.normalize()).norm();
        }
        prop_assert!((err - sol.error).abs() <= 1e-6 * tol + 1e-12 * err, "reported {} measured {err}", sol.error);
        let gap = clearance(&robot, &sol.angles, &options.obstacles);
        match sol.status {
            Status::Converged => prop_assert!(err <= tol && gap >= -1e-12),
            Status::Blocked => prop_assert!(gap < 1e-12),
            Status::Unreachable => {
                prop_assert!(err > tol && gap >= -1e-12);
                // Provably: out of the shell of reachable distances or inside an obstacle.
                let lengths: Vec<f64> = robot.links().iter().map(|l| l.length()).collect();
                let (reach, lengths) = match &options.direction {
                    None => (goal, &lengths[..]),
                    Some(d) => (goal - d.normalize() * lengths[n - 1], &lengths[..n - 1]),
                };
                let sum: f64 = lengths.iter().sum();
                let max = lengths.iter().fold(0.0f64, |m, r| m.max(*r));
                let d = reach.norm();
                let inside = options.obstacles.iter().any(|s| (goal - s.centre).norm() < s.radius - tol);
                prop_assert!(d > sum + tol || d < 2.0 * max - sum - tol || inside);
            }
            Status::MaxIter => prop_assert!(err > tol),
            _ => unreachable!(),
        }
    }
}

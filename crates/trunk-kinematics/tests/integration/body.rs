//! Whole-body motion: the trunk fitted to curves and fed along a path, checked against an
//! independent placement (bisection along the polyline) and independent forward kinematics.

use nalgebra::Vector3;
use proptest::prelude::*;
use trunk_kinematics::body::{self, Reason};
use trunk_kinematics::{Action, Feed, Link, Robot, Status, TrajectoryBuffers, Vec3};

use crate::common::{arb_angles, arb_link, arb_order, reference_positions};

/// The point of the polyline at the parameter `(segment, t)`.
fn at(points: &[Vec3], (s, t): (usize, f64)) -> Vec3 {
    points[s] + (points[s + 1] - points[s]) * t
}

/// The first point of the polyline after `from` at distance `r` from the point at `from`, by
/// marching segment ends and bisecting the first segment whose end lies outside the sphere.
fn reference_exit(points: &[Vec3], from: (usize, f64), r: f64) -> Option<(usize, f64)> {
    let c = at(points, from);
    let outside = |q: (usize, f64)| (at(points, q) - c).norm() >= r;
    for s in from.0..points.len() - 1 {
        if outside((s, 1.0)) {
            let (mut lo, mut hi) = (if s == from.0 { from.1 } else { 0.0 }, 1.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if outside((s, mid)) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some((s, hi));
        }
    }
    None
}

/// Where every link end of `robot` belongs on the curve, independently (`None` past its end).
fn reference_places(robot: &Robot, points: &[Vec3]) -> Vec<Option<Vec3>> {
    let mut from = Some((0, 0.0));
    robot
        .links()
        .iter()
        .map(|link| {
            from = from.and_then(|f| reference_exit(points, f, link.length()));
            from.map(|f| at(points, f))
        })
        .collect()
}

fn nearest(points: &[Vec3], p: &Vec3) -> f64 {
    let mut best = f64::INFINITY;
    for s in points.windows(2) {
        let e = s[1] - s[0];
        let t = if e.norm_squared() > 0.0 {
            ((p - s[0]).dot(&e) / e.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        best = best.min((s[0] + e * t - p).norm());
    }
    best
}

fn v(p: &Vector3<f64>) -> Vec3 {
    *p
}

/// A curve from the origin: a smooth random sum of sines, a tight helix (loops shorter than a
/// link), or a polyline of random sharp turns; scaled to about `length`.
fn curve(kind: u8, coeffs: &[f64], length: f64) -> Vec<[f64; 3]> {
    let m = 1200;
    let raw: Vec<Vec3> = match kind % 3 {
        0 => (0..m)
            .map(|k| {
                let s = k as f64 / (m - 1) as f64;
                let mut p = Vec3::new(0.0, 0.0, s);
                for (j, c) in coeffs.chunks(3).enumerate() {
                    let w = (j + 1) as f64 * 3.0;
                    p += Vec3::new(c[0], c[1], c[2]) * ((w * s + c[0]).sin() - c[0].sin()) * 0.3;
                }
                p
            })
            .collect(),
        1 => (0..m)
            .map(|k| {
                let s = 12.0 * std::f64::consts::PI * k as f64 / (m - 1) as f64;
                let rho = 0.03 + 0.02 * coeffs[0].abs();
                Vec3::new(rho * (s.cos() - 1.0), rho * s.sin(), 0.02 * s)
            })
            .collect(),
        _ => {
            let mut p = vec![Vec3::zeros()];
            for c in coeffs.chunks(3) {
                let d = Vec3::new(c[0], c[1], c[2]);
                let d = if d.norm() > 1e-3 {
                    d.normalize()
                } else {
                    Vec3::z()
                };
                p.push(p[p.len() - 1] + d * 0.15);
            }
            p
        }
    };
    let total: f64 = raw.windows(2).map(|s| (s[1] - s[0]).norm()).sum();
    raw.iter()
        .map(|p| {
            let q = p * (length / total);
            [q.x, q.y, q.z]
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Every link end on the curve to 1e-12 of the reach, in order along it (at the place of
    /// the independent bisection), for every kind of link, action and order; and the status
    /// honest: converged exactly when independent FK says so.
    #[test]
    fn every_link_end_lies_on_the_curve(
        links in prop::collection::vec(arb_link(), 1..12),
        order in arb_order(),
        kind in 0u8..3,
        coeffs in prop::collection::vec(-1.0f64..1.0, 36),
        spare in 1.0f64..3.0,
        start in prop::collection::vec(prop::array::uniform3(-0.5f64..0.5), 12),
    ) {
        let robot = Robot::with_order(links, order).unwrap();
        let n = robot.len();
        let reach = robot.total_length();
        let scale = [3.0, 1.5, 1.5][usize::from(kind)];
        let samples = curve(kind, &coeffs, spare * reach * scale);
        let fit = body::fit_curve(&robot, &samples, &start[..n]).unwrap();
        let points: Vec<Vec3> = samples.iter().map(|p| Vec3::from(*p)).collect();
        let ends = reference_positions(&robot, &fit.angles);
        let places = reference_places(&robot, &points);
        let mut placed = true;
        for i in 0..n {
            let p = v(&ends[i + 1]);
            match places[i] {
                Some(q) if placed => {
                    prop_assert!((p - q).norm() <= 1e-12 * reach,
                        "link {} end {} from its place ({:?})", i + 1, (p - q).norm(), fit.status);
                    prop_assert!(fit.distances[i] <= 1e-12 * reach);
                }
                _ => placed = false,
            }
        }
        let off = (0..n).map(|i| nearest(&points, &v(&ends[i + 1]))).fold(0.0, f64::max);
        let too_short = places.iter().any(|p| p.is_none());
        prop_assert_eq!(too_short, fit.status == Status::Unreachable);
        prop_assert_eq!(fit.status == Status::Converged, !too_short && off <= 1e-9 * reach);
        prop_assert_eq!(fit.failure.is_none(), fit.status == Status::Converged);
    }

    /// With limits, the status is what independent FK and the limits say, and the failure names
    /// the first link that breaks them.
    #[test]
    fn the_limit_status_is_honest(
        bends in prop::collection::vec(0.05f64..1.5, 6),
        lims in prop::collection::vec(0.05f64..2.0, 6),
        which in prop::collection::vec(0u8..3, 6),
        coeffs in prop::collection::vec(-1.0f64..1.0, 36),
        kind in prop::sample::select(vec![0u8, 2]),
    ) {
        let links: Vec<Link> = (0..6)
            .map(|i| match which[i] {
                0 => Link::straight(1.0).with_bend_limit(bends[i]),
                1 => Link::straight(1.0).with_angle_limits([[-lims[i], lims[i]]; 3]),
                _ => Link::straight(1.0).with_action(Action::Inverse),
            })
            .collect();
        let robot = Robot::new(links).unwrap();
        let samples = curve(kind, &coeffs, 15.0);
        let fit = body::fit_curve(&robot, &samples, &[[0.0; 3]; 6]).unwrap();
        let points: Vec<Vec3> = samples.iter().map(|p| Vec3::from(*p)).collect();
        if reference_places(&robot, &points).iter().any(|p| p.is_none()) {
            // A curve that folds back on itself can be too short for the chords.
            prop_assert_eq!(fit.status, Status::Unreachable);
            return Ok(());
        }
        let ends = reference_positions(&robot, &fit.angles);
        // The first link breaking a limit, by independent FK.
        let mut first = None;
        let mut parent = Vec3::z();
        for (i, link) in robot.links().iter().enumerate() {
            let d = v(&(ends[i + 1] - ends[i]));
            let bend = parent.angle(&d);
            let t = fit.angles[i];
            let angle = link.angle_limits().map_or(0.0, |l| {
                (0..3).map(|k| (l[k][0] - t[k]).max(t[k] - l[k][1])).fold(0.0, f64::max)
            });
            if angle > 1e-9 {
                first = Some((i + 1, Reason::AngleLimit, angle));
                break;
            }
            if let Some(limit) = link.bend_limit() && bend > limit + 1e-9 {
                first = Some((i + 1, Reason::BendLimit, bend - limit));
                break;
            }
            parent = d;
        }
        match first {
            None => prop_assert_eq!(fit.status, Status::Converged),
            Some((link, reason, amount)) => {
                prop_assert_eq!(fit.status, Status::OutsideLimits);
                let f = fit.failure.unwrap();
                prop_assert_eq!((f.link, f.reason), (link, reason));
                prop_assert!((f.amount - amount).abs() < 1e-6, "{} {}", f.amount, amount);
            }
        }
    }
}

#[test]
fn a_curve_too_short_names_the_link_and_the_length_missing() {
    let robot = Robot::straight(&[1.0; 4], Action::Direct).unwrap();
    let curve = [[0.0, 0.0, 0.0], [0.0, 0.0, 2.5]];
    let fit = body::fit_curve(&robot, &curve, &[[0.0; 3]; 4]).unwrap();
    assert_eq!(fit.status, Status::Unreachable);
    let f = fit.failure.unwrap();
    assert_eq!((f.link, f.reason), (3, Reason::CurveTooShort));
    assert!((f.amount - 0.5).abs() < 1e-12);
    // The unplaced ends point on along the curve: 0.5 and 1.5 beyond its end.
    assert!(fit.distances[..2].iter().all(|&d| d < 1e-15));
    assert!((fit.distances[2] - 0.5).abs() < 1e-12 && (fit.distances[3] - 1.5).abs() < 1e-12);
}

#[test]
fn a_corner_beyond_a_cone_names_the_link_and_the_excess() {
    let robot = Robot::new(vec![
        Link::straight(1.0),
        Link::straight(1.0).with_bend_limit(0.3),
    ])
    .unwrap();
    let curve = [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [2.0, 0.0, 1.0]];
    let fit = body::fit_curve(&robot, &curve, &[[0.0; 3]; 2]).unwrap();
    assert_eq!(fit.status, Status::OutsideLimits);
    let f = fit.failure.unwrap();
    assert_eq!((f.link, f.reason), (2, Reason::BendLimit));
    assert!((f.amount - (std::f64::consts::FRAC_PI_2 - 0.3)).abs() < 1e-12);
    // The ends still lie on the curve.
    assert!(fit.distances.iter().all(|&d| d < 1e-12));
}

#[test]
fn bad_curves_are_errors_naming_the_argument() {
    let robot = Robot::straight(&[1.0; 2], Action::Direct).unwrap();
    let start = [[0.0; 3]; 2];
    let cases: [&[[f64; 3]]; 4] = [
        &[[0.0; 3]],
        &[[0.0; 3], [f64::NAN, 0.0, 1.0]],
        &[[0.1, 0.0, 0.0], [0.0, 0.0, 3.0]],
        &[],
    ];
    for c in cases {
        let e = body::fit_curve(&robot, c, &start).unwrap_err().to_string();
        assert!(e.starts_with("curve"), "{e}");
    }
    let e = body::fit_curve(&robot, &[[0.0; 3], [0.0, 0.0, 3.0]], &start[..1]).unwrap_err();
    assert!(e.to_string().starts_with("angles0"), "{e}");
}

/// A path out of the port: straight, then a bend of radius `radius` towards x, then a turn
/// about x (a space curve), sampled every `step`.
fn port_path(radius: f64, step: f64) -> Vec<[f64; 3]> {
    let mut p = Vec3::zeros();
    let mut d = Vec3::z();
    let mut out = vec![[0.0; 3]];
    let total = 30.0;
    let count = (total / step) as usize;
    for k in 0..count {
        let s = k as f64 * step;
        let axis = if s < 2.0 {
            None
        } else if s < 10.0 {
            Some(Vec3::y())
        } else {
            Some(Vec3::new(1.0, 0.5, 0.0).normalize())
        };
        if let Some(a) = axis {
            d = nalgebra::Rotation3::from_axis_angle(
                &nalgebra::Unit::new_normalize(a),
                step / radius,
            ) * d;
        }
        p += d * step;
        out.push([p.x, p.y, p.z]);
    }
    out
}

#[test]
fn the_leader_is_followed_at_every_depth() {
    for (links, action) in [
        (vec![Link::straight(1.0); 10], Action::Direct),
        (vec![Link::straight(1.0); 10], Action::Inverse),
        (
            (0..8)
                .map(|i| Link::curved(Vec3::new(0.2 * (i as f64).sin(), 0.1, 1.0)))
                .collect(),
            Action::Direct,
        ),
    ] {
        let links: Vec<Link> = links.into_iter().map(|l| l.with_action(action)).collect();
        let robot = Robot::new(links).unwrap();
        let (n, reach) = (robot.len(), robot.total_length());
        let path = port_path(3.0, 0.01);
        let points: Vec<Vec3> = path.iter().map(|p| Vec3::from(*p)).collect();
        let mut largest = Vec::new();
        for step in [0.02, 0.01] {
            let depths: Vec<f64> = (0..=((reach / step) as usize))
                .map(|k| (k as f64 * step).min(reach))
                .collect();
            let follow =
                body::follow_the_leader(&robot, &path, &depths, &vec![[0.0; 3]; n]).unwrap();
            assert!(
                follow.trajectory.all_converged(),
                "{:?}",
                follow.first_failure
            );
            let mut worst_change = 0.0f64;
            for (k, &depth) in depths.iter().enumerate() {
                let angles = &follow.trajectory.angles[k * n..(k + 1) * n];
                let base = Vec3::new(0.0, 0.0, depth - reach);
                for (i, e) in reference_positions(&robot, angles)
                    .iter()
                    .enumerate()
                    .skip(1)
                {
                    let p = v(e) + base;
                    if p.z > 1e-12 * reach {
                        let off = nearest(&points, &p);
                        assert!(off <= 1e-9 * reach, "depth {depth}, end {i}: {off}");
                    } else {
                        assert!(
                            p.x.hypot(p.y) <= 1e-12 * reach,
                            "depth {depth} end {i}: {p}"
                        );
                    }
                }
                if k > 0 {
                    let before = &follow.trajectory.angles[(k - 1) * n..k * n];
                    let change = angles
                        .iter()
                        .flatten()
                        .zip(before.iter().flatten())
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max);
                    worst_change = worst_change.max(change / ((depth - depths[k - 1]) / reach));
                }
            }
            assert!(worst_change <= 25.0, "{action:?}: {worst_change}");
            largest.push(worst_change);
        }
        // On the finer sampling the change per depth step shrinks with the step.
        assert!(largest[1] <= largest[0] * 1.2, "{largest:?}");
    }
}

#[test]
fn a_path_too_short_and_bad_depths() {
    let robot = Robot::straight(&[1.0; 3], Action::Direct).unwrap();
    let path = [[0.0, 0.0, 0.0], [0.0, 0.0, 1.5]];
    let follow = body::follow_the_leader(&robot, &path, &[0.0, 1.0, 2.0, 3.0], &[[0.0; 3]; 3]);
    let follow = follow.unwrap();
    let status = &follow.trajectory.status;
    assert_eq!(status[..2], [Status::Converged; 2]);
    assert_eq!(status[2..], [Status::Unreachable; 2]);
    let (step, failure) = follow.first_failure.unwrap();
    assert_eq!(
        (step, failure.link, failure.reason),
        (2, 3, Reason::CurveTooShort)
    );
    assert!((failure.amount - 0.5).abs() < 1e-12);
    let start = [[0.0; 3]; 3];
    for (path, depths, name) in [
        (&path[..], &[1.0, 0.5][..], "depths"),
        (&path[..], &[3.5][..], "depths"),
        (&path[..], &[-0.1][..], "depths"),
        (&path[..], &[f64::NAN][..], "depths"),
        (&[[0.0, 0.0, 0.0], [0.0, 0.0, -1.0]][..], &[0.0][..], "path"),
        (&[[0.0, 0.0, 1.0], [0.0, 0.0, 2.0]][..], &[0.0][..], "path"),
        (&[[0.0, 0.0, 0.0]][..], &[0.0][..], "path"),
    ] {
        let e = body::follow_the_leader(&robot, path, depths, &start).unwrap_err();
        assert!(e.to_string().starts_with(name), "{e}");
    }
}

#[test]
fn the_feed_axis_moves_the_base() {
    let robot = Robot::straight(&[1.0, 2.0], Action::Direct).unwrap();
    let ends = body::positions_at(&robot, &[[0.0; 3]; 2], 1.0).unwrap();
    assert_eq!(ends[0], Vec3::new(0.0, 0.0, -2.0));
    assert_eq!(ends[2], Vec3::new(0.0, 0.0, 1.0));
}

/// A robot of `links` on a feed axis whose stage travels `[lo, hi]` of its total length.
fn fed(links: Vec<Link>, order: trunk_kinematics::ActivationOrder, lo: f64, hi: f64) -> Robot {
    let robot = Robot::with_order(links, order).unwrap();
    let total = robot.total_length();
    robot
        .with_feed(Feed::with_range(lo * total, hi * total))
        .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Forward kinematics at a depth is the independent chain of 4x4 matrices with its base
    /// translated to `(0, 0, depth - L)`: one pose, one batch, and depths outside the stage's
    /// travel refused.
    #[test]
    fn forward_kinematics_at_a_depth_translates_the_base(
        (links, angles) in prop::collection::vec(arb_link(), 1..=8)
            .prop_flat_map(|l| { let n = l.len(); (Just(l), arb_angles(n)) }),
        order in arb_order(),
        lo in 0.0f64..0.5,
        width in 0.0f64..0.5,
        at in 0.0f64..=1.0,
    ) {
        let robot = fed(links, order, lo, lo + width);
        let total = robot.total_length();
        let [min, max] = body::depth_range(&robot);
        prop_assert_eq!([min, max], [lo * total, (lo + width) * total]);
        let depth = min + at * (max - min);
        let base = Vec3::new(0.0, 0.0, depth - total);
        let pose = body::pose_at(&robot, &angles, depth).unwrap();
        let plain = robot.fk(&angles).unwrap();
        for (p, q) in pose.positions.iter().zip(reference_positions(&robot, &angles)) {
            prop_assert!((p - (v(&q) + base)).norm() <= 1e-12 * total, "{p} {q}");
        }
        prop_assert_eq!(&pose.rotations, &plain.rotations);
        prop_assert_eq!(&pose.projections, &plain.projections);
        prop_assert_eq!(&body::positions_at(&robot, &angles, depth).unwrap(), &pose.positions);
        // A batch of the same configuration at the ends of the travel and in between.
        let n = robot.len();
        let depths = [min, depth, max];
        let rows: Vec<[f64; 3]> = angles.iter().cycle().take(3 * n).copied().collect();
        let mut out = vec![Vec3::zeros(); 3 * (n + 1)];
        let done = body::fk_batch_at(&robot, &rows, &depths, &mut out, |_| std::ops::ControlFlow::Continue(())).unwrap();
        prop_assert_eq!(done, 3);
        for (ends, &d) in out.chunks_exact(n + 1).zip(&depths) {
            prop_assert_eq!(ends, &body::positions_at(&robot, &angles, d).unwrap()[..]);
        }
        let below = min - 1e-6 * total - 1e-9;
        let e = body::pose_at(&robot, &angles, below).unwrap_err();
        prop_assert!(e.to_string().starts_with("depth: depth is"), "{}", e);
        let e = body::fk_batch_at(&robot, &rows, &[min, max + 1e-6 * total + 1e-9, min], &mut out, |_| std::ops::ControlFlow::Continue(())).unwrap_err();
        prop_assert!(e.to_string().starts_with("depths: depth 1 is"), "{}", e);
    }
}

#[test]
fn follow_the_leader_keeps_to_the_travel_of_the_feed_axis() {
    let robot = fed(vec![Link::straight(1.0); 4], Default::default(), 0.25, 0.75);
    let path = port_path(3.0, 0.01);
    let start = [[0.0; 3]; 4];
    let follow = body::follow_the_leader(&robot, &path, &[1.0, 2.0, 3.0], &start).unwrap();
    assert!(follow.trajectory.all_converged());
    for depths in [&[0.5, 1.0][..], &[1.0, 3.5][..]] {
        let e = body::follow_the_leader(&robot, &path, depths, &start).unwrap_err();
        assert!(
            e.to_string()
                .contains("outside [1, 3] (the robot's feed range)"),
            "{e}"
        );
    }
    // Without a feed axis, [0, L].
    let plain = Robot::straight(&[1.0; 4], Action::Direct).unwrap();
    assert_eq!(body::depth_range(&plain), [0.0, 4.0]);
    assert!(body::follow_the_leader(&plain, &path, &[0.0, 4.0], &start).is_ok());
}

/// Paths out of the port of different bends (every fourth too short for the whole robot).
fn many_paths(count: usize, samples: usize) -> Vec<[f64; 3]> {
    (0..count)
        .flat_map(|b| {
            let radius = 2.0 + 0.37 * b as f64;
            let length = if b % 4 == 3 { 3.0 } else { 12.0 };
            (0..samples).map(move |k| {
                let s = length * k as f64 / (samples - 1) as f64;
                let a = s / radius;
                let twist = 0.05 * b as f64 * s;
                [
                    radius * (1.0 - a.cos()) * twist.cos(),
                    radius * (1.0 - a.cos()) * twist.sin(),
                    radius * a.sin(),
                ]
            })
        })
        .collect()
}

/// `f` in pools of 1, 2 and 3 threads.
fn in_pools(mut f: impl FnMut(usize) + Send) {
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| f(threads));
    }
}

#[test]
fn a_batch_of_paths_is_the_paths_one_by_one() {
    let robot = Robot::new(
        (0..6)
            .map(|i| Link::straight(1.0 + 0.1 * i as f64).with_bend_limit(0.6))
            .collect(),
    )
    .unwrap();
    let (n, total) = (robot.len(), robot.total_length());
    let (count, samples, steps) = (37, 300, 25);
    let paths = many_paths(count, samples);
    let start = [[0.05, -0.02, 0.1]; 6];
    let shared: Vec<f64> = (0..steps)
        .map(|k| total * k as f64 / (steps - 1) as f64)
        .collect();
    let own: Vec<f64> = (0..count)
        .flat_map(|b| {
            shared
                .iter()
                .map(move |d| d * (0.5 + 0.5 * (b % 3) as f64 / 2.0))
        })
        .collect();
    for per_path in [false, true] {
        let depths = if per_path { &own } else { &shared };
        let depths_of = |b: usize| {
            if per_path {
                &own[b * steps..(b + 1) * steps]
            } else {
                &shared[..]
            }
        };
        let ones: Vec<body::Follow> = (0..count)
            .map(|b| {
                let path = &paths[b * samples..(b + 1) * samples];
                body::follow_the_leader(&robot, path, depths_of(b), &start).unwrap()
            })
            .collect();
        assert!(ones.iter().any(|f| f.first_failure.is_some()));
        assert!(ones.iter().any(|f| f.trajectory.all_converged()));
        in_pools(|threads| {
            let mut buffers = TrajectoryBuffers::zeros(count * steps, n);
            let mut distances = vec![0.0; count * steps * n];
            let failures = body::follow_the_leader_batch_into(
                &robot,
                &paths,
                samples,
                depths,
                steps,
                &start,
                buffers.as_out(),
                &mut distances,
            )
            .unwrap();
            let batch = buffers.into_trajectory();
            for (b, one) in ones.iter().enumerate() {
                let rows = b * steps * n..(b + 1) * steps * n;
                let t = &one.trajectory;
                assert_eq!(
                    batch.angles[rows.clone()],
                    t.angles[..],
                    "{threads} threads, path {b}"
                );
                assert_eq!(distances[rows.clone()], one.distances[..], "path {b}");
                assert_eq!(batch.status[b * steps..(b + 1) * steps], t.status[..]);
                assert_eq!(batch.error[b * steps..(b + 1) * steps], t.error[..]);
                let table: Vec<_> = batch
                    .corrections()
                    .unwrap()
                    .skip(rows.start)
                    .take(rows.len())
                    .collect();
                assert_eq!(
                    table,
                    t.corrections().unwrap().collect::<Vec<_>>(),
                    "path {b}"
                );
                assert_eq!(failures[b], one.first_failure, "path {b}");
            }
        });
    }
    // Errors name the path (and the depth).
    let mut buffers = TrajectoryBuffers::zeros(count * steps, n);
    let mut distances = vec![0.0; count * steps * n];
    let mut bad = paths.clone();
    bad[5 * samples] = [0.0, 0.0, 1.0];
    let e = body::follow_the_leader_batch_into(
        &robot,
        &bad,
        samples,
        &shared,
        steps,
        &start,
        buffers.as_out(),
        &mut distances,
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("path: path 5: the path must start at the port"),
        "{e}"
    );
    let mut bad = own.clone();
    bad[7 * steps + 3] = 2.0 * total;
    let e = body::follow_the_leader_batch_into(
        &robot,
        &paths,
        samples,
        &bad,
        steps,
        &start,
        buffers.as_out(),
        &mut distances,
    )
    .unwrap_err();
    assert!(
        e.to_string().starts_with("depths: path 7: depth 3 is"),
        "{e}"
    );
    let e = body::follow_the_leader_batch_into(
        &robot,
        &paths,
        samples,
        &shared[1..],
        steps,
        &start,
        buffers.as_out(),
        &mut distances,
    )
    .unwrap_err();
    assert!(
        e.to_string().starts_with("depths: expected 25 depths"),
        "{e}"
    );
}

#[test]
fn a_batch_of_curves_is_the_curves_one_by_one_in_any_pool() {
    let robot = Robot::straight(&[0.8, 1.0, 1.2, 0.9, 1.1], Action::Inverse).unwrap();
    let (count, samples, n) = (61, 200, robot.len());
    let curves = many_paths(count, samples);
    let start = [[0.1, 0.0, -0.2]; 5];
    let ones: Vec<body::Fit> = curves
        .chunks_exact(samples)
        .map(|c| body::fit_curve(&robot, c, &start).unwrap())
        .collect();
    assert!(ones.iter().any(|f| f.status != Status::Converged));
    in_pools(|threads| {
        let mut angles = vec![[0.0; 3]; count * n];
        let mut distances = vec![0.0; count * n];
        let mut seen = Vec::new();
        body::fit_curves_into(
            &robot,
            &curves,
            samples,
            &start,
            &mut angles,
            &mut distances,
            |b, s, f| {
                seen.push((b, s, f));
            },
        )
        .unwrap();
        for (b, one) in ones.iter().enumerate() {
            assert_eq!(
                angles[b * n..(b + 1) * n],
                one.angles[..],
                "{threads} threads, curve {b}"
            );
            assert_eq!(distances[b * n..(b + 1) * n], one.distances[..]);
            assert_eq!(seen[b], (b, one.status, one.failure));
        }
    });
}

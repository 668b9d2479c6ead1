use super::*;
use crate::data::helix;
use crate::ik::problem::{Method, Sphere};
use crate::ik::solve::Methods;
use crate::model::{Action, Link};
use crate::run::Runner;
use crate::run::batch::{solve_part, solve_whole, trajectories_buffers};
use crate::run::output::{BatchPart, TrajectoryBuffers};
use crate::simd;

/// [`Runner::trajectory_into`] into new raw buffers.
fn trajectory_buffers(
    robot: &Robot,
    goals: &[Vec3],
    directions: Option<&[Vec3]>,
    start: &[[f64; 3]],
    options: &SolveOptions,
) -> Result<TrajectoryBuffers> {
    let mut out = TrajectoryBuffers::zeros(goals.len(), robot.len());
    Runner::new(robot, options).trajectory_into(goals, directions, start, out.as_out(), |_| {
        ControlFlow::Continue(())
    })?;
    Ok(out)
}

fn goals(count: usize) -> Vec<Vec3> {
    (0..count)
        .map(|k| Vec3::new((k as f64 * 0.1).cos(), (k as f64 * 0.1).sin(), 3.0))
        .collect()
}

/// The trajectory as a loop of [`Robot::solve`] calls, each from the previous answer.
fn step_by_step(
    robot: &Robot,
    goals: &[Vec3],
    directions: Option<&[Vec3]>,
    start: &[[f64; 3]],
    options: &SolveOptions,
) -> TrajectoryBuffers {
    let n = robot.len();
    let mut out = TrajectoryBuffers::zeros(goals.len(), n);
    let mut previous = start.to_vec();
    let mut opts = options.clone();
    for (k, goal) in goals.iter().enumerate() {
        if let Some(d) = directions {
            opts.direction = Some(d[k]);
        }
        let sol = robot.solve(goal, &previous, &opts).unwrap();
        out.angles[k * n..(k + 1) * n].copy_from_slice(&sol.angles);
        for i in 0..n {
            let row = k * n + i;
            (out.corrections[row], out.sequences[row], out.rolls[row]) =
                match sol.corrections.get(i) {
                    Some(c) => ([c.fx, c.fy], c.sequence.index(), c.roll),
                    None => ([f64::NAN; 2], crate::NO_SEQUENCE, f64::NAN),
                };
        }
        out.error[k] = sol.error;
        out.iterations[k] = sol.iterations as u32;
        out.status[k] = sol.status.code();
        previous = sol.angles;
    }
    out
}

/// The pieces of a trajectory of `steps` steps, from [`piece_len`].
fn piece_ranges(steps: usize, piece: usize) -> Vec<Range<usize>> {
    let mut ranges = Vec::new();
    let mut lo = 0;
    while lo < steps {
        let hi = lo + piece_len(lo, steps - lo, piece);
        ranges.push(lo..hi);
        lo = hi;
    }
    ranges
}

#[test]
fn pieces_cover_the_steps_grow_at_the_start_and_shrink_towards_the_end() {
    for (steps, piece) in [(0, 5), (1, 1), (7, 3), (3000, 1000), (20_000, 5462)] {
        let ranges = piece_ranges(steps, piece);
        assert_eq!(ranges.first().map_or(0, |r| r.start), 0);
        assert_eq!(ranges.last().map_or(0, |r| r.end), steps);
        assert!(ranges.windows(2).all(|w| w[0].end == w[1].start));
        assert!(ranges.iter().all(|r| !r.is_empty() && r.len() <= piece));
        // The first and the last at most a 32nd of a piece; each at most twice the steps
        // before it (or that 32nd), and each but the last at least two thirds of the one
        // before.
        let least = piece.div_ceil(32).max(1);
        for r in ranges.first().into_iter().chain(ranges.last()) {
            assert!(r.len() <= least, "{ranges:?}");
        }
        assert!(ranges.iter().all(|r| r.len() <= (2 * r.start).max(least)));
        let but_last = &ranges[..ranges.len().saturating_sub(1)];
        assert!(
            but_last
                .windows(2)
                .all(|w| 3 * w[1].len() + 3 >= 2 * w[0].len())
        );
    }
    assert_eq!(
        piece_ranges(3000, 1000)[..6],
        [0..32, 32..96, 96..288, 288..864, 864..1576, 1576..2051]
    );
}

/// The trajectory solved in pieces of `piece` steps (each piece's next one touched
/// alongside it, as in every long trajectory).
fn in_pieces(
    robot: &Robot,
    goals: &[Vec3],
    directions: Option<&[Vec3]>,
    start: &[[f64; 3]],
    options: &SolveOptions,
    piece: usize,
) -> TrajectoryBuffers {
    let mut out = TrajectoryBuffers::zeros(goals.len(), robot.len());
    let mut pieces = Vec::new();
    let solved = solve_in_pieces(
        robot,
        goals,
        directions,
        start,
        options,
        out.as_out(),
        piece,
        |r| {
            pieces.push(r);
            ControlFlow::Continue(())
        },
    )
    .unwrap();
    assert_eq!(solved, goals.len());
    assert_eq!(pieces, piece_ranges(goals.len(), piece));
    out
}

/// Bit for bit (NaN corrections of the baselines included).
fn assert_bits_eq(a: &TrajectoryBuffers, b: &TrajectoryBuffers, what: &str) {
    let bits = |t: &TrajectoryBuffers| -> Vec<u64> {
        t.angles
            .as_flattened()
            .iter()
            .chain(t.corrections.as_flattened())
            .chain(&t.rolls)
            .chain(&t.error)
            .map(|v| v.to_bits())
            .collect()
    };
    assert!(bits(a) == bits(b), "{what}: values differ");
    assert_eq!(a.sequences, b.sequences, "{what}");
    assert_eq!(a.iterations, b.iterations, "{what}");
    assert_eq!(a.status, b.status, "{what}");
}

/// Every path of the runner (start positions from the previous measurement, the options
/// checked once, one workspace for a whole group of trajectories) against `solve` per step:
/// no limits, bend limits, angle limits, obstacles, per-step directions, a baseline, and
/// goals out of reach (statuses other than converged).
#[test]
fn runner_equals_solve_per_step_bit_for_bit() {
    let plain = crate::data::paper_six_link(1.0).unwrap();
    let bent = Robot::new(
        (0..6)
            .map(|i| Link::straight(1.0 + 0.1 * i as f64).with_bend_limit(0.6))
            .collect(),
    )
    .unwrap();
    let limited = Robot::new(
        (0..5)
            .map(|_| Link::straight(1.0).with_angle_limits([[-1.5, 1.5]; 3]))
            .collect(),
    )
    .unwrap();
    let obstacles = SolveOptions {
        obstacles: vec![Sphere::new(Vec3::new(1.5, 0.0, 2.5), 0.4)],
        ..SolveOptions::default()
    };
    let dls = SolveOptions {
        method: Method::DampedLeastSquares,
        ..SolveOptions::default()
    };
    let tight = SolveOptions {
        tol: Some(1e-12),
        max_iter: Some(3),
        ..SolveOptions::default()
    };
    // More links than a block of the geometric step; another activation order (whose
    // step computes no sines to hand over).
    let long = Robot::new(
        (0..11)
            .map(|i| Link::straight(0.5).with_action([Action::Direct, Action::Inverse][i % 2]))
            .collect(),
    )
    .unwrap();
    let zyx = Robot::with_order(
        (0..6).map(|_| Link::straight(1.0)).collect(),
        "zyx".parse().unwrap(),
    )
    .unwrap();
    let mut seen = std::collections::BTreeSet::new();
    for (robot, opts, name) in [
        (&plain, SolveOptions::default(), "plain"),
        (&plain, obstacles.clone(), "obstacles"),
        (&plain, dls, "dls"),
        (&plain, tight, "tight"),
        (&bent, SolveOptions::default(), "bend limits"),
        (&limited, SolveOptions::default(), "angle limits"),
        (&long, SolveOptions::default(), "eleven links"),
        (&zyx, SolveOptions::default(), "zyx order"),
    ] {
        let n = robot.len();
        let reach = robot.total_length();
        let mut goals = helix(reach, 40).unwrap();
        goals[20] *= 2.0; // out of reach
        goals[21] = Vec3::new(0.0, 0.0, 1e-3); // near the base
        goals[30] = Vec3::new(1.5, 0.0, 2.5); // inside the obstacle
        let start = vec![[0.05; 3]; n];
        let whole = trajectory_buffers(robot, &goals, None, &start, &opts).unwrap();
        let want = step_by_step(robot, &goals, None, &start, &opts);
        assert_bits_eq(&whole, &want, name);
        seen.extend(whole.status.iter().copied());
        for piece in [1, 3, 7] {
            let got = in_pieces(robot, &goals, None, &start, &opts, piece);
            assert_bits_eq(&got, &want, &format!("{name}, pieces of {piece}"));
        }
        let dirs: Vec<Vec3> = (0..goals.len())
            .map(|k| Vec3::new(0.1 * k as f64, -0.2, 1e-3 + k as f64))
            .collect();
        let whole = trajectory_buffers(robot, &goals, Some(&dirs), &start, &opts).unwrap();
        let want = step_by_step(robot, &goals, Some(&dirs), &start, &opts);
        assert_bits_eq(&whole, &want, &format!("{name}, directions"));
        let got = in_pieces(robot, &goals, Some(&dirs), &start, &opts, 6);
        assert_bits_eq(&got, &want, &format!("{name}, directions, pieces"));
        // Independent trajectories and problems share a workspace per group.
        let trajs = trajectories_buffers(robot, &goals, 10, None, &start, &opts).unwrap();
        let batch = trajectories_buffers(robot, &goals, 1, None, &start, &opts).unwrap();
        for b in 0..4 {
            let part = &goals[10 * b..10 * (b + 1)];
            let want = step_by_step(robot, part, None, &start, &opts);
            let mut got = TrajectoryBuffers::zeros(10, n);
            got.angles
                .copy_from_slice(&trajs.angles[10 * b * n..10 * (b + 1) * n]);
            let rows = 10 * b * n..10 * (b + 1) * n;
            got.corrections
                .copy_from_slice(&trajs.corrections[rows.clone()]);
            got.sequences
                .copy_from_slice(&trajs.sequences[rows.clone()]);
            got.rolls.copy_from_slice(&trajs.rolls[rows]);
            got.error
                .copy_from_slice(&trajs.error[10 * b..10 * (b + 1)]);
            got.iterations
                .copy_from_slice(&trajs.iterations[10 * b..10 * (b + 1)]);
            got.status
                .copy_from_slice(&trajs.status[10 * b..10 * (b + 1)]);
            assert_bits_eq(&got, &want, &format!("{name}, trajectory {b}"));
        }
        for (k, goal) in goals.iter().enumerate() {
            let want = step_by_step(robot, &[*goal], None, &start, &opts);
            let mut got = TrajectoryBuffers::zeros(1, n);
            got.angles
                .copy_from_slice(&batch.angles[k * n..(k + 1) * n]);
            let rows = k * n..(k + 1) * n;
            got.corrections
                .copy_from_slice(&batch.corrections[rows.clone()]);
            got.sequences
                .copy_from_slice(&batch.sequences[rows.clone()]);
            got.rolls.copy_from_slice(&batch.rolls[rows]);
            got.error[0] = batch.error[k];
            got.iterations[0] = batch.iterations[k];
            got.status[0] = batch.status[k];
            assert_bits_eq(&got, &want, &format!("{name}, problem {k}"));
        }
    }
    assert_eq!(
        seen.into_iter().collect::<Vec<_>>(),
        [0, 1, 2],
        "statuses seen"
    );
    // A start beyond the fast sine's range (the library's sines; the measurement's walk
    // takes that path too, as `measured_sines_are_those_of_sin_cos_into` checks).
    for robot in [&plain, &long] {
        let goals = helix(robot.total_length(), 30).unwrap();
        let start = vec![[3e6, -2e7, 1.5e6]; robot.len()];
        let opts = SolveOptions::default();
        let whole = trajectory_buffers(robot, &goals, None, &start, &opts).unwrap();
        let want = step_by_step(robot, &goals, None, &start, &opts);
        assert_bits_eq(&whole, &want, "huge angles");
    }
}

/// A workspace's start cache serves a problem from the start it holds, bit for bit (so
/// not `-0.0` for `0.0`), with the results of a fresh workspace.
#[test]
fn start_cache_is_keyed_by_the_bits_of_the_start() {
    let robot = crate::data::paper_six_link(1.0).unwrap();
    let opts = SolveOptions::default();
    let settings = robot.validate_options(&opts).unwrap();
    let goal = Vec3::new(0.5, 0.3, 2.0);
    let zero = vec![[0.0; 3]; 6];
    let negative = vec![[-0.0; 3]; 6];
    let mixed = vec![[0.0, -0.0, 0.3]; 6];
    let bits = |v: &[[f64; 3]]| {
        v.as_flattened()
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>()
    };
    let mut ws = Methods::new(&robot);
    for start in [&zero, &zero, &negative, &mixed, &zero, &negative] {
        let problem = settings.problem(&goal, start, None);
        let (method, m) = ws.get(&robot, Method::Paper);
        let got = method.solve(&robot, &problem, m, false).unwrap();
        let got_angles = bits(method.angles());
        let mut fresh = Methods::new(&robot);
        let (method, m) = fresh.get(&robot, Method::Paper);
        let want = method.solve(&robot, &problem, m, false).unwrap();
        assert_eq!(got, want);
        assert_eq!(got_angles, bits(method.angles()));
        let cache = &ws.measurement.start;
        assert!(cache.holds(start));
        for other in [&zero, &negative, &mixed] {
            assert_eq!(cache.holds(other), bits(other) == bits(start));
        }
    }
}

/// The measurement's walk keeps the sines and cosines of the angles it measured, bit for
/// bit those the next geometric step would compute (`simd::sin_cos_into` in the same
/// clone), for several blocks and for angles beyond the fast range.
#[test]
fn measured_sines_are_those_of_sin_cos_into() {
    struct SinCos<'a>(&'a [f64], &'a mut [f64], &'a mut [f64]);
    impl simd::Kernel for SinCos<'_> {
        type Output = ();
        #[inline(always)]
        fn run<S: simd::Isa>(self, simd: S) {
            crate::simd::sin_cos_into(simd, self.0, self.1, self.2)
        }
    }
    let mut state = 9u64;
    let mut next = || crate::math::tests::uniform(&mut state, -4.0, 4.0);
    let opts = SolveOptions::default();
    for n in [1, 6, 8, 9, 17] {
        let robot = Robot::new(
            (0..n)
                .map(|i| Link::straight(1.0).with_action([Action::Direct, Action::Inverse][i % 2]))
                .collect(),
        )
        .unwrap();
        let settings = robot.validate_options(&opts).unwrap();
        let mut ws = crate::ik::measure::Measurement::new(&robot);
        for trial in 0..50 {
            let mut angles: Vec<[f64; 3]> = (0..n).map(|_| [next(), next(), next()]).collect();
            if trial % 5 == 0 {
                angles[n / 2][1] = 2.5e6 * next();
            }
            let goal = Vec3::new(next(), next(), next());
            let problem = settings.problem(&goal, &angles, None);
            robot.measure(&problem, &angles, &mut ws.measure, 0);
            let (mut s, mut c) = (vec![0.0; 3 * n], vec![0.0; 3 * n]);
            simd::dispatch(SinCos(angles.as_flattened(), &mut s, &mut c));
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&ws.measure.sines[..3 * n]),
                bits(&s),
                "{n} links, trial {trial}"
            );
            assert_eq!(
                bits(&ws.measure.cosines[..3 * n]),
                bits(&c),
                "{n} links, trial {trial}"
            );
        }
    }
}

/// The measurement keeps the link ends of the angles it measured, bit for bit those of
/// [`positions_into`](crate::fk::positions_into) (the next trajectory step starts from them).
#[test]
fn measured_positions_are_those_of_positions_into() {
    let robot = crate::data::paper_six_link(1.0).unwrap();
    let opts = SolveOptions::default();
    let mut ws = crate::ik::measure::Measurement::new(&robot);
    let settings = robot.validate_options(&opts).unwrap();
    let mut rng = crate::data::SplitMix64::new(5);
    let mut next = || rng.uniform(-4.0, 4.0);
    for _ in 0..200 {
        let angles: Vec<[f64; 3]> = (0..6).map(|_| [next(), next(), next()]).collect();
        let goal = Vec3::new(next(), next(), next());
        let problem = settings.problem(&goal, &angles, None);
        robot.measure(&problem, &angles, &mut ws.measure, 0);
        let mut p = vec![Vec3::zeros(); 7];
        robot.positions_into(&angles, &mut p).unwrap();
        let bits = |v: &[Vec3]| -> Vec<u64> {
            v.iter()
                .flat_map(|q| q.iter().map(|x| x.to_bits()))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&ws.measure.positions), bits(&p));
    }
}

#[test]
fn steps_mut_borrows_the_rows_of_its_steps() {
    let mut t = TrajectoryBuffers::zeros(5, 2);
    let part = t.steps_mut(1..3);
    assert_eq!(
        (part.angles.len(), part.corrections.len(), part.error.len()),
        (4, 4, 2)
    );
    assert_eq!((part.iterations.len(), part.status.len()), (2, 2));
    part.angles.fill([1.0; 3]);
    part.corrections.fill([2.0; 2]);
    part.sequences.fill(2);
    part.error.fill(3.0);
    part.iterations.fill(4);
    part.status.fill(5);
    for k in 0..5 {
        let inside = (1..3).contains(&k);
        let rows = &t.angles[2 * k..2 * k + 2];
        assert_eq!(rows, [[if inside { 1.0 } else { 0.0 }; 3]; 2], "step {k}");
        let rows = &t.corrections[2 * k..2 * k + 2];
        assert_eq!(rows, [[if inside { 2.0 } else { 0.0 }; 2]; 2], "step {k}");
        let codes = &t.sequences[2 * k..2 * k + 2];
        assert_eq!(codes, [if inside { 2 } else { 0 }; 2], "step {k}");
        assert_eq!(t.error[k], if inside { 3.0 } else { 0.0 });
        assert_eq!(t.iterations[k], if inside { 4 } else { 0 });
        assert_eq!(t.status[k], if inside { 5 } else { 0 });
    }
    // Whole and empty ranges, also of an empty result.
    assert_eq!(t.steps_mut(0..5).angles.len(), 10);
    assert!(t.steps_mut(5..5).angles.is_empty());
    assert!(
        TrajectoryBuffers::zeros(0, 3)
            .steps_mut(0..0)
            .error
            .is_empty()
    );
}

#[test]
#[should_panic]
fn steps_mut_out_of_range_panics() {
    TrajectoryBuffers::zeros(3, 2).steps_mut(2..4);
}

#[test]
fn step_angles_are_the_rows_of_their_step() {
    let robot = crate::data::paper_six_link(1.0).unwrap();
    let opts = SolveOptions::default();
    let traj = Runner::new(&robot, &opts)
        .trajectory(&goals(5), None, &[[0.0; 3]; 6])
        .unwrap();
    assert_eq!(traj.len(), 5);
    for k in 0..5 {
        assert_eq!(traj.step_angles(k), &traj.angles[6 * k..6 * (k + 1)]);
    }
    let empty = Runner::new(&robot, &opts)
        .trajectory(&[], None, &[[0.0; 3]; 6])
        .unwrap();
    assert!(empty.is_empty() && empty.all_converged());
    let outside = std::panic::catch_unwind(|| traj.step_angles(5).len());
    let message = outside.unwrap_err();
    let message = message.downcast_ref::<String>().unwrap();
    assert_eq!(message, "step 5 of a trajectory of 5 steps");
    let none = std::panic::catch_unwind(|| empty.step_angles(0).len());
    assert!(
        none.unwrap_err()
            .downcast_ref::<String>()
            .unwrap()
            .contains("of 0 steps")
    );
}

#[test]
fn out_steps_mut_rejects_bad_buffers_and_ranges() {
    let mut t = TrajectoryBuffers::zeros(4, 3);
    let mut out = t.as_out();
    let part = out.steps_mut(1..3).unwrap();
    assert_eq!((part.angles.len(), part.error.len()), (6, 2));
    assert_eq!(out.steps_mut(4..4).unwrap().angles.len(), 0);
    #[allow(clippy::reversed_empty_ranges)] // a reversed range is one of the bad inputs
    let bad_ranges = [2..5, 5..5, 3..2];
    for range in bad_ranges {
        let err = out.steps_mut(range.clone()).unwrap_err();
        assert!(
            matches!(err, Error::InvalidArgument { name: "range", .. }),
            "{range:?}: {err}"
        );
    }
    // Buffers that do not hold n rows for every step: the first such buffer named.
    let (mut angles, mut corrections) = (vec![[0.0; 3]; 13], vec![[0.0; 2]; 12]);
    let (mut sequences, mut rolls) = ([0; 12], [0.0; 13]);
    let (mut error, mut iterations, mut status) = (vec![0.0; 4], vec![0; 4], vec![0; 4]);
    for (rows, roll_rows, statuses, name) in [
        (13, 12, 4, "angles"),
        (12, 13, 4, "rolls"),
        (12, 12, 3, "status"),
    ] {
        let mut bad = TrajectoryOut {
            angles: &mut angles[..rows],
            corrections: &mut corrections,
            sequences: &mut sequences,
            rolls: &mut rolls[..roll_rows],
            error: &mut error,
            iterations: &mut iterations,
            status: &mut status[..statuses],
        };
        let err = bad.steps_mut(0..1).unwrap_err();
        assert!(
            matches!(err, Error::WrongLength { name: got, .. } if got == name),
            "{name}: {err}"
        );
    }
}

#[test]
fn chunks_solved_into_steps_mut_equal_one_solve() {
    let robot = crate::data::paper_six_link(1.0).unwrap();
    let (goals, start, opts) = (goals(30), [[0.1; 3]; 6], SolveOptions::default());
    let whole = trajectory_buffers(&robot, &goals, None, &start, &opts).unwrap();
    let mut out = TrajectoryBuffers::zeros(30, 6);
    let mut previous = start.to_vec();
    for (lo, hi) in [(0, 7), (7, 8), (8, 30)] {
        let part = out.steps_mut(lo..hi);
        Runner::new(&robot, &opts)
            .trajectory_into(&goals[lo..hi], None, &previous, part, |_| {
                ControlFlow::Continue(())
            })
            .map(|_| ())
            .unwrap();
        previous = out.angles[(hi - 1) * 6..hi * 6].to_vec();
    }
    assert_eq!(out, whole);

    let whole = trajectories_buffers(&robot, &goals, 5, None, &start, &opts).unwrap();
    let mut out = TrajectoryBuffers::zeros(30, 6);
    for (lo, hi) in [(0, 10), (10, 15), (15, 30)] {
        let part = out.steps_mut(lo..hi);
        solve_whole(&robot, &opts, &goals[lo..hi], 5, None, &start, part).unwrap();
    }
    assert_eq!(out, whole);
}

/// Stopping after a piece leaves the later steps as they were, though their pages were
/// touched; the pieces and the count are reported; nothing runs without goals, and
/// nothing runs at all for a bad input.
#[test]
fn a_trajectory_stops_between_pieces() {
    let robot = crate::data::paper_six_link(1.0).unwrap();
    let (start, opts) = ([[0.1; 3]; 6], SolveOptions::default());
    let goals = helix(6.0, 3000).unwrap();
    let whole = trajectory_buffers(&robot, &goals, None, &start, &opts).unwrap();
    let mut out = TrajectoryBuffers::zeros(3000, 6);
    out.angles.fill([7.0, -0.0, f64::NAN]);
    out.corrections.fill([1e300; 2]);
    out.sequences.fill(7);
    out.rolls.fill(-0.0);
    out.error.fill(-1.5);
    out.iterations.fill(u32::MAX);
    out.status.fill(9);
    let before = out.clone();
    let mut calls = Vec::new();
    let solved = solve_in_pieces(
        &robot,
        &goals,
        None,
        &start,
        &opts,
        out.as_out(),
        1000,
        |r| {
            calls.push(r.clone());
            if r.end >= 2000 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
    )
    .unwrap();
    // Pieces growing from 32 steps, then shrinking: stopped after the one that passes step
    // 2000.
    assert_eq!(
        (solved, calls),
        (2051, piece_ranges(3000, 1000)[..6].to_vec())
    );
    assert_eq!(out.angles[..2051 * 6], whole.angles[..2051 * 6]);
    assert_eq!(out.error[..2051], whole.error[..2051]);
    let bits = |t: &TrajectoryBuffers| -> Vec<u64> {
        t.angles[2051 * 6..]
            .as_flattened()
            .iter()
            .chain(t.corrections[2051 * 6..].as_flattened())
            .chain(&t.rolls[2051 * 6..])
            .chain(&t.error[2051..])
            .map(|v| v.to_bits())
            .collect()
    };
    assert_eq!(bits(&out), bits(&before));
    assert_eq!(out.sequences[2051 * 6..], before.sequences[2051 * 6..]);
    assert_eq!(out.iterations[2051..], before.iterations[2051..]);
    assert_eq!(out.status[2051..], before.status[2051..]);

    let mut never = |_: Range<usize>| -> ControlFlow<()> { panic!("nothing to solve") };
    let mut empty = TrajectoryBuffers::zeros(0, 6);
    let solved =
        Runner::new(&robot, &opts).trajectory_into(&[], None, &start, empty.as_out(), &mut never);
    assert_eq!(solved.unwrap(), 0);
    let mut bad = goals.clone();
    bad[2500].y = f64::NAN;
    let mut out = TrajectoryBuffers::zeros(3000, 6);
    let err = Runner::new(&robot, &opts)
        .trajectory_into(&bad, None, &start, out.as_out(), &mut never)
        .unwrap_err();
    assert!(err.to_string().contains("row 2500"), "{err}");
    assert!(out.error.iter().all(|&e| e == 0.0));
    // Buffers for another number of steps, a start of another robot, a NaN start.
    let mut short = TrajectoryBuffers::zeros(2999, 6);
    let err = Runner::new(&robot, &opts)
        .trajectory_into(&goals, None, &start, short.as_out(), &mut never)
        .unwrap_err();
    assert!(
        matches!(err, Error::WrongLength { name: "angles", .. }),
        "{err}"
    );
    let nan_start = [[0.1, f64::NAN, 0.0]; 6];
    for bad in [&start[..5], &nan_start[..]] {
        let err = Runner::new(&robot, &opts)
            .trajectory_into(&goals, None, bad, out.as_out(), &mut never)
            .unwrap_err();
        assert!(err.to_string().contains("start"), "{err}");
    }
    assert!(out.error.iter().all(|&e| e == 0.0));
}

#[test]
fn a_batch_solved_part_by_part_equals_one_solve() {
    let robot = crate::data::paper_six_link(1.0).unwrap();
    let (goals, start, opts) = (goals(60), [[0.1; 3]; 6], SolveOptions::default());
    // Goal directions change the problems (and must be sliced with their goals).
    let directions: Vec<Vec3> = (0..60)
        .map(|k| Vec3::new(0.1 * (k as f64).sin(), 0.2, 1.0))
        .collect();
    for dirs in [None, Some(directions.as_slice())] {
        let whole = trajectories_buffers(&robot, &goals, 12, dirs, &start, &opts).unwrap();
        // 5 trajectories of 12 steps: blocks of 2, 2 and 1 trajectories, each a few step
        // ranges at a time (one of them empty, which solves nothing).
        let mut out = TrajectoryBuffers::zeros(60, 6);
        for trajectories in [0..2, 2..4, 4..5] {
            for steps in [0..5, 5..5, 5..6, 6..12] {
                let part = BatchPart {
                    trajectories: trajectories.clone(),
                    steps,
                };
                solve_part(&robot, &opts, &goals, 12, part, dirs, &start, out.as_out()).unwrap();
            }
        }
        assert_bits_eq(&out, &whole, "parts");
    }
}

#[test]
#[allow(clippy::reversed_empty_ranges)] // reversed ranges are among the refused parts
fn a_part_is_checked_before_anything_is_computed() {
    let robot = crate::data::paper_six_link(1.0).unwrap();
    let (goals, start, opts) = (goals(12), [[0.0; 3]; 6], SolveOptions::default());
    let mut out = TrajectoryBuffers::zeros(12, 6);
    let solve = |part: BatchPart, goals: &[Vec3], out: &mut TrajectoryBuffers| {
        solve_part(&robot, &opts, goals, 4, part, None, &start, out.as_out())
    };
    for (trajectories, steps) in [(0..4, 0..4), (2..1, 0..4), (0..3, 0..5), (0..1, 3..2)] {
        let err = solve(
            BatchPart {
                trajectories,
                steps,
            },
            &goals,
            &mut out,
        )
        .unwrap_err();
        assert!(
            err.to_string().contains("3 trajectories of 4 steps"),
            "{err}"
        );
    }
    // A bad goal in the part: its row in the batch, and nothing computed.
    let mut bad = goals.clone();
    bad[9].y = f64::NAN;
    let part = BatchPart {
        trajectories: 1..3,
        steps: 1..2,
    };
    let err = solve(part.clone(), &bad, &mut out).unwrap_err();
    assert!(err.to_string().contains("goals: value at row 9"), "{err}");
    assert_eq!(out, TrajectoryBuffers::zeros(12, 6), "nothing computed");
    // A part continues from the angles in `out`: here the zeros of a step not solved yet
    // (a valid start), while a non-finite start is refused.
    solve(part.clone(), &goals, &mut out).unwrap();
    assert!(out.error[5].is_finite() && out.error[9].is_finite());
    out.angles[4 * 6 + 2][1] = f64::INFINITY; // trajectory 1, step 0
    let err = solve(part, &goals, &mut out).unwrap_err();
    assert!(err.to_string().contains("start: value at row 2"), "{err}");
}

#[test]
fn solve_trajectories_into_checks_its_buffers_and_inputs_first() {
    let robot = crate::data::paper_six_link(1.0).unwrap();
    let (goals, start, opts) = (goals(6), [[0.0; 3]; 6], SolveOptions::default());
    let mut out = TrajectoryBuffers::zeros(6, 6);
    let err = solve_whole(&robot, &opts, &goals, 3, None, &start, out.steps_mut(0..5)).unwrap_err();
    assert_eq!(
        err,
        Error::WrongLength {
            name: "angles",
            expected: 36,
            got: 30
        }
    );
    let mut bad = goals.clone();
    bad[4].z = f64::INFINITY;
    let err = solve_whole(&robot, &opts, &bad, 3, None, &start, out.as_out()).unwrap_err();
    assert!(err.to_string().contains("goals: value at row 4"), "{err}");
    assert!(solve_whole(&robot, &opts, &goals, 4, None, &start, out.as_out()).is_err());
    assert_eq!(out, TrajectoryBuffers::zeros(6, 6), "nothing computed");
}

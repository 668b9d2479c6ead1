//! The feed axis, and follow the leader through a port.
//!
//! A linear stage pushes the robot through a port at the origin along the `z` axis: at feed
//! position `depth` (from 0, the tip at the port, to the total length `L`, the base at the
//! port) the robot's base sits at `(0, 0, depth - L)` ([`base_at`]), its frame otherwise the
//! base frame's. Forward kinematics at a depth is the robot's, translated by the base
//! ([`positions_at`], [`pose_at`], [`fk_batch_at`]). A robot may declare its feed axis
//! ([`Robot::with_feed`], the `feed` key of robot files): its stage's travel
//! ([`depth_range`]) then bounds every depth; without one, depths lie in `[0, L]`.
//!
//! [`follow_the_leader`] moves the robot along a path that leaves the port: for each depth the
//! robot is fitted ([`crate::body`]) to the curve made of the `-z` axis from its base to
//! the port and then the path. Every link end past the port lies on the path, the tip leading;
//! the link ends still behind the port lie on the axis, the links there straight along it. Each
//! depth is warm-started from the depth before (from the start angles for the first), so that
//! the roll of every link is the least turn from where it was, and the angles move
//! continuously as the depth does. [`follow_the_leader_batch_into`] follows many paths at
//! once, in parallel on the crate's thread pool, each exactly as alone.

use crate::body::curve::check_samples;
use crate::body::fit::{Failure, FitScratch, batch_count, in_batch, per_task, place_on, tolerance};
use crate::error::{Error, Result};
use crate::fk::Pose;
use crate::model::{Robot, Vec3};
use crate::run::{Trajectory, TrajectoryBuffers, TrajectoryOut};
use std::ops::{ControlFlow, Range};

/// Where the base of `robot` sits at feed position `depth`: `(0, 0, depth - L)`, `L` the
/// robot's total length.
pub fn base_at(robot: &Robot, depth: f64) -> Vec3 {
    Vec3::new(0.0, 0.0, depth - robot.total_length())
}

/// The depths a feed stage of `robot` travels: its [feed axis](Robot::feed)'s range, the
/// whole of `[0, L]` when it declares none or has no feed axis.
pub fn depth_range(robot: &Robot) -> [f64; 2] {
    let total = robot.total_length();
    robot.feed().map_or([0.0, total], |f| f.travel(total))
}

/// Check one feed depth (`name` the argument, `k` its index in a list if any): finite and in
/// [`depth_range`].
pub(crate) fn check_depth(
    robot: &Robot,
    name: &'static str,
    k: Option<usize>,
    depth: f64,
) -> Result<()> {
    let [lo, hi] = depth_range(robot);
    let which = k.map_or(String::from("depth"), |k| format!("depth {k}"));
    let what = if !depth.is_finite() {
        format!("{which} is not finite ({depth})")
    } else if depth < lo || depth > hi {
        let range = if robot.feed().and_then(|f| f.range()).is_some() {
            "the robot's feed range"
        } else {
            "0 to the robot's total length"
        };
        format!("{which} is {depth}, outside [{lo}, {hi}] ({range})")
    } else {
        return Ok(());
    };
    Err(Error::InvalidArgument { name, what })
}

/// The link ends `p_0 .. p_n` of `angles` at feed position `depth`: forward kinematics
/// translated to the base at [`base_at`]. Errors as [`Robot::fk`]'s, and for a depth that is
/// not finite or lies outside [`depth_range`].
pub fn positions_at(robot: &Robot, angles: &[[f64; 3]], depth: f64) -> Result<Vec<Vec3>> {
    check_depth(robot, "depth", None, depth)?;
    let mut out = vec![Vec3::zeros(); robot.len() + 1];
    robot.positions_into(angles, &mut out)?;
    let base = base_at(robot, depth);
    for p in &mut out {
        *p += base;
    }
    Ok(out)
}

/// The pose of `angles` at feed position `depth`: [`Robot::fk`]'s, its link ends translated
/// to the base at [`base_at`] (the rotations and projections are the same: the stage only
/// translates). Errors as [`positions_at`]'s.
///
/// ```
/// use trunk_kinematics::{Action, Feed, Robot, body};
/// let robot = Robot::straight(&[1.0; 3], Action::Direct)?.with_feed(Feed::new())?;
/// let angles = [[0.1, -0.2, 0.3]; 3];
/// let pose = body::pose_at(&robot, &angles, 1.0)?;
/// let plain = robot.fk(&angles)?;
/// // The base 2 below the port: depth 1 less the total length 3.
/// assert_eq!(pose.positions[0], trunk_kinematics::Vec3::new(0.0, 0.0, -2.0));
/// assert_eq!(pose.end(), plain.end() + pose.positions[0]);
/// assert!(body::pose_at(&robot, &angles, 3.5).is_err());
/// # Ok::<(), trunk_kinematics::Error>(())
/// ```
pub fn pose_at(robot: &Robot, angles: &[[f64; 3]], depth: f64) -> Result<Pose> {
    check_depth(robot, "depth", None, depth)?;
    let mut pose = robot.fk(angles)?;
    let base = base_at(robot, depth);
    for p in &mut pose.positions {
        *p += base;
    }
    Ok(pose)
}

/// The end effector `p_n` of `angles` at feed position `depth`: [`Robot::end_effector`]'s,
/// translated to the base at [`base_at`]. Errors as [`positions_at`]'s.
pub fn end_effector_at(robot: &Robot, angles: &[[f64; 3]], depth: f64) -> Result<Vec3> {
    check_depth(robot, "depth", None, depth)?;
    Ok(robot.end_effector(angles)? + base_at(robot, depth))
}

/// Check the feed depths of a batch of configurations (`angles`, `B * n` rows): `B` depths,
/// each finite and in [`depth_range`] (an error names `depths` and the depth's index), as
/// [`fk_batch_at`] checks them before any work.
pub fn check_batch_depths(robot: &Robot, angles: &[[f64; 3]], depths: &[f64]) -> Result<()> {
    let n = robot.len();
    if depths.len() * n != angles.len() {
        return Err(Error::WrongLength {
            name: "depths",
            expected: angles.len() / n,
            got: depths.len(),
        });
    }
    for (k, &d) in depths.iter().enumerate() {
        check_depth(robot, "depths", Some(k), d)?;
    }
    Ok(())
}

/// Forward kinematics of a batch at feed depths: [`run::fk_batch`](crate::run::fk_batch) of
/// `angles` (`B * n` rows) into `out` (`B * (n + 1)` points), every configuration `b`
/// translated to the base at [`base_at`] for `depths[b]`. Every depth is checked first (an
/// error names it); returns the configurations done (fewer when `between` breaks).
pub fn fk_batch_at(
    robot: &Robot,
    angles: &[[f64; 3]],
    depths: &[f64],
    out: &mut [Vec3],
    between: impl FnMut(Range<usize>) -> ControlFlow<()>,
) -> Result<usize> {
    let n = robot.len();
    check_batch_depths(robot, angles, depths)?;
    let done = crate::run::fk_batch(robot, angles, out, between)?;
    for (ends, &depth) in out.chunks_exact_mut(n + 1).zip(depths).take(done) {
        let base = base_at(robot, depth);
        for p in ends {
            *p += base;
        }
    }
    Ok(done)
}

/// The result of [`follow_the_leader`].
#[derive(Debug, Clone, PartialEq)]
pub struct Follow {
    /// One step per depth: the angles, the correction table from the step before, the
    /// largest distance of a link end from its place as the step's error, one iteration, and
    /// the measured status of the [fit](crate::body).
    pub trajectory: Trajectory,
    /// The feed depths, one per step.
    pub depths: Vec<f64>,
    /// `T * n`: every link end's distance from its place (see [`Fit::distances`](crate::body::Fit::distances)).
    pub distances: Vec<f64>,
    /// The first step whose fit is not converged, and why.
    pub first_failure: Option<(usize, Failure)>,
}

/// Check the path (at least two samples from the port, leaving it towards `+z`) and the
/// depths (in [`depth_range`], never decreasing).
fn check(robot: &Robot, path: &[[f64; 3]], depths: &[f64]) -> Result<()> {
    check_path(robot, path)?;
    check_depths(robot, depths)
}

/// Check a path: at least two samples from the port, leaving it towards `+z`.
fn check_path(robot: &Robot, path: &[[f64; 3]]) -> Result<()> {
    check_samples("path", path)?;
    let first = Vec3::from(path[0]);
    if first.norm() > tolerance(robot) {
        return Err(Error::InvalidArgument {
            name: "path",
            what: format!(
                "the path must start at the port (0, 0, 0), its first sample is ({}, {}, {})",
                first.x, first.y, first.z
            ),
        });
    }
    let leaving = path[1..]
        .iter()
        .map(|p| Vec3::from(*p) - first)
        .find(|e| e.norm() > 0.0);
    if leaving.is_none_or(|e| e.z <= 0.0) {
        return Err(Error::InvalidArgument {
            name: "path",
            what: "the path must leave the port towards +z (its first segment of positive \
                   length has a positive z component)"
                .into(),
        });
    }
    Ok(())
}

/// Check depths: each in [`depth_range`], never decreasing.
fn check_depths(robot: &Robot, depths: &[f64]) -> Result<()> {
    let mut last = f64::NEG_INFINITY;
    for (k, &d) in depths.iter().enumerate() {
        check_depth(robot, "depths", Some(k), d)?;
        if d < last {
            return Err(Error::InvalidArgument {
                name: "depths",
                what: format!(
                    "depth {k} is {d}, below the depth before it ({last}): depths must not \
                     decrease"
                ),
            });
        }
        last = d;
    }
    Ok(())
}

/// Follow the leader along `path` (samples of a curve from the port at the origin, leaving it
/// towards `+z`; the polyline through them) at every feed position of `depths` (never
/// decreasing, each in [`depth_range`]: `[0, L]`, or the travel of the robot's feed axis),
/// from the start angles `start`: see the [module
/// docs](crate::body). A depth at which the robot cannot lie on the path (the path too
/// short, a bend its limits cannot make) is a step's status, and
/// [`first_failure`](Follow::first_failure) names it; bad input is an error naming the
/// argument.
///
/// ```
/// use trunk_kinematics::{Robot, Action, body};
/// let robot = Robot::straight(&[1.0; 6], Action::Direct)?;
/// // Out of the port, then a quarter circle of radius 4 towards x.
/// let path: Vec<[f64; 3]> = (0..=400)
///     .map(|k| {
///         let a = std::f64::consts::FRAC_PI_2 * k as f64 / 400.0;
///         [4.0 * (1.0 - a.cos()), 0.0, 4.0 * a.sin()]
///     })
///     .collect();
/// let depths: Vec<f64> = (0..=60).map(|k| 0.1 * k as f64).collect();
/// let follow = body::follow_the_leader(&robot, &path, &depths, &[[0.0; 3]; 6])?;
/// assert!(follow.trajectory.all_converged());
/// assert!(follow.distances.iter().all(|&d| d < 1e-9 * 6.0));
/// # Ok::<(), trunk_kinematics::Error>(())
/// ```
pub fn follow_the_leader(
    robot: &Robot,
    path: &[[f64; 3]],
    depths: &[f64],
    start: &[[f64; 3]],
) -> Result<Follow> {
    let n = robot.len();
    let mut buffers = TrajectoryBuffers::zeros(depths.len(), n);
    let mut distances = vec![0.0; depths.len() * n];
    let first_failure =
        follow_the_leader_into(robot, path, depths, start, buffers.as_out(), &mut distances)?;
    Ok(Follow {
        trajectory: buffers.into_trajectory(),
        depths: depths.to_vec(),
        distances,
        first_failure,
    })
}

/// [`follow_the_leader`] into the caller's buffers (`out` sized for `depths.len()` steps of
/// the robot's links, `distances` `T * n`), returning the first step that is not converged.
pub fn follow_the_leader_into(
    robot: &Robot,
    path: &[[f64; 3]],
    depths: &[f64],
    start: &[[f64; 3]],
    out: TrajectoryOut<'_>,
    distances: &mut [f64],
) -> Result<Option<(usize, Failure)>> {
    check(robot, path, depths)?;
    robot.check_rows("angles0", start)?;
    check_sizes(robot, depths.len(), &out, distances)?;
    let mut points = Vec::with_capacity(path.len() + 1);
    Ok(follow(
        robot,
        path,
        depths,
        start,
        out,
        distances,
        &mut points,
        &mut FitScratch::default(),
    ))
}

/// Check that `out` and `distances` hold `steps` steps of the robot's links.
fn check_sizes(
    robot: &Robot,
    steps: usize,
    out: &TrajectoryOut<'_>,
    distances: &[f64],
) -> Result<()> {
    let n = robot.len();
    let sizes = [
        ("angles", out.angles.len(), steps * n),
        ("corrections", out.corrections.len(), steps * n),
        ("sequences", out.sequences.len(), steps * n),
        ("rolls", out.rolls.len(), steps * n),
        ("error", out.error.len(), steps),
        ("iterations", out.iterations.len(), steps),
        ("status", out.status.len(), steps),
        ("distances", distances.len(), steps * n),
    ];
    for (name, got, expected) in sizes {
        if got != expected {
            return Err(Error::WrongLength {
                name,
                expected,
                got,
            });
        }
    }
    Ok(())
}

/// Follow the leader along one checked path into checked buffers (`points` and `scratch`
/// reused between paths).
#[allow(clippy::too_many_arguments)]
fn follow(
    robot: &Robot,
    path: &[[f64; 3]],
    depths: &[f64],
    start: &[[f64; 3]],
    out: TrajectoryOut<'_>,
    distances: &mut [f64],
    points: &mut Vec<Vec3>,
    scratch: &mut FitScratch,
) -> Option<(usize, Failure)> {
    let n = robot.len();
    // The curve of a depth: the base, then the path from the port.
    points.clear();
    points.push(Vec3::zeros());
    points.push(Vec3::zeros());
    points.extend(path[1..].iter().map(|p| Vec3::from(*p)));
    let mut previous = start.to_vec();
    let mut first_failure = None;
    for (k, &depth) in depths.iter().enumerate() {
        points[0] = base_at(robot, depth);
        let rows = k * n..(k + 1) * n;
        let outcome = place_on(
            robot,
            points,
            &previous,
            &mut out.angles[rows.clone()],
            &mut distances[rows.clone()],
            scratch,
        );
        previous.copy_from_slice(&out.angles[rows]);
        out.error[k] = outcome.worst;
        out.iterations[k] = 1;
        out.status[k] = outcome.status.code();
        if first_failure.is_none() {
            first_failure = outcome.failure.map(|f| (k, f));
        }
    }
    // The paper's correction table of every step from the one before.
    let mut place = crate::ik::step_two::PlaceScratch::default();
    let (corrections, sequences, rolls) = (out.corrections, out.sequences, out.rolls);
    robot.tabulate(start, out.angles, &mut place, |k, i, c| {
        let row = k * n + i;
        corrections[row] = [c.fx, c.fy];
        sequences[row] = c.sequence.index();
        rolls[row] = c.roll;
    });
    first_failure
}

/// Follow the leader along many paths: `paths` is `B` paths of `samples` samples each, one
/// after the other (`B * samples` rows); `depths` is `steps` depths shared by every path, or
/// `B * steps` (each path's own, one after the other); every path starts from `start`. `out`
/// receives `B * steps` steps (path by path) and `distances` `B * steps * n`; returns every
/// path's first step that is not converged. Everything is checked before any path is
/// followed (an error names the path). The paths are followed in parallel on the crate's
/// thread pool ([`crate::run::pool`]), each exactly as [`follow_the_leader`] follows it
/// alone: the results are bit-identical to one call per path, whatever the number of threads.
///
/// ```
/// use trunk_kinematics::{Action, Robot, TrajectoryBuffers, body};
/// let robot = Robot::straight(&[1.0; 4], Action::Direct)?;
/// // Two quarter circles out of the port, of radius 3 and 5, one after the other.
/// let arc = |r: f64| (0..=100).map(move |k| {
///     let a = std::f64::consts::FRAC_PI_2 * k as f64 / 100.0;
///     [r * (1.0 - a.cos()), 0.0, r * a.sin()]
/// });
/// let paths: Vec<[f64; 3]> = arc(3.0).chain(arc(5.0)).collect();
/// let depths: Vec<f64> = (0..=8).map(|k| 0.5 * k as f64).collect();
/// let mut buffers = TrajectoryBuffers::zeros(2 * depths.len(), 4);
/// let mut distances = vec![0.0; 2 * depths.len() * 4];
/// let start = [[0.0; 3]; 4];
/// let failures = body::follow_the_leader_batch_into(
///     &robot, &paths, 101, &depths, depths.len(), &start, buffers.as_out(), &mut distances,
/// )?;
/// assert_eq!(failures, [None, None]);
/// let second = body::follow_the_leader(&robot, &paths[101..], &depths, &start)?;
/// assert_eq!(buffers.angles[depths.len() * 4..], second.trajectory.angles[..]);
/// # Ok::<(), trunk_kinematics::Error>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn follow_the_leader_batch_into(
    robot: &Robot,
    paths: &[[f64; 3]],
    samples: usize,
    depths: &[f64],
    steps: usize,
    start: &[[f64; 3]],
    out: TrajectoryOut<'_>,
    distances: &mut [f64],
) -> Result<Vec<Option<(usize, Failure)>>> {
    let n = robot.len();
    let count = batch_count("path", paths.len(), samples)?;
    let shared = depths.len() == steps;
    if !shared && depths.len() != count * steps {
        return Err(Error::InvalidArgument {
            name: "depths",
            what: format!(
                "expected {steps} depths (shared by every path) or {} ({count} paths of \
                 {steps}), got {}",
                count * steps,
                depths.len()
            ),
        });
    }
    let depths_of = |b: usize| -> &[f64] {
        if shared {
            depths
        } else {
            &depths[b * steps..(b + 1) * steps]
        }
    };
    for (b, path) in paths.chunks_exact(samples).enumerate() {
        check_path(robot, path).map_err(|e| in_batch(e, "path", b, samples))?;
        if !shared || b == 0 {
            check_depths(robot, depths_of(b)).map_err(|e| in_batch(e, "path", b, steps))?;
        }
    }
    robot.check_rows("angles0", start)?;
    check_sizes(robot, count * steps, &out, distances)?;
    let mut failures = vec![None; count];
    if count == 0 || steps == 0 {
        return Ok(failures);
    }
    let per = per_task(count);
    let tasks: Vec<_> = out
        .split(per * steps, n)
        .into_iter()
        .zip(distances.chunks_mut(per * steps * n))
        .zip(failures.chunks_mut(per))
        .enumerate()
        .collect();
    crate::run::pool::try_for_each(tasks, |(task, ((out, distances), failures))| {
        let mut points = Vec::with_capacity(samples + 1);
        let mut scratch = FitScratch::default();
        let pieces = out.split(steps, n);
        for (j, ((out, d), failure)) in pieces
            .into_iter()
            .zip(distances.chunks_mut(steps * n))
            .zip(failures.iter_mut())
            .enumerate()
        {
            let b = task * per + j;
            let path = &paths[b * samples..(b + 1) * samples];
            *failure = follow(
                robot,
                path,
                depths_of(b),
                start,
                out,
                d,
                &mut points,
                &mut scratch,
            );
        }
        Ok::<(), Error>(())
    })?;
    Ok(failures)
}

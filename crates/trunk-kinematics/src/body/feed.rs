//! The feed axis, and follow the leader through a port.
//!
//! A linear stage pushes the robot through a port at the origin along the `z` axis: at feed
//! position `depth` (from 0, the tip at the port, to the total length `L`, the base at the
//! port) the robot's base sits at `(0, 0, depth - L)` ([`base_at`]), its frame otherwise the
//! base frame's. Forward kinematics at a depth is the robot's, translated by the base
//! ([`positions_at`]).
//!
//! [`follow_the_leader`] moves the robot along a path that leaves the port: for each depth the
//! robot is fitted ([`crate::body::fit`]) to the curve made of the `-z` axis from its base to
//! the port and then the path. Every link end past the port lies on the path, the tip leading;
//! the link ends still behind the port lie on the axis, the links there straight along it. Each
//! depth is warm-started from the depth before (from the start angles for the first), so that
//! the roll of every link is the least turn from where it was, and the angles move
//! continuously as the depth does.

use crate::body::curve::check_samples;
use crate::body::fit::{Failure, FitScratch, place_on, tolerance};
use crate::error::{Error, Result};
use crate::model::{Robot, Vec3};
use crate::run::{Trajectory, TrajectoryBuffers, TrajectoryOut};

/// Where the base of `robot` sits at feed position `depth`: `(0, 0, depth - L)`, `L` the
/// robot's total length.
pub fn base_at(robot: &Robot, depth: f64) -> Vec3 {
    Vec3::new(0.0, 0.0, depth - robot.total_length())
}

/// The link ends `p_0 .. p_n` of `angles` at feed position `depth`: forward kinematics
/// translated to the base at [`base_at`]. Errors as [`Robot::fk`]'s, and for a depth that is
/// not finite.
pub fn positions_at(robot: &Robot, angles: &[[f64; 3]], depth: f64) -> Result<Vec<Vec3>> {
    if !depth.is_finite() {
        return Err(Error::InvalidArgument {
            name: "depth",
            what: format!("expected a finite number, got {depth}"),
        });
    }
    let mut out = vec![Vec3::zeros(); robot.len() + 1];
    robot.positions_into(angles, &mut out)?;
    let base = base_at(robot, depth);
    for p in &mut out {
        *p += base;
    }
    Ok(out)
}

/// The result of [`follow_the_leader`].
#[derive(Debug, Clone, PartialEq)]
pub struct Follow {
    /// One step per depth: the angles, the correction table from the step before, the
    /// largest distance of a link end from its place as the step's error, one iteration, and
    /// the measured status of the [fit](crate::body::fit).
    pub trajectory: Trajectory,
    /// The feed depths, one per step.
    pub depths: Vec<f64>,
    /// `T * n`: every link end's distance from its place (see [`Fit::distances`](crate::body::Fit::distances)).
    pub distances: Vec<f64>,
    /// The first step whose fit is not converged, and why.
    pub first_failure: Option<(usize, Failure)>,
}

/// Check the path (at least two samples from the port, leaving it towards `+z`) and the
/// depths (finite, in `[0, L]`, never decreasing).
fn check(robot: &Robot, path: &[[f64; 3]], depths: &[f64]) -> Result<()> {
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
    let total = robot.total_length();
    let mut last = f64::NEG_INFINITY;
    for (k, &d) in depths.iter().enumerate() {
        let what = if !d.is_finite() {
            format!("depth {k} is not finite ({d})")
        } else if d < 0.0 || d > total {
            format!("depth {k} is {d}, outside [0, {total}] (0 to the robot's total length)")
        } else if d < last {
            format!(
                "depth {k} is {d}, below the depth before it ({last}): depths must not decrease"
            )
        } else {
            last = d;
            continue;
        };
        return Err(Error::InvalidArgument {
            name: "depths",
            what,
        });
    }
    Ok(())
}

/// Follow the leader along `path` (samples of a curve from the port at the origin, leaving it
/// towards `+z`; the polyline through them) at every feed position of `depths` (never
/// decreasing, each in `[0, L]`), from the start angles `start`: see the [module
/// docs](crate::body::feed). A depth at which the robot cannot lie on the path (the path too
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
    let (steps, n) = (depths.len(), robot.len());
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
    // The curve of a depth: the base, then the path from the port.
    let mut points: Vec<Vec3> = Vec::with_capacity(path.len() + 1);
    points.push(Vec3::zeros());
    points.push(Vec3::zeros());
    points.extend(path[1..].iter().map(|p| Vec3::from(*p)));
    let mut scratch = FitScratch::default();
    let mut previous = start.to_vec();
    let mut first_failure = None;
    for (k, &depth) in depths.iter().enumerate() {
        points[0] = base_at(robot, depth);
        let rows = k * n..(k + 1) * n;
        let outcome = place_on(
            robot,
            &points,
            &previous,
            &mut out.angles[rows.clone()],
            &mut distances[rows.clone()],
            &mut scratch,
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
    Ok(first_failure)
}

//! The trunk fitted to a curve: every link end on the curve, in order along it.
//!
//! From the base, each link end is the first point of the rest of the curve at the link's
//! chord length from the link's start ([`sphere_exit`]): the chord, not the link's shape,
//! joins one joint centre to the next, so straight and curved links (and either action) are
//! placed alike. The links are then turned onto the chord directions by step II of the
//! default method ([`Robot::place_links`](crate::ik::step_two)), with each roll chosen as
//! that method chooses it: the least turn from the start's angles, within the angle limits
//! where some roll fits them.
//!
//! The result is measured, not assumed: the link ends by forward kinematics, their distances
//! to the places found on the curve, every angle and bend against the robot's limits. Its
//! [`Status`] is [`Converged`](Status::Converged) only when every link end lies within `1e-9`
//! of the reach of its place and every limit holds; [`Unreachable`](Status::Unreachable) when
//! the curve ends before a link end can be placed (the rest of the chain then points at the
//! curve's end, straight); [`OutsideLimits`](Status::OutsideLimits) when the ends lie on the
//! curve but a joint cannot make the bend within its angle limits or bend cone. [`Failure`]
//! says which link, why, and by how much.

use crate::body::curve::{CurvePoint, check_samples, distance_to, farthest, sphere_exit};
use crate::error::{Error, Result};
use crate::ik::solve::Status;
use crate::ik::step_two::PlaceScratch;
use crate::model::link::bend_angle;
use crate::model::{Mat3, Robot, Vec3};

/// Why a fit is not [`Converged`](Status::Converged).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Reason {
    /// The curve ends before the link's end can be placed on it; the amount is the length
    /// missing (the link's chord length less the farthest the rest of the curve gets from the
    /// link's start).
    CurveTooShort,
    /// An activation angle of the link's actuator breaks its angle limits for every roll; the
    /// amount is the excess of the angles returned (radians).
    AngleLimit,
    /// The bend between the link and its parent exceeds the link's bend limit (cone); the
    /// amount is the excess (radians).
    BendLimit,
    /// The link's end, measured by forward kinematics, lies farther than the tolerance from
    /// its place on the curve; the amount is the distance.
    OffCurve,
}

impl Reason {
    /// Every reason, by [`code`](Reason::code) less one.
    pub const ALL: [Reason; 4] = [
        Reason::CurveTooShort,
        Reason::AngleLimit,
        Reason::BendLimit,
        Reason::OffCurve,
    ];

    /// A short name: `"curve too short"`, `"angle limit"`, `"bend limit"`, `"off curve"`.
    pub fn name(self) -> &'static str {
        match self {
            Reason::CurveTooShort => "curve too short",
            Reason::AngleLimit => "angle limit",
            Reason::BendLimit => "bend limit",
            Reason::OffCurve => "off curve",
        }
    }

    /// Its code in raw buffers: 1 to 4 (0 stands for no failure).
    pub fn code(self) -> u8 {
        match self {
            Reason::CurveTooShort => 1,
            Reason::AngleLimit => 2,
            Reason::BendLimit => 3,
            Reason::OffCurve => 4,
        }
    }
}

/// The first link (from the base) that a fit cannot place, and by how much.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Failure {
    /// The link, 1-based as in the paper.
    pub link: usize,
    /// Why.
    pub reason: Reason,
    /// By how much: a length for [`Reason::CurveTooShort`] and [`Reason::OffCurve`], radians
    /// for the limits.
    pub amount: f64,
}

/// A fit of the trunk to a curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The activation angles, one row per link.
    pub angles: Vec<[f64; 3]>,
    /// For every link end `p_1 .. p_n` (by forward kinematics of `angles`): its distance to
    /// its place on the curve, or for a link end the curve was too short to place, its
    /// distance to the curve (the nearest point of the polyline).
    pub distances: Vec<f64>,
    /// The measured status (see the [module docs](crate::body)).
    pub status: Status,
    /// The first link that is not placed as asked, if any.
    pub failure: Option<Failure>,
}

/// The tolerance of a placement: `1e-9` of the reach.
pub(crate) fn tolerance(robot: &Robot) -> f64 {
    1e-9 * robot.total_length()
}

/// Reusable buffers of fits: nothing is allocated once they are sized.
#[derive(Debug, Clone, Default)]
pub struct FitScratch {
    targets: Vec<Vec3>,
    directions: Vec<Vec3>,
    locals: Vec<Mat3>,
    positions: Vec<Vec3>,
    place: PlaceScratch,
}

/// The outcome of one placement, without its buffers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Outcome {
    pub(crate) status: Status,
    pub(crate) failure: Option<Failure>,
    /// The largest of the distances.
    pub(crate) worst: f64,
}

/// Place the robot with its base at `base` (`points[0]`, which the caller has set there) on
/// the polyline `points`, from `start`: angles into `angles`, the link ends' distances into
/// `distances` (both `n` long). Everything checked by the caller.
pub(crate) fn place_on(
    robot: &Robot,
    points: &[Vec3],
    start: &[[f64; 3]],
    angles: &mut [[f64; 3]],
    distances: &mut [f64],
    sc: &mut FitScratch,
) -> Outcome {
    let n = robot.len();
    let base = points[0];
    sc.targets.resize(n, Vec3::zeros());
    sc.directions.resize(n, Vec3::z());
    sc.positions.resize(n + 1, Vec3::zeros());
    // Step I from the curve: the link ends, and the chords' directions.
    let mut from = CurvePoint::start(points);
    let mut placed = n;
    let mut failure = None;
    for (i, link) in robot.links().iter().enumerate() {
        let r = link.length();
        match sphere_exit(points, from, &from.point, r) {
            Some(end) => {
                sc.targets[i] = end.point;
                sc.directions[i] = (end.point - from.point).normalize();
                from = end;
            }
            None => {
                let reach = farthest(points, from, &from.point);
                failure = Some(Failure {
                    link: i + 1,
                    reason: Reason::CurveTooShort,
                    amount: r - reach,
                });
                let towards = points[points.len() - 1] - from.point;
                let previous = if i > 0 {
                    sc.directions[i - 1]
                } else {
                    Vec3::z()
                };
                let d = if towards.norm() > 0.0 {
                    towards.normalize()
                } else {
                    previous
                };
                sc.directions[i..].fill(d);
                placed = i;
                break;
            }
        }
    }
    // Step II: the default method's placement, rolls chosen from the start.
    sc.locals.clear();
    sc.locals
        .extend((0..n).map(|i| robot.local_rotation(i, &start[i])));
    robot.place_links(start, &sc.locals, &sc.directions, angles, &mut sc.place);
    // The measurement.
    robot.positions_batch_unchecked(angles, &mut sc.positions);
    let mut worst = 0.0f64;
    for (i, distance) in distances.iter_mut().enumerate().take(n) {
        let p = base + sc.positions[i + 1];
        *distance = if i < placed {
            (p - sc.targets[i]).norm()
        } else {
            distance_to(points, &p)
        };
        worst = worst.max(*distance);
    }
    let tol = tolerance(robot);
    if failure.is_none() {
        failure = limit_failure(robot, angles, &sc.positions);
    }
    if failure.is_none() {
        failure = distances.iter().position(|&d| d > tol).map(|i| Failure {
            link: i + 1,
            reason: Reason::OffCurve,
            amount: distances[i],
        });
    }
    let status = match failure.map(|f| f.reason) {
        None => Status::Converged,
        Some(Reason::CurveTooShort | Reason::OffCurve) => Status::Unreachable,
        Some(Reason::AngleLimit | Reason::BendLimit) => Status::OutsideLimits,
    };
    Outcome {
        status,
        failure,
        worst,
    }
}

/// The first link whose angles or bend break its limits (with the slack of the solvers'
/// measurement), from the link ends `positions` of `angles`.
fn limit_failure(robot: &Robot, angles: &[[f64; 3]], positions: &[Vec3]) -> Option<Failure> {
    if !robot.any_bend_limit() && robot.links().iter().all(|l| l.angle_limits().is_none()) {
        return None;
    }
    let mut parent = Vec3::z();
    for (i, (link, t)) in robot.links().iter().zip(angles).enumerate() {
        let projection = positions[i + 1] - positions[i];
        if let Some(lims) = link.angle_limits() {
            let excess = t
                .iter()
                .zip(lims)
                .map(|(t, [lo, hi])| (lo - t).max(t - hi))
                .fold(0.0f64, f64::max);
            if excess > 1e-9 {
                return Some(Failure {
                    link: i + 1,
                    reason: Reason::AngleLimit,
                    amount: excess,
                });
            }
        }
        if !link.bend_fits(&parent, &projection) {
            let limit = link.bend_limit().unwrap_or(std::f64::consts::PI);
            return Some(Failure {
                link: i + 1,
                reason: Reason::BendLimit,
                amount: bend_angle(&parent, &projection) - limit,
            });
        }
        parent = projection;
    }
    None
}

/// Check that `start` has a finite row per link and `curve` is a curve of at least two
/// samples whose first lies at `base` (to `1e-9` of the reach).
fn check(robot: &Robot, curve: &[[f64; 3]], start: &[[f64; 3]], base: &Vec3) -> Result<()> {
    check_samples("curve", curve)?;
    robot.check_rows("angles0", start)?;
    let first = Vec3::from(curve[0]);
    if (first - base).norm() > tolerance(robot) {
        return Err(Error::InvalidArgument {
            name: "curve",
            what: format!(
                "the curve must start at the base ({}, {}, {}), its first sample is ({}, {}, {})",
                base.x, base.y, base.z, first.x, first.y, first.z
            ),
        });
    }
    Ok(())
}

/// The trunk fitted to `curve` (samples of a space curve from the base, the polyline through
/// them), from the start angles `start` (one row per link): see the [module
/// docs](crate::body). Bad input (fewer than two samples, a value not finite, a curve
/// not starting at the base, start angles of another robot) is an error naming the argument;
/// a curve the robot cannot follow is a status.
///
/// ```
/// use trunk_kinematics::{Robot, Action, Status, body};
/// let robot = Robot::straight(&[1.0; 4], Action::Direct)?;
/// // A quarter circle of radius 3 from the base, rising along z, bending towards x.
/// let curve: Vec<[f64; 3]> = (0..=200)
///     .map(|k| {
///         let a = std::f64::consts::FRAC_PI_2 * k as f64 / 200.0;
///         [3.0 * (1.0 - a.cos()), 0.0, 3.0 * a.sin()]
///     })
///     .collect();
/// let fit = body::fit_curve(&robot, &curve, &[[0.0; 3]; 4])?;
/// assert_eq!(fit.status, Status::Converged);
/// assert!(fit.distances.iter().all(|&d| d < 1e-12));
/// # Ok::<(), trunk_kinematics::Error>(())
/// ```
pub fn fit_curve(robot: &Robot, curve: &[[f64; 3]], start: &[[f64; 3]]) -> Result<Fit> {
    let mut scratch = FitScratch::default();
    let n = robot.len();
    let mut angles = vec![[0.0; 3]; n];
    let mut distances = vec![0.0; n];
    let mut points = Vec::new();
    let outcome = fit_curve_into(
        robot,
        curve,
        start,
        &mut angles,
        &mut distances,
        &mut points,
        &mut scratch,
    )?;
    Ok(Fit {
        angles,
        distances,
        status: outcome.0,
        failure: outcome.1,
    })
}

/// [`fit_curve`] into the caller's buffers (`angles` and `distances` one entry per link,
/// `points` a buffer for the curve's samples), returning the status and the failure: with
/// reused buffers nothing is allocated.
#[allow(clippy::too_many_arguments)]
pub fn fit_curve_into(
    robot: &Robot,
    curve: &[[f64; 3]],
    start: &[[f64; 3]],
    angles: &mut [[f64; 3]],
    distances: &mut [f64],
    points: &mut Vec<Vec3>,
    scratch: &mut FitScratch,
) -> Result<(Status, Option<Failure>)> {
    check(robot, curve, start, &Vec3::zeros())?;
    let n = robot.len();
    for (name, got) in [("angles", angles.len()), ("distances", distances.len())] {
        if got != n {
            return Err(Error::WrongLength {
                name: if name == "angles" {
                    "angles"
                } else {
                    "distances"
                },
                expected: n,
                got,
            });
        }
    }
    points.clear();
    points.extend(curve.iter().map(|p| Vec3::from(*p)));
    points[0] = Vec3::zeros();
    let outcome = place_on(robot, points, start, angles, distances, scratch);
    Ok((outcome.status, outcome.failure))
}

/// An error of item `b` of a batch (`rows` rows each, named `what` in messages): the message
/// of an invalid argument prefixed with `"{what} {b}: "`, a value that is not finite at its
/// row in the whole batch.
pub(crate) fn in_batch(e: Error, what: &str, b: usize, rows: usize) -> Error {
    match e {
        Error::InvalidArgument { name, what: why } => Error::InvalidArgument {
            name,
            what: format!("{what} {b}: {why}"),
        },
        Error::NotFinite {
            name,
            row,
            col,
            value,
        } => Error::NotFinite {
            name,
            row: b * rows + row,
            col,
            value,
        },
        e => e,
    }
}

/// The number of items of a batch of `rows` rows, `per` rows each (`name` the argument):
/// an error unless `per >= 2` and the rows are a whole number of items.
pub(crate) fn batch_count(name: &'static str, rows: usize, per: usize) -> Result<usize> {
    if per < 2 {
        return Err(Error::InvalidArgument {
            name,
            what: format!("a {name} needs at least 2 samples, got {per}"),
        });
    }
    if !rows.is_multiple_of(per) {
        return Err(Error::InvalidArgument {
            name,
            what: format!("{rows} rows are not a whole number of {name}s of {per} samples"),
        });
    }
    Ok(rows / per)
}

/// Items of a batch per task on the thread pool: about eight tasks per thread (so that
/// uneven items even out), at least one item each.
pub(crate) fn per_task(count: usize) -> usize {
    count.div_ceil(8 * crate::run::threads()).max(1)
}

/// Many curves, each fitted from `start` ([`fit_curve`]): `curves` is `B` curves of `m`
/// samples each, one after the other (`B * m` rows); `angles` receives `B * n` rows,
/// `distances` `B * n`, and `out` the `B` statuses and failures, in order. Every curve is
/// checked before any is fitted (an error names the curve). The curves are fitted in parallel
/// on the crate's thread pool ([`crate::run::pool`]), each as [`fit_curve`] fits it alone:
/// the results are bit-identical to one call per curve, whatever the number of threads.
pub fn fit_curves_into(
    robot: &Robot,
    curves: &[[f64; 3]],
    samples: usize,
    start: &[[f64; 3]],
    angles: &mut [[f64; 3]],
    distances: &mut [f64],
    mut out: impl FnMut(usize, Status, Option<Failure>),
) -> Result<()> {
    let n = robot.len();
    let count = batch_count("curve", curves.len(), samples)?;
    if angles.len() != count * n || distances.len() != count * n {
        return Err(Error::WrongLength {
            name: "angles",
            expected: count * n,
            got: angles.len().min(distances.len()),
        });
    }
    for (b, curve) in curves.chunks_exact(samples).enumerate() {
        check(robot, curve, start, &Vec3::zeros()).map_err(|e| in_batch(e, "curve", b, samples))?;
    }
    let mut outcomes = vec![(Status::Converged, None); count];
    let per = per_task(count);
    let tasks: Vec<_> = curves
        .chunks(per * samples)
        .zip(angles.chunks_mut(per * n))
        .zip(distances.chunks_mut(per * n))
        .zip(outcomes.chunks_mut(per))
        .collect();
    crate::run::pool::try_for_each(tasks, |(((curves, angles), distances), outcomes)| {
        let mut scratch = FitScratch::default();
        let mut points = Vec::with_capacity(samples);
        for (((curve, a), d), o) in curves
            .chunks_exact(samples)
            .zip(angles.chunks_exact_mut(n))
            .zip(distances.chunks_exact_mut(n))
            .zip(outcomes.iter_mut())
        {
            points.clear();
            points.extend(curve.iter().map(|p| Vec3::from(*p)));
            points[0] = Vec3::zeros();
            let outcome = place_on(robot, &points, start, a, d, &mut scratch);
            *o = (outcome.status, outcome.failure);
        }
        Ok::<(), Error>(())
    })?;
    for (b, (status, failure)) in outcomes.into_iter().enumerate() {
        out(b, status, failure);
    }
    Ok(())
}

//! What a solve works on and what it reports: the options ([`SolveOptions`], [`Method`],
//! [`Sphere`] obstacles), the problem once they are checked (`Settings`, `Problem`), and the
//! result ([`Solution`], the measured [`Status`]). Shared by every method (the default and
//! paper pipelines of [`crate::ik::solve`], FABRIK of [`crate::ik::fabrik`], the baselines),
//! so that none of them imports another's module for its types.

use crate::error::{Error, Result};
use crate::geometric::Correction;
use crate::model::Vec3;

/// Default relative tolerance: `tol = DEFAULT_RELATIVE_TOL * total_length`.
pub const DEFAULT_RELATIVE_TOL: f64 = 1e-9;

/// Default iteration cap. Unconstrained reachable goals take one or two iterations; bend limits
/// (cones) slow FABRIK down, to a median of ~120 and a p99 of ~600 iterations for eight links
/// with 0.5 rad cones, so the cap leaves room for them.
pub const DEFAULT_MAX_ITER: usize = 1000;

/// A spherical obstacle that no link segment may enter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre of the sphere (base frame).
    pub centre: Vec3,
    /// Radius (non-negative).
    pub radius: f64,
}

impl Sphere {
    /// A sphere with the given centre and radius.
    pub fn new(centre: Vec3, radius: f64) -> Sphere {
        Sphere { centre, radius }
    }

    /// Distance from the centre to the segment `a b`.
    pub fn segment_distance(&self, a: &Vec3, b: &Vec3) -> f64 {
        let ab = b - a;
        let len2 = ab.norm_squared();
        let t = if len2 > 0.0 {
            ((self.centre - a).dot(&ab) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (a + ab * t - self.centre).norm()
    }

    /// Whether the segment `a b` enters the sphere (distance strictly below the radius).
    pub fn intersects_segment(&self, a: &Vec3, b: &Vec3) -> bool {
        self.segment_distance(a, b) < self.radius
    }
}

/// Check obstacles: finite centres within [`MAX_MAGNITUDE`](crate::MAX_MAGNITUDE), radii
/// non-negative and at most that.
pub(crate) fn check_obstacles(obstacles: &[Sphere]) -> Result<()> {
    for (k, s) in obstacles.iter().enumerate() {
        let c = s.centre;
        crate::error::check_coordinate_rows("obstacles", &[[c.x, c.y, c.z]])?;
        if !(s.radius >= 0.0 && s.radius <= crate::error::MAX_MAGNITUDE) {
            return Err(Error::InvalidArgument {
                name: "obstacles",
                what: format!(
                    "obstacle {k}: radius must be non-negative and at most {:e}, got {:?}",
                    crate::error::MAX_MAGNITUDE,
                    s.radius
                ),
            });
        }
    }
    Ok(())
}

/// Which inverse-kinematics method [`Robot::solve`](crate::Robot::solve) runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum Method {
    /// The default. On robots whose limits are bend cones (or symmetric ranges that cones
    /// describe): the backbone of least bending ([`crate::ik::step_one`]; FABRIK with obstacles
    /// or where it fails), then every link turned onto it with its roll chosen for continuity
    /// and limits ([`crate::ik::step_two`]); damped least squares from that answer when it breaks an
    /// angle limit. On robots with locked axes (2-DOF actuators, braked joints) or ranges not
    /// symmetric about 0: Newton steps in the free angles themselves, inside the ranges (the
    /// tracking solver, see `docs/kinematics.md`). With obstacles, the answer without them
    /// unless it enters one.
    #[default]
    Geometric,
    /// The paper's method as it stands: FABRIK's backbone ([`crate::ik::fabrik`]) and the
    /// paper's geometric step ([`Robot::correct`](crate::Robot::correct), nearest branch), which carries each link's
    /// roll along.
    Paper,
    /// Resolved motion: Newton steps with the Jacobian pseudo-inverse ([`crate::ik::baselines`]).
    ResolvedMotion,
    /// Damped least squares with a Levenberg–Marquardt adaptive damping ([`crate::ik::baselines`]).
    DampedLeastSquares,
}

impl Method {
    /// `"geometric"`, `"paper"`, `"rm"` or `"dls"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Geometric => "geometric",
            Method::Paper => "paper",
            Method::ResolvedMotion => "rm",
            Method::DampedLeastSquares => "dls",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "geometric" => Ok(Method::Geometric),
            "paper" => Ok(Method::Paper),
            "rm" => Ok(Method::ResolvedMotion),
            "dls" => Ok(Method::DampedLeastSquares),
            _ => Err(Error::InvalidArgument {
                name: "method",
                what: format!("expected \"geometric\", \"paper\", \"rm\" or \"dls\", got {s:?}"),
            }),
        }
    }
}

/// How a solve ended, decided by measurement (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Status {
    /// FK of the returned angles is within `tol` of the goal, no obstacle is entered and every
    /// angle and bend lies within the robot's limits.
    Converged,
    /// The goal is provably out of reach; the result is the nearest configuration found.
    Unreachable,
    /// Neither converged nor provably unreachable within the iteration cap.
    MaxIter,
    /// The returned configuration enters an obstacle.
    Blocked,
    /// FK of the returned angles is within `tol` of the goal, but an angle or a bend breaks the
    /// robot's limits (never reported as converged).
    OutsideLimits,
}

impl Status {
    /// Every status, by [`code`](Status::code).
    pub const ALL: [Status; 5] = [
        Status::Converged,
        Status::Unreachable,
        Status::MaxIter,
        Status::Blocked,
        Status::OutsideLimits,
    ];

    /// The small integer code of the status in the raw buffers of [`TrajectoryOut`] and in the Python and CLI outputs: its index in
    /// [`Status::ALL`] and in [`STATUS_NAMES`](crate::STATUS_NAMES).
    ///
    /// [`TrajectoryOut`]: crate::TrajectoryOut
    pub fn code(self) -> u8 {
        match self {
            Status::Converged => 0,
            Status::Unreachable => 1,
            Status::MaxIter => 2,
            Status::Blocked => 3,
            Status::OutsideLimits => 4,
        }
    }

    /// The status of a [`code`](Status::code), if it is one.
    ///
    /// ```
    /// use trunk_kinematics::Status;
    /// for s in Status::ALL {
    ///     assert_eq!(Status::from_code(s.code()), Some(s));
    /// }
    /// assert_eq!(Status::from_code(5), None);
    /// ```
    pub fn from_code(code: u8) -> Option<Status> {
        Status::ALL.get(usize::from(code)).copied()
    }

    /// `"converged"`, `"unreachable"`, `"max_iter"`, `"blocked"` or `"outside_limits"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::OutsideLimits => "outside_limits",
            Status::Converged => "converged",
            Status::Unreachable => "unreachable",
            Status::MaxIter => "max_iter",
            Status::Blocked => "blocked",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Options of [`Robot::solve`](crate::Robot::solve); `SolveOptions::default()` is the geometric method with the
/// default tolerance and iteration cap, no direction and no obstacles.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SolveOptions {
    /// Absolute tolerance on the error (a length); default `1e-9 * total_length`.
    pub tol: Option<f64>,
    /// Iteration cap; default [`DEFAULT_MAX_ITER`]. Every method counts its iterations against
    /// it and stops there with [`Status::MaxIter`] unless it has converged; a start that solves
    /// the goal takes 0. One iteration is, for the default method, one Newton step of the
    /// backbone of least bending (a tracking step of a trajectory counts as one), or one
    /// FABRIK pass (backward and forward), or one Newton step of the tracking solver; for
    /// [`Method::Paper`], one FABRIK pass; for the baselines, one Jacobian step, a refused one
    /// (damped least squares raising its damping) included.
    pub max_iter: Option<usize>,
    /// Optional goal direction of the last link's kinematic line (any non-zero length).
    pub direction: Option<Vec3>,
    /// Spherical obstacles no link segment may enter.
    pub obstacles: Vec<Sphere>,
    /// The method.
    pub method: Method,
}

/// The result of [`Robot::solve`](crate::Robot::solve).
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Activation angles `(tx, ty, tz)` per joint.
    pub angles: Vec<[f64; 3]>,
    /// The paper's correction table (fx, fy, S per link) from the start angles to `angles`
    /// (geometric method); empty for the baselines, which do not produce one.
    pub corrections: Vec<Correction>,
    /// Measured error (a length, see the module docs); for an unreachable goal the remaining
    /// distance.
    pub error: f64,
    /// Iterations used (backbone passes, or Jacobian steps including rejected ones).
    pub iterations: usize,
    /// How the solve ended.
    pub status: Status,
    /// Whether the returned angles lie within every link's angle limits and every bend within
    /// its bend limit, checked independently on the result (`true` without limits).
    pub within_limits: bool,
}

/// Validated inputs of one solve.
#[derive(Debug, Clone)]
pub(crate) struct Problem<'a> {
    pub goal: Vec3,
    pub start: &'a [[f64; 3]],
    pub tol: f64,
    pub max_iter: usize,
    /// Unit goal direction.
    pub direction: Option<Vec3>,
    pub obstacles: &'a [Sphere],
}

/// The options of a solve, checked once ([`Robot::validate_options`](crate::Robot::validate_options)): the trajectory and batch
/// runners check them once per call, not once per step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Settings<'a> {
    pub tol: f64,
    pub max_iter: usize,
    /// Unit goal direction of `options.direction`.
    pub direction: Option<Vec3>,
    pub obstacles: &'a [Sphere],
    pub method: Method,
}

impl<'a> Settings<'a> {
    /// The problem of one goal from `start` (both checked by the caller), with the unit
    /// `direction` if given (else the options' direction).
    pub(crate) fn problem<'b>(
        &self,
        goal: &Vec3,
        start: &'b [[f64; 3]],
        direction: Option<Vec3>,
    ) -> Problem<'b>
    where
        'a: 'b,
    {
        Problem {
            goal: *goal,
            start,
            tol: self.tol,
            max_iter: self.max_iter,
            direction: direction.or(self.direction),
            obstacles: self.obstacles,
        }
    }
}

/// The unit vector along a finite, non-zero `d`; scaled first, so that huge and tiny
/// directions normalize exactly too.
#[inline]
pub(crate) fn unit_direction(d: &Vec3) -> Vec3 {
    (d / d.amax()).normalize()
}

/// What the measurement of a solve found (a [`Solution`] without its angle tables).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Outcome {
    pub error: f64,
    pub iterations: usize,
    pub status: Status,
    pub within_limits: bool,
}

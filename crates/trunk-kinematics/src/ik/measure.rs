//! The measurement of an answer, shared by every method: one FK walk of the returned angles,
//! the error against the goal (and direction), the checks of limits, cones and obstacles, and
//! the status (see [`crate::ik::solve`] for the rules); and the start's walk, kept for the
//! next problem from the same start.

use crate::error::Result;
use crate::geometric::Correction;
use crate::ik::problem::{Outcome, Problem, Solution, Status};
use crate::model::rotation::Mat3;
use crate::model::{Robot, Vec3};

/// The measurement's buffers (link ends and projections of the FK of the returned angles) and
/// the robot's facts that decide which checks it runs.
#[derive(Debug, Clone)]
pub(crate) struct Measure {
    /// Link ends `p_0 .. p_n` of the last measured angles.
    pub(crate) positions: Vec<Vec3>,
    /// Local rotations `R_i^{i-1}` of the last measured angles.
    pub(crate) locals: Vec<Mat3>,
    /// Global projections `T_1^0 .. T_n^0` of the last measured angles (only kept when a bend
    /// limit or a goal direction needs them).
    pub(crate) projections: Vec<Vec3>,
    /// The sines and cosines of the last measured angles, three per link in whole blocks
    /// (x-y-z order only): what the next geometric step from those angles would compute first.
    pub(crate) sines: Vec<f64>,
    pub(crate) cosines: Vec<f64>,
    /// Whether any link has a bend limit.
    pub(crate) bends: bool,
    /// Whether any link has angle limits.
    pub(crate) angle_limits: bool,
}

impl Measure {
    pub(crate) fn new(robot: &Robot) -> Measure {
        let n = robot.len();
        Measure {
            positions: vec![Vec3::zeros(); n + 1],
            locals: vec![Mat3::identity(); n],
            projections: vec![Vec3::zeros(); n],
            sines: vec![0.0; crate::fk::sines_len(n)],
            cosines: vec![0.0; crate::fk::sines_len(n)],
            bends: robot.links().iter().any(|l| l.bend_limit().is_some()),
            angle_limits: robot.links().iter().any(|l| l.angle_limits().is_some()),
        }
    }
}

/// The link ends and the sines and cosines of the last start that was not a measured one
/// (the start of a trajectory, or the common start of a batch's independent problems), so
/// that problems from the same start walk it once. Keyed by the angles' bits.
#[derive(Debug, Clone)]
pub(crate) struct StartCache {
    /// Whether the fields below describe `angles`.
    pub(crate) valid: bool,
    pub(crate) angles: Vec<[f64; 3]>,
    /// Link ends `p_0 .. p_n` of `angles`.
    pub(crate) positions: Vec<Vec3>,
    /// Local rotations `R_i^{i-1}` of `angles`.
    pub(crate) locals: Vec<Mat3>,
    /// As [`Measure::sines`] and [`Measure::cosines`].
    pub(crate) sines: Vec<f64>,
    pub(crate) cosines: Vec<f64>,
}

impl StartCache {
    pub(crate) fn new(robot: &Robot) -> StartCache {
        let n = robot.len();
        StartCache {
            valid: false,
            angles: vec![[0.0; 3]; n],
            positions: vec![Vec3::zeros(); n + 1],
            locals: vec![Mat3::identity(); n],
            sines: vec![0.0; crate::fk::sines_len(n)],
            cosines: vec![0.0; crate::fk::sines_len(n)],
        }
    }

    /// Whether the cache holds `angles`, bit for bit (so `-0.0` is not `0.0`: their sines
    /// differ in sign).
    pub(crate) fn holds(&self, angles: &[[f64; 3]]) -> bool {
        self.valid
            && self.angles.len() == angles.len()
            && self
                .angles
                .as_flattened()
                .iter()
                .zip(angles.as_flattened())
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }
}

/// What a solve measures with: the measurement of the last answer and the walk of the last
/// new start. A trajectory step that starts from the previous answer finds that answer's link
/// ends and sines here (`start_measured`), so that its start is not walked again.
#[derive(Debug, Clone)]
pub(crate) struct Measurement {
    pub(crate) measure: Measure,
    pub(crate) start: StartCache,
}

impl Measurement {
    pub(crate) fn new(robot: &Robot) -> Measurement {
        Measurement {
            measure: Measure::new(robot),
            start: StartCache::new(robot),
        }
    }
}

/// The error of an answer whose end is `end` and last projection `last` (used only with a
/// direction; `r_n` the last link's length): `|end - goal|`, plus `r_n |u_n - direction|`.
pub(crate) fn measured_error(problem: &Problem<'_>, end: &Vec3, last: &Vec3, r_n: f64) -> f64 {
    let miss = end - problem.goal;
    let miss2 = miss.norm_squared();
    // The plain norm when its square neither overflows nor underflows, else scaled.
    let mut error = if miss2 > 1e-290 && miss2 < 1e290 {
        miss2.sqrt()
    } else {
        crate::error::robust_norm(&miss)
    };
    if let Some(dir) = &problem.direction {
        error += r_n * (last / last.norm() - dir).norm();
    }
    error
}

/// Distance from `d` (a distance from the chain's base) to the interval of distances a chain
/// with these lengths can reach, `[max(0, 2 r_max - sum), sum]`.
pub(crate) fn shell_distance(lengths: impl Iterator<Item = f64>, d: f64) -> f64 {
    let (sum, max) = lengths.fold((0.0f64, 0.0f64), |(s, m), r| (s + r, m.max(r)));
    let inner = (2.0 * max - sum).max(0.0);
    if d > sum {
        d - sum
    } else if d < inner {
        inner - d
    } else {
        0.0
    }
}

impl Robot {
    /// Measure the returned angles and decide the status (shared by every method).
    pub(crate) fn finish(
        &self,
        problem: &Problem<'_>,
        angles: Vec<[f64; 3]>,
        corrections: Vec<Correction>,
        iterations: usize,
    ) -> Solution {
        let o = self.measure(problem, &angles, &mut Measure::new(self), iterations);
        Solution {
            angles,
            corrections,
            error: o.error,
            iterations,
            status: o.status,
            within_limits: o.within_limits,
        }
    }

    /// [`finish`](Robot::finish) into reusable buffers: one FK walk of `angles` that keeps the
    /// link ends in `m` (the next trajectory step starts from them; the projections too when a
    /// check reads them), then only
    /// the checks the robot and the problem need (bend limits, angle limits, obstacles), and
    /// the bounds of the reach only when the error alone does not decide the status.
    pub(crate) fn measure(
        &self,
        problem: &Problem<'_>,
        angles: &[[f64; 3]],
        m: &mut Measure,
        iterations: usize,
    ) -> Outcome {
        let n = self.len();
        m.positions[0] = Vec3::zeros();
        // The projections only for the checks that read them (one branch per call).
        let (s, c) = (&mut m.sines, &mut m.cosines);
        let locals = &mut m.locals;
        let end = if m.bends || problem.direction.is_some() {
            let (positions, projections) = (&mut m.positions, &mut m.projections);
            self.walk_keeping_sines(angles, s, c, |i, r, _, projection, p| {
                locals[i] = *r;
                projections[i] = *projection;
                positions[i + 1] = *p;
            })
        } else {
            let positions = &mut m.positions[1..];
            self.walk_keeping_sines(angles, s, c, |i, r, _, _, p| {
                locals[i] = *r;
                positions[i] = *p;
            })
        };
        let links = self.links();
        let mut within_limits = true;
        if m.bends {
            let mut prev_dir = Vec3::z();
            for (link, projection) in links.iter().zip(&m.projections) {
                within_limits &= link.bend_fits(&prev_dir, projection);
                prev_dir = *projection;
            }
        }
        if m.angle_limits {
            for (link, t) in links.iter().zip(angles) {
                if let Some(lims) = link.angle_limits() {
                    for (t, [lo, hi]) in t.iter().zip(lims) {
                        within_limits &= *t >= lo - 1e-9 && *t <= hi + 1e-9;
                    }
                }
            }
        }
        let blocked = !problem.obstacles.is_empty()
            && m.positions.windows(2).any(|w| {
                problem
                    .obstacles
                    .iter()
                    .any(|s| s.intersects_segment(&w[0], &w[1]))
            });
        let error = measured_error(problem, &end, &m.projections[n - 1], links[n - 1].length());
        Outcome {
            error,
            iterations,
            status: self.status(problem, error, within_limits, blocked),
            within_limits,
        }
    }

    /// The status of an answer that misses by `error` (see the module docs).
    pub(crate) fn status(
        &self,
        problem: &Problem<'_>,
        error: f64,
        within_limits: bool,
        blocked: bool,
    ) -> Status {
        if blocked {
            Status::Blocked
        } else if error <= problem.tol {
            if within_limits {
                Status::Converged
            } else {
                Status::OutsideLimits
            }
        } else if self.gap(problem) > problem.tol {
            Status::Unreachable
        } else {
            Status::MaxIter
        }
    }

    /// A lower bound of the distance by which every configuration misses the goal (see the
    /// module docs).
    fn gap(&self, problem: &Problem<'_>) -> f64 {
        let n = self.len();
        let r_n = self.links()[n - 1].length();
        let gap = match &problem.direction {
            None => shell_distance(self.links().iter().map(|l| l.length()), problem.goal.norm()),
            Some(dir) => {
                let sub = problem.goal - dir * r_n;
                shell_distance(self.links()[..n - 1].iter().map(|l| l.length()), sub.norm())
            }
        };
        // The end cannot enter an obstacle either: a goal inside one is missed by at least
        // its depth.
        let depth = problem
            .obstacles
            .iter()
            .map(|s| s.radius - (problem.goal - s.centre).norm())
            .fold(0.0f64, f64::max);
        gap.max(depth)
    }

    /// The start's link ends into `points`: from the previous measurement when
    /// `start_measured` (its point buffer swapped in, since the measurement rewrites all of
    /// it), else from the start cache, walked once per new start (with its local rotations,
    /// which step II of the default method reads).
    pub(crate) fn load_start(
        &self,
        problem: &Problem<'_>,
        points: &mut Vec<Vec3>,
        m: &mut Measurement,
        start_measured: bool,
    ) -> Result<()> {
        if start_measured {
            // The measurement below rewrites every one of its points: swap, do not copy.
            std::mem::swap(points, &mut m.measure.positions);
        } else {
            // A new start (the first step of a trajectory, or an independent problem): walked
            // once, kept for the next problem from the same start.
            let cache = &mut m.start;
            if !cache.holds(problem.start) {
                let (p, s, c) = (&mut cache.positions, &mut cache.sines, &mut cache.cosines);
                let locals = &mut cache.locals;
                self.check_rows("start", problem.start)?;
                p[0] = Vec3::zeros();
                self.walk_keeping_sines(problem.start, s, c, |i, r, _, _, q| {
                    locals[i] = *r;
                    p[i + 1] = *q;
                });
                cache.angles.copy_from_slice(problem.start);
                cache.valid = true;
            }
            points.copy_from_slice(&m.start.positions);
        }
        Ok(())
    }
}

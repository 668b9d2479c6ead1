//! Full inverse kinematics: from an end-effector goal to joint angles.
//!
//! [`Robot::solve`] is the one entry point. It validates its inputs, runs the chosen
//! [`Method`] — the default geometric method (the backbone of least bending of
//! [`crate::ik::bending`], then each link placed with its roll by [`crate::ik::roll`]), the paper's
//! method (FABRIK of [`crate::ik::backbone`] and the paper's step) or one of the Jacobian baselines
//! of [`crate::ik::baselines`] — and then
//! decides the [`Status`] by *measuring* forward kinematics of the returned angles against the
//! goal, never by trusting the method's own bookkeeping:
//!
//! * `error = |FK(angles).end - goal|`, plus `r_n |u_n - direction|` when a goal direction is
//!   given (`u_n` the unit direction of the last link's kinematic line, `r_n` its length, so
//!   that both terms are lengths and one tolerance applies);
//! * [`Status::Blocked`] if any link segment `p_{i-1} p_i` enters an obstacle (segment–sphere
//!   distance below the radius), whatever the error;
//! * else, if `error <= tol`, [`Status::Converged`] when every angle and bend lies within the
//!   robot's limits, [`Status::OutsideLimits`] when one does not;
//! * else [`Status::Unreachable`] iff the goal is provably out of reach by more than `tol`:
//!   farther than the total length, or closer than the chain's inner radius
//!   `max(0, 2 r_max - sum r)` (with a direction, the same bounds for `goal - r_n direction`
//!   and the first `n - 1` links), or inside an obstacle by more than `tol`; bend limits and
//!   obstacles between base and goal are not part of this proof;
//! * else [`Status::MaxIter`].
//!
//! Solving is a pure function of its inputs: no randomness, no global state. The buffers of
//! the geometric method live in a (crate-private) `SolveWorkspace`, built per call by
//! [`Robot::solve`] and kept per task by the trajectory and batch runners (so that a step
//! allocates nothing); it holds no state that changes a result.

use crate::error::{Error, Result};
use crate::geometric::{ChainScratch, Correction, Step};
use crate::ik::backbone::BackboneBuffers;
use crate::ik::bending::Bending;
use crate::ik::bending::BendingBuffers;
use crate::ik::roll::PlaceScratch;
use crate::ik::tracking::TrackBuffers;
use crate::model::rotation::Mat3;
use crate::model::{Robot, Vec3};

pub use crate::ik::problem::{
    DEFAULT_MAX_ITER, DEFAULT_RELATIVE_TOL, Method, Solution, SolveOptions, Sphere, Status,
};
pub(crate) use crate::ik::problem::{Outcome, Problem, Settings, unit_direction};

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
    projections: Vec<Vec3>,
    /// The sines and cosines of the last measured angles, three per link in whole blocks
    /// (x-y-z order only): what the next geometric step from those angles would compute first.
    pub(crate) sines: Vec<f64>,
    pub(crate) cosines: Vec<f64>,
    /// Whether any link has a bend limit.
    bends: bool,
    /// Whether any link has angle limits.
    angle_limits: bool,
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

/// Every buffer of the geometric method for one robot: the backbone's points and projections,
/// the geometric step, the measurement. [`Robot::solve`] builds one per call; the trajectory
/// and batch runners keep one per task and reuse it from step to step, so that a step
/// allocates nothing. Results never depend on what a workspace held before.
#[derive(Debug, Clone)]
pub(crate) struct SolveWorkspace {
    pub(crate) backbone: BackboneBuffers,
    pub(crate) bending: BendingBuffers,
    pub(crate) place: PlaceScratch,
    /// The geometric step: the last answer's angles and corrections.
    pub(crate) step: Step,
    /// The geometric step's scratch arrays.
    pub(crate) chain: ChainScratch,
    pub(crate) measure: Measure,
    pub(crate) start: StartCache,
    /// The tracking solver's buffers (constrained actuators).
    pub(crate) track: TrackBuffers,
}

impl SolveWorkspace {
    /// A workspace for `robot`.
    pub(crate) fn new(robot: &Robot) -> SolveWorkspace {
        SolveWorkspace {
            backbone: BackboneBuffers::new(robot),
            bending: BendingBuffers::new(robot),
            place: PlaceScratch::default(),
            step: Step::with_links(robot.len()),
            chain: ChainScratch::new(),
            measure: Measure::new(robot),
            start: StartCache::new(robot),
            track: TrackBuffers::new(robot),
        }
    }
}

/// A reusable solver for one robot: [`Robot::solve`] on buffers kept from call to call, so that
/// repeated solves by the geometric methods allocate nothing once the first has sized them
/// (the iterative baselines allocate their own). The answer of the last call is borrowed from
/// the solver; results are those of [`Robot::solve`] bit for bit, whatever the solver solved
/// before.
///
/// ```
/// use trunk_kinematics::{SolveOptions, Solver, Status, Vec3};
/// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
/// let mut solver = Solver::new(&robot);
/// let (mut angles, options) = (vec![[0.0; 3]; 6], SolveOptions::default());
/// for k in 0..100 {
///     let goal = Vec3::new(1.5, -2.0 + 0.01 * k as f64, 3.0);
///     let sol = solver.solve(&goal, &angles, &options).unwrap();
///     assert_eq!(sol.status, Status::Converged);
///     angles.copy_from_slice(&sol.angles);
/// }
/// ```
#[derive(Debug, Clone)]
pub struct Solver<'r> {
    robot: Held<'r>,
    ws: SolveWorkspace,
    solution: Solution,
}

/// The robot of a [`Solver`]: borrowed, or shared with its owner.
#[derive(Debug, Clone)]
enum Held<'r> {
    Borrowed(&'r Robot),
    Shared(std::sync::Arc<Robot>),
}

impl std::ops::Deref for Held<'_> {
    type Target = Robot;
    fn deref(&self) -> &Robot {
        match self {
            Held::Borrowed(robot) => robot,
            Held::Shared(robot) => robot,
        }
    }
}

impl Solver<'static> {
    /// A solver that holds its robot, shared: one that can live beside the robot's other
    /// owners (a robot object of a binding that keeps one solver for its calls).
    pub fn shared(robot: std::sync::Arc<Robot>) -> Solver<'static> {
        let (ws, solution) = Solver::buffers(&robot);
        Solver {
            robot: Held::Shared(robot),
            ws,
            solution,
        }
    }
}

impl<'r> Solver<'r> {
    /// A solver for `robot`, its buffers sized for it.
    pub fn new(robot: &'r Robot) -> Solver<'r> {
        let (ws, solution) = Solver::buffers(robot);
        Solver {
            robot: Held::Borrowed(robot),
            ws,
            solution,
        }
    }

    /// The buffers of a solver for `robot`.
    fn buffers(robot: &Robot) -> (SolveWorkspace, Solution) {
        let solution = Solution {
            angles: Vec::with_capacity(robot.len()),
            corrections: Vec::with_capacity(robot.len()),
            error: 0.0,
            iterations: 0,
            status: Status::Converged,
            within_limits: true,
        };
        (SolveWorkspace::new(robot), solution)
    }

    /// The robot this solver solves for.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// [`Robot::solve`] of `goal` from `start`; the answer stays in the solver until the next
    /// call.
    pub fn solve(
        &mut self,
        goal: &Vec3,
        start: &[[f64; 3]],
        options: &SolveOptions,
    ) -> Result<&Solution> {
        self.solve_with_table(goal, start, options, true)
    }

    /// [`solve`](Self::solve) without the default method's correction table: `corrections`
    /// is left empty for [`Method::Geometric`], and [`Robot::correction_table`] of `start` and
    /// the answer gives it, the same bits, when it is wanted (the table is a pure function of
    /// the two, and a fifth of a six-link cold solve's work). The paper's method, whose table
    /// is its step, fills it as [`solve`](Self::solve) does.
    pub fn solve_without_table(
        &mut self,
        goal: &Vec3,
        start: &[[f64; 3]],
        options: &SolveOptions,
    ) -> Result<&Solution> {
        self.solve_with_table(goal, start, options, false)
    }

    fn solve_with_table(
        &mut self,
        goal: &Vec3,
        start: &[[f64; 3]],
        options: &SolveOptions,
        table: bool,
    ) -> Result<&Solution> {
        let Solver {
            robot,
            ws,
            solution: sol,
        } = self;
        let robot: &Robot = robot;
        let problem = robot.validate_problem(goal, start, options)?;
        match options.method {
            Method::Geometric | Method::Paper => {
                let o = robot.solve_geometric(&problem, options.method, ws, false)?;
                if options.method == Method::Geometric {
                    let corrections = &mut ws.step.corrections;
                    if table {
                        robot.tabulate(start, &ws.step.angles, &mut ws.place, |_, i, c| {
                            corrections[i] = c
                        });
                    } else {
                        corrections.clear();
                    }
                }
                sol.angles.clear();
                sol.angles.extend_from_slice(&ws.step.angles);
                sol.corrections.clear();
                sol.corrections.extend_from_slice(&ws.step.corrections);
                (sol.error, sol.iterations) = (o.error, o.iterations);
                (sol.status, sol.within_limits) = (o.status, o.within_limits);
            }
            Method::ResolvedMotion | Method::DampedLeastSquares => {
                *sol = robot.solve_baseline(&problem, options.method)?;
            }
        }
        Ok(sol)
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
    /// Inverse kinematics: joint angles that put the end effector `p_n` on `goal` (and the last
    /// link along `options.direction`, if given), starting from the activation angles `start`.
    ///
    /// Input errors (non-finite goal or start, wrong start length, non-positive tolerance, zero
    /// direction, negative obstacle radius) are `Err`; an unreachable goal is not an error but a
    /// [`Status`]. See the [module docs](crate::ik::solve) for how the status is measured.
    ///
    /// ```
    /// use trunk_kinematics::{Robot, SolveOptions, Status, Vec3};
    /// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    /// let goal = Vec3::new(1.5, -2.0, 3.0);
    /// let sol = robot.solve(&goal, &[[0.0; 3]; 6], &SolveOptions::default()).unwrap();
    /// assert_eq!(sol.status, Status::Converged);
    /// let end = robot.end_effector(&sol.angles).unwrap();
    /// assert!((end - goal).norm() <= 1e-9 * robot.total_length());
    /// ```
    pub fn solve(
        &self,
        goal: &Vec3,
        start: &[[f64; 3]],
        options: &SolveOptions,
    ) -> Result<Solution> {
        let mut solver = Solver::new(self);
        solver.solve(goal, start, options)?;
        Ok(solver.solution)
    }

    /// The default method's correction table from `start` to `angles` (one row per link; see
    /// [`crate::ik::roll`]): what [`Robot::solve`] returns in `corrections` for an answer
    /// `angles` from `start`, bit for bit.
    ///
    /// ```
    /// use trunk_kinematics::{Robot, Solver, SolveOptions, Vec3};
    /// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    /// let start = [[0.0; 3]; 6];
    /// let goal = Vec3::new(1.5, -2.0, 3.0);
    /// let sol = robot.solve(&goal, &start, &SolveOptions::default()).unwrap();
    /// let mut solver = Solver::new(&robot);
    /// let bare = solver.solve_without_table(&goal, &start, &SolveOptions::default()).unwrap();
    /// assert!(bare.corrections.is_empty() && bare.angles == sol.angles);
    /// assert_eq!(robot.correction_table(&start, &sol.angles).unwrap(), sol.corrections);
    /// ```
    pub fn correction_table(
        &self,
        start: &[[f64; 3]],
        angles: &[[f64; 3]],
    ) -> Result<Vec<crate::geometric::Correction>> {
        self.check_rows("start", start)?;
        self.check_rows("angles", angles)?;
        let mut table = vec![crate::geometric::NO_CORRECTION; self.len()];
        let mut scratch = crate::ik::roll::PlaceScratch::default();
        self.tabulate(start, angles, &mut scratch, |_, i, c| table[i] = c);
        Ok(table)
    }

    /// A geometric method ([`Method::Geometric`] or [`Method::Paper`]) on the buffers of `ws`:
    /// the answer is left in `ws.step` (the angles; for the paper's method the corrections
    /// too, the default's are [`Robot::tabulate`]d by the caller), the measurement of its FK
    /// in `ws.measure`. `start_measured`: `ws.measure` holds the measurement of `problem.start`
    /// (a trajectory step from the previous answer).
    pub(crate) fn solve_geometric(
        &self,
        problem: &Problem<'_>,
        method: Method,
        ws: &mut SolveWorkspace,
        start_measured: bool,
    ) -> Result<Outcome> {
        match method {
            Method::Paper => self.solve_backbone(problem, ws, start_measured),
            _ => self.solve_default(problem, ws, start_measured),
        }
    }

    /// The default method (see [`Method::Geometric`]). An obstacle changes the answer only
    /// where the answer would touch it: the problem is solved without its obstacles first, and
    /// that answer, the same bits as without them, is kept unless it enters one.
    fn solve_default(
        &self,
        problem: &Problem<'_>,
        ws: &mut SolveWorkspace,
        start_measured: bool,
    ) -> Result<Outcome> {
        if problem.obstacles.is_empty() {
            return self.solve_open(problem, ws, start_measured);
        }
        let open = Problem {
            obstacles: &[],
            ..problem.clone()
        };
        let first = self.solve_open(&open, ws, start_measured)?;
        let used = first.iterations;
        let outcome = self.measure(problem, &ws.step.angles, &mut ws.measure, used);
        if outcome.status != Status::Blocked {
            // Clear of every obstacle: the answer and its outcome as without them.
            return Ok(first);
        }
        if used >= problem.max_iter {
            return Ok(outcome);
        }
        // The open answer enters an obstacle: solved again from the start (walked again: the
        // measurements above replaced its link ends) with the obstacles. Constrained actuators:
        // the tracking solver, no iterate entering an obstacle (FABRIK's detour, placed link by
        // link, would not keep the ranges); else FABRIK, which pushes links out of obstacles.
        let around = Problem {
            max_iter: problem.max_iter - used,
            ..problem.clone()
        };
        let o = if ws.track.active {
            self.solve_open(&around, ws, false)?
        } else {
            self.solve_backbone_default(&around, ws, false, false)?
        };
        Ok(Outcome {
            iterations: used + o.iterations,
            ..o
        })
    }

    /// The default method without obstacles: the tracking solver of [`crate::ik::tracking`]
    /// for constrained actuators, else the backbone of least bending and step II.
    fn solve_open(
        &self,
        problem: &Problem<'_>,
        ws: &mut SolveWorkspace,
        start_measured: bool,
    ) -> Result<Outcome> {
        if !ws.track.active {
            return self.solve_backbone_default(problem, ws, start_measured, true);
        }
        let iterations = self.solve_tracking(problem, &mut ws.track);
        ws.step.angles.clear();
        ws.step.angles.extend_from_slice(&ws.track.angles);
        ws.step
            .corrections
            .resize(self.len(), crate::geometric::NO_CORRECTION);
        // Every iterate lies inside the ranges, and the solver's last walk is the FK of its
        // answer: without obstacles or bend cones to check there is nothing left to measure.
        let r_n = self.links()[self.len() - 1].length();
        match ws.track.miss(problem, r_n) {
            Some(error) if problem.obstacles.is_empty() && !ws.measure.bends => Ok(Outcome {
                error,
                iterations,
                status: self.status(problem, error, true, false),
                within_limits: true,
            }),
            _ => Ok(self.measure(problem, &ws.step.angles, &mut ws.measure, iterations)),
        }
    }

    /// Step I (the backbone of least bending when `bending`, FABRIK where it fails or is not
    /// tried), step II, the measurement and, where an angle limit is broken, damped least
    /// squares from that answer.
    fn solve_backbone_default(
        &self,
        problem: &Problem<'_>,
        ws: &mut SolveWorkspace,
        start_measured: bool,
        bending: bool,
    ) -> Result<Outcome> {
        let n = self.len();
        self.load_start(problem, ws, start_measured)?;
        // Step I: the directions of the links.
        let r_n = self.links()[n - 1].length();
        let target = problem
            .direction
            .map_or(problem.goal, |d| problem.goal - d * r_n);
        let mut iterations = 0;
        let bent = bending && {
            let mut bending = Bending {
                buf: &mut ws.bending,
                target,
                direction: problem.direction,
                tol: problem.tol,
                max_iter: problem.max_iter,
            };
            let run = bending.solve(&ws.backbone.p);
            iterations += run.iterations;
            run.ok
        };
        if !bent {
            // Obstacles, or a goal the least-bending solver could not reach inside the cones:
            // FABRIK, which keeps cones by projection and pushes links out of obstacles.
            let rest = Problem {
                max_iter: problem.max_iter - iterations,
                ..problem.clone()
            };
            iterations += self.fabrik(&rest, &mut ws.backbone);
            for (u, t) in ws.bending.u.iter_mut().zip(&ws.backbone.projections) {
                let t = Vec3::from(*t);
                *u = t / t.norm();
            }
        }
        // Step II: every link onto its direction, the roll chosen.
        let locals = if start_measured {
            &ws.measure.locals
        } else {
            &ws.start.locals
        };
        ws.step.angles.resize(n, [0.0; 3]);
        ws.step
            .corrections
            .resize(n, crate::geometric::NO_CORRECTION);
        self.place_links(
            problem.start,
            locals,
            &ws.bending.u,
            &mut ws.step.angles,
            &mut ws.place,
        );
        let outcome = self.measure(problem, &ws.step.angles, &mut ws.measure, iterations);
        if outcome.status == Status::Converged
            || !ws.measure.angle_limits
            || iterations >= problem.max_iter
        {
            return Ok(outcome);
        }
        // An angle limit the shape could not keep: damped least squares from this answer,
        // which clamps into the limits at every step; kept only if it converges.
        let from = Problem {
            start: &ws.step.angles,
            max_iter: problem.max_iter - iterations,
            ..problem.clone()
        };
        let fallback = self.solve_baseline(&from, Method::DampedLeastSquares)?;
        if fallback.status != Status::Converged {
            return Ok(outcome);
        }
        ws.step.angles.copy_from_slice(&fallback.angles);
        Ok(self.measure(
            problem,
            &ws.step.angles,
            &mut ws.measure,
            iterations + fallback.iterations,
        ))
    }

    fn validate_problem<'a>(
        &self,
        goal: &Vec3,
        start: &'a [[f64; 3]],
        options: &'a SolveOptions,
    ) -> Result<Problem<'a>> {
        crate::error::check_coordinate_rows("goal", &[[goal.x, goal.y, goal.z]])?;
        self.check_rows("start", start)?;
        Ok(self.validate_options(options)?.problem(goal, start, None))
    }

    /// Check the options of a solve (tolerance, direction, obstacles, in this order) and
    /// resolve their defaults.
    pub(crate) fn validate_options<'a>(&self, options: &'a SolveOptions) -> Result<Settings<'a>> {
        let tol = match options.tol {
            None => DEFAULT_RELATIVE_TOL * self.total_length(),
            Some(t) if t > 0.0 && t.is_finite() => t,
            Some(t) => {
                return Err(Error::InvalidArgument {
                    name: "tol",
                    what: format!("must be positive and finite, got {t}"),
                });
            }
        };
        let direction = match options.direction {
            None => None,
            Some(d) => {
                crate::error::check_finite_rows("direction", &[[d.x, d.y, d.z]])?;
                if d.amax() == 0.0 {
                    return Err(Error::InvalidArgument {
                        name: "direction",
                        what: "must have a positive length, got 0".into(),
                    });
                }
                Some(unit_direction(&d))
            }
        };
        for (k, s) in options.obstacles.iter().enumerate() {
            let c = s.centre;
            crate::error::check_coordinate_rows("obstacles", &[[c.x, c.y, c.z]])?;
            if !(s.radius >= 0.0 && s.radius <= crate::error::MAX_MAGNITUDE) {
                return Err(Error::InvalidArgument {
                    name: "obstacles",
                    what: format!(
                        "obstacle {k}: radius must be non-negative and at most {:e}, got {}",
                        crate::error::MAX_MAGNITUDE,
                        s.radius
                    ),
                });
            }
        }
        Ok(Settings {
            tol,
            max_iter: options.max_iter.unwrap_or(DEFAULT_MAX_ITER),
            direction,
            obstacles: &options.obstacles,
            method: options.method,
        })
    }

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
    fn status(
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
}

impl Robot {
    /// Whether `angles` lie within every link's angle limits and every bend within its bend
    /// limit: the check behind [`Solution::within_limits`] and the status
    /// [`Status::OutsideLimits`], with the same slack (1e-9 rad on an angle,
    /// [`BEND_SLACK`](crate::model::link::BEND_SLACK) on a bend); `true` for a robot without
    /// limits. An error for angles of the wrong length or not finite.
    ///
    /// ```
    /// use trunk_kinematics::{Link, Robot};
    /// let robot = Robot::new(vec![Link::straight(1.0).with_angle_limits([[-0.5, 0.5]; 3])])?;
    /// assert!(robot.within_limits(&[[0.5, 0.0, -0.5]])?);
    /// assert!(!robot.within_limits(&[[0.6, 0.0, 0.0]])?);
    /// # Ok::<(), trunk_kinematics::Error>(())
    /// ```
    pub fn within_limits(&self, angles: &[[f64; 3]]) -> Result<bool> {
        let pose = self.fk(angles)?;
        let mut inside = true;
        let mut parent = Vec3::z();
        for ((link, t), projection) in self.links().iter().zip(angles).zip(&pose.projections) {
            inside &= link.bend_fits(&parent, projection);
            parent = *projection;
            if let Some(lims) = link.angle_limits() {
                for (t, [lo, hi]) in t.iter().zip(lims) {
                    inside &= *t >= lo - 1e-9 && *t <= hi + 1e-9;
                }
            }
        }
        Ok(inside)
    }

    /// The paper's method ([`Method::Paper`]): FABRIK's backbone points,
    /// then the paper's geometric step, then the measurement. The result is left in `ws.step` (angles and corrections), the link ends
    /// and projections of its FK in `ws.measure`.
    ///
    /// `start_measured` says that `ws.measure` already holds the link ends and the sines of
    /// `problem.start` (a trajectory step that starts from the previous step's answer, whose
    /// FK the previous measurement walked): they are used (the point buffers swapped, the
    /// measurement rewrites all of its points) instead of walking the chain again. Any other
    /// start is walked once into `ws.start` and served from there to the next problem from
    /// the same start (a batch's independent problems). Every one of these walks is the same
    /// code as [`Robot::positions_into`]'s, so the points and sines are bit-identical to a
    /// fresh solve's.
    pub(crate) fn solve_backbone(
        &self,
        problem: &Problem<'_>,
        ws: &mut SolveWorkspace,
        start_measured: bool,
    ) -> Result<Outcome> {
        self.load_start(problem, ws, start_measured)?;
        let iterations = self.fabrik(problem, &mut ws.backbone);
        let xyz = self.order().is_xyz();
        // The walk of the start (the previous measurement's, or the cache's) left the sines
        // and cosines of its angles, the values the step would compute first, bit for bit.
        let sines = match (xyz, start_measured) {
            (false, _) => None,
            (true, true) => Some((ws.measure.sines.as_slice(), ws.measure.cosines.as_slice())),
            (true, false) => Some((ws.start.sines.as_slice(), ws.start.cosines.as_slice())),
        };
        let bb = &ws.backbone;
        let (step, chain) = (&mut ws.step, &mut ws.chain);
        self.correct_with(
            problem.start,
            &bb.projections,
            bb.policy,
            step,
            chain,
            sines,
        )?;
        Ok(self.measure(problem, &ws.step.angles, &mut ws.measure, iterations))
    }

    /// The start's link ends into `ws.backbone.p`: from the previous measurement when
    /// `start_measured` (its point buffer swapped in, since the measurement rewrites all of
    /// it), else from the start cache, walked once per new start (with its local rotations,
    /// which step II of the default method reads).
    pub(crate) fn load_start(
        &self,
        problem: &Problem<'_>,
        ws: &mut SolveWorkspace,
        start_measured: bool,
    ) -> Result<()> {
        let bb = &mut ws.backbone;
        if start_measured {
            // The measurement below rewrites every one of its points: swap, do not copy.
            std::mem::swap(&mut bb.p, &mut ws.measure.positions);
        } else {
            // A new start (the first step of a trajectory, or an independent problem): walked
            // once, kept for the next problem from the same start.
            let cache = &mut ws.start;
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
            bb.p.copy_from_slice(&ws.start.positions);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Link;

    /// No iterations allowed: every method answers with a status, never an input error (the
    /// backbone's points after the start was nudged off a straight line are put back on the
    /// links' lengths before the paper's step reads them).
    #[test]
    fn a_cap_of_zero_iterations_is_a_status() {
        let robot = Robot::straight(&[1.0, 1.0], crate::Action::Direct).unwrap();
        for method in [Method::Paper, Method::Geometric, Method::DampedLeastSquares] {
            for goal in [Vec3::zeros(), Vec3::new(0.3, 0.2, 1.0)] {
                let options = SolveOptions {
                    method,
                    max_iter: Some(0),
                    ..SolveOptions::default()
                };
                let sol = robot.solve(&goal, &[[0.0; 3]; 2], &options).unwrap();
                assert!(sol.angles.as_flattened().iter().all(|t| t.is_finite()));
                assert_eq!(sol.status == Status::Converged, sol.error <= 1e-9 * 2.0);
            }
        }
    }

    /// `Robot::within_limits` of a solve's angles is the solve's own `within_limits`, and it
    /// agrees with the definition written out here (angles in their ranges, each link's angle
    /// to its parent's direction within its cone): random goals, starts and methods on a robot
    /// with angle limits and bend cones.
    #[test]
    fn within_limits_is_the_solves_check() {
        let mut state = 11;
        let mut u = |lo: f64, hi: f64| crate::math::tests::uniform(&mut state, lo, hi);
        let links = (0..6)
            .map(|i| match i % 3 {
                0 => Link::straight(1.0).with_bend_limit(0.6),
                1 => Link::straight(1.0).with_angle_limits([[-0.7, 0.5], [-0.4, 0.8], [-0.3, 0.3]]),
                _ => Link::straight(1.0),
            })
            .collect();
        let robot = Robot::new(links).unwrap();
        let (mut inside, mut outside) = (0, 0);
        for k in 0..200 {
            // Small angles mostly fit, large ones mostly do not.
            let r = if k % 2 == 0 { 0.3 } else { 1.0 };
            let angles: Vec<[f64; 3]> = (0..6).map(|_| [u(-r, r), u(-r, r), u(-r, r)]).collect();
            let pose = robot.fk(&angles).unwrap();
            let mut expected = true;
            let mut parent = Vec3::z();
            for (i, p) in pose.projections.iter().enumerate() {
                let bend = (parent.dot(p) / (parent.norm() * p.norm()))
                    .clamp(-1.0, 1.0)
                    .acos();
                if i % 3 == 0 {
                    expected &= bend <= 0.6 + 1e-9;
                }
                if i % 3 == 1 {
                    let lims = [[-0.7, 0.5], [-0.4, 0.8], [-0.3, 0.3]];
                    expected &= (0..3).all(|a| {
                        angles[i][a] >= lims[a][0] - 1e-9 && angles[i][a] <= lims[a][1] + 1e-9
                    });
                }
                parent = *p;
            }
            assert_eq!(
                robot.within_limits(&angles).unwrap(),
                expected,
                "angles {angles:?}"
            );
            if expected {
                inside += 1
            } else {
                outside += 1
            }
            let goal = pose.end() * u(0.5, 1.1);
            let method = [Method::Geometric, Method::DampedLeastSquares, Method::Paper][k % 3];
            let options = SolveOptions {
                method,
                ..SolveOptions::default()
            };
            let sol = robot.solve(&goal, &[[0.0; 3]; 6], &options).unwrap();
            assert_eq!(robot.within_limits(&sol.angles).unwrap(), sol.within_limits);
        }
        assert!(inside > 0 && outside > 0);
        assert!(robot.within_limits(&[[0.0; 3]; 5]).is_err());
        assert!(robot.within_limits(&[[f64::NAN, 0.0, 0.0]; 6]).is_err());
    }

    /// A reused solver answers as a fresh one, bit for bit, whatever it solved before: random
    /// goals and starts, every method, limits, a direction and obstacles, interleaved.
    #[test]
    fn a_reused_solver_answers_as_robot_solve() {
        let mut state = 5;
        let mut u = |lo: f64, hi: f64| crate::math::tests::uniform(&mut state, lo, hi);
        let lims = [[-0.6, 0.6]; 3];
        let links = (0..7)
            .map(|i| {
                let link = Link::straight(1.0 + 0.1 * i as f64);
                match i % 3 {
                    0 => link.with_bend_limit(0.5),
                    1 => link.with_angle_limits(lims),
                    _ => link,
                }
            })
            .collect();
        let robot = Robot::new(links).unwrap();
        let n = robot.len();
        let mut solver = Solver::new(&robot);
        let methods = [
            Method::Geometric,
            Method::Paper,
            Method::DampedLeastSquares,
            Method::ResolvedMotion,
        ];
        let mut start = vec![[0.0; 3]; n];
        for k in 0..120 {
            let angles: Vec<[f64; 3]> = (0..n)
                .map(|_| [u(-0.5, 0.5), u(-0.5, 0.5), u(-0.5, 0.5)])
                .collect();
            let goal = robot.end_effector(&angles).unwrap();
            let mut options = SolveOptions {
                method: methods[k % 4],
                ..SolveOptions::default()
            };
            if k % 5 == 0 {
                options.direction = Some(Vec3::new(u(-1.0, 1.0), u(-1.0, 1.0), 1.0));
            }
            if k % 7 == 0 {
                options.obstacles = vec![Sphere::new(goal * 0.5 + Vec3::x() * 2.0, 0.3)];
            }
            if k % 3 == 0 {
                start = (0..n)
                    .map(|_| [u(-0.3, 0.3), u(-0.3, 0.3), u(-0.3, 0.3)])
                    .collect();
            }
            let want = robot.solve(&goal, &start, &options).unwrap();
            let got = solver.solve(&goal, &start, &options).unwrap();
            let bits = |s: &Solution| -> Vec<u64> {
                let c = s.corrections.iter().flat_map(|c| [c.fx, c.fy, c.roll]);
                let a = s.angles.as_flattened().iter().copied();
                a.chain(c).chain([s.error]).map(f64::to_bits).collect()
            };
            assert_eq!(bits(got), bits(&want), "solve {k}");
            assert_eq!(
                (got.status, got.iterations, got.within_limits),
                (want.status, want.iterations, want.within_limits),
                "solve {k}"
            );
            if k % 2 == 0 {
                start.copy_from_slice(&got.angles);
            }
        }
        assert!(std::ptr::eq(solver.robot(), &robot));
    }

    #[test]
    fn shell() {
        let l = [1.0, 1.0, 3.0];
        assert_eq!(shell_distance(l.iter().copied(), 6.0), 1.0);
        assert_eq!(shell_distance(l.iter().copied(), 0.5), 0.5);
        assert_eq!(shell_distance(l.iter().copied(), 2.0), 0.0);
        assert_eq!(shell_distance(std::iter::empty(), 2.0), 2.0);
    }

    #[test]
    fn sphere_segment() {
        let s = Sphere::new(Vec3::new(0.0, 1.0, 0.5), 0.5);
        let a = Vec3::zeros();
        let b = Vec3::z();
        assert!((s.segment_distance(&a, &b) - 1.0).abs() < 1e-15);
        assert!(!s.intersects_segment(&a, &b));
        let s = Sphere::new(Vec3::new(0.0, 0.2, 2.0), 0.5);
        assert!((s.segment_distance(&a, &b) - (1.0f64 + 0.04).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn names() {
        for m in [
            Method::Geometric,
            Method::ResolvedMotion,
            Method::DampedLeastSquares,
        ] {
            assert_eq!(m.as_str().parse::<Method>().unwrap(), m);
        }
        assert_eq!(Status::MaxIter.as_str(), "max_iter");
    }
}

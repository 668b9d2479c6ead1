//! Full inverse kinematics: from an end-effector goal to joint angles.
//!
//! [`Robot::solve`] is the one entry point. It validates its inputs, runs the chosen
//! [`Method`] — the default geometric method (the backbone of least bending of
//! [`crate::ik::step_one`], then each link placed with its roll by [`crate::ik::step_two`]), the paper's
//! method (FABRIK of [`crate::ik::fabrik`] and the paper's step) or one of the Jacobian baselines
//! of [`crate::ik::baselines`] — and then
//! decides the [`Status`] by *measuring* forward kinematics of the returned angles against the
//! goal (see the [module docs](crate::ik)).
//!
//! Solving is a pure function of its inputs: no randomness, no global state. Each method is a
//! value that owns its buffers (`method.rs`); a [`Solver`] keeps them from call to call, and
//! the trajectory and batch runners keep them per task (so that a step allocates nothing);
//! they hold no state that changes a result.

use crate::error::{Error, Result};
use crate::ik::baselines::Baseline;
use crate::ik::default_method::DefaultMethod;
use crate::ik::measure::Measurement;
use crate::ik::method::{IkMethod, Table};
use crate::ik::paper_method::PaperMethod;
use crate::ik::step_two::PlaceScratch;
use crate::model::{Robot, Vec3};

use crate::ik::problem::{DEFAULT_MAX_ITER, DEFAULT_RELATIVE_TOL};
pub(crate) use crate::ik::problem::{Method, Solution, SolveOptions, Status};
use crate::ik::problem::{Problem, Settings, check_obstacles, unit_direction};
/// Every method's value for one robot, made when first used, and the measurement they share.
/// The one dispatch point from a [`Method`] to its solver: [`crate::Solver`] and the
/// trajectory and batch runners keep one per task, so that a step allocates nothing once the
/// first has sized the buffers. Results never depend on what it solved before.
#[derive(Debug, Clone)]
pub(crate) struct Methods {
    default: Option<Box<DefaultMethod>>,
    paper: Option<Box<PaperMethod>>,
    resolved_motion: Option<Box<Baseline>>,
    damped_least_squares: Option<Box<Baseline>>,
    /// The measurement every method's answer goes through.
    pub(crate) measurement: Measurement,
    /// The scratch of the default method's correction table ([`Robot::tabulate`]).
    pub(crate) place: PlaceScratch,
}

impl Methods {
    pub(crate) fn new(robot: &Robot) -> Methods {
        Methods {
            default: None,
            paper: None,
            resolved_motion: None,
            damped_least_squares: None,
            measurement: Measurement::new(robot),
            place: PlaceScratch::default(),
        }
    }

    /// The value of `method` for `robot` (made on first use), and the shared measurement.
    pub(crate) fn get(
        &mut self,
        robot: &Robot,
        method: Method,
    ) -> (&mut dyn IkMethod, &mut Measurement) {
        let value: &mut dyn IkMethod = match method {
            Method::Geometric => &mut **self
                .default
                .get_or_insert_with(|| Box::new(DefaultMethod::new(robot))),
            Method::Paper => &mut **self
                .paper
                .get_or_insert_with(|| Box::new(PaperMethod::new(robot))),
            Method::ResolvedMotion => &mut **self
                .resolved_motion
                .get_or_insert_with(|| Box::new(Baseline::new(robot, method))),
            Method::DampedLeastSquares => &mut **self
                .damped_least_squares
                .get_or_insert_with(|| Box::new(Baseline::new(robot, method))),
        };
        (value, &mut self.measurement)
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
    ws: Methods,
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
    fn buffers(robot: &Robot) -> (Methods, Solution) {
        let solution = Solution {
            angles: Vec::with_capacity(robot.len()),
            corrections: Vec::with_capacity(robot.len()),
            error: 0.0,
            iterations: 0,
            status: Status::Converged,
            within_limits: true,
        };
        (Methods::new(robot), solution)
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
    /// is left empty for [`Method::Geometric`], and [`correction_table`] of `start` and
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
        let (method, m) = ws.get(robot, options.method);
        let o = method.solve(robot, &problem, m, false)?;
        sol.angles.clear();
        sol.angles.extend_from_slice(method.angles());
        sol.corrections.clear();
        let tabulate = match method.table() {
            Table::Computed(corrections) => {
                sol.corrections.extend_from_slice(corrections);
                false
            }
            Table::Tabulated => table,
            Table::None => false,
        };
        if tabulate {
            let corrections = &mut sol.corrections;
            corrections.resize(robot.len(), crate::geometric::NO_CORRECTION);
            robot.tabulate(start, &sol.angles, &mut ws.place, |_, i, c| {
                corrections[i] = c
            });
        }
        (sol.error, sol.iterations) = (o.error, o.iterations);
        (sol.status, sol.within_limits) = (o.status, o.within_limits);
        Ok(sol)
    }
}

impl Robot {
    /// Inverse kinematics: joint angles that put the end effector `p_n` on `goal` (and the last
    /// link along `options.direction`, if given), starting from the activation angles `start`.
    ///
    /// Input errors (non-finite goal or start, wrong start length, non-positive tolerance, zero
    /// direction, negative obstacle radius) are `Err`; an unreachable goal is not an error but a
    /// [`Status`]. See the [module docs](crate::ik) for how the status is measured.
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

    /// The body of [`solve::correction_table`](crate::ik::solve::correction_table).
    pub(crate) fn correction_table(
        &self,
        start: &[[f64; 3]],
        angles: &[[f64; 3]],
    ) -> Result<Vec<crate::geometric::Correction>> {
        self.check_rows("start", start)?;
        self.check_rows("angles", angles)?;
        let mut table = vec![crate::geometric::NO_CORRECTION; self.len()];
        let mut scratch = crate::ik::step_two::PlaceScratch::default();
        self.tabulate(start, angles, &mut scratch, |_, i, c| table[i] = c);
        Ok(table)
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
        check_obstacles(&options.obstacles)?;
        Ok(Settings {
            tol,
            max_iter: options.max_iter.unwrap_or(DEFAULT_MAX_ITER),
            direction,
            obstacles: &options.obstacles,
            method: options.method,
        })
    }
}

/// The default method's correction table from `start` to `angles` (one row per link; see
/// [`crate::ik::step_two`]): what [`Robot::solve`] returns in `corrections` for an answer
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
/// assert_eq!(trunk_kinematics::ik::correction_table(&robot, &start, &sol.angles).unwrap(), sol.corrections);
/// ```
pub fn correction_table(
    robot: &Robot,
    start: &[[f64; 3]],
    angles: &[[f64; 3]],
) -> Result<Vec<crate::geometric::Correction>> {
    robot.correction_table(start, angles)
}

/// Whether `angles` lie within every link's angle limits and every bend within its bend
/// limit: the check behind [`Solution::within_limits`] and the status
/// [`Status::OutsideLimits`], with the same slack (1e-9 rad on an angle,
/// [`BEND_SLACK`](crate::model::link::BEND_SLACK) on a bend); `true` for a robot without
/// limits. An error for angles of the wrong length or not finite.
///
/// ```
/// use trunk_kinematics::{Link, Robot};
/// let robot = Robot::new(vec![Link::straight(1.0).with_angle_limits([[-0.5, 0.5]; 3])])?;
/// use trunk_kinematics::ik::within_limits;
/// assert!(within_limits(&robot, &[[0.5, 0.0, -0.5]])?);
/// assert!(!within_limits(&robot, &[[0.6, 0.0, 0.0]])?);
/// # Ok::<(), trunk_kinematics::Error>(())
/// ```
pub fn within_limits(robot: &Robot, angles: &[[f64; 3]]) -> Result<bool> {
    let pose = robot.fk(angles)?;
    let mut inside = true;
    let mut parent = Vec3::z();
    for ((link, t), projection) in robot.links().iter().zip(angles).zip(&pose.projections) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Link;
    use crate::Sphere;
    use crate::ik::measure::shell_distance;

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

    /// `within_limits` of a solve's angles is the solve's own `within_limits`, and it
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
                within_limits(&robot, &angles).unwrap(),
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
            assert_eq!(
                within_limits(&robot, &sol.angles).unwrap(),
                sol.within_limits
            );
        }
        assert!(inside > 0 && outside > 0);
        assert!(within_limits(&robot, &[[0.0; 3]; 5]).is_err());
        assert!(within_limits(&robot, &[[f64::NAN, 0.0, 0.0]; 6]).is_err());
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

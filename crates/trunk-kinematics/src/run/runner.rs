//! The runner of many solves: one trajectory (each step warm-started from the previous
//! answer), independent trajectories, or independent problems, for one robot and one set of
//! options; into new buffers or the caller's, a piece at a time with a callback between
//! pieces (progress, interruption). FK of a batch of configurations is [`fk_batch`].

use std::ops::{ControlFlow, Range};

use crate::error::Result;
use crate::ik::problem::SolveOptions;
use crate::model::{Robot, Vec3};
use crate::run::output::{BatchPart, Trajectory, TrajectoryOut};

/// Solves many goals of one robot with one set of options (see the [module docs](crate::run)).
///
/// Every input is validated before anything is computed; results are those of
/// [`Robot::solve`] step by step, bit for bit, whatever the number of threads, the pieces or
/// the buffers.
///
/// ```
/// use trunk_kinematics::run::Runner;
/// use trunk_kinematics::{SolveOptions, Vec3};
/// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
/// let goals: Vec<Vec3> = (0..50)
///     .map(|k| Vec3::new((k as f64 * 0.1).cos(), (k as f64 * 0.1).sin(), 3.0))
///     .collect();
/// let options = SolveOptions::default();
/// let traj = Runner::new(&robot, &options)
///     .trajectory(&goals, None, &[[0.0; 3]; 6])
///     .unwrap();
/// assert!(traj.all_converged());
/// assert_eq!(traj.corrections().unwrap().len(), 50 * 6); // the default method has a table
/// assert_eq!(traj.angles.len(), 50 * 6);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Runner<'a> {
    robot: &'a Robot,
    options: &'a SolveOptions,
}

impl<'a> Runner<'a> {
    /// A runner of `robot` with `options` (their method, tolerance, obstacles, ... for every
    /// solve).
    pub fn new(robot: &'a Robot, options: &'a SolveOptions) -> Runner<'a> {
        Runner { robot, options }
    }

    /// Check the inputs of [`trajectory`](Runner::trajectory) or [`batch`](Runner::batch)
    /// without solving: for callers that hand the work over in chunks and want every error
    /// before any work.
    ///
    /// ```
    /// use trunk_kinematics::run::Runner;
    /// use trunk_kinematics::{SolveOptions, Vec3};
    /// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    /// let mut goals = vec![Vec3::new(1.0, 1.0, 3.0); 10];
    /// let options = SolveOptions::default();
    /// let runner = Runner::new(&robot, &options);
    /// assert!(runner.validate(&goals, None, &[[0.0; 3]; 6]).is_ok());
    /// goals[7].z = 1e200; // beyond the largest coordinate accepted
    /// let err = runner.validate(&goals, None, &[[0.0; 3]; 6]).unwrap_err();
    /// assert!(err.to_string().contains("row 7"), "{err}");
    /// ```
    pub fn validate(
        &self,
        goals: &[Vec3],
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
    ) -> Result<()> {
        self.robot
            .validate_trajectory(goals, directions, start, self.options)
    }

    /// Solve a trajectory of goals, each step warm-started from the previous answer (the
    /// first from `start`). `directions`, if given, has one goal direction per step and
    /// overrides the options' direction.
    pub fn trajectory(
        &self,
        goals: &[Vec3],
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
    ) -> Result<Trajectory> {
        self.robot
            .solve_trajectory(goals, directions, start, self.options)
    }

    /// [`trajectory`](Runner::trajectory) into the caller's buffers `out`, a piece of steps
    /// at a time (a few milliseconds each), calling `between` with the range of steps of each
    /// piece once it is solved: to report progress, or to stop (return
    /// [`ControlFlow::Break`]). Returns the number of steps solved: all of them, or those up
    /// to the piece after which `between` stopped (the later steps of `out` are left as they
    /// were). The steps and `between` run on the calling thread; with a thread pool, the
    /// default method's correction table of a piece may be filled beside the next piece, and
    /// every solved step's table is filled when the call returns.
    ///
    /// ```
    /// use std::ops::ControlFlow;
    /// use trunk_kinematics::data::helix;
    /// use trunk_kinematics::run::Runner;
    /// use trunk_kinematics::{SolveOptions, TrajectoryBuffers};
    /// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    /// let goals = helix(robot.total_length(), 20_000).unwrap();
    /// let (start, options) = ([[0.0; 3]; 6], SolveOptions::default());
    /// let runner = Runner::new(&robot, &options);
    /// let mut out = TrajectoryBuffers::zeros(goals.len(), robot.len());
    /// let mut pieces = Vec::new();
    /// let solved = runner
    ///     .trajectory_into(&goals, None, &start, out.as_out(), |steps| {
    ///         pieces.push(steps.clone());
    ///         if steps.end < 10_000 { ControlFlow::Continue(()) } else { ControlFlow::Break(()) }
    ///     })
    ///     .unwrap();
    /// assert_eq!(pieces.last().map(|p| p.end), Some(solved));
    /// assert!((10_000..20_000).contains(&solved));
    /// let whole = runner.trajectory(&goals, None, &start).unwrap();
    /// assert_eq!(out.angles[..solved * 6], whole.angles[..solved * 6]);
    /// ```
    pub fn trajectory_into(
        &self,
        goals: &[Vec3],
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
        out: TrajectoryOut<'_>,
        between: impl FnMut(Range<usize>) -> ControlFlow<()>,
    ) -> Result<usize> {
        self.robot
            .solve_trajectory_with(goals, directions, start, self.options, out, between)
    }

    /// Independent problems: every goal solved from `start` (a trajectory of one step each),
    /// in parallel with the `rayon` feature.
    pub fn batch(
        &self,
        goals: &[Vec3],
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
    ) -> Result<Trajectory> {
        self.robot
            .solve_batch(goals, directions, start, self.options)
    }

    /// Independent trajectories: `goals` holds trajectories of `steps` goals each, one after
    /// the other; every one starts from `start`. With the `rayon` feature they run in parallel.
    pub fn trajectories(
        &self,
        goals: &[Vec3],
        steps: usize,
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
    ) -> Result<Trajectory> {
        self.robot
            .solve_trajectories(goals, steps, directions, start, self.options)
    }

    /// [`trajectories`](Runner::trajectories) into the caller's buffers (one row block per
    /// goal, trajectory after trajectory), a part at a time, calling `between` with each part
    /// once it is solved (to report progress, or to stop: return [`ControlFlow::Break`]). A
    /// part is whole trajectories when they are short, else a range of the steps of as many
    /// trajectories as the pool has threads. Returns the number of steps solved.
    ///
    /// ```
    /// use std::ops::ControlFlow;
    /// use trunk_kinematics::run::Runner;
    /// use trunk_kinematics::{SolveOptions, TrajectoryBuffers, Vec3};
    /// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    /// let goals: Vec<Vec3> = (0..40)
    ///     .map(|k| Vec3::new((k as f64 * 0.1).cos(), (k as f64 * 0.1).sin(), 3.0))
    ///     .collect();
    /// let (start, options) = ([[0.0; 3]; 6], SolveOptions::default());
    /// let runner = Runner::new(&robot, &options);
    /// let mut out = TrajectoryBuffers::zeros(goals.len(), robot.len());
    /// let mut parts = 0;
    /// let solved = runner
    ///     .trajectories_into(&goals, 10, None, &start, out.as_out(), |part| {
    ///         parts += 1;
    ///         assert!(part.steps.len() * part.trajectories.len() > 0);
    ///         ControlFlow::Continue(())
    ///     })
    ///     .unwrap();
    /// assert_eq!((solved, parts > 0), (40, true));
    /// let whole = runner.trajectories(&goals, 10, None, &start).unwrap();
    /// assert_eq!(out.angles, whole.angles);
    /// ```
    pub fn trajectories_into(
        &self,
        goals: &[Vec3],
        steps: usize,
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
        out: TrajectoryOut<'_>,
        between: impl FnMut(&BatchPart) -> ControlFlow<()>,
    ) -> Result<usize> {
        self.robot.solve_trajectories_with(
            goals,
            steps,
            directions,
            start,
            self.options,
            out,
            between,
        )
    }
}

/// Link ends of every configuration: `angles` is `B * n` rows, `out` receives `B * (n + 1)`
/// points (configuration k at `out[k * (n + 1)..]`), a piece of configurations at a time
/// (about 2^20 rows, in parallel on rayon's pool with the `rayon` feature), calling `between`
/// on the calling thread with the range of configurations of each piece: to report progress,
/// or to stop (return [`ControlFlow::Break`]). Returns the number of configurations
/// computed (the later points of `out` are left as they were). The points are those of
/// [`crate::fk::positions_into`] bit for bit whatever the number of threads; on a non-finite
/// angle, the first in batch order is the error.
///
/// ```
/// use std::ops::ControlFlow;
/// use trunk_kinematics::Vec3;
/// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
/// let angles = vec![[0.1, -0.2, 0.3]; 3 * 6];
/// let mut out = vec![Vec3::zeros(); 3 * 7];
/// let done = trunk_kinematics::run::fk_batch(&robot, &angles, &mut out, |_| ControlFlow::Continue(()));
/// assert_eq!(done.unwrap(), 3);
/// assert_eq!(out[6], robot.end_effector(&angles[..6]).unwrap());
/// ```
pub fn fk_batch(
    robot: &Robot,
    angles: &[[f64; 3]],
    out: &mut [Vec3],
    between: impl FnMut(Range<usize>) -> ControlFlow<()>,
) -> Result<usize> {
    robot.par_fk_batch_with(angles, out, between)
}

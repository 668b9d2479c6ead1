//! The runner of many solves: one trajectory (each step warm-started from the previous
//! answer), independent trajectories, or independent problems, for one robot and one set of
//! options; into new buffers or the caller's, a piece at a time with a callback between
//! pieces (progress, interruption). FK of a batch of configurations is [`fk_batch`].

use std::ops::{ControlFlow, Range};

use crate::error::Result;
use crate::ik::problem::SolveOptions;
use crate::model::{Robot, Vec3};
use crate::run::batch::{
    PART_LINK_STEPS, check_whole_trajectories, solve_validated_part, trajectories_buffers,
};
use crate::run::output::{BatchPart, Trajectory, TrajectoryBuffers, TrajectoryOut};
use crate::run::trajectory::{piece_steps, solve_in_pieces, validate_goals};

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
        validate_goals(self.robot, 0, goals, directions, start, self.options).map(|_| ())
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
        let mut out = TrajectoryBuffers::zeros(goals.len(), self.robot.len());
        self.trajectory_into(goals, directions, start, out.as_out(), |_| {
            ControlFlow::Continue(())
        })?;
        Ok(out.into_trajectory())
    }

    /// [`trajectory`](Runner::trajectory) into the caller's buffers `out`, a piece of steps
    /// at a time (short pieces, so that progress and Ctrl-C are prompt), calling `between` on
    /// the calling thread with the range of steps of each piece once it is solved: to report
    /// progress, or to stop (return [`ControlFlow::Break`]). Returns the number of steps
    /// solved: all of them, or those up to the piece after which `between` stopped (the later
    /// steps of `out` are left as they were). Every solved step is complete in `out` when the
    /// call returns; when `between` is called, the default method's correction table of the
    /// steps it is given may still be to fill (it is a function of the angles, filled beside
    /// the next piece's solve).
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
        let (robot, piece) = (self.robot, piece_steps(self.robot));
        solve_in_pieces(
            robot,
            goals,
            directions,
            start,
            self.options,
            out,
            piece,
            between,
        )
    }

    /// Independent problems: every goal solved from `start` (a trajectory of one step each),
    /// in parallel with the `rayon` feature.
    pub fn batch(
        &self,
        goals: &[Vec3],
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
    ) -> Result<Trajectory> {
        if goals.is_empty() {
            self.robot.check_rows("start", start)?;
            return Ok(TrajectoryBuffers::zeros(0, self.robot.len()).into_trajectory());
        }
        self.trajectories(goals, 1, directions, start)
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
        let (robot, options) = (self.robot, self.options);
        Ok(
            trajectories_buffers(robot, goals, steps, directions, start, options)?
                .into_trajectory(),
        )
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
        mut out: TrajectoryOut<'_>,
        mut between: impl FnMut(&BatchPart) -> ControlFlow<()>,
    ) -> Result<usize> {
        let robot = self.robot;
        out.check(goals.len(), robot.len())?;
        if goals.is_empty() {
            // Nothing to solve (any number of empty trajectories); the start is still checked.
            robot.check_rows("start", start)?;
            return Ok(0);
        }
        check_whole_trajectories(goals, steps)?;
        // Every goal and direction before any part is solved; the parts are then not checked
        // again.
        let Some(settings) = validate_goals(robot, 0, goals, directions, start, self.options)?
        else {
            return Ok(0);
        };
        let problems = goals.len() / steps;
        let threads = crate::run::threads();
        let part_steps = (PART_LINK_STEPS / robot.len()).max(1);
        let per_part = (part_steps / steps).max(threads).min(problems).max(1);
        let range = (part_steps / per_part).clamp(1, steps);
        let mut solved = 0;
        for lo in (0..problems).step_by(per_part) {
            let hi = (lo + per_part).min(problems);
            for s0 in (0..steps).step_by(range) {
                let part = BatchPart {
                    trajectories: lo..hi,
                    steps: s0..(s0 + range).min(steps),
                };
                let out = out.reborrow();
                let (dirs, done) = (directions, part.trajectories.len() * part.steps.len());
                solve_validated_part(
                    robot,
                    goals,
                    steps,
                    part.clone(),
                    dirs,
                    start,
                    &settings,
                    out,
                )?;
                solved += done;
                if between(&part).is_break() {
                    return Ok(solved);
                }
            }
        }
        Ok(solved)
    }
}

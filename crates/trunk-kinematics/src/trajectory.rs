//! Trajectories and batches of end-effector goals.
//!
//! A trajectory is solved step by step, each step starting from the previous step's solution
//! (the paper's framing: correction angles from the previous configuration to the next). A
//! step that does not converge is reported in its status and the next step starts from the
//! configuration it returned, the nearest one found; the trajectory never aborts.
//!
//! Results are written into caller-provided flat buffers ([`TrajectoryOut`]) so that a million
//! goals cost the output arrays and nothing more. Independent problems and independent
//! trajectories run in parallel with the `rayon` feature, with results bit-identical to the
//! sequential ones whatever the number of threads (each problem is a pure function of its
//! inputs).
//!
//! # Continuity, and where the paper's correction is ill-conditioned
//! The backbone moves little from step to step and the geometric step picks, per link, the root
//! nearest the previous angles (unwrapped, so no joint flips by 2 pi and no jump to the mirrored
//! root while the chosen root exists): on a smooth path well inside the workspace consecutive
//! configurations stay on one branch (tested: largest per-step joint rotation 0.03 rad for six
//! links, 0.2 rad for 24, on a helix at 57-74 % of the reach). The paper's correction turns a
//! link only about its parent's x and y axes, so moving a link *around* its parent's axis needs
//! a roll whose size grows like `1 / cos(bend)`, and the roll of one link becomes a move around
//! the axis for the next. Near bends of 90 degrees (the correction's singularity: both axis
//! sequences lose rank there) and along paths that swing the distal links around, activation
//! angles can therefore change by much more than the goal; the link *directions* stay
//! continuous. Bend limits well below 90 degrees keep the chain away from the singularity.

use crate::error::{Error, Result};
use crate::robot::{Robot, Vec3};
use crate::solve::{SolveOptions, Status};

/// Steps handed to one parallel task (whole trajectories are never split). Results do not
/// depend on it.
const GROUP_STEPS: usize = 256;

/// Small integer code of a [`Status`] in batch outputs: the index in [`STATUS_NAMES`].
pub fn status_code(status: Status) -> u8 {
    match status {
        Status::Converged => 0,
        Status::Unreachable => 1,
        Status::MaxIter => 2,
        Status::Blocked => 3,
    }
}

/// Names of the status codes of [`status_code`], by code.
pub const STATUS_NAMES: [&str; 4] = ["converged", "unreachable", "max_iter", "blocked"];

/// Output buffers of `T` solved steps of an `n`-link robot.
#[derive(Debug)]
pub struct TrajectoryOut<'a> {
    /// `T * n` rows of activation angles.
    pub angles: &'a mut [[f64; 3]],
    /// `T * n` rows of `(fx, fy, S)` from the previous step (NaN for the Jacobian baselines,
    /// which produce no correction table).
    pub corrections: &'a mut [[f64; 3]],
    /// `T` measured errors.
    pub error: &'a mut [f64],
    /// `T` iteration counts.
    pub iterations: &'a mut [u32],
    /// `T` status codes ([`status_code`]).
    pub status: &'a mut [u8],
}

impl<'a> TrajectoryOut<'a> {
    /// Consecutive pieces of `steps` steps each (the last may be shorter).
    fn split(self, steps: usize, n: usize) -> Vec<TrajectoryOut<'a>> {
        self.angles
            .chunks_mut(steps * n)
            .zip(self.corrections.chunks_mut(steps * n))
            .zip(self.error.chunks_mut(steps))
            .zip(self.iterations.chunks_mut(steps))
            .zip(self.status.chunks_mut(steps))
            .map(
                |((((angles, corrections), error), iterations), status)| TrajectoryOut {
                    angles,
                    corrections,
                    error,
                    iterations,
                    status,
                },
            )
            .collect()
    }

    fn check(&self, steps: usize, n: usize) -> Result<()> {
        let sizes = [
            ("angles", self.angles.len(), steps * n),
            ("corrections", self.corrections.len(), steps * n),
            ("error", self.error.len(), steps),
            ("iterations", self.iterations.len(), steps),
            ("status", self.status.len(), steps),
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
}

/// An owned trajectory result (see [`TrajectoryOut`] for the layout).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// `T * n` rows of activation angles.
    pub angles: Vec<[f64; 3]>,
    /// `T * n` rows of `(fx, fy, S)`.
    pub corrections: Vec<[f64; 3]>,
    /// `T` errors.
    pub error: Vec<f64>,
    /// `T` iteration counts.
    pub iterations: Vec<u32>,
    /// `T` status codes.
    pub status: Vec<u8>,
}

impl Trajectory {
    /// A zeroed result for `steps` steps of an `n`-link robot.
    pub fn zeros(steps: usize, n: usize) -> Trajectory {
        Trajectory {
            angles: vec![[0.0; 3]; steps * n],
            corrections: vec![[0.0; 3]; steps * n],
            error: vec![0.0; steps],
            iterations: vec![0; steps],
            status: vec![0; steps],
        }
    }

    /// Mutable views of the buffers.
    pub fn as_out(&mut self) -> TrajectoryOut<'_> {
        TrajectoryOut {
            angles: &mut self.angles,
            corrections: &mut self.corrections,
            error: &mut self.error,
            iterations: &mut self.iterations,
            status: &mut self.status,
        }
    }
}

impl Robot {
    /// Every input of a trajectory or batch, checked once before any work: start angles,
    /// goals (finite, in range), directions (one per goal, finite) and the options (tolerance,
    /// obstacles, on the first goal).
    fn validate_goals(
        &self,
        goals: &[Vec3],
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
        options: &SolveOptions,
    ) -> Result<()> {
        self.check_rows("start", start)?;
        self.check_directions(goals, directions)?;
        let as_rows = |v: &[Vec3]| -> Vec<[f64; 3]> { v.iter().map(|g| [g.x, g.y, g.z]).collect() };
        crate::error::check_coordinate_rows("goals", &as_rows(goals))?;
        if let Some(d) = directions {
            crate::error::check_finite_rows("directions", &as_rows(d))?;
        }
        if let Some(first) = goals.first() {
            self.solve_validate(first, start, options)?;
        }
        Ok(())
    }

    fn check_directions(&self, goals: &[Vec3], directions: Option<&[Vec3]>) -> Result<()> {
        if let Some(d) = directions
            && d.len() != goals.len()
        {
            return Err(Error::WrongLength {
                name: "directions",
                expected: goals.len(),
                got: d.len(),
            });
        }
        Ok(())
    }

    /// Solve a trajectory of goals, each step warm-started from the previous solution (the
    /// first from `start`). `directions`, if given, has one goal direction per step and
    /// overrides `options.direction`.
    ///
    /// ```
    /// use trunk_kinematics::{Robot, SolveOptions, Vec3};
    /// let robot = Robot::paper_six_link(1.0).unwrap();
    /// let goals: Vec<Vec3> = (0..50)
    ///     .map(|k| Vec3::new((k as f64 * 0.1).cos(), (k as f64 * 0.1).sin(), 3.0))
    ///     .collect();
    /// let traj = robot
    ///     .solve_trajectory(&goals, None, &[[0.0; 3]; 6], &SolveOptions::default())
    ///     .unwrap();
    /// assert!(traj.status.iter().all(|&s| s == 0)); // all converged
    /// assert_eq!(traj.angles.len(), 50 * 6);
    /// ```
    pub fn solve_trajectory(
        &self,
        goals: &[Vec3],
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
        options: &SolveOptions,
    ) -> Result<Trajectory> {
        let mut out = Trajectory::zeros(goals.len(), self.len());
        self.solve_trajectory_into(goals, directions, start, options, out.as_out())?;
        Ok(out)
    }

    /// [`solve_trajectory`](Robot::solve_trajectory) into caller-provided buffers. Every input
    /// is validated before anything is computed.
    pub fn solve_trajectory_into(
        &self,
        goals: &[Vec3],
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
        options: &SolveOptions,
        out: TrajectoryOut<'_>,
    ) -> Result<()> {
        out.check(goals.len(), self.len())?;
        self.validate_goals(goals, directions, start, options)?;
        self.run_trajectory(goals, directions, start, options, out)
    }

    /// The steps of one trajectory, without validation: the caller has checked the inputs
    /// ([`validate_goals`](Robot::validate_goals), on these goals or on a batch that contains
    /// them) and the sizes of `out` ([`TrajectoryOut::check`]).
    fn run_trajectory(
        &self,
        goals: &[Vec3],
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
        options: &SolveOptions,
        out: TrajectoryOut<'_>,
    ) -> Result<()> {
        let n = self.len();
        let mut opts = options.clone();
        let mut previous: Vec<[f64; 3]> = start.to_vec();
        for (k, goal) in goals.iter().enumerate() {
            if let Some(d) = directions {
                opts.direction = Some(d[k]);
            }
            let sol = self.solve(goal, &previous, &opts)?;
            let rows = k * n..(k + 1) * n;
            out.angles[rows.clone()].copy_from_slice(&sol.angles);
            if sol.corrections.len() == n {
                for (dst, c) in out.corrections[rows].iter_mut().zip(&sol.corrections) {
                    *dst = [c.fx, c.fy, f64::from(c.sequence.index())];
                }
            } else {
                out.corrections[rows].fill([f64::NAN; 3]);
            }
            out.error[k] = sol.error;
            out.iterations[k] = u32::try_from(sol.iterations).unwrap_or(u32::MAX);
            out.status[k] = status_code(sol.status);
            previous = sol.angles;
        }
        Ok(())
    }

    /// Independent trajectories: `goals` holds `B` trajectories of `steps` goals each, one after
    /// the other; every trajectory starts from `start`. With the `rayon` feature they run in
    /// parallel (identical results). Every input is validated once, before anything is
    /// computed; then the trajectories run without validating again.
    pub fn solve_trajectories(
        &self,
        goals: &[Vec3],
        steps: usize,
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
        options: &SolveOptions,
    ) -> Result<Trajectory> {
        let n = self.len();
        if steps == 0 || !goals.len().is_multiple_of(steps) {
            return Err(Error::InvalidArgument {
                name: "goals",
                what: format!(
                    "{} goals is not a whole number of {steps}-step trajectories",
                    goals.len()
                ),
            });
        }
        // Validate everything (cheaply) before the parallel part, so that errors are reported
        // once and nothing is half-computed; the trajectories then run unchecked.
        self.validate_goals(goals, directions, start, options)?;
        let mut out = Trajectory::zeros(goals.len(), n);
        // Groups of whole trajectories per task, about GROUP_STEPS steps each; each group
        // knows its index, so the split (not the scheduling) fixes which goals it solves.
        let group = GROUP_STEPS.div_ceil(steps).max(1);
        let run = |(g, out): (usize, TrajectoryOut<'_>)| -> Result<()> {
            for (j, part) in out.split(steps, n).into_iter().enumerate() {
                let range = (g * group + j) * steps..(g * group + j + 1) * steps;
                let dirs = directions.map(|d| &d[range.clone()]);
                self.run_trajectory(&goals[range], dirs, start, options, part)?;
            }
            Ok(())
        };
        let groups: Vec<(usize, TrajectoryOut<'_>)> = out
            .as_out()
            .split(group * steps, n)
            .into_iter()
            .enumerate()
            .collect();
        #[cfg(feature = "rayon")]
        {
            use rayon::prelude::*;
            groups.into_par_iter().try_for_each(run)?;
        }
        #[cfg(not(feature = "rayon"))]
        groups.into_iter().try_for_each(run)?;
        Ok(out)
    }

    /// Independent problems: every goal solved from `start` (a trajectory of one step each),
    /// in parallel with the `rayon` feature.
    pub fn solve_batch(
        &self,
        goals: &[Vec3],
        directions: Option<&[Vec3]>,
        start: &[[f64; 3]],
        options: &SolveOptions,
    ) -> Result<Trajectory> {
        if goals.is_empty() {
            self.check_rows("start", start)?;
            return Ok(Trajectory::zeros(0, self.len()));
        }
        self.solve_trajectories(goals, 1, directions, start, options)
    }
}

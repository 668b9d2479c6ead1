//! Output buffers of trajectories and batches: flat row-major arrays that the caller owns
//! ([`TrajectoryOut`], e.g. numpy arrays) or that [`TrajectoryBuffers`] allocates, and the
//! typed result [`Trajectory`] that Rust callers read.

use std::ops::Range;

use crate::error::{Error, Result};
use crate::geometric::{Correction, Sequence};
use crate::ik::solve::Status;

/// Names of the status codes ([`Status::code`]), by code: [`Status::as_str`] of
/// [`Status::ALL`].
pub const STATUS_NAMES: [&str; 5] = [
    "converged",
    "unreachable",
    "max_iter",
    "blocked",
    "outside_limits",
];

/// The sequence code of a trajectory's table where it has no correction (the Jacobian
/// baselines); 1 and 2 are [`Sequence::index`].
pub const NO_SEQUENCE: u8 = 0;

/// The solved angles of some steps and the correction table they fill.
pub(crate) struct Table<'a> {
    pub(crate) angles: &'a [[f64; 3]],
    pub(crate) rows: TableRows<'a>,
}

/// Rows of a trajectory's correction table, as [`TrajectoryOut`] holds them.
pub(crate) struct TableRows<'a> {
    pub(crate) corrections: &'a mut [[f64; 2]],
    pub(crate) sequences: &'a mut [u8],
    pub(crate) rolls: &'a mut [f64],
}

impl TableRows<'_> {
    /// Row `row` is `c`.
    #[inline]
    pub(crate) fn set(&mut self, row: usize, c: &Correction) {
        self.corrections[row] = [c.fx, c.fy];
        self.sequences[row] = c.sequence.index();
        self.rolls[row] = c.roll;
    }

    /// The rows `rows`: no correction (NaN, [`NO_SEQUENCE`]).
    pub(crate) fn clear(&mut self, rows: Range<usize>) {
        self.corrections[rows.clone()].fill([f64::NAN; 2]);
        self.sequences[rows.clone()].fill(NO_SEQUENCE);
        self.rolls[rows].fill(f64::NAN);
    }
}

/// Output buffers of `T` solved steps of an `n`-link robot.
#[derive(Debug)]
pub struct TrajectoryOut<'a> {
    /// `T * n` rows of activation angles.
    pub angles: &'a mut [[f64; 3]],
    /// `T * n` correction angles `(fx, fy)` from the previous step, in the order of
    /// `sequences` (NaN for the Jacobian baselines, which produce no correction table).
    pub corrections: &'a mut [[f64; 2]],
    /// `T * n` correction sequences S ([`Sequence::index`]: 1 for x then y, 2 for y then x;
    /// [`NO_SEQUENCE`] for the Jacobian baselines).
    pub sequences: &'a mut [u8],
    /// `T * n` rolls ([`Correction::roll`](crate::Correction::roll)) from the previous step
    /// (NaN for the Jacobian baselines).
    pub rolls: &'a mut [f64],
    /// `T` measured errors.
    pub error: &'a mut [f64],
    /// `T` iteration counts.
    pub iterations: &'a mut [u32],
    /// `T` status codes ([`Status::code`]).
    pub status: &'a mut [u8],
}

impl<'a> TrajectoryOut<'a> {
    /// All the buffers, reborrowed (to hand them to a solver and keep them).
    pub fn reborrow(&mut self) -> TrajectoryOut<'_> {
        TrajectoryOut {
            angles: self.angles,
            corrections: self.corrections,
            sequences: self.sequences,
            rolls: self.rolls,
            error: self.error,
            iterations: self.iterations,
            status: self.status,
        }
    }

    /// The buffers of the steps in `range` only, reborrowed (rows `range.start * n ..
    /// range.end * n` of `angles` and the table): what [`TrajectoryBuffers::steps_mut`] gives, for
    /// buffers the caller owns (a binding's arrays, say). The number of links `n` is that of
    /// the buffers, `angles.len() / error.len()`.
    ///
    /// Errors ([`Error::WrongLength`], [`Error::InvalidArgument`]) if the buffers do not hold
    /// `n` rows of `angles` and of the table for every step, or `range` does not lie within
    /// the steps.
    ///
    /// ```
    /// use trunk_kinematics::{Robot, SolveOptions, TrajectoryOut, Vec3};
    /// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    /// let goals: Vec<Vec3> = (0..20).map(|k| Vec3::new(1.0, 0.05 * k as f64, 4.0)).collect();
    /// let (n, steps) = (robot.len(), goals.len());
    /// let (mut angles, mut corrections) = (vec![[0.0; 3]; steps * n], vec![[0.0; 2]; steps * n]);
    /// let (mut sequences, mut rolls) = (vec![0; steps * n], vec![0.0; steps * n]);
    /// let (mut error, mut iterations, mut status) = (vec![0.0; steps], vec![0; steps], vec![0; steps]);
    /// let mut out = TrajectoryOut {
    ///     angles: &mut angles,
    ///     corrections: &mut corrections,
    ///     sequences: &mut sequences,
    ///     rolls: &mut rolls,
    ///     error: &mut error,
    ///     iterations: &mut iterations,
    ///     status: &mut status,
    /// };
    /// let opts = SolveOptions::default();
    /// // In two chunks, the second from the first's last answer.
    /// let first = out.steps_mut(0..8).unwrap();
    /// trunk_kinematics::run::Runner::new(&robot, &opts).trajectory_into(&goals[..8], None, &[[0.0; 3]; 6], first, |_| std::ops::ControlFlow::Continue(())).map(|_| ()).unwrap();
    /// let last = out.angles[7 * n..8 * n].to_vec();
    /// let second = out.steps_mut(8..20).unwrap();
    /// trunk_kinematics::run::Runner::new(&robot, &opts).trajectory_into(&goals[8..], None, &last, second, |_| std::ops::ControlFlow::Continue(())).map(|_| ()).unwrap();
    /// assert!(out.steps_mut(8..21).is_err());
    /// let whole = trunk_kinematics::run::Runner::new(&robot, &opts).trajectory(&goals, None, &[[0.0; 3]; 6]).unwrap();
    /// assert_eq!(angles, whole.angles);
    /// ```
    pub fn steps_mut(&mut self, range: Range<usize>) -> Result<TrajectoryOut<'_>> {
        let steps = self.error.len();
        let n = self.angles.len().checked_div(steps).unwrap_or(0);
        self.check(steps, n)?;
        if range.start > range.end || range.end > steps {
            return Err(Error::InvalidArgument {
                name: "range",
                what: format!("steps {range:?} do not lie within the {steps} steps"),
            });
        }
        Ok(self.reborrow().into_steps(range))
    }

    /// The steps' angles (read) and their correction table (to fill).
    pub(crate) fn into_table(self) -> Table<'a> {
        Table {
            angles: self.angles,
            rows: TableRows {
                corrections: self.corrections,
                sequences: self.sequences,
                rolls: self.rolls,
            },
        }
    }

    /// The steps in `range` of buffers of [`TrajectoryBuffers::zeros`]' sizes (panics outside them,
    /// as slice indexing).
    pub(crate) fn into_steps(self, range: Range<usize>) -> TrajectoryOut<'a> {
        let n = self.angles.len().checked_div(self.error.len()).unwrap_or(0);
        let (_, from) = self.split_at(range.start, n);
        from.split_at(range.len(), n).0
    }

    /// Consecutive pieces of `steps` steps each (the last may be shorter).
    pub(crate) fn split(self, steps: usize, n: usize) -> Vec<TrajectoryOut<'a>> {
        let mut pieces = Vec::with_capacity(self.error.len().div_ceil(steps.max(1)));
        let mut rest = self;
        while !rest.error.is_empty() {
            let take = steps.clamp(1, rest.error.len());
            let (piece, after) = rest.split_at(take, n);
            pieces.push(piece);
            rest = after;
        }
        pieces
    }

    /// Map every page of the buffers ahead of their first write, their values unchanged
    /// ([`pages::prefault`](crate::run::pages)): fresh memory (a new numpy array,
    /// [`TrajectoryBuffers::zeros`]) is mapped and zeroed by the kernel on its first write,
    /// which the solve then need not wait for.
    pub(crate) fn touch_pages(self) {
        use crate::run::pages::prefault;
        prefault(self.angles);
        prefault(self.corrections);
        prefault(self.sequences);
        prefault(self.rolls);
        prefault(self.error);
        prefault(self.iterations);
        prefault(self.status);
    }

    /// The first `steps` steps and the rest.
    pub(crate) fn split_at(self, steps: usize, n: usize) -> (TrajectoryOut<'a>, TrajectoryOut<'a>) {
        let (angles, angles_rest) = self.angles.split_at_mut(steps * n);
        let (corrections, corrections_rest) = self.corrections.split_at_mut(steps * n);
        let (sequences, sequences_rest) = self.sequences.split_at_mut(steps * n);
        let (rolls, rolls_rest) = self.rolls.split_at_mut(steps * n);
        let (error, error_rest) = self.error.split_at_mut(steps);
        let (iterations, iterations_rest) = self.iterations.split_at_mut(steps);
        let (status, status_rest) = self.status.split_at_mut(steps);
        (
            TrajectoryOut {
                angles,
                corrections,
                sequences,
                rolls,
                error,
                iterations,
                status,
            },
            TrajectoryOut {
                angles: angles_rest,
                corrections: corrections_rest,
                sequences: sequences_rest,
                rolls: rolls_rest,
                error: error_rest,
                iterations: iterations_rest,
                status: status_rest,
            },
        )
    }

    pub(crate) fn check(&self, steps: usize, n: usize) -> Result<()> {
        let sizes = [
            ("angles", self.angles.len(), steps * n),
            ("corrections", self.corrections.len(), steps * n),
            ("sequences", self.sequences.len(), steps * n),
            ("rolls", self.rolls.len(), steps * n),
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

/// Owned raw buffers of a trajectory, in the layout of [`TrajectoryOut`] (status and
/// sequence codes): to solve a result in parts straight into place
/// ([`steps_mut`](TrajectoryBuffers::steps_mut)), then read it typed
/// ([`into_trajectory`](TrajectoryBuffers::into_trajectory)).
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryBuffers {
    /// `T * n` rows of activation angles.
    pub angles: Vec<[f64; 3]>,
    /// `T * n` correction angles `(fx, fy)`.
    pub corrections: Vec<[f64; 2]>,
    /// `T * n` correction sequences ([`Sequence::index`], or [`NO_SEQUENCE`]).
    pub sequences: Vec<u8>,
    /// `T * n` rolls.
    pub rolls: Vec<f64>,
    /// `T` errors.
    pub error: Vec<f64>,
    /// `T` iteration counts.
    pub iterations: Vec<u32>,
    /// `T` status codes ([`Status::code`]).
    pub status: Vec<u8>,
}

impl TrajectoryBuffers {
    /// A zeroed result for `steps` steps of an `n`-link robot.
    pub fn zeros(steps: usize, n: usize) -> TrajectoryBuffers {
        TrajectoryBuffers {
            angles: vec![[0.0; 3]; steps * n],
            corrections: vec![[0.0; 2]; steps * n],
            sequences: vec![NO_SEQUENCE; steps * n],
            rolls: vec![0.0; steps * n],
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
            sequences: &mut self.sequences,
            rolls: &mut self.rolls,
            error: &mut self.error,
            iterations: &mut self.iterations,
            status: &mut self.status,
        }
    }

    /// Mutable views of the buffers of the steps in `range` only (rows `range.start * n ..
    /// range.end * n` of `angles` and the table): the output of a part of the steps, for
    /// example a chunk solved with [`Runner::trajectory_into`](crate::run::Runner::trajectory_into) or
    /// [`Runner::trajectories_into`](crate::run::Runner::trajectories_into), borrowed in place instead of solved into a new
    /// result and copied.
    ///
    /// The number of links `n` is that of the buffers (`angles.len() / error.len()`).
    ///
    /// # Panics
    /// If `range` does not lie within `0..error.len()` (as slice indexing), or the buffers do
    /// not have the sizes of [`TrajectoryBuffers::zeros`].
    ///
    /// ```
    /// use trunk_kinematics::{Robot, SolveOptions, TrajectoryBuffers, Vec3};
    /// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    /// let goals: Vec<Vec3> = (0..3).map(|k| Vec3::new(1.5, -2.0, 3.0 + 0.1 * k as f64)).collect();
    /// let (start, opts) = ([[0.0; 3]; 6], SolveOptions::default());
    /// let mut out = TrajectoryBuffers::zeros(3, 6);
    /// // Steps 0..2, then step 2 warm-started from step 1, each straight into `out`.
    /// let first = out.steps_mut(0..2);
    /// trunk_kinematics::run::Runner::new(&robot, &opts).trajectory_into(&goals[..2], None, &start, first, |_| std::ops::ControlFlow::Continue(())).map(|_| ()).unwrap();
    /// let previous = out.angles[6..12].to_vec();
    /// let second = out.steps_mut(2..3);
    /// trunk_kinematics::run::Runner::new(&robot, &opts).trajectory_into(&goals[2..], None, &previous, second, |_| std::ops::ControlFlow::Continue(())).map(|_| ()).unwrap();
    /// let whole = trunk_kinematics::run::Runner::new(&robot, &opts).trajectory(&goals, None, &start).unwrap();
    /// assert_eq!(out.into_trajectory(), whole);
    /// ```
    pub fn steps_mut(&mut self, range: Range<usize>) -> TrajectoryOut<'_> {
        self.as_out().into_steps(range)
    }

    /// The result, typed: statuses as [`Status`], the correction table read as
    /// [`Correction`]s ([`Trajectory::corrections`]; none when no row has a sequence, as the
    /// Jacobian baselines leave it). The buffers are moved, not copied.
    ///
    /// # Panics
    /// If a status code is not one of [`Status::code`]'s, or a table has rows without a
    /// sequence (buffers that no solve filled).
    pub fn into_trajectory(self) -> Trajectory {
        let TrajectoryBuffers {
            angles,
            corrections,
            sequences,
            rolls,
            error,
            iterations,
            status,
        } = self;
        let (mut none, mut unknown) = (0usize, 0usize);
        for &s in &sequences {
            none += usize::from(s == NO_SEQUENCE);
            unknown += usize::from(Sequence::from_index(s).is_none());
        }
        let table = (none < sequences.len()).then(|| {
            assert_eq!(unknown, 0, "every row of a correction table has a sequence");
            CorrectionTable {
                pairs: corrections,
                sequences,
                rolls,
            }
        });
        let status = status
            .iter()
            .map(|&c| Status::from_code(c).expect("a status code of Status::code"))
            .collect();
        Trajectory {
            angles,
            table,
            error,
            iterations,
            status,
        }
    }
}

/// A trajectory's correction table in rows (the raw buffers, every sequence checked).
#[derive(Debug, Clone, PartialEq)]
struct CorrectionTable {
    pairs: Vec<[f64; 2]>,
    sequences: Vec<u8>,
    rolls: Vec<f64>,
}

impl CorrectionTable {
    fn row(&self, row: usize) -> Correction {
        let [fx, fy] = self.pairs[row];
        Correction {
            fx,
            fy,
            sequence: Sequence::from_index(self.sequences[row]).expect("checked"),
            roll: self.rolls[row],
        }
    }
}

/// The result of a trajectory (or of a batch: its trajectories one after the other), typed.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// `T * n` rows of activation angles: step `k`'s are rows `k * n .. (k + 1) * n`.
    pub angles: Vec<[f64; 3]>,
    /// `T * n` corrections from the previous step, in the rows of `angles`; none for the
    /// Jacobian baselines, which produce no correction table.
    table: Option<CorrectionTable>,
    /// `T` measured errors (distance of FK of the answer from the goal, plus the end
    /// direction's miss when one is asked for).
    pub error: Vec<f64>,
    /// `T` iteration counts.
    pub iterations: Vec<u32>,
    /// `T` statuses.
    pub status: Vec<Status>,
}

impl Trajectory {
    /// The number of steps.
    pub fn len(&self) -> usize {
        self.status.len()
    }

    /// Whether there are no steps.
    pub fn is_empty(&self) -> bool {
        self.status.is_empty()
    }

    /// The number of links `n` (0 for an empty trajectory).
    fn links(&self) -> usize {
        self.angles.len().checked_div(self.len()).unwrap_or(0)
    }

    /// The rows of step `k`, `k * n .. (k + 1) * n`.
    fn rows(&self, k: usize) -> Range<usize> {
        let steps = self.len();
        assert!(k < steps, "step {k} of a trajectory of {steps} steps");
        let n = self.links();
        k * n..(k + 1) * n
    }

    /// The angles of step `k`: rows `k * n .. (k + 1) * n` of [`angles`](Trajectory::angles).
    ///
    /// # Panics
    /// If `k` is not a step (`k >= len()`; an empty trajectory has none).
    pub fn step_angles(&self, k: usize) -> &[[f64; 3]] {
        &self.angles[self.rows(k)]
    }

    /// The `T * n` corrections from the previous step (see [`Correction`]), in the rows of
    /// [`angles`](Trajectory::angles); `None` for the Jacobian baselines, which produce no
    /// correction table.
    pub fn corrections(&self) -> Option<impl ExactSizeIterator<Item = Correction> + '_> {
        let table = self.table.as_ref()?;
        Some((0..table.sequences.len()).map(|row| table.row(row)))
    }

    /// The `n` corrections of step `k` (see [`corrections`](Trajectory::corrections)).
    ///
    /// # Panics
    /// If `k` is not a step.
    pub fn step_corrections(
        &self,
        k: usize,
    ) -> Option<impl ExactSizeIterator<Item = Correction> + '_> {
        let rows = self.rows(k);
        let table = self.table.as_ref()?;
        Some(rows.map(|row| table.row(row)))
    }

    /// Whether every step converged.
    pub fn all_converged(&self) -> bool {
        self.status.iter().all(|&s| s == Status::Converged)
    }
}

/// A part of a batch of trajectories that
/// [`Runner::trajectories_into`](crate::run::Runner::trajectories_into) solved: the steps
/// `steps` of each of the trajectories `trajectories`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BatchPart {
    /// The trajectories, by their index in the batch.
    pub trajectories: Range<usize>,
    /// The steps, the same for each of those trajectories.
    pub steps: Range<usize>,
}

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

/// The element type of a [`Column`]'s values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Element {
    /// `f64`.
    F64,
    /// `u8` (sequence and status codes).
    U8,
    /// `u32` (iteration counts).
    U32,
}

impl Element {
    /// The element type's name: `"float64"`, `"uint8"`, `"uint32"`.
    pub fn name(self) -> &'static str {
        match self {
            Element::F64 => "float64",
            Element::U8 => "uint8",
            Element::U32 => "uint32",
        }
    }
}

/// One column of the per-step table of trajectories and batches ([`COLUMNS`]): its name, the
/// shape of one step's values and their element type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// The column's name, that of its field of [`TrajectoryOut`] and [`TrajectoryBuffers`].
    pub name: &'static str,
    /// Whether a step has one row per link (`n` rows) or a single row.
    pub per_link: bool,
    /// The shape of one row: `[]` for a number, `[3]` for the three angles of a link.
    pub row: &'static [usize],
    /// The element type of the values.
    pub element: Element,
    /// What the column holds, as the lines of its field's documentation
    /// ([`description`](Column::description) joins them).
    pub doc: &'static str,
}

impl Column {
    /// The shape of one step's values for an `n`-link robot: `[n]` (if per link) then
    /// [`row`](Column::row); `[]` for a single number.
    pub fn step_shape(&self, n: usize) -> Vec<usize> {
        let links = self.per_link.then_some(n);
        links.into_iter().chain(self.row.iter().copied()).collect()
    }

    /// What the column holds, in one line.
    pub fn description(&self) -> String {
        self.doc.split_whitespace().collect::<Vec<_>>().join(" ")
    }

    /// The number of rows of `steps` steps of an `n`-link robot (`steps * n` if per link).
    #[inline]
    pub fn rows(&self, steps: usize, n: usize) -> usize {
        if self.per_link { steps * n } else { steps }
    }
}

/// The values of one column, flat (row after row), of their element type.
#[derive(Debug)]
pub enum ColumnMut<'a> {
    /// `f64` values.
    F64(&'a mut [f64]),
    /// `u8` values.
    U8(&'a mut [u8]),
    /// `u32` values.
    U32(&'a mut [u32]),
}

/// A value type of the columns' elements.
trait Scalar: Sized {
    const ELEMENT: Element;
    fn wrap(values: &mut [Self]) -> ColumnMut<'_>;
    fn unwrap(column: ColumnMut<'_>) -> Option<&mut [Self]>;
}

macro_rules! scalar {
    ($($t:ty => $variant:ident),+) => {$(
        impl Scalar for $t {
            const ELEMENT: Element = Element::$variant;
            fn wrap(values: &mut [$t]) -> ColumnMut<'_> {
                ColumnMut::$variant(values)
            }
            fn unwrap(column: ColumnMut<'_>) -> Option<&mut [$t]> {
                match column {
                    ColumnMut::$variant(v) => Some(v),
                    _ => None,
                }
            }
        }
    )+};
}
scalar!(f64 => F64, u8 => U8, u32 => U32);

/// A row type of the columns: a number, or an array of them.
trait Row: Copy + Default {
    type Elem: Scalar;
    const SHAPE: &'static [usize];
    fn flat(rows: &mut [Self]) -> &mut [Self::Elem];
    fn rows(flat: &mut [Self::Elem]) -> Option<&mut [Self]>;
}

macro_rules! row_scalar {
    ($($t:ty),+) => {$(
        impl Row for $t {
            type Elem = $t;
            const SHAPE: &'static [usize] = &[];
            fn flat(rows: &mut [$t]) -> &mut [$t] {
                rows
            }
            fn rows(flat: &mut [$t]) -> Option<&mut [$t]> {
                Some(flat)
            }
        }
    )+};
}
row_scalar!(f64, u8, u32);

macro_rules! row_array {
    ($($k:literal),+) => {$(
        impl Row for [f64; $k] {
            type Elem = f64;
            const SHAPE: &'static [usize] = &[$k];
            fn flat(rows: &mut [[f64; $k]]) -> &mut [f64] {
                rows.as_flattened_mut()
            }
            fn rows(flat: &mut [f64]) -> Option<&mut [[f64; $k]]> {
                match flat.as_chunks_mut() {
                    (rows, []) => Some(rows),
                    _ => None,
                }
            }
        }
    )+};
}
row_array!(2, 3);

/// The table's columns, once: the fields of [`TrajectoryOut`] (borrowed) and
/// [`TrajectoryBuffers`] (owned), [`COLUMNS`] and the per-column work on them (sizes,
/// splitting, views). Each column is `doc, name: row type, per link | per step`.
macro_rules! table {
    (@links link) => { true };
    (@links step) => { false };
    ($( $(#[doc = $doc:literal])+ $name:ident: $row:ty, per $per:ident; )+) => {
        /// The number of columns of the table.
        pub const COLUMN_COUNT: usize = [$(stringify!($name)),+].len();

        /// The columns of the per-step table, in the order of the fields of
        /// [`TrajectoryOut`]: a caller that allocates the buffers (a binding's arrays) sizes
        /// and types them from here, and hands them over with [`TrajectoryOut::from_columns`].
        pub const COLUMNS: [Column; COLUMN_COUNT] = [$(
            Column {
                name: stringify!($name),
                per_link: table!(@links $per),
                row: <$row as Row>::SHAPE,
                element: <<$row as Row>::Elem as Scalar>::ELEMENT,
                doc: concat!($($doc, "\n"),+),
            }
        ),+];

        /// Output buffers of `T` solved steps of an `n`-link robot, one per [`Column`]
        /// ([`COLUMNS`]): `T * n` rows of the per-link columns, `T` of the others.
        #[derive(Debug)]
        pub struct TrajectoryOut<'a> {
            $( $(#[doc = $doc])+ pub $name: &'a mut [$row], )+
        }

        /// Owned raw buffers of a trajectory, in the layout of [`TrajectoryOut`] (status and
        /// sequence codes): to solve a result in parts straight into place
        /// ([`steps_mut`](TrajectoryBuffers::steps_mut)), then read it typed
        /// ([`into_trajectory`](TrajectoryBuffers::into_trajectory)).
        #[derive(Debug, Clone, PartialEq)]
        pub struct TrajectoryBuffers {
            $( $(#[doc = $doc])+ pub $name: Vec<$row>, )+
        }

        impl<'a> TrajectoryOut<'a> {
            /// All the buffers, reborrowed (to hand them to a solver and keep them).
            pub fn reborrow(&mut self) -> TrajectoryOut<'_> {
                TrajectoryOut { $( $name: &mut *self.$name, )+ }
            }

            /// The buffers as flat columns, in the order of [`COLUMNS`].
            pub fn into_columns(self) -> [ColumnMut<'a>; COLUMN_COUNT] {
                [$( Scalar::wrap(Row::flat(self.$name)), )+]
            }

            /// Buffers from flat columns in the order of [`COLUMNS`] (a binding's arrays, say),
            /// each of its column's element type and a whole number of its rows. Their sizes
            /// are checked where they are used.
            ///
            /// Errors ([`Error::InvalidArgument`], naming the column) for a column of another
            /// element type, or one that is not a whole number of rows.
            pub fn from_columns(columns: [ColumnMut<'a>; COLUMN_COUNT]) -> Result<TrajectoryOut<'a>> {
                let [$( $name, )+] = columns;
                Ok(TrajectoryOut { $(
                    $name: Scalar::unwrap($name)
                        .and_then(Row::rows)
                        .ok_or_else(|| wrong_column(stringify!($name)))?,
                )+ })
            }

            /// The first `steps` steps and the rest.
            pub(crate) fn split_at(self, steps: usize, n: usize) -> (TrajectoryOut<'a>, TrajectoryOut<'a>) {
                $( let $name = self.$name.split_at_mut(if table!(@links $per) { steps * n } else { steps }); )+
                (TrajectoryOut { $( $name: $name.0, )+ }, TrajectoryOut { $( $name: $name.1, )+ })
            }

            /// Map every page of the buffers ahead of their first write, their values unchanged
            /// ([`pages::prefault`](crate::run::pages)): fresh memory (a new numpy array,
            /// [`TrajectoryBuffers::zeros`]) is mapped and zeroed by the kernel on its first
            /// write, which the solve then need not wait for.
            pub(crate) fn touch_pages(self) {
                $( crate::run::pages::prefault(self.$name); )+
            }

            /// Whether the buffers hold `steps` steps of `n` links (the first that does not
            /// is the error).
            pub(crate) fn check(&self, steps: usize, n: usize) -> Result<()> {
                for (column, got) in COLUMNS.iter().zip([$( self.$name.len() ),+]) {
                    let expected = column.rows(steps, n);
                    if got != expected {
                        return Err(Error::WrongLength { name: column.name, expected, got });
                    }
                }
                Ok(())
            }
        }

        impl TrajectoryBuffers {
            /// A zeroed result for `steps` steps of an `n`-link robot (sequence codes
            /// [`NO_SEQUENCE`]).
            pub fn zeros(steps: usize, n: usize) -> TrajectoryBuffers {
                let [$( $name, )+] = COLUMNS.map(|c| c.rows(steps, n));
                TrajectoryBuffers { $( $name: vec![<$row>::default(); $name], )+ }
            }

            /// Mutable views of the buffers.
            pub fn as_out(&mut self) -> TrajectoryOut<'_> {
                TrajectoryOut { $( $name: &mut self.$name, )+ }
            }
        }
    };
}

/// A column of [`TrajectoryOut::from_columns`] that does not fit its [`Column`].
fn wrong_column(name: &'static str) -> Error {
    let column = COLUMNS.iter().find(|c| c.name == name).expect("a column");
    Error::InvalidArgument {
        name,
        what: format!(
            "expected {} values, a whole number of rows of shape {:?}",
            column.element.name(),
            column.row
        ),
    }
}

table! {
    /// Activation angles of every link.
    angles: [f64; 3], per link;
    /// The correction angles `(fx, fy)` of every link from the previous step, in the order of
    /// its sequence (NaN for the Jacobian baselines, which produce no correction table).
    corrections: [f64; 2], per link;
    /// The axis sequence S of every correction (1 for x then y, 2 for y then x; 0 for the
    /// Jacobian baselines).
    sequences: u8, per link;
    /// The roll of every link after its correction, its turn about its own kinematic line
    /// (NaN for the Jacobian baselines).
    rolls: f64, per link;
    /// The measured error of every step, a length: the distance of FK of the answer from
    /// the goal, plus the end direction's miss when one is asked for.
    error: f64, per step;
    /// The iterations of every step.
    iterations: u32, per step;
    /// The status code of every step (0 converged, 1 unreachable, 2 max_iter, 3 blocked, 4
    /// outside_limits).
    status: u8, per step;
}

impl<'a> TrajectoryOut<'a> {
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
}

impl TrajectoryBuffers {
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

//! The inverse-kinematics methods as values behind one trait, [`IkMethod`], each owning its
//! scratch buffers. `Methods` ([`crate::ik::solve`]) is the one place that maps a
//! [`Method`](crate::Method) to its value: [`crate::Solver`], the trajectory runner and the
//! batch runner all solve through it.
//!
//! | [`Method`] | value | file |
//! |---|---|---|
//! | `Geometric` (default) | `DefaultMethod`: step I, the backbone of least bending (or Newton steps in the free angles on constrained robots), step II | `default_method.rs`, `step_one.rs`, `step_two.rs`, `tracking.rs` |
//! | `Paper` | `PaperMethod`: FABRIK, then the paper's step | `paper_method.rs`, `fabrik.rs`, [`crate::geometric`] |
//! | `ResolvedMotion`, `DampedLeastSquares` | `Baseline` | `baselines.rs` |
//!
//! Every method leaves its answer in its own buffers and measures it with the shared
//! `Measurement` (`measure.rs`), whose FK walk of the answer is the next trajectory step's start.

use crate::error::Result;
use crate::geometric::Correction;
use crate::ik::measure::Measurement;
use crate::ik::problem::{Outcome, Problem};
use crate::model::Robot;

/// Where a method's correction table comes from.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Table<'a> {
    /// Computed with the answer (the paper's step).
    Computed(&'a [Correction]),
    /// Tabulated afterwards from the start and the answer ([`Robot::tabulate`]): the default
    /// method, whose answer is placed link by link with its roll chosen.
    Tabulated,
    /// None (the Jacobian baselines).
    None,
}

/// An inverse-kinematics method: solves one [`Problem`] on its own buffers.
pub(crate) trait IkMethod: std::fmt::Debug + Send {
    /// Solves `problem`, leaving the answer in [`angles`](IkMethod::angles), and returns its
    /// measured outcome. `start_measured`: `m.measure` holds the measurement of
    /// `problem.start` (a trajectory step from the previous answer of the same method).
    fn solve(
        &mut self,
        robot: &Robot,
        problem: &Problem<'_>,
        m: &mut Measurement,
        start_measured: bool,
    ) -> Result<Outcome>;

    /// The last answer's angles.
    fn angles(&self) -> &[[f64; 3]];

    /// The last answer's correction table.
    fn table(&self) -> Table<'_>;

    /// Whether a solve leaves the measurement of its answer in `m.measure` (so that the next
    /// step of a trajectory may start from it measured).
    fn measures_answer(&self) -> bool;
}

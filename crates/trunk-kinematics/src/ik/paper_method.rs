//! The paper's method ([`Method::Paper`](crate::Method::Paper)): FABRIK's backbone points
//! ([`crate::ik::fabrik`]), then the paper's geometric step ([`crate::geometric`]), then the
//! measurement.

use crate::error::Result;
use crate::geometric::{ChainScratch, Step};
use crate::ik::fabrik::BackboneBuffers;
use crate::ik::measure::Measurement;
use crate::ik::method::{IkMethod, Table};
use crate::ik::problem::{Outcome, Problem};
use crate::model::Robot;

/// The paper's method ([`Method::Paper`]): FABRIK's backbone points, then the paper's
/// geometric step, then the measurement.
#[derive(Debug, Clone)]
pub(crate) struct PaperMethod {
    backbone: BackboneBuffers,
    step: Step,
    chain: ChainScratch,
}

impl PaperMethod {
    pub(crate) fn new(robot: &Robot) -> PaperMethod {
        PaperMethod {
            backbone: BackboneBuffers::new(robot),
            step: Step::with_links(robot.len()),
            chain: ChainScratch::new(),
        }
    }
}

impl IkMethod for PaperMethod {
    /// `start_measured` says that `m.measure` already holds the link ends and the sines of
    /// `problem.start` (a trajectory step that starts from the previous step's answer, whose
    /// FK the previous measurement walked): they are used (the point buffers swapped, the
    /// measurement rewrites all of its points) instead of walking the chain again. Any other
    /// start is walked once into `m.start` and served from there to the next problem from
    /// the same start (a batch's independent problems). Every one of these walks is the same
    /// code as [`positions_into`](crate::fk::positions_into)'s, so the points and sines are bit-identical to a
    /// fresh solve's.
    fn solve(
        &mut self,
        robot: &Robot,
        problem: &Problem<'_>,
        m: &mut Measurement,
        start_measured: bool,
    ) -> Result<Outcome> {
        robot.load_start(problem, &mut self.backbone.p, m, start_measured)?;
        let iterations = robot.fabrik(problem, &mut self.backbone);
        let xyz = robot.order().is_xyz();
        // The walk of the start (the previous measurement's, or the cache's) left the sines
        // and cosines of its angles, the values the step would compute first, bit for bit.
        let sines = match (xyz, start_measured) {
            (false, _) => None,
            (true, true) => Some((m.measure.sines.as_slice(), m.measure.cosines.as_slice())),
            (true, false) => Some((m.start.sines.as_slice(), m.start.cosines.as_slice())),
        };
        let bb = &self.backbone;
        robot.correct_with(
            problem.start,
            &bb.projections,
            bb.policy,
            &mut self.step,
            &mut self.chain,
            sines,
        )?;
        Ok(robot.measure(problem, &self.step.angles, &mut m.measure, iterations))
    }

    fn angles(&self) -> &[[f64; 3]] {
        &self.step.angles
    }

    fn table(&self) -> Table<'_> {
        Table::Computed(&self.step.corrections)
    }

    fn measures_answer(&self) -> bool {
        true
    }
}

//! The default method ([`Method::Geometric`]): step I, the directions of the links (the
//! backbone of least bending of [`crate::ik::step_one`]; FABRIK of [`crate::ik::fabrik`]
//! where it cannot keep the cones or goes round obstacles), then step II, every link turned
//! onto its direction with its roll chosen ([`crate::ik::step_two`]); on robots with locked
//! axes, braked joints or uneven ranges, steps I and II in one ([`crate::ik::tracking`]).

use crate::error::Result;
use crate::geometric::Step;
use crate::ik::fabrik::BackboneBuffers;
use crate::ik::measure::Measurement;
use crate::ik::method::{IkMethod, Table};
use crate::ik::problem::{Method, Outcome, Problem, Status};
use crate::ik::step_one::{Bending, BendingBuffers, NEAR};
use crate::ik::step_two::PlaceScratch;
use crate::ik::tracking::TrackBuffers;
use crate::model::{Robot, Vec3};

/// The default method's buffers.
#[derive(Debug, Clone)]
pub(crate) struct DefaultMethod {
    backbone: BackboneBuffers,
    bending: BendingBuffers,
    place: PlaceScratch,
    /// The answer's angles (and, for a caller that tabulates them, its corrections).
    step: Step,
    /// The tracking solver's buffers (constrained actuators).
    track: TrackBuffers,
    /// The seed of a tracking solve from afar.
    seed: Vec<[f64; 3]>,
}

impl DefaultMethod {
    pub(crate) fn new(robot: &Robot) -> DefaultMethod {
        DefaultMethod {
            backbone: BackboneBuffers::new(robot),
            bending: BendingBuffers::new(robot),
            place: PlaceScratch::default(),
            step: Step::with_links(robot.len()),
            track: TrackBuffers::new(robot),
            seed: vec![[0.0; 3]; robot.len()],
        }
    }
}

impl IkMethod for DefaultMethod {
    fn solve(
        &mut self,
        robot: &Robot,
        problem: &Problem<'_>,
        m: &mut Measurement,
        start_measured: bool,
    ) -> Result<Outcome> {
        robot.solve_default(problem, self, m, start_measured)
    }

    fn angles(&self) -> &[[f64; 3]] {
        &self.step.angles
    }

    fn table(&self) -> Table<'_> {
        Table::Tabulated
    }

    fn measures_answer(&self) -> bool {
        true
    }
}

impl Robot {
    /// The default method (see [`Method::Geometric`]). An obstacle changes the answer only
    /// where the answer would touch it: the problem is solved without its obstacles first, and
    /// that answer, the same bits as without them, is kept unless it enters one.
    fn solve_default(
        &self,
        problem: &Problem<'_>,
        dm: &mut DefaultMethod,
        m: &mut Measurement,
        start_measured: bool,
    ) -> Result<Outcome> {
        if problem.obstacles.is_empty() {
            return self.solve_open(problem, dm, m, start_measured, true);
        }
        let open = Problem {
            obstacles: &[],
            ..problem.clone()
        };
        let first = self.solve_open(&open, dm, m, start_measured, true)?;
        let used = first.iterations;
        let outcome = self.measure(problem, &dm.step.angles, &mut m.measure, used);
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
        let o = if dm.track.active {
            self.solve_open(&around, dm, m, false, false)?
        } else {
            self.solve_backbone_default(&around, dm, m, false, false)?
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
        dm: &mut DefaultMethod,
        m: &mut Measurement,
        start_measured: bool,
        seeding: bool,
    ) -> Result<Outcome> {
        if !dm.track.active {
            return self.solve_backbone_default(problem, dm, m, start_measured, true);
        }
        let r_n = self.links()[self.len() - 1].length();
        let seeded = seeding && !start_measured && self.seed_from_afar(problem, dm, m)?;
        let iterations = if seeded {
            let from_seed = Problem {
                start: &dm.seed,
                ..problem.clone()
            };
            let mut it = self.solve_tracking(&from_seed, &mut dm.track);
            let missed = dm.track.miss(problem, r_n).is_none_or(|e| e > problem.tol);
            if missed && it < problem.max_iter {
                // A dead end from the seed (angles stalled at their bounds): from the start
                // instead, with the iterations left.
                let rest = Problem {
                    max_iter: problem.max_iter - it,
                    ..problem.clone()
                };
                it += self.solve_tracking(&rest, &mut dm.track);
            }
            it
        } else {
            self.solve_tracking(problem, &mut dm.track)
        };
        dm.step.angles.clear();
        dm.step.angles.extend_from_slice(&dm.track.angles);
        dm.step
            .corrections
            .resize(self.len(), crate::geometric::NO_CORRECTION);
        // Every iterate lies inside the ranges, and the solver's last walk is the FK of its
        // answer: without obstacles or bend cones to check there is nothing left to measure.
        match dm.track.miss(problem, r_n) {
            Some(error) if problem.obstacles.is_empty() && !m.measure.bends => Ok(Outcome {
                error,
                iterations,
                status: self.status(problem, error, true, false),
                within_limits: true,
            }),
            _ => Ok(self.measure(problem, &dm.step.angles, &mut m.measure, iterations)),
        }
    }

    /// For a start whose end misses the goal by more than [`NEAR`] of the reach (a cold solve,
    /// not a trajectory step), the tracking solver's start into `dm.seed`: the links turned
    /// onto the arc seed of step I in closed form, inside the ranges
    /// ([`Robot::tracking_seed`]); whether it is to be used, that is whether it lands nearer
    /// the goal than the start does. From the straight chain the Newton iterations would first
    /// have to bend it (the chain cannot shorten at first order); from the arc they start in
    /// their quadratic range, and take about half as many steps.
    fn seed_from_afar(
        &self,
        problem: &Problem<'_>,
        dm: &mut DefaultMethod,
        m: &mut Measurement,
    ) -> Result<bool> {
        let n = self.len();
        if problem.max_iter == 0 {
            return Ok(false);
        }
        self.load_start(problem, &mut dm.backbone.p, m, false)?;
        let start_miss = (dm.backbone.p[n] - problem.goal).norm();
        if start_miss <= NEAR * self.total_length() {
            return Ok(false);
        }
        let r_n = self.links()[n - 1].length();
        let mut bending = Bending {
            buf: &mut dm.bending,
            target: problem
                .direction
                .map_or(problem.goal, |d| problem.goal - d * r_n),
            direction: problem.direction,
            tol: problem.tol,
            max_iter: problem.max_iter,
        };
        bending.arc_directions();
        let seed_end = self.tracking_seed(&dm.track, problem.start, &dm.bending.u, &mut dm.seed);
        // Where the ranges leave too little of the arc (a goal near the base, a chain folded
        // onto itself), the start is the nearer.
        Ok((seed_end - problem.goal).norm() < start_miss)
    }

    /// Step I (the backbone of least bending when `bending`, FABRIK where it fails or is not
    /// tried), step II, the measurement and, where an angle limit is broken, damped least
    /// squares from that answer.
    fn solve_backbone_default(
        &self,
        problem: &Problem<'_>,
        dm: &mut DefaultMethod,
        m: &mut Measurement,
        start_measured: bool,
        bending: bool,
    ) -> Result<Outcome> {
        let n = self.len();
        self.load_start(problem, &mut dm.backbone.p, m, start_measured)?;
        // Step I: the directions of the links.
        let r_n = self.links()[n - 1].length();
        let target = problem
            .direction
            .map_or(problem.goal, |d| problem.goal - d * r_n);
        let mut iterations = 0;
        let bent = bending && {
            let mut bending = Bending {
                buf: &mut dm.bending,
                target,
                direction: problem.direction,
                tol: problem.tol,
                max_iter: problem.max_iter,
            };
            let run = bending.solve(&dm.backbone.p);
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
            iterations += self.fabrik(&rest, &mut dm.backbone);
            for (u, t) in dm.bending.u.iter_mut().zip(&dm.backbone.projections) {
                let t = Vec3::from(*t);
                *u = t / t.norm();
            }
        }
        // Step II: every link onto its direction, the roll chosen.
        let locals = if start_measured {
            &m.measure.locals
        } else {
            &m.start.locals
        };
        dm.step.angles.resize(n, [0.0; 3]);
        dm.step
            .corrections
            .resize(n, crate::geometric::NO_CORRECTION);
        // (The plane is the last least-bending solve's: this one's when it bent the chain.)
        match dm.bending.plane.filter(|_| bent) {
            Some(normal) => self.place_planar(
                problem.start,
                locals,
                &dm.bending.u,
                normal,
                &mut dm.step.angles,
                &mut dm.place,
            ),
            None => self.place_links(
                problem.start,
                locals,
                &dm.bending.u,
                &mut dm.step.angles,
                &mut dm.place,
            ),
        }
        let outcome = self.measure(problem, &dm.step.angles, &mut m.measure, iterations);
        if outcome.status == Status::Converged
            || !m.measure.angle_limits
            || iterations >= problem.max_iter
        {
            return Ok(outcome);
        }
        // An angle limit the shape could not keep: damped least squares from this answer,
        // which clamps into the limits at every step; kept only if it converges.
        let from = Problem {
            start: &dm.step.angles,
            max_iter: problem.max_iter - iterations,
            ..problem.clone()
        };
        let fallback = self.solve_baseline(&from, Method::DampedLeastSquares)?;
        if fallback.status != Status::Converged {
            return Ok(outcome);
        }
        dm.step.angles.copy_from_slice(&fallback.angles);
        Ok(self.measure(
            problem,
            &dm.step.angles,
            &mut m.measure,
            iterations + fallback.iterations,
        ))
    }
}

//! Every branch of the step: the candidates of each link combined, base first, on an explicit
//! stack (one level per link, no recursion), up to a bound.

use super::block::AllOldRotations;
use super::pair::Candidates;
use super::{DEFAULT_MAX_BRANCHES, Step};
use crate::error::{Error, Result};
use crate::model::rotation::Mat3;
use crate::model::{Robot, Vec3};
use crate::simd::{self, Isa};

/// [`Robot::correct_all_bounded`] after validation, as work for [`simd::dispatch`]: in the
/// clone [`Robot::correct`] runs in, so that its result is one branch exactly, bit for bit.
pub(super) struct AllBranches<'a> {
    pub(super) robot: &'a Robot,
    pub(super) angles: &'a [[f64; 3]],
    pub(super) projections: &'a [[f64; 3]],
    pub(super) max_branches: usize,
}

impl simd::Kernel for AllBranches<'_> {
    type Output = Result<Vec<Step>>;
    fn run<S: Isa>(self, simd: S) -> Result<Vec<Step>> {
        let robot = self.robot;
        // The same activation matrices as `correct` computes.
        let mut olds = vec![Mat3::identity(); robot.len()];
        AllOldRotations {
            robot,
            angles: self.angles,
            out: &mut olds,
        }
        .run(simd);
        let mut partial = Step {
            corrections: Vec::new(),
            local: Vec::new(),
            angles: Vec::new(),
            within_limits: true,
        };
        let mut out = Vec::new();
        robot.branches(
            simd,
            self.angles,
            &olds,
            self.projections,
            &mut partial,
            &mut out,
            self.max_branches,
        )?;
        Ok(out)
    }
}

impl Robot {
    /// Every branch combination of the geometric step ([`correct_all_bounded`] with
    /// [`DEFAULT_MAX_BRANCHES`]).
    ///
    /// [`correct_all_bounded`]: Robot::correct_all_bounded
    pub fn correct_all(&self, angles: &[[f64; 3]], projections: &[[f64; 3]]) -> Result<Vec<Step>> {
        self.correct_all_bounded(angles, projections, DEFAULT_MAX_BRANCHES)
    }

    /// Every branch combination of the geometric step: per link every existing root of both
    /// sequences, in the order (S = 1 roots, S = 2 roots), depth first from the base. A link has
    /// at most four candidates, so there are at most `4^n` steps; more than `max_branches` is
    /// [`Error::TooManyBranches`] (nothing is returned half-way).
    pub fn correct_all_bounded(
        &self,
        angles: &[[f64; 3]],
        projections: &[[f64; 3]],
        max_branches: usize,
    ) -> Result<Vec<Step>> {
        self.check_rows("angles", angles)?;
        self.check_rows("projections", projections)?;
        simd::dispatch(AllBranches {
            robot: self,
            angles,
            projections,
            max_branches,
        })
    }

    /// Every branch of [`correct_all_bounded`](Robot::correct_all_bounded), depth first from
    /// the base in candidate order, on an explicit stack of one level per link (no recursion:
    /// a chain of any length runs on any thread's stack).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn branches<S: Isa>(
        &self,
        simd: S,
        angles: &[[f64; 3]],
        olds: &[Mat3],
        projections: &[[f64; 3]],
        partial: &mut Step,
        out: &mut Vec<Step>,
        max_branches: usize,
    ) -> Result<()> {
        /// One link of the walk: its candidates, the next to try, and what its children need.
        struct Level {
            cands: Candidates,
            next: usize,
            parent: Mat3,
            target: Vec3,
            bend: bool,
            /// `partial.within_limits` before this link's current candidate.
            saved: bool,
        }
        let n = self.len();
        let level = |i: usize, parent: Mat3, parent_dir: &Vec3| -> Result<Level> {
            let scale = self.target_scale(i, &projections[i])?;
            let target = Vec3::from(projections[i]);
            let mut cands = Candidates::EMPTY;
            self.link_candidates(simd, i, &parent, &olds[i], &target, scale, true, &mut cands);
            Ok(Level {
                bend: self.bend_ok(i, parent_dir, &target),
                cands,
                next: 0,
                parent,
                target,
                saved: true,
            })
        };
        let mut stack = Vec::with_capacity(n);
        stack.push(level(0, Mat3::identity(), &Vec3::z())?);
        while let Some(i) = stack.len().checked_sub(1) {
            let top = &mut stack[i];
            if top.next > 0 {
                // Back from this link's previous candidate: undo it.
                partial.corrections.pop();
                partial.local.pop();
                partial.angles.pop();
                partial.within_limits = top.saved;
            }
            let Some(c) = top.cands.iter().nth(top.next).copied() else {
                stack.pop();
                continue;
            };
            top.next += 1;
            let old = olds[i];
            let local = c.local(simd, self.links()[i].action(), &old);
            let t = self.angles_for(i, &local, &angles[i], true);
            let fits = t.is_some();
            let t = t.unwrap_or_else(|| {
                self.angles_for(i, &local, &angles[i], false)
                    .unwrap_or(angles[i])
            });
            top.saved = partial.within_limits;
            partial.within_limits &= fits && top.bend;
            partial.corrections.push(c.correction());
            partial.local.push(local);
            partial.angles.push(t);
            if i + 1 == n {
                if out.len() == max_branches {
                    return Err(Error::TooManyBranches {
                        limit: max_branches,
                    });
                }
                out.push(partial.clone());
                continue;
            }
            let frame = self.child_frame(simd, i, &top.parent, &local);
            let target = top.target;
            stack.push(level(i + 1, frame, &target)?);
        }
        Ok(())
    }
}

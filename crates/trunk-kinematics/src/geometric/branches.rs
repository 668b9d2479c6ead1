//! Every branch of the step: the candidates of each link combined, base first, on an explicit
//! stack (one level per link, no recursion), up to a bound.

use std::ops::ControlFlow;

use super::block::AllOldRotations;
use super::pair::Candidates;
use super::{Correction, DEFAULT_MAX_BRANCHES, Step};
use crate::error::{Error, Result};
use crate::model::rotation::Mat3;
use crate::model::{Robot, Vec3};
use crate::simd::{self, Isa};

/// [`correct_all_bounded`](crate::geometric::correct_all_bounded) after validation, as work for [`simd::dispatch`]: in the
/// clone [`Robot::correct`] runs in, so that its result is one branch exactly, bit for bit.
pub(super) struct AllBranches<'a, B> {
    pub(super) robot: &'a Robot,
    pub(super) angles: &'a [[f64; 3]],
    pub(super) projections: &'a [[f64; 3]],
    pub(super) max_branches: usize,
    /// Called every few thousand candidates: `Break` stops the enumeration.
    pub(super) between: B,
}

impl<B: FnMut() -> ControlFlow<()>> simd::Kernel for AllBranches<'_, B> {
    type Output = Result<Vec<Step>>;
    fn run<S: Isa>(mut self, simd: S) -> Result<Vec<Step>> {
        let robot = self.robot;
        let n = robot.len();
        // The same activation matrices as `correct` computes.
        let mut olds = vec![Mat3::identity(); n];
        AllOldRotations {
            robot,
            angles: self.angles,
            out: &mut olds,
        }
        .run(simd);
        let max_branches = self.max_branches;
        let per_branch = branch_bytes(n);
        let budget = memory_budget();
        let most = u32::try_from(n)
            .ok()
            .and_then(|n| 4usize.checked_pow(n))
            .unwrap_or(usize::MAX)
            .min(max_branches);
        let mut out = Vec::new();
        if most.saturating_mul(per_branch) > SMALL_RESULT {
            // Count first, holding nothing: more than `max_branches`, or more than memory can
            // hold, is refused before a single branch is stored.
            let mut count = 0usize;
            let finished = robot.branches(
                simd,
                self.angles,
                &olds,
                self.projections,
                &mut |_| {
                    count += 1;
                    if count > max_branches {
                        return Err(Error::TooManyBranches {
                            limit: max_branches,
                        });
                    }
                    if count.saturating_mul(per_branch) > budget {
                        return Err(too_big(count, n, per_branch, budget));
                    }
                    Ok(())
                },
                &mut self.between,
            )?;
            if !finished {
                return Ok(out);
            }
            out.try_reserve_exact(count)
                .map_err(|_| too_big(count, n, per_branch, budget))?;
        }
        robot.branches(
            simd,
            self.angles,
            &olds,
            self.projections,
            &mut |step| {
                if out.len() == max_branches {
                    return Err(Error::TooManyBranches {
                        limit: max_branches,
                    });
                }
                let count = out.len() + 1;
                if count.saturating_mul(per_branch) > budget {
                    return Err(too_big(count, n, per_branch, budget));
                }
                let copy = try_clone(step).ok_or_else(|| too_big(count, n, per_branch, budget))?;
                out.try_reserve(1)
                    .map_err(|_| too_big(count, n, per_branch, budget))?;
                out.push(copy);
                Ok(())
            },
            &mut self.between,
        )?;
        Ok(out)
    }
}

/// Results below this many bytes are stored in one pass, without counting first.
const SMALL_RESULT: usize = 64 << 20;

/// Candidates tried between two calls of the caller's `between`: often enough for a
/// cancellation to be prompt, rarely enough to cost nothing beside the candidates.
const CHECK_EVERY: usize = 4096;

/// The bytes one stored branch of `n` links takes.
fn branch_bytes(n: usize) -> usize {
    use std::mem::size_of;
    let link = size_of::<Correction>() + size_of::<Mat3>() + size_of::<[f64; 3]>();
    size_of::<Step>() + n.max(1) * link
}

fn too_big(count: usize, n: usize, per_branch: usize, budget: usize) -> Error {
    let gib = |bytes: usize| bytes as f64 / f64::from(1u32 << 30);
    let held = if budget == usize::MAX {
        "could not be allocated".to_string()
    } else {
        format!("more than the {:.3} GiB this process can hold", gib(budget))
    };
    Error::OutOfMemory {
        what: format!(
            "correct_all: {count} or more branches of {n} links need at least {:.3} GiB, {held}; \
             lower max_branches or use correct with a policy",
            gib(count.saturating_mul(per_branch))
        ),
    }
}

/// The bytes a result may take: the physical memory, and what is left of the address-space
/// limit of the process (`RLIMIT_AS`) when that is lower, on Linux; unbounded elsewhere (the allocations are
/// fallible there, so a failure is an error, never an abort).
fn memory_budget() -> usize {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: sysconf and getrlimit only read the process's settings; `limit` is a valid
        // out-pointer for getrlimit.
        let (pages, page, limit) = unsafe {
            let mut limit = libc::rlimit {
                rlim_cur: libc::RLIM_INFINITY,
                rlim_max: libc::RLIM_INFINITY,
            };
            let got = libc::getrlimit(libc::RLIMIT_AS, &mut limit);
            let cur = if got == 0 {
                limit.rlim_cur
            } else {
                libc::RLIM_INFINITY
            };
            (
                libc::sysconf(libc::_SC_PHYS_PAGES),
                libc::sysconf(libc::_SC_PAGESIZE),
                cur,
            )
        };
        let physical = usize::try_from(pages)
            .ok()
            .zip(usize::try_from(page).ok())
            .map_or(usize::MAX, |(p, s)| p.saturating_mul(s));
        let address = if limit == libc::RLIM_INFINITY {
            usize::MAX
        } else {
            // What is left of the limit: the address space already in use counts against it.
            let used = std::fs::read_to_string("/proc/self/statm")
                .ok()
                .and_then(|s| s.split_whitespace().next()?.parse::<usize>().ok())
                .zip(usize::try_from(page).ok())
                .map_or(0, |(pages, size)| pages.saturating_mul(size));
            usize::try_from(limit)
                .unwrap_or(usize::MAX)
                .saturating_sub(used)
        };
        physical.min(address)
    }
    #[cfg(not(target_os = "linux"))]
    {
        usize::MAX
    }
}

/// A copy of `step` with fallible allocations (None when memory runs out).
fn try_clone(step: &Step) -> Option<Step> {
    fn copy<T: Copy>(v: &[T]) -> Option<Vec<T>> {
        let mut out = Vec::new();
        out.try_reserve_exact(v.len()).ok()?;
        out.extend_from_slice(v);
        Some(out)
    }
    Some(Step {
        corrections: copy(&step.corrections)?,
        local: copy(&step.local)?,
        angles: copy(&step.angles)?,
        within_limits: step.within_limits,
    })
}

impl Robot {
    /// The body of [`geometric::correct_all`](crate::geometric::correct_all).
    pub(crate) fn correct_all(
        &self,
        angles: &[[f64; 3]],
        projections: &[[f64; 3]],
    ) -> Result<Vec<Step>> {
        self.correct_all_bounded(angles, projections, DEFAULT_MAX_BRANCHES)
    }

    /// The body of [`geometric::correct_all_bounded`](crate::geometric::correct_all_bounded).
    pub(crate) fn correct_all_bounded(
        &self,
        angles: &[[f64; 3]],
        projections: &[[f64; 3]],
        max_branches: usize,
    ) -> Result<Vec<Step>> {
        self.correct_all_with(angles, projections, max_branches, || {
            ControlFlow::Continue(())
        })
    }

    /// The body of [`geometric::correct_all_with`](crate::geometric::correct_all_with).
    pub(crate) fn correct_all_with(
        &self,
        angles: &[[f64; 3]],
        projections: &[[f64; 3]],
        max_branches: usize,
        between: impl FnMut() -> ControlFlow<()>,
    ) -> Result<Vec<Step>> {
        self.check_rows("angles", angles)?;
        self.check_rows("projections", projections)?;
        simd::dispatch(AllBranches {
            robot: self,
            angles,
            projections,
            max_branches,
            between,
        })
    }

    /// Every branch of [`correct_all_bounded`](crate::geometric::correct_all_bounded), depth first from
    /// the base in candidate order, on an explicit stack of one level per link (no recursion:
    /// a chain of any length runs on any thread's stack), each given to `leaf` (whose error
    /// stops the walk). `between` is called every [`CHECK_EVERY`] candidates; `Ok(false)`
    /// when it stopped the walk.
    pub(super) fn branches<S: Isa>(
        &self,
        simd: S,
        angles: &[[f64; 3]],
        olds: &[Mat3],
        projections: &[[f64; 3]],
        leaf: &mut dyn FnMut(&Step) -> Result<()>,
        between: &mut dyn FnMut() -> ControlFlow<()>,
    ) -> Result<bool> {
        let mut partial = Step {
            corrections: Vec::new(),
            local: Vec::new(),
            angles: Vec::new(),
            within_limits: true,
        };
        let partial = &mut partial;
        let mut tried = 0usize;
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
            tried += 1;
            if tried.is_multiple_of(CHECK_EVERY) && between().is_break() {
                return Ok(false);
            }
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
                leaf(partial)?;
                continue;
            }
            let frame = self.child_frame(simd, i, &top.parent, &local);
            let target = top.target;
            stack.push(level(i + 1, frame, &target)?);
        }
        Ok(true)
    }
}

/// Every branch combination of the geometric step ([`correct_all_bounded`] with
/// [`DEFAULT_MAX_BRANCHES`]).
///
/// [`correct_all_bounded`]: crate::geometric::correct_all_bounded
pub fn correct_all(
    robot: &Robot,
    angles: &[[f64; 3]],
    projections: &[[f64; 3]],
) -> Result<Vec<Step>> {
    robot.correct_all(angles, projections)
}

/// Every branch combination of the geometric step: per link every existing root of both
/// sequences, in the order (S = 1 roots, S = 2 roots), depth first from the base. A link has
/// at most four candidates, so there are at most `4^n` steps; more than `max_branches` is
/// [`Error::TooManyBranches`] (nothing is returned half-way).
///
/// Memory is bounded before it is used: when the result could be large (`min(4^n,
/// max_branches)` branches of about 130 bytes a link above 64 MiB), the branches are
/// counted first, holding none of them, so that more than `max_branches` is refused without
/// storing anything, and so is a result larger than the memory the process can hold (the
/// physical memory, or `RLIMIT_AS` when lower, on Linux): [`Error::OutOfMemory`]. Every
/// allocation of the result is fallible: a failure is [`Error::OutOfMemory`], never an
/// abort.
pub fn correct_all_bounded(
    robot: &Robot,
    angles: &[[f64; 3]],
    projections: &[[f64; 3]],
    max_branches: usize,
) -> Result<Vec<Step>> {
    robot.correct_all_bounded(angles, projections, max_branches)
}

/// [`correct_all_bounded`](crate::geometric::correct_all_bounded), calling `between` every few
/// thousand candidates: to honour a cancellation, return
/// [`ControlFlow::Break`], and the enumeration stops at once with `Ok` of the branches
/// stored so far (none while it is still counting).
pub fn correct_all_with(
    robot: &Robot,
    angles: &[[f64; 3]],
    projections: &[[f64; 3]],
    max_branches: usize,
    between: impl FnMut() -> ControlFlow<()>,
) -> Result<Vec<Step>> {
    robot.correct_all_with(angles, projections, max_branches, between)
}

//! The chain of links, base first, in blocks (see `block.rs`): per link the candidates and the
//! policy's choice, then the block's deferred `atan2` pass that turns the choices into angles.

use super::block::{BLOCK, ChainOut, ChainScratch, Pick, block_sines, previous_lanes};
use super::pair::Candidates;
use super::{Policy, Step};
use crate::error::Result;
use crate::model::rotation::Mat3;
use crate::model::{Robot, Vec3};
use crate::simd::{self, Isa, all_finite};

/// [`Policy`] as the const parameter of [`Robot::chain`].
pub(super) const SMALLEST: u8 = 0;
pub(super) const NEAREST: u8 = 1;
pub(super) const LIMITS: u8 = 2;

#[inline(always)]
pub(super) const fn policy_of(p: u8) -> Policy {
    match p {
        SMALLEST => Policy::Smallest,
        NEAREST => Policy::Nearest,
        _ => Policy::Limits,
    }
}

/// [`Robot::chain`] as work for [`simd::dispatch`].
pub(super) struct Chain<'a> {
    pub(super) robot: &'a Robot,
    pub(super) angles: &'a [[f64; 3]],
    pub(super) projections: &'a [[f64; 3]],
    pub(super) policy: Policy,
    /// Whether [`Robot::chain_nearest`] may decide by its bound (always, but in a test that
    /// checks it changes nothing).
    pub(super) bound: bool,
    pub(super) step: &'a mut Step,
    pub(super) scratch: &'a mut ChainScratch,
    /// The sines and cosines of `angles` (x-y-z order), if the caller has them.
    pub(super) sines: Option<(&'a [f64], &'a [f64])>,
}

impl simd::Kernel for Chain<'_> {
    type Output = Result<()>;
    #[inline(always)]
    fn run<S: Isa>(self, simd: S) -> Result<()> {
        let Chain {
            robot,
            angles,
            projections,
            policy,
            bound,
            step,
            scratch,
            sines,
        } = self;
        let (a, p) = (angles, projections);
        // One compiled chain per policy: each carries only its own choosing (fewer values
        // live across a link, so fewer spills).
        match policy {
            Policy::Smallest => robot.chain::<S, SMALLEST>(simd, a, p, bound, step, scratch, sines),
            Policy::Nearest => robot.chain::<S, NEAREST>(simd, a, p, bound, step, scratch, sines),
            Policy::Limits => robot.chain::<S, LIMITS>(simd, a, p, bound, step, scratch, sines),
        }
    }
}

impl Robot {
    /// [`Robot::check_rows`] of both inputs: the error for a non-finite value (out of line:
    /// the chain's own check only says whether there is one).
    #[cold]
    #[inline(never)]
    fn check_inputs(&self, angles: &[[f64; 3]], projections: &[[f64; 3]]) -> Result<()> {
        self.check_rows("angles", angles)?;
        self.check_rows("projections", projections)
    }

    /// [`correct_into`](crate::geometric::correct_into) after validation, in one clone of [`simd::dispatch`]
    /// (`#[inline(always)]` throughout, so that it is compiled for that clone). Its 3x3
    /// products are fused in the AVX2 + FMA clone ([`mat3`](crate::simd::mat3)); [`correct_all`](crate::geometric::correct_all) runs in
    /// the same clone with the same functions, so its rotations are those of the chain bit for
    /// bit (the sines and cosines are shared too, through [`OldRotations`](super::block::OldRotations)).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the token is one of them
    pub(super) fn chain<S: Isa, const POLICY: u8>(
        &self,
        simd: S,
        angles: &[[f64; 3]],
        projections: &[[f64; 3]],
        bound: bool,
        step: &mut Step,
        scratch: &mut ChainScratch,
        sines: Option<(&[f64], &[f64])>,
    ) -> Result<()> {
        let policy = policy_of(POLICY);
        if !(all_finite(simd, angles.as_flattened()) & all_finite(simd, projections.as_flattened()))
        {
            self.check_inputs(angles, projections)?;
        }
        let n = self.len();
        step.reset(n);
        // (Slices of the exact length: no bounds checks in the loop.)
        let (angles, projections) = (&angles[..n], &projections[..n]);
        let Step {
            corrections,
            local: locals,
            angles: new_angles,
            within_limits,
        } = step;
        let (corrections, locals, new_angles) = (
            &mut corrections[..n],
            &mut locals[..n],
            &mut new_angles[..n],
        );
        if bound && policy == Policy::Nearest && self.order().is_xyz() {
            let out = ChainOut {
                corrections,
                locals,
                angles: new_angles,
                within_limits,
            };
            return self.chain_nearest(simd, angles, projections, out, scratch, sines);
        }
        let mut parent = Mat3::identity();
        // The current local rotations and the sines and cosines of their angles, a block of
        // links at a time, and the angles of a block computed together after it.
        let ChainScratch {
            old,
            deferred,
            cands,
            ..
        } = scratch;
        let mut scales = [1.0; BLOCK];
        let mut previous = [[0.0; BLOCK]; 3];
        for i in 0..n {
            let slot = i % BLOCK;
            if slot == 0 {
                let m = BLOCK.min(n - i);
                old.fill(simd, self, &angles[i..i + m], block_sines(sines, i));
                self.target_scales(i, &projections[i..i + m], &mut scales)?;
                previous = previous_lanes(&angles[i..i + m]);
            }
            let r = &old.rotations[slot];
            let target = Vec3::from(projections[i]);
            let limits = policy == Policy::Limits;
            self.link_candidates(simd, i, &parent, r, &target, scales[slot], limits, cands);
            let simple = policy == Policy::Smallest
                || (policy == Policy::Nearest && cands.preferred().len() == 1);
            let (k, local, t, fits, args) = if simple {
                let (k, local, args) = self.pick(simd, i, cands, cands.smallest(), r, &angles[i]);
                (k, local, None, true, Some(args))
            } else {
                let (k, local, t, fits) = self.choose(simd, i, cands, r, &angles[i], policy);
                (k, local, t, fits, None)
            };
            *within_limits &= fits && self.bend_ok_at(i, projections);
            let c = &cands.items[k];
            deferred.correction(slot, c);
            corrections[i].sequence = c.sequence;
            match t {
                Some(t) => {
                    deferred.known(slot);
                    new_angles[i] = t;
                }
                None => {
                    let args = args.unwrap_or_else(|| {
                        let m = self.activation_matrix(i, &local);
                        self.order().near_arguments(&m, &angles[i])
                    });
                    deferred.decomposition(slot, args);
                }
            }
            locals[i] = local;
            parent = self.child_frame(simd, i, &parent, &local);
            if slot == BLOCK - 1 || i == n - 1 {
                let (first, count) = (i - slot, slot + 1);
                deferred.finish(simd, self, first, count, &previous, corrections, new_angles);
            }
        }
        Ok(())
    }

    /// Candidate `k` of link `i` (activation matrix `old`): its new local rotation and the
    /// arguments of its decomposition near `previous`.
    #[inline(always)]
    pub(super) fn pick<S: Isa>(
        &self,
        simd: S,
        i: usize,
        cands: &Candidates,
        k: usize,
        old: &Mat3,
        previous: &[f64; 3],
    ) -> Pick {
        let activation = cands.items[k].activation(simd, old);
        let args = self.order().near_arguments(&activation, previous);
        (k, self.links()[i].action().orient(&activation), args)
    }

    /// Pick one candidate by policy; returns its index, the new local rotation, its angles
    /// when choosing needed them (else `None`: [`Robot::correct`] decomposes the rotation
    /// later, with [`ActivationOrder::decompose_near`]'s result bit for bit), and whether they
    /// fit the limits.
    ///
    /// [`ActivationOrder::decompose_near`]: crate::ActivationOrder::decompose_near
    pub(super) fn choose<S: Isa>(
        &self,
        simd: S,
        i: usize,
        cands: &Candidates,
        old: &Mat3,
        previous: &[f64; 3],
        policy: Policy,
    ) -> (usize, Mat3, Option<[f64; 3]>, bool) {
        let preferred = cands.preferred();
        let action = self.links()[i].action();
        match policy {
            Policy::Smallest => {
                let k = cands.smallest();
                (k, cands.items[k].local(simd, action, old), None, true)
            }
            Policy::Nearest if preferred.len() == 1 => {
                let k = preferred.start;
                (k, cands.items[k].local(simd, action, old), None, true)
            }
            Policy::Nearest => {
                let (k, local, t) = self.nearest(simd, i, cands, preferred, old, previous, None);
                (k, local, Some(t), true)
            }
            Policy::Limits => {
                if self.links()[i].angle_limits().is_none() {
                    return self.choose(simd, i, cands, old, previous, Policy::Smallest);
                }
                // Every candidate that fits, S = 1 first, then the smallest rotation.
                let trace = |k: &usize| cands.items[*k].trace();
                let fitting = (0..cands.count).filter_map(|k| {
                    let local = cands.items[k].local(simd, action, old);
                    self.angles_for(i, &local, previous, true)
                        .map(|t| (k, local, t))
                });
                let best = fitting.min_by(|x, y| {
                    let key = |k: &usize| (cands.items[*k].sequence.index(), -trace(k));
                    let (kx, ky) = (key(&x.0), key(&y.0));
                    kx.0.cmp(&ky.0).then(kx.1.total_cmp(&ky.1))
                });
                match best {
                    Some((k, local, t)) => (k, local, Some(t), true),
                    None => {
                        let (k, local, t, _) =
                            self.choose(simd, i, cands, old, previous, Policy::Smallest);
                        (k, local, t, false)
                    }
                }
            }
        }
    }
}

//! A block of links in lanes, the unit of [`Robot::correct`]'s vectorised passes: the old
//! rotations' sines and cosines in one pass, the deferred `atan2` pass that turns a block's
//! choices into angles, what a chain keeps of a block between passes, and a link's frames.

use super::Correction;
use super::pair::{Candidate, Candidates};
use crate::model::Robot;
use crate::model::rotation::{ActivationOrder, EulerArguments, Mat3, rpy_from};
use crate::simd::mat3::mul3;
use crate::simd::{self, Isa};

/// Links per block of [`Robot::correct`]'s vectorised passes (the FK walk's, whose sines a
/// trajectory step takes over, in whole blocks).
pub(super) const BLOCK: usize = crate::fk::BLOCK;
// A block's `atan2` slots fill whole registers of four.
const _: () = assert!((5 * BLOCK).is_multiple_of(4));

/// The angle work of a block of links, done together once the block's rotations are chosen
/// (one vectorised pass of `atan2`): every correction's two angles, and the decompositions
/// that the policy did not need while choosing. Per link five `atan2` slots: the
/// decomposition's three, then `fx` and `fy`.
#[derive(Debug, Clone)]
pub(super) struct Deferred {
    pub(super) y: [f64; 5 * BLOCK],
    pub(super) x: [f64; 5 * BLOCK],
    /// Whether each link's angles are still to be decomposed, and its gimbal-lock angle.
    pub(super) pending: [Option<Option<f64>>; BLOCK],
}

impl Deferred {
    pub(super) fn new() -> Deferred {
        Deferred {
            y: [0.0; 5 * BLOCK],
            x: [1.0; 5 * BLOCK],
            pending: [None; BLOCK],
        }
    }

    #[inline]
    pub(super) fn correction(&mut self, slot: usize, c: &Candidate) {
        (self.y[5 * slot + 3], self.x[5 * slot + 3]) = (c.fx.s, c.fx.c);
        (self.y[5 * slot + 4], self.x[5 * slot + 4]) = (c.fy.s, c.fy.c);
    }

    #[inline]
    pub(super) fn known(&mut self, slot: usize) {
        self.pending[slot] = None;
        self.y[5 * slot..5 * slot + 3].fill(0.0);
        self.x[5 * slot..5 * slot + 3].fill(1.0);
    }

    #[inline]
    pub(super) fn decomposition(&mut self, slot: usize, args: EulerArguments) {
        self.y[5 * slot..5 * slot + 3].copy_from_slice(&args.y);
        self.x[5 * slot..5 * slot + 3].copy_from_slice(&args.x);
        self.pending[slot] = Some(args.locked());
    }

    /// Fill in the angles of links `first .. first + count` of a step's `corrections` and
    /// `angles` (their slots 0 .. count); `previous` are the block's activation angles before
    /// the step, as lanes ([`previous_lanes`]).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the token is one of them
    pub(super) fn finish<S: Isa>(
        &self,
        simd: S,
        robot: &Robot,
        first: usize,
        count: usize,
        previous: &[[f64; BLOCK]; 3],
        corrections: &mut [Correction],
        angles: &mut [[f64; 3]],
    ) {
        let mut atan = [0.0; 5 * BLOCK];
        // Whole registers: the slots past the block's hold arguments of earlier blocks or
        // calls (or `Deferred::new`'s), computed and dropped.
        let lanes = (5 * count).next_multiple_of(4);
        crate::simd::atan2_into(simd, &self.y[..lanes], &self.x[..lanes], &mut atan[..lanes]);
        // The x-y-z decompositions all at once (lanes of padding or of known angles are
        // computed and dropped).
        let lanes = if robot.order().is_xyz() {
            let mut d = [[0.0; BLOCK]; 3];
            for slot in 0..count {
                let a = &atan[5 * slot..5 * slot + 3];
                let locked = self.pending[slot].flatten();
                (d[0][slot], d[1][slot], d[2][slot]) = (locked.unwrap_or(a[0]), a[1], a[2]);
            }
            ActivationOrder::near_from_xyz(&d, previous)
        } else {
            None
        };
        for slot in 0..count {
            let i = first + slot;
            let a = &atan[5 * slot..5 * slot + 5];
            corrections[i].fx = a[3];
            corrections[i].fy = a[4];
            corrections[i].roll = 0.0;
            if let Some(locked) = self.pending[slot] {
                angles[i] = match &lanes {
                    Some(t) => [t[0][slot], t[1][slot], t[2][slot]],
                    None => {
                        let p = [previous[0][slot], previous[1][slot], previous[2][slot]];
                        robot.order().near_from(locked, [a[0], a[1], a[2]], &p)
                    }
                };
            }
        }
    }
}

/// The current activation matrices `A_i` of a block of links (the local rotation `R_i^{i-1}`
/// or its transpose), and (x-y-z order) the sines and cosines of their angles, from one
/// vectorised pass.
#[derive(Debug, Clone)]
pub(super) struct OldRotations {
    pub(super) rotations: [Mat3; BLOCK],
    pub(super) s: [f64; 3 * BLOCK],
    pub(super) c: [f64; 3 * BLOCK],
}

impl OldRotations {
    pub(super) fn new() -> OldRotations {
        OldRotations {
            rotations: [Mat3::zeros(); BLOCK],
            s: [0.0; 3 * BLOCK],
            c: [0.0; 3 * BLOCK],
        }
    }

    /// The activation matrices of the links of `angles` (at most `BLOCK`); `given`, if any,
    /// are the sines and cosines of `angles` as `simd::sin_cos_into` computes them (x-y-z
    /// order only), for a whole block (`3 BLOCK` values each, the last past the links ignored).
    #[inline(always)]
    pub(super) fn fill<S: Isa>(
        &mut self,
        simd: S,
        robot: &Robot,
        angles: &[[f64; 3]],
        given: Option<(&[f64], &[f64])>,
    ) {
        let m = angles.len();
        if !robot.order().is_xyz() {
            for (k, t) in angles.iter().enumerate() {
                self.rotations[k] = robot.order().matrix(t);
            }
            return;
        }
        match given {
            Some((s, c)) => {
                self.s.copy_from_slice(s);
                self.c.copy_from_slice(c);
            }
            None => {
                crate::simd::sin_cos_into(simd, angles.as_flattened(), &mut self.s, &mut self.c)
            }
        }
        for k in 0..m {
            let (s, c) = self.sin_cos(k);
            self.rotations[k] = rpy_from(s, c);
        }
    }

    /// Sines and cosines of the angles of the block's link `k`.
    #[inline(always)]
    pub(super) fn sin_cos(&self, k: usize) -> ([f64; 3], [f64; 3]) {
        let (s, c) = (&self.s[3 * k..3 * k + 3], &self.c[3 * k..3 * k + 3]);
        ([s[0], s[1], s[2]], [c[0], c[1], c[2]])
    }
}

/// [`OldRotations::fill`] for all links, as work for [`simd::dispatch`] (what
/// [`correct_all`](crate::geometric::correct_all) starts from: the activation matrices [`Robot::correct`] computes,
/// bit for bit).
pub(super) struct AllOldRotations<'a> {
    pub(super) robot: &'a Robot,
    pub(super) angles: &'a [[f64; 3]],
    pub(super) out: &'a mut [Mat3],
}

impl simd::Kernel for AllOldRotations<'_> {
    type Output = ();
    #[inline(always)]
    fn run<S: Isa>(self, simd: S) {
        let mut old = OldRotations::new();
        for (angles, out) in self.angles.chunks(BLOCK).zip(self.out.chunks_mut(BLOCK)) {
            old.fill(simd, self.robot, angles, None);
            out.copy_from_slice(&old.rotations[..out.len()]);
        }
    }
}

/// The scratch arrays of [`Robot::chain`]: a block's current rotations, its deferred angle
/// work and one link's candidates. A solver that runs many geometric steps keeps one in its
/// workspace, so that a step does not initialise them again (two `memset`s and a `memcpy` of
/// about 2 KB). Results never depend on what it held before: the chain writes every value it
/// reads in the same call.
#[derive(Debug, Clone)]
pub(crate) struct ChainScratch {
    pub(super) old: OldRotations,
    pub(super) deferred: Deferred,
    pub(super) cands: Candidates,
    pub(super) block: BlockChoices,
}

impl ChainScratch {
    pub(crate) fn new() -> ChainScratch {
        ChainScratch {
            old: OldRotations::new(),
            deferred: Deferred::new(),
            cands: Candidates::EMPTY,
            block: BlockChoices::new(),
        }
    }
}

/// What [`Robot::chain_nearest`] keeps of a block's links between its passes, and the frame
/// its chain of links carries.
#[derive(Debug, Clone)]
pub(super) struct BlockChoices {
    /// Per link, the new activation matrix of the candidate taken: entry `(r, c)` of link
    /// `slot` at `[3 r + c][slot]`, lanes for [`rpy_arguments_lanes`](crate::model::rotation::rpy_arguments_lanes).
    pub(super) activation: [[f64; BLOCK]; 9],
    /// Per link, the largest trace of the other preferred candidates ([`Candidates::rival`]).
    pub(super) rival: [f64; BLOCK],
    /// The parent frame of the next link of the chain (kept in memory and updated in place,
    /// which is cheaper than carrying its nine values in registers through the link).
    pub(super) parent: Mat3,
    /// Per link, its parent frame.
    pub(super) parents: [Mat3; BLOCK],
}

impl BlockChoices {
    pub(super) fn new() -> BlockChoices {
        BlockChoices {
            activation: [[0.0; BLOCK]; 9],
            rival: [0.0; BLOCK],
            parent: Mat3::identity(),
            parents: [Mat3::identity(); BLOCK],
        }
    }

    /// The entries of `a` that a decomposition reads (all but the first column's first two).
    #[inline(always)]
    pub(super) fn set_activation(&mut self, slot: usize, a: &Mat3) {
        for e in [1, 2, 4, 5, 6, 7, 8] {
            self.activation[e][slot] = a[(e / 3, e % 3)];
        }
    }
}

/// A candidate, its new local rotation and the arguments of its decomposition.
pub(super) type Pick = (usize, Mat3, EulerArguments);

/// The outputs of a chain: a [`Step`](super::Step)'s vectors, sliced to the link count.
pub(super) struct ChainOut<'a> {
    pub(super) corrections: &'a mut [Correction],
    pub(super) locals: &'a mut [Mat3],
    pub(super) angles: &'a mut [[f64; 3]],
    pub(super) within_limits: &'a mut bool,
}

/// The part of the caller's sines and cosines (if any) for the block of links from `first`.
#[inline(always)]
pub(super) fn block_sines<'a>(
    sines: Option<(&'a [f64], &'a [f64])>,
    first: usize,
) -> Option<(&'a [f64], &'a [f64])> {
    sines.map(|(s, c)| {
        let block = 3 * first..3 * (first + BLOCK);
        (&s[block.clone()], &c[block])
    })
}

/// The activation angles of a block of links (at most [`BLOCK`]) as lanes: `[k][slot]` is
/// angle `k` of link `slot` (the padding lanes zero).
#[inline(always)]
pub(super) fn previous_lanes(angles: &[[f64; 3]]) -> [[f64; BLOCK]; 3] {
    let mut lanes = [[0.0; BLOCK]; 3];
    for (slot, t) in angles.iter().enumerate() {
        for k in 0..3 {
            lanes[k][slot] = t[k];
        }
    }
    lanes
}

impl Robot {
    /// The matrix whose activation angles link `i` has for local rotation `local` (the
    /// transpose for an inverse action).
    #[inline]
    pub(super) fn activation_matrix(&self, i: usize, local: &Mat3) -> Mat3 {
        self.links()[i].action().orient(local)
    }

    #[inline(always)]
    pub(super) fn child_frame<S: Isa>(
        &self,
        simd: S,
        i: usize,
        parent: &Mat3,
        local: &Mat3,
    ) -> Mat3 {
        let turned = mul3(simd, parent, local);
        match self.links()[i].end_face() {
            Some(e) => mul3(simd, &turned, e),
            None => turned,
        }
    }
}

//! [`Policy::Nearest`](super::Policy::Nearest): the candidate whose angles lie nearest to the
//! current ones, decided by a bound on the block's lanes where it can be and by comparing
//! decompositions where it cannot.

use super::ChainScratch;
use super::block::{BLOCK, ChainOut, Pick, block_sines, previous_lanes};
use super::candidates::sq_dist;
use super::pair::Candidates;
use crate::error::Result;
use crate::model::rotation::{EulerArguments, Mat3, rpy_arguments_lanes};
use crate::model::{Robot, Vec3};
use crate::simd::Isa;

/// [`Robot::chain_nearest`]'s bound, for a block of links lane by lane: for the new rotation
/// of each, the value below which `(trace - 1) / 2` (the cosine of the rotation angle) of
/// every other candidate must lie for it to be farther from the previous angles; minus
/// infinity where the bound proves nothing (huge previous angles, or no finite bound). `y`,
/// `x` are the arguments of the decompositions ([`rpy_arguments_lanes`]), `s`, `c` the sines
/// and cosines of the previous angles `previous` (three per link, as [`OldRotations`](super::block::OldRotations) holds
/// them).
///
/// The bound: a new angle `atan2(y, x)` differs from the previous `p` by `D` (taken in
/// `[-pi, pi]`, as the nearest-turn unwrapping does) with `tan D = S / C`, `S = y cos p -
/// x sin p`, `C = x cos p + y sin p`; for `C > 0`, `|D| <= |S| / C`. The smaller sum of
/// both Euler solutions, plus a margin for rounding, bounds the squared distance `d^2`. A
/// joint rotation by `phi` needs angle changes of L1 norm of at least `phi` (each elementary
/// rotation turns by at most its own change), so of L2 norm of at least `phi / sqrt 3`: a
/// candidate with `cos phi < 1 - 1.5 d^2 <= cos(sqrt 3 d)` is farther (with the margin 1e-9
/// of [`Robot::nearest`]'s own test).
#[inline(always)]
pub(super) fn nearest_limits(
    y: &[[f64; BLOCK]; 3],
    x: &[[f64; BLOCK]; 3],
    s: &[f64; 3 * BLOCK],
    c: &[f64; 3 * BLOCK],
    previous: &[[f64; BLOCK]; 3],
) -> [f64; BLOCK] {
    // (Loops over lanes, not closures over arrays: those were compiled out of line.)
    let mut out = [0.0; BLOCK];
    for l in 0..BLOCK {
        let (sp, cp, p) = (&s[3 * l..3 * l + 3], &c[3 * l..3 * l + 3], previous);
        let (mut sn, mut cn) = ([0.0; 4], [0.0; 4]);
        for k in 0..3 {
            sn[k] = y[k][l] * cp[k] - x[k][l] * sp[k];
            cn[k] = x[k][l] * cp[k] + y[k][l] * sp[k];
        }
        // The other solution (tx + pi, pi - ty, tz + pi) has the first and last angles' `S`
        // and `C` negated, so the same quotients `|S| / |C|`, valid for `C < 0`: four
        // quotients, not six.
        sn[3] = y[1][l] * cp[1] + x[1][l] * sp[1];
        cn[3] = y[1][l] * sp[1] - x[1][l] * cp[1];
        let q = [p[0][l], p[1][l], p[2][l], p[1][l]];
        let mut t = [0.0; 4];
        for k in 0..4 {
            let b = sn[k].abs() / cn[k].abs() + (1e-14 + 1e-15 * q[k].abs());
            t[k] = b * b;
        }
        let term = |valid: bool, t: f64| if valid { t } else { f64::INFINITY };
        let principal = term(cn[0] > 0.0, t[0]) + term(cn[1] > 0.0, t[1]) + term(cn[2] > 0.0, t[2]);
        let alternate = term(cn[0] < 0.0, t[0]) + term(cn[3] > 0.0, t[3]) + term(cn[2] < 0.0, t[2]);
        let bound = principal.min(alternate) * (1.0 + 1e-12);
        let moderate = (q[0].abs() <= 9e5) & (q[1].abs() <= 9e5) & (q[2].abs() <= 9e5);
        out[l] = if moderate && bound.is_finite() {
            1.0 - 1.5 * bound - 1e-9
        } else {
            f64::NEG_INFINITY
        };
    }
    out
}

impl Robot {
    /// [`Robot::chain`] under [`Policy::Nearest`](super::Policy::Nearest) (x-y-z order), a block of links in three
    /// passes.
    ///
    /// 1. Per link, base first: the candidates, and the one with the smallest rotation taken
    ///    (the first that [`Robot::nearest`] tries), its new local rotation and the child
    ///    frame. Only this pass is a chain of dependent links.
    /// 2. For the whole block at once, lane by lane: the arguments of each new rotation's
    ///    decomposition and a bound on the distance of its angles from the previous ones
    ///    ([`nearest_limits`]).
    /// 3. Per link: where the bound rules out every other preferred candidate, the one taken
    ///    is the nearest ([`Robot::nearest`] would return it, and its angles are
    ///    [`ActivationOrder::decompose_near`]'s, computed with the block's `atan2` pass);
    ///    elsewhere [`Robot::nearest`] decides (the link's candidates computed again, the same
    ///    bits), and if it takes another candidate, pass 1 runs again from the next link.
    ///
    /// The bound rarely fails on a smooth path, so the links' chain carries neither the
    /// decomposition nor the bound (a link had waited on both), and they vectorise.
    ///
    /// [`ActivationOrder::decompose_near`]: crate::ActivationOrder::decompose_near
    #[inline(always)]
    pub(super) fn chain_nearest<S: Isa>(
        &self,
        simd: S,
        angles: &[[f64; 3]],
        projections: &[[f64; 3]],
        out: ChainOut<'_>,
        scratch: &mut ChainScratch,
        sines: Option<(&[f64], &[f64])>,
    ) -> Result<()> {
        let n = self.len();
        let ChainOut {
            corrections,
            locals,
            angles: new_angles,
            within_limits,
        } = out;
        let ChainScratch {
            old,
            deferred,
            cands,
            block,
        } = scratch;
        block.parent = Mat3::identity();
        let mut scales = [1.0; BLOCK];
        for first in (0..n).step_by(BLOCK) {
            let m = BLOCK.min(n - first);
            old.fill(
                simd,
                self,
                &angles[first..first + m],
                block_sines(sines, first),
            );
            self.target_scales(first, &projections[first..first + m], &mut scales)?;
            let previous = previous_lanes(&angles[first..first + m]);
            let mut from = 0;
            while from < m {
                // Pass 1.
                for (slot, &scale) in scales.iter().enumerate().take(m).skip(from) {
                    let i = first + slot;
                    let r = &old.rotations[slot];
                    let target = Vec3::from(projections[i]);
                    block.parents[slot] = block.parent;
                    self.link_candidates(simd, i, &block.parent, r, &target, scale, false, cands);
                    let k = cands.nearest_first();
                    block.rival[slot] = cands.rival(k);
                    let c = &cands.items[k];
                    deferred.correction(slot, c);
                    corrections[i].sequence = c.sequence;
                    let a = c.activation(simd, r);
                    block.set_activation(slot, &a);
                    locals[i] = self.links()[i].action().orient(&a);
                    block.parent = self.child_frame(simd, i, &block.parent, &locals[i]);
                }
                // Pass 2.
                let (y, x, fast) = rpy_arguments_lanes(&block.activation);
                let limits = nearest_limits(&y, &x, &old.s, &old.c, &previous);
                // Pass 3.
                let mut again = None;
                for slot in from..m {
                    let i = first + slot;
                    *within_limits &= self.bend_ok_at(i, projections);
                    let rival = block.rival[slot];
                    let args = if fast[slot] {
                        EulerArguments::lane(&y, &x, slot)
                    } else {
                        let a = self.activation_matrix(i, &locals[i]);
                        self.order().near_arguments(&a, &angles[i])
                    };
                    // (No rival: one preferred candidate.)
                    let decided = rival == f64::NEG_INFINITY
                        || (fast[slot] && 0.5 * (rival - 1.0) < limits[slot]);
                    if decided {
                        deferred.decomposition(slot, args);
                        continue;
                    }
                    // The link's candidates again.
                    let link_parent = block.parents[slot];
                    let r = &old.rotations[slot];
                    let target = Vec3::from(projections[i]);
                    self.link_candidates(
                        simd,
                        i,
                        &link_parent,
                        r,
                        &target,
                        scales[slot],
                        false,
                        cands,
                    );
                    let k = cands.nearest_first();
                    let taken = Some((k, locals[i], args));
                    let preferred = cands.preferred();
                    let (nearest, local, t) =
                        self.nearest(simd, i, cands, preferred, r, &angles[i], taken);
                    deferred.known(slot);
                    new_angles[i] = t;
                    if nearest != k {
                        let c = &cands.items[nearest];
                        deferred.correction(slot, c);
                        corrections[i].sequence = c.sequence;
                        locals[i] = local;
                        block.parent = self.child_frame(simd, i, &link_parent, &local);
                        again = Some(slot + 1);
                        break;
                    }
                }
                match again {
                    Some(slot) => from = slot,
                    None => break,
                }
            }
            deferred.finish(simd, self, first, m, &previous, corrections, new_angles);
        }
        Ok(())
    }

    /// [`Policy::Nearest`](super::Policy::Nearest) among the candidates `preferred` (at least two); `first`, if given,
    /// is a candidate's new local rotation and decomposition arguments already computed.
    ///
    /// Smallest rotation first: it is usually the nearest, and then the others can often be
    /// ruled out without decomposing them. A joint rotation by `phi` needs angle changes of L1
    /// norm of at least phi (each elementary rotation turns by at most its own change), so of
    /// L2 norm of at least phi / sqrt 3: a candidate with cos phi < 1 - 1.5 d^2 <=
    /// cos(sqrt 3 d) is farther than distance d. Ties keep the candidate order, as a plain minimum over all would.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the token is one of them
    pub(super) fn nearest<S: Isa>(
        &self,
        simd: S,
        i: usize,
        cands: &Candidates,
        preferred: std::ops::Range<usize>,
        old: &Mat3,
        previous: &[f64; 3],
        first: Option<Pick>,
    ) -> (usize, Mat3, [f64; 3]) {
        let action = self.links()[i].action();
        let trace = |k: &usize| cands.items[*k].trace();
        let mut order = [0usize; 4];
        let m = preferred.len();
        for (slot, k) in order.iter_mut().zip(preferred) {
            *slot = k;
        }
        order[..m].sort_by(|x, y| trace(y).total_cmp(&trace(x)).then(x.cmp(y)));
        let mut best: Option<(usize, Mat3, [f64; 3], f64)> = None;
        for &k in &order[..m] {
            if let Some((_, _, _, d2)) = best {
                let cos_phi = 0.5 * (trace(&k) - 1.0);
                if cos_phi < 1.0 - 1.5 * d2 - 1e-9 {
                    continue;
                }
            }
            let (local, t) = match &first {
                // What `chain_nearest` computed for this candidate: the same numbers.
                Some((j, local, args)) if *j == k => (*local, self.order().near_of(args, previous)),
                _ => {
                    let local = cands.items[k].local(simd, action, old);
                    let t = self
                        .angles_for(i, &local, previous, false)
                        .unwrap_or(*previous);
                    (local, t)
                }
            };
            let d2 = sq_dist(&t, previous);
            let better = match best {
                None => true,
                Some((bk, _, _, bd)) => d2 < bd || (d2 == bd && k < bk),
            };
            if better {
                best = Some((k, local, t, d2));
            }
        }
        let (k, local, t, _) = best.expect("at least one candidate");
        (k, local, t)
    }
}

//! The candidates of one link (every root of both sequences, with its new local rotation),
//! the preferred ones, and the checks a candidate must pass (length, bend cone, angle limits).

use super::chain::BLOCK;
use super::pair::{Turn, solve_pair};
use super::{Correction, LENGTH_TOLERANCE, Sequence};
use crate::error::{Error, Result};
use crate::model::rotation::{Mat3, unwrap_near};
use crate::model::{Action, Robot, Vec3};
use crate::simd::Isa;
use crate::simd::mat3::{self, times, tr_times};

/// One candidate correction of one link.
#[derive(Debug, Clone, Copy)]
pub(super) struct Candidate {
    pub(super) fx: Turn,
    pub(super) fy: Turn,
    pub(super) sequence: Sequence,
}

impl Candidate {
    pub(super) const EMPTY: Candidate = Candidate {
        fx: Turn::ZERO,
        fy: Turn::ZERO,
        sequence: Sequence::XY,
    };

    /// `trace C = cos fx + cos fy + cos fx cos fy` (either sequence): larger is a smaller
    /// rotation (`1 + 2 cos` of its angle), without building `C`.
    #[inline(always)]
    pub(super) fn trace(&self) -> f64 {
        self.fx.cos + self.fy.cos + self.fx.cos * self.fy.cos
    }

    /// The correction matrix `C` (what `Correction::matrix` gives, to rounding; the tests'
    /// reference for [`Candidate::activation`]).
    #[cfg(test)]
    pub(super) fn matrix(&self) -> Mat3 {
        let (sx, cx, sy, cy) = (self.fx.sin, self.fx.cos, self.fy.sin, self.fy.cos);
        match self.sequence {
            // Ry(fy) Rx(fx) and Rx(fx) Ry(fy), multiplied out.
            Sequence::XY => Mat3::new(cy, sy * sx, sy * cx, 0.0, cx, -sx, -sy, cy * sx, cy * cx),
            Sequence::YX => Mat3::new(cy, 0.0, sy, sx * sy, cx, -sx * cy, -cx * sy, sx, cx * cy),
        }
    }

    /// The new activation matrix `C A` of a joint whose activation matrix is `old` (either
    /// action: a direct joint turns to `C R`, an inverse one to `R C^T = (C A)^T`), as the two
    /// elementary rotations of `C` applied to the rows of `A` in turn (`Ry(fy) (Rx(fx) A)` or
    /// `Rx(fx) (Ry(fy) A)`): each turn mixes two rows, 24 products where `C` times `A` takes
    /// 27 and `C` itself 6 more (the same matrix to rounding).
    #[inline(always)]
    pub(super) fn activation<S: Isa>(&self, simd: S, old: &Mat3) -> Mat3 {
        let row = |r: usize| [old[(r, 0)], old[(r, 1)], old[(r, 2)]];
        let (sx, cx, sy, cy) = (self.fx.sin, self.fx.cos, self.fy.sin, self.fy.cos);
        let (r0, r1, r2) = (row(0), row(1), row(2));
        let (r0, r1, r2) = match self.sequence {
            // Rx turns rows (1, 2); Ry turns rows (2, 0).
            Sequence::XY => {
                let (r1, r2) = mat3::turn_rows(simd, r1, r2, sx, cx);
                let (r2, r0) = mat3::turn_rows(simd, r2, r0, sy, cy);
                (r0, r1, r2)
            }
            Sequence::YX => {
                let (r2, r0) = mat3::turn_rows(simd, r2, r0, sy, cy);
                let (r1, r2) = mat3::turn_rows(simd, r1, r2, sx, cx);
                (r0, r1, r2)
            }
        };
        Mat3::new(
            r0[0], r0[1], r0[2], r1[0], r1[1], r1[2], r2[0], r2[1], r2[2],
        )
    }

    /// The new local rotation `R_i^{i-1}` of a joint with `action` and activation matrix `old`.
    #[inline(always)]
    pub(super) fn local<S: Isa>(&self, simd: S, action: Action, old: &Mat3) -> Mat3 {
        action.orient(&self.activation(simd, old))
    }

    /// The correction as output (the only place its angles are computed).
    pub(super) fn correction(&self) -> Correction {
        Correction {
            fx: self.fx.angle(),
            fy: self.fy.angle(),
            sequence: self.sequence,
            roll: 0.0,
        }
    }
}

/// Up to four candidates (two sequences, two roots each), S = 1 first.
#[derive(Debug, Clone, Copy)]
pub(super) struct Candidates {
    pub(super) count: usize,
    pub(super) items: [Candidate; 4],
    /// Number of S = 1 candidates (they come first).
    pub(super) s1: usize,
}

impl Candidates {
    pub(super) const EMPTY: Candidates = Candidates {
        count: 0,
        items: [Candidate::EMPTY; 4],
        s1: 0,
    };

    pub(super) fn iter(&self) -> impl Iterator<Item = &Candidate> {
        self.items[..self.count].iter()
    }

    /// [`Policy::Smallest`](super::Policy::Smallest)'s choice: the preferred candidate with the largest trace (the last
    /// of equal maxima, as `Iterator::max_by`).
    #[inline(always)]
    pub(super) fn smallest(&self) -> usize {
        self.largest_trace(true)
    }

    /// [`Robot::nearest`]'s first candidate: the preferred one with the largest trace (the
    /// first of equal maxima; with one preferred candidate, [`Candidates::smallest`]).
    #[inline(always)]
    pub(super) fn nearest_first(&self) -> usize {
        self.largest_trace(false)
    }

    /// The preferred candidate with the largest trace, of equal maxima the last if
    /// `last_of_ties`, else the first.
    #[inline(always)]
    pub(super) fn largest_trace(&self, last_of_ties: bool) -> usize {
        let preferred = self.preferred();
        let mut k = preferred.start;
        for j in preferred {
            let (t, best) = (self.items[j].trace(), self.items[k].trace());
            if t > best || (last_of_ties && t == best) {
                k = j;
            }
        }
        k
    }

    /// The largest trace of the preferred candidates other than `k`: with `k`
    /// [`Candidates::nearest_first`], every other preferred candidate's `(trace - 1) / 2`
    /// lies below a value exactly when this one's does (`t -> (t - 1) / 2` is monotone in
    /// floating point). Minus infinity when there is no other; NaN, which lies below
    /// nothing, if a trace is NaN.
    #[inline(always)]
    pub(super) fn rival(&self, k: usize) -> f64 {
        let mut rival = f64::NEG_INFINITY;
        for j in self.preferred() {
            if j != k {
                let t = self.items[j].trace();
                rival = if t.is_nan() || rival.is_nan() {
                    f64::NAN
                } else {
                    rival.max(t)
                };
            }
        }
        rival
    }

    /// The candidates the paper's rule allows: S = 1 when there are any, else S = 2.
    #[inline(always)]
    pub(super) fn preferred(&self) -> std::ops::Range<usize> {
        if self.s1 > 0 {
            0..self.s1
        } else {
            0..self.count
        }
    }
}

/// Whether a desired projection of length `got` fits a link of `length` (eq. 11, within
/// [`LENGTH_TOLERANCE`] relative).
#[inline(always)]
pub(super) fn length_within(got: f64, length: f64) -> bool {
    (got - length).abs() <= LENGTH_TOLERANCE * length
}

/// `|v|`, written out (the same bits wherever a length is checked).
#[inline(always)]
pub(super) fn norm3(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

impl Robot {
    /// Every candidate correction of link `i` (0-based) whose parent frame is `parent` and
    /// whose activation matrix is `old`; with
    /// `all = false` the S = 2 roots only when S = 1 has none (all that `Smallest` and `Nearest`
    /// ever look at, and half the work). Written into `out` (no copies of the candidates).
    /// `scale` is [`Robot::target_scale`] of `target`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn link_candidates<S: Isa>(
        &self,
        simd: S,
        i: usize,
        parent: &Mat3,
        old: &Mat3,
        target: &Vec3,
        scale: f64,
        all: bool,
        out: &mut Candidates,
    ) {
        let link = &self.links()[i];
        let line = link.line();
        // T_D (eq. 29), rescaled to the exact length so that eq. 11 holds to rounding (the
        // target rescaled first: its product is not on the chain of links).
        let desired = tr_times(simd, parent, &(target * scale));
        let (a, b) = match link.action() {
            // C T_F = T_D with T_F = R T^pr = A T^pr (eq. 28); for a line along z (every
            // straight link) one column of `A` (`times` would add the products with zero).
            Action::Direct if link.along_z() => (
                Vec3::new(old[(0, 2)], old[(1, 2)], old[(2, 2)]) * line.z,
                desired,
            ),
            Action::Direct => (times(simd, old, line), desired),
            // R C^T T^pr || T_D  <=>  C (R^T T_D) = T^pr, and R^T = A.
            Action::Inverse => (times(simd, old, &desired), *line),
        };
        out.count = 0;
        solve_pair(&a, &b, Sequence::XY, out);
        out.s1 = out.count;
        if all || out.count == 0 {
            solve_pair(&a, &b, Sequence::YX, out);
        }
        debug_assert!(out.count > 0, "the paper proves one sequence always exists");
    }

    /// `r_i / |T_i|`, the factor that rescales the desired projection `target` of link `i`
    /// to the link's exact length; the error if their lengths differ by more than
    /// [`LENGTH_TOLERANCE`] (relative).
    #[inline(always)]
    pub(super) fn target_scale(&self, i: usize, target: &[f64; 3]) -> Result<f64> {
        let length = self.links()[i].length();
        let got = norm3(target);
        if length_within(got, length) {
            Ok(length / got)
        } else {
            Err(Error::ProjectionLength {
                link: i + 1,
                expected: length,
                got,
                tolerance: LENGTH_TOLERANCE,
            })
        }
    }

    /// [`Robot::target_scale`] of the links `first ..` of `targets` (at most [`BLOCK`]), lane
    /// by lane with the same operations (one dependent square root and division per link had
    /// been a twentieth of a six-link step).
    #[inline(always)]
    pub(super) fn target_scales(
        &self,
        first: usize,
        targets: &[[f64; 3]],
        out: &mut [f64; BLOCK],
    ) -> Result<()> {
        let links = &self.links()[first..first + targets.len()];
        let (mut got, mut length) = ([1.0; BLOCK], [1.0; BLOCK]);
        for (k, (t, link)) in targets.iter().zip(links).enumerate() {
            (got[k], length[k]) = (norm3(t), link.length());
        }
        let within = (0..BLOCK).fold(true, |ok, k| ok & length_within(got[k], length[k]));
        if !within {
            // The error of the first link that is off.
            for (k, t) in targets.iter().enumerate() {
                self.target_scale(first + k, t)?;
            }
        }
        *out = std::array::from_fn(|k| length[k] / got[k]);
        Ok(())
    }

    /// New activation angles of link `i` for local rotation `local`: the representative
    /// nearest to `previous`, or inside the limits when `limits` is asked for and there are
    /// limits (then `None` if no representative fits).
    pub(super) fn angles_for(
        &self,
        i: usize,
        local: &Mat3,
        previous: &[f64; 3],
        limits: bool,
    ) -> Option<[f64; 3]> {
        let order = self.order();
        let m = self.activation_matrix(i, local);
        let near = order.decompose_near(&m, previous);
        let Some(lims) = self.links()[i].angle_limits().filter(|_| limits) else {
            return Some(near);
        };
        let alternate = order.alternate(&near);
        [near, alternate]
            .into_iter()
            .filter_map(|t| fit_limits(&t, lims, previous))
            .min_by(|x, y| sq_dist(x, previous).total_cmp(&sq_dist(y, previous)))
    }

    /// [`Robot::bend_ok`] of link `i` among desired `projections` (the previous link's
    /// direction read only for a link with a bend limit).
    #[inline(always)]
    pub(super) fn bend_ok_at(&self, i: usize, projections: &[[f64; 3]]) -> bool {
        if !self.any_bend_limit() || self.links()[i].bend_limit().is_none() {
            return true;
        }
        let parent_dir = match i {
            0 => Vec3::z(),
            _ => Vec3::from(projections[i - 1]),
        };
        self.bend_ok(i, &parent_dir, &Vec3::from(projections[i]))
    }

    /// Whether link `i`'s direction `projection` lies in its bend cone about its parent's
    /// direction ([`Link::bend_fits`](crate::Link::bend_fits), the crate's one bend test).
    pub(super) fn bend_ok(&self, i: usize, parent_dir: &Vec3, projection: &Vec3) -> bool {
        self.links()[i].bend_fits(parent_dir, projection)
    }
}

pub(super) fn sq_dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum()
}

/// The angles `t` (each shifted by whole turns) inside `limits`, nearest to `reference`, if any.
pub(super) fn fit_limits(
    t: &[f64; 3],
    limits: &[[f64; 2]; 3],
    reference: &[f64; 3],
) -> Option<[f64; 3]> {
    use std::f64::consts::TAU;
    let mut out = [0.0; 3];
    for k in 0..3 {
        let [lo, hi] = limits[k];
        let near = unwrap_near(t[k], reference[k]);
        // Candidates: the one nearest the reference, else the nearest turn into [lo, hi].
        // Only angles that stay exact representatives of the rotation count (no infinities
        // from infinite limits, nothing beyond MAX_UNWRAPPED_ANGLE).
        let fits = |v: f64| {
            v.abs() <= crate::model::rotation::MAX_UNWRAPPED_ANGLE
                && v >= lo - 1e-12
                && v <= hi + 1e-12
        };
        out[k] = if fits(near) {
            near
        } else {
            let up = near + TAU * ((lo - near) / TAU).ceil();
            let down = near - TAU * ((near - hi) / TAU).ceil();
            match (fits(up), fits(down)) {
                (true, true) => {
                    if (up - reference[k]).abs() <= (down - reference[k]).abs() {
                        up
                    } else {
                        down
                    }
                }
                (true, false) => up,
                (false, true) => down,
                (false, false) => return None,
            }
        };
    }
    Some(out)
}

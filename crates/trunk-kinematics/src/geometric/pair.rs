//! The two-root solve of one link: turning a vector onto another of the same length with
//! the sequence `C_S` (eqs. 6 and 9), as `(sin, cos)` pairs; a link's candidates (every root
//! of both sequences) and which of them are preferred.

use super::{Correction, Sequence};
use crate::math;
use crate::model::Action;
use crate::model::Vec3;
use crate::model::rotation::Mat3;
use crate::simd::F4;
use crate::simd::Isa;
use crate::simd::mat3::{self};

/// The rotation that turns the 2-D vector `u` onto the direction of `v`, counter-clockwise.
#[inline(always)]
pub(super) fn turn(u: (f64, f64), v: (f64, f64)) -> Turn {
    turn_with(u, v, u.0 * u.0 + u.1 * u.1, v.0 * v.0 + v.1 * v.1)
}

/// [`turn`] of `u` and `v` with squared lengths `uu` and `vv` (to rounding).
///
/// Its sine and cosine are `s / h` and `c / h`, with `s` and `c` the cross and dot products
/// and `h = |u| |v| = hypot(s, c)`. `h` is taken as `sqrt(uu vv)`: the same value to rounding
/// (Lagrange's identity), but not behind `s` and `c`. [`solve_pair`] knows the squared lengths
/// before the square root that `u` or `v` contain, so that the turn's square root and division
/// run alongside it: a geometric step's chain of links waits on each link's turns.
#[inline(always)]
pub(super) fn turn_with(u: (f64, f64), v: (f64, f64), uu: f64, vv: f64) -> Turn {
    let sine_cosine = |u: (f64, f64), v: (f64, f64)| (u.0 * v.1 - u.1 * v.0, u.0 * v.0 + u.1 * v.1);
    let (s, c) = sine_cosine(u, v);
    if fast_norms(uu, vv) {
        return turn_of(s, c, (uu * vv).sqrt());
    }
    // Short or long vectors: `h` from `s` and `c`. When `h = |u| |v| < 1e-290`, one of them is
    // so short that `s` and `c` lose digits as subnormal numbers or vanish, or `1 / h`
    // overflows (components near 1e-158, say): the same angle from the short ones scaled up by
    // a power of two (exactly); no overflow, as `|u| |v|` is tiny. (A zero vector stays zero:
    // no turn.)
    let h = math::hypot(s, c);
    if h < 1e-290 {
        let (s, c) = sine_cosine(lift(u), lift(v));
        return turn_of(s, c, math::hypot(s, c));
    }
    turn_of(s, c, h)
}

/// Whether squared lengths `uu` and `vv` give `|u| |v| = sqrt(uu vv)` to rounding: both well
/// inside the normal range, and their product too (false for NaN).
#[inline(always)]
pub(super) fn fast_norms(uu: f64, vv: f64) -> bool {
    let p = uu * vv;
    (uu > 1e-290) & (vv > 1e-290) & (p > 1e-290) & (p < 1e290)
}

/// `u` scaled by 2^600 (exactly) if it is shorter than 1e-150, else `u`.
#[inline]
pub(super) fn lift(u: (f64, f64)) -> (f64, f64) {
    pub(super) const SCALE: f64 = 4.149515568880993e180; // 2^600
    if u.0.abs().max(u.1.abs()) < 1e-150 {
        (u.0 * SCALE, u.1 * SCALE)
    } else {
        u
    }
}

/// The [`Turn`] of unnormalised sine and cosine `s`, `c` with `hypot(s, c) = h`.
#[inline(always)]
pub(super) fn turn_of(s: f64, c: f64, h: f64) -> Turn {
    if h > 0.0 {
        let inv = 1.0 / h;
        Turn {
            s,
            c,
            sin: s * inv,
            cos: c * inv,
        }
    } else {
        Turn {
            s,
            c,
            sin: 0.0,
            cos: 1.0,
        }
    }
}

/// A rotation angle as its (unnormalised) sine and cosine `s, c` and their normalised values,
/// so that the correction matrix needs no trig and the angle itself, `atan2(s, c)`, is only
/// computed for the candidate that is output.
#[derive(Debug, Clone, Copy)]
pub(super) struct Turn {
    pub(super) s: f64,
    pub(super) c: f64,
    pub(super) sin: f64,
    pub(super) cos: f64,
}

impl Turn {
    pub(super) const ZERO: Turn = Turn {
        s: 0.0,
        c: 1.0,
        sin: 0.0,
        cos: 1.0,
    };

    /// The angle, in `[-pi, pi]`.
    #[inline]
    pub(super) fn angle(&self) -> f64 {
        math::atan2(self.s, self.c)
    }
}

/// The out-of-plane coordinate `h^2` after the first rotation, from whichever of its two
/// expressions has the smaller terms (and so the smaller rounding error), and that error scale.
#[inline]
pub(super) fn h_squared(keep: [f64; 3], other: [f64; 3]) -> (f64, f64) {
    // keep: terms of `p^2 + q^2 - r^2` on the side of `a`; other: the same on the side of `b`.
    let scale_a = keep[0] * keep[0] + keep[1] * keep[1] + keep[2] * keep[2];
    let scale_b = other[0] * other[0] + other[1] * other[1] + other[2] * other[2];
    if scale_a <= scale_b {
        (
            keep[0] * keep[0] + keep[1] * keep[1] - keep[2] * keep[2],
            scale_a,
        )
    } else {
        (
            other[0] * other[0] + other[1] * other[1] - other[2] * other[2],
            scale_b,
        )
    }
}

/// Solve `C_S(fx, fy) a = b` for both roots of sequence `seq` (`|a| = |b|` assumed) and
/// append them to `out`.
///
/// For S = 1 the x rotation must bring the y component of `a` to `b_y` (paper eq. 6); it exists
/// iff `a_y^2 + a_z^2 >= b_y^2` (the negation of eq. 9). Its two roots put the z component at
/// `+-h`, `h^2 = a_y^2 + a_z^2 - b_y^2`; the y rotation then turns `(a_x, h)` onto `(b_x, b_z)`.
/// S = 2 exchanges the roles of x and y (eqs. 7-8, 12). Tangent cases (`h = 0`) give one root;
/// `a` along the first axis with `b` on it gives the root 0 (eq. 6 has no unique angle).
#[inline(always)]
pub(super) fn solve_pair(a: &Vec3, b: &Vec3, sequence: Sequence, out: &mut Candidates) {
    let (ax, ay, az) = (a.x, a.y, a.z);
    let (bx, by, bz) = (b.x, b.y, b.z);
    let (h2, scale) = match sequence {
        Sequence::XY => h_squared([ay, az, by], [bx, bz, ax]),
        Sequence::YX => h_squared([az, ax, bx], [by, bz, ay]),
    };
    // Rounding in h2 is a few ulps of `scale`; below that the sequence has no root.
    if h2 < -16.0 * f64::EPSILON * scale {
        return;
    }
    let h = h2.max(0.0).sqrt();
    if h > 0.0 {
        // Both roots: their four turns in one pass.
        let (p, m) = (turn_args(a, b, sequence, h), turn_args(a, b, sequence, -h));
        // Both roots' vectors have the same lengths, `h^2` in them as the `h2` it came from.
        let [uu_x, vv_x, uu_y, vv_y] = turn_norms(a, b, sequence, h2);
        let [fx0, fy0, fx1, fy1] = turn4(
            [p[0], p[2], m[0], m[2]],
            [p[1], p[3], m[1], m[3]],
            [uu_x, uu_y, uu_x, uu_y],
            [vv_x, vv_y, vv_x, vv_y],
        );
        out.items[out.count] = Candidate {
            fx: fx0,
            fy: fy0,
            sequence,
        };
        out.items[out.count + 1] = Candidate {
            fx: fx1,
            fy: fy1,
            sequence,
        };
        out.count += 2;
    } else {
        let [u, v, w, z] = turn_args(a, b, sequence, h);
        out.items[out.count] = Candidate {
            fx: turn(u, v),
            fy: turn(w, z),
            sequence,
        };
        out.count += 1;
    }
}

/// The vectors of the two turns of a root of [`solve_pair`] with out-of-plane coordinate `h`:
/// `fx` turns the first onto the second, `fy` the third onto the fourth.
#[inline(always)]
pub(super) fn turn_args(a: &Vec3, b: &Vec3, sequence: Sequence, h: f64) -> [(f64, f64); 4] {
    match sequence {
        Sequence::XY => [(a.y, a.z), (b.y, h), (h, a.x), (b.z, b.x)],
        Sequence::YX => [(a.y, h), (b.y, b.z), (a.z, a.x), (h, b.x)],
    }
}

/// The squared lengths of the vectors of [`turn_args`] (`u` and `v` of `fx`, then of `fy`),
/// with `h^2` written as `h2`: they do not wait for its square root.
#[inline(always)]
pub(super) fn turn_norms(a: &Vec3, b: &Vec3, sequence: Sequence, h2: f64) -> [f64; 4] {
    match sequence {
        Sequence::XY => [
            a.y * a.y + a.z * a.z,
            b.y * b.y + h2,
            h2 + a.x * a.x,
            b.z * b.z + b.x * b.x,
        ],
        Sequence::YX => [
            a.y * a.y + h2,
            b.y * b.y + b.z * b.z,
            a.z * a.z + a.x * a.x,
            h2 + b.x * b.x,
        ],
    }
}

/// Four [`turn_with`]s, lane by lane with the same operations (so the same bits), in one
/// vectorised pass when every lane takes its usual branch.
#[inline(always)]
pub(super) fn turn4(u: [(f64, f64); 4], v: [(f64, f64); 4], uu: F4, vv: F4) -> [Turn; 4] {
    let s: F4 = std::array::from_fn(|k| u[k].0 * v[k].1 - u[k].1 * v[k].0);
    let c: F4 = std::array::from_fn(|k| u[k].0 * v[k].0 + u[k].1 * v[k].1);
    let fast = (0..4).fold(true, |ok, k| ok & fast_norms(uu[k], vv[k]));
    if !fast {
        return std::array::from_fn(|k| turn_with(u[k], v[k], uu[k], vv[k]));
    }
    let inv: F4 = std::array::from_fn(|k| 1.0 / (uu[k] * vv[k]).sqrt());
    std::array::from_fn(|k| Turn {
        s: s[k],
        c: c[k],
        sin: s[k] * inv[k],
        cos: c[k] * inv[k],
    })
}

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
    #[inline(always)]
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

    /// `Robot::nearest`'s first candidate: the preferred one with the largest trace (the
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

/// The paper's correction that turns `a` onto `b` (`C a = b`, `|a| = |b|`) by its own rule
/// (section 4; [`crate::geometric::Policy::Smallest`] for one link): S = 1 whenever eq. 6 has
/// a root, else S = 2 (eq. 9), and of the roots the one whose `C` has the larger trace (the
/// smaller rotation). Returns the sequence, the `(cos, sin)` pairs of `fx` and `fy` and `C`.
/// The one solve of eqs. 6 and 9 in the crate: the paper's step ([`solve_pair`] per link) and
/// the default method's correction table ([`crate::ik::step_two`]) both go through it.
#[inline(always)]
pub(crate) fn correction_onto(a: &Vec3, b: &Vec3) -> (Sequence, [(f64, f64); 2], Mat3) {
    let mut cands = Candidates::EMPTY;
    solve_pair(a, b, Sequence::XY, &mut cands);
    if cands.count == 0 {
        solve_pair(a, b, Sequence::YX, &mut cands);
    }
    if cands.count == 0 {
        // Only for vectors of different lengths (eq. 9 proves S = 2 has a root otherwise).
        return (Sequence::XY, [(1.0, 0.0), (1.0, 0.0)], Mat3::identity());
    }
    let k = if cands.count > 1 && cands.items[1].trace() > cands.items[0].trace() {
        1
    } else {
        0
    };
    let c = &cands.items[k];
    (
        c.sequence,
        [(c.fx.cos, c.fx.sin), (c.fy.cos, c.fy.sin)],
        c.matrix(),
    )
}

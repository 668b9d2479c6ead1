//! The paper's geometric inverse-kinematics step (section 4, eqs. 4-29, step II).
//!
//! From the current activation angles and the desired global projections `T_1^0 .. T_n^0`,
//! each link, base first, gets correction angles `(fx, fy)` about its parent's x and y axes and
//! an axis sequence S:
//!
//! * S = 1 ([`Sequence::XY`]): `C = Ry(fy) Rx(fx)` (paper eq. 4),
//! * S = 2 ([`Sequence::YX`]): `C = Rx(fx) Ry(fy)` (paper eq. 7).
//!
//! A direct action updates `R_i^{i-1} <- C R_i^{i-1}` so that `C T_F = T_D` (eqs. 28-29); an
//! inverse action updates `R_i^{i-1} <- R_i^{i-1} C^T` so that the link's kinematic line
//! points along `T_D` (eqs. 15-26). Both reduce to one problem, "turn vector `a` onto vector `b`
//! of the same length with `C_S`", solved (`solve_pair`) with two roots per sequence.
//!
//! # Which sequence, which root
//! Every candidate is available through [`Robot::correct_all`]. [`Robot::correct`] picks one
//! per link, base first, with a [`Policy`]. All policies follow the paper's rule for the
//! sequence: S = 1 whenever eq. 6 has a root, S = 2 only when it has none (eq. 9, where
//! the paper proves S = 2 always has one). The one exception is [`Policy::Limits`], which takes an
//! S = 2 root when no S = 1 root fits the joint limits.
//!
//! # How `correct` computes it
//! The chain (`Robot::chain`) runs in the clone that `simd::dispatch` picks for the CPU,
//! links in blocks of eight: one vectorised pass of the sines and cosines of the current angles
//! (`OldRotations`; a solver's step takes them from the FK walk that measured those angles,
//! through `Robot::correct_with`, and keeps the chain's scratch arrays in its workspace), then
//! per link the candidates (only `(sin, cos)` pairs, no angles), the
//! choice, the new local rotation and the child frame; the angles — every correction's `fx`,
//! `fy` and the decomposition of every new rotation into activation angles — are left to one
//! four-lane `atan2` pass per block (`Deferred`). Under [`Policy::Nearest`]
//! (`Robot::chain_nearest`) the links' chain takes the smallest rotation, and a pass over the
//! block afterwards, lane by lane, bounds the angle distance of each: the bound usually
//! proves it the nearest without decomposing any candidate; otherwise that link's candidates
//! are decomposed and compared (`Robot::nearest`), and if another is nearer the chain runs
//! again from the next link. Every shortcut gives the exhaustive result bit for bit (tests:
//! `correct` is one branch of [`Robot::correct_all`]; `chain_nearest_changes_nothing`).

use crate::error::{Error, Result};
use crate::math;
use crate::model::rotation::{
    ActivationOrder, EulerArguments, Mat3, rot_x, rot_y, rpy_arguments_lanes, rpy_from, unwrap_near,
};
use crate::model::{Action, Robot, Vec3};
use crate::simd::mat3::{self, mul3, times, tr_times};
use crate::simd::{self, F4, Isa, all_finite};

/// Relative tolerance on `|T_i^0| = |T_i^pr|` (paper eq. 11); above it is an error.
pub const LENGTH_TOLERANCE: f64 = 1e-9;

/// Default bound on the number of branch combinations [`Robot::correct_all`] returns (4^6,
/// every combination of the paper's six-link robot).
pub const DEFAULT_MAX_BRANCHES: usize = 4096;

/// Axis sequence of a correction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Sequence {
    /// S = 1: x first, then y: `C = Ry(fy) Rx(fx)`.
    XY,
    /// S = 2: y first, then x: `C = Rx(fx) Ry(fy)`.
    YX,
}

impl Sequence {
    /// The paper's index S: 1 or 2.
    pub fn index(self) -> u8 {
        match self {
            Sequence::XY => 1,
            Sequence::YX => 2,
        }
    }
}

/// One link's correction: angles about the parent's x and y axes and their sequence, and the
/// roll about the link's own line applied after them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correction {
    /// Correction about x (radians).
    pub fx: f64,
    /// Correction about y (radians).
    pub fy: f64,
    /// Axis sequence S.
    pub sequence: Sequence,
    /// Turn (radians) about the link's kinematic line after `C`: always 0 in the paper's step
    /// ([`Robot::correct`]), which carries the old roll along; the roll that the default solver
    /// chose in a solve's table (see [`crate::ik::roll`]).
    pub roll: f64,
}

/// The correction of a link that does not move.
pub(crate) const NO_CORRECTION: Correction = Correction {
    fx: 0.0,
    fy: 0.0,
    sequence: Sequence::XY,
    roll: 0.0,
};

impl Correction {
    /// The correction rotation `C`.
    pub fn matrix(&self) -> Mat3 {
        match self.sequence {
            Sequence::XY => rot_y(self.fy) * rot_x(self.fx),
            Sequence::YX => rot_x(self.fx) * rot_y(self.fy),
        }
    }
}

/// How [`Robot::correct`] picks one candidate per link (see the module docs for the sequence
/// rule that all of them share).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Policy {
    /// The root whose correction `C` has the smallest rotation angle.
    #[default]
    Smallest,
    /// The root whose new activation angles are nearest (sum of squared differences, angles
    /// compared modulo 2 pi) to the current ones: the choice for smooth trajectories.
    Nearest,
    /// A root whose new activation angles fit the link's angle limits (smallest rotation among
    /// those, S = 1 preferred); when none fits, the smallest root and
    /// [`Step::within_limits`] `= false`. Links without limits behave as `Smallest`.
    Limits,
}

impl std::str::FromStr for Policy {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "smallest" => Ok(Policy::Smallest),
            "nearest" => Ok(Policy::Nearest),
            "limits" => Ok(Policy::Limits),
            _ => Err(Error::InvalidArgument {
                name: "policy",
                what: format!("expected \"smallest\", \"nearest\" or \"limits\", got {s:?}"),
            }),
        }
    }
}

/// The result of one geometric step: the paper's n x 3 correction table and the new joint state.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// One correction per link (the paper's result matrix: fx, fy, S).
    pub corrections: Vec<Correction>,
    /// Local rotations `R_i^{i-1}` after the correction.
    pub local: Vec<Mat3>,
    /// Activation angles after the correction, in the robot's activation sequence (inverse
    /// actions decompose the transpose), each shifted by whole turns to the representative
    /// nearest to the previous angles (or inside the limits under [`Policy::Limits`]).
    pub angles: Vec<[f64; 3]>,
    /// Whether every link's new angles lie within its angle limits and every bend within its
    /// bend limit (always `true` for a robot without limits).
    pub within_limits: bool,
}

impl Step {
    /// An empty step with room for `n` links.
    pub fn with_links(n: usize) -> Step {
        Step {
            corrections: Vec::with_capacity(n),
            local: Vec::with_capacity(n),
            angles: Vec::with_capacity(n),
            within_limits: true,
        }
    }

    /// Sized for `n` links (contents to be overwritten).
    #[inline]
    fn reset(&mut self, n: usize) {
        let zero = Correction {
            fx: 0.0,
            fy: 0.0,
            sequence: Sequence::XY,
            roll: 0.0,
        };
        if self.corrections.len() != n || self.local.len() != n || self.angles.len() != n {
            self.corrections.clear();
            self.local.clear();
            self.angles.clear();
            self.corrections.extend(std::iter::repeat_n(zero, n));
            self.local.extend(std::iter::repeat_n(Mat3::zeros(), n));
            self.angles.extend(std::iter::repeat_n([0.0; 3], n));
        }
        self.within_limits = true;
    }
}

/// The rotation that turns the 2-D vector `u` onto the direction of `v`, counter-clockwise.
#[inline(always)]
fn turn(u: (f64, f64), v: (f64, f64)) -> Turn {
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
fn turn_with(u: (f64, f64), v: (f64, f64), uu: f64, vv: f64) -> Turn {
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
fn fast_norms(uu: f64, vv: f64) -> bool {
    let p = uu * vv;
    (uu > 1e-290) & (vv > 1e-290) & (p > 1e-290) & (p < 1e290)
}

/// `u` scaled by 2^600 (exactly) if it is shorter than 1e-150, else `u`.
#[inline]
fn lift(u: (f64, f64)) -> (f64, f64) {
    const SCALE: f64 = 4.149515568880993e180; // 2^600
    if u.0.abs().max(u.1.abs()) < 1e-150 {
        (u.0 * SCALE, u.1 * SCALE)
    } else {
        u
    }
}

/// The [`Turn`] of unnormalised sine and cosine `s`, `c` with `hypot(s, c) = h`.
#[inline(always)]
fn turn_of(s: f64, c: f64, h: f64) -> Turn {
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
struct Turn {
    s: f64,
    c: f64,
    sin: f64,
    cos: f64,
}

impl Turn {
    const ZERO: Turn = Turn {
        s: 0.0,
        c: 1.0,
        sin: 0.0,
        cos: 1.0,
    };

    /// The angle, in `[-pi, pi]`.
    #[inline]
    fn angle(&self) -> f64 {
        math::atan2(self.s, self.c)
    }
}

/// The out-of-plane coordinate `h^2` after the first rotation, from whichever of its two
/// expressions has the smaller terms (and so the smaller rounding error), and that error scale.
#[inline]
fn h_squared(keep: [f64; 3], other: [f64; 3]) -> (f64, f64) {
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
fn solve_pair(a: &Vec3, b: &Vec3, sequence: Sequence, out: &mut Candidates) {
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
fn turn_args(a: &Vec3, b: &Vec3, sequence: Sequence, h: f64) -> [(f64, f64); 4] {
    match sequence {
        Sequence::XY => [(a.y, a.z), (b.y, h), (h, a.x), (b.z, b.x)],
        Sequence::YX => [(a.y, h), (b.y, b.z), (a.z, a.x), (h, b.x)],
    }
}

/// The squared lengths of the vectors of [`turn_args`] (`u` and `v` of `fx`, then of `fy`),
/// with `h^2` written as `h2`: they do not wait for its square root.
#[inline(always)]
fn turn_norms(a: &Vec3, b: &Vec3, sequence: Sequence, h2: f64) -> [f64; 4] {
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
fn turn4(u: [(f64, f64); 4], v: [(f64, f64); 4], uu: F4, vv: F4) -> [Turn; 4] {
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
struct Candidate {
    fx: Turn,
    fy: Turn,
    sequence: Sequence,
}

impl Candidate {
    const EMPTY: Candidate = Candidate {
        fx: Turn::ZERO,
        fy: Turn::ZERO,
        sequence: Sequence::XY,
    };

    /// `trace C = cos fx + cos fy + cos fx cos fy` (either sequence): larger is a smaller
    /// rotation (`1 + 2 cos` of its angle), without building `C`.
    #[inline(always)]
    fn trace(&self) -> f64 {
        self.fx.cos + self.fy.cos + self.fx.cos * self.fy.cos
    }

    /// The correction matrix `C` (what `Correction::matrix` gives, to rounding; the tests'
    /// reference for [`Candidate::activation`]).
    #[cfg(test)]
    fn matrix(&self) -> Mat3 {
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
    fn activation<S: Isa>(&self, simd: S, old: &Mat3) -> Mat3 {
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
    fn local<S: Isa>(&self, simd: S, action: Action, old: &Mat3) -> Mat3 {
        action.orient(&self.activation(simd, old))
    }

    /// The correction as output (the only place its angles are computed).
    fn correction(&self) -> Correction {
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
struct Candidates {
    count: usize,
    items: [Candidate; 4],
    /// Number of S = 1 candidates (they come first).
    s1: usize,
}

impl Candidates {
    const EMPTY: Candidates = Candidates {
        count: 0,
        items: [Candidate::EMPTY; 4],
        s1: 0,
    };

    fn iter(&self) -> impl Iterator<Item = &Candidate> {
        self.items[..self.count].iter()
    }

    /// [`Policy::Smallest`]'s choice: the preferred candidate with the largest trace (the last
    /// of equal maxima, as `Iterator::max_by`).
    #[inline(always)]
    fn smallest(&self) -> usize {
        self.largest_trace(true)
    }

    /// [`Robot::nearest`]'s first candidate: the preferred one with the largest trace (the
    /// first of equal maxima; with one preferred candidate, [`Candidates::smallest`]).
    #[inline(always)]
    fn nearest_first(&self) -> usize {
        self.largest_trace(false)
    }

    /// The preferred candidate with the largest trace, of equal maxima the last if
    /// `last_of_ties`, else the first.
    #[inline(always)]
    fn largest_trace(&self, last_of_ties: bool) -> usize {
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
    fn rival(&self, k: usize) -> f64 {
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
    fn preferred(&self) -> std::ops::Range<usize> {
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
fn length_within(got: f64, length: f64) -> bool {
    (got - length).abs() <= LENGTH_TOLERANCE * length
}

/// `|v|`, written out (the same bits wherever a length is checked).
#[inline(always)]
fn norm3(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Links per block of [`Robot::correct`]'s vectorised passes (the FK walk's, whose sines a
/// trajectory step takes over, in whole blocks).
const BLOCK: usize = crate::fk::BLOCK;
// A block's `atan2` slots fill whole registers of four.
const _: () = assert!((5 * BLOCK).is_multiple_of(4));

/// The angle work of a block of links, done together once the block's rotations are chosen
/// (one vectorised pass of `atan2`): every correction's two angles, and the decompositions
/// that the policy did not need while choosing. Per link five `atan2` slots: the
/// decomposition's three, then `fx` and `fy`.
#[derive(Debug, Clone)]
struct Deferred {
    y: [f64; 5 * BLOCK],
    x: [f64; 5 * BLOCK],
    /// Whether each link's angles are still to be decomposed, and its gimbal-lock angle.
    pending: [Option<Option<f64>>; BLOCK],
}

impl Deferred {
    fn new() -> Deferred {
        Deferred {
            y: [0.0; 5 * BLOCK],
            x: [1.0; 5 * BLOCK],
            pending: [None; BLOCK],
        }
    }

    #[inline]
    fn correction(&mut self, slot: usize, c: &Candidate) {
        (self.y[5 * slot + 3], self.x[5 * slot + 3]) = (c.fx.s, c.fx.c);
        (self.y[5 * slot + 4], self.x[5 * slot + 4]) = (c.fy.s, c.fy.c);
    }

    #[inline]
    fn known(&mut self, slot: usize) {
        self.pending[slot] = None;
        self.y[5 * slot..5 * slot + 3].fill(0.0);
        self.x[5 * slot..5 * slot + 3].fill(1.0);
    }

    #[inline]
    fn decomposition(&mut self, slot: usize, args: EulerArguments) {
        self.y[5 * slot..5 * slot + 3].copy_from_slice(&args.y);
        self.x[5 * slot..5 * slot + 3].copy_from_slice(&args.x);
        self.pending[slot] = Some(args.locked());
    }

    /// Fill in the angles of links `first .. first + count` of a step's `corrections` and
    /// `angles` (their slots 0 .. count); `previous` are the block's activation angles before
    /// the step, as lanes ([`previous_lanes`]).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the token is one of them
    fn finish<S: Isa>(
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
        math::atan2_into(simd, &self.y[..lanes], &self.x[..lanes], &mut atan[..lanes]);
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
struct OldRotations {
    rotations: [Mat3; BLOCK],
    s: [f64; 3 * BLOCK],
    c: [f64; 3 * BLOCK],
}

impl OldRotations {
    fn new() -> OldRotations {
        OldRotations {
            rotations: [Mat3::zeros(); BLOCK],
            s: [0.0; 3 * BLOCK],
            c: [0.0; 3 * BLOCK],
        }
    }

    /// The activation matrices of the links of `angles` (at most `BLOCK`); `given`, if any,
    /// are the sines and cosines of `angles` as [`math::sin_cos_into`] computes them (x-y-z
    /// order only), for a whole block (`3 BLOCK` values each, the last past the links ignored).
    #[inline(always)]
    fn fill<S: Isa>(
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
            None => math::sin_cos_into(simd, angles.as_flattened(), &mut self.s, &mut self.c),
        }
        for k in 0..m {
            let (s, c) = self.sin_cos(k);
            self.rotations[k] = rpy_from(s, c);
        }
    }

    /// Sines and cosines of the angles of the block's link `k`.
    #[inline(always)]
    fn sin_cos(&self, k: usize) -> ([f64; 3], [f64; 3]) {
        let (s, c) = (&self.s[3 * k..3 * k + 3], &self.c[3 * k..3 * k + 3]);
        ([s[0], s[1], s[2]], [c[0], c[1], c[2]])
    }
}

/// [`OldRotations::fill`] for all links, as work for [`simd::dispatch`] (what
/// [`Robot::correct_all`] starts from: the activation matrices [`Robot::correct`] computes,
/// bit for bit).
struct AllOldRotations<'a> {
    robot: &'a Robot,
    angles: &'a [[f64; 3]],
    out: &'a mut [Mat3],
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
    old: OldRotations,
    deferred: Deferred,
    cands: Candidates,
    block: BlockChoices,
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
struct BlockChoices {
    /// Per link, the new activation matrix of the candidate taken: entry `(r, c)` of link
    /// `slot` at `[3 r + c][slot]`, lanes for [`rpy_arguments_lanes`].
    activation: [[f64; BLOCK]; 9],
    /// Per link, the largest trace of the other preferred candidates ([`Candidates::rival`]).
    rival: [f64; BLOCK],
    /// The parent frame of the next link of the chain (kept in memory and updated in place,
    /// which is cheaper than carrying its nine values in registers through the link).
    parent: Mat3,
    /// Per link, its parent frame.
    parents: [Mat3; BLOCK],
}

impl BlockChoices {
    fn new() -> BlockChoices {
        BlockChoices {
            activation: [[0.0; BLOCK]; 9],
            rival: [0.0; BLOCK],
            parent: Mat3::identity(),
            parents: [Mat3::identity(); BLOCK],
        }
    }

    /// The entries of `a` that a decomposition reads (all but the first column's first two).
    #[inline(always)]
    fn set_activation(&mut self, slot: usize, a: &Mat3) {
        for e in [1, 2, 4, 5, 6, 7, 8] {
            self.activation[e][slot] = a[(e / 3, e % 3)];
        }
    }
}

/// [`Robot::correct_all_bounded`] after validation, as work for [`simd::dispatch`]: in the
/// clone [`Robot::correct`] runs in, so that its result is one branch exactly, bit for bit.
struct AllBranches<'a> {
    robot: &'a Robot,
    angles: &'a [[f64; 3]],
    projections: &'a [[f64; 3]],
    max_branches: usize,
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

/// [`Policy`] as the const parameter of [`Robot::chain`].
const SMALLEST: u8 = 0;
const NEAREST: u8 = 1;
const LIMITS: u8 = 2;

#[inline(always)]
const fn policy_of(p: u8) -> Policy {
    match p {
        SMALLEST => Policy::Smallest,
        NEAREST => Policy::Nearest,
        _ => Policy::Limits,
    }
}

/// A candidate, its new local rotation and the arguments of its decomposition.
type Pick = (usize, Mat3, EulerArguments);

/// [`Robot::chain`] as work for [`simd::dispatch`].
struct Chain<'a> {
    robot: &'a Robot,
    angles: &'a [[f64; 3]],
    projections: &'a [[f64; 3]],
    policy: Policy,
    /// Whether [`Robot::chain_nearest`] may decide by its bound (always, but in a test that
    /// checks it changes nothing).
    bound: bool,
    step: &'a mut Step,
    scratch: &'a mut ChainScratch,
    /// The sines and cosines of `angles` (x-y-z order), if the caller has them.
    sines: Option<(&'a [f64], &'a [f64])>,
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

/// The outputs of a chain: a [`Step`]'s vectors, sliced to the link count.
struct ChainOut<'a> {
    corrections: &'a mut [Correction],
    locals: &'a mut [Mat3],
    angles: &'a mut [[f64; 3]],
    within_limits: &'a mut bool,
}

/// The part of the caller's sines and cosines (if any) for the block of links from `first`.
#[inline(always)]
fn block_sines<'a>(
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
fn previous_lanes(angles: &[[f64; 3]]) -> [[f64; BLOCK]; 3] {
    let mut lanes = [[0.0; BLOCK]; 3];
    for (slot, t) in angles.iter().enumerate() {
        for k in 0..3 {
            lanes[k][slot] = t[k];
        }
    }
    lanes
}

/// [`Robot::chain_nearest`]'s bound, for a block of links lane by lane: for the new rotation
/// of each, the value below which `(trace - 1) / 2` (the cosine of the rotation angle) of
/// every other candidate must lie for it to be farther from the previous angles; minus
/// infinity where the bound proves nothing (huge previous angles, or no finite bound). `y`,
/// `x` are the arguments of the decompositions ([`rpy_arguments_lanes`]), `s`, `c` the sines
/// and cosines of the previous angles `previous` (three per link, as [`OldRotations`] holds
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
fn nearest_limits(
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
    /// Every candidate correction of link `i` (0-based) whose parent frame is `parent` and
    /// whose activation matrix is `old`; with
    /// `all = false` the S = 2 roots only when S = 1 has none (all that `Smallest` and `Nearest`
    /// ever look at, and half the work). Written into `out` (no copies of the candidates).
    /// `scale` is [`Robot::target_scale`] of `target`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn link_candidates<S: Isa>(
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
    fn target_scale(&self, i: usize, target: &[f64; 3]) -> Result<f64> {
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
    fn target_scales(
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
    fn angles_for(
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

    /// Bend angle between the directions of link i-1 and link i is within the link's limit.
    /// [`Robot::bend_ok`] of link `i` among desired `projections` (the previous link's
    /// direction read only for a link with a bend limit).
    #[inline(always)]
    fn bend_ok_at(&self, i: usize, projections: &[[f64; 3]]) -> bool {
        if !self.any_bend_limit() || self.links()[i].bend_limit().is_none() {
            return true;
        }
        let parent_dir = match i {
            0 => Vec3::z(),
            _ => Vec3::from(projections[i - 1]),
        };
        self.bend_ok(i, &parent_dir, &Vec3::from(projections[i]))
    }

    fn bend_ok(&self, i: usize, parent_dir: &Vec3, projection: &Vec3) -> bool {
        match self.links()[i].bend_limit() {
            None => true,
            Some(limit) => {
                let cos = parent_dir.dot(projection) / (parent_dir.norm() * projection.norm());
                cos.clamp(-1.0, 1.0).acos() <= limit + 1e-12
            }
        }
    }

    /// One geometric IK step (paper step II): from the current activation `angles` to the
    /// desired global `projections` (`T_i^0`, one per link), picking one branch per link with
    /// `policy`.
    ///
    /// ```
    /// use trunk_kinematics::{Action, Link, Policy, Robot};
    /// // Paper Table 2, row 1: link 1 inverse, link 2 direct, from the zero configuration.
    /// let r1 = 300f64.sqrt();
    /// let r2 = 675f64.sqrt();
    /// let robot = Robot::new(vec![
    ///     Link::straight(r1).with_action(Action::Inverse),
    ///     Link::straight(r2),
    /// ]).unwrap();
    /// let step = robot
    ///     .correct(&[[0.0; 3]; 2], &[[10.0, 10.0, 10.0], [15.0, 15.0, 15.0]], Policy::Smallest)
    ///     .unwrap();
    /// assert!((step.corrections[0].fx - 0.785).abs() < 1e-3);
    /// assert!((step.corrections[0].fy + 0.616).abs() < 1e-3);
    /// let pose = robot.fk(&step.angles).unwrap();
    /// assert!((pose.end() - trunk_kinematics::Vec3::new(25.0, 25.0, 25.0)).norm() < 1e-12);
    /// ```
    pub fn correct(
        &self,
        angles: &[[f64; 3]],
        projections: &[[f64; 3]],
        policy: Policy,
    ) -> Result<Step> {
        let mut step = Step::with_links(self.len());
        self.correct_into(angles, projections, policy, &mut step)?;
        Ok(step)
    }

    /// [`correct`](Self::correct) into a reusable [`Step`] (its vectors are cleared and
    /// refilled, so a step kept across calls allocates nothing). On error `step` holds no
    /// meaningful result.
    pub fn correct_into(
        &self,
        angles: &[[f64; 3]],
        projections: &[[f64; 3]],
        policy: Policy,
        step: &mut Step,
    ) -> Result<()> {
        self.correct_with(
            angles,
            projections,
            policy,
            step,
            &mut ChainScratch::new(),
            None,
        )
    }

    /// [`Robot::correct_into`] with the chain's `scratch` kept by the caller, and the sines
    /// and cosines of `angles` (three per link in whole blocks, [`crate::fk::sines_len`] long,
    /// x-y-z order only) if the caller has them: they must be what
    /// [`math::sin_cos_into`] gives for `angles`, bit for bit (what
    /// [`Robot::walk_keeping_sines`] keeps), and then the result is `correct_into`'s bit for
    /// bit.
    pub(crate) fn correct_with(
        &self,
        angles: &[[f64; 3]],
        projections: &[[f64; 3]],
        policy: Policy,
        step: &mut Step,
        scratch: &mut ChainScratch,
        sines: Option<(&[f64], &[f64])>,
    ) -> Result<()> {
        if angles.len() != self.len() || projections.len() != self.len() {
            // The error (the finiteness of the inputs is checked in the chain).
            self.check_rows("angles", angles)?;
            self.check_rows("projections", projections)?;
        }
        debug_assert!(sines.is_none_or(|(s, c)| {
            let len = crate::fk::sines_len(self.len());
            self.order().is_xyz() && s.len() == len && c.len() == len
        }));
        simd::dispatch(Chain {
            robot: self,
            angles,
            projections,
            policy,
            bound: true,
            step,
            scratch,
            sines,
        })
    }

    /// [`Robot::check_rows`] of both inputs: the error for a non-finite value (out of line:
    /// the chain's own check only says whether there is one).
    #[cold]
    #[inline(never)]
    fn check_inputs(&self, angles: &[[f64; 3]], projections: &[[f64; 3]]) -> Result<()> {
        self.check_rows("angles", angles)?;
        self.check_rows("projections", projections)
    }

    /// [`Robot::correct_into`] after validation, in one clone of [`simd::dispatch`]
    /// (`#[inline(always)]` throughout, so that it is compiled for that clone). Its 3x3
    /// products are fused in the AVX2 + FMA clone ([`mat3`]); [`Robot::correct_all`] runs in
    /// the same clone with the same functions, so its rotations are those of the chain bit for
    /// bit (the sines and cosines are shared too, through [`OldRotations`]).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the token is one of them
    fn chain<S: Isa, const POLICY: u8>(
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

    /// [`Robot::chain`] under [`Policy::Nearest`] (x-y-z order), a block of links in three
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
    fn chain_nearest<S: Isa>(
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
                    #[cfg(test)]
                    {
                        if decided && rival != f64::NEG_INFINITY {
                            tests::count(0);
                        }
                        if !fast[slot] {
                            tests::count(1);
                        }
                    }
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
                        #[cfg(test)]
                        tests::count(2);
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

    /// Candidate `k` of link `i` (activation matrix `old`): its new local rotation and the
    /// arguments of its decomposition near `previous`.
    #[inline(always)]
    fn pick<S: Isa>(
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

    /// The matrix whose activation angles link `i` has for local rotation `local` (the
    /// transpose for an inverse action).
    #[inline]
    fn activation_matrix(&self, i: usize, local: &Mat3) -> Mat3 {
        self.links()[i].action().orient(local)
    }

    #[inline(always)]
    fn child_frame<S: Isa>(&self, simd: S, i: usize, parent: &Mat3, local: &Mat3) -> Mat3 {
        let turned = mul3(simd, parent, local);
        match self.links()[i].end_face() {
            Some(e) => mul3(simd, &turned, e),
            None => turned,
        }
    }

    /// Pick one candidate by policy; returns its index, the new local rotation, its angles
    /// when choosing needed them (else `None`: [`Robot::correct`] decomposes the rotation
    /// later, with [`ActivationOrder::decompose_near`]'s result bit for bit), and whether they
    /// fit the limits.
    ///
    /// [`ActivationOrder::decompose_near`]: crate::ActivationOrder::decompose_near
    fn choose<S: Isa>(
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

    /// [`Policy::Nearest`] among the candidates `preferred` (at least two); `first`, if given,
    /// is a candidate's new local rotation and decomposition arguments already computed.
    ///
    /// Smallest rotation first: it is usually the nearest, and then the others can often be
    /// ruled out without decomposing them. A joint rotation by `phi` needs angle changes of L1
    /// norm of at least phi (each elementary rotation turns by at most its own change), so of
    /// L2 norm of at least phi / sqrt 3: a candidate with cos phi < 1 - 1.5 d^2 <=
    /// cos(sqrt 3 d) is farther than distance d. Ties keep the candidate order, as a plain minimum over all would.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the token is one of them
    fn nearest<S: Isa>(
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
    fn branches<S: Isa>(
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

fn sq_dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum()
}

/// The angles `t` (each shifted by whole turns) inside `limits`, nearest to `reference`, if any.
fn fit_limits(t: &[f64; 3], limits: &[[f64; 2]; 3], reference: &[f64; 3]) -> Option<[f64; 3]> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::tests::uniform;
    use crate::model::Link;
    use crate::model::rotation::{rot_x, rot_y, rpy};

    thread_local! {
        /// What `chain_nearest` did in this thread, per outcome (so that the test below sees
        /// every path exercised): the bound decided, the decomposition's arguments were not
        /// from the lanes (gimbal lock), `nearest` took another candidate than the one taken.
        pub(super) static CHAIN_NEAREST: std::cell::Cell<[usize; 3]> =
            const { std::cell::Cell::new([0; 3]) };
    }

    /// Count outcome `k` of [`CHAIN_NEAREST`].
    pub(super) fn count(k: usize) {
        CHAIN_NEAREST.with(|c| {
            let mut v = c.get();
            v[k] += 1;
            c.set(v);
        });
    }

    fn random_robot(state: &mut u64, n: usize) -> Robot {
        let mut u = |lo: f64, hi: f64| uniform(state, lo, hi);
        let links = (0..n)
            .map(|_| {
                let link = if u(0.0, 1.0) < 0.5 {
                    Link::straight(u(0.5, 2.0))
                } else {
                    Link::curved(Vec3::new(u(-0.5, 0.5), u(-0.5, 0.5), u(0.5, 2.0)))
                };
                let action = if u(0.0, 1.0) < 0.5 {
                    Action::Inverse
                } else {
                    Action::Direct
                };
                link.with_action(action)
            })
            .collect();
        Robot::new(links).unwrap()
    }

    /// `turn4` is four `turn`s bit for bit: random vectors, and lanes that send it to the
    /// scalar path (zero, tiny and huge vectors) beside ordinary ones.
    #[test]
    fn turn4_is_four_turns() {
        let mut state = 5;
        let scales = [1.0, 0.0, 1e-160, 1e160, 1e-300, 1.0, 1.0, 1.0];
        for trial in 0..4000 {
            let mut pair = |k: usize| {
                let scale = scales[(trial + k) % scales.len()];
                let x = uniform(&mut state, -2.0, 2.0) * scale;
                (x, uniform(&mut state, -2.0, 2.0) * scale)
            };
            let u: [(f64, f64); 4] = std::array::from_fn(&mut pair);
            let v: [(f64, f64); 4] = std::array::from_fn(|k| pair(k + 1));
            let sq = |p: &(f64, f64)| p.0 * p.0 + p.1 * p.1;
            let (uu, vv) = (u.map(|p| sq(&p)), v.map(|p| sq(&p)));
            for (got, (u, v)) in turn4(u, v, uu, vv).iter().zip(u.iter().zip(&v)) {
                let want = turn(*u, *v);
                let bits = |t: &Turn| [t.s, t.c, t.sin, t.cos].map(f64::to_bits);
                assert_eq!(bits(got), bits(&want), "{u:?} {v:?}");
            }
        }
    }

    /// The turns of `solve_pair`, normalised by lengths computed with `h2` in place of `h^2`
    /// (not from `s` and `c`), have unit sine and cosine, and the candidates map `a` onto `b`:
    /// random pairs of equal length at scales from 1e-100 to 1e100, near-tangent ones (`b_y`
    /// within rounding of the largest it can be) among them.
    #[test]
    fn solve_pair_turns_are_unit_and_map_a_onto_b() {
        let mut state = 11;
        for trial in 0..20000 {
            let scale = 10f64.powi((trial % 21) * 10 - 100);
            let mut v = || {
                Vec3::new(
                    uniform(&mut state, -1.0, 1.0),
                    uniform(&mut state, -1.0, 1.0),
                    uniform(&mut state, -1.0, 1.0),
                )
            };
            let a = v() * scale;
            let mut b = v().normalize() * a.norm();
            if trial % 3 == 0 {
                // (Near) tangent: |b_y| at its bound sqrt(a_y^2 + a_z^2), up to rounding.
                let bound = a.y.hypot(a.z) * (1.0 - f64::EPSILON * (trial % 5) as f64);
                let rest = (a.norm_squared() - bound * bound).max(0.0).sqrt();
                let t = uniform(&mut state, 0.0, std::f64::consts::TAU);
                b = Vec3::new(rest * t.cos(), bound.copysign(b.y), rest * t.sin());
            }
            let mut out = Candidates::EMPTY;
            solve_pair(&a, &b, Sequence::XY, &mut out);
            solve_pair(&a, &b, Sequence::YX, &mut out);
            assert!(out.count > 0, "{a:?} {b:?}");
            for c in out.iter() {
                for t in [c.fx, c.fy] {
                    let unit = t.sin * t.sin + t.cos * t.cos;
                    assert!((unit - 1.0).abs() < 1e-15, "{unit} {a:?} {b:?}");
                }
                let err = (c.matrix() * a - b).norm() / a.norm();
                assert!(err < 1e-12, "{err} {a:?} {b:?} {:?}", c.sequence);
            }
        }
    }

    /// A turn of short vectors (components down to subnormal numbers, where `s` and `c`
    /// used to lose digits and `1 / h` to overflow into an infinite sine) is their angle, to
    /// rounding, whatever the length of either.
    #[test]
    fn turns_of_short_vectors_are_their_angles() {
        let mut state = 3;
        let scales = [1.0, 1e-120, 1e-158, 1e-200, 1e-300, 1e-320];
        for trial in 0..6000 {
            let (a, b) = (
                uniform(&mut state, -3.0, 3.0),
                uniform(&mut state, -3.0, 3.0),
            );
            let (su, sv) = (scales[trial % 6], scales[(trial / 6) % 6]);
            let u = (a.cos() * su, a.sin() * su);
            let v = (b.cos() * sv, b.sin() * sv);
            let t = turn(u, v);
            // The exact angle of the rounded vectors: both directions read at full scale.
            let up = (u.0 / su, u.1 / su);
            let vp = (v.0 / sv, v.1 / sv);
            let want = (vp.1.atan2(vp.0) - up.1.atan2(up.0) + std::f64::consts::PI)
                .rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            let diff = (t.angle() - want + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            // Subnormal inputs carry fewer digits themselves (1e-320 has about ten bits).
            let tol = if su.min(sv) < 1e-300 { 1e-2 } else { 1e-13 };
            assert!(diff.abs() <= tol, "{u:?} {v:?}: {} vs {want}", t.angle());
            assert!(
                (t.sin.hypot(t.cos) - 1.0).abs() < 1e-15,
                "{u:?} {v:?} {t:?}"
            );
        }
    }

    /// A curved link whose line has a component near 1e-158 (from a hypothesis test: its
    /// correction's sine came out infinite, and the angles NaN): the step reaches its targets,
    /// and the solve of the robot where it was found converges.
    #[test]
    fn a_line_with_a_tiny_component_is_solved() {
        let mut state = 9;
        let mut links = vec![Link::straight(1.0); 5];
        links[3] = Link::curved(Vec3::new(1.0, 2.29978547e-158, 0.0));
        let robot = Robot::new(links).unwrap();
        for _ in 0..200 {
            let angles: Vec<[f64; 3]> = (0..5)
                .map(|_| std::array::from_fn(|_| uniform(&mut state, -3.0, 3.0)))
                .collect();
            let goal: Vec<[f64; 3]> = (0..5)
                .map(|_| std::array::from_fn(|_| uniform(&mut state, -3.0, 3.0)))
                .collect();
            let target = robot.fk(&goal).unwrap().projection_rows();
            for policy in [Policy::Smallest, Policy::Nearest, Policy::Limits] {
                let step = robot.correct(&angles, &target, policy).unwrap();
                let reached = robot.fk(&step.angles).unwrap().projection_rows();
                for (got, want) in reached.iter().zip(&target) {
                    let d = (Vec3::from(*got) - Vec3::from(*want)).norm();
                    assert!(d < 1e-12, "{policy:?}: {got:?} vs {want:?}");
                }
            }
        }
        let options = crate::SolveOptions::default();
        let s = robot
            .solve(&Vec3::zeros(), &[[0.0; 3]; 5], &options)
            .unwrap();
        assert_eq!(s.status, crate::Status::Converged, "{s:?}");
        assert!(s.angles.iter().flatten().all(|x| x.is_finite()), "{s:?}");
    }

    /// `Nearest` by `chain_nearest`'s passes is the exhaustive `Nearest` (each link's
    /// candidates decomposed and compared, base first), bit for bit: small steps (where the
    /// bound decides), large ones (where `nearest` decides, and takes another candidate than
    /// the smallest rotation), angles beyond a turn, and new rotations at gimbal lock.
    #[test]
    fn chain_nearest_changes_nothing() {
        let mut state = 77;
        for trial in 0..600 {
            let n = 1 + trial % 20;
            let robot = random_robot(&mut state, n);
            let spread = [1e-6, 1e-3, 0.05, 0.5, 3.0][trial % 5];
            let turns = if trial % 7 == 0 {
                2.0 * std::f64::consts::TAU
            } else {
                0.0
            };
            let start: Vec<[f64; 3]> = (0..n)
                .map(|_| std::array::from_fn(|_| uniform(&mut state, -3.0, 3.0) + turns))
                .collect();
            let mut goal: Vec<[f64; 3]> = start
                .iter()
                .map(|t| std::array::from_fn(|k| t[k] + uniform(&mut state, -spread, spread)))
                .collect();
            if trial % 3 != 2 {
                // Some links to gimbal lock (`ty = +-pi/2`, the rotation's `m21, m22` tiny).
                for (k, t) in goal.iter_mut().enumerate() {
                    if k % 2 == trial % 2 {
                        t[1] = std::f64::consts::FRAC_PI_2.copysign(t[1]);
                    }
                }
            }
            let target = robot.fk(&goal).unwrap().projection_rows();
            let run = |bound: bool| {
                let mut step = Step::with_links(n);
                simd::dispatch(Chain {
                    robot: &robot,
                    angles: &start,
                    projections: &target,
                    policy: Policy::Nearest,
                    bound,
                    step: &mut step,
                    scratch: &mut ChainScratch::new(),
                    sines: None,
                })
                .unwrap();
                step
            };
            let (fast, exact) = (run(true), run(false));
            assert_eq!(fast, exact, "trial {trial}");
        }
        let [decided, locked, other] = CHAIN_NEAREST.with(|c| c.get());
        assert!(
            decided > 1000 && locked > 20 && other > 100,
            "decided {decided}, at gimbal lock {locked}, another candidate {other}"
        );
    }

    /// The activation matrices `correct_all` starts from give the robot's local rotations (every order,
    /// both actions, block boundaries).
    #[test]
    fn old_activations_give_the_local_rotations() {
        let mut state = 5;
        for order in ["xyz", "zyx", "yxz"] {
            for n in [1, 7, 8, 9, 17] {
                let links = (0..n)
                    .map(|i| {
                        Link::straight(1.0).with_action(if i % 3 == 0 {
                            Action::Inverse
                        } else {
                            Action::Direct
                        })
                    })
                    .collect();
                let robot = Robot::with_order(links, order.parse().unwrap()).unwrap();
                let angles: Vec<[f64; 3]> = (0..n)
                    .map(|_| std::array::from_fn(|_| uniform(&mut state, -4.0, 4.0)))
                    .collect();
                let mut out = vec![Mat3::zeros(); n];
                simd::dispatch(AllOldRotations {
                    robot: &robot,
                    angles: &angles,
                    out: &mut out,
                });
                for (i, t) in angles.iter().enumerate() {
                    let local = robot.links()[i].action().orient(&out[i]);
                    assert!(
                        (local - robot.local_rotation(i, t)).norm() < 1e-15,
                        "{order} {n}"
                    );
                }
            }
        }
    }

    #[test]
    fn candidate_matrix_and_trace_are_the_products() {
        /// [`Candidate::activation`] in the clone `dispatch` picks.
        struct Activation<'a>(&'a Candidate, &'a Mat3);
        impl simd::Kernel for Activation<'_> {
            type Output = Mat3;
            fn run<S: Isa>(self, simd: S) -> Mat3 {
                self.0.activation(simd, self.1)
            }
        }
        for (a, b) in [
            (0.3, -1.2),
            (2.9, 0.4),
            (-3.1, 3.0),
            (0.0, 0.0),
            (1.5, -1.5),
        ] {
            let t = |x: f64| turn((1.0, 0.0), (x.cos(), x.sin()));
            for (sequence, product) in [
                (Sequence::XY, rot_y(b) * rot_x(a)),
                (Sequence::YX, rot_x(a) * rot_y(b)),
            ] {
                let c = Candidate {
                    fx: t(a),
                    fy: t(b),
                    sequence,
                };
                assert!(
                    (c.matrix() - product).norm() < 1e-15,
                    "{a} {b} {sequence:?}"
                );
                assert!((c.trace() - product.trace()).abs() < 1e-15);
                // `C A` by turns of the rows of `A`, in both clones' arithmetic.
                let old = rpy(0.7 * a - 0.2, 1.1 * b + 0.3, a - b);
                let clone = simd::dispatch(Activation(&c, &old));
                for got in [c.activation(simd::Baseline, &old), clone] {
                    assert!((got - product * old).norm() < 1e-15, "{a} {b} {sequence:?}");
                }
            }
        }
    }
}

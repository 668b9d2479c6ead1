//! Elementary rotations, activation sequences and their inverse (Euler decomposition).
//!
//! Conventions (see `docs/kinematics.md`): rotations are right-handed and active,
//! `Rx(a) = [[1,0,0],[0,c,-s],[0,s,c]]` and so on. A spherical actuator with activation angles
//! `(tx, ty, tz)` and activation sequence `a-b-c` has the orientation
//! `A = R_c(t_c) R_b(t_b) R_a(t_a)` (the first axis is applied first); the default sequence
//! x-y-z gives the paper's eq. 1, `A = Rz(tz) Ry(ty) Rx(tx)`.

use std::f64::consts::{PI, TAU};
use std::fmt;
use std::str::FromStr;

use nalgebra::Matrix3;

use crate::error::{Error, Result};
use crate::math;
use crate::simd::sin_cos_n;

/// 3x3 matrix of `f64`, the rotation type used throughout the crate.
pub type Mat3 = Matrix3<f64>;

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The x axis.
    X = 0,
    /// The y axis.
    Y = 1,
    /// The z axis.
    Z = 2,
}

impl Axis {
    /// The three axes, `x`, `y`, `z`.
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    /// Index 0, 1 or 2.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Lower-case letter of the axis.
    pub fn letter(self) -> char {
        ['x', 'y', 'z'][self.index()]
    }
}

/// `Rx(a)`: right-handed rotation about x.
pub fn rot_x(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// `Ry(a)`: right-handed rotation about y.
pub fn rot_y(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// `Rz(a)`: right-handed rotation about z.
pub fn rot_z(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Right-handed rotation about a coordinate axis.
pub fn rot(axis: Axis, a: f64) -> Mat3 {
    match axis {
        Axis::X => rot_x(a),
        Axis::Y => rot_y(a),
        Axis::Z => rot_z(a),
    }
}

/// The paper's eq. 1 in closed form: `Rz(tz) Ry(ty) Rx(tx)`.
#[inline]
pub fn rpy(tx: f64, ty: f64, tz: f64) -> Mat3 {
    // All three sines and cosines at once (to about an ulp of `f64::sin_cos`); the fourth lane
    // pads the batch to two SIMD pairs.
    let ([s1, s2, s3, _], [c1, c2, c3, _]) = sin_cos_n([tx, ty, tz, 0.0]);
    rpy_from([s1, s2, s3], [c1, c2, c3])
}

/// [`rpy`] from the sines and cosines of `(tx, ty, tz)`.
#[inline]
pub(crate) fn rpy_from([s1, s2, s3]: [f64; 3], [c1, c2, c3]: [f64; 3]) -> Mat3 {
    Mat3::new(
        c3 * c2,
        c3 * s2 * s1 - s3 * c1,
        c3 * s2 * c1 + s3 * s1,
        s3 * c2,
        s3 * s2 * s1 + c3 * c1,
        s3 * s2 * c1 - c3 * s1,
        -s2,
        c2 * s1,
        c2 * c1,
    )
}

/// Decompose `m = Rz(tz) Ry(ty) Rx(tx)` into `(tx, ty, tz)`, `ty` in `[-pi/2, pi/2]`.
///
/// `tx` comes from the last row; `tz` and `ty` are then solved from `m Rx(tx)^T`, which makes
/// the result reproduce `m` to rounding for every `tx`, including at gimbal lock
/// (`cos ty = 0`), where `tx` is free and `tx_hint` is used for it.
pub fn rpy_decompose_hint(m: &Mat3, tx_hint: f64) -> [f64; 3] {
    rpy_arguments(m, tx_hint).angles()
}

/// What a decomposition needs of the matrix: the three `atan2(y, x)` arguments whose angles
/// are `(tx, ty, tz)` (but for `tx` at gimbal lock), so that many decompositions can share
/// one vectorised pass of `atan2` (`simd::atan2_into`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct EulerArguments {
    /// The `y` arguments of `tx`, `ty`, `tz`.
    pub y: [f64; 3],
    /// The `x` arguments.
    pub x: [f64; 3],
    /// At gimbal lock, the (free) value of `tx`.
    locked: Option<f64>,
}

impl EulerArguments {
    /// At gimbal lock, the value `tx` takes instead of its `atan2`.
    #[inline]
    pub(crate) fn locked(&self) -> Option<f64> {
        self.locked
    }

    /// Lane `l` of [`rpy_arguments_lanes`] (a lane it computed `fast`).
    #[inline(always)]
    pub(crate) fn lane<const N: usize>(
        y: &[[f64; N]; 3],
        x: &[[f64; N]; 3],
        l: usize,
    ) -> EulerArguments {
        EulerArguments {
            y: [y[0][l], y[1][l], y[2][l]],
            x: [x[0][l], x[1][l], x[2][l]],
            locked: None,
        }
    }

    /// The `atan2` of each argument pair (raw: gimbal lock not applied).
    #[inline]
    fn atan(&self) -> [f64; 3] {
        [
            math::atan2(self.y[0], self.x[0]),
            math::atan2(self.y[1], self.x[1]),
            math::atan2(self.y[2], self.x[2]),
        ]
    }

    /// The x-y-z angles `(tx, ty, tz)` (gimbal lock applied).
    #[inline]
    fn angles(&self) -> [f64; 3] {
        let tx = match self.locked {
            Some(t) => t,
            None => math::atan2(self.y[0], self.x[0]),
        };
        [
            tx,
            math::atan2(self.y[1], self.x[1]),
            math::atan2(self.y[2], self.x[2]),
        ]
    }
}

/// The arguments of [`rpy_decompose_hint`].
#[inline(always)]
fn rpy_arguments(m: &Mat3, tx_hint: f64) -> EulerArguments {
    let (m21, m22) = (m[(2, 1)], m[(2, 2)]);
    let cy = math::hypot(m21, m22);
    // (sin tx, cos tx) straight from the row (to rounding the same as from tx).
    let (locked, s1, c1) = if cy > 4.0 * f64::EPSILON {
        (None, m21 / cy, m22 / cy)
    } else {
        let (s1, c1) = math::sin_cos(tx_hint);
        (Some(tx_hint), s1, c1)
    };
    EulerArguments {
        y: [m21, -m[(2, 0)], s1 * m[(0, 2)] - c1 * m[(0, 1)]],
        x: [
            m22,
            c1 * m[(2, 2)] + s1 * m[(2, 1)],
            c1 * m[(1, 1)] - s1 * m[(1, 2)],
        ],
        locked,
    }
}

/// [`rpy_arguments`] of `N` matrices at once, lane by lane with the same operations (so the
/// same bits): `m[3 r + c][l]` is entry `(r, c)` of matrix `l`. `fast[l]` says whether lane
/// `l` took [`rpy_arguments`]' common branches (`hypot` of the last row's `(m21, m22)` from
/// its square in the normal range, and not at gimbal lock); the values of the other lanes are
/// meaningless (their matrices go through [`ActivationOrder::near_arguments`] one by one).
#[inline(always)]
pub(crate) fn rpy_arguments_lanes<const N: usize>(
    m: &[[f64; N]; 9],
) -> ([[f64; N]; 3], [[f64; N]; 3], [bool; N]) {
    let (mut y, mut x, mut fast) = ([[0.0; N]; 3], [[0.0; N]; 3], [false; N]);
    for l in 0..N {
        let (m21, m22) = (m[7][l], m[8][l]);
        // `math::hypot`'s common branch, and not at gimbal lock.
        let h2 = m21 * m21 + m22 * m22;
        let cy = h2.sqrt();
        fast[l] = (h2 > 1e-290) & (h2 < 1e290) & (cy > 4.0 * f64::EPSILON);
        let (s1, c1) = (m21 / cy, m22 / cy);
        y[0][l] = m21;
        y[1][l] = -m[6][l];
        y[2][l] = s1 * m[2][l] - c1 * m[1][l];
        x[0][l] = m22;
        x[1][l] = c1 * m22 + s1 * m21;
        x[2][l] = c1 * m[4][l] - s1 * m[5][l];
    }
    (y, x, fast)
}

/// [`rpy_decompose_hint`] with `tx = 0` at gimbal lock.
pub fn rpy_decompose(m: &Mat3) -> [f64; 3] {
    rpy_decompose_hint(m, 0.0)
}

/// The order in which an actuator applies its three activation angles.
///
/// Angles are always stored per axis as `(tx, ty, tz)`; the order only decides how they
/// compose. The default is the paper's x-y-z.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ActivationOrder {
    axes: [Axis; 3],
}

impl Default for ActivationOrder {
    fn default() -> Self {
        ActivationOrder::XYZ
    }
}

impl ActivationOrder {
    /// The paper's x-y-z sequence: `A = Rz(tz) Ry(ty) Rx(tx)`.
    pub const XYZ: ActivationOrder = ActivationOrder {
        axes: [Axis::X, Axis::Y, Axis::Z],
    };

    /// An order from its three axes, first applied first; they must all differ.
    pub fn new(axes: [Axis; 3]) -> Result<Self> {
        if axes[0] == axes[1] || axes[1] == axes[2] || axes[0] == axes[2] {
            let s: String = axes.iter().map(|a| a.letter()).collect();
            return Err(Error::InvalidOrder(s));
        }
        Ok(ActivationOrder { axes })
    }

    /// The axes, first applied first.
    pub fn axes(&self) -> [Axis; 3] {
        self.axes
    }

    /// Whether this is the default x-y-z order (which has a closed-form fast path).
    #[inline]
    pub fn is_xyz(&self) -> bool {
        // (The derived comparison of the arrays is a slice comparison, not two byte tests; the
        // third axis follows from the first two.)
        matches!(self.axes, [Axis::X, Axis::Y, _])
    }

    /// `true` for the cyclic orders xyz, yzx, zxy.
    fn is_even(&self) -> bool {
        (self.axes[1].index() + 3 - self.axes[0].index()) % 3 == 1
    }

    /// The activation matrix `A = R_c(t_c) R_b(t_b) R_a(t_a)` for angles `(tx, ty, tz)`.
    #[inline]
    pub fn matrix(&self, t: &[f64; 3]) -> Mat3 {
        if self.is_xyz() {
            return rpy(t[0], t[1], t[2]);
        }
        self.matrix_general(t)
    }

    /// [`matrix`](Self::matrix) for any order, kept out of line so that the x-y-z fast path
    /// stays small enough to inline into the FK loop.
    #[inline(never)]
    fn matrix_general(&self, t: &[f64; 3]) -> Mat3 {
        let [a, b, c] = self.axes;
        rot(c, t[c.index()]) * rot(b, t[b.index()]) * rot(a, t[a.index()])
    }

    /// Signed permutation `Q` (a proper rotation) with `Q R_a(t) Q^T = R_x(sign t)` and so on
    /// for b -> y and c -> z; `sign` is -1 for odd orders.
    fn relabel(&self) -> (Mat3, f64) {
        let sign = if self.is_even() { 1.0 } else { -1.0 };
        let mut q = Mat3::zeros();
        for (target, axis) in self.axes.iter().enumerate() {
            q[(target, axis.index())] = sign;
        }
        (q, sign)
    }

    /// Activation angles `(tx, ty, tz)` with `matrix(angles) == m`, the middle angle in
    /// `[-pi/2, pi/2]`, the others in `(-pi, pi]`; at gimbal lock the first angle is 0.
    pub fn decompose(&self, m: &Mat3) -> [f64; 3] {
        self.decompose_hint(m, 0.0)
    }

    /// Like [`decompose`](Self::decompose), with `first` used for the (free) first angle of the
    /// order at gimbal lock.
    fn decompose_hint(&self, m: &Mat3, first: f64) -> [f64; 3] {
        let args = self.arguments(m, first);
        self.relabel_back(args.angles())
    }

    /// The `atan2` arguments of the x-y-z decomposition of `m` relabelled to this order
    /// (the identity for x-y-z), `first` the free first angle at gimbal lock.
    #[inline(always)]
    fn arguments(&self, m: &Mat3, first: f64) -> EulerArguments {
        if self.is_xyz() {
            return rpy_arguments(m, first);
        }
        self.relabelled_arguments(m, first)
    }

    #[inline(never)]
    fn relabelled_arguments(&self, m: &Mat3, first: f64) -> EulerArguments {
        let (q, sign) = self.relabel();
        rpy_arguments(&(q * m * q.transpose()), sign * first)
    }

    /// Angles per axis from the x-y-z angles `d` of the relabelled matrix.
    #[inline]
    fn relabel_back(&self, d: [f64; 3]) -> [f64; 3] {
        if self.is_xyz() {
            return d;
        }
        let sign = if self.is_even() { 1.0 } else { -1.0 };
        let mut t = [0.0; 3];
        for (k, axis) in self.axes.iter().enumerate() {
            t[axis.index()] = sign * d[k];
        }
        t
    }

    /// The activation angles of `m` nearest to `reference`: of the two Euler solutions, each
    /// angle shifted by whole turns towards `reference`, the one at the smaller squared
    /// distance. Keeps trajectories continuous through `|t_mid| = pi/2` and across `+-pi`.
    pub fn decompose_near(&self, m: &Mat3, reference: &[f64; 3]) -> [f64; 3] {
        self.near_of(&self.near_arguments(m, reference), reference)
    }

    /// [`decompose_near`](Self::decompose_near) from its arguments (scalar `atan2`).
    #[inline]
    pub(crate) fn near_of(&self, args: &EulerArguments, reference: &[f64; 3]) -> [f64; 3] {
        self.near_from(args.locked, args.atan(), reference)
    }

    /// The `atan2` arguments of [`decompose_near`](Self::decompose_near).
    #[inline(always)]
    pub(crate) fn near_arguments(&self, m: &Mat3, reference: &[f64; 3]) -> EulerArguments {
        let first = reference[self.axes[0].index()];
        // The free angle at gimbal lock: the reference's, unless that is too large to keep.
        let first = if first.abs() <= MAX_UNWRAPPED_ANGLE {
            first
        } else {
            wrap(first)
        };
        self.arguments(m, first)
    }

    /// [`decompose_near`](Self::decompose_near) from the `atan2` of its arguments and their
    /// [`EulerArguments::locked`] (applied here).
    #[inline(always)]
    pub(crate) fn near_from(
        &self,
        locked: Option<f64>,
        atan: [f64; 3],
        reference: &[f64; 3],
    ) -> [f64; 3] {
        let d = [locked.unwrap_or(atan[0]), atan[1], atan[2]];
        if self.is_xyz() {
            // The branch-free form (the choice of solution as a select, not a branch that
            // random angles mispredict), bit for bit the same.
            let lane = |v: [f64; 3]| v.map(|x| [x]);
            if let Some(t) = Self::near_from_xyz(&lane(d), &lane(*reference)) {
                return t.map(|[x]| x);
            }
        }
        // The second solution unwrapped directly (wrapping it first would change nothing but
        // rounding: `unwrap_near` shifts by whole turns anyway).
        let (principal, alternate) = if self.is_xyz() {
            (d, [d[0] + PI, PI - d[1], d[2] + PI])
        } else {
            self.relabelled_solutions(d)
        };
        let (a, da) = near3(&principal, reference);
        let (b, db) = near3(&alternate, reference);
        if db < da { b } else { a }
    }

    /// [`near_from`](Self::near_from) of `N` decompositions of the x-y-z order at once, lane
    /// by lane with the same operations (so the same bits): `d[k][l]` is angle `k` of
    /// decomposition `l` (gimbal lock already applied), `reference[k][l]` its reference. `None`
    /// if a lane is near [`MAX_UNWRAPPED_ANGLE`] (then [`near_from`](Self::near_from) per
    /// decomposition). Written over whole arrays so that it vectorises: one decomposition
    /// at a time, each a short chain of dependent scalars, cost a geometric step a fifth of
    /// its time.
    #[inline(always)]
    pub(crate) fn near_from_xyz<const N: usize>(
        d: &[[f64; N]; 3],
        reference: &[[f64; N]; 3],
    ) -> Option<[[f64; N]; 3]> {
        // (Loops, not `map`, `fold` or `array::from_fn` with closures, so that everything is
        // inlined into the SIMD-dispatched clone.)
        let mut alternate = [[0.0; N]; 3];
        for l in 0..N {
            alternate[0][l] = d[0][l] + PI;
            alternate[1][l] = PI - d[1][l];
            alternate[2][l] = d[2][l] + PI;
        }
        let mut ok = true;
        for k in 0..3 {
            for l in 0..N {
                ok &= unclamped(d[k][l], reference[k][l])
                    & unclamped(alternate[k][l], reference[k][l]);
            }
        }
        if !ok {
            return None;
        }
        let (a, da) = near3_lanes(d, reference);
        let (b, db) = near3_lanes(&alternate, reference);
        let mut out = a;
        for k in 0..3 {
            for l in 0..N {
                if db[l] < da[l] {
                    out[k][l] = b[k][l];
                }
            }
        }
        Some(out)
    }

    /// Both Euler solutions per axis from the x-y-z angles `d` of the relabelled matrix.
    #[inline(never)]
    fn relabelled_solutions(&self, d: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        let principal = self.relabel_back(d);
        let (a, b, c) = (
            self.axes[0].index(),
            self.axes[1].index(),
            self.axes[2].index(),
        );
        let mut alternate = principal;
        alternate[a] += PI;
        alternate[b] = PI - principal[b];
        alternate[c] += PI;
        (principal, alternate)
    }

    /// The second Euler solution of the same rotation: `(a+pi, pi-b, c+pi)` along the order
    /// (first, middle and last angle), wrapped to `(-pi, pi]`.
    pub fn alternate(&self, t: &[f64; 3]) -> [f64; 3] {
        let [a, b, c] = self.axes;
        let mut out = *t;
        out[a.index()] = wrap(t[a.index()] + PI);
        out[b.index()] = wrap(PI - t[b.index()]);
        out[c.index()] = wrap(t[c.index()] + PI);
        out
    }
}

impl FromStr for ActivationOrder {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        let lower = s.to_ascii_lowercase();
        let mut axes = [Axis::X; 3];
        let chars: Vec<char> = lower.chars().collect();
        if chars.len() != 3 {
            return Err(Error::InvalidOrder(s.to_string()));
        }
        for (slot, ch) in axes.iter_mut().zip(chars) {
            *slot = match ch {
                'x' => Axis::X,
                'y' => Axis::Y,
                'z' => Axis::Z,
                _ => return Err(Error::InvalidOrder(s.to_string())),
            };
        }
        ActivationOrder::new(axes).map_err(|_| Error::InvalidOrder(s.to_string()))
    }
}

impl fmt::Display for ActivationOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for a in self.axes {
            write!(f, "{}", a.letter())?;
        }
        Ok(())
    }
}

/// Wrap an angle to `(-pi, pi]`.
pub fn wrap(a: f64) -> f64 {
    let w = a - TAU * math::round(a / TAU);
    if w <= -PI { w + TAU } else { w }
}

/// Largest magnitude (radians, about 160,000 turns) to which [`unwrap_near`] shifts an angle
/// by whole turns: beyond it `a + 2 pi k` is no longer the same rotation as `a` to 1e-10
/// (`2 pi` is not exact in `f64`, and the spacing of `f64` near `1e6` is about 1e-10).
pub const MAX_UNWRAPPED_ANGLE: f64 = 1e6;

/// `a + 2 pi k` for the integer `k` that brings it nearest to `reference`, among the
/// representatives no larger than [`MAX_UNWRAPPED_ANGLE`] in magnitude (an `a` already
/// beyond it is returned unchanged). When `reference` is exactly half a turn from two
/// representatives, both are as near: the even `k` is taken.
#[inline]
pub fn unwrap_near(a: f64, reference: f64) -> f64 {
    if unclamped(a, reference) {
        return a + TAU * nearest_turns(reference - a);
    }
    let turns = math::round_ties_even((reference - a) * (1.0 / TAU));
    let max_turns = math::floor((MAX_UNWRAPPED_ANGLE - a.abs()) / TAU).max(0.0);
    a + TAU * turns.clamp(-max_turns, max_turns)
}

/// `t` unwrapped towards `reference` ([`unwrap_near`] of each angle) and its squared distance
/// from it, with one test for the common case (the Euler decompositions of every geometric
/// step).
#[inline(always)]
fn near3(t: &[f64; 3], r: &[f64; 3]) -> ([f64; 3], f64) {
    let out = if unclamped(t[0], r[0]) & unclamped(t[1], r[1]) & unclamped(t[2], r[2]) {
        [
            t[0] + TAU * nearest_turns(r[0] - t[0]),
            t[1] + TAU * nearest_turns(r[1] - t[1]),
            t[2] + TAU * nearest_turns(r[2] - t[2]),
        ]
    } else {
        unwrap_near3_clamped(t, r)
    };
    let d = [out[0] - r[0], out[1] - r[1], out[2] - r[2]];
    (out, d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
}

/// [`near3`] of `N` lanes (`t[k][l]` angle `k` of lane `l`), the clamp known not to bite.
/// (A function, not a closure, so that it is inlined into the SIMD-dispatched clone.)
#[inline(always)]
fn near3_lanes<const N: usize>(t: &[[f64; N]; 3], r: &[[f64; N]; 3]) -> ([[f64; N]; 3], [f64; N]) {
    let mut out = [[0.0; N]; 3];
    let mut dist = [0.0; N];
    for l in 0..N {
        let mut e = [0.0; 3];
        for k in 0..3 {
            out[k][l] = t[k][l] + TAU * nearest_turns(r[k][l] - t[k][l]);
            e[k] = out[k][l] - r[k][l];
        }
        dist[l] = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    }
    (out, dist)
}

/// [`unwrap_near`] of three angles, out of line (angles near the clamp are rare).
#[cold]
#[inline(never)]
fn unwrap_near3_clamped(t: &[f64; 3], r: &[f64; 3]) -> [f64; 3] {
    [
        unwrap_near(t[0], r[0]),
        unwrap_near(t[1], r[1]),
        unwrap_near(t[2], r[2]),
    ]
}

/// Whether [`unwrap_near`]'s clamp cannot bite: the nearest representative moves `a` by at
/// most |reference - a| + pi, so it stays within MAX_UNWRAPPED_ANGLE when this holds (and
/// the turn count is then far below 2^51).
#[inline(always)]
fn unclamped(a: f64, reference: f64) -> bool {
    reference.abs() + 2.0 * a.abs() + 4.0 <= MAX_UNWRAPPED_ANGLE
}

/// The whole number of turns nearest to `d` (ties to even), for `|d| / 2 pi < 2^51`: adding
/// and subtracting 1.5 * 2^52 rounds to an integer.
#[inline(always)]
fn nearest_turns(d: f64) -> f64 {
    const SHIFT: f64 = 6755399441055744.0; // 1.5 * 2^52
    (d * (1.0 / TAU) + SHIFT) - SHIFT
}

/// Rotation angle in `[0, pi]` of a rotation matrix (from its trace, clamped).
pub fn rotation_angle(m: &Mat3) -> f64 {
    ((m.trace() - 1.0) * 0.5).clamp(-1.0, 1.0).acos()
}

#[cfg(test)]
mod tests {
    use super::*;

    const ORDERS: [&str; 6] = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"];

    fn close(a: &Mat3, b: &Mat3, tol: f64) -> bool {
        (a - b).abs().max() < tol
    }

    /// `near_from_xyz` (and so `near_from`, which uses it for x-y-z) is the scalar unwrapping
    /// of both solutions, the nearer kept, lane by lane bit for bit (either solution chosen,
    /// references far off), and `None` when a lane is near the clamp.
    #[test]
    fn near_from_xyz_is_near_from_per_lane() {
        use crate::math::tests::uniform;
        let order: ActivationOrder = "xyz".parse().unwrap();
        let mut state = 29;
        for scale in [0.1, 4.0, 100.0, 1e5] {
            for _ in 0..2000 {
                let mut u = |lo: f64, hi: f64| uniform(&mut state, lo, hi);
                let d: [[f64; 8]; 3] = std::array::from_fn(|_| std::array::from_fn(|_| u(-PI, PI)));
                let r: [[f64; 8]; 3] =
                    std::array::from_fn(|_| std::array::from_fn(|_| u(-scale, scale)));
                let lanes = ActivationOrder::near_from_xyz(&d, &r).expect("far from the clamp");
                for l in 0..8 {
                    let (t, p) = ([d[0][l], d[1][l], d[2][l]], [r[0][l], r[1][l], r[2][l]]);
                    // The scalar reference: both solutions unwrapped, the nearer kept.
                    let (a, da) = near3(&t, &p);
                    let (b, db) = near3(&[t[0] + PI, PI - t[1], t[2] + PI], &p);
                    let one = if db < da { b } else { a };
                    assert_eq!(order.near_from(None, t, &p), one);
                    for k in 0..3 {
                        assert_eq!(lanes[k][l].to_bits(), one[k].to_bits(), "{d:?} {r:?}");
                    }
                }
            }
        }
        // A reference near the clamp in any lane and angle: no lane result.
        for l in [0, 3, 7] {
            for k in 0..3 {
                let mut r = [[0.5; 8]; 3];
                r[k][l] = MAX_UNWRAPPED_ANGLE - 1.0;
                assert!(ActivationOrder::near_from_xyz(&[[0.1; 8]; 3], &r).is_none());
            }
        }
    }

    /// `rpy_arguments_lanes` is `rpy_arguments` lane by lane, bit for bit, wherever it says
    /// `fast`, and says so for every ordinary matrix but never at gimbal lock: random
    /// rotations beside ones at and near `ty = +-pi/2` (where the last row's `(m21, m22)` is
    /// tiny, zero, or below the normal range of its square).
    #[test]
    fn rpy_arguments_lanes_are_rpy_arguments() {
        use crate::math::tests::uniform;
        let mut state = 41;
        let (mut fast_lanes, mut locked_lanes) = (0, 0);
        for trial in 0..3000 {
            let mut u = |lo: f64, hi: f64| uniform(&mut state, lo, hi);
            let mats: [Mat3; 8] = std::array::from_fn(|l| {
                let ty = match (trial + l) % 4 {
                    0 => PI / 2.0,
                    1 => -PI / 2.0 + [0.0, 1e-17, 1e-15, 1e-9, 1e-150][(trial / 4 + l) % 5],
                    _ => u(-PI, PI),
                };
                let mut m = rpy(u(-PI, PI), ty, u(-PI, PI));
                if (trial + l) % 9 == 0 {
                    // At exact gimbal lock, and with a subnormal square.
                    (m[(2, 1)], m[(2, 2)]) = ([0.0, 1e-160][trial % 2], 0.0);
                }
                m
            });
            let mut lanes = [[0.0; 8]; 9];
            for (l, m) in mats.iter().enumerate() {
                for e in 0..9 {
                    lanes[e][l] = m[(e / 3, e % 3)];
                }
            }
            let (y, x, fast) = rpy_arguments_lanes(&lanes);
            for (l, m) in mats.iter().enumerate() {
                let hint = u(-PI, PI);
                let one = rpy_arguments(m, hint);
                if one.locked.is_some() {
                    locked_lanes += 1;
                    assert!(!fast[l], "{m}");
                }
                if fast[l] {
                    fast_lanes += 1;
                    let lane = EulerArguments::lane(&y, &x, l);
                    assert!(lane.locked.is_none());
                    for k in 0..3 {
                        assert_eq!(lane.y[k].to_bits(), one.y[k].to_bits(), "{m}");
                        assert_eq!(lane.x[k].to_bits(), one.x[k].to_bits(), "{m}");
                    }
                } else {
                    let h2 = m[(2, 1)].powi(2) + m[(2, 2)].powi(2);
                    assert!(one.locked.is_some() || h2 <= 1e-290, "{m}");
                }
            }
        }
        assert!(
            fast_lanes > 10_000 && locked_lanes > 1000,
            "{fast_lanes} {locked_lanes}"
        );
    }

    #[test]
    fn rpy_closed_form_is_product() {
        let (tx, ty, tz) = (0.3, -1.1, 2.5);
        assert!(close(
            &rpy(tx, ty, tz),
            &(rot_z(tz) * rot_y(ty) * rot_x(tx)),
            1e-15
        ));
    }

    #[test]
    fn elementary_rotations_match_definition() {
        let a: f64 = 0.7;
        let (s, c) = a.sin_cos();
        assert_eq!(rot_x(a), Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c));
        assert_eq!(rot_y(a), Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c));
        assert_eq!(rot_z(a), Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0));
    }

    #[test]
    fn every_order_decomposes_and_recomposes() {
        for name in ORDERS {
            let order: ActivationOrder = name.parse().unwrap();
            let [a, b, c] = order.axes();
            for t in [[0.3, -0.4, 1.2], [2.9, 1.0, -3.0], [-1.0, 0.2, 0.1]] {
                let m = order.matrix(&t);
                let by_hand = rot(c, t[c.index()]) * rot(b, t[b.index()]) * rot(a, t[a.index()]);
                assert!(close(&m, &by_hand, 1e-15));
                let d = order.decompose(&m);
                assert!(close(&order.matrix(&d), &m, 1e-14), "{name} {t:?} -> {d:?}");
                let alt = order.alternate(&d);
                assert!(close(&order.matrix(&alt), &m, 1e-14), "{name} alt");
            }
        }
    }

    #[test]
    fn gimbal_lock_reproduces_rotation() {
        for name in ORDERS {
            let order: ActivationOrder = name.parse().unwrap();
            let mid = order.axes()[1].index();
            for sign in [1.0, -1.0] {
                let mut t = [0.4, 0.4, 0.4];
                t[mid] = sign * std::f64::consts::FRAC_PI_2;
                let m = order.matrix(&t);
                let d = order.decompose(&m);
                assert!(close(&order.matrix(&d), &m, 1e-14), "{name} {d:?}");
                assert!(d.iter().all(|v| v.is_finite()));
            }
        }
    }

    #[test]
    fn parse_rejects_bad_orders() {
        for bad in ["xxy", "xy", "abc", "xyzx", ""] {
            assert!(bad.parse::<ActivationOrder>().is_err(), "{bad}");
        }
        assert_eq!("ZyX".parse::<ActivationOrder>().unwrap().to_string(), "zyx");
    }

    #[test]
    fn wrap_and_unwrap() {
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-15);
        assert!((wrap(-PI) - PI).abs() < 1e-15);
        assert!((unwrap_near(0.1, 6.3) - (0.1 + TAU)).abs() < 1e-15);
    }
}

//! Step II of the default method: every link turned onto its direction, with a chosen roll.
//!
//! A link's direction fixes two of its actuator's three angles; the turn of the link about
//! its own kinematic line (its *roll*, for a curved link about the chord) moves no link end,
//! and the child's rotation absorbs it (see "The free roll" in `docs/kinematics.md`). The
//! paper's correction `C R` fixes the roll implicitly by carrying the old one along; around a
//! closed path that accumulates, and the distal angles wind up. Here the roll is chosen, link
//! by link from the base, among the local rotations `R(psi) = S Rot(l, psi)` that point the
//! link's unit line `l` along its wanted direction `d` in the parent's frame, where
//! `S = swing(l -> d)` is the smallest rotation taking `l` onto `d` (the *rest roll*: a pure
//! function of the shape, equal to the identity for the straight, unbent link):
//!
//! * `psi` maximises `tr((S + K R_old)^T R(psi))` (`K = 1`): the rotation nearest
//!   to a blend of the rest roll and the start's rotation `R_old`, in closed form
//!   (`psi = atan2(beta, alpha)`, no search). The pull towards the rest roll keeps the roll
//!   from drifting over long or closed paths; the memory of the start keeps each step's turn
//!   small;
//! * when the resulting activation angles break the link's angle limits, the roll nearest to
//!   that choice whose angles fit is taken instead (a scan of the circle, then bisection
//!   towards the unconstrained choice);
//! * the angles are the activation-order decomposition of the rotation (of its transpose for
//!   an inverse action) nearest to the start's angles: of the two Euler solutions, whole turns
//!   shifted towards the start, or into the limits.
//!
//! The rotation that an actuator's ball really makes between the start and the answer,
//! `R_old^T R`, is then as small as the rule allows, and every angle is a continuous function
//! of the goal along a path (while no link bends by 90 degrees about the axis where its
//! activation order locks; the gimbal lock of the decomposition is the only place it can jump,
//! and the measured continuity of the feasibility benchmark shows where).
//!
//! The correction table that a solve returns keeps the paper's meaning for the change of
//! direction: for each link, the `(fx, fy, S)` of the paper's step from the start's rotation
//! to the new direction (S = 1 whenever it has a root, the root of the smaller rotation), and
//! [`Correction::roll`] the turn about the link's line applied after it: `R = C R_old Rot(l,
//! roll)` for a direct action, `R = R_old C^T Rot(l, roll)` for an inverse one.

use std::f64::consts::{PI, TAU};

use crate::geometric::{Correction, Sequence, correction_onto};
use crate::math;
use crate::model::rotation::Mat3;
use crate::model::{Action, Robot, Vec3};
use crate::simd::{self, Isa};

/// Weight of the start's rotation against the rest roll in the choice of the roll.
pub(crate) const ROLL_MEMORY: f64 = 1.0;

/// Samples of the roll circle scanned when the chosen roll breaks an angle limit.
const SCAN: usize = 48;

/// The smallest rotation taking the unit vector `l` onto the unit vector `d`. Past a
/// quarter-turn it is composed of a half turn about its own axis (taking `l` to `-l`) and the
/// short swing from `-l` to `d`, which keeps it exact to rounding up to the fold `d = -l`
/// (where the axis is any perpendicular of `l`).
#[inline(always)]
pub(crate) fn swing(l: &Vec3, d: &Vec3) -> Mat3 {
    let c = l.dot(d);
    if c >= -0.5 {
        return short_swing(l, d, c);
    }
    let v = l.cross(d);
    let vn = v.norm();
    let p = if vn > 1e-150 {
        v / vn
    } else {
        crate::ik::fabrik::perpendicular(l)
    };
    // Rot(p, pi) = 2 p p^T - I.
    short_swing(&-l, d, -c) * (p * p.transpose() * 2.0 - Mat3::identity())
}

/// [`swing`] for `l . d = c >= -1/2` (Rodrigues with `|l x d| = sin`, `c = cos`).
#[inline(always)]
fn short_swing(l: &Vec3, d: &Vec3, c: f64) -> Mat3 {
    let v = l.cross(d);
    let k = v.cross_matrix();
    Mat3::identity() + k + k * k * (1.0 / (1.0 + c))
}

/// Rotation by `(cos, sin)` of an angle about the unit axis `l` (Rodrigues).
#[inline]
fn about(l: &Vec3, cos: f64, sin: f64) -> Mat3 {
    Mat3::identity() * cos + l.cross_matrix() * sin + l * l.transpose() * (1.0 - cos)
}

/// The angle of `w`, a rotation about the unit axis `l`, signed about `l`.
#[inline]
fn angle_about(w: &Mat3, l: &Vec3) -> f64 {
    let axial = Vec3::new(
        w[(2, 1)] - w[(1, 2)],
        w[(0, 2)] - w[(2, 0)],
        w[(1, 0)] - w[(0, 1)],
    );
    math::atan2(0.5 * axial.dot(l), 0.5 * (w.trace() - 1.0))
}

/// [`correction_onto`] as a [`Correction`] (angles in `(-pi, pi]`, no roll) and its matrix.
#[cfg(test)]
pub(crate) fn turn_onto(a: &Vec3, b: &Vec3) -> (Correction, Mat3) {
    let (sequence, [(cx, sx), (cy, sy)], matrix) = correction_onto(a, b);
    let correction = Correction {
        fx: math::atan2(sx, cx),
        fy: math::atan2(sy, cy),
        sequence,
        roll: 0.0,
    };
    (correction, matrix)
}

/// How far the angles `t` lie outside `lims` (0 inside, with the measurement's `1e-9`).
#[inline]
fn excess(t: &[f64; 3], lims: &[[f64; 2]; 3]) -> f64 {
    let mut e = 0.0f64;
    for (t, [lo, hi]) in t.iter().zip(lims) {
        e = e.max(lo - 1e-10 - t).max(t - hi - 1e-10);
    }
    e
}

/// `t` with each angle shifted by whole turns into `lims` where that brings it inside.
#[inline]
fn into_limits(mut t: [f64; 3], lims: &[[f64; 2]; 3]) -> [f64; 3] {
    for (t, [lo, hi]) in t.iter_mut().zip(lims) {
        if *t < *lo {
            let k = ((*lo - *t) / TAU).ceil();
            if *t + k * TAU <= *hi {
                *t += k * TAU;
            }
        } else if *t > *hi {
            let k = ((*t - *hi) / TAU).ceil();
            if *t - k * TAU >= *lo {
                *t -= k * TAU;
            }
        }
    }
    t
}

/// Per-link scratch of a placement: the `atan2` arguments of every activation angle it
/// outputs, evaluated in one vectorised pass.
#[derive(Debug, Clone, Default)]
pub(crate) struct PlaceScratch {
    y: Vec<f64>,
    x: Vec<f64>,
    atan: Vec<f64>,
    /// Per link: the decomposition's free angle at gimbal lock, or the final angles when the
    /// link's angle limits made them be decided at once.
    locked: Vec<Option<f64>>,
    decided: Vec<Option<[f64; 3]>>,
    /// [`Robot::tabulate`]'s: sines and cosines of a step's angles, the old and new local
    /// rotations, the sequences.
    sines: Vec<f64>,
    cosines: Vec<f64>,
    old: Vec<Mat3>,
    new: Vec<Mat3>,
    sequences: Vec<Sequence>,
}

/// `atan2` arguments per link (the three activation angles).
const ARGS: usize = 3;

/// [`Robot::place_links`] as work for [`simd::dispatch`].
struct Place<'a> {
    robot: &'a Robot,
    start: &'a [[f64; 3]],
    start_locals: &'a [Mat3],
    directions: &'a [Vec3],
    /// The activation angles written, a row per link.
    out: &'a mut [[f64; 3]],
    scratch: &'a mut PlaceScratch,
}

impl simd::Kernel for Place<'_> {
    type Output = ();
    #[inline(always)]
    fn run<S: Isa>(self, simd: S) {
        let Place {
            robot,
            start,
            start_locals,
            directions,
            out,
            scratch: sc,
        } = self;
        let n = robot.len();
        sc.size(n);
        // The parent's frame, and the link's direction in it.
        let mut frame = Mat3::identity();
        let mut direction = directions.first().copied().unwrap_or_else(Vec3::z);
        for (i, link) in robot.links().iter().enumerate() {
            let l = unit_line(link);
            // Renormalised (each rotation is orthonormal only to rounding, and the chain of
            // them would carry the error on): `|d|^2 = 1 + e` with `e` of a few roundings, so
            // one Newton step of `1 / sqrt` from 1 is exact to rounding.
            debug_assert!(
                (direction.norm_squared() - 1.0).abs() < 1e-9,
                "{direction:?}"
            );
            let d = direction * (1.5 - 0.5 * direction.norm_squared());
            let local = chosen_roll(&l, &d, &start_locals[i], link.along_z());
            let local = settle(sc, robot, i, &l, &d, local, &start[i]);
            // (The last link's frame has no child to serve.)
            if i + 1 < n {
                frame = link.child_frame(&(frame * local));
                direction = frame.tr_mul(&directions[i + 1]);
            }
        }
        sc.finish(simd, robot, start, out);
    }
}

/// [`Robot::place_links`] of a planar shape from the neutral start (every link straight along
/// `z` without an end face, every start rotation the identity), as work for
/// [`simd::dispatch`]: each link's rest roll is the turn by its bend about the plane's normal,
/// in every frame of the chain (they all turn about it), so the rotations are written link by
/// link from consecutive directions, without the chain of frames.
struct PlacePlanar<'a> {
    robot: &'a Robot,
    start: &'a [[f64; 3]],
    directions: &'a [Vec3],
    /// The unit normal of the vertical plane the directions lie in.
    normal: Vec3,
    out: &'a mut [[f64; 3]],
    scratch: &'a mut PlaceScratch,
}

impl simd::Kernel for PlacePlanar<'_> {
    type Output = ();
    #[inline(always)]
    fn run<S: Isa>(self, simd: S) {
        let PlacePlanar {
            robot,
            start,
            directions,
            normal,
            out,
            scratch: sc,
        } = self;
        sc.size(robot.len());
        for (i, u) in directions.iter().enumerate().take(robot.len()) {
            // The bend from the parent's direction: `cos = u_{i-1} . u_i`, `sin = (u_{i-1} x
            // u_i) . normal`; `R = Rot(normal, bend)`, `d = R z`.
            let parent = if i == 0 { Vec3::z() } else { directions[i - 1] };
            let local = about(&normal, parent.dot(u), parent.cross(u).dot(&normal));
            let d = Vec3::from(local.column(2));
            settle(sc, robot, i, &Vec3::z(), &d, local, &start[i]);
        }
        sc.finish(simd, robot, start, out);
    }
}

impl PlaceScratch {
    /// Rows for `n` links.
    #[inline(always)]
    fn size(&mut self, n: usize) {
        for v in [&mut self.y, &mut self.x, &mut self.atan] {
            v.resize(ARGS * n, 0.0);
        }
        self.locked.resize(n, None);
        self.decided.resize(n, None);
    }

    /// The angles into `out`: those decided, and the others from the `atan2` of their
    /// arguments (one vectorised pass), near the start's.
    #[inline(always)]
    fn finish<S: Isa>(&mut self, simd: S, robot: &Robot, start: &[[f64; 3]], out: &mut [[f64; 3]]) {
        let order = robot.order();
        crate::simd::atan2_into(simd, &self.y, &self.x, &mut self.atan);
        for (i, reference) in start.iter().enumerate().take(robot.len()) {
            let a = &self.atan[ARGS * i..ARGS * i + ARGS];
            out[i] = match self.decided[i] {
                Some(t) => t,
                None => order.near_from(self.locked[i], [a[0], a[1], a[2]], reference),
            };
        }
    }
}

/// Link `i`'s angles from its local rotation `local` (its unit line `l` along the unit
/// direction `d` in its parent's frame), near `reference`: decided at once (into the
/// scratch's `decided`) inside the link's angle limits, with the roll nearest the choice
/// whose angles fit them; else their `atan2` arguments, for the vectorised pass. Returns the
/// rotation the angles make.
#[inline(always)]
fn settle(
    sc: &mut PlaceScratch,
    robot: &Robot,
    i: usize,
    l: &Vec3,
    d: &Vec3,
    mut local: Mat3,
    reference: &[f64; 3],
) -> Mat3 {
    let (link, order) = (&robot.links()[i], robot.order());
    sc.decided[i] = None;
    if let Some(lims) = link.angle_limits() {
        let t = order.decompose_near(&link.action().orient(&local), reference);
        let mut t = into_limits(t, lims);
        if excess(&t, lims) > 0.0 {
            let rest = swing(l, d);
            let psi = angle_about(&(rest.transpose() * local), l);
            let angles_at = |psi: f64| {
                let (s, c) = math::sin_cos(psi);
                let r = rest * about(l, c, s);
                let t = order.decompose_near(&link.action().orient(&r), reference);
                (r, into_limits(t, lims))
            };
            (local, t) = fit_roll(psi, angles_at, lims);
        }
        sc.decided[i] = Some(t);
    } else {
        let args = order.near_arguments(&link.action().orient(&local), reference);
        // (Rows of a fixed size: a copy of three numbers, not a call to `memcpy`.)
        sc.y.as_chunks_mut::<ARGS>().0[i] = args.y;
        sc.x.as_chunks_mut::<ARGS>().0[i] = args.x;
        sc.locked[i] = args.locked();
    }
    local
}

/// The unit kinematic line of a link (exactly `z` for a straight link).
#[inline(always)]
fn unit_line(link: &crate::Link) -> Vec3 {
    if link.along_z() {
        Vec3::z()
    } else {
        link.line() * (1.0 / link.length())
    }
}

/// The local rotation that points the unit line `l` along the unit `d` with the roll of the
/// [module docs](crate::ik::step_two), from the start's local rotation `old`; `along_z`: `l` is the
/// z axis (every straight link), for which the products reduce to columns.
#[inline(always)]
fn chosen_roll(l: &Vec3, d: &Vec3, old: &Mat3, along_z: bool) -> Mat3 {
    if along_z && d.z >= -0.5 {
        if *old == Mat3::identity() {
            // From the unturned link (the neutral start) the blend is symmetric about the
            // swing's plane: `beta = 0` and `alpha = 3 + d.z > 0`, the rest roll itself.
            return rest_roll_z(d);
        }
        return chosen_roll_z(d, old);
    }
    let c = l.dot(d);
    if c >= -0.5 {
        return chosen_roll_short(l, d, c, old);
    }
    let rest = swing(l, d);
    // The roll: psi maximising tr((rest + K old)^T rest Rot(l, psi)), with Q = rest^T old:
    // alpha = 2 + K (tr Q - l.Q l), beta = K (axial part of Q along l).
    let q = rest.transpose() * old;
    let alpha = 2.0 + ROLL_MEMORY * (q.trace() - l.dot(&(q * l)));
    let beta = ROLL_MEMORY
        * (l.x * (q[(2, 1)] - q[(1, 2)])
            + l.y * (q[(0, 2)] - q[(2, 0)])
            + l.z * (q[(1, 0)] - q[(0, 1)]));
    let (c, s) = unit_pair(alpha, beta);
    rest * about(l, c, s)
}

/// [`chosen_roll`] of a link bent by less than 120 degrees (`c = l.d >= -1/2`), without
/// products of matrices. The rest roll is `S = c I + K_v + f v v^T` (`v = l x d`, `f = 1 /
/// (1 + c)`, `K_x` the cross matrix of `x`); with `Q = S^T old`, `S l = d`, `S K_l = K_d S`,
/// `K_d K_v = v d^T` (as `d.v = 0`) and `tr(K_x^T M) = x . a(M)` (`a(M)` the axial vector of
/// `M - M^T`):
///
/// * `tr Q = c tr(old) + v . a(old) + f v.(old v)` and `l.Q l = d.(old l)`;
/// * the axial part of `Q` along `l` is `tr((K_d S)^T old) = c d . a(old) + v.(old d) + f (d x
///   v).(old v)`;
/// * `S Rot(l, psi) = cos psi S + sin psi K_d S + (1 - cos psi) d l^T`, with `K_d S = c K_d +
///   v d^T + f (d x v) v^T`.
///
/// Only `f` waits for a division, and the roll's angle does not wait for it.
#[inline(always)]
fn chosen_roll_short(l: &Vec3, d: &Vec3, c: f64, old: &Mat3) -> Mat3 {
    let v = l.cross(d);
    let f = 1.0 / (1.0 + c);
    let axial = Vec3::new(
        old[(2, 1)] - old[(1, 2)],
        old[(0, 2)] - old[(2, 0)],
        old[(1, 0)] - old[(0, 1)],
    );
    let (old_l, old_v, old_d) = (old * l, old * v, old * d);
    let dv = d.cross(&v);
    let alpha =
        2.0 + ROLL_MEMORY * (c * old.trace() + v.dot(&axial) - d.dot(&old_l) + f * v.dot(&old_v));
    let beta = ROLL_MEMORY * (c * d.dot(&axial) + v.dot(&old_d) + f * dv.dot(&old_v));
    let (cos, sin) = unit_pair(alpha, beta);
    let w = v * f;
    let rest = Mat3::identity() * c + v.cross_matrix() + w * v.transpose();
    let turned = d.cross_matrix() * c + v * d.transpose() + (dv * f) * v.transpose();
    rest * cos + turned * sin + (d * (1.0 - cos)) * l.transpose()
}

/// [`chosen_roll`] of a link along `z` bent by less than 120 degrees, written out: the rest
/// roll `swing(z, d) = I + K + K^2 / (1 + d.z)` (K the cross matrix of `z x d`) has columns
/// `r0 = (1 - f dx^2, -f dx dy, -dx)`, `r1 = (-f dx dy, 1 - f dy^2, -dy)` and `d`, with
/// `f = 1 / (1 + dz)`, and the roll's `alpha = 2 + K (r0.o0 + r1.o1)`, `beta = K (r1.o0 -
/// r0.o1)` (`o0`, `o1` the columns of `old`) are grouped as `p - f q`, so that only one
/// product waits for the division.
#[inline(always)]
fn chosen_roll_z(d: &Vec3, old: &Mat3) -> Mat3 {
    let (dx, dy, dz) = (d.x, d.y, d.z);
    let (o0, o1) = (old.column(0), old.column(1));
    let f = 1.0 / (1.0 + dz);
    let (xx, xy, yy) = (dx * dx, dx * dy, dy * dy);
    let p_alpha = o0.x + o1.y - dx * o0.z - dy * o1.z;
    let q_alpha = xx * o0.x + xy * (o0.y + o1.x) + yy * o1.y;
    let p_beta = o0.y - o1.x - dy * o0.z + dx * o1.z;
    let q_beta = xy * (o0.x - o1.y) + yy * o0.y - xx * o1.x;
    let alpha = 2.0 + ROLL_MEMORY * (p_alpha - f * q_alpha);
    let beta = ROLL_MEMORY * (p_beta - f * q_beta);
    let (c, s) = unit_pair(alpha, beta);
    let r0 = Vec3::new(1.0 - f * xx, -f * xy, -dx);
    let r1 = Vec3::new(-f * xy, 1.0 - f * yy, -dy);
    Mat3::from_columns(&[r0 * c + r1 * s, r1 * c - r0 * s, *d])
}

/// `swing(z, d)` of a `d` with `d.z >= -1/2`: the columns `r0`, `r1` and `d` of
/// [`chosen_roll_z`], unturned.
#[inline(always)]
fn rest_roll_z(d: &Vec3) -> Mat3 {
    let f = 1.0 / (1.0 + d.z);
    let r0 = Vec3::new(1.0 - f * d.x * d.x, -f * d.x * d.y, -d.x);
    let r1 = Vec3::new(-f * d.x * d.y, 1.0 - f * d.y * d.y, -d.y);
    Mat3::from_columns(&[r0, r1, *d])
}

/// `(alpha, beta) / |(alpha, beta)|`, `(1, 0)` for a pair of length zero (to rounding).
#[inline(always)]
fn unit_pair(alpha: f64, beta: f64) -> (f64, f64) {
    let h2 = alpha * alpha + beta * beta;
    if h2 > 1e-24 {
        let k = 1.0 / h2.sqrt();
        (alpha * k, beta * k)
    } else {
        (1.0, 0.0)
    }
}

/// The `(cos, sin)` arguments of the paper's correction from the local rotation `old` to the
/// direction `d` (unit, in the parent's frame) of a link with unit line `l` (`fx` and `fy`),
/// and of the roll about `l` that completes it to the new local rotation `local`.
#[inline(always)]
fn correction_args(
    action: Action,
    old: &Mat3,
    l: &Vec3,
    d: &Vec3,
    local: &Mat3,
) -> (Sequence, [(f64, f64); 2], (f64, f64)) {
    // The roll is the angle about l of W = A^T local, A the rotation before the roll: of its
    // trace and axial vector only, from columns (W_jk = A_j . local_k).
    let (sequence, [fx, fy], a) = match action {
        Action::Direct => {
            let (sequence, pairs, m) = correction_onto(&(old * l), d);
            (sequence, pairs, m * old)
        }
        Action::Inverse => {
            let (sequence, pairs, m) = correction_onto(&(old.transpose() * d), l);
            (sequence, pairs, old * m.transpose())
        }
    };
    let w = |j: usize, k: usize| a.column(j).dot(&local.column(k));
    let trace = a.component_mul(local).sum();
    let axial = Vec3::new(w(2, 1) - w(1, 2), w(0, 2) - w(2, 0), w(1, 0) - w(0, 1));
    (
        sequence,
        [fx, fy],
        (0.5 * (trace - 1.0), 0.5 * axial.dot(l)),
    )
}

impl Robot {
    /// Activation angles (into `out`) that point every link along `directions` (unit, base
    /// frame), the rolls chosen as in the [module docs](crate::ik::step_two), from the start's angles
    /// and local rotations (the measurement of the answer says whether they fit the limits). (The
    /// correction table is [`Robot::tabulate`]'s, from the angles alone.)
    pub(crate) fn place_links(
        &self,
        start: &[[f64; 3]],
        start_locals: &[Mat3],
        directions: &[Vec3],
        out: &mut [[f64; 3]],
        scratch: &mut PlaceScratch,
    ) {
        simd::dispatch(Place {
            robot: self,
            start,
            start_locals,
            directions,
            out,
            scratch,
        })
    }

    /// [`place_links`](Self::place_links) of directions that lie in the vertical plane of unit
    /// normal `normal`, from a start whose local rotations are `start_locals`: the same angles
    /// to rounding, and from the neutral start (every link straight along `z` without an end
    /// face, every start rotation the identity) without the chain of frames.
    pub(crate) fn place_planar(
        &self,
        start: &[[f64; 3]],
        start_locals: &[Mat3],
        directions: &[Vec3],
        normal: Vec3,
        out: &mut [[f64; 3]],
        scratch: &mut PlaceScratch,
    ) {
        let neutral = self
            .links()
            .iter()
            .all(|l| l.along_z() && l.end_face().is_none())
            && start_locals.iter().all(|m| *m == Mat3::identity());
        if !neutral {
            return self.place_links(start, start_locals, directions, out, scratch);
        }
        simd::dispatch(PlacePlanar {
            robot: self,
            start,
            directions,
            normal,
            out,
            scratch,
        })
    }

    /// The correction table of every step of `angles` (`n` rows a step) from the step before
    /// (`start` for the first): for each link the paper's `(fx, fy, S)` from the old local
    /// rotation to the new direction, and the roll (see the [module docs](crate::ik::step_two));
    /// `write(k, i, correction)` receives link `i` of step `k`. A pure function of the angles,
    /// so that a trajectory can fill its table apart from solving it, with the same bits as a
    /// solve of each step.
    pub(crate) fn tabulate(
        &self,
        start: &[[f64; 3]],
        angles: &[[f64; 3]],
        scratch: &mut PlaceScratch,
        write: impl FnMut(usize, usize, Correction),
    ) {
        simd::dispatch(Tabulate {
            robot: self,
            start,
            angles,
            scratch,
            write,
        })
    }
}

/// [`Robot::tabulate`] as work for [`simd::dispatch`].
struct Tabulate<'a, W> {
    robot: &'a Robot,
    start: &'a [[f64; 3]],
    angles: &'a [[f64; 3]],
    scratch: &'a mut PlaceScratch,
    write: W,
}

impl<W: FnMut(usize, usize, Correction)> simd::Kernel for Tabulate<'_, W> {
    type Output = ();
    #[inline(always)]
    fn run<S: Isa>(self, simd: S) {
        let Tabulate {
            robot,
            start,
            angles,
            scratch: sc,
            mut write,
        } = self;
        let n = robot.len();
        if n == 0 {
            return;
        }
        for v in [
            &mut sc.sines,
            &mut sc.cosines,
            &mut sc.y,
            &mut sc.x,
            &mut sc.atan,
        ] {
            v.resize(3 * n, 0.0);
        }
        sc.sequences.resize(n, Sequence::XY);
        let (s, c) = (&mut sc.sines, &mut sc.cosines);
        let (old, new) = (&mut sc.old, &mut sc.new);
        let (y, x, atan, sequences) = (&mut sc.y, &mut sc.x, &mut sc.atan, &mut sc.sequences);
        let locals_of = |t: &[[f64; 3]], out: &mut Vec<Mat3>, s: &mut [f64], c: &mut [f64]| {
            out.clear();
            if robot.order().is_xyz() {
                crate::simd::sin_cos_into(simd, t.as_flattened(), s, c);
                for (i, link) in robot.links().iter().enumerate() {
                    let k = 3 * i;
                    let a = crate::model::rotation::rpy_from(
                        [s[k], s[k + 1], s[k + 2]],
                        [c[k], c[k + 1], c[k + 2]],
                    );
                    out.push(link.action().orient(&a));
                }
            } else {
                out.extend((0..n).map(|i| robot.local_rotation(i, &t[i])));
            }
        };
        locals_of(start, old, s, c);
        for (k, step) in angles.chunks_exact(n).enumerate() {
            locals_of(step, new, s, c);
            for (i, link) in robot.links().iter().enumerate() {
                let l = unit_line(link);
                let local = &new[i];
                let (sequence, [(cx, sx), (cy, sy)], (cr, sr)) =
                    correction_args(link.action(), &old[i], &l, &(local * l), local);
                y[3 * i..3 * i + 3].copy_from_slice(&[sx, sy, sr]);
                x[3 * i..3 * i + 3].copy_from_slice(&[cx, cy, cr]);
                sequences[i] = sequence;
            }
            crate::simd::atan2_into(simd, y, x, atan);
            for (i, &sequence) in sequences.iter().enumerate() {
                let a = &atan[3 * i..3 * i + 3];
                write(
                    k,
                    i,
                    Correction {
                        fx: a[0],
                        fy: a[1],
                        sequence,
                        roll: a[2],
                    },
                );
            }
            std::mem::swap(old, new);
        }
    }
}

/// The roll nearest to `psi` whose angles fit `lims` (or, when none does, the one that breaks
/// them least), from a scan of the circle refined by bisection towards `psi`.
#[inline(never)]
fn fit_roll(
    psi: f64,
    angles_at: impl Fn(f64) -> (Mat3, [f64; 3]),
    lims: &[[f64; 2]; 3],
) -> (Mat3, [f64; 3]) {
    let mut best: Option<(f64, f64)> = None; // (offset, excess) of the best sample so far
    for k in 1..=SCAN / 2 {
        for sign in [1.0, -1.0] {
            let offset = sign * PI * k as f64 / (SCAN / 2) as f64;
            let e = excess(&angles_at(psi + offset).1, lims);
            if e <= 0.0 {
                // Bisect between the last infeasible offset (towards psi) and this one.
                let (mut bad, mut good) = (offset - sign * PI / (SCAN / 2) as f64, offset);
                for _ in 0..20 {
                    let mid = 0.5 * (bad + good);
                    if excess(&angles_at(psi + mid).1, lims) <= 0.0 {
                        good = mid;
                    } else {
                        bad = mid;
                    }
                }
                return angles_at(psi + good);
            }
            if best.is_none_or(|(_, b)| e < b) {
                best = Some((offset, e));
            }
        }
    }
    angles_at(psi + best.map_or(0.0, |(o, _)| o))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometric::NO_CORRECTION;

    fn place(robot: &Robot, start: &[[f64; 3]], dirs: &[Vec3]) -> (Vec<[f64; 3]>, Vec<Correction>) {
        let n = robot.len();
        let locals: Vec<Mat3> = (0..n).map(|i| robot.local_rotation(i, &start[i])).collect();
        let mut angles = vec![[0.0; 3]; n];
        let mut corrections = vec![NO_CORRECTION; n];
        robot.place_links(
            start,
            &locals,
            dirs,
            &mut angles,
            &mut PlaceScratch::default(),
        );
        robot.tabulate(start, &angles, &mut PlaceScratch::default(), |_, i, c| {
            corrections[i] = c
        });
        (angles, corrections)
    }

    /// From the unturned link the chosen roll is the rest roll: [`rest_roll_z`] is
    /// [`chosen_roll_z`] of the identity and [`swing`] from `z`, on random directions up to
    /// 120 degrees from `z`.
    #[test]
    fn the_roll_from_the_unturned_link_is_the_rest_roll() {
        let mut state = 41;
        let mut u = |lo: f64, hi: f64| crate::math::tests::uniform(&mut state, lo, hi);
        for case in 0..2000 {
            let d = loop {
                let d = Vec3::new(u(-1.0, 1.0), u(-1.0, 1.0), u(-1.0, 1.0));
                if d.norm() > 0.1 && d.normalize().z >= -0.5 {
                    break d.normalize();
                }
            };
            let rest = rest_roll_z(&d);
            for other in [chosen_roll_z(&d, &Mat3::identity()), swing(&Vec3::z(), &d)] {
                let apart = (rest - other).abs().max();
                assert!(apart <= 1e-14, "case {case}: {d:?} {apart:e}");
            }
            assert!((rest * Vec3::z() - d).norm() <= 1e-15);
        }
    }

    /// A planar shape placed from the neutral start with its plane given is the shape placed
    /// without it (the chain of frames), to rounding: random robots of straight links (every
    /// order, mixed actions, with and without angle limits), random bends in a random vertical
    /// plane.
    #[test]
    fn a_planar_shape_is_placed_alike_with_its_plane() {
        let mut state = 43;
        let mut u = |lo: f64, hi: f64| crate::math::tests::uniform(&mut state, lo, hi);
        use crate::model::rotation::{ActivationOrder, Axis};
        let (x, y, z) = (Axis::X, Axis::Y, Axis::Z);
        let orders = [
            [x, y, z],
            [x, z, y],
            [y, x, z],
            [y, z, x],
            [z, x, y],
            [z, y, x],
        ];
        for case in 0..600 {
            let n = 1 + case % 12;
            let links: Vec<crate::Link> = (0..n)
                .map(|k| {
                    let action = if (case + k) % 3 == 0 {
                        Action::Inverse
                    } else {
                        Action::Direct
                    };
                    let link = crate::Link::straight(u(0.3, 1.5)).with_action(action);
                    if case % 4 == 0 {
                        link.with_angle_limits([[-0.9, 0.9], [-0.9, 0.9], [-0.5, 0.5]])
                    } else {
                        link
                    }
                })
                .collect();
            let order = ActivationOrder::new(orders[case % orders.len()]).unwrap();
            let robot = Robot::with_order(links, order).unwrap();
            let azimuth = u(-PI, PI);
            let e_r = Vec3::new(azimuth.cos(), azimuth.sin(), 0.0);
            let normal = Vec3::new(-e_r.y, e_r.x, 0.0);
            let mut phi = 0.0;
            let dirs: Vec<Vec3> = (0..n)
                .map(|_| {
                    phi += u(-0.6, 0.6);
                    e_r * phi.sin() + Vec3::z() * phi.cos()
                })
                .collect();
            let start = vec![[0.0; 3]; n];
            let locals: Vec<Mat3> = (0..n).map(|i| robot.local_rotation(i, &start[i])).collect();
            let mut placed = Vec::new();
            for plane in [None, Some(normal)] {
                let mut angles = vec![[0.0; 3]; n];
                let sc = &mut PlaceScratch::default();
                match plane {
                    None => robot.place_links(&start, &locals, &dirs, &mut angles, sc),
                    Some(p) => robot.place_planar(&start, &locals, &dirs, p, &mut angles, sc),
                }
                placed.push(angles);
            }
            for (a, b) in placed[0].iter().zip(&placed[1]) {
                for (x, y) in a.iter().zip(b) {
                    assert!((x - y).abs() <= 1e-12, "case {case}: {a:?} {b:?}");
                }
            }
            let ends = robot.fk(&placed[1]).unwrap().positions;
            let mut p = Vec3::zeros();
            for ((end, d), link) in ends[1..].iter().zip(&dirs).zip(robot.links()) {
                p += d * link.length();
                assert!((end - p).norm() <= 1e-12, "case {case}");
            }
        }
    }

    #[test]
    fn folds_are_placed() {
        let robot = Robot::straight(&[1.0; 4], Action::Direct).unwrap();
        let z = Vec3::z();
        let e = Vec3::new(1e-4, 0.0, 0.0);
        let dirs = [
            z,
            (-z + e).normalize(),
            (-z - e).normalize(),
            (z + e).normalize(),
        ];
        let (angles, _) = place(&robot, &[[0.0; 3]; 4], &dirs);
        let pose = robot.fk(&angles).unwrap();
        for (t, u) in pose.projections.iter().zip(&dirs) {
            assert!((t - u).norm() < 1e-12, "{t} {u}");
        }
    }

    fn rng_unit(state: &mut u64) -> Vec3 {
        loop {
            let mut c = [0.0; 3];
            for v in &mut c {
                *v = crate::math::tests::uniform(state, -1.0, 1.0);
            }
            let v = Vec3::from(c);
            if v.norm() > 0.1 && v.norm() < 1.0 {
                return v.normalize();
            }
        }
    }

    #[test]
    fn turn_onto_turns_a_onto_b_with_the_smaller_root() {
        let mut state = 7;
        for _ in 0..2000 {
            let (a, b) = (rng_unit(&mut state), rng_unit(&mut state));
            let (c, m) = turn_onto(&a, &b);
            assert!((m * a - b).norm() < 1e-12, "{a} {b}");
            // The matrix is the correction's own, from its angles.
            assert!((c.matrix() - m).abs().max() < 1e-12);
            // S = 1 whenever it has a root (eq. 9), and then the root of the larger trace.
            let s1 = b.y * b.y <= a.y * a.y + a.z * a.z;
            assert_eq!(c.sequence == Sequence::XY, s1);
        }
    }

    #[test]
    fn the_roll_is_the_nearest_to_the_blend_of_rest_and_start() {
        // Brute force over the circle: the chosen local rotation maximises
        // tr((rest + K old)^T R(psi)).
        let mut state = 11;
        for along_z in [true, false] {
            for _ in 0..300 {
                let l = if along_z {
                    Vec3::z()
                } else {
                    rng_unit(&mut state)
                };
                let d = rng_unit(&mut state);
                let old = swing(&l, &rng_unit(&mut state)) * about(&l, 0.3f64.cos(), 0.3f64.sin());
                let rest = swing(&l, &d);
                let chosen = chosen_roll(&l, &d, &old, along_z);
                assert!((chosen * l - d).norm() < 1e-12);
                assert!((chosen.transpose() * chosen - Mat3::identity()).norm() < 1e-12);
                assert!(chosen.determinant() > 0.0);
                let score = |r: &Mat3| (rest + old * ROLL_MEMORY).component_mul(r).sum();
                let best = (0..3600)
                    .map(|k| {
                        let psi = k as f64 * TAU / 3600.0;
                        score(&(rest * about(&l, psi.cos(), psi.sin())))
                    })
                    .fold(f64::MIN, f64::max);
                assert!(score(&chosen) >= best - 1e-6, "{} < {best}", score(&chosen));
            }
        }
    }

    #[test]
    fn corrections_compose_to_the_new_rotation() {
        // R = C R_old Rot(l, roll) (direct), R = R_old C^T Rot(l, roll) (inverse).
        let mut state = 3;
        for action in [Action::Direct, Action::Inverse] {
            let robot = Robot::new(vec![
                crate::Link::curved(Vec3::new(0.2, -0.1, 1.0)).with_action(action),
                crate::Link::straight(1.0).with_action(action),
            ])
            .unwrap();
            for _ in 0..200 {
                let dirs = [rng_unit(&mut state), rng_unit(&mut state)];
                let start = [[0.3, -0.2, 0.5], [-0.4, 0.1, 0.2]];
                let (angles, corrections) = place(&robot, &start, &dirs);
                for i in 0..2 {
                    let link = &robot.links()[i];
                    let l = link.line() / link.length();
                    let old = robot.local_rotation(i, &start[i]);
                    let new = robot.local_rotation(i, &angles[i]);
                    let c = corrections[i];
                    let roll = about(&l, c.roll.cos(), c.roll.sin());
                    let composed = match action {
                        Action::Direct => c.matrix() * old * roll,
                        Action::Inverse => old * c.matrix().transpose() * roll,
                    };
                    assert!((composed - new).abs().max() < 1e-9, "{action:?} link {i}");
                }
                let pose = robot.fk(&angles).unwrap();
                for (t, u) in pose.projections.iter().zip(&dirs) {
                    assert!((t.normalize() - u).norm() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn long_wild_chains_are_placed_exactly() {
        let mut state = 99;
        for action in [Action::Direct, Action::Inverse] {
            let robot = Robot::straight(&[1.0; 100], action).unwrap();
            for _ in 0..20 {
                let dirs: Vec<Vec3> = (0..100).map(|_| rng_unit(&mut state)).collect();
                let start: Vec<[f64; 3]> = (0..100)
                    .map(|_| {
                        let v = rng_unit(&mut state) * 3.0;
                        [v.x, v.y, v.z]
                    })
                    .collect();
                let (angles, _) = place(&robot, &start, &dirs);
                let pose = robot.fk(&angles).unwrap();
                for (i, (t, u)) in pose.projections.iter().zip(&dirs).enumerate() {
                    assert!(
                        (t - u).norm() < 1e-12,
                        "{action:?} link {i}: {}",
                        (t - u).norm()
                    );
                }
            }
        }
    }
}

//! Step I of the default method: the backbone of least bending.
//!
//! From an end-effector goal, the link directions `u_1 .. u_n` (unit vectors in the base
//! frame, `u_0` the base `z` axis) that reach it, `sum r_i u_i = goal`, and among those the
//! shape a trunk takes: the one of least bending energy
//!
//! ```text
//! E(u) = sum_i w_i |u_i - u_{i-1}|^2
//! ```
//!
//! where `|u_i - u_{i-1}|^2 = 2 - 2 cos(bend_i)` (joint `i`'s bend between consecutive
//! kinematic lines, the base joint included) and `w_i` is joint `i`'s stiffness (the inverse
//! square of its room: a quarter turn, or its cone). This is the discrete elastica, the shape
//! of a uniformly stiff rod clamped at the base: bending is spread along the whole chain, the
//! base included, and a goal in open space never folds a link back.
//!
//! Along a path, a step from a start near the goal *tracks* it instead: the joint rotations
//! `omega_j` (each turning links `j..n` rigidly about the start of link `j`) of least weighted
//! size `sum w_j |omega_j|^2` that move the end onto the new goal, after the fraction
//! `|goal step| / (RELAX reach)` of a descent step of the energy, so that the shape relaxes
//! towards least bending over four reaches of path however finely the path is sampled,
//! and a goal that circles moves the joints a little rather than turning the whole shape with
//! it (which would cost every actuator the goal's full turn). That step is one pass along the
//! chain and a 3x3 system; the pair closure below makes up its rounding-sized rest. Where it
//! cannot (a large step, a broken cone) the Newton iterations below take over.

//! The alternatives (FABRIK, which the paper's robots were first solved with and which is kept
//! for obstacles, see [`crate::ik::fabrik`]; cones tightened until the chain spreads; a constant
//! curvature arc) either put the motion in the distal links or cannot reach every goal with a
//! fixed length. The elastica needs neither a path nor a curve family, and it is cheap: one
//! constrained Gauss–Newton step is one pass of a block-tridiagonal solve along the chain.
//!
//! # Method
//! Each iteration linearises `u_i -> u_i + a_i x_i + b_i y_i` in the tangent plane of each
//! direction and solves the quadratic model of `E` subject to the linearised reach, exactly:
//! the Hessian is block-tridiagonal with 2x2 blocks, so `H^-1` is applied to the gradient and
//! to the three constraint columns by one forward and one backward sweep, and the multiplier
//! comes from a 3x3 system (Levenberg–Marquardt damped, which the straight chain needs: it
//! cannot shorten at first order). The step is capped at 0.4 radians per link, then
//! each direction is renormalised. The curvature terms of the Lagrangian (from the
//! retraction onto the unit sphere, with a least-squares estimate of the multiplier) make it
//! Newton's method. A tracking step is one such step, then the last two links are turned
//! about the line to the goal to land on it to rounding; from afar (a start that is straight, or far from the goal) the seed
//! is a planar arc of constant curvature through the base and the goal, the same for every
//! start, so independent solves of one goal agree.
//!
//! **Bend limits** (a cone per joint around the previous link's line) and **angle limits**
//! (through the largest cone of directions that the limits realise for every roll, for links
//! whose actuator's z axis is the link's line: see [`inscribed_cone`]) are honoured by
//! stiffening the joints that break them (iteratively reweighted: the bend moves to joints
//! with room) until every bend lies in its cone; the step II that follows then picks the roll
//! inside the angle limits.
//!
//! The solver reports failure (it does not converge, a cone stays broken) and the caller falls
//! back to FABRIK, which keeps cones by projection.

use crate::model::rotation::Axis;
use crate::model::{Robot, Vec3};

/// A start whose end misses the goal by at most this fraction of the reach is tracked (a
/// trajectory step); a start farther away is replaced by the arc seed.
pub(crate) const NEAR: f64 = 0.2;

/// Relaxation length of a tracked path, in reaches: a step whose goal moves by `delta` takes
/// `delta / (RELAX * reach)` of the energy's descent, so that the shape relaxes towards the
/// least bending over this much path, however finely the path is sampled.
pub(crate) const RELAX: f64 = 4.0;

/// Largest turn (radians) of one link's direction in one iteration.
pub(crate) const MAX_TURN: f64 = 0.4;

/// The largest step (radians, any link) below which the energy counts as minimised.
const STEP_TOL: f64 = 1e-4;

/// The largest miss (a fraction of the reach) that the closure of a pair makes up: it is
/// for the rounding-sized rest of a step, not for moving the end.
const CLOSE: f64 = 1e-3;

/// The largest planar step (radians, any link) that gets its second-order correction: near
/// the solution, where the step's own second order is the rest of the miss.
const CORRECT_BELOW: f64 = 0.1;

/// The largest planar step (radians, any link) after which the next step takes the
/// Lagrangian's Hessian as it is, without raising its diagonal.
const EXACT_BELOW: f64 = 0.05;

/// Iterations of one run before it counts as failed.
const MAX_ITER: usize = 60;

/// Stiffening rounds for bends over their cones.
const MAX_ROUNDS: usize = 24;

/// The largest bend (radians) that every roll of a link's actuator can realise inside its
/// angle limits: the cone about the parent's line of directions that the two tilting angles
/// reach, or `None` when no such cone is known in closed form.
///
/// For a straight link whose kinematic line is the actuator's z axis, under an order with z
/// first or last (x-y-z, y-x-z, z-x-y, z-y-x), the link's direction depends on the two other
/// angles only (up to a turn about z, which maps the cone onto itself), and a direction at bend
/// `theta` and azimuth `phi` needs tilts of at most `theta` in magnitude (for x-y-z:
/// `tx = -asin(sin theta sin phi)`, `ty = atan(tan theta cos phi)`): the cone is the smallest
/// bound of the two tilting angles. Links with a tilted end face before them, curved links and
/// orders with z in the middle get no cone; their limits are left to step II.
pub fn inscribed_cone(robot: &Robot, index: usize) -> Option<f64> {
    let link = &robot.links()[index];
    let lims = link.angle_limits()?;
    let axes = robot.order().axes();
    let parent_tilted = index > 0 && robot.links()[index - 1].end_face().is_some();
    if !link.is_straight() || parent_tilted || axes[1] == Axis::Z {
        return None;
    }
    let mut cone = f64::INFINITY;
    for axis in [Axis::X, Axis::Y] {
        let [lo, hi] = lims[axis.index()];
        cone = cone.min(-lo).min(hi);
    }
    // A range that does not contain 0 has no cone around the rest direction.
    Some(cone.max(0.0))
}

/// Buffers and constants of the least-bending solver for one robot (part of a solve's
/// workspace, so that a trajectory step allocates nothing).
#[derive(Debug, Clone)]
pub(crate) struct BendingBuffers {
    lengths: Vec<f64>,
    inverse_lengths: Vec<f64>,
    /// Stiffness of each joint before any reweighting, and its inverse, the compliance
    /// (a tracking step multiplies by it instead of dividing by the stiffness).
    stiffness: Vec<f64>,
    compliance: Vec<f64>,
    /// Cosine of each joint's cone (bend limit, or the angle limits' inscribed cone), shrunk by
    /// a hair so that rounding cannot put a bend over its limit; `-1` for no cone.
    cone_cos: Vec<f64>,
    /// Whether any joint has a cone.
    any_cone: bool,
    total: f64,
    /// Current directions `u_1 .. u_n`.
    pub(crate) u: Vec<Vec3>,
    /// The start's directions.
    v: Vec<Vec3>,
    /// Current weights.
    w: Vec<f64>,
    /// Tangent bases.
    a: Vec<Vec3>,
    b: Vec<Vec3>,
    /// Per link: the 2x2 inverse of the eliminated diagonal block, and the eliminated
    /// right-hand sides (gradient and the three constraint columns) and then the solutions.
    dinv: Vec<[f64; 4]>,
    rhs: Vec<[[f64; 2]; 4]>,
    /// Per link: the off-diagonal block `U_i = -w_{i+1} B_i^T B_{i+1}`.
    upper: Vec<[f64; 4]>,
    /// The planar solve's angles `phi_i` of the links from the base axis in the plane of the
    /// base axis and the target, and its eliminated diagonal and right-hand sides.
    phi: Vec<f64>,
    sine: Vec<f64>,
    cosine: Vec<f64>,
    pivot: Vec<f64>,
    columns: Vec<[f64; 3]>,
    /// The unit normal of the vertical plane that every direction of the last solve lies in,
    /// when the planar iteration found them (`z x e_r`: each direction is `Rot(normal,
    /// phi_i) z`).
    pub(crate) plane: Option<Vec3>,
}

impl BendingBuffers {
    pub(crate) fn new(robot: &Robot) -> BendingBuffers {
        let n = robot.len();
        let mut cone_cos = vec![-1.0; n];
        let mut stiffness = vec![0.0; n];
        for (i, link) in robot.links().iter().enumerate() {
            let cone = match (link.bend_limit(), inscribed_cone(robot, i)) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
            if let Some(c) = cone {
                cone_cos[i] = (c - 1e-9).clamp(0.0, std::f64::consts::PI).cos();
            }
            // Stiffness: inverse square of the room a joint has (a quarter turn at most), so
            // that bending spreads in proportion to it.
            let room = cone
                .unwrap_or(f64::INFINITY)
                .min(std::f64::consts::FRAC_PI_2);
            stiffness[i] = 1.0 / (room * room).max(1e-6);
        }
        BendingBuffers {
            lengths: robot.links().iter().map(|l| l.length()).collect(),
            inverse_lengths: robot.links().iter().map(|l| 1.0 / l.length()).collect(),
            any_cone: cone_cos.iter().any(|&c| c > -1.0),
            cone_cos,
            compliance: stiffness.iter().map(|w| 1.0 / w).collect(),
            stiffness,
            total: robot.total_length(),
            u: vec![Vec3::z(); n],
            v: vec![Vec3::z(); n],
            w: vec![0.0; n],
            a: vec![Vec3::x(); n],
            b: vec![Vec3::y(); n],
            dinv: vec![[0.0; 4]; n],
            rhs: vec![[[0.0; 2]; 4]; n],
            upper: vec![[0.0; 4]; n],
            phi: vec![0.0; n],
            sine: vec![0.0; n],
            cosine: vec![0.0; n],
            pivot: vec![0.0; n],
            columns: vec![[0.0; 3]; n],
            plane: None,
        }
    }
}

/// An orthonormal basis `(a, b)` of the plane perpendicular to the unit `u` (`a x b = u`).
#[inline(always)]
fn tangents(u: &Vec3) -> (Vec3, Vec3) {
    let helper = if u.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let a = u.cross(&helper);
    let a = a * (1.0 / a.norm());
    (a, u.cross(&a))
}

#[inline]
fn inv2(m: [f64; 4]) -> [f64; 4] {
    let det = m[0] * m[3] - m[1] * m[2];
    let k = 1.0 / det;
    [m[3] * k, -m[1] * k, -m[2] * k, m[0] * k]
}

#[inline]
fn mul2(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] + a[1] * b[2],
        a[0] * b[1] + a[1] * b[3],
        a[2] * b[0] + a[3] * b[2],
        a[2] * b[1] + a[3] * b[3],
    ]
}

#[inline]
fn apply2(a: [f64; 4], x: [f64; 2]) -> [f64; 2] {
    [a[0] * x[0] + a[1] * x[1], a[2] * x[0] + a[3] * x[1]]
}

#[inline]
fn transpose2(a: [f64; 4]) -> [f64; 4] {
    [a[0], a[2], a[1], a[3]]
}

/// What one least-bending solve did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BendingRun {
    /// Iterations (Gauss–Newton steps) taken.
    pub iterations: usize,
    /// Whether the directions reach the target within the tolerance and keep every cone.
    pub ok: bool,
}

/// One least-bending problem on the buffers.
pub(crate) struct Bending<'a> {
    pub(crate) buf: &'a mut BendingBuffers,
    /// The point the free links must reach: the goal, or `goal - r_n direction`.
    pub(crate) target: Vec3,
    /// The last link's fixed direction, if the goal has one.
    pub(crate) direction: Option<Vec3>,
    pub(crate) tol: f64,
    /// The iteration cap of the solve (the problem's `max_iter`).
    pub(crate) max_iter: usize,
}

impl Bending<'_> {
    /// Number of free links.
    #[inline(always)]
    fn m(&self) -> usize {
        let n = self.buf.lengths.len();
        if self.direction.is_some() { n - 1 } else { n }
    }

    /// `target - sum_{i < m} r_i u_i`.
    #[inline(always)]
    fn miss(&self) -> Vec3 {
        let m = self.m();
        let mut end = Vec3::zeros();
        for (u, r) in self.buf.u[..m].iter().zip(&self.buf.lengths) {
            end += u * *r;
        }
        self.target - end
    }

    /// Solve from the start's link ends `p_0 .. p_n`, in the clone of
    /// [`simd::dispatch`](crate::simd::dispatch) for this CPU (the clones agree to rounding:
    /// the cold solve's sines and cosines are the token's).
    pub(crate) fn solve(&mut self, start: &[Vec3]) -> BendingRun {
        crate::simd::dispatch(Solve {
            bending: self,
            start,
        })
    }

    #[inline(always)]
    fn solve_here<S: crate::simd::Isa>(&mut self, simd: S, start: &[Vec3]) -> BendingRun {
        self.buf.plane = None;
        let n = self.buf.lengths.len();
        let m = self.m();
        for i in 0..n {
            let d = start[i + 1] - start[i];
            self.buf.v[i] = d * self.buf.inverse_lengths[i];
        }
        if let Some(d) = self.direction {
            self.buf.v[n - 1] = d;
        }
        let reach = if m == n {
            self.buf.total
        } else {
            self.buf.total - self.buf.lengths[n - 1]
        };
        let far = self.target.norm();
        if m == 0 || far >= reach - 0.5 * self.tol {
            // At or beyond full reach: every free link straight at the target (the nearest
            // reachable configuration without cones).
            let aim = if far > 0.0 {
                self.target / far
            } else {
                Vec3::z()
            };
            for u in &mut self.buf.u[..m] {
                *u = aim;
            }
            if let Some(d) = self.direction {
                self.buf.u[n - 1] = d;
            }
            return BendingRun {
                iterations: 0,
                ok: far <= reach + self.tol && self.cones_hold(),
            };
        }
        // From the start if it is near the goal (a trajectory), else from the arc. The
        // straight chain is the rest shape, with no bend to keep: from it too (a solve from
        // the neutral start) the arc, whose planar iteration is the cheaper, and the
        // tracking step could not shorten it at first order anyway.
        let (u, v) = (&mut self.buf.u, &self.buf.v);
        u.copy_from_slice(v);
        let straight = v[..m].iter().all(|v| v.x == 0.0 && v.y == 0.0 && v.z > 0.0);
        let miss_vector = self.miss();
        let miss = miss_vector.norm();
        let mut iterations = 0;
        if miss <= NEAR * self.buf.total && self.max_iter > 0 && !straight {
            let descent = miss / (RELAX * self.buf.total);
            if self.track(descent, &miss_vector) {
                return BendingRun {
                    iterations: 1,
                    ok: true,
                };
            }
            // A step too large for one joint-space step, or a cone broken: Newton's method
            // from the start, with stiffening (the refused step counts as an iteration).
            iterations = 1;
            self.buf.u.copy_from_slice(&self.buf.v);
            let run = self.minimise(Some(descent), self.max_iter - iterations);
            iterations += run.iterations;
            if run.ok {
                return BendingRun {
                    iterations,
                    ok: true,
                };
            }
            self.buf.u.copy_from_slice(&self.buf.v);
        }
        let plane = self.arc(simd);
        let run = if self.direction.is_none() && !self.buf.any_cone {
            // The least bending of a free chain is planar (the problem is symmetric about the
            // plane of the base axis and the target, and so is the arc seed): Newton on one
            // angle a link.
            self.minimise_planar(simd, plane, self.max_iter - iterations)
        } else {
            self.minimise(None, self.max_iter - iterations)
        };
        BendingRun {
            iterations: iterations + run.iterations,
            ok: run.ok,
        }
    }

    /// Whether every bend of the current directions lies in its cone.
    #[inline(always)]
    fn cones_hold(&self) -> bool {
        !self.buf.any_cone || self.first_broken_cone().is_none()
    }

    #[inline(always)]
    fn first_broken_cone(&self) -> Option<usize> {
        let mut prev = Vec3::z();
        for (i, u) in self.buf.u.iter().enumerate() {
            if u.dot(&prev) < self.buf.cone_cos[i] {
                return Some(i);
            }
            prev = *u;
        }
        None
    }

    /// Stiffen every joint over its cone, in proportion to how far over it is; returns
    /// whether any was.
    #[inline(always)]
    fn stiffen_broken(&mut self) -> bool {
        let mut broken = false;
        let mut prev = Vec3::z();
        for i in 0..self.buf.u.len() {
            let (u, c) = (self.buf.u[i], self.buf.cone_cos[i]);
            let cos = u.dot(&prev);
            if cos < c {
                broken = true;
                let over = (1.0 - cos) / (1.0 - c).max(1e-300);
                self.buf.w[i] *= over.max(1.5).powi(2);
            }
            prev = u;
        }
        broken
    }

    /// Iterations from the current directions, with stiffening of broken cones.
    ///
    /// `track`: a trajectory step from a start near the goal, with the fraction of the
    /// energy's descent to take in its first step (the rest of each step is the smallest
    /// joint motion that reaches the goal, see the module docs); once the goal is reached
    /// (the first step, then the closure) and every cone kept, it stops. `None`: Newton on the
    /// energy until its steps are small.
    #[inline(always)]
    fn minimise(&mut self, track: Option<f64>, cap: usize) -> BendingRun {
        self.buf.w.copy_from_slice(&self.buf.stiffness);
        let inner_tol = 0.1 * self.tol;
        let mut iterations = 0;
        let mut rounds = 0;
        let mut small = false;
        let mut descent = track.map_or(1.0, |f| f.min(1.0));
        loop {
            let mut miss = self.miss();
            let small_miss = miss.norm() <= CLOSE * self.buf.total;
            if track.is_some()
                && iterations > 0
                && miss.norm() > inner_tol
                && small_miss
                && self.close()
            {
                miss = self.miss();
            }
            if miss.norm() <= inner_tol && (small || track.is_some() && iterations > 0) {
                if !self.buf.any_cone || !self.stiffen_broken() {
                    return BendingRun {
                        iterations,
                        ok: true,
                    };
                }
                rounds += 1;
                if rounds > MAX_ROUNDS {
                    return BendingRun {
                        iterations,
                        ok: false,
                    };
                }
                // Move the bending out of the stiffened joints.
                descent = 1.0;
            }
            if iterations >= MAX_ITER.min(cap) {
                return BendingRun {
                    iterations,
                    ok: false,
                };
            }
            let step = self.step(&miss, descent);
            iterations += 1;
            if track.is_some() {
                descent = 0.0;
            }
            if !step.is_finite() {
                return BendingRun {
                    iterations,
                    ok: false,
                };
            }
            small = step <= STEP_TOL;
        }
    }

    /// One tracking step in joint space from the start (see the module docs): the joint
    /// rotations `omega_j` (each turning links `j..m` rigidly about the start of link `j`)
    /// of least weighted size `sum w_j |omega_j|^2` that move the end by the miss, after the
    /// fraction `descent` of a preconditioned descent step of the bending energy (`-tau_j /
    /// w_j`, `tau_j` the energy's torque about joint `j`); then the closure lands the end on the
    /// target to rounding. `false` (the directions then meaningless) when the step is too
    /// large for its first-order form, the closure fails or a cone breaks.
    #[inline(always)]
    fn track(&mut self, descent: f64, miss: &Vec3) -> bool {
        let n = self.buf.lengths.len();
        let m = self.m();
        let b = &mut *self.buf;
        b.w.copy_from_slice(&b.stiffness);
        // Torques, from the tip: tau_j = sum_{i >= j} u_i x G_i; joint starts p_{j-1}.
        // (`a` holds each joint's arm `W_j = p_m - p_{j-1}`, `b` its descent rotation.)
        let mut tau = Vec3::zeros();
        let mut arm = Vec3::zeros();
        let mut moved = Vec3::zeros();
        // sum_j (|W_j|^2 I - W_j W_j^T) / w_j, the identity part kept as one number.
        let mut metric = nalgebra::Matrix3::<f64>::zeros();
        let mut trace_part = 0.0;
        for j in (0..m).rev() {
            let u = b.u[j];
            let prev = if j == 0 { Vec3::z() } else { b.u[j - 1] };
            let mut grad = (u - prev) * b.w[j];
            if j + 1 < n {
                grad -= (b.u[j + 1] - u) * b.w[j + 1];
            }
            tau += u.cross(&grad);
            arm += u * b.lengths[j];
            let inv_w = b.compliance[j];
            let omega = tau * (-descent * inv_w);
            moved += omega.cross(&arm);
            let weighted = arm * inv_w;
            metric -= weighted * arm.transpose();
            trace_part += weighted.dot(&arm);
            b.a[j] = arm;
            b.b[j] = omega;
        }
        let damping = 1e-12 * (2.0 * trace_part).max(1e-300);
        for k in 0..3 {
            metric[(k, k)] += trace_part + damping;
        }
        let Some(inv) = metric.try_inverse() else {
            return false;
        };
        let mu = inv * (miss - moved);
        // Rotations accumulate from the base: link i turns by sum_{j <= i} omega_j.
        let mut turn = Vec3::zeros();
        let mut end = Vec3::zeros();
        for j in 0..m {
            turn += b.b[j] + b.a[j].cross(&mu) * b.compliance[j];
            if turn.norm_squared() > MAX_TURN * MAX_TURN {
                return false;
            }
            let u = b.u[j] + turn.cross(&b.u[j]);
            let u = u * (1.0 / u.norm());
            b.u[j] = u;
            end += u * b.lengths[j];
        }
        // (The closure puts the end on the target to rounding; the measurement of the answer
        // checks it.)
        let left = (self.target - end).norm();
        let reached = left <= 0.1 * self.tol || (left <= CLOSE * self.buf.total && self.close());
        reached && self.cones_hold()
    }

    /// Put the end of the free links on the target by turning one pair of consecutive links
    /// `k, k+1` about the line from the pair's start to where its end must go (their joint on
    /// its circle, nearest where it was; the links after the pair keep their directions). The
    /// pairs are tried from the end towards the base, skipping pairs too straight to move their
    /// end well (the free end of an elastica is straight); `false` when none can.
    #[inline(always)]
    fn close(&mut self) -> bool {
        let m = self.m();
        if m < 2 {
            return false;
        }
        let (u, lengths) = (&mut self.buf.u, &self.buf.lengths);
        // `a`: the start of the pair; `after`: what the links after it add.
        let mut a = Vec3::zeros();
        for (u, r) in u[..m - 2].iter().zip(lengths) {
            a += u * *r;
        }
        let mut after = Vec3::zeros();
        for k in (0..m - 1).rev() {
            let (r1, r2) = (lengths[k], lengths[k + 1]);
            let to = self.target - after - a;
            let d = to.norm();
            let old = u[k] * r1;
            let span = (old + u[k + 1] * r2).norm();
            if d > 0.0 && span < 0.999 * (r1 + r2) && d < r1 + r2 && d > (r1 - r2).abs() {
                let e = to / d;
                let x = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
                let h = (r1 * r1 - x * x).max(0.0).sqrt();
                let side = old - e * old.dot(&e);
                let sn = side.norm();
                if sn > 1e-300 {
                    let joint = e * x + side * (h / sn);
                    u[k] = joint / r1;
                    u[k + 1] = (to - joint) / r2;
                    return true;
                }
            }
            if k == 0 {
                break;
            }
            after += u[k + 1] * r2;
            a -= u[k - 1] * lengths[k - 1];
        }
        false
    }

    /// One constrained Gauss–Newton step (see the module docs); returns the largest turn.
    #[inline(always)]
    fn step(&mut self, miss: &Vec3, descent: f64) -> f64 {
        let n = self.buf.lengths.len();
        let m = self.m();
        let b = &mut *self.buf;
        // Tangent bases, gradient and constraint columns per free link, and the multiplier
        // estimate (the reach force that balances the gradient best, least squares:
        // `nu = -(C C^T)^-1 C g`) for the curvature terms of the Lagrangian's Hessian.
        let mut cct = nalgebra::Matrix3::<f64>::zeros();
        let mut cg = Vec3::zeros();
        for i in 0..m {
            let u = b.u[i];
            let (ta, tb) = tangents(&u);
            b.a[i] = ta;
            b.b[i] = tb;
            let prev = if i == 0 { Vec3::z() } else { b.u[i - 1] };
            let mut grad = (u - prev) * b.w[i];
            let mut h = b.w[i];
            if i + 1 < n {
                grad -= (b.u[i + 1] - u) * b.w[i + 1];
                h += b.w[i + 1];
            }
            let grad = grad * descent;
            let r = b.lengths[i];
            let gt = [ta.dot(&grad), tb.dot(&grad)];
            if descent >= 0.5 {
                cg += (ta * gt[0] + tb * gt[1]) * r;
                cct += (nalgebra::Matrix3::identity() - u * u.transpose()) * (r * r);
            }
            b.rhs[i] = [
                gt,
                [r * ta.x, r * tb.x],
                [r * ta.y, r * tb.y],
                [r * ta.z, r * tb.z],
            ];
            // (The gradient's normal part, kept in the diagonal slot until the multiplier
            // is known.)
            b.dinv[i] = [h, grad.dot(&u), 0.0, h];
        }
        // (With little descent the gradient, and so the estimate and its terms, are small:
        // a tracking step is a Gauss–Newton step.)
        if descent >= 0.5 {
            let damping = 1e-9 * cct.trace().max(1e-300);
            for k in 0..3 {
                cct[(k, k)] += damping;
            }
            let nu = match cct.cholesky() {
                Some(ch) => -ch.solve(&cg),
                None => Vec3::zeros(),
            };
            for i in 0..m {
                let [h, normal, _, _] = b.dinv[i];
                // Second-order terms of the retraction `u -> (u + B x) / |u + B x|`.
                let h = (h - normal - b.lengths[i] * nu.dot(&b.u[i])).max(0.2 * h);
                b.dinv[i] = [h, 0.0, 0.0, h];
                // The first right-hand side is the Lagrangian's gradient `g + C^T nu`, not `g`
                // (as in the planar step: near the answer `H^-1 g` and `H^-1 C^T lambda` would
                // be large and cancel; the same step, with lambda shifted by nu).
                let r = b.lengths[i];
                b.rhs[i][0][0] += r * b.a[i].dot(&nu);
                b.rhs[i][0][1] += r * b.b[i].dot(&nu);
            }
        } else {
            for d in &mut b.dinv[..m] {
                d[1] = 0.0;
            }
        }
        for i in 0..m.saturating_sub(1) {
            let (a0, b0, a1, b1) = (b.a[i], b.b[i], b.a[i + 1], b.b[i + 1]);
            let k = -b.w[i + 1];
            b.upper[i] = [
                k * a0.dot(&a1),
                k * a0.dot(&b1),
                k * b0.dot(&a1),
                k * b0.dot(&b1),
            ];
        }
        // Forward elimination: D'_i = D_i - L_i D'_{i-1}^-1 U_{i-1}, with L_i = U_{i-1}^T.
        b.dinv[0] = inv2(b.dinv[0]);
        for i in 1..m {
            let u = b.upper[i - 1];
            let k = mul2(transpose2(u), b.dinv[i - 1]);
            let ku = mul2(k, u);
            let d = b.dinv[i];
            b.dinv[i] = inv2([d[0] - ku[0], d[1] - ku[1], d[2] - ku[2], d[3] - ku[3]]);
            let prev = b.rhs[i - 1];
            for (col, p) in b.rhs[i].iter_mut().zip(prev) {
                let t = apply2(k, p);
                col[0] -= t[0];
                col[1] -= t[1];
            }
        }
        // Back substitution: X_i = D'_i^-1 (R'_i - U_i X_{i+1}).
        for i in (0..m).rev() {
            let mut cols = b.rhs[i];
            if i + 1 < m {
                let next = b.rhs[i + 1];
                for (col, x) in cols.iter_mut().zip(next) {
                    let t = apply2(b.upper[i], x);
                    col[0] -= t[0];
                    col[1] -= t[1];
                }
            }
            for col in &mut cols {
                *col = apply2(b.dinv[i], *col);
            }
            b.rhs[i] = cols;
        }
        // S = C H^-1 C^T, q = C H^-1 g.
        let mut s = nalgebra::Matrix3::<f64>::zeros();
        let mut q = Vec3::zeros();
        for i in 0..m {
            let r = b.lengths[i];
            let [y, zx, zy, zz] = b.rhs[i];
            let (ta, tb) = (b.a[i] * r, b.b[i] * r);
            q += ta * y[0] + tb * y[1];
            s += ta * Vec3::new(zx[0], zy[0], zz[0]).transpose()
                + tb * Vec3::new(zx[1], zy[1], zz[1]).transpose();
        }
        let damping = 1e-12 * s.trace().max(1e-300);
        for k in 0..3 {
            s[(k, k)] += damping;
        }
        let rhs = miss + q;
        // (With the curvature terms `H` need not be positive definite, only on the tangent
        // space of the reach; `S` is then symmetric but may be indefinite: a cofactor inverse.)
        let lambda = match s.try_inverse() {
            Some(inv) => inv * rhs,
            None => return f64::NAN,
        };
        // x_i = -y_i + Z_i lambda, the turn of each link in its tangent plane.
        let mut largest = 0.0f64;
        for i in 0..m {
            let [y, zx, zy, zz] = b.rhs[i];
            let x = [
                -y[0] + zx[0] * lambda.x + zy[0] * lambda.y + zz[0] * lambda.z,
                -y[1] + zx[1] * lambda.x + zy[1] * lambda.y + zz[1] * lambda.z,
            ];
            b.rhs[i][0] = x;
            largest = largest.max((x[0] * x[0] + x[1] * x[1]).sqrt());
        }
        let scale = if largest > MAX_TURN {
            MAX_TURN / largest
        } else {
            1.0
        };
        for i in 0..m {
            let x = b.rhs[i][0];
            let u = b.u[i] + (b.a[i] * x[0] + b.b[i] * x[1]) * scale;
            b.u[i] = u * (1.0 / u.norm());
        }
        largest
    }

    /// The seed for a goal far from the start: the free links laid along a circular arc through
    /// the base and the target, in the plane of the base axis and the target, bending towards
    /// the target (a straight line when the target is at full reach). The arc's curvature
    /// solves `sin(x) / x = |target| / reach` for `x` half its turn (Newton's method on
    /// `[0, pi]`); each link takes the arc's direction at its middle, so the chords fall a
    /// little short of the target, which the iterations after the seed make up.
    #[inline(always)]
    fn arc<S: crate::simd::Isa>(&mut self, simd: S) -> Vec3 {
        let n = self.buf.lengths.len();
        let m = self.m();
        let lengths = &self.buf.lengths[..m];
        let reach: f64 = lengths.iter().sum();
        let t = self.target;
        // The plane: base axis and target (any plane through z for a target on the axis).
        let radial = Vec3::new(t.x, t.y, 0.0);
        let e_r = if radial.norm() > 1e-12 * self.buf.total {
            radial / radial.norm()
        } else {
            Vec3::x()
        };
        let rho = (t.norm() / reach).clamp(0.0, 1.0);
        // The seed: the series of sin(x) / x = 1 - x^2/6 + x^4/120 - ... inverted to third
        // order in y = 6 (1 - rho), x^2 = y + y^2/20 + 2 y^3/525 (exact to 1e-7 for goals
        // beyond half the reach, where one Newton step then lands to rounding).
        let y = 6.0 * (1.0 - rho);
        let mut x = (y * (1.0 + y * (1.0 / 20.0 + y * (2.0 / 525.0))))
            .sqrt()
            .min(std::f64::consts::PI);
        let (mut lo, mut hi) = (0.0, std::f64::consts::PI);
        // Newton's method, safeguarded by bisection. It is quadratic here: once a step is below
        // 1e-8 of x, that step leaves x exact to rounding, and it is the last (two steps for
        // goals beyond nine tenths of the reach, at most twelve).
        for _ in 0..12 {
            let (s, c) = crate::math::sin_cos(x);
            let f = s - rho * x;
            if f > 0.0 {
                lo = x;
            } else {
                hi = x;
            }
            let step = f / (c - rho);
            let next = x - step;
            if step.abs() <= 1e-8 * x {
                x = next.clamp(lo, hi);
                break;
            }
            x = if next.is_finite() && next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
        }
        let k = 2.0 * x / reach;
        // The arc's direction at the middle of every link (sines and cosines four lanes at a
        // time).
        let b = &mut *self.buf;
        let lengths = &b.lengths[..m];
        let mut s = 0.0;
        for (a, &r) in b.phi[..m].iter_mut().zip(lengths) {
            *a = k * (s + 0.5 * r);
            s += r;
        }
        crate::simd::sin_cos_into(simd, &b.phi[..m], &mut b.sine[..m], &mut b.cosine[..m]);
        // Turn the arc in its plane so that its end points at the target.
        let (mut ex, mut ez) = (0.0, 0.0);
        for ((&r, sin), cos) in lengths.iter().zip(&b.sine).zip(&b.cosine) {
            ex += r * sin;
            ez += r * cos;
        }
        let turn = crate::math::atan2(t.dot(&e_r), t.z) - crate::math::atan2(ex, ez);
        let (st, ct) = crate::math::sin_cos(turn);
        // The turned angles' sines and cosines by the addition theorem: they stay in `sine`
        // and `cosine` for the planar iteration's first step.
        for (((u, phi), sin), cos) in b.u[..m]
            .iter_mut()
            .zip(&mut b.phi)
            .zip(&mut b.sine)
            .zip(&mut b.cosine)
        {
            *phi += turn;
            (*sin, *cos) = (*sin * ct + *cos * st, *cos * ct - *sin * st);
            *u = e_r * *sin + Vec3::z() * *cos;
        }
        if let Some(dir) = self.direction {
            self.buf.u[n - 1] = dir;
        }
        e_r
    }

    /// [`minimise`](Self::minimise) without a track, a direction or cones, from the arc in the
    /// plane of the base axis `z` and `e_r` (the angles `phi_i` in `buf.phi`, `u_i = e_r sin
    /// phi_i + z cos phi_i`): the same Newton iteration on the Lagrangian of
    /// `E = sum w_i (1 - cos(phi_i - phi_{i-1}))` (`phi_0 = 0`) subject to the reach
    /// `sum r_i (sin phi_i, cos phi_i) = (t . e_r, t . z)`, whose Hessian is tridiagonal with
    /// scalar entries, the multiplier's system 2x2. It stays in the plane by construction,
    /// where the three-dimensional iteration from the same seed stays by symmetry.
    #[inline(always)]
    fn minimise_planar<S: crate::simd::Isa>(
        &mut self,
        simd: S,
        e_r: Vec3,
        cap: usize,
    ) -> BendingRun {
        let m = self.m();
        let inner_tol = 0.1 * self.tol;
        let goal = [self.target.dot(&e_r), self.target.z];
        let b = &mut *self.buf;
        let w = &b.stiffness;
        let mut iterations = 0;
        let mut small = false;
        let mut exact = false;
        let ok = loop {
            // `sine` and `cosine` hold the sines and cosines of every angle (the arc's, then
            // those of each step's angles); those of the bends come from them.
            let (sn, cs) = (&b.sine, &b.cosine);
            let (mut ex, mut ez) = (0.0, 0.0);
            for i in 0..m {
                ex += b.lengths[i] * sn[i];
                ez += b.lengths[i] * cs[i];
            }
            let miss = [goal[0] - ex, goal[1] - ez];
            if (miss[0] * miss[0] + miss[1] * miss[1]).sqrt() <= inner_tol && small {
                break true;
            }
            if iterations >= MAX_ITER.min(cap) {
                break false;
            }
            iterations += 1;
            // Per link: the bend's sine and cosine, the gradient, the constraint's column
            // C_i = r_i (cos phi_i, -sin phi_i); the least-squares multiplier
            // nu = -(C C^T)^-1 C g.
            let (mut cc, mut cg) = ([0.0; 3], [0.0; 2]);
            let (mut sp, mut cp) = (0.0, 1.0);
            for i in 0..m {
                let (si, ci) = (sn[i], cs[i]);
                // sin and cos of d_i = phi_i - phi_{i-1}.
                b.pivot[i] = si * cp - ci * sp;
                b.dinv[i][1] = ci * cp + si * sp;
                (sp, cp) = (si, ci);
            }
            for i in 0..m {
                let mut g = w[i] * b.pivot[i];
                if i + 1 < m {
                    g -= w[i + 1] * b.pivot[i + 1];
                }
                let r = b.lengths[i];
                let c = [r * cs[i], -r * sn[i]];
                cc[0] += c[0] * c[0];
                cc[1] += c[0] * c[1];
                cc[2] += c[1] * c[1];
                cg[0] += c[0] * g;
                cg[1] += c[1] * g;
                b.columns[i] = [g, c[0], c[1]];
            }
            let trace = (cc[0] + cc[2]).max(1e-300);
            let (c00, c11) = (cc[0] + 1e-9 * trace, cc[2] + 1e-9 * trace);
            let det = c00 * c11 - cc[1] * cc[1];
            let nu = [
                -(c11 * cg[0] - cc[1] * cg[1]) / det,
                -(c00 * cg[1] - cc[1] * cg[0]) / det,
            ];
            // The Hessian of the Lagrangian: diagonal w_i cos d_i + w_{i+1} cos d_{i+1} - r_i
            // nu . (sin phi_i, cos phi_i) (kept at least a fifth of w_i + w_{i+1} far from the
            // answer; after a step below EXACT_BELOW as it is, unless it vanishes: Newton's own
            // Hessian, indefinite or not, converges quadratically where the raised one would
            // not), upper
            // -w_{i+1} cos d_{i+1}; eliminated forward on the three right-hand sides. The first
            // is the Lagrangian's gradient g + C^T nu, not g: near the answer g is balanced by
            // the reach's multiplier, and H^-1 g and H^-1 C^T lambda would be large and cancel,
            // leaving the step rounding errors of their size (the same step in exact arithmetic,
            // with lambda shifted by nu).
            let mut up_prev = 0.0;
            for i in 0..m {
                let [g, c0, c1] = b.columns[i];
                b.columns[i][0] = g + c0 * nu[0] + c1 * nu[1];
                let mut h = w[i] * b.dinv[i][1];
                let mut gauss = w[i];
                let mut up = 0.0;
                if i + 1 < m {
                    let c = b.dinv[i + 1][1];
                    h += w[i + 1] * c;
                    gauss += w[i + 1];
                    up = -w[i + 1] * c;
                }
                let r = b.lengths[i];
                let h = h - r * (nu[0] * sn[i] + nu[1] * cs[i]);
                let mut h = if exact && h.abs() >= 1e-6 * gauss {
                    h
                } else {
                    h.max(0.2 * gauss)
                };
                if i > 0 {
                    let k = up_prev * b.pivot[i - 1];
                    h -= k * up_prev;
                    let prev_cols = b.columns[i - 1];
                    for (col, p) in b.columns[i].iter_mut().zip(prev_cols) {
                        *col -= k * p;
                    }
                }
                // (The bend's sine in `pivot[i]` is read above, before it is replaced.)
                b.pivot[i] = 1.0 / h;
                b.dinv[i][0] = up;
                up_prev = up;
            }
            // Back substitution: x_i = (r'_i - U_i x_{i+1}) / h'_i.
            for i in (0..m).rev() {
                let mut cols = b.columns[i];
                if i + 1 < m {
                    let (up, next) = (b.dinv[i][0], b.columns[i + 1]);
                    for (col, x) in cols.iter_mut().zip(next) {
                        *col -= up * x;
                    }
                }
                for col in &mut cols {
                    *col *= b.pivot[i];
                }
                b.columns[i] = cols;
            }
            // S = C H^-1 C^T (2x2), q = C H^-1 g; lambda = S^-1 (miss + q);
            // dphi_i = -y_i + Z_i lambda.
            let (mut s, mut q) = ([0.0; 4], [0.0; 2]);
            for i in 0..m {
                let r = b.lengths[i];
                let c = [r * cs[i], -r * sn[i]];
                let [y, z0, z1] = b.columns[i];
                q[0] += c[0] * y;
                q[1] += c[1] * y;
                s[0] += c[0] * z0;
                s[1] += c[0] * z1;
                s[2] += c[1] * z0;
                s[3] += c[1] * z1;
            }
            let damping = 1e-12 * (s[0] + s[3]).abs().max(1e-300);
            let (s0, s3) = (s[0] + damping, s[3] + damping);
            let det = s0 * s3 - s[1] * s[2];
            if !(det.is_finite() && det != 0.0) {
                break false;
            }
            let rhs = [miss[0] + q[0], miss[1] + q[1]];
            let lambda = [
                (s3 * rhs[0] - s[1] * rhs[1]) / det,
                (s0 * rhs[1] - s[2] * rhs[0]) / det,
            ];
            let mut largest = 0.0f64;
            // The end's second- and third-order motion under the step, `e` (the first order
            // is the miss): the link's `r (sin, cos)` moves by `r ((cos x - 1) (sin, cos) +
            // (sin x - x) (cos, -sin))`.
            let mut e = [0.0; 2];
            for (i, cols) in b.columns[..m].iter_mut().enumerate() {
                let [y, z0, z1] = *cols;
                let x = -y + z0 * lambda[0] + z1 * lambda[1];
                cols[0] = x;
                largest = largest.max(x.abs());
                let (half, sixth) = (0.5 * x * x, x * x * x * (1.0 / 6.0));
                e[0] -= b.lengths[i] * (half * sn[i] + sixth * cs[i]);
                e[1] -= b.lengths[i] * (half * cs[i] - sixth * sn[i]);
            }
            if !largest.is_finite() {
                break false;
            }
            let scale = if largest > MAX_TURN {
                MAX_TURN / largest
            } else {
                1.0
            };
            if largest <= CORRECT_BELOW {
                // The second-order correction: the smallest change in the Hessian's metric
                // that takes `e` back, `Z S^-1 (-e)` (the factored system's own columns),
                // so that the step misses by the fourth order of its size, not the second;
                // the last step then lands inside the tolerance instead of needing another.
                let back = [
                    -(s3 * e[0] - s[1] * e[1]) / det,
                    -(s0 * e[1] - s[2] * e[0]) / det,
                ];
                for cols in &mut b.columns[..m] {
                    cols[0] += cols[1] * back[0] + cols[2] * back[1];
                }
            }
            for (phi, cols) in b.phi[..m].iter_mut().zip(&b.columns) {
                *phi += cols[0] * scale;
            }
            crate::simd::sin_cos_into(simd, &b.phi[..m], &mut b.sine[..m], &mut b.cosine[..m]);
            small = largest <= STEP_TOL;
            exact = largest <= EXACT_BELOW;
        };
        // (The sines and cosines are those of the last angles: the loop ends before a step.)
        for i in 0..m {
            b.u[i] = e_r * b.sine[i] + Vec3::z() * b.cosine[i];
        }
        b.plane = ok.then(|| Vec3::new(-e_r.y, e_r.x, 0.0));
        BendingRun { iterations, ok }
    }
}

/// [`Bending::solve`] as work for the dispatcher.
struct Solve<'s, 'a> {
    bending: &'s mut Bending<'a>,
    start: &'s [Vec3],
}

/// [`Bending::arc`] as work for the dispatcher.
struct ArcSeed<'s, 'a> {
    bending: &'s mut Bending<'a>,
}

impl crate::simd::Kernel for ArcSeed<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn run<S: crate::simd::Isa>(self, simd: S) {
        self.bending.arc(simd);
    }
}

impl Bending<'_> {
    /// The seed of a solve from afar into `buf.u`: the planar arc of constant curvature through
    /// the base and the target (the last link along the direction, if one is given).
    pub(crate) fn arc_directions(&mut self) {
        crate::simd::dispatch(ArcSeed { bending: self });
    }
}

impl crate::simd::Kernel for Solve<'_, '_> {
    type Output = BendingRun;
    #[inline(always)]
    fn run<S: crate::simd::Isa>(self, simd: S) -> BendingRun {
        self.bending.solve_here(simd, self.start)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Action;

    /// Step I of a free chain without a goal direction from the arc through `target`: the
    /// planar iteration (`planar`) or the three-dimensional one; the run and the directions.
    fn from_arc(robot: &Robot, target: Vec3, tol: f64, planar: bool) -> (BendingRun, Vec<Vec3>) {
        let mut buf = BendingBuffers::new(robot);
        let mut bending = Bending {
            buf: &mut buf,
            target,
            direction: None,
            tol,
            max_iter: DEFAULT_CAP,
        };
        let plane = bending.arc(crate::simd::Baseline);
        let run = if planar {
            bending.minimise_planar(crate::simd::Baseline, plane, DEFAULT_CAP)
        } else {
            bending.minimise(None, DEFAULT_CAP)
        };
        (run, buf.u)
    }

    /// The planar iteration finds the shape of the three-dimensional one from the same arc (the
    /// least bending of a free chain), on random chains and targets: the same directions to
    /// well inside the tolerance, each of unit length, reaching the target.
    #[test]
    fn the_planar_iteration_is_the_three_dimensional_one() {
        let mut state = 17;
        let mut u = |lo: f64, hi: f64| crate::math::tests::uniform(&mut state, lo, hi);
        for case in 0..200 {
            let n = 2 + case % 29;
            let lengths: Vec<f64> = (0..n).map(|_| u(0.3, 2.0)).collect();
            let robot = Robot::straight(&lengths, Action::Direct).unwrap();
            let reach = robot.total_length();
            let target = Vec3::new(u(-1.0, 1.0), u(-1.0, 1.0), u(-1.0, 1.0)).normalize()
                * reach
                * u(0.05, 0.95);
            let tol = 1e-9 * reach;
            let mut shapes = Vec::new();
            for planar in [true, false] {
                let (run, u) = from_arc(&robot, target, tol, planar);
                assert!(run.ok, "case {case}, planar {planar}: {run:?}");
                let end: Vec3 = u.iter().zip(&lengths).map(|(u, r)| u * *r).sum();
                assert!((end - target).norm() <= 0.2 * tol, "case {case}");
                assert!(u.iter().all(|u| (u.norm() - 1.0).abs() < 1e-12));
                shapes.push(u);
            }
            let apart = shapes[0]
                .iter()
                .zip(&shapes[1])
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            // (Both stop once a step turns no link by more than STEP_TOL: the same minimum to
            // within that; another minimum would be far away.)
            assert!(
                apart < STEP_TOL,
                "case {case}: the shapes are {apart} apart"
            );
        }
    }

    /// The arc seed's half turn `x` solves `sin(x) = rho x` to rounding (read back from the
    /// turn between the first two links of equal length, `k r = 2 x r / reach`), for goals
    /// from near the base to full reach.
    #[test]
    fn the_arc_solves_its_equation() {
        let mut state = 5;
        for case in 0..400 {
            let n = 2 + case % 13;
            let robot = Robot::straight(&vec![0.7; n], Action::Direct).unwrap();
            let reach = robot.total_length();
            let rho = if case % 4 == 0 {
                1.0 - 10f64.powf(-crate::math::tests::uniform(&mut state, 1.0, 6.0))
            } else {
                crate::math::tests::uniform(&mut state, 0.01, 0.99)
            };
            let dir = Vec3::new(
                crate::math::tests::uniform(&mut state, -1.0, 1.0),
                crate::math::tests::uniform(&mut state, -1.0, 1.0),
                crate::math::tests::uniform(&mut state, 0.1, 1.0),
            )
            .normalize();
            let mut buf = BendingBuffers::new(&robot);
            let mut bending = Bending {
                buf: &mut buf,
                target: dir * (rho * reach),
                direction: None,
                tol: 1e-9 * reach,
                max_iter: DEFAULT_CAP,
            };
            bending.arc(crate::simd::Baseline);
            let turn = buf.u[0]
                .cross(&buf.u[1])
                .norm()
                .atan2(buf.u[0].dot(&buf.u[1]));
            let x = turn * reach / (2.0 * 0.7);
            let residual = (x.sin() - rho * x).abs();
            assert!(
                residual <= 1e-14,
                "case {case}: rho {rho}, x {x}, residual {residual:e}"
            );
        }
    }

    /// The planar iteration from the arc, with its second-order correction, lands inside the
    /// tolerance in 3.4 Newton steps on average for goals in open space, at most five (without
    /// the correction: 4.0, and up to six; the last step's own second order misses by more
    /// than the tolerance).
    #[test]
    fn the_planar_iteration_lands_sooner() {
        let mut state = 23;
        let mut u = |lo: f64, hi: f64| crate::math::tests::uniform(&mut state, lo, hi);
        let (mut most, mut total) = (0, 0);
        for case in 0..300 {
            let n = 3 + case % 22;
            let lengths: Vec<f64> = (0..n).map(|_| u(0.5, 1.5)).collect();
            let robot = Robot::straight(&lengths, Action::Direct).unwrap();
            let reach = robot.total_length();
            let target = Vec3::new(u(-1.0, 1.0), u(-1.0, 1.0), u(0.3, 1.0)).normalize()
                * reach
                * u(0.6, 0.95);
            let (run, u) = from_arc(&robot, target, 1e-9 * reach, true);
            assert!(run.ok, "case {case}: {run:?}");
            let end: Vec3 = u.iter().zip(&lengths).map(|(u, r)| u * *r).sum();
            assert!((end - target).norm() <= 1e-10 * reach, "case {case}");
            most = most.max(run.iterations);
            total += run.iterations;
        }
        assert!(most <= 5, "{most} iterations");
        assert!(total as f64 <= 3.5 * 300.0, "{total} iterations in all");
    }

    /// Near full reach and well off the base axis the chain is under tension: the gradient of
    /// the energy is large and balanced by the reach's multiplier. The planar and the
    /// three-dimensional steps are still Newton's to the last digits there (formed from the
    /// Lagrangian's gradient, not from the two large terms that cancel): on six unit links,
    /// goals at 90 to 98 % of the reach and 30 to 75 degrees off the axis (one of them,
    /// (-2.975, 2.965, 3.832), took the sixty iterations of the cap and FABRIK's fallback when
    /// its miss stalled at 2e-9).
    #[test]
    fn the_planar_step_keeps_its_digits_under_tension() {
        let robot = Robot::straight(&[1.0; 6], Action::Direct).unwrap();
        let mut targets = vec![Vec3::new(-2.97538113, 2.96490182, 3.831501)];
        for k in 0..400 {
            let rho = 0.9 + 0.08 * (k % 20) as f64 / 19.0;
            let off = (30.0 + 45.0 * (k / 20) as f64 / 19.0).to_radians();
            let azimuth = 0.37 * k as f64;
            targets.push(
                Vec3::new(
                    off.sin() * azimuth.cos(),
                    off.sin() * azimuth.sin(),
                    off.cos(),
                ) * (6.0 * rho),
            );
        }
        for (case, target) in targets.into_iter().enumerate() {
            let (run, _) = from_arc(&robot, target, 6e-9, true);
            assert!(
                run.ok && run.iterations <= 5,
                "case {case}: {target:?} {run:?}"
            );
            // The three-dimensional step, from the same arc.
            let (run, _) = from_arc(&robot, target, 6e-9, false);
            assert!(
                run.ok && run.iterations <= 6,
                "case {case}, 3-D: {target:?} {run:?}"
            );
        }
    }

    /// A curled chain under compression: near the answer the Lagrangian's Hessian is taken as
    /// it is (its diagonal nearly vanishes at the base joint), so the last steps converge
    /// quadratically, not at the rate the raised diagonal would leave (0.66 a step): a hundred
    /// unit links, the goal (-2.96, 12.99, 8.58) at 16 % of the reach, 14 iterations from the
    /// arc instead of 26.
    #[test]
    fn the_last_steps_take_the_hessian_as_it_is() {
        let robot = Robot::straight(&[1.0; 100], Action::Direct).unwrap();
        let target = Vec3::new(-2.960165697801579, 12.992604142635338, 8.576578454020721);
        let (run, _) = from_arc(&robot, target, 1e-7, true);
        assert!(run.ok && run.iterations <= 16, "{run:?}");
    }

    /// From the straight chain, the rest shape, a goal near its tip gets the least bending, the
    /// shape a solve from afar gives (the same link ends to rounding), not a tracking step.
    #[test]
    fn from_the_straight_chain_the_shape_is_the_least_bending() {
        let mut state = 29;
        let mut u = |lo: f64, hi: f64| crate::math::tests::uniform(&mut state, lo, hi);
        for case in 0..200 {
            let n = 3 + case % 10;
            let lengths: Vec<f64> = (0..n).map(|_| u(0.5, 1.5)).collect();
            let robot = Robot::straight(&lengths, Action::Direct).unwrap();
            let reach = robot.total_length();
            // Within a tenth of the reach of the straight tip, and folded starts far from it.
            let tip = Vec3::new(0.0, 0.0, reach);
            let goal = tip + Vec3::new(u(-1.0, 1.0), u(-1.0, 1.0), u(-1.0, -0.2)) * 0.06 * reach;
            let folded: Vec<[f64; 3]> = (0..n).map(|_| [u(1.0, 1.4), u(-0.3, 0.3), 0.0]).collect();
            let options = crate::SolveOptions::default();
            let ends = |start: &[[f64; 3]]| {
                let sol = robot.solve(&goal, start, &options).unwrap();
                assert_eq!(sol.status, crate::Status::Converged, "case {case}");
                robot.fk(&sol.angles).unwrap().positions
            };
            let (straight, afar) = (ends(&vec![[0.0; 3]; n]), ends(&folded));
            for (a, b) in straight.iter().zip(&afar) {
                assert!((a - b).norm() <= 1e-9 * reach, "case {case}: {a:?} {b:?}");
            }
        }
    }

    const DEFAULT_CAP: usize = 1000;
}

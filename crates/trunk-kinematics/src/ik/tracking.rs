//! Steps I and II of the default method in one, for constrained actuators: Newton steps in the
//! free activation angles.
//!
//! A robot whose actuators are constrained beyond bend cones — a 2-DOF actuator (one angle of
//! its activation sequence locked, paper section 4: "the DOFs number of spherical actuator can
//! be reduced from 3 to 2"), a braked joint (all three locked: "to lock the joints with passive
//! links"), a range `[lo, hi]` that is not symmetric about 0, or limits on a link whose limits
//! no cone of directions describes — has fewer freedoms than directions: a link's direction in
//! its parent's frame fixes its locked actuator's other angles, and with them its roll, so the
//! backbone of least bending and the free roll of [`crate::ik::step_one`] and
//! [`crate::ik::step_two`] no longer describe what the robot can do. Here the unknowns are the
//! free angles themselves: a locked angle is not a variable at all, a braked joint contributes
//! nothing, and every iterate lies inside the ranges.
//!
//! # Method
//! One iteration is one walk along the chain (frames, link ends and the global axis `w_k` of
//! every free angle, `d p_n / d t_k = w_k x (p_n - p_{i-1})`, see [`crate::ik::jacobian`]) and
//! the step of least weighted size that removes the residual `e` (the goal's miss, and the
//! direction's when one is given):
//!
//! ```text
//! dt = C J^T (J C J^T + lambda I)^-1 e,   C = diag(c_k),  c_k = (room of angle k)^2
//! ```
//!
//! a 3x3 (6x6 with a direction) system whatever the number of links, so that motion spreads
//! over the angles in proportion to their room. An angle at a bound that the step would push
//! out of its range is taken out of the system and the step solved again (an active set), and
//! the step is clamped into the ranges; no step turns an angle by more than [`MAX_TURN`]. A
//! bend cone bounds the angle between a link's line and its parent's, which depends on the
//! link's own angles only: a trial that bends a link out of its cone is refused, and the link
//! is held where it is for the rest of the solve (the step solved again without it). With
//! obstacles (a start clear of them), a trial that takes a link into one is refused as a step
//! that does not lower the residual is: no iterate enters an obstacle.
//! `lambda` is 0 while steps lower the residual (Newton's method, quadratic: a trajectory
//! step from the previous answer takes two iterations); a step that does not is refused and
//! `lambda` grows (Levenberg–Marquardt), which carries a solve from afar (a cold start, the
//! straight chain, which cannot shorten at first order) to the goal.
//!
//! Along a trajectory each step starts from the previous answer and moves it by the least
//! weighted motion, so the answer moves continuously with the goal: a constraint is entered
//! (an angle reaches its bound and stays there) and left (it moves back in) from the previous
//! step, and nothing is solved from scratch. The first trial of a step adds to Newton's step
//! the second-order part of the previous step (see [`Predictor`]), so that on a smooth path one
//! iteration a step suffices, and the answer's last walk is its measurement: a trajectory
//! step of a constrained robot costs one walk of the chain.
//!
//! # Dead ends
//! A redundant robot reaches most goals with many answers, and the one followed is fixed by
//! the path so far. Near the edge of the workspace that the ranges leave, a goal can be out
//! of reach of every answer near the current one (the miss has a local minimum with angles at
//! their bounds) though other answers reach it. The solve then stops with `max_iter` and the
//! answer where it stalled, and the trajectory goes on continuously from there; it does not
//! jump to another branch. On random trunks (5-10 links, ranges of 0.45-0.9 rad each way,
//! 2-DOF actuators and braked joints; paths of 2,000 steps) this happens on about one robot
//! in a hundred; damped least squares, from the same answers, misses goals on one robot in
//! seven.

use nalgebra::{SMatrix, SVector};

use crate::ik::problem::Problem;
use crate::model::rotation::{Axis, Mat3, rpy_from};
use crate::model::{Action, Robot, Vec3};
use crate::simd::Isa;

/// Largest change (radians) of one angle in one iteration.
const MAX_TURN: f64 = 0.4;

/// The pull of the angles towards the middles of their ranges, in the null space of the
/// residual: the step is `dt = z + C J^T M^-1 (e - J z)` with `z_k = kappa g_k (middle_k -
/// t_k)`, `g_k = c_k / half_k^2` and `kappa = CENTRING |e| / reach`. It is proportional to
/// the residual, so it vanishes at convergence (a solved goal stays solved, bit for bit) and
/// a trajectory step moves the answer towards the middles in proportion to the goal's step:
/// the same drift per distance travelled on a finer path, and no drift into the corners of
/// the ranges, where an answer pinned at several bounds can lose a goal that a less bent
/// configuration reaches.
const CENTRING: f64 = 1.0;

/// The clearance a link keeps from an obstacle it slides along, relative to the obstacle's
/// radius (see [`Contact`]).
const FLOOR: f64 = 0.02;

/// Largest damping (relative to the system's scale) before a solve counts as stalled.
const MAX_DAMPING: f64 = 1e8;

/// Iterations without a relative gain of [`GAIN`] after which a solve counts as stalled (the
/// nearest configuration of an unreachable goal, or a configuration pinned by the limits).
const STALL: usize = 6;
const GAIN: f64 = 1e-3;

/// Whether the default method solves `robot` here (see the module docs): some angle is locked,
/// or has a range not symmetric about 0, or is limited on a link whose limits the backbone of
/// least bending cannot describe by a cone.
pub(crate) fn constrained(robot: &Robot) -> bool {
    robot.links().iter().enumerate().any(|(i, link)| {
        link.angle_limits().is_some_and(|lims| {
            lims.iter().any(|[lo, hi]| lo == hi || *lo != -*hi)
                || crate::ik::step_one::inscribed_cone(robot, i).is_none()
        })
    })
}

/// The buffers of the tracking solver for one robot (part of a solve's workspace).
#[derive(Debug, Clone)]
pub(crate) struct TrackBuffers {
    /// Whether the robot is solved here ([`constrained`]).
    pub(crate) active: bool,
    /// What the robot allows each angle.
    ranges: Ranges,
    /// The current angles and a trial.
    pub(crate) angles: Vec<[f64; 3]>,
    trial: Vec<[f64; 3]>,
    /// Global axes of the three angles of every link and the links' starts, for the current
    /// angles and for the trial.
    axes: Vec<[Vec3; 3]>,
    pivots: Vec<Vec3>,
    trial_axes: Vec<[Vec3; 3]>,
    trial_pivots: Vec<Vec3>,
    /// The step, and which free angles it moves (not held at a bound).
    step: Vec<[f64; 3]>,
    moving: Vec<[bool; 3]>,
    /// The walk of `angles` (the last answer) whose axes are in `axes` and `pivots`.
    walk: Option<Walk>,
    /// What the last solve leaves for the next step of a trajectory (see [`Predictor`]).
    predictor: Predictor,
    /// Links held where they are for the rest of the solve: a trial bent them out of their
    /// cones.
    frozen: Vec<bool>,
    /// The start of the current solve and its first Newton step.
    origin: Vec<[f64; 3]>,
    first: Vec<[f64; 3]>,
}

/// The second-order part of a trajectory step, carried to the next step.
///
/// Newton's first step from the previous answer is the first-order motion along the goal's
/// step; what the further iterations add, `delta = answer - start - first step`, is the
/// second-order part (the path's curvature in angle space), which changes little from one step
/// to the next. The next step adds `s^2 delta` to its first Newton step, `s` the projection of
/// its goal step on this one: its first trial then misses by the third order of the goal step,
/// and one Newton step a trajectory step suffices where two were needed. The trial is walked
/// and kept only if it lowers the residual; a goal that does not move (`s = 0`) is untouched.
#[derive(Debug, Clone)]
struct Predictor {
    /// The goal of the last solve, and whether it converged from the answer before.
    goal: Vec3,
    /// The last goal step and its second-order part (valid when `ready`).
    goal_step: Vec3,
    delta: Vec<[f64; 3]>,
    ready: bool,
}

impl Predictor {
    /// The weight `s^2` of `delta` for a step to `goal`, or 0.
    fn weight(&self, goal: &Vec3) -> f64 {
        if !self.ready {
            return 0.0;
        }
        let d = goal - self.goal;
        let pp = self.goal_step.norm_squared();
        let dd = d.norm_squared();
        if !(pp > 0.0 && dd > 0.0) {
            return 0.0;
        }
        let dp = d.dot(&self.goal_step);
        // Only along a path that goes on in about the same direction at about the same pace.
        let s = dp / pp;
        if dp * dp < 0.5 * dd * pp || !(0.25..=2.0).contains(&s) {
            return 0.0;
        }
        s * s
    }
}

impl TrackBuffers {
    pub(crate) fn new(robot: &Robot) -> TrackBuffers {
        let n = robot.len();
        let quarter = std::f64::consts::FRAC_PI_2;
        let mut free = vec![[true; 3]; n];
        let mut lo = vec![[f64::NEG_INFINITY; 3]; n];
        let mut hi = vec![[f64::INFINITY; 3]; n];
        let mut compliance = vec![[quarter * quarter; 3]; n];
        let mut middle = vec![[0.0; 3]; n];
        let mut pull = vec![[0.0; 3]; n];
        for (i, link) in robot.links().iter().enumerate() {
            if let Some(lims) = link.angle_limits() {
                for (k, [l, h]) in lims.iter().enumerate() {
                    (lo[i][k], hi[i][k]) = (*l, *h);
                    free[i][k] = l < h;
                    let half = 0.5 * (h - l);
                    let room = half.min(quarter);
                    compliance[i][k] = room * room;
                    if free[i][k] && half.is_finite() {
                        middle[i][k] = 0.5 * (l + h);
                        pull[i][k] = compliance[i][k] / (half * half);
                    }
                }
            }
        }
        TrackBuffers {
            active: constrained(robot),
            ranges: Ranges {
                cones: robot
                    .links()
                    .iter()
                    .any(|l| l.bend_limit().is_some())
                    .then(|| {
                        robot
                            .links()
                            .iter()
                            .map(|l| l.bend_limit().is_some())
                            .collect()
                    }),
                free,
                lo,
                hi,
                compliance,
                middle,
                pull,
            },
            angles: vec![[0.0; 3]; n],
            trial: vec![[0.0; 3]; n],
            axes: vec![[Vec3::zeros(); 3]; n],
            pivots: vec![Vec3::zeros(); n],
            trial_axes: vec![[Vec3::zeros(); 3]; n],
            trial_pivots: vec![Vec3::zeros(); n],
            step: vec![[0.0; 3]; n],
            moving: vec![[false; 3]; n],
            walk: None,
            predictor: Predictor {
                goal: Vec3::zeros(),
                goal_step: Vec3::zeros(),
                delta: vec![[0.0; 3]; n],
                ready: false,
            },
            frozen: vec![false; n],
            origin: vec![[0.0; 3]; n],
            first: vec![[0.0; 3]; n],
        }
    }
}

impl TrackBuffers {
    /// The error of the last answer as [`Robot::solve`] measures it (the goal's miss, plus
    /// `r_n |u_n - direction|` with a direction), from the solver's last walk of it.
    pub(crate) fn miss(&self, problem: &Problem<'_>, r_n: f64) -> Option<f64> {
        let walk = self.walk.as_ref()?;
        Some(crate::ik::measure::measured_error(
            problem, &walk.end, &walk.last, r_n,
        ))
    }
}

/// Per link and angle (x, y, z): whether it is free, its range, its weight `c_k`, the middle
/// of its range and the weight `g_k` of its pull towards it (0 where a bound is infinite; see
/// [`CENTRING`]).
#[derive(Debug, Clone)]
struct Ranges {
    /// Links with a bend limit (a cone about the parent's line), if any.
    cones: Option<Vec<bool>>,
    free: Vec<[bool; 3]>,
    lo: Vec<[f64; 3]>,
    hi: Vec<[f64; 3]>,
    compliance: Vec<[f64; 3]>,
    middle: Vec<[f64; 3]>,
    pull: Vec<[f64; 3]>,
}

impl Ranges {
    /// The unscaled centring step `z_k = g_k (middle_k - t)` of angle `k` of link `i` at `t`.
    #[inline(always)]
    fn centring(&self, i: usize, k: usize, t: f64) -> f64 {
        self.pull[i][k] * (self.middle[i][k] - t)
    }
}

/// What one walk of [`Robot::walk_axes`] returns: the end, the last link's projection and the
/// sums of the normal matrix.
#[derive(Debug, Clone, Copy)]
struct Walk {
    end: Vec3,
    last: Vec3,
    a: Mat3,
    b: Mat3,
    c: Mat3,
    /// `sum z_k w_k` and `sum z_k b_k` over the free angles, `z_k = g_k (middle_k - t_k)`:
    /// `J z = wz x p_n - bz` (position rows), `wz x T_n` (direction rows).
    wz: Vec3,
    bz: Vec3,
}

impl Walk {
    /// The weighted normal matrix `J C J^T` of the free angles. With `J_k = -[p_n]x w_k - b_k`
    /// (position rows) and `-[T_n]x w_k` (direction rows): `[e]x A [e]x^T + [e]x B + B^T [e]x^T
    /// + C`, `[e]x A [l]x^T + B^T [l]x^T` and `[l]x A [l]x^T`, `e = p_n`, `l = T_n`.
    #[inline(always)]
    fn normal<const R: usize>(&self) -> SMatrix<f64, R, R> {
        let ex = self.end.cross_matrix();
        let exa = ex * self.a;
        let ebt = ex * self.b;
        let pp = exa * ex.transpose() + ebt + ebt.transpose() + self.c;
        let mut m = SMatrix::<f64, R, R>::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&pp);
        if R == 6 {
            let lx = self.last.cross_matrix();
            let pd = (exa + self.b.transpose()) * lx.transpose();
            m.fixed_view_mut::<3, 3>(0, 3).copy_from(&pd);
            m.fixed_view_mut::<3, 3>(3, 0).copy_from(&pd.transpose());
            m.fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(lx * self.a * lx.transpose()));
        }
        m
    }

    /// `J z`, the motion of the residual's rows under the unscaled centring step `z`.
    #[inline(always)]
    fn centring<const R: usize>(&self) -> SVector<f64, R> {
        let mut jz = SVector::<f64, R>::zeros();
        jz.fixed_rows_mut::<3>(0)
            .copy_from(&(self.wz.cross(&self.end) - self.bz));
        if R == 6 {
            jz.fixed_rows_mut::<3>(3)
                .copy_from(&self.wz.cross(&self.last));
        }
        jz
    }
}

/// The link nearest an obstacle, for a solve beside obstacles: link `link`, the point `q` of
/// its segment nearest the sphere's centre, the unit normal `n` from the centre to `q`, its
/// clearance (distance minus radius) and the clearance to keep, `floor`.
///
/// When a step would take the link below `floor`, the step is solved again with one more row:
/// the clearance's first-order change `g . dt = floor - clearance` (0 for a link already nearer
/// than `floor`, which keeps its clearance), `g_k = w_k . ((q -
/// p_{i-1}) x n)` for the angles of links `i <= link` (the row of the point `q` along `n`).
/// The goal's rows stay as they were, so the answer slides along the obstacle towards the goal
/// (the robot's redundancy takes the link round) instead of stopping where a link meets it.
#[derive(Debug, Clone, Copy)]
struct Contact {
    link: usize,
    q: Vec3,
    n: Vec3,
    clearance: f64,
    floor: f64,
}

/// The activation matrix `A = R_c R_b R_a` of the order `[a, b, c]` (`xyz`: the x-y-z order,
/// in closed form) from the sines `s` and cosines `co` of the angles `(tx, ty, tz)`.
#[inline(always)]
fn activation(xyz: bool, [a, b, c]: [Axis; 3], s: &[f64; 3], co: &[f64; 3]) -> Mat3 {
    if xyz {
        rpy_from(*s, *co)
    } else {
        let (ia, ib, ic) = (a.index(), b.index(), c.index());
        elementary(c, s[ic], co[ic]) * elementary(b, s[ib], co[ib]) * elementary(a, s[ia], co[ia])
    }
}

/// The elementary rotation about `axis` with sine `s` and cosine `c`.
#[inline(always)]
fn elementary(axis: Axis, s: f64, c: f64) -> Mat3 {
    match axis {
        Axis::X => Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        Axis::Y => Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        Axis::Z => Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

/// The `atan2` arguments `(y, x)` of the turn about the unit axis `w` that takes `x` to `y`
/// (vectors with the same component along `w`): `(w . (x x y), x_perp . y_perp)`.
#[inline(always)]
fn turn_about(w: &Vec3, x: &Vec3, y: &Vec3) -> (f64, f64) {
    (w.dot(&x.cross(y)), x.dot(y) - x.dot(w) * y.dot(w))
}

/// The turns `(t_outer, t_inner)` about the orthogonal unit axes `outer` and `inner` with
/// `R(outer, t_outer) R(inner, t_inner) p = q` (unit `p`, `q`), both roots (Paden and Kahan's
/// second subproblem), as the `atan2` arguments `(y, x)` of `[t_outer, t_inner, t_outer',
/// t_inner']`: the middle vector `z = R(inner, t_inner) p` keeps `p`'s component along `inner`
/// and `q`'s along `outer`, and its third component along `inner x outer` is either root of
/// the unit length. Where no turn reaches `q` (the roots are complex), the real part: the
/// nearest direction.
#[inline(always)]
fn two_turns(outer: &Vec3, inner: &Vec3, p: &Vec3, q: &Vec3) -> ([f64; 4], [f64; 4]) {
    let (a, b) = (p.dot(inner), q.dot(outer));
    let normal = inner.cross(outer);
    let h = (1.0 - a * a - b * b).max(0.0).sqrt();
    let (mut y, mut x) = ([0.0; 4], [0.0; 4]);
    for (k, h) in [h, -h].into_iter().enumerate() {
        let z = inner * a + outer * b + normal * h;
        (y[2 * k], x[2 * k]) = turn_about(outer, &z, q);
        (y[2 * k + 1], x[2 * k + 1]) = turn_about(inner, p, &z);
    }
    (y, x)
}

/// [`Robot::tracking_seed`] as work for [`crate::simd::dispatch`].
struct Seed<'s> {
    robot: &'s Robot,
    buf: &'s TrackBuffers,
    start: &'s [[f64; 3]],
    directions: &'s [Vec3],
    out: &'s mut [[f64; 3]],
}

impl crate::simd::Kernel for Seed<'_> {
    type Output = Vec3;
    #[inline(always)]
    fn run<S: Isa>(self, simd: S) -> Vec3 {
        self.robot
            .seed_here(simd, self.buf, self.start, self.directions, self.out)
    }
}

impl Robot {
    /// The tracking solver's start for a solve from afar: every link turned onto its wanted
    /// direction `directions[i]` (global unit vectors, the arc seed of step I), link by link
    /// from the base, in closed form. The third angle of the activation order (the roll, which
    /// a 2-DOF actuator locks) stays at the start's value inside its range; a link's direction
    /// in its parent's frame then fixes the other two (of the two roots, the one nearer to its
    /// range, then the smaller turn), clamped into their ranges. A braked link, or one with the
    /// first or second angle locked, keeps the start's angles (clamped), and so does a link
    /// whose turned angles would break its bend cone. The result lies inside the ranges and
    /// every cone the start keeps; the Newton iterations take it the rest of the way. Returns
    /// the seed's end.
    pub(crate) fn tracking_seed(
        &self,
        buf: &TrackBuffers,
        start: &[[f64; 3]],
        directions: &[Vec3],
        out: &mut [[f64; 3]],
    ) -> Vec3 {
        crate::simd::dispatch(Seed {
            robot: self,
            buf,
            start,
            directions,
            out,
        })
    }

    #[inline(always)]
    fn seed_here<S: Isa>(
        &self,
        simd: S,
        buf: &TrackBuffers,
        start: &[[f64; 3]],
        directions: &[Vec3],
        out: &mut [[f64; 3]],
    ) -> Vec3 {
        let r = &buf.ranges;
        let xyz = self.order().is_xyz();
        let [a, b, c] = self.order().axes();
        let (ia, ib, ic) = (a.index(), b.index(), c.index());
        let unit = |k: usize| Vec3::from_fn(|j, _| f64::from(u8::from(j == k)));
        let (ea, eb) = (unit(ia), unit(ib));
        let mut frame = Mat3::identity();
        let (mut end, mut prev) = (Vec3::zeros(), Vec3::z());
        for (i, link) in self.links().iter().enumerate() {
            let mut t = [0.0; 3];
            for k in 0..3 {
                t[k] = start[i][k].clamp(r.lo[i][k], r.hi[i][k]);
            }
            let l = if link.along_z() {
                Vec3::z()
            } else {
                link.line() * (1.0 / link.length())
            };
            // The sines and cosines of the angles (the start's, clamped), four lanes at once.
            let trig = |t: &[f64; 3]| {
                let ([s], [c]) = simd.sin_cos4([[t[0], t[1], t[2], 0.0]]);
                ([s[0], s[1], s[2]], [c[0], c[1], c[2]])
            };
            let (mut sn, mut cs) = trig(&t);
            if r.free[i][ia] && r.free[i][ib] {
                let d = frame.transpose() * directions[i];
                let roll = elementary(c, sn[ic], cs[ic]);
                // Direct: d = Rc Rb Ra l, so Rb Ra l = Rc^T d. Inverse: d = Ra^T Rb^T Rc^T l,
                // so R(a, -ta) R(b, -tb) (Rc^T l) = d.
                let (roots, sign) = match link.action() {
                    Action::Direct => (two_turns(&eb, &ea, &l, &(roll.transpose() * d)), 1.0),
                    Action::Inverse => (two_turns(&ea, &eb, &(roll.transpose() * l), &d), -1.0),
                };
                let [t0, t1, t2, t3] = simd.atan2_4([roots.0], [roots.1])[0].map(|v| sign * v);
                let roots = match link.action() {
                    Action::Direct => [(t1, t0), (t3, t2)],
                    Action::Inverse => [(t0, t1), (t2, t3)],
                };
                let cost = |(ta, tb): (f64, f64)| {
                    let over = |v: f64, k: usize| (r.lo[i][k] - v).max(v - r.hi[i][k]).max(0.0);
                    (over(ta, ia) + over(tb, ib), ta * ta + tb * tb)
                };
                let best = if cost(roots[1]) < cost(roots[0]) {
                    roots[1]
                } else {
                    roots[0]
                };
                t[ia] = best.0.clamp(r.lo[i][ia], r.hi[i][ia]);
                t[ib] = best.1.clamp(r.lo[i][ib], r.hi[i][ib]);
                (sn, cs) = trig(&t);
            }
            let turned_by = |s: &[f64; 3], co: &[f64; 3]| {
                frame * link.action().orient(&activation(xyz, [a, b, c], s, co))
            };
            let mut turned = turned_by(&sn, &cs);
            if !link.bend_fits(&prev, &(turned * link.line())) {
                // A bend its cone does not allow: the start's own angles (the bend is theirs
                // alone, whatever the parent's frame).
                for k in 0..3 {
                    t[k] = start[i][k].clamp(r.lo[i][k], r.hi[i][k]);
                }
                (sn, cs) = trig(&t);
                turned = turned_by(&sn, &cs);
            }
            out[i] = t;
            prev = turned * link.line();
            end += prev;
            frame = link.child_frame(&turned);
        }
        end
    }
}

impl Robot {
    /// One walk of `angles`: the global axes of every angle (`axes[i][k]` for angle `k` of link
    /// `i`) and the links' starts; returns the end `p_n` and the last link's projection.
    ///
    /// With the parent's frame `F` and the link's frame `F R`, for the order a-b-c: direct
    /// action (`R = Rc Rb Ra`), `w_c = F e_c`, `w_b = F Rc e_b`, `w_a = F R e_a`; inverse
    /// (`R = Ra^T Rb^T Rc^T`), `w_a = -F e_a`, `w_b = -F Ra^T e_b`, `w_c = -F R e_c`: one product
    /// of matrices a link, as in forward kinematics.
    ///
    /// It also sums, over the free angles, `A = sum c_k w_k w_k^T`, `B = sum c_k w_k b_k^T`
    /// and `C = sum c_k b_k b_k^T` (`b_k = w_k x p_{i-1}`), from which [`Walk::normal`] puts
    /// together the weighted normal matrix without a second pass over the columns.
    #[inline(always)]
    fn walk_axes<S: Isa>(
        &self,
        simd: S,
        angles: &[[f64; 3]],
        ranges: &Ranges,
        axes: &mut [[Vec3; 3]],
        pivots: &mut [Vec3],
    ) -> Walk {
        let order = self.order();
        let xyz = order.is_xyz();
        let [a, b, c] = order.axes();
        let (ia, ib, ic) = (a.index(), b.index(), c.index());
        let mut frame = Mat3::identity();
        let mut p = Vec3::zeros();
        let mut last = Vec3::zeros();
        let (mut sa, mut sb, mut sc) = (Mat3::zeros(), Mat3::zeros(), Mat3::zeros());
        let (mut wz, mut bz) = (Vec3::zeros(), Vec3::zeros());
        for (i, (link, t)) in self.links().iter().zip(angles).enumerate() {
            pivots[i] = p;
            let ([s], [co]) = simd.sin_cos4([[t[0], t[1], t[2], 0.0]]);
            let activation =
                activation(xyz, [a, b, c], &[s[0], s[1], s[2]], &[co[0], co[1], co[2]]);
            let action = link.action();
            let turned = frame * action.orient(&activation);
            let w = &mut axes[i];
            match action {
                Action::Direct => {
                    w[ic] = frame.column(ic).into_owned();
                    w[ib] = frame * elementary(c, s[ic], co[ic]).column(ib);
                    w[ia] = turned.column(ia).into_owned();
                }
                Action::Inverse => {
                    w[ia] = -frame.column(ia).into_owned();
                    w[ib] = -(frame * elementary(a, s[ia], co[ia]).row(ib).transpose());
                    w[ic] = -turned.column(ic).into_owned();
                }
            }
            for k in 0..3 {
                if ranges.free[i][k] {
                    let (wk, ck) = (w[k], ranges.compliance[i][k]);
                    let bk = wk.cross(&p);
                    let cw = wk * ck;
                    sa += cw * wk.transpose();
                    sb += cw * bk.transpose();
                    sc += (bk * ck) * bk.transpose();
                    let zk = ranges.centring(i, k, t[k]);
                    wz += wk * zk;
                    bz += bk * zk;
                }
            }
            last = turned * link.line();
            p += last;
            frame = link.child_frame(&turned);
        }
        Walk {
            end: p,
            last,
            a: sa,
            b: sb,
            c: sc,
            wz,
            bz,
        }
    }

    /// The tracking solve of `problem` (see the module docs) into `buf.angles`; returns the
    /// iterations taken (at most `problem.max_iter`).
    pub(crate) fn solve_tracking(&self, problem: &Problem<'_>, buf: &mut TrackBuffers) -> usize {
        crate::simd::dispatch(Track {
            robot: self,
            problem,
            buf,
        })
    }

    /// The residual: the goal's miss, and `r_n (direction - u_n)` in rows 3..6.
    #[inline(always)]
    fn tracking_residual<const R: usize>(
        problem: &Problem<'_>,
        end: &Vec3,
        last: &Vec3,
    ) -> SVector<f64, R> {
        let mut e = SVector::<f64, R>::zeros();
        e.fixed_rows_mut::<3>(0).copy_from(&(problem.goal - end));
        if let (true, Some(d)) = (R == 6, &problem.direction) {
            let r = last.norm();
            e.fixed_rows_mut::<3>(3).copy_from(&((d - last / r) * r));
        }
        e
    }

    /// The column of angle axis `w` of the link starting at `pivot`.
    #[inline(always)]
    fn tracking_column<const R: usize>(
        w: &Vec3,
        pivot: &Vec3,
        end: &Vec3,
        last: &Vec3,
    ) -> SVector<f64, R> {
        let mut col = SVector::<f64, R>::zeros();
        col.fixed_rows_mut::<3>(0)
            .copy_from(&w.cross(&(end - pivot)));
        if R == 6 {
            col.fixed_rows_mut::<3>(3).copy_from(&w.cross(last));
        }
        col
    }

    /// The step `dt_k = c_k J_k . mu + kappa z_k = c_k w_k . (r_i x mu_p + T_n x mu_d) + kappa
    /// z_k` (`r_i = p_n - p_{i-1}`) of the moving angles into `buf.step`. An angle at a bound
    /// that the step pushes out of its range stops moving, and its column is taken out of `m`
    /// and its centring out of `jz`; returns the largest step and whether any angle stopped.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn tracking_step<const R: usize>(
        buf: &mut TrackBuffers,
        mu: &SVector<f64, R>,
        kappa: f64,
        end: &Vec3,
        last: &Vec3,
        m: &mut SMatrix<f64, R, R>,
        jz: &mut SVector<f64, R>,
        contact: Option<(&Contact, f64)>,
    ) -> (f64, bool) {
        let mu_p = Vec3::new(mu[0], mu[1], mu[2]);
        let turn_d = if R == 6 {
            last.cross(&Vec3::new(mu[3], mu[4], mu[5]))
        } else {
            Vec3::zeros()
        };
        let mut held = false;
        let mut big = 0.0f64;
        for i in 0..buf.ranges.free.len() {
            let mut v = (end - buf.pivots[i]).cross(&mu_p) + turn_d;
            if let Some((c, nu)) = contact
                && i <= c.link
            {
                v += (c.q - buf.pivots[i]).cross(&c.n) * nu;
            }
            for k in 0..3 {
                if !buf.moving[i][k] {
                    buf.step[i][k] = 0.0;
                    continue;
                }
                let t = buf.angles[i][k];
                let r = &buf.ranges;
                let zk = r.centring(i, k, t);
                let dt = r.compliance[i][k] * buf.axes[i][k].dot(&v) + kappa * zk;
                if (t <= r.lo[i][k] && dt < 0.0) || (t >= r.hi[i][k] && dt > 0.0) {
                    Self::take_out::<R>(buf, i, k, end, last, m, jz);
                    buf.step[i][k] = 0.0;
                    held = true;
                } else {
                    buf.step[i][k] = dt;
                    big = big.max(dt.abs());
                }
            }
        }
        (big, held)
    }

    /// Whether a link of the chain with starts `pivots` and end `end` enters an obstacle.
    fn enters(&self, problem: &Problem<'_>, pivots: &[Vec3], end: &Vec3) -> bool {
        (0..self.len()).any(|i| {
            let b = link_end(pivots, end, i);
            problem
                .obstacles
                .iter()
                .any(|s| s.intersects_segment(&pivots[i], &b))
        })
    }

    /// The link of the current walk (starts `buf.pivots`, end `end`) nearest an obstacle.
    fn nearest_contact(
        &self,
        problem: &Problem<'_>,
        buf: &TrackBuffers,
        end: &Vec3,
    ) -> Option<Contact> {
        let mut best: Option<Contact> = None;
        for i in 0..self.len() {
            let (a, b) = (buf.pivots[i], link_end(&buf.pivots, end, i));
            let ab = b - a;
            let len2 = ab.norm_squared();
            for s in problem.obstacles {
                let t = if len2 > 0.0 {
                    ((s.centre - a).dot(&ab) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let q = a + ab * t;
                let away = q - s.centre;
                let d = away.norm();
                let clearance = d - s.radius;
                if d > 0.0 && best.is_none_or(|c| clearance < c.clearance) {
                    best = Some(Contact {
                        link: i,
                        q,
                        n: away / d,
                        clearance,
                        floor: FLOOR * s.radius,
                    });
                }
            }
        }
        best
    }

    /// For a [`Contact`], over the moving angles: `a = J C g` (the goal rows' motion under the
    /// contact row's step), `b = g^T C g` and `g . z` (the contact row's motion under the
    /// unscaled centring step).
    #[inline(always)]
    fn contact_terms<const R: usize>(
        buf: &TrackBuffers,
        c: &Contact,
        end: &Vec3,
        last: &Vec3,
    ) -> (SVector<f64, R>, f64, f64) {
        let mut a = SVector::<f64, R>::zeros();
        let (mut b, mut gz) = (0.0, 0.0);
        for i in 0..=c.link {
            let arm = (c.q - buf.pivots[i]).cross(&c.n);
            for k in 0..3 {
                if !buf.moving[i][k] {
                    continue;
                }
                let w = &buf.axes[i][k];
                let g = w.dot(&arm);
                let ck = buf.ranges.compliance[i][k];
                a += Self::tracking_column::<R>(w, &buf.pivots[i], end, last) * (ck * g);
                b += ck * g * g;
                gz += g * buf.ranges.centring(i, k, buf.angles[i][k]);
            }
        }
        (a, b, gz)
    }

    /// Takes angle `k` of link `i` out of the step: its column out of `m`, its centring out
    /// of `jz`; it stops moving.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn take_out<const R: usize>(
        buf: &mut TrackBuffers,
        i: usize,
        k: usize,
        end: &Vec3,
        last: &Vec3,
        m: &mut SMatrix<f64, R, R>,
        jz: &mut SVector<f64, R>,
    ) {
        let col = Self::tracking_column::<R>(&buf.axes[i][k], &buf.pivots[i], end, last);
        *m -= col * (col.transpose() * buf.ranges.compliance[i][k]);
        *jz -= col * buf.ranges.centring(i, k, buf.angles[i][k]);
        buf.moving[i][k] = false;
    }

    /// Takes the frozen links' angles out of the step: their columns out of `m`, their
    /// centring out of `jz`.
    #[inline(always)]
    fn freeze<const R: usize>(
        buf: &mut TrackBuffers,
        end: &Vec3,
        last: &Vec3,
        m: &mut SMatrix<f64, R, R>,
        jz: &mut SVector<f64, R>,
    ) {
        for i in 0..buf.frozen.len() {
            if !buf.frozen[i] {
                continue;
            }
            for k in 0..3 {
                if buf.moving[i][k] {
                    Self::take_out::<R>(buf, i, k, end, last, m, jz);
                }
            }
        }
    }

    /// Whether the trial (link starts in `buf.trial_pivots`, end `end`) bends a link that is
    /// not frozen out of its cone while the current angles (link starts in `buf.pivots`, end
    /// `current_end`) keep it inside; such links are frozen.
    fn bent_out(&self, buf: &mut TrackBuffers, end: &Vec3, current_end: &Vec3) -> bool {
        let Some(cones) = &buf.ranges.cones else {
            return false;
        };
        let line = |p: &[Vec3], i: usize, end: &Vec3| link_end(p, end, i) - p[i];
        let mut any = false;
        let (mut prev, mut prev_now) = (Vec3::z(), Vec3::z());
        for (i, link) in self.links().iter().enumerate() {
            let (t, now) = (
                line(&buf.trial_pivots, i, end),
                line(&buf.pivots, i, current_end),
            );
            if cones[i]
                && !buf.frozen[i]
                && !link.bend_fits(&prev, &t)
                && link.bend_fits(&prev_now, &now)
            {
                buf.frozen[i] = true;
                any = true;
            }
            (prev, prev_now) = (t, now);
        }
        any
    }

    /// The step of one iteration into `buf.step` (see the module docs): the damped weighted
    /// least-norm step of the residual `e`, solved again without the angles it pushes out of
    /// their ranges, and with the [`Contact`]'s row when it would take the nearest link below
    /// its floor (a Schur complement of the bordered system). Returns the largest turn (NaN if
    /// the system could not be solved).
    #[inline(always)]
    fn solve_step<const R: usize>(
        buf: &mut TrackBuffers,
        (m, jz): (&mut SMatrix<f64, R, R>, &mut SVector<f64, R>),
        e: &SVector<f64, R>,
        (kappa, damping): (f64, f64),
        contact: Option<&Contact>,
        (end, last): (&Vec3, &Vec3),
    ) -> f64 {
        let mut big = f64::NAN;
        for _pass in 0..4 {
            let mut damped = *m;
            for k in 0..R {
                damped[(k, k)] += damping;
            }
            let Some(chol) = damped.cholesky() else {
                break;
            };
            let mut mu = chol.solve(&(e - *jz * kappa));
            let mut row = None;
            if let Some(c) = contact {
                let (a, b, gz) = Self::contact_terms::<R>(buf, c, end, last);
                let change = a.dot(&mu) + kappa * gz;
                // Down to the floor, and no nearer; a link already nearer (the start of a
                // solve beside an obstacle) keeps its clearance, so that nothing jumps.
                let target = (c.floor - c.clearance).min(0.0);
                if change < target {
                    let minv_a = chol.solve(&a);
                    let s = b - a.dot(&minv_a);
                    if s > 1e-12 * b && s.is_finite() {
                        let nu = (target - kappa * gz - a.dot(&mu)) / s;
                        mu -= minv_a * nu;
                        row = Some((c, nu));
                    }
                }
            }
            let held;
            (big, held) = Self::tracking_step::<R>(buf, &mu, kappa, end, last, m, jz, row);
            if !held {
                break;
            }
        }
        big
    }

    #[inline(always)]
    fn track_rows<S: Isa, const R: usize>(
        &self,
        simd: S,
        problem: &Problem<'_>,
        buf: &mut TrackBuffers,
    ) -> usize {
        let n = self.len();
        // A start that is the last answer (the next step of a trajectory) was walked last;
        // any other is walked, inside the ranges (a locked angle at its value).
        let (mut walk, continued) = match buf.walk {
            Some(walk) if same_bits(&buf.angles, problem.start) => (walk, true),
            _ => {
                for i in 0..n {
                    for k in 0..3 {
                        buf.angles[i][k] =
                            problem.start[i][k].clamp(buf.ranges.lo[i][k], buf.ranges.hi[i][k]);
                    }
                }
                let walk = self.walk_axes(
                    simd,
                    &buf.angles,
                    &buf.ranges,
                    &mut buf.axes,
                    &mut buf.pivots,
                );
                (walk, false)
            }
        };
        let mut predict = if continued {
            buf.predictor.weight(&problem.goal)
        } else {
            0.0
        };
        buf.origin.copy_from_slice(&buf.angles);
        buf.frozen.fill(false);
        let inner = 0.25 * problem.tol;
        let reach = self.total_length();
        // With obstacles (and a start clear of them), no iterate enters one.
        let guard_obstacles =
            !problem.obstacles.is_empty() && !self.enters(problem, &buf.pivots, &walk.end);
        if guard_obstacles {
            // Beside obstacles the step keeps its clearance (see [`Contact`]); the second-order
            // prediction, which knows nothing of them, is not added.
            predict = 0.0;
        }
        let mut e = Self::tracking_residual::<R>(problem, &walk.end, &walk.last);
        let mut err = e.norm();
        let mut damping = 0.0;
        let mut iterations = 0;
        let mut stalled = 0;
        while err > inner && iterations < problem.max_iter {
            iterations += 1;
            let (end, last) = (walk.end, walk.last);
            let mut m = walk.normal::<R>();
            let mut jz = walk.centring::<R>();
            let kappa = CENTRING * err / reach;
            buf.moving.copy_from_slice(&buf.ranges.free);
            if buf.ranges.cones.is_some() {
                Self::freeze::<R>(buf, &end, &last, &mut m, &mut jz);
            }
            let scale = m.trace() / R as f64;
            if !(scale > 0.0 && scale.is_finite()) {
                break;
            }
            let contact = if guard_obstacles {
                self.nearest_contact(problem, buf, &end)
            } else {
                None
            };
            let big = Self::solve_step::<R>(
                buf,
                (&mut m, &mut jz),
                &e,
                (kappa, (damping + 1e-12) * scale),
                contact.as_ref(),
                (&end, &last),
            );
            if !big.is_finite() {
                break;
            }
            let s = if big > MAX_TURN { MAX_TURN / big } else { 1.0 };
            if iterations == 1 {
                for i in 0..n {
                    for k in 0..3 {
                        buf.first[i][k] = s * buf.step[i][k];
                    }
                }
            }
            for i in 0..n {
                for k in 0..3 {
                    let mut t = buf.angles[i][k] + s * buf.step[i][k];
                    if predict > 0.0 && buf.moving[i][k] {
                        t += predict * buf.predictor.delta[i][k];
                    }
                    buf.trial[i][k] = t.clamp(buf.ranges.lo[i][k], buf.ranges.hi[i][k]);
                }
            }
            let trial = self.walk_axes(
                simd,
                &buf.trial,
                &buf.ranges,
                &mut buf.trial_axes,
                &mut buf.trial_pivots,
            );
            if self.bent_out(buf, &trial.end, &end) {
                // A link left its cone: it stays where it is for the rest of this solve, and
                // the step is solved again without it (the refused trial counts).
                continue;
            }
            if guard_obstacles && self.enters(problem, &buf.trial_pivots, &trial.end) {
                // A link would enter an obstacle: a shorter, more cautious step.
                damping = (damping * 8.0).max(1e-3);
                if damping > MAX_DAMPING {
                    break;
                }
                continue;
            }
            let te = Self::tracking_residual::<R>(problem, &trial.end, &trial.last);
            let terr = te.norm();
            if terr < err {
                std::mem::swap(&mut buf.angles, &mut buf.trial);
                std::mem::swap(&mut buf.axes, &mut buf.trial_axes);
                std::mem::swap(&mut buf.pivots, &mut buf.trial_pivots);
                stalled = if terr > (1.0 - GAIN) * err {
                    stalled + 1
                } else {
                    0
                };
                (walk, e, err) = (trial, te, terr);
                predict = 0.0;
                damping *= 0.25;
                if damping < 1e-9 {
                    damping = 0.0;
                }
                if stalled >= STALL || big == 0.0 {
                    break;
                }
            } else if predict > 0.0 {
                // The predicted second-order part did not help: the plain Newton step.
                predict = 0.0;
            } else {
                damping = (damping * 8.0).max(1e-3);
                if damping > MAX_DAMPING {
                    break;
                }
            }
        }
        buf.walk = Some(walk);
        // The second-order part of this step, for the next (see [`Predictor`]).
        let p = &mut buf.predictor;
        p.ready = continued && iterations > 0 && err <= inner;
        if p.ready {
            for i in 0..n {
                for k in 0..3 {
                    p.delta[i][k] = buf.angles[i][k] - buf.origin[i][k] - buf.first[i][k];
                }
            }
        }
        p.goal_step = problem.goal - p.goal;
        p.goal = problem.goal;
        iterations
    }
}

/// [`Robot::solve_tracking`] as work for [`crate::simd::dispatch`]: compiled for CPUs with AVX2
/// and FMA too (its sines and cosines are the token's).
struct Track<'s, 'p> {
    robot: &'s Robot,
    problem: &'s Problem<'p>,
    buf: &'s mut TrackBuffers,
}

impl crate::simd::Kernel for Track<'_, '_> {
    type Output = usize;
    #[inline(always)]
    fn run<S: Isa>(self, simd: S) -> usize {
        match self.problem.direction {
            None => self.robot.track_rows::<S, 3>(simd, self.problem, self.buf),
            Some(_) => self.robot.track_rows::<S, 6>(simd, self.problem, self.buf),
        }
    }
}

/// The end of link `i` of a chain with link starts `pivots` and end `end`.
#[inline(always)]
fn link_end(pivots: &[Vec3], end: &Vec3, i: usize) -> Vec3 {
    pivots.get(i + 1).copied().unwrap_or(*end)
}

/// Whether `a` and `b` hold the same angles, bit for bit.
fn same_bits(a: &[[f64; 3]], b: &[[f64; 3]]) -> bool {
    a.len() == b.len()
        && a.as_flattened()
            .iter()
            .zip(b.as_flattened())
            .all(|(x, y)| x.to_bits() == y.to_bits())
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // (per link and angle, as the ranges are indexed)
mod tests {
    use super::*;
    use crate::math::tests::uniform;
    use crate::model::Link;
    use crate::model::rotation::ActivationOrder;

    /// A random robot of every kind: straight and curved links (with end faces), direct and
    /// inverse actions, every order; ranges that leave the roll at a value (2-DOF), lock
    /// every angle (braked) or are uneven.
    fn random_robot(state: &mut u64, case: usize) -> Robot {
        let n = 2 + case % 9;
        let orders = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"];
        let order: ActivationOrder = orders[case % 6].parse().unwrap();
        let links = (0..n)
            .map(|i| {
                let r = uniform(state, 0.3, 1.5);
                let mut link = if (case + i).is_multiple_of(3) {
                    let line = Vec3::new(uniform(state, -0.3, 0.3), uniform(state, -0.3, 0.3), 1.0);
                    let (s, c) = crate::math::sin_cos(uniform(state, -0.4, 0.4));
                    Link::curved(line.normalize() * r).with_end_face(elementary(Axis::X, s, c))
                } else {
                    Link::straight(r)
                };
                if (case / 2 + i) % 2 == 1 {
                    link = link.with_action(Action::Inverse);
                }
                let mut lims = [[0.0; 2]; 3];
                for lim in &mut lims {
                    let lo = uniform(state, -0.9, 0.1);
                    *lim = [lo, lo + uniform(state, 0.3, 1.2)];
                }
                match (case + 2 * i) % 4 {
                    0 => {
                        let c = order.axes()[2].index();
                        let v = uniform(state, -0.3, 0.3);
                        lims[c] = [v, v];
                    }
                    1 if i > 0 => {
                        for lim in &mut lims {
                            let v = uniform(state, -0.3, 0.3);
                            *lim = [v, v];
                        }
                    }
                    _ => {}
                }
                link = link.with_angle_limits(lims);
                if (case + i) % 5 == 1 {
                    link = link.with_bend_limit(uniform(state, 0.2, 0.6));
                }
                link
            })
            .collect();
        Robot::with_order(links, order).unwrap()
    }

    /// Both roots of the two turns take `p` onto `q`, and one of them is the pair of turns
    /// that made `q`.
    #[test]
    fn two_turns_are_both_roots() {
        let mut state = 3;
        let e = [Vec3::x(), Vec3::y(), Vec3::z()];
        for case in 0..3000 {
            let (o, i) = (case % 3, (case / 3 + 1 + case % 3) % 3);
            if o == i {
                continue;
            }
            let (outer, inner) = (e[o], e[i]);
            let p = Vec3::new(
                uniform(&mut state, -1.0, 1.0),
                uniform(&mut state, -1.0, 1.0),
                uniform(&mut state, -1.0, 1.0),
            )
            .normalize();
            let (to, ti) = (
                uniform(&mut state, -3.0, 3.0),
                uniform(&mut state, -3.0, 3.0),
            );
            let rot = |w: &Vec3, t: f64| {
                nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(*w), t)
            };
            let q = rot(&outer, to) * rot(&inner, ti) * p;
            let (y, x) = two_turns(&outer, &inner, &p, &q);
            let t: [f64; 4] = std::array::from_fn(|k| crate::math::atan2(y[k], x[k]));
            let roots = [(t[0], t[1]), (t[2], t[3])];
            for (a, b) in roots {
                let got = rot(&outer, a) * rot(&inner, b) * p;
                assert!((got - q).norm() < 1e-12, "case {case}: {got} vs {q}");
            }
            let wrap = |x: f64| {
                (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
            };
            let found = roots.iter().any(|(a, b)| {
                let same = |x: f64, y: f64| wrap(x - y).abs() < 1e-7;
                same(*a, to) && same(*b, ti)
            });
            // (Near the fold, where both roots meet, the pair that made q may be either.)
            assert!(
                found || (roots[0].0 - roots[1].0).abs() < 1e-6,
                "case {case}: {roots:?} vs {to}, {ti}"
            );
        }
    }

    /// A direction that a link realises from its parent's frame (FK of random angles inside
    /// the ranges, the roll at the start's) is met exactly: single links of every kind, and
    /// the first link of every chain; with the start's roll and the braked links' angles
    /// kept, inside every range; the returned end is the seed's.
    #[test]
    fn the_seed_turns_a_link_onto_a_reachable_direction() {
        let mut state = 7;
        for case in 0..1200 {
            let robot = random_robot(&mut state, case);
            let n = robot.len();
            let buf = TrackBuffers::new(&robot);
            let r = &buf.ranges;
            let c = robot.order().axes()[2].index();
            let mut start = vec![[0.0; 3]; n];
            let mut wanted = vec![[0.0; 3]; n];
            for i in 0..n {
                for k in 0..3 {
                    start[i][k] = uniform(&mut state, r.lo[i][k], r.hi[i][k]);
                    wanted[i][k] = uniform(&mut state, r.lo[i][k], r.hi[i][k]);
                }
                wanted[i][c] = start[i][c];
            }
            let pose = robot.fk(&wanted).unwrap();
            let dirs: Vec<Vec3> = pose.projections.iter().map(|p| p.normalize()).collect();
            let mut seed = vec![[0.0; 3]; n];
            let end = robot.tracking_seed(&buf, &start, &dirs, &mut seed);
            let got = robot.fk(&seed).unwrap();
            let along = got.projections[0].normalize().dot(&dirs[0]);
            if robot.links()[0].bend_fits(&Vec3::z(), &pose.projections[0]) {
                assert!(along > 1.0 - 1e-12, "case {case}: {along}");
            }
            for i in 0..n {
                assert_eq!(
                    seed[i][c], start[i][c],
                    "case {case}, link {i}: the roll moved"
                );
                for k in 0..3 {
                    assert!(r.lo[i][k] <= seed[i][k] && seed[i][k] <= r.hi[i][k]);
                    if !r.free[i][k] {
                        assert_eq!(seed[i][k], r.lo[i][k]);
                    }
                }
            }
            assert!((end - got.positions[n]).norm() < 1e-12 * robot.total_length());
        }
    }

    /// Directions no range realises give a seed inside the ranges all the same, braked links
    /// untouched, every bend inside its cone (the start's are).
    #[test]
    fn the_seed_stays_inside_the_ranges() {
        let mut state = 11;
        for case in 0..600 {
            let robot = random_robot(&mut state, case);
            let n = robot.len();
            let buf = TrackBuffers::new(&robot);
            let r = &buf.ranges;
            let start = vec![[0.0; 3]; n];
            let dirs: Vec<Vec3> = (0..n)
                .map(|_| {
                    Vec3::new(
                        uniform(&mut state, -1.0, 1.0),
                        uniform(&mut state, -1.0, 1.0),
                        uniform(&mut state, -1.0, 1.0),
                    )
                    .normalize()
                })
                .collect();
            let mut seed = vec![[0.0; 3]; n];
            robot.tracking_seed(&buf, &start, &dirs, &mut seed);
            // (A bend is a function of the link's own angles: the clamped start's bends are
            // those of its pose.)
            let clamped: Vec<[f64; 3]> = (0..n)
                .map(|i| std::array::from_fn(|k| start[i][k].clamp(r.lo[i][k], r.hi[i][k])))
                .collect();
            let (pose, at_start) = (robot.fk(&seed).unwrap(), robot.fk(&clamped).unwrap());
            let (mut prev, mut prev_start) = (Vec3::z(), Vec3::z());
            for (i, link) in robot.links().iter().enumerate() {
                let (p, q) = (pose.projections[i], at_start.projections[i]);
                if link.bend_fits(&prev_start, &q) {
                    assert!(
                        link.bend_fits(&prev, &p),
                        "case {case}, link {i}: out of its cone"
                    );
                }
                (prev, prev_start) = (p, q);
            }
            for i in 0..n {
                for k in 0..3 {
                    assert!(seed[i][k].is_finite());
                    assert!(r.lo[i][k] <= seed[i][k] && seed[i][k] <= r.hi[i][k]);
                    if !r.free[i][k] {
                        assert_eq!(seed[i][k], r.lo[i][k]);
                    }
                }
            }
        }
    }
}

//! Paper step I: the geometric backbone solver.
//!
//! From an end-effector goal, find link-end points `p_1 .. p_n` with exact link lengths
//! `|p_i - p_{i-1}| = r_i` (`r_i` the length of the kinematic line, the chord of a curved
//! link) that reach the goal, starting from the points of the start configuration. Then one
//! geometric step ([`Robot::correct`], paper step II) turns the projections `p_i - p_{i-1}`
//! into exact joint angles, with [`Policy::Nearest`] to stay close to the start (or
//! [`Policy::Limits`] when any link has angle limits).
//!
//! # Method
//! FABRIK (forward and backward reaching inverse kinematics, Aristidou & Lasenby 2011):
//!
//! * *forward reaching* puts `p_n` on the goal and walks to the base, re-placing each
//!   `p_{i-1}` at distance `r_i` from `p_i` along the line to its old position;
//! * *backward reaching* puts `p_0` back on the origin and walks out again.
//!
//! Constraints are applied inside the passes:
//!
//! * **bend limits** (a cone per joint around the direction of the previous link, the base z
//!   axis for link 1): each new link direction is projected onto its cone; the last backward
//!   pass projects against the final predecessor, so the returned points honour every cone;
//! * **spherical obstacles**: a segment that enters a sphere is turned about its fixed end, by
//!   the smallest angle, until it is tangent to the sphere (plus a tiny margin) — the segment is
//!   pushed out along the segment-sphere normal;
//! * **goal direction**: `p_{n-1} = goal - r_n direction` is fixed in the forward pass and the
//!   last link is laid along `direction` in the backward pass, so the chain `1 .. n-1` reaches
//!   for the shifted goal.
//!
//! Improvements over plain FABRIK:
//!
//! * **exact closure**: after every iteration one pair of consecutive links `k, k+1` is
//!   re-solved in closed form so that the end lands on the target: `p_{k+1}` moves by the
//!   remaining error `delta`, `p_k` goes to the point nearest its old one on the circle at
//!   distance `r_k` from `p_{k-1}` and `r_{k+1}` from the new `p_{k+1}`, and the links after the
//!   pair are translated by `delta` (their directions, and so their bends, unchanged). Pairs are
//!   tried from the end towards the base until one is feasible and keeps the constraints. The
//!   chain then reaches the goal to rounding at once, instead of converging linearly (slowly
//!   near full extension, and with bend limits);
//! * **straight-out start** for goals at or beyond full reach: every link aimed at the goal
//!   (the nearest reachable configuration when unconstrained, the exact answer at full reach);
//! * **collinear start**: a chain lying on the line from the base through the goal (for
//!   example the all-zero start with a goal on the z axis) can never leave that line under
//!   FABRIK; it is bent by a small deterministic zig-zag first;
//! * the best configuration seen is kept, and iteration stops once it stalls.
//!
//! The solver's buffers belong to the method that runs it (the paper's method, or the default
//! method around obstacles): a [`crate::Solver`] keeps them from call to call, the trajectory
//! and batch runners per task, so that a step allocates nothing (and no iteration ever does).

use crate::geometric::Policy;
use crate::ik::problem::{Problem, Sphere};
use crate::model::{Robot, Vec3};
use crate::simd;

/// Iterations without improvement after which the backbone solver gives up.
const STALL_LIMIT: usize = 12;

/// A unit vector perpendicular to the unit vector `a` (deterministic).
#[inline]
pub(crate) fn perpendicular(a: &Vec3) -> Vec3 {
    let helper = if a.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    a.cross(&helper).normalize()
}

/// `v / |v|`, or `fallback` when `v` is (numerically) zero (one square root and one division).
#[inline]
fn unit_or(v: Vec3, fallback: &Vec3) -> Vec3 {
    let n = v.norm();
    if n > 1e-300 { v * (1.0 / n) } else { *fallback }
}

/// `r v / |v|`, or `r fallback()` when `v` is (numerically) zero: the unit vector along `v`
/// scaled to the length `r`, with one division and the fallback only computed when needed
/// (and the unit vector first if `r / |v|` would overflow).
///
/// `r / |v|` is taken as `|v| (r / |v|^2)`: the square root and the division side by side
/// instead of one waiting for the other (a FABRIK pass is a chain of these, one per link).
#[inline(always)]
fn scaled_or(v: Vec3, r: f64, fallback: impl FnOnce() -> Vec3) -> Vec3 {
    let x = v.norm_squared();
    let n = x.sqrt();
    // (An infinite or NaN `k`, as for a subnormal `x`, takes the careful branch.)
    let k = n * (r / x);
    if n > 1e-300 && k <= f64::MAX {
        v * k
    } else if n > 1e-300 {
        v * (1.0 / n) * r
    } else {
        fallback() * r
    }
}

/// The unit vector at angle `acos(cos)` from the unit `axis`, in the half-plane of `u`.
#[inline]
fn at_angle(u: &Vec3, axis: &Vec3, cos: f64, sin: f64) -> Vec3 {
    let w = u - axis * u.dot(axis);
    let wn = w.norm();
    let w = if wn > 1e-12 {
        w / wn
    } else {
        perpendicular(axis)
    };
    axis * cos + w * sin
}

/// Cone constraint `(cos, sin)` of a bend limit, shrunk by a hair so that rounding in the
/// geometric step cannot push a bend over its limit.
#[derive(Debug, Clone, Copy)]
struct Cone {
    cos: f64,
    sin: f64,
}

impl Cone {
    fn new(limit: f64) -> Cone {
        let limit = (limit - 1e-11).max(0.0);
        Cone {
            cos: limit.cos(),
            sin: limit.sin(),
        }
    }

    /// Project the unit `u` onto the cone of half-angle `limit` around the unit `axis`.
    #[inline]
    fn project(&self, u: Vec3, axis: &Vec3) -> Vec3 {
        if u.dot(axis) >= self.cos {
            u
        } else {
            at_angle(&u, axis, self.cos, self.sin)
        }
    }

    #[inline]
    fn holds(&self, u: &Vec3, axis: &Vec3) -> bool {
        u.dot(axis) >= self.cos - 1e-12
    }
}

/// Turn the segment from the fixed point `a` along the unit `u` (length `r`) out of every
/// sphere it enters, by the smallest angle about `a`; returns the new direction.
#[inline]
fn push_out(a: &Vec3, mut u: Vec3, r: f64, spheres: &[Sphere], margin: f64) -> Vec3 {
    for s in spheres {
        if s.radius <= 0.0 {
            continue;
        }
        let big = s.radius + margin;
        let w = s.centre - a;
        let d2 = w.norm_squared();
        if d2 <= big * big {
            continue; // the fixed end is inside: only the other pass can help
        }
        let t = w.dot(&u).clamp(0.0, r);
        if (a + u * t - s.centre).norm_squared() >= big * big {
            continue;
        }
        let d = d2.sqrt();
        let axis = w / d;
        let tangent2 = d2 - big * big;
        // Largest cos of the angle to the centre that keeps the segment outside.
        let cos = if r * r >= tangent2 {
            tangent2.sqrt() / d
        } else {
            (r * r + tangent2) / (2.0 * r * d)
        };
        let cos = cos.clamp(-1.0, 1.0);
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        u = at_angle(&u, &axis, cos, sin);
    }
    u
}

/// The free backward pass over `p_0 .. p_m` (`m = lengths.len()`): `p_0` on the origin, then
/// each link from the new `p_{i-1}` towards `aim(old p_i)`, re-scaled to its length `r_i`; a
/// degenerate link takes the direction of the link before it (the base `z` axis for link 1).
#[inline(always)]
fn reach_out(p: &mut [Vec3], lengths: &[f64], aim: impl Fn(Vec3) -> Vec3) {
    let mut a = Vec3::zeros();
    p[0] = a;
    let mut before = (Vec3::z(), 1.0);
    for (q, &r) in p[1..].iter_mut().zip(lengths) {
        let s = scaled_or(aim(*q) - a, r, || before.0 * (1.0 / before.1));
        a += s;
        *q = a;
        before = (s, r);
    }
}

/// The backbone solver's buffers, and the constants of the robot it needs, kept across
/// solves of one robot (part of a method value).
#[derive(Debug, Clone)]
pub(crate) struct BackboneBuffers {
    lengths: Vec<f64>,
    /// Cone of joint i (0-based link index), if the link has a bend limit.
    cones: Vec<Option<Cone>>,
    /// Whether any link has a bend limit.
    any_cone: bool,
    /// The robot's total length.
    total: f64,
    /// [`Policy::Limits`] when any link has angle limits, else [`Policy::Nearest`].
    pub(crate) policy: Policy,
    /// Current points `p_0 .. p_n`.
    pub(crate) p: Vec<Vec3>,
    /// Best points seen.
    best: Vec<Vec3>,
    /// The desired projections handed to the geometric step.
    pub(crate) projections: Vec<[f64; 3]>,
}

impl BackboneBuffers {
    /// Buffers for `robot`.
    pub(crate) fn new(robot: &Robot) -> BackboneBuffers {
        let n = robot.len();
        let cones: Vec<Option<Cone>> = robot
            .links()
            .iter()
            .map(|l| l.bend_limit().map(Cone::new))
            .collect();
        BackboneBuffers {
            lengths: robot.links().iter().map(|l| l.length()).collect(),
            any_cone: cones.iter().any(Option::is_some),
            cones,
            total: robot.total_length(),
            policy: if robot.links().iter().any(|l| l.angle_limits().is_some()) {
                Policy::Limits
            } else {
                Policy::Nearest
            },
            p: vec![Vec3::zeros(); n + 1],
            best: vec![Vec3::zeros(); n + 1],
            projections: vec![[0.0; 3]; n],
        }
    }
}

/// The state of one backbone solve, on the buffers of a [`BackboneBuffers`].
struct Backbone<'a> {
    lengths: &'a [f64],
    /// Cone of joint i (0-based link index), if the link has a bend limit.
    cones: &'a [Option<Cone>],
    /// Current points `p_0 .. p_n`.
    p: &'a mut [Vec3],
    /// Best points seen.
    best: &'a mut [Vec3],
    goal: Vec3,
    direction: Option<Vec3>,
    obstacles: &'a [Sphere],
    margin: f64,
}

impl Backbone<'_> {
    #[inline(always)]
    fn n(&self) -> usize {
        self.lengths.len()
    }

    /// Index of the last point the free chain must bring onto `target()`.
    #[inline(always)]
    fn m(&self) -> usize {
        if self.direction.is_some() {
            self.n() - 1
        } else {
            self.n()
        }
    }

    /// The point `p_m` must reach: the goal, or `goal - r_n direction`.
    #[inline(always)]
    fn target(&self) -> Vec3 {
        match &self.direction {
            Some(d) => self.goal - d * self.lengths[self.n() - 1],
            None => self.goal,
        }
    }

    /// Error of the current points, measured like [`Robot::solve`] measures angles.
    #[inline(always)]
    fn error(&self) -> f64 {
        let n = self.n();
        let mut e = (self.p[n] - self.goal).norm();
        if let Some(d) = &self.direction {
            let r = self.lengths[n - 1];
            e += r * ((self.p[n] - self.p[n - 1]) / r - d).norm();
        }
        e
    }

    /// Place `p_i = p_{i-1} + r_i u` for the wanted unit direction `u` of link i (1-based),
    /// after the cone and obstacle constraints; returns the direction used.
    #[inline]
    fn place_out(&mut self, i: usize, u: Vec3, prev: &Vec3) -> Vec3 {
        let r = self.lengths[i - 1];
        let mut u = u;
        if let Some(c) = &self.cones[i - 1] {
            u = c.project(u, prev);
        }
        if !self.obstacles.is_empty() {
            u = push_out(&self.p[i - 1], u, r, self.obstacles, self.margin);
            if let Some(c) = &self.cones[i - 1] {
                u = c.project(u, prev);
            }
        }
        self.p[i] = self.p[i - 1] + u * r;
        u
    }

    /// Backward reaching: from the base out, each link towards its old end (or `aim`).
    ///
    /// `FREE`: no link has a cone and there are no obstacles (the caller branches once per
    /// solve), so each link is only re-scaled to its length along the wanted direction.
    #[inline(always)]
    fn backward<const FREE: bool>(&mut self, aim: Option<Vec3>) {
        let n = self.n();
        self.p[0] = Vec3::zeros();
        if FREE {
            let last = self.m();
            let p = &mut self.p[..=n];
            let lengths = &self.lengths[..n];
            match aim {
                Some(g) => reach_out(&mut p[..=last], &lengths[..last], |_| g),
                None => reach_out(&mut p[..=last], &lengths[..last], |q| q),
            }
            if let Some(d) = &self.direction {
                p[n] = p[n - 1] + d * lengths[n - 1];
            }
            return;
        }
        let mut prev = Vec3::z();
        for i in 1..=n {
            let wanted = match (&self.direction, &aim) {
                (Some(d), _) if i == n => *d,
                (_, Some(g)) => unit_or(g - self.p[i - 1], &prev),
                _ => unit_or(self.p[i] - self.p[i - 1], &prev),
            };
            prev = self.place_out(i, wanted, &prev);
        }
    }

    /// Forward reaching: the end on the goal, then towards the base (`FREE` as for
    /// [`backward`](Self::backward)). With `keep`, the current points are kept in `best` (the
    /// best seen): copied there first, or, when `FREE`, left where they are with the new points
    /// written into the other buffer (the two buffers swap roles: no copy).
    #[inline(always)]
    fn forward<const FREE: bool>(&mut self, keep: bool) {
        let n = self.n();
        let m = self.m();
        if FREE {
            if keep {
                std::mem::swap(&mut self.p, &mut self.best);
            }
            let p = &mut *self.p;
            p[n] = self.goal;
            if let Some(d) = &self.direction {
                p[n - 1] = self.goal - d * self.lengths[n - 1];
            }
            // Links m, m-1, .. 1 from the fixed end `b` towards their old starts; a degenerate
            // link takes the direction of the link after it (`z` after the last one).
            let mut b = p[m];
            let mut after = (self.direction.unwrap_or_else(Vec3::z), 1.0);
            let lengths = self.lengths[..m].iter().rev();
            if keep {
                let old = &self.best[..m];
                for ((q, &o), &r) in p[..m].iter_mut().zip(old).rev().zip(lengths) {
                    let s = scaled_or(b - o, r, || after.0 * (1.0 / after.1));
                    b -= s;
                    *q = b;
                    after = (s, r);
                }
            } else {
                for (q, &r) in p[..m].iter_mut().rev().zip(lengths) {
                    let s = scaled_or(b - *q, r, || after.0 * (1.0 / after.1));
                    b -= s;
                    *q = b;
                    after = (s, r);
                }
            }
            return;
        }
        if keep {
            self.best.copy_from_slice(self.p);
        }
        self.p[n] = self.goal;
        let mut next: Option<Vec3> = self.direction;
        if let Some(d) = &self.direction {
            self.p[n - 1] = self.goal - d * self.lengths[n - 1];
        }
        for i in (1..=m).rev() {
            // Direction of link i, from p_{i-1} to p_i.
            let fallback = next.unwrap_or_else(Vec3::z);
            let mut u = unit_or(self.p[i] - self.p[i - 1], &fallback);
            if let (Some(nd), Some(c)) = (&next, self.cones.get(i).copied().flatten()) {
                // Joint i+1 bends between link i and link i+1.
                u = c.project(u, nd);
            }
            let r = self.lengths[i - 1];
            if !self.obstacles.is_empty() {
                u = -push_out(&self.p[i], -u, r, self.obstacles, self.margin);
            }
            self.p[i - 1] = self.p[i] - u * r;
            next = Some(u);
        }
    }

    /// Whether link i (1-based) of the current points keeps its cone and clears the obstacles.
    fn link_ok(&self, i: usize) -> bool {
        let r = self.lengths[i - 1];
        let u = (self.p[i] - self.p[i - 1]) / r;
        let cone_ok = match &self.cones[i - 1] {
            None => true,
            Some(c) => {
                let prev = if i == 1 {
                    Vec3::z()
                } else {
                    (self.p[i - 1] - self.p[i - 2]) / self.lengths[i - 2]
                };
                c.holds(&u, &prev)
            }
        };
        cone_ok
            && self.obstacles.iter().all(|s| {
                s.radius <= 0.0 || s.segment_distance(&self.p[i - 1], &self.p[i]) >= s.radius
            })
    }

    /// Exact closure (see the module docs): move the end of the free chain onto its target by
    /// re-solving one pair of consecutive links in closed form and translating everything after
    /// the pair. Pairs are tried from the end towards the base; the first that is feasible,
    /// keeps the constraints and lowers the error is kept. Returns the new error.
    #[inline(always)]
    fn close<const FREE: bool>(&mut self, err: f64) -> f64 {
        let m = self.m();
        if m < 2 {
            return err;
        }
        let delta = self.target() - self.p[m];
        for k in (1..m).rev() {
            if let Some(new) = self.close_pair::<FREE>(k, &delta, err) {
                return new;
            }
        }
        err
    }

    /// Links `k, k+1` (1-based) from the fixed `p_{k-1}` to `p_{k+1} + delta`: the circle of
    /// points at distance `r_k` from `p_{k-1}` and `r_{k+1}` from the new end, its point nearest
    /// the current `p_k`; links after the pair keep their directions (they are translated), so
    /// only the bends at joints `k .. k+2` change.
    /// (With `FREE`, no constraint to check.)
    #[inline(always)]
    fn close_pair<const FREE: bool>(&mut self, k: usize, delta: &Vec3, err: f64) -> Option<f64> {
        let n = self.n();
        let a = self.p[k - 1];
        let (r1, r2) = (self.lengths[k - 1], self.lengths[k]);
        let t = self.p[k + 1] + delta;
        let to = t - a;
        let d = to.norm();
        if !(d > 0.0 && d <= r1 + r2 && d >= (r1 - r2).abs()) {
            return None;
        }
        let e = to / d;
        let x = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
        let h = (r1 * r1 - x * x).max(0.0).sqrt();
        let v = self.p[k] - a;
        // The side of the old joint, scaled to the circle's radius `h`.
        let side = scaled_or(v - e * v.dot(&e), h, || perpendicular(&e));
        let saved = (self.p[k], self.p[k + 1]);
        // `x^2 + h^2 = r1^2` and `(d - x)^2 + h^2 = r2^2`: the joint is at distance `r1` from
        // `a` and `r2` from `t` to rounding, with no normalisation (and the pair ends on `t`).
        let joint = a + (e * x + side);
        self.p[k] = joint;
        self.p[k + 1] = t;
        let shift = self.p[k + 1] - saved.1;
        for q in &mut self.p[k + 2..] {
            *q += shift;
        }
        let last = if self.obstacles.is_empty() {
            (k + 2).min(n)
        } else {
            n
        };
        let ok = FREE || (k..=last).all(|i| self.link_ok(i));
        let new = self.error();
        if ok && new < err {
            Some(new)
        } else {
            for q in &mut self.p[k + 2..] {
                *q -= shift;
            }
            (self.p[k], self.p[k + 1]) = saved;
            None
        }
    }

    /// The backbone iteration from the start points in `p` (`FREE`: no cones and no
    /// obstacles, see [`backward`](Self::backward)); `far` for a goal at or beyond full reach
    /// without a direction. Returns the iterations used and whether the best points seen are
    /// the current ones in `p` (else they are in `best`): the best points are only kept aside
    /// when an iteration is about to leave them (see [`forward`](Self::forward)).
    #[inline(always)]
    fn run<const FREE: bool>(
        &mut self,
        far: bool,
        total: f64,
        inner_tol: f64,
        max_iter: usize,
    ) -> (usize, bool) {
        if far {
            self.backward::<FREE>(Some(self.goal));
        } else {
            self.unbend_collinear(total);
        }
        let mut best = self.error();
        let mut best_in_p = true;
        let mut iterations = 0;
        if !far || !FREE {
            let mut stall = 0;
            while iterations < max_iter && best > inner_tol && stall < STALL_LIMIT {
                self.forward::<FREE>(best_in_p);
                best_in_p = false;
                self.backward::<FREE>(None);
                iterations += 1;
                let mut err = self.error();
                if err > inner_tol {
                    err = self.close::<FREE>(err);
                }
                if err < best * (1.0 - 1e-6) {
                    stall = 0;
                } else {
                    stall += 1;
                }
                if err < best {
                    best = err;
                    best_in_p = true;
                }
            }
        }
        (iterations, best_in_p)
    }

    /// Bend a chain that lies on the line from the base through the goal (zig-zag of 1% of
    /// each link perpendicular to it), which FABRIK could never leave.
    #[inline(always)]
    fn unbend_collinear(&mut self, scale: f64) {
        let n = self.n();
        let axis = scaled_or(self.goal, 1.0, || unit_or(self.p[n], &Vec3::z()));
        let off = |q: &Vec3| (q - axis * q.dot(&axis)).norm();
        // (`p_0` is the origin; the first link usually decides.)
        let collinear =
            self.p[1..].iter().all(|q| off(q) <= 1e-9 * scale) && off(&self.goal) <= 1e-9 * scale;
        if !collinear {
            return;
        }
        let side = perpendicular(&axis);
        for i in 1..n {
            let sign = if i % 2 == 1 { 1.0 } else { -1.0 };
            self.p[i] += side * (sign * 0.01 * self.lengths[i - 1]);
        }
    }
}

/// [`Backbone::run`] as work for [`simd::dispatch`], so that it is also compiled for CPUs
/// with AVX2 (everything it calls is `#[inline(always)]`, bar the cold fallbacks): the
/// three-operand encoding saves the register copies of the baseline target. It uses no fused
/// operations, so both clones compute the same points bit for bit.
struct Iterate<'s, 'a, const FREE: bool> {
    bone: &'s mut Backbone<'a>,
    far: bool,
    total: f64,
    inner_tol: f64,
    max_iter: usize,
}

impl<const FREE: bool> simd::Kernel for Iterate<'_, '_, FREE> {
    type Output = (usize, bool);
    #[inline(always)]
    fn run<S: simd::Isa>(self, _: S) -> (usize, bool) {
        self.bone
            .run::<FREE>(self.far, self.total, self.inner_tol, self.max_iter)
    }
}

impl Robot {
    /// FABRIK from the points in `bb.p` (see the module docs); the projections of the best
    /// points seen are left in `bb.projections`. Returns the iterations used.
    pub(crate) fn fabrik(&self, problem: &Problem<'_>, bb: &mut BackboneBuffers) -> usize {
        let total = bb.total;
        let mut bone = Backbone {
            lengths: &bb.lengths,
            cones: &bb.cones,
            p: &mut bb.p,
            best: &mut bb.best,
            goal: problem.goal,
            direction: problem.direction,
            obstacles: problem.obstacles,
            margin: 1e-10 * total,
        };
        // Stop a little inside the tolerance: the geometric step and FK add rounding.
        let inner_tol = 0.1 * problem.tol;
        let far = problem.direction.is_none() && problem.goal.norm() >= total - 0.5 * problem.tol;
        // One branch per solve: without cones and obstacles the passes only re-scale links.
        let max_iter = problem.max_iter;
        let (iterations, best_in_p) = if bb.any_cone || !problem.obstacles.is_empty() {
            simd::dispatch(Iterate::<false> {
                bone: &mut bone,
                far,
                total,
                inner_tol,
                max_iter,
            })
        } else {
            simd::dispatch(Iterate::<true> {
                bone: &mut bone,
                far,
                total,
                inner_tol,
                max_iter,
            })
        };
        // (The buffers may have swapped roles: the points are those of `bone`'s slices.)
        let best = if best_in_p { bone.p } else { bone.best };
        for ((t, w), r) in bb
            .projections
            .iter_mut()
            .zip(best.windows(2))
            .zip(&bb.lengths)
        {
            let d = w[1] - w[0];
            // The passes keep every link's length to rounding; points no pass has re-scaled
            // (a cap of zero iterations after the start was nudged off a straight line) are
            // put back on the links' lengths here.
            let norm = d.norm();
            *t = if (norm - r).abs() <= 1e-12 * r || norm == 0.0 {
                d.into()
            } else {
                (d * (r / norm)).into()
            };
        }
        iterations
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cone_projection_lands_on_the_boundary() {
        let c = Cone::new(0.3);
        let axis = Vec3::z();
        let u = Vec3::new(1.0, 0.0, 0.0);
        let p = c.project(u, &axis);
        assert!((p.dot(&axis).acos() - 0.3).abs() < 1e-9);
        assert!(p.y.abs() < 1e-15 && p.x > 0.0);
        let inside = Vec3::new(0.1, 0.0, 1.0).normalize();
        assert_eq!(c.project(inside, &axis), inside);
        // Opposite direction: any boundary direction, still on the cone.
        let p = c.project(-axis, &axis);
        assert!((p.dot(&axis).acos() - 0.3).abs() < 1e-9);
    }

    #[test]
    fn scaled_or_neither_overflows_nor_divides_by_zero() {
        // |v| ~ 5e-160 (from subnormal squares, so only roughly): r / |v| overflows.
        let v = Vec3::new(3e-160, 4e-160, 0.0);
        let s = scaled_or(v, 1e150, Vec3::z);
        assert!((s - Vec3::new(6e149, 8e149, 0.0)).norm() <= 1e147, "{s}");
        assert_eq!(
            scaled_or(Vec3::zeros(), 2.0, Vec3::x),
            Vec3::new(2.0, 0.0, 0.0)
        );
        let s = scaled_or(Vec3::new(0.0, 3.0, 4.0), 10.0, Vec3::x);
        assert!((s - Vec3::new(0.0, 6.0, 8.0)).norm() <= 1e-14, "{s}");
    }

    #[test]
    fn push_out_clears_the_sphere() {
        let s = [Sphere::new(Vec3::new(0.0, 0.0, 2.0), 0.5)];
        let a = Vec3::zeros();
        let u0 = Vec3::new(0.01, 0.0, 1.0).normalize();
        assert_eq!(
            push_out(&a, u0, 1.0, &s, 1e-12),
            u0,
            "too short to reach it"
        );
        for r in [1.7, 3.0] {
            let u = push_out(&a, u0, r, &s, 1e-12);
            let d = s[0].segment_distance(&a, &(a + u * r));
            assert!((0.5..0.5 + 1e-6).contains(&d), "r {r}: {d}");
        }
    }
}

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

use crate::error::{Error, Result};
use crate::fastmath;
use crate::robot::{Action, Robot, Vec3};
use crate::rotation::{Mat3, rot_x, rot_y, unwrap_near};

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

/// One link's correction: angles about the parent's x and y axes and their sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correction {
    /// Correction about x (radians).
    pub fx: f64,
    /// Correction about y (radians).
    pub fy: f64,
    /// Axis sequence S.
    pub sequence: Sequence,
}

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

    fn clear(&mut self) {
        self.corrections.clear();
        self.local.clear();
        self.angles.clear();
        self.within_limits = true;
    }
}

/// The rotation that turns the 2-D vector `u` onto the direction of `v`, counter-clockwise.
#[inline]
fn turn(u: (f64, f64), v: (f64, f64)) -> Turn {
    let (s, c) = (u.0 * v.1 - u.1 * v.0, u.0 * v.0 + u.1 * v.1);
    let h = fastmath::hypot(s, c);
    Turn {
        s,
        c,
        sin: if h > 0.0 { s / h } else { 0.0 },
        cos: if h > 0.0 { c / h } else { 1.0 },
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
        fastmath::atan2(self.s, self.c)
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

/// Solve `C_S(fx, fy) a = b` for both roots of sequence `seq` (`|a| = |b|` assumed).
///
/// For S = 1 the x rotation must bring the y component of `a` to `b_y` (paper eq. 6); it exists
/// iff `a_y^2 + a_z^2 >= b_y^2` (the negation of eq. 9). Its two roots put the z component at
/// `+-h`, `h^2 = a_y^2 + a_z^2 - b_y^2`; the y rotation then turns `(a_x, h)` onto `(b_x, b_z)`.
/// S = 2 exchanges the roles of x and y (eqs. 7-8, 12). Tangent cases (`h = 0`) give one root;
/// `a` along the first axis with `b` on it gives the root 0 (eq. 6 has no unique angle).
/// Each root is handed to `root(fx, fy)`.
#[inline]
fn solve_pair(a: &Vec3, b: &Vec3, seq: Sequence, mut root: impl FnMut(Turn, Turn)) {
    let (ax, ay, az) = (a.x, a.y, a.z);
    let (bx, by, bz) = (b.x, b.y, b.z);
    let (h2, scale) = match seq {
        Sequence::XY => h_squared([ay, az, by], [bx, bz, ax]),
        Sequence::YX => h_squared([az, ax, bx], [by, bz, ay]),
    };
    // Rounding in h2 is a few ulps of `scale`; below that the sequence has no root.
    if h2 < -16.0 * f64::EPSILON * scale {
        return;
    }
    let h = h2.max(0.0).sqrt();
    let signs: &[f64] = if h > 0.0 { &[1.0, -1.0] } else { &[1.0] };
    for &sign in signs {
        let h = sign * h;
        let (fx, fy) = match seq {
            Sequence::XY => (turn((ay, az), (by, h)), turn((h, ax), (bz, bx))),
            Sequence::YX => (turn((ay, h), (by, bz)), turn((az, ax), (h, bx))),
        };
        root(fx, fy);
    }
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
    #[inline]
    fn trace(&self) -> f64 {
        self.fx.cos + self.fy.cos + self.fx.cos * self.fy.cos
    }

    /// The correction matrix `C` (what `Correction::matrix` gives, to rounding).
    #[inline]
    fn matrix(&self) -> Mat3 {
        let (sx, cx, sy, cy) = (self.fx.sin, self.fx.cos, self.fy.sin, self.fy.cos);
        match self.sequence {
            // Ry(fy) Rx(fx) and Rx(fx) Ry(fy), multiplied out.
            Sequence::XY => Mat3::new(cy, sy * sx, sy * cx, 0.0, cx, -sx, -sy, cy * sx, cy * cx),
            Sequence::YX => Mat3::new(cy, 0.0, sy, sx * sy, cx, -sx * cy, -cx * sy, sx, cx * cy),
        }
    }

    /// The new local rotation `R_i^{i-1}` of a joint with `action` and rotation `old`.
    #[inline]
    fn local(&self, action: Action, old: &Mat3) -> Mat3 {
        let c = self.matrix();
        match action {
            Action::Direct => c * old,
            Action::Inverse => old * c.transpose(),
        }
    }

    /// The correction as output (the only place its angles are computed).
    fn correction(&self) -> Correction {
        Correction {
            fx: self.fx.angle(),
            fy: self.fy.angle(),
            sequence: self.sequence,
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
}

impl Robot {
    /// Every candidate correction of link `i` (0-based) whose parent frame is `parent`; with
    /// `all = false` the S = 2 roots only when S = 1 has none (all that `Smallest` and `Nearest`
    /// ever look at, and half the work). Written into `out` (no copies of the candidates).
    fn link_candidates(
        &self,
        i: usize,
        parent: &Mat3,
        old: &Mat3,
        target: &Vec3,
        all: bool,
        out: &mut Candidates,
    ) -> Result<()> {
        let link = &self.links()[i];
        let line = link.line();
        let length = link.length();
        let got = target.norm();
        let within = (got - length).abs() <= LENGTH_TOLERANCE * length;
        if !within {
            return Err(Error::ProjectionLength {
                link: i + 1,
                expected: length,
                got,
                tolerance: LENGTH_TOLERANCE,
            });
        }
        // T_D (eq. 29), rescaled to the exact length so that eq. 11 holds to rounding.
        let desired = parent.transpose() * target * (length / got);
        let (a, b) = match link.action() {
            // C T_F = T_D with T_F = R T^pr (eq. 28).
            Action::Direct => (old * line, desired),
            // R C^T T^pr || T_D  <=>  C (R^T T_D) = T^pr.
            Action::Inverse => (old.transpose() * desired, *line),
        };
        out.count = 0;
        out.s1 = 0;
        for seq in [Sequence::XY, Sequence::YX] {
            if seq == Sequence::YX && !all && out.count > 0 {
                break;
            }
            solve_pair(&a, &b, seq, |fx, fy| {
                out.items[out.count] = Candidate {
                    fx,
                    fy,
                    sequence: seq,
                };
                out.count += 1;
            });
            if seq == Sequence::XY {
                out.s1 = out.count;
            }
        }
        debug_assert!(out.count > 0, "the paper proves one sequence always exists");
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
        let m = match self.links()[i].action() {
            Action::Direct => *local,
            Action::Inverse => local.transpose(),
        };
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
    /// assert!((pose.end() - nalgebra::Vector3::new(25.0, 25.0, 25.0)).norm() < 1e-12);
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
        self.check_rows("angles", angles)?;
        self.check_rows("projections", projections)?;
        let n = self.len();
        step.clear();
        let mut parent = Mat3::identity();
        let mut parent_dir = Vec3::z();
        let mut cands = Candidates::EMPTY;
        // The current local rotations, a block of links at a time (vectorised sines and cosines).
        const BLOCK: usize = 16;
        let mut olds = [Mat3::identity(); BLOCK];
        for i in 0..n {
            if i % BLOCK == 0 {
                let m = BLOCK.min(n - i);
                self.local_rotations_into(i, &angles[i..i + m], &mut olds[..m]);
            }
            let old = olds[i % BLOCK];
            let target = Vec3::from(projections[i]);
            let limits = policy == Policy::Limits;
            self.link_candidates(i, &parent, &old, &target, limits, &mut cands)?;
            let (k, local, t, fits) = self.choose(i, &cands, &old, &angles[i], policy);
            step.within_limits &= fits && self.bend_ok(i, &parent_dir, &target);
            step.corrections.push(cands.items[k].correction());
            step.local.push(local);
            step.angles.push(t);
            parent = self.child_frame(i, &parent, &local);
            parent_dir = target;
        }
        Ok(())
    }

    fn child_frame(&self, i: usize, parent: &Mat3, local: &Mat3) -> Mat3 {
        let turned = parent * local;
        match self.links()[i].end_face() {
            Some(e) => turned * e,
            None => turned,
        }
    }

    /// Pick one candidate by policy; returns its index, the new local rotation, its angles, and
    /// whether they fit the limits.
    fn choose(
        &self,
        i: usize,
        cands: &Candidates,
        old: &Mat3,
        previous: &[f64; 3],
        policy: Policy,
    ) -> (usize, Mat3, [f64; 3], bool) {
        // The paper's rule: S = 1 candidates when there are any, else S = 2.
        let preferred = if cands.s1 > 0 {
            0..cands.s1
        } else {
            0..cands.count
        };
        let action = self.links()[i].action();
        let trace = |k: &usize| cands.items[*k].trace();
        match policy {
            Policy::Smallest => {
                let k = preferred
                    .max_by(|x, y| trace(x).total_cmp(&trace(y)))
                    .expect("at least one candidate");
                let local = cands.items[k].local(action, old);
                let t = self
                    .angles_for(i, &local, previous, false)
                    .unwrap_or(*previous);
                (k, local, t, true)
            }
            Policy::Nearest => {
                // Smallest rotation first: it is usually the nearest, and then the others can
                // often be ruled out without decomposing them. A joint rotation by `phi`
                // needs angle changes of L1 norm >= phi (each elementary rotation turns by
                // at most its own change), so of L2 norm >= phi / sqrt 3: a candidate with
                // cos phi < 1 - 1.5 d^2 <= cos(sqrt 3 d) is farther than distance d. Ties
                // keep the candidate order, as a plain minimum over all would.
                let mut order = [0usize; 4];
                let m = preferred.len();
                for (slot, k) in order.iter_mut().zip(preferred.clone()) {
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
                    let local = cands.items[k].local(action, old);
                    let t = self
                        .angles_for(i, &local, previous, false)
                        .unwrap_or(*previous);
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
                (k, local, t, true)
            }
            Policy::Limits => {
                if self.links()[i].angle_limits().is_none() {
                    return self.choose(i, cands, old, previous, Policy::Smallest);
                }
                // Every candidate that fits, S = 1 first, then the smallest rotation.
                let fitting = (0..cands.count).filter_map(|k| {
                    let local = cands.items[k].local(action, old);
                    self.angles_for(i, &local, previous, true)
                        .map(|t| (k, local, t))
                });
                let best = fitting.min_by(|x, y| {
                    let key = |k: &usize| (cands.items[*k].sequence.index(), -trace(k));
                    let (kx, ky) = (key(&x.0), key(&y.0));
                    kx.0.cmp(&ky.0).then(kx.1.total_cmp(&ky.1))
                });
                match best {
                    Some((k, local, t)) => (k, local, t, true),
                    None => {
                        let (k, local, t, _) =
                            self.choose(i, cands, old, previous, Policy::Smallest);
                        (k, local, t, false)
                    }
                }
            }
        }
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
        let mut out = Vec::new();
        // The same local rotations as `correct` computes, so that its result is one branch
        // exactly, bit for bit.
        let mut olds = vec![Mat3::identity(); self.len()];
        self.local_rotations_into(0, angles, &mut olds);
        let mut partial = Step {
            corrections: Vec::new(),
            local: Vec::new(),
            angles: Vec::new(),
            within_limits: true,
        };
        self.branch(
            0,
            &Mat3::identity(),
            &Vec3::z(),
            angles,
            &olds,
            projections,
            &mut partial,
            &mut out,
            max_branches,
        )?;
        Ok(out)
    }

    #[allow(clippy::too_many_arguments)]
    fn branch(
        &self,
        i: usize,
        parent: &Mat3,
        parent_dir: &Vec3,
        angles: &[[f64; 3]],
        olds: &[Mat3],
        projections: &[[f64; 3]],
        partial: &mut Step,
        out: &mut Vec<Step>,
        max_branches: usize,
    ) -> Result<()> {
        if i == self.len() {
            if out.len() == max_branches {
                return Err(Error::TooManyBranches {
                    limit: max_branches,
                });
            }
            out.push(partial.clone());
            return Ok(());
        }
        let old = olds[i];
        let target = Vec3::from(projections[i]);
        let mut cands = Candidates::EMPTY;
        self.link_candidates(i, parent, &old, &target, true, &mut cands)?;
        let bend = self.bend_ok(i, parent_dir, &target);
        for c in cands.iter() {
            let local = c.local(self.links()[i].action(), &old);
            let t = self.angles_for(i, &local, &angles[i], true);
            let fits = t.is_some();
            let t = t.unwrap_or_else(|| {
                self.angles_for(i, &local, &angles[i], false)
                    .unwrap_or(angles[i])
            });
            let saved = partial.within_limits;
            partial.within_limits &= fits && bend;
            partial.corrections.push(c.correction());
            partial.local.push(local);
            partial.angles.push(t);
            let frame = self.child_frame(i, parent, &local);
            let result = self.branch(
                i + 1,
                &frame,
                &target,
                angles,
                olds,
                projections,
                partial,
                out,
                max_branches,
            );
            partial.corrections.pop();
            partial.local.pop();
            partial.angles.pop();
            partial.within_limits = saved;
            result?;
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
            v.abs() <= crate::rotation::MAX_UNWRAPPED_ANGLE && v >= lo - 1e-12 && v <= hi + 1e-12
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
    use crate::rotation::{rot_x, rot_y};

    #[test]
    fn candidate_matrix_and_trace_are_the_products() {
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
            }
        }
    }
}

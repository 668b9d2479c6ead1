//! Forward kinematics of the chain (paper eqs. 1-3 and 27).
//!
//! `M_i^{i-1} = [[R_i^{i-1} E_i, R_i^{i-1} T_i^pr], [0, 1]]` and `M_i^0 = M_1^0 ... M_i^{i-1}`.
//! The kinematic end of link i is the translation `p_i` of `M_i^0` (`p_0 = 0`), its global
//! projection is `T_i^0 = p_i - p_{i-1}`, the end effector is `p_n`.

use crate::error::Result;
use crate::math::sin_cos_beyond_limit;
use crate::model::rotation::Mat3;
use crate::model::{Action, Link, Robot, Vec3};
use crate::simd::mat3::{self, Columns};
use crate::simd::{F4, Isa, Kernel, add4, all_below_limit, all_finite, dispatch, mul4, sin_cos4};

/// The full result of forward kinematics. Reuse one with [`fk_into`] to avoid
/// allocating on a hot path.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Pose {
    /// Local rotations `R_i^{i-1}` (without the end face), one per link.
    pub local: Vec<Mat3>,
    /// Global frame orientations `R_i^0` (the rotation part of `M_i^0`), one per link.
    pub rotations: Vec<Mat3>,
    /// Link ends `p_0 .. p_n`, `n + 1` points, `p_0` the origin.
    pub positions: Vec<Vec3>,
    /// Global projections `T_i^0 = p_i - p_{i-1}`, one per link.
    pub projections: Vec<Vec3>,
}

impl Pose {
    /// A pose sized for `n` links (all zeros).
    pub fn with_links(n: usize) -> Pose {
        Pose {
            local: vec![Mat3::identity(); n],
            rotations: vec![Mat3::identity(); n],
            positions: vec![Vec3::zeros(); n + 1],
            projections: vec![Vec3::zeros(); n],
        }
    }

    /// The global projections `T_i^0` as rows `[x, y, z]`: the form in which
    /// [`Robot::correct`] takes desired projections (so that the projections of a target pose
    /// are a target for the geometric step).
    ///
    /// ```
    /// use trunk_kinematics::{Policy, Robot};
    /// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    /// let pose = robot.fk(&[[0.1, -0.2, 0.3]; 6]).unwrap();
    /// let rows = pose.projection_rows();
    /// assert_eq!(rows[2], [pose.projections[2].x, pose.projections[2].y, pose.projections[2].z]);
    /// let step = robot.correct(&trunk_kinematics::data::table1_angles(), &rows, Policy::Smallest).unwrap();
    /// let reached = robot.fk(&step.angles).unwrap();
    /// assert!((reached.end() - pose.end()).norm() < 1e-12);
    /// ```
    pub fn projection_rows(&self) -> Vec<[f64; 3]> {
        self.projections.iter().map(|p| [p.x, p.y, p.z]).collect()
    }

    /// The end effector `p_n`.
    pub fn end(&self) -> Vec3 {
        *self.positions.last().expect("a pose has at least p_0")
    }

    fn resize(&mut self, n: usize) {
        if self.local.len() != n {
            *self = Pose::with_links(n);
        }
    }
}

/// The walk's state, the orientation `R_i^0` and the position `p_i`, as columns of four lanes
/// (the fourth zero) so that the products vectorise.
#[derive(Clone, Copy)]
struct Frame {
    cols: [F4; 3],
    position: F4,
}

/// The local rotation `R_i^{i-1}` of a joint with `action` and activation sines `s` and
/// cosines `c`, as columns in lanes: `A = Rz(tz) Ry(ty) Rx(tx)` (direct) or its transpose
/// (inverse), each column one or two lane-wise products (the values of `rpy_from`, to
/// rounding).
#[inline(always)]
fn local_columns<S: Isa>(simd: S, action: Action, s: [f64; 3], c: [f64; 3]) -> Columns {
    let ([sx, sy, sz], [cx, cy, cz]) = (s, c);
    match action {
        Action::Direct => {
            let w = [cz, sz, 0.0, 0.0];
            let w_perp = [-sz, cz, 0.0, 0.0];
            // [cz sy, sz sy, cy]
            let v = simd.fma4(w, sy, [0.0, 0.0, cy, 0.0]);
            [
                simd.fma4(w, cy, [0.0, 0.0, -sy, 0.0]),
                simd.fma4(w_perp, cx, mul4(v, sx)),
                simd.fma4(w_perp, -sx, mul4(v, cx)),
            ]
        }
        // The rows of A.
        Action::Inverse => {
            let e = [0.0, sx, cx, 0.0];
            let e_perp = [0.0, -cx, sx, 0.0];
            // [cy, sy sx, sy cx]
            let q = simd.fma4(e, sy, [cy, 0.0, 0.0, 0.0]);
            [
                simd.fma4(e_perp, sz, mul4(q, cz)),
                simd.fma4(e_perp, -cz, mul4(q, sz)),
                simd.fma4(e, cy, [-sy, 0.0, 0.0, 0.0]),
            ]
        }
    }
}

/// The first three lanes as a vector.
#[inline(always)]
fn vec3(v: F4) -> Vec3 {
    Vec3::new(v[0], v[1], v[2])
}

impl Frame {
    const IDENTITY: Frame = Frame {
        cols: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ],
        position: [0.0; 4],
    };

    /// Through joint `r` and along `link`: the frame becomes `R_i^0` and the position `p_i`;
    /// returns the projection `T_i^0`.
    #[inline(always)]
    fn advance<S: Isa>(&mut self, simd: S, link: &Link, r: &Mat3) -> F4 {
        *self = self.times(simd, r);
        self.travel::<S, false>(simd, link)
    }

    /// Through the joint of activation sines `s` and cosines `c` with `action`: the frame
    /// becomes `R_i^0 = R_{i-1}^0 A` (direct) or `R_{i-1}^0 A^T` (inverse), as three
    /// elementary rotations of pairs of its columns instead of a product with the matrix.
    #[inline(always)]
    fn turn<S: Isa>(&mut self, simd: S, action: Action, s: [f64; 3], c: [f64; 3]) {
        let [c0, c1, c2] = self.cols;
        self.cols = match action {
            // R Rz(tz) Ry(ty) Rx(tx): Rz turns columns (0, 1), Ry (2, 0), Rx (1, 2).
            Action::Direct => {
                let (c0, c1) = mat3::turn_columns(simd, c0, c1, c[2], s[2]);
                let (c2, c0) = mat3::turn_columns(simd, c2, c0, c[1], s[1]);
                let (c1, c2) = mat3::turn_columns(simd, c1, c2, c[0], s[0]);
                [c0, c1, c2]
            }
            // R (Rz Ry Rx)^T = R Rx(-tx) Ry(-ty) Rz(-tz).
            Action::Inverse => {
                let (c1, c2) = mat3::turn_columns(simd, c1, c2, c[0], -s[0]);
                let (c2, c0) = mat3::turn_columns(simd, c2, c0, c[1], -s[1]);
                let (c0, c1) = mat3::turn_columns(simd, c0, c1, c[2], -s[2]);
                [c0, c1, c2]
            }
        };
    }

    /// Along `link` (the frame already `R_i^0`): the position becomes `p_i`, then the end face
    /// turns the frame; returns the projection `T_i^0`. `ALONG_Z`: every line of the robot lies
    /// along its local z and no link has an end face ([`Robot::all_along_z`]), so neither is
    /// looked at.
    #[inline(always)]
    fn travel<S: Isa, const ALONG_Z: bool>(&mut self, simd: S, link: &Link) -> F4 {
        let line = link.line();
        let projection = if ALONG_Z || link.along_z() {
            // A line along z (every straight link): the same value as `columns_apply`, which
            // would add the exact zeros `c0 0` and `c1 0`.
            mul4(self.cols[2], line.z)
        } else {
            mat3::columns_apply(simd, &self.cols, line)
        };
        self.position = add4(self.position, projection);
        if !ALONG_Z && let Some(e) = link.end_face() {
            *self = self.times(simd, e);
        }
        projection
    }

    /// `self m`: column `j` is `self` applied to column `j` of `m`.
    #[inline(always)]
    fn times<S: Isa>(&self, simd: S, m: &Mat3) -> Frame {
        Frame {
            cols: mat3::columns_times(simd, &self.cols, m),
            ..*self
        }
    }

    /// The xyz walk, [`BLOCK`] links at a time: first the sines and cosines of the block in
    /// groups of [`GROUP`] links (the rest as a group of its size, so that every length is a
    /// constant), then the chain link by link. (Walking each group right after its sines cost
    /// more time: the next group's kernel then lies too far ahead for the CPU to overlap.)
    #[inline(always)]
    fn groups<S: Isa, const SMALL: bool, const ALONG_Z: bool>(
        &mut self,
        simd: S,
        angles: &[[f64; 3]],
        links: &[Link],
        visit: &mut impl Visit,
    ) {
        let n = links.len().min(angles.len());
        let (mut s, mut c) = (
            [[0.0; 3 * GROUP]; BLOCK / GROUP],
            [[0.0; 3 * GROUP]; BLOCK / GROUP],
        );
        for start in (0..n).step_by(BLOCK) {
            let m = BLOCK.min(n - start);
            let block = &angles[start..start + m];
            let whole = m / GROUP;
            for g in 0..whole {
                (s[g], c[g]) = sin_cos_group::<S, SMALL, GROUP, 3>(simd, &block[GROUP * g..]);
            }
            let rest = &block[GROUP * whole..];
            match rest.len() {
                1 => (s[whole], c[whole]) = sin_cos_group::<S, SMALL, 1, 1>(simd, rest),
                2 => (s[whole], c[whole]) = sin_cos_group::<S, SMALL, 2, 2>(simd, rest),
                3 => (s[whole], c[whole]) = sin_cos_group::<S, SMALL, 3, 3>(simd, rest),
                _ => {}
            }
            let (s, c) = (s.as_flattened(), c.as_flattened());
            visit.sines(
                start,
                s.try_into().expect("a block"),
                c.try_into().expect("a block"),
            );
            for (k, link) in links[start..start + m].iter().enumerate() {
                let (sk, ck) = (
                    [s[3 * k], s[3 * k + 1], s[3 * k + 2]],
                    [c[3 * k], c[3 * k + 1], c[3 * k + 2]],
                );
                self.turn(simd, link.action(), sk, ck);
                let projection = self.travel::<S, ALONG_Z>(simd, link);
                // The local rotation only for visits that read it (else it is dead code).
                let local = local_columns(simd, link.action(), sk, ck);
                visit.visit(start + k, &local, &self.cols, projection, self.position);
            }
        }
    }
}

/// The sines and cosines of the first `M <= GROUP` rows of `angles` (the rest zero) in
/// `L = ceil(3 M / 4)` vectorised lanes: with `SMALL` every angle is known to be in the fast
/// range; else the library's values for those that are not, as `sin_cos_into`.
#[inline(always)]
fn sin_cos_group<S: Isa, const SMALL: bool, const M: usize, const L: usize>(
    simd: S,
    angles: &[[f64; 3]],
) -> ([f64; 3 * GROUP], [f64; 3 * GROUP]) {
    let x = angles[..M].as_flattened();
    let mut padded = [0.0; 3 * GROUP];
    padded[..3 * M].copy_from_slice(x);
    let mut lanes = [[0.0; 4]; L];
    for (l, lane) in lanes.iter_mut().enumerate() {
        *lane = padded[4 * l..4 * l + 4].try_into().expect("four lanes");
    }
    let (ls, lc) = sin_cos4::<S, L>(simd, lanes);
    let (mut s, mut c) = ([0.0; 3 * GROUP], [0.0; 3 * GROUP]);
    s[..4 * L].copy_from_slice(ls.as_flattened());
    c[..4 * L].copy_from_slice(lc.as_flattened());
    if !SMALL {
        sin_cos_beyond_limit(x, &mut s, &mut c);
    }
    (s, c)
}

/// What a walk does with each link: `visit(i, R_i^{i-1}, R_i^0, T_i^0, p_i)`, the rotations
/// as [`Columns`], the vectors in lanes. Any closure of that signature is one.
trait Visit {
    fn visit(&mut self, i: usize, local: &Columns, frame: &Columns, projection: F4, position: F4);

    /// The sines and cosines of the angles of links `first ..` (three per link, x-y-z walks
    /// only), once per block before its links' visits; ignored unless a visit keeps them.
    /// (`s` and `c` hold a whole block: the values of links past the end are zero.)
    #[inline(always)]
    fn sines(&mut self, _first: usize, _s: &[f64; 3 * BLOCK], _c: &[f64; 3 * BLOCK]) {}
}

/// The length of a buffer for the sines (or cosines) that [`Robot::walk_keeping_sines`] keeps
/// for `n` links: whole blocks of [`BLOCK`] links.
pub(crate) fn sines_len(n: usize) -> usize {
    3 * BLOCK * n.div_ceil(BLOCK)
}

/// A visit that also keeps the walk's sines and cosines (three per link) in `s` and `c`, whole
/// blocks at a time (so [`sines_len`] long: a copy of constant length is a few moves).
struct KeepSines<'a, V> {
    visit: V,
    s: &'a mut [f64],
    c: &'a mut [f64],
}

impl<V: Visit> Visit for KeepSines<'_, V> {
    #[inline(always)]
    fn visit(&mut self, i: usize, local: &Columns, frame: &Columns, projection: F4, position: F4) {
        self.visit.visit(i, local, frame, projection, position)
    }

    #[inline(always)]
    fn sines(&mut self, first: usize, s: &[f64; 3 * BLOCK], c: &[f64; 3 * BLOCK]) {
        self.s[3 * first..3 * (first + BLOCK)].copy_from_slice(s);
        self.c[3 * first..3 * (first + BLOCK)].copy_from_slice(c);
    }
}

impl<F: FnMut(usize, &Columns, &Columns, F4, F4)> Visit for F {
    #[inline(always)]
    fn visit(&mut self, i: usize, local: &Columns, frame: &Columns, projection: F4, position: F4) {
        self(i, local, frame, projection, position)
    }
}

/// The visit that writes a [`Pose`]: its vectors as flat arrays (the points from `p_1`), so
/// that a column or a point is one store of four lanes ([`store_columns`]).
struct PoseOut<'a> {
    local: &'a mut [f64],
    rotations: &'a mut [f64],
    projections: &'a mut [f64],
    positions: &'a mut [f64],
}

impl Visit for PoseOut<'_> {
    #[inline(always)]
    fn visit(&mut self, i: usize, local: &Columns, frame: &Columns, projection: F4, position: F4) {
        store_columns(self.local, i, local);
        store_columns(self.rotations, i, frame);
        store_point(self.projections, i, projection);
        store_point(self.positions, i, position);
    }
}

/// [`Robot::walk`] as work for [`dispatch`].
/// With `CHECK`, the walk also says whether every angle was finite.
struct Walk<'a, V, const CHECK: bool = false> {
    robot: &'a Robot,
    angles: &'a [[f64; 3]],
    visit: V,
}

impl<V: Visit, const CHECK: bool> Kernel for Walk<'_, V, CHECK> {
    /// `p_n` in four lanes (returned whole from the clone, so that the compiler keeps the
    /// position, and the column it adds, in whole registers instead of splitting them in a
    /// pair and a scalar, which put a shuffle on the chain of frames), and whether every angle
    /// was finite (only with `CHECK`, else `true`).
    type Output = (F4, bool);
    #[inline(always)]
    fn run<S: Isa>(self, simd: S) -> (F4, bool) {
        self.robot
            .walk_in::<S, CHECK>(simd, self.angles, self.visit)
    }
}

/// A visit of matrices and vectors (what [`Robot::walk`] takes) as a visit of the walk's lanes.
#[inline(always)]
fn in_matrices<V>(mut visit: V) -> impl FnMut(usize, &Columns, &Columns, F4, F4)
where
    V: FnMut(usize, &Mat3, &Mat3, &Vec3, &Vec3),
{
    move |i: usize, r: &Columns, f: &Columns, t: F4, p: F4| {
        visit(i, &mat3(r), &mat3(f), &vec3(t), &vec3(p))
    }
}

/// A matrix from its columns in lanes.
#[inline(always)]
fn mat3(c: &Columns) -> Mat3 {
    Mat3::new(
        c[0][0], c[1][0], c[2][0], c[0][1], c[1][1], c[2][1], c[0][2], c[1][2], c[2][2],
    )
}

/// The columns of `m` in lanes.
#[inline(always)]
fn columns(m: &Mat3) -> Columns {
    let c = |j: usize| [m[(0, j)], m[(1, j)], m[(2, j)], 0.0];
    [c(0), c(1), c(2)]
}

/// Columns `cols` as matrix `i` of the flat column-major `out`: each column one store of
/// four lanes, the fourth overwritten by the next value written (a walk writes its outputs in
/// order), but for the last column of the last matrix.
#[inline(always)]
fn store_columns(out: &mut [f64], i: usize, cols: &Columns) {
    let at = 9 * i;
    if at + 9 < out.len() {
        let w = &mut out[at..at + 10];
        w[0..4].copy_from_slice(&cols[0]);
        w[3..7].copy_from_slice(&cols[1]);
        w[6..10].copy_from_slice(&cols[2]);
    } else {
        let w = &mut out[at..at + 9];
        w[0..4].copy_from_slice(&cols[0]);
        w[3..7].copy_from_slice(&cols[1]);
        w[6..9].copy_from_slice(&cols[2][..3]);
    }
}

/// The first three lanes of `lanes` as point `i` of the flat `out`, as [`store_columns`].
#[inline(always)]
fn store_point(out: &mut [f64], i: usize, lanes: F4) {
    let at = 3 * i;
    if at + 3 < out.len() {
        out[at..at + 4].copy_from_slice(&lanes);
    } else {
        out[at..at + 3].copy_from_slice(&lanes[..3]);
    }
}

/// `v = vec3(lanes)`.
#[inline(always)]
fn store_vec3(v: &mut Vec3, lanes: F4) {
    v.as_mut_slice().copy_from_slice(&lanes[..3]);
}

/// Links per group of the xyz walk: their twelve angles are three lanes of four.
const GROUP: usize = 4;

/// Links per block of the xyz walk (whose sines and cosines are computed before its chain).
pub(crate) const BLOCK: usize = 8;

impl Robot {
    /// Forward kinematics for activation angles `(tx, ty, tz)` per joint (radians).
    ///
    /// ```
    /// use trunk_kinematics::Robot;
    /// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    /// let pose = robot.fk(&trunk_kinematics::data::table1_angles()).unwrap();
    /// assert_eq!(pose.positions.len(), 7);
    /// // Tightened: the links zig-zag at +-77 degrees, so the end rises 6 cos(77 deg) on z.
    /// let rise = 6.0 * 77f64.to_radians().cos();
    /// assert!((pose.end() - trunk_kinematics::Vec3::new(0.0, 0.0, rise)).norm() < 1e-12);
    /// ```
    pub fn fk(&self, angles: &[[f64; 3]]) -> Result<Pose> {
        let mut pose = Pose::with_links(self.len());
        self.fk_into(angles, &mut pose)?;
        Ok(pose)
    }

    /// The body of [`fk::fk_into`](crate::fk::fk_into).
    pub(crate) fn fk_into(&self, angles: &[[f64; 3]], pose: &mut Pose) -> Result<()> {
        if angles.len() == self.len() && pose.local.len() == self.len() {
            // A pose of the right size: the finiteness check in the walk, before any write.
            if self.fk_walk::<true>(angles, pose) {
                return Ok(());
            }
        }
        self.check_rows("angles", angles)?;
        pose.resize(self.len());
        self.fk_unchecked(angles, pose);
        Ok(())
    }

    /// The chain product itself: calls `visit(i, R_i^{i-1}, R_i^0, T_i^0, p_i)` for each link.
    /// `angles` must have one finite row per link. Every FK entry point goes through here; it
    /// runs in the clone [`dispatch`] picks for the CPU (AVX2 + FMA where available).
    #[inline]
    pub(crate) fn walk<V>(&self, angles: &[[f64; 3]], visit: V) -> Vec3
    where
        V: FnMut(usize, &Mat3, &Mat3, &Vec3, &Vec3),
    {
        self.walk_visiting(angles, in_matrices(visit))
    }

    /// [`Robot::walk`] with a visit of the walk's own lanes.
    #[inline]
    fn walk_visiting(&self, angles: &[[f64; 3]], visit: impl Visit) -> Vec3 {
        vec3(
            dispatch(Walk::<_> {
                robot: self,
                angles,
                visit,
            })
            .0,
        )
    }

    /// [`Robot::walk`] that also writes the sines and cosines of `angles` into `s` and `c`
    /// (three per link, [`sines_len`] long), if the robot's order is x-y-z (else it leaves them
    /// alone): the values `simd::sin_cos_into` gives, bit
    /// for bit.
    #[inline]
    pub(crate) fn walk_keeping_sines<V>(
        &self,
        angles: &[[f64; 3]],
        s: &mut [f64],
        c: &mut [f64],
        visit: V,
    ) -> Vec3
    where
        V: FnMut(usize, &Mat3, &Mat3, &Vec3, &Vec3),
    {
        let visit = in_matrices(visit);
        self.walk_visiting(angles, KeepSines { visit, s, c })
    }

    /// [`Robot::walk`] in one clone: for the xyz order the sines and cosines of up to [`BLOCK`]
    /// links ([`GROUP`] links at a time in three vectorised lanes), then the chain
    /// `M_i^0 = M_{i-1}^0 M_i^{i-1}` link by link. One pass over the angles first checks that
    /// all are in the fast sine's range; with `CHECK`, if one is not finite, the walk returns
    /// `false` without a visit.
    #[inline(always)]
    fn walk_in<S: Isa, const CHECK: bool>(
        &self,
        simd: S,
        angles: &[[f64; 3]],
        mut visit: impl Visit,
    ) -> (F4, bool) {
        let n = self.len().min(angles.len());
        let (angles, links) = (&angles[..n], &self.links()[..n]);
        // (No closures with arithmetic here: they need not be inlined into the clone.)
        let mut frame = Frame::IDENTITY;
        // One pass for the common case: every angle in the fast sine's range (so finite too).
        let small = all_below_limit(simd, angles.as_flattened());
        if CHECK && !small && !all_finite(simd, angles.as_flattened()) {
            return (frame.position, false);
        }
        if self.order().is_xyz() {
            // (The rare library path its own code, so that the common one has no call to
            // spill registers around.)
            match (small, self.all_along_z()) {
                (true, true) => frame.groups::<S, true, true>(simd, angles, links, &mut visit),
                (true, false) => frame.groups::<S, true, false>(simd, angles, links, &mut visit),
                (false, _) => frame.groups::<S, false, false>(simd, angles, links, &mut visit),
            }
        } else {
            for (i, t) in angles.iter().enumerate() {
                let r = self.local_rotation(i, t);
                let projection = frame.advance(simd, &links[i], &r);
                visit.visit(i, &columns(&r), &frame.cols, projection, frame.position);
            }
        }
        (frame.position, true)
    }

    pub(crate) fn fk_unchecked(&self, angles: &[[f64; 3]], pose: &mut Pose) {
        self.fk_walk::<false>(angles, pose);
    }

    /// The walk into `pose`; with `CHECK`, `false` (and `pose` untouched) for a non-finite angle.
    #[inline]
    fn fk_walk<const CHECK: bool>(&self, angles: &[[f64; 3]], pose: &mut Pose) -> bool {
        // Flat views of the walk's length (the last column and point are stored as three
        // lanes, by their position at the end of these views).
        let n = self.len().min(angles.len());
        let (_, finite) = dispatch(Walk::<_, CHECK> {
            robot: self,
            angles,
            visit: PoseOut {
                local: bytemuck::cast_slice_mut(&mut pose.local[..n]),
                rotations: bytemuck::cast_slice_mut(&mut pose.rotations[..n]),
                projections: bytemuck::cast_slice_mut(&mut pose.projections[..n]),
                positions: bytemuck::cast_slice_mut(&mut pose.positions[1..n + 1]),
            },
        });
        if finite {
            pose.positions[0] = Vec3::zeros();
        }
        finite
    }

    /// The end effector `p_n` only, without allocating.
    pub fn end_effector(&self, angles: &[[f64; 3]]) -> Result<Vec3> {
        if angles.len() == self.len() {
            // The finiteness check folded into the walk (it has no side effects to undo).
            let (end, finite) = dispatch(Walk::<_, true> {
                robot: self,
                angles,
                visit: |_: usize, _: &Columns, _: &Columns, _: F4, _: F4| {},
            });
            if finite {
                return Ok(vec3(end));
            }
        }
        // The error, named by the usual check.
        self.check_rows("angles", angles)?;
        Ok(self.walk(angles, |_, _, _, _, _| {}))
    }

    /// Link ends of consecutive configurations, `angles` `B * n` finite rows into `out`'s `B *
    /// (n + 1)` points (the caller has checked both), in one clone: the walks of a batch
    /// without a dispatch per configuration.
    pub(crate) fn positions_batch_unchecked(&self, angles: &[[f64; 3]], out: &mut [Vec3]) {
        struct Batch<'a> {
            robot: &'a Robot,
            angles: &'a [[f64; 3]],
            out: &'a mut [Vec3],
        }
        impl Kernel for Batch<'_> {
            type Output = ();
            #[inline(always)]
            fn run<S: Isa>(self, simd: S) {
                let n = self.robot.len();
                for (config, points) in self
                    .angles
                    .chunks_exact(n)
                    .zip(self.out.chunks_exact_mut(n + 1))
                {
                    points[0] = Vec3::zeros();
                    let ends = &mut points[1..];
                    self.robot.walk_in::<S, false>(
                        simd,
                        config,
                        |i: usize, _: &Columns, _: &Columns, _: F4, p: F4| {
                            store_vec3(&mut ends[i], p)
                        },
                    );
                }
            }
        }
        dispatch(Batch {
            robot: self,
            angles,
            out,
        });
    }

    /// The body of [`fk::positions_into`](crate::fk::positions_into).
    pub(crate) fn positions_into(&self, angles: &[[f64; 3]], out: &mut [Vec3]) -> Result<()> {
        if angles.len() == self.len() && out.len() == self.len() + 1 {
            // The finiteness check in the walk, before any write.
            let (_, finite) = dispatch(Walk::<_, true> {
                robot: self,
                angles,
                visit: |i: usize, _: &Columns, _: &Columns, _: F4, p: F4| {
                    store_vec3(&mut out[i + 1], p)
                },
            });
            if finite {
                out[0] = Vec3::zeros();
                return Ok(());
            }
        }
        self.check_rows("angles", angles)?;
        if out.len() != self.len() + 1 {
            return Err(crate::Error::WrongLength {
                name: "out",
                expected: self.len() + 1,
                got: out.len(),
            });
        }
        out[0] = Vec3::zeros();
        self.walk(angles, |i, _, _, _, p| out[i + 1] = *p);
        Ok(())
    }
}

/// Forward kinematics into a reusable [`Pose`] (resized if it has another link count).
pub fn fk_into(robot: &Robot, angles: &[[f64; 3]], pose: &mut Pose) -> Result<()> {
    robot.fk_into(angles, pose)
}

/// Link ends `p_0 .. p_n` written into `out` (`n + 1` points), without allocating.
pub fn positions_into(robot: &Robot, angles: &[[f64; 3]], out: &mut [Vec3]) -> Result<()> {
    robot.positions_into(angles, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::tests::uniform;
    use crate::model::rotation::{ActivationOrder, rpy};
    use crate::simd::Baseline;

    /// Links along z without end faces take the walk that skips the per-link checks; the same
    /// links with identity end faces take the general one: the same poses (the identity
    /// products are exact), for every block boundary and both actions.
    #[test]
    fn the_walk_along_z_is_the_general_walk() {
        let mut state = 5;
        for n in 1..=40 {
            let lengths: Vec<f64> = (0..n).map(|_| uniform(&mut state, 0.2, 2.0)).collect();
            let actions: Vec<Action> = (0..n)
                .map(|_| match uniform(&mut state, -1.0, 1.0) < 0.0 {
                    true => Action::Inverse,
                    false => Action::Direct,
                })
                .collect();
            let link = |k: usize| Link::straight(lengths[k]).with_action(actions[k]);
            let plain = Robot::new((0..n).map(link).collect()).unwrap();
            let faced = (0..n).map(|k| link(k).with_end_face(Mat3::identity()));
            let faced = Robot::new(faced.collect()).unwrap();
            assert!(plain.all_along_z() && !faced.all_along_z());
            let angles: Vec<[f64; 3]> = (0..n)
                .map(|_| std::array::from_fn(|_| uniform(&mut state, -3.0, 3.0)))
                .collect();
            assert_eq!(
                plain.fk(&angles).unwrap(),
                faced.fk(&angles).unwrap(),
                "n = {n}"
            );
            assert_eq!(
                plain.end_effector(&angles).unwrap(),
                faced.end_effector(&angles).unwrap()
            );
        }
    }

    /// `fk_into` writes every value of the pose (the four-lane stores leave no lane unwritten
    /// and write nothing past the last value): into a pose full of NaN, for every block
    /// boundary, both actions and curved links, it gives exactly the pose of a fresh `fk`.
    #[test]
    fn fk_into_writes_every_value_of_the_pose() {
        let mut state = 11;
        for n in 1..=18 {
            for curved in [false, true] {
                let links: Vec<Link> = (0..n)
                    .map(|i| {
                        let link = if curved {
                            Link::curved(Vec3::new(0.1, -0.2, 1.0 + 0.1 * i as f64))
                        } else {
                            Link::straight(1.0 + 0.1 * i as f64)
                        };
                        let action = if i % 2 == 0 {
                            Action::Inverse
                        } else {
                            Action::Direct
                        };
                        link.with_action(action)
                    })
                    .collect();
                let robot = Robot::new(links).unwrap();
                let angles: Vec<[f64; 3]> = (0..n)
                    .map(|_| std::array::from_fn(|_| uniform(&mut state, -3.0, 3.0)))
                    .collect();
                let nan = Mat3::from_element(f64::NAN);
                let mut pose = Pose {
                    local: vec![nan; n],
                    rotations: vec![nan; n],
                    positions: vec![Vec3::from_element(f64::NAN); n + 1],
                    projections: vec![Vec3::from_element(f64::NAN); n],
                };
                robot.fk_into(&angles, &mut pose).unwrap();
                assert_eq!(
                    pose,
                    robot.fk(&angles).unwrap(),
                    "{n} links, curved {curved}"
                );
            }
        }
    }

    /// Every link kind, action and order, and block boundaries (1..40 links): the baseline
    /// clone and the one `dispatch` picks agree to rounding, and both match a plain product.
    #[test]
    fn both_clones_agree_with_a_plain_product() {
        let mut state = 17;
        for n in (1..=40).chain([100]) {
            for order in ["xyz", "zyx", "yxz"] {
                let links: Vec<Link> = (0..n)
                    .map(|i| {
                        let mut u = || uniform(&mut state, -1.0, 1.0);
                        let link = match i % 3 {
                            0 => Link::straight(0.5 + u().abs()),
                            1 => Link::curved(Vec3::new(u(), u(), 1.0 + u().abs())),
                            _ => Link::curved(Vec3::new(u(), u(), 1.0)).with_end_face(rpy(
                                u(),
                                u(),
                                u(),
                            )),
                        };
                        let action = if u() < 0.0 {
                            Action::Inverse
                        } else {
                            Action::Direct
                        };
                        link.with_action(action)
                    })
                    .collect();
                let robot =
                    Robot::with_order(links, order.parse::<ActivationOrder>().unwrap()).unwrap();
                let angles: Vec<[f64; 3]> = (0..n)
                    .map(|_| std::array::from_fn(|_| uniform(&mut state, -4.0, 4.0)))
                    .collect();
                let mut plain = Pose::with_links(n);
                plain.positions[0] = Vec3::zeros();
                Walk::<_, false> {
                    robot: &robot,
                    angles: &angles,
                    visit: |i: usize, r: &Columns, f: &Columns, t: F4, p: F4| {
                        plain.local[i] = mat3(r);
                        plain.rotations[i] = mat3(f);
                        plain.projections[i] = vec3(t);
                        plain.positions[i + 1] = vec3(p);
                    },
                }
                .run(Baseline);
                let fast = robot.fk(&angles).unwrap();
                // The plain product of the paper's matrices, nalgebra's own arithmetic.
                let mut frame = Mat3::identity();
                let mut p = Vec3::zeros();
                for (i, t) in angles.iter().enumerate() {
                    let r = robot.local_rotation(i, t);
                    let link = &robot.links()[i];
                    p += frame * r * link.line();
                    frame = frame * r * link.end_face().copied().unwrap_or_else(Mat3::identity);
                    for pose in [&plain, &fast] {
                        assert!((pose.positions[i + 1] - p).norm() < 1e-12 * (i + 1) as f64);
                        assert!((pose.rotations[i] - frame).norm() < 1e-12 * (i + 1) as f64);
                        assert!((pose.local[i] - r).norm() < 1e-14);
                    }
                }
                assert!(
                    (plain.end() - fast.end()).norm() <= 1e-13 * n as f64,
                    "{n} {order}"
                );
            }
        }
    }

    /// `end_effector`, `fk_into` and `positions_into` check finiteness inside the walk: every non-finite value anywhere in the
    /// angles (past block boundaries, in the last link of an inverse action, whose position
    /// does not depend on its `tz`) is still an error naming its place, in both clones'
    /// paths and for another activation order.
    #[test]
    fn end_effector_names_non_finite_angles() {
        for order in ["xyz", "zyx"] {
            for n in [1, 2, 6, 8, 9, 16, 17, 40] {
                for action in [Action::Direct, Action::Inverse] {
                    let links = vec![Link::straight(1.0).with_action(action); n];
                    let robot = Robot::with_order(links, order.parse::<ActivationOrder>().unwrap())
                        .unwrap();
                    let good = vec![[0.1, -0.2, 0.3]; n];
                    let end = robot.end_effector(&good).unwrap();
                    assert_eq!(end, robot.fk(&good).unwrap().end());
                    let mut out = vec![Vec3::zeros(); n + 1];
                    robot.positions_into(&good, &mut out).unwrap();
                    assert_eq!(out, robot.fk(&good).unwrap().positions);
                    for row in [0, n / 2, n - 1] {
                        for col in 0..3 {
                            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                                let mut angles = good.clone();
                                angles[row][col] = bad;
                                let want = format!("row {row}, column {col}");
                                let err = robot.end_effector(&angles).unwrap_err();
                                assert!(err.to_string().contains(&want), "{err} ({want})");
                                // fk_into and positions_into: the error, and nothing written.
                                let mut pose = robot.fk(&good).unwrap();
                                let before = pose.clone();
                                let err = robot.fk_into(&angles, &mut pose).unwrap_err();
                                assert!(err.to_string().contains(&want), "{err} ({want})");
                                assert_eq!(pose, before);
                                let mut out = before.positions.clone();
                                let err = robot.positions_into(&angles, &mut out).unwrap_err();
                                assert!(err.to_string().contains(&want), "{err} ({want})");
                                assert_eq!(out, before.positions);
                            }
                        }
                    }
                    // Huge but finite angles are no error.
                    let mut angles = good.clone();
                    angles[n - 1] = [1e300, -1e300, 1e300];
                    assert!(
                        robot
                            .end_effector(&angles)
                            .unwrap()
                            .iter()
                            .all(|v| v.is_finite())
                    );
                }
            }
            let robot = Robot::straight(&[1.0, 2.0], Action::Direct).unwrap();
            assert!(robot.end_effector(&[[0.0; 3]]).is_err());
            assert!(robot.end_effector(&[[0.0; 3]; 3]).is_err());
        }
    }

    /// The walk's pieces of `sin_cos_into`: `all_below_limit` for every length and special
    /// value, `sin_cos4` (with `sin_cos_beyond_limit`) bit for bit `sin_cos_into`, in both
    /// clones.
    #[test]
    fn walk_sin_cos_is_sin_cos_into() {
        use crate::math::sin_cos_beyond_limit;
        use crate::simd::{all_below_limit, sin_cos_into, sin_cos4};
        struct Check(Vec<f64>);
        impl Kernel for Check {
            type Output = ();
            fn run<S: Isa>(self, simd: S) {
                let x = self.0;
                let below = x.iter().all(|v| v.abs() < 1.0e6);
                assert_eq!(all_below_limit(simd, &x), below, "{x:?}");
                let mut lanes = [[0.0; 4]; 3];
                lanes.as_flattened_mut()[..x.len().min(12)].copy_from_slice(&x[..x.len().min(12)]);
                let (mut s, mut c) = sin_cos4::<S, 3>(simd, lanes);
                let (s, c) = (s.as_flattened_mut(), c.as_flattened_mut());
                sin_cos_beyond_limit(lanes.as_flattened(), s, c);
                let (mut s2, mut c2) = ([0.0; 12], [0.0; 12]);
                sin_cos_into(simd, lanes.as_flattened(), &mut s2, &mut c2);
                for k in 0..12 {
                    assert_eq!(
                        s[k].to_bits(),
                        s2[k].to_bits(),
                        "{}",
                        lanes.as_flattened()[k]
                    );
                    assert_eq!(
                        c[k].to_bits(),
                        c2[k].to_bits(),
                        "{}",
                        lanes.as_flattened()[k]
                    );
                }
            }
        }
        let mut state = 5;
        let specials = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1.0e6,
            -1.0e6,
            999_999.9,
            1e300,
            -0.0,
        ];
        for len in 0..=13 {
            let base: Vec<f64> = (0..len).map(|_| uniform(&mut state, -7.0, 7.0)).collect();
            Check(base.clone()).run(Baseline);
            crate::simd::dispatch(Check(base.clone()));
            for at in 0..len {
                for &v in &specials {
                    let mut x = base.clone();
                    x[at] = v;
                    Check(x.clone()).run(Baseline);
                    crate::simd::dispatch(Check(x));
                }
            }
        }
    }
}

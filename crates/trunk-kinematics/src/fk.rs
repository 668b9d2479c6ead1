//! Forward kinematics of the chain (paper eqs. 1-3 and 27).
//!
//! `M_i^{i-1} = [[R_i^{i-1} E_i, R_i^{i-1} T_i^pr], [0, 1]]` and `M_i^0 = M_1^0 ... M_i^{i-1}`.
//! The kinematic end of link i is the translation `p_i` of `M_i^0` (`p_0 = 0`), its global
//! projection is `T_i^0 = p_i - p_{i-1}`, the end effector is `p_n`.

use crate::error::Result;
use crate::fastmath::sin_cos_n;
use crate::robot::{Action, Robot, Vec3};
use crate::rotation::{Mat3, rpy_from};

/// The full result of forward kinematics. Reuse one with [`Robot::fk_into`] to avoid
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

impl Robot {
    /// Forward kinematics for activation angles `(tx, ty, tz)` per joint (radians).
    ///
    /// ```
    /// use trunk_kinematics::Robot;
    /// let robot = Robot::paper_six_link(1.0).unwrap();
    /// let pose = robot.fk(&Robot::table1_angles()).unwrap();
    /// assert_eq!(pose.positions.len(), 7);
    /// // Tightened: the links zig-zag at +-77 degrees, so the end rises 6 cos(77 deg) on z.
    /// let rise = 6.0 * 77f64.to_radians().cos();
    /// assert!((pose.end() - nalgebra::Vector3::new(0.0, 0.0, rise)).norm() < 1e-12);
    /// ```
    pub fn fk(&self, angles: &[[f64; 3]]) -> Result<Pose> {
        let mut pose = Pose::with_links(self.len());
        self.fk_into(angles, &mut pose)?;
        Ok(pose)
    }

    /// Forward kinematics into a reusable [`Pose`] (resized if it has another link count).
    pub fn fk_into(&self, angles: &[[f64; 3]], pose: &mut Pose) -> Result<()> {
        self.check_rows("angles", angles)?;
        pose.resize(self.len());
        self.fk_unchecked(angles, pose);
        Ok(())
    }

    /// The chain product itself: calls `visit(i, R_i^{i-1}, R_i^0, T_i^0, p_i)` for each link.
    /// `angles` must have one finite row per link. Every FK entry point goes through here.
    #[inline]
    pub(crate) fn walk(
        &self,
        angles: &[[f64; 3]],
        mut visit: impl FnMut(usize, &Mat3, &Mat3, &Vec3, &Vec3),
    ) -> Vec3 {
        let mut frame = Mat3::identity();
        let mut p = Vec3::zeros();
        let mut step = |i: usize, r: Mat3| {
            let link = &self.links()[i];
            let turned = frame * r;
            let projection = turned * link.line();
            p += projection;
            frame = match link.end_face() {
                Some(e) => turned * e,
                None => turned,
            };
            visit(i, &r, &frame, &projection, &p);
        };
        let n = self.len().min(angles.len());
        if self.order().is_xyz() {
            // The sines and cosines of CHUNK links at a time, in one vectorised batch.
            const CHUNK: usize = 2;
            for start in (0..n).step_by(CHUNK) {
                let m = CHUNK.min(n - start);
                let mut x = [0.0; 3 * CHUNK];
                for (k, t) in angles[start..start + m].iter().enumerate() {
                    x[3 * k..3 * k + 3].copy_from_slice(t);
                }
                let (s, c) = sin_cos_n(x);
                for k in 0..m {
                    let i = start + k;
                    let a = rpy_from(
                        [s[3 * k], s[3 * k + 1], s[3 * k + 2]],
                        [c[3 * k], c[3 * k + 1], c[3 * k + 2]],
                    );
                    let r = match self.links()[i].action() {
                        Action::Direct => a,
                        Action::Inverse => a.transpose(),
                    };
                    step(i, r);
                }
            }
        } else {
            for (i, t) in angles[..n].iter().enumerate() {
                step(i, self.local_rotation(i, t));
            }
        }
        p
    }

    pub(crate) fn fk_unchecked(&self, angles: &[[f64; 3]], pose: &mut Pose) {
        pose.positions[0] = Vec3::zeros();
        self.walk(angles, |i, r, frame, projection, p| {
            pose.local[i] = *r;
            pose.rotations[i] = *frame;
            pose.projections[i] = *projection;
            pose.positions[i + 1] = *p;
        });
    }

    /// The end effector `p_n` only, without allocating.
    pub fn end_effector(&self, angles: &[[f64; 3]]) -> Result<Vec3> {
        self.check_rows("angles", angles)?;
        Ok(self.walk(angles, |_, _, _, _, _| {}))
    }

    /// Link ends `p_0 .. p_n` written into `out` (`n + 1` points), without allocating.
    pub fn positions_into(&self, angles: &[[f64; 3]], out: &mut [Vec3]) -> Result<()> {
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

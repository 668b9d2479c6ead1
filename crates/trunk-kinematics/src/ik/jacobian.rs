//! The analytic Jacobian of the end effector with respect to all `3n` activation angles.
//!
//! Link i turns about `p_{i-1}` with `R_i^{i-1} = A(t_i)` (direct) or `A(t_i)^T` (inverse),
//! `A = R_c(t_c) R_b(t_b) R_a(t_a)` for the activation order a-b-c. Differentiating one
//! elementary rotation of the product turns everything after it about a global axis `w`:
//!
//! * direct: `w_c = F e_c`, `w_b = F R_c e_b`, `w_a = F R_c R_b e_a`;
//! * inverse (`A^T = R_a(-t_a) R_b(-t_b) R_c(-t_c)`): `w_a = -F e_a`,
//!   `w_b = -F R_a(-t_a) e_b`, `w_c = -F R_a(-t_a) R_b(-t_b) e_c`,
//!
//! with `F = R_{i-1}^0` the parent's global frame (end faces included). Then
//! `d p_n / d t = w x (p_n - p_{i-1})` and, for the unit direction `u_n` of the last link,
//! `d u_n / d t = w x u_n`. Column `3 i + k` belongs to angle `k` (0 = x, 1 = y, 2 = z) of
//! joint `i` (0-based), whatever the activation order.

use nalgebra::Matrix3xX;

use crate::error::Result;
use crate::model::rotation::{Mat3, rot};
use crate::model::{Action, Robot, Vec3};

impl Robot {
    /// Global rotation axes `w` of every activation angle (`axes[3 i + k]`) and the pivots
    /// `p_{i-1}` (`pivots[i]`); returns `(p_n, T_n^0)`. `angles` must be checked.
    pub(crate) fn joint_axes(
        &self,
        angles: &[[f64; 3]],
        axes: &mut [Vec3],
        pivots: &mut [Vec3],
    ) -> (Vec3, Vec3) {
        let [a, b, c] = self.order().axes();
        let mut frame = Mat3::identity();
        let mut p = Vec3::zeros();
        let mut last = Vec3::zeros();
        for (i, (link, t)) in self.links().iter().zip(angles).enumerate() {
            pivots[i] = p;
            let (ia, ib, ic) = (a.index(), b.index(), c.index());
            match link.action() {
                Action::Direct => {
                    let rc = frame * rot(c, t[ic]);
                    let rcb = rc * rot(b, t[ib]);
                    axes[3 * i + ic] = frame.column(ic).into_owned();
                    axes[3 * i + ib] = rc.column(ib).into_owned();
                    axes[3 * i + ia] = rcb.column(ia).into_owned();
                }
                Action::Inverse => {
                    let ra = frame * rot(a, -t[ia]);
                    let rab = ra * rot(b, -t[ib]);
                    axes[3 * i + ia] = -frame.column(ia).into_owned();
                    axes[3 * i + ib] = -ra.column(ib).into_owned();
                    axes[3 * i + ic] = -rab.column(ic).into_owned();
                }
            }
            let turned = frame * self.local_rotation(i, t);
            last = turned * link.line();
            p += last;
            frame = link.child_frame(&turned);
        }
        debug_assert!(axes.iter().all(|w| (w.norm() - 1.0).abs() < 1e-9));
        (p, last)
    }

    /// The positional Jacobian `d p_n / d t` (3 x 3n) at `angles`; column `3 i + k` is angle
    /// `k` (x, y, z) of joint `i` (0-based).
    ///
    /// ```
    /// use trunk_kinematics::Robot;
    /// let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    /// let j = robot.jacobian(&[[0.0; 3]; 6]).unwrap();
    /// assert_eq!(j.shape(), (3, 18));
    /// // Straight chain: tx of joint 1 swings the 6-long chain about x: dp/dt = (0, -6, 0).
    /// assert!((j[(1, 0)] + 6.0).abs() < 1e-12);
    /// ```
    pub fn jacobian(&self, angles: &[[f64; 3]]) -> Result<Matrix3xX<f64>> {
        let mut out = Matrix3xX::zeros(3 * self.len());
        self.jacobian_into(angles, &mut out)?;
        Ok(out)
    }

    /// The body of [`jacobian::jacobian_into`](crate::ik::jacobian::jacobian_into).
    pub(crate) fn jacobian_into(
        &self,
        angles: &[[f64; 3]],
        out: &mut Matrix3xX<f64>,
    ) -> Result<()> {
        self.check_rows("angles", angles)?;
        let n = self.len();
        let mut axes = vec![Vec3::zeros(); 3 * n];
        let mut pivots = vec![Vec3::zeros(); n];
        let (end, _) = self.joint_axes(angles, &mut axes, &mut pivots);
        if out.ncols() != 3 * n {
            *out = Matrix3xX::zeros(3 * n);
        }
        for (j, w) in axes.iter().enumerate() {
            out.set_column(j, &w.cross(&(end - pivots[j / 3])));
        }
        Ok(())
    }

    /// The body of [`jacobian::direction_jacobian`](crate::ik::jacobian::direction_jacobian).
    pub(crate) fn direction_jacobian(&self, angles: &[[f64; 3]]) -> Result<Matrix3xX<f64>> {
        self.check_rows("angles", angles)?;
        let n = self.len();
        let mut axes = vec![Vec3::zeros(); 3 * n];
        let mut pivots = vec![Vec3::zeros(); n];
        let (_, last) = self.joint_axes(angles, &mut axes, &mut pivots);
        let u = last / last.norm();
        let mut out = Matrix3xX::zeros(3 * n);
        for (j, w) in axes.iter().enumerate() {
            out.set_column(j, &w.cross(&u));
        }
        Ok(out)
    }
}

/// [`Robot::jacobian`] into a reusable matrix (resized if needed).
pub fn jacobian_into(robot: &Robot, angles: &[[f64; 3]], out: &mut Matrix3xX<f64>) -> Result<()> {
    robot.jacobian_into(angles, out)
}

/// The Jacobian `d u_n / d t` (3 x 3n) of the unit direction `u_n` of the last link's
/// kinematic line, same column layout as [`Robot::jacobian`].
pub fn direction_jacobian(robot: &Robot, angles: &[[f64; 3]]) -> Result<Matrix3xX<f64>> {
    robot.direction_jacobian(angles)
}

//! The iterative Jacobian methods the paper argues against (section 3), as baselines.
//!
//! Both work on all `3n` activation angles and the residual `e = goal - p_n` (3 rows), plus
//! `r_n (direction - u_n)` (3 more rows) when a goal direction is given, with the Jacobian of
//! [`crate::ik::jacobian`]:
//!
//! * **resolved motion** ([`Method::ResolvedMotion`], `"rm"`): Newton steps `dq = J^+ e`,
//!   `J^+ = J^T (J J^T)^+`, the pseudo-inverse of the small symmetric matrix `J J^T` taken from
//!   its eigen-decomposition (eigenvalues below `1e-12` of the largest are dropped). Every
//!   step is taken; only its largest component is capped at 0.5 radians (by uniform
//!   scaling), without which a step near a singularity leaves the workspace;
//! * **damped least squares** ([`Method::DampedLeastSquares`], `"dls"`):
//!   `dq = J^T (J J^T + lambda^2 I)^-1 e`, Levenberg–Marquardt style: a step that lowers `|e|`
//!   is accepted and halves `lambda`, one that does not is rejected (it still counts as an
//!   iteration) and quadruples it. `lambda` starts at `0.01 * total_length`.
//!
//! After each step the angles are clamped into the links' angle limits. The baselines ignore
//! bend limits and obstacles; [`Robot::solve`] measures the result like any other, so a
//! configuration that enters an obstacle is reported [`Status::Blocked`] and one that breaks a
//! bend limit has `within_limits = false`. They stop when the measured error is within `tol`
//! or after `max_iter` iterations.
//!
//! [`Status::Blocked`]: crate::ik::solve::Status::Blocked

use nalgebra::{Matrix6, Vector6};

use crate::error::Result;
use crate::ik::measure::Measurement;
use crate::ik::method::{IkMethod, Table};
use crate::ik::problem::{Method, Outcome, Problem, Solution};
use crate::model::{Robot, Vec3};

/// Cap (radians) on the largest component of one resolved-motion step.
pub(crate) const MAX_STEP: f64 = 0.5;

/// Preallocated state of one baseline solve.
struct Work {
    axes: Vec<Vec3>,
    pivots: Vec<Vec3>,
    dq: Vec<f64>,
}

impl Robot {
    /// Residual vector (3 or 6 rows, padded with zeros) and the measured error of `(p_n, T_n^0)`.
    fn residual(&self, problem: &Problem<'_>, end: &Vec3, last: &Vec3) -> (Vector6<f64>, f64) {
        let mut e = Vector6::zeros();
        let pos = problem.goal - end;
        e.fixed_rows_mut::<3>(0).copy_from(&pos);
        let mut err = pos.norm();
        if let Some(d) = &problem.direction {
            let r = last.norm();
            let rows = (d - last / r) * r;
            e.fixed_rows_mut::<3>(3).copy_from(&rows);
            err += rows.norm();
        }
        (e, err)
    }

    /// FK end and last projection of `angles`, without allocating.
    fn end_and_last(&self, angles: &[[f64; 3]]) -> (Vec3, Vec3) {
        let mut last = Vec3::zeros();
        let end = self.walk(angles, |_, _, _, projection, _| last = *projection);
        (end, last)
    }

    /// `J J^T` (padded to 6 x 6 with a multiple of the identity) from the axes, pivots and the
    /// current end and last link.
    fn normal_matrix(
        &self,
        w: &Work,
        problem: &Problem<'_>,
        end: &Vec3,
        last: &Vec3,
    ) -> Matrix6<f64> {
        let rows = if problem.direction.is_some() { 6 } else { 3 };
        let mut a = Matrix6::zeros();
        for (j, axis) in w.axes.iter().enumerate() {
            let col = self.column(axis, &w.pivots[j / 3], end, last, problem);
            a += col * col.transpose();
        }
        if rows == 3 {
            let trace = a.fixed_view::<3, 3>(0, 0).trace();
            let pad = if trace > 0.0 { trace / 3.0 } else { 1.0 };
            for k in 3..6 {
                a[(k, k)] = pad;
            }
        }
        a
    }

    /// Column of the (3- or 6-row) Jacobian for one angle.
    #[inline]
    fn column(
        &self,
        axis: &Vec3,
        pivot: &Vec3,
        end: &Vec3,
        last: &Vec3,
        problem: &Problem<'_>,
    ) -> Vector6<f64> {
        let mut col = Vector6::zeros();
        col.fixed_rows_mut::<3>(0)
            .copy_from(&axis.cross(&(end - pivot)));
        if problem.direction.is_some() {
            // d (r_n u_n) / dt = w x T_n^0.
            col.fixed_rows_mut::<3>(3).copy_from(&axis.cross(last));
        }
        col
    }

    /// `dq = J^T y` into `w.dq`.
    fn back_project(
        &self,
        w: &mut Work,
        y: &Vector6<f64>,
        end: &Vec3,
        last: &Vec3,
        problem: &Problem<'_>,
    ) {
        for j in 0..w.axes.len() {
            let col = self.column(&w.axes[j], &w.pivots[j / 3], end, last, problem);
            w.dq[j] = col.dot(y);
        }
    }

    /// `angles + scale dq`, clamped into the angle limits, into `out`.
    fn apply_step(&self, angles: &[[f64; 3]], dq: &[f64], scale: f64, out: &mut [[f64; 3]]) {
        for (i, link) in self.links().iter().enumerate() {
            for k in 0..3 {
                let mut t = angles[i][k] + scale * dq[3 * i + k];
                if let Some(lims) = link.angle_limits() {
                    t = t.clamp(lims[k][0], lims[k][1]);
                }
                out[i][k] = t;
            }
        }
    }

    /// The baseline methods of [`Robot::solve`].
    pub(crate) fn solve_baseline(&self, problem: &Problem<'_>, method: Method) -> Result<Solution> {
        let n = self.len();
        let mut w = Work {
            axes: vec![Vec3::zeros(); 3 * n],
            pivots: vec![Vec3::zeros(); n],
            dq: vec![0.0; 3 * n],
        };
        let mut angles: Vec<[f64; 3]> = problem.start.to_vec();
        // Start inside the limits, as every later iterate is.
        let zeros = vec![0.0; 3 * n];
        self.apply_step(problem.start, &zeros, 0.0, &mut angles);
        let mut trial = angles.clone();
        let mut lambda = 0.01 * self.total_length();
        let mut iterations = 0;
        let (end, last) = self.end_and_last(&angles);
        let (_, mut err) = self.residual(problem, &end, &last);
        while err > problem.tol && iterations < problem.max_iter {
            iterations += 1;
            let (end, last) = self.joint_axes(&angles, &mut w.axes, &mut w.pivots);
            let (e, _) = self.residual(problem, &end, &last);
            let a = self.normal_matrix(&w, problem, &end, &last);
            match method {
                Method::ResolvedMotion => {
                    let eig = a.symmetric_eigen();
                    let max = eig.eigenvalues.max();
                    let mut y = Vector6::zeros();
                    for k in 0..6 {
                        let l = eig.eigenvalues[k];
                        if l > 1e-12 * max {
                            let v = eig.eigenvectors.column(k);
                            y += v * (v.dot(&e) / l);
                        }
                    }
                    self.back_project(&mut w, &y, &end, &last, problem);
                    let big = w.dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    let scale = if big > MAX_STEP { MAX_STEP / big } else { 1.0 };
                    if !big.is_finite() {
                        break;
                    }
                    self.apply_step(&angles, &w.dq, scale, &mut trial);
                    std::mem::swap(&mut angles, &mut trial);
                    let (end, last) = self.end_and_last(&angles);
                    err = self.residual(problem, &end, &last).1;
                }
                _ => {
                    let mut damped = a;
                    for k in 0..6 {
                        damped[(k, k)] += lambda * lambda;
                    }
                    let Some(chol) = damped.cholesky() else {
                        lambda *= 4.0;
                        continue;
                    };
                    let y = chol.solve(&e);
                    self.back_project(&mut w, &y, &end, &last, problem);
                    self.apply_step(&angles, &w.dq, 1.0, &mut trial);
                    let (tend, tlast) = self.end_and_last(&trial);
                    let (te, terr) = self.residual(problem, &tend, &tlast);
                    if te.norm() < e.norm() {
                        std::mem::swap(&mut angles, &mut trial);
                        err = terr;
                        lambda = (lambda * 0.5).max(1e-12 * self.total_length());
                    } else {
                        lambda *= 4.0;
                        if lambda > 1e6 * self.total_length() {
                            break;
                        }
                    }
                }
            }
        }
        Ok(self.finish(problem, angles, Vec::new(), iterations))
    }
}

/// A Jacobian baseline ([`Method::ResolvedMotion`] or [`Method::DampedLeastSquares`]) as a
/// method value. Each solve allocates its own work arrays, as these methods are measured
/// against (their cost is the Jacobian's, not the allocations').
#[derive(Debug, Clone)]
pub(crate) struct Baseline {
    method: Method,
    angles: Vec<[f64; 3]>,
}

impl Baseline {
    pub(crate) fn new(robot: &Robot, method: Method) -> Baseline {
        Baseline {
            method,
            angles: Vec::with_capacity(robot.len()),
        }
    }
}

impl IkMethod for Baseline {
    fn solve(
        &mut self,
        robot: &Robot,
        problem: &Problem<'_>,
        _m: &mut Measurement,
        _start_measured: bool,
    ) -> Result<Outcome> {
        let sol = robot.solve_baseline(problem, self.method)?;
        self.angles = sol.angles;
        Ok(Outcome {
            error: sol.error,
            iterations: sol.iterations,
            status: sol.status,
            within_limits: sol.within_limits,
        })
    }

    fn angles(&self) -> &[[f64; 3]] {
        &self.angles
    }

    fn table(&self) -> Table<'_> {
        Table::None
    }

    fn measures_answer(&self) -> bool {
        false
    }
}

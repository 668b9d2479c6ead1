//! The paper's geometric step from Python: `Robot.correct`, `Robot.correct_all` and `Step`.

use numpy::PyArrayDyn;
use pyo3::prelude::*;
use trunk_kinematics::{Policy, Step};

use crate::convert::{
    array, choice_arg, correction_table, count_arg, flat_matrices, flat_rows, rows3,
};
use crate::errors::{Signals, detached, guard};
use crate::robot::PyRobot;

#[pymethods]
impl PyRobot {
    /// One geometric IK step (paper section 4): from activation ``angles`` (n, 3) to the desired
    /// global ``projections`` (n, 3), one branch per link chosen by ``policy``:
    /// "smallest" (default; smallest correction rotation), "nearest" (new angles nearest the
    /// current ones) or "limits" (inside the angle limits; ``within_limits`` says if none fit).
    #[pyo3(
        signature = (angles, projections, policy=None),
        text_signature = "($self, angles, projections, policy='smallest')"
    )]
    fn correct(
        &self,
        angles: &Bound<'_, PyAny>,
        projections: &Bound<'_, PyAny>,
        policy: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyStep> {
        let n = self.inner.len();
        let angles = rows3(angles, "angles", Some(n))?;
        let projections = rows3(projections, "projections", Some(n))?;
        let policy = choice_arg(policy, "policy", Policy::Smallest)?;
        let step = guard(|| self.inner.correct(&angles, &projections, policy))?;
        Ok(PyStep { inner: step })
    }

    /// Every branch combination of the geometric step (at most 4**n, refused with ValueError
    /// above ``max_branches``, before any is stored). A result larger than the memory the
    /// process can hold raises ``MemoryError`` before it is allocated; Ctrl-C interrupts the
    /// enumeration (``KeyboardInterrupt``).
    #[pyo3(
        signature = (angles, projections, max_branches=None),
        text_signature = "($self, angles, projections, max_branches=4096)"
    )]
    fn correct_all(
        &self,
        py: Python<'_>,
        angles: &Bound<'_, PyAny>,
        projections: &Bound<'_, PyAny>,
        max_branches: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<PyStep>> {
        let max_branches = match max_branches {
            Some(m) => count_arg(m, "max_branches")?,
            None => trunk_kinematics::geometric::DEFAULT_MAX_BRANCHES,
        };
        let n = self.inner.len();
        let angles = rows3(angles, "angles", Some(n))?;
        let projections = rows3(projections, "projections", Some(n))?;
        let robot = &self.inner;
        let mut signals = Signals::new();
        let steps = detached(py, || {
            trunk_kinematics::geometric::correct_all_with(
                robot,
                &angles,
                &projections,
                max_branches,
                || signals.check(),
            )
        })?;
        signals.result()?;
        Ok(steps.into_iter().map(|s| PyStep { inner: s }).collect())
    }
}

/// The result of one geometric IK step.
#[pyclass(name = "Step", module = "trunk_kinematics", frozen)]
pub struct PyStep {
    inner: Step,
}

#[pymethods]
impl PyStep {
    /// The correction angles of the paper's table, (n, 2): fx, fy (radians) of each link,
    /// applied in the order of ``sequences``.
    #[getter]
    fn corrections<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.inner.corrections.len();
        array(
            py,
            &correction_table(&self.inner.corrections, n).0,
            &[n, 2],
            "corrections",
        )
    }

    /// The axis sequence S of each link's correction, (n,) uint8: 1 = x then y (``C = Ry(fy)
    /// Rx(fx)``), 2 = y then x (``C = Rx(fx) Ry(fy)``).
    #[getter]
    fn sequences<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<u8>>> {
        let n = self.inner.corrections.len();
        array(
            py,
            &correction_table(&self.inner.corrections, n).1,
            &[n],
            "sequences",
        )
    }

    /// Activation angles after the correction, (n, 3).
    #[getter]
    fn angles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let a = &self.inner.angles;
        array(py, &flat_rows(a), &[a.len(), 3], "angles")
    }

    /// Local rotations R_i^{i-1} after the correction (each link relative to its parent, as
    /// ``Pose.local_rotations``; ``robot.fk(step.angles).rotations`` are the global ones),
    /// (n, 3, 3).
    #[getter]
    fn local_rotations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = &self.inner.local;
        array(py, &flat_matrices(r), &[r.len(), 3, 3], "local_rotations")
    }

    /// Whether the new angles and bends are inside the robot's limits.
    #[getter]
    fn within_limits(&self) -> bool {
        self.inner.within_limits
    }

    fn __repr__(&self) -> String {
        let rows: Vec<String> = self
            .inner
            .corrections
            .iter()
            .map(|c| format!("({:.6}, {:.6}, S={})", c.fx, c.fy, c.sequence.index()))
            .collect();
        format!(
            "Step(corrections=[{}], within_limits={})",
            rows.join(", "),
            self.inner.within_limits
        )
    }
}

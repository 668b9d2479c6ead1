//! The paper's geometric step from Python: `Robot.correct`, `Robot.correct_all` and `Step`.

use numpy::{PyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyTuple};
use trunk_kinematics::{Correction, Mat3, Policy, Sequence, Step};

use crate::convert::{
    array, bool_arg, choice_arg, configuration, correction_table, count_arg, exact, f64_array,
    flat_matrices, flat_rows, rows3,
};
use crate::errors::invalid;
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
        let angles = configuration(angles, "angles", n)?;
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
        let angles = configuration(angles, "angles", n)?;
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

    /// Pickling and ``copy``: every number as it is.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let n = this.inner.corrections.len();
        let rolls: Vec<f64> = this.inner.corrections.iter().map(|c| c.roll).collect();
        let state = PyTuple::new(
            py,
            [
                this.corrections(py)?.into_any(),
                this.sequences(py)?.into_any(),
                array(py, &rolls, &[n], "rolls")?.into_any(),
                this.angles(py)?.into_any(),
                this.local_rotations(py)?.into_any(),
                PyBool::new(py, this.inner.within_limits)
                    .to_owned()
                    .into_any(),
            ],
        )?;
        let restore = py.get_type::<PyStep>().getattr("_from_state")?;
        PyTuple::new(py, [restore, PyTuple::new(py, [state])?.into_any()])
    }

    /// A step from the state of ``__reduce__`` (unpickling).
    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        let name = "Step state";
        let items = crate::convert::state_items(state, name, 6)?;
        let [corrections, sequences, rolls, angles, local, within] = &items[..] else {
            unreachable!("six items")
        };
        let n = f64_array(angles, name)?
            .shape()
            .first()
            .copied()
            .unwrap_or(0);
        let pairs = exact(corrections, name, &[n, 2])?;
        let codes = exact(sequences, name, &[n])?;
        let rolls = exact(rolls, name, &[n])?;
        let corrections = codes
            .iter()
            .zip(pairs.chunks_exact(2))
            .zip(&rolls)
            .map(|((&code, pair), &roll)| {
                let sequence = (code == 1.0 || code == 2.0)
                    .then(|| Sequence::from_index(code as u8))
                    .flatten()
                    .ok_or_else(|| {
                        invalid(format!("{name}: sequence codes must be 1 or 2, got {code}"))
                    })?;
                Ok(Correction {
                    fx: pair[0],
                    fy: pair[1],
                    sequence,
                    roll,
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok(PyStep {
            inner: Step {
                corrections,
                local: exact(local, name, &[n, 3, 3])?
                    .chunks_exact(9)
                    .map(Mat3::from_row_slice)
                    .collect(),
                angles: exact(angles, name, &[n, 3])?.as_chunks::<3>().0.to_vec(),
                within_limits: bool_arg(within, name)?,
            },
        })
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

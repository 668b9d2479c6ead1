//! MJCF export from Python: `Robot.to_mjcf` and `Robot.mjcf_qpos` (the core's
//! `trunk_kinematics::io::mjcf` and `io::joints`), conversion and validation only.

use numpy::{PyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use trunk_kinematics::io::joints::JointKind;

use crate::convert::{array, choice_arg, f64_array, float_arg, str_arg, values, vector};
use crate::errors::{guard, invalid};
use crate::robot::PyRobot;

/// The model name argument: a str, not empty (default: the robot's own name `own`, or "trunk").
pub fn model_name(name: Option<&Bound<'_, PyAny>>, own: Option<&str>) -> PyResult<String> {
    let name = match name.filter(|n| !n.is_none()) {
        Some(name) => str_arg(name, "name")?,
        None => match own {
            Some(own) if !own.trim().is_empty() => own.to_string(),
            _ => "trunk".to_string(),
        },
    };
    if name.trim().is_empty() {
        return Err(invalid("name: must not be empty"));
    }
    Ok(name)
}

#[pymethods]
impl PyRobot {
    /// The robot as an MJCF (MuJoCo) model named ``name`` (by default the robot's ``name``,
    /// or "trunk"), with ``joints="ball"`` (one ball
    /// joint ``j{i}`` per actuator whose three angles are free) or ``"hinge"`` (one hinge
    /// ``j{i}_{x|y|z}`` per free activation angle, its range the angle limits). Body
    /// ``link{i}`` is link i (its frame at the link's start), site ``tip`` the end effector;
    /// locked angles have no joint. ``mjcf_qpos`` gives the ``qpos`` of angles. A robot with
    /// a feed axis has body ``base`` on the slide joint ``feed`` along z (qpos the base's z,
    /// depth - total_length; range the travel so mapped). See docs/mjcf.md.
    #[pyo3(signature = (joints=None, name=None), text_signature = "($self, joints='ball', name=None)")]
    fn to_mjcf(
        &self,
        joints: Option<&Bound<'_, PyAny>>,
        name: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<String> {
        let joints = choice_arg(joints, "joints", JointKind::Ball)?;
        let name = model_name(name, self.inner.name())?;
        guard(|| {
            Ok(trunk_kinematics::io::mjcf::to_mjcf(
                &self.inner,
                &name,
                joints,
            ))
        })
    }

    /// The MuJoCo ``qpos`` of activation angles for the model of ``to_mjcf(joints)``: angles
    /// (n, 3) -> (nq,), or a trajectory (T, n, 3) -> (T, nq). Per link in order: a ball joint's
    /// unit quaternion (w, x, y, z) of R_i^{i-1} (w >= 0), or its hinges' angles, the
    /// activation angles unchanged. Locked angles have no entry, and must equal their lock
    /// value (``ValueError`` otherwise). A robot with a feed axis needs ``depths`` (a number
    /// for angles (n, 3), (T,) for a trajectory): its qpos starts with the slide joint
    /// ``feed``'s position, the base's z, depth - total_length.
    #[pyo3(signature = (angles, joints=None, depths=None), text_signature = "($self, angles, joints='ball', depths=None)")]
    fn mjcf_qpos<'py>(
        &self,
        py: Python<'py>,
        angles: &Bound<'py, PyAny>,
        joints: Option<&Bound<'py, PyAny>>,
        depths: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let joints = choice_arg(joints, "joints", JointKind::Ball)?;
        let n = self.inner.len();
        let input = f64_array(angles, "angles")?;
        let shape = input.shape().to_vec();
        let batch = match shape.as_slice() {
            [rows, 3] if *rows == n => None,
            [t, rows, 3] if *rows == n && *t > 0 => Some(*t),
            _ => {
                return Err(invalid(format!(
                    "angles: expected shape ({n}, 3) or (T, {n}, 3) with T >= 1, got {shape:?}"
                )));
            }
        };
        let depths = match (depths.filter(|d| !d.is_none()), batch) {
            (None, _) => None,
            (Some(d), None) => Some(vec![float_arg(d, "depths")?]),
            (Some(d), Some(t)) => Some(vector(d, "depths", Some(t))?),
        };
        let v = values(&input, "angles")?;
        let rows = v.as_chunks::<3>().0;
        let qpos = guard(|| match &depths {
            Some(d) => {
                trunk_kinematics::io::joints::mjcf_qpos_batch_at(&self.inner, rows, d, joints)
            }
            None => trunk_kinematics::io::joints::mjcf_qpos_batch(&self.inner, rows, joints),
        })?;
        let nq = trunk_kinematics::io::joints::mjcf_nq(&self.inner, joints);
        match batch {
            None => array(py, &qpos, &[nq], "mjcf_qpos"),
            Some(t) => array(py, &qpos, &[t, nq], "mjcf_qpos"),
        }
    }

    /// The length ``nq`` of ``mjcf_qpos`` for ``joints``: 4 per ball joint, 1 per hinge, 1 for
    /// the slide joint ``feed`` of a feed axis.
    #[pyo3(signature = (joints=None), text_signature = "($self, joints='ball')")]
    fn mjcf_nq(&self, joints: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
        let joints = choice_arg(joints, "joints", JointKind::Ball)?;
        Ok(trunk_kinematics::io::joints::mjcf_nq(&self.inner, joints))
    }
}

//! Robot files, URDF and pickling from Python: `Robot.load`, `Robot.from_toml`,
//! `Robot.from_json`, `save`, `to_toml`, `to_json`, `to_urdf`, the `name` and `units`
//! metadata, and `__reduce__`. The schema is the core's (`trunk_kinematics::format`,
//! docs/robot-format.md); errors follow the one policy of [`crate::errors`]: a file that cannot
//! be read or written raises `OSError` (`FileNotFoundError` when it is missing), everything
//! else about the input raises `ValueError`.

use pyo3::prelude::*;
use pyo3::types::PyTuple;
use trunk_kinematics::Robot;

use crate::convert::{path_arg, str_arg};
use crate::errors::{guard, invalid};
use crate::mjcf::model_name;
use crate::robot::PyRobot;

fn wrap(inner: Robot) -> PyRobot {
    PyRobot::from_robot(inner)
}

#[pymethods]
impl PyRobot {
    /// Read a robot file, TOML or JSON by its extension (``.toml`` or ``.json``).
    ///
    /// ``path`` is a str or os.PathLike. A file that cannot be read raises ``OSError``
    /// (``FileNotFoundError`` when it does not exist, ``IsADirectoryError`` for a directory).
    /// Raises ``ValueError`` naming the file for: an unknown extension; a path that is not a
    /// regular file (a FIFO, a socket, a device), refused at once, before anything is read
    /// from it, so that loading a FIFO never blocks; a byte that is not UTF-8 (with its line
    /// and column); a description that does not follow the schema (with line and column, the
    /// message quoting at most about 80 characters of the line); an invalid robot (with the
    /// link).
    #[staticmethod]
    fn load(path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let path = path_arg(path, "path")?;
        guard(|| trunk_kinematics::io::format::load(&path)).map(wrap)
    }

    /// Write the robot to a file, TOML or JSON by its extension (``.toml`` or ``.json``);
    /// ``Robot.load`` gives it back identically. An existing file is replaced.
    fn save(&self, path: &Bound<'_, PyAny>) -> PyResult<()> {
        let path = path_arg(path, "path")?;
        guard(|| trunk_kinematics::io::format::save(&self.inner, &path))
    }

    /// Parse a robot description in TOML (schema in docs/robot-format.md).
    #[staticmethod]
    fn from_toml(text: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text = str_arg(text, "text")?;
        guard(|| trunk_kinematics::io::format::from_toml_str(&text)).map(wrap)
    }

    /// Parse a robot description in JSON (schema in docs/robot-format.md).
    #[staticmethod]
    fn from_json(text: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text = str_arg(text, "text")?;
        guard(|| trunk_kinematics::io::format::from_json_str(&text)).map(wrap)
    }

    /// The robot as a TOML description; ``Robot.from_toml`` gives it back identically.
    fn to_toml(&self) -> PyResult<String> {
        guard(|| trunk_kinematics::io::format::to_toml_string(&self.inner))
    }

    /// The robot as a JSON description; ``Robot.from_json`` gives it back identically.
    /// Infinite angle limits cannot be written as JSON (``ValueError``; use TOML).
    fn to_json(&self) -> PyResult<String> {
        guard(|| trunk_kinematics::io::format::to_json_string(&self.inner))
    }

    /// The robot as a URDF document whose ``<robot>`` is named ``name`` (by default the robot's
    /// ``name``, or "trunk" for a robot without one). With
    /// ``joints="revolute"`` (the default), joint ``j{i}_{x|y|z}`` (i from 1) takes the
    /// activation angle t_x, t_y or t_z of actuator i unchanged; ``link{i}`` is link i and
    /// ``tip`` the end effector. With ``joints="spherical"`` (MuJoCo's URDF extension), an
    /// actuator whose three angles are free is the spherical joint ``j{i}``; locked angles
    /// have no joint. A robot with a feed axis has the root link ``port`` and the prismatic
    /// joint ``feed`` along z to ``base`` (position depth - total_length; see docs/mjcf.md).
    #[pyo3(signature = (name=None, joints=None), text_signature = "($self, name=None, joints='revolute')")]
    fn to_urdf(
        &self,
        name: Option<&Bound<'_, PyAny>>,
        joints: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<String> {
        let name = model_name(name, self.inner.name())?;
        let spherical = match joints.filter(|j| !j.is_none()) {
            None => false,
            Some(j) => match str_arg(j, "joints")?.to_ascii_lowercase().as_str() {
                "revolute" => false,
                "spherical" => true,
                other => {
                    return Err(invalid(format!(
                        "joints: expected \"revolute\" or \"spherical\", got {other:?}"
                    )));
                }
            },
        };
        if spherical {
            guard(|| {
                Ok(trunk_kinematics::io::urdf::to_urdf_spherical(
                    &self.inner,
                    &name,
                ))
            })
        } else {
            guard(|| Ok(trunk_kinematics::io::urdf::to_urdf(&self.inner, &name)))
        }
    }

    /// The robot's name (metadata from the constructor or a robot file), or None.
    #[getter]
    fn name(&self) -> Option<&str> {
        self.inner.name()
    }

    /// The unit of length of the link lengths (informational, e.g. "m"), or None.
    #[getter]
    fn units(&self) -> Option<&str> {
        self.inner.units()
    }

    /// Pickling (and ``copy``): the robot as its TOML description, which is exact and holds
    /// every robot (JSON cannot hold infinite limits). Unpickling gives a ``Robot``.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let text = guard(|| trunk_kinematics::io::format::to_toml_string(&slf.get().inner))?;
        let from_toml = py.get_type::<PyRobot>().getattr("from_toml")?;
        PyTuple::new(py, [from_toml, PyTuple::new(py, [text])?.into_any()])
    }
}

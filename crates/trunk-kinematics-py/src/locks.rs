//! Locked angles of `Robot`: the constructor's `two_dof`, `locks` and `brakes` (conversion into
//! the core's [`Robot::with_two_dof`], [`Robot::with_locks`], [`Robot::with_brakes`], which check
//! them) and the getters of locks and limits. A lock is an angle range with `lo == hi`.

use numpy::PyArrayDyn;
use pyo3::prelude::*;
use trunk_kinematics::{Axis, Link, Mat3, Robot};

use crate::convert::{flat_matrices, float_arg, frozen, integer_arg, str_arg, type_name, vec3};
use crate::errors::{invalid, to_py};
use crate::robot::PyRobot;

/// The entries of a mapping `{link index: value}`, each index checked against `n` links.
fn entries<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    n: usize,
) -> PyResult<Vec<(usize, Bound<'py, PyAny>)>> {
    let items = obj.call_method0("items").map_err(|_| {
        invalid(format!(
            "{name}: expected a mapping {{link index: ...}}, got {}",
            type_name(obj)
        ))
    })?;
    let mut out = Vec::new();
    for item in items.try_iter()? {
        let (key, value): (Bound<'py, PyAny>, Bound<'py, PyAny>) = item?.extract()?;
        let index: i64 = integer_arg(&key, name, "integer link indices")?;
        let i = usize::try_from(index)
            .ok()
            .filter(|&i| i < n)
            .ok_or_else(|| {
                invalid(format!(
                    "{name}: link index {index} is out of range for {n} links (0-based)"
                ))
            })?;
        out.push((i, value));
    }
    Ok(out)
}

/// The indices of the links `two_dof` names: `True` (all), `False`, or one bool per link.
fn two_dof_links(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<usize>> {
    if let Ok(all) = obj.extract::<bool>() {
        return Ok(if all { (0..n).collect() } else { Vec::new() });
    }
    let flags: Vec<bool> = obj.extract().map_err(|_| {
        invalid(format!(
            "two_dof: expected a bool or a sequence of {n} bools, got {}",
            type_name(obj)
        ))
    })?;
    if flags.len() != n {
        return Err(invalid(format!(
            "two_dof: expected {n} entries (one per link), got {}",
            flags.len()
        )));
    }
    Ok((0..n).filter(|&i| flags[i]).collect())
}

/// `locks`: `{link index: {"x" | "y" | "z": value}}`.
fn lock_entries(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<(usize, [Option<f64>; 3])>> {
    entries(obj, "locks", n)?
        .into_iter()
        .map(|(i, axes)| {
            let name = format!("locks[{i}]");
            let mut values = [None; 3];
            for (axis, value) in entries_by_axis(&axes, &name)? {
                values[axis.index()] =
                    Some(float_arg(&value, &format!("{name}[{:?}]", axis.letter()))?);
            }
            Ok((i, values))
        })
        .collect()
}

/// The entries of a mapping `{"x" | "y" | "z": value}`.
fn entries_by_axis<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Vec<(Axis, Bound<'py, PyAny>)>> {
    let items = obj.call_method0("items").map_err(|_| {
        invalid(format!(
            "{name}: expected a mapping {{\"x\" | \"y\" | \"z\": value}}, got {}",
            type_name(obj)
        ))
    })?;
    let mut out = Vec::new();
    for item in items.try_iter()? {
        let (key, value): (Bound<'py, PyAny>, Bound<'py, PyAny>) = item?.extract()?;
        let letter = str_arg(&key, name)?;
        let axis = Axis::ALL
            .into_iter()
            .find(|a| letter.len() == 1 && letter.starts_with(a.letter()))
            .ok_or_else(|| {
                invalid(format!(
                    "{name}: unknown axis {letter:?} (expected \"x\", \"y\" or \"z\")"
                ))
            })?;
        out.push((axis, value));
    }
    Ok(out)
}

/// `robot` with the constructor's `two_dof`, then `locks`, then `brakes` applied, each on top
/// of what the links have (the core checks every value).
pub fn apply(
    mut robot: Robot,
    two_dof: Option<&Bound<'_, PyAny>>,
    locks: Option<&Bound<'_, PyAny>>,
    brakes: Option<&Bound<'_, PyAny>>,
) -> PyResult<Robot> {
    let n = robot.len();
    if let Some(flags) = two_dof.filter(|o| !o.is_none()) {
        robot = robot
            .with_two_dof(&two_dof_links(flags, n)?, 0.0)
            .map_err(to_py)?;
    }
    if let Some(locks) = locks.filter(|o| !o.is_none()) {
        robot = robot.with_locks(&lock_entries(locks, n)?).map_err(to_py)?;
    }
    if let Some(brakes) = brakes.filter(|o| !o.is_none()) {
        let brakes = entries(brakes, "brakes", n)?
            .into_iter()
            .map(|(i, angles)| Ok((i, vec3(&angles, &format!("brakes[{i}]"))?)))
            .collect::<PyResult<Vec<_>>>()?;
        robot = robot.with_brakes(&brakes).map_err(to_py)?;
    }
    Ok(robot)
}

const UNBOUNDED: [[f64; 2]; 3] = [[f64::NEG_INFINITY, f64::INFINITY]; 3];

#[pymethods]
impl PyRobot {
    /// Activation-angle limits, (n, 3, 2): lower and upper bound of (tx, ty, tz) per link,
    /// ``-inf``/``inf`` where unbounded (a link without limits is unbounded on all three); a
    /// locked angle has ``lower == upper``.
    #[getter]
    fn angle_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let v: Vec<f64> = self
            .inner
            .links()
            .iter()
            .flat_map(|l| *l.angle_limits().unwrap_or(&UNBOUNDED))
            .flatten()
            .collect();
        frozen(py, &v, &[self.inner.len(), 3, 2], "angle_limits")
    }

    /// Bend limits, (n,) radians; NaN for a link without one.
    #[getter]
    fn bend_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let v: Vec<f64> = self
            .inner
            .links()
            .iter()
            .map(|l| l.bend_limit().unwrap_or(f64::NAN))
            .collect();
        frozen(py, &v, &[v.len()], "bend_limits")
    }

    /// Which activation angles are locked, (n, 3) bool: (tx, ty, tz) per link, True where the
    /// angle's range is a single value (a 2-DOF actuator's last axis, a brake, ``locks``).
    #[getter]
    fn locked<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<bool>>> {
        let v: Vec<bool> = self
            .inner
            .links()
            .iter()
            .flat_map(|l| l.locked_axes().map(|v| v.is_some()))
            .collect();
        frozen(py, &v, &[self.inner.len(), 3], "locked")
    }

    /// The values of the locked angles, (n, 3): the value where ``locked`` is True, 0.0 where
    /// the angle is free.
    #[getter]
    fn lock_values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let v: Vec<f64> = self
            .inner
            .links()
            .iter()
            .flat_map(|l| l.locked_axes().map(|v| v.unwrap_or(0.0)))
            .collect();
        frozen(py, &v, &[self.inner.len(), 3], "lock_values")
    }

    /// Which joints are braked, (n,) bool: all three angles locked.
    #[getter]
    fn braked<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<bool>>> {
        let v: Vec<bool> = self.inner.links().iter().map(Link::is_braked).collect();
        frozen(py, &v, &[v.len()], "braked")
    }

    /// Free activation angles per actuator, (n,) int64: 3, 2 for a 2-DOF actuator, 0 for a
    /// braked joint.
    #[getter]
    fn dofs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<i64>>> {
        let v: Vec<i64> = self
            .inner
            .links()
            .iter()
            .map(|l| l.free_axes() as i64)
            .collect();
        frozen(py, &v, &[v.len()], "dofs")
    }

    /// The end faces E_i, (n, 3, 3): the fixed rotation at the end of each link, between its
    /// turned frame and its child's (robot files' ``end_face``); the identity for a link
    /// without one.
    #[getter]
    fn end_faces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let faces: Vec<Mat3> = self
            .inner
            .links()
            .iter()
            .map(|l| l.end_face().copied().unwrap_or_else(Mat3::identity))
            .collect();
        frozen(
            py,
            &flat_matrices(&faces),
            &[faces.len(), 3, 3],
            "end_faces",
        )
    }

    /// The angle a 2-DOF actuator locks: the last axis of the activation order, "x", "y" or
    /// "z" ("z" for the default "xyz").
    #[getter]
    fn two_dof_axis(&self) -> String {
        trunk_kinematics::model::two_dof_axis(&self.inner)
            .letter()
            .to_string()
    }
}

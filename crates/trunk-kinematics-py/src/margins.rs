//! How far configurations are from the limits and from obstacles (the core's
//! [`trunk_kinematics::margins`]): `bends`, `limit_margins`, `clearances` and
//! `nearest_clearances`, functions of a robot and one configuration `(n, 3)` or a batch
//! `(B, n, 3)`. Each checks its input, releases the GIL and returns new numpy arrays.

use std::sync::Arc;

use numpy::PyUntypedArrayMethods;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use trunk_kinematics::Robot;

use crate::convert::{
    check_finite, f64_array, readwrite, shape_text, spheres, type_name, values, zeros,
};
use crate::errors::{detached, invalid};
use crate::robot::PyRobot;

/// The robot argument (a `ValueError` naming it for anything else).
fn robot_arg(obj: &Bound<'_, PyAny>) -> PyResult<Arc<Robot>> {
    let robot = obj.cast::<PyRobot>().map_err(|_| {
        invalid(format!(
            "robot: expected a trunk_kinematics.Robot, got {}",
            type_name(obj)
        ))
    })?;
    Ok(Arc::clone(&robot.get().inner))
}

/// `angles` of one configuration `(n, 3)` or a batch `(B, n, 3)`, handed to `work` as rows
/// with the leading shape (`[]` or `[B]`); a non-finite value the core reports is named by its
/// index in `angles`.
fn with_angles<R>(
    obj: &Bound<'_, PyAny>,
    n: usize,
    work: impl FnOnce(&[[f64; 3]], &[usize]) -> PyResult<R>,
) -> PyResult<R> {
    let array = f64_array(obj, "angles")?;
    let shape = array.shape().to_vec();
    let lead = match shape.as_slice() {
        [rows, 3] if *rows == n => vec![],
        [b, rows, 3] if *rows == n => vec![*b],
        _ => {
            return Err(invalid(format!(
                "angles: expected shape ({n}, 3) or (B, {n}, 3), got {}",
                shape_text(&shape)
            )));
        }
    };
    let v = values(&array, "angles")?;
    work(v.as_chunks::<3>().0, &lead).map_err(|e| {
        if !e.is_instance_of::<pyo3::exceptions::PyValueError>(obj.py()) {
            return e;
        }
        check_finite(&v, &shape, "angles").err().unwrap_or(e)
    })
}

/// A new float64 array of `shape` filled by `fill` with the GIL released.
fn computed<'py>(
    py: Python<'py>,
    shape: &[usize],
    what: &str,
    fill: impl FnOnce(&mut [f64]) -> trunk_kinematics::Result<()> + Send,
) -> PyResult<Bound<'py, PyAny>> {
    let out = zeros::<f64>(py, shape, what)?;
    let mut target = readwrite(&out, what)?;
    let slice = target
        .as_slice_mut()
        .map_err(|e| invalid(format!("{what}: {e}")))?;
    detached(py, || fill(slice))?;
    drop(target);
    Ok(out.into_any())
}

fn with(lead: &[usize], tail: &[usize]) -> Vec<usize> {
    lead.iter().chain(tail).copied().collect()
}

/// The bend of every link (radians, in [0, pi]): the angle between the direction of link i-1
/// (the base z axis for link 1) and that of link i, their global projections (the angle a bend
/// limit bounds). ``angles``: one configuration (n, 3) or a batch (B, n, 3); returns (n,) or
/// (B, n). Computed on the link ends of ``Robot.fk_batch``, GIL released.
#[pyfunction]
#[pyo3(signature = (robot, angles))]
pub fn bends<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyAny>,
    angles: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let robot = robot_arg(robot)?;
    let n = robot.len();
    with_angles(angles, n, |rows, lead| {
        computed(py, &with(lead, &[n]), "bends", |out| {
            trunk_kinematics::margins::bends_into(&robot, rows, out)
        })
    })
}

/// How near every angle and joint is to its limits: ``(distances, nearness)``.
/// ``distances`` (..., n, 3), radians: each activation angle's distance to its nearest finite
/// bound, ``min(t - lower, upper - t)``, negative outside its range; NaN for an angle without
/// a finite bound and for a locked angle. ``nearness`` (..., n): per joint the largest of
/// ``1 - distance / half range`` over its angles (the half range is pi for a range open on one
/// side) and of ``bend / bend limit``: 0 in the middle of every range with no bend, 1 at a
/// limit, above 1 outside; NaN for a joint without limits. ``angles``: (n, 3) or (B, n, 3).
/// GIL released.
#[pyfunction]
#[pyo3(signature = (robot, angles))]
pub fn limit_margins<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyAny>,
    angles: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyTuple>> {
    let robot = robot_arg(robot)?;
    let n = robot.len();
    with_angles(angles, n, |rows, lead| {
        let distances = computed(py, &with(lead, &[n, 3]), "limit_margins", |out| {
            let out: &mut [[f64; 3]] = out.as_chunks_mut::<3>().0;
            trunk_kinematics::margins::limit_distances_into(&robot, rows, out)
        })?;
        let nearness = computed(py, &with(lead, &[n]), "limit_margins", |out| {
            trunk_kinematics::margins::nearness_into(&robot, rows, out)
        })?;
        PyTuple::new(py, [distances, nearness])
    })
}

/// The signed clearance of every link segment to every obstacle: the distance from the
/// sphere's centre to the segment p_{i-1} p_i minus its radius, negative inside.
/// ``obstacles``: (k, 4) rows ``(x, y, z, radius)``, radii non-negative. ``angles``: (n, 3)
/// or (B, n, 3); returns (n, k) or (B, n, k). GIL released.
#[pyfunction]
#[pyo3(signature = (robot, angles, obstacles))]
pub fn clearances<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyAny>,
    angles: &Bound<'py, PyAny>,
    obstacles: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let robot = robot_arg(robot)?;
    let n = robot.len();
    let spheres = spheres(obstacles, "obstacles")?;
    with_angles(angles, n, |rows, lead| {
        computed(py, &with(lead, &[n, spheres.len()]), "clearances", |out| {
            trunk_kinematics::margins::clearances_into(&robot, rows, &spheres, out)
        })
    })
}

/// The nearest obstacle of every link segment and the nearest segment of every obstacle,
/// without the table of ``clearances``: ``(segments, per_obstacle)``. ``segments`` (..., n):
/// each segment's smallest clearance over the obstacles (inf without obstacles);
/// ``per_obstacle`` (k,): each obstacle's smallest clearance over every segment of every
/// configuration. ``angles``: (n, 3) or (B, n, 3); ``obstacles``: (k, 4). GIL released.
#[pyfunction]
#[pyo3(signature = (robot, angles, obstacles))]
pub fn nearest_clearances<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyAny>,
    angles: &Bound<'py, PyAny>,
    obstacles: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyTuple>> {
    let robot = robot_arg(robot)?;
    let n = robot.len();
    let spheres = spheres(obstacles, "obstacles")?;
    let k = spheres.len();
    with_angles(angles, n, |rows, lead| {
        let per_obstacle = zeros::<f64>(py, &[k], "nearest_clearances")?;
        let mut nearest = readwrite(&per_obstacle, "nearest_clearances")?;
        let nearest_slice = nearest
            .as_slice_mut()
            .map_err(|e| invalid(format!("nearest_clearances: {e}")))?;
        let segments = computed(py, &with(lead, &[n]), "nearest_clearances", |out| {
            trunk_kinematics::margins::nearest_clearances_into(
                &robot,
                rows,
                &spheres,
                out,
                nearest_slice,
            )
        })?;
        drop(nearest);
        PyTuple::new(py, [segments, per_obstacle.into_any()])
    })
}

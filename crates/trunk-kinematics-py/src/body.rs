//! Whole-body motion from Python: `Robot.fit_curve` (the trunk laid along one curve or a batch
//! of them) and `Robot.follow_the_leader` (fed through the port along a path), the `CurveFit`
//! result, and the link ends at a feed depth (`Robot.positions_at`). The GIL is released
//! while the core works.

use numpy::{PyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use trunk_kinematics::body::{self, Failure, Reason};
use trunk_kinematics::{Feed, Vec3};

use crate::convert::{
    check_finite, f64_array, float_arg, readwrite, shape_text, values, vector, zeros,
};
use crate::errors::{detached, guard, invalid};
use crate::robot::PyRobot;
use crate::solve::{PyTrajectory, start_angles, status_array_class};

/// The result of ``Robot.fit_curve``: arrays of leading shape ``()`` for one curve, ``(B,)``
/// for a batch.
///
/// ``angles`` (..., n, 3); ``distances`` (..., n), every link end's distance (forward
/// kinematics) from its place on the curve, or, past the end of a curve too short, from the
/// curve; ``status`` (...), a ``StatusArray`` (``"converged"``: every link end within 1e-9 of
/// the reach of its place and every limit kept; ``"unreachable"``: the curve too short;
/// ``"outside_limits"``: a bend the angle limits or bend cone of a joint cannot make);
/// ``link`` (...) int, the first link that fails, 1-based (0 when none does); ``reason``
/// (...) str (``""``, ``"curve too short"``, ``"angle limit"``, ``"bend limit"`` or ``"off
/// curve"``); ``excess`` (...) by how much (the length missing, or the radians beyond the
/// limit; 0 when none fails).
#[pyclass(name = "CurveFit", module = "trunk_kinematics", frozen)]
pub struct PyCurveFit {
    /// Activation angles (..., n, 3).
    #[pyo3(get)]
    angles: Py<PyArrayDyn<f64>>,
    /// Distance of every link end from its place on the curve (..., n).
    #[pyo3(get)]
    distances: Py<PyArrayDyn<f64>>,
    /// Status code of every fit (...): a ``StatusArray``.
    #[pyo3(get)]
    status: Py<PyArrayDyn<u8>>,
    /// The first link that fails, 1-based; 0 when none does (...).
    #[pyo3(get)]
    link: Py<PyArrayDyn<i64>>,
    /// Why it fails (...): ``""`` when it does not.
    #[pyo3(get)]
    reason: Py<PyAny>,
    /// By how much it fails (...): a length or radians, 0 when it does not.
    #[pyo3(get)]
    excess: Py<PyArrayDyn<f64>>,
}

#[pymethods]
impl PyCurveFit {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let status = self.status.bind(py);
        let codes = crate::convert::readonly(status, "status")?;
        let converged = codes.as_array().iter().filter(|&&c| c == 0).count();
        let worst = self.distances.bind(py).call_method0("max")?;
        Ok(format!(
            "CurveFit(shape={}, converged={converged} of {}, largest distance={})",
            shape_text(status.shape()),
            codes.len(),
            worst.str()?,
        ))
    }

    /// Pickling (and ``copy``): the arrays, restored by ``CurveFit._from_arrays``.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let status = this
            .status
            .bind(py)
            .call_method1("view", (py.import("numpy")?.getattr("ndarray")?,))?;
        let args = pyo3::types::PyTuple::new(
            py,
            [
                this.angles.bind(py).clone().into_any(),
                this.distances.bind(py).clone().into_any(),
                status,
                this.link.bind(py).clone().into_any(),
                this.reason.bind(py).clone(),
                this.excess.bind(py).clone().into_any(),
            ],
        )?;
        let restore = py.get_type::<PyCurveFit>().getattr("_from_arrays")?;
        pyo3::types::PyTuple::new(py, [restore, args.into_any()])
    }

    /// A fit from its arrays (unpickling): dtypes and shapes checked against each other, the
    /// arrays copied.
    #[staticmethod]
    fn _from_arrays<'py>(
        py: Python<'py>,
        angles: &Bound<'py, PyAny>,
        distances: &Bound<'py, PyAny>,
        status: &Bound<'py, PyAny>,
        link: &Bound<'py, PyAny>,
        reason: &Bound<'py, PyAny>,
        excess: &Bound<'py, PyAny>,
    ) -> PyResult<Self> {
        let name = "CurveFit state";
        let copy = |a: &Bound<'py, PyAny>| a.call_method0("copy");
        let angles = copy(angles)?
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| invalid(format!("{name}: angles must be a float64 array")))?;
        let lead = angles
            .shape()
            .len()
            .checked_sub(2)
            .map(|k| angles.shape()[..k].to_vec());
        let Some(lead) = lead.filter(|_| angles.shape().last() == Some(&3)) else {
            return Err(invalid(format!("{name}: angles must be (..., n, 3)")));
        };
        let n = angles.shape()[lead.len()];
        let distances = copy(distances)?
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| invalid(format!("{name}: distances must be a float64 array")))?;
        let codes = copy(status)?
            .cast_into::<PyArrayDyn<u8>>()
            .map_err(|_| invalid(format!("{name}: status must be a uint8 array")))?;
        let link = copy(link)?
            .cast_into::<PyArrayDyn<i64>>()
            .map_err(|_| invalid(format!("{name}: link must be an int64 array")))?;
        let excess = copy(excess)?
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| invalid(format!("{name}: excess must be a float64 array")))?;
        let mut per_link = lead.clone();
        per_link.push(n);
        let reason = copy(reason)?;
        let reason_shape: Vec<usize> = reason.getattr("shape")?.extract()?;
        if distances.shape() != per_link.as_slice()
            || codes.shape() != lead.as_slice()
            || link.shape() != lead.as_slice()
            || excess.shape() != lead.as_slice()
            || reason_shape != lead
        {
            return Err(invalid(format!(
                "{name}: the arrays' shapes do not fit each other"
            )));
        }
        let status = codes.call_method1("view", (status_array_class(py)?,))?;
        Ok(PyCurveFit {
            angles: angles.unbind(),
            distances: distances.unbind(),
            status: status.cast_into::<PyArrayDyn<u8>>()?.unbind(),
            link: link.unbind(),
            reason: reason.unbind(),
            excess: excess.unbind(),
        })
    }
}

/// The ``feed`` argument of the constructor: None or False for none, True for a stage that
/// travels the whole of [0, total_length], (min, max) for its travel.
pub(crate) fn feed_arg(feed: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Feed>> {
    let Some(feed) = feed.filter(|f| !f.is_none()) else {
        return Ok(None);
    };
    if let Ok(flag) = feed.cast::<pyo3::types::PyBool>() {
        return Ok(flag.is_true().then_some(Feed::new()));
    }
    let range = vector(feed, "feed", Some(2))?;
    Ok(Some(Feed::with_range(range[0], range[1])))
}

/// The code of a failure's reason, 0 for none.
fn reason_code(failure: Option<Failure>) -> u8 {
    failure.map_or(0, |f| f.reason.code())
}

#[pymethods]
impl PyRobot {
    /// Fit the trunk to ``curve``: samples (m, 3) of a space curve starting at the base (the
    /// origin), joined by straight segments (the polyline through them; sample a smooth curve
    /// as finely as it must be followed), or a batch (B, m, 3) of curves. Every link end is
    /// placed on the curve in order along it: the first point of the rest of the curve at the
    /// link's chord length from the link's start; each link is then turned onto its chord with
    /// its roll chosen as the default method chooses it (the least turn from ``angles0``,
    /// within the angle limits where a roll fits them). ``angles0`` (n, 3) defaults to the
    /// neutral start. Returns a ``CurveFit`` with the angles, every link end's distance to the
    /// curve and the measured status, the failing link and by how much. The GIL is released.
    #[pyo3(signature = (curve, angles0=None))]
    fn fit_curve<'py>(
        &self,
        py: Python<'py>,
        curve: &Bound<'py, PyAny>,
        angles0: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyCurveFit> {
        let array = f64_array(curve, "curve")?;
        let shape = array.shape().to_vec();
        if !matches!(shape.len(), 2 | 3) || shape.last() != Some(&3) {
            return Err(invalid(format!(
                "curve: expected shape (m, 3) or (B, m, 3), got {}",
                shape_text(&shape)
            )));
        }
        let v = values(&array, "curve")?;
        check_finite(&v, &shape, "curve")?;
        let rows: &[[f64; 3]] = v.as_chunks::<3>().0;
        let samples = shape[shape.len() - 2];
        let lead: Vec<usize> = shape[..shape.len() - 2].to_vec();
        let start = start_angles(&self.inner, angles0)?;
        let n = self.inner.len();
        let with = |tail: &[usize]| -> Vec<usize> { lead.iter().chain(tail).copied().collect() };
        let what = "fit_curve";
        let angles = zeros::<f64>(py, &with(&[n, 3]), what)?;
        let distances = zeros::<f64>(py, &with(&[n]), what)?;
        let status = zeros::<u8>(py, &lead, what)?;
        let link = zeros::<i64>(py, &lead, what)?;
        let codes = zeros::<u8>(py, &lead, what)?;
        let excess = zeros::<f64>(py, &lead, what)?;
        {
            let mut a = readwrite(&angles, what)?;
            let mut d = readwrite(&distances, what)?;
            let mut s = readwrite(&status, what)?;
            let mut l = readwrite(&link, what)?;
            let mut c = readwrite(&codes, what)?;
            let mut e = readwrite(&excess, what)?;
            let contiguous = |e| invalid(format!("{what}: {e}"));
            let a = a.as_slice_mut().map_err(contiguous)?.as_chunks_mut().0;
            let d = d.as_slice_mut().map_err(contiguous)?;
            let (s, l) = (
                s.as_slice_mut().map_err(contiguous)?,
                l.as_slice_mut().map_err(contiguous)?,
            );
            let (c, e) = (
                c.as_slice_mut().map_err(contiguous)?,
                e.as_slice_mut().map_err(contiguous)?,
            );
            let robot = &self.inner;
            detached(py, || {
                body::fit_curves_into(robot, rows, samples, &start, a, d, |b, status, f| {
                    s[b] = status.code();
                    l[b] = f.map_or(0, |f| f.link as i64);
                    c[b] = reason_code(f);
                    e[b] = f.map_or(0.0, |f| f.amount);
                })
            })?;
        }
        let names: Vec<&str> = std::iter::once("")
            .chain(Reason::ALL.iter().map(|r| r.name()))
            .collect();
        let reason = py
            .import("numpy")?
            .call_method1("array", (names,))?
            .get_item(&codes)?;
        let status = status
            .call_method1("view", (status_array_class(py)?,))?
            .cast_into::<PyArrayDyn<u8>>()?;
        Ok(PyCurveFit {
            angles: angles.unbind(),
            distances: distances.unbind(),
            status: status.unbind(),
            link: link.unbind(),
            reason: reason.unbind(),
            excess: excess.unbind(),
        })
    }

    /// Follow the leader through the port: the robot is pushed along the z axis through a port
    /// at the origin by a linear stage (its feed axis, see ``Robot.feed``); at feed position
    /// ``depth`` its base sits at (0, 0, depth - total_length). ``path`` (m, 3): samples of a
    /// curve from the port (its first sample the origin) leaving it towards +z, the polyline
    /// through them; or a batch (B, m, 3) of paths. ``depths`` (T,): feed positions, never
    /// decreasing, each in the stage's travel (``Robot.feed``, by default [0, total_length]);
    /// for a batch, (T,) shared by every path or (B, T), each path's own. At every depth every
    /// link end past the port lies on the path, the tip leading, and the link ends behind the
    /// port on the -z axis, the links there straight; each depth starts from the angles of the
    /// depth before (``angles0``, by default the neutral start, for the first), so the angles
    /// move continuously. Returns a ``Trajectory`` of shape (T,), or (B, T) for a batch (row b
    /// bit-identical to the call with ``path[b]`` alone), with ``depths`` beside the angles
    /// and ``distances`` (..., n), every link end's distance from its place; a step's
    /// ``error`` is the largest of them, its status the measured one (``"unreachable"``: the
    /// path too short at that depth; ``"outside_limits"``: a bend a joint cannot make). The
    /// GIL is released; the paths of a batch are followed on several threads.
    #[pyo3(signature = (path, depths, angles0=None))]
    fn follow_the_leader<'py>(
        &self,
        py: Python<'py>,
        path: &Bound<'py, PyAny>,
        depths: &Bound<'py, PyAny>,
        angles0: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyTrajectory> {
        let array = f64_array(path, "path")?;
        let shape = array.shape().to_vec();
        if !matches!(shape.len(), 2 | 3) || shape.last() != Some(&3) {
            return Err(invalid(format!(
                "path: expected shape (m, 3) or (B, m, 3), got {}",
                shape_text(&shape)
            )));
        }
        let v = values(&array, "path")?;
        check_finite(&v, &shape, "path")?;
        let rows: &[[f64; 3]] = v.as_chunks::<3>().0;
        let samples = shape[shape.len() - 2];
        let batch = (shape.len() == 3).then_some(shape[0]);
        let depth_array = f64_array(depths, "depths")?;
        let depth_shape = depth_array.shape().to_vec();
        let steps = match (batch, depth_shape.as_slice()) {
            (_, &[t]) => t,
            (Some(b), &[c, t]) if c == b => t,
            _ => {
                let want = batch.map_or("(T,)".to_string(), |b| format!("(T,) or ({b}, T)"));
                return Err(invalid(format!(
                    "depths: expected shape {want}, got {}",
                    shape_text(&depth_shape)
                )));
            }
        };
        let depths = values(&depth_array, "depths")?;
        check_finite(&depths, &depth_shape, "depths")?;
        let start = start_angles(&self.inner, angles0)?;
        let robot = std::sync::Arc::clone(&self.inner);
        let n = robot.len();
        let lead: Vec<usize> = batch.into_iter().chain([steps]).collect();
        let what = "follow_the_leader";
        let trajectory = PyTrajectory::zeros(py, &lead, &robot, what)?;
        let per_link: Vec<usize> = lead.iter().chain([&n]).copied().collect();
        let distances = zeros::<f64>(py, &per_link, what)?;
        {
            let mut d = readwrite(&distances, what)?;
            let d = d
                .as_slice_mut()
                .map_err(|e| invalid(format!("{what}: {e}")))?;
            trajectory.fill(py, |out| {
                detached(py, || match batch {
                    Some(_) => body::follow_the_leader_batch_into(
                        &robot, rows, samples, &depths, steps, &start, out, d,
                    )
                    .map(|_| ()),
                    None => body::follow_the_leader_into(&robot, rows, &depths, &start, out, d)
                        .map(|_| ()),
                })
            })?;
        }
        // The depths of every step, (T,) or (B, T).
        let all: Vec<f64> = if depths.len() == steps {
            depths
                .iter()
                .copied()
                .cycle()
                .take(lead.iter().product())
                .collect()
        } else {
            depths.to_vec()
        };
        let depths = crate::convert::array(py, &all, &lead, what)?;
        Ok(trajectory.with_feed(depths.unbind(), distances.unbind()))
    }

    /// The travel (min, max) of the robot's feed axis (the depths its stage reaches; (0,
    /// total_length) unless the robot declares less), or None for a robot without one.
    #[getter]
    fn feed(&self) -> Option<(f64, f64)> {
        let robot = &self.inner;
        robot.feed().map(|f| {
            let [lo, hi] = f.travel(robot.total_length());
            (lo, hi)
        })
    }

    /// The link ends (n+1, 3) of ``angles`` at feed position ``depth``: forward kinematics with
    /// the base at (0, 0, depth - total_length), the depth within the stage's travel
    /// (``feed``, by default [0, total_length]); the same as ``fk(angles, depth).positions``.
    fn positions_at<'py>(
        &self,
        py: Python<'py>,
        angles: &Bound<'py, PyAny>,
        depth: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.inner.len();
        let angles = crate::convert::configuration(angles, "angles", n)?;
        let depth = float_arg(depth, "depth")?;
        let ends = guard(|| body::positions_at(&self.inner, &angles, depth))?;
        let flat: Vec<f64> = ends.iter().flat_map(|p: &Vec3| [p.x, p.y, p.z]).collect();
        crate::convert::array(py, &flat, &[n + 1, 3], "positions_at")
    }
}

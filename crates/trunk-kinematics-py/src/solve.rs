//! End-effector IK from Python: `Robot.solve` (one goal), `Robot.solve_trajectory`
//! (warm-started steps) and `Robot.solve_batch` (independent problems or trajectories, in
//! parallel), and `helix` (the smooth test path of trajectories). Inputs are validated whole before anything is computed; the work runs with the
//! GIL released, in chunks between which Ctrl-C is honoured and an optional progress bar
//! (tqdm) advances.

use std::ops::ControlFlow;

use numpy::{PyArrayDyn, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyImportError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

use pyo3::exceptions::PyIndexError;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyTuple};
use trunk_kinematics::{
    BatchPart, COLUMN_COUNT, COLUMNS, Column, Correction, Method, Robot, STATUS_NAMES, Sequence,
    Solution, SolveOptions, Status, TrajectoryOut, Vec3,
};

use crate::convert::{
    Writing, array, bool_arg, check_finite, choice_arg, configuration, correction_table, count_arg,
    exact, f64_array, flat_rows, float_arg, of_element, opt_count_arg, opt_float_arg, readwrite,
    shape_text, spheres, values, vec3, zeros, zeros_of,
};
use crate::errors::{detached, guard, invalid, to_py};
use crate::robot::PyRobot;

/// Build [`SolveOptions`] from the keyword arguments shared by every solve entry point.
pub(crate) fn options(
    method: Option<&Bound<'_, PyAny>>,
    direction: Option<&Bound<'_, PyAny>>,
    obstacles: Option<&Bound<'_, PyAny>>,
    tol: Option<&Bound<'_, PyAny>>,
    max_iter: Option<&Bound<'_, PyAny>>,
) -> PyResult<SolveOptions> {
    let tol = opt_float_arg(tol, "tol")?;
    let max_iter = opt_count_arg(max_iter, "max_iter")?;
    let direction = match direction {
        Some(d) => Some(Vec3::from(vec3(d, "direction")?)),
        None => None,
    };
    let obstacles = match obstacles {
        None => Vec::new(),
        Some(o) => spheres(o, "obstacles")?,
    };
    Ok(SolveOptions {
        tol,
        max_iter,
        direction,
        obstacles,
        method: choice_arg(method, "method", Method::Geometric)?,
    })
}

/// Goals (or directions) of shape `(lead..., 3)` as points, with their leading shape.
fn points(obj: &Bound<'_, PyAny>, name: &str, ndim: &[usize]) -> PyResult<(Vec<Vec3>, Vec<usize>)> {
    let array = f64_array(obj, name)?;
    let shape = array.shape().to_vec();
    if !ndim.contains(&shape.len()) || shape.last() != Some(&3) {
        let want = if ndim.contains(&3) {
            "(B, 3) or (B, T, 3)"
        } else {
            "(T, 3)"
        };
        return Err(invalid(format!(
            "{name}: expected shape {want}, got {}",
            shape_text(&shape)
        )));
    }
    let v = values(&array, name)?;
    check_finite(&v, &shape, name)?;
    let mut pts = crate::convert::fallible_vec(name, v.len() / 3)?;
    pts.extend(v.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])));
    Ok((pts, shape[..shape.len() - 1].to_vec()))
}

/// The start of a solve: `angles0` (`(n, 3)` or flat `(3n,)`), or by default the neutral start
/// (every angle zero, clamped into its angle limits: [`trunk_kinematics::reach::neutral_angles`]).
pub(crate) fn start_angles(
    robot: &trunk_kinematics::Robot,
    angles0: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<[f64; 3]>> {
    match angles0.filter(|a| !a.is_none()) {
        Some(a) => configuration(a, "angles0", robot.len()),
        None => Ok(trunk_kinematics::reach::neutral_angles(robot)),
    }
}

/// An optional tqdm progress bar, advanced once per chunk (from the thread that detached, with
/// the GIL taken back: `Py`, not `Bound`).
struct Progress(Option<Py<PyAny>>);

impl Progress {
    fn new(py: Python<'_>, enabled: bool, total: usize, unit: &str) -> PyResult<Self> {
        if !enabled {
            return Ok(Progress(None));
        }
        let tqdm = py.import("tqdm").map_err(|_| {
            PyImportError::new_err(
                "progress=True needs tqdm: pip install tqdm (or trunk-kinematics[progress])",
            )
        })?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("total", total)?;
        kwargs.set_item("unit", unit)?;
        kwargs.set_item("unit_scale", true)?;
        Ok(Progress(Some(
            tqdm.getattr("tqdm")?.call((), Some(&kwargs))?.unbind(),
        )))
    }

    /// After a chunk of `done` units: honour Ctrl-C, then advance the bar.
    fn advance(&self, py: Python<'_>, done: usize) -> PyResult<()> {
        py.check_signals()?;
        if let Some(bar) = &self.0 {
            bar.call_method1(py, "update", (done,))?;
        }
        Ok(())
    }

    fn close(self, py: Python<'_>) -> PyResult<()> {
        if let Some(bar) = self.0 {
            bar.call_method0(py, "close")?;
        }
        Ok(())
    }
}

/// The validated arguments of `Robot.solve_trajectory` and `Robot.solve_batch`.
struct Request {
    /// Goals in row-major order of their leading shape.
    goals: Vec<Vec3>,
    /// Directions, one per goal.
    directions: Option<Vec<Vec3>>,
    /// The leading shape of goals: `(T,)`, `(B,)` or `(B, T)`.
    lead: Vec<usize>,
    start: Vec<[f64; 3]>,
    options: SolveOptions,
    progress: bool,
}

impl Request {
    /// Convert and validate the arguments shared by the trajectory and batch entry points, in
    /// the order of their messages: `progress`, `goals` (of `ndim` dimensions), `directions`,
    /// `angles0`, then the solve options.
    #[allow(clippy::too_many_arguments)]
    fn parse(
        robot: &PyRobot,
        goals: &Bound<'_, PyAny>,
        angles0: Option<&Bound<'_, PyAny>>,
        directions: Option<&Bound<'_, PyAny>>,
        method: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
        tol: Option<&Bound<'_, PyAny>>,
        max_iter: Option<&Bound<'_, PyAny>>,
        progress: Option<&Bound<'_, PyAny>>,
        ndim: &[usize],
    ) -> PyResult<Request> {
        let progress = progress.map_or(Ok(false), |p| bool_arg(p, "progress"))?;
        let (goals, lead) = points(goals, "goals", ndim)?;
        let directions = match directions {
            None => None,
            Some(d) => {
                let (d, dl) = points(d, "directions", ndim)?;
                if dl != lead {
                    return Err(invalid(format!(
                        "directions: expected the shape of goals {}, got {}",
                        shape_text(&[lead.clone(), vec![3]].concat()),
                        shape_text(&[dl, vec![3]].concat())
                    )));
                }
                Some(d)
            }
        };
        let start = start_angles(&robot.inner, angles0)?;
        let options = options(method, None, obstacles, tol, max_iter)?;
        // Every goal and direction (range, zero directions) before any chunk is solved.
        guard(|| {
            trunk_kinematics::run::Runner::new(&robot.inner, &options).validate(
                &goals,
                directions.as_deref(),
                &start,
            )
        })?;
        Ok(Request {
            goals,
            directions,
            lead,
            start,
            options,
            progress,
        })
    }

    /// Solve into a new `Trajectory` of the request's leading shape for an `n`-link robot,
    /// with the GIL released: `work` calls the core with the output buffers and, between its
    /// pieces, `between(units solved)`, which takes the GIL back on that thread to honour
    /// Ctrl-C and advance the progress bar (of `total` units) and says whether to go on. An
    /// exception raised there (`KeyboardInterrupt`) is raised once the core has returned.
    #[allow(clippy::type_complexity)]
    fn solve_new(
        &self,
        py: Python<'_>,
        robot: &Arc<Robot>,
        what: &str,
        total: usize,
        unit: &str,
        work: impl FnOnce(
            TrajectoryOut<'_>,
            &mut (dyn FnMut(usize) -> ControlFlow<()> + Send),
        ) -> trunk_kinematics::Result<usize>
        + Send,
    ) -> PyResult<PyTrajectory> {
        let result = PyTrajectory::zeros(py, &self.lead, robot, what)?;
        let bar = Progress::new(py, self.progress, total, unit)?;
        result.fill(py, |out| {
            let mut stopped = None;
            let mut between = |done: usize| {
                Python::attach(|py| match bar.advance(py, done) {
                    Ok(()) => ControlFlow::Continue(()),
                    Err(e) => {
                        stopped = Some(e);
                        ControlFlow::Break(())
                    }
                })
            };
            detached(py, || work(out, &mut between))?;
            stopped.map_or(Ok(()), Err)
        })?;
        bar.close(py)?;
        Ok(result)
    }
}

/// The result of `Robot.solve`.
#[pyclass(name = "Solution", module = "trunk_kinematics", frozen)]
pub struct PySolution {
    inner: Solution,
    /// The default method's correction table, computed on first use from the robot, the
    /// start and the answer (`Robot::correction_table`): most callers read only the angles.
    deferred: Option<Deferred>,
}

/// What the correction table of a default-method solution is computed from, and the table.
struct Deferred {
    robot: Arc<Robot>,
    start: Vec<[f64; 3]>,
    table: std::sync::OnceLock<Vec<trunk_kinematics::Correction>>,
}

impl PySolution {
    /// The correction table (empty for the baselines).
    fn table(&self) -> PyResult<&[trunk_kinematics::Correction]> {
        let Some(d) = &self.deferred else {
            return Ok(&self.inner.corrections);
        };
        if let Some(table) = d.table.get() {
            return Ok(table);
        }
        let table = guard(|| {
            trunk_kinematics::ik::correction_table(&d.robot, &d.start, &self.inner.angles)
        })?;
        Ok(d.table.get_or_init(|| table))
    }
}

/// A correction table from its arrays: pairs `(fx, fy)`, sequence codes and rolls of `n`
/// links; empty when every code is 0 (no table: the Jacobian baselines), as
/// [`correction_table`] writes it.
fn table_from(
    pairs: &[f64],
    codes: &[f64],
    rolls: &[f64],
    name: &str,
) -> PyResult<Vec<Correction>> {
    if codes.iter().all(|&c| c == 0.0) {
        return Ok(Vec::new());
    }
    codes
        .iter()
        .zip(pairs.chunks_exact(2))
        .zip(rolls)
        .map(|((&code, pair), &roll)| {
            let sequence = (code.fract() == 0.0 && (0.0..=255.0).contains(&code))
                .then(|| Sequence::from_index(code as u8))
                .flatten()
                .ok_or_else(|| {
                    invalid(format!(
                        "{name}: sequence codes must be 1 or 2 (or all 0), got {code}"
                    ))
                })?;
            Ok(Correction {
                fx: pair[0],
                fy: pair[1],
                sequence,
                roll,
            })
        })
        .collect()
}

/// A solution of `n` links from the values of one step of the table's columns (`value` of a
/// column's name), its `within_limits` from its angles; a value that does not fit its column
/// is a `ValueError` naming `what` of the column (the correction table as a whole: `table`).
fn step_solution<'py>(
    n: usize,
    value: impl Fn(&str) -> PyResult<Bound<'py, PyAny>>,
    what: impl Fn(&'static str) -> &str,
    table: &str,
    within: impl FnOnce(&[[f64; 3]]) -> PyResult<bool>,
) -> PyResult<Solution> {
    let exact_of = |c: &'static str, shape: &[usize]| exact(&value(c)?, what(c), shape);
    let angles = exact_of("angles", &[n, 3])?.as_chunks::<3>().0.to_vec();
    let pairs = exact_of("corrections", &[n, 2])?;
    let codes = exact_of("sequences", &[n])?;
    let rolls = exact_of("rolls", &[n])?;
    let corrections = table_from(&pairs, &codes, &rolls, table)?;
    let error = float_arg(&value("error")?, what("error"))?;
    let iterations = count_arg(&value("iterations")?, what("iterations"))?;
    let status = status_from(
        float_arg(&value("status")?, what("status"))?,
        what("status"),
    )?;
    let within_limits = within(&angles)?;
    Ok(Solution {
        angles,
        corrections,
        error,
        iterations,
        status,
        within_limits,
    })
}

/// A status from its code, or a `ValueError` naming `name`.
fn status_from(code: f64, name: &str) -> PyResult<Status> {
    (code.fract() == 0.0 && (0.0..=255.0).contains(&code))
        .then(|| Status::from_code(code as u8))
        .flatten()
        .ok_or_else(|| invalid(format!("{name}: not a status code: {code}")))
}

#[pymethods]
impl PySolution {
    /// Activation angles, (n, 3).
    #[getter]
    fn angles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let a = &self.inner.angles;
        array(py, &flat_rows(a), &[a.len(), 3], "angles")
    }

    /// The correction angles of the paper's table from the start angles, (n, 2): fx, fy
    /// (radians) of each link, in the order of ``sequences``; NaN for the Jacobian baselines,
    /// which produce no table.
    #[getter]
    fn corrections<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.inner.angles.len();
        array(
            py,
            &correction_table(self.table()?, n).0,
            &[n, 2],
            "corrections",
        )
    }

    /// The axis sequence S of each link's correction, (n,): 1 = x then y, 2 = y then x; 0
    /// for the Jacobian baselines, which produce no table.
    #[getter]
    fn sequences<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<u8>>> {
        let n = self.inner.angles.len();
        array(py, &correction_table(self.table()?, n).1, &[n], "sequences")
    }

    /// The roll of each link (n,): the turn about its own line after the paper's correction
    /// (see the README); NaN for the Jacobian baselines, 0 for the paper's method.
    #[getter]
    fn rolls<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.inner.angles.len();
        let c = self.table()?;
        let v = if c.len() == n {
            c.iter().map(|c| c.roll).collect()
        } else {
            vec![f64::NAN; n]
        };
        array(py, &v, &[n], "rolls")
    }

    /// Measured error (a length): end-effector distance to the goal, plus the direction
    /// error.
    #[getter]
    fn error(&self) -> f64 {
        self.inner.error
    }

    /// Iterations used.
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations
    }

    /// How the solve ended, a ``Status`` (``str()`` is its lowercase name).
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::convert::status(py, self.inner.status)
    }

    /// Whether the angles and bends lie within the robot's limits.
    #[getter]
    fn within_limits(&self) -> bool {
        self.inner.within_limits
    }

    fn __repr__(&self) -> String {
        format!(
            "Solution(status={:?}, error={:e}, iterations={})",
            self.inner.status.as_str(),
            self.inner.error,
            self.inner.iterations
        )
    }

    /// Pickling and ``copy``: every number as it is (the correction table computed first).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let state = PyTuple::new(
            py,
            [
                this.angles(py)?.into_any(),
                this.corrections(py)?.into_any(),
                this.sequences(py)?.into_any(),
                this.rolls(py)?.into_any(),
                this.inner.error.into_pyobject(py)?.into_any(),
                this.inner.iterations.into_pyobject(py)?.into_any(),
                this.inner.status.code().into_pyobject(py)?.into_any(),
                PyBool::new(py, this.inner.within_limits)
                    .to_owned()
                    .into_any(),
            ],
        )?;
        let restore = py.get_type::<PySolution>().getattr("_from_state")?;
        PyTuple::new(py, [restore, PyTuple::new(py, [state])?.into_any()])
    }

    /// A solution from the state of ``__reduce__`` (unpickling).
    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        let name = "Solution state";
        let items = crate::convert::state_items(state, name, COLUMN_COUNT + 1)?;
        let item = |column: &str| Ok(items[column_index(column)].clone());
        let n = f64_array(&items[column_index("angles")], name)?
            .shape()
            .first()
            .copied()
            .unwrap_or(0);
        let within = &items[COLUMN_COUNT];
        let inner = step_solution(n, item, |_| name, name, |_| bool_arg(within, name))?;
        Ok(PySolution {
            inner,
            deferred: None,
        })
    }
}

/// The class `trunk_kinematics._status.StatusArray`, looked up once.
pub(crate) fn status_array_class(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static CLASS: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    CLASS
        .get_or_try_init(py, || {
            PyResult::Ok(
                py.import("trunk_kinematics._status")?
                    .getattr("StatusArray")?
                    .unbind(),
            )
        })
        .map(|c| c.bind(py))
}

/// The result of `Robot.solve_trajectory` / `Robot.solve_batch`: arrays, created once.
///
/// ``angles`` (..., n, 3), ``corrections`` (..., n, 2) (fx, fy from the previous step; NaN for
/// the Jacobian baselines), ``sequences`` (..., n) uint8 (their axis sequence S: 1 = x then y,
/// 2 = y then x; 0 for the baselines), ``rolls`` (..., n) (the roll after each correction),
/// ``error`` (...,), ``iterations`` (...,) uint32 and ``status`` (...,), a ``StatusArray`` of
/// the codes of ``trunk_kinematics.Status`` (0 converged, 1 unreachable, 2 max_iter, 3
/// blocked, 4 outside_limits) that compares with names and members alike
/// (``traj.status == "converged"``, ``traj.status == tk.Status.CONVERGED``); ``converged`` is
/// that mask. ``...`` is (T,), (B,) or (B, T).
///
/// A trajectory is a sequence of its steps: ``len(traj)``, ``traj[k]`` (a ``Solution``, for a
/// (T,) or (B,) result; row ``k``, a ``Trajectory`` of (T,), for a (B, T) one), ``traj[a:b]``
/// and masks (a ``Trajectory``), ``for step in traj``. It pickles and copies exactly.
#[pyclass(name = "Trajectory", module = "trunk_kinematics", frozen)]
pub struct PyTrajectory {
    /// The robot the trajectory was solved for (for ``within_limits`` of its steps).
    robot: Arc<Robot>,
    /// The table's arrays, one per column of [`COLUMNS`] and in its order, each of its
    /// column's dtype and of shape (..., step shape); the status viewed as a ``StatusArray``.
    /// Python reads them as the attributes of their columns' names ([`column_getters`]).
    columns: [Py<PyUntypedArray>; COLUMN_COUNT],
    /// The feed depth of every step, (...,), of a trajectory of ``Robot.follow_the_leader``
    /// (the base at (0, 0, depth - total_length)); ``None`` for the others.
    #[pyo3(get)]
    depths: Option<Py<PyArrayDyn<f64>>>,
    /// Every link end's distance from its place at every step, (..., n), of a trajectory of
    /// ``Robot.follow_the_leader`` (past the port: its place on the path; behind it: on the -z
    /// axis; past the end of a path too short: the nearest point of the path); ``error`` is
    /// their largest. ``None`` for the others.
    #[pyo3(get)]
    distances: Option<Py<PyArrayDyn<f64>>>,
}

/// The position of the column `name` in [`COLUMNS`].
fn column_index(name: &str) -> usize {
    COLUMNS
        .iter()
        .position(|c| c.name == name)
        .expect("a column of the table")
}

/// The Python docstring of a column's attribute: what it holds (the lines of the core's
/// description), then its shape and dtype.
fn column_doc(column: &Column) -> String {
    let mut shape = vec!["...".to_string()];
    shape.extend(column.per_link.then(|| "n".to_string()));
    shape.extend(column.row.iter().map(usize::to_string));
    let shape = match shape.len() {
        1 => "(...,)".to_string(),
        _ => format!("({})", shape.join(", ")),
    };
    let mut lines: Vec<String> = column.doc.lines().map(|l| l.trim().to_string()).collect();
    lines.push(format!("Shape {shape}, dtype {}.", column.element.name()));
    if column.name == "status" {
        lines.push("A ``StatusArray`` that compares with names and members".into());
        lines.push("(``traj.status == \"converged\"``); an element is a ``Status``.".into());
    }
    lines.join("\n")
}

/// Add to the class `Trajectory` a read-only attribute per column of [`COLUMNS`], of the
/// column's name, that gives its array.
pub(crate) fn column_getters(class: &Bound<'_, PyAny>) -> PyResult<()> {
    let py = class.py();
    let property = py.import("builtins")?.getattr("property")?;
    for (k, column) in COLUMNS.iter().enumerate() {
        let get = pyo3::types::PyCFunction::new_closure(
            py,
            None,
            None,
            move |args: &Bound<'_, PyTuple>, _| -> PyResult<Py<PyAny>> {
                let this = args.get_item(0)?;
                let this = this
                    .cast::<PyTrajectory>()
                    .map_err(|_| invalid("expected a Trajectory"))?;
                Ok(this.get().columns[k].clone_ref(args.py()).into_any())
            },
        )?;
        let doc = column_doc(column);
        class.setattr(
            column.name,
            property.call1((get, py.None(), py.None(), doc))?,
        )?;
    }
    Ok(())
}

#[pymethods]
impl PyTrajectory {
    /// The status names by code, ``STATUS_NAMES``: ``status_names[code] ==
    /// str(tk.Status(code))``.
    #[getter]
    fn status_names(&self) -> Vec<&'static str> {
        STATUS_NAMES.to_vec()
    }

    /// Which steps converged, (...,) bool: ``status == "converged"``.
    #[getter]
    fn converged<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<bool>>> {
        let status = self.status(py)?;
        let codes = crate::convert::readonly(&status, "status")?;
        let v: Vec<bool> = codes.as_array().iter().map(|&c| c == 0).collect();
        array(py, &v, status.shape(), "converged")
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.column(py, "error")
            .shape()
            .first()
            .copied()
            .unwrap_or(0)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let status = self.status(py)?;
        let codes = crate::convert::readonly(&status, "status")?;
        let mut counts = [0usize; 256];
        for &c in codes.as_array().iter() {
            counts[usize::from(c)] += 1;
        }
        let total = codes.len();
        let mut parts = vec![format!("converged={} of {total}", counts[0])];
        for (code, name) in STATUS_NAMES.iter().enumerate().skip(1) {
            if counts[code] > 0 {
                parts.push(format!("{name}={}", counts[code]));
            }
        }
        Ok(format!(
            "Trajectory(shape={}, n={}, {})",
            shape_text(status.shape()),
            self.robot.len(),
            parts.join(", ")
        ))
    }

    /// A step (``traj[k]``: a ``Solution`` of a (T,) or (B,) result, a ``Trajectory`` row of a
    /// (B, T) one) or several (a slice, an index array or a mask: a ``Trajectory`` of copies),
    /// indexing the steps' axes as numpy does; an index out of range raises ``IndexError``.
    fn __getitem__<'py>(&self, py: Python<'py>, key: &Bound<'py, PyAny>) -> PyResult<Py<PyAny>> {
        let parts = key
            .cast::<PyTuple>()
            .map(|t| t.iter().collect::<Vec<_>>())
            .unwrap_or_else(|_| vec![key.clone()]);
        let ellipsis = py.Ellipsis();
        if parts.iter().any(|k| k.is_none() || k.is(&ellipsis)) {
            return Err(PyIndexError::new_err(
                "Trajectory indices: integers, slices, index arrays or masks of the steps' axes \
                 (not ... or None)",
            ));
        }
        // The steps' axes first: an index into another axis, or out of range, is numpy's
        // IndexError here.
        let error = self.column(py, "error").get_item(key)?;
        let numpy = py.import("numpy")?;
        if error.is_instance(&numpy.getattr("ndarray")?)? {
            let copy = |a: &Bound<'py, PyAny>| -> PyResult<Bound<'py, PyAny>> {
                a.get_item(key)?.call_method0("copy")
            };
            let copies = self
                .columns
                .iter()
                .map(|c| copy(c.bind(py).as_any()))
                .collect::<PyResult<Vec<_>>>()?;
            let part = PyTrajectory::from_arrays(py, Arc::clone(&self.robot), copies)?;
            let part = match (&self.depths, &self.distances) {
                (Some(d), Some(e)) => part.with_feed(
                    copy(d.bind(py).as_any())?
                        .cast_into::<PyArrayDyn<f64>>()?
                        .unbind(),
                    copy(e.bind(py).as_any())?
                        .cast_into::<PyArrayDyn<f64>>()?
                        .unbind(),
                ),
                _ => part,
            };
            return Ok(Bound::new(py, part)?.into_any().unbind());
        }
        let n = self.robot.len();
        let step = |name: &str| self.column(py, name).get_item(key);
        let within = |angles: &[[f64; 3]]| {
            guard(|| trunk_kinematics::ik::within_limits(&self.robot, angles))
        };
        let solution = PySolution {
            inner: step_solution(n, step, |c| c, "Trajectory", within)?,
            deferred: None,
        };
        Ok(Bound::new(py, solution)?.into_any().unbind())
    }

    /// The steps in order (``traj[0]``, ``traj[1]``, ...).
    fn __iter__(slf: &Bound<'_, Self>) -> PyTrajectoryIter {
        PyTrajectoryIter {
            trajectory: slf.clone().unbind(),
            next: std::sync::atomic::AtomicUsize::new(0),
        }
    }

    /// Pickling and ``copy``: the robot (as its description) and every array as it is.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let robot = Bound::new(py, PyRobot::from_robot((*this.robot).clone()))?;
        let ndarray = py.import("numpy")?.getattr("ndarray")?;
        let mut args = vec![robot.into_any()];
        for (column, array) in COLUMNS.iter().zip(&this.columns) {
            let array = array.bind(py).clone().into_any();
            args.push(match column.name {
                // (Pickled as a plain array; restored as a `StatusArray`.)
                "status" => array.call_method1("view", (&ndarray,))?,
                _ => array,
            });
        }
        for feed in [&this.depths, &this.distances] {
            args.push(match feed {
                Some(d) => d.bind(py).clone().into_any(),
                None => py.None().into_bound(py),
            });
        }
        let args = PyTuple::new(py, args)?;
        let restore = py.get_type::<PyTrajectory>().getattr("_from_arrays")?;
        PyTuple::new(py, [restore, args.into_any()])
    }

    /// A trajectory of ``robot`` from its arrays (unpickling): one per column, in the order of
    /// ``__reduce__``, then the depths and the distances (both or neither, ``None``); shapes
    /// and dtypes checked, the arrays copied.
    #[staticmethod]
    #[pyo3(signature = (robot, *arrays))]
    fn _from_arrays<'py>(
        py: Python<'py>,
        robot: &Bound<'py, PyAny>,
        arrays: &Bound<'py, PyTuple>,
    ) -> PyResult<Self> {
        let robot = robot
            .cast::<PyRobot>()
            .map_err(|_| invalid("robot: expected a Robot"))?;
        if !(COLUMN_COUNT..=COLUMN_COUNT + 2).contains(&arrays.len()) {
            return Err(invalid(format!(
                "Trajectory state: expected the {COLUMN_COUNT} arrays of its columns, the \
                 depths and the distances, got {} items",
                arrays.len()
            )));
        }
        let copy = |a: &Bound<'py, PyAny>| a.call_method0("copy");
        let copies = arrays
            .iter()
            .take(COLUMN_COUNT)
            .map(|a| copy(&a))
            .collect::<PyResult<Vec<_>>>()?;
        let trajectory = PyTrajectory::from_arrays(py, Arc::clone(&robot.get().inner), copies)?;
        let feed = |k: usize| {
            arrays
                .get_item(COLUMN_COUNT + k)
                .ok()
                .filter(|a| !a.is_none())
        };
        Ok(match (feed(0), feed(1)) {
            (Some(d), Some(e)) => {
                let float = |a: &Bound<'py, PyAny>, name: &str| {
                    copy(a)?
                        .cast_into::<PyArrayDyn<f64>>()
                        .map_err(|_| invalid(format!("{name}: expected a float64 numpy array")))
                };
                let (d, e) = (float(&d, "depths")?, float(&e, "distances")?);
                let lead = trajectory.column(py, "error").shape().to_vec();
                if d.shape() != lead.as_slice() {
                    return Err(invalid("depths: expected one depth per step"));
                }
                let per_link: Vec<usize> = lead
                    .iter()
                    .chain([&trajectory.robot.len()])
                    .copied()
                    .collect();
                if e.shape() != per_link.as_slice() {
                    return Err(invalid(
                        "distances: expected one distance per step and link",
                    ));
                }
                trajectory.with_feed(d.unbind(), e.unbind())
            }
            (None, None) => trajectory,
            _ => return Err(invalid("depths and distances: give both or neither")),
        })
    }
}

/// The iterator of a trajectory's steps.
#[pyclass(name = "TrajectoryIterator", module = "trunk_kinematics", frozen)]
pub struct PyTrajectoryIter {
    trajectory: Py<PyTrajectory>,
    next: std::sync::atomic::AtomicUsize,
}

#[pymethods]
impl PyTrajectoryIter {
    fn __iter__<'py>(slf: &Bound<'py, Self>) -> Bound<'py, Self> {
        slf.clone()
    }

    fn __next__(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        let trajectory = self.trajectory.bind(py).get();
        let k = self.next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        if k >= trajectory.__len__(py) {
            return Ok(None);
        }
        trajectory
            .__getitem__(py, k.into_pyobject(py)?.as_any())
            .map(Some)
    }
}

impl PyTrajectory {
    /// The array of the column `name`.
    fn column<'py>(&self, py: Python<'py>, name: &str) -> &Bound<'py, PyUntypedArray> {
        self.columns[column_index(name)].bind(py)
    }

    /// The status codes.
    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<u8>>> {
        Ok(self.column(py, "status").cast::<PyArrayDyn<u8>>()?.clone())
    }

    /// A trajectory of `robot` from the arrays of its columns (in the order of [`COLUMNS`]),
    /// the status viewed as a `StatusArray`.
    fn new(
        py: Python<'_>,
        robot: Arc<Robot>,
        columns: Vec<Bound<'_, PyUntypedArray>>,
    ) -> PyResult<PyTrajectory> {
        let mut columns = columns;
        let status = &mut columns[column_index("status")];
        *status = status
            .call_method1("view", (status_array_class(py)?,))?
            .cast_into::<PyUntypedArray>()?;
        let columns: Vec<Py<PyUntypedArray>> = columns.into_iter().map(Bound::unbind).collect();
        Ok(PyTrajectory {
            robot,
            columns: columns
                .try_into()
                .map_err(|_| invalid("Trajectory: the arrays of its columns"))?,
            depths: None,
            distances: None,
        })
    }

    /// Output arrays of leading shape `lead` for `robot`, zeros, created once by numpy and
    /// filled in place: numpy backs large arrays with huge pages where the kernel offers them,
    /// so their first touch, inside the solve, costs less than the pages of a plain allocation.
    pub(crate) fn zeros(
        py: Python<'_>,
        lead: &[usize],
        robot: &Arc<Robot>,
        what: &str,
    ) -> PyResult<PyTrajectory> {
        let n = robot.len();
        let columns = COLUMNS
            .iter()
            .map(|c| {
                let shape: Vec<usize> = lead.iter().copied().chain(c.step_shape(n)).collect();
                zeros_of(py, c.element, &shape, what)
            })
            .collect::<PyResult<Vec<_>>>()?;
        PyTrajectory::new(py, Arc::clone(robot), columns)
    }

    /// The same trajectory with the feed depths of its steps (`depths` of its leading shape)
    /// and its link ends' distances from their places (that shape and `n`).
    pub(crate) fn with_feed(
        self,
        depths: Py<PyArrayDyn<f64>>,
        distances: Py<PyArrayDyn<f64>>,
    ) -> PyTrajectory {
        PyTrajectory {
            depths: Some(depths),
            distances: Some(distances),
            ..self
        }
    }

    /// A trajectory of `robot` from arrays, one per column of [`COLUMNS`] in its order: each of
    /// its column's dtype, their shapes those of one leading shape (that of the first column
    /// of one number a step, the error) for the robot's links.
    fn from_arrays<'py>(
        py: Python<'py>,
        robot: Arc<Robot>,
        arrays: Vec<Bound<'py, PyAny>>,
    ) -> PyResult<PyTrajectory> {
        let n = robot.len();
        let lead_at = COLUMNS
            .iter()
            .position(|c| c.step_shape(n).is_empty())
            .expect("a column of one number a step");
        let first = &COLUMNS[lead_at];
        let lead = of_element(arrays[lead_at].clone(), first.element, first.name)?
            .shape()
            .to_vec();
        let columns = COLUMNS
            .iter()
            .zip(arrays)
            .map(|(c, a)| {
                let a = of_element(a, c.element, c.name)?;
                let want: Vec<usize> = lead.iter().copied().chain(c.step_shape(n)).collect();
                if a.shape() != want.as_slice() {
                    return Err(invalid(format!(
                        "{}: expected shape {}, got {}",
                        c.name,
                        shape_text(&want),
                        shape_text(a.shape())
                    )));
                }
                Ok(a)
            })
            .collect::<PyResult<Vec<_>>>()?;
        PyTrajectory::new(py, robot, columns)
    }

    /// The arrays as the core's output buffers, for `fill` (with the GIL released inside it
    /// if it likes: the arrays are new, no Python code sees them yet).
    pub(crate) fn fill(
        &self,
        py: Python<'_>,
        fill: impl FnOnce(TrajectoryOut<'_>) -> PyResult<()>,
    ) -> PyResult<()> {
        let what = "Trajectory";
        let mut writing = COLUMNS
            .iter()
            .zip(&self.columns)
            .map(|(c, a)| Writing::new(a.bind(py), c.element, what))
            .collect::<PyResult<Vec<_>>>()?;
        let columns = writing
            .iter_mut()
            .map(|w| w.column(what))
            .collect::<PyResult<Vec<_>>>()?;
        let columns = columns
            .try_into()
            .map_err(|_| invalid(format!("{what}: the arrays of its columns")))?;
        fill(TrajectoryOut::from_columns(columns).map_err(to_py)?)
    }
}

#[pymethods]
impl PyRobot {
    /// Inverse kinematics for an end-effector ``goal`` (3,) from activation angles ``angles0``
    /// (n, 3) or flat (3n,); by default the neutral start, every angle 0 (clamped into its
    /// angle limits). ``method``: "geometric" (the backbone of least bending, then every link
    /// turned onto it with its roll chosen; default), "paper" (FABRIK and the paper's step,
    /// which carries each roll along), "rm" (pseudo-inverse resolved motion) or "dls" (damped
    /// least squares). ``direction`` (3,): the last link's kinematic line must point that way.
    /// ``obstacles`` (k, 4): spheres (centre xyz, radius) no link may enter. ``tol`` defaults
    /// to 1e-9 of the total length. An unreachable goal is a status, not an exception.
    #[pyo3(
        signature = (goal, angles0=None, method=None, direction=None, obstacles=None, tol=None, max_iter=None),
        text_signature = "($self, goal, angles0=None, method='geometric', direction=None, obstacles=None, tol=None, max_iter=None)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        goal: &Bound<'_, PyAny>,
        angles0: Option<&Bound<'_, PyAny>>,
        method: Option<&Bound<'_, PyAny>>,
        direction: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
        tol: Option<&Bound<'_, PyAny>>,
        max_iter: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PySolution> {
        let goal = Vec3::from(vec3(goal, "goal")?);
        let start = start_angles(&self.inner, angles0)?;
        let opts = options(method, direction, obstacles, tol, max_iter)?;
        let sol =
            guard(|| self.with_solver(|s| s.solve_without_table(&goal, &start, &opts).cloned()))?;
        let deferred = (opts.method == Method::Geometric).then(|| Deferred {
            robot: Arc::clone(&self.inner),
            start,
            table: std::sync::OnceLock::new(),
        });
        Ok(PySolution {
            inner: sol,
            deferred,
        })
    }

    /// Solve a trajectory of ``goals`` (T, 3), each step warm-started from the previous
    /// solution (the first from ``angles0``, (n, 3) or flat (3n,), by default the neutral start
    /// of ``solve``); ``directions`` (T, 3) optional. Returns a
    /// ``Trajectory`` of arrays. A step that fails is reported in ``status`` and the next
    /// starts from the configuration it returned. ``progress=True`` shows a tqdm bar; Ctrl-C
    /// interrupts between chunks with ``KeyboardInterrupt``.
    #[pyo3(
        signature = (goals, angles0=None, directions=None, *, method=None, obstacles=None, tol=None, max_iter=None, progress=None),
        text_signature = "($self, goals, angles0=None, directions=None, *, method='geometric', obstacles=None, tol=None, max_iter=None, progress=False)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn solve_trajectory(
        &self,
        py: Python<'_>,
        goals: &Bound<'_, PyAny>,
        angles0: Option<&Bound<'_, PyAny>>,
        directions: Option<&Bound<'_, PyAny>>,
        method: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
        tol: Option<&Bound<'_, PyAny>>,
        max_iter: Option<&Bound<'_, PyAny>>,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyTrajectory> {
        let req = Request::parse(
            self,
            goals,
            angles0,
            directions,
            method,
            obstacles,
            tol,
            max_iter,
            progress,
            &[2],
        )?;
        let robot = &self.inner;
        req.solve_new(
            py,
            robot,
            "solve_trajectory",
            req.goals.len(),
            "step",
            |out, between| {
                let (goals, dirs) = (&req.goals, req.directions.as_deref());
                trunk_kinematics::run::Runner::new(robot, &req.options).trajectory_into(
                    goals,
                    dirs,
                    &req.start,
                    out,
                    |piece| between(piece.len()),
                )
            },
        )
    }

    /// Solve independent problems in parallel (GIL released, results identical whatever the
    /// number of threads): ``goals`` (B, 3) are B problems from ``angles0`` (by default the
    /// neutral start of ``solve``); (B, T, 3) are B
    /// trajectories of T warm-started steps, each from ``angles0`` (long ones side by side, a
    /// range of steps at a time; the progress bar counts their steps). ``directions`` has the
    /// shape of ``goals``. Returns a ``Trajectory`` of arrays with leading shape (B,) or (B, T).
    #[pyo3(
        signature = (goals, angles0=None, directions=None, *, method=None, obstacles=None, tol=None, max_iter=None, progress=None),
        text_signature = "($self, goals, angles0=None, directions=None, *, method='geometric', obstacles=None, tol=None, max_iter=None, progress=False)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn solve_batch(
        &self,
        py: Python<'_>,
        goals: &Bound<'_, PyAny>,
        angles0: Option<&Bound<'_, PyAny>>,
        directions: Option<&Bound<'_, PyAny>>,
        method: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
        tol: Option<&Bound<'_, PyAny>>,
        max_iter: Option<&Bound<'_, PyAny>>,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyTrajectory> {
        let req = Request::parse(
            self,
            goals,
            angles0,
            directions,
            method,
            obstacles,
            tol,
            max_iter,
            progress,
            &[2, 3],
        )?;
        let robot = &self.inner;
        let steps = if req.lead.len() == 2 { req.lead[1] } else { 1 };
        let problems = req.goals.len() / steps.max(1);
        let (unit, total) = if steps > 1 {
            ("step", req.goals.len())
        } else {
            ("problem", problems)
        };
        req.solve_new(py, robot, "solve_batch", total, unit, |out, between| {
            let dirs = req.directions.as_deref();
            trunk_kinematics::run::Runner::new(robot, &req.options).trajectories_into(
                &req.goals,
                steps,
                dirs,
                &req.start,
                out,
                |part: &BatchPart| between(part.trajectories.len() * part.steps.len()),
            )
        })
    }
}

/// The smooth test path of trajectories: ``steps`` goals, an array (steps, 3), on two turns of
/// a helix about the base z axis for a chain of total length ``reach`` (``robot.total_length``;
/// ``n`` for ``n`` unit links). Goal k is at s = k / (steps - 1) (``numpy.linspace(0, 1,
/// steps)``: both ends included; s = 0 for one goal), angle a = 4 pi s, at
/// (0.35 reach cos a, 0.35 reach sin a, reach (0.45 + 0.2 s)): every goal lies at 57 % to 74 %
/// of ``reach`` from the base. ``reach`` must be positive and at most 1e150 and ``steps`` a
/// non-negative integer of at most 1e8, else ``ValueError``.
#[pyfunction]
#[pyo3(signature = (reach, steps))]
pub fn helix<'py>(
    py: Python<'py>,
    reach: &Bound<'py, PyAny>,
    steps: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let reach = float_arg(reach, "reach")?;
    let steps = count_arg(steps, "steps")?;
    // The arguments checked before the result is allocated.
    guard(|| trunk_kinematics::data::check_helix(reach, steps))?;
    let out = zeros::<f64>(py, &[steps, 3], "helix")?;
    let mut target = readwrite(&out, "helix")?;
    let points: &mut [Vec3] = bytemuck::cast_slice_mut(
        target
            .as_slice_mut()
            .map_err(|e| invalid(format!("helix: {e}")))?,
    );
    detached(py, || trunk_kinematics::data::helix_into(reach, points))?;
    drop(target);
    Ok(out)
}

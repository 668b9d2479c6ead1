//! End-effector IK from Python: `Robot.solve` (one goal), `Robot.solve_trajectory`
//! (warm-started steps) and `Robot.solve_batch` (independent problems or trajectories, in
//! parallel), and `helix` (the smooth test path of trajectories). Inputs are validated whole before anything is computed; the work runs with the
//! GIL released, in chunks between which Ctrl-C is honoured and an optional progress bar
//! (tqdm) advances.

use std::ops::ControlFlow;

use numpy::{PyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyImportError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use trunk_kinematics::{
    BatchPart, Method, STATUS_NAMES, Solution, SolveOptions, Sphere, TrajectoryOut, Vec3,
};

use crate::convert::{
    array, bool_arg, check_finite, choice_arg, correction_table, count_arg, f64_array, finite,
    flat_rows, float_arg, opt_count_arg, opt_float_arg, readwrite, rows3, values, vec3, zeros,
};
use crate::errors::{detached, guard, invalid};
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
        Some(o) => finite(o, "obstacles", &[None, Some(4)], |v| {
            v.chunks_exact(4)
                .map(|c| Sphere::new(Vec3::new(c[0], c[1], c[2]), c[3]))
                .collect()
        })?,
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
            "{name}: expected shape {want}, got {shape:?}"
        )));
    }
    let v = values(&array, name)?;
    check_finite(&v, &shape, name)?;
    let mut pts = crate::convert::fallible_vec(name, v.len() / 3)?;
    pts.extend(v.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])));
    Ok((pts, shape[..shape.len() - 1].to_vec()))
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
        angles0: &Bound<'_, PyAny>,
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
                        "directions: expected the shape of goals {:?}, got {:?}",
                        [lead.clone(), vec![3]].concat(),
                        [dl, vec![3]].concat()
                    )));
                }
                Some(d)
            }
        };
        let start = rows3(angles0, "angles0", Some(robot.inner.len()))?;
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
        n: usize,
        what: &str,
        total: usize,
        unit: &str,
        work: impl FnOnce(
            TrajectoryOut<'_>,
            &mut (dyn FnMut(usize) -> ControlFlow<()> + Send),
        ) -> trunk_kinematics::Result<usize>
        + Send,
    ) -> PyResult<PyTrajectory> {
        let result = PyTrajectory::zeros(py, &self.lead, n, what)?;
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
    robot: std::sync::Arc<trunk_kinematics::Robot>,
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
            trunk_kinematics::ik::solve::correction_table(&d.robot, &d.start, &self.inner.angles)
        })?;
        Ok(d.table.get_or_init(|| table))
    }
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

    /// The axis sequence S of each link's correction, (n,) uint8: 1 = x then y, 2 = y then x;
    /// 0 for the Jacobian baselines, which produce no table.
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

    /// Measured error (a length): end-effector distance to the goal, plus the direction error.
    #[getter]
    fn error(&self) -> f64 {
        self.inner.error
    }

    /// Iterations used.
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations
    }

    /// How the solve ended: a ``trunk_kinematics.Status`` (an ``IntEnum``: CONVERGED,
    /// UNREACHABLE, MAX_ITER, BLOCKED or OUTSIDE_LIMITS, codes 0 to 4), whose ``str()`` is the
    /// lowercase name ("converged", ...) and which also compares equal to that name.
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
}

/// The result of `Robot.solve_trajectory` / `Robot.solve_batch`: arrays, created once.
///
/// ``angles`` (..., n, 3), ``corrections`` (..., n, 2) (fx, fy from the previous step; NaN for
/// the Jacobian baselines), ``sequences`` (..., n) uint8 (their axis sequence S: 1 = x then y,
/// 2 = y then x; 0 for the baselines), ``rolls`` (..., n) (the roll after each correction),
/// ``error`` (...,), ``iterations`` (...,) uint32 and ``status`` (...,) uint8, the codes of
/// ``trunk_kinematics.Status`` (0 converged, 1 unreachable, 2 max_iter, 3 blocked, 4
/// outside_limits: ``tk.Status(code)`` is the member, ``STATUS_NAMES[code]`` its name; the
/// array compares with a member, ``traj.status == tk.Status.CONVERGED``); ``...`` is (T,), (B,)
/// or (B, T).
#[pyclass(name = "Trajectory", module = "trunk_kinematics", frozen)]
pub struct PyTrajectory {
    /// Activation angles of every step, (..., n, 3).
    #[pyo3(get)]
    angles: Py<PyArrayDyn<f64>>,
    /// The correction angles fx, fy of every link from the previous step, (..., n, 2); NaN for
    /// the Jacobian baselines, which produce no table.
    #[pyo3(get)]
    corrections: Py<PyArrayDyn<f64>>,
    /// The axis sequence S of every correction, (..., n) uint8: 1 = x then y, 2 = y then x; 0
    /// for the Jacobian baselines.
    #[pyo3(get)]
    sequences: Py<PyArrayDyn<u8>>,
    /// The roll of every link after its correction, (..., n); NaN for the Jacobian baselines.
    #[pyo3(get)]
    rolls: Py<PyArrayDyn<f64>>,
    /// Measured error of every step (a length), (...,).
    #[pyo3(get)]
    error: Py<PyArrayDyn<f64>>,
    /// Iterations of every step, (...,) uint32.
    #[pyo3(get)]
    iterations: Py<PyArrayDyn<u32>>,
    /// Status code of every step, (...,) uint8: the codes of ``trunk_kinematics.Status``
    /// (``tk.Status(code)``, ``STATUS_NAMES[code]``).
    #[pyo3(get)]
    status: Py<PyArrayDyn<u8>>,
}

#[pymethods]
impl PyTrajectory {
    /// The status names by code, ``STATUS_NAMES``: ``status_names[code] ==
    /// str(tk.Status(code))``.
    #[getter]
    fn status_names(&self) -> Vec<&'static str> {
        STATUS_NAMES.to_vec()
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.error.bind(py).shape().first().copied().unwrap_or(0)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!("Trajectory(shape={:?})", self.error.bind(py).shape())
    }
}

impl PyTrajectory {
    /// Output arrays of leading shape `lead` for `n` links, zeros, created once by numpy and
    /// filled in place: numpy backs large arrays with huge pages where the kernel offers them,
    /// so their first touch, inside the solve, costs about half of what the pages of a plain
    /// allocation did (a 100,000-step six-link trajectory: 5.3 against 12.1 ms).
    fn zeros(py: Python<'_>, lead: &[usize], n: usize, what: &str) -> PyResult<PyTrajectory> {
        let shape = |tail: &[usize]| -> Vec<usize> { lead.iter().chain(tail).copied().collect() };
        Ok(PyTrajectory {
            angles: zeros(py, &shape(&[n, 3]), what)?.unbind(),
            corrections: zeros(py, &shape(&[n, 2]), what)?.unbind(),
            sequences: zeros(py, &shape(&[n]), what)?.unbind(),
            rolls: zeros(py, &shape(&[n]), what)?.unbind(),
            error: zeros(py, lead, what)?.unbind(),
            iterations: zeros(py, lead, what)?.unbind(),
            status: zeros(py, lead, what)?.unbind(),
        })
    }

    /// The arrays as the core's output buffers, for `fill` (with the GIL released inside it
    /// if it likes: the arrays are new, no Python code sees them yet).
    fn fill(
        &self,
        py: Python<'_>,
        fill: impl FnOnce(TrajectoryOut<'_>) -> PyResult<()>,
    ) -> PyResult<()> {
        let what = "Trajectory";
        let (mut angles, mut corrections, mut sequences, mut rolls) = (
            readwrite(self.angles.bind(py), what)?,
            readwrite(self.corrections.bind(py), what)?,
            readwrite(self.sequences.bind(py), what)?,
            readwrite(self.rolls.bind(py), what)?,
        );
        let (mut error, mut iterations, mut status) = (
            readwrite(self.error.bind(py), what)?,
            readwrite(self.iterations.bind(py), what)?,
            readwrite(self.status.bind(py), what)?,
        );
        let contiguous = |e| invalid(format!("{what}: {e}"));
        fill(TrajectoryOut {
            angles: angles.as_slice_mut().map_err(contiguous)?.as_chunks_mut().0,
            corrections: corrections
                .as_slice_mut()
                .map_err(contiguous)?
                .as_chunks_mut()
                .0,
            sequences: sequences.as_slice_mut().map_err(contiguous)?,
            rolls: rolls.as_slice_mut().map_err(contiguous)?,
            error: error.as_slice_mut().map_err(contiguous)?,
            iterations: iterations.as_slice_mut().map_err(contiguous)?,
            status: status.as_slice_mut().map_err(contiguous)?,
        })
    }
}

#[pymethods]
impl PyRobot {
    /// Inverse kinematics for an end-effector ``goal`` (3,) from activation angles ``angles0``
    /// (n, 3). ``method``: "geometric" (the backbone of least bending, then every link turned
    /// onto it with its roll chosen; default), "paper" (FABRIK and the paper's step, which
    /// carries each roll along), "rm" (pseudo-inverse resolved motion) or "dls" (damped least
    /// squares). ``direction`` (3,):
    /// the last link's kinematic line must point that way. ``obstacles`` (k, 4): spheres
    /// (centre xyz, radius) no link may enter. ``tol`` defaults to 1e-9 of the total length.
    /// An unreachable goal is a status, not an exception.
    #[pyo3(
        signature = (goal, angles0, method=None, direction=None, obstacles=None, tol=None, max_iter=None),
        text_signature = "($self, goal, angles0, method='geometric', direction=None, obstacles=None, tol=None, max_iter=None)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        goal: &Bound<'_, PyAny>,
        angles0: &Bound<'_, PyAny>,
        method: Option<&Bound<'_, PyAny>>,
        direction: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
        tol: Option<&Bound<'_, PyAny>>,
        max_iter: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PySolution> {
        let goal = Vec3::from(vec3(goal, "goal")?);
        let start = rows3(angles0, "angles0", Some(self.inner.len()))?;
        let opts = options(method, direction, obstacles, tol, max_iter)?;
        let sol =
            guard(|| self.with_solver(|s| s.solve_without_table(&goal, &start, &opts).cloned()))?;
        let deferred = (opts.method == Method::Geometric).then(|| Deferred {
            robot: std::sync::Arc::clone(&self.inner),
            start,
            table: std::sync::OnceLock::new(),
        });
        Ok(PySolution {
            inner: sol,
            deferred,
        })
    }

    /// Solve a trajectory of ``goals`` (T, 3), each step warm-started from the previous
    /// solution (the first from ``angles0``); ``directions`` (T, 3) optional. Returns a
    /// ``Trajectory`` of arrays. A step that fails is reported in ``status`` and the next
    /// starts from the configuration it returned. ``progress=True`` shows a tqdm bar; Ctrl-C
    /// interrupts between chunks with ``KeyboardInterrupt``.
    #[pyo3(
        signature = (goals, angles0, directions=None, *, method=None, obstacles=None, tol=None, max_iter=None, progress=None),
        text_signature = "($self, goals, angles0, directions=None, *, method='geometric', obstacles=None, tol=None, max_iter=None, progress=False)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn solve_trajectory(
        &self,
        py: Python<'_>,
        goals: &Bound<'_, PyAny>,
        angles0: &Bound<'_, PyAny>,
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
            robot.len(),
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
    /// number of threads): ``goals`` (B, 3) are B problems from ``angles0``; (B, T, 3) are B
    /// trajectories of T warm-started steps, each from ``angles0`` (long ones side by side, a
    /// range of steps at a time; the progress bar counts their steps). ``directions`` has the
    /// shape of ``goals``. Returns a ``Trajectory`` of arrays with leading shape (B,) or (B, T).
    #[pyo3(
        signature = (goals, angles0, directions=None, *, method=None, obstacles=None, tol=None, max_iter=None, progress=None),
        text_signature = "($self, goals, angles0, directions=None, *, method='geometric', obstacles=None, tol=None, max_iter=None, progress=False)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn solve_batch(
        &self,
        py: Python<'_>,
        goals: &Bound<'_, PyAny>,
        angles0: &Bound<'_, PyAny>,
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
        req.solve_new(
            py,
            robot.len(),
            "solve_batch",
            total,
            unit,
            |out, between| {
                let dirs = req.directions.as_deref();
                trunk_kinematics::run::Runner::new(robot, &req.options).trajectories_into(
                    &req.goals,
                    steps,
                    dirs,
                    &req.start,
                    out,
                    |part: &BatchPart| between(part.trajectories.len() * part.steps.len()),
                )
            },
        )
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

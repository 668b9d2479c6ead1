//! Workspace analysis from Python: `Robot.workspace` (sampled end effectors or link ends) and
//! `Robot.reachable` (which goals of a set the solver reaches). Both release the GIL.

use pyo3::prelude::*;
use trunk_kinematics::Vec3;
use trunk_kinematics::reach::MAX_POINTS;

use crate::convert::{bool_arg, integer_arg, readwrite, rows3, zeros};
use crate::errors::{Signals, detached, invalid};
use crate::robot::PyRobot;
use crate::solve::options;

#[pymethods]
impl PyRobot {
    /// Sample the workspace: ``samples`` random configurations within the joint limits (each
    /// angle uniform in its ``angle_limits``, else in [-pi, pi); a link whose bend exceeds its
    /// bend limit is resampled), through forward kinematics. Returns the end effectors
    /// (samples, 3), or with ``links=True`` every link end (samples, n+1, 3). Deterministic for
    /// a ``seed`` (``None`` means 0) whatever the number of threads; GIL released, Ctrl-C
    /// interrupts between pieces with ``KeyboardInterrupt``.
    #[pyo3(
        signature = (samples, seed=None, links=None),
        text_signature = "($self, samples, seed=None, links=False)"
    )]
    fn workspace<'py>(
        &self,
        py: Python<'py>,
        samples: &Bound<'py, PyAny>,
        seed: Option<&Bound<'py, PyAny>>,
        links: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let links = links.map_or(Ok(false), |l| bool_arg(l, "links"))?;
        let what = format!("a positive integer of at most {MAX_POINTS}");
        let count: usize = integer_arg(samples, "samples", &what)?;
        if count == 0 || count > MAX_POINTS {
            return Err(invalid(format!("samples: expected {what}, got {count}")));
        }
        let seed = match seed {
            None => 0,
            Some(s) => integer_arg::<u64>(s, "seed", "an integer in [0, 2**64) or None")?,
        };
        let robot = &self.inner;
        let n = robot.len();
        let shape = if links {
            vec![count, n + 1, 3]
        } else {
            vec![count, 3]
        };
        let out = zeros::<f64>(py, &shape, "workspace")?;
        let mut target = readwrite(&out, "workspace")?;
        let slice = target
            .as_slice_mut()
            .map_err(|e| invalid(format!("workspace: {e}")))?;
        let points: &mut [Vec3] = bytemuck::cast_slice_mut(slice);
        let (ends, all) = if links {
            (None, Some(points))
        } else {
            (Some(points), None)
        };
        let mut signals = Signals::new();
        detached(py, || {
            trunk_kinematics::reach::workspace_with(robot, count, seed, ends, all, |_| {
                signals.check()
            })
        })?;
        signals.result()?;
        drop(target);
        Ok(out.into_any())
    }

    /// Which ``goals`` (k, 3) the geometric solver reaches: each solved independently, in
    /// parallel, from the neutral start (zero angles, clamped into any angle limits); ``True``
    /// iff the status is "converged" (FK of the solution within ``tol`` of the goal, no
    /// obstacle entered). ``False``: out of reach, blocked, or not found within ``max_iter``.
    /// ``obstacles`` (m, 4): spheres (centre xyz, radius). Returns a bool array (k,). GIL
    /// released; Ctrl-C interrupts between pieces of goals with ``KeyboardInterrupt``.
    #[pyo3(signature = (goals, *, tol=None, max_iter=None, obstacles=None))]
    fn reachable<'py>(
        &self,
        py: Python<'py>,
        goals: &Bound<'py, PyAny>,
        tol: Option<&Bound<'py, PyAny>>,
        max_iter: Option<&Bound<'py, PyAny>>,
        obstacles: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let goals: Vec<Vec3> = rows3(goals, "goals", None)?
            .into_iter()
            .map(Vec3::from)
            .collect();
        let opts = options(None, None, obstacles, tol, max_iter)?;
        let robot = &self.inner;
        let out = zeros::<bool>(py, &[goals.len()], "reachable")?;
        let mut target = readwrite(&out, "reachable")?;
        let ok = target
            .as_slice_mut()
            .map_err(|e| invalid(format!("reachable: {e}")))?;
        let mut signals = Signals::new();
        detached(py, || {
            trunk_kinematics::reach::reachable_with(robot, &goals, &opts, ok, |_| signals.check())
        })?;
        signals.result()?;
        drop(target);
        Ok(out.into_any())
    }
}

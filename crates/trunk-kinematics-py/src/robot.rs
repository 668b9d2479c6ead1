//! `trunk_kinematics.Robot` and its result types: conversion in, core call, conversion out.

use numpy::{PyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyString;
use std::sync::{Arc, Mutex};

use pyo3::types::PyTuple;
use trunk_kinematics::fk::Pose;
use trunk_kinematics::{Action, Link, Mat3, Robot, Solver, Vec3};

use crate::convert::{
    array, choice_arg, configuration, configurations, exact, fallible_vec, finite, flat_matrices,
    flat_vectors, float_arg, frozen, out_array, readwrite, rows3, str_arg, vector, zeros,
};
use crate::errors::{Signals, detached, guard, invalid, to_py};

fn parse_actions(actions: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<Action>> {
    let parse = |s: &str| s.parse::<Action>().map_err(to_py);
    if let Ok(s) = actions.cast::<PyString>() {
        let a = parse(s.to_str()?)?;
        return Ok(vec![a; n]);
    }
    let list: Vec<String> = actions
        .extract()
        .map_err(|_| invalid("actions: expected a str or a sequence of str"))?;
    if list.len() != n {
        return Err(invalid(format!(
            "actions: expected {n} entries (one per link), got {}",
            list.len()
        )));
    }
    list.iter().map(|s| parse(s)).collect()
}

/// A trunk-like robot: links joined by spherical piezo actuators.
///
/// Robot(lengths=None, actions="direct", order="xyz", *, lines=None, bend_limits=None,
///       angle_limits=None, two_dof=None, locks=None, brakes=None, name=None, units=None,
///       feed=None)
///
/// Give either ``lengths`` (n,) for straight links along their local z axis, or ``lines``
/// (n, 3) for the kinematic-line vectors of curved links. ``actions`` is "direct" or "inverse",
/// or one of those per link. ``order`` is the activation sequence (a permutation of "xyz").
/// ``bend_limits`` (n,): largest angle in radians between the directions of link i-1 and link i
/// (link 0 is the base z axis). ``angle_limits`` (n, 3, 2): lower/upper activation angles.
/// Locked angles (a lock is an angle range with lower == upper; each applies on top of
/// ``angle_limits`` and of the locks before it, and must lie within the angle's range there):
/// ``two_dof``, True or one bool per link, makes actuators 2-DOF, the last axis of ``order``
/// locked at 0 (tz for "xyz"; the paper's reduction "to facilitate the evaluation of inverse
/// kinematics"); ``locks``, a mapping {link index: {"x" | "y" | "z": value}}, locks any angles;
/// ``brakes``, a mapping {link index: (tx, ty, tz)}, brakes joints, all three angles locked
/// (the paper's braking "to lock the joints with passive links"). Link indices are 0-based.
/// ``name`` and ``units`` (the unit of length, e.g. "m") are metadata kept in robot files.
/// ``feed``: the robot rides a feed axis (a linear stage along z through a port at the
/// origin; at depth d the base sits at (0, 0, d - total_length)): True for a stage that
/// travels the whole of [0, total_length], or its travel (min, max) within it.
/// Invalid input raises ``ValueError`` naming the argument and link.
#[pyclass(name = "Robot", module = "trunk_kinematics", frozen, subclass)]
pub struct PyRobot {
    pub inner: Arc<Robot>,
    /// One solver kept for `solve` (its buffers sized for this robot), taken out while a
    /// call uses it; a call that finds it taken makes its own.
    solver: Mutex<Option<Solver<'static>>>,
}

impl PyRobot {
    /// The Python object of `robot`.
    pub fn from_robot(robot: Robot) -> PyRobot {
        let inner = Arc::new(robot);
        // The solver's buffers are made with the robot, not by its first solve.
        let solver = Mutex::new(Some(Solver::shared(Arc::clone(&inner))));
        PyRobot { inner, solver }
    }

    /// `f` with this robot's kept solver, used in place (or a new one, if another call holds
    /// it, or a panic left it unusable).
    pub fn with_solver<T>(
        &self,
        f: impl FnOnce(&mut Solver<'static>) -> Result<T, trunk_kinematics::Error>,
    ) -> Result<T, trunk_kinematics::Error> {
        if let Ok(mut slot) = self.solver.try_lock() {
            let solver = slot.get_or_insert_with(|| Solver::shared(Arc::clone(&self.inner)));
            return f(solver);
        }
        f(&mut Solver::shared(Arc::clone(&self.inner)))
    }
}

#[pymethods]
impl PyRobot {
    #[new]
    #[pyo3(
        signature = (lengths=None, actions=None, order=None, *, lines=None, bend_limits=None, angle_limits=None, two_dof=None, locks=None, brakes=None, name=None, units=None, feed=None),
        text_signature = "(lengths=None, actions=None, order='xyz', *, lines=None, bend_limits=None, angle_limits=None, two_dof=None, locks=None, brakes=None, name=None, units=None, feed=None)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn new(
        lengths: Option<&Bound<'_, PyAny>>,
        actions: Option<&Bound<'_, PyAny>>,
        order: Option<&Bound<'_, PyAny>>,
        lines: Option<&Bound<'_, PyAny>>,
        bend_limits: Option<&Bound<'_, PyAny>>,
        angle_limits: Option<&Bound<'_, PyAny>>,
        two_dof: Option<&Bound<'_, PyAny>>,
        locks: Option<&Bound<'_, PyAny>>,
        brakes: Option<&Bound<'_, PyAny>>,
        name: Option<&Bound<'_, PyAny>>,
        units: Option<&Bound<'_, PyAny>>,
        feed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut links: Vec<Link> = match (lengths, lines) {
            (Some(l), None) => vector(l, "lengths", None)?
                .into_iter()
                .map(Link::straight)
                .collect(),
            (None, Some(v)) => rows3(v, "lines", None)?
                .into_iter()
                .map(|r| Link::curved(Vec3::from(r)))
                .collect(),
            _ => {
                return Err(invalid("give exactly one of lengths or lines"));
            }
        };
        let n = links.len();
        if n == 0 {
            return Err(to_py(trunk_kinematics::Error::NoLinks));
        }
        let acts = match actions {
            Some(a) => parse_actions(a, n)?,
            None => vec![Action::Direct; n],
        };
        if let Some(b) = bend_limits {
            let b = vector(b, "bend_limits", Some(n))?;
            links = links
                .into_iter()
                .zip(b)
                .map(|(l, b)| l.with_bend_limit(b))
                .collect();
        }
        if let Some(a) = angle_limits {
            let limits = finite(a, "angle_limits", &[Some(n), Some(3), Some(2)], |v| {
                v.chunks_exact(6)
                    .map(|c| [[c[0], c[1]], [c[2], c[3]], [c[4], c[5]]])
                    .collect::<Vec<_>>()
            })?;
            links = links
                .into_iter()
                .zip(limits)
                .map(|(l, lim)| l.with_angle_limits(lim))
                .collect();
        }
        let links = links
            .into_iter()
            .zip(acts)
            .map(|(l, a)| l.with_action(a))
            .collect();
        let order = choice_arg(order, "order", Default::default())?;
        let robot = Robot::with_order(links, order).map_err(to_py)?;
        let mut robot = crate::locks::apply(robot, two_dof, locks, brakes)?;
        if let Some(name) = name {
            robot = robot.with_name(str_arg(name, "name")?);
        }
        if let Some(units) = units {
            robot = robot.with_units(str_arg(units, "units")?);
        }
        if let Some(feed) = crate::body::feed_arg(feed)? {
            robot = robot.with_feed(feed).map_err(to_py)?;
        }
        Ok(PyRobot::from_robot(robot))
    }

    /// The paper's six-link robot of Table 1 (straight direct links of equal ``length``).
    #[staticmethod]
    #[pyo3(signature = (length=None), text_signature = "(length=1.0)")]
    fn paper_six_link(length: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let length = length.map_or(Ok(1.0), |l| float_arg(l, "length"))?;
        Ok(PyRobot::from_robot(
            trunk_kinematics::data::paper_six_link(length).map_err(to_py)?,
        ))
    }

    /// The tightened position of paper Table 1, (6, 3) radians.
    #[staticmethod]
    fn table1_angles(py: Python<'_>) -> PyResult<Bound<'_, PyArrayDyn<f64>>> {
        let angles = trunk_kinematics::data::table1_angles();
        array(py, angles.as_flattened(), &[6, 3], "table1_angles")
    }

    /// Number of links n.
    #[getter]
    fn n(&self) -> usize {
        self.inner.len()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// Link lengths, (n,).
    #[getter]
    fn lengths<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let v: Vec<f64> = self.inner.links().iter().map(Link::length).collect();
        let n = v.len();
        frozen(py, &v, &[n], "lengths")
    }

    /// Kinematic-line vectors T_i^pr, (n, 3).
    #[getter]
    fn lines<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let v: Vec<Vec3> = self.inner.links().iter().map(|l| *l.line()).collect();
        frozen(py, &flat_vectors(&v), &[v.len(), 3], "lines")
    }

    /// Actuator actions, one "direct" or "inverse" per link.
    #[getter]
    fn actions(&self) -> Vec<&'static str> {
        self.inner
            .links()
            .iter()
            .map(|l| l.action().name())
            .collect()
    }

    /// Activation sequence, e.g. "xyz".
    #[getter]
    fn order(&self) -> String {
        self.inner.order().to_string()
    }

    /// Sum of the link lengths.
    #[getter]
    fn total_length(&self) -> f64 {
        self.inner.total_length()
    }

    fn __repr__(&self) -> String {
        let links = self.inner.links();
        // At most eight entries of a per-link list (the first five, then the last two).
        let brief = |items: Vec<String>| -> String {
            if items.len() <= 8 {
                return format!("[{}]", items.join(", "));
            }
            let k = items.len();
            format!(
                "[{}, ..., {}]",
                items[..5].join(", "),
                items[k - 2..].join(", ")
            )
        };
        let mut parts = Vec::new();
        if let Some(name) = self.inner.name() {
            parts.push(format!("name={name:?}"));
        }
        parts.push(format!("n={}", links.len()));
        if let Some(units) = self.inner.units() {
            parts.push(format!("units={units:?}"));
        }
        parts.push(format!(
            "lengths={}",
            brief(links.iter().map(|l| format!("{}", l.length())).collect())
        ));
        let actions = self.actions();
        if actions.iter().all(|a| *a == actions[0]) {
            parts.push(format!("actions={:?}", actions[0]));
        } else {
            parts.push(format!(
                "actions={}",
                brief(actions.iter().map(|a| format!("{a:?}")).collect())
            ));
        }
        parts.push(format!("order={:?}", self.order()));
        // Limits in brief: how many links have them and their widest extent.
        let ranged: Vec<&[[f64; 2]; 3]> = links.iter().filter_map(Link::angle_limits).collect();
        if !ranged.is_empty() {
            let lo = ranged
                .iter()
                .flat_map(|l| l.iter())
                .map(|r| r[0])
                .fold(f64::INFINITY, f64::min);
            let hi = ranged
                .iter()
                .flat_map(|l| l.iter())
                .map(|r| r[1])
                .fold(f64::NEG_INFINITY, f64::max);
            parts.push(format!(
                "angle_limits=[{lo}, {hi}] on {} of {} links",
                ranged.len(),
                links.len()
            ));
        }
        let cones: Vec<f64> = links.iter().filter_map(Link::bend_limit).collect();
        if !cones.is_empty() {
            let hi = cones.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lo = cones.iter().copied().fold(f64::INFINITY, f64::min);
            let range = if lo == hi {
                format!("{hi}")
            } else {
                format!("{lo} to {hi}")
            };
            parts.push(format!(
                "bend_limits={range} on {} of {} links",
                cones.len(),
                links.len()
            ));
        }
        // The free angles per actuator, when some are locked.
        if links.iter().any(|l| l.free_axes() != 3) {
            parts.push(format!(
                "dofs={}",
                brief(links.iter().map(|l| l.free_axes().to_string()).collect())
            ));
        }
        let faces = links.iter().filter(|l| l.end_face().is_some()).count();
        if faces > 0 {
            parts.push(format!("end_faces on {faces} of {} links", links.len()));
        }
        if let Some(feed) = self.inner.feed() {
            let [lo, hi] = feed.travel(self.inner.total_length());
            parts.push(format!("feed=({lo}, {hi})"));
        }
        format!("Robot({})", parts.join(", "))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyRobot>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    /// Forward kinematics for activation angles (n, 3) in radians, (tx, ty, tz) per joint, or
    /// the same numbers flat, (3n,). With ``depth``, the robot on its feed axis at that feed
    /// position: the link ends translated to the base at (0, 0, depth - total_length), the
    /// depth within the stage's travel (``feed``, by default [0, total_length]).
    #[pyo3(signature = (angles, depth=None))]
    fn fk(&self, angles: &Bound<'_, PyAny>, depth: Option<&Bound<'_, PyAny>>) -> PyResult<PyPose> {
        let angles = configuration(angles, "angles", self.inner.len())?;
        let pose = match depth {
            Some(d) => {
                let d = float_arg(d, "depth")?;
                guard(|| trunk_kinematics::body::pose_at(&self.inner, &angles, d))?
            }
            None => guard(|| self.inner.fk(&angles))?,
        };
        Ok(PyPose { inner: pose })
    }

    /// Forward kinematics of a batch: angles (B, n, 3) -> link ends (B, n+1, 3), in parallel
    /// with the GIL released (results identical whatever the number of threads), a piece of
    /// configurations at a time (Ctrl-C interrupts between pieces with ``KeyboardInterrupt``).
    /// With `out` (a writeable C-contiguous float64 array of that shape) the points go there
    /// and `out` is returned: reusing one buffer saves the first-touch page faults of a fresh
    /// result (about a fifth of the time on large batches). On an error (non-finite angles) or
    /// an interrupt, `out` may have been partly written. With ``depths`` (B,), configuration
    /// b on the feed axis at ``depths[b]``, as ``fk(angles[b], depth=depths[b])``.
    #[pyo3(signature = (angles, out=None, *, depths=None))]
    fn fk_batch<'py>(
        &self,
        py: Python<'py>,
        angles: &Bound<'py, PyAny>,
        out: Option<Bound<'py, PyAny>>,
        depths: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (robot, n) = (&self.inner, self.inner.len());
        configurations(angles, "angles", n, |rows, b| {
            let depths = depths.map(|d| vector(d, "depths", Some(b))).transpose()?;
            // A fresh result is numpy's zeroed allocation (calloc: pages mapped on first
            // touch), first written by the worker threads, in parallel, instead of zeroed by one
            // thread and then written again.
            let out = match out {
                Some(out) => out_array(&out, "out", &[b, n + 1, 3])?,
                None => zeros::<f64>(py, &[b, n + 1, 3], "fk_batch")?,
            };
            let mut target = readwrite(&out, "out")?;
            let slice = target
                .as_slice_mut()
                .map_err(|e| invalid(format!("out: {e}")))?;
            let points: &mut [Vec3] = bytemuck::cast_slice_mut(slice);
            let mut signals = Signals::new();
            detached(py, || match &depths {
                Some(d) => {
                    trunk_kinematics::body::fk_batch_at(robot, rows, d, points, |_| signals.check())
                }
                None => trunk_kinematics::run::fk_batch(robot, rows, points, |_| signals.check()),
            })?;
            signals.result()?;
            drop(target);
            Ok(out.into_any())
        })
    }

    /// The end effector p_n for activation angles (n, 3) (or flat, (3n,)): a (3,) array,
    /// equal to ``fk(angles, depth).end`` without computing the rest of the pose.
    #[pyo3(signature = (angles, depth=None))]
    fn end_effector<'py>(
        &self,
        py: Python<'py>,
        angles: &Bound<'py, PyAny>,
        depth: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let angles = configuration(angles, "angles", self.inner.len())?;
        let end = match depth {
            Some(d) => {
                let d = float_arg(d, "depth")?;
                guard(|| trunk_kinematics::body::end_effector_at(&self.inner, &angles, d))?
            }
            None => guard(|| self.inner.end_effector(&angles))?,
        };
        array(py, &[end.x, end.y, end.z], &[3], "end_effector")
    }

    /// The end effectors of a batch: angles (B, n, 3) -> (B, 3), row k equal to
    /// ``end_effector(angles[k])`` and to ``fk_batch(angles)[:, -1]``; in parallel with the GIL
    /// released (results identical whatever the number of threads), without holding every link
    /// end of the batch at once; Ctrl-C interrupts between blocks. With ``depths`` (B,), row k
    /// is configuration k on the feed axis at ``depths[k]``, as ``end_effector(angles[k],
    /// depths[k])`` and ``fk_batch(angles, depths=depths)[:, -1]``.
    #[pyo3(signature = (angles, depths=None))]
    fn end_effector_batch<'py>(
        &self,
        py: Python<'py>,
        angles: &Bound<'py, PyAny>,
        depths: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let (robot, n) = (&self.inner, self.inner.len());
        configurations(angles, "angles", n, |rows, b| {
            let depths = match depths.filter(|d| !d.is_none()) {
                Some(d) => {
                    let d = vector(d, "depths", Some(b))?;
                    guard(|| trunk_kinematics::body::check_batch_depths(robot, rows, &d))?;
                    Some(d)
                }
                None => None,
            };
            let out = zeros::<f64>(py, &[b, 3], "end_effector_batch")?;
            let mut target = readwrite(&out, "end_effector_batch")?;
            let ends: &mut [Vec3] = bytemuck::cast_slice_mut(
                target
                    .as_slice_mut()
                    .map_err(|e| invalid(format!("end_effector_batch: {e}")))?,
            );
            // The core's parallel batch FK a block of configurations at a time (enough of
            // them to keep every thread busy), into one reused buffer of their link ends.
            let block = (4096 * trunk_kinematics::run::pool::threads().max(1)).clamp(1, b.max(1));
            let mut points = fallible_vec("angles", block * (n + 1))?;
            points.resize(block * (n + 1), Vec3::zeros());
            let mut signals = Signals::new();
            detached(py, || {
                let blocks = rows.chunks(block * n).zip(ends.chunks_mut(block));
                for (j, (configs, ends)) in blocks.enumerate() {
                    let links = &mut points[..configs.len() / n * (n + 1)];
                    trunk_kinematics::run::fk_batch(robot, configs, links, |_| {
                        std::ops::ControlFlow::Continue(())
                    })
                    .map(|_| ())?;
                    for (k, (end, p)) in ends.iter_mut().zip(links.chunks_exact(n + 1)).enumerate()
                    {
                        // At a depth: translated to the base, as `body::fk_batch_at` does.
                        *end = match &depths {
                            Some(d) => {
                                p[n] + trunk_kinematics::body::base_at(robot, d[j * block + k])
                            }
                            None => p[n],
                        };
                    }
                    if signals.check().is_break() {
                        break;
                    }
                }
                Ok(())
            })?;
            signals.result()?;
            drop(target);
            Ok(out)
        })
    }

    /// The positional Jacobian of the end effector at activation angles (n, 3) (or flat,
    /// (3n,)): a (3, 3n) array, d p_n / d angles. Column ``3 i + k`` is the derivative with
    /// respect to ``angles[i, k]``, angle k (0 = tx, 1 = ty, 2 = tz) of joint i (0-based),
    /// whatever the activation order: the columns follow the row-major order of ``angles``, so
    /// that ``jacobian(angles) @ dq.ravel()`` is the first-order move of ``end_effector`` for
    /// a change ``dq`` (n, 3).
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        angles: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.inner.len();
        let angles = configuration(angles, "angles", n)?;
        let j = guard(|| self.inner.jacobian(&angles))?;
        // nalgebra stores columns first; the array is row-major.
        let v: Vec<f64> = (0..3)
            .flat_map(|r| (0..3 * n).map(move |c| (r, c)))
            .map(|rc| j[rc])
            .collect();
        array(py, &v, &[3, 3 * n], "jacobian")
    }
}

/// The result of forward kinematics.
#[pyclass(name = "Pose", module = "trunk_kinematics", frozen)]
pub struct PyPose {
    inner: Pose,
}

#[pymethods]
impl PyPose {
    /// Link ends p_0 .. p_n, (n+1, 3); p_0 = 0.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let p = &self.inner.positions;
        array(py, &flat_vectors(p), &[p.len(), 3], "positions")
    }

    /// Global projections T_i^0 = p_i - p_{i-1}, (n, 3).
    #[getter]
    fn projections<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let p = &self.inner.projections;
        array(py, &flat_vectors(p), &[p.len(), 3], "projections")
    }

    /// Global orientations R_i^0, (n, 3, 3).
    #[getter]
    fn rotations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = &self.inner.rotations;
        array(py, &flat_matrices(r), &[r.len(), 3, 3], "rotations")
    }

    /// Local rotations R_i^{i-1}, (n, 3, 3).
    #[getter]
    fn local_rotations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let r = &self.inner.local;
        array(py, &flat_matrices(r), &[r.len(), 3, 3], "local_rotations")
    }

    /// The end effector p_n, (3,).
    #[getter]
    fn end<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        array(py, self.inner.end().as_slice(), &[3], "end")
    }

    /// Pickling and ``copy``: every number as it is.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let state = PyTuple::new(
            py,
            [
                this.positions(py)?,
                this.projections(py)?,
                this.rotations(py)?,
                this.local_rotations(py)?,
            ],
        )?;
        let restore = py.get_type::<PyPose>().getattr("_from_state")?;
        PyTuple::new(py, [restore, PyTuple::new(py, [state])?.into_any()])
    }

    /// A pose from the state of ``__reduce__`` (unpickling).
    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        let name = "Pose state";
        let items = crate::convert::state_items(state, name, 4)?;
        let [positions, projections, rotations, local] = &items[..] else {
            unreachable!("four items")
        };
        let n = crate::convert::f64_array(projections, name)?
            .shape()
            .first()
            .copied()
            .unwrap_or(0);
        let points = |a: &Bound<'_, PyAny>, k: usize| -> PyResult<Vec<Vec3>> {
            Ok(exact(a, name, &[k, 3])?
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2]))
                .collect())
        };
        let matrices = |a: &Bound<'_, PyAny>| -> PyResult<Vec<Mat3>> {
            Ok(exact(a, name, &[n, 3, 3])?
                .chunks_exact(9)
                .map(Mat3::from_row_slice)
                .collect())
        };
        Ok(PyPose {
            inner: Pose {
                positions: points(positions, n + 1)?,
                projections: points(projections, n)?,
                rotations: matrices(rotations)?,
                local: matrices(local)?,
            },
        })
    }

    fn __repr__(&self) -> String {
        let e = self.inner.end();
        format!(
            "Pose(n={}, end=[{}, {}, {}])",
            self.inner.local.len(),
            e.x,
            e.y,
            e.z
        )
    }
}

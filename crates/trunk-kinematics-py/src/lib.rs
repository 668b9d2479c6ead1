//! Python bindings of `trunk-kinematics`: conversion ([`convert`]), error mapping
//! ([`errors`]), one file per concept: [`robot`] (construction, forward kinematics, the end effector and its Jacobian),
//! [`geometric`] (the geometric step), [`locks`] (locked angles and limits), [`files`] (robot files, URDF, pickling),
//! [`mjcf`] (MJCF export and MuJoCo's `qpos`),
//! [`solve`] (end-effector IK, trajectories, parallel batches, the test path `helix`),
//! [`workspace`] (sampled workspace, reachability of goal sets), [`margins`] (bends,
//! nearness to limits and clearances of configurations, functions of a robot), [`body`]
//! (whole-body motion: a curve fitted, the leader followed through a port). Each adds its own
//! `#[pymethods]` block to `Robot`. No mathematics lives here.

use pyo3::prelude::*;

mod body;
mod convert;
mod errors;
mod files;
mod geometric;
mod locks;
mod margins;
mod mjcf;
mod robot;
mod solve;
mod workspace;

/// The compiled core of the `trunk_kinematics` package.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "TrunkKinematicsError",
        m.py().get_type::<errors::TrunkKinematicsError>(),
    )?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<robot::PyPose>()?;
    m.add_class::<geometric::PyStep>()?;
    m.add_class::<solve::PySolution>()?;
    m.add_class::<solve::PyTrajectory>()?;
    solve::column_getters(&m.getattr("Trajectory")?)?;
    m.add_class::<body::PyCurveFit>()?;
    m.add("STATUS_NAMES", trunk_kinematics::STATUS_NAMES.to_vec())?;
    m.add_function(wrap_pyfunction!(solve::helix, m)?)?;
    m.add_function(wrap_pyfunction!(margins::bends, m)?)?;
    m.add_function(wrap_pyfunction!(margins::limit_margins, m)?)?;
    m.add_function(wrap_pyfunction!(margins::clearances, m)?)?;
    m.add_function(wrap_pyfunction!(margins::nearest_clearances, m)?)?;
    Ok(())
}

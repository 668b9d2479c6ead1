//! Criterion benchmarks of trunk-kinematics live in this crate's bench targets.

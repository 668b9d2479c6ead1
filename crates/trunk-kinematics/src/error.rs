//! The one error type of the crate.

use thiserror::Error;

/// Everything that can go wrong in `trunk-kinematics`.
///
/// Every variant names the offending argument (and link, where there is one) so that a caller,
/// or the Python binding that maps these to `ValueError`, can tell the user exactly what to fix.
/// An unreachable goal is *not* an error: solvers report it as a status.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// A robot needs at least one link.
    #[error("a robot needs at least one link")]
    NoLinks,
    /// A link's kinematic line is not a finite vector of positive length.
    #[error("link {link}: {what}")]
    InvalidLink {
        /// Link index, 1-based as in the paper.
        link: usize,
        /// What is wrong with it.
        what: String,
    },
    /// An argument has the wrong number of rows (for example angles for another robot).
    #[error("{name}: expected {expected} rows (one per link), got {got}")]
    WrongLength {
        /// Argument name.
        name: &'static str,
        /// Rows expected.
        expected: usize,
        /// Rows given.
        got: usize,
    },
    /// An input number is NaN or infinite.
    #[error("{name}: value at row {row}, column {col} is not finite ({value})")]
    NotFinite {
        /// Argument name.
        name: &'static str,
        /// Row index (0-based).
        row: usize,
        /// Column index (0-based).
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// An input number is finite but too large in magnitude for the computation to stay exact
    /// (squared distances would overflow): above [`MAX_MAGNITUDE`].
    #[error(
        "{name}: value at row {row}, column {col} is too large ({value:e}; magnitudes above {limit:e} are not supported)"
    )]
    OutOfRange {
        /// Argument name.
        name: &'static str,
        /// Row index (0-based).
        row: usize,
        /// Column index (0-based).
        col: usize,
        /// The offending value.
        value: f64,
        /// The largest accepted magnitude.
        limit: f64,
    },
    /// The link lengths are each within range, but their sum (the reach of the chain) is above
    /// [`MAX_TOTAL_LENGTH`], so that squared distances across the robot would overflow.
    #[error(
        "link lengths: their sum, the reach of the {links} links, is {total:.3e}, above the largest supported reach {limit:e} (squared distances across the robot would overflow)"
    )]
    ReachTooLarge {
        /// Number of links.
        links: usize,
        /// The sum of the link lengths.
        total: f64,
        /// The largest accepted sum.
        limit: f64,
    },
    /// A link is shorter than [`MIN_RELATIVE_LENGTH`] times the reach of the chain: its ends
    /// would be too close for floating point at the scale of the robot to resolve its
    /// direction (a link below the rounding of its parent's end has no direction at all).
    #[error(
        "link {link}: length {length:e} is below {ratio:e} of the reach {total:e} of the chain: its direction cannot be resolved in floating point at the robot's scale"
    )]
    LinkTooShort {
        /// 1-based link index.
        link: usize,
        /// The link's length.
        length: f64,
        /// The sum of the link lengths.
        total: f64,
        /// [`MIN_RELATIVE_LENGTH`].
        ratio: f64,
    },
    /// A desired projection does not have the length of the link's kinematic line (paper eq. 11).
    #[error(
        "projections: link {link} has kinematic line length {expected}, but its desired projection has length {got} (relative difference above {tolerance:e})"
    )]
    ProjectionLength {
        /// Link index, 1-based.
        link: usize,
        /// Length of the link's kinematic line.
        expected: f64,
        /// Length of the desired projection.
        got: f64,
        /// The relative tolerance that was exceeded.
        tolerance: f64,
    },
    /// An activation order is not a permutation of `x`, `y`, `z`.
    #[error("activation order {0:?} is not a permutation of \"xyz\"")]
    InvalidOrder(String),
    /// A joint limit is malformed (lower above upper, negative cone, not finite).
    #[error("link {link}: {what}")]
    InvalidLimit {
        /// Link index, 1-based.
        link: usize,
        /// What is wrong with it.
        what: String,
    },
    /// Enumerating every branch combination would exceed the caller's bound.
    #[error("more than {limit} branch combinations; raise the limit or use a policy")]
    TooManyBranches {
        /// The bound that was exceeded.
        limit: usize,
    },
    /// A result larger than the memory there is to hold it, refused before it is allocated
    /// (or when a fallible allocation fails).
    #[error("{what}")]
    OutOfMemory {
        /// What could not be held, and how much it needed.
        what: String,
    },
    /// Any other invalid argument.
    #[error("{name}: {what}")]
    InvalidArgument {
        /// Argument name.
        name: &'static str,
        /// What is wrong with it.
        what: String,
    },
    /// A robot file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What the operating system said.
        message: String,
        /// The kind of failure (for example [`std::io::ErrorKind::NotFound`]), so that callers
        /// such as the Python binding can tell a missing file from other failures.
        kind: std::io::ErrorKind,
    },
    /// A robot file is not a regular file (a FIFO, a socket, a device): refused before it is
    /// read, since reading a FIFO blocks until something writes to it.
    #[error("{path}: {what}, not a regular file: a robot file must be a regular file")]
    NotAFile {
        /// The file.
        path: String,
        /// What it is instead ("a FIFO (named pipe)", ...).
        what: &'static str,
    },
    /// A robot file's name does not end in a known extension (`.toml` or `.json`).
    #[error("{path}: unknown robot file format {extension:?} (expected a .toml or .json file)")]
    UnknownFormat {
        /// The file.
        path: String,
        /// Its extension (empty when it has none).
        extension: String,
    },
    /// A robot description does not parse or does not follow the schema (see
    /// [`crate::io::format`]). The message carries the line and column, or the field, at fault.
    #[error("{}: invalid {format} robot description: {message}", source_name(path))]
    Parse {
        /// The file, or `None` for a description given as a string.
        path: Option<String>,
        /// `"TOML"` or `"JSON"`.
        format: &'static str,
        /// What is wrong, and where.
        message: String,
    },
    /// A robot description parses, but describes an invalid robot (the error of
    /// [`Robot::with_order`](crate::Robot::with_order), with the file it came from).
    #[error("{}: {source}", source_name(path))]
    InvalidRobot {
        /// The file, or `None` for a description given as a string.
        path: Option<String>,
        /// The validation error.
        source: Box<Error>,
    },
    /// A robot cannot be written in the requested format.
    #[error("cannot write this robot as {format}: {what}")]
    Unrepresentable {
        /// `"TOML"` or `"JSON"`.
        format: &'static str,
        /// Why not.
        what: String,
    },
}

impl Error {
    /// The error of a check of rows that were a slice of the caller's rows starting at row
    /// `first`: the row counted in the caller's rows.
    pub(crate) fn at_rows_from(self, first: usize) -> Error {
        match self {
            Error::NotFinite {
                name,
                row,
                col,
                value,
            } => Error::NotFinite {
                name,
                row: first + row,
                col,
                value,
            },
            Error::OutOfRange {
                name,
                row,
                col,
                value,
                limit,
            } => Error::OutOfRange {
                name,
                row: first + row,
                col,
                value,
                limit,
            },
            other => other,
        }
    }
}

/// How errors name where a robot description came from.
fn source_name(path: &Option<String>) -> &str {
    path.as_deref().unwrap_or("<string>")
}

/// Result alias of the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Largest magnitude of a length or coordinate the crate accepts (link lengths, goals, obstacle
/// centres and radii): `1e150`, so that squared distances (up to about `1e300`) stay finite.
/// Link lengths must also be at least [`MIN_LENGTH`].
pub const MAX_MAGNITUDE: f64 = 1e150;

/// Largest sum of link lengths (the reach of a robot) the crate accepts: `1e153`, so that
/// squared distances across the robot (up to about `1e306`) and sums of a few of them stay
/// finite. (Each length is also at most [`MAX_MAGNITUDE`].)
pub const MAX_TOTAL_LENGTH: f64 = 1e153;

/// Largest number of points one call returns or takes as a count (a workspace's samples times
/// points per sample, a helix's goals): 2.4 GB of coordinates.
pub const MAX_POINTS: usize = 100_000_000;

/// Smallest ratio of a link's length to the reach of its chain that a robot accepts: `1e-9`.
/// Link ends are known to about `2e-16` of the reach, so a link's direction, as the difference
/// of its ends, is known to about `2e-7` at this ratio; a link below the rounding of its
/// parent's end would have none.
pub const MIN_RELATIVE_LENGTH: f64 = 1e-9;

/// Smallest link length the crate accepts: `1e-150`, so that squared lengths stay normal
/// (not subnormal) numbers.
pub const MIN_LENGTH: f64 = 1e-150;

/// Check that every number of a row-major `(rows, 3)` table is finite and at most
/// [`MAX_MAGNITUDE`] in magnitude (coordinates: goals, obstacle centres).
pub(crate) fn check_coordinate_rows(name: &'static str, rows: &[[f64; 3]]) -> Result<()> {
    check_finite_rows(name, rows)?;
    for (row, r) in rows.iter().enumerate() {
        for (col, &value) in r.iter().enumerate() {
            if value.abs() > MAX_MAGNITUDE {
                return Err(Error::OutOfRange {
                    name,
                    row,
                    col,
                    value,
                    limit: MAX_MAGNITUDE,
                });
            }
        }
    }
    Ok(())
}

/// The Euclidean norm of `v` without overflow or underflow in the squares (scaled by the
/// largest component); `inf` or NaN only for such inputs.
pub(crate) fn robust_norm(v: &nalgebra::Vector3<f64>) -> f64 {
    let m = v.amax();
    if m > 0.0 && m.is_finite() {
        m * (v / m).norm()
    } else {
        m + v.norm()
    }
}

/// Check that every number of a row-major `(rows, 3)` table is finite.
pub(crate) fn check_finite_rows(name: &'static str, rows: &[[f64; 3]]) -> Result<()> {
    // One pass without early exit, four lanes at a time (`v 0` is zero for a finite `v`); the
    // search for the culprit only on failure.
    if crate::simd::all_finite(crate::simd::Baseline, rows.as_flattened()) {
        return Ok(());
    }
    for (row, r) in rows.iter().enumerate() {
        for (col, &value) in r.iter().enumerate() {
            if !value.is_finite() {
                return Err(Error::NotFinite {
                    name,
                    row,
                    col,
                    value,
                });
            }
        }
    }
    Ok(())
}

//! The feed axis a robot may carry: a linear stage that pushes it along `z` through a port at
//! the origin (see [`crate::body`] for the geometry and follow the leader).

use crate::error::{Error, Result};

/// A feed axis: a linear stage along `z` that pushes the robot through a port at the origin.
/// At feed position `depth` the base sits at `(0, 0, depth - L)`, `L` the robot's total
/// length: depth 0 puts the tip at the port, depth `L` the base. The stage's travel is the
/// range `[min, max]` of depths it reaches, within `[0, L]`; without a declared range it is
/// the whole of `[0, L]`.
///
/// ```
/// use trunk_kinematics::{Action, Feed, Robot};
/// let robot = Robot::straight(&[1.0; 4], Action::Direct)?.with_feed(Feed::with_range(0.5, 3.0))?;
/// assert_eq!(robot.feed().and_then(|f| f.range()), Some([0.5, 3.0]));
/// assert_eq!(trunk_kinematics::body::depth_range(&robot), [0.5, 3.0]);
/// // A travel beyond the robot's length is refused.
/// let long = Robot::straight(&[1.0; 4], Action::Direct)?.with_feed(Feed::with_range(0.0, 5.0));
/// assert!(long.unwrap_err().to_string().contains("feed.range"));
/// # Ok::<(), trunk_kinematics::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Feed {
    range: Option<[f64; 2]>,
}

impl Feed {
    /// A feed axis whose stage travels the whole of `[0, L]`.
    pub const fn new() -> Feed {
        Feed { range: None }
    }

    /// A feed axis whose stage travels `[min, max]` (checked against the robot by
    /// [`Robot::with_feed`](crate::Robot::with_feed)).
    pub const fn with_range(min: f64, max: f64) -> Feed {
        Feed {
            range: Some([min, max]),
        }
    }

    /// The declared travel `[min, max]`, or `None` for the whole of `[0, L]`.
    pub fn range(&self) -> Option<[f64; 2]> {
        self.range
    }

    /// The travel of this feed axis on a robot of total length `total`.
    pub fn travel(&self, total: f64) -> [f64; 2] {
        self.range.unwrap_or([0.0, total])
    }

    /// Check the declared travel on a robot of total length `total`: finite, `0 <= min <= max
    /// <= total`. The error names the key `feed.range`.
    pub(crate) fn validate(&self, total: f64) -> Result<()> {
        let Some([min, max]) = self.range else {
            return Ok(());
        };
        let what = if !(min.is_finite() && max.is_finite()) {
            format!("[{min}, {max}] is not finite")
        } else if min > max {
            format!("[{min}, {max}] has min > max")
        } else if min < 0.0 || max > total {
            format!(
                "[{min}, {max}] does not lie within [0, {total}] (0: the tip at the port; the \
                 robot's total length: the base at the port)"
            )
        } else {
            return Ok(());
        };
        Err(Error::InvalidArgument {
            name: "feed.range",
            what,
        })
    }
}

//! Robot description files: one schema, written as TOML or JSON (feature `serde`, on by default).
//!
//! A file describes one [`Robot`]. Parsing only maps the file onto [`Link`]s and an
//! [`ActivationOrder`]; every check of the robot itself is the one of [`Robot::with_order`], so a
//! file either yields a valid robot or an error, never a half-built robot. Writing a robot and
//! reading it back gives an identical robot (`==`).
//!
//! # Schema
//!
//! Top level (unknown keys are errors):
//!
//! | key | type | default | meaning |
//! |---|---|---|---|
//! | `name` | string | none | the robot's name ([`Robot::name`]) |
//! | `units` | string | none (`"m"` by convention) | unit of length of the link lengths, informational only ([`Robot::units`]) |
//! | `order` | string | `"xyz"` | activation sequence, a permutation of `x`, `y`, `z` ([`ActivationOrder`]) |
//! | `links` | array of tables | required | the links, base first; at least one |
//! | `feed` | table | none | the robot is carried by a feed axis ([`Robot::with_feed`]): a linear stage along z through a port at the origin |
//!
//! The `feed` table (unknown keys are errors; `[feed]` alone, or `feed = {}`, declares a
//! feed axis whose stage travels the whole of `[0, L]`, `L` the total length):
//!
//! | key | type | default | meaning |
//! |---|---|---|---|
//! | `range` | `[min, max]`, `0 <= min <= max <= L` | `[0, L]` | the depths the stage reaches (depth `d` puts the base at `(0, 0, d - L)`) |
//!
//! Each link (unknown keys are errors):
//!
//! | key | type | default | meaning |
//! |---|---|---|---|
//! | `length` | number > 0 | | a straight link along its local z axis ([`Link::straight`]) |
//! | `line` | `[x, y, z]` | | the chord of a curved link in its own frame ([`Link::curved`]) |
//! | `action` | `"direct"` or `"inverse"` | `"direct"` | the actuator's [`Action`] |
//! | `end_face_rpy` | `[tx, ty, tz]` radians | none | tilted end face `E = Rz(tz) Ry(ty) Rx(tx)` |
//! | `end_face` | 3x3 array of rows | none | tilted end face as a rotation matrix, row by row |
//! | `bend_limit` | number, radians in `[0, pi]` | none | [`Link::with_bend_limit`] |
//! | `angle_limits` | `[[lo, hi], [lo, hi], [lo, hi]]` radians | none | bounds on `(tx, ty, tz)` ([`Link::with_angle_limits`]) |
//! | `dof` | `2` or `3` | `3` | `2`: a 2-DOF actuator, the last axis of `order` locked at 0 ([`Robot::with_two_dof`]) |
//! | `lock` | table of `x`, `y`, `z` -> radians | none | those activation angles locked at those values ([`Link::with_locked_axis`]) |
//! | `brake` | `[tx, ty, tz]` radians | none | a braked joint, all three angles locked ([`Link::with_brake`]) |
//!
//! Locks: a locked angle is nothing but the range `[v, v]` of its `angle_limits`, and an
//! `angle_limits` range with `lo == hi` is a lock. `lock`, `dof` and `brake` set such ranges on
//! top of `angle_limits` (the other angles keep their ranges, or are unbounded without
//! `angle_limits`), so that a lock needs no infinite bound (which JSON cannot hold). Rules:
//! `brake` excludes `dof` and `lock`; `dof = 2` excludes `lock` (it is `lock = { z = 0.0 }` for
//! the default order: for another order, its last axis); a lock value must be finite and lie
//! within that angle's `angle_limits` range, if given; with `dof`, the link must end up with
//! that many free angles. Writing uses `brake` for a link with its three angles locked, `dof = 2`
//! for a link whose only lock is the order's last axis at 0, `lock` for other locks, and
//! `angle_limits` only when a free angle has a range other than `[-inf, inf]` (the locked
//! angles then appear there too, as `[v, v]`).
//!
//! Exactly one of `length` and `line` must be given, and at most one of `end_face_rpy` and
//! `end_face`. An `end_face` matrix must be a rotation to about `1e-9`. Writing always uses
//! `end_face` (the matrix form, which is exact), `length` for links made by
//! [`Link::straight`] and `line` for the others.
//!
//! ```
//! use trunk_kinematics::{Action, Robot};
//! let robot = trunk_kinematics::io::format::from_toml_str(r#"
//!     name = "two-link"
//!     [[links]]
//!     length = 10.0
//!     action = "inverse"
//!     [[links]]
//!     line = [0.0, 3.0, 4.0]
//!     end_face_rpy = [0.5, 0.0, 0.0]
//! "#).unwrap();
//! assert_eq!(robot.name(), Some("two-link"));
//! assert_eq!(robot.links()[0].action(), Action::Inverse);
//! assert_eq!(robot.links()[1].length(), 5.0);
//! let json = trunk_kinematics::io::format::to_json_string(&robot).unwrap();
//! let again = trunk_kinematics::io::format::from_json_str(&json).unwrap();
//! assert_eq!(again, robot);
//!
//! // A 2-DOF actuator, a roll locked at 0.1 with tilts in +-0.8, and a braked joint.
//! let robot = trunk_kinematics::io::format::from_toml_str(r#"
//!     [[links]]
//!     length = 1.0
//!     dof = 2
//!     [[links]]
//!     length = 1.0
//!     angle_limits = [[-0.8, 0.8], [-0.8, 0.8], [-3.0, 3.0]]
//!     lock = { z = 0.1 }
//!     [[links]]
//!     length = 1.0
//!     brake = [0.2, 0.0, 0.0]
//! "#).unwrap();
//! assert_eq!(robot.links()[0].locked_axes(), [None, None, Some(0.0)]);
//! assert_eq!(robot.links()[1].angle_limits(), Some(&[[-0.8, 0.8], [-0.8, 0.8], [0.1, 0.1]]));
//! assert!(robot.links()[2].is_braked());
//! let json = trunk_kinematics::io::format::to_json_string(&robot).unwrap();
//! let again = trunk_kinematics::io::format::from_json_str(&json).unwrap();
//! assert_eq!(again, robot);
//! ```
//!
//! Errors: [`Error::Parse`] for anything the schema rejects (with the line and column and the
//! field, or for a link of the wrong shape, the link), [`Error::InvalidRobot`] for a robot that [`Robot::with_order`] rejects (with the link),
//! [`Error::Io`] and [`Error::UnknownFormat`] for files. All of them name the file.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::model::feed::Feed;
use crate::model::rotation::{ActivationOrder, Axis, Mat3, rpy};
use crate::model::{Action, Link, Robot, Vec3};

/// The file formats, chosen by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Toml,
    Json,
}

impl Format {
    fn name(self) -> &'static str {
        match self {
            Format::Toml => "TOML",
            Format::Json => "JSON",
        }
    }

    fn of_path(path: &Path) -> Result<Format> {
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default();
        match extension.to_ascii_lowercase().as_str() {
            "toml" => Ok(Format::Toml),
            "json" => Ok(Format::Json),
            _ => Err(Error::UnknownFormat {
                path: path.display().to_string(),
                extension,
            }),
        }
    }
}

/// The top level of a robot file.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    units: Option<String>,
    #[serde(default)]
    order: OrderField,
    links: Vec<RawLink>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    feed: Option<FeedTable>,
}

/// The `feed` key: the robot's feed axis, with the travel of its stage if not the whole.
#[derive(Clone, Copy, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FeedTable {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    range: Option<Exactly<f64, 2>>,
}

/// The `order` key: parsed while deserializing, so a bad order is reported with its line.
#[derive(Clone, Copy, Default, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
struct OrderField(ActivationOrder);

impl TryFrom<String> for OrderField {
    type Error = Error;
    fn try_from(s: String) -> Result<Self> {
        s.parse().map(OrderField)
    }
}

impl From<OrderField> for String {
    fn from(order: OrderField) -> String {
        order.0.to_string()
    }
}

/// The `action` key (mirrors [`Action`], with the file's spelling).
#[derive(Clone, Copy, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum ActionField {
    #[default]
    Direct,
    Inverse,
}

/// A fixed-size array in a file: exactly `N` values, else an error with the count found (the
/// formats' own fixed-size arrays would drop extra values silently, or report them unclearly).
#[derive(Clone, Copy)]
struct Exactly<T, const N: usize>([T; N]);

impl<T: Serialize, const N: usize> Serialize for Exactly<T, N> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_seq(&self.0)
    }
}

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Exactly<T, N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let values = Vec::<T>::deserialize(d)?;
        let found = values.len();
        <[T; N]>::try_from(values).map(Exactly).map_err(|_| {
            serde::de::Error::invalid_length(found, &format!("an array of exactly {N}").as_str())
        })
    }
}

/// A 3-vector in a file.
type Row3 = Exactly<f64, 3>;

/// One entry of `links` as written in the file.
#[derive(Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLink {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    line: Option<Row3>,
    #[serde(default)]
    action: ActionField,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    dof: Option<u8>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    brake: Option<Row3>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    end_face_rpy: Option<Row3>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    end_face: Option<Exactly<Row3, 3>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    bend_limit: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    angle_limits: Option<Exactly<Exactly<f64, 2>, 3>>,
    // (A table, so TOML writes it after the link's other keys, as the sub-table `[links.lock]`.)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    lock: Option<LockTable>,
}

/// The `lock` key of a link: locked activation angles by axis name.
#[derive(Clone, Copy, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LockTable {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    x: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    y: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    z: Option<f64>,
}

impl LockTable {
    fn values(&self) -> [Option<f64>; 3] {
        [self.x, self.y, self.z]
    }

    fn of(values: [Option<f64>; 3]) -> LockTable {
        let [x, y, z] = values;
        LockTable { x, y, z }
    }
}

/// `[-inf, inf]`: the range of an angle without limits.
const UNBOUNDED: [f64; 2] = [f64::NEG_INFINITY, f64::INFINITY];

impl RawLink {
    /// The (unvalidated) link this entry describes, or what is wrong with its shape or with
    /// its locks; `order` is the robot's (`dof = 2` locks its last axis).
    fn to_link(&self, order: ActivationOrder) -> Result<Link, String> {
        let mut link = match (self.length, self.line) {
            (Some(length), None) => Link::straight(length),
            (None, Some(Exactly(line))) => Link::curved(Vec3::from(line)),
            (None, None) => {
                return Err(
                    "needs `length` (straight link) or `line` (curved link), found neither".into(),
                );
            }
            (Some(_), Some(_)) => {
                return Err(
                    "takes `length` (straight link) or `line` (curved link), not both".into(),
                );
            }
        };
        link = link.with_action(match self.action {
            ActionField::Direct => Action::Direct,
            ActionField::Inverse => Action::Inverse,
        });
        match (self.end_face_rpy, self.end_face) {
            (Some(_), Some(_)) => {
                return Err("takes `end_face_rpy` or `end_face`, not both".into());
            }
            (Some(Exactly([tx, ty, tz])), None) => link = link.with_end_face(rpy(tx, ty, tz)),
            (None, Some(Exactly(rows))) => {
                link = link.with_end_face(Mat3::from_fn(|i, j| rows[i].0[j]));
            }
            (None, None) => {}
        }
        if let Some(limit) = self.bend_limit {
            link = link.with_bend_limit(limit);
        }
        if let Some(Exactly(limits)) = self.angle_limits {
            link = link.with_angle_limits(limits.map(|r| r.0));
        }
        // The locks this entry asks for, by axis: `brake`, or `dof = 2`, or `lock`.
        let locks: [Option<f64>; 3] = match (self.brake, self.dof, self.lock) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
                return Err(
                    "takes `brake` (all three angles locked) or `dof`/`lock`, not both".into(),
                );
            }
            (_, Some(_), Some(_)) => {
                return Err(
                    "takes `dof = 2` (the last axis of the order locked at 0) or `lock`, \
                            not both"
                        .into(),
                );
            }
            (Some(Exactly(angles)), None, None) => angles.map(Some),
            (None, Some(2), None) => {
                let mut locks = [None; 3];
                locks[order.axes()[2].index()] = Some(0.0);
                locks
            }
            (None, Some(3), None) => [None; 3],
            (None, Some(dof), None) => {
                return Err(format!(
                    "`dof` must be 2 (a 2-DOF actuator) or 3, got {dof} (a joint without \
                     freedom is a `brake`)"
                ));
            }
            (None, None, lock) => lock.unwrap_or_default().values(),
        };
        for (axis, value) in Axis::ALL.into_iter().zip(locks) {
            let Some(value) = value else { continue };
            if let Some(outside) = link.lock_outside(axis, value) {
                return Err(outside);
            }
            link = link.with_locked_axis(axis, value);
        }
        if let Some(dof) = self.dof
            && usize::from(dof) != link.free_axes()
        {
            return Err(format!(
                "`dof = {dof}` but {} of its angles are free (angle_limits with lower == upper \
                 lock an angle)",
                link.free_axes()
            ));
        }
        Ok(link)
    }

    fn of(link: &Link, order: ActivationOrder) -> RawLink {
        let straight = link.is_straight();
        let locked = link.locked_axes();
        let last = order.axes()[2].index();
        let mut two_dof = [None; 3];
        two_dof[last] = Some(0.0);
        // A braked joint is its `brake`; locked angles are `dof = 2` (the last axis of the order
        // at 0) or `lock`; `angle_limits` only where a free angle has a real range.
        let (brake, dof, lock, angle_limits) = match link.angle_limits() {
            Some(_) if link.is_braked() => (
                Some(Exactly(locked.map(|v| v.unwrap_or(0.0)))),
                None,
                None,
                None,
            ),
            Some(limits) if locked.iter().any(Option::is_some) => {
                let ranged = (0..3).any(|k| locked[k].is_none() && limits[k] != UNBOUNDED);
                let limits = ranged.then_some(*limits);
                if locked == two_dof {
                    (None, Some(2), None, limits)
                } else {
                    (None, None, Some(LockTable::of(locked)), limits)
                }
            }
            limits => (None, None, None, limits.copied()),
        };
        RawLink {
            length: straight.then(|| link.line().z),
            line: (!straight).then(|| Exactly((*link.line()).into())),
            action: match link.action() {
                Action::Direct => ActionField::Direct,
                Action::Inverse => ActionField::Inverse,
            },
            end_face_rpy: None,
            end_face: link.end_face().map(|e| {
                Exactly(std::array::from_fn(|i| {
                    Exactly(std::array::from_fn(|j| e[(i, j)]))
                }))
            }),
            bend_limit: link.bend_limit(),
            angle_limits: angle_limits.map(|l| Exactly(l.map(Exactly))),
            dof,
            lock,
            brake,
        }
    }
}

impl RobotFile {
    fn of(robot: &Robot) -> RobotFile {
        RobotFile {
            name: robot.name().map(str::to_owned),
            units: robot.units().map(str::to_owned),
            order: OrderField(robot.order()),
            links: robot
                .links()
                .iter()
                .map(|link| RawLink::of(link, robot.order()))
                .collect(),
            feed: robot.feed().map(|f| FeedTable {
                range: f.range().map(Exactly),
            }),
        }
    }

    /// Build the robot; every check of the robot itself happens here, in [`Robot::with_order`].
    fn into_robot(self, format: Format, path: Option<&Path>) -> Result<Robot> {
        let path = path.map(|p| p.display().to_string());
        let links = self
            .links
            .iter()
            .enumerate()
            .map(|(i, raw)| {
                raw.to_link(self.order.0).map_err(|what| Error::Parse {
                    path: path.clone(),
                    format: format.name(),
                    message: format!("link {}: {what}", i + 1),
                })
            })
            .collect::<Result<Vec<Link>>>()?;
        let mut robot =
            Robot::with_order(links, self.order.0).map_err(|e| Error::InvalidRobot {
                path: path.clone(),
                source: Box::new(e),
            })?;
        if let Some(name) = self.name {
            robot = robot.with_name(name);
        }
        if let Some(units) = self.units {
            robot = robot.with_units(units);
        }
        if let Some(feed) = self.feed {
            let feed = feed.range.map_or(Feed::new(), |Exactly([min, max])| {
                Feed::with_range(min, max)
            });
            robot = robot.with_feed(feed).map_err(|e| Error::Parse {
                path,
                format: format.name(),
                message: e.to_string(),
            })?;
        }
        Ok(robot)
    }
}

/// Characters of the text an error message quotes around the fault: about one line of a
/// terminal, however long the file's line is.
const EXCERPT_CHARS: usize = 80;

/// Characters of a quoted fragment (a key, a string value) a parser's message keeps.
const QUOTED_CHARS: usize = 40;

/// Characters of a parser's message kept in an error (after shortening its quotes).
const MESSAGE_CHARS: usize = 300;

/// The line (1-based), column (1-based, in characters) and a short excerpt of `text` at byte
/// `offset`: at most [`EXCERPT_CHARS`] characters of its line around the fault (`...` where
/// the line is cut), and a caret line under the fault.
fn locate(text: &str, offset: usize) -> (usize, usize, String) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let start = text[..offset].rfind('\n').map_or(0, |k| k + 1);
    let end = text[offset..].find('\n').map_or(text.len(), |k| offset + k);
    let line = text[..start].bytes().filter(|&b| b == b'\n').count() + 1;
    let before: Vec<char> = text[start..offset].chars().collect();
    let column = before.len() + 1;
    let left = before.len().saturating_sub(EXCERPT_CHARS / 2);
    let shown_before: String = before[left..].iter().collect();
    let room = EXCERPT_CHARS - (before.len() - left);
    let mut after = text[offset..end].chars();
    let shown_after: String = after.by_ref().take(room).collect();
    let cut_left = if left > 0 { "..." } else { "" };
    let cut_right = if after.next().is_some() { "..." } else { "" };
    let excerpt = format!("{cut_left}{shown_before}{shown_after}{cut_right}")
        .replace(|c: char| c.is_control(), " ");
    let caret = " ".repeat(cut_left.len() + (before.len() - left));
    (line, column, format!("\n  | {excerpt}\n  | {caret}^"))
}

/// A parser's message with every quoted fragment longer than [`QUOTED_CHARS`] cut (a key
/// or string of the file can be megabytes long), and at most [`MESSAGE_CHARS`] long.
fn shorten(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(MESSAGE_CHARS + 8));
    let mut quote: Option<(char, usize)> = None; // the open quote and the characters since
    for c in message.chars() {
        match quote {
            Some((q, _)) if c == q => {
                quote = None;
                out.push(c);
            }
            Some((q, k)) => {
                if k < QUOTED_CHARS {
                    out.push(c);
                } else if k == QUOTED_CHARS {
                    out.push_str("...");
                }
                quote = Some((q, k + 1));
            }
            None => {
                if c == '`' || c == '"' {
                    quote = Some((c, 0));
                }
                out.push(c);
            }
        }
    }
    if out.chars().count() > MESSAGE_CHARS {
        out = out.chars().take(MESSAGE_CHARS).collect::<String>() + "...";
    }
    out
}

fn parse(text: &str, format: Format, path: Option<&Path>) -> Result<Robot> {
    // A byte-order mark (editors on Windows write one) is no part of the description.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if format == Format::Json
        && let Some(first) = text.trim_start().chars().next()
        && first != '{'
    {
        let offset = text.len() - text.trim_start().len();
        let (line, column, _) = locate(text, offset);
        let got = match first {
            '[' => "an array",
            '"' => "a string",
            _ => "something else",
        };
        return Err(Error::Parse {
            path: path.map(|p| p.display().to_string()),
            format: format.name(),
            message: format!(
                "line {line}, column {column}: a robot file is one JSON object {{...}}, got {got}"
            ),
        });
    }
    // The parsers' own messages quote the whole line at fault (megabytes for a file of one
    // line): the message is rebuilt from the parser's description, shortened, and the place.
    let parsed: Result<RobotFile, String> = match format {
        Format::Toml => toml::from_str(text).map_err(|e| {
            let message = shorten(e.message().trim_end());
            match e.span() {
                Some(span) => {
                    let (line, column, excerpt) = locate(text, span.start);
                    format!("line {line}, column {column}: {message}{excerpt}")
                }
                None => message,
            }
        }),
        Format::Json => serde_json::from_str(text).map_err(|e| {
            let full = e.to_string();
            let place = format!(" at line {} column {}", e.line(), e.column());
            let message = shorten(full.strip_suffix(&place).unwrap_or(&full));
            if e.line() == 0 {
                return message;
            }
            // serde_json's column counts bytes of the line.
            let start: usize = text
                .split_inclusive('\n')
                .take(e.line() - 1)
                .map(str::len)
                .sum();
            let offset = start + e.column().saturating_sub(1);
            let (line, column, excerpt) = locate(text, offset);
            format!("line {line}, column {column}: {message}{excerpt}")
        }),
    };
    parsed
        .map_err(|message| Error::Parse {
            path: path.map(|p| p.display().to_string()),
            format: format.name(),
            message,
        })?
        .into_robot(format, path)
}

/// The bytes of a robot file, refusing what is not a regular file before reading from it: a
/// FIFO would block the reader until a writer comes (and Ctrl-C with it), a device such as
/// `/dev/zero` never ends. A directory is an [`Error::Io`] (its kind
/// [`std::io::ErrorKind::IsADirectory`]), like any other file that cannot be read.
fn read_file(path: &Path) -> Result<Vec<u8>> {
    use std::io::Read;
    let io = |e: std::io::Error| Error::Io {
        path: path.display().to_string(),
        message: format!("cannot read robot file: {e}"),
        kind: e.kind(),
    };
    let check = |meta: &std::fs::Metadata| -> Result<()> {
        let kind = meta.file_type();
        if kind.is_file() {
            return Ok(());
        }
        if kind.is_dir() {
            return Err(io(std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "is a directory",
            )));
        }
        Err(Error::NotAFile {
            path: path.display().to_string(),
            what: file_kind(&kind),
        })
    };
    // The kind before opening (opening a FIFO blocks), and again of what was opened.
    check(&std::fs::metadata(path).map_err(io)?)?;
    let mut file = std::fs::File::open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    check(&meta)?;
    let mut bytes = Vec::new();
    bytes
        .try_reserve_exact(usize::try_from(meta.len()).unwrap_or(usize::MAX))
        .map_err(|_| {
            io(std::io::Error::new(
                std::io::ErrorKind::OutOfMemory,
                format!("{} bytes do not fit in memory", meta.len()),
            ))
        })?;
    file.read_to_end(&mut bytes).map_err(io)?;
    Ok(bytes)
}

/// What a file that is not a regular file is, for messages.
fn file_kind(kind: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if kind.is_socket() {
            return "a socket";
        }
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
    }
    let _ = kind;
    "not a regular file"
}

/// The text of a robot file's bytes, or an [`Error::Parse`] at the first byte that is not
/// UTF-8 (line, column and byte offset).
fn utf8<'a>(bytes: &'a [u8], format: Format, path: &Path) -> Result<&'a str> {
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        // The valid text before the bad byte: its lines and the characters of the last.
        let valid = std::str::from_utf8(&bytes[..at]).unwrap_or_default();
        let line = valid.bytes().filter(|&b| b == b'\n').count() + 1;
        let column = valid.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Error::Parse {
            path: Some(path.display().to_string()),
            format: format.name(),
            message: format!(
                "line {line}, column {column}: byte 0x{:02x} (offset {at}) is not UTF-8 text \
                 (robot files are UTF-8)",
                bytes[at]
            ),
        }
    })
}

fn write(robot: &Robot, format: Format) -> Result<String> {
    let file = RobotFile::of(robot);
    let unrepresentable = |what: String| Error::Unrepresentable {
        format: format.name(),
        what,
    };
    match format {
        Format::Toml => toml::to_string(&file)
            .map(|body| format!("# trunk-kinematics robot description\n{body}"))
            .map_err(|e| unrepresentable(e.to_string())),
        Format::Json => {
            // JSON has no infinities (serde_json would silently write `null`); only the angle
            // limits written can hold one in a valid robot (a lock is written as `lock`, `dof`
            // or `brake`, and its link's `angle_limits` only where a free angle has a range).
            for (i, raw) in file.links.iter().enumerate() {
                if let Some(Exactly(limits)) = &raw.angle_limits
                    && limits.iter().flat_map(|l| l.0).any(|v| !v.is_finite())
                {
                    let limits = limits.map(|l| l.0);
                    return Err(unrepresentable(format!(
                        "link {}: angle_limits {limits:?} are not finite, which JSON cannot hold (use TOML)",
                        i + 1
                    )));
                }
            }
            serde_json::to_string_pretty(&file)
                .map(|body| body + "\n")
                .map_err(|e| unrepresentable(e.to_string()))
        }
    }
}

impl Robot {
    /// The body of [`format::from_toml_str`](crate::io::format::from_toml_str).
    pub(crate) fn from_toml_str(text: &str) -> Result<Robot> {
        parse(text, Format::Toml, None)
    }

    /// The body of [`format::from_json_str`](crate::io::format::from_json_str).
    pub(crate) fn from_json_str(text: &str) -> Result<Robot> {
        parse(text, Format::Json, None)
    }

    /// The body of [`format::to_toml_string`](crate::io::format::to_toml_string).
    pub(crate) fn to_toml_string(&self) -> Result<String> {
        write(self, Format::Toml)
    }

    /// The body of [`format::to_json_string`](crate::io::format::to_json_string).
    pub(crate) fn to_json_string(&self) -> Result<String> {
        write(self, Format::Json)
    }

    /// The body of [`format::load`](crate::io::format::load).
    pub(crate) fn load(path: impl AsRef<Path>) -> Result<Robot> {
        let path = path.as_ref();
        let format = Format::of_path(path)?;
        let bytes = read_file(path)?;
        parse(utf8(&bytes, format, path)?, format, Some(path))
    }

    /// The body of [`format::save`](crate::io::format::save).
    pub(crate) fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let text = write(self, Format::of_path(path)?)?;
        let io = |e: std::io::Error| Error::Io {
            path: path.display().to_string(),
            message: format!("cannot write robot file: {e}"),
            kind: e.kind(),
        };
        super::atomic_write(path, text.as_bytes()).map_err(io)
    }
}

/// The robot as a TOML description; [`from_toml_str`] gives it back identically.
pub fn to_toml_string(robot: &Robot) -> Result<String> {
    robot.to_toml_string()
}

/// The robot as a JSON description; [`from_json_str`] gives it back identically.
/// Fails with [`Error::Unrepresentable`] for infinite angle limits, which JSON cannot hold.
pub fn to_json_string(robot: &Robot) -> Result<String> {
    robot.to_json_string()
}

/// Write the robot to a file, TOML or JSON by its extension (`.toml` or `.json`, any case);
/// [`load`] gives it back identically. The file is replaced atomically if it exists:
/// the text goes to a temporary file created exclusively beside it (never through a
/// symbolic link, under an unpredictable name), flushed to disk, then renamed over it, so
/// that a failed or interrupted write leaves the old file whole (and no temporary file),
/// and concurrent saves to one path leave one complete file.
pub fn save(robot: &Robot, path: impl AsRef<Path>) -> Result<()> {
    robot.save(path)
}

/// Parse a robot description in TOML (schema in [`crate::io::format`]).
pub fn from_toml_str(text: &str) -> Result<Robot> {
    Robot::from_toml_str(text)
}

/// Parse a robot description in JSON (schema in [`crate::io::format`]).
pub fn from_json_str(text: &str) -> Result<Robot> {
    Robot::from_json_str(text)
}

/// Read a robot file, TOML or JSON by its extension (`.toml` or `.json`, any case).
///
/// Errors name the file: [`Error::UnknownFormat`], [`Error::Io`], [`Error::NotAFile`] (a
/// FIFO, socket or device: refused before anything is read from it, so a FIFO without a
/// writer never blocks the call), [`Error::Parse`] (with line and column, also for a byte
/// that is not UTF-8; a message quotes at most a short excerpt of the line) and
/// [`Error::InvalidRobot`] (with the link).
pub fn load(path: impl AsRef<Path>) -> Result<Robot> {
    Robot::load(path)
}

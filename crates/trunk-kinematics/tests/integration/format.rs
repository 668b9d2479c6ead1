//! Robot description files: exact round trips, the example files, and every kind of bad file.
#![cfg(feature = "serde")]

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::common::*;
use proptest::prelude::*;
use trunk_kinematics::{Action, Error, Feed, Link, Mat3, Robot, Vec3};

/// A fresh path in a new directory under the system's temporary directory (no file is
/// created); the directory is removed when this is dropped.
struct TempPath {
    dir: PathBuf,
    path: PathBuf,
}

impl std::ops::Deref for TempPath {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for TempPath {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

impl Drop for TempPath {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn temp_path(file_name: &str) -> TempPath {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "trunk-kinematics-format-{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(file_name);
    TempPath { dir, path }
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots")
        .join(name)
}

/// A link with random limits on top of [`arb_link`].
fn arb_limited_link() -> impl Strategy<Value = Link> {
    (
        arb_link(),
        prop::option::of(0.0f64..=std::f64::consts::PI),
        prop::option::of(prop::array::uniform3((-4.0f64..0.0, 0.0f64..4.0))),
    )
        .prop_map(|(mut link, bend, limits)| {
            if let Some(b) = bend {
                link = link.with_bend_limit(b);
            }
            if let Some(l) = limits {
                link = link.with_angle_limits(l.map(|(lo, hi)| [lo, hi]));
            }
            link
        })
}

/// A random robot with limits, an order and (maybe) a name and units that need quoting.
fn arb_robot() -> impl Strategy<Value = Robot> {
    (
        prop::collection::vec(arb_limited_link(), 1..=8),
        arb_order(),
        prop::option::of("[a-zA-Z0-9 _\"'\\\\#\\[\\]{}=\u{e9}\u{3bb}\n-]{0,16}"),
        prop::option::of(prop::sample::select(vec!["m", "mm", "cm", ""])),
        prop::option::of(prop::option::of((0.0f64..=1.0, 0.0f64..=1.0))),
    )
        .prop_map(|(links, order, name, units, feed)| {
            let mut robot = Robot::with_order(links, order).unwrap();
            // A feed axis: the whole travel, or a range of fractions of the length (both
            // ends of [0, L] included).
            let total = robot.total_length();
            robot = match feed {
                None => robot,
                Some(None) => robot.with_feed(Feed::new()).unwrap(),
                Some(Some((a, b))) => {
                    let (lo, hi) = (a.min(b) * total, (a.max(b) * total).min(total));
                    robot.with_feed(Feed::with_range(lo, hi)).unwrap()
                }
            };
            if let Some(name) = name {
                robot = robot.with_name(name);
            }
            if let Some(units) = units {
                robot = robot.with_units(units);
            }
            robot
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn strings_round_trip_exactly(robot in arb_robot()) {
        let toml = trunk_kinematics::io::format::to_toml_string(&robot).unwrap();
        prop_assert_eq!(&trunk_kinematics::io::format::from_toml_str(&toml).unwrap(), &robot, "{}", toml);
        let json = trunk_kinematics::io::format::to_json_string(&robot).unwrap();
        prop_assert_eq!(&trunk_kinematics::io::format::from_json_str(&json).unwrap(), &robot, "{}", json);
    }

    #[test]
    fn files_round_trip_exactly(robot in arb_robot(), ext in prop::sample::select(vec!["toml", "json", "TOML"])) {
        let path = temp_path(&format!("robot.{ext}"));
        trunk_kinematics::io::format::save(&robot, &path).unwrap();
        prop_assert_eq!(trunk_kinematics::io::format::load(&path).unwrap(), robot);
    }
}

#[test]
fn round_trip_keeps_straight_and_curved_apart() {
    // A curved link along z is not a straight link: both must come back as they were.
    let robot = Robot::new(vec![
        Link::straight(2.0),
        Link::curved(Vec3::new(0.0, 0.0, 2.0)),
        Link::curved(Vec3::new(0.1, -0.2, 0.3)).with_end_face(rotation([0.1, 1.2, -2.9])),
    ])
    .unwrap();
    let toml = trunk_kinematics::io::format::to_toml_string(&robot).unwrap();
    assert_eq!(toml.matches("length = ").count(), 1, "{toml}");
    assert_eq!(toml.matches("line = ").count(), 2, "{toml}");
    assert!(toml.contains("end_face = "), "{toml}");
    assert_eq!(
        trunk_kinematics::io::format::from_toml_str(&toml).unwrap(),
        robot
    );
    assert_eq!(
        trunk_kinematics::io::format::from_json_str(
            &trunk_kinematics::io::format::to_json_string(&robot).unwrap()
        )
        .unwrap(),
        robot
    );
}

#[test]
fn infinite_limits_round_trip_in_toml_and_are_refused_by_json() {
    let lims = [[f64::NEG_INFINITY, 1.0], [-1.0, f64::INFINITY], [0.0, 0.0]];
    let robot = Robot::new(vec![
        Link::straight(1.0),
        Link::straight(1.0).with_angle_limits(lims),
    ])
    .unwrap();
    let toml = trunk_kinematics::io::format::to_toml_string(&robot).unwrap();
    assert_eq!(
        trunk_kinematics::io::format::from_toml_str(&toml).unwrap(),
        robot,
        "{toml}"
    );
    let err = trunk_kinematics::io::format::to_json_string(&robot).unwrap_err();
    assert!(
        matches!(err, Error::Unrepresentable { format: "JSON", .. }),
        "{err}"
    );
    assert!(err.to_string().contains("link 2"), "{err}");
    let path = temp_path("robot.json");
    assert!(trunk_kinematics::io::format::save(&robot, &path).is_err());
    assert!(
        !path.exists(),
        "nothing is written for a robot JSON cannot hold"
    );
}

#[test]
fn defaults_and_end_face_forms() {
    let robot = trunk_kinematics::io::format::from_toml_str(
        r#"
        [[links]]
        length = 3
        [[links]]
        line = [1, 2, 2]
        end_face_rpy = [0.3, -0.4, 1.1]
        bend_limit = 1.5
        angle_limits = [[-1, 1], [-2, 2], [-3, 3]]
        "#,
    )
    .unwrap();
    assert_eq!((robot.name(), robot.units()), (None, None));
    assert!(robot.order().is_xyz());
    let [a, b] = robot.links() else { panic!() };
    assert_eq!(a, &Link::straight(3.0));
    assert_eq!(b.action(), Action::Direct);
    assert_eq!(b.length(), 3.0);
    let e = b.end_face().unwrap();
    let expected = rotation([0.3, -0.4, 1.1]);
    assert!((e - expected).abs().max() < 1e-15, "{e} vs {expected}");
    assert_eq!(b.bend_limit(), Some(1.5));
    assert_eq!(
        b.angle_limits(),
        Some(&[[-1.0, 1.0], [-2.0, 2.0], [-3.0, 3.0]])
    );

    // The matrix form is read row by row.
    let m = rotation([0.0, 0.0, 0.5]);
    let json = format!(
        r#"{{"order": "zyx", "links": [{{"line": [0, 1, 0], "action": "inverse",
             "end_face": [[{}, {}, {}], [{}, {}, {}], [{}, {}, {}]]}}]}}"#,
        m[(0, 0)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 0)],
        m[(1, 1)],
        m[(1, 2)],
        m[(2, 0)],
        m[(2, 1)],
        m[(2, 2)]
    );
    let robot = trunk_kinematics::io::format::from_json_str(&json).unwrap();
    assert_eq!(robot.order().to_string(), "zyx");
    assert_eq!(robot.links()[0].action(), Action::Inverse);
    assert_eq!(robot.links()[0].end_face(), Some(&m));
}

#[test]
fn example_files() {
    // The robot files live in the repository's `robots/`, outside the crate: a packaged copy
    // of the crate (`cargo package`) has none of them.
    if !example("table1.toml").is_file() {
        eprintln!("example_files: skipped, no repository robots/ next to this crate");
        return;
    }
    let table1 = trunk_kinematics::io::format::load(example("table1.toml")).unwrap();
    assert_eq!(
        table1,
        trunk_kinematics::data::paper_six_link(1.0)
            .unwrap()
            .with_name("paper-table1")
            .with_units("m")
    );
    assert_eq!(
        trunk_kinematics::io::format::load(example("table1.json")).unwrap(),
        table1
    );

    let table2 = trunk_kinematics::io::format::load(example("table2.toml")).unwrap();
    assert_eq!(
        table2,
        Robot::new(vec![
            Link::straight(300f64.sqrt()).with_action(Action::Inverse),
            Link::straight(675f64.sqrt()),
        ])
        .unwrap()
        .with_name("paper-table2")
        .with_units("m")
    );
    // Row 1 of Table 2: at zero angles both links stand on z, their lengths those of the
    // desired projections (10,10,10) and (15,15,15).
    let end = table2.fk(&[[0.0; 3]; 2]).unwrap().end();
    assert!((end - Vec3::new(0.0, 0.0, 300f64.sqrt() + 675f64.sqrt())).norm() < 1e-12);
}

/// Parse `text` as TOML (or JSON) from a file, and return the error and its message.
fn load_error(file_name: &str, text: &str) -> (Error, String) {
    let path = temp_path(file_name);
    std::fs::write(&path, text).unwrap();
    let err = trunk_kinematics::io::format::load(&path).unwrap_err();
    let message = err.to_string();
    assert!(
        message.contains(&path.display().to_string()),
        "the error names the file: {message}"
    );
    (err, message)
}

fn assert_contains(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(message.contains(part), "{part:?} not in: {message}");
    }
}

const TWO_LINKS_TOML: &str = "name = \"bad\"\n\n[[links]]\nlength = 1.0\n\n[[links]]\n";

#[test]
fn link_needs_exactly_one_of_length_and_line() {
    let (err, msg) = load_error("r.toml", &format!("{TWO_LINKS_TOML}action = \"direct\"\n"));
    assert!(
        matches!(err, Error::Parse { format: "TOML", .. }),
        "{err:?}"
    );
    assert_contains(&msg, &["link 2:", "`length`", "`line`", "neither"]);

    let (_, msg) = load_error(
        "r.toml",
        &format!("{TWO_LINKS_TOML}length = 1.0\nline = [0, 0, 1]\n"),
    );
    assert_contains(&msg, &["link 2:", "not both"]);

    let json = r#"{"links": [{"length": 1.0},
        {"action": "inverse"}]}"#;
    let (err, msg) = load_error("r.json", json);
    assert!(
        matches!(err, Error::Parse { format: "JSON", .. }),
        "{err:?}"
    );
    assert_contains(&msg, &["link 2:", "neither"]);
}

#[test]
fn unknown_field_is_named_with_its_line() {
    let (_, msg) = load_error("r.toml", &format!("{TWO_LINKS_TOML}lenght = 1.0\n"));
    assert_contains(&msg, &["line 7", "unknown field `lenght`"]);
    let (_, msg) = load_error("r.toml", "colour = \"red\"\n[[links]]\nlength = 1.0\n");
    assert_contains(&msg, &["line 1", "unknown field `colour`"]);
    let (_, msg) = load_error("r.json", "{\"links\": [{\"length\": 1.0,\n \"mass\": 2}]}");
    assert_contains(&msg, &["line 2", "unknown field `mass`"]);
}

#[test]
fn wrong_type_is_named_with_its_line() {
    let (_, msg) = load_error("r.toml", &format!("{TWO_LINKS_TOML}length = \"ten\"\n"));
    assert_contains(&msg, &["line 7", "invalid type", "ten"]);
    let (_, msg) = load_error("r.toml", &format!("{TWO_LINKS_TOML}line = [1, 2]\n"));
    assert_contains(&msg, &["line 7", "invalid length 2"]);
    let (_, msg) = load_error("r.json", "{\"links\": [{\"length\": 1.0}],\n\"name\": 7}");
    assert_contains(&msg, &["line 2", "invalid type"]);
    let (_, msg) = load_error("r.toml", "links = 3\n");
    assert_contains(&msg, &["line 1", "invalid type"]);
}

#[test]
fn bad_action_and_order_are_named_with_their_line() {
    let (_, msg) = load_error(
        "r.toml",
        &format!("{TWO_LINKS_TOML}length = 1.0\naction = \"sideways\"\n"),
    );
    assert_contains(&msg, &["line 8", "sideways", "`direct`", "`inverse`"]);
    let (_, msg) = load_error(
        "r.json",
        "{\"order\": \"xxy\",\n \"links\": [{\"length\": 1}]}",
    );
    assert_contains(&msg, &["line 1", "\"xxy\"", "permutation"]);
}

#[test]
fn invalid_robots_name_the_file_and_the_link() {
    let (err, msg) = load_error("r.toml", &format!("{TWO_LINKS_TOML}length = -2.0\n"));
    let Error::InvalidRobot { source, .. } = &err else {
        panic!("{err:?}")
    };
    assert!(
        matches!(**source, Error::InvalidLink { link: 2, .. }),
        "{source:?}"
    );
    assert_contains(&msg, &["link 2", "length must be positive", "-2"]);

    let (_, msg) = load_error("r.json", r#"{"links": []}"#);
    assert_contains(&msg, &["at least one link"]);
    let (_, msg) = load_error("r.toml", "[[links]]\nlength = 1\nbend_limit = 4.0\n");
    assert_contains(&msg, &["link 1", "bend limit"]);
    let (_, msg) = load_error(
        "r.toml",
        "[[links]]\nlength = 1\nend_face = [[1, 0, 0], [0, 1, 0], [0, 0, 2]]\n",
    );
    assert_contains(&msg, &["link 1", "end face is not a rotation"]);
    let (_, msg) = load_error(
        "r.toml",
        "[[links]]\nlength = 1\nend_face = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nend_face_rpy = [0, 0, 0]\n",
    );
    assert_contains(
        &msg,
        &["link 1:", "`end_face_rpy` or `end_face`", "not both"],
    );
    let (_, msg) = load_error("r.toml", "[[links]]\nline = [0, 0, 0]\n");
    assert_contains(&msg, &["link 1", "positive length"]);
}

#[test]
fn syntax_errors_carry_line_and_column() {
    let (_, msg) = load_error("r.toml", "[[links]]\nlength = = 1\n");
    assert_contains(&msg, &["line 2, column"]);
    let (_, msg) = load_error("r.json", "{\"links\": [\n{\"length\": 1,}]}");
    assert_contains(&msg, &["line 2, column"]);
    let (_, msg) = load_error("r.toml", "");
    assert_contains(&msg, &["missing field `links`"]);
}

#[test]
fn string_errors_say_where_they_came_from() {
    let err = trunk_kinematics::io::format::from_toml_str("[[links]]\nlength = -1\n").unwrap_err();
    assert_eq!(
        err.to_string(),
        "<string>: link 1: length must be positive, got -1"
    );
    let err = trunk_kinematics::io::format::from_json_str("{").unwrap_err();
    assert!(matches!(
        err,
        Error::Parse {
            path: None,
            format: "JSON",
            ..
        }
    ));
    assert!(
        err.to_string()
            .starts_with("<string>: invalid JSON robot description"),
        "{err}"
    );
}

#[test]
fn unreadable_path_and_unknown_extension() {
    let missing = temp_path("missing.toml");
    let err = trunk_kinematics::io::format::load(&missing).unwrap_err();
    assert!(
        matches!(
            err,
            Error::Io {
                kind: std::io::ErrorKind::NotFound,
                ..
            }
        ),
        "{err:?}"
    );
    assert_contains(
        &err.to_string(),
        &[&missing.display().to_string(), "cannot read"],
    );

    // A directory cannot be written as a file.
    let dir = temp_path("robot.toml");
    std::fs::create_dir_all(&dir).unwrap();
    let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    let err = trunk_kinematics::io::format::save(&robot, &dir).unwrap_err();
    assert!(matches!(err, Error::Io { .. }), "{err:?}");
    assert_contains(&err.to_string(), &["robot.toml", "cannot write"]);

    for (name, ext) in [
        ("robot.yaml", "\"yaml\""),
        ("robot", "\"\""),
        ("robot.toml.bak", "\"bak\""),
    ] {
        let err = trunk_kinematics::io::format::load(name).unwrap_err();
        assert!(matches!(err, Error::UnknownFormat { .. }), "{err:?}");
        assert_contains(&err.to_string(), &[name, ext, ".toml", ".json"]);
        let path = temp_path(name);
        let err = trunk_kinematics::io::format::save(&robot, &path).unwrap_err();
        assert!(matches!(err, Error::UnknownFormat { .. }), "{err:?}");
        assert!(!path.exists());
    }
}

#[test]
fn matrix_end_face_is_written_exactly() {
    let face: Mat3 = rotation([2.0, 1.0, -0.5]);
    let robot = Robot::new(vec![Link::straight(1.0).with_end_face(face)]).unwrap();
    let back = trunk_kinematics::io::format::from_toml_str(
        &trunk_kinematics::io::format::to_toml_string(&robot).unwrap(),
    )
    .unwrap();
    assert_eq!(back.links()[0].end_face(), Some(&face));
}

/// Fixed-size arrays take exactly their size, in both formats: an extra or a missing value is
/// an error with the count, never a silent truncation.
#[test]
fn fixed_size_arrays_refuse_extra_and_missing_values() {
    let cases = [
        (
            "line = [0.0, 1.0, 1.0, 99.0]",
            r#""line": [0.0, 1.0, 1.0, 99.0]"#,
            4,
            3,
        ),
        ("line = [0.0, 1.0]", r#""line": [0.0, 1.0]"#, 2, 3),
        (
            "length = 1.0\nend_face_rpy = [0.1, 0.0, 0.0, 0.0]",
            r#""length": 1.0, "end_face_rpy": [0.1, 0.0, 0.0, 0.0]"#,
            4,
            3,
        ),
        (
            "length = 1.0\nend_face = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0, 0.0]]",
            r#""length": 1.0, "end_face": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0, 0.0]]"#,
            4,
            3,
        ),
        (
            "length = 1.0\nangle_limits = [[-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0]]",
            r#""length": 1.0, "angle_limits": [[-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0]]"#,
            4,
            3,
        ),
        (
            "length = 1.0\nangle_limits = [[-1.0, 1.0, 2.0], [-1.0, 1.0], [-1.0, 1.0]]",
            r#""length": 1.0, "angle_limits": [[-1.0, 1.0, 2.0], [-1.0, 1.0], [-1.0, 1.0]]"#,
            3,
            2,
        ),
    ];
    for (toml_link, json_link, found, want) in cases {
        let toml = format!("[[links]]\n{toml_link}\n");
        let json = format!(r#"{{"links": [{{{json_link}}}]}}"#);
        for err in [
            trunk_kinematics::io::format::from_toml_str(&toml).unwrap_err(),
            trunk_kinematics::io::format::from_json_str(&json).unwrap_err(),
        ] {
            assert!(matches!(err, Error::Parse { .. }), "{err}");
            let text = err.to_string();
            assert!(
                text.contains(&format!(
                    "invalid length {found}, expected an array of exactly {want}"
                )),
                "{toml_link}: {text}"
            );
        }
    }
    // The right sizes still load.
    let ok = "[[links]]\nline = [0.0, 1.0, 1.0]\nangle_limits = [[-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0]]\n";
    assert_eq!(
        trunk_kinematics::io::format::from_toml_str(ok)
            .unwrap()
            .links()[0]
            .line(),
        &Vec3::new(0.0, 1.0, 1.0)
    );
}

/// `save` replaces a file whole and leaves nothing else behind; a write that fails leaves the
/// old entry as it was and no temporary file.
#[test]
fn save_replaces_atomically_and_cleans_up_after_a_failure() {
    let robot = trunk_kinematics::data::paper_six_link(1.0).unwrap();
    let path = temp_path("robot.toml");
    std::fs::write(&*path, "old contents").unwrap();
    trunk_kinematics::io::format::save(&robot, &*path).unwrap();
    assert_eq!(trunk_kinematics::io::format::load(&*path).unwrap(), robot);
    let dir = path.parent().unwrap();
    let entries = |d: &Path| -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    assert_eq!(entries(dir), ["robot.toml"]);
    // A directory in the way: the rename fails, the directory and its contents stay, and the
    // temporary file is gone.
    let blocked = dir.join("blocked.json");
    std::fs::create_dir(&blocked).unwrap();
    std::fs::write(blocked.join("inside"), "kept").unwrap();
    let err = trunk_kinematics::io::format::save(&robot, &blocked).unwrap_err();
    assert!(matches!(err, Error::Io { .. }), "{err}");
    assert!(err.to_string().contains("blocked.json"), "{err}");
    assert_eq!(
        std::fs::read_to_string(blocked.join("inside")).unwrap(),
        "kept"
    );
    assert_eq!(entries(dir), ["blocked.json", "robot.toml"]);
    // A missing folder: an error naming the path, nothing created.
    let err =
        trunk_kinematics::io::format::save(&robot, dir.join("missing").join("r.toml")).unwrap_err();
    assert!(matches!(err, Error::Io { .. }), "{err}");
    assert_eq!(entries(dir), ["blocked.json", "robot.toml"]);
}

#[test]
fn a_byte_that_is_not_utf8_is_a_parse_error_at_its_place() {
    let path = temp_path("r.toml");
    std::fs::write(&path, b"[[links]]\nlength = 1.0\nname = \"r\xe9\"\n").unwrap();
    let err = trunk_kinematics::io::format::load(&path).unwrap_err();
    assert!(matches!(err, Error::Parse { .. }), "{err:?}");
    assert_contains(
        &err.to_string(),
        &[
            &path.display().to_string(),
            "line 3, column 10: byte 0xe9 (offset 32) is not UTF-8",
        ],
    );
}

#[test]
fn errors_quote_a_short_excerpt_of_a_long_line() {
    let long = "k".repeat(600_000);
    for (name, text, parts) in [
        (
            "r.toml",
            format!("a = {}", "[".repeat(600_000)),
            &["line 1, column"][..],
        ),
        (
            "r.toml",
            format!("[[links]]\nlength = 1.0\n{long} = 1\n"),
            &["line 3, column 1: unknown field `kkkk", "...`"][..],
        ),
        (
            "r.json",
            format!("{{\"links\": [{{\"length\": 1.0, \"{long}\": 1}}]}}"),
            &["line 1, column", "unknown field `kkkk"][..],
        ),
        (
            "r.toml",
            format!("order = \"{long}\"\n[[links]]\nlength = 1.0\n"),
            &["line 1, column 9", "not a permutation"][..],
        ),
    ] {
        let (_, message) = load_error(name, &text);
        assert!(
            message.len() < 600,
            "{} bytes: {}",
            message.len(),
            &message[..300]
        );
        assert_contains(&message, parts);
        // The excerpt: a line of at most about 80 characters and a caret under the fault.
        let excerpt: Vec<&str> = message.lines().filter(|l| l.starts_with("  | ")).collect();
        assert_eq!(excerpt.len(), 2, "{message}");
        assert!(excerpt[0].chars().count() <= 4 + 80 + 6, "{message}");
        assert!(excerpt[1].trim_end().ends_with('^'), "{message}");
    }
    // A short line is quoted whole, the caret under the fault.
    let (_, message) = load_error("r.toml", "[[links]]\nlength = = 1\n");
    assert_contains(
        &message,
        &["line 2, column 10", "\n  | length = = 1\n  |          ^"],
    );
}

#[cfg(unix)]
#[test]
fn a_fifo_is_refused_without_blocking() {
    let path = temp_path("r.toml");
    let made = std::process::Command::new("mkfifo")
        .arg(&*path)
        .status()
        .is_ok_and(|s| s.success());
    if !made {
        return; // no mkfifo here
    }
    let err = trunk_kinematics::io::format::load(&path).unwrap_err();
    assert!(matches!(err, Error::NotAFile { .. }), "{err:?}");
    assert_contains(
        &err.to_string(),
        &[
            &path.display().to_string(),
            "a FIFO (named pipe), not a regular file",
        ],
    );
    let dir = path.dir.join("a directory.toml");
    std::fs::create_dir(&dir).unwrap();
    let err = trunk_kinematics::io::format::load(&dir).unwrap_err();
    assert!(
        matches!(
            err,
            Error::Io {
                kind: std::io::ErrorKind::IsADirectory,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn the_feed_axis_is_read_written_and_checked() {
    let two = "[[links]]\nlength = 1.0\n\n[[links]]\nlength = 2.0\n";
    // Old files have none; `[feed]` alone is the whole travel; a range is kept as written.
    let plain = trunk_kinematics::io::format::from_toml_str(two).unwrap();
    assert_eq!(plain.feed(), None);
    let whole = trunk_kinematics::io::format::from_toml_str(&format!("{two}\n[feed]\n")).unwrap();
    assert_eq!(whole.feed(), Some(Feed::new()));
    assert_eq!(trunk_kinematics::body::depth_range(&whole), [0.0, 3.0]);
    let toml = format!("feed = {{ range = [0.5, 2.5] }}\n{two}");
    let ranged = trunk_kinematics::io::format::from_toml_str(&toml).unwrap();
    assert_eq!(ranged.feed().and_then(|f| f.range()), Some([0.5, 2.5]));
    let json = r#"{"links": [{"length": 1.0}, {"length": 2.0}], "feed": {"range": [0.0, 3.0]}}"#;
    let from_json = trunk_kinematics::io::format::from_json_str(json).unwrap();
    assert_eq!(
        from_json.feed(),
        Some(Feed::new()),
        "the whole travel, declared"
    );
    assert_eq!(from_json, whole);
    for robot in [&whole, &ranged, &from_json] {
        let text = trunk_kinematics::io::format::to_toml_string(robot).unwrap();
        assert_eq!(
            &trunk_kinematics::io::format::from_toml_str(&text).unwrap(),
            robot
        );
        let text = trunk_kinematics::io::format::to_json_string(robot).unwrap();
        assert_eq!(
            &trunk_kinematics::io::format::from_json_str(&text).unwrap(),
            robot
        );
    }
    // Bad values name the key and the file.
    for (feed, parts) in [
        (
            "[feed]\nrange = [2.0, 1.0]\n",
            &["feed.range: [2, 1] has min > max"][..],
        ),
        (
            "[feed]\nrange = [-0.5, 1.0]\n",
            &["feed.range: [-0.5, 1]", "within [0, 3]"][..],
        ),
        (
            "[feed]\nrange = [0.0, 3.5]\n",
            &["feed.range: [0, 3.5]", "within [0, 3]"][..],
        ),
        (
            "[feed]\nrange = [nan, 1.0]\n",
            &["feed.range: [NaN, 1] is not finite"][..],
        ),
        ("[feed]\nrange = [1.0]\n", &["line 8", "exactly 2"][..]),
        (
            "[feed]\ntravel = [0.0, 1.0]\n",
            &["line 8", "unknown field `travel`"][..],
        ),
    ] {
        let (err, message) = load_error("robot.toml", &format!("{two}\n{feed}"));
        assert!(matches!(err, Error::Parse { .. }), "{err:?}");
        assert_contains(&message, parts);
    }
    let (_, message) = load_error("robot.toml", &format!("feed = true\n{two}"));
    assert_contains(&message, &["line 1", "invalid type", "feed"]);
    let json = r#"{"links": [{"length": 1.0}], "feed": {"range": [0.0, 2.0]}}"#;
    let (_, message) = load_error("robot.json", json);
    assert_contains(
        &message,
        &["invalid JSON robot description", "feed.range: [0, 2]"],
    );
    // A robot's locks keep its feed axis.
    let locked = ranged.clone().with_two_dof(&[0], 0.0).unwrap();
    assert_eq!(locked.feed(), ranged.feed());
}

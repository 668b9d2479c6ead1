//! Arbitrary bytes as a TOML and as a JSON robot description, as a string (lossy UTF-8) and as
//! the raw bytes of a robot file (`io::format::load`, so that bytes that are not UTF-8 reach the
//! loader). Parsing may fail (with an error, never a panic), and every error message is short
//! (at most `MAX_MESSAGE` bytes besides the file's name, however long the input's lines); a
//! robot that parses must write and read back identically in both formats (JSON may refuse
//! infinite limits with an error) and have finite forward kinematics at zero.
#![no_main]

use std::path::PathBuf;
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use trunk_kinematics::Robot;

/// The longest error message accepted: the parser's message cut to 300 characters, an excerpt
/// of 80, the place and the format's name (characters of up to 4 bytes).
const MAX_MESSAGE: usize = 2000;

/// Files of this process (one per format), rewritten for every input.
fn file(extension: &str) -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    let dir = DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("robot-file-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary directory");
        dir
    });
    dir.join(format!("robot.{extension}"))
}

fn check_error(err: &trunk_kinematics::Error, path: Option<&PathBuf>) {
    let message = err.to_string();
    let name = path.map_or(0, |p| p.display().to_string().len());
    assert!(
        message.len() <= MAX_MESSAGE + 2 * name,
        "an error message of {} bytes: {}...",
        message.len(),
        &message[..message.floor_char_boundary(400)]
    );
}

fn check(robot: &Robot) {
    let toml = trunk_kinematics::io::format::to_toml_string(&robot)
        .expect("every robot can be written as TOML");
    let back = trunk_kinematics::io::format::from_toml_str(&toml)
        .unwrap_or_else(|e| panic!("TOML round trip failed: {e}\n{toml}"));
    assert_eq!(&back, robot, "TOML round trip differs:\n{toml}");
    match trunk_kinematics::io::format::to_json_string(&robot) {
        Ok(json) => {
            let back = trunk_kinematics::io::format::from_json_str(&json)
                .unwrap_or_else(|e| panic!("JSON round trip failed: {e}\n{json}"));
            assert_eq!(&back, robot, "JSON round trip differs:\n{json}");
        }
        Err(trunk_kinematics::Error::Unrepresentable { .. }) => {}
        Err(e) => panic!("unexpected JSON write error: {e}"),
    }
    let zeros = vec![[0.0; 3]; robot.len()];
    let pose = robot.fk(&zeros).expect("FK of zeros");
    for p in &pose.positions {
        assert!(
            p.iter().all(|v| v.is_finite()),
            "FK of zeros not finite: {p:?}"
        );
    }
    assert!(robot.total_length().is_finite());
    let _ = trunk_kinematics::io::urdf::to_urdf(&robot, "fuzz");
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    for parsed in [trunk_kinematics::io::format::from_toml_str(&text), trunk_kinematics::io::format::from_json_str(&text)] {
        match parsed {
            Ok(robot) => check(&robot),
            Err(e) => check_error(&e, None),
        }
    }
    // A byte-order mark in front changes nothing: the same robot, or an error of the same kind.
    let marked = format!("\u{feff}{text}");
    for (plain, with_mark) in [
        (trunk_kinematics::io::format::from_toml_str(&text), trunk_kinematics::io::format::from_toml_str(&marked)),
        (trunk_kinematics::io::format::from_json_str(&text), trunk_kinematics::io::format::from_json_str(&marked)),
    ] {
        match (plain, with_mark) {
            (Ok(a), Ok(b)) => assert_eq!(trunk_kinematics::io::format::to_toml_string(&a).ok(), trunk_kinematics::io::format::to_toml_string(&b).ok()),
            (Err(_), Err(e)) => check_error(&e, None),
            (a, b) => panic!("a byte-order mark changed the outcome: {a:?} / {b:?}"),
        }
    }
    for extension in ["toml", "json"] {
        let path = file(extension);
        std::fs::write(&path, data).expect("the fuzz input written");
        match trunk_kinematics::io::format::load(&path) {
            Ok(robot) => {
                assert!(std::str::from_utf8(data).is_ok(), "bytes not UTF-8 loaded");
                check(&robot);
            }
            Err(e) => check_error(&e, Some(&path)),
        }
    }
});

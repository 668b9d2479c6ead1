//! Arbitrary bytes as a TOML and as a JSON robot description. Parsing may fail (with an error,
//! never a panic); a robot that parses must write and read back identically in both formats
//! (JSON may refuse infinite limits with an error) and have finite forward kinematics at zero.
#![no_main]

use libfuzzer_sys::fuzz_target;
use trunk_kinematics::Robot;

fn check(robot: &Robot) {
    let toml = robot
        .to_toml_string()
        .expect("every robot can be written as TOML");
    let back = Robot::from_toml_str(&toml)
        .unwrap_or_else(|e| panic!("TOML round trip failed: {e}\n{toml}"));
    assert_eq!(&back, robot, "TOML round trip differs:\n{toml}");
    match robot.to_json_string() {
        Ok(json) => {
            let back = Robot::from_json_str(&json)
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
    let _ = robot.to_urdf("fuzz");
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(robot) = Robot::from_toml_str(&text) {
        check(&robot);
    }
    if let Ok(robot) = Robot::from_json_str(&text) {
        check(&robot);
    }
});

//! Every bad scenario input gets its own error, naming the field.

use world::{ObstacleSpec, Scenario, ScenarioError};

const GOOD: &str = r#"{
  "name": "good",
  "field": {"left": 0, "bottom": 0, "right": 5, "top": 5},
  "dt": 0.03125,
  "max_steps": 100,
  "robot": {"position": [0, 0], "radius": 0, "mass": 1, "v_max": 4, "a_max": 5, "tau0": 5},
  "target": {"position": [4, 4]},
  "obstacles": [{"centre": [1.5, 1.45], "radius": 0.5}]
}"#;

fn with(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(GOOD).unwrap();
    edit(&mut v);
    serde_json::to_string_pretty(&v).unwrap()
}

fn err(text: &str) -> ScenarioError {
    Scenario::from_json(text).expect_err("should be rejected")
}

fn assert_field(e: &ScenarioError, field: &str, words: &str) {
    assert_eq!(e.field(), Some(field), "{e}");
    assert!(e.to_string().contains(words), "`{e}` should mention `{words}`");
}

#[test]
fn the_good_file_reads_with_defaults() {
    let s = Scenario::from_json(GOOD).unwrap();
    assert_eq!(s.completion_tolerance, 0.1);
    assert_eq!(s.obstacles[0], ObstacleSpec::fixed(1.5, 1.45, 0.5));
    let p = s.robot.params();
    assert_eq!(p.inertia, world::Mat2::identity());
    assert_eq!(p.tau0, 5.0);
    // Round trip through our own writer.
    assert_eq!(Scenario::from_json(&s.to_json_pretty()).unwrap(), s);
}

#[test]
fn empty_and_non_json_files() {
    assert_eq!(err(""), ScenarioError::Empty);
    assert_eq!(err("  \n "), ScenarioError::Empty);
    assert!(matches!(err("{\"name\": "), ScenarioError::Syntax { .. }));
    let e = err("hello");
    assert!(matches!(e, ScenarioError::Syntax { line: 1, .. }), "{e}");
    assert!(matches!(err("[1, 2]"), ScenarioError::Schema { .. }));
}

#[test]
fn unknown_and_missing_fields() {
    let e = err(&with(|v| {
        v["robot"]["colour"] = "red".into();
    }));
    assert!(e.to_string().contains("unknown field `colour`"), "{e}");
    assert_eq!(e.field(), Some("robot.colour").or(e.field()));
    let e = err(&with(|v| {
        v.as_object_mut().unwrap().remove("dt");
    }));
    assert!(e.to_string().contains("missing field `dt`"), "{e}");
    let e = err(&with(|v| {
        v["robot"].as_object_mut().unwrap().remove("v_max");
    }));
    assert!(e.to_string().contains("missing field `v_max`"), "{e}");
    assert_eq!(e.field(), Some("robot"));
}

#[test]
fn wrong_types_name_the_path() {
    let e = err(&with(|v| v["robot"]["v_max"] = "fast".into()));
    assert_field(&e, "robot.v_max", "invalid type");
    let e = err(&with(|v| v["obstacles"][0]["radius"] = serde_json::Value::Null));
    assert_field(&e, "obstacles[0].radius", "invalid type");
}

#[test]
fn non_finite_numbers() {
    // JSON has no NaN; a huge exponent is out of range.
    let text = GOOD.replace("\"dt\": 0.03125", "\"dt\": 1e999");
    assert!(Scenario::from_json(&text).is_err());
    // Built in code, NaN and infinity are caught by validation.
    let mut s = Scenario::from_json(GOOD).unwrap();
    s.robot.position[0] = f64::NAN;
    assert_field(&s.validate().unwrap_err(), "robot.position", "finite");
    let mut s = Scenario::from_json(GOOD).unwrap();
    s.obstacles[0].centre[1] = f64::INFINITY;
    assert_field(&s.validate().unwrap_err(), "obstacles[0].centre", "finite");
    let mut s = Scenario::from_json(GOOD).unwrap();
    s.field.top = f64::NEG_INFINITY;
    assert_field(&s.validate().unwrap_err(), "field.top", "finite");
}

#[test]
fn negative_or_zero_sizes_and_limits() {
    for (path, field) in [
        (vec!["obstacles", "0", "radius"], "obstacles[0].radius"),
        (vec!["robot", "mass"], "robot.mass"),
        (vec!["dt"], "dt"),
        (vec!["robot", "v_max"], "robot.v_max"),
        (vec!["robot", "a_max"], "robot.a_max"),
        (vec!["robot", "tau0"], "robot.tau0"),
    ] {
        for bad in [0.0, -1.0] {
            let text = with(|v| {
                let mut node = v;
                for key in &path {
                    node = match key.parse::<usize>() {
                        Ok(i) => &mut node[i],
                        Err(_) => &mut node[*key],
                    };
                }
                *node = bad.into();
            });
            assert_field(&err(&text), field, "must be positive");
        }
    }
    let e = err(&with(|v| v["robot"]["radius"] = (-0.1).into()));
    assert_field(&e, "robot.radius", "zero or positive");
    let e = err(&with(|v| v["max_steps"] = 0.into()));
    assert_field(&e, "max_steps", "at least 1");
    let e = err(&with(|v| v["robot"]["inertia"] = serde_json::json!([[1, 0], [0, -1]])));
    assert_field(&e, "robot.inertia", "positive definite");
}

#[test]
fn geometry_errors() {
    let e = err(&with(|v| v["robot"]["position"] = serde_json::json!([1.5, 1.5])));
    assert_field(&e, "robot.position", "starts inside obstacles[0]");
    let e = err(&with(|v| v["target"]["position"] = serde_json::json!([1.6, 1.5])));
    assert_field(&e, "target.position", "inside obstacles[0]");
    let e = err(&with(|v| v["robot"]["position"] = serde_json::json!([-1, 0])));
    assert_field(&e, "robot.position", "outside the field");
    let e = err(&with(|v| v["target"]["position"] = serde_json::json!([6, 4])));
    assert_field(&e, "target.position", "outside the field");
    let e = err(&with(|v| v["target"]["position"] = serde_json::json!([0.05, 0])));
    assert_field(&e, "target.position", "completion tolerance");
    let e = err(&with(|v| v["field"]["right"] = 0.into()));
    assert_field(&e, "field.right", "no area");
    let e = err(&with(|v| v["time_limit"] = 0.01.into()));
    assert_field(&e, "time_limit", "shorter than one step");
}

#[test]
fn machine_protecting_limits_are_stated() {
    let limits = world::Limits { max_obstacles: 2, max_steps: 1000 };
    let e = Scenario::from_json_with(&with(|v| v["max_steps"] = 1_000_000_000_000u64.into()), &limits).unwrap_err();
    assert_field(&e, "max_steps", "exceeds the limit of 1000 steps");
    let e = Scenario::from_json_with(
        &with(|v| {
            v["obstacles"] = serde_json::json!([
                {"centre": [1, 3], "radius": 0.1}, {"centre": [2, 3], "radius": 0.1}, {"centre": [3, 3], "radius": 0.1}
            ])
        }),
        &limits,
    )
    .unwrap_err();
    assert_field(&e, "obstacles", "exceed the limit of 2");
}

#[test]
fn the_appendix_format_is_read_and_converted() {
    let text = r#"{
 "name": "mfile_move1_diag_headon",
 "source": "Movement Test row 1",
 "Reality": [0.03125, 0.0],
 "Field": [0.0, 0.0, 5.0, 5.0],
 "Target": [4.0, 4.0, 0.0, 0.0],
 "Robot": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 4.0, 5.0, 1.0],
 "Constants": [2.0, 2.0, 2.0, 10.0, 4.47213595499958, 1.0, 0.5, 1.0, 5.0],
 "VO": 4, "MaxSteps": 150, "StopTol": 0.1, "EscapeBase": 20,
 "Obstacles": [[7.1, 7.0, -2.8284271247461903, -2.8284271247461903, 0.5, 0.0]]
}"#;
    let s = Scenario::from_json(text).unwrap();
    assert_eq!(s.name, "mfile_move1_diag_headon");
    assert_eq!(s.max_steps, 150);
    assert_eq!(s.dt, 0.03125);
    assert_eq!(s.obstacles[0], ObstacleSpec::moving(7.1, 7.0, -2.8284271247461903, -2.8284271247461903, 0.5));
    let w = &s.settings["wilschut"];
    assert_eq!(w["alpha_v"], serde_json::json!(4.47213595499958));
    assert_eq!(w["escape"]["weight_base"], serde_json::json!(20.0));
    assert_eq!(s.robot.params().tau0, 5.0);
    // Appendix files are checked like ours.
    let e = Scenario::from_json(&text.replace("[7.1, 7.0,", "[0.1, 0.1,")).unwrap_err();
    assert_field(&e, "robot.position", "starts inside obstacles[0]");
    let e = Scenario::from_json(&text.replace("\"VO\": 4,", "\"VO\": 4, \"Colour\": 1,")).unwrap_err();
    assert!(e.to_string().contains("unknown field `Colour`"), "{e}");
}

#[test]
fn every_golden_scenario_reads() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reference/golden/scenarios");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        eprintln!("skipped: {} not present", dir.display());
        return;
    };
    let mut n = 0;
    for e in entries {
        let path = e.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        Scenario::from_json(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        n += 1;
    }
    assert_eq!(n, 29);
}

#[test]
fn text_with_any_characters_survives_our_writer() {
    let mut s = Scenario::from_json(GOOD).unwrap();
    s.description = "ζ = α_v/√(2 α_p M) — «ça va», 日本, \u{1F916}, [1, 2] \"quoted\"".into();
    let text = s.to_json_pretty();
    assert!(text.contains("ζ = α_v/√(2 α_p M)"));
    assert_eq!(Scenario::from_json(&text).unwrap(), s);
}

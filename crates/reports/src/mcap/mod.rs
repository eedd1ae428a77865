//! Recorded episodes as MCAP files (<https://mcap.dev>) for Foxglove and the other tools that
//! read them: Foxglove's schemas in JSON encoding, log times from the simulated clock.
//!
//! One file holds one scenario and one or more runs of it (as a replay does). Topics:
//!
//! | topic | schema | when |
//! |---|---|---|
//! | `/world` | `foxglove.SceneUpdate` | once: the field's edge, the obstacles at rest, a target at rest |
//! | `/RUN/scene` | `foxglove.SceneUpdate` | every step: the robot and its heading, the trail's newest segment, the moving obstacles and target, the ghosts and virtual obstacles the planner holds |
//! | `/RUN/pose` | `foxglove.PoseInFrame` | every step: the robot's pose in `world` |
//! | `/RUN/lidar` | `foxglove.LaserScan` | every scan, under a lidar |
//! | `/RUN/perceived` | `foxglove.SceneUpdate` | every step, under a lidar: what the planner was given |
//! | `/RUN/command` | `potential_fields.Command` | every step: the control force, the velocity, a unicycle's twist |
//! | `/RUN/flags` | `potential_fields.Flags` | every step: the names of the flags the planner raised |
//! | `/RUN/metrics` | `potential_fields.Metrics` | once, at the end: the episode's metrics, under the Python package's keys |
//!
//! `RUN` is the run's label with every character but letters, digits, `-` and `_` replaced by
//! `_` (`wilschut/as-printed` is `wilschut_as-printed`). Positions and times are written as
//! Rust prints an `f64`, the shortest text that reads back to the same bits, so a reader gets
//! the trace exactly; lidar ranges and the perceived circles are rounded to the millimetre (a
//! tenth of the simulated lidar's noise), and a beam without a return is written as 0 (JSON
//! has no infinity).
//! Chunks are compressed with zstd.
//!
//! The Foxglove schemas in `schemas/` are Foxglove's published JSON schemas, copied unchanged
//! from foxglove/schemas at dd8b4f3 (MIT, `schemas/LICENSE`).

use std::collections::BTreeMap;
use std::io::Cursor;

use anyhow::Context;
use harness::episode::Recording;
use serde_json::{json, Value};
use world::{MarkerKind, Real, Scenario, Vec2};

use crate::columns::{MetricRow, METRIC_KEYS};

/// Foxglove's `SceneUpdate`, `LaserScan` and `PoseInFrame` JSON schemas.
pub const SCENE_UPDATE: &str = include_str!("schemas/SceneUpdate.json");
pub const LASER_SCAN: &str = include_str!("schemas/LaserScan.json");
pub const POSE_IN_FRAME: &str = include_str!("schemas/PoseInFrame.json");

/// One run of the scenario: its label and its recording.
#[derive(Debug, Clone, Copy)]
pub struct McapRun<'a> {
    pub label: &'a str,
    pub recording: &'a Recording,
}

/// The file's colours, RGBA.
const OBSTACLE: [Real; 4] = [0.45, 0.45, 0.5, 1.0];
const ROBOT: [Real; 4] = [0.12, 0.47, 0.71, 1.0];
const TARGET: [Real; 4] = [0.17, 0.63, 0.17, 1.0];
const GHOST: [Real; 4] = [1.0, 0.5, 0.05, 0.5];
const VIRTUAL: [Real; 4] = [0.58, 0.4, 0.74, 0.5];
const PERCEIVED: [Real; 4] = [0.84, 0.15, 0.16, 0.45];
const EDGE: [Real; 4] = [0.0, 0.0, 0.0, 1.0];

/// The topic name of a run's label.
#[must_use]
pub fn topic_name(label: &str) -> String {
    label.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect()
}

/// The MCAP file of `runs` on `scenario`, as bytes.
pub fn episodes_mcap(scenario: &Scenario, runs: &[McapRun<'_>]) -> anyhow::Result<Vec<u8>> {
    let mut names: Vec<String> = Vec::new();
    for r in runs {
        let name = topic_name(r.label);
        anyhow::ensure!(!names.contains(&name), "two runs share the topic name {name:?}: give them distinct labels");
        names.push(name);
    }
    let mut out = Cursor::new(Vec::new());
    {
        let options = mcap::WriteOptions::new().compression(Some(mcap::Compression::Zstd)).profile("");
        let mut w =
            Writer { inner: options.create(&mut out).context("starting the MCAP file")?, schemas: BTreeMap::new() };
        w.world(scenario)?;
        for (run, name) in runs.iter().zip(&names) {
            w.run(scenario, run, name)?;
        }
        w.inner.finish().context("finishing the MCAP file")?;
    }
    Ok(out.into_inner())
}

/// The writer and the ids of the schemas it has added.
struct Writer<'w> {
    inner: mcap::Writer<&'w mut Cursor<Vec<u8>>>,
    schemas: BTreeMap<&'static str, u16>,
}

impl Writer<'_> {
    /// A channel on `topic` with the schema `name` (JSON Schema `schema`), JSON-encoded.
    fn channel(&mut self, topic: &str, name: &'static str, schema: &str) -> anyhow::Result<u16> {
        let id = match self.schemas.get(name) {
            Some(id) => *id,
            None => {
                let id = self.inner.add_schema(name, "jsonschema", schema.as_bytes())?;
                self.schemas.insert(name, id);
                id
            }
        };
        Ok(self.inner.add_channel(id, topic, "json", &BTreeMap::new())?)
    }

    fn write(&mut self, channel: u16, sequence: u32, t: Real, message: &Value) -> anyhow::Result<()> {
        let ns = nanoseconds(t);
        let header = mcap::records::MessageHeader { channel_id: channel, sequence, log_time: ns, publish_time: ns };
        self.inner.write_to_known_channel(&header, &serde_json::to_vec(message)?)?;
        Ok(())
    }

    /// `/world`: what does not move.
    fn world(&mut self, s: &Scenario) -> anyhow::Result<()> {
        let ch = self.channel("/world", "foxglove.SceneUpdate", SCENE_UPDATE)?;
        let f = &s.field;
        let corners = [(f.left, f.bottom), (f.right, f.bottom), (f.right, f.top), (f.left, f.top)];
        let edge = json!({"type": 1, "pose": identity(), "thickness": 0.02, "scale_invariant": false,
            "points": corners.iter().map(|(x, y)| point(Vec2::new(*x, *y))).collect::<Vec<_>>(),
            "color": color(EDGE), "colors": [], "indices": []});
        let resting: Vec<Value> = s
            .obstacles
            .iter()
            .filter(|o| o.motion == world::Motion::default())
            .map(|o| cylinder(Vec2::from(o.centre), o.radius, 0.3, OBSTACLE))
            .collect();
        let mut entities = vec![
            entity("field", 0.0, json!({"lines": [edge]})),
            entity("obstacles", 0.0, json!({"cylinders": resting})),
        ];
        if s.target.velocity == [0.0, 0.0] {
            entities.push(entity(
                "target",
                0.0,
                json!({"spheres": [sphere(Vec2::from(s.target.position), 0.1, TARGET)]}),
            ));
        }
        self.write(ch, 0, 0.0, &json!({"deletions": [], "entities": entities}))
    }

    /// Every topic of one run.
    fn run(&mut self, s: &Scenario, run: &McapRun<'_>, name: &str) -> anyhow::Result<()> {
        let rec = run.recording;
        let scene = self.channel(&format!("/{name}/scene"), "foxglove.SceneUpdate", SCENE_UPDATE)?;
        let pose = self.channel(&format!("/{name}/pose"), "foxglove.PoseInFrame", POSE_IN_FRAME)?;
        let command = self.channel(&format!("/{name}/command"), "potential_fields.Command", COMMAND_SCHEMA)?;
        let flags = self.channel(&format!("/{name}/flags"), "potential_fields.Flags", FLAGS_SCHEMA)?;
        let perceived = if rec.perceived.is_empty() {
            None
        } else {
            Some(self.channel(&format!("/{name}/perceived"), "foxglove.SceneUpdate", SCENE_UPDATE)?)
        };
        let moving: Vec<usize> =
            (0..s.obstacles.len()).filter(|&i| s.obstacles[i].motion != world::Motion::default()).collect();
        let target_moves = s.target.velocity != [0.0, 0.0];
        let radius = s.robot.radius.max(0.05);
        let differential = matches!(s.robot.drive, world::Drive::Differential(_));
        for (k, r) in rec.trace.records.iter().enumerate() {
            let seq = u32::try_from(k).unwrap_or(u32::MAX);
            let heading = rec.headings.get(k).copied().unwrap_or(0.0);
            let mut entities = vec![entity(
                &format!("{name}/robot"),
                r.t,
                json!({
                "cylinders": [cylinder(r.position, radius, 0.2, ROBOT)],
                "arrows": [{"pose": pose_json(r.position, heading), "shaft_length": 2.0 * radius, "shaft_diameter": 0.03,
                    "head_length": 0.08, "head_diameter": 0.08, "color": color(ROBOT)}]}),
            )];
            if k > 0 {
                let from = rec.trace.records[k - 1].position;
                entities.push(entity(
                    &format!("{name}/trail/{k}"),
                    r.t,
                    json!({"lines": [{"type": 0, "pose": identity(),
                    "thickness": 0.02, "scale_invariant": false, "points": [point(from), point(r.position)],
                    "color": color(ROBOT), "colors": [], "indices": []}]}),
                ));
            }
            if !moving.is_empty() {
                let at = &rec.obstacles[k.min(rec.obstacles.len() - 1)];
                let c: Vec<Value> =
                    moving.iter().map(|&i| cylinder(at[i], s.obstacles[i].radius, 0.3, OBSTACLE)).collect();
                entities.push(entity(&format!("{name}/obstacles"), r.t, json!({"cylinders": c})));
            }
            if target_moves {
                let p = rec.target[k.min(rec.target.len() - 1)];
                entities.push(entity(&format!("{name}/target"), r.t, json!({"spheres": [sphere(p, 0.1, TARGET)]})));
            }
            let held: Vec<Value> = rec
                .marker_spans
                .iter()
                .filter(|(_, from, to)| (*from..=*to).contains(&r.step))
                .map(|(m, _, _)| {
                    cylinder(m.position, m.radius, 0.05, if m.kind == MarkerKind::Ghost { GHOST } else { VIRTUAL })
                })
                .collect();
            entities.push(entity(&format!("{name}/markers"), r.t, json!({"cylinders": held})));
            self.write(scene, seq, r.t, &json!({"deletions": [], "entities": entities}))?;
            self.write(
                pose,
                seq,
                r.t,
                &json!({"timestamp": time(r.t), "frame_id": "world", "pose": pose_json(r.position, heading)}),
            )?;
            let mut c =
                json!({"step": r.step, "t": r.t, "tau": [r.tau.x, r.tau.y], "velocity": [r.velocity.x, r.velocity.y]});
            if differential {
                let e = Vec2::new(heading.cos(), heading.sin());
                let omega = if k > 0 { (heading - rec.headings[k - 1]) / rec.trace.dt } else { 0.0 };
                c["twist"] = json!({"v": r.velocity.dot(&e), "omega": if omega.is_finite() { omega } else { 0.0 }});
            }
            self.write(command, seq, r.t, &c)?;
            let names: Vec<&str> =
                rec.flag_names.iter().filter(|(f, _)| r.flags.contains(*f)).map(|(_, n)| *n).collect();
            self.write(flags, seq, r.t, &json!({"step": r.step, "t": r.t, "flags": names}))?;
            if let (Some(ch), Some(seen)) = (perceived, rec.perceived.get(k)) {
                // To the millimetre, as the lidar's ranges: many circles a step, each noisy.
                let c: Vec<Value> = seen
                    .iter()
                    .map(|(p, radius)| cylinder(p.map(millimetres), millimetres(*radius), 0.1, PERCEIVED))
                    .collect();
                self.write(ch, seq, r.t, &json!({"deletions": [], "entities": [entity(&format!("{name}/perceived"), r.t, json!({"cylinders": c}))]}))?;
            }
        }
        self.scans(run, name)?;
        let end = rec.trace.records.last().map_or(0.0, |r| r.t);
        let metrics = self.channel(&format!("/{name}/metrics"), "potential_fields.Metrics", METRICS_SCHEMA)?;
        let row = MetricRow::from(&rec.metrics);
        let values: serde_json::Map<String, Value> = METRIC_KEYS
            .iter()
            .zip(row.values())
            .map(|(key, v)| {
                let v = match v {
                    crate::columns::Value::Text(t) => json!(t),
                    crate::columns::Value::Flag(b) => json!(b),
                    crate::columns::Value::Count(i) => json!(i),
                    crate::columns::Value::Real(x) => json!(x),
                };
                ((*key).to_string(), v)
            })
            .collect();
        self.write(metrics, 0, end, &json!({"label": run.label, "metrics": values}))
    }

    /// `/RUN/lidar`: every scan the run took.
    fn scans(&mut self, run: &McapRun<'_>, name: &str) -> anyhow::Result<()> {
        let rec = run.recording;
        if rec.scans.is_empty() {
            return Ok(());
        }
        let ch = self.channel(&format!("/{name}/lidar"), "foxglove.LaserScan", LASER_SCAN)?;
        for (k, scan) in rec.scans.iter().enumerate() {
            let t = rec.trace.records.get(scan.step as usize).map_or(0.0, |r| r.t);
            let n = scan.ranges.len().max(1) - 1;
            let ranges: Vec<Value> = scan
                .ranges
                .iter()
                .map(|r| if r.is_finite() { json!(millimetres(f64::from(*r))) } else { json!(0.0) })
                .collect();
            let message = json!({"timestamp": time(t), "frame_id": "world", "pose": pose_json(scan.origin, scan.heading),
                "start_angle": scan.first, "end_angle": scan.first + scan.spacing * n as Real,
                "ranges": ranges, "intensities": []});
            self.write(ch, u32::try_from(k).unwrap_or(u32::MAX), t, &message)?;
        }
        Ok(())
    }
}

/// `x` m rounded to the millimetre.
fn millimetres(x: Real) -> Real {
    (x * 1000.0).round() / 1000.0
}

/// Seconds of the simulated clock as MCAP's nanoseconds.
fn nanoseconds(t: Real) -> u64 {
    // `as` saturates: a negative or non-finite time is 0 or the largest.
    (t * 1e9).round().max(0.0) as u64
}

fn time(t: Real) -> Value {
    let ns = nanoseconds(t);
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

fn entity(id: &str, t: Real, primitives: Value) -> Value {
    let mut e = json!({"timestamp": time(t), "frame_id": "world", "id": id, "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": false, "metadata": [], "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "lines": [],
        "triangles": [], "texts": [], "models": []});
    if let (Value::Object(e), Value::Object(p)) = (&mut e, primitives) {
        e.extend(p);
    }
    e
}

fn point(p: Vec2) -> Value {
    json!({"x": p.x, "y": p.y, "z": 0.0})
}

fn identity() -> Value {
    pose_json(Vec2::zeros(), 0.0)
}

/// A pose in the plane: a position and a rotation by `heading` about z.
fn pose_json(p: Vec2, heading: Real) -> Value {
    json!({"position": point(p), "orientation": {"x": 0.0, "y": 0.0, "z": (heading / 2.0).sin(), "w": (heading / 2.0).cos()}})
}

fn color(c: [Real; 4]) -> Value {
    json!({"r": c[0], "g": c[1], "b": c[2], "a": c[3]})
}

fn cylinder(centre: Vec2, radius: Real, height: Real, c: [Real; 4]) -> Value {
    let mut pose = pose_json(centre, 0.0);
    pose["position"]["z"] = json!(height / 2.0);
    json!({"pose": pose, "size": {"x": 2.0 * radius, "y": 2.0 * radius, "z": height},
        "bottom_scale": 1.0, "top_scale": 1.0, "color": color(c)})
}

fn sphere(centre: Vec2, radius: Real, c: [Real; 4]) -> Value {
    json!({"pose": pose_json(centre, 0.0), "size": {"x": 2.0 * radius, "y": 2.0 * radius, "z": 2.0 * radius}, "color": color(c)})
}

/// The schemas of our own channels.
pub const COMMAND_SCHEMA: &str = r#"{"title": "potential_fields.Command", "description": "What the robot was commanded at a step: the control force after its limit, the velocity it reached, and a unicycle's twist (forward speed and yaw rate) when it drives one", "type": "object", "required": ["step", "t", "tau", "velocity"], "properties": {"step": {"type": "integer", "minimum": 0}, "t": {"type": "number"}, "tau": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}, "velocity": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}, "twist": {"type": "object", "required": ["v", "omega"], "properties": {"v": {"type": "number"}, "omega": {"type": "number"}}}}}"#;
pub const FLAGS_SCHEMA: &str = r#"{"title": "potential_fields.Flags", "description": "The names of the flags the planner raised at a step (escape, ghost, safety-corrected, ...)", "type": "object", "required": ["step", "t", "flags"], "properties": {"step": {"type": "integer", "minimum": 0}, "t": {"type": "number"}, "flags": {"type": "array", "items": {"type": "string"}}}}"#;
pub const METRICS_SCHEMA: &str = r#"{"title": "potential_fields.Metrics", "description": "The episode's metrics, under the names of the results tables' columns (null where a metric has no value)", "type": "object", "required": ["label", "metrics"], "properties": {"label": {"type": "string"}, "metrics": {"type": "object", "additionalProperties": {"type": ["number", "string", "boolean", "null"]}}}}"#;

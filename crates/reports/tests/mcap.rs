//! MCAP files read back with Foxglove's own reader: every topic there, one message a step, the
//! poses the trace to the bit; and a challenge-length lidar episode within 5 MB.

use std::collections::BTreeMap;

use harness::episode::record_episode;
use reports::mcap::{episodes_mcap, McapRun};
use world::sensing::LidarSensing;
use world::{ObstacleSpec, Scenario, Sensing, SimConfig};

/// The number after the first `key` in a JSON text.
fn number_after(text: &str, key: &str) -> f64 {
    let from = text.find(key).expect("the key") + key.len();
    let end = text[from..].find([',', '}']).expect("an end") + from;
    text[from..end].parse().unwrap()
}

/// Every message of an MCAP file, by topic: its log time and its text.
fn texts(bytes: &[u8]) -> BTreeMap<String, Vec<(u64, String)>> {
    let mut out: BTreeMap<String, Vec<(u64, String)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        out.entry(m.channel.topic.clone()).or_default().push((m.log_time, String::from_utf8(m.data.to_vec()).unwrap()));
    }
    out
}

/// Every message of an MCAP file, by topic, decoded.
fn topics(bytes: &[u8]) -> BTreeMap<String, Vec<(u64, serde_json::Value)>> {
    let mut out: BTreeMap<String, Vec<(u64, serde_json::Value)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(m.channel.message_encoding, "json");
        out.entry(m.channel.topic.clone()).or_default().push((m.log_time, serde_json::from_slice(&m.data).unwrap()));
    }
    out
}

#[test]
fn every_step_is_in_the_file_and_the_poses_are_the_trace() {
    let s = Scenario::report(
        "crossing",
        vec![ObstacleSpec::fixed(1.5, 1.45, 0.5), ObstacleSpec::moving(4.0, 0.5, -0.5, 0.5, 0.3)],
    );
    let blueprint = harness::registry::Blueprint::default_for(harness::registry::PlannerLabel::MOUTON);
    let rec = record_episode(&s, &mut blueprint.build(), SimConfig::default());
    let bytes = episodes_mcap(&s, &[McapRun { label: "mouton", recording: &rec }]).unwrap();
    let t = topics(&bytes);
    let n = rec.trace.records.len();
    assert!(n > 50);
    for topic in ["scene", "pose", "command", "flags"] {
        assert_eq!(t[&format!("/mouton/{topic}")].len(), n, "{topic}");
    }
    assert_eq!(t["/world"].len(), 1);
    assert_eq!(t["/mouton/metrics"].len(), 1);
    assert!(!t.contains_key("/mouton/lidar") && !t.contains_key("/mouton/perceived"));
    for ((log_time, text), r) in texts(&bytes)["/mouton/pose"].iter().zip(&rec.trace.records) {
        // The text as written, read by Rust's exact parser (serde_json's default one may miss
        // the last bit).
        let position = &text[text.find(r#""position""#).expect("a position")..];
        assert_eq!(number_after(position, r#""x":"#).to_bits(), r.position.x.to_bits(), "{text}");
        assert_eq!(number_after(position, r#""y":"#).to_bits(), r.position.y.to_bits(), "{text}");
        assert_eq!(*log_time, (r.t * 1e9).round() as u64);
    }
    // Two runs with one name would share topics.
    let twice = [McapRun { label: "a/b", recording: &rec }, McapRun { label: "a+b", recording: &rec }];
    assert!(episodes_mcap(&s, &twice).unwrap_err().to_string().contains("a_b"));
}

#[test]
fn a_challenge_length_lidar_episode_fits_in_five_megabytes() {
    // The challenge's 100 s at 32 steps a second, a scan at every one of them, among 300
    // cylinders: more scans than a 16 Hz planner takes.
    let obstacles = (0..300)
        .map(|i| ObstacleSpec::fixed(0.3 + 0.3 * f64::from(i % 15), 0.6 + 0.2 * f64::from(i / 15), 0.075))
        .collect();
    let mut s = Scenario::report("clutter", obstacles);
    s.sensing = Sensing::Lidar(LidarSensing::default());
    s.max_steps = 3200;
    s.target.position = [4.9, 4.9];
    let config = SimConfig { stop_on_collision: false, ..SimConfig::default() };
    let rec = record_episode(&s, &mut Hold, config);
    assert_eq!(rec.trace.records.len(), 3201);
    assert_eq!(rec.scans.len(), 3201);
    let bytes = episodes_mcap(&s, &[McapRun { label: "hold", recording: &rec }]).unwrap();
    assert!(bytes.len() <= 5 << 20, "{} bytes", bytes.len());
    let t = topics(&bytes);
    assert_eq!(t["/hold/lidar"].len(), 3201);
    assert_eq!(t["/hold/perceived"].len(), 3201);
    let ranges = t["/hold/lidar"][0].1["ranges"].as_array().unwrap().len();
    assert_eq!(ranges, 720);
}

/// A planner that stays where it is.
struct Hold;

impl world::PlannerInfo for Hold {
    fn name(&self) -> &str {
        "hold"
    }
}

impl world::Planner for Hold {
    fn reset(&mut self, _: &world::Observation<'_>) {}
    fn command(&mut self, _: &world::Observation<'_>) -> world::Command {
        world::Command::force(world::Vec2::zeros())
    }
}

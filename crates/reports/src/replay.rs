//! An interactive replay of recorded episodes: one self-contained HTML file (no network, no
//! external script) that plays several planners on one scenario in lock-step.
//!
//! The page (`replay.html`, its script and style inline) reads the episodes from a JSON block
//! embedded in it. Lengths are whole millimetres (velocities mm/s, accelerations mm/s², forces
//! mN), which keeps a 3,200-step BARN episode near 200 KB. Every string from a scenario reaches
//! the page escaped twice over: the JSON block has no `<`, `>` or `&` (they are `\u` escapes), and
//! the page writes strings with `textContent`, never as HTML.

use std::fmt::Write as _;

use harness::episode::Recording;
use serde_json::{json, Value};
use world::{MarkerKind, Motion, Scenario, Vec2};

/// One planner's episode in a replay.
#[derive(Debug, Clone, Copy)]
pub struct ReplayRun<'a> {
    pub label: &'a str,
    pub recording: &'a Recording,
}

const TEMPLATE: &str = include_str!("replay.html");
const DATA_SLOT: &str = "/*REPLAY-DATA*/";
const TITLE_SLOT: &str = "<!--REPLAY-TITLE-->";

/// Millimetres (or mm/s, mm/s², mN) as a whole number.
fn mm(x: f64) -> i64 {
    if x.is_finite() {
        (x * 1000.0).round() as i64
    } else {
        0
    }
}

fn column(records: &[world::StepRecord], f: impl Fn(&world::StepRecord) -> f64) -> Vec<i64> {
    records.iter().map(|r| mm(f(r))).collect()
}

/// A track of points: one point when it never moves, else every step's.
fn track(points: &[Vec2]) -> Value {
    let first = points.first().copied().unwrap_or_else(Vec2::zeros);
    if points.iter().all(|p| *p == first) {
        json!({ "p": [mm(first.x), mm(first.y)] })
    } else {
        json!({
            "xs": points.iter().map(|p| mm(p.x)).collect::<Vec<_>>(),
            "ys": points.iter().map(|p| mm(p.y)).collect::<Vec<_>>(),
        })
    }
}

/// At most this many numbers of what a planner perceived go into a replay per run (about
/// 1.8 MB): a lidar's 720 points a step are kept every few steps instead.
const PERCEIVED_BUDGET: usize = 300_000;

/// What the planner perceived, as `{every, steps}`: the flat `[x, y, r, …]` of every `every`-th
/// step, few enough for the budget; `null` for a planner that was given the true obstacles.
fn perceived(rec: &Recording) -> Value {
    if rec.perceived.is_empty() {
        return Value::Null;
    }
    let total: usize = rec.perceived.iter().map(|s| 3 * s.len()).sum();
    let every = total.div_ceil(PERCEIVED_BUDGET).max(1);
    let steps: Vec<Vec<i64>> = rec
        .perceived
        .iter()
        .step_by(every)
        .map(|s| s.iter().flat_map(|(c, r)| [mm(c.x), mm(c.y), mm(*r)]).collect())
        .collect();
    json!({ "every": every, "steps": steps })
}

/// `run`'s data; `turns`: the robot's heading matters (a differential drive, or a lidar that
/// looks along it), so it goes in, in milliradians.
fn run_data(run: &ReplayRun<'_>, turns: bool) -> Value {
    let rec = run.recording;
    let r = &rec.trace.records;
    let markers: Vec<Value> = rec
        .marker_spans
        .iter()
        .map(|(m, first, last)| {
            let kind = match m.kind {
                MarkerKind::Ghost => "ghost",
                MarkerKind::VirtualObstacle => "virtual",
            };
            json!([kind, mm(m.position.x), mm(m.position.y), mm(m.radius), first, last])
        })
        .collect();
    let flags: serde_json::Map<String, Value> =
        rec.flag_names.iter().map(|(f, n)| (f.0.to_string(), Value::from(*n))).collect();
    let m = &rec.metrics;
    json!({
        "label": run.label,
        "outcome": m.outcome.as_str(),
        "time": m.completion_time,
        "path": m.path_length,
        "x": column(r, |s| s.position.x),
        "y": column(r, |s| s.position.y),
        "vx": column(r, |s| s.velocity.x),
        "vy": column(r, |s| s.velocity.y),
        "ax": column(r, |s| s.acceleration.x),
        "ay": column(r, |s| s.acceleration.y),
        "tx": column(r, |s| s.tau.x),
        "ty": column(r, |s| s.tau.y),
        "d": column(r, |s| s.distance_to_target),
        "c": r.iter().map(|s| s.clearance.map(mm)).collect::<Vec<_>>(),
        "f": r.iter().map(|s| s.flags.0).collect::<Vec<_>>(),
        "h": (turns || !rec.perceived.is_empty()).then(|| rec.headings.iter().map(|&h| mm(h)).collect::<Vec<_>>()),
        "seen": perceived(rec),
        "flag_names": flags,
        "markers": markers,
        "influence": mm(rec.ranges.influence),
        "reach": rec.ranges.fixed_reach.map(mm),
    })
}

/// The replay's data: the scenario's field, obstacles and target, and every run.
fn data(scenario: &Scenario, runs: &[ReplayRun<'_>], title: &str) -> Value {
    // Obstacles and the target move whatever the planner does: the longest run has them all.
    let longest = runs.iter().max_by_key(|r| r.recording.trace.records.len()).map(|r| r.recording);
    let obstacles: Vec<Value> = scenario
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let mut v = match (&o.motion, longest) {
                (Motion::ConstantVelocity { velocity }, _) if *velocity == [0.0, 0.0] => {
                    json!({ "p": [mm(o.centre[0]), mm(o.centre[1])] })
                }
                (_, Some(rec)) => track(&rec.obstacles.iter().map(|step| step[i]).collect::<Vec<_>>()),
                (_, None) => json!({ "p": [mm(o.centre[0]), mm(o.centre[1])] }),
            };
            v["r"] = mm(o.radius).into();
            v
        })
        .collect();
    let target = longest.map_or_else(
        || json!({ "p": [mm(scenario.target.position[0]), mm(scenario.target.position[1])] }),
        |r| track(&r.target),
    );
    let p = scenario.robot.params();
    let f = &scenario.field;
    json!({
        "title": title,
        "scenario": scenario.name,
        "description": scenario.description,
        "dt": scenario.dt,
        "field": [mm(f.left), mm(f.bottom), mm(f.right), mm(f.top)],
        "robot_radius": mm(p.radius),
        "v_max": p.v_max,
        "a_max": p.a_max,
        "tau0": p.tau0,
        "tolerance": mm(scenario.completion_tolerance),
        "obstacles": obstacles,
        "target": target,
        "runs": runs.iter().map(|r| run_data(r, !p.drive.is_holonomic())).collect::<Vec<_>>(),
    })
}

/// JSON that can stand inside a `<script>` element: no `<`, `>` or `&` (so no `</script>` and
/// no `<!--`), and no line or paragraph separator.
fn script_safe(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            _ => out.push(c),
        }
    }
    out
}

/// Text for HTML element content.
fn html_text(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// The replay page of `runs` on `scenario`.
///
/// # Errors
/// When there is no run to replay.
pub fn replay_html(scenario: &Scenario, runs: &[ReplayRun<'_>], title: &str) -> anyhow::Result<String> {
    anyhow::ensure!(!runs.is_empty(), "a replay needs at least one episode");
    let json = serde_json::to_string(&data(scenario, runs, title))?;
    let mut page = String::with_capacity(TEMPLATE.len() + json.len() + 64);
    let (head, rest) = TEMPLATE.split_once(TITLE_SLOT).expect("the template has a title slot");
    let (middle, tail) = rest.split_once(DATA_SLOT).expect("the template has a data slot");
    page.push_str(head);
    let _ = write!(page, "{}", html_text(title));
    page.push_str(middle);
    page.push_str(&script_safe(&json));
    page.push_str(tail);
    Ok(page)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_safe_json_reads_back_the_same() {
        let v = json!({"name": "a</script><img src=x onerror=alert(1)>&\u{2028}"});
        let safe = script_safe(&serde_json::to_string(&v).unwrap());
        assert!(!safe.contains('<') && !safe.contains('>') && !safe.contains('&'));
        assert_eq!(serde_json::from_str::<Value>(&safe).unwrap(), v);
    }

    #[test]
    fn millimetres_round_and_refuse_non_finite_values() {
        assert_eq!(mm(1.2345), 1235);
        assert_eq!(mm(-0.0004), 0);
        assert_eq!(mm(f64::NAN), 0);
    }
}

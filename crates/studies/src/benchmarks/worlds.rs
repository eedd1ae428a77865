//! The worlds of BARN and DynaBARN as scenarios, the robot we put in them, and the
//! challenge's rules and score.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use harness::error::input_in;
use world::{Field, Limits, ObstacleSpec, Scenario, Vec2};

/// The robot of the comparison, and the physics we add to the challenge's task.
#[derive(Debug, Clone, Copy)]
pub struct BenchmarkRobot {
    /// Disc radius, m (the Jackal's footprint circumradius, 0.267 m).
    pub radius: f64,
    /// Speed limit, m/s (the published baseline's).
    pub v_max: f64,
    /// Acceleration limit, m/s². The challenge does not set one; 2 m/s² is about a Jackal's.
    pub a_max: f64,
    /// Time step, s.
    pub dt: f64,
}

impl Default for BenchmarkRobot {
    fn default() -> Self {
        BenchmarkRobot { radius: 0.27, v_max: 0.5, a_max: 2.0, dt: 1.0 / 32.0 }
    }
}

/// The challenge's success radius and time limit.
pub const SUCCESS_RADIUS: f64 = 1.0;
pub const TIME_LIMIT: f64 = 100.0;

/// One world of either benchmark.
#[derive(Debug, Clone)]
pub struct World {
    pub id: u32,
    pub scenario: Scenario,
    /// The challenge's optimal time, s.
    pub t_opt: f64,
}

/// The challenge's score of one run, on its scale since February 2024 (lower clip `2·t_opt`,
/// best 0.5).
#[must_use]
pub fn score(reached: bool, time: f64, t_opt: f64) -> f64 {
    score_clipped(reached, time, t_opt, 2.0)
}

/// The score on the 2022-23 scale (lower clip `4·t_opt`, best 0.25), on which the published
/// DWA baseline's 0.1693 and the 2022 and 2023 winners' figures stand.
#[must_use]
pub fn score_2022(reached: bool, time: f64, t_opt: f64) -> f64 {
    score_clipped(reached, time, t_opt, 4.0)
}

fn score_clipped(reached: bool, time: f64, t_opt: f64, low: f64) -> f64 {
    if !reached {
        return 0.0;
    }
    t_opt / time.clamp(low * t_opt, 8.0 * t_opt)
}

/// The best score a robot with top speed `v_max` and acceleration `a_max` could reach in a
/// world (2024 scale): straight from the start at rest to the edge of the success circle,
/// as fast as the simulator's step lets either drive go ([`fastest_arrival`]). No run scores
/// more.
#[must_use]
pub fn score_ceiling(world: &World, v_max: f64, a_max: f64) -> f64 {
    let s = &world.scenario;
    let d = (Vec2::from(s.target.position) - Vec2::from(s.robot.position)).norm() - s.completion_tolerance;
    fastest_arrival(d, v_max, a_max, s.dt).map_or(0.0, |t| score(true, t, world.t_opt))
}

/// [`score_ceiling`] on a benchmark's clock: on the challenge's, the time of a robot at full
/// thrust from the first 0.1 m of its motion to the first 0.1 s check that finds it arrived
/// ([`fastest_clocked_arrival`]).
#[must_use]
pub fn score_ceiling_on(world: &World, v_max: f64, a_max: f64, clock: super::protocol::ClockChoice) -> f64 {
    let world::Clock::Challenge { start_distance, check_period } = clock.clock() else {
        return score_ceiling(world, v_max, a_max);
    };
    let s = &world.scenario;
    let d = (Vec2::from(s.target.position) - Vec2::from(s.robot.position)).norm() - s.completion_tolerance;
    fastest_clocked_arrival(d, v_max, a_max, s.dt, start_distance, check_period)
        .map_or(0.0, |t| score(true, t, world.t_opt))
}

/// The time on the challenge's clock ([`world::Clock::Challenge`]) of a robot at full thrust
/// from rest, straight on, under either drive's step ([`fastest_arrival`]): the clock starts
/// at the first step `start_distance` out, and stops at the first check, every
/// `check_period` from then, at or after the step it covers `distance`. The shorter of the
/// two drives'; `None` when it cannot move.
#[must_use]
pub fn fastest_clocked_arrival(
    distance: f64,
    v_max: f64,
    a_max: f64,
    dt: f64,
    start_distance: f64,
    check_period: f64,
) -> Option<f64> {
    if !(v_max > 0.0 && a_max > 0.0 && dt > 0.0 && distance.is_finite() && check_period > 0.0) {
        return None;
    }
    // Each drive's distance after each step, until it has covered `distance`.
    let clocked = |holonomic: bool| {
        let (mut covered, mut v, mut step, mut start) = (0.0_f64, 0.0_f64, 0u64, None);
        loop {
            let next = (v + a_max * dt).min(v_max);
            covered += if holonomic { v * dt + 0.5 * a_max * dt * dt } else { next * dt };
            v = next;
            step += 1;
            if start.is_none() && covered >= start_distance {
                start = Some(step);
            }
            if covered >= distance.max(start_distance) {
                break;
            }
        }
        let start = start.unwrap_or(step);
        // The check `j` falls in the step whose instant holds `start·dt + j·period`.
        let mut j = 0u64;
        while start as f64 * dt + j as f64 * check_period < step as f64 * dt {
            j += 1;
        }
        j as f64 * check_period
    };
    Some(clocked(true).min(clocked(false)))
}

/// The earliest time, a whole number of steps `dt`, at which a robot starting at rest can have
/// covered `distance` (`Some(0.0)` for none), or `None` when it cannot move at all. Each step
/// its speed grows by at most `a_max·dt` up to `v_max`, and it moves, holonomic, `v·dt +
/// ½·a·dt²` on the speed at the step's start (the report's `Movement`, which then clamps the
/// speed: at full thrust it covers `½·a_max·dt²` a step more than `v_max·dt`), or, on a
/// differential drive, `v·dt` on the speed at its end; the earlier of the two bounds both.
#[must_use]
pub fn fastest_arrival(distance: f64, v_max: f64, a_max: f64, dt: f64) -> Option<f64> {
    if distance <= 0.0 {
        return Some(0.0);
    }
    if !(v_max > 0.0 && a_max > 0.0 && dt > 0.0 && distance.is_finite()) {
        return None;
    }
    let (mut holonomic, mut unicycle, mut v, mut steps) = (0.0, 0.0, 0.0_f64, 0u64);
    while holonomic < distance && unicycle < distance {
        let next = (v + a_max * dt).min(v_max);
        holonomic += v * dt + 0.5 * a_max * dt * dt;
        unicycle += next * dt;
        v = next;
        steps += 1;
    }
    Some(steps as f64 * dt)
}

fn base_scenario(name: &str, field: Field, start: Vec2, goal: Vec2, robot: &BenchmarkRobot) -> Scenario {
    let mut s = Scenario::report(name, vec![]);
    s.field = field;
    s.dt = robot.dt;
    s.max_steps = (TIME_LIMIT / robot.dt).round() as u64;
    s.time_limit = Some(TIME_LIMIT);
    s.completion_tolerance = SUCCESS_RADIUS;
    s.robot.position = [start.x, start.y];
    s.robot.radius = robot.radius;
    s.robot.v_max = robot.v_max;
    s.robot.a_max = robot.a_max;
    s.robot.tau0 = Some(robot.a_max);
    s.target.position = [goal.x, goal.y];
    s
}

/// Reads a CSV file into records, with errors naming the file and the line.
fn read_csv(path: &Path, columns: &[&str]) -> anyhow::Result<Vec<csv::StringRecord>> {
    let mut rdr = csv::ReaderBuilder::new().from_path(path).map_err(|e| input_in(path, format!("cannot read: {e}")))?;
    let header = rdr.headers().map_err(|e| input_in(path, format!("no header: {e}")))?.clone();
    let got: Vec<&str> = header.iter().collect();
    if got != columns {
        return Err(input_in(path, format!("expected the columns {} , got {}", columns.join(","), got.join(","))));
    }
    rdr.records()
        .map(|r| r.map_err(|e| input_in(path, format!("line {}: {e}", e.position().map_or(0, csv::Position::line)))))
        .collect()
}

/// A number above zero (a radius, a time, a length).
fn positive(path: &Path, rec: &csv::StringRecord, i: usize, name: &str) -> anyhow::Result<f64> {
    let x = number(path, rec, i, name)?;
    if x <= 0.0 {
        let line = rec.position().map_or(0, csv::Position::line);
        return Err(input_in(path, format!("line {line}: column `{name}` must be positive, got {x}")));
    }
    Ok(x)
}

fn number(path: &Path, rec: &csv::StringRecord, i: usize, name: &str) -> anyhow::Result<f64> {
    let line = rec.position().map_or(0, csv::Position::line);
    let x: f64 = rec
        .get(i)
        .unwrap_or("")
        .trim()
        .parse()
        .map_err(|_| input_in(path, format!("line {line}: column `{name}` is not a number")))?;
    if !x.is_finite() {
        return Err(input_in(path, format!("line {line}: column `{name}` must be finite")));
    }
    Ok(x)
}

/// Loads BARN worlds: cylinders from `circles` (`world,x,y,r`), optimal times from `paths`
/// (`world,path_length_m,optimal_time_s`). Start (−2.25, 3), goal (−2.25, 13).
pub fn load_barn(circles: &Path, paths: &Path, robot: &BenchmarkRobot) -> anyhow::Result<Vec<World>> {
    let mut cylinders: BTreeMap<u32, Vec<ObstacleSpec>> = BTreeMap::new();
    for rec in read_csv(circles, &["world", "x", "y", "r"])? {
        let id = number(circles, &rec, 0, "world")? as u32;
        let (x, y, r) =
            (number(circles, &rec, 1, "x")?, number(circles, &rec, 2, "y")?, positive(circles, &rec, 3, "r")?);
        cylinders.entry(id).or_default().push(ObstacleSpec::fixed(x, y, r));
    }
    let mut t_opt = BTreeMap::new();
    for rec in read_csv(paths, &["world", "path_length_m", "optimal_time_s"])? {
        positive(paths, &rec, 1, "path_length_m")?;
        t_opt.insert(number(paths, &rec, 0, "world")? as u32, positive(paths, &rec, 2, "optimal_time_s")?);
    }
    let field = Field { left: -4.6, bottom: 0.0, right: 0.1, top: 14.0 };
    let mut worlds = Vec::new();
    for (id, obstacles) in cylinders {
        let t = *t_opt.get(&id).ok_or_else(|| input_in(paths, format!("no optimal time for world {id}")))?;
        let mut s =
            base_scenario(&format!("barn-{id:03}"), field, Vec2::new(-2.25, 3.0), Vec2::new(-2.25, 13.0), robot);
        s.source = format!("BARN world {id} ({})", circles.display());
        s.obstacles = obstacles;
        s.validate_with(&Limits::default()).map_err(|e| input_in(circles, format!("world {id}: {e}")))?;
        worlds.push(World { id, scenario: s, t_opt: t });
    }
    if worlds.is_empty() {
        return Err(input_in(circles, "holds no world"));
    }
    Ok(worlds)
}

/// A wall of touching cylinders from `a` to `b`, for the DynaBARN arena.
fn wall(a: Vec2, b: Vec2, radius: f64) -> impl Iterator<Item = ObstacleSpec> {
    let n = ((b - a).norm() / (1.6 * radius)).ceil() as usize;
    (0..=n).map(move |i| {
        let p = a + (b - a) * (i as f64 / n as f64);
        ObstacleSpec::fixed(p.x, p.y, radius)
    })
}

/// Loads DynaBARN worlds from `keyframes` (`world,obstacle,plugin,r,duration_s,t,x,y`): each
/// obstacle loops through its keyframes; the arena's walls (x = −10, y = ±10) are rows of
/// cylinders. Start (11, 0), goal (−9, 0), `t_opt` = 10 s.
pub fn load_dynabarn(keyframes: &Path, robot: &BenchmarkRobot) -> anyhow::Result<Vec<World>> {
    /// One obstacle's radius, loop period, and `[t, x, y]` keyframes with their lines.
    struct Track(f64, f64, Vec<([f64; 3], u64)>);
    let mut tracks: BTreeMap<(u32, u32), Track> = BTreeMap::new();
    for rec in read_csv(keyframes, &["world", "obstacle", "plugin", "r", "duration_s", "t", "x", "y"])? {
        let line = rec.position().map_or(0, csv::Position::line);
        let key = (number(keyframes, &rec, 0, "world")? as u32, number(keyframes, &rec, 1, "obstacle")? as u32);
        let (r, period) = (positive(keyframes, &rec, 3, "r")?, positive(keyframes, &rec, 4, "duration_s")?);
        let k = [number(keyframes, &rec, 5, "t")?, number(keyframes, &rec, 6, "x")?, number(keyframes, &rec, 7, "y")?];
        if !(0.0..=period).contains(&k[0]) {
            return Err(input_in(
                keyframes,
                format!("line {line}: column `t` must lie in [0, duration_s = {period}], got {}", k[0]),
            ));
        }
        let track = tracks.entry(key).or_insert(Track(r, period, Vec::new()));
        if track.0 != r || track.1 != period {
            return Err(input_in(keyframes, format!(
                "line {line}: columns `r` and `duration_s`: obstacle {} of world {} has r = {} and duration_s = {} on an earlier line",
                key.1, key.0, track.0, track.1
            )));
        }
        track.2.push((k, line));
    }
    let mut by_world: BTreeMap<u32, Vec<ObstacleSpec>> = BTreeMap::new();
    for ((w, o), Track(r, period, mut keys)) in tracks {
        keys.sort_by(|a, b| a.0[0].total_cmp(&b.0[0]).then(a.1.cmp(&b.1)));
        // An obstacle is at one place at a time: two keyframes at one instant are a jump.
        if let Some(pair) = keys.windows(2).find(|p| p[0].0[0] == p[1].0[0]) {
            return Err(input_in(keyframes, format!(
                "line {}: column `t`: obstacle {o} of world {w} has a keyframe at t = {} s on line {} already (an obstacle is at one place at a time)",
                pair[1].1, pair[1].0[0], pair[0].1
            )));
        }
        by_world.entry(w).or_default().push(ObstacleSpec::keyframed(
            period,
            keys.into_iter().map(|k| k.0).collect(),
            r,
        ));
    }
    let field = Field { left: -10.0, bottom: -10.0, right: 12.0, top: 10.0 };
    let mut worlds = Vec::new();
    for (id, moving) in by_world {
        let mut s =
            base_scenario(&format!("dynabarn-{id:02}"), field, Vec2::new(11.0, 0.0), Vec2::new(-9.0, 0.0), robot);
        s.source = format!("DynaBARN world {id} ({})", keyframes.display());
        s.obstacles = moving;
        let r = 0.25;
        s.obstacles.extend(wall(Vec2::new(-10.0 - r, -10.0 - r), Vec2::new(-10.0 - r, 10.0 + r), r));
        s.obstacles.extend(wall(Vec2::new(-10.0, -10.0 - r), Vec2::new(10.0, -10.0 - r), r));
        s.obstacles.extend(wall(Vec2::new(-10.0, 10.0 + r), Vec2::new(10.0, 10.0 + r), r));
        s.validate_with(&Limits::default()).map_err(|e| input_in(keyframes, format!("world {id}: {e}")))?;
        worlds.push(World { id, scenario: s, t_opt: 10.0 });
    }
    if worlds.is_empty() {
        return Err(input_in(keyframes, "holds no world"));
    }
    Ok(worlds)
}

/// The default location of a benchmark file: the vendored copy, or the shared folder.
#[must_use]
pub fn default_file(relative: &str) -> PathBuf {
    default_file_in(Path::new(""), relative)
}

/// [`default_file`] for a checkout at `root` (the Python package's `root=`).
#[must_use]
pub fn default_file_in(root: &Path, relative: &str) -> PathBuf {
    let vendored = root.join("reference/benchmarks").join(relative);
    if vendored.exists() {
        vendored
    } else {
        root.join("../shared/benchmarks").join(relative)
    }
}

//! The public benchmarks: BARN (static clutter) and DynaBARN (moving obstacles), from the
//! BARN navigation challenge (`reference/benchmarks/`), turned into scenarios and run with the
//! challenge's rules: success within 1 m of the goal, 100 s limit, any contact a failure, and
//! its score `success · t_opt / clip(t, 2 t_opt, 8 t_opt)`.
//!
//! Our set-up differs from the challenge's Gazebo one: a holonomic point robot with a disc
//! footprint (radius 0.27 m, the Jackal's circumradius) and exact dynamics, no sensor noise,
//! exact obstacle states (positions and, for DynaBARN, velocities from the keyframe spline).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use world::{Field, Limits, ObstacleSpec, Scenario, SettingValue, Settings, SimConfig, Vec2};

use crate::episode::{self, Recording};
use crate::error::{input, input_in};
use crate::planners::PlannerSpec;
use crate::table::{Cell, Table};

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

/// The challenge's score of one run.
#[must_use]
pub fn score(reached: bool, time: f64, t_opt: f64) -> f64 {
    if !reached {
        return 0.0;
    }
    t_opt / time.clamp(2.0 * t_opt, 8.0 * t_opt)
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
            (number(circles, &rec, 1, "x")?, number(circles, &rec, 2, "y")?, number(circles, &rec, 3, "r")?);
        cylinders.entry(id).or_default().push(ObstacleSpec::fixed(x, y, r));
    }
    let mut t_opt = BTreeMap::new();
    for rec in read_csv(paths, &["world", "path_length_m", "optimal_time_s"])? {
        t_opt.insert(number(paths, &rec, 0, "world")? as u32, number(paths, &rec, 2, "optimal_time_s")?);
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
    /// One obstacle's radius, loop period and `[t, x, y]` keyframes.
    struct Track(f64, f64, Vec<[f64; 3]>);
    let mut tracks: BTreeMap<(u32, u32), Track> = BTreeMap::new();
    for rec in read_csv(keyframes, &["world", "obstacle", "plugin", "r", "duration_s", "t", "x", "y"])? {
        let key = (number(keyframes, &rec, 0, "world")? as u32, number(keyframes, &rec, 1, "obstacle")? as u32);
        let (r, period) = (number(keyframes, &rec, 3, "r")?, number(keyframes, &rec, 4, "duration_s")?);
        let k = [number(keyframes, &rec, 5, "t")?, number(keyframes, &rec, 6, "x")?, number(keyframes, &rec, 7, "y")?];
        tracks.entry(key).or_insert(Track(r, period, Vec::new())).2.push(k);
    }
    let mut by_world: BTreeMap<u32, Vec<ObstacleSpec>> = BTreeMap::new();
    for ((w, _), Track(r, period, mut keys)) in tracks {
        keys.sort_by(|a, b| a[0].total_cmp(&b[0]));
        by_world.entry(w).or_default().push(ObstacleSpec::keyframed(period, keys, r));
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

/// One benchmark run.
#[derive(Debug, Clone)]
pub struct Run {
    pub world: u32,
    pub spec: PlannerSpec,
    pub variant: String,
    pub metrics: world::metrics::Metrics,
    pub score: f64,
    pub t_opt: f64,
}

/// A configuration to run: a planner and the settings on top of its defaults.
#[derive(Debug, Clone)]
pub struct Entrant {
    pub spec: PlannerSpec,
    pub variant: String,
    pub settings: Settings,
}

impl Entrant {
    /// `wilschut/corrected`, or `wilschut/corrected+barn` for a variant.
    #[must_use]
    pub fn label(&self) -> String {
        if self.variant == "plain" {
            self.spec.label()
        } else {
            format!("{}+{}", self.spec.label(), self.variant)
        }
    }

    fn plain(spec: PlannerSpec) -> Entrant {
        Entrant { spec, variant: "plain".into(), settings: Settings::new() }
    }
}

fn tuned(spec: PlannerSpec, variant: &str, pairs: &[(&str, SettingValue)]) -> Entrant {
    Entrant {
        spec,
        variant: variant.into(),
        settings: pairs.iter().map(|(k, v)| ((*k).to_string(), v.clone())).collect(),
    }
}

/// The entrants of a benchmark: every planner and profile with the report's defaults
/// (`plain`), tuned on the 250 BARN training worlds or the 40 DynaBARN ones (`tuned`), and the
/// ideas beyond the report, each on top of `tuned` so that it is measured against it.
///
/// The tuning (a handful of constants, chosen on whole-benchmark scores, see the README):
/// - Wilschut, BARN: `k = 0` (the goal-distance factor `ρ_t^k` multiplies the repulsion by
///   about 100 ten metres from the goal; the goal is in free space, so `k > 1` is not needed),
///   `η = 0.5`, and the decaying repulsion of report 7.2 (`λ = 0.99`): without it the robot
///   creeps into cylinders it slides past, because the repulsion switches off whenever it stops
///   approaching. As printed, `ρ_R` is also set to the real combined radius (0.345 m).
/// - Wilschut, DynaBARN: `ρ_0 = 2 m` (the obstacles move at up to 1.95 m/s) and the decay
///   (`λ = 0.97`); as printed, `ρ_R = 0.77 m`.
/// - Mouton: sharper penalty factors (`κ = 20`, proximity 0.5 m: among hundreds of cylinders
///   the far ones' barriers swamp the Newton direction) and a stuck test for a 0.5 m/s robot
///   (0.5 m in 4 s instead of 1 m in 1 s, which it could never move).
///
/// `+swept-path` (DynaBARN only; BARN's obstacles do not move): the repulsion from the strip
/// each moving obstacle will sweep in the next 4 s, with its defaults (see `apf-wilschut`'s
/// "Swept paths").
///
/// `+adaptive` (report 9.1's variable weights): the attraction grows while the robot stalls
/// (rate 0.2/s, up to 4×), with a 3 cm safety margin, because a stronger pull alone trades
/// timeouts for collisions (BARN: 4.8% collisions without the margin, 0 with it).
#[must_use]
pub fn entrants(benchmark: &str) -> Vec<Entrant> {
    let n = SettingValue::Number;
    let b = SettingValue::Bool;
    let mut out: Vec<Entrant> = PlannerSpec::ALL.iter().map(|s| Entrant::plain(*s)).collect();
    let mouton = [
        ("mouton.penalty_sharpness", n(20.0)),
        ("mouton.proximity_range", n(0.5)),
        ("mouton.stuck_window", n(4.0)),
        ("mouton.stuck_distance", n(0.5)),
    ];
    out.push(tuned(PlannerSpec::MOUTON, "tuned", &mouton));
    let dynamic = benchmark == "dynabarn";
    let (base, rho_r) = if dynamic {
        (vec![("wilschut.rho_0", n(2.0)), ("wilschut.decay", b(true)), ("wilschut.decay_factor", n(0.97))], 0.77)
    } else {
        let base = vec![
            ("wilschut.k", n(0.0)),
            ("wilschut.eta", n(0.5)),
            ("wilschut.decay", b(true)),
            ("wilschut.decay_factor", n(0.99)),
        ];
        (base, 0.345)
    };
    let mut printed = base.clone();
    printed.push(("wilschut.rho_r", n(rho_r)));
    out.push(tuned(PlannerSpec::AS_PRINTED, "tuned", &printed));
    out.push(tuned(PlannerSpec::CORRECTED, "tuned", &base));
    let mut beyond: Vec<(&str, Vec<(&str, SettingValue)>)> = vec![
        ("tuned+fallback", vec![("wilschut.fallback_ghosts", b(true))]),
        ("tuned+force-speed", vec![("wilschut.speed_force_scale", n(20.0))]),
        (
            "tuned+adaptive",
            vec![
                ("wilschut.adaptive_weights", b(true)),
                ("wilschut.adaptive_rate", n(0.2)),
                ("wilschut.safety_margin", n(0.03)),
            ],
        ),
    ];
    if dynamic {
        beyond.push(("tuned+swept-path", vec![("wilschut.path_repulsion", b(true))]));
    }
    for (variant, extra) in beyond {
        let settings: Vec<_> = base.iter().cloned().chain(extra).collect();
        out.push(tuned(PlannerSpec::CORRECTED, variant, &settings));
    }
    out
}

/// Runs a benchmark and writes `worlds.md`, `worlds.csv`, `overall.md`, `overall.csv` and
/// figures of each entrant's best and worst world into `out`; returns `overall.md`.
pub fn run_and_write(name: &str, worlds: &[World], entrants: &[Entrant], out: &Path) -> anyhow::Result<String> {
    use crate::table::{Csv, Exporter, Markdown};
    let runs = run_all(worlds, entrants)?;
    let per_world = world_table(&format!("{name}: every world"), &runs);
    let overall = overall_table(&format!("{name}: over {} worlds", worlds.len()), &runs, entrants);
    crate::io::write_atomic(&out.join("worlds.md"), Markdown { heading: 1 }.render(&per_world).as_bytes())?;
    crate::io::write_atomic(&out.join("worlds.csv"), Csv.render(&per_world).as_bytes())?;
    let overall_md = Markdown { heading: 1 }.render(&overall);
    crate::io::write_atomic(&out.join("overall.md"), overall_md.as_bytes())?;
    crate::io::write_atomic(&out.join("overall.csv"), Csv.render(&overall).as_bytes())?;
    let figures = out.join("figures");
    crate::io::prepare_output_dir(&figures)?;
    for e in entrants {
        let mine: Vec<&Run> = runs.iter().filter(|r| r.spec == e.spec && r.variant == e.variant).collect();
        let best = mine.iter().max_by(|a, b| a.score.total_cmp(&b.score).then(b.world.cmp(&a.world)));
        let worst = mine.iter().min_by(|a, b| {
            a.score
                .total_cmp(&b.score)
                .then(a.metrics.final_distance.total_cmp(&b.metrics.final_distance).reverse())
                .then(a.world.cmp(&b.world))
        });
        for (which, run) in [("best", best), ("worst", worst)] {
            let Some(run) = run else { continue };
            let Some(w) = worlds.iter().find(|w| w.id == run.world) else { continue };
            let Some(rec) = record(w, e) else { continue };
            let label = e.label();
            let ranges = crate::plot::Ranges { fixed_reach: None, influence: 0.0 };
            let title = format!("{name} world {} ({which} of {label}): score {:.3}", w.id, run.score);
            let svg = crate::plot::episode_figure(&w.scenario, &[(&label, &rec, ranges)], &title)?;
            crate::io::write_atomic(
                &figures.join(format!("{which}__{}.svg", label.replace(['/', '+'], "_"))),
                svg.as_bytes(),
            )?;
        }
    }
    Ok(overall_md)
}

/// Runs every world with every entrant, in parallel; results in world, entrant order.
pub fn run_all(worlds: &[World], entrants: &[Entrant]) -> anyhow::Result<Vec<Run>> {
    for e in entrants {
        e.spec.check_settings(&e.settings).map_err(|err| input(format!("{} {}: {err}", e.spec, e.variant)))?;
    }
    let jobs: Vec<(&World, &Entrant)> = worlds.iter().flat_map(|w| entrants.iter().map(move |e| (w, e))).collect();
    jobs.par_iter()
        .map_init(
            || (world::Trace::new(), world::metrics::MetricsWorkspace::new()),
            |(trace, ws), (w, e)| {
                let mut planner = e.spec.build(&w.scenario, &e.settings)?;
                let (_, m) = episode::run_episode(&w.scenario, &mut planner, SimConfig::default(), trace, ws);
                let time = m.completion_time.unwrap_or(TIME_LIMIT);
                Ok(Run {
                    world: w.id,
                    spec: e.spec,
                    variant: e.variant.clone(),
                    metrics: m,
                    score: score(m.reached, time, w.t_opt),
                    t_opt: w.t_opt,
                })
            },
        )
        .collect()
}

/// Records one run again for its figure.
#[must_use]
pub fn record(world: &World, entrant: &Entrant) -> Option<Recording> {
    let mut planner = entrant.spec.build(&world.scenario, &entrant.settings).ok()?;
    Some(episode::record_episode(&world.scenario, &mut planner, SimConfig::default()))
}

/// Per world: every entrant's outcome, time and score.
#[must_use]
pub fn world_table(title: &str, runs: &[Run]) -> Table {
    let mut t = Table::new(
        title,
        &[
            "world",
            "planner",
            "variant",
            "outcome",
            "reached",
            "collided",
            "time s",
            "t_opt s",
            "score",
            "path length m",
            "min clearance m",
        ],
    );
    for r in runs {
        t.push(vec![
            Cell::Int(u64::from(r.world)),
            Cell::text(r.spec.label()),
            Cell::text(r.variant.clone()),
            Cell::text(r.metrics.outcome.as_str()),
            Cell::Bool(r.metrics.reached),
            Cell::Bool(r.metrics.collided),
            Cell::opt(r.metrics.completion_time, 2),
            Cell::real(r.t_opt, 2),
            Cell::real(r.score, 4),
            Cell::real(r.metrics.path_length, 2),
            Cell::opt(r.metrics.min_clearance, 3),
        ]);
    }
    t
}

/// Over all worlds, per entrant: success, collision and timeout rates, mean time of the
/// successful runs, mean score.
#[must_use]
pub fn overall_table(title: &str, runs: &[Run], entrants: &[Entrant]) -> Table {
    let mut t =
        Table::new(title, &["planner", "variant", "worlds", "success", "collision", "timeout", "mean time s", "score"]);
    for e in entrants {
        let mine: Vec<&Run> = runs.iter().filter(|r| r.spec == e.spec && r.variant == e.variant).collect();
        let n = mine.len() as f64;
        let count = |f: &dyn Fn(&Run) -> bool| mine.iter().filter(|r| f(r)).count() as f64;
        let times: Vec<f64> = mine.iter().filter_map(|r| r.metrics.completion_time).collect();
        t.push(vec![
            Cell::text(e.spec.label()),
            Cell::text(e.variant.clone()),
            Cell::Int(mine.len() as u64),
            Cell::real(count(&|r| r.metrics.outcome == world::Outcome::Reached) / n, 3),
            Cell::real(count(&|r| r.metrics.outcome == world::Outcome::Collided) / n, 3),
            Cell::real(count(&|r| r.metrics.outcome == world::Outcome::TimedOut) / n, 3),
            Cell::opt((!times.is_empty()).then(|| times.iter().sum::<f64>() / times.len() as f64), 2),
            Cell::real(mine.iter().map(|r| r.score).sum::<f64>() / n, 4),
        ]);
    }
    t
}

/// The default location of a benchmark file: the vendored copy, or the shared folder.
#[must_use]
pub fn default_file(relative: &str) -> PathBuf {
    let vendored = PathBuf::from("reference/benchmarks").join(relative);
    if vendored.exists() {
        vendored
    } else {
        PathBuf::from("../shared/benchmarks").join(relative)
    }
}

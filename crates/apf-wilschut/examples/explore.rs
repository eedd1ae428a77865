//! Runs one scenario file with Wilschut's planner and prints what happened.
//!
//! `cargo run -p apf-wilschut --example explore -- FILE [key=value ...]`
use apf_wilschut::{Wilschut, WilschutConfig};
use world::metrics::MetricsWorkspace;
use world::{Configurable, Scenario, SettingValue, SimConfig, Simulator, Trace};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("usage: explore FILE [key=value ...]");
    let scenario = Scenario::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let mut cfg = WilschutConfig::default();
    if let Some(s) = scenario.settings.get("wilschut") {
        cfg.apply(s).unwrap();
    }
    cfg.profile = apf_wilschut::Profile::Corrected;
    let mut verbose = false;
    let mut max = None;
    for a in args {
        if a == "-v" {
            verbose = true;
            continue;
        }
        let (k, v) = a.split_once('=').unwrap();
        if k == "max" {
            max = Some(v.parse().unwrap());
            continue;
        }
        cfg.set(k, &SettingValue::parse(v)).unwrap();
    }
    if let Ok(list) = std::env::var("DEBUG_STEPS") {
        let steps: Vec<u64> = list.split(',').map(|x| x.parse().unwrap()).collect();
        debug_steps(&scenario, cfg.clone(), &steps);
    }
    let mut planner = Wilschut::new(cfg);
    let mut trace = Trace::new();
    let r = Simulator::run(&scenario, &mut planner, SimConfig { max_steps: max, ..SimConfig::default() }, &mut trace);
    let m = MetricsWorkspace::new().metrics(&trace, &r, &scenario.robot.params());
    if verbose {
        for rec in trace.records.iter().step_by(4) {
            println!(
                "{:4} p=({:.3},{:.3}) v=({:.3},{:.3}) |v|={:.2} d={:.3} c={:.3} f={}",
                rec.step,
                rec.position.x,
                rec.position.y,
                rec.velocity.x,
                rec.velocity.y,
                rec.velocity.norm(),
                rec.distance_to_target,
                rec.clearance.unwrap_or(f64::NAN),
                rec.flags.0
            );
        }
    }
    println!(
        "{} outcome={} steps={} path={:.3} avg={:.3} minclear={:.3} esc={} brake={} final={:.3}",
        scenario.name,
        r.outcome,
        r.steps,
        m.path_length,
        m.average_speed,
        m.min_clearance.unwrap_or(f64::NAN),
        m.escape_steps,
        m.emergency_brake_steps,
        m.final_distance
    );
}

#[allow(dead_code)]
fn debug_steps(scenario: &Scenario, cfg: WilschutConfig, steps: &[u64]) {
    use world::Planner;
    let mut planner = Wilschut::new(cfg);
    let mut sim = Simulator::new(scenario, &mut planner, SimConfig::default());
    while sim.finished().is_none() {
        let rec = sim.step(&mut planner);
        if steps.contains(&rec.step) {
            let d = planner.diagnostics();
            println!(
                "step {} p=({:.4},{:.4}) v=({:.4},{:.4}) att={:?} rep={:?} field={:?} esc={:?} ghost={:?} tau={:?}",
                rec.step,
                rec.position.x,
                rec.position.y,
                rec.velocity.x,
                rec.velocity.y,
                d.attractive,
                d.repulsive,
                d.field,
                d.escape,
                planner.ghosts(),
                rec.tau
            );
        }
    }
}

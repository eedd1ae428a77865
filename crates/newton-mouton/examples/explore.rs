//! Runs one scenario file with Mouton's planner and prints what happened.
//!
//! `cargo run -p newton-mouton --example explore -- FILE [key=value ...] [max=N] [-v]`
use newton_mouton::{Mouton, MoutonConfig};
use world::metrics::MetricsWorkspace;
use world::{Configurable, Scenario, SettingValue, SimConfig, Simulator, Trace};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("usage: explore FILE [key=value ...]");
    let scenario = Scenario::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let mut cfg = MoutonConfig::default();
    let (mut verbose, mut max) = (false, None);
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
    let mut planner = Mouton::new(cfg);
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
        "{} outcome={} steps={} path={:.3} avg={:.3} minclear={:.3} final={:.3} peaks={} rev={}",
        scenario.name,
        r.outcome,
        r.steps,
        m.path_length,
        m.average_speed,
        m.min_clearance.unwrap_or(f64::NAN),
        m.final_distance,
        m.speed_peaks,
        m.acceleration_reversals
    );
}

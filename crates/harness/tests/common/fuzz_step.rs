// One planner step on a state decoded from arbitrary bytes. Included by the fuzz target
// (`fuzz/fuzz_targets/planner_step.rs`) and by the bounded property test, so that both check
// the same thing. Plain functions only: it is `include!`d.

/// Reads finite numbers from `data`, 8 bytes each; non-finite bit patterns are skipped.
pub struct Numbers<'a> {
    data: &'a [u8],
}

impl Numbers<'_> {
    pub fn next(&mut self) -> Option<f64> {
        while self.data.len() >= 8 {
            let (head, rest) = self.data.split_at(8);
            self.data = rest;
            let x = f64::from_le_bytes(head.try_into().expect("8 bytes"));
            if x.is_finite() {
                return Some(x);
            }
        }
        None
    }

    fn positive(&mut self) -> Option<f64> {
        let x = self.next()?.abs();
        (x > 0.0).then_some(x)
    }
}

/// Decodes a state and steps every planner and profile on it.
pub fn check_planner_step(data: &[u8]) {
    use world::{Field, Observation, ObstacleState, Planner, RobotParams, RobotState, TargetState, Vec2};
    let mut n = Numbers { data };
    let vec = |n: &mut Numbers<'_>| -> Option<Vec2> { Some(Vec2::new(n.next()?, n.next()?)) };
    let Some(p) = vec(&mut n) else { return };
    let Some(v) = vec(&mut n) else { return };
    let Some(target) = vec(&mut n) else { return };
    let Some(target_v) = vec(&mut n) else { return };
    let (Some(v_max), Some(a_max), Some(mass)) = (n.positive(), n.positive(), n.positive()) else { return };
    let Some(radius) = n.next().map(f64::abs) else { return };
    let (Some(x0), Some(y0), Some(w), Some(h)) = (n.next(), n.next(), n.positive(), n.positive()) else { return };
    let step = n.next().map_or(0, |s| (s.abs() % 1000.0) as u64);
    let dt = n.positive().unwrap_or(1.0 / 32.0);
    let mut obstacles = Vec::new();
    while obstacles.len() < 8 {
        let (Some(c), Some(ov), Some(r)) = (vec(&mut n), vec(&mut n), n.positive()) else { break };
        obstacles.push(ObstacleState { position: c, velocity: ov, radius: r });
    }
    if !(mass * a_max).is_finite() {
        return;
    }
    let limits = RobotParams { radius, mass, inertia: world::Mat2::identity() * mass, body_force: Vec2::zeros(), v_max, a_max, tau0: mass * a_max, drive: world::Drive::Holonomic };
    let field = Field { left: x0, bottom: y0, right: x0 + w, top: y0 + h };
    if !(field.right.is_finite() && field.top.is_finite()) {
        return;
    }
    let obs = Observation {
        step,
        time: step as f64 * dt,
        dt,
        robot: RobotState { position: p, velocity: v, ..RobotState::default() },
        limits: &limits,
        target: TargetState { position: target, velocity: target_v },
        obstacles: &obstacles,
        field: Some(&field),
        path: &[],
    };
    let profiles = [apf_wilschut::Profile::AsPrinted, apf_wilschut::Profile::Corrected];
    for profile in profiles {
        // The second configuration also turns on every option beyond the report.
        for hessian in [false, true] {
            let cfg = apf_wilschut::WilschutConfig {
                profile,
                hessian,
                decay: Some(apf_wilschut::Decay::default()),
                fallback: hessian.then(apf_wilschut::Fallback::default),
                adaptive: hessian.then(apf_wilschut::Adaptive::default),
                force_speed: hessian.then_some(apf_wilschut::ForceSpeed { scale: 5.0 }),
                swept_path: hessian.then(apf_wilschut::SweptPath::default),
                ..Default::default()
            };
            let mut w = apf_wilschut::Wilschut::new(cfg);
            w.reset(&obs);
            for _ in 0..2 {
                let c = w.command(&obs);
                assert!(c.tau.x.is_finite() && c.tau.y.is_finite(), "wilschut {profile:?} hessian={hessian}: {:?} at {obs:?}", c.tau);
            }
        }
    }
    let mut m = newton_mouton::Mouton::default();
    m.reset(&obs);
    for _ in 0..2 {
        let c = m.command(&obs);
        assert!(c.tau.x.is_finite() && c.tau.y.is_finite(), "mouton: {:?} at {obs:?}", c.tau);
    }
    // The planners beside the report's, and one with guidance.
    let mut others: Vec<(&str, Box<dyn Planner>)> = vec![
        ("dwa", Box::new(world::VelocityControl::new(dwa::Dwa::new(dwa::DwaConfig::default())))),
        ("orca", Box::new(world::VelocityControl::new(orca::Orca::new(orca::OrcaConfig::default())))),
        ("khatib", Box::new(khatib::Khatib::new(khatib::KhatibConfig::default()))),
        ("mppi", Box::new(world::VelocityControl::new(mppi::Mppi::new(mppi::MppiConfig { batch_size: 64, ..mppi::MppiConfig::default() })))),
        ("spacetime", Box::new(world::VelocityControl::new(spacetime::SpaceTime::new(spacetime::SpaceTimeConfig::default())))),
        ("khatib+guided", Box::new(guidance::Guided::new(khatib::Khatib::new(khatib::KhatibConfig::default()), guidance::GuidanceConfig { max_expansions: 2_000, ..guidance::GuidanceConfig::default() }))),
        ("khatib+safe", Box::new(safety::Safe::new(khatib::Khatib::new(khatib::KhatibConfig::default()), safety::SafetyConfig::default()))),
    ];
    for (name, planner) in &mut others {
        planner.reset(&obs);
        for _ in 0..2 {
            let c = planner.command(&obs);
            assert!(c.tau.x.is_finite() && c.tau.y.is_finite(), "{name}: {:?} at {obs:?}", c.tau);
        }
    }
}

//! One environment: episodes of an [`EnvSpec`], one action per control period.

use std::sync::Arc;

use world::rng::SplitMix64;
use world::{
    Command, CommandFlags, Observation, Outcome, Planner, PlannerInfo, Scenario, SimConfig, Simulator, Twist, Vec2,
};

use super::observe::{self, Frame, Layout};
use super::{random_world, ActionKind, Axes, EnvSpec, Worlds};
use crate::benchmarks::World;

/// The planner the simulator asks: the command the caller set.
#[derive(Debug, Clone, Copy, Default)]
struct External(Command);

impl PlannerInfo for External {
    fn name(&self) -> &str {
        "external"
    }
}

impl Planner for External {
    fn reset(&mut self, _initial: &Observation<'_>) {}
    fn command(&mut self, _obs: &Observation<'_>) -> Command {
        self.0
    }
}

/// The scenario an episode runs: a benchmark world shared by every environment of the set,
/// or one made for this episode (a trial, a random field).
#[derive(Debug)]
enum Scene {
    Shared(Arc<[World]>, usize),
    Owned(Box<Scenario>),
}

impl Scene {
    fn scenario(&self) -> &Scenario {
        match self {
            Scene::Shared(w, i) => &w[*i].scenario,
            Scene::Owned(s) => s,
        }
    }
}

/// A world drawn at reset, before its trial is made.
enum Drawn {
    Shared(Arc<[World]>, usize),
    Made(Box<World>),
}

impl Drawn {
    fn world(&self) -> &World {
        match self {
            Drawn::Shared(w, i) => &w[*i],
            Drawn::Made(w) => w,
        }
    }

    fn into_scene(self) -> Scene {
        match self {
            Drawn::Shared(w, i) => Scene::Shared(w, i),
            Drawn::Made(w) => Scene::Owned(Box::new(w.scenario)),
        }
    }
}

type Sim<'a> = Simulator<'a>;

self_cell::self_cell!(
    /// An episode: its scenario and the simulator running it.
    struct Running {
        owner: Scene,
        #[covariant]
        dependent: Sim,
    }
);

/// Which world and trial a reset runs; what is not given is drawn from the environment's
/// generator.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Choice {
    /// The world's number (a benchmark's), or the field's index in the random family.
    pub world: Option<u32>,
    /// The trial (0: the world as it is).
    pub trial: Option<u32>,
}

/// Where an episode stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Status {
    #[default]
    Running,
    Reached,
    Collided,
    TimedOut,
}

impl Status {
    /// 0 running, 1 reached, 2 collided, 3 timed out.
    #[must_use]
    pub fn code(self) -> u8 {
        self as u8
    }

    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Running => "running",
            Status::Reached => "reached",
            Status::Collided => "collided",
            Status::TimedOut => "timed_out",
        }
    }

    fn of(outcome: Option<Outcome>) -> Status {
        match outcome {
            None => Status::Running,
            Some(Outcome::Reached) => Status::Reached,
            Some(Outcome::Collided) => Status::Collided,
            Some(Outcome::TimedOut) => Status::TimedOut,
        }
    }
}

/// What a step (or a reset) reports, with the reward's terms.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Step {
    pub reward: f64,
    /// Arrived or collided.
    pub terminated: bool,
    /// The step limit (the challenge's 100 s) ran out.
    pub truncated: bool,
    pub status: Status,
    /// How much nearer the goal the robot came this step, m.
    pub progress: f64,
    /// How long the step lasted, s (a control period, less when the episode ended inside it).
    pub duration: f64,
    /// The distance to the goal now, m.
    pub distance: f64,
    /// The episode's time so far, s, on the simulator's clock.
    pub elapsed: f64,
    /// On arrival: the task's time as the benchmark reports it (on the challenge's clock
    /// under it).
    pub time: Option<f64>,
    pub world: u32,
    pub trial: u32,
}

/// One environment ([`super`]).
pub struct Env {
    spec: Arc<EnvSpec>,
    layout: Layout,
    /// Whether vectors turn into the robot's frame.
    turn: bool,
    rng: SplitMix64,
    planner: External,
    running: Option<Running>,
    last: Step,
    order: Vec<(f64, u32)>,
}

impl std::fmt::Debug for Env {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Env").field("layout", &self.layout).field("last", &self.last).finish_non_exhaustive()
    }
}

impl Env {
    /// An environment of `spec`, not yet reset; its generator starts at seed 0.
    #[must_use]
    pub fn new(spec: Arc<EnvSpec>) -> Env {
        Env {
            layout: spec.layout(),
            turn: spec.axes == Axes::Robot,
            spec,
            rng: SplitMix64(0),
            planner: External::default(),
            running: None,
            last: Step::default(),
            order: Vec::new(),
        }
    }

    #[must_use]
    pub fn layout(&self) -> Layout {
        self.layout
    }

    #[must_use]
    pub fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    /// Starts an episode and writes its first observation into `row`. `seed` restarts the
    /// environment's generator (Gymnasium's `reset(seed=…)`); without it the generator goes
    /// on. Errors: a world or trial that is not there (the message names it).
    pub fn reset(&mut self, seed: Option<u64>, choice: Choice, row: &mut [f32]) -> anyhow::Result<Step> {
        if let Some(s) = seed {
            self.rng = SplitMix64(s);
        }
        let drawn = self.draw_world(choice.world)?;
        let world = drawn.world().id;
        let vary = self.spec.vary.then(|| 1 + (self.rng.next_u64() % u64::from(u32::MAX - 1)) as u32);
        let trial = choice.trial.or(vary).unwrap_or(0);
        let (scene, delay) = match self.spec.variation.trial(drawn.world(), trial)? {
            None => (drawn.into_scene(), 0),
            Some(t) => (Scene::Owned(Box::new(t.scenario)), t.control_delay_steps),
        };
        let config = SimConfig { clock: self.spec.clock, control_delay_steps: delay, ..SimConfig::default() };
        self.planner = External::default();
        let planner = &mut self.planner;
        let mut running = Running::new(scene, |s| Simulator::new(s.scenario(), planner, config));
        running.with_dependent_mut(|_, sim| {
            // The stack coming up: the world moves on until the first command is due.
            while sim.finished().is_none() && !sim.awaits_command() {
                sim.step(planner);
            }
        });
        let dt = running.borrow_owner().scenario().dt;
        let sim = running.borrow_dependent();
        let distance = (sim.target().position - sim.robot().position).norm();
        self.last = Step {
            status: Status::of(sim.finished()),
            distance,
            elapsed: sim.steps() as f64 * dt,
            world,
            trial,
            ..Step::default()
        };
        observe::write(sim, self.layout, self.turn, &mut self.order, row);
        self.running = Some(running);
        Ok(self.last)
    }

    /// The world of a reset, drawn or chosen.
    fn draw_world(&mut self, chosen: Option<u32>) -> anyhow::Result<Drawn> {
        match &self.spec.worlds {
            Worlds::Set(worlds) => {
                let i = match chosen {
                    Some(id) => worlds.iter().position(|w| w.id == id).ok_or_else(|| {
                        harness::error::input(format!(
                            "world: {id} is not one of this environment's {} worlds ({})",
                            worlds.len(),
                            super::span(worlds)
                        ))
                    })?,
                    None => (self.rng.next_u64() % worlds.len() as u64) as usize,
                };
                Ok(Drawn::Shared(worlds.clone(), i))
            }
            Worlds::Random(r) => {
                let i = match chosen {
                    Some(i) if u64::from(i) < r.count => u64::from(i),
                    Some(i) => {
                        return Err(harness::error::input(format!(
                            "world: the random family has fields 0 to {}, not {i}",
                            r.count - 1
                        )))
                    }
                    None => self.rng.next_u64() % r.count,
                };
                Ok(Drawn::Made(Box::new(random_world(r, &self.spec.condition, i))))
            }
        }
    }

    /// Holds `action` for one control period (or until the episode ends) and writes the
    /// observation after it into `row`. After the end, or before the first reset, it moves
    /// nothing and reports the end again with no reward. Allocates nothing.
    pub fn step(&mut self, action: [f64; 2], row: &mut [f32]) -> Step {
        let Some(running) = &mut self.running else { return Step { reward: 0.0, ..self.last } };
        if self.last.status != Status::Running {
            return Step { reward: 0.0, progress: 0.0, duration: 0.0, ..self.last };
        }
        let (spec, planner, turn) = (&*self.spec, &mut self.planner, self.turn);
        let before = self.last;
        running.with_dependent_mut(|_, sim| {
            planner.0 = command(spec.action, action, sim.robot().heading, turn);
            loop {
                sim.step(planner);
                if sim.finished().is_some() || sim.awaits_command() {
                    break;
                }
            }
        });
        let dt = running.borrow_owner().scenario().dt;
        let sim = running.borrow_dependent();
        let status = Status::of(sim.finished());
        let distance = (sim.target().position - sim.robot().position).norm();
        let elapsed = sim.steps() as f64 * dt;
        let progress = before.distance - distance;
        let duration = elapsed - before.elapsed;
        let w = &spec.reward;
        let mut reward = w.progress * progress + w.time * duration;
        let time = match status {
            Status::Reached => {
                reward += w.arrival;
                let r = sim.result();
                r.clocked_arrival.or_else(|| r.arrival_step.map(|s| s as f64 * dt))
            }
            Status::Collided => {
                reward += w.collision;
                None
            }
            _ => None,
        };
        self.last = Step {
            reward,
            terminated: matches!(status, Status::Reached | Status::Collided),
            truncated: status == Status::TimedOut,
            status,
            progress,
            duration,
            distance,
            elapsed,
            time,
            ..before
        };
        observe::write(sim, self.layout, self.turn, &mut self.order, row);
        self.last
    }

    /// What a planner would be given now (the condition's perception), or `None` before
    /// the first reset: drive the environment with a planner's commands by asking it here.
    #[must_use]
    pub fn observation(&self) -> Option<Observation<'_>> {
        self.running.as_ref().map(|r| r.borrow_dependent().observation())
    }

    /// The running episode's simulator (the true obstacles, the sensor, the result so far).
    #[must_use]
    pub fn simulator(&self) -> Option<&Simulator<'_>> {
        self.running.as_ref().map(Running::borrow_dependent)
    }

    /// The last step's (or reset's) report.
    #[must_use]
    pub fn last(&self) -> Step {
        self.last
    }

    /// Whether the episode has ended (or none has started).
    #[must_use]
    pub fn done(&self) -> bool {
        self.running.is_none() || self.last.status != Status::Running
    }
}

/// The command an action stands for: a twist as it is, a force turned from the robot's
/// frame into the world's when the observation turns.
fn command(kind: ActionKind, action: [f64; 2], heading: f64, turn: bool) -> Command {
    match kind {
        ActionKind::Twist => Command {
            tau: Vec2::zeros(),
            flags: CommandFlags::NONE,
            twist: Some(Twist { v: action[0], omega: action[1] }),
        },
        ActionKind::Force if turn => {
            let f = Frame::new(heading, true);
            Command::force(f.to_world(Vec2::new(action[0], action[1])))
        }
        ActionKind::Force => Command::force(Vec2::new(action[0], action[1])),
    }
}

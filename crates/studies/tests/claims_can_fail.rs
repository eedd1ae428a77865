//! Every claim can fail, and the ones that fail can pass: for each claim, rows changed the
//! way its sentence rules out make every judgement FAIL, and (for a claim that fails on the
//! measured rows) rows changed the way it asks for make every judgement PASS.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use harness::registry::PlannerLabel;
use studies::chapter8::claims::{self, Verdict};
use studies::chapter8::{self, Row};

fn rows() -> &'static [Row] {
    static ROWS: OnceLock<Vec<Row>> = OnceLock::new();
    ROWS.get_or_init(|| {
        let root: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        chapter8::run_all(&root.join("bench-scenarios")).unwrap().into_iter().filter(|r| r.key.is_report()).collect()
    })
}

/// Which rows a change applies to.
#[derive(Clone, Copy)]
struct Pick {
    experiment: &'static str,
    scenario: &'static str,
    variant: Option<&'static str>,
    mouton: Option<bool>,
}

const fn pick(experiment: &'static str, scenario: &'static str) -> Pick {
    Pick { experiment, scenario, variant: None, mouton: None }
}

impl Pick {
    const fn variant(self, v: &'static str) -> Pick {
        Pick { variant: Some(v), ..self }
    }
    const fn mouton(self) -> Pick {
        Pick { mouton: Some(true), ..self }
    }
    const fn wilschut(self) -> Pick {
        Pick { mouton: Some(false), ..self }
    }
    fn matches(&self, r: &Row) -> bool {
        let k = &r.key;
        k.experiment == self.experiment
            && k.scenario == self.scenario
            && self.variant.is_none_or(|v| k.variant == v)
            && self.mouton.is_none_or(|m| (k.planner == PlannerLabel::MOUTON) == m)
    }
}

type Change = fn(&mut Row);

fn changed(changes: &[(Pick, Change)]) -> Vec<Row> {
    let mut rows = rows().to_vec();
    for (p, f) in changes {
        let mut any = false;
        for r in rows.iter_mut().filter(|r| p.matches(r)) {
            f(r);
            any = true;
        }
        assert!(any, "no row for {} {}", p.experiment, p.scenario);
    }
    rows
}

fn verdicts(rows: &[Row], id: &str) -> Vec<(String, Verdict)> {
    let all = claims::evaluate(rows);
    let c = all.iter().find(|c| c.id == id).unwrap_or_else(|| panic!("no claim {id}"));
    c.judgements.iter().map(|j| (j.who.clone(), j.verdict)).collect()
}

struct Case {
    id: &'static str,
    fail: &'static [(Pick, Change)],
    pass: &'static [(Pick, Change)],
}

const S72: &str = "s7_2_one_obstacle_undamped";
const S73: &str = "s7_3_target_approach";
const H: &str = "mfile_hessian_test";
const S81: &str = "ch8_1_one_obstacle";
const S821: &str = "ch8_2_1_two_obstacles";
const S822: &str = "ch8_2_2_three_obstacles";
const S84: &str = "ch8_4_target_near_obstacle";
const S84B: &str = "ch8_4_target_near_obstacle_behind";
const TARGET: &str = "s7_7_moving_target";

fn no_reach(r: &mut Row) {
    r.metrics.reached = false;
    r.metrics.completion_time = None;
}
fn reach(r: &mut Row) {
    r.metrics.reached = true;
    r.metrics.collided = false;
    r.metrics.completion_time = Some(r.metrics.steps as f64 * r.dt);
}

const CASES: &[Case] = &[
    Case { id: "7.2-jump", fail: &[(pick("7.2", S72).variant("no decay"), |r| r.extra.jump = None)], pass: &[] },
    Case {
        id: "7.2-decay",
        fail: &[(pick("7.2", S72).variant("decay 0.9"), |r| r.metrics.path_length = 0.0)],
        pass: &[
            (pick("7.2", S72).variant("no decay"), |r| r.extra.kinks_after_closest = 5),
            (pick("7.2", S72).variant("decay 0.9"), |r| r.extra.kinks_after_closest = 0),
        ],
    },
    Case {
        id: "7.3-undamped",
        fail: &[(pick("7.3", S73).variant("zeta 0").wilschut(), |r| r.extra.final_swing = 0.0)],
        pass: &[],
    },
    Case {
        id: "7.3-underdamped",
        fail: &[(pick("7.3", S73).variant("zeta 0.5"), |r| r.extra.overshoot = 0.0)],
        pass: &[],
    },
    Case {
        id: "7.3-no-overshoot",
        fail: &[(pick("7.3", S73).variant("zeta 1"), |r| r.extra.overshoot = 0.5)],
        pass: &[],
    },
    Case {
        id: "7.3-slower",
        fail: &[(pick("7.3", S73).variant("zeta 2"), |r| r.extra.settle_time = Some(0.0))],
        pass: &[],
    },
    Case {
        id: "7.3-landing-fast",
        fail: &[(pick("7.3", S73).variant("landing, zeta 0"), |r| r.extra.settle_time = Some(100.0))],
        pass: &[],
    },
    Case {
        id: "7.3-landing-oscillates",
        fail: &[(pick("7.3", S73).variant("landing, zeta 0"), |r| r.extra.late_speed = 0.0)],
        pass: &[],
    },
    Case {
        id: "7.3-preferred",
        fail: &[(pick("7.3", S73).variant("landing, zeta 1.2"), |r| r.extra.late_speed = 1e9)],
        pass: &[],
    },
    Case { id: "3.2-mouton-undamped", fail: &[(pick("7.3", S73).mouton(), |r| r.extra.final_swing = 0.0)], pass: &[] },
    Case {
        id: "7.4-hessian",
        fail: &[
            (pick("7.4", H).variant("with Hessian"), |r| r.metrics.steps = 1),
            (pick("7.4", H).variant("with scalarised Hessian"), |r| r.metrics.steps = 1),
        ],
        pass: &[(pick("7.4", H).variant("with scalarised Hessian"), |r| {
            reach(r);
            r.metrics.steps = 1000;
        })],
    },
    Case {
        id: "7.4-full-hessian",
        fail: &[(pick("7.4", H).variant("with Hessian"), |r| r.metrics.collided = true)],
        pass: &[(pick("7.4", H).variant("with Hessian"), |r| {
            reach(r);
            r.metrics.steps = 1000;
        })],
    },
    Case {
        id: "7.6-head-on",
        fail: &[(pick("7.6", "mfile_move1_diag_headon").wilschut(), |r| r.metrics.collided = true)],
        pass: &[],
    },
    Case {
        id: "7.6-crossing",
        fail: &[(pick("7.6", "mfile_move3_lowright_to_upleft"), |r| r.metrics.collided = true)],
        pass: &[],
    },
    Case {
        id: "7.6-chaser",
        fail: &[(pick("7.6", "mfile_move5_chasing"), |r| r.metrics.collided = false)],
        pass: &[(pick("7.6", "mfile_move5_chasing"), |r| r.metrics.collided = true)],
    },
    Case { id: "7.7-moving-target", fail: &[(pick("7.7", TARGET), |r| r.metrics.path_length = 5.0)], pass: &[] },
    Case {
        id: "7.8-border",
        fail: &[(pick("7.8", "mfile_border_trouble"), |r| r.metrics.time_outside_field = 0.0)],
        pass: &[(pick("7.8", "mfile_border_trouble"), |r| r.metrics.time_outside_field = 1.0)],
    },
    Case { id: "8.1-mouton-on-line", fail: &[(pick("8.1", S72).mouton(), reach)], pass: &[] },
    Case { id: "8.1-passes", fail: &[(pick("8.1", S72).wilschut(), no_reach)], pass: &[] },
    Case {
        id: "8.1-faster",
        fail: &[(pick("8.1", S81).wilschut(), |r| r.metrics.completion_time = Some(1e3))],
        pass: &[],
    },
    Case {
        id: "8.1-speed",
        fail: &[(pick("8.1", S81).wilschut(), |r| r.metrics.average_speed = 100.0)],
        pass: &[(pick("8.1", S81).mouton(), |r| r.metrics.average_speed = 2.25)],
    },
    Case {
        id: "8.1-path",
        fail: &[(pick("8.1", S81).wilschut(), |r| r.metrics.path_length = 0.1)],
        pass: &[(pick("8.1", S81).mouton(), |r| r.metrics.path_length = 5.9)],
    },
    Case {
        id: "8.1-fewer",
        fail: &[(pick("8.1", S81).wilschut(), |r| r.extra.speed_kinks = 100)],
        pass: &[
            (pick("8.1", S81).wilschut(), |r| r.extra.speed_kinks = 0),
            (pick("8.1", S81).mouton(), |r| r.extra.speed_kinks = 9),
        ],
    },
    Case {
        id: "8.2.1-faster",
        fail: &[(pick("8.2.1", S821).wilschut(), |r| r.metrics.completion_time = Some(1e3))],
        pass: &[],
    },
    Case { id: "8.2.1-two", fail: &[(pick("8.2.1", S821).wilschut(), |r| r.extra.speed_kinks = 3)], pass: &[] },
    Case {
        id: "8.2.1-mouton-waits",
        fail: &[(pick("8.2.1", S821).mouton(), |r| r.extra.stall_speed = Some(4.0))],
        pass: &[],
    },
    Case { id: "8.2.2-trapped", fail: &[(pick("8.2.2", S822).variant("weight 2, gain 0.05"), reach)], pass: &[] },
    Case { id: "8.2.2-escapes", fail: &[(pick("8.2.2", S822).variant("weight 1000, gain 6"), no_reach)], pass: &[] },
    Case { id: "8.2.2-mouton-4x", fail: &[(pick("8.2.2", S822).mouton(), |r| r.metrics.steps = 1)], pass: &[] },
    Case {
        id: "8.3-mouton-head-on",
        fail: &[(pick("7.6", "mfile_move1_diag_headon").mouton(), |r| r.metrics.collided = false)],
        pass: &[],
    },
    Case {
        id: "8.3-intercept",
        fail: &[(pick("7.7", TARGET).wilschut(), no_reach)],
        pass: &[(pick("7.7", TARGET).mouton(), no_reach)],
    },
    Case { id: "8.4-reaches", fail: &[(pick("8.4", S84).wilschut(), |r| r.metrics.collided = true)], pass: &[] },
    Case { id: "8.4-reaches-behind", fail: &[(pick("8.4", S84B).wilschut(), no_reach)], pass: &[] },
    Case { id: "8.4-mouton", fail: &[(pick("8.4", S84).mouton(), reach)], pass: &[] },
    Case {
        id: "8.4-mouton-behind",
        fail: &[(pick("8.4", S84B).mouton(), reach)],
        pass: &[(pick("8.4", S84B).mouton(), no_reach)],
    },
    Case {
        id: "8.5-time",
        fail: &[(pick("8.2.1", S821).wilschut(), |r| r.metrics.completion_time = Some(1e3))],
        pass: &[],
    },
    Case { id: "8.5-smooth", fail: &[(pick("8.1", S81).wilschut(), |r| r.metrics.sparc = Some(-100.0))], pass: &[] },
];

#[test]
fn every_claim_fails_on_rows_its_sentence_rules_out() {
    for case in CASES {
        for (who, v) in verdicts(&changed(case.fail), case.id) {
            assert_eq!(v, Verdict::Fail, "{} for {who} should fail", case.id);
        }
    }
}

#[test]
fn every_claim_that_fails_passes_on_rows_it_asks_for() {
    let measured = claims::evaluate(rows());
    for c in &measured {
        if c.judgements.iter().all(|j| j.verdict == Verdict::Pass) {
            continue;
        }
        let case = CASES.iter().find(|k| k.id == c.id).unwrap();
        assert!(!case.pass.is_empty(), "{} fails on the measured rows; give it a case that passes", c.id);
        for (who, v) in verdicts(&changed(case.pass), case.id) {
            assert_eq!(v, Verdict::Pass, "{} for {who} should pass", case.id);
        }
    }
}

#[test]
fn every_claim_has_a_case_and_every_fail_a_reading() {
    let measured = claims::evaluate(rows());
    for c in &measured {
        assert!(CASES.iter().any(|k| k.id == c.id), "claim {} has no case", c.id);
        for j in &c.judgements {
            assert!(
                j.verdict == Verdict::Pass || j.reading.is_some(),
                "{} for {} fails without a reading",
                c.id,
                j.who
            );
        }
    }
    assert_eq!(CASES.len(), measured.len(), "a case for a claim that no longer exists");
}

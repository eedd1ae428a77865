use super::*;
use world::{CompletionRule, PlannerInfo};

#[test]
fn labels_read_and_print_back() {
    for text in PlannerLabel::known() {
        assert_eq!(PlannerLabel::parse(&text).unwrap().to_string(), text);
    }
    assert_eq!(PlannerLabel::parse("wilschut").unwrap(), PlannerLabel::CORRECTED);
    assert_eq!(PlannerLabel::parse("wilschut/printed").unwrap(), PlannerLabel::AS_PRINTED);
    let e = PlannerLabel::parse("mouton/fast").unwrap_err();
    assert!(e.contains("unknown planner \"mouton/fast\"") && e.contains("straight-line"), "{e}");
    for text in PlannerLabel::known() {
        let guided = PlannerLabel::parse(&format!("{text}+guided")).unwrap();
        assert!(guided.has(WrapperId::GUIDED));
        assert_eq!(guided.to_string(), format!("{text}+guided"));
    }
    assert_eq!(PlannerLabel::parse("wilschut+guided").unwrap(), PlannerLabel::CORRECTED.with(WrapperId::GUIDED));
    assert!(PlannerLabel::parse("dwa+guidedd").is_err());
}

#[test]
fn safe_labels_read_in_either_order_and_take_safety_settings_only_when_safe() {
    let l = PlannerLabel::parse("dwa+safe+guided").unwrap();
    assert!(l.has(WrapperId::SAFE) && l.has(WrapperId::GUIDED));
    // Wrapped in the order written: the guidance outermost here.
    assert_eq!(l.to_string(), "dwa+safe+guided");
    assert_eq!(PlannerLabel::parse(&l.to_string()).unwrap(), l);
    assert_eq!(Blueprint::default_for(l).build().name(), "dwa+safe+guided");
    let other = PlannerLabel::parse("dwa+guided+safe").unwrap();
    assert_ne!(other, l);
    assert_eq!(Blueprint::default_for(other).build().name(), "dwa+guided+safe");
    assert_eq!(PlannerLabel::parse("wilschut+safe").unwrap(), PlannerLabel::CORRECTED.with(WrapperId::SAFE));
    assert!(PlannerLabel::parse("dwa+safe+safe").is_err());
    let bp = PlannerLabel::ORCA.with(WrapperId::SAFE).resolve([&serde_json::json!({"safety": {"gamma": 3}})]).unwrap();
    assert_eq!(bp.wrapper_config(WrapperId::SAFE).unwrap()["gamma"].as_f64(), Some(3.0));
    assert_eq!(bp.build().name(), "orca+safe");
    assert_eq!(bp.config()["safety"]["gamma"].as_f64(), Some(3.0));
    let e = PlannerLabel::ORCA.resolve([&serde_json::json!({"safety": {"gamma": 3}})]).unwrap_err();
    assert_eq!(e.to_string(), "setting `safety`: the planner orca has no safety filter; name it orca+safe");
    let e =
        PlannerLabel::KHATIB.with(WrapperId::SAFE).resolve([&serde_json::json!({"safety": {"gama": 3}})]).unwrap_err();
    assert_eq!(e.field, "safety.gama");
    let e = PlannerLabel::KHATIB
        .with(WrapperId::SAFE)
        .resolve([&serde_json::json!({"safety": {"gamma": -1}})])
        .unwrap_err();
    assert_eq!(e.field, "safety.gamma");
}

#[test]
fn guidance_settings_reach_the_guidance_of_guided_planners_only() {
    let g = serde_json::json!({"guidance": {"look_ahead": 2.5}, "samples": 10});
    let bp = PlannerLabel::DWA.with(WrapperId::GUIDED).resolve([&g]).unwrap();
    assert_eq!(bp.wrapper_config(WrapperId::GUIDED).unwrap()["look_ahead"].as_f64(), Some(2.5));
    assert_eq!(bp.config()["guidance"]["look_ahead"].as_f64(), Some(2.5));
    assert_eq!(bp.config()["samples"].as_u64(), Some(10));
    assert_eq!(bp.build().name(), "dwa+guided");
    let e = PlannerLabel::DWA.resolve([&g]).unwrap_err();
    assert_eq!(e.to_string(), "setting `guidance`: the planner dwa is not guided; name it dwa+guided");
    let bad = serde_json::json!({"guidance": {"look_ahaed": 1}});
    let e = PlannerLabel::ORCA.with(WrapperId::GUIDED).resolve([&bad]).unwrap_err();
    assert_eq!(e.field, "guidance.look_ahaed");
    assert!(e.to_string().contains("known: resolution, clearance, look_ahead"), "{e}");
    let bad = serde_json::json!({"guidance": {"resolution": 0}});
    let e = PlannerLabel::KHATIB.with(WrapperId::GUIDED).resolve([&bad]).unwrap_err();
    assert_eq!(e.to_string(), "setting `guidance.resolution`: must lie in [0.01, 1], got 0");
    for id in PlannerId::all() {
        let label = PlannerLabel::parse(id.as_str()).unwrap();
        assert!(label.resolve(std::iter::empty()).is_ok(), "{id}");
        assert!(label.with(WrapperId::GUIDED).resolve(std::iter::empty()).is_ok(), "{id}");
    }
}

#[test]
fn overlays_apply_in_order_and_the_label_profile_wins() {
    let a = serde_json::json!({"alpha_v": 0.0, "profile": "as-printed", "escape": {"gain": 0.2}});
    let b = serde_json::json!({"escape": {"hold_time": 1.0}});
    let bp = PlannerLabel::AS_PRINTED.resolve([&a, &b]).unwrap();
    let c = bp.config();
    assert_eq!((c["alpha_v"].as_f64(), c["profile"].as_str()), (Some(0.0), Some("as-printed")));
    assert_eq!((c["escape"]["gain"].as_f64(), c["escape"]["hold_time"].as_f64()), (Some(0.2), Some(1.0)));
    assert_eq!(bp.completion(), CompletionRule::BeforeStep);
    assert_eq!(bp.build().name(), "wilschut/as-printed");
}

#[test]
fn errors_name_the_path() {
    let bad = serde_json::json!({"escape": {"gain": "high"}});
    let e = PlannerLabel::CORRECTED.resolve([&bad]).unwrap_err();
    assert_eq!(e.field, "escape.gain");
    let bad = serde_json::json!({"alpah_v": 0});
    let e = PlannerLabel::MOUTON.resolve([&bad]).unwrap_err();
    assert!(e.to_string().starts_with("unknown setting `alpah_v` (known: target_weight_exponent, "), "{e}");
    let e = PlannerLabel::CORRECTED.resolve([&serde_json::json!({"escape": {"gian": 1}})]).unwrap_err();
    assert_eq!(e.field, "escape.gian");
    let bad = serde_json::json!({"decay": {"factor": 2.0}});
    let e = PlannerLabel::CORRECTED.resolve([&bad]).unwrap_err();
    assert_eq!(e.to_string(), "setting `decay.factor`: must lie in [0, 1), got 2");
    assert!(PlannerLabel::STRAIGHT_LINE.resolve([&serde_json::json!({"k": 1})]).is_err());
    let other = serde_json::json!({"profile": "as-printed"});
    let e = PlannerLabel::CORRECTED.resolve([&other]).unwrap_err();
    assert!(e.to_string().contains("contradicts the planner wilschut/corrected"), "{e}");
    let e = PlannerLabel::CORRECTED.resolve([&serde_json::json!({"profile": "printedd"})]).unwrap_err();
    assert!(e.to_string().contains("unknown variant `printedd`"), "{e}");
}

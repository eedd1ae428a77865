//! A planner's checked configuration, ready to build planners from.

use std::sync::Arc;

use serde_json::Value;
use world::{CompletionRule, Planner};

use super::label::PlannerLabel;
use super::table::{Resolved, ResolvedWrapper, WrapperId};

/// A planner's checked configuration: builds planners, and knows how the simulator must
/// judge completion for them. Cloning it is cheap (the configurations are shared).
#[derive(Debug, Clone)]
pub struct Blueprint {
    label: PlannerLabel,
    resolved: Arc<dyn Resolved>,
    /// The wrappers' configurations, innermost first.
    wrappers: Arc<[(WrapperId, Arc<dyn ResolvedWrapper>)]>,
}

impl Blueprint {
    pub(super) fn new(
        label: PlannerLabel,
        resolved: Arc<dyn Resolved>,
        wrappers: Vec<(WrapperId, Arc<dyn ResolvedWrapper>)>,
    ) -> Self {
        Blueprint { label, resolved, wrappers: wrappers.into() }
    }

    /// The planner with its default settings.
    #[must_use]
    pub fn default_for(label: PlannerLabel) -> Blueprint {
        label.resolve(std::iter::empty()).expect("the defaults are valid")
    }

    #[must_use]
    pub fn label(&self) -> PlannerLabel {
        self.label
    }

    /// A new planner, ready for [`Planner::reset`]: the planner, wrapped in the label's order
    /// (the last written outermost: in `dwa+guided+safe` the filter judges the command the
    /// guided planner gives).
    #[must_use]
    pub fn build(&self) -> Box<dyn Planner + Send> {
        self.wrappers.iter().fold(self.resolved.build(), |inner, (_, w)| w.wrap(inner))
    }

    /// Whether `other` is this blueprint or a clone of it (the same shared configurations):
    /// a planner built from one serves the other after a [`Planner::reset`].
    #[must_use]
    pub fn same(&self, other: &Blueprint) -> bool {
        self.label == other.label
            && Arc::ptr_eq(&self.resolved, &other.resolved)
            && Arc::ptr_eq(&self.wrappers, &other.wrappers)
    }

    #[must_use]
    pub fn completion(&self) -> CompletionRule {
        self.resolved.completion()
    }

    /// The profile the configuration runs (`-` without one).
    #[must_use]
    pub fn profile(&self) -> &'static str {
        self.resolved.profile()
    }

    /// The settings of `wrapper`, as JSON, if it is round the planner.
    #[must_use]
    pub fn wrapper_config(&self, wrapper: WrapperId) -> Option<Value> {
        self.wrappers.iter().find(|(w, _)| *w == wrapper).map(|(_, c)| c.to_json())
    }

    /// The configuration, as JSON, each wrapper's under its key.
    #[must_use]
    pub fn config(&self) -> Value {
        let mut json = self.resolved.to_json();
        if let Value::Object(m) = &mut json {
            let mut wrappers: Vec<&(WrapperId, Arc<dyn ResolvedWrapper>)> = self.wrappers.iter().collect();
            wrappers.sort_by_key(|(w, _)| *w);
            for (w, c) in wrappers {
                m.insert(w.key().into(), c.to_json());
            }
        }
        json
    }
}

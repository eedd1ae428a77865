//! How well tracks follow the truth: the CLEAR MOT measures of Bernardin and Stiefelhagen
//! ("Evaluating Multiple Object Tracking Performance: The CLEAR MOT Metrics", EURASIP J. Image
//! Video Process., 2008), with fragmentations (Li, Huang and Nevatia, CVPR 2009) and the RMS
//! error of the matched velocities.
//!
//! Each frame: a truth object keeps last frame's hypothesis if it is still within `threshold`;
//! the rest are matched by the Hungarian method on distance, pairs beyond `threshold` refused.
//! A truth object matched to a different hypothesis than at its last match is an identity
//! switch; one tracked, lost and tracked again is a fragmentation. MOTA is
//! `1 − (misses + false positives + switches) / truth objects`, MOTP the mean distance of the
//! matches.

use serde::Serialize;

use crate::hungarian::Hungarian;
use crate::math::{Real, Vec2};

/// An object in a frame: a truth's or a hypothesis's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Object {
    pub id: u64,
    pub position: Vec2,
    pub velocity: Vec2,
}

/// The totals over every frame so far.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct MotSummary {
    pub frames: u64,
    pub truths: u64,
    pub matches: u64,
    pub misses: u64,
    pub false_positives: u64,
    pub switches: u64,
    pub fragmentations: u64,
    /// Σ distances of the matches, m; Σ squared velocity errors, m²/s².
    pub distance_sum: Real,
    pub velocity_squared_sum: Real,
}

impl MotSummary {
    /// Multiple object tracking accuracy (1 when nothing is missed, invented or switched).
    #[must_use]
    pub fn mota(&self) -> Real {
        if self.truths == 0 {
            return 1.0;
        }
        1.0 - (self.misses + self.false_positives + self.switches) as Real / self.truths as Real
    }

    /// Multiple object tracking precision: the mean distance of a match, m.
    #[must_use]
    pub fn motp(&self) -> Real {
        self.distance_sum / self.matches.max(1) as Real
    }

    /// RMS error of the matched velocities, m/s.
    #[must_use]
    pub fn velocity_rms(&self) -> Real {
        (self.velocity_squared_sum / self.matches.max(1) as Real).sqrt()
    }

    /// Adds another run's totals.
    pub fn add(&mut self, o: &MotSummary) {
        self.frames += o.frames;
        self.truths += o.truths;
        self.matches += o.matches;
        self.misses += o.misses;
        self.false_positives += o.false_positives;
        self.switches += o.switches;
        self.fragmentations += o.fragmentations;
        self.distance_sum += o.distance_sum;
        self.velocity_squared_sum += o.velocity_squared_sum;
    }
}

#[derive(Debug, Clone, Copy)]
struct History {
    truth: u64,
    last_hypothesis: Option<u64>,
    tracked: bool,
}

/// Accumulates CLEAR MOT frame by frame.
#[derive(Debug, Clone, Default)]
pub struct ClearMot {
    threshold: Real,
    history: Vec<History>,
    summary: MotSummary,
    truth_match: Vec<Option<usize>>,
    hypothesis_taken: Vec<bool>,
    free_truths: Vec<usize>,
    free_hypotheses: Vec<usize>,
    hungarian: Hungarian,
}

impl ClearMot {
    /// Matches farther apart than `threshold` (m) are refused.
    #[must_use]
    pub fn new(threshold: Real) -> Self {
        ClearMot { threshold, ..ClearMot::default() }
    }

    #[must_use]
    pub fn summary(&self) -> MotSummary {
        self.summary
    }

    fn history(&mut self, truth: u64) -> &mut History {
        let i = match self.history.iter().position(|h| h.truth == truth) {
            Some(i) => i,
            None => {
                self.history.push(History { truth, last_hypothesis: None, tracked: false });
                self.history.len() - 1
            }
        };
        &mut self.history[i]
    }

    /// One frame: the truth objects and the hypotheses.
    pub fn frame(&mut self, truths: &[Object], hypotheses: &[Object]) {
        let t2 = self.threshold * self.threshold;
        self.truth_match.clear();
        self.truth_match.resize(truths.len(), None);
        self.hypothesis_taken.clear();
        self.hypothesis_taken.resize(hypotheses.len(), false);
        // Last frame's correspondences first, while they hold.
        for (i, t) in truths.iter().enumerate() {
            let last = self.history(t.id).last_hypothesis;
            if let Some(j) = hypotheses.iter().position(|h| Some(h.id) == last) {
                if !self.hypothesis_taken[j] && (hypotheses[j].position - t.position).norm_squared() <= t2 {
                    self.truth_match[i] = Some(j);
                    self.hypothesis_taken[j] = true;
                }
            }
        }
        self.free_truths.clear();
        self.free_truths.extend((0..truths.len()).filter(|&i| self.truth_match[i].is_none()));
        self.free_hypotheses.clear();
        self.free_hypotheses.extend((0..hypotheses.len()).filter(|&j| !self.hypothesis_taken[j]));
        let (ft, fh) = (&self.free_truths, &self.free_hypotheses);
        let forbidden = self.threshold * (ft.len() + fh.len() + 1) as Real;
        let distance = |a: usize, b: usize| (truths[ft[a]].position - hypotheses[fh[b]].position).norm();
        let cost = |a: usize, b: usize| {
            let d = distance(a, b);
            if d <= self.threshold {
                d
            } else {
                forbidden
            }
        };
        let answer = self.hungarian.solve(ft.len(), fh.len(), cost);
        for (a, b) in answer.iter().enumerate() {
            if let Some(b) = b.filter(|&b| distance(a, b) <= self.threshold) {
                self.truth_match[ft[a]] = Some(fh[b]);
            }
        }
        self.count(truths, hypotheses);
    }

    fn count(&mut self, truths: &[Object], hypotheses: &[Object]) {
        self.summary.frames += 1;
        self.summary.truths += truths.len() as u64;
        let mut matched = 0;
        for (i, t) in truths.iter().enumerate() {
            let m = self.truth_match[i];
            let h = self.history(t.id);
            let was_tracked = h.tracked;
            let before = h.last_hypothesis;
            h.tracked = m.is_some();
            let Some(j) = m else {
                self.summary.misses += 1;
                continue;
            };
            let hyp = hypotheses[j];
            let switched = before.is_some_and(|b| b != hyp.id);
            let fragmented = !was_tracked && before.is_some();
            h.last_hypothesis = Some(hyp.id);
            matched += 1;
            self.summary.switches += u64::from(switched);
            self.summary.fragmentations += u64::from(fragmented);
            self.summary.distance_sum += (hyp.position - t.position).norm();
            self.summary.velocity_squared_sum += (hyp.velocity - t.velocity).norm_squared();
        }
        self.summary.matches += matched;
        self.summary.false_positives += (hypotheses.len() as u64).saturating_sub(matched);
    }
}

//! The tracker keeps identities through a crossing and an occlusion, estimates velocities,
//! and is judged by CLEAR MOT counted by hand.

mod common;

use common::{allocations, beams, cast, Counting, Rng};
use perception::fit::{kasa, known_radius};
use perception::{ClearMot, Hungarian, Object, TrackState, Tracker, TrackerConfig, Vec2};

#[global_allocator]
static ALLOCATOR: Counting = Counting;

const DT: f64 = 1.0 / 16.0;

#[test]
fn the_hungarian_method_finds_the_optimal_assignment() {
    let mut rng = Rng(1);
    let mut ours = Hungarian::default();
    for _ in 0..300 {
        let rows = 1 + (rng.next_u64() % 8) as usize;
        let columns = rows + (rng.next_u64() % 5) as usize;
        let costs: Vec<Vec<i64>> =
            (0..rows).map(|_| (0..columns).map(|_| (rng.next_u64() % 1000) as i64).collect()).collect();
        let weights = pathfinding::matrix::Matrix::from_rows(costs.clone()).unwrap();
        let (best, _) = pathfinding::kuhn_munkres::kuhn_munkres_min(&weights);
        let answer = ours.solve(rows, columns, |r, c| costs[r][c] as f64).to_vec();
        let total: i64 = answer.iter().enumerate().map(|(r, c)| costs[r][c.unwrap()]).sum();
        assert_eq!(total, best);
        let mut used: Vec<usize> = answer.iter().map(|c| c.unwrap()).collect();
        used.sort_unstable();
        used.dedup();
        assert_eq!(used.len(), rows, "each column once");
        // The transpose: more rows than columns leaves rows without one.
        let t = ours.solve(columns, rows, |r, c| costs[c][r] as f64).to_vec();
        assert_eq!(t.iter().flatten().count(), rows);
        let total_t: i64 = t.iter().enumerate().filter_map(|(r, c)| c.map(|c| costs[c][r])).sum();
        assert_eq!(total_t, best);
    }
}

/// Runs `steps` scans of circles at `positions(t)` from a robot at rest at the origin, and
/// returns, per step, each truth's track id (the nearest confirmed track within 0.3 m).
fn run(
    tracker: &mut Tracker,
    steps: usize,
    positions: impl Fn(f64) -> Vec<(Vec2, f64)>,
    mut each: impl FnMut(usize, &Tracker),
) {
    let (dirs, spacing) = beams(0.0);
    let mut rng = Rng(9);
    let mut ranges = Vec::with_capacity(720);
    let robot = Vec2::zeros();
    for k in 0..steps {
        cast(robot, &dirs, &positions(k as f64 * DT), 0.01, &mut rng, &mut ranges);
        tracker.update(robot, &ranges, &dirs, spacing, DT);
        each(k, tracker);
    }
}

fn id_near(tracker: &Tracker, p: Vec2) -> Option<u64> {
    tracker.tracks().iter().find(|t| t.state != TrackState::Tentative && (t.position - p).norm() < 0.3).map(|t| t.id)
}

#[test]
fn identities_survive_a_crossing_and_velocities_converge() {
    // Two 0.5 m discs cross in front of the robot at 0.5 m/s, at right angles to each other.
    let a = |t: f64| Vec2::new(5.0, -3.0 + 0.5 * t);
    let b = |t: f64| Vec2::new(3.0 + 0.5 * t, 3.0 - 0.5 * t);
    let mut tracker = Tracker::new(TrackerConfig::default());
    let (mut ids_a, mut ids_b) = (Vec::new(), Vec::new());
    run(
        &mut tracker,
        200,
        |t| vec![(a(t), 0.5), (b(t), 0.5)],
        |k, tr| {
            let t = k as f64 * DT;
            if k > 20 {
                ids_a.push(id_near(tr, a(t)));
                ids_b.push(id_near(tr, b(t)));
            }
            if k > 60 {
                for (p, v) in [(a(t), Vec2::new(0.0, 0.5)), (b(t), Vec2::new(0.5, -0.5))] {
                    if let Some(track) = tr.tracks().iter().find(|x| (x.position - p).norm() < 0.3) {
                        assert!((track.velocity - v).norm() < 0.15, "step {k}: {:?} vs {v:?}", track.velocity);
                        assert!(track.mover, "step {k}: a disc at 0.5 m/s is a mover");
                    }
                }
            }
        },
    );
    // The discs overlap in view for a while (one hides the other); each keeps one id.
    let distinct = |ids: &[Option<u64>]| {
        let mut v: Vec<u64> = ids.iter().flatten().copied().collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    assert_eq!(distinct(&ids_a).len(), 1, "{ids_a:?}");
    assert_eq!(distinct(&ids_b).len(), 1, "{ids_b:?}");
    assert_ne!(distinct(&ids_a), distinct(&ids_b));
}

#[test]
fn a_track_coasts_through_an_occlusion_and_keeps_its_id() {
    // A disc walks behind a static pillar nearer the robot: partly hidden for 1.8 s (|y| < 1.1
    // m), wholly for 0.3 s (|y| < 0.1 m).
    let mover = |t: f64| Vec2::new(6.0, -2.5 + 0.6 * t);
    let pillar = (Vec2::new(3.0, 0.0), 0.3);
    let mut tracker = Tracker::new(TrackerConfig::default());
    let mut ids = Vec::new();
    let mut hidden_coasting = false;
    run(
        &mut tracker,
        160,
        |t| vec![pillar, (mover(t), 0.5)],
        |k, tr| {
            let t = k as f64 * DT;
            let p = mover(t);
            if (-0.1..0.1).contains(&p.y) {
                hidden_coasting |=
                    tr.tracks().iter().any(|x| x.state == TrackState::Coasting && (x.position - p).norm() < 0.5);
            } else if k > 20 && !(-1.1..1.1).contains(&p.y) {
                ids.push(id_near(tr, p));
            }
            // The pillar is tracked, at rest, and never a mover.
            if k > 20 {
                let still =
                    tr.tracks().iter().find(|x| (x.position - pillar.0).norm() < 0.2).expect("the pillar is tracked");
                assert!(!still.mover && still.velocity.norm() < 0.1);
            }
        },
    );
    assert!(hidden_coasting, "the hidden track coasts");
    let mut v: Vec<u64> = ids.iter().flatten().copied().collect();
    v.dedup();
    assert_eq!(v.len(), 1, "one id before and after: {ids:?}");
}

#[test]
fn tentative_tracks_die_at_once_and_coasting_ones_after_coast_time() {
    let config = TrackerConfig { coast_time: 0.5, ..TrackerConfig::default() };
    let mut tracker = Tracker::new(config);
    let disc = vec![(Vec2::new(3.0, 0.5), 0.4)];
    run(&mut tracker, 1, |_| disc.clone(), |_, _| {});
    assert_eq!(tracker.tracks().len(), 1);
    assert_eq!(tracker.tracks()[0].state, TrackState::Tentative);
    run(&mut tracker, 1, |_| vec![], |_, _| {});
    assert!(tracker.tracks().is_empty(), "a tentative track missed once is gone");
    run(&mut tracker, 5, |_| disc.clone(), |_, _| {});
    let id = tracker.tracks()[0].id;
    assert_eq!(id, 1, "ids are never reused");
    assert_eq!(tracker.tracks()[0].state, TrackState::Confirmed);
    let mut alive = 0;
    run(&mut tracker, 12, |_| vec![], |_, tr| alive += usize::from(!tr.tracks().is_empty()));
    // 0.5 s at 16 Hz: eight scans unseen, then deleted.
    assert_eq!(alive, 8);
}

#[test]
fn separate_objects_are_separate_clusters_and_walls_are_not_tracked() {
    let mut tracker = Tracker::new(TrackerConfig::default());
    // Two discs 0.3 m apart at 4 m (beyond Borges and Aldon's breakpoint there), and a wall of
    // touching posts.
    let mut world = vec![(Vec2::new(4.0, 0.4), 0.3), (Vec2::new(4.0, -0.5), 0.3)];
    world.extend((0..30).map(|k| (Vec2::new(-1.0 + 0.15 * k as f64, -3.0), 0.075)));
    run(&mut tracker, 5, |_| world.clone(), |_, _| {});
    let tracks = tracker.tracks();
    assert_eq!(tracks.len(), 2, "{tracks:?}");
    for (c, _) in &world[..2] {
        assert!(tracks.iter().any(|t| (t.position - c).norm() < 0.1));
    }
}

#[test]
fn a_known_radius_pins_the_centre_of_a_partial_arc() {
    let mut rng = Rng(4);
    let (centre, r) = (Vec2::new(4.0, 1.0), 0.5);
    let (mut free, mut known) = (0.0, 0.0);
    for _ in 0..200 {
        // The near 100° of the circle, with 1 cm noise.
        let facing = (-centre).normalize();
        let base = facing.y.atan2(facing.x);
        let points: Vec<Vec2> = (0..25)
            .map(|k| {
                let a = base - 0.87 + 1.74 * k as f64 / 24.0;
                centre + Vec2::new(a.cos(), a.sin()) * (r + 0.01 * rng.normal())
            })
            .collect();
        let f = kasa(&points).unwrap();
        free += (f.centre - centre).norm_squared();
        known += (known_radius(&points, r, f.centre).centre - centre).norm_squared();
    }
    assert!(known < 0.25 * free, "known {known} against free {free}");
}

#[test]
fn clear_mot_counts_by_hand() {
    let o = |id, x: f64| Object { id, position: Vec2::new(x, 0.0), velocity: Vec2::new(1.0, 0.0) };
    let mut mot = ClearMot::new(0.5);
    // Frame 1: truths 1 and 2 matched by hypotheses 10 and 20; a stray hypothesis 30.
    mot.frame(&[o(1, 0.0), o(2, 5.0)], &[o(10, 0.1), o(20, 5.2), o(30, 9.0)]);
    // Frame 2: truth 1 now matched by 20 (a switch); truth 2 missed.
    mot.frame(&[o(1, 0.0), o(2, 5.0)], &[o(20, 0.1)]);
    // Frame 3: truth 2 found again by 20 after being lost: a switch back? No, 20 was its own;
    // it is a fragmentation. Truth 1 is matched by 10: a switch (its last was 20).
    mot.frame(&[o(1, 0.0), o(2, 5.0)], &[o(10, 0.0), o(20, 5.0)]);
    let s = mot.summary();
    assert_eq!((s.frames, s.truths, s.matches, s.misses, s.false_positives), (3, 6, 5, 1, 1));
    assert_eq!((s.switches, s.fragmentations), (2, 1));
    assert!((s.mota() - (1.0 - 4.0 / 6.0)).abs() < 1e-12);
    assert!((s.motp() - (0.1 + 0.2 + 0.1) / 5.0).abs() < 1e-12);
    assert_eq!(s.velocity_rms(), 0.0);
}

#[test]
fn no_scan_allocates_once_warm() {
    let mut tracker = Tracker::new(TrackerConfig::default());
    let world = |t: f64| {
        (0..20)
            .map(|k| (Vec2::new(2.5 + 1.2 * (k % 5) as f64, -6.0 + 3.0 * (k / 5) as f64 + 0.3 * t), 0.2))
            .collect::<Vec<_>>()
    };
    let (dirs, spacing) = beams(0.0);
    let mut rng = Rng(2);
    let mut ranges = Vec::with_capacity(720);
    let scans: Vec<Vec<f64>> = (0..60)
        .map(|k| {
            cast(Vec2::zeros(), &dirs, &world(k as f64 * DT), 0.01, &mut rng, &mut ranges);
            ranges.clone()
        })
        .collect();
    for s in &scans[..20] {
        tracker.update(Vec2::zeros(), s, &dirs, spacing, DT);
    }
    let before = allocations();
    for s in &scans[20..] {
        tracker.update(Vec2::zeros(), s, &dirs, spacing, DT);
    }
    assert_eq!(allocations(), before);
    assert!(tracker.tracks().len() >= 15);
}

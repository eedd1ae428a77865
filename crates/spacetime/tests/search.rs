//! The space-time search: arrival times that can be worked out by hand, walls, waiting for a
//! gap, doom, the painted discs, and buffers reused between searches.

use proptest::prelude::*;
use spacetime::search::{Found, Lattice, Query, Search};
use world::{Real, Vec2};

fn lattice(nx: usize, ny: usize, cell: Real) -> Lattice {
    Lattice { origin: Vec2::zeros(), cell, nx, ny }
}

#[test]
fn an_empty_field_is_crossed_at_full_speed() {
    // Moves of two cells (0.1 m) per layer: 5 m take 50 layers.
    let mut s = Search::new(lattice(120, 41, 0.05), 0.1);
    let q = Query { start: Vec2::new(0.0, 1.0), goal: Vec2::new(5.0, 1.0), goal_radius: 0.01, layers: 200 };
    let found = s.run(&q, |_, _| {});
    let Found::Arrived { layer, first, .. } = found else { panic!("{found:?}") };
    assert_eq!(layer, 50);
    assert!(
        (s.lattice().centre(first) - Vec2::new(0.1, 1.0)).norm() < 1e-12,
        "first move to {}",
        s.lattice().centre(first)
    );
    // Off the axes: each move is at most 0.1 m, so it takes at least ⌈d/0.1⌉ layers; with
    // moves of two cells (0.1 m straight, 0.071 m diagonal) going 3 along and 1 across is
    // 20 diagonal and 20 straight moves, 79% of the speed.
    let q = Query { goal: Vec2::new(3.0, 2.0), ..q };
    let Found::Arrived { layer, .. } = s.run(&q, |_, _| {}) else { panic!() };
    let d = (Vec2::new(3.0, 2.0) - Vec2::new(0.0, 1.0)).norm();
    assert!(layer as Real >= (d / 0.1).ceil(), "{layer} layers for {d} m");
    assert_eq!(layer, 40);
}

#[test]
fn a_closed_wall_is_never_crossed() {
    let mut s = Search::new(lattice(60, 40, 0.1), 0.2);
    let q = Query { start: Vec2::new(0.5, 2.0), goal: Vec2::new(5.0, 2.0), goal_radius: 0.05, layers: 100 };
    let mut beyond = 0;
    let found = s.run_observed(
        &q,
        |_, p| {
            for j in 0..=40 {
                p.disc(Vec2::new(3.0, 0.1 * j as Real), 0.15);
            }
        },
        |_, reached| reached.for_each(|c| beyond += usize::from(c % 60 >= 30)),
    );
    assert!(matches!(found, Found::Horizon { .. }), "{found:?}");
    assert_eq!(beyond, 0, "cells beyond the wall were reached");
    let Found::Horizon { distance, .. } = found else { unreachable!() };
    // The nearest cell this side of the wall: its centre at 2.8 m, (3.0 − 0.15 is blocked from 2.9).
    assert!((distance - 2.2).abs() < 1e-9, "{distance}");
}

#[test]
fn the_robot_waits_for_a_gap_that_opens_later() {
    // A one-cell corridor blocked at cells 10 to 20 until layer 30.
    let mut s = Search::new(lattice(101, 1, 0.1), 0.1);
    let q = Query { start: Vec2::zeros(), goal: Vec2::new(10.0, 0.0), goal_radius: 0.01, layers: 500 };
    let found = s.run(&q, |layer, p| {
        if layer < 30 {
            p.disc(Vec2::new(1.5, 0.0), 0.55);
        }
    });
    // Cell 9 by layer 9, cell 10 at layer 30, cell 100 at layer 120.
    let Found::Arrived { layer, .. } = found else { panic!("{found:?}") };
    assert_eq!(layer, 120);
}

#[test]
fn a_way_blocked_everywhere_is_doomed_at_the_last_free_layer() {
    let mut s = Search::new(lattice(30, 30, 0.1), 0.2);
    let q = Query { start: Vec2::new(1.5, 1.5), goal: Vec2::new(2.5, 2.5), goal_radius: 0.01, layers: 20 };
    let found = s.run(&q, |layer, p| {
        if layer == 6 {
            p.disc(Vec2::new(1.5, 1.5), 10.0);
        }
    });
    assert!(matches!(found, Found::Doomed { layer: 5, .. }), "{found:?}");
    assert!(found.first().is_some());
    let trapped = s.run(&q, |_, p| p.disc(Vec2::new(1.5, 1.5), 10.0));
    assert_eq!(trapped, Found::Trapped);
    assert_eq!(trapped.first(), None);
}

#[test]
fn a_goal_no_distance_reaches_still_gives_a_first_move() {
    let mut s = Search::new(lattice(10, 10, 0.1), 0.2);
    for goal in [Vec2::new(1e200, 0.0), Vec2::new(Real::NAN, 0.0), Vec2::new(Real::INFINITY, 1.0)] {
        let q = Query { start: Vec2::new(0.5, 0.5), goal, goal_radius: 0.1, layers: 5 };
        let found = s.run(&q, |_, _| {});
        assert!(matches!(found, Found::Horizon { .. }), "{goal}: {found:?}");
        assert!(found.first().is_some_and(|c| c < 100), "{goal}: {found:?}");
    }
}

#[test]
fn a_start_off_the_grid_is_trapped() {
    let mut s = Search::new(lattice(10, 10, 0.1), 0.2);
    let q = Query { start: Vec2::new(-1.0, 0.0), goal: Vec2::zeros(), goal_radius: 0.1, layers: 5 };
    assert_eq!(s.run(&q, |_, _| {}), Found::Trapped);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// With one move reaching the whole grid, layer 1's reachable cells are exactly the cells
    /// whose centres lie outside every painted disc.
    #[test]
    fn painted_discs_block_exactly_the_cells_inside_them(
        discs in prop::collection::vec((-0.5..3.5f64, -0.5..2.5f64, 0.0..0.8f64), 1..6),
    ) {
        let l = Lattice { origin: Vec2::new(0.03, -0.02), cell: 0.1, nx: 31, ny: 21 };
        let mut s = Search::new(l, 10.0);
        let start = l.centre(0);
        // The start cell is kept free so that the search has somewhere to begin.
        let q = Query { start, goal: Vec2::new(100.0, 0.0), goal_radius: 0.0, layers: 1 };
        let mut reached = vec![false; l.nx * l.ny];
        s.run_observed(
            &q,
            |_, p| for &(x, y, r) in &discs { p.disc(Vec2::new(x, y), r) },
            |layer, set| if layer == 1 { set.for_each(|c| reached[c] = true) },
        );
        for (c, &got) in reached.iter().enumerate() {
            let p = l.centre(c);
            let inside = discs.iter().any(|&(x, y, r)| (p - Vec2::new(x, y)).norm_squared() < r * r);
            prop_assert_eq!(got, !inside, "cell {} at {:?}", c, p);
        }
    }

    /// A search answers the same whatever ran on its buffers before.
    #[test]
    fn reused_buffers_do_not_change_an_answer(
        a in prop::collection::vec((0.0..4.0f64, 0.0..4.0f64, 0.1..0.6f64, -1.0..1.0f64, -1.0..1.0f64), 0..8),
        b in prop::collection::vec((0.0..4.0f64, 0.0..4.0f64, 0.1..0.6f64, -1.0..1.0f64, -1.0..1.0f64), 0..8),
    ) {
        let l = lattice(41, 41, 0.1);
        let q = Query { start: Vec2::new(0.5, 0.5), goal: Vec2::new(3.5, 3.5), goal_radius: 0.1, layers: 30 };
        let paint = |discs: &[(f64, f64, f64, f64, f64)]| {
            let discs = discs.to_vec();
            move |layer: usize, p: &mut spacetime::search::Painter<'_>| {
                let t = layer as Real * 0.2;
                for &(x, y, r, vx, vy) in &discs {
                    p.disc(Vec2::new(x + vx * t, y + vy * t), r);
                }
            }
        };
        let fresh = Search::new(l, 0.2).run(&q, paint(&a));
        let mut used = Search::new(l, 0.2);
        used.run(&q, paint(&b));
        used.run(&Query { start: Vec2::new(3.0, 1.0), ..q }, paint(&b));
        prop_assert_eq!(used.run(&q, paint(&a)), fresh);
    }
}

//! Figures like the report's, as SVG: the path with each obstacle's inner and influence
//! circles, moving obstacles' tracks and ghosts; the speed with `v_max`; the acceleration
//! with `±a_max`; and the distances to the target and the obstacles over time.

use harness::episode::Recording;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
pub use world::Ranges;
use world::{Scenario, Vec2};

const PALETTE: [RGBColor; 4] =
    [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(148, 103, 189)];
const GREY: RGBColor = RGBColor(140, 140, 140);
const LIGHT: RGBColor = RGBColor(200, 200, 200);

fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow::anyhow!("drawing failed: {e:?}")
}

fn circle(c: Vec2, r: f64) -> Vec<(f64, f64)> {
    (0..=96).map(|i| i as f64 / 96.0 * std::f64::consts::TAU).map(|a| (c.x + r * a.cos(), c.y + r * a.sin())).collect()
}

/// Bounds of the path panel: the field, the path, the obstacles' start positions, with equal
/// scales on both axes.
fn path_bounds(scenario: &Scenario, runs: &[(&str, &Recording)]) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let f = &scenario.field;
    let (mut x0, mut x1, mut y0, mut y1) = (f.left, f.right, f.bottom, f.top);
    for (_, rec) in runs {
        for r in &rec.trace.records {
            x0 = x0.min(r.position.x);
            x1 = x1.max(r.position.x);
            y0 = y0.min(r.position.y);
            y1 = y1.max(r.position.y);
        }
    }
    // Keep obstacles that start far outside (the report's movers) from shrinking the picture.
    let pad = 0.3;
    let (w, h) = (x1 - x0 + 2.0 * pad, y1 - y0 + 2.0 * pad);
    let side = w.max(h);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    (cx - side / 2.0..cx + side / 2.0, cy - side / 2.0..cy + side / 2.0)
}

fn draw_path_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    scenario: &Scenario,
    runs: &[(&str, &Recording, Ranges)],
    title: &str,
) -> anyhow::Result<()> {
    let plain: Vec<(&str, &Recording)> = runs.iter().map(|(n, r, _)| (*n, *r)).collect();
    let (xr, yr) = path_bounds(scenario, &plain);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(40)
        .build_cartesian_2d(xr, yr)
        .map_err(err)?;
    chart.configure_mesh().x_desc("x (m)").y_desc("y (m)").light_line_style(WHITE.mix(0.0)).draw().map_err(err)?;
    let f = &scenario.field;
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(f.left, f.bottom), (f.right, f.bottom), (f.right, f.top), (f.left, f.top), (f.left, f.bottom)],
            BLACK.stroke_width(1),
        )))
        .map_err(err)?;
    let robot_r = scenario.robot.radius;
    // Obstacles are drawn from the longest run; circles with the first Wilschut run's ranges
    // (Mouton has no influence range of that kind), or the first run's.
    let longest = runs.iter().max_by_key(|(_, r, _)| r.trace.records.len()).expect("at least one run").1;
    let ranges = runs.iter().find(|(_, _, g)| g.fixed_reach.is_some() || g.influence != 1.0).map_or(runs[0].2, |r| r.2);
    let ranges = runs.iter().map(|r| r.2).find(|g| g.fixed_reach.is_some()).unwrap_or(ranges);
    for (i, spec) in scenario.obstacles.iter().enumerate() {
        let track: Vec<Vec2> = longest.obstacles.iter().map(|o| o[i]).collect();
        let moving = track.first() != track.last();
        let reach = ranges.fixed_reach.unwrap_or(spec.radius + robot_r);
        // A moving obstacle is drawn where it came closest to the robot.
        let at = if moving {
            let k = (0..track.len())
                .min_by(|&a, &b| {
                    let da = (track[a] - longest.trace.records[a].position).norm();
                    let db = (track[b] - longest.trace.records[b].position).norm();
                    da.total_cmp(&db)
                })
                .unwrap_or(0);
            let pts: Vec<(f64, f64)> = track.iter().map(|p| (p.x, p.y)).collect();
            chart.draw_series(std::iter::once(PathElement::new(pts, LIGHT.stroke_width(1)))).map_err(err)?;
            chart
                .draw_series(std::iter::once(PathElement::new(circle(track[0], spec.radius), LIGHT.stroke_width(1))))
                .map_err(err)?;
            track[k]
        } else {
            track[0]
        };
        chart.draw_series(std::iter::once(Polygon::new(circle(at, spec.radius), BLACK.mix(0.25)))).map_err(err)?;
        chart.draw_series(std::iter::once(PathElement::new(circle(at, reach), BLACK.stroke_width(1)))).map_err(err)?;
        chart
            .draw_series(DashedLineSeries::new(circle(at, reach + ranges.influence), 6, 4, GREY.stroke_width(1)))
            .map_err(err)?;
    }
    for (_, rec, _) in runs {
        for g in &rec.markers {
            let r = g.radius.clamp(0.03, 0.1);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    circle(g.position, r),
                    RGBColor(230, 140, 0).stroke_width(1),
                )))
                .map_err(err)?;
        }
    }
    let first = runs[0].1;
    let target_track: Vec<(f64, f64)> = first.target.iter().map(|p| (p.x, p.y)).collect();
    if target_track.first() != target_track.last() {
        chart.draw_series(DashedLineSeries::new(target_track, 3, 3, BLACK.stroke_width(1))).map_err(err)?;
    }
    for (k, (name, rec, _)) in runs.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let pts: Vec<(f64, f64)> = rec.trace.records.iter().map(|r| (r.position.x, r.position.y)).collect();
        chart
            .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
            .map_err(err)?
            .label(format!("{name}: {}", rec.result.outcome))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)));
    }
    let start = Vec2::from(scenario.robot.position);
    let goal = first.target.last().copied().unwrap_or_else(|| Vec2::from(scenario.target.position));
    chart.draw_series(std::iter::once(Circle::new((start.x, start.y), 4, BLACK.filled()))).map_err(err)?;
    chart.draw_series(std::iter::once(Cross::new((goal.x, goal.y), 6, RED.stroke_width(2)))).map_err(err)?;
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(err)?;
    Ok(())
}

fn draw_time_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    y_desc: &str,
    series: &[Series],
    limits: &[f64],
) -> anyhow::Result<()> {
    let t_end = series.iter().flat_map(|s| s.points.last().map(|p| p.0)).fold(0.1, f64::max);
    let mut lo = limits.iter().copied().fold(f64::INFINITY, f64::min);
    let mut hi = limits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for s in series {
        for &(_, y) in &s.points {
            if y.is_finite() {
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-3);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(48)
        .build_cartesian_2d(0.0..t_end, (lo - pad)..(hi + pad))
        .map_err(err)?;
    chart.configure_mesh().x_desc("t (s)").y_desc(y_desc).light_line_style(WHITE.mix(0.0)).draw().map_err(err)?;
    for &l in limits {
        chart
            .draw_series(DashedLineSeries::new(vec![(0.0, l), (t_end, l)], 6, 4, GREY.stroke_width(1)))
            .map_err(err)?;
    }
    for s in series {
        let colour = PALETTE[s.colour % PALETTE.len()];
        let style = colour.stroke_width(1);
        if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(s.points.iter().copied(), 4, 3, style))
                .map_err(err)?
                .label(s.name.clone())
                .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 16, y)], 4, 3, colour.stroke_width(2)));
        } else {
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), style))
                .map_err(err)?
                .label(s.name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)));
        }
    }
    if series.len() > 1 {
        chart.configure_series_labels().background_style(WHITE.mix(0.85)).border_style(BLACK).draw().map_err(err)?;
    }
    Ok(())
}

/// One line of a time panel.
struct Series {
    name: String,
    colour: usize,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

/// Signed acceleration along the direction of travel (its magnitude when at rest).
fn tangential(rec: &Recording) -> Vec<(f64, f64)> {
    rec.trace
        .records
        .iter()
        .skip(1)
        .map(|r| {
            let s = r.velocity.norm();
            let a = if s > 1e-9 { r.acceleration.dot(&(r.velocity / s)) } else { r.acceleration.norm() };
            (r.t, a)
        })
        .collect()
}

/// The four-panel figure for one or more planners on one scenario, as SVG text.
pub fn episode_figure(scenario: &Scenario, runs: &[(&str, &Recording, Ranges)], title: &str) -> anyhow::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1200, 960)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (top, bottom) = root.split_vertically(520);
        let (path_area, speed_area) = top.split_horizontally(560);
        let (acc_area, dist_area) = bottom.split_horizontally(600);
        draw_path_panel(&path_area, scenario, runs, title)?;
        let params = scenario.robot.params();
        let line = |name: String, colour: usize, dashed: bool, points: Vec<(f64, f64)>| Series {
            name,
            colour,
            dashed,
            points,
        };
        let speeds: Vec<Series> = runs
            .iter()
            .enumerate()
            .map(|(k, (n, r, _))| {
                line((*n).to_string(), k, false, r.trace.records.iter().map(|x| (x.t, x.velocity.norm())).collect())
            })
            .collect();
        draw_time_panel(&speed_area, "Speed", "|v| (m/s)", &speeds, &[params.v_max])?;
        let accs: Vec<Series> =
            runs.iter().enumerate().map(|(k, (n, r, _))| line((*n).to_string(), k, false, tangential(r))).collect();
        draw_time_panel(&acc_area, "Acceleration along the path", "a (m/s²)", &accs, &[-params.a_max, params.a_max])?;
        let mut dists: Vec<Series> = Vec::new();
        for (k, (n, r, _)) in runs.iter().enumerate() {
            dists.push(line(
                format!("{n}: target"),
                k,
                false,
                r.trace.records.iter().map(|x| (x.t, x.distance_to_target)).collect(),
            ));
            if !scenario.obstacles.is_empty() {
                let clear: Vec<(f64, f64)> =
                    r.trace.records.iter().filter_map(|x| x.clearance.map(|c| (x.t, c))).collect();
                dists.push(line(format!("{n}: nearest obstacle surface"), k, true, clear));
            }
        }
        draw_time_panel(&dist_area, "Distances", "m", &dists, &[0.0])?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

//! The observation row: what the condition perceives, with the goal and the robot's motion.

use world::{ObstacleState, Real, Simulator, Vec2};

/// The head of every row: goal offset (2), velocity and yaw rate (3), heading cosine and
/// sine (2).
pub const HEAD: usize = 7;
/// Columns of one obstacle: offset (2), radius, velocity (2).
pub const OBSTACLE: usize = 5;

/// What an observation row holds after its [`HEAD`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// The nearest obstacles by surface distance, `OBSTACLE` columns each, nearest first;
    /// rows past the last obstacle are zero (radius 0: no obstacle).
    Obstacles(usize),
    /// The lidar's ranges, m, first beam first; a beam that returns nothing reads the
    /// sensor's longest range.
    Scan(usize),
}

impl Layout {
    /// The row's length.
    #[must_use]
    pub fn len(&self) -> usize {
        HEAD + match *self {
            Layout::Obstacles(k) => k * OBSTACLE,
            Layout::Scan(b) => b,
        }
    }

    /// Never: a row always has its head.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// `(name, shape)` of each part of the row, in order, for a dictionary of arrays.
    #[must_use]
    pub fn parts(&self) -> Vec<(&'static str, Vec<usize>)> {
        let mut parts = vec![("goal", vec![2]), ("velocity", vec![3]), ("heading", vec![2])];
        match *self {
            Layout::Obstacles(k) => parts.push(("obstacles", vec![k, OBSTACLE])),
            Layout::Scan(b) => parts.push(("scan", vec![b])),
        }
        parts
    }
}

/// Turns world vectors into the observation's frame: the robot's for a robot with a front,
/// the world's axes for the holonomic robot.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frame {
    cos: Real,
    sin: Real,
    turn: bool,
}

impl Frame {
    pub(crate) fn new(heading: Real, turn: bool) -> Frame {
        Frame { cos: heading.cos(), sin: heading.sin(), turn }
    }

    /// A vector of this frame in the world's axes.
    pub(crate) fn to_world(self, v: Vec2) -> Vec2 {
        if self.turn {
            Vec2::new(self.cos * v.x - self.sin * v.y, self.sin * v.x + self.cos * v.y)
        } else {
            v
        }
    }

    fn apply(&self, v: Vec2) -> [f32; 2] {
        if self.turn {
            [(self.cos * v.x + self.sin * v.y) as f32, (-self.sin * v.x + self.cos * v.y) as f32]
        } else {
            [v.x as f32, v.y as f32]
        }
    }
}

/// Writes the observation of `sim` into `row` (`layout.len()` long). `order` is scratch for
/// the nearest obstacles, kept between steps so that a step allocates nothing.
pub(crate) fn write(sim: &Simulator<'_>, layout: Layout, turn: bool, order: &mut Vec<(Real, u32)>, row: &mut [f32]) {
    debug_assert_eq!(row.len(), layout.len());
    let robot = sim.robot();
    let frame = Frame::new(robot.heading, turn);
    let goal = frame.apply(sim.target().position - robot.position);
    let velocity = frame.apply(robot.velocity);
    row[..HEAD].copy_from_slice(&[
        goal[0],
        goal[1],
        velocity[0],
        velocity[1],
        robot.yaw_rate as f32,
        frame.cos as f32,
        frame.sin as f32,
    ]);
    let rest = &mut row[HEAD..];
    match layout {
        Layout::Obstacles(k) => {
            let obs = sim.observation();
            nearest(obs.obstacles, robot.position, k, order);
            rest.fill(0.0);
            for (slot, &(_, i)) in rest.chunks_exact_mut(OBSTACLE).zip(order.iter()) {
                let o = &obs.obstacles[i as usize];
                let offset = frame.apply(o.position - robot.position);
                let v = frame.apply(o.velocity);
                slot.copy_from_slice(&[offset[0], offset[1], o.radius as f32, v[0], v[1]]);
            }
        }
        Layout::Scan(b) => {
            let sensor = sim.sensor().expect("a scan layout runs under a lidar");
            let far = sensor.lidar().config().range_max;
            let ranges = &sensor.scan().ranges;
            debug_assert_eq!(ranges.len(), b);
            for (out, r) in rest.iter_mut().zip(ranges) {
                *out = if r.is_finite() { *r as f32 } else { far as f32 };
            }
        }
    }
}

/// The `k` obstacles nearest `at` by surface distance, nearest first (ties by index), as
/// `(distance, index)` in `order`: a selection, then a sort of the `k`, O(n + k log k).
fn nearest(obstacles: &[ObstacleState], at: Vec2, k: usize, order: &mut Vec<(Real, u32)>) {
    order.clear();
    order.extend(obstacles.iter().enumerate().map(|(i, o)| ((o.position - at).norm() - o.radius, i as u32)));
    let by = |a: &(Real, u32), b: &(Real, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
    if order.len() > k {
        order.select_nth_unstable_by(k, by);
        order.truncate(k);
    }
    order.sort_unstable_by(by);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_are_the_first_k_of_a_full_sort() {
        let obstacles: Vec<ObstacleState> = (0..40)
            .map(|i| {
                let a = f64::from(i) * 0.7;
                ObstacleState {
                    position: Vec2::new(a.cos() * f64::from(i % 7 + 1), a.sin() * f64::from(i % 5 + 1)),
                    velocity: Vec2::zeros(),
                    radius: 0.1 + 0.01 * f64::from(i % 3),
                }
            })
            .collect();
        let mut order = Vec::new();
        nearest(&obstacles, Vec2::new(0.3, -0.2), 9, &mut order);
        let mut all: Vec<(Real, u32)> = obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| ((o.position - Vec2::new(0.3, -0.2)).norm() - o.radius, i as u32))
            .collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        assert_eq!(order, all[..9]);
        nearest(&obstacles[..4], Vec2::zeros(), 9, &mut order);
        assert_eq!(order.len(), 4);
    }

    #[test]
    fn the_robot_frame_puts_what_is_ahead_on_x() {
        let f = Frame::new(std::f64::consts::FRAC_PI_2, true);
        let [x, y] = f.apply(Vec2::new(0.0, 2.0));
        assert!((x - 2.0).abs() < 1e-6 && y.abs() < 1e-6);
        let [x, y] = f.apply(Vec2::new(-1.0, 0.0));
        assert!(x.abs() < 1e-6 && (y - 1.0).abs() < 1e-6, "what is to the west is on the left of a robot facing north");
        assert_eq!(Frame::new(1.0, false).apply(Vec2::new(3.0, 4.0)), [3.0, 4.0]);
    }
}

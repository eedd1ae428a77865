//! The corrected profile's forces are the negative gradients of its potential.

use apf_wilschut::{Potential, WilschutConfig};
use ghosts::Ghost;
use nalgebra::Matrix4;
use world::math::vec2;
use world::{Field, Observation, ObstacleState, RobotParams, RobotState, TargetState, Vec2};

/// A small deterministic generator, so that failures reproduce.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn vec(&mut self, lo: f64, hi: f64) -> Vec2 {
        vec2(self.range(lo, hi), self.range(lo, hi))
    }
}

struct Scene {
    limits: RobotParams,
    field: Field,
    obstacles: Vec<ObstacleState>,
    target: TargetState,
}

impl Scene {
    fn random(rng: &mut Lcg) -> Scene {
        let n = 1 + (rng.next() * 4.0) as usize;
        let obstacles = (0..n)
            .map(|_| ObstacleState {
                position: rng.vec(0.5, 4.5),
                velocity: rng.vec(-2.0, 2.0),
                radius: rng.range(0.1, 0.6),
            })
            .collect();
        let mut limits = RobotParams::report();
        limits.radius = rng.range(0.0, 0.3);
        Scene {
            limits,
            field: Field::REPORT,
            obstacles,
            target: TargetState { position: rng.vec(0.5, 4.5), velocity: rng.vec(-1.0, 1.0) },
        }
    }

    fn obs(&self) -> Observation<'_> {
        Observation {
            step: 0,
            time: 0.0,
            dt: 1.0 / 32.0,
            robot: RobotState::default(),
            limits: &self.limits,
            target: self.target,
            obstacles: &self.obstacles,
            field: Some(&self.field),
            path: &[],
        }
    }
}

fn random_config(rng: &mut Lcg) -> WilschutConfig {
    let mut c = WilschutConfig::corrected();
    c.m = [1.5, 2.0, 3.0][(rng.next() * 3.0) as usize];
    c.n = [1.5, 2.0, 2.5][(rng.next() * 3.0) as usize];
    c.k = [0.0, 1.0, 2.0, 3.0][(rng.next() * 4.0) as usize];
    c.alpha_p = rng.range(1.0, 20.0);
    c.alpha_v = rng.range(0.0, 8.0);
    c.eta = rng.range(0.2, 3.0);
    c.rho_0 = rng.range(0.5, 2.0);
    let on = rng.next() < 0.5;
    let path = apf_wilschut::SweptPath {
        eta: rng.range(0.5, 4.0),
        horizon: rng.range(0.5, 4.0),
        width: rng.range(0.0, 1.5),
        ..apf_wilschut::SweptPath::default()
    };
    c.swept_path = on.then_some(path);
    c
}

/// Central differences of `u` along each coordinate of the 4-vector `(p, v)`, with one
/// Richardson step (steps `h` and `h/2`) so that the error is of order `h⁴`.
fn numeric_gradient(u: impl Fn(Vec2, Vec2) -> Option<f64>, p: Vec2, v: Vec2, h: f64) -> Option<[f64; 4]> {
    let central = |i: usize, h: f64| -> Option<f64> {
        let mut e = [0.0; 4];
        e[i] = h;
        let plus = u(p + vec2(e[0], e[1]), v + vec2(e[2], e[3]))?;
        let minus = u(p - vec2(e[0], e[1]), v - vec2(e[2], e[3]))?;
        Some((plus - minus) / (2.0 * h))
    };
    let mut g = [0.0; 4];
    for (i, gi) in g.iter_mut().enumerate() {
        *gi = (4.0 * central(i, h / 2.0)? - central(i, h)?) / 3.0;
    }
    Some(g)
}

/// Whether the set of active obstacles is the same everywhere in a box of half-width `h` (no
/// switching surface crosses the finite-difference stencil).
fn same_activity(pot: &Potential<'_>, p: Vec2, v: Vec2, h: f64) -> bool {
    let signature = |p: Vec2, v: Vec2| {
        let mut sig = Vec::new();
        pot.forces_with(p, v, |_, active, force, _| sig.push((active, force != Vec2::zeros())));
        sig
    };
    let base = signature(p, v);
    for i in 0..4 {
        for s in [-1.0, 1.0] {
            let mut e = [0.0; 4];
            e[i] = s * 2.0 * h;
            if signature(p + vec2(e[0], e[1]), v + vec2(e[2], e[3])) != base {
                return false;
            }
        }
    }
    true
}

#[test]
fn every_force_is_the_negative_gradient_of_the_potential() {
    let mut rng = Lcg(7);
    let (mut checked, mut with_repulsion, mut with_path) = (0, 0, 0);
    for _ in 0..4000 {
        let scene = Scene::random(&mut rng);
        let cfg = random_config(&mut rng);
        let ghost = Ghost { position: rng.vec(0.0, 5.0), radius: 0.1, weight: rng.range(0.0, 1.0) };
        let obs = scene.obs();
        let pot = Potential::new(&cfg, &obs, Some(&ghost));
        let p = rng.vec(0.2, 4.8);
        let v = rng.vec(-4.0, 4.0);
        let h = 1e-4;
        let parts = pot.forces(p, v);
        // Right at a barrier (D → 0, forces of 10⁵ and more) no finite difference resolves the
        // curvature; those states are skipped.
        let barrier = (parts.rep_p.norm() + parts.rep_v.norm()) > 1e3;
        if parts.unavoidable.is_some() || barrier || !same_activity(&pot, p, v, h) {
            continue;
        }
        let Some(g) = numeric_gradient(|p, v| pot.value(p, v), p, v, h) else {
            continue;
        };
        let fp = parts.att_p + parts.rep_p + parts.path;
        let fv = parts.att_v + parts.rep_v;
        let scale = 1.0 + fp.norm() + fv.norm();
        let err_p = (fp + vec2(g[0], g[1])).norm() / scale;
        let err_v = (fv + vec2(g[2], g[3])).norm() / scale;
        assert!(err_p < 1e-6, "position gradient off by {err_p:e} at p={p:?} v={v:?} cfg={cfg:?}");
        assert!(err_v < 1e-6, "velocity gradient off by {err_v:e} at p={p:?} v={v:?}");
        checked += 1;
        if parts.rep_p != Vec2::zeros() {
            with_repulsion += 1;
        }
        if parts.path != Vec2::zeros() {
            with_path += 1;
        }
    }
    assert!(checked > 2000, "only {checked} states checked");
    assert!(with_repulsion > 500, "only {with_repulsion} states with repulsion");
    assert!(with_path > 200, "only {with_path} states with swept-path repulsion");
}

#[test]
fn the_repulsive_hessian_is_the_jacobian_of_the_repulsive_force() {
    let mut rng = Lcg(11);
    let mut checked = 0;
    for _ in 0..3000 {
        let scene = Scene::random(&mut rng);
        let cfg = random_config(&mut rng);
        let obs = scene.obs();
        let pot = Potential::new(&cfg, &obs, None);
        let p = rng.vec(0.2, 4.8);
        let v = rng.vec(-4.0, 4.0);
        let h = 1e-6;
        let parts = pot.forces(p, v);
        let barrier = (parts.rep_p.norm() + parts.rep_v.norm()) > 1e3;
        if parts.unavoidable.is_some() || barrier || parts.rep_p == Vec2::zeros() || !same_activity(&pot, p, v, h) {
            continue;
        }
        let hess = pot.repulsive_hessian(p, v);
        let rep = |p: Vec2, v: Vec2| {
            let f = pot.forces(p, v);
            [f.rep_p.x, f.rep_p.y, f.rep_v.x, f.rep_v.y]
        };
        let mut numeric = Matrix4::zeros();
        for j in 0..4 {
            let mut e = [0.0; 4];
            e[j] = h;
            let plus = rep(p + vec2(e[0], e[1]), v + vec2(e[2], e[3]));
            let minus = rep(p - vec2(e[0], e[1]), v - vec2(e[2], e[3]));
            for i in 0..4 {
                // H = ∂²U = −∂F/∂x.
                numeric[(i, j)] = -(plus[i] - minus[i]) / (2.0 * h);
            }
        }
        let scale = 1.0 + hess.norm();
        assert!((hess - numeric).norm() / scale < 1e-5, "Hessian off by {:e}", (hess - numeric).norm() / scale);
        assert!((hess - hess.transpose()).norm() <= 1e-9 * scale);
        checked += 1;
    }
    assert!(checked > 300, "only {checked} states checked");
}

#[test]
fn the_positive_definite_shift_leaves_exactly_the_margin() {
    let mut rng = Lcg(3);
    for _ in 0..500 {
        let a = Matrix4::from_fn(|_, _| rng.range(-5.0, 5.0));
        let h = a + a.transpose();
        let eig = apf_wilschut::positive_definite_shift(h, 0.1);
        let min = eig.eigenvalues.iter().copied().fold(f64::INFINITY, f64::min);
        let original_min = nalgebra::SymmetricEigen::new(h).eigenvalues.iter().copied().fold(f64::INFINITY, f64::min);
        if original_min <= 0.0 {
            assert!((min - 0.1).abs() < 1e-9, "smallest eigenvalue {min}");
        } else {
            assert!((min - original_min).abs() < 1e-12, "a positive definite matrix was changed");
        }
    }
    // A positive definite matrix is left alone.
    let pd = Matrix4::from_diagonal(&nalgebra::Vector4::new(1.0, 2.0, 3.0, 4.0));
    let eig = apf_wilschut::positive_definite_shift(pd, 0.1);
    assert_eq!(eig.recompose(), pd);
}

fn one_obstacle_obs<'a>(
    limits: &'a RobotParams,
    field: &'a Field,
    obstacles: &'a [ObstacleState],
    target: Vec2,
) -> Observation<'a> {
    Observation {
        step: 0,
        time: 0.0,
        dt: 1.0 / 32.0,
        robot: RobotState::default(),
        limits,
        target: TargetState { position: target, velocity: Vec2::zeros() },
        obstacles,
        field: Some(field),
        path: &[],
    }
}

#[test]
fn limits_of_the_repulsion_and_attraction() {
    let limits = RobotParams::report();
    let field = Field::REPORT;
    let obstacles = [ObstacleState { position: vec2(2.0, 2.0), velocity: Vec2::zeros(), radius: 0.5 }];
    let cfg = WilschutConfig::corrected();
    let obs = one_obstacle_obs(&limits, &field, &obstacles, vec2(4.0, 4.0));
    let pot = Potential::new(&cfg, &obs, None);

    // Approaching within range: repulsion.
    let p = vec2(1.0, 1.0);
    assert!(pot.forces(p, vec2(0.5, 0.5)).rep_p.norm() > 0.0);
    // Receding: none, whatever the distance.
    let f = pot.forces(p, vec2(-0.5, -0.5));
    assert_eq!((f.rep_p, f.rep_v), (Vec2::zeros(), Vec2::zeros()));
    // Moving tangentially (v_RO = 0): none.
    let f = pot.forces(p, vec2(0.5, -0.5));
    assert_eq!(f.rep_p, Vec2::zeros());
    // Beyond the influence range: none (D = 2.83 − 0.5 − small > 1).
    let f = pot.forces(vec2(0.0, 0.0), vec2(0.1, 0.1));
    assert_eq!(f.rep_p, Vec2::zeros());

    // With k > 1 the repulsion vanishes at the target: target next to the obstacle.
    let obs = one_obstacle_obs(&limits, &field, &obstacles, vec2(2.0, 2.9));
    let pot = Potential::new(&cfg, &obs, None);
    let toward = vec2(0.0, -0.3);
    let near = pot.forces(vec2(2.0, 2.9), toward);
    assert!(near.rep_p.norm() < 1e-12 && near.rep_v.norm() < 1e-12);
    let rep_at = |gap: f64| pot.forces(vec2(2.0, 2.9 + gap), toward).rep_p.norm();
    let (a, b, c) = (rep_at(0.001), rep_at(0.01), rep_at(0.1));
    assert!(a > 0.0 && a < b && b < c, "{a} {b} {c}");
    // F_c ∝ ρ_t^(k−1) dominates near the target: ten times closer, about ten times weaker.
    assert!((b / a - 10.0).abs() < 1.0, "{}", b / a);

    // α_v = 0, m = 2: the plain quadratic attraction 2 α_p (p_T − p), Mouton's target gradient.
    let mut plain = WilschutConfig::corrected();
    plain.alpha_v = 0.0;
    plain.m = 2.0;
    let obs = one_obstacle_obs(&limits, &field, &[], vec2(4.0, 4.0));
    let pot = Potential::new(&plain, &obs, None);
    let p = vec2(0.3, 1.7);
    let f = pot.forces(p, vec2(1.0, -2.0));
    assert!((f.att_p - 2.0 * plain.alpha_p * (vec2(4.0, 4.0) - p)).norm() < 1e-12);
    assert_eq!(f.att_v, Vec2::zeros());
    // At the target both attractive parts are zero, not NaN.
    let f = pot.forces(vec2(4.0, 4.0), Vec2::zeros());
    assert_eq!((f.att_p, f.att_v), (Vec2::zeros(), Vec2::zeros()));
}

#[test]
fn inside_the_braking_distance_the_collision_is_flagged_unavoidable() {
    let limits = RobotParams::report();
    let field = Field::REPORT;
    let obstacles = [ObstacleState { position: vec2(2.0, 2.0), velocity: Vec2::zeros(), radius: 0.5 }];
    let cfg = WilschutConfig::corrected();
    let obs = one_obstacle_obs(&limits, &field, &obstacles, vec2(4.0, 4.0));
    let pot = Potential::new(&cfg, &obs, None);
    // 1 m from the centre, 0.5 m from the surface, closing at 4 m/s: ρ_m = 1.6 m > 0.5 m.
    let f = pot.forces(vec2(1.0, 2.0), vec2(4.0, 0.0));
    let u = f.unavoidable.expect("flagged");
    assert_eq!(u.obstacle, Some(0));
    assert!((u.clearance_after_braking - (0.5 - 1.6)).abs() < 1e-12);
    assert!(pot.value(vec2(1.0, 2.0), vec2(4.0, 0.0)).is_none());
}

#[test]
fn rotating_the_scene_rotates_every_force() {
    let mut rng = Lcg(5);
    for _ in 0..200 {
        let scene = Scene::random(&mut rng);
        let cfg = random_config(&mut rng);
        let angle = rng.range(-3.0, 3.0);
        let rot = nalgebra::Rotation2::new(angle);
        let centre = vec2(2.5, 2.5);
        let r = |x: Vec2| centre + rot * (x - centre);
        let rotated = Scene {
            limits: scene.limits.clone(),
            field: Field { left: -100.0, bottom: -100.0, right: 100.0, top: 100.0 },
            obstacles: scene
                .obstacles
                .iter()
                .map(|o| ObstacleState { position: r(o.position), velocity: rot * o.velocity, radius: o.radius })
                .collect(),
            target: TargetState { position: r(scene.target.position), velocity: rot * scene.target.velocity },
        };
        let p = rng.vec(0.2, 4.8);
        let v = rng.vec(-4.0, 4.0);
        let (o1, o2) = (scene.obs(), rotated.obs());
        let a = Potential::new(&cfg, &o1, None).forces(p, v);
        let b = Potential::new(&cfg, &o2, None).forces(r(p), rot * v);
        assert_eq!(a.unavoidable.is_some(), b.unavoidable.is_some());
        for (x, y) in [(a.att_p, b.att_p), (a.att_v, b.att_v), (a.rep_p, b.rep_p), (a.rep_v, b.rep_v)] {
            assert!((rot * x - y).norm() <= 1e-9 * (1.0 + x.norm()), "{x:?} rotated is not {y:?}");
        }
    }
}

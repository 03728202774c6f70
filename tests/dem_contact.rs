//! The native engine's contact laws against analytic truths: restitution of normal impacts,
//! a sphere sliding or rolling down an incline, and energy conservation without dissipation.

mod dem_support;

use dem_support::one_wall;
use std::f64::consts::PI;
use wetdem::dem::contact::{contact_time, RollingModel};
use wetdem::dem::engine::{Engine, EngineSettings, Particles};
use wetdem::dem::material::{ContactSettings, ContactTable, Interaction, ParticleType};
use wetdem::dem::mesh::Mesh;
use wetdem::dem::wall::{Shape, Walls};
use wetdem::dem::Vec3;

const KN: f64 = 1e5;
const R: f64 = 0.0025;
const MASS: f64 = 9.35e-5;

fn pom() -> Vec<ParticleType> {
    vec![ParticleType {
        name: "small".into(),
        material: 0,
        radius: R,
        mass: MASS,
    }]
}

fn table(it: Interaction, rolling: RollingModel, tangential_damping: bool) -> ContactTable {
    let settings = ContactSettings {
        kn: KN,
        kt: KN * 2.0 / 7.0,
        tangential_damping,
        rolling,
    };
    ContactTable::build(&pom(), 2, &[1], &settings, |_, _| it)
}

fn settings(dt: f64, gravity: Vec3) -> EngineSettings {
    EngineSettings {
        dt,
        gravity,
        skin: 5e-4,
        reach: 0.0,
        collect_below: None,
        threads: 1,
    }
}

fn run_until(engine: &mut Engine, t_end: f64) {
    while engine.time < t_end {
        engine.advance().unwrap();
    }
}

/// Time step of 1/100 of the contact with effective mass `meff`.
fn fine_dt(e: f64, meff: f64) -> f64 {
    let g = wetdem::dem::contact::damping_for_restitution(e, KN, meff);
    contact_time(KN, g, meff) / 100.0
}

/// The discrete contact ends within one step of the continuous one; during that step the
/// damping force gamma v acts on the rebound velocity: a relative error up to gamma dt / meff.
/// (LIGGGHTS integrates the same way and shares this error; it vanishes linearly with dt.)
fn exit_step_bound(e: f64, meff: f64, dt: f64) -> f64 {
    wetdem::dem::contact::damping_for_restitution(e, KN, meff) * dt / meff
}

#[test]
fn particle_pair_rebounds_with_the_set_restitution() {
    for e in [0.8038, 0.4351, 0.95] {
        let it = Interaction {
            friction: 0.3725,
            rolling_arm: 4.63e-5,
            restitution: e,
        };
        let mut p = Particles::default();
        let v0 = 0.5;
        p.push(
            1,
            0,
            R,
            MASS,
            Vec3::new(-R - 1e-4, 0.0, 0.0),
            Vec3::new(v0, 0.0, 0.0),
        );
        p.push(
            2,
            0,
            R,
            MASS,
            Vec3::new(R + 1e-4, 0.0, 0.0),
            Vec3::new(-v0, 0.0, 0.0),
        );
        let dt = fine_dt(e, 0.5 * MASS);
        let mut engine = Engine::new(
            p,
            pom(),
            table(it, RollingModel::Cdt, true),
            Walls::default(),
            settings(dt, Vec3::zeros()),
            None,
        )
        .unwrap();
        run_until(&mut engine, 1e-3);
        let v = &engine.particles.v;
        let measured = (v[1].x - v[0].x) / (2.0 * v0);
        assert!(
            (measured - e).abs() / e < exit_step_bound(e, 0.5 * MASS, dt),
            "e = {e}: measured {measured}"
        );
        // Newton's third law holds to the bit: momentum stays zero.
        assert_eq!(v[0].x + v[1].x, 0.0);
    }
}

#[test]
fn particle_wall_rebound_has_the_set_restitution_on_discs_and_triangles() {
    let e = 0.8473;
    let it = Interaction {
        friction: 0.3484,
        rolling_arm: 5.97e-5,
        restitution: e,
    };
    let square = Mesh::new(
        vec![
            Vec3::new(-0.1, -0.1, 0.0),
            Vec3::new(0.1, -0.1, 0.0),
            Vec3::new(0.1, 0.1, 0.0),
            Vec3::new(-0.1, 0.1, 0.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    );
    let disc = vec![Shape::Disc {
        centre: Vec3::zeros(),
        radius: 0.1,
    }];
    // Above a face, and exactly above the shared diagonal (one contact, not two).
    for (walls, x) in [
        (one_wall(disc, None), 0.01),
        (one_wall(Vec::new(), Some(square.clone())), 0.03),
        (one_wall(Vec::new(), Some(square)), 0.0),
    ] {
        let mut p = Particles::default();
        p.push(
            1,
            0,
            R,
            MASS,
            Vec3::new(x, x, R + 1e-4),
            Vec3::new(0.0, 0.0, -0.5),
        );
        let dt = fine_dt(e, MASS);
        let mut engine = Engine::new(
            p,
            pom(),
            table(it, RollingModel::Cdt, true),
            walls,
            settings(dt, Vec3::zeros()),
            None,
        )
        .unwrap();
        run_until(&mut engine, 1e-3);
        let measured = engine.particles.v[0].z / 0.5;
        assert!(
            (measured - e).abs() / e < exit_step_bound(e, MASS, dt),
            "measured {measured} at x = {x}"
        );
    }
}

/// A sphere released on a plane with gravity tilted by `alpha` returns its velocity along the
/// slope after `t`.
fn down_the_slope(
    friction: f64,
    rolling: RollingModel,
    arm: f64,
    walls: Walls,
    alpha: f64,
    t: f64,
) -> (f64, f64) {
    let it = Interaction {
        friction,
        rolling_arm: arm,
        restitution: 0.5,
    };
    let g = 9.81;
    let gravity = Vec3::new(g * alpha.sin(), 0.0, -g * alpha.cos());
    let mut p = Particles::default();
    let rest = R - MASS * g * alpha.cos() / KN;
    p.push(1, 0, R, MASS, Vec3::new(-0.05, 0.0, rest), Vec3::zeros());
    let dt = fine_dt(0.5, MASS) * 5.0;
    let mut engine = Engine::new(
        p,
        pom(),
        table(it, rolling, true),
        walls,
        settings(dt, gravity),
        None,
    )
    .unwrap();
    run_until(&mut engine, t);
    (engine.particles.v[0].x, engine.particles.omega[0].y * R)
}

fn big_triangle() -> Walls {
    let mesh = Mesh::new(
        vec![
            Vec3::new(-0.2, -0.2, 0.0),
            Vec3::new(0.3, -0.2, 0.0),
            Vec3::new(-0.2, 0.3, 0.0),
        ],
        vec![[0, 1, 2]],
    );
    one_wall(Vec::new(), Some(mesh))
}

#[test]
fn sphere_slides_below_the_rolling_threshold() {
    let alpha = 30f64.to_radians();
    let mu = 0.05; // below 2/7 tan(alpha) = 0.165: sliding
    let t = 0.1;
    let (v, spin) = down_the_slope(mu, RollingModel::Off, 0.0, big_triangle(), alpha, t);
    let analytic = 9.81 * (alpha.sin() - mu * alpha.cos()) * t;
    assert!(
        (v - analytic).abs() / analytic < 2e-3,
        "v = {v}, analytic {analytic}"
    );
    // Friction spins it up at 5/2 mu g cos(alpha) / r: slower than it slides.
    let spin_analytic = 2.5 * mu * 9.81 * alpha.cos() * t;
    assert!(
        (spin - spin_analytic).abs() / spin_analytic < 1e-2,
        "spin {spin}, analytic {spin_analytic}"
    );
}

#[test]
fn sphere_rolls_above_the_threshold_with_rolling_resistance() {
    let alpha = 30f64.to_radians();
    let t = 0.1;
    let arm = 5.97e-5;
    for (rolling, arm) in [
        (RollingModel::Off, 0.0),
        (RollingModel::Cdt, arm),
        (RollingModel::Epsd2, arm),
    ] {
        let disc = one_wall(
            vec![Shape::Disc {
                centre: Vec3::zeros(),
                radius: 0.3,
            }],
            None,
        );
        for walls in [big_triangle(), disc] {
            let (v, spin) = down_the_slope(0.5, rolling, arm, walls, alpha, t);
            // Rolling without slipping, resisted by a torque arm * N: a = 5/7 g (sin - arm/r cos).
            let analytic = 5.0 / 7.0 * 9.81 * (alpha.sin() - arm / R * alpha.cos()) * t;
            assert!(
                (v - analytic).abs() / analytic < 3e-3,
                "{rolling:?}: v = {v}, analytic {analytic}"
            );
            assert!(
                (spin - v).abs() / v < 1e-2,
                "{rolling:?}: rolls without slipping: {spin} vs {v}"
            );
        }
    }
}

#[test]
fn energy_is_conserved_without_damping_and_friction() {
    let it = Interaction {
        friction: 0.0,
        rolling_arm: 0.0,
        restitution: 1.0,
    };
    let walls = one_wall(
        vec![
            Shape::Tube {
                axis: Vec3::zeros(),
                radius: 0.03,
                z0: 0.0,
                z1: 0.06,
            },
            Shape::Disc {
                centre: Vec3::zeros(),
                radius: 0.03,
            },
            Shape::Disc {
                centre: Vec3::new(0.0, 0.0, 0.06),
                radius: 0.03,
            },
        ],
        None,
    );
    let mut p = Particles::default();
    let mut id = 0;
    for i in -2..=2 {
        for j in -2..=2 {
            for k in 0..4 {
                let x = Vec3::new(
                    i as f64 * 0.0075,
                    j as f64 * 0.0075,
                    0.005 + k as f64 * 0.012,
                );
                if x.xy().norm() < 0.025 {
                    id += 1;
                    let v = Vec3::new(
                        (id as f64 * 1.7).sin(),
                        (id as f64 * 2.3).cos(),
                        (id as f64 * 0.7).sin(),
                    ) * 0.4;
                    p.push(id, 0, R, MASS, x, v);
                }
            }
        }
    }
    let g = Vec3::new(0.0, 0.0, -9.81);
    let dt = contact_time(KN, 0.0, 0.5 * MASS) / 50.0;
    let mut engine = Engine::new(
        p,
        pom(),
        table(it, RollingModel::Off, false),
        walls,
        settings(dt, g),
        None,
    )
    .unwrap();
    let energy = |e: &Engine| {
        let p = &e.particles;
        let mut sum = 0.0;
        for i in 0..p.len() {
            sum += 0.5 * p.mass[i] * p.v[i].norm_squared() - p.mass[i] * g.dot(&p.x[i]);
            sum += 0.5 * 0.4 * p.mass[i] * R * R * p.omega[i].norm_squared();
            for j in i + 1..p.len() {
                let overlap = 2.0 * R - (p.x[i] - p.x[j]).norm();
                sum += if overlap > 0.0 {
                    0.5 * KN * overlap * overlap
                } else {
                    0.0
                };
            }
            for el in 0..e.walls.elements.len() {
                if let Some(c) = e.walls.contact_point(el, &p.x[i]) {
                    let overlap = R - (p.x[i] - c).norm();
                    sum += if overlap > 0.0 {
                        0.5 * KN * overlap * overlap
                    } else {
                        0.0
                    };
                }
            }
        }
        sum
    };
    let e0 = energy(&engine);
    let mut worst: f64 = 0.0;
    while engine.time < 0.3 {
        engine.advance().unwrap();
        // Energy is defined at whole steps (velocities after the second half kick).
        worst = worst.max((energy(&engine) - e0).abs() / e0);
    }
    assert!(worst < 2e-4, "relative energy error {worst}");
}

#[test]
fn contact_time_matches_the_analytic_half_period() {
    let meff = 0.5 * MASS;
    assert!((contact_time(KN, 0.0, meff) - PI * (meff / KN).sqrt()).abs() < 1e-18);
}

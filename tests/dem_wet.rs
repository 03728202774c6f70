//! The native engine with liquid: a pull test against the bridge core's own force curve, and
//! liquid conservation over a moist screening run.

mod dem_support;

use dem_support::one_wall;
use wetdem::bridge::tables::{families, YoungLaplace};
use wetdem::bridge::transfer::{
    exact_split, transfer_ratio, TransferLaw, TransferShape, TransferTables,
};
use wetdem::bridge::young_laplace::Branch;
use wetdem::bridge::{CapillaryModel, NormalViscous, Pair, Rupture, TangentialViscous, Viscous};
use wetdem::dem::contact::RollingModel;
use wetdem::dem::engine::{Engine, EngineSettings, Particles};
use wetdem::dem::material::{ContactSettings, ContactTable, Interaction, ParticleType};
use wetdem::dem::scene::{Scene, BUILTIN};
use wetdem::dem::wall::{Shape, Walls};
use wetdem::dem::wet::Wet;
use wetdem::dem::Vec3;
use wetdem::liquid::Laws;
use wetdem::screening::{run, Options};

const R: f64 = 0.0025;
/// Heavy, so that the bridge barely changes the pulling speed.
const MASS: f64 = 10.0;
const SIGMA: f64 = 0.07275;

fn engine_with(particles: Particles, walls: Walls, capillary: &str, liquid: Vec<f64>) -> Engine {
    engine_of_types(&[R], particles, walls, (capillary, "auto"), liquid)
}

/// Particle types of these radii (POM, 40 deg), on steel walls (45 deg), with these capillary
/// law and rupture criterion.
fn engine_of_types(
    radii: &[f64],
    particles: Particles,
    walls: Walls,
    (capillary, rupture): (&str, &str),
    liquid: Vec<f64>,
) -> Engine {
    let theta = 40f64.to_radians();
    let types: Vec<ParticleType> = radii
        .iter()
        .map(|&radius| ParticleType {
            name: "p".into(),
            material: 0,
            radius,
            mass: MASS,
        })
        .collect();
    let settings = ContactSettings {
        kn: 1e5,
        kt: 1e5 * 2.0 / 7.0,
        tangential_damping: true,
        rolling: RollingModel::Cdt,
    };
    let it = Interaction {
        friction: 0.37,
        rolling_arm: 4.6e-5,
        restitution: 0.8,
    };
    let table = ContactTable::build(&types, 2, &[1], &settings, |_, _| it);
    let mut laws = Laws {
        capillary: capillary.parse().unwrap(),
        viscous: Viscous {
            normal: NormalViscous::Off,
            tangential: TangentialViscous::Off,
            ..Viscous::default()
        },
        rupture: Rupture {
            criterion: rupture.parse().unwrap(),
            dynamic: false,
        },
        sigma: SIGMA,
        ..Laws::default()
    };
    let wall_sites: Vec<_> = walls
        .walls
        .iter()
        .map(|w| (45f64.to_radians(), w.size))
        .collect();
    if laws.needs_tables() {
        let kinds: Vec<(f64, f64)> = radii.iter().map(|&r| (r, theta)).collect();
        laws.tables = YoungLaplace::build_in(&families(&kinds, &[45f64.to_radians()]), None);
    }
    let transfer = TransferTables::new(51).unwrap();
    let wet = Wet::new(
        laws,
        &walls,
        liquid,
        vec![theta; radii.len()],
        wall_sites,
        transfer,
        998.2,
    );
    let s = EngineSettings {
        dt: 1e-5,
        gravity: Vec3::zeros(),
        skin: 2e-4,
        reach: 0.0,
        collect_below: None,
        threads: 2,
    };
    Engine::new(particles, types, table, walls, s, Some(wet)).unwrap()
}

/// Pulls two wetted spheres apart at constant speed and checks every step's force against the
/// capillary law evaluated on its own, until the bridge ruptures at the law's rupture gap.
#[test]
fn pull_test_reproduces_the_bridge_force_curve() {
    for capillary in ["rabinovich", "willett", "willett-simple", "weigert"] {
        let l = wetdem::bridge::film::liquid_for_thickness(R, 2e-5);
        let mut p = Particles::default();
        p.push(
            1,
            0,
            R,
            MASS,
            Vec3::new(-R - 5e-6, 0.0, 0.0),
            Vec3::new(-0.01, 0.0, 0.0),
        );
        p.push(
            2,
            0,
            R,
            MASS,
            Vec3::new(R + 5e-6, 0.0, 0.0),
            Vec3::new(0.01, 0.0, 0.0),
        );
        let mut engine = engine_with(p, Walls::default(), capillary, vec![l, l]);
        let model: CapillaryModel = capillary.parse().unwrap();
        let theta = 40f64.to_radians();
        let pair = Pair::spheres(R, R, theta, theta);
        let (mut checked, mut last_gap, mut volume) = (0, 0.0, 0.0);
        for _ in 0..20000 {
            engine.advance().unwrap();
            let wet = engine.wet.as_ref().unwrap();
            let x = &engine.particles.x;
            let delta = x[0] - x[1];
            let r = delta.norm();
            let gap = r - 2.0 * R;
            let f = engine.particles.force[0];
            match wet.liquid.bridges.sorted().first() {
                Some((_, bridge)) if f != Vec3::zeros() => {
                    volume = bridge.volume;
                    let expected = model.force(&pair, bridge.volume, gap, SIGMA) * (-delta / r);
                    assert_eq!(f, expected, "{capillary} at gap {gap}");
                    assert_eq!(engine.particles.force[1], -f);
                    checked += 1;
                    last_gap = gap;
                }
                Some(_) => {}
                None if checked > 0 => {
                    let s_rup = wet.laws.rupture.gap(&pair, volume, 0.0);
                    assert!(
                        last_gap <= s_rup && gap > s_rup,
                        "{capillary}: ruptured at {gap}, S_rup = {s_rup}"
                    );
                    // Equal spheres and angles split the bridge equally.
                    let l = &wet.particle_liquid;
                    assert!((l[0] - l[1]).abs() <= 1e-15 * l[0], "{l:?}");
                    break;
                }
                None => {}
            }
        }
        assert!(checked > 100, "{capillary}: {checked} steps on the curve");
    }
}

/// Steps a pull until its one bridge has ended, calling `each` with the engine and the bridge's
/// volume at every step where the bridge holds and pulls on particle 0; returns the calls.
fn while_bridged(engine: &mut Engine, mut each: impl FnMut(&Engine, f64)) -> usize {
    let mut calls = 0;
    for _ in 0..20000 {
        engine.advance().unwrap();
        let wet = engine.wet.as_ref().unwrap();
        let Some((_, bridge)) = wet.liquid.bridges.sorted().first().copied() else {
            if calls > 0 {
                break;
            }
            continue;
        };
        if engine.particles.force[0] != Vec3::zeros() {
            each(engine, bridge.volume);
            calls += 1;
        }
    }
    calls
}

/// A wetted sphere just above a plate, leaving it at 10 mm/s; with its liquid.
fn leaving_a_plate(capillary: &str) -> (Engine, f64) {
    let walls = one_wall(
        vec![Shape::Disc {
            centre: Vec3::zeros(),
            radius: 0.05,
        }],
        None,
    );
    let l = wetdem::bridge::film::liquid_for_thickness(R, 2e-5);
    let mut p = Particles::default();
    p.push(
        1,
        0,
        R,
        MASS,
        Vec3::new(0.0, 0.0, R + 5e-6),
        Vec3::new(0.0, 0.0, 0.01),
    );
    (engine_with(p, walls, capillary, vec![l]), l)
}

#[test]
fn pull_from_a_wall_follows_the_sphere_wall_law() {
    let (mut engine, l) = leaving_a_plate("rabinovich");
    let pair = Pair::wall(R, 40f64.to_radians(), 45f64.to_radians());
    let checked = while_bridged(&mut engine, |engine, volume| {
        let gap = engine.particles.x[0].z - R;
        let expected = CapillaryModel::Rabinovich.force(&pair, volume, gap, SIGMA);
        assert_eq!(engine.particles.force[0], Vec3::new(0.0, 0.0, -expected));
    });
    assert!(checked > 100, "{checked} steps on the curve");
    // The wall kept its share after the rupture and the books balance.
    let wet = engine.wet.as_ref().unwrap();
    let total = wet.liquid.ledger(wet.particle_liquid.iter().sum()).total();
    assert!((total - l).abs() <= 1e-15 * l);
    assert!(wet.liquid.wall_liquid(0) > 0.0);
}

/// With `transfer = "young-laplace"`, a sphere leaving a wall leaves on it the share of the
/// exact bridge beyond its neck at rupture, not the parabola's (which for POM on steel gives
/// the sphere more than twice as much).
#[test]
fn a_ruptured_wall_bridge_splits_as_the_exact_meniscus_at_its_neck() {
    let (mut engine, l) = leaving_a_plate("rabinovich");
    engine.wet.as_mut().unwrap().transfer = TransferTables::new(51)
        .unwrap()
        .with_law(TransferLaw::YoungLaplace);
    let mut last_volume = 0.0;
    let checked = while_bridged(&mut engine, |_, volume| last_volume = volume);
    assert!(checked > 100);
    let shape = TransferShape::large_wall(40f64.to_radians(), 45f64.to_radians());
    let v_star = last_volume / R.powi(3);
    let exact = exact_split(&shape, v_star).unwrap();
    let parabola = transfer_ratio(&shape, v_star).unwrap();
    assert!(parabola - exact > 0.1, "{parabola} against {exact}");
    let wet = engine.wet.as_ref().unwrap();
    let on_wall = wet.liquid.wall_liquid(0) / last_volume;
    assert!(
        (on_wall - (1.0 - exact)).abs() < 5e-3,
        "wall share {on_wall} against the exact {}",
        1.0 - exact
    );
    let total = wet.liquid.ledger(wet.particle_liquid.iter().sum()).total();
    assert!((total - l).abs() <= 1e-15 * l);
}

/// The two pulls of the exact law's tests: unequal spheres (r and 1.4 r, 40 deg) pulled apart,
/// and a sphere (40 deg) leaving a plane (45 deg), each at 10 mm/s per moving body, with
/// films of 20 um; with the bridge's pair. Particle types of radii [r, 1.4 r].
struct ExactPull {
    walls: Walls,
    pair: Pair,
    /// (type, position, velocity) of each sphere.
    bodies: Vec<(u16, Vec3, Vec3)>,
}

const R_2: f64 = 1.4 * R;

fn exact_pulls() -> [ExactPull; 2] {
    let theta = 40f64.to_radians();
    [
        ExactPull {
            walls: Walls::default(),
            pair: Pair::spheres(R, R_2, theta, theta),
            bodies: vec![
                (
                    0,
                    Vec3::new(-R - 5e-6, 0.0, 0.0),
                    Vec3::new(-0.01, 0.0, 0.0),
                ),
                (
                    1,
                    Vec3::new(R_2 + 5e-6, 0.0, 0.0),
                    Vec3::new(0.01, 0.0, 0.0),
                ),
            ],
        },
        ExactPull {
            walls: one_wall(
                vec![Shape::Disc {
                    centre: Vec3::zeros(),
                    radius: 0.05,
                }],
                None,
            ),
            pair: Pair::wall(R, theta, 45f64.to_radians()),
            bodies: vec![(0, Vec3::new(0.0, 0.0, R + 5e-6), Vec3::new(0.0, 0.0, 0.01))],
        },
    ]
}

impl ExactPull {
    /// The pull's engine with the `young-laplace` force and this rupture criterion.
    fn engine(&self, rupture: &str) -> Engine {
        let mut p = Particles::default();
        let mut liquid = Vec::new();
        for (n, &(kind, x, v)) in self.bodies.iter().enumerate() {
            let radius = [R, R_2][kind as usize];
            p.push(n as u32 + 1, kind, radius, MASS, x, v);
            liquid.push(wetdem::bridge::film::liquid_for_thickness(radius, 2e-5));
        }
        let walls = self.walls.clone();
        engine_of_types(&[R, R_2], p, walls, ("young-laplace", rupture), liquid)
    }

    /// The bridge's gap in `engine`.
    fn gap(&self, engine: &Engine) -> f64 {
        let x = &engine.particles.x;
        match self.bodies.len() {
            1 => x[0].z - R,
            _ => (x[1] - x[0]).norm() - R - R_2,
        }
    }
}

/// The `young-laplace` law in the engine against the solver itself, on both [`exact_pulls`]:
/// every step's force within 0.5 % of the exact bridge up to 0.8 of its rupture gap.
#[test]
fn pulled_bridges_follow_the_exact_young_laplace_force() {
    for pull in exact_pulls() {
        let mut engine = pull.engine("auto");
        let (mut checked, mut branch) = (0, None);
        while_bridged(&mut engine, |engine, volume| {
            let branch: &Branch =
                branch.get_or_insert_with(|| Branch::solve(&pull.pair, volume).unwrap());
            let gap = pull.gap(engine);
            if gap > 0.8 * branch.rupture_gap() {
                return;
            }
            let (f, exact) = (
                engine.particles.force[0].norm(),
                branch.force(gap, SIGMA).unwrap(),
            );
            assert!(
                ((f - exact) / exact).abs() < 5e-3,
                "{:?} at gap {gap:e}: {f} against {exact}",
                pull.pair
            );
            checked += 1;
        });
        assert!(
            checked > 100,
            "{:?}: {checked} steps on the curve",
            pull.pair
        );
    }
}

/// With `rupture = "young-laplace"` the bridges of [`exact_pulls`] hold to the exact bridge's
/// fold and rupture there, within 0.5 % (the default criterion is off by more than that on
/// both, so the test tells them apart).
#[test]
fn a_bridge_ruptures_at_the_fold_of_the_exact_bridge() {
    for pull in exact_pulls() {
        let mut engine = pull.engine("young-laplace");
        let (mut last_gap, mut volume) = (0.0, 0.0);
        let held = while_bridged(&mut engine, |engine, v| {
            last_gap = pull.gap(engine);
            volume = v;
        });
        assert!(held > 100, "{:?}: held {held} steps", pull.pair);
        let exact = Branch::solve(&pull.pair, volume).unwrap().rupture_gap();
        let closed_form = Rupture::default().gap(&pull.pair, volume, 0.0);
        assert!(
            (closed_form / exact - 1.0).abs() > 1e-2,
            "{:?}: auto {closed_form:e} against the exact {exact:e}",
            pull.pair
        );
        // The last gap held is within a step (2e-7 m at most) below the table's gap.
        assert!(
            (last_gap / exact - 1.0).abs() < 5e-3,
            "{:?}: held to {last_gap:e}, the exact fold {exact:e}",
            pull.pair
        );
        let wet = engine.wet.as_ref().unwrap();
        assert!(wet.liquid.bridges.is_empty() && !wet.out_of_fit_range);
    }
}

#[test]
fn liquid_is_conserved_over_a_moist_screening_run() {
    // A short apparatus so that particles reach the collecting bin within the run.
    let text = BUILTIN
        .replace("scale = 0.1", "scale = 0.03")
        .replace("duration = 1.2", "duration = 0.3")
        .replace("release = 0.08", "release = 0.0")
        .replace("dump_interval = 0.05", "dump_interval = 0.0")
        .replace("vtk = true", "vtk = false")
        .replace(
            "wire_diameter = 0.002",
            "wire_diameter = 0.002\nfunnel_depth = 0.02\nimpact_plate_drop = 0.01",
        );
    let scene = Scene::parse(&text, "short").unwrap();
    let outcome = run(
        &scene,
        &Options {
            out: None,
            threads: 2,
            ..Options::default()
        },
    )
    .unwrap();
    let first = outcome.liquid.first().unwrap();
    let last = outcome.liquid.last().unwrap();
    assert!(
        last.removed > 0.0,
        "some liquid left with collected particles"
    );
    assert!(last.walls.iter().sum::<f64>() > 0.0, "walls got wet");
    assert!(
        outcome.liquid.iter().any(|l| l.bridges > 0.0),
        "bridges formed"
    );
    assert!(
        outcome.ledger_drift < 1e-12,
        "ledger drift {}",
        outcome.ledger_drift
    );
    assert!((last.total() - first.total()).abs() / first.total() < 1e-12);
    // Moisture is M percent of the particles' mass.
    let mass: f64 = scene.insert_particles().mass.iter().sum();
    assert!((first.total() * 998.2 / mass - 0.05).abs() < 1e-12);
}

/// A POM sphere (5 mm) approaching a plate through its bridge at a tenth of S_min, where the
/// lubrication coefficient is `c = 6 pi eta R^2 / S`: the velocity Verlet step multiplies the
/// change of its speed from one step to the next by `1 - c dt / m`, the analytic amplification
/// of an explicit damper, so the motion decays monotonically below `q = 1`, flips sign and
/// decays up to 2, and grows past it: what `Viscous::damping_per_step` bounds and the scene
/// check refuses.
#[test]
fn lubrication_damps_by_one_minus_q_per_step_and_grows_past_two() {
    let mass = 1410.0 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    let dt = 1e-5;
    for q in [0.5, 1.5, 2.5] {
        let walls = one_wall(
            vec![Shape::Disc {
                centre: Vec3::zeros(),
                radius: 0.05,
            }],
            None,
        );
        let s_min = 0.001 * R;
        let gap = 0.1 * s_min;
        let mut p = Particles::default();
        p.push(
            1,
            0,
            R,
            mass,
            Vec3::new(0.0, 0.0, R + gap),
            Vec3::new(0.0, 0.0, -1e-5),
        );
        let l = wetdem::bridge::film::liquid_for_thickness(R, 2e-5);
        let mut engine = engine_with(p, walls, "rabinovich", vec![l]);
        let s = gap + s_min;
        // The viscosity that makes `c dt / m = q` at this gap.
        let eta = q * mass * s / (6.0 * std::f64::consts::PI * R * R * dt);
        let viscous = Viscous {
            eta,
            normal: NormalViscous::AdamsPerchard,
            tangential: TangentialViscous::Off,
            s_min_factor: 0.001,
        };
        let laws = &mut engine.wet.as_mut().unwrap().laws;
        laws.viscous = viscous;
        // A capillary pull this weak moves the sphere too little to change the gap, so c stays
        // the same over the steps measured.
        laws.sigma = 1e-6 * SIGMA;
        // The bound the scene check applies is the coefficient at the closest gap, S_min.
        let bound = viscous.damping_per_step(R, mass, dt);
        assert!((bound - q * s / s_min).abs() <= 1e-12 * bound, "{bound}");
        let mut speeds = Vec::new();
        for _ in 0..8 {
            engine.advance().unwrap();
            speeds.push(engine.particles.v[0].z);
        }
        assert!(!engine.wet.as_ref().unwrap().liquid.bridges.is_empty());
        let changes: Vec<f64> = speeds.windows(2).map(|w| w[1] - w[0]).collect();
        for w in changes[1..].windows(2) {
            let factor = w[1] / w[0];
            assert!(
                (factor - (1.0 - q)).abs() < 2e-3,
                "q = {q}: the change of speed grew by {factor} in a step, not 1 - q = {}; speeds {speeds:?}",
                1.0 - q
            );
        }
    }
}

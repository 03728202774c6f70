//! The native engine against LIGGGHTS with the liquidbridge fix on the same tiny scenes: the
//! same particles, the same STL plate, the same contact coefficients (the native engine's
//! translation of restitution, friction and rolling arm, handed to LIGGGHTS verbatim) and the
//! same time step. Both integrate velocity Verlet with forces from the same formulas, so their
//! histories must agree to rounding.

#[cfg(not(wetdem_liggghts))]
#[test]
fn cross_engine_tests_need_the_liggghts_headers() {
    eprintln!(
        "skipped: wetdem was built without LIGGGHTS (no /usr/include/liggghts); {}",
        wetdem::liggghts::INSTALL_HINT
    );
}

#[cfg(wetdem_liggghts)]
mod dem_support;
#[cfg(wetdem_liggghts)]
mod liggghts_support;

#[cfg(wetdem_liggghts)]
mod cross {
    use super::dem_support::one_wall;
    use super::liggghts_support::{run_ok, thermo};
    use std::path::Path;
    use wetdem::dem::contact::{contact_time, RollingModel};
    use wetdem::dem::engine::{Engine, EngineSettings, Particles};
    use wetdem::dem::material::{ContactSettings, ContactTable, Interaction, ParticleType};
    use wetdem::dem::mesh::Mesh;
    use wetdem::dem::stl;
    use wetdem::dem::wall::Walls;
    use wetdem::dem::wet::Wet;
    use wetdem::dem::Vec3;
    use wetdem::liquid::LiquidSettings;
    use wetdem::post::Snapshot;

    const KN: f64 = 1.0e5;
    /// The scene's default kt / kn (the paper gives no kt).
    const KT_OVER_KN: f64 = 2.0 / 7.0;
    /// POM of 5 and 7 mm, masses of the paper's Table 1.
    const POM5: (f64, f64) = (0.0025, 9.35e-5);
    const POM7: (f64, f64) = (0.0035, 2.459e-4);
    /// Table 3: POM against POM and against steel.
    const POM_POM: Interaction = Interaction {
        friction: 0.3725,
        rolling_arm: 4.63e-5,
        restitution: 0.8038,
    };
    const POM_STEEL: Interaction = Interaction {
        friction: 0.3484,
        rolling_arm: 5.97e-5,
        restitution: 0.8473,
    };

    /// Material 0 is POM, material 1 the steel plate.
    fn table(types: &[ParticleType]) -> ContactTable {
        let settings = ContactSettings {
            kn: KN,
            kt: KN * KT_OVER_KN,
            tangential_damping: true,
            rolling: RollingModel::Cdt,
        };
        ContactTable::build(types, 2, &[1], &settings, |a, b| {
            if a == b {
                POM_POM
            } else {
                POM_STEEL
            }
        })
    }

    /// A 60 mm square plate at z = 0, two triangles (diagonal along x = y), written as ASCII STL
    /// and read back: both engines get the mesh from this file.
    /// One type, the 7 mm POM sphere, on the plate: the types, their contact table, and the time
    /// step of 50 steps per sphere-plate contact time.
    fn pom7_on_plate() -> (Vec<ParticleType>, ContactTable, f64) {
        let (r, m) = POM7;
        let types = vec![ParticleType {
            name: "pom7".into(),
            material: 0,
            radius: r,
            mass: m,
        }];
        let table = table(&types);
        let dt = contact_time(KN, table.wall(0, 1).gamma_n, m) / 50.0;
        (types, table, dt)
    }

    fn plate(dir: &Path) -> (std::path::PathBuf, Walls) {
        let c = [
            Vec3::new(-0.03, -0.03, 0.0),
            Vec3::new(0.03, -0.03, 0.0),
            Vec3::new(0.03, 0.03, 0.0),
            Vec3::new(-0.03, 0.03, 0.0),
        ];
        let path = dir.join("plate.stl");
        stl::write_ascii(&path, "plate", &[[c[0], c[1], c[2]], [c[0], c[2], c[3]]]).unwrap();
        let mesh = Mesh::from_soup(&stl::read(&path).unwrap());
        (path, one_wall(Vec::new(), Some(mesh)))
    }

    /// Shortest text that parses back to the same double (LIGGGHTS reads -var values with atof).
    fn num(x: f64) -> String {
        format!("{x:e}")
    }

    /// The -var values of a one-sphere plate scene (drop.in, wet_wall.in) from the native table.
    #[allow(clippy::too_many_arguments)]
    fn plate_vars(
        stl: &Path,
        dump: &Path,
        dt: f64,
        steps: u64,
        table: &ContactTable,
        (r, m): (f64, f64),
        x0: Vec3,
        v0: Vec3,
    ) -> Vec<(&'static str, String)> {
        let (pair, wall) = (table.pair(0, 0), table.wall(0, 1));
        vec![
            ("stl", stl.display().to_string()),
            ("out", dump.display().to_string()),
            ("dt", num(dt)),
            ("steps", steps.to_string()),
            ("kn", num(pair.kn)),
            ("kt", num(pair.kt)),
            ("gn_pp", num(pair.gamma_n)),
            ("gn_pw", num(wall.gamma_n)),
            ("mu_pp", num(pair.friction)),
            ("mu_pw", num(wall.friction)),
            ("rf_pp", num(pair.rolling)),
            ("rf_pw", num(wall.rolling)),
            ("diameter", num(2.0 * r)),
            ("mass", num(m)),
            ("x0", num(x0.x)),
            ("y0", num(x0.y)),
            ("z0", num(x0.z)),
            ("vx0", num(v0.x)),
            ("vy0", num(v0.y)),
            ("vz0", num(v0.z)),
        ]
    }

    /// Every snapshot of a dump; rows are atoms in id order (`dump_modify sort id`), which is
    /// the native engine's particle order.
    fn read(path: &Path) -> Vec<Snapshot> {
        let frames = wetdem::post::text::open(path)
            .unwrap()
            .collect::<Result<Vec<_>, _>>()
            .unwrap();
        for f in &frames {
            let ids = f.particles.column("id").unwrap();
            assert!(
                ids.iter().enumerate().all(|(k, &id)| id == (k + 1) as f64),
                "atoms out of order at step {}: {ids:?}",
                f.step
            );
        }
        frames
    }

    fn col(s: &Snapshot, name: &str) -> Vec<f64> {
        s.particles
            .column(name)
            .unwrap_or_else(|| panic!("dump has no column {name} at step {}", s.step))
            .to_vec()
    }

    fn vec3(s: &Snapshot, base: &str, row: usize) -> Vec3 {
        let name = |c: &str| {
            if base == "x" {
                c.to_string()
            } else {
                format!("{base}{c}")
            }
        };
        Vec3::new(
            col(s, &name("x"))[row],
            col(s, &name("y"))[row],
            col(s, &name("z"))[row],
        )
    }

    /// max |x| over every atom and snapshot: the scale of position rounding.
    fn largest_position(frames: &[Snapshot]) -> f64 {
        frames
            .iter()
            .flat_map(|f| (0..f.particles.rows()).map(move |row| vec3(f, "x", row).norm()))
            .fold(0.0, f64::max)
    }

    /// The differences every comparison bounds, in the order of its `worst` and bounds.
    const QUANTITIES: [&str; 4] = ["position [m]", "velocity [m/s]", "spin [1/s]", "force [N]"];

    /// The rounding bounds of a bounce on a plate (the dry test says why): after `steps` steps
    /// positions differ by at most `steps` eps |x|_max, which a contact of stiffness `KN` on a
    /// sphere of mass `m` and radius `r` turns into velocity, spin and force offsets.
    fn contact_bounds(steps: u64, frames: &[Snapshot], m: f64, r: f64, v0: Vec3) -> [f64; 4] {
        let eps = f64::EPSILON / 2.0;
        let dx = steps as f64 * eps * largest_position(frames);
        let dv = (KN / m).sqrt() * dx + steps as f64 * eps * v0.norm();
        [dx, dv, dv / r, KN * dx]
    }

    fn assert_within_bounds(worst: &[f64; 4], bounds: &[f64; 4], quantities: [&str; 4]) {
        for ((name, w), b) in quantities.iter().zip(worst).zip(bounds) {
            assert!(
                w <= b,
                "{name}: engines differ by {w:e}, rounding bound {b:e}"
            );
        }
    }

    /// One recorded state of particle `row`.
    #[derive(Clone, Copy, Debug)]
    struct State {
        x: Vec3,
        v: Vec3,
        omega: Vec3,
        f: Vec3,
    }

    fn liggghts_state(s: &Snapshot, row: usize) -> State {
        State {
            x: vec3(s, "x", row),
            v: vec3(s, "v", row),
            omega: vec3(s, "omega", row),
            f: vec3(s, "f", row),
        }
    }

    fn native_state(e: &Engine, row: usize) -> State {
        let p = &e.particles;
        State {
            x: p.x[row],
            v: p.v[row],
            omega: p.omega[row],
            f: p.force[row],
        }
    }

    // (a) dry ---------------------------------------------------------------------------------

    /// A 7 mm POM sphere thrown obliquely at the plate bounces three times: normal spring-dashpot,
    /// Coulomb-limited tangential history and rolling friction, all on one triangle.
    #[test]
    fn dry_oblique_bounces_agree_to_rounding() {
        let dir = tempfile::tempdir().unwrap();
        let (stl_path, walls) = plate(dir.path());
        let (r, m) = POM7;
        let (types, table, dt) = pom7_on_plate();
        let (steps, every) = (20000u64, 10u64);
        let x0 = Vec3::new(0.004, -0.006, r + 5e-4);
        let v0 = Vec3::new(0.05, 0.02, -0.15);

        let dump = dir.path().join("drop.dump");
        let mut vars = plate_vars(&stl_path, &dump, dt, steps, &table, (r, m), x0, v0);
        vars.push(("every", every.to_string()));
        run_ok(dir.path(), "cross/drop.in", 1, &vars);
        let frames = read(&dump);
        assert_eq!(frames.len() as u64, steps / every + 1);
        assert_eq!(
            (col(&frames[0], "radius")[0], col(&frames[0], "mass")[0]),
            (r, m),
            "LIGGGHTS got other inputs"
        );

        let mut p = Particles::default();
        p.push(1, 0, r, m, x0, v0);
        let settings = EngineSettings {
            dt,
            gravity: Vec3::new(0.0, 0.0, -9.81),
            skin: 1e-3,
            reach: 0.0,
            collect_below: None,
            threads: 1,
        };
        let mut engine = Engine::new(p, types, table, walls, settings, None).unwrap();
        let last = liggghts_state(frames.last().unwrap(), 0);

        // Until the first touch both engines do the same floating-point operations (gravity,
        // the half-step kicks and the drift): the free flight must be bit-identical.
        let mut touched = false;
        let mut worst = [0.0f64; 4];
        let mut bounces = 0;
        let mut last_vz = v0.z;
        for frame in &frames {
            while engine.step < frame.step {
                engine.advance().unwrap();
            }
            let (a, b) = (liggghts_state(frame, 0), native_state(&engine, 0));
            touched |= a.x.z < r || b.x.z < r;
            if !touched {
                assert_eq!(
                    (a.x, a.v, a.omega, a.f),
                    (b.x, b.v, b.omega, b.f),
                    "free flight differs at step {}",
                    frame.step
                );
            }
            for (w, d) in worst.iter_mut().zip([
                (a.x - b.x).norm(),
                (a.v - b.v).norm(),
                (a.omega - b.omega).norm(),
                (a.f - b.f).norm(),
            ]) {
                *w = w.max(d);
            }
            if last_vz < 0.0 && a.v.z > 0.0 {
                bounces += 1;
            }
            last_vz = a.v.z;
        }
        // Within contact the two engines round differently (LIGGGHTS sums forces in another
        // order and forms the contact normal and the rotational kick in other operation
        // orders), and the differences accumulate over the run. Bound: every step rounds
        // positions by eps |x| at most, so after N steps |dx| <= N eps |x|_max; in a contact a
        // position offset dx is a velocity offset omega_c dx (omega_c = sqrt(kn / m), the contact
        // frequency) and a force offset kn dx; a tangential velocity offset dv spins the sphere by
        // dv / r. Had the engines integrated differently (force timing, Euler instead of
        // Verlet) the velocities would differ by O(dt) times the impact acceleration v omega_c,
        // about 1e-2 m/s here: seven orders above these bounds.
        let bounds = contact_bounds(steps, &frames, m, r, v0);
        assert_within_bounds(&worst, &bounds, QUANTITIES);
        eprintln!("dry: {bounces} bounces; largest differences {worst:?} (bounds {bounds:?}); final spin {:?}", last.omega);
        assert!(bounces >= 3, "{bounces} bounces");
    }

    // (b) wet ---------------------------------------------------------------------------------

    const SIGMA: f64 = 0.07275;
    const ETA: f64 = 0.001;
    const THETA_DEG: f64 = 40.0;
    const FILM: f64 = 2e-5;

    /// The native engine with the liquid of the fix line in wet_pair.in / wet_wall.in: every
    /// particle starts with the film `FILM`, the walls dry.
    fn wet_engine(
        particles: Particles,
        types: Vec<ParticleType>,
        walls: Walls,
        dt: f64,
        gravity: Vec3,
    ) -> Engine {
        let theta = THETA_DEG.to_radians();
        let table = table(&types);
        // Every other setting at the defaults both engines share, as the fix line leaves them.
        let fix_line = LiquidSettings {
            viscosity: ETA,
            ..LiquidSettings::new(SIGMA)
        };
        let laws = fix_line.laws();
        let wall_sites: Vec<_> = walls.walls.iter().map(|w| (theta, w.size)).collect();
        let transfer = fix_line.transfer_tables().unwrap();
        let liquid = particles
            .radius
            .iter()
            .map(|&r| wetdem::bridge::film::liquid_for_thickness(r, FILM))
            .collect();
        let wet = Wet::new(
            laws,
            &walls,
            liquid,
            vec![theta; types.len()],
            wall_sites,
            transfer,
            fix_line.density,
        );
        let settings = EngineSettings {
            dt,
            gravity,
            skin: 1e-3,
            reach: 0.0,
            collect_below: None,
            threads: 1,
        };
        Engine::new(particles, types, table, walls, settings, Some(wet)).unwrap()
    }

    /// Bridges of particle `row` in the native engine.
    fn native_bridges(e: &Engine, row: usize) -> usize {
        let tag = e.particles.id[row] as u64;
        e.wet
            .as_ref()
            .unwrap()
            .liquid
            .bridges
            .sorted()
            .iter()
            .filter(|(k, _)| k.involves(tag))
            .count()
    }

    /// A 5 mm and a 7 mm POM sphere, films touching, flying apart with zero total momentum and a
    /// sideways component: the bridge forms in step 1, capillary and viscous forces (normal and
    /// tangential) act in 3D until it ruptures; the liquid is then split by the transfer ratio
    /// of the unequal pair.
    #[test]
    fn wet_pair_bridge_force_rupture_and_split_agree() {
        let dir = tempfile::tempdir().unwrap();
        let types = vec![
            ParticleType {
                name: "pom5".into(),
                material: 0,
                radius: POM5.0,
                mass: POM5.1,
            },
            ParticleType {
                name: "pom7".into(),
                material: 0,
                radius: POM7.0,
                mass: POM7.1,
            },
        ];
        let table = table(&types);
        let (r1, m1, r2, m2) = (POM5.0, POM5.1, POM7.0, POM7.1);
        let gap0 = 1e-5;
        let (x1, x2) = (-(r1 + 0.5 * gap0), r2 + 0.5 * gap0);
        let speed = 0.3;
        let (vx1, vx2, vy1) = (-speed * m2 / (m1 + m2), speed * m1 / (m1 + m2), 0.03);
        let dt = 2e-6;
        let steps = 2000u64;
        let dump = dir.path().join("wet_pair.dump");
        let vars: Vec<(&str, String)> = vec![
            ("out", dump.display().to_string()),
            ("dt", num(dt)),
            ("steps", steps.to_string()),
            ("kn", num(table.pair(0, 0).kn)),
            ("kt", num(table.pair(0, 0).kt)),
            ("gn11", num(table.pair(0, 0).gamma_n)),
            ("gn12", num(table.pair(0, 1).gamma_n)),
            ("gn22", num(table.pair(1, 1).gamma_n)),
            ("mu", num(table.pair(0, 1).friction)),
            ("rf11", num(table.pair(0, 0).rolling)),
            ("rf12", num(table.pair(0, 1).rolling)),
            ("rf22", num(table.pair(1, 1).rolling)),
            ("d1", num(2.0 * r1)),
            ("m1", num(m1)),
            ("d2", num(2.0 * r2)),
            ("m2", num(m2)),
            ("x1", num(x1)),
            ("x2", num(x2)),
            ("vx1", num(vx1)),
            ("vx2", num(vx2)),
            ("vy1", num(vy1)),
            ("law", "rabinovich".into()),
            ("sigma", num(SIGMA)),
            ("eta", num(ETA)),
            ("theta", num(THETA_DEG)),
            ("film", num(FILM)),
        ];
        run_ok(dir.path(), "cross/wet_pair.in", 1, &vars);
        let frames = read(&dump);
        assert_eq!(frames.len() as u64, steps + 1);

        let mut p = Particles::default();
        p.push(
            1,
            0,
            r1,
            m1,
            Vec3::new(x1, 0.0, 0.0),
            Vec3::new(vx1, vy1, 0.0),
        );
        p.push(
            2,
            1,
            r2,
            m2,
            Vec3::new(x2, 0.0, 0.0),
            Vec3::new(vx2, 0.0, 0.0),
        );
        let mut engine = wet_engine(p, types, Walls::default(), dt, Vec3::zeros());
        let initial: Vec<f64> = engine.wet.as_ref().unwrap().particle_liquid.clone();
        assert_eq!(col(&frames[0], "f_wet[1]"), initial, "initial liquid");

        let (mut ruptured_l, mut ruptured_n) = (None, None);
        let mut worst = [0.0f64; 4];
        let mut f_max = 0.0f64;
        let mut bridged = 0;
        for frame in &frames[1..] {
            engine.advance().unwrap();
            assert_eq!(engine.step, frame.step);
            let n_l = col(frame, "f_wet[3]");
            for (row, &n) in n_l.iter().enumerate() {
                let (a, b) = (liggghts_state(frame, row), native_state(&engine, row));
                worst[0] = worst[0].max((a.x - b.x).norm());
                worst[1] = worst[1].max((a.v - b.v).norm());
                worst[2] = worst[2].max((a.omega - b.omega).norm());
                worst[3] = worst[3].max((a.f - b.f).norm() / a.f.norm().max(f64::MIN_POSITIVE));
                f_max = f_max.max(a.f.norm());
                assert_eq!(
                    n as usize,
                    native_bridges(&engine, row),
                    "bridges of atom {} at step {}",
                    row + 1,
                    frame.step
                );
            }
            if n_l[0] == 1.0 {
                bridged += 1;
            }
            if bridged > 0 && ruptured_l.is_none() && n_l[0] == 0.0 {
                ruptured_l = Some(frame.step);
            }
            if bridged > 0 && ruptured_n.is_none() && native_bridges(&engine, 0) == 0 {
                ruptured_n = Some(engine.step);
            }
        }
        let last = frames.last().unwrap();
        let liquid_l = col(last, "f_wet[1]");
        let liquid_n = &engine.wet.as_ref().unwrap().particle_liquid;
        eprintln!(
            "wet pair: {bridged} steps bridged, rupture at step {ruptured_l:?} (LIGGGHTS) / {ruptured_n:?} (native); |F| up to {f_max:e} N; \
             largest |dx| {:e} m, |dv| {:e} m/s, |dw| {:e} 1/s, |dF|/|F| {:e}; liquid after LIGGGHTS {liquid_l:?} native {liquid_n:?}",
            worst[0], worst[1], worst[2], worst[3]
        );
        assert!(bridged > 100, "{bridged} steps bridged");
        assert!(ruptured_l.is_some(), "the bridge never ruptured");
        assert_eq!(ruptured_l, ruptured_n, "rupture step");
        // Rounding bounds: positions and velocities drift by at most eps |x| and eps |v| per
        // step; the force is the same law of a gap and a normal each engine forms from the
        // positions in a few operations (8 eps |x| at most) plus that drift, and no law here
        // varies faster than 1/S (the viscous ones), with S >= the initial gap; the tangential
        // viscous torque, of arm r1, spins the small sphere by at most the velocity bound / r1.
        let eps = f64::EPSILON / 2.0;
        let x_max = largest_position(&frames);
        let dx = steps as f64 * eps * x_max;
        let dv = steps as f64 * eps * speed;
        let df = (8.0 * eps * x_max + dx) / gap0 + 8.0 * eps;
        let mut quantities = QUANTITIES;
        quantities[3] = "relative force";
        assert_within_bounds(&worst, &[dx, dv, dv / r1, df], quantities);
        // The same bridge volume split by the same transfer table: equal to a few roundings.
        for row in 0..2 {
            let d = (liquid_l[row] - liquid_n[row]).abs();
            assert!(
                d <= 4.0 * f64::EPSILON * liquid_l[row],
                "liquid of atom {} after rupture: LIGGGHTS {:e}, native {:e}",
                row + 1,
                liquid_l[row],
                liquid_n[row]
            );
        }
        let before: f64 = initial.iter().sum();
        assert!(
            (liquid_l.iter().sum::<f64>() - before).abs() <= 1e-15 * before,
            "liquid not conserved"
        );
    }

    /// A wetted 7 mm POM sphere launched upwards and sideways from just above the dry plate, under
    /// gravity: the sphere-wall bridge forms in step 1 and ruptures, the wall keeps its share;
    /// the sphere falls back onto the wet plate, bridges again on the way down and bounces.
    #[test]
    fn wet_wall_bridge_rupture_wall_share_and_wet_bounce_agree() {
        let dir = tempfile::tempdir().unwrap();
        let (stl_path, walls) = plate(dir.path());
        let (r, m) = POM7;
        let (types, table, dt) = pom7_on_plate();
        let steps = 12000u64;
        let x0 = Vec3::new(0.004, -0.006, r + 1e-5);
        let v0 = Vec3::new(0.02, 0.0, 0.15);
        let dump = dir.path().join("wet_wall.dump");
        let mut vars = plate_vars(&stl_path, &dump, dt, steps, &table, (r, m), x0, v0);
        vars.extend([
            ("law", "rabinovich".to_string()),
            ("sigma", num(SIGMA)),
            ("eta", num(ETA)),
            ("theta", num(THETA_DEG)),
            ("film", num(FILM)),
        ]);
        let stdout = run_ok(dir.path(), "cross/wet_wall.in", 1, &vars);
        let frames = read(&dump);
        assert_eq!(frames.len() as u64, steps + 1);
        // step, wall bridges, liquid on particles, on walls, total, put in
        let rows: std::collections::BTreeMap<u64, Vec<f64>> = thermo(&stdout, "Step")
            .into_iter()
            .map(|row| (row[0] as u64, row))
            .collect();

        let mut p = Particles::default();
        p.push(1, 0, r, m, x0, v0);
        let mut engine = wet_engine(p, types, walls, dt, Vec3::new(0.0, 0.0, -9.81));
        let initial = engine.wet.as_ref().unwrap().particle_liquid[0];
        assert_eq!(col(&frames[0], "f_wet[1]")[0], initial, "initial liquid");

        // Bridge forces, liquid and dry contact are compared at every step, the liquid on the
        // sphere and on the plate to a few roundings of the initial liquid: both engines move
        // the same volumes through the same core functions, and the split by the transfer
        // ratio comes from identical tables.
        let mut worst = [0.0f64; 4];
        let mut first_rupture = None;
        let mut events = Vec::new();
        let mut touched = false;
        let mut was_bridged = false;
        let (mut wet_bounces, mut last_vz) = (0, v0.z);
        for frame in &frames[1..] {
            engine.advance().unwrap();
            let (a, b) = (liggghts_state(frame, 0), native_state(&engine, 0));
            let bridged = col(frame, "f_wet[3]")[0];
            assert_eq!(
                bridged as usize,
                native_bridges(&engine, 0),
                "bridges at step {}",
                frame.step
            );
            if (bridged > 0.0) != was_bridged {
                events.push((
                    frame.step,
                    if was_bridged { "rupture" } else { "formation" },
                ));
                if was_bridged && first_rupture.is_none() {
                    first_rupture = Some(frame.step);
                }
            }
            was_bridged = bridged > 0.0;
            touched |= a.x.z < r;
            if last_vz < 0.0 && a.v.z >= 0.0 && bridged > 0.0 {
                wet_bounces += 1;
            }
            last_vz = a.v.z;
            worst[0] = worst[0].max((a.x - b.x).norm());
            worst[1] = worst[1].max((a.v - b.v).norm());
            worst[2] = worst[2].max((a.omega - b.omega).norm());
            worst[3] = worst[3].max((a.f - b.f).norm());
            let wet = engine.wet.as_ref().unwrap();
            let row = &rows[&frame.step];
            assert_eq!(row[1] as usize, native_bridges(&engine, 0));
            let (pl, wl) = (wet.particle_liquid[0], wet.liquid.wall_liquid(0));
            assert!(
                (row[2] - pl).abs() <= 4.0 * f64::EPSILON * initial,
                "step {}: liquid on the sphere {:e} vs {pl:e}",
                frame.step,
                row[2]
            );
            assert!(
                (row[3] - wl).abs() <= 4.0 * f64::EPSILON * initial,
                "step {}: liquid on the plate {:e} vs {wl:e}",
                frame.step,
                row[3]
            );
        }
        let wet = engine.wet.as_ref().unwrap();
        eprintln!(
            "wet wall: bridge events {events:?}; {wet_bounces} bounces bridged; largest |dx| {:e} m, |dv| {:e} m/s, |dw| {:e} 1/s, |dF| {:e} N; \
             plate holds {:e} of {initial:e} m3 (native {:e})",
            worst[0], worst[1], worst[2], worst[3], rows[&steps][3], wet.liquid.wall_liquid(0)
        );
        assert!(
            first_rupture.is_some() && events.len() >= 3,
            "bridge events {events:?}"
        );
        assert!(
            touched && wet_bounces >= 1,
            "the sphere never bounced on the wet plate"
        );
        assert!(wet.liquid.wall_liquid(0) > 0.0);
        assert_within_bounds(
            &worst,
            &contact_bounds(steps, &frames, m, r, v0),
            QUANTITIES,
        );
    }
}

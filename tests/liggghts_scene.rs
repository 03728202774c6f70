//! The small wet scene (liggghts_inputs/wet_box.in) in Debian's LIGGGHTS with the liquidbridge
//! fix: liquid conserved, the same dumps on one and two MPI ranks, no bridge lost within
//! the fix's reach, and LIGGGHTS-style errors for bad fix arguments.

#[cfg(not(wetdem_liggghts))]
#[test]
fn liggghts_scene_tests_need_the_liggghts_headers() {
    eprintln!(
        "skipped: wetdem was built without LIGGGHTS (no /usr/include/liggghts); {}",
        wetdem::liggghts::INSTALL_HINT
    );
}

#[cfg(wetdem_liggghts)]
mod liggghts_support;

#[cfg(wetdem_liggghts)]
mod scene {
    use super::liggghts_support::{inputs, read_dump, run, run_ok, thermo};
    use std::path::Path;

    /// Steps the scene runs in the np 1 / np 2 comparison. LIGGGHTS's own granular pair forces
    /// are summed in neighbour-list order, which differs between rank counts: once a sphere has
    /// three or more contacts, even a dry run differs in the last bits (checked: the dry scene
    /// stays identical to step 14000, not to 15000). The fix's own sums are ordered by atom
    /// tag; up to step 2800 of the wet scene no sphere has three contacts yet, while 130 spheres
    /// hold bridges, 37 of them within 4 mm of the boundary between the two ranks.
    const STEPS: &str = "2800";

    fn scene(dir: &Path, ranks: usize) -> String {
        run_ok(
            dir,
            "wet_box.in",
            ranks,
            &[
                ("steps", STEPS.into()),
                ("dumpevery", "400".into()),
                ("out", dir.display().to_string()),
            ],
        )
    }

    /// Columns f_wet[6] (particles + walls + bridges) and f_wet[7] (liquid added) agree at every
    /// thermo output.
    fn check_ledger(stdout: &str) -> Vec<Vec<f64>> {
        let rows = thermo(stdout, "Step");
        assert!(rows.len() >= 3, "no thermo output:\n{stdout}");
        for row in &rows {
            let (total, added) = (row[8], row[9]);
            assert!(added > 0.0);
            assert!(
                (total - added).abs() <= 1e-10 * added,
                "step {}: ledger {total:e} != added {added:e}",
                row[0]
            );
        }
        rows
    }

    #[test]
    fn one_and_two_ranks_agree_and_conserve_liquid() {
        let (one, two) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        let out1 = scene(one.path(), 1);
        let out2 = scene(two.path(), 2);
        let rows = check_ledger(&out1);
        check_ledger(&out2);
        let last = rows.last().unwrap();
        assert!(
            last[3] > 50.0 && last[4] > 5.0,
            "too few bridges to test anything: {last:?}"
        );
        assert!(last[6] > 0.0, "no liquid reached the walls: {last:?}");

        let mut compared = 0;
        for step in (0..=2800).step_by(400) {
            let name = format!("wet_box_{step}.dump");
            let (a, b) = (
                read_dump(&one.path().join(&name)),
                read_dump(&two.path().join(&name)),
            );
            assert_eq!(a.len(), 1);
            assert_eq!(a[0].columns, b[0].columns);
            for (ra, rb) in a[0].rows.iter().zip(&b[0].rows) {
                assert_eq!(
                    ra, rb,
                    "step {step}: atom {} differs between 1 and 2 ranks",
                    ra[0]
                );
            }
            compared += a[0].rows.len();
        }
        assert_eq!(compared, 8 * 216);
        assert!(
            one.path().join("wet_box_mesh_2800.vtk").is_file(),
            "dump mesh/vtk with the wall liquid"
        );
    }

    /// The benchmark's variants of the fix: bridges between spheres only, the ledger balanced.
    #[test]
    fn benchmark_variants_without_wall_bridges_conserve_liquid() {
        for model in ["wetdem_nowalls", "wetdem_easolike"] {
            let dir = tempfile::tempdir().unwrap();
            let out = run_ok(
                dir.path(),
                "wet_box.in",
                1,
                &[
                    ("model", model.into()),
                    ("steps", STEPS.into()),
                    ("dumpevery", "100000".into()),
                    ("out", dir.path().display().to_string()),
                ],
            );
            let rows = check_ledger(&out);
            let last = rows.last().unwrap();
            assert!(last[3] > 50.0, "{model}: too few bridges: {last:?}");
            assert_eq!(last[4], 0.0, "{model}: wall bridges without walls");
        }
    }

    fn run_with_reach(dir: &Path, reach: &str) -> (bool, String) {
        let out = run(
            dir,
            "wet_box.in",
            1,
            &[
                ("steps", "2800".into()),
                ("reach", reach.into()),
                ("skin", "1e-5".into()),
                ("out", dir.display().to_string()),
            ],
        );
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
        )
    }

    /// The fix stops the run when a bridge loses its partner without rupturing: with a reach of
    /// 1.03 (45 um beyond the 1.5 mm spheres) and a 10 um skin the wet scene's wall bridges
    /// stretch past it.
    #[test]
    fn a_bridge_beyond_the_reach_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let (ok, text) = run_with_reach(dir.path(), "1.03");
        assert!(!ok);
        assert!(
            text.contains("bridge(s) lost their partner before rupturing"),
            "{text}"
        );
    }

    /// The wet scene's atoms come after the fix, so the neighbour lists reach as far as the
    /// bridges: with a reach of 1 (contact) they miss the 15 um films, and the fix says so at the
    /// first step, with the contact distance factor that would cover them.
    #[test]
    fn films_beyond_the_neighbour_lists_are_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let (ok, text) = run_with_reach(dir.path(), "1.0");
        assert!(!ok);
        let error = text
            .lines()
            .find(|l| l.contains("reaches beyond the neighbour lists"))
            .unwrap_or_else(|| panic!("no film error in:\n{text}"));
        assert!(error.contains("at step 0"), "{error}");
        let factor: f64 = error
            .rsplit("to at least ")
            .next()
            .and_then(|t| t.split_whitespace().next())
            .and_then(|t| t.parse().ok())
            .unwrap_or_else(|| panic!("no factor in: {error}"));
        // Four times the film over the radius: 1 + 4 x 15 um / 1.5 mm.
        assert!((factor - 1.04).abs() < 2e-3, "{error}");
    }

    const SETUP: &str = "units si\natom_style sphere\natom_modify map array\nboundary f f f\nnewton off\n\
        communicate single vel yes\nregion box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box\ncreate_box 2 box\n\
        fix m1 all property/global youngsModulus peratomtype 1e7 1e7\nfix m2 all property/global poissonsRatio peratomtype 0.3 0.3\n\
        fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.5 0.5 0.5\n\
        fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5\n\
        pair_style gran model hertz tangential history\npair_coeff * *\ncreate_atoms 1 single 0 0 0 units box\n\
        set atom 1 diameter 0.002 density 2500\nfix notamesh all gravity 9.81 vector 0 0 -1\n";

    /// SETUP, then `rest`, as a script run by `wetdem liggghts`: whether it succeeded, and
    /// its output (stdout, then stderr).
    fn run_after_setup(rest: &str) -> (bool, String) {
        let dir = tempfile::tempdir().unwrap();
        let script = dir.path().join("in.script");
        std::fs::write(&script, format!("{SETUP}{rest}")).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_wetdem"))
            .current_dir(dir.path())
            .arg("liggghts")
            .arg(&script)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned()
            + &String::from_utf8_lossy(&out.stderr);
        (out.status.success(), text)
    }

    fn bad_fix(args: &str) -> String {
        let (ok, text) = run_after_setup(&format!("fix wet all liquidbridge {args}\nrun 1\n"));
        assert!(!ok, "accepted: {args}\n{text}");
        assert!(
            !text.contains("Setting up run"),
            "the run started before the error: {args}"
        );
        let line = text
            .lines()
            .find(|l| l.starts_with("ERROR: "))
            .unwrap_or_else(|| panic!("no ERROR line for {args}:\n{text}"));
        line.to_string()
    }

    #[test]
    fn bad_arguments_give_liggghts_errors_naming_the_keyword() {
        let ok = "surface_tension 0.07 contact_angle 30 40";
        let cases = [
            (
                format!("{ok} capillary laplace"),
                "keyword 'capillary': unknown capillary law `laplace`",
            ),
            (
                format!("{ok} viscous pitois stokes"),
                "keyword 'viscous': unknown tangential viscous law `stokes`",
            ),
            (
                format!("{ok} rupture never"),
                "keyword 'rupture': unknown rupture criterion `never`",
            ),
            (
                format!("{ok} transfer neck"),
                "keyword 'transfer': unknown transfer law `neck` (expected parabola, young-laplace)",
            ),
            (
                format!("{ok} viscosity -1"),
                "keyword 'viscosity': the viscosity (Pa s) must be >= 0",
            ),
            (
                format!("{ok} film_thickness thin"),
                "keyword 'film_thickness' expects a number, got 'thin'",
            ),
            (
                format!("{ok} walls notamesh"),
                "keyword 'walls': 'notamesh' is not the ID of a fix mesh/surface",
            ),
            (format!("{ok} reach 0.5"), "keyword 'reach' must be >= 1"),
            (
                format!("{ok} wire_radius 0.001"),
                "keyword 'wire_radius' comes after 'walls'",
            ),
            (
                format!("{ok} colour blue"),
                "unknown keyword 'colour' (keywords: capillary viscous viscosity surface_tension \
                 contact_angle rupture dynamic_rupture formation min_gap_factor film_thickness \
                 liquid_content liquid_content_per_particle liquid_volume liquid_density walls \
                 wall_contact_angle wall_film wire_radius transfer transfer_points reach radii)",
            ),
            (
                format!("{ok} capillary young-laplace"),
                "capillary or rupture young-laplace needs keyword 'radii'",
            ),
            (
                format!("{ok} radii 0.001 -0.002"),
                "keyword 'radii': a particle radius is positive (m), got -0.002",
            ),
            (format!("{ok} radii"), "keyword 'radii' needs at least one radius (m)"),
            (
                format!("{ok} formation"),
                "keyword 'formation' needs 1 value",
            ),
            (
                "surface_tension 0.07 contact_angle 30 200".to_string(),
                "keyword 'contact_angle': a contact angle of the bridge laws lies in 0 <= angle < 90 degrees",
            ),
            (
                "surface_tension 0.07".to_string(),
                "keyword 'contact_angle' is required, with one angle (degrees) per atom type (2)",
            ),
            (
                "contact_angle 30 40".to_string(),
                "keyword 'surface_tension' is required",
            ),
        ];
        for (args, expected) in cases {
            let line = bad_fix(&args);
            assert!(
                line.starts_with("ERROR: Illegal fix liquidbridge command: "),
                "{args}: {line}"
            );
            assert!(
                line.contains(expected),
                "{args}: expected `{expected}` in\n{line}"
            );
        }
    }

    /// Two 2 mm spheres of the SETUP box, `depth` apart from touching (overlapping when
    /// positive), one step with the fix: LIGGGHTS's output and whether it succeeded.
    fn overlapping_pair(depth: f64) -> (bool, String) {
        let x = 0.002 - depth;
        run_after_setup(&format!(
            "create_atoms 1 single {x} 0 0 units box\nset atom 2 diameter 0.002 density 2500\n\
             timestep 1e-7\nfix integrate all nve/sphere\n\
             fix wet all liquidbridge surface_tension 0.07 contact_angle 30 40\nrun 1\n"
        ))
    }

    /// The native engine's stability guard in LIGGGHTS: an overlap past 10 % of the smaller
    /// radius (here 20 %, as a far too large time step leaves) stops the run, naming the atoms;
    /// 5 % runs.
    #[test]
    fn a_contact_overlap_past_the_limit_stops_the_run_naming_the_atoms() {
        let (ok, text) = overlapping_pair(0.2e-3);
        assert!(!ok, "an overlap of 20 % ran:\n{text}");
        let error = text
            .lines()
            .find(|l| l.contains("overlap by"))
            .unwrap_or_else(|| panic!("no overlap error in:\n{text}"));
        assert!(
            error.contains("atoms 1 and 2 overlap by 20% of the smaller radius, beyond 10%"),
            "{error}"
        );
        let (ok, text) = overlapping_pair(0.05e-3);
        assert!(ok, "an overlap of 5 % was refused:\n{text}");
    }

    /// The native engine's lubrication check in LIGGGHTS: two 2 mm glass spheres 10 um apart at
    /// a timestep of 1e-7 s lose `q = 6 pi eta r dt / (min_gap_factor m)` of their approach
    /// speed per step at the closest gap: 1.8 at 10 Pa s, which stops the run naming the atom
    /// and the timestep that would do; 0.18 at 1 Pa s, which runs.
    #[test]
    fn a_viscosity_the_timestep_cannot_resolve_stops_the_run_naming_the_limit() {
        let pair = |eta: f64| {
            run_after_setup(&format!(
                "create_atoms 1 single 0.00201 0 0 units box\nset atom 2 diameter 0.002 density 2500\n\
                 timestep 1e-7\nfix integrate all nve/sphere\n\
                 fix wet all liquidbridge surface_tension 0.07 contact_angle 30 40 viscosity {eta}\nrun 1\n"
            ))
        };
        let (r, dt) = (1e-3, 1e-7);
        let mass = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let q = 6.0 * std::f64::consts::PI * 10.0 * r * dt / (1e-3 * mass);
        let (ok, text) = pair(10.0);
        assert!(!ok, "a viscosity of 10 Pa s ran at q = {q}:\n{text}");
        let error = text
            .lines()
            .find(|l| l.contains("too large for the timestep"))
            .unwrap_or_else(|| panic!("no lubrication error in:\n{text}"));
        assert!(
            error.contains(&format!("would lose {q:.1} times its approach speed"))
                && error.contains(&format!("timestep below {:.3e} s", dt / q)),
            "{error}"
        );
        let (ok, text) = pair(1.0);
        assert!(
            ok,
            "a viscosity of 1 Pa s (q = {}) was refused:\n{text}",
            q / 10.0
        );
    }

    /// Each run wetdem starts keeps Open MPI's session directory under a base of its own (jobs
    /// started at the same moment race to create a shared one, open-mpi/ompi#8510), and the base
    /// is gone once the run has ended; a base the user chose is kept.
    #[test]
    fn each_run_has_its_own_open_mpi_session_base() {
        let base_of = |text: &str| -> String {
            let line = text.lines().find(|l| l.starts_with("session base: "));
            let line = line.unwrap_or_else(|| panic!("no session base printed:\n{text}"));
            line["session base: ".len()..].trim().to_string()
        };
        let print =
            "variable base getenv OMPI_MCA_orte_tmpdir_base\nprint \"session base: ${base}\"\n";
        let (ok, text) = run_after_setup(print);
        assert!(ok, "{text}");
        let base = base_of(&text);
        let private = std::env::temp_dir().join("wetdem-ompi-");
        assert!(base.starts_with(private.to_str().unwrap()), "{base}");
        assert!(!Path::new(&base).exists(), "{base} left behind");

        let chosen = tempfile::tempdir().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let script = dir.path().join("in.script");
        std::fs::write(&script, format!("{SETUP}{print}")).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_wetdem"))
            .current_dir(dir.path())
            .arg("liggghts")
            .arg(&script)
            .env("OMPI_MCA_orte_tmpdir_base", chosen.path())
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{text}");
        assert_eq!(base_of(&text), chosen.path().to_str().unwrap());
        assert!(chosen.path().is_dir());
    }

    #[test]
    fn scripts_are_checked_before_liggghts_sees_them() {
        let dir = tempfile::tempdir().unwrap();
        let out = run(dir.path(), "no_such_script.in", 1, &[]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("no_such_script.in: cannot read the input script"),
            "{err}"
        );
        assert!(inputs().join("wet_box.in").is_file());
    }
}

#[cfg(wetdem_liggghts)]
mod restart_and_insertion {
    use super::liggghts_support::{assert_ledger_balanced, inputs, read_dump, run, run_ok, thermo};
    use std::path::Path;

    /// write_restart / read_restart keep every bridge with its volume, the particles' and the
    /// walls' liquid, and the ledger with the liquid of atoms deleted before the restart (a
    /// quarter of the box is emptied first): the first thermo line after the restart (a `run 0`,
    /// which only evaluates forces) repeats the last one before it.
    #[test]
    fn restart_keeps_bridges_and_liquid() {
        let dir = tempfile::tempdir().unwrap();
        let restart = dir.path().join("wet.restart");
        let first = dir.path().join("in.first");
        std::fs::write(
            &first,
            format!(
                "include {}/wet_box.in\nregion quarter block INF 0 INF 0 INF INF units box\n\
                 delete_atoms region quarter compress no\nrun 200\nwrite_restart {}\n",
                inputs().display(),
                restart.display()
            ),
        )
        .unwrap();
        let before = run_ok(
            dir.path(),
            first.to_str().unwrap(),
            1,
            &[("steps", "2400".into()), ("dumpevery", "100000".into())],
        );
        let second = dir.path().join("in.second");
        std::fs::write(
            &second,
            format!(
                "units si\natom_style sphere\natom_modify map array\nboundary f f f\nnewton off\ncommunicate single vel yes\n\
                 read_restart {}\nneighbor 0.0004 bin\nneigh_modify delay 0\ninclude ${{inputs}}/wet_box_materials.in\n\
                 variable reach index 1.3\nvariable liquid index 1\ninclude ${{inputs}}/wet_box_wetdem.in\ntimestep 2e-5\nfix integrate all nve/sphere\n\
                 thermo_style custom step atoms ke f_wet[1] f_wet[2] f_wet[3] f_wet[4] f_wet[5] f_wet[6] f_wet[7]\n\
                 thermo_modify format float %.17g\nrun 0\n",
                restart.display()
            ),
        )
        .unwrap();
        let after = run_ok(dir.path(), second.to_str().unwrap(), 1, &[]);
        let (b, a) = (thermo(&before, "Step"), thermo(&after, "Step"));
        let (last, restored) = (b.last().unwrap(), a.first().unwrap());
        assert_eq!(last[0], restored[0], "restart step");
        assert!(
            last[3] > 50.0 && last[4] > 5.0 && last[1] < 200.0,
            "bridges to restore, atoms deleted: {last:?}"
        );
        for k in 3..10 {
            let tolerance = 1e-14 * last[k].abs();
            assert!(
                (last[k] - restored[k]).abs() <= tolerance,
                "f_wet[{}]: {} before, {} after the restart",
                k - 2,
                last[k],
                restored[k]
            );
        }
    }

    /// An atom holding 60 bridges (a large sphere ringed by small ones) crosses from one MPI
    /// rank to the other, and then goes through a restart file: the fix's exchange buffer, sized
    /// for 32 bridges per atom at first, grows; no bridge is lost and the ledger holds.
    #[test]
    fn an_atom_with_more_bridges_than_the_first_exchange_buffer_migrates_and_restarts() {
        let dir = tempfile::tempdir().unwrap();
        let restart = dir.path().join("crowded.restart");
        let before = run_ok(
            dir.path(),
            "crowded_cluster.in",
            2,
            &[("restart", restart.display().to_string())],
        );
        let rows = thermo(&before, "Step");
        assert_eq!(rows.len(), 16, "{before}");
        for row in &rows[1..] {
            // step atoms most-per-atom bridges ... total added
            assert_eq!((row[2], row[3]), (60.0, 60.0), "every bridge kept: {row:?}");
        }
        assert_ledger_balanced(&rows[1..], "crowded cluster");
        let second = dir.path().join("in.second");
        std::fs::write(
            &second,
            format!(
                "units si\natom_style sphere\natom_modify map array\nboundary f f f\nnewton off\ncommunicate single vel yes\n\
                 read_restart {}\nneighbor 0.0005 bin\nneigh_modify delay 0\ninclude ${{inputs}}/wet_box_materials.in\n\
                 pair_style gran model hooke/stiffness tangential history\npair_coeff * *\ntimestep 1e-6\nfix integrate all nve/sphere\n\
                 fix wet all liquidbridge surface_tension 0.07275 contact_angle 30 30 liquid_content 1 liquid_density 1000\n\
                 compute most all reduce max f_wet[3]\n\
                 thermo_style custom step atoms c_most f_wet[1] f_wet[2] f_wet[3] f_wet[4] f_wet[5] f_wet[6] f_wet[7]\n\
                 thermo_modify format float %.17g\nrun 0\n",
                restart.display()
            ),
        )
        .unwrap();
        let after = run_ok(dir.path(), second.to_str().unwrap(), 1, &[]);
        let (last, restored) = (rows.last().unwrap(), thermo(&after, "Step")[0].clone());
        assert_eq!(restored[0], last[0], "restart step");
        for k in 2..10 {
            assert!(
                (restored[k] - last[k]).abs() <= 1e-14 * last[k].abs(),
                "column {k}: {} before, {} after the restart",
                last[k],
                restored[k]
            );
        }
    }

    /// Particles inserted during a run (fix insert/pack) get the initial liquid, and the ledger
    /// counts it.
    #[test]
    fn inserted_particles_get_the_initial_liquid() {
        let dir = tempfile::tempdir().unwrap();
        let script = dir.path().join("in.insert");
        std::fs::write(
            &script,
            "units si\natom_style sphere\natom_modify map array\nboundary f f f\nnewton off\ncommunicate single vel yes\n\
             region box block -0.01 0.01 -0.01 0.01 0 0.03 units box\ncreate_box 1 box\nneighbor 0.0003 bin\nneigh_modify delay 0\n\
             fix m1 all property/global kn peratomtypepair 1 2000\nfix m2 all property/global kt peratomtypepair 1 1000\n\
             fix m3 all property/global gamman peratomtypepair 1 200\nfix m4 all property/global gammat peratomtypepair 1 100\n\
             fix m5 all property/global coefficientFriction peratomtypepair 1 0.4\n\
             pair_style gran model hooke/stiffness tangential history\npair_coeff * *\ntimestep 2e-5\n\
             fix gravity all gravity 9.81 vector 0 0 -1\nfix integrate all nve/sphere\n\
             fix wet all liquidbridge surface_tension 0.07 contact_angle 30 liquid_content 2 liquid_density 1000\n\
             fix t1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.001\n\
             fix d1 all particledistribution/discrete 32452843 1 t1 1.0\n\
             region fill block -0.008 0.008 -0.008 0.008 0.015 0.028 units box\n\
             fix ins all insert/pack seed 86028121 distributiontemplate d1 insert_every once overlapcheck yes all_in yes \
             particles_in_region 40 region fill\n\
             thermo_style custom step atoms f_wet[3] f_wet[6] f_wet[7]\nthermo_modify format float %.17g\nthermo 50\n\
             dump d all custom 100 inserted.dump id mass f_wet[1]\ndump_modify d sort id format \"%d %.17g %.17g\"\nrun 100\n",
        )
        .unwrap();
        let out = run_ok(dir.path(), script.to_str().unwrap(), 1, &[]);
        let frames = read_dump(&dir.path().join("inserted.dump"));
        let last = frames.last().unwrap();
        assert_eq!(last.rows.len(), 40);
        let (mass, liquid) = (last.col("mass"), last.col("f_wet[1]"));
        for row in &last.rows {
            let expected = 0.02 * row[mass] / 1000.0;
            assert!(
                (row[liquid] - expected).abs() <= 1e-12 * expected,
                "atom {}: liquid {} != {expected}",
                row[0],
                row[liquid]
            );
        }
        let rows = thermo(&out, "Step");
        let end = rows.last().unwrap();
        let expected_total: f64 = last.rows.iter().map(|r| 0.02 * r[mass] / 1000.0).sum();
        assert!(
            (end[4] - expected_total).abs() <= 1e-12 * expected_total,
            "ledger reference {} != {expected_total}",
            end[4]
        );
        assert!((end[3] - end[4]).abs() <= 1e-12 * end[4]);
    }

    /// A deleted atom's liquid, and its share of its bridges, are booked as removed: the ledger
    /// still adds up to what was put in, and the partner got its share back.
    /// Four touching spheres in a row with bridges; the first is deleted after 20 steps (not the
    /// last in LIGGGHTS's atom arrays, so another atom is moved into its place).
    fn delete_script(dir: &Path, compress: &str) -> std::path::PathBuf {
        row_script(
            dir,
            "",
            "0.0003",
            "",
            &format!("region gone sphere -0.003003 0 0 0.0005 units box\ndelete_atoms region gone compress {compress}\n"),
        )
    }

    /// Four spheres in a row along x, 2 um apart, with bridges from their films, run 20 steps,
    /// then `deletion`, then 20 steps more: `setup` goes before the box, `skin` is the
    /// neighbour skin, `more` adds atoms and settings before the fix.
    fn row_script(
        dir: &Path,
        setup: &str,
        skin: &str,
        more: &str,
        deletion: &str,
    ) -> std::path::PathBuf {
        let script = dir.join("in.delete");
        std::fs::write(
            &script,
            format!("units si\natom_style sphere\natom_modify map array\nboundary f f f\nnewton off\ncommunicate single vel yes\n\
             {setup}region box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box\ncreate_box 1 box\nneighbor {skin} bin\n\
             fix m1 all property/global kn peratomtypepair 1 2000\nfix m2 all property/global kt peratomtypepair 1 1000\n\
             fix m3 all property/global gamman peratomtypepair 1 200\nfix m4 all property/global gammat peratomtypepair 1 100\n\
             fix m5 all property/global coefficientFriction peratomtypepair 1 0.4\n\
             pair_style gran model hooke/stiffness tangential history\npair_coeff * *\ntimestep 1e-5\n\
             create_atoms 1 single -0.003003 0 0 units box\ncreate_atoms 1 single -0.001001 0 0 units box\n\
             create_atoms 1 single 0.001001 0 0 units box\ncreate_atoms 1 single 0.003003 0 0 units box\n\
             set group all diameter 0.002 density 2500\n{more}\
             fix integrate all nve/sphere\n\
             fix wet all liquidbridge surface_tension 0.07 contact_angle 30 film_thickness 1e-5\n\
             thermo_style custom step atoms f_wet[1] f_wet[3] f_wet[6] f_wet[7] f_wet[5]\nthermo_modify format float %.17g\nthermo 10\n\
             run 20\n{deletion}run 20\n"),
        )
        .unwrap();
        script
    }

    #[test]
    fn deleted_atoms_liquid_is_booked_as_removed() {
        let dir = tempfile::tempdir().unwrap();
        let script = delete_script(dir.path(), "no");
        let out = run_ok(dir.path(), script.to_str().unwrap(), 1, &[]);
        let rows = thermo(&out, "Step");
        let before = rows
            .iter()
            .find(|r| r[1] == 4.0 && r[2] == 3.0)
            .expect("three bridges formed");
        let end = rows.last().unwrap();
        assert_eq!(
            (end[1], end[2]),
            (3.0, 2.0),
            "one atom and its bridge are gone"
        );
        assert!(
            end[3] < before[3],
            "the remaining atoms hold less than all four did"
        );
        // The row's three bridges formed in one step with equal volumes; the two survivors keep
        // theirs (a bridge keeps its volume), so two thirds of the bridge liquid is left.
        // (LIGGGHTS overwrites the deleted atom's tag before telling the fix: the moved atom's
        // bridge used to be ended instead, and formed anew from other films.)
        assert!(
            (end[6] - 2.0 / 3.0 * before[6]).abs() <= 1e-12 * before[6],
            "bridge liquid {:e} after, {:e} before",
            end[6],
            before[6]
        );
        assert!(
            (end[4] - end[5]).abs() <= 1e-12 * end[5],
            "ledger {} != put in {}",
            end[4],
            end[5]
        );
    }

    /// The same at np 2, the row split between the ranks at x = 0: atoms 1 and 2 (rank 0) are
    /// deleted, so bridge 1-2 leaves whole and atom 2's share of bridge 2-3 (held by both ranks,
    /// 3 on rank 1) leaves once in all. With `crossing`, a fifth atom crosses x = 0 during the
    /// first run, so LIGGGHTS moves it to the other rank at the deletion's setup: the fix's
    /// rank 0 then drops the bridges no local atom holds, which had taken the deleted atoms'
    /// shares with them (the ledger fell short of the liquid put in by bridge 1-2's volume; on a
    /// full Table 4 charge at np 2, by 7e-5 of the liquid over 20 s). Without it, each rank
    /// had booked atom 2's share of bridge 2-3 (the ledger exceeded what was put in).
    fn deleted_atoms_across_ranks_keep_the_ledger(crossing: bool) {
        let dir = tempfile::tempdir().unwrap();
        let fifth = if crossing {
            "-0.0001 0.006 0"
        } else {
            "-0.006 0.006 0"
        };
        let script = row_script(
            dir.path(),
            "processors 2 1 1\n",
            "0.003",
            &format!("create_atoms 1 single {fifth} units box\nset atom 5 diameter 0.002 density 2500 vx 1.0\n"),
            "region gone block -0.005 -0.00001 -0.001 0.001 INF INF units box\ndelete_atoms region gone compress no\n",
        );
        let out = run_ok(dir.path(), script.to_str().unwrap(), 2, &[]);
        let rows = thermo(&out, "Step");
        assert!(
            rows.iter().any(|r| r[1] == 5.0 && r[2] == 3.0),
            "three bridges before the deletion: {rows:?}"
        );
        let end = rows.last().unwrap();
        assert_eq!(
            (end[1], end[2]),
            (3.0, 1.0),
            "atoms 1 and 2 and their bridges are gone"
        );
        assert!(
            (end[4] - end[5]).abs() <= 1e-12 * end[5],
            "ledger {:e} != put in {:e} (crossing: {crossing})",
            end[4],
            end[5]
        );
    }

    #[test]
    fn deleted_atoms_across_ranks_keep_the_ledger_when_an_atom_changes_rank() {
        deleted_atoms_across_ranks_keep_the_ledger(true);
    }

    #[test]
    fn deleted_atoms_across_ranks_keep_the_ledger_when_none_changes_rank() {
        deleted_atoms_across_ranks_keep_the_ledger(false);
    }

    /// Renumbered atom IDs would hand bridges and liquid to other atoms: the fix stops the run.
    #[test]
    fn compressed_atom_ids_are_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let script = delete_script(dir.path(), "yes");
        let out = run(dir.path(), script.to_str().unwrap(), 1, &[]);
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(!out.status.success());
        assert!(
            text.contains("atom IDs were renumbered (delete_atoms ... compress yes?)"),
            "{text}"
        );
    }

    /// `liquid_content P` is the paper's moisture content: one film thickness on every particle,
    /// the total liquid mass P % of the group's total particle mass (here spheres of two sizes).
    #[test]
    fn liquid_content_is_one_film_for_the_charge() {
        let dir = tempfile::tempdir().unwrap();
        let script = dir.path().join("in.charge");
        std::fs::write(
            &script,
            "units si\natom_style sphere\natom_modify map array\nboundary f f f\nnewton off\ncommunicate single vel yes\n\
             region box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box\ncreate_box 1 box\n\
             fix m1 all property/global kn peratomtypepair 1 2000\nfix m2 all property/global kt peratomtypepair 1 1000\n\
             fix m3 all property/global gamman peratomtypepair 1 200\nfix m4 all property/global gammat peratomtypepair 1 100\n\
             fix m5 all property/global coefficientFriction peratomtypepair 1 0.4\n\
             pair_style gran model hooke/stiffness tangential history\npair_coeff * *\ntimestep 1e-5\n\
             create_atoms 1 single -0.005 0 0 units box\ncreate_atoms 1 single 0.005 0 0 units box\n\
             set atom 1 diameter 0.002 density 2500\nset atom 2 diameter 0.004 density 2500\n\
             fix wet all liquidbridge surface_tension 0.07 contact_angle 30 liquid_content 5 liquid_density 1000\n\
             dump d all custom 1 charge.dump id mass radius f_wet[1] f_wet[2]\n\
             dump_modify d sort id format \"%d %.17g %.17g %.17g %.17g\"\nrun 1\n",
        )
        .unwrap();
        run_ok(dir.path(), script.to_str().unwrap(), 1, &[]);
        let frames = read_dump(&dir.path().join("charge.dump"));
        let last = frames.last().unwrap();
        let (mass, radius, liquid, film) = (
            last.col("mass"),
            last.col("radius"),
            last.col("f_wet[1]"),
            last.col("f_wet[2]"),
        );
        let total_mass: f64 = last.rows.iter().map(|r| r[mass]).sum();
        let total_liquid: f64 = last.rows.iter().map(|r| r[liquid]).sum();
        let expected = 0.05 * total_mass / 1000.0;
        assert!(
            (total_liquid - expected).abs() <= 1e-9 * expected,
            "liquid {total_liquid} != {expected}"
        );
        let h = last.rows[0][film];
        assert!(h > 0.0);
        for row in &last.rows {
            assert!(
                (row[film] - h).abs() <= 1e-9 * h,
                "atom {}: film {} != {h}",
                row[0],
                row[film]
            );
            // a shell of thickness h on this sphere
            let r = row[radius];
            let shell = 4.0 / 3.0 * std::f64::consts::PI * ((r + h).powi(3) - r.powi(3));
            assert!((row[liquid] - shell).abs() <= 1e-9 * shell);
        }
        // Per-particle shares would give both spheres the same 5 % of their own mass instead.
        let own = |k: usize| 0.05 * last.rows[k][mass] / 1000.0;
        assert!((last.rows[0][liquid] - own(0)).abs() > 1e-3 * own(0));
    }
}

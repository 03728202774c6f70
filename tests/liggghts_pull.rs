//! The paper's pull tests run in Debian's LIGGGHTS with the liquidbridge fix: the force on the
//! pulled sphere must be the core's force law for the same geometry, to 1e-6 relative, at every
//! recorded gap, and the bridge must rupture in the first step past the core's rupture gap.

#[cfg(not(wetdem_liggghts))]
#[test]
fn liggghts_pull_tests_need_the_liggghts_headers() {
    eprintln!(
        "skipped: wetdem was built without LIGGGHTS (no /usr/include/liggghts); {}",
        wetdem::liggghts::INSTALL_HINT
    );
}

#[cfg(wetdem_liggghts)]
mod liggghts_support;

#[cfg(wetdem_liggghts)]
mod pull {
    use super::liggghts_support::{by_step, read_dump, run_ok, Frame};
    use wetdem::bridge::transfer::{TransferPartner, TransferShape, TransferTable};
    use wetdem::bridge::young_laplace::Branch;
    use wetdem::bridge::{
        CapillaryModel, NormalViscous, Pair, Relative, Rupture, TangentialViscous, Vec3, Viscous,
    };

    struct Case {
        script: &'static str,
        volume: f64,
        theta_deg: f64,
        sigma: f64,
        eta: f64,
    }

    /// Runs a case and checks every recorded step; returns (steps with a bridge, steps after rupture).
    /// Column 5 (the atom's liquid in its bridges as if they ruptured now), dumped while the
    /// bridge holds, is what the atom then receives at rupture, to rounding.
    pub(super) fn as_if_ruptured_predicts_the_split(
        script: &str,
        first: &Frame,
        last: &Frame,
        ids: &[u64],
    ) {
        for &id in ids {
            let predicted = first.value(id, "f_wet[1]") + first.value(id, "f_wet[5]");
            let after = last.value(id, "f_wet[1]");
            assert!(
                (after - predicted).abs() <= 1e-14 * after,
                "{script}: atom {id} holds {after:e} after rupture, column 5 predicted {predicted:e}"
            );
        }
    }

    fn check(case: &Case, law: CapillaryModel) -> (usize, usize) {
        let dir = tempfile::tempdir().unwrap();
        let dump = dir.path().join("pull.dump");
        run_ok(
            dir.path(),
            case.script,
            1,
            &[
                ("out", dump.display().to_string()),
                ("law", law.to_string()),
            ],
        );
        let frames = by_step(read_dump(&dump));
        let theta = case.theta_deg.to_radians();
        let viscous = Viscous {
            eta: case.eta,
            normal: if case.eta > 0.0 {
                NormalViscous::Pitois
            } else {
                NormalViscous::Off
            },
            tangential: if case.eta > 0.0 {
                TangentialViscous::Goldman
            } else {
                TangentialViscous::Off
            },
            ..Viscous::default()
        };
        let first = frames.values().next().unwrap();
        let (r1, r2) = (first.value(1, "radius"), first.value(2, "radius"));
        let pair = Pair::spheres(r1, r2, theta, theta);
        // The fix reports half of each bridge's liquid on each partner.
        let volume = 2.0 * first.value(2, "f_wet[4]");
        assert!(
            (volume - case.volume).abs() <= 1e-12 * case.volume,
            "{}: bridge volume {volume} != {}",
            case.script,
            case.volume
        );
        let s_rup = Rupture::default().gap(&pair, volume, 0.0);

        let (mut bridged, mut ruptured) = (0, 0);
        for frame in frames.values() {
            let (x1, x2) = (frame.value(1, "x"), frame.value(2, "x"));
            let gap = (x2 - x1).abs() - r1 - r2;
            let fx = frame.value(2, "fx");
            let bridges = frame.value(2, "f_wet[3]");
            if gap > s_rup {
                assert_eq!(
                    bridges, 0.0,
                    "{} {law}: bridge alive at gap {gap} > S_rup {s_rup} (step {})",
                    case.script, frame.step
                );
                assert_eq!(
                    fx, 0.0,
                    "{} {law}: force after rupture at step {}",
                    case.script, frame.step
                );
                ruptured += 1;
                continue;
            }
            assert_eq!(
                bridges, 1.0,
                "{} {law}: bridge missing at gap {gap} <= S_rup {s_rup} (step {})",
                case.script, frame.step
            );
            let rel = Relative {
                n: Vec3::x(),
                v: Vec3::new(frame.value(1, "vx") - frame.value(2, "vx"), 0.0, 0.0),
                w_s: Vec3::zeros(),
            };
            let on_first = law.force(&pair, volume, gap, case.sigma)
                + viscous.force(&pair, volume, gap, &rel).force_i.x;
            let expected = -on_first;
            let rel_err = (fx - expected).abs() / expected.abs();
            assert!(
                rel_err <= 1e-6,
                "{} {law}: step {} gap {gap:e}: LIGGGHTS {fx:e} N, core {expected:e} N (rel. error {rel_err:e})",
                case.script,
                frame.step
            );
            assert_eq!(frame.value(2, "fy"), 0.0);
            bridged += 1;
        }
        assert!(
            bridged > 50 && ruptured > 10,
            "{}: {bridged} steps bridged, {ruptured} after rupture",
            case.script
        );

        // At rupture sphere 1 (the smaller tag) gets T_1 V back: exactly half between equal
        // spheres with equal angles (symmetry), else what the transfer table for this shape says
        // (41 points, as the fix builds it).
        let last = frames.values().last().unwrap();
        let share = (last.value(1, "f_wet[1]") - first.value(1, "f_wet[1]")) / volume;
        let expected = if r1 == r2 {
            0.5
        } else {
            let shape = TransferShape {
                partner: TransferPartner::Sphere,
                ratio: r2 / r1,
                theta_i: theta,
                theta_j: theta,
            };
            TransferTable::build(shape, 41)
                .unwrap()
                .lookup(pair.v_star(volume))
        };
        assert!(
            (share - expected).abs() < 1e-6,
            "{}: sphere 1 got {share} of the bridge back, expected {expected}",
            case.script
        );
        as_if_ruptured_predicts_the_split(case.script, first, last, &[1, 2]);
        let total: f64 = [1, 2].iter().map(|&id| last.value(id, "f_wet[1]")).sum();
        let before: f64 = [1, 2]
            .iter()
            .map(|&id| first.value(id, "f_wet[1]") + first.value(id, "f_wet[4]"))
            .sum();
        assert!(
            (total - before).abs() <= 1e-12 * before,
            "{}: liquid {total:e} after, {before:e} before",
            case.script
        );
        (bridged, ruptured)
    }

    #[test]
    fn fig4a_equal_spheres_every_law() {
        let case = Case {
            script: "fig4a.in",
            volume: 13.6e-12,
            theta_deg: 0.0,
            sigma: 0.0206,
            eta: 0.0,
        };
        for law in CapillaryModel::CLOSED_FORMS {
            check(&case, law);
        }
    }

    #[test]
    fn fig4b_unequal_spheres() {
        let case = Case {
            script: "fig4b.in",
            volume: 2e-19,
            theta_deg: 0.0,
            sigma: 0.027,
            eta: 0.0,
        };
        for law in [
            CapillaryModel::Rabinovich,
            CapillaryModel::Willett,
            CapillaryModel::WillettSimple,
        ] {
            check(&case, law);
        }
    }

    /// `capillary young-laplace` in LIGGGHTS, unequal spheres (Fig. 4b's): the force on the
    /// pulled sphere within 0.5 % of the exact bridge (the solver itself) at every recorded gap
    /// up to 0.8 of its rupture gap.
    #[test]
    fn fig4b_unequal_spheres_follow_the_exact_young_laplace_force() {
        let dir = tempfile::tempdir().unwrap();
        let dump = dir.path().join("pull.dump");
        run_ok(
            dir.path(),
            "fig4b.in",
            1,
            &[
                ("out", dump.display().to_string()),
                ("law", "young-laplace".to_string()),
            ],
        );
        let frames = by_step(read_dump(&dump));
        let first = frames.values().next().unwrap();
        let (r1, r2) = (first.value(1, "radius"), first.value(2, "radius"));
        let volume = 2.0 * first.value(2, "f_wet[4]");
        let branch = Branch::solve(&Pair::spheres(r1, r2, 0.0, 0.0), volume).unwrap();
        let mut checked = 0;
        for frame in frames.values() {
            let gap = (frame.value(2, "x") - frame.value(1, "x")).abs() - r1 - r2;
            if gap <= 0.0 || gap > 0.8 * branch.rupture_gap() {
                continue;
            }
            let exact = branch.force(gap, 0.027).unwrap();
            let fx = -frame.value(2, "fx");
            assert!(
                ((fx - exact) / exact).abs() < 5e-3,
                "step {} gap {gap:e}: LIGGGHTS {fx:e} N, Young-Laplace {exact:e} N",
                frame.step
            );
            checked += 1;
        }
        assert!(checked > 50, "{checked} steps checked");
    }

    #[test]
    fn fig5b_capillary_and_viscous_at_three_speeds() {
        for script in ["fig5b_0.1mm_s.in", "fig5b_1mm_s.in", "fig5b_10mm_s.in"] {
            let case = Case {
                script,
                volume: 5e-10,
                theta_deg: 10.0,
                sigma: 0.021,
                eta: 0.1,
            };
            check(&case, CapillaryModel::Rabinovich);
        }
    }
}

#[cfg(wetdem_liggghts)]
mod pull_wall {
    use super::liggghts_support::{by_step, read_dump, run_ok};
    use wetdem::bridge::transfer::{exact_split, transfer_ratio, TransferShape, TransferTable};
    use wetdem::bridge::{CapillaryModel, Pair, Rupture};
    use wetdem::liquid::LiquidSettings;

    /// A sphere pulled off a plane mesh wall at x = 0 along +x: the fix's force on it is the
    /// core's sphere-wall law at the gap x - r, until the first step past the rupture gap.
    fn check(script: &str, volume: f64, theta_deg: f64, sigma: f64, wire: f64) {
        let dir = tempfile::tempdir().unwrap();
        let dump = dir.path().join("pull.dump");
        run_ok(
            dir.path(),
            script,
            1,
            &[
                ("out", dump.display().to_string()),
                ("wire", wire.to_string()),
            ],
        );
        let frames = by_step(read_dump(&dump));
        let first = frames.values().next().unwrap();
        let r = first.value(1, "radius");
        let theta = theta_deg.to_radians();
        let pair = Pair::wall(r, theta, theta);
        let held = first.value(1, "f_wet[4]");
        // The script's liquid L makes a plane's bridge `volume`; a wire takes L r_w/(6 r) instead.
        let liquid = 2.0 * volume / (1.0 - 0.75f64.sqrt());
        let expected_volume = if wire > 0.0 {
            liquid * wire / (6.0 * r)
        } else {
            volume
        };
        assert!(
            (held - expected_volume).abs() <= 1e-12 * expected_volume,
            "{script}: bridge volume {held} != {expected_volume}"
        );
        let s_rup = Rupture::default().gap(&pair, held, 0.0);
        let (mut bridged, mut ruptured) = (0, 0);
        for frame in frames.values() {
            let gap = frame.value(1, "x") - r;
            let fx = frame.value(1, "fx");
            if gap > s_rup * (1.0 + 1e-12) {
                assert_eq!(
                    frame.value(1, "f_wet[3]"),
                    0.0,
                    "{script}: bridge alive at gap {gap} > S_rup {s_rup}"
                );
                assert_eq!(fx, 0.0);
                ruptured += 1;
                continue;
            }
            if gap > s_rup * (1.0 - 1e-12) {
                continue; // within rounding of the rupture gap: the fix's own gap decides
            }
            assert_eq!(
                frame.value(1, "f_wet[3]"),
                1.0,
                "{script}: bridge missing at gap {gap} <= S_rup {s_rup}"
            );
            let expected = -CapillaryModel::Rabinovich.force(&pair, held, gap, sigma);
            let rel_err = (fx - expected).abs() / expected.abs();
            assert!(
                rel_err <= 1e-6,
                "{script}: step {} gap {gap:e}: LIGGGHTS {fx:e}, core {expected:e} ({rel_err:e})",
                frame.step
            );
            bridged += 1;
        }
        assert!(
            bridged > 50 && ruptured > 10,
            "{script}: {bridged} steps bridged, {ruptured} after rupture"
        );
        let last = frames.values().last().unwrap();
        super::pull::as_if_ruptured_predicts_the_split(script, first, last, &[1]);
    }

    /// `transfer young-laplace`: a POM-like sphere (40 deg) leaving a steel-like plane (45 deg)
    /// keeps what the exact bridge holds on its side of the neck at rupture (the fix's table, of
    /// the default points, to rounding; the solver itself within the table's interpolation), not
    /// the parabola's much larger share.
    #[test]
    fn the_exact_split_leaves_the_wall_its_share_beyond_the_neck() {
        let dir = tempfile::tempdir().unwrap();
        let dump = dir.path().join("pull.dump");
        let (r, volume): (f64, f64) = (25e-6, 1e-16);
        let vars = [
            ("out", dump.display().to_string()),
            ("r1", r.to_string()),
            ("volume", volume.to_string()),
            ("theta", "40".to_string()),
            ("wall_theta", "45".to_string()),
            ("sigma", "0.07275".to_string()),
            ("speed", "1e-3".to_string()),
            ("transfer", "young-laplace".to_string()),
        ];
        run_ok(dir.path(), "pull_wall.in", 1, &vars);
        let frames = by_step(read_dump(&dump));
        let (first, last) = (
            frames.values().next().unwrap(),
            frames.values().last().unwrap(),
        );
        let held = first.value(1, "f_wet[4]");
        assert_eq!(last.value(1, "f_wet[3]"), 0.0, "the bridge ruptured");
        let share = (last.value(1, "f_wet[1]") - first.value(1, "f_wet[1]")) / held;
        let shape = TransferShape::large_wall(40f64.to_radians(), 45f64.to_radians());
        let v_star = held / r.powi(3);
        let points = LiquidSettings::new(0.07275).transfer_points;
        let table = TransferTable::build_exact(shape, points)
            .unwrap()
            .lookup(v_star);
        let (exact, parabola) = (
            exact_split(&shape, v_star).unwrap(),
            transfer_ratio(&shape, v_star).unwrap(),
        );
        assert!(
            (share - table).abs() < 1e-6,
            "{share} against the table's {table}"
        );
        assert!(
            (share - exact).abs() < 5e-3,
            "{share} against the solver's {exact}"
        );
        assert!(parabola - exact > 0.1, "{parabola} against {exact}");
    }

    /// `rupture young-laplace` in LIGGGHTS with the exact force: unequal spheres (Fig. 4b's
    /// radii and volume, 40 deg) and a sphere (40 deg) leaving a plane (45 deg) hold their bridge to the exact bridge's
    /// fold and lose it there, within 0.5 % (4000 steps a pull: a step moves the gap by 0.05 %
    /// of it); the default criterion misses the fold by more than 1 % on both.
    #[test]
    fn rupture_young_laplace_ends_the_bridge_at_the_exact_fold() {
        use wetdem::bridge::young_laplace::Branch;
        let wall = [
            ("r1", "25e-6"),
            ("volume", "1e-16"),
            ("theta", "40"),
            ("wall_theta", "45"),
            ("sigma", "0.07275"),
            ("speed", "1e-3"),
        ];
        let spheres = [("theta", "40"), ("sigma", "0.07275")];
        for (script, set) in [("fig4b.in", &spheres[..]), ("pull_wall.in", &wall[..])] {
            let dir = tempfile::tempdir().unwrap();
            let dump = dir.path().join("pull.dump");
            let mut vars = vec![
                ("out", dump.display().to_string()),
                ("law", "young-laplace".to_string()),
                ("rupture", "young-laplace".to_string()),
                ("samples", "4000".to_string()),
            ];
            vars.extend(set.iter().map(|&(k, v)| (k, v.to_string())));
            run_ok(dir.path(), script, 1, &vars);
            let frames = by_step(read_dump(&dump));
            let first = frames.values().next().unwrap();
            let (r1, theta) = (first.value(1, "radius"), 40f64.to_radians());
            // The pulled atom, the bridge's volume and pair, and the gap of a frame.
            let (atom, volume, pair) = if script == "fig4b.in" {
                let r2 = first.value(2, "radius");
                (
                    2,
                    2.0 * first.value(2, "f_wet[4]"),
                    Pair::spheres(r1, r2, theta, theta),
                )
            } else {
                (
                    1,
                    first.value(1, "f_wet[4]"),
                    Pair::wall(r1, theta, 45f64.to_radians()),
                )
            };
            let gap = |f: &super::liggghts_support::Frame| match atom {
                2 => (f.value(2, "x") - f.value(1, "x")).abs() - r1 - f.value(2, "radius"),
                _ => f.value(1, "x") - r1,
            };
            let held: Vec<f64> = frames
                .values()
                .filter(|f| f.value(atom, "f_wet[3]") == 1.0)
                .map(gap)
                .collect();
            let last_held = held.iter().copied().fold(0.0, f64::max);
            assert!(
                frames
                    .values()
                    .any(|f| f.value(atom, "f_wet[3]") == 0.0 && gap(f) > last_held),
                "{script}: the bridge never ruptured"
            );
            let exact = Branch::solve(&pair, volume).unwrap().rupture_gap();
            let closed_form = Rupture::default().gap(&pair, volume, 0.0);
            assert!(
                (closed_form / exact - 1.0).abs() > 1e-2,
                "{script}: auto {closed_form:e} against the exact {exact:e}"
            );
            assert!(
                (last_held / exact - 1.0).abs() < 5e-3,
                "{script}: held to {last_held:e}, the exact fold {exact:e}"
            );
        }
    }

    #[test]
    fn fig5a_sphere_wall_both_configurations() {
        check("fig5a_conf1.in", 7e-19, 0.0, 0.026, 0.0);
        check("fig5a_conf2.in", 170e-19, 10.0, 0.026, 0.0);
    }

    #[test]
    fn a_wire_takes_the_small_wall_volume() {
        check("fig5a_conf2.in", 170e-19, 10.0, 0.026, 5e-6);
    }
}

#[cfg(wetdem_liggghts)]
mod across_ranks {
    use super::liggghts_support::run_ok;

    /// On two ranks the pulled spheres sit on either side of the processor boundary (sphere 1
    /// 0.1 mm from it), each a ghost on the other's rank, until their bridge ruptures 2.6 mm
    /// apart: force, rupture and the liquid returned must be the serial run's, byte for byte.
    #[test]
    fn fig4a_across_the_processor_boundary() {
        let (one, two) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        for (dir, ranks) in [(&one, 1), (&two, 2)] {
            let vars = [
                ("out", dir.path().join("pull.dump").display().to_string()),
                ("shift", "2.281e-3".to_string()),
            ];
            let out = run_ok(dir.path(), "fig4a.in", ranks, &vars);
            let grid = if ranks == 1 {
                "1 by 1 by 1 MPI processor grid"
            } else {
                "2 by 1 by 1 MPI processor grid"
            };
            assert!(out.contains(grid), "expected a {grid}");
        }
        let (a, b) = (
            std::fs::read(one.path().join("pull.dump")).unwrap(),
            std::fs::read(two.path().join("pull.dump")).unwrap(),
        );
        assert!(a.len() > 10_000);
        assert!(a == b, "the pull test differs between 1 and 2 ranks");
    }
}

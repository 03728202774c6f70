//! The post-processor on real Debian LIGGGHTS dumps: the same run read from every format gives
//! the same fraction retained, and that equals what LIGGGHTS itself counted in the bin.

mod post_common;

use post_common::{counts, dump_files, runs, EVERY, NSTEPS, TIMESTEP, ZBIN};
use std::path::{Path, PathBuf};
use wetdem::post::analysis::{analyse, Bin, ClassKey, Classes, LiquidColumns, Mass, Run, Settings};
use wetdem::post::source::{collect, DumpFile};

fn settings(bin: Bin, mass: Mass) -> Settings {
    Settings {
        bin,
        mass,
        liquid: LiquidColumns {
            columns: vec![
                "f_liq".into(),
                "f_lb[1]".into(),
                "f_lb[2]".into(),
                "f_lb[3]".into(),
            ],
            density: Some(1000.0),
        },
        classes: Classes::Type { names: Vec::new() },
        aperture: Some(0.0045),
        wall_liquid: Some("area".into()),
        bin_walls: Vec::new(),
        timestep: Some(TIMESTEP),
    }
}

fn flag() -> Bin {
    Bin::Flag("v_inbin".into())
}

fn read(s: &Settings, inputs: &[PathBuf]) -> Run {
    let files = collect(inputs).unwrap();
    analyse(s, &files, None).unwrap_or_else(|e| panic!("{e}"))
}

fn passed_counts(run: &Run) -> Vec<(u64, [u64; 3])> {
    run.tallies
        .iter()
        .map(|t| {
            let n = |k| {
                t.classes
                    .get(&ClassKey::Type(k))
                    .map_or(0, |s| s.passed.count)
            };
            (t.step, [n(1), n(2), n(3)])
        })
        .collect()
}

fn formats(run: &Path) -> Vec<(&'static str, Vec<PathBuf>)> {
    vec![
        ("text", vec![run.join("text")]),
        ("gzip", vec![run.join("all.txt.gz")]),
        ("legacy", vec![run.join("legacy")]),
        ("xml ascii", vec![run.join("xml")]),
        ("xml binary zlib", vec![run.join("binary")]),
    ]
}

#[test]
fn every_format_of_one_run_gives_the_same_fraction_retained() {
    let run = &runs().serial;
    let by_mass = settings(flag(), Mass::Column("mass".into()));
    let reference = read(&by_mass, &[run.join("text")]);
    assert_eq!(reference.tallies.len() as u64, NSTEPS / EVERY + 1);
    let y_ref = reference.retained(&by_mass);
    for (name, inputs) in formats(run) {
        let r = read(&by_mass, &inputs);
        assert_eq!(
            passed_counts(&r),
            passed_counts(&reference),
            "{name}: particles in the bin"
        );
        let y = r.retained(&by_mass);
        if name == "legacy" {
            // Legacy ASCII VTK from LIGGGHTS prints doubles with 11 significant digits, so the
            // masses it carries differ from the others in the 12th digit.
            for (a, b) in y.iter().zip(&y_ref) {
                assert_eq!(a.0, b.0);
                assert!((a.1 - b.1).abs() <= 1e-10, "{name}: {a:?} vs {b:?}");
            }
        } else {
            assert_eq!(y, y_ref, "{name}");
            for k in 1..=3 {
                assert_eq!(
                    r.retained_class(&by_mass, ClassKey::Type(k)),
                    reference.retained_class(&by_mass, ClassKey::Type(k)),
                    "{name} type {k}"
                );
            }
        }
    }
    // Masses from the radius (printed exactly everywhere) and the bin as a region: every
    // format, the legacy one included, agrees to the last bit.
    let by_radius = settings(
        Bin::Below {
            axis: 2,
            level: ZBIN,
        },
        Mass::Density(2500.0),
    );
    let reference = read(&by_radius, &[run.join("text")]);
    for (name, inputs) in formats(run) {
        let r = read(&by_radius, &inputs);
        assert_eq!(
            r.retained(&by_radius),
            reference.retained(&by_radius),
            "{name}"
        );
        assert_eq!(
            r.retained_undersize(&by_radius),
            reference.retained_undersize(&by_radius),
            "{name}"
        );
        let liquid = |run: &Run| {
            run.tallies
                .iter()
                .map(|t| t.classes.values().map(|s| s.passed.liquid).sum::<f64>())
                .collect::<Vec<_>>()
        };
        assert_eq!(liquid(&r), liquid(&reference), "{name}: liquid in the bin");
    }
}

/// `printed`: relative precision of the masses in the dumps (0 for full precision).
fn check_against_liggghts(run_dir: &Path, inputs: &[PathBuf], printed: f64) {
    let own = counts(run_dir);
    assert_eq!(
        own.len() as u64,
        NSTEPS / EVERY,
        "LIGGGHTS printed every dump step but step 0"
    );
    let dry = Settings {
        liquid: LiquidColumns::default(),
        ..settings(flag(), Mass::Column("mass".into()))
    };
    let run = read(&dry, inputs);
    let ours = passed_counts(&run);
    let y = run.retained(&dry);
    let mut moved = false;
    for c in &own {
        let i = run
            .tallies
            .iter()
            .position(|t| t.step == c.step)
            .unwrap_or_else(|| panic!("no dump of step {}", c.step));
        assert_eq!(
            ours[i].1, c.n,
            "step {}: particles of each type in the bin",
            c.step
        );
        let in_bin: f64 = run.tallies[i]
            .classes
            .values()
            .map(|s| s.passed.solid)
            .sum();
        // Exact up to rounding: LIGGGHTS sums in its own order (per rank, then across ranks), which
        // for n positive terms can differ by at most 2 n eps of the total, and prints 15 digits.
        let n = run.tallies[i]
            .classes
            .values()
            .map(|s| s.passed.count + s.retained.count)
            .sum::<u64>() as f64;
        let rounding = 2.0 * n * f64::EPSILON + printed;
        assert!(
            (in_bin - c.mass_in_bin).abs() <= rounding * c.mass_total + 5e-15 * c.mass_in_bin,
            "step {}: mass in bin",
            c.step
        );
        assert!(
            (y[i].1 - c.y).abs() <= 2.0 * rounding + 5e-15 * c.y,
            "step {}: Y {} vs LIGGGHTS {}",
            c.step,
            y[i].1,
            c.y
        );
        moved |= c.n.iter().sum::<u64>() > 0;
    }
    assert!(moved, "the scene must move particles into the bin");
    assert!(y.last().unwrap().1 < 0.5);
}

#[test]
fn fraction_retained_equals_liggghts_own_count() {
    let run = &runs().serial;
    for (name, inputs) in formats(run) {
        // legacy VTK carries masses with 11 significant digits
        check_against_liggghts(run, &inputs, if name == "legacy" { 5e-11 } else { 0.0 });
    }
}

#[test]
fn two_rank_pvtp_equals_liggghts_own_count() {
    let run = &runs().ranks2;
    let pvtp = dump_files(&run.join("xml"), "pvtp");
    assert_eq!(pvtp.len() as u64, NSTEPS / EVERY + 1);
    // Pieces listed by the .pvtp files are not read twice when the whole directory is given.
    check_against_liggghts(run, &[run.join("xml")], 0.0);
    check_against_liggghts(run, &pvtp, 0.0);
    check_against_liggghts(run, &[run.join("text")], 0.0);
}

/// Area of the triangles of an ASCII STL file.
fn stl_area(path: &Path) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    let v: Vec<[f64; 3]> = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("vertex"))
        .map(|r| {
            let c: Vec<f64> = r.split_whitespace().map(|t| t.parse().unwrap()).collect();
            [c[0], c[1], c[2]]
        })
        .collect();
    v.chunks(3)
        .map(|t| {
            let a = [t[1][0] - t[0][0], t[1][1] - t[0][1], t[1][2] - t[0][2]];
            let b = [t[2][0] - t[0][0], t[2][1] - t[0][1], t[2][2] - t[0][2]];
            let c = [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ];
            0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
        })
        .sum()
}

#[test]
fn mesh_dumps_give_per_wall_sums_of_their_cell_data() {
    let run = &runs().serial;
    let stl = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/liggghts");
    let (floor, ramp) = (
        stl_area(&stl.join("floor.stl")),
        stl_area(&stl.join("ramp.stl")),
    );
    let s = settings(flag(), Mass::Column("mass".into()));
    let mut inputs = vec![run.join("text")];
    inputs.extend(dump_files(&run.join("mesh"), "vtk"));
    let r = read(&s, &inputs);
    assert_eq!(
        r.walls.keys().collect::<Vec<_>>(),
        ["floor", "ramp", "walls"]
    );
    for (wall, area) in [("floor", floor), ("ramp", ramp), ("walls", floor + ramp)] {
        let w = &r.walls[wall];
        assert_eq!(w.len() as u64, NSTEPS / EVERY + 1, "{wall}");
        for v in w.values() {
            // legacy VTK prints the areas with 11 significant digits
            assert!(
                (v - area).abs() <= 1e-11 * area,
                "{wall}: {v} vs STL {area}"
            );
        }
    }
    let xml = read(
        &s,
        &[vec![run.join("text")], dump_files(&run.join("mesh"), "vtp")].concat(),
    );
    for v in xml.walls["floor"].values() {
        assert!((v - floor).abs() <= 1e-15 * floor);
    }
    let steps = |d: &DumpFile| d.step_from_name().unwrap();
    assert!(collect(&[run.join("mesh")])
        .unwrap()
        .iter()
        .all(|d| steps(d) % EVERY == 0));
}

/// Legacy VTK 4.2 (the layout of VTK 8 and older LIGGGHTS builds), written by vtkio from the
/// run's text snapshots: FIELD arrays, a SCALARS mass and a VECTORS velocity.
fn write_legacy_4(run: &Path) -> PathBuf {
    use vtkio::model::*;
    let out = run.join("legacy4");
    std::fs::create_dir_all(&out).unwrap();
    for file in collect(&[run.join("text")]).unwrap() {
        file.read(|s| {
            let t = &s.particles;
            let col = |n: &str| t.column(n).unwrap().to_vec();
            let n = t.rows();
            let points: Vec<f64> = (0..n)
                .flat_map(|i| [col("x")[i], col("y")[i], col("z")[i]])
                .collect();
            let v: Vec<f64> = (0..n)
                .flat_map(|i| [col("vx")[i], col("vy")[i], col("vz")[i]])
                .collect();
            let fields = [
                "id", "type", "radius", "f_liq", "f_lb[1]", "f_lb[2]", "f_lb[3]", "v_inbin",
            ]
            .iter()
            .map(|name| FieldArray {
                name: name.to_string(),
                elem: 1,
                data: col(name).into(),
            })
            .collect();
            let piece = PolyDataPiece {
                points: points.into(),
                verts: Some(VertexNumbers::Legacy {
                    num_cells: n as u32,
                    vertices: (0..n as u32).flat_map(|i| [1, i]).collect(),
                }),
                data: Attributes {
                    point: vec![
                        Attribute::scalars("mass", 1).with_data(col("mass")),
                        Attribute::vectors("v").with_data(v),
                        Attribute::Field {
                            name: "FieldData".into(),
                            data_array: fields,
                        },
                    ],
                    cell: vec![],
                },
                ..Default::default()
            };
            let vtk = Vtk {
                version: Version::new((4, 2)),
                title: "wetdem test".into(),
                byte_order: ByteOrder::BigEndian,
                data: DataSet::PolyData {
                    meta: None,
                    pieces: vec![Piece::Inline(Box::new(piece))],
                },
                file_path: None,
            };
            vtk.export_ascii(out.join(format!("dump{}.vtk", s.step)))
                .unwrap();
            Ok(())
        })
        .unwrap();
    }
    out
}

#[test]
fn legacy_4_files_give_the_same_fraction_retained() {
    let run = &runs().serial;
    let legacy4 = write_legacy_4(run);
    assert!(std::fs::read_to_string(legacy4.join("dump500.vtk"))
        .unwrap()
        .starts_with("# vtk DataFile Version 4.2"));
    for s in [
        settings(flag(), Mass::Column("mass".into())),
        settings(
            Bin::Below {
                axis: 2,
                level: ZBIN,
            },
            Mass::Density(2500.0),
        ),
    ] {
        let reference = read(&s, &[run.join("text")]);
        let r = read(&s, std::slice::from_ref(&legacy4));
        assert_eq!(r.retained(&s), reference.retained(&s));
        assert_eq!(passed_counts(&r), passed_counts(&reference));
    }
}

#[test]
fn classes_by_radius_undersize_and_thread_count_agree_with_types() {
    let run = &runs().serial;
    let by_type = settings(flag(), Mass::Column("mass".into()));
    let files = collect(&[run.join("text")]).unwrap();
    let reference = analyse(&by_type, &files, None).unwrap();
    assert_eq!(
        analyse(&by_type, &files, Some(1)).unwrap(),
        reference,
        "one thread or many"
    );
    // The script gives types 1, 2, 3 radii 1.5, 2, 2.5 mm.
    let radii: [f64; 3] = [0.0015, 0.002, 0.0025];
    let distinct = Settings {
        classes: Classes::Radius { edges: None },
        ..by_type.clone()
    };
    let edges = Settings {
        classes: Classes::Radius {
            edges: Some(vec![0.00175, 0.00225]),
        },
        ..by_type.clone()
    };
    let (d, e) = (
        analyse(&distinct, &files, None).unwrap(),
        analyse(&edges, &files, None).unwrap(),
    );
    for (k, r) in radii.iter().enumerate() {
        let y = reference.retained_class(&by_type, ClassKey::Type(k as i64 + 1));
        assert_eq!(
            d.retained_class(&distinct, ClassKey::Radius(r.to_bits())),
            y
        );
        assert_eq!(e.retained_class(&edges, ClassKey::Interval(k)), y);
    }
    let single = Settings {
        classes: Classes::None,
        ..by_type.clone()
    };
    let s = analyse(&single, &files, None).unwrap();
    let (ys, yr) = (s.retained(&single), reference.retained(&by_type));
    // Summing 300 positive terms in another grouping changes the result by at most 2 n eps
    // (relative), for each of the two sums in the ratio.
    let order = 4.0 * 300.0 * f64::EPSILON;
    for (a, b) in ys.iter().zip(&yr) {
        assert!((a.1 - b.1).abs() <= order, "one class: {} vs {}", a.1, b.1);
    }
    // Aperture 4.5 mm: types 1 and 2 (3 and 4 mm) are the undersize.
    let under = reference.retained_undersize(&by_type);
    for (i, t) in reference.tallies.iter().enumerate() {
        let m = |t: &wetdem::post::analysis::Tally| {
            t.classes[&ClassKey::Type(1)].retained.mass()
                + t.classes[&ClassKey::Type(2)].retained.mass()
        };
        let expected = m(t) / m(&reference.tallies[0]);
        assert!((under[i].1 - expected).abs() <= order, "step {}", t.step);
    }
    let c = reference.characteristics(&by_type);
    let (t50, t90) = (c.t50.unwrap(), c.t90.unwrap());
    assert!(t50 < t90 && t90 <= NSTEPS as f64 * TIMESTEP);
    let at = |t: f64| under.iter().position(|p| p.0 >= t).unwrap();
    assert!(under[at(t50)].1 <= 0.5 && under[at(t50) - 1].1 > 0.5);
    assert!(under[at(t90)].1 <= 0.1 && under[at(t90) - 1].1 > 0.1);
}

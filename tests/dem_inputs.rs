//! Inputs of the native engine: STL meshes and TOML scenes, good and bad.

use wetdem::apparatus::{Apparatus, Part};
use wetdem::dem::mesh::Mesh;
use wetdem::dem::scene::{Scene, BUILTIN};
use wetdem::dem::stl;

#[test]
fn stl_round_trips_in_ascii_and_binary() {
    let dir = tempfile::tempdir().unwrap();
    let app = Apparatus::default();
    for part in [Part::Screen, Part::Funnel, Part::Frame] {
        let tris = app.triangles(part);
        let a = dir.path().join("a.stl");
        let b = dir.path().join("b.stl");
        stl::write_ascii(&a, part.name(), &tris).unwrap();
        stl::write_binary(&b, &tris).unwrap();
        assert_eq!(stl::read(&a).unwrap(), tris, "ascii keeps full precision");
        let back = stl::read(&b).unwrap();
        assert_eq!(back.len(), tris.len());
        for (t, u) in tris.iter().zip(&back) {
            for k in 0..3 {
                assert!((t[k] - u[k]).norm() < 1e-7 * 0.2, "single precision");
            }
        }
        // Welding recovers shared corners: a closed prism or tube has no open edge twice.
        let m = Mesh::from_soup(&tris);
        assert!(m.vertices.len() < 3 * tris.len());
    }
    let written = app.write_stl(dir.path()).unwrap();
    assert_eq!(written.len(), Part::ALL.len());
}

#[test]
fn bad_stl_is_an_error_with_its_line_or_offset() {
    let cases: [(&[u8], &str); 5] = [
        (b"solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0\n", "x.stl:5: `vertex` needs 3 coordinates"),
        (b"solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 q\n", "x.stl:5: vertex coordinate z"),
        (b"solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n", "x.stl:4: file ends before `endsolid`"),
        (b"solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n vertex 0 1 0\n vertex 1 0 0\n vertex 1 1 0\n", "x.stl:7: expected `endloop`"),
        (b"solid x\nendsolid x\nfacet\n", "x.stl:3: text after `endsolid`"),
    ];
    for (bytes, expected) in cases {
        let e = stl::parse(bytes, "x.stl").unwrap_err().to_string();
        assert!(e.starts_with(expected), "{e}");
    }
    let mut binary = vec![0u8; 80];
    binary.extend_from_slice(&3u32.to_le_bytes());
    binary.extend_from_slice(&[0u8; 120]);
    let e = stl::parse(&binary, "b.stl").unwrap_err().to_string();
    assert_eq!(
        e,
        "b.stl: byte 184: header announces 3 triangles (234 bytes) but the file has 204 bytes"
    );
    let e = stl::read(std::path::Path::new("/nonexistent/mesh.stl"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("/nonexistent/mesh.stl: "), "{e}");
}

fn error_of(text: &str) -> String {
    Scene::parse(text, "s.toml").unwrap_err().to_string()
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle in scene")
        + 1
}

/// A viscosity the time step cannot resolve at the closest gap is refused at its line, and each
/// remedy the error offers is enough: the largest viscosity it names, or the number of steps
/// per contact time, makes the scene valid; a viscosity 1 % above the largest stays refused.
#[test]
fn a_viscosity_the_time_step_cannot_resolve_names_what_would_do() {
    let viscous = |eta: &str| BUILTIN.replace("viscosity = 0.001", &format!("viscosity = {eta}"));
    let bad = viscous("1");
    let e = error_of(&bad);
    assert!(
        e.starts_with(&format!(
            "s.toml:{}: field `liquid.viscosity`: 1 Pa s is too viscous for the time step",
            line_of(&bad, "viscosity = 1")
        )),
        "{e}"
    );
    let number_after = |key: &str| -> f64 {
        let rest = &e[e.find(key).unwrap_or_else(|| panic!("`{key}` in {e}")) + key.len()..];
        let end = rest.find([' ', ',']).unwrap_or(rest.len());
        rest[..end].parse().unwrap()
    };
    let largest = number_after("take a viscosity below ");
    assert!(Scene::parse(&viscous(&format!("{}", 0.999 * largest)), "s.toml").is_ok());
    assert!(Scene::parse(&viscous(&format!("{}", 1.01 * largest)), "s.toml").is_err());
    let steps = number_after("`run.steps_per_contact` at ");
    let finer = bad.replace(
        "steps_per_contact = 20",
        &format!("steps_per_contact = {steps}"),
    );
    assert!(Scene::parse(&finer, "s.toml").is_ok(), "{steps} steps");
    // Water, the default scene's liquid, lies far inside the limit.
    assert!(largest > 100.0 * 0.001);
}

#[test]
fn scene_errors_name_file_line_and_field() {
    // A type error: the line and the key.
    let bad = BUILTIN.replace("kn = 1.0e5", "kn = \"stiff\"");
    let e = error_of(&bad);
    assert!(
        e.starts_with(&format!(
            "s.toml:{}: field `contact.kn`: invalid type",
            line_of(&bad, "kn = \"stiff\"")
        )),
        "{e}"
    );

    // An unknown field.
    let bad = BUILTIN.replace("skin = 0.001", "skin = 0.001\nskim = 2");
    let e = error_of(&bad);
    assert!(
        e.starts_with(&format!(
            "s.toml:{}: field `run.skim`: unknown field",
            line_of(&bad, "skim")
        )),
        "{e}"
    );

    // A value out of range, found by validation.
    let bad = BUILTIN.replace("restitution = 0.8038", "restitution = 1.3");
    let e = error_of(&bad);
    assert_eq!(
        e,
        format!(
            "s.toml:{}: field `interaction[1].restitution`: must lie in (0, 1], got 1.3",
            line_of(&bad, "restitution = 1.3")
        )
    );

    // An unknown transfer law.
    let bad = BUILTIN.replace("transfer = \"parabola\"", "transfer = \"neck\"");
    let e = error_of(&bad);
    assert_eq!(
        e,
        format!(
            "s.toml:{}: field `liquid.transfer`: unknown transfer law `neck` (expected parabola, young-laplace)",
            line_of(&bad, "transfer = \"neck\"")
        )
    );

    // An unknown material.
    let bad = BUILTIN.replace("wall_material = \"steel\"", "wall_material = \"brass\"");
    let e = error_of(&bad);
    assert!(
        e.starts_with(&format!(
            "s.toml:{}: field `apparatus.wall_material`: unknown material `brass`",
            line_of(&bad, "brass")
        )),
        "{e}"
    );

    // A class without a mass and no density.
    let bad = BUILTIN.replace("mass = 2.459e-4\n", "");
    let e = error_of(&bad);
    assert!(
        e.contains("field `particles.class[1].mass`: missing"),
        "{e}"
    );
    assert!(
        e.starts_with(&format!(
            "s.toml:{}:",
            line_of(&bad, "name = \"near-mesh\"") - 1
        )),
        "{e}"
    );

    // Apparatus geometry.
    let bad = BUILTIN.replace("aperture = 0.008", "aperture = -0.008");
    let e = error_of(&bad);
    assert!(
        e.starts_with(&format!(
            "s.toml:{}: field `apparatus.aperture`",
            line_of(&bad, "aperture = -0.008")
        )),
        "{e}"
    );

    // A non-wetting contact angle, outside every bridge law.
    let bad = BUILTIN.replacen("contact_angle_deg = 40", "contact_angle_deg = 95", 1);
    let e = error_of(&bad);
    assert!(
        e.starts_with(&format!(
            "s.toml:{}: field `materials.POM.contact_angle_deg`: a contact angle of the bridge laws lies in 0 <= angle < 90 degrees",
            line_of(&bad, "contact_angle_deg = 95")
        )),
        "{e}"
    );

    // Wires half a metre thick on an 8 mm aperture: no screen left.
    let bad = BUILTIN.replace("wire_diameter = 0.002", "wire_diameter = 0.5");
    let e = error_of(&bad);
    assert!(
        e.starts_with(&format!(
            "s.toml:{}: field `apparatus.wire_diameter`: wire_diameter plus aperture",
            line_of(&bad, "wire_diameter = 0.5")
        )),
        "{e}"
    );

    // A dimension of the wrong type: the apparatus's own line and key, though its dimensions
    // are read through a flattened table.
    let bad = BUILTIN.replace("aperture = 0.008", "aperture = \"wide\"");
    let e = error_of(&bad);
    assert!(
        e.starts_with(&format!(
            "s.toml:{}: field `apparatus.aperture`: invalid type",
            line_of(&bad, "aperture = \"wide\"")
        )),
        "{e}"
    );

    // A class of spheres too large for the feed bin the charge is stacked in.
    let bad = BUILTIN.replacen("diameter = 0.010\n", "diameter = 0.5\n", 1);
    let e = error_of(&bad);
    assert!(
        e.starts_with(&format!(
            "s.toml:{}: field `particles.class[2].diameter`: a sphere of 0.5 m does not fit in the feed bin",
            line_of(&bad, "diameter = 0.5")
        )),
        "{e}"
    );

    // An unknown apparatus dimension.
    let bad = BUILTIN.replace(
        "wire_diameter = 0.002",
        "wire_diameter = 0.002\nwire_diam = 0.002",
    );
    let e = error_of(&bad);
    assert!(e.contains("unknown field `wire_diam`"), "{e}");

    // A missing table or field.
    let e = error_of("title = \"x\"\n[materials.a]\ncontact_angle_deg = 40\n");
    assert_eq!(e, "s.toml: missing field `contact`");
    let bad = BUILTIN.replace("frequency = 50.6\n", "");
    let e = error_of(&bad);
    assert_eq!(
        e,
        format!(
            "s.toml:{}: missing field `frequency`",
            line_of(&bad, "[motion]")
        )
    );

    // Broken TOML syntax.
    let bad = BUILTIN.replace("[run]", "[run");
    let e = error_of(&bad);
    assert!(
        e.starts_with(&format!("s.toml:{}:", line_of(&bad, "[run"))),
        "{e}"
    );

    let e = Scene::load(std::path::Path::new("/nonexistent/scene.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("/nonexistent/scene.toml: cannot read"), "{e}");
}

/// The 18 Table 4 cases against the paper's text: "3 x 250 g" of POM (each class 250 g to
/// within one sphere), glass "volume equivalent" (the same spheres), "d1 < d2 < a < d3" with
/// "0.8a < d2 < a", Table 2's liquid amounts (POM 0/5/10 %, glass 0/2.5/5 %) and set amplitudes
/// (1 and 0.8 mm), each case's scene reading back as itself.
#[test]
fn the_table_4_cases_follow_the_paper() {
    let mut amplitudes = Vec::new();
    for n in 1..=18 {
        let scene = Scene::case(n).unwrap();
        let back = Scene::parse(&scene.source, "back").unwrap();
        assert_eq!(back.source, scene.source);
        let f = &scene.file;
        let classes = &f.particles.class;
        let a = f.apparatus.geometry.aperture;
        let d: Vec<f64> = classes.iter().map(|c| c.diameter).collect();
        assert!(
            d[0] < d[1] && d[1] < a && a < d[2],
            "case {n}: {d:?} around {a}"
        );
        assert!(0.8 * a < d[1], "case {n}: near-mesh class");
        let moisture = scene.moisture_percent();
        let pom = f.particles.material == "POM";
        let allowed: &[f64] = if pom {
            &[0.0, 5.0, 10.0]
        } else {
            &[0.0, 2.5, 5.0]
        };
        assert!(allowed.contains(&moisture), "case {n}: M = {moisture}");
        let pom_twin = Scene::case(if pom { n } else { n - 9 }).unwrap();
        for (c, twin) in classes.iter().zip(&pom_twin.file.particles.class) {
            let mass = c.mass.unwrap() * c.count as f64;
            if pom {
                assert!(
                    (mass - 0.25).abs() <= c.mass.unwrap(),
                    "case {n}, {}: {mass} kg",
                    c.name
                );
            }
            assert_eq!(
                (c.count, c.diameter),
                (twin.count, twin.diameter),
                "volume-equivalent"
            );
        }
        amplitudes.push(f.motion.amplitude[2]);
    }
    amplitudes.sort_by(f64::total_cmp);
    amplitudes.dedup();
    assert_eq!(amplitudes.len(), 2, "two set amplitudes: {amplitudes:?}");
    assert!((amplitudes[0] / amplitudes[1] - 0.8).abs() < 1e-12);
    assert!(Scene::case(0).is_err() && Scene::case(19).is_err());
}

/// The comment lines right above the first line of `source` that starts with `line`.
fn comment_above(source: &str, line: &str) -> String {
    let lines: Vec<&str> = source.lines().collect();
    let at = lines
        .iter()
        .position(|l| l.starts_with(line))
        .unwrap_or_else(|| panic!("no line `{line}`"));
    let start = lines[..at]
        .iter()
        .rposition(|l| !l.starts_with('#'))
        .map_or(0, |k| k + 1);
    lines[start..at].join("\n")
}

/// Every choice a Table 4 case makes where the paper's text is silent or ambiguous is stated in
/// the case's scene file, in the paper's words, right above the value it sets; and what the
/// built-in scene says of itself (a tenth of case 2's charge, a 1 mm set amplitude) is not
/// carried into the cases.
#[test]
fn every_case_scene_quotes_the_paper_above_the_values_it_sets() {
    let quoted = [
        ("[particles]", "3 x 250 g"),
        ("[particles]", "volume equivalent"),
        ("aperture = ", "8.00 / 2.00 and 5.60 / 1.60"),
        ("aperture = ", "closest element of this wall"),
        ("dynamic_rupture = ", "extended for dynamic behavior"),
        ("percent = ", "subtracted from the liquid amount"),
        ("sieve_diameter = ", "Haver and Boecker"),
        ("sieve_diameter = ", "200 mm"),
        ("[motion]", "z- direction of the screen of about 0.9 mm"),
        ("[motion]", "peak to peak"),
        ("duration = ", "\"20 s\""),
        ("release = ", "pulled out"),
        ("steps_per_contact = ", "validation/knobs-case2.md"),
    ];
    for n in 1..=18 {
        let scene = Scene::case(n).unwrap();
        let source = &scene.source;
        let title = scene.file.title.clone().unwrap();
        assert!(source.starts_with(&format!("# {title}\n")), "case {n}");
        for (line, words) in quoted {
            let comment = comment_above(source, line);
            assert!(
                comment.contains(words),
                "case {n}: above `{line}`: {comment}"
            );
        }
        for builtin in [
            "The built-in moist screening scene",
            "for the set amplitude of 1 mm",
        ] {
            assert!(!source.contains(builtin), "case {n}: {builtin}");
        }
    }
}

//! Mutated scenes into the scene reader and the engine it builds: a clear error naming the
//! file (and where it can, the line and field), never a panic.

mod fuzz_support;

use fuzz_support::mutate;
use proptest::prelude::*;
use wetdem::dem::scene::Scene;

const BUILTIN: &str = include_str!("../src/dem/scene/scenes/default.toml");

/// Values a user might mistype or a script might write.
const VALUES: &[&str] = &[
    "0", "-1", "1e300", "-1e300", "1e-300", "nan", "inf", "-inf", "\"text\"", "[]", "[1, 2]",
    "true", "0.5", "2", "90.0", "1e6", "{}", "",
];

/// A scene that reads is built into an engine and its first steps taken, unless its charge is
/// too large for a test.
fn build(scene: &Scene) {
    if scene.counts().iter().sum::<usize>() > 2000 {
        return;
    }
    if let Ok(mut engine) = scene.engine(1) {
        for _ in 0..20 {
            if engine.advance().is_err() {
                break;
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn mutated_scene_text_is_an_error_naming_the_file_never_a_panic(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), 32u8..127), 1..6),
    ) {
        let bytes = mutate(BUILTIN.as_bytes(), &edits);
        let text = String::from_utf8_lossy(&bytes);
        match Scene::parse(&text, "mutated.toml") {
            Ok(scene) => build(&scene),
            Err(e) => prop_assert!(e.to_string().starts_with("mutated.toml"), "{}", e),
        }
    }

    #[test]
    fn a_bad_value_is_an_error_naming_its_line_and_field(line in any::<usize>(), value in 0..VALUES.len()) {
        let lines: Vec<&str> = BUILTIN.lines().collect();
        let keyed: Vec<usize> = (0..lines.len())
            .filter(|&k| {
                let l = lines[k].trim_start();
                !l.starts_with('#') && !l.starts_with('[') && l.contains(" = ")
            })
            .collect();
        let k = keyed[line % keyed.len()];
        let key = lines[k].split(" = ").next().unwrap();
        let mut edited: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        edited[k] = format!("{key} = {}", VALUES[value]);
        let text = edited.join("\n");
        match Scene::parse(&text, "edited.toml") {
            Ok(scene) => build(&scene),
            Err(e) => {
                prop_assert!(e.to_string().starts_with("edited.toml:"), "{}", e);
                // The edited line, or (a rule joining several fields) a message naming the key.
                let named = e.line == Some(k + 1) || e.to_string().contains(key.trim());
                prop_assert!(named && !e.field.is_empty(), "line {}: `{}`: {}", k + 1, edited[k], e);
            }
        }
    }
}

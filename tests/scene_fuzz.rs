//! The scene parser under fuzzing: the shipped scenes mutated at random — values replaced by NaN,
//! infinities, huge or negative numbers and wrong types, lines deleted or duplicated, tables
//! repeated, nesting hundreds deep, text cut anywhere. The parser must never panic, and every
//! rejection is one line naming the file. `PROPTEST_CASES` raises the case count for a longer run
//! (`PROPTEST_CASES=100000 cargo test --release --test scene_fuzz`).

use dewsph::scene::Scene;
use proptest::prelude::*;

const SCENES: [(&str, &str); 2] = [
    ("mirror.toml", include_str!("../scenes/mirror.toml")),
    ("window.toml", include_str!("../scenes/window.toml")),
];

const REPLACEMENTS: [&str; 14] = [
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "0",
    "-1",
    "1e-320",
    "\"text\"",
    "[1.0, 2.0]",
    "true",
    "{ a = 1 }",
    "9223372036854775807",
    "",
];

/// One mutation of `text`, chosen by `kind` at position `at` (both drawn at random).
fn mutate(text: &str, kind: usize, at: usize, pick: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    if lines.is_empty() {
        return format!("{text}{}", REPLACEMENTS[pick % REPLACEMENTS.len()]);
    }
    let k = at % lines.len();
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    match kind % 6 {
        // A value replaced.
        0 => {
            if let Some((key, _)) = lines[k].split_once('=') {
                out[k] = format!("{key}= {}", REPLACEMENTS[pick % REPLACEMENTS.len()]);
            }
        }
        // A line deleted.
        1 => {
            out.remove(k);
        }
        // A line (or table header) duplicated.
        2 => out.insert(k, lines[k].to_string()),
        // Nesting far deeper than any scene.
        3 => out.insert(k, format!("deep = {}{}", "[".repeat(300), "]".repeat(300))),
        // The text cut anywhere.
        4 => {
            let cut = text
                .char_indices()
                .map(|(i, _)| i)
                .nth(at % text.chars().count())
                .unwrap_or(0);
            return text[..cut].to_string();
        }
        // A table repeated or opened where it does not belong.
        _ => out.insert(
            k,
            [
                "[domain]",
                "[[air_block]]",
                "[fluid]",
                "[[solid_block]]",
                "[surface]",
            ][pick % 5]
                .to_string(),
        ),
    }
    out.join("\n")
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 512,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("regressions"),
        )),
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_scenes_never_panic_and_fail_in_one_line(
        which in 0usize..2,
        mutations in proptest::collection::vec((0usize..6, 0usize..10_000, 0usize..100), 1..4),
    ) {
        let (name, original) = SCENES[which];
        let mut text = original.to_string();
        for (kind, at, pick) in mutations {
            text = mutate(&text, kind, at, pick);
        }
        match Scene::from_str(&text, name) {
            Ok(scene) => {
                // A valid scene must also say what it builds without panicking.
                let _ = scene.particle_counts();
            }
            Err(e) => {
                let message = e.to_string();
                prop_assert!(!message.contains('\n'), "{message}");
                prop_assert!(message.starts_with(name), "{message}");
            }
        }
    }
}

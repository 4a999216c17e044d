//! Scene files: every bad fixture in `tests/scenes/bad/` fails with the error its first line states
//! (`# expect: TEXT`), in one line that names the file; every example in `scenes/` is valid and runs
//! two steps (a smoke run of each example, as PySPH does).

use std::path::{Path, PathBuf};

use dewsph::run::{RunOptions, run_scene};
use dewsph::scene::{Scene, SceneError};

fn files(dir: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_bad_fixture_fails_with_its_stated_error() {
    let bad = files("tests/scenes/bad");
    assert!(
        bad.len() >= 15,
        "expected the bad fixtures, found {}",
        bad.len()
    );
    for path in bad {
        let text = std::fs::read_to_string(&path).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{}: first line must be `# expect: ...`", path.display()));
        let err =
            Scene::from_path(&path).expect_err(&format!("{} must be rejected", path.display()));
        let msg = err.to_string();
        assert!(
            msg.contains(expect),
            "{}:\n  got      {msg}\n  expected {expect}",
            path.display()
        );
        assert!(
            !msg.contains('\n'),
            "{}: error is not one line: {msg}",
            path.display()
        );
        assert!(
            msg.starts_with(&path.display().to_string()),
            "{}: error does not name the file: {msg}",
            path.display()
        );
    }
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let err = Scene::from_path(Path::new("no/such/scene.toml")).unwrap_err();
    assert!(matches!(err, SceneError::Io { .. }));
    assert!(
        err.to_string()
            .starts_with("no/such/scene.toml: cannot read scene")
    );
}

#[test]
fn every_example_scene_is_valid_and_runs_two_steps() {
    let examples = files("scenes");
    assert!(!examples.is_empty());
    for path in examples {
        let scene = Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
        let tmp = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
        let out = tmp.path().to_path_buf();
        let summary = run_scene(
            &scene,
            &RunOptions {
                out_dir: out.clone(),
                steps: Some(2),
                ..Default::default()
            },
            &mut |_, _| {},
        )
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(summary.steps, 2);
        assert!(out.join("frames/00000.vtu").exists() && out.join("frames/00002.vtu").exists());
    }
}

#[test]
fn the_embedded_default_scene_is_the_file_in_scenes() {
    let on_disk =
        Scene::from_path(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/mirror.toml"))
            .unwrap();
    let embedded = Scene::default_scene();
    assert_eq!(
        on_disk,
        Scene {
            name: on_disk.name.clone(),
            ..embedded
        }
    );
}

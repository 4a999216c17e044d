//! `docs/scenes.md` lists every key the scene parser accepts: each field of the serde types of
//! `src/scene/schema.rs` (whose names are the TOML keys; unknown keys are rejected, so this is the
//! whole language) and of the surface geometries in `src/surface/geometry.rs`.

fn field_names(source: &str) -> Vec<String> {
    let mut names = Vec::new();
    for line in source.lines() {
        let t = line.trim_start();
        // `pub(super) name: Type,` in the schema; `name: Type,` inside the geometry's variants.
        let t = t.strip_prefix("pub(super) ").unwrap_or(t);
        if let Some((name, rest)) = t.split_once(':')
            && !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
            && !rest.starts_with(':')
            && line.starts_with("    ")
            && (line.ends_with(',') || line.ends_with(">,"))
        {
            names.push(name.to_string());
        }
    }
    names
}

#[test]
fn every_scene_key_is_in_the_reference() {
    let doc = include_str!("../docs/scenes.md");
    let schema = include_str!("../src/scene/schema.rs");
    let geometry = include_str!("../src/surface/geometry.rs");
    let start = geometry
        .find("pub enum SurfaceFile")
        .expect("the geometry table's type");
    let end = start + geometry[start..].find("\n}\n").expect("its end");
    let mut keys = field_names(schema);
    keys.extend(field_names(&geometry[start..end]));
    assert!(keys.len() > 60, "only {} keys found: {keys:?}", keys.len());
    let missing: Vec<&String> = keys
        .iter()
        .filter(|k| !doc.contains(&format!("`{k}`")))
        .collect();
    assert!(missing.is_empty(), "docs/scenes.md lacks {missing:?}");
}

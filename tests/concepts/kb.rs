//! The knowledge base: the committed default kb/ is reproduced byte for byte by
//! `build_default_kb` with seed 1; newer versions and corrupt files are clear errors and the
//! files are left untouched.

use std::path::Path;

use mimesis::concepts::{
    build_default_kb, ActionSpace, ConceptError, DefaultKbParams, Knowledge, PerceptualSpace,
};
use mimesis::kb::KbError;

const FILES: [&str; 3] = ["concepts/color.json", "concepts/shape.json", "actions.json"];

#[test]
fn default_kb_is_reproduced_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    build_default_kb(&DefaultKbParams::new(1), dir.path()).unwrap();
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("kb");
    for f in FILES {
        let a = std::fs::read(dir.path().join(f)).unwrap();
        let b = std::fs::read(committed.join(f))
            .unwrap_or_else(|e| panic!("kb/{f}: {e} (run `mimesis kb build --seed 1 --kb kb`)"));
        assert!(a == b, "kb/{f} differs from `mimesis kb build --seed 1`; rebuild and commit it");
    }
    // Another seed gives another kb.
    let other = tempfile::tempdir().unwrap();
    build_default_kb(&DefaultKbParams::new(2), other.path()).unwrap();
    assert_ne!(
        std::fs::read(other.path().join(FILES[0])).unwrap(),
        std::fs::read(dir.path().join(FILES[0])).unwrap()
    );
}

#[test]
fn the_committed_kb_loads_and_answers_anchoring_questions() {
    let k = Knowledge::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("kb")).unwrap();
    assert_eq!(
        k.names("color").unwrap(),
        ["black", "blue", "green", "orange", "purple", "red", "white", "yellow"]
    );
    assert_eq!(k.names("shape").unwrap(), ["circle", "diamond", "ellipse", "rectangle", "square"]);
    assert!(k.has("color", "red") && !k.has("color", "cyan") && !k.has("taste", "red"));
    assert_eq!(k.domain_of("square"), Some("shape"));
    let g = k.grounding("color", "red").unwrap();
    assert_eq!(g.regions.len(), 1);
    assert_eq!(g.regions[0].cell.len(), 7);
    assert!(!g.points().is_empty());
    let o = mimesis::scene::SceneObject {
        id: "o1".into(),
        shape: mimesis::scene::Shape { a: 0.04, b: 0.039, m: 6.0 },
        pose: mimesis::scene::Pose { x: 0.3, y: 0.2, theta: 0.5 },
        color: mimesis::scene::Hsv { h: 1.0, s: 0.85, v: 0.85 },
    };
    let red = k.object_membership("color", "red", &o).unwrap();
    assert!(red.member && red.typicality > 0.5);
    assert!(!k.object_membership("color", "blue", &o).unwrap().member);
    assert!(k.object_membership("shape", "square", &o).unwrap().member);
    // Each region's prototype satisfies its own cell's half-spaces.
    for r in &g.regions {
        for h in &r.cell {
            let v: f64 = h.normal.iter().zip(&r.prototype).map(|(a, b)| a * b).sum();
            assert!(v <= h.offset, "prototype outside its cell against {}", h.against);
        }
    }
    assert!(k.actions.as_ref().unwrap().concepts.has("move_left"));
}

#[test]
fn newer_or_corrupt_files_are_errors_and_left_untouched() {
    let dir = tempfile::tempdir().unwrap();
    build_default_kb(&DefaultKbParams::new(1), dir.path()).unwrap();
    let color = dir.path().join("concepts/color.json");
    let text = std::fs::read_to_string(&color).unwrap();
    let newer = text.replacen("\"version\": 1", "\"version\": 2", 1);
    std::fs::write(&color, &newer).unwrap();
    let e = PerceptualSpace::load(dir.path()).unwrap_err();
    assert!(matches!(e, ConceptError::Kb(KbError::Version { found: 2, .. })), "{e}");
    assert_eq!(std::fs::read_to_string(&color).unwrap(), newer);
    let actions = ActionSpace::file(dir.path());
    std::fs::write(&actions, "{\"version\": 1, \"channels\": [").unwrap();
    let e = ActionSpace::load(dir.path()).unwrap_err();
    assert!(matches!(e, ConceptError::Kb(KbError::Corrupt { .. })), "{e}");
    // Well-formed JSON whose sizes disagree is corrupt too.
    let shape = dir.path().join("concepts/shape.json");
    let s = std::fs::read_to_string(&shape).unwrap();
    let v: serde_json::Value = serde_json::from_str(&s).unwrap();
    let mut v2 = v.clone();
    v2["concepts"][0]["prototype"] = serde_json::json!([1.0]);
    std::fs::write(&shape, serde_json::to_string(&v2).unwrap()).unwrap();
    std::fs::write(&color, &text).unwrap();
    let e = PerceptualSpace::load(dir.path()).unwrap_err();
    assert!(e.to_string().contains("dimensions"), "{e}");
}

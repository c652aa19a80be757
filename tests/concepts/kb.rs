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
        [
            "black", "blue", "brown", "green", "grey", "orange", "pink", "purple", "red", "white",
            "yellow"
        ]
    );
    assert_eq!(k.names("shape").unwrap(), ["circle", "diamond", "ellipse", "rectangle", "square"]);
    assert!(k.has("color", "red") && !k.has("color", "cyan") && !k.has("taste", "red"));
    assert_eq!(k.domain_of("square"), Some("shape"));
    let g = k.grounding("color", "red").unwrap();
    assert_eq!(g.regions.len(), 1);
    assert_eq!(g.regions[0].cell.len(), 10);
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

/// The default kb learns grey, pink and brown from people's colour names, every world
/// colour also as a camera shows it under other light (red and orange in shade as brown),
/// and the world's objects keep the names they had: on objects sampled from the world's classes (seeds no build uses) it
/// names as many right as a kb learned from the world alone, and colours a person names
/// grey, pink or brown get those names, a black under a cast or mirroring a window black, a
/// red in shade brown.
#[test]
fn people_colours_leave_the_world_names_as_they_were() {
    use mimesis::catalog::{COLORS, UNTRAINED_COLORS};
    use mimesis::concepts::{sample_objects, LabelledObject, PerceptionNoise, UNKNOWN};
    use mimesis::scene::{Hsv, Pose, SceneObject, Shape};
    let kb = PerceptualSpace::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("kb")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let world_only =
        DefaultKbParams { people_colors: false, camera_colors: false, ..DefaultKbParams::new(1) };
    build_default_kb(&world_only, dir.path()).unwrap();
    let world = PerceptualSpace::load(dir.path()).unwrap();
    let held = sample_objects(14, 4000, COLORS, &PerceptionNoise::default(), "h");
    let right = |k: &PerceptualSpace| {
        let named = |o: &&LabelledObject| {
            k.classify(&o.object).color.label() == o.color.as_deref().unwrap()
        };
        held.iter().filter(named).count()
    };
    let (with, without) = (right(&kb), right(&world));
    assert!(with >= without && with as f64 >= 0.995 * held.len() as f64, "{with} < {without}");
    // Named as by a kb learned from the world's palette alone, object by object, but where
    // that kb was wrong (the world's colours as a camera shows them widen its regions).
    let changed = held.iter().filter(|o| {
        kb.classify(&o.object).color.label() != world.classify(&o.object).color.label()
    });
    for o in changed {
        assert_eq!(kb.classify(&o.object).color.label(), o.color.as_deref().unwrap(), "{o:?}");
    }
    // Cyan stays unknown; magenta is what people call (hot) pink.
    let cyan = sample_objects(21, 1000, &UNTRAINED_COLORS[..1], &PerceptionNoise::default(), "u");
    assert!(cyan.iter().all(|o| kb.classify(&o.object).color.label() == UNKNOWN));
    let named = |h, s, v| {
        let o = SceneObject {
            id: "o".into(),
            shape: Shape { a: 0.03, b: 0.03, m: 2.0 },
            pose: Pose { x: 0.5, y: 0.4, theta: 0.0 },
            color: Hsv { h, s, v },
        };
        kb.classify(&o).color.label().to_string()
    };
    // The survey's own `grey`, `pink` (#ff81c0) and `brown` (#653700).
    assert_eq!(named(105.0, 0.027, 0.584), "grey");
    assert_eq!(named(330.0, 0.494, 1.0), "pink");
    assert_eq!(named(32.7, 1.0, 0.396), "brown");
    // Black in a photo: a blade against a back light (v 0.04, its noise s 0.3), a pencil
    // under a cyan cast; the world's own black and a black in no light are black still.
    assert_eq!(named(110.0, 0.3, 0.04), "black");
    assert_eq!(named(175.0, 0.23, 0.3), "black");
    assert_eq!(named(0.0, 0.0, 0.12), "black");
    assert_eq!(named(0.0, 0.0, 0.0), "black");
    // A glossy black cap mirroring a window (its nearest survey colour `charcoal grey`), and
    // the survey's `almost black` (#070d0d); its dark colours of other terms are no black
    // (`navy` #01153e, `dark green` #033500, `dark teal` #014d4e, `dark purple` #35063e).
    assert_eq!(named(186.0, 0.37, 0.28), "black");
    assert_eq!(named(180.0, 0.462, 0.051), "black");
    for (h, s, v) in [(220.3, 0.984, 0.243), (116.6, 1.0, 0.208), (180.8, 0.987, 0.306)] {
        assert_ne!(named(h, s, v), "black", "{h} {s} {v}");
    }
    assert_ne!(named(290.4, 0.903, 0.243), "black");
    // A white ball under a tint, and over-exposed; a dark red and a navy are no black.
    assert_eq!(named(124.0, 0.1, 0.95), "white");
    assert_eq!(named(0.0, 0.0, 1.0), "white");
    assert_ne!(named(0.0, 0.9, 0.35), "black");
    assert_ne!(named(230.0, 0.9, 0.35), "black");
    // A red or an orange in shade is brown, as the survey's dark browns are (`deep brown`
    // #410200), also when the light's cast turns it towards crimson (a chocolate sweet at
    // h 343–345°); the world's own red and orange keep their names.
    assert_eq!(named(1.85, 1.0, 0.255), "brown");
    assert_eq!(named(344.0, 0.6, 0.25), "brown");
    assert_eq!(named(0.0, 0.9, 0.35), "brown");
    assert_eq!(named(0.0, 0.85, 0.7), "red");
    assert_eq!(named(27.0, 0.9, 0.85), "orange");
}

//! Scenes for the page: where a scene comes from (a scene or observation JSON, an image with
//! its calibration, a demonstration, a simulated scene by seed) and what the page draws of it
//! — the image, and every object's fitted superellipse and every zone as outlines in table
//! metres and, with a calibration, in image pixels.

use std::path::Path;

use base64::engine::general_purpose::STANDARD as B64;
use base64::Engine;
use mimesis_core::scene::Calibration;
use mimesis_logic::Situation;
use serde::Deserialize;
use serde_json::{json, Value};

use crate::ApiError;

/// Points of each drawn outline.
pub const OUTLINE_POINTS: usize = 72;
/// Most objects a scene may have in a request (the page draws each; the engine's answers are
/// measured up to here).
pub const MAX_OBJECTS: usize = 200;

/// Where a scene comes from (`POST /api/scene`, tagged by `"source"`).
#[derive(Debug, Deserialize)]
#[serde(tag = "source", rename_all = "snake_case", deny_unknown_fields)]
pub enum SceneRequest {
    /// A scene JSON (docs/formats.md) or an observation JSON, as `mimesis query --scene`
    /// reads them.
    Json {
        /// The document.
        scene: Value,
    },
    /// An image of the table (PNG or JPEG, base64) with its camera's calibration JSON:
    /// perceived as `mimesis perceive` does.
    Image {
        /// The image file's bytes, base64.
        image: String,
        /// The calibration document.
        calibration: Value,
    },
    /// A demonstration: its video (base64, any container `mimesis learn` reads) and
    /// calibration; observed, the scene is its last key-frame's objects with its motions.
    Demo {
        /// The video file's bytes, base64.
        video: String,
        /// The file's extension (`avi`, `mp4`, `mkv`, `mov`); default `avi`.
        #[serde(default)]
        ext: Option<String>,
        /// The calibration document.
        calibration: Value,
    },
    /// A simulated scene as `mimesis world scene` makes it.
    Seed {
        /// The seed.
        seed: u64,
        /// Random objects besides the task's (default: 4 without a task, the demo's count
        /// for the seed with one).
        #[serde(default)]
        objects: Option<usize>,
        /// A task of the world whose roles the scene can fill (e.g. `place_next_to`).
        #[serde(default)]
        task: Option<String>,
    },
}

/// A scene as the page sees it: the situation, the image and calibration if any.
#[derive(Debug, Clone)]
pub struct SceneView {
    /// The situation (objects, zones, motions).
    pub situation: Situation,
    /// The image file's bytes and MIME type.
    pub image: Option<(Vec<u8>, &'static str)>,
    /// The camera's calibration.
    pub calibration: Option<Calibration>,
    /// Role → object id, for a simulated task scene.
    pub roles: Vec<(String, String)>,
}

/// Decodes base64 (standard alphabet, with or without a `data:…;base64,` prefix).
pub fn decode_b64(s: &str, field: &str) -> Result<Vec<u8>, ApiError> {
    let s = s.split_once(";base64,").map(|(_, d)| d).unwrap_or(s);
    B64.decode(s.trim()).map_err(|e| ApiError::bad(format!("{field}: not base64: {e}")))
}

/// Reads a calibration JSON value and checks it (at least 4 pairs, a homography).
pub fn calibration(v: Value) -> Result<Calibration, ApiError> {
    let c: Calibration =
        serde_json::from_value(v).map_err(|e| ApiError::bad(format!("calibration: {e}")))?;
    c.check().map_err(|e| ApiError::bad(format!("calibration: {e}")))?;
    Ok(c)
}

/// A situation from a scene or observation JSON value (field `field` of the request).
pub fn situation(v: &Value, field: &str) -> Result<Situation, ApiError> {
    let s = mimesis_imitation::input::situation_from_json(&v.to_string(), Path::new(field))
        .map_err(ApiError::bad)?;
    if s.scene.objects.len() > MAX_OBJECTS {
        return Err(ApiError::bad(format!(
            "{field}: {} objects, at most {MAX_OBJECTS}",
            s.scene.objects.len()
        )));
    }
    Ok(s)
}

fn mime_of(bytes: &[u8]) -> Option<(&'static str, &'static str)> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some(("image/png", "png"))
    } else if bytes.starts_with(&[0xff, 0xd8, 0xff]) {
        Some(("image/jpeg", "jpg"))
    } else {
        None
    }
}

fn temp() -> Result<tempfile::TempDir, ApiError> {
    tempfile::Builder::new()
        .prefix("mimesis-studio-")
        .tempdir()
        .map_err(|e| ApiError::internal(format!("cannot make a working directory: {e}")))
}

fn write(p: &Path, bytes: &[u8]) -> Result<(), ApiError> {
    std::fs::write(p, bytes)
        .map_err(|e| ApiError::internal(format!("cannot write {}: {e}", p.display())))
}

/// Builds the scene a request names. `knowledge` is needed to observe a demonstration.
pub fn load(
    req: SceneRequest,
    knowledge: Option<&mimesis_concepts::Knowledge>,
) -> Result<SceneView, ApiError> {
    match req {
        SceneRequest::Json { scene } => Ok(SceneView {
            situation: situation(&scene, "scene")?,
            image: None,
            calibration: None,
            roles: Vec::new(),
        }),
        SceneRequest::Image { image, calibration: c } => {
            let bytes = decode_b64(&image, "image")?;
            let (mime, ext) =
                mime_of(&bytes).ok_or_else(|| ApiError::bad("image: not a PNG or JPEG file"))?;
            let calib = calibration(c)?;
            let dir = temp()?;
            let img = dir.path().join(format!("scene.{ext}"));
            write(&img, &bytes)?;
            let cp = dir.path().join("calibration.json");
            write(&cp, serde_json::to_string(&calib).unwrap_or_default().as_bytes())?;
            let situation = mimesis_imitation::input::load_situation(&img, Some(&cp))
                .map_err(|e| ApiError::bad(format!("image: {e}")))?;
            Ok(SceneView {
                situation,
                image: Some((bytes, mime)),
                calibration: Some(calib),
                roles: Vec::new(),
            })
        }
        SceneRequest::Demo { video, ext, calibration: c } => {
            let bytes = decode_b64(&video, "video")?;
            let ext = ext.unwrap_or_else(|| "avi".into());
            if !["avi", "mp4", "mkv", "mov"].contains(&ext.as_str()) {
                return Err(ApiError::bad(format!("ext: {ext:?} is not avi, mp4, mkv or mov")));
            }
            let calib = calibration(c)?;
            let k = knowledge.ok_or_else(|| {
                ApiError::bad("observing a demonstration needs the kb's concepts (KB/concepts)")
            })?;
            let dir = temp()?;
            write(&dir.path().join(format!("demo.{ext}")), &bytes)?;
            write(
                &dir.path().join("calibration.json"),
                serde_json::to_string(&calib).unwrap_or_default().as_bytes(),
            )?;
            observe(dir.path(), k, calib)
        }
        SceneRequest::Seed { seed, objects, task } => seeded(seed, objects, task.as_deref()),
    }
}

#[cfg(feature = "vision")]
fn observe(
    dir: &Path,
    k: &mimesis_concepts::Knowledge,
    calib: Calibration,
) -> Result<SceneView, ApiError> {
    let obs = mimesis_imitation::observe::observe_demo(dir, k, false)
        .map_err(|e| ApiError::bad(format!("demonstration: {e}")))?;
    let text = serde_json::to_string(&obs).map_err(ApiError::internal)?;
    let mut situation =
        mimesis_imitation::input::situation_from_json(&text, Path::new("demonstration"))
            .map_err(ApiError::bad)?;
    situation.scene.zones = calib.zones.clone();
    Ok(SceneView { situation, image: None, calibration: Some(calib), roles: Vec::new() })
}

#[cfg(not(feature = "vision"))]
fn observe(
    _: &Path,
    _: &mimesis_concepts::Knowledge,
    _: Calibration,
) -> Result<SceneView, ApiError> {
    Err(ApiError::bad("observing a demonstration needs the `vision` feature (OpenCV)"))
}

fn seeded(seed: u64, objects: Option<usize>, task: Option<&str>) -> Result<SceneView, ApiError> {
    use mimesis_world as world;
    if objects.is_some_and(|n| n > 30) {
        return Err(ApiError::bad("objects: at most 30 in a simulated scene"));
    }
    let t = task.map(world::task).transpose().map_err(ApiError::bad)?;
    let g = match t {
        Some(t) => world::generate_task_scene(
            seed,
            objects.unwrap_or_else(|| world::demo::distractors_for_seed(seed)),
            Some((t, t.steps_for_seed(seed))),
        ),
        None => world::generate_scene(seed, objects.unwrap_or(4), None),
    }
    .map_err(ApiError::bad)?;
    let dir = temp()?;
    let image = render(&g, dir.path(), seed)?;
    let calib = Calibration::load(&dir.path().join("calibration.json"))
        .map_err(|e| ApiError::internal(format!("the world's calibration: {e}")))?;
    Ok(SceneView {
        situation: Situation { scene: g.scene.clone(), motions: Vec::new() },
        image,
        calibration: Some(calib),
        roles: g.roles.clone(),
    })
}

#[cfg(feature = "vision")]
fn render(
    g: &mimesis_world::GeneratedScene,
    dir: &Path,
    seed: u64,
) -> Result<Option<(Vec<u8>, &'static str)>, ApiError> {
    let png = mimesis_world::write_scene(g, dir, mimesis_world::Difficulty::Normal, seed)
        .map_err(|e| ApiError::internal(format!("rendering the scene: {e}")))?;
    let bytes = std::fs::read(&png).map_err(|e| ApiError::internal(format!("{e}")))?;
    Ok(Some((bytes, "image/png")))
}

#[cfg(not(feature = "vision"))]
fn render(
    g: &mimesis_world::GeneratedScene,
    dir: &Path,
    _: u64,
) -> Result<Option<(Vec<u8>, &'static str)>, ApiError> {
    mimesis_world::demo::write_scene_json_files(dir, &mimesis_world::Camera::standard(), &g.scene)
        .map_err(|e| ApiError::internal(format!("{e}")))?;
    Ok(None)
}

fn outline_json(table: &[[f64; 2]], calib: Option<&mimesis_core::geom::Homography>) -> Value {
    let image: Option<Vec<[f64; 2]>> =
        calib.map(|h| table.iter().filter_map(|p| h.apply(*p)).collect());
    json!({"table": table, "image": image})
}

impl SceneView {
    /// The scene document of `POST /api/scene` (docs/formats.md, "Studio").
    pub fn to_json(&self) -> Value {
        let h = self.calibration.as_ref().and_then(|c| c.table_to_image().ok());
        let objects: Vec<Value> = self
            .situation
            .scene
            .objects
            .iter()
            .map(|o| {
                let mut v = outline_json(&o.superellipse().outline(OUTLINE_POINTS), h.as_ref());
                v["object"] = json!(o.id);
                v["rgb"] = json!(o.color.to_rgb());
                v
            })
            .collect();
        let zones: Vec<Value> = self
            .situation
            .scene
            .zones
            .iter()
            .map(|z| {
                let (c, s) = (z.theta.cos(), z.theta.sin());
                let corners: Vec<[f64; 2]> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .iter()
                    .map(|(u, v)| {
                        let (u, v) = (u * z.w / 2.0, v * z.h / 2.0);
                        [z.x + c * u - s * v, z.y + s * u + c * v]
                    })
                    .collect();
                let mut v = outline_json(&corners, h.as_ref());
                v["zone"] = json!(z.id);
                v
            })
            .collect();
        let motions: Vec<Value> = self
            .situation
            .motions
            .iter()
            .map(|m| json!({"id": m.id, "from": m.from, "to": m.to}))
            .collect();
        json!({
            "version": 1,
            "scene": self.situation.scene,
            "motions": motions,
            "image": self.image.as_ref().map(|(b, mime)| format!("data:{mime};base64,{}", B64.encode(b))),
            "image_size": self.calibration.as_ref().map(|c| c.image_size),
            "calibration": self.calibration,
            "outlines": objects,
            "zones": zones,
            "roles": self.roles.iter().map(|(r, o)| json!({"role": r, "object": o})).collect::<Vec<_>>(),
        })
    }
}

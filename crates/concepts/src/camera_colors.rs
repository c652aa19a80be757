//! The world's colours as a camera sees them: the examples the default kb widens the world's
//! classes with, so that a black cap, a white ball or a bright green sweet in a photo keeps
//! the name a person gives it.
//!
//! The world renders each class within fixed ranges whatever the light (black a dark grey of
//! saturation ≤ 0.15, green at v 0.5–0.8); a camera measures the surface's reflectance times
//! the light's level and colour, plus noise. For a dark surface that changes hue and
//! saturation most: saturation is (max − min)/max of the channels, so a cast of the light or
//! two levels of noise on a pixel of value 0.05 make it 0.3 or more (the back-lit blades of a
//! photo measure s 0.23–0.33 at v 0.03–0.06). People still call these surfaces black, call
//! white a white surface under a tinted light, and green a green sweet under a lamp brighter
//! than the world's (v 0.97–0.99, s 0.97–0.98).
//!
//! [`CameraLight`] is that model: the surface's sRGB colour times a shading gain, times one
//! gain per channel (the light's cast), plus noise, quantised to 8 bits and read back as HSV.
//! Black is sampled from a back light to a bright lamp; every other class only as bright as
//! the world shows it or brighter ([`CAMERA_TERMS`]): a colour in shade is what people give
//! other names (a dark orange is brown, a white in shade grey), and the kb has those names.
//!
//! **Colours in shade that people name otherwise** ([`SHADE_TERMS`]): a red or an orange
//! surface in shade is brown to people — the survey's dark browns are those hues darker
//! (`deep brown` h 2°, v 0.25; `very dark brown` h 4°, v 0.11; `chocolate brown` h 23°,
//! v 0.25; `dark brown` h 31°, v 0.20), while its screen colours say nothing of the light's
//! cast on them. [`camera_shaded`] samples the world's red and orange under a light 0.2–0.5
//! of the world's, through the same camera, as examples of brown: a chocolate sweet whose
//! light's cast moves it to h 343–345° (s 0.52–0.65, v 0.21–0.28) is then brown, not
//! unknown or black.
//!
//! **A glossy black mirrors its surroundings** ([`camera_glossy`]): a lacquered cap or a
//! painted pencil reflects a few per cent of what is around it (a dielectric's Fresnel
//! reflectance is ≈ 4 % head-on, more at a slant), and that light has the colour of a window
//! or a wall, not of the black. It adds a dim colour of any hue to a black's dark grey, which
//! HSV's saturation (a ratio) makes large: a black cap mirroring a window measures h 186°,
//! s 0.37 at v 0.28 — in CIELAB the survey colour nearest it is `charcoal grey`, then
//! `charcoal` and `dark grey`, which people (and the kb) call black.

use rand::Rng;
use rand::SeedableRng;

use mimesis_core::catalog::{ColorClass, COLORS};
use mimesis_core::scene::{Hsv, Pose, SceneObject, Shape};

use super::objects::LabelledObject;

/// The colour classes [`camera_seen`] samples (all of the world's), each with the range of
/// the light's level on it against the world's (the shading gain on all channels): a black
/// surface from a back-lit blade (0.3) to a cap under a bright desk lamp (2.0); every other
/// class only as bright as the world shows it or brighter, up to a lamp 1.3× the world's, its
/// channels saturating at 1 (a colour in shade is what people call by another name: brown,
/// grey, and the kb has those).
pub const CAMERA_TERMS: [(&str, (f64, f64)); 8] = [
    ("black", (0.3, 2.0)),
    ("white", (1.0, 1.3)),
    ("red", (1.0, 1.3)),
    ("orange", (1.0, 1.3)),
    ("yellow", (1.0, 1.3)),
    ("green", (1.0, 1.3)),
    ("blue", (1.0, 1.3)),
    ("purple", (1.0, 1.3)),
];

/// The most a glossy black surface mirrors of what is around it, as a share of full scale per
/// channel (see [`camera_glossy`]).
pub const GLOSS_REFLECTION: f64 = 0.08;

/// Colour terms people give the world's classes in shade: the term, the world's classes it is
/// learned from, and the range of the light's level on them against the world's (see the
/// module doc). The upper bound keeps the world's own range (v ≥ 0.7 for red) clear of it.
pub const SHADE_TERMS: [(&str, &[&str], (f64, f64)); 1] =
    [("brown", &["red", "orange"], (0.2, 0.5))];

/// How a camera's light and sensor change a surface's colour (all uniform draws).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraLight {
    /// Half-width of each channel's relative gain (the light's cast, white balance error):
    /// each channel is multiplied by `1 ± cast`.
    pub cast: f64,
    /// Half-width of each channel's additive noise, in 8-bit levels.
    pub noise_levels: f64,
}

impl Default for CameraLight {
    /// A cast of ±20 % per channel (a photo's cast under mixed light), noise ±2 levels. (±25 %
    /// names a black cap under a cyan cast black, but a dark brown sweet black too.)
    fn default() -> Self {
        CameraLight { cast: 0.2, noise_levels: 2.0 }
    }
}

impl CameraLight {
    /// A surface colour as this camera might measure it under a light of level `shading`
    /// (a range of gains on all channels, drawn uniformly).
    pub fn measure(&self, surface: Hsv, shading: (f64, f64), rng: &mut impl Rng) -> Hsv {
        let g = rng.gen_range(shading.0..=shading.1);
        let rgb = surface.to_rgb().map(|c| {
            let cast = if self.cast > 0.0 { rng.gen_range(-self.cast..=self.cast) } else { 0.0 };
            let n = if self.noise_levels > 0.0 {
                rng.gen_range(-self.noise_levels..=self.noise_levels)
            } else {
                0.0
            };
            let level = (255.0 * c * g * (1.0 + cast) + n).round().clamp(0.0, 255.0);
            level / 255.0
        });
        Hsv::from_rgb(rgb)
    }
}

/// `per_class` objects of each of the world's colour classes ([`CAMERA_TERMS`]) as `light`
/// shows them, labelled in the colour domain only (their shape is unlabelled, so shape
/// concepts never see them; it is set to a unit circle only because an object has one). Ids
/// are `<id_prefix><n>`; the same seed gives the same objects.
pub fn camera_seen(
    seed: u64,
    per_class: usize,
    light: &CameraLight,
    id_prefix: &str,
) -> Vec<LabelledObject> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let classes: Vec<(&ColorClass, (f64, f64))> = CAMERA_TERMS
        .iter()
        .filter_map(|(t, g)| COLORS.iter().find(|c| c.name == *t).map(|c| (c, *g)))
        .collect();
    let mut out = Vec::with_capacity(per_class * classes.len());
    for i in 0..per_class * classes.len() {
        let (class, shading) = classes[i % classes.len()];
        let color = light.measure(class.sample(&mut rng), shading, &mut rng);
        out.push(colour_example(format!("{id_prefix}{}", i + 1), color, class.name));
    }
    out
}

/// `per_class` objects of each world class that [`SHADE_TERMS`] names otherwise in shade, as
/// `light` shows them under that shade, labelled with the shade's term in the colour domain
/// only (as [`camera_seen`]'s). Ids are `<id_prefix><n>`; the same seed gives the same
/// objects.
pub fn camera_shaded(
    seed: u64,
    per_class: usize,
    light: &CameraLight,
    id_prefix: &str,
) -> Vec<LabelledObject> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for (term, classes, shading) in SHADE_TERMS {
        for class in classes.iter().filter_map(|t| COLORS.iter().find(|c| c.name == *t)) {
            for _ in 0..per_class {
                let color = light.measure(class.sample(&mut rng), shading, &mut rng);
                out.push(colour_example(format!("{id_prefix}{}", out.len() + 1), color, term));
            }
        }
    }
    out
}

/// `count` objects of the world's black as `light` shows them (its shading range in
/// [`CAMERA_TERMS`]) with a reflection added: a colour of uniform hue and saturation at full
/// value, times a level drawn from `0..=GLOSS_REFLECTION` ([`GLOSS_REFLECTION`]), on every
/// channel before quantising to 8 bits; labelled black in the colour domain only. Ids are
/// `<id_prefix><n>`; the same seed gives the same objects.
pub fn camera_glossy(
    seed: u64,
    count: usize,
    light: &CameraLight,
    id_prefix: &str,
) -> Vec<LabelledObject> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let Some(black) = COLORS.iter().find(|c| c.name == "black") else { return Vec::new() };
    let shading = CAMERA_TERMS.iter().find(|(t, _)| *t == "black").map_or((1.0, 1.0), |t| t.1);
    (0..count)
        .map(|i| {
            let base = light.measure(black.sample(&mut rng), shading, &mut rng).to_rgb();
            let around =
                Hsv { h: rng.gen_range(0.0..360.0), s: rng.gen_range(0.0..=1.0), v: 1.0 }.to_rgb();
            let level = rng.gen_range(0.0..=GLOSS_REFLECTION);
            let rgb = [0, 1, 2]
                .map(|c| (255.0 * (base[c] + level * around[c])).round().clamp(0.0, 255.0) / 255.0);
            colour_example(format!("{id_prefix}{}", i + 1), Hsv::from_rgb(rgb), "black")
        })
        .collect()
}

/// An example of the colour term `term` in the colour domain only: its shape is unlabelled,
/// so shape concepts never see it (a unit circle only because an object has a shape).
fn colour_example(id: String, color: Hsv, term: &str) -> LabelledObject {
    LabelledObject {
        object: SceneObject {
            id,
            shape: Shape { a: 1.0, b: 1.0, m: 2.0 },
            pose: Pose { x: 0.0, y: 0.0, theta: 0.0 },
            color,
        },
        color: Some(term.to_string()),
        shape: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_light_change_keeps_the_surface_to_a_level() {
        let none = CameraLight { cast: 0.0, noise_levels: 0.0 };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let c = none.measure(Hsv { h: 0.0, s: 0.0, v: 0.5 }, (1.0, 1.0), &mut rng);
        assert!((c.v - 128.0 / 255.0).abs() < 1e-12 && c.s == 0.0);
    }

    #[test]
    fn dark_surfaces_gain_saturation_bright_ones_little_and_colours_only_brighten() {
        let o = camera_seen(1, 200, &CameraLight::default(), "c");
        assert_eq!(o.len(), 1600);
        assert!(o.iter().all(|x| x.shape.is_none() && x.color.is_some()));
        let of = |t: &'static str| o.iter().filter(move |x| x.color.as_deref() == Some(t));
        let max_s = |t: &'static str| of(t).map(|x| x.object.color.s).fold(0.0, f64::max);
        let min_v = |t: &'static str| of(t).map(|x| x.object.color.v).fold(1.0, f64::min);
        // Black: as dark as a back-lit blade, as saturated as a cap under a cast.
        assert!(min_v("black") < 0.04 && max_s("black") > 0.35, "{}", max_s("black"));
        // White: the cast's saturation only, never a colour (s ≤ (1.2 − 0.8)/1.2 + 0.08),
        // and never much darker than the world's white (0.9 × 0.8).
        assert!(max_s("white") < 0.42 && min_v("white") > 0.7, "{}", min_v("white"));
        // A colour under a brighter lamp: green up to a full channel and beyond the world's
        // saturation (0.9), as a bright green sweet; never darker than the world's green
        // (v 0.5) but for the cast (× 0.8).
        let max_v = |t: &'static str| of(t).map(|x| x.object.color.v).fold(0.0, f64::max);
        assert!(max_v("green") == 1.0 && max_s("green") > 0.92, "{}", max_s("green"));
        assert!(min_v("green") >= 0.5 * 0.8 - 0.01, "{}", min_v("green"));
        assert_eq!(o, camera_seen(1, 200, &CameraLight::default(), "c"));
        assert_eq!(o[0].object.id, "c1");
    }

    #[test]
    fn a_glossy_black_stays_dark_and_dim_whatever_it_mirrors() {
        let o = camera_glossy(3, 400, &CameraLight::default(), "g");
        assert_eq!(o.len(), 400);
        assert!(o.iter().all(|x| x.color.as_deref() == Some("black") && x.shape.is_none()));
        // Chroma (max − min of the channels) at most the reflection's and the cast's; value at
        // most the brightest black (0.18 × 2.0 × 1.2) plus the reflection.
        let chroma = |x: &LabelledObject| x.object.color.s * x.object.color.v;
        assert!(o.iter().all(|x| chroma(x) <= GLOSS_REFLECTION + 0.18 + 0.02));
        assert!(o.iter().all(|x| x.object.color.v <= 0.18 * 2.0 * 1.2 + GLOSS_REFLECTION + 0.01));
        // Some take a colour HSV calls strong (the cap's s 0.37: 31 of 400), of every hue.
        let strong = o.iter().filter(|x| x.object.color.s > 0.37).count();
        assert!(strong >= 20, "{strong}");
        let hues: std::collections::BTreeSet<u32> = o
            .iter()
            .filter(|x| x.object.color.s > 0.3)
            .map(|x| (x.object.color.h / 60.0) as u32)
            .collect();
        assert_eq!(hues.len(), 6, "{hues:?}");
        assert_eq!(o, camera_glossy(3, 400, &CameraLight::default(), "g"));
    }

    #[test]
    fn reds_and_oranges_in_shade_are_dark_warm_browns() {
        let o = camera_shaded(2, 100, &CameraLight::default(), "d");
        assert_eq!(o.len(), 200);
        assert!(o.iter().all(|x| x.color.as_deref() == Some("brown") && x.shape.is_none()));
        // As dark as the survey's dark browns (v 0.11–0.43), never as bright as the world's
        // red (v ≥ 0.7) or orange (0.85): 0.5 × 1.0 × the cast's 1.2 at most.
        let v: Vec<f64> = o.iter().map(|x| x.object.color.v).collect();
        assert!(v.iter().all(|v| (0.1..=0.61).contains(v)), "{v:?}");
        // Warm hues: the cast moves them up to ≈ 20° off the world's red (352–6°) and orange (22–32°).
        let warm = |h: f64| !(60.0..=330.0).contains(&h);
        assert!(o.iter().all(|x| warm(x.object.color.h)), "hues");
        assert_eq!(o[0].object.id, "d1");
        assert_eq!(o, camera_shaded(2, 100, &CameraLight::default(), "d"));
    }
}

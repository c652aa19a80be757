//! Figures of the Perceptual Space: its concept regions, their member points and prototypes,
//! and the objects of a scene (paper Fig. 3).

use std::path::Path;

use plotters::prelude::*;

use super::{color_coords, shape_coords, Knowledge, COLOR, SHAPE};
use mimesis_core::scene::SceneObject;
use mimesis_report::{register_font, PlotError};

/// RGB of an HSV colour (h in degrees, s and v in [0, 1]).
fn hsv_rgb(h: f64, s: f64, v: f64) -> RGBColor {
    let f = |u: f64| (u.clamp(0.0, 1.0) * 255.0).round() as u8;
    let [r, g, b] = mimesis_core::scene::Hsv { h, s, v }.to_rgb();
    RGBColor(f(r), f(g), f(b))
}

/// The colour a concept is drawn in: its prototype's colour in the colour domain (chroma
/// coordinates back to hue and saturation), a neutral blue-grey in the shape domain.
fn concept_rgb(domain: &str, prototype: &[f64]) -> RGBColor {
    if domain == COLOR && prototype.len() == 3 {
        let h = prototype[1].atan2(prototype[0]).to_degrees();
        let s = prototype[0].hypot(prototype[1]).min(1.0);
        hsv_rgb(h, s, prototype[2].clamp(0.15, 1.0))
    } else {
        RGBColor(70, 90, 130)
    }
}

/// The boundary of a 2-D ellipse `(x − p)ᵀ Σ⁻¹ (x − p) = r²` in the first two dimensions.
fn ellipse(p: &[f64], cov: &[Vec<f64>], r: f64) -> Vec<(f64, f64)> {
    let (a, b, d) = (cov[0][0], cov[0][1], cov[1][1]);
    // Cholesky of the 2×2 block: x = p + r L u, |u| = 1.
    let l11 = a.max(1e-18).sqrt();
    let l21 = b / l11;
    let l22 = (d - l21 * l21).max(1e-18).sqrt();
    (0..=72)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 72.0;
            let (u, v) = (t.cos(), t.sin());
            (p[0] + r * l11 * u, p[1] + r * (l21 * u + l22 * v))
        })
        .collect()
}

fn ranges(domain: &str) -> ((f64, f64), (f64, f64), &'static str) {
    if domain == COLOR {
        ((-1.05, 1.05), (-1.05, 1.05), "colour domain: chroma s·cos h, s·sin h")
    } else {
        ((-0.1, 1.0), (-0.2, 2.3), "shape domain: ln(a/b), ln m")
    }
}

/// Draws one domain (`color`: the chroma plane; `shape`: log aspect × log m) on `area`: every
/// concept's member points, region (the ellipsoid's section through the prototype) and
/// prototype — `highlight`, when given, drawn bold and the others faint — and the objects as
/// labelled crosses.
fn draw_domain<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    knowledge: &Knowledge,
    domain: &str,
    highlight: Option<&str>,
    objects: &[SceneObject],
    path: &Path,
) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError::new(path, e);
    let (xr, yr, title) = ranges(domain);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(|e| err(&e))?;
    chart.configure_mesh().draw().map_err(|e| err(&e))?;
    let names = knowledge.names(domain).map_err(|e| err(&e))?;
    for name in names {
        let g = knowledge.grounding(domain, name).map_err(|e| err(&e))?;
        let strong = highlight.map_or(true, |h| h == name);
        for r in &g.regions {
            let col = concept_rgb(domain, &r.prototype);
            let alpha = if strong { 0.45 } else { 0.12 };
            chart
                .draw_series(
                    r.members
                        .iter()
                        .map(|m| Circle::new((m.point[0], m.point[1]), 2, col.mix(alpha).filled())),
                )
                .map_err(|e| err(&e))?;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    ellipse(&r.prototype, &r.covariance, r.radius),
                    col.mix(if strong { 1.0 } else { 0.3 }).stroke_width(if strong {
                        2
                    } else {
                        1
                    }),
                )))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((r.prototype[0], r.prototype[1]))
                        + Circle::new((0, 0), 5, BLACK.filled())
                        + Text::new(name.to_string(), (7, -7), ("sans-serif", 15)),
                ))
                .map_err(|e| err(&e))?;
        }
    }
    let pts: Vec<(String, f64, f64)> = objects
        .iter()
        .map(|o| {
            let c = if domain == COLOR { color_coords(&o.color) } else { shape_coords(&o.shape) };
            (o.id.clone(), c[0], c[1])
        })
        .collect();
    chart
        .draw_series(pts.iter().map(|(id, x, y)| {
            EmptyElement::at((*x, *y))
                + Cross::new((0, 0), 6, BLACK.stroke_width(2))
                + Text::new(id.clone(), (6, 4), ("sans-serif", 13))
        }))
        .map_err(|e| err(&e))?;
    Ok(())
}

/// Draws the colour and the shape domain side by side with every concept and the objects of
/// `objects` (PNG, 1400×650 pixels).
pub fn perceptual_space_png(
    knowledge: &Knowledge,
    objects: &[SceneObject],
    path: &Path,
) -> Result<(), PlotError> {
    register_font();
    let err = |e: &dyn std::fmt::Display| PlotError::new(path, e);
    let root = BitMapBackend::new(path, (1400, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (left, right) = root.split_horizontally(700);
    draw_domain(&left, knowledge, COLOR, None, objects, path)?;
    draw_domain(&right, knowledge, SHAPE, None, objects, path)?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// Draws the region of `symbol` in its domain (`color` or `shape`), its member points and
/// prototype, the neighbouring concepts faintly, and the objects as crosses. PNG (700×650)
/// or, when `path` ends in `.svg`, SVG.
pub fn concept_png(
    knowledge: &Knowledge,
    domain: &str,
    symbol: &str,
    objects: &[SceneObject],
    path: &Path,
) -> Result<(), PlotError> {
    register_font();
    let err = |e: &dyn std::fmt::Display| PlotError::new(path, e);
    if path.extension().is_some_and(|e| e == "svg") {
        let root = SVGBackend::new(path, (700, 650)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        draw_domain(&root, knowledge, domain, Some(symbol), objects, path)?;
        root.present().map_err(|e| err(&e))?;
    } else {
        let root = BitMapBackend::new(path, (700, 650)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        draw_domain(&root, knowledge, domain, Some(symbol), objects, path)?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(())
}

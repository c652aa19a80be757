//! The paper's Fig. 2: the hand trajectory (x, y and θ against time) with the key-frames as
//! vertical lines, as a PNG drawn by plotters with the embedded DejaVu Sans font; optionally
//! with a demonstration's segmented steps as shaded, labelled bands.

use std::path::Path;

use plotters::prelude::*;

use super::observation::Observation;

pub use mimesis_report::PlotError;

/// One segmented step of a demonstration, drawn as a band over its frames.
#[derive(Debug, Clone, PartialEq)]
pub struct StepSpan {
    /// First frame of the step (the key-frame of the rest before its reach), video frames.
    pub from: usize,
    /// Last frame of the step (the key-frame of its release), video frames.
    pub to: usize,
    /// The label written at the top of the band, e.g. `1: ps3 → red_bin`.
    pub label: String,
}

/// Draws the trajectory plot to `path` (PNG, 1000×700 pixels).
pub fn trajectory_png(obs: &Observation, path: &Path) -> Result<(), PlotError> {
    trajectory_png_with_steps(obs, &[], path)
}

/// Draws the trajectory plot to `path` (PNG, 1000×700 pixels) with each of `steps` as a
/// shaded band over its frame span in every panel, labelled at the top of the first panel.
/// Spans outside the video are clipped to it; an empty `steps` draws [`trajectory_png`]'s
/// figure.
pub fn trajectory_png_with_steps(
    obs: &Observation,
    steps: &[StepSpan],
    path: &Path,
) -> Result<(), PlotError> {
    mimesis_report::register_font();
    draw(obs, steps, path).map_err(|e| PlotError::new(path, e))
}

/// Band fills, in turn (light, so the curves stay readable over them).
const BANDS: [RGBColor; 4] = [
    RGBColor(255, 224, 178),
    RGBColor(197, 225, 245),
    RGBColor(200, 230, 201),
    RGBColor(225, 210, 235),
];

fn draw(
    obs: &Observation,
    steps: &[StepSpan],
    path: &Path,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let areas = root.split_evenly((3, 1));
    let t_end = (obs.frames.max(2) - 1) as f64 / obs.fps;
    type Component = Box<dyn Fn(&super::HandSample) -> f64>;
    let series: [(&str, Component, RGBColor); 3] = [
        ("x (m)", Box::new(|h| h.x), RGBColor(31, 119, 180)),
        ("y (m)", Box::new(|h| h.y), RGBColor(214, 39, 40)),
        ("θ (rad)", Box::new(|h| h.theta), RGBColor(44, 160, 44)),
    ];
    for (k, (area, (label, f, colour))) in areas.iter().zip(series.iter()).enumerate() {
        let vals: Vec<f64> = obs.hand.iter().map(f).collect();
        let (lo, hi) =
            vals.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else {
            (lo.min(0.0) - 0.1, hi.max(0.0) + 0.1)
        };
        let pad = 0.05 * (hi - lo);
        // Room above the curves in the first panel for the steps' labels.
        let top = if k == 0 && !steps.is_empty() { hi + 5.0 * pad } else { hi + pad };
        let caption = match (k, steps.is_empty()) {
            (0, true) => "Hand trajectory and key-frames",
            (0, false) => "Hand trajectory, key-frames and the steps segmented",
            _ => "",
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 20))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t_end, (lo - pad)..top)?;
        chart
            .configure_mesh()
            .x_desc(if k == 2 { "time (s)" } else { "" })
            .y_desc(*label)
            .label_style(("sans-serif", 13))
            .draw()?;
        for (i, s) in steps.iter().enumerate() {
            let t0 = (s.from as f64 / obs.fps).clamp(0.0, t_end);
            let t1 = (s.to as f64 / obs.fps).clamp(0.0, t_end);
            if t1 <= t0 {
                continue;
            }
            let fill = BANDS[i % BANDS.len()];
            chart.draw_series([Rectangle::new(
                [(t0, lo - pad), (t1, top)],
                fill.mix(0.7).filled(),
            )])?;
            if k == 0 {
                chart.draw_series([Text::new(
                    s.label.clone(),
                    (t0 + 0.01 * t_end, top - 0.4 * pad),
                    ("sans-serif", 14).into_font().color(&BLACK),
                )])?;
            }
        }
        for &kf in &obs.keyframes {
            let t = kf as f64 / obs.fps;
            chart.draw_series(LineSeries::new([(t, lo - pad), (t, top)], BLACK.mix(0.5)))?;
        }
        chart.draw_series(LineSeries::new(
            obs.hand.iter().map(|h| (h.frame as f64 / obs.fps, f(h))),
            colour.stroke_width(2),
        ))?;
        chart.draw_series(obs.hand.iter().filter(|h| !h.visible).map(|h| {
            Circle::new((h.frame as f64 / obs.fps, f(h)), 2, RGBColor(120, 120, 120).filled())
        }))?;
    }
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::{HandSample, Timing};

    /// A synthetic observation: 300 frames at 30 fps, the hand sweeping to and fro.
    fn observation() -> Observation {
        let hand = (0..300)
            .map(|f| {
                let t = f as f64 / 30.0;
                HandSample {
                    frame: f,
                    x: 0.5 + 0.2 * (t * 0.9).sin(),
                    y: 0.4 + 0.1 * (t * 1.3).cos(),
                    theta: 0.3 * (t * 0.5).sin(),
                    visible: f % 37 != 0,
                }
            })
            .collect();
        let keyframes = vec![10, 80, 150, 220, 290];
        Observation {
            version: 1,
            fps: 30.0,
            frames: 300,
            hand,
            motions: Observation::motions_between(&keyframes),
            keyframes,
            objects_at_keyframes: Vec::new(),
            zones: Vec::new(),
            timing: Timing {
                frames_per_second: 0.0,
                seconds: 0.0,
                decode_seconds: 0.0,
                processing_frames_per_second: 0.0,
            },
            warnings: Vec::new(),
        }
    }

    fn png_size(p: &Path) -> (u32, u32) {
        let bytes = std::fs::read(p).unwrap();
        assert!(bytes.len() > 1000, "{} bytes", bytes.len());
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
        // IHDR: width and height, big-endian, at bytes 16..24.
        let be =
            |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
        (be(16), be(20))
    }

    #[test]
    fn the_plot_with_steps_is_a_png_and_differs_from_the_plain_one() {
        let dir = tempfile::tempdir().unwrap();
        let obs = observation();
        let plain = dir.path().join("plain.png");
        let banded = dir.path().join("steps.png");
        trajectory_png(&obs, &plain).unwrap();
        let steps = vec![
            StepSpan { from: 10, to: 150, label: "1: ps3 → red_bin".into() },
            StepSpan { from: 150, to: 290, label: "2: ps1 → next to ps3".into() },
            // Past the end of the video: clipped, not an error.
            StepSpan { from: 290, to: 400, label: "3: ps2 → blue_bin".into() },
        ];
        trajectory_png_with_steps(&obs, &steps, &banded).unwrap();
        assert_eq!(png_size(&plain), (1000, 700));
        assert_eq!(png_size(&banded), (1000, 700));
        assert_ne!(std::fs::read(&plain).unwrap(), std::fs::read(&banded).unwrap());
        // No steps: the same figure as the plain plot.
        let empty = dir.path().join("empty.png");
        trajectory_png_with_steps(&obs, &[], &empty).unwrap();
        assert_eq!(std::fs::read(&plain).unwrap(), std::fs::read(&empty).unwrap());
    }

    #[test]
    fn an_unwritable_path_is_an_error_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("no-such-dir").join("t.png");
        let e = trajectory_png_with_steps(&observation(), &[], &p).unwrap_err();
        assert_eq!(e.path, p);
    }
}

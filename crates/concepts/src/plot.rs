//! A figure of the Action Space (cf. the paper's Fig. 4): training points on the first two
//! coefficients coloured by primitive, the k-means prototypes, and the SOM grid.

use std::path::Path;

use plotters::prelude::*;

use super::{ActionSpace, ConceptError};

/// Draws `space` to a PNG file (800 × 600).
pub fn plot_action_space(space: &ActionSpace, path: &Path) -> Result<(), ConceptError> {
    mimesis_report::register_font();
    let err = |e: String| ConceptError::Plot { path: path.to_path_buf(), message: e };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| err(e.to_string()))?;
    }
    let pts: Vec<(usize, f64, f64)> = {
        let names = space.concepts.names();
        space
            .concepts
            .concepts
            .iter()
            .flat_map(|c| {
                let li = names.iter().position(|n| *n == c.name).unwrap_or(0);
                c.members.iter().map(move |m| (li, m.point[0], *m.point.get(1).unwrap_or(&0.0)))
            })
            .collect()
    };
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (_, x, y) in &pts {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (-1.0, 1.0, -1.0, 1.0);
    }
    let (mx, my) = (0.08 * (x1 - x0).max(1e-6), 0.08 * (y1 - y0).max(1e-6));
    let title = match &space.som {
        Some(s) => format!(
            "Action Space: {} primitives, {} regions; SOM QE {:.3}, TE {:.3}",
            space.concepts.names().len(),
            space.concepts.concepts.len(),
            s.quantization_error,
            s.topographic_error
        ),
        None => format!("Action Space: {} primitives", space.concepts.names().len()),
    };
    {
        let root = BitMapBackend::new(path, (800, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(48)
            .build_cartesian_2d((x0 - mx)..(x1 + mx), (y0 - my)..(y1 + my))
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("c1")
            .y_desc("c2")
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        if let Some(som) = &space.som {
            let node = |i: usize| (som.nodes[i][0], *som.nodes[i].get(1).unwrap_or(&0.0));
            let grey = RGBColor(170, 170, 170);
            for r in 0..som.height {
                for c in 0..som.width {
                    let i = r * som.width + c;
                    if c + 1 < som.width {
                        chart
                            .draw_series(LineSeries::new([node(i), node(i + 1)], grey))
                            .map_err(|e| err(e.to_string()))?;
                    }
                    if r + 1 < som.height {
                        chart
                            .draw_series(LineSeries::new([node(i), node(i + som.width)], grey))
                            .map_err(|e| err(e.to_string()))?;
                    }
                }
            }
        }
        let names = space.concepts.names();
        for (li, name) in names.iter().enumerate() {
            let colour = Palette99::pick(li).to_rgba();
            chart
                .draw_series(
                    pts.iter()
                        .filter(|p| p.0 == li)
                        .map(|(_, x, y)| Circle::new((*x, *y), 2, colour.filled())),
                )
                .map_err(|e| err(e.to_string()))?
                .label(name.to_string())
                .legend(move |(x, y)| Circle::new((x, y), 4, colour.filled()));
        }
        chart
            .draw_series(space.concepts.concepts.iter().map(|c| {
                Cross::new(
                    (c.prototype[0], *c.prototype.get(1).unwrap_or(&0.0)),
                    6,
                    BLACK.stroke_width(2),
                )
            }))
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 12))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok(())
}

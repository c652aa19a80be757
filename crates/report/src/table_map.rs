//! A figure of values over the table: a grid of cells seen from above (x along the table's
//! length to the right, y across it upwards, as the table frame), each coloured from red (0)
//! through yellow to green (1), with optional marked points.

use std::path::Path;

use plotters::prelude::*;

use super::{register_font, PlotError};
use mimesis_core::scene::{TABLE_LENGTH, TABLE_WIDTH};

/// What a table map shows.
#[derive(Debug, Clone, PartialEq)]
pub struct TableMap<'a> {
    /// The caption.
    pub title: &'a str,
    /// Cells along x.
    pub columns: usize,
    /// Cells along y.
    pub rows: usize,
    /// One value in [0, 1] per cell, row-major from the origin (`y` outer, `x` inner).
    pub values: &'a [f64],
    /// Points to mark, table frame (metres), each with its label (e.g. the arm's base).
    pub marks: &'a [((f64, f64), &'a str)],
}

/// Red at 0, yellow at ½, green at 1.
fn colour(v: f64) -> RGBColor {
    let v = v.clamp(0.0, 1.0);
    let (r, g) = if v < 0.5 { (1.0, 2.0 * v) } else { (2.0 * (1.0 - v), 1.0) };
    RGBColor((55.0 + 200.0 * r) as u8, (55.0 + 170.0 * g) as u8, 70)
}

/// Draws `map` to a PNG file (900 × 660), creating its directory.
pub fn draw_table_map(map: &TableMap<'_>, path: &Path) -> Result<(), PlotError> {
    register_font();
    let err = |e: &dyn std::fmt::Display| PlotError::new(path, e);
    if map.values.len() != map.columns * map.rows {
        return Err(err(&format!(
            "{} values for {} × {} cells",
            map.values.len(),
            map.columns,
            map.rows
        )));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| err(&e))?;
    }
    let marks = map.marks;
    let (mut x0, mut x1, mut y0, mut y1) = (0.0f64, TABLE_LENGTH, 0.0f64, TABLE_WIDTH);
    for ((x, y), _) in marks {
        (x0, x1, y0, y1) =
            (x0.min(*x - 0.05), x1.max(*x + 0.05), y0.min(*y - 0.05), y1.max(*y + 0.05));
    }
    let root = BitMapBackend::new(path, (900, 660)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(map.title, ("sans-serif", 18))
        .margin(14)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .disable_mesh()
        .draw()
        .map_err(|e| err(&e))?;
    let (w, h) = (TABLE_LENGTH / map.columns as f64, TABLE_WIDTH / map.rows as f64);
    let cells = (0..map.rows).flat_map(|r| {
        (0..map.columns).map(move |c| {
            let (x, y) = (c as f64 * w, r as f64 * h);
            Rectangle::new(
                [(x, y), (x + w, y + h)],
                colour(map.values[r * map.columns + c]).filled(),
            )
        })
    });
    chart.draw_series(cells).map_err(|e| err(&e))?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(0.0, 0.0), (TABLE_LENGTH, TABLE_WIDTH)],
            BLACK.stroke_width(2),
        )))
        .map_err(|e| err(&e))?;
    chart
        .draw_series(marks.iter().map(|((x, y), label)| {
            EmptyElement::at((*x, *y))
                + Circle::new((0, 0), 6, BLACK.filled())
                + Text::new(label.to_string(), (9, -6), ("sans-serif", 15))
        }))
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_run_red_yellow_green_and_a_map_is_drawn() {
        assert_eq!(colour(0.0), RGBColor(255, 55, 70));
        assert_eq!(colour(1.0), RGBColor(55, 225, 70));
        assert_eq!(colour(0.5), RGBColor(255, 225, 70));
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sub/map.png");
        let values: Vec<f64> = (0..12).map(|i| i as f64 / 11.0).collect();
        let map = TableMap {
            title: "t",
            columns: 4,
            rows: 3,
            values: &values,
            marks: &[((0.6, -0.2), "base")],
        };
        draw_table_map(&map, &p).unwrap();
        assert!(std::fs::metadata(&p).unwrap().len() > 1000);
        let bad = TableMap { values: &values[..5], ..map };
        assert!(draw_table_map(&bad, &p).unwrap_err().to_string().contains("5 values"));
    }
}

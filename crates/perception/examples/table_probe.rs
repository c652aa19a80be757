//! Probe: fits the photo table model to a whole image and writes what it takes for not-table
//! (white) beside the model's colour, with the share of the image on the surface.
//! `cargo run --release -p mimesis-perception --example table_probe -- IMAGE OUT.png`
use mimesis_perception::background::TableModel;
use opencv::core::{self, Mat, Scalar, Vector};
use opencv::prelude::*;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let img =
        mimesis_media::read_image(std::path::Path::new(&a[1]), mimesis_media::ImageMode::Color)
            .unwrap();
    let full =
        Mat::new_rows_cols_with_default(img.rows(), img.cols(), core::CV_8UC1, Scalar::all(255.0))
            .unwrap();
    let m = match TableModel::fit(&img, &full) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            return;
        }
    };
    eprintln!(
        "surface {:.1} %, grown {:.1} %, explained {:.1} %, luma σ {:.3}, chroma σ {:.4}",
        100.0 * m.surface_fraction,
        100.0 * m.grown_fraction,
        100.0 * m.explained_fraction,
        m.luma_sigma,
        m.chroma_sigma
    );
    let (unlike, _) = m.unlike(&img, &full).unwrap();
    let mut model = img.clone();
    let (w, h) = (img.cols() as usize, img.rows() as usize);
    let b = model.data_bytes_mut().unwrap();
    for y in 0..h {
        for x in 0..w {
            let c = m.at(x as f64, y as f64);
            for k in 0..3 {
                b[3 * (y * w + x) + k] = c[k].round().clamp(0.0, 255.0) as u8;
            }
        }
    }
    let mut grey = Mat::default();
    opencv::imgproc::cvt_color_def(&unlike, &mut grey, opencv::imgproc::COLOR_GRAY2BGR).unwrap();
    let mut out = Mat::default();
    let v: Vector<Mat> = [img, model, grey].into_iter().collect();
    core::hconcat(&v, &mut out).unwrap();
    mimesis_media::write_image(std::path::Path::new(&a[2]), &out).unwrap();
}

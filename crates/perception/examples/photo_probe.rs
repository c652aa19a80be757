//! Probe: perceives a photo and draws each object's fitted outline on it.
//! `cargo run --release -p mimesis-perception --example photo_probe -- IMAGE CALIB OUT.png`
use mimesis_perception::calibrate::view_from_calibration;
use opencv::core::{Point, Scalar, Vector};
use opencv::imgproc;
use opencv::prelude::*;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let calib = mimesis_core::scene::Calibration::load(std::path::Path::new(&a[2])).unwrap();
    let t0 = std::time::Instant::now();
    let (scene, warnings) =
        mimesis_perception::perceive_scene_report(std::path::Path::new(&a[1]), &calib).unwrap();
    eprintln!("perceive_scene_report: {:.3} s", t0.elapsed().as_secs_f64());
    let view = view_from_calibration(&calib).unwrap();
    let mut img =
        mimesis_media::read_image(std::path::Path::new(&a[1]), mimesis_media::ImageMode::Color)
            .unwrap();
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    for o in &scene.objects {
        let s = o.superellipse();
        let c = view.to_image([s.x, s.y]).unwrap();
        let pts: Vector<Point> = s
            .outline(128)
            .iter()
            .filter_map(|p| view.to_image(*p))
            .map(|p| Point::new(p[0].round() as i32, p[1].round() as i32))
            .collect();
        imgproc::polylines_def(
            &mut img,
            &Vector::<Vector<Point>>::from_iter([pts]),
            true,
            Scalar::new(255.0, 0.0, 255.0, 0.0),
        )
        .unwrap();
        let mpp = view.metres_per_pixel([s.x, s.y]);
        println!(
            "{} centre px ({:.1}, {:.1}) size px {:.0}x{:.0} m {:.2} hsv ({:.0}, {:.2}, {:.2})",
            o.id,
            c[0],
            c[1],
            2.0 * s.a / mpp,
            2.0 * s.b / mpp,
            s.m,
            o.color.h,
            o.color.s,
            o.color.v
        );
    }
    if let Some(out) = a.get(4) {
        // The photo mask, for looking at.
        let full = opencv::core::Mat::new_rows_cols_with_default(
            img.rows(),
            img.cols(),
            opencv::core::CV_8UC1,
            Scalar::all(255.0),
        )
        .unwrap();
        let frame =
            mimesis_media::read_image(std::path::Path::new(&a[1]), mimesis_media::ImageMode::Color)
                .unwrap();
        let t1 = std::time::Instant::now();
        let model = mimesis_perception::background::TableModel::fit(&frame, &full).unwrap();
        eprintln!("TableModel::fit: {:.3} s", t1.elapsed().as_secs_f64());
        // The table comparison alone, the background's hot loop: the mean of 10 runs.
        let t_unlike = std::time::Instant::now();
        for _ in 0..10 {
            std::hint::black_box(model.unlike(&frame, &full).unwrap());
        }
        eprintln!("TableModel::unlike: {:.1} ms", 1e2 * t_unlike.elapsed().as_secs_f64());
        let t2 = std::time::Instant::now();
        eprintln!(
            "model: luma σ {:.4} chroma σ {:.4} surface {:.2}",
            model.luma_sigma, model.chroma_sigma, model.surface_fraction
        );
        let m =
            mimesis_perception::photo::objects_mask(&frame, &full, &model, 80.0).unwrap().objects;
        eprintln!("objects_mask: {:.3} s", t2.elapsed().as_secs_f64());
        mimesis_media::write_image(std::path::Path::new(out), &m).unwrap();
    }
    mimesis_media::write_image(std::path::Path::new(&a[3]), &img).unwrap();
}

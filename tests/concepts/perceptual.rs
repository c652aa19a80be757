//! Perceptual concepts: accuracy on held-out objects with perception-like noise, untrained
//! colours come out unknown, hue wraps, shape is independent of size and orientation.

use mimesis::catalog::{COLORS, UNTRAINED_COLORS};
use mimesis::concepts::{
    catalog_training_set, color_coords, learn_perceptual, perceptual::color_domain, sample_objects,
    shape_coords, PerceptionNoise, UNKNOWN,
};
use mimesis::scene::{Hsv, Shape};

#[test]
fn held_out_objects_get_their_colour_and_shape() {
    let space = learn_perceptual(&catalog_training_set(1, 10)).unwrap();
    let mut worst: (f64, &str) = (1.0, "");
    for seed in [11u64, 12, 13] {
        let held = sample_objects(seed, 4000, COLORS, &PerceptionNoise::default(), "h");
        let (mut c_ok, mut s_ok) = (0, 0);
        for o in &held {
            let j = space.classify(&o.object);
            c_ok += (j.color.label() == o.color.as_deref().unwrap()) as usize;
            s_ok += (j.shape.label() == o.shape.as_deref().unwrap()) as usize;
        }
        let (c, s) = (c_ok as f64 / held.len() as f64, s_ok as f64 / held.len() as f64);
        println!("seed {seed}: colour {:.4}, shape {:.4}", c, s);
        if c < worst.0 {
            worst = (c, "colour");
        }
        if s < worst.0 {
            worst = (s, "shape");
        }
    }
    assert!(worst.0 >= 0.99, "{} accuracy {:.4} < 0.99", worst.1, worst.0);
}

#[test]
fn untrained_colours_are_unknown() {
    let space = learn_perceptual(&catalog_training_set(1, 10)).unwrap();
    let held = sample_objects(21, 2000, UNTRAINED_COLORS, &PerceptionNoise::default(), "u");
    let unknown =
        held.iter().filter(|o| space.classify(&o.object).color.label() == UNKNOWN).count();
    let rate = unknown as f64 / held.len() as f64;
    println!("untrained colours unknown: {rate:.4}");
    assert!(rate >= 0.99, "only {rate:.4} of cyan/magenta objects are unknown");
}

#[test]
fn hue_wraps_and_shape_ignores_size() {
    let d = color_domain();
    let a = color_coords(&Hsv { h: 359.0, s: 0.8, v: 0.8 });
    let b = color_coords(&Hsv { h: 1.0, s: 0.8, v: 0.8 });
    let c = color_coords(&Hsv { h: 5.0, s: 0.8, v: 0.8 });
    assert!(d.distance(&a, &b) < d.distance(&a, &c));
    assert!((d.distance(&a, &b) - 2.0 * 0.8 * 1f64.to_radians().sin()).abs() < 1e-12);
    // Greys: hue does not matter as saturation goes to 0.
    let g1 = color_coords(&Hsv { h: 0.0, s: 0.0, v: 0.5 });
    let g2 = color_coords(&Hsv { h: 180.0, s: 0.0, v: 0.5 });
    assert!(d.distance(&g1, &g2) < 1e-15);
    let s1 = shape_coords(&Shape { a: 0.06, b: 0.03, m: 4.0 });
    let s2 = shape_coords(&Shape { a: 0.02, b: 0.04, m: 4.0 });
    assert!(s1.iter().zip(&s2).all(|(x, y)| (x - y).abs() < 1e-12));
}

#[test]
fn concepts_learned_without_labels_match_the_classes() {
    use mimesis::concepts::learn_domain;
    let train = catalog_training_set(3, 10);
    let held = sample_objects(31, 2000, COLORS, &PerceptionNoise::default(), "h");
    for (domain, k) in [("color", 8), ("shape", 5)] {
        let set = learn_domain(domain, &train, Some((k, 1))).unwrap();
        let ok = held
            .iter()
            .filter(|o| {
                let (x, truth) = if domain == "color" {
                    (color_coords(&o.object.color), o.color.as_deref().unwrap())
                } else {
                    (shape_coords(&o.object.shape), o.shape.as_deref().unwrap())
                };
                set.classify(&x).unwrap().label() == truth
            })
            .count();
        let acc = ok as f64 / held.len() as f64;
        println!(
            "{domain} by k-means (k = {k}), named afterwards: {:?}, accuracy {acc:.4}",
            set.names()
        );
        assert!(acc >= 0.99, "{domain}: {acc:.4}");
    }
}

//! Touching objects, split: a blob of two objects of distinct colours (one just placed next
//! to another) is split by 2-means on its pixels' colours; in a photo, touching objects of
//! any colours are first split at the necks where they meet.

use opencv::core::{self, Mat, Point, Scalar, Vector};
use opencv::imgproc;
use opencv::prelude::*;

use super::colour::bgr_to_hsv;
use mimesis_core::scene::Hsv;

/// Whether two mean colours are different objects' rather than one object's body and its
/// darker rim or shading: hues 30° apart (both saturated), a saturated colour against a
/// grey, white or black one, or white against black. In a `photo` also a saturated colour
/// against another at less than half its value (a brown sweet against a red one): real
/// objects are shaded, but not by half over a whole part of their body, while the simulator's
/// rims are dark and would be read as such a part.
fn distinct_colours(p: &Hsv, q: &Hsv, photo: bool) -> bool {
    // A photo's dark pixels carry noise and the light's cast, not a colour: below a third of
    // full value their saturation is not trusted.
    let grey_if_dark = |c: &Hsv| if photo && c.v < 0.3 { Hsv { s: 0.0, ..*c } } else { *c };
    let (p, q) = (&grey_if_dark(p), &grey_if_dark(q));
    let d = (p.h - q.h).rem_euclid(360.0);
    let dh = d.min(360.0 - d);
    let (lo, hi) = if p.s < q.s { (p, q) } else { (q, p) };
    // Real objects' shading moves hue (a blue sweet goes purple on its dark side): a photo
    // asks for twice the hue difference.
    let hue_apart = if photo { 60.0 } else { 30.0 };
    (lo.s > 0.25 && dh > hue_apart)
        || (lo.s < 0.15 && hi.s > 0.4)
        || (hi.s < 0.15 && (p.v - q.v).abs() > 0.4)
        || (photo && lo.s > 0.4 && p.v.min(q.v) < 0.5 * p.v.max(q.v))
}

/// A blob of two touching objects of distinct colours, split: 2-means on the BGR colours of
/// its pixels; when the two means are [`distinct_colours`] and each part is at least 15 % of
/// the blob, the contours of each part (pixels nearer its mean, opened 3×3). `None`: one
/// object (or a split that does not hold). `photo`: see [`distinct_colours`]. `sample`: when
/// given (8-bit, the frame's size), the 2-means runs on the blob's pixels inside it only, and
/// every pixel of the blob then goes to the nearer mean — in a photo, the pixels that are
/// surely an object's (off the rim, where the table blends in, and off highlights, which look
/// like a white table), so that a red sweet's highlight is not read as a second object.
pub fn split_by_colour(
    frame: &Mat,
    mask: &Mat,
    contour: &Vector<Point>,
    photo: bool,
    sample: Option<&Mat>,
) -> opencv::Result<Option<Vec<Vector<Point>>>> {
    let r = imgproc::bounding_rect(contour)?;
    if r.width < 6 || r.height < 6 {
        return Ok(None);
    }
    let fill = filled(contour, r)?;
    let mut comp = Mat::default();
    core::bitwise_and_def(&fill, &Mat::roi(mask, r)?, &mut comp)?;
    let roi = Mat::roi(frame, r)?.try_clone()?;
    let (cb, pb) = (comp.data_bytes()?, roi.data_bytes()?);
    let all: Vec<usize> = (0..cb.len()).filter(|&i| cb[i] != 0).collect();
    let sampled = match sample {
        Some(m) => Some(Mat::roi(m, r)?.try_clone()?),
        None => None,
    };
    let idx: Vec<usize> = match &sampled {
        Some(m) => {
            let sb = m.data_bytes()?;
            all.iter().copied().filter(|&i| sb[i] != 0).collect()
        }
        None => all.clone(),
    };
    if idx.len() < 60 {
        return Ok(None);
    }
    let px = |i: usize| [pb[3 * i] as f64, pb[3 * i + 1] as f64, pb[3 * i + 2] as f64];
    let d2 = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
    // Seeds: the pixel farthest from the mean, then the one farthest from it.
    let mean = idx.iter().fold([0.0; 3], |m, &i| {
        let p = px(i);
        [m[0] + p[0], m[1] + p[1], m[2] + p[2]]
    });
    let mean = mean.map(|v| v / idx.len() as f64);
    let far = |from: [f64; 3]| {
        idx.iter().map(|&i| px(i)).max_by(|a, b| d2(*a, from).total_cmp(&d2(*b, from)))
    };
    let Some(c0) = far(mean) else { return Ok(None) };
    let Some(c1) = far(c0) else { return Ok(None) };
    let mut centres = [c0, c1];
    let mut side = vec![false; idx.len()];
    for _ in 0..8 {
        let mut sum = [[0.0; 3]; 2];
        let mut n = [0usize; 2];
        for (j, &i) in idx.iter().enumerate() {
            let p = px(i);
            let k = usize::from(d2(p, centres[1]) < d2(p, centres[0]));
            side[j] = k == 1;
            n[k] += 1;
            for c in 0..3 {
                sum[k][c] += p[c];
            }
        }
        if n[0] == 0 || n[1] == 0 {
            return Ok(None);
        }
        centres = [sum[0].map(|v| v / n[0] as f64), sum[1].map(|v| v / n[1] as f64)];
    }
    let n1 = side.iter().filter(|s| **s).count();
    let small = n1.min(idx.len() - n1) as f64 / idx.len() as f64;
    let hsv = centres.map(|c| bgr_to_hsv(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0));
    if small < 0.15 || !distinct_colours(&hsv[0], &hsv[1], photo) {
        return Ok(None);
    }
    // Every pixel of the blob to the nearer mean (without a sample, the 2-means' own last
    // assignment: all its pixels were in it).
    if sampled.is_some() {
        side = all.iter().map(|&i| d2(px(i), centres[1]) < d2(px(i), centres[0])).collect();
    }
    let mut out = Vec::new();
    let k3 = imgproc::get_structuring_element_def(imgproc::MORPH_ELLIPSE, core::Size::new(3, 3))?;
    for want in [false, true] {
        let mut m =
            Mat::new_rows_cols_with_default(r.height, r.width, core::CV_8UC1, Scalar::all(0.0))?;
        {
            let mb = m.data_bytes_mut()?;
            for (j, &i) in all.iter().enumerate() {
                if side[j] == want {
                    mb[i] = 255;
                }
            }
        }
        let mut opened = Mat::default();
        imgproc::morphology_ex_def(&m, &mut opened, imgproc::MORPH_OPEN, &k3)?;
        let mut cs: Vector<Vector<Point>> = Vector::new();
        imgproc::find_contours(
            &opened,
            &mut cs,
            imgproc::RETR_EXTERNAL,
            imgproc::CHAIN_APPROX_NONE,
            Point::new(r.x, r.y),
        )?;
        // The part's main piece (rim fragments of the other colour are left out).
        match largest(&cs) {
            Some(c) if imgproc::contour_area_def(&c)? >= 0.1 * all.len() as f64 => out.push(c),
            _ => return Ok(None),
        }
    }
    Ok(Some(out))
}

/// Touching objects of one colour, split where they meet: objects that touch meet at a point
/// or a short contact, so the blob has a neck much narrower than either body. Seeds are the
/// pieces of the blob deeper than half its greatest depth (distance to its outside); each
/// pixel goes to its nearest seed; two neighbouring parts stay apart only when the deepest
/// pixel on their shared boundary is under 0.4 of the shallower part's depth (a waisted
/// object's waist is wider than that), and each is at least 15 % of the largest part. `None`: one
/// object.
pub fn split_at_necks(
    mask: &Mat,
    contour: &Vector<Point>,
) -> opencv::Result<Option<Vec<Vector<Point>>>> {
    let r0 = imgproc::bounding_rect(contour)?;
    if r0.width < 8 || r0.height < 8 {
        return Ok(None);
    }
    // One pixel of background round the blob, so its depth is measured from every side.
    let r = core::Rect::new(r0.x - 1, r0.y - 1, r0.width + 2, r0.height + 2);
    let mut comp = filled(contour, r)?;
    {
        // Only the mask's pixels of the filled outline.
        let (mw, mh) = (mask.cols(), mask.rows());
        let mb = mask.data_bytes()?;
        let (cw, ch) = (r.width, r.height);
        let cb = comp.data_bytes_mut()?;
        for y in 0..ch {
            for x in 0..cw {
                let (u, v) = (x + r.x, y + r.y);
                let inside = u >= 0 && v >= 0 && u < mw && v < mh && mb[(v * mw + u) as usize] != 0;
                if !inside {
                    cb[(y * cw + x) as usize] = 0;
                }
            }
        }
    }
    let mut depth = Mat::default();
    imgproc::distance_transform_def(&comp, &mut depth, imgproc::DIST_L2, 5)?;
    let db = depth.data_typed::<f32>()?.to_vec();
    let deepest = db.iter().copied().fold(0.0f32, f32::max);
    if deepest < 3.0 {
        return Ok(None);
    }
    let mut seeds =
        Mat::new_rows_cols_with_default(r.height, r.width, core::CV_8UC1, Scalar::all(0.0))?;
    {
        let sb = seeds.data_bytes_mut()?;
        for (i, d) in db.iter().enumerate() {
            if *d > 0.5 * deepest {
                sb[i] = 255;
            }
        }
    }
    let mut seed_labels = Mat::default();
    let n = imgproc::connected_components(&seeds, &mut seed_labels, 8, core::CV_32S)?;
    if n < 3 {
        return Ok(None); // background + one seed
    }
    // Nearest seed of every pixel: the distance transform of the non-seed pixels, labelled
    // by the seed pixel it reaches.
    let mut not_seed = Mat::default();
    core::bitwise_not_def(&seeds, &mut not_seed)?;
    let (mut d2, mut nearest) = (Mat::default(), Mat::default());
    imgproc::distance_transform_with_labels(
        &not_seed,
        &mut d2,
        &mut nearest,
        imgproc::DIST_L2,
        5,
        imgproc::DIST_LABEL_PIXEL,
    )?;
    let sl = seed_labels.data_typed::<i32>()?;
    let nl = nearest.data_typed::<i32>()?;
    let cb = comp.data_bytes()?;
    let w = r.width as usize;
    // DIST_LABEL_PIXEL numbers the seed pixels in scan order: map each to its seed.
    let mut pixel_seed = vec![0i32; 1];
    pixel_seed.extend(sl.iter().copied().filter(|s| *s > 0));
    let ns = n as usize;
    let mut part = vec![0usize; cb.len()];
    let mut area = vec![0usize; ns];
    let mut peak = vec![0.0f32; ns];
    for i in 0..cb.len() {
        if cb[i] == 0 {
            continue;
        }
        let s = pixel_seed.get(nl[i] as usize).copied().unwrap_or(0) as usize;
        part[i] = s;
        area[s] += 1;
        peak[s] = peak[s].max(db[i]);
    }
    // Necks: the deepest pixel on each boundary between two parts.
    let mut neck = vec![vec![0.0f32; ns]; ns];
    for i in 0..cb.len() {
        let a = part[i];
        if a == 0 {
            continue;
        }
        for j in [i + 1, i + w] {
            if j < cb.len() && part[j] != 0 && part[j] != a {
                let b = part[j];
                let d = db[i].min(db[j]);
                neck[a][b] = neck[a][b].max(d);
                neck[b][a] = neck[a][b];
            }
        }
    }
    // Union of the parts whose neck is wide.
    let mut root: Vec<usize> = (0..ns).collect();
    fn find(root: &mut [usize], mut a: usize) -> usize {
        while root[a] != a {
            root[a] = root[root[a]];
            a = root[a];
        }
        a
    }
    for a in 1..ns {
        for b in a + 1..ns {
            if neck[a][b] > 0.0 && neck[a][b] >= 0.4 * peak[a].min(peak[b]) {
                let (ra, rb) = (find(&mut root, a), find(&mut root, b));
                root[ra] = rb;
            }
        }
    }
    let mut groups: Vec<usize> = (1..ns).map(|a| find(&mut root, a)).collect();
    groups.sort_unstable();
    groups.dedup();
    if groups.len() < 2 {
        return Ok(None);
    }
    // Each part at least 15 % of the largest: a split-off sliver is no object, while a
    // cluster of many alike (coins touching in a heap) has parts of 1/N each.
    let mut group_px = vec![0usize; ns];
    for &p in part.iter().filter(|p| **p != 0) {
        group_px[find(&mut root, p)] += 1;
    }
    let largest_part = group_px.iter().copied().max().unwrap_or(0);
    let mut out = Vec::new();
    for g in groups {
        let mut m =
            Mat::new_rows_cols_with_default(r.height, r.width, core::CV_8UC1, Scalar::all(0.0))?;
        let mut n_px = 0usize;
        {
            let mb = m.data_bytes_mut()?;
            for i in 0..cb.len() {
                if part[i] != 0 && find(&mut root, part[i]) == g {
                    mb[i] = 255;
                    n_px += 1;
                }
            }
        }
        if (n_px as f64) < 0.15 * largest_part as f64 {
            return Ok(None);
        }
        let mut cs: Vector<Vector<Point>> = Vector::new();
        imgproc::find_contours(
            &m,
            &mut cs,
            imgproc::RETR_EXTERNAL,
            imgproc::CHAIN_APPROX_NONE,
            Point::new(r.x, r.y),
        )?;
        match largest(&cs) {
            Some(c) => out.push(c),
            None => return Ok(None),
        }
    }
    Ok(Some(out))
}

/// The contour of largest area.
fn largest(cs: &Vector<Vector<Point>>) -> Option<Vector<Point>> {
    cs.iter().max_by(|a, b| {
        let (ia, ib) = (imgproc::contour_area_def(a), imgproc::contour_area_def(b));
        ia.unwrap_or(0.0).total_cmp(&ib.unwrap_or(0.0))
    })
}

/// The outline `contour` (image pixels) filled with 255 in a mask of the rectangle `r`, its
/// origin at `r`'s corner.
fn filled(contour: &Vector<Point>, r: core::Rect) -> opencv::Result<Mat> {
    let mut m =
        Mat::new_rows_cols_with_default(r.height, r.width, core::CV_8UC1, Scalar::all(0.0))?;
    let shifted: Vector<Point> = contour.iter().map(|p| Point::new(p.x - r.x, p.y - r.y)).collect();
    imgproc::fill_poly_def(
        &mut m,
        &Vector::<Vector<Point>>::from_iter([shifted]),
        Scalar::all(255.0),
    )?;
    Ok(m)
}

//! Touching objects, split: a blob of two objects of distinct colours (one just placed next
//! to another) is split by 2-means on its pixels' colours; in a photo, touching objects of
//! any colours are first split at the necks where they meet, and objects lying on or against
//! a larger one of another colour (a stone on a sheet's corner) are split off it where they
//! reach the table round it.

use opencv::core::{self, Mat, Point, Scalar, Vector};
use opencv::imgproc;
use opencv::prelude::*;

use super::colour::bgr_to_hsv;
use super::outline::{fill_outlines, mask_where, outer_outlines};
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

/// The 2-means of a blob's colours ([`two_means`]): its pixels, which mean each is nearer,
/// and the two means.
struct TwoMeans {
    /// The blob's bounding rectangle: the frame of the indices below.
    r: core::Rect,
    /// The blob's pixels: 255 inside its outline and the mask (8-bit, `r`'s size).
    comp: Mat,
    /// Indices (in `r`) of the blob's pixels.
    all: Vec<usize>,
    /// Per pixel of `all`: nearer the second mean.
    side: Vec<bool>,
    /// The two means.
    hsv: [Hsv; 2],
    /// Share of the smaller cluster over the pixels the means were computed on.
    small: f64,
}

/// 2-means on the BGR colours of a blob's pixels (inside `contour` and `mask`), on the pixels
/// inside `sample` only when given (8-bit, the frame's size), and then every pixel of the blob
/// to the nearer mean. `None` when the blob is too small to say (under 60 pixels sampled).
fn two_means(
    frame: &Mat,
    mask: &Mat,
    contour: &Vector<Point>,
    sample: Option<&Mat>,
) -> opencv::Result<Option<TwoMeans>> {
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
    // Every pixel of the blob to the nearer mean (without a sample, the 2-means' own last
    // assignment: all its pixels were in it).
    if sampled.is_some() {
        side = all.iter().map(|&i| d2(px(i), centres[1]) < d2(px(i), centres[0])).collect();
    }
    Ok(Some(TwoMeans { r, comp, all, side, hsv, small }))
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
    let Some(TwoMeans { r, all, side, hsv, small, .. }) = two_means(frame, mask, contour, sample)?
    else {
        return Ok(None);
    };
    if small < 0.15 || !distinct_colours(&hsv[0], &hsv[1], photo) {
        return Ok(None);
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
        let cs = outer_outlines(&opened, Point::new(r.x, r.y))?;
        // The part's main piece (rim fragments of the other colour are left out).
        match largest(&cs) {
            Some(c) if imgproc::contour_area_def(&c)? >= 0.1 * all.len() as f64 => out.push(c),
            _ => return Ok(None),
        }
    }
    Ok(Some(out))
}

/// Least thickness of an object split off at a larger one's rim ([`split_off_at_rim`]),
/// pixels: what an opening of this diameter leaves. A shaded rim, a highlight along an
/// object's edge or the dark base of a box behind is thinner.
const RIM_OBJECT_PX: i32 = 11;

/// Least share of the outline of a piece of the smaller colour that borders what is outside
/// the blob (the table) for it to lie on or against the larger object: a print or a label on
/// it borders none of it.
const RIM_OBJECT_OUTSIDE: f64 = 0.2;

/// How much deeper (its greatest distance to its outside) the larger object must be than what
/// is split off at its rim: an object lies on or against a larger one, not at the end of one
/// as thick as itself.
const RIM_DEPTH_RATIO: f32 = 2.0;

/// The greatest distance of a mask's pixels to its outside (beyond its frame too), pixels.
fn deepest(mask: &Mat) -> opencv::Result<f32> {
    let mut padded = Mat::default();
    core::copy_make_border(mask, &mut padded, 1, 1, 1, 1, core::BORDER_CONSTANT, Scalar::all(0.0))?;
    let mut depth = Mat::default();
    imgproc::distance_transform_def(&padded, &mut depth, imgproc::DIST_L2, 5)?;
    Ok(depth.data_typed::<f32>()?.iter().copied().fold(0.0f32, f32::max))
}

/// Objects lying on or against a larger one of another colour (a stone on a sheet's corner,
/// a figure against its edge), split off it. Of the blob's two colours (2-means on `sample`,
/// [`distinct_colours`] as in a photo), the pieces of the smaller colour that reach the table
/// round the blob ([`RIM_OBJECT_OUTSIDE`] of their outline or more) are not the larger
/// object's, and what of them is an object in size ([`RIM_OBJECT_PX`] thick, `min_area_px`
/// pixels) is an object of its own; the pieces the larger colour encloses are its prints,
/// labels and highlights and stay part of it. The larger part must be at least twice the
/// objects split off in area and [`RIM_DEPTH_RATIO`] times as deep. The contours of the larger part and of the objects split off, or `None`
/// when none is.
pub fn split_off_at_rim(
    frame: &Mat,
    mask: &Mat,
    contour: &Vector<Point>,
    sample: Option<&Mat>,
    min_area_px: f64,
) -> opencv::Result<Option<Vec<Vector<Point>>>> {
    let Some(t) = two_means(frame, mask, contour, sample)? else { return Ok(None) };
    if !distinct_colours(&t.hsv[0], &t.hsv[1], true) {
        return Ok(None);
    }
    let n1 = t.side.iter().filter(|s| **s).count();
    let minor = 2 * n1 < t.side.len();
    let (r, rw, rh) = (t.r, t.r.width as usize, t.r.height as usize);
    let blank =
        || Mat::new_rows_cols_with_default(r.height, r.width, core::CV_8UC1, Scalar::all(0.0));
    let mut m = blank()?;
    {
        let mb = m.data_bytes_mut()?;
        for (j, &i) in t.all.iter().enumerate() {
            if t.side[j] == minor {
                mb[i] = 255;
            }
        }
    }
    let disc = |d: i32| {
        imgproc::get_structuring_element_def(imgproc::MORPH_ELLIPSE, core::Size::new(d, d))
    };
    let mut opened = Mat::default();
    imgproc::morphology_ex_def(&m, &mut opened, imgproc::MORPH_OPEN, &disc(3)?)?;
    let mut labels = Mat::default();
    let n = imgproc::connected_components(&opened, &mut labels, 8, core::CV_32S)? as usize;
    if n < 2 {
        return Ok(None);
    }
    let (lb, cb) = (labels.data_typed::<i32>()?, t.comp.data_bytes()?);
    let (fw, fh) = (frame.cols() as i64, frame.rows() as i64);
    // Per piece: its outline's pixels, and those of them within 2 px of a pixel of the image
    // outside the blob.
    let (mut rim, mut outside) = (vec![0usize; n], vec![0usize; n]);
    for y in 0..rh as i64 {
        for x in 0..rw as i64 {
            let k = lb[y as usize * rw + x as usize];
            if k == 0 {
                continue;
            }
            let in_roi = |u: i64, v: i64| u >= 0 && v >= 0 && u < rw as i64 && v < rh as i64;
            let on_outline = [(-1, 0), (1, 0), (0, -1), (0, 1)].iter().any(|(dx, dy)| {
                let (u, v) = (x + dx, y + dy);
                !in_roi(u, v) || lb[v as usize * rw + u as usize] != k
            });
            if !on_outline {
                continue;
            }
            rim[k as usize] += 1;
            let beyond = (-2..=2i64).any(|dy| {
                (-2..=2i64).any(|dx| {
                    let (u, v) = (x + dx, y + dy);
                    let (gx, gy) = (u + r.x as i64, v + r.y as i64);
                    let in_image = gx >= 0 && gy >= 0 && gx < fw && gy < fh;
                    in_image && (!in_roi(u, v) || cb[v as usize * rw + u as usize] == 0)
                })
            });
            outside[k as usize] += usize::from(beyond);
        }
    }
    let reaching: Vec<bool> = (0..n)
        .map(|k| k > 0 && outside[k] as f64 >= RIM_OBJECT_OUTSIDE * rim[k].max(1) as f64)
        .collect();
    // What of each reaching piece is an object in size: its body, what an opening by a disc
    // half as wide as the piece's deepest inscribed disc (and at least [`RIM_OBJECT_PX`])
    // leaves; the thin stretches it reaches out along (the dark base of a box behind it, a
    // shaded rim) are not.
    let (mut out, mut split_depth) = (Vec::new(), 0.0f32);
    for k in (1..n).filter(|&k| reaching[k]) {
        let mut piece = mask_where(r.height, r.width, |i| lb[i] as usize == k)?;
        // Its holes filled: a stone's pale spots, a figure's white parts.
        let outer = outer_outlines(&piece, Point::new(0, 0))?;
        fill_outlines(&mut piece, &outer)?;
        let deepest = deepest(&piece)?;
        let d = RIM_OBJECT_PX.max(deepest as i32 | 1);
        let mut body = Mat::default();
        imgproc::morphology_ex_def(&piece, &mut body, imgproc::MORPH_OPEN, &disc(d)?)?;
        let cs = outer_outlines(&body, Point::new(r.x, r.y))?;
        for c in cs.iter() {
            if imgproc::contour_area_def(&c)? >= min_area_px {
                out.push(c);
                split_depth = split_depth.max(deepest);
            }
        }
    }
    if out.is_empty() {
        return Ok(None);
    }
    // The larger object: the blob without the reaching pieces.
    let rest = mask_where(r.height, r.width, |i| cb[i] != 0 && !reaching[lb[i] as usize])?;
    let mut rest_open = Mat::default();
    imgproc::morphology_ex_def(&rest, &mut rest_open, imgproc::MORPH_OPEN, &disc(3)?)?;
    let cs = outer_outlines(&rest_open, Point::new(r.x, r.y))?;
    // It is the larger: twice what lies on or against it in area, and deeper by
    // [`RIM_DEPTH_RATIO`] (a pencil's ferrule is as thick as its body, no object lying
    // against it).
    let mut split_area = 0.0;
    for c in &out {
        split_area += imgproc::contour_area_def(c)?;
    }
    let rest_depth = deepest(&rest_open)?;
    match largest(&cs) {
        Some(c)
            if imgproc::contour_area_def(&c)? >= min_area_px.max(2.0 * split_area)
                && rest_depth >= RIM_DEPTH_RATIO * split_depth =>
        {
            out.insert(0, c)
        }
        _ => return Ok(None),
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
        let cs = outer_outlines(&m, Point::new(r.x, r.y))?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use opencv::core::Rect;

    /// A white sheet (260 × 180 px) with two black prints inside it and a dark purple disc
    /// lying over its right edge, all in one blob; and the blob's mask.
    fn sheet_with_a_stone() -> (Mat, Mat, Vector<Point>) {
        let (w, h) = (400, 300);
        let mut img =
            Mat::new_rows_cols_with_default(h, w, core::CV_8UC3, Scalar::all(150.0)).unwrap();
        let white = Scalar::new(235.0, 240.0, 240.0, 0.0);
        imgproc::rectangle(&mut img, Rect::new(40, 50, 260, 180), white, imgproc::FILLED, 8, 0)
            .unwrap();
        for x in [70, 140] {
            let print = Rect::new(x, 120, 30, 30);
            imgproc::rectangle(&mut img, print, Scalar::all(20.0), imgproc::FILLED, 8, 0).unwrap();
        }
        let stone = Scalar::new(90.0, 60.0, 80.0, 0.0);
        imgproc::circle(&mut img, Point::new(300, 140), 35, stone, imgproc::FILLED, 8, 0).unwrap();
        let mut mask =
            Mat::new_rows_cols_with_default(h, w, core::CV_8UC1, Scalar::all(0.0)).unwrap();
        imgproc::rectangle(&mut mask, Rect::new(40, 50, 261, 181), Scalar::all(255.0), -1, 8, 0)
            .unwrap();
        imgproc::circle(&mut mask, Point::new(300, 140), 35, Scalar::all(255.0), -1, 8, 0).unwrap();
        let cs = outer_outlines(&mask, Point::new(0, 0)).unwrap();
        (img, mask, cs.get(0).unwrap())
    }

    #[test]
    fn a_stone_over_a_sheets_edge_is_split_off_and_the_sheets_prints_stay_on_it() {
        let (img, mask, c) = sheet_with_a_stone();
        let parts = split_off_at_rim(&img, &mask, &c, None, 80.0).unwrap().expect("a split");
        assert_eq!(parts.len(), 2, "the sheet and the stone, not the prints");
        let box_of = |c: &Vector<Point>| imgproc::bounding_rect(c).unwrap();
        let (sheet, stone) = (box_of(&parts[0]), box_of(&parts[1]));
        // The sheet keeps its prints (its outline spans them) and loses the stone.
        assert!(sheet.x <= 41 && sheet.x + sheet.width >= 260, "{sheet:?}");
        let at_stone = Point::new(300, 140).to::<f32>().unwrap();
        assert!(imgproc::point_polygon_test(&parts[0], at_stone, false).unwrap() < 0.0);
        // The stone whole: its disc spans 265–335 × 105–175.
        assert!(
            (stone.x - 265).abs() <= 3 && (stone.x + stone.width - 335).abs() <= 3,
            "{stone:?}"
        );
        assert!(
            (stone.y - 105).abs() <= 3 && (stone.y + stone.height - 175).abs() <= 3,
            "{stone:?}"
        );
    }

    #[test]
    fn a_pencils_end_as_thick_as_its_body_is_no_object_lying_against_it() {
        let (w, h) = (320, 120);
        let mut img =
            Mat::new_rows_cols_with_default(h, w, core::CV_8UC3, Scalar::all(150.0)).unwrap();
        // A black body 240 × 16 px and a white ferrule 24 px long at its end.
        imgproc::rectangle(&mut img, Rect::new(40, 50, 240, 16), Scalar::all(30.0), -1, 8, 0)
            .unwrap();
        imgproc::rectangle(&mut img, Rect::new(16, 50, 24, 16), Scalar::all(240.0), -1, 8, 0)
            .unwrap();
        let mut mask =
            Mat::new_rows_cols_with_default(h, w, core::CV_8UC1, Scalar::all(0.0)).unwrap();
        imgproc::rectangle(&mut mask, Rect::new(16, 50, 264, 16), Scalar::all(255.0), -1, 8, 0)
            .unwrap();
        let cs = outer_outlines(&mask, Point::new(0, 0)).unwrap();
        let c = cs.get(0).unwrap();
        assert!(split_off_at_rim(&img, &mask, &c, None, 80.0).unwrap().is_none());
    }
}

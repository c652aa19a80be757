//! Key-frames from the hand trajectory (paper §2.1.1, Fig. 2): a zero-phase low-pass filter,
//! the speed, and zero-velocity detection within a threshold. One key-frame per rest, its
//! middle frame (docs/formats.md): a rest is a stretch where the hand is still (start, grasp,
//! release, end) or the speed dips to zero where a motion changes direction.
//!
//! The filter is a 2nd-order Butterworth low-pass run forwards and backwards (filtfilt, with
//! odd reflection at the ends as in SciPy), so rests do not shift in time. Pure Rust.

/// Parameters of key-frame detection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyframeParams {
    /// Cut-off of the low-pass filter, Hz.
    pub cutoff_hz: f64,
    /// A frame is at rest when the filtered speed is below this, m/s.
    pub rest_speed: f64,
    /// Shortest rest kept, frames (shorter still stretches are taken only as dips, below).
    pub min_rest_frames: usize,
    /// A dip of the speed (a local minimum) below this, m/s, between two motions that each
    /// reach [`KeyframeParams::dip_prominence`] times its value, is a stop of zero length.
    pub dip_speed: f64,
    /// See [`KeyframeParams::dip_speed`].
    pub dip_prominence: f64,
    /// Rests separated by fewer frames than this are one rest.
    pub merge_gap: usize,
    /// A rest's frames are those whose filtered position lies within this distance of the
    /// rest's mean position, metres: the slow tail of an approach (a correction after an
    /// overshoot) still moves the hand by millimetres, a resting hand only trembles.
    pub still_radius: f64,
    /// Rest boundaries are extrapolated from frames this far from the rest, metres (lower
    /// bound; 0 turns the extrapolation off) …
    pub extrapolate_lo: f64,
    /// … up to this far.
    pub extrapolate_hi: f64,
    /// The extrapolated boundary stays within this many frames of the still stretch's.
    pub extrapolate_max_shift: usize,
    /// Two rests are one when the smoothed hand stays within this distance of the first
    /// one's mean position from its start to the second one's end, metres: a lossy codec
    /// makes a resting hand's measured position drift by millimetres as the fingers close,
    /// a motion between two key-frames moves it by centimetres.
    pub merge_radius: f64,
    /// The still stretch may trim a rest found by speed by at most this many frames at each
    /// end: an approach's slow tail is a few frames long, a trim beyond that is a lossy
    /// codec's drift of the measured hand, and the speed's boundary is kept.
    pub still_max_trim: usize,
}

impl Default for KeyframeParams {
    fn default() -> Self {
        KeyframeParams {
            cutoff_hz: 4.0,
            rest_speed: 0.02,
            min_rest_frames: 3,
            dip_speed: 0.08,
            dip_prominence: 4.0,
            merge_gap: 2,
            still_radius: 0.0007,
            extrapolate_lo: 0.002,
            extrapolate_hi: 0.025,
            extrapolate_max_shift: 8,
            merge_radius: 0.004,
            still_max_trim: 8,
        }
    }
}

/// A rest of the hand: frames `start..=end`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rest {
    /// First frame.
    pub start: usize,
    /// Last frame.
    pub end: usize,
}

impl Rest {
    /// The key-frame of this rest: its middle frame.
    pub fn middle(&self) -> usize {
        (self.start + self.end) / 2
    }
}

/// What key-frame detection found, with its intermediate signals (for plots).
#[derive(Debug, Clone, PartialEq)]
pub struct Keyframes {
    /// Filtered positions, metres (table frame).
    pub smoothed: Vec<[f64; 2]>,
    /// Filtered speed, m/s.
    pub speed: Vec<f64>,
    /// The rests, in time order.
    pub rests: Vec<Rest>,
    /// One key-frame per rest (its middle), increasing.
    pub frames: Vec<usize>,
}

/// Second-order Butterworth low-pass coefficients `(b, a)` for cut-off `fc` at rate `fs`
/// (bilinear transform with pre-warping).
fn butter2(fc: f64, fs: f64) -> ([f64; 3], [f64; 3]) {
    let k = (std::f64::consts::PI * (fc / fs).min(0.49)).tan();
    let q = std::f64::consts::SQRT_2;
    let norm = 1.0 / (1.0 + q * k + k * k);
    let b0 = k * k * norm;
    ([b0, 2.0 * b0, b0], [1.0, 2.0 * (k * k - 1.0) * norm, (1.0 - q * k + k * k) * norm])
}

fn lfilter(b: &[f64; 3], a: &[f64; 3], x: &[f64]) -> Vec<f64> {
    // Direct form II transposed, state started at the steady state of x[0] so that a
    // constant signal passes unchanged.
    let mut y = Vec::with_capacity(x.len());
    let x0 = x.first().copied().unwrap_or(0.0);
    let gain = (b[0] + b[1] + b[2]) / (a[0] + a[1] + a[2]);
    let y0 = gain * x0;
    let mut z1 = y0 - b[0] * x0;
    let mut z2 = b[2] * x0 - a[2] * y0;
    for &xi in x {
        let yi = b[0] * xi + z1;
        z1 = b[1] * xi - a[1] * yi + z2;
        z2 = b[2] * xi - a[2] * yi;
        y.push(yi);
    }
    y
}

/// Zero-phase low-pass (filtfilt) of `x` sampled at `fs` Hz with cut-off `fc` Hz.
pub fn filtfilt(x: &[f64], fc: f64, fs: f64) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return x.to_vec();
    }
    let (b, a) = butter2(fc, fs);
    // Odd reflection: 2·x[0] − x[k], so the ends keep their level and slope.
    let pad = (3 * (fs / fc).ceil() as usize).min(n - 1);
    let mut ext = Vec::with_capacity(n + 2 * pad);
    ext.extend((1..=pad).rev().map(|k| 2.0 * x[0] - x[k]));
    ext.extend_from_slice(x);
    ext.extend((1..=pad).map(|k| 2.0 * x[n - 1] - x[n - 1 - k]));
    let mut y = lfilter(&b, &a, &ext);
    y.reverse();
    let mut y = lfilter(&b, &a, &y);
    y.reverse();
    y[pad..pad + n].to_vec()
}

/// Key-frames of a hand trajectory `xy` (metres, one sample per frame at `fps`).
pub fn detect(xy: &[[f64; 2]], fps: f64, p: &KeyframeParams) -> Keyframes {
    let n = xy.len();
    let xs: Vec<f64> = xy.iter().map(|q| q[0]).collect();
    let ys: Vec<f64> = xy.iter().map(|q| q[1]).collect();
    let fx = filtfilt(&xs, p.cutoff_hz, fps);
    let fy = filtfilt(&ys, p.cutoff_hz, fps);
    let smoothed: Vec<[f64; 2]> = fx.iter().zip(&fy).map(|(&x, &y)| [x, y]).collect();
    let speed: Vec<f64> = (0..n)
        .map(|i| {
            if n < 2 {
                return 0.0;
            }
            let (lo, hi) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dt = (hi - lo) as f64 / fps;
            (fx[hi] - fx[lo]).hypot(fy[hi] - fy[lo]) / dt
        })
        .collect();
    let rests: Vec<Rest> = rests(&speed, p)
        .into_iter()
        .map(|r| {
            let s = still_extent(r, &smoothed, p.still_radius);
            let trim = p.still_max_trim;
            Rest {
                start: if s.start > r.start + trim { r.start } else { s.start },
                end: if s.end + trim < r.end { r.end } else { s.end },
            }
        })
        .collect();
    let mut merged: Vec<Rest> = Vec::new();
    for r in rests {
        match merged.last_mut() {
            Some(last)
                if r.start <= last.end + 1
                    || stays_near(&smoothed, *last, r.end, p.merge_radius) =>
            {
                last.end = last.end.max(r.end)
            }
            _ => merged.push(r),
        }
    }
    let rests: Vec<Rest> = merged.into_iter().map(|r| planned_extent(r, xy, p)).collect();
    let frames = rests.iter().map(Rest::middle).collect();
    Keyframes { smoothed, speed, rests, frames }
}

/// Whether the positions `xy` from `rest.start` to `end` all lie within `radius` of the
/// rest's mean position.
fn stays_near(xy: &[[f64; 2]], rest: Rest, end: usize, radius: f64) -> bool {
    let Some(own) = xy.get(rest.start..=rest.end) else { return false };
    let n = own.len() as f64;
    let c = own.iter().fold([0.0, 0.0], |a, q| [a[0] + q[0] / n, a[1] + q[1] / n]);
    xy.get(rest.start..=end)
        .is_some_and(|span| span.iter().all(|q| (q[0] - c[0]).hypot(q[1] - c[1]) <= radius))
}

/// Rests of a speed signal: runs below `rest_speed` of at least `min_rest_frames` (runs at
/// the ends of the signal count whatever their length: the start and the end are rests), and
/// prominent dips, merged when closer than `merge_gap`.
pub fn rests(speed: &[f64], p: &KeyframeParams) -> Vec<Rest> {
    let n = speed.len();
    let mut out: Vec<Rest> = Vec::new();
    let mut i = 0;
    while i < n {
        if speed[i] < p.rest_speed {
            let s = i;
            while i < n && speed[i] < p.rest_speed {
                i += 1;
            }
            let e = i - 1;
            if e + 1 - s >= p.min_rest_frames || s == 0 || e == n - 1 {
                out.push(Rest { start: s, end: e });
            } else if let Some(d) = dip(speed, s, e, p) {
                out.push(d);
            }
        } else {
            i += 1;
        }
    }
    // Dips that never reach the rest threshold (the filter rounds a V-shaped stop).
    for k in 1..n.saturating_sub(1) {
        if speed[k] >= p.rest_speed
            && speed[k] < p.dip_speed
            && speed[k] <= speed[k - 1]
            && speed[k] < speed[k + 1]
        {
            if let Some(d) = dip(speed, k, k, p) {
                out.push(d);
            }
        }
    }
    out.sort_by_key(|r| r.start);
    let mut merged: Vec<Rest> = Vec::new();
    for r in out {
        match merged.last_mut() {
            Some(last) if r.start <= last.end + p.merge_gap => last.end = last.end.max(r.end),
            _ => merged.push(r),
        }
    }
    merged
}

/// The rest's planned extent: a minimum-jerk move leaves or reaches a pose with the distance
/// growing as the cube of time, so the last frames before a rest (and the first after it)
/// move the hand by less than its tremor and look still. The boundary is extrapolated from
/// the frames where the hand is clearly moving (between 2 and 25 mm from the rest's mean
/// position, raw positions): the cube root of the distance is linear in time and reaches
/// zero where the move ends (or starts). Kept within a few frames of the still stretch.
pub fn planned_extent(r: Rest, xy: &[[f64; 2]], p: &KeyframeParams) -> Rest {
    if r.start == r.end || xy.len() < 3 || p.extrapolate_lo <= 0.0 {
        return r;
    }
    let n = (r.end - r.start + 1) as f64;
    let cx = xy[r.start..=r.end].iter().map(|q| q[0]).sum::<f64>() / n;
    let cy = xy[r.start..=r.end].iter().map(|q| q[1]).sum::<f64>() / n;
    let d = |i: usize| (xy[i][0] - cx).hypot(xy[i][1] - cy);
    // Least-squares line t = α + β·d^(1/3) over the clearly moving frames; α is the boundary.
    let fit = |frames: &mut dyn Iterator<Item = usize>| -> Option<f64> {
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for i in frames {
            let di = d(i);
            if di > p.extrapolate_hi {
                break;
            }
            if di >= p.extrapolate_lo {
                pts.push((di.cbrt(), i as f64));
            }
        }
        if pts.len() < 3 {
            return None;
        }
        let m = pts.len() as f64;
        let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, q| (a.0 + q.0, a.1 + q.1));
        let (mx, my) = (sx / m, sy / m);
        let sxx: f64 = pts.iter().map(|q| (q.0 - mx).powi(2)).sum();
        let sxy: f64 = pts.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
        if sxx <= 0.0 {
            return None;
        }
        Some(my - sxy / sxx * mx)
    };
    let lim = p.extrapolate_max_shift as f64;
    let mut out = r;
    if r.start > 0 {
        if let Some(t) = fit(&mut (0..r.start).rev()) {
            let t = t.clamp(r.start as f64 - lim, r.start as f64 + lim);
            out.start = (t.ceil().max(0.0) as usize).min(r.end);
        }
    }
    if r.end + 1 < xy.len() {
        if let Some(t) = fit(&mut (r.end + 1..xy.len())) {
            let t = t.clamp(r.end as f64 - lim, r.end as f64 + lim);
            out.end = (t.floor().max(out.start as f64) as usize).min(xy.len() - 1);
        }
    }
    out
}

/// The stretch around a rest where the hand stays within `radius` of its mean position
/// (iterated from the rest's middle); zero-length stops stay as they are. A rest that reaches
/// the start or the end of the video keeps that end: the hand is at rest there by the speed,
/// and a drift of the size of its tremor over many frames must not cut the rest short (its
/// middle would move by half the cut).
pub fn still_extent(r: Rest, xy: &[[f64; 2]], radius: f64) -> Rest {
    if r.start == r.end || xy.is_empty() {
        return r;
    }
    let pin = |out: Rest| Rest {
        start: if r.start == 0 { 0 } else { out.start },
        end: if r.end + 1 >= xy.len() { r.end } else { out.end },
    };
    let mut cur = r;
    for _ in 0..4 {
        let n = (cur.end - cur.start + 1) as f64;
        let cx = xy[cur.start..=cur.end].iter().map(|p| p[0]).sum::<f64>() / n;
        let cy = xy[cur.start..=cur.end].iter().map(|p| p[1]).sum::<f64>() / n;
        let near = |i: usize| (xy[i][0] - cx).hypot(xy[i][1] - cy) <= radius;
        let mid = cur.middle();
        if !near(mid) {
            break;
        }
        let mut s = mid;
        while s > 0 && near(s - 1) {
            s -= 1;
        }
        let mut e = mid;
        while e + 1 < xy.len() && near(e + 1) {
            e += 1;
        }
        let next = pin(Rest { start: s, end: e });
        if next == cur {
            break;
        }
        cur = next;
    }
    cur
}

/// A dip at `s..=e` counts when the speed rises to `dip_prominence` times its minimum on
/// both sides before the next rest; then the rest is its lowest frame.
fn dip(speed: &[f64], s: usize, e: usize, p: &KeyframeParams) -> Option<Rest> {
    let (k, vmin) = (s..=e).map(|k| (k, speed[k])).min_by(|a, b| a.1.total_cmp(&b.1))?;
    let need = (vmin * p.dip_prominence).max(p.rest_speed * p.dip_prominence);
    let rises = |it: &mut dyn Iterator<Item = usize>| {
        for j in it {
            if speed[j] >= need {
                return true;
            }
            if speed[j] < vmin {
                return false;
            }
        }
        false
    };
    let left = rises(&mut (0..s).rev());
    let right = rises(&mut (e + 1..speed.len()));
    (left && right).then_some(Rest { start: k, end: k })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A minimum-jerk move from `p` to `q` over `n` frames.
    fn min_jerk_move(p: [f64; 2], q: [f64; 2], n: usize) -> Vec<[f64; 2]> {
        (1..=n)
            .map(|i| {
                let s = mimesis_core::motion::min_jerk(i as f64 / n as f64);
                [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])]
            })
            .collect()
    }

    #[test]
    fn filtfilt_keeps_constants_and_lines_and_phase() {
        let c = vec![0.3; 50];
        assert!(filtfilt(&c, 4.0, 30.0).iter().all(|v| (v - 0.3).abs() < 1e-12));
        let line: Vec<f64> = (0..80).map(|i| 0.01 * i as f64).collect();
        let f = filtfilt(&line, 4.0, 30.0);
        let worst = f.iter().zip(&line).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-4, "worst {worst}");
        // A symmetric bump stays centred (zero phase).
        let bump: Vec<f64> = (0..61).map(|i| (-((i as f64 - 30.0) / 5.0).powi(2)).exp()).collect();
        let f = filtfilt(&bump, 3.0, 30.0);
        let peak = (0..61).max_by(|&a, &b| f[a].total_cmp(&f[b])).unwrap();
        assert_eq!(peak, 30);
    }

    #[test]
    fn finds_rests_and_direction_stops_in_noisy_signal() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut xy = vec![[0.3, 0.6]; 20]; // start rest: frames 0..=19, key-frame 9
        let mut truth = vec![9];
        xy.extend(min_jerk_move([0.3, 0.6], [0.5, 0.3], 30)); // 20..=49
        let s = xy.len();
        xy.extend(vec![[0.5, 0.3]; 12]); // grasp rest 50..=61
        truth.push((s + xy.len() - 1) / 2);
        xy.extend(min_jerk_move([0.5, 0.3], [0.7, 0.3], 25));
        let stop = xy.len() - 1; // a zero-length stop with a change of direction
        truth.push(stop);
        xy.extend(min_jerk_move([0.7, 0.3], [0.7, 0.5], 25));
        let s = xy.len();
        xy.extend(vec![[0.7, 0.5]; 15]);
        truth.push((s + xy.len() - 1) / 2);
        xy.extend(min_jerk_move([0.7, 0.5], [0.4, 0.7], 30));
        let s = xy.len();
        xy.extend(vec![[0.4, 0.7]; 20]);
        truth.push((s + xy.len() - 1) / 2);
        let noisy: Vec<[f64; 2]> = xy
            .iter()
            .map(|p| [p[0] + rng.gen_range(-0.0008..0.0008), p[1] + rng.gen_range(-0.0008..0.0008)])
            .collect();
        let k = detect(&noisy, 30.0, &KeyframeParams::default());
        assert_eq!(k.frames.len(), truth.len(), "{:?} vs {:?}", k.frames, truth);
        for (f, t) in k.frames.iter().zip(&truth) {
            assert!(f.abs_diff(*t) <= 2, "{:?} vs {:?}", k.frames, truth);
        }
    }

    #[test]
    fn a_rest_until_the_end_keeps_its_end_despite_a_slow_drift() {
        // Moving until frame 30, then still to the end (frame 59) but drifting 1.5 mm.
        let mut xy = min_jerk_move([0.1, 0.1], [0.3, 0.2], 31);
        for i in 1..30 {
            xy.push([0.3 + 0.0015 * i as f64 / 29.0, 0.2]);
        }
        let r = still_extent(Rest { start: 31, end: 59 }, &xy, 0.0007);
        assert_eq!(r.end, 59, "{r:?}");
        let kf = detect(&xy, 30.0, &KeyframeParams::default());
        let last = *kf.frames.last().unwrap();
        assert!((43..=47).contains(&last), "last key-frame {last}, rests {:?}", kf.rests);
    }

    #[test]
    fn a_still_hand_is_one_rest() {
        let k = detect(&vec![[0.5, 0.5]; 40], 30.0, &KeyframeParams::default());
        assert_eq!(k.frames, vec![19]);
        assert!(detect(&[], 30.0, &KeyframeParams::default()).frames.is_empty());
    }

    #[test]
    fn a_rest_whose_measured_position_drifts_by_millimetres_is_one_key_frame() {
        // Move, rest 40 frames while the measured position drifts 3 mm early in the rest (a
        // lossy codec's hand as the fingers close), move on.
        let a = [0.2, 0.2];
        let b = [0.4, 0.3];
        let mut xy = min_jerk_move(a, b, 30);
        for i in 0..40 {
            let u = ((i as f64 - 12.0) / 3.0).clamp(0.0, 1.0);
            let d = 0.003 * u * u * (3.0 - 2.0 * u);
            xy.push([b[0], b[1] + d]);
        }
        xy.extend(min_jerk_move(b, a, 30));
        let k = detect(&xy, 30.0, &KeyframeParams::default());
        let mids: Vec<usize> = k.frames.iter().copied().filter(|f| (30..70).contains(f)).collect();
        assert_eq!(mids.len(), 1, "{:?}", k.frames);
        assert!(mids[0].abs_diff(49) <= 3, "{:?}", k.frames);
    }
}

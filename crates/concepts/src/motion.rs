//! Simple motions and the trajectory CSV (docs/formats.md), the way in for demonstrations
//! recorded anywhere.
//!
//! **Trajectory CSV**: header `label,demo,t,x,y,theta` (any column order; `y` and `theta` may
//! be absent, then taken as 0 and left out of the Action Space; other columns are ignored).
//! One row per sample; each demo's rows contiguous and ordered by strictly increasing `t`;
//! `demo` is any string unique per demonstration; a demo keeps one label. Any units and any
//! sampling rate: the Action Space resamples in normalised time and scales positions and
//! angles by their spread (see [`super::action`]). Errors name the line (header = line 1).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::csv_util::{Header, Rows};
use super::{ConceptError, CsvError, CsvErrorKind};

/// Channel names, in order.
pub const CHANNELS: [&str; 3] = ["x", "y", "theta"];

/// The largest magnitude a trajectory value may have. Variances square the values, and a
/// value beyond 1e100 (in any unit) would overflow them to infinity; no recording needs it.
pub const MAX_MAGNITUDE: f64 = 1e100;

/// How a motion's samples are spread over the resampled instants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Parametrisation {
    /// Evenly in normalised time `τ = (t − t₀)/(t_f − t₀)`: how fast each part was done is
    /// part of the motion.
    #[default]
    Time,
    /// Evenly along the arc length of the hand's path in `x, y` (θ follows): the same path
    /// drawn slower here and faster there gives the same samples, so a person's speed
    /// profile does not decide the class. A motion that does not move falls back to time.
    ArcLength,
}

/// How a motion becomes the fixed-length path the Action Space sees (see
/// [`Motion::preprocess`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Preprocess {
    /// Resampled length (instants), at least 2.
    pub samples: usize,
    /// How the instants are spread.
    pub parametrisation: Parametrisation,
    /// Rest at the ends is trimmed: leading samples within `rest × extent` of the first
    /// position and trailing ones within `rest × extent` of the last (extent: the largest
    /// distance of any sample from either end, in `x, y`). 0 keeps every sample.
    pub rest: f64,
}

/// One labelled simple motion: samples of `[x(t), y(t), θ(t)]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Its label (the primitive it demonstrates), possibly empty for unlabelled data.
    pub label: String,
    /// Demonstration id, unique in its file.
    pub demo: String,
    /// Line of its first row in the file it came from (0 when generated).
    pub line: usize,
    /// Sample times, strictly increasing (any unit).
    pub t: Vec<f64>,
    /// The channels `x, y, θ`, each as long as `t` (absent channels are all 0).
    pub q: [Vec<f64>; 3],
}

/// Motions that share their channels (those present in the file's header).
#[derive(Debug, Clone, PartialEq)]
pub struct MotionSet {
    /// Which of `x, y, θ` are present.
    pub channels: [bool; 3],
    /// The motions, in file order.
    pub motions: Vec<Motion>,
}

impl Motion {
    /// A motion from samples `[t, x, y, θ]` (seconds, metres, radians, table frame — or any
    /// units matching the Action Space's training data), as perception and logic hold them.
    /// Errors unless there are at least 2 samples, all finite, with strictly increasing `t`.
    pub fn from_samples(
        label: &str,
        demo: &str,
        samples: &[[f64; 4]],
    ) -> Result<Motion, ConceptError> {
        let bad = |m: String| ConceptError::BadParameter(format!("motion `{demo}`: {m}"));
        if samples.len() < 2 {
            return Err(bad(format!("{} sample(s); a motion needs at least 2", samples.len())));
        }
        if let Some(i) = samples.iter().position(|s| s.iter().any(|v| !v.is_finite())) {
            return Err(bad(format!("sample {i} is not finite")));
        }
        if let Some(i) = samples.iter().position(|s| s.iter().any(|v| v.abs() > MAX_MAGNITUDE)) {
            return Err(bad(format!(
                "sample {i} has a value beyond ±{MAX_MAGNITUDE:e}: {:?}",
                samples[i]
            )));
        }
        if let Some(i) = samples.windows(2).position(|w| w[1][0] <= w[0][0]) {
            return Err(bad(format!("time of sample {} does not increase", i + 1)));
        }
        Ok(Motion {
            label: label.to_string(),
            demo: demo.to_string(),
            line: 0,
            t: samples.iter().map(|s| s[0]).collect(),
            q: std::array::from_fn(|c| samples.iter().map(|s| s[c + 1]).collect()),
        })
    }

    /// The motion relative to its start, resampled at `n ≥ 2` instants evenly spaced in
    /// normalised time `τ = (t − t₀)/(t_f − t₀) ∈ [0, 1]` by linear interpolation: `out[c][j]`.
    pub fn resample(&self, n: usize) -> [Vec<f64>; 3] {
        self.preprocess(&Preprocess { samples: n, ..Preprocess::default() })
    }

    /// The samples `first..=last` that remain once rest at both ends is trimmed (see
    /// [`Preprocess::rest`]); all of them when `rest` is 0 or the motion does not move.
    pub fn active_span(&self, rest: f64) -> (usize, usize) {
        let last = self.t.len() - 1;
        if rest <= 0.0 {
            return (0, last);
        }
        let dist = |i: usize, j: usize| {
            ((self.q[0][i] - self.q[0][j]).powi(2) + (self.q[1][i] - self.q[1][j]).powi(2)).sqrt()
        };
        let extent = (0..=last).map(|i| dist(i, 0).max(dist(i, last))).fold(0.0, f64::max);
        if extent.is_nan() || extent <= 0.0 {
            return (0, last);
        }
        let limit = rest * extent;
        // Keep the last resting sample before the motion starts (and the first after it
        // ends), so the trimmed path still starts and ends where the hand rested.
        let first = (0..=last).find(|&i| dist(i, 0) > limit).map_or(0, |i| i.saturating_sub(1));
        let end =
            (0..=last).rev().find(|&i| dist(i, last) > limit).map_or(last, |i| (i + 1).min(last));
        if first < end {
            (first, end)
        } else {
            (0, last)
        }
    }

    /// The motion as the Action Space sees it: rest trimmed at the ends, relative to its
    /// (trimmed) start, resampled at `p.samples` instants spread as `p.parametrisation` says,
    /// by linear interpolation: `out[c][j]` in the motion's units.
    #[allow(clippy::needless_range_loop)] // j and c index several arrays in step
    pub fn preprocess(&self, p: &Preprocess) -> [Vec<f64>; 3] {
        let n = p.samples.max(2);
        let (a, b) = self.active_span(p.rest);
        let t0 = self.t[a];
        let span = self.t[b] - t0;
        // The parameter of each kept sample, strictly increasing.
        let mut s: Vec<f64> = self.t[a..=b].iter().map(|t| t - t0).collect();
        if p.parametrisation == Parametrisation::ArcLength {
            let mut arc = vec![0.0; s.len()];
            for i in 1..s.len() {
                let (i0, i1) = (a + i - 1, a + i);
                let step = ((self.q[0][i1] - self.q[0][i0]).powi(2)
                    + (self.q[1][i1] - self.q[1][i0]).powi(2))
                .sqrt();
                arc[i] = arc[i - 1] + step;
            }
            let total = arc[arc.len() - 1];
            if total > 0.0 && total.is_finite() && span > 0.0 {
                // A sliver of time keeps the parameter increasing where the hand stops.
                for (si, ai) in s.iter_mut().zip(&arc) {
                    *si = ai / total + 1e-6 * *si / span;
                }
            }
        }
        let s_end = s[s.len() - 1];
        let mut out: [Vec<f64>; 3] = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut k = 0;
        for j in 0..n {
            let tau = s_end * j as f64 / (n - 1) as f64;
            while k + 2 < s.len() && s[k + 1] < tau {
                k += 1;
            }
            let (ta, tb) = (s[k], s[k + 1]);
            let w = ((tau - ta) / (tb - ta)).clamp(0.0, 1.0);
            for c in 0..3 {
                let q = &self.q[c];
                out[c][j] = q[a + k] + w * (q[a + k + 1] - q[a + k]) - q[a];
            }
        }
        out
    }
}

impl MotionSet {
    /// Names of the present channels, comma-separated.
    pub fn channel_names(&self) -> String {
        channel_names(&self.channels)
    }

    /// Writes the set as a trajectory CSV (present channels only).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("label,demo,t");
        for (c, name) in CHANNELS.iter().enumerate() {
            if self.channels[c] {
                s.push(',');
                s.push_str(name);
            }
        }
        s.push('\n');
        for m in &self.motions {
            for i in 0..m.t.len() {
                s.push_str(&format!("{},{},{}", m.label, m.demo, m.t[i]));
                for c in 0..3 {
                    if self.channels[c] {
                        s.push_str(&format!(",{}", m.q[c][i]));
                    }
                }
                s.push('\n');
            }
        }
        s
    }
}

/// `x,y,theta` for the present channels.
pub fn channel_names(ch: &[bool; 3]) -> String {
    CHANNELS.iter().zip(ch).filter(|(_, p)| **p).map(|(n, _)| *n).collect::<Vec<_>>().join(",")
}

/// Reads a trajectory CSV file.
pub fn read_trajectory_csv(path: &Path) -> Result<MotionSet, ConceptError> {
    let text = std::fs::read_to_string(path)
        .map_err(|source| ConceptError::Io { path: path.to_path_buf(), source })?;
    Ok(parse_trajectory_csv(&text, path)?)
}

/// Parses trajectory CSV text; `path` only names the file in errors.
pub fn parse_trajectory_csv(text: &str, path: &Path) -> Result<MotionSet, CsvError> {
    let mut rows = Rows::new(text, path);
    let header = Header::parse(&mut rows, &["label", "demo", "t", "x"], &["y", "theta"])?;
    let channels = [true, header.has("y"), header.has("theta")];
    let mut motions: Vec<Motion> = Vec::new();
    let mut first_line = std::collections::HashMap::<String, usize>::new();
    let err = |line, kind| CsvError { path: path.to_path_buf(), line, kind };
    let mut last_line = 1;
    while let Some((line, f)) = rows.next_row(header.columns())? {
        last_line = line;
        let demo = header.text(&f, "demo").unwrap_or("");
        if demo.is_empty() {
            return Err(err(line, CsvErrorKind::EmptyField { column: "demo".into() }));
        }
        let label = header.text(&f, "label").unwrap_or("");
        let bounded = |column: &str, v: f64| {
            if v.abs() <= MAX_MAGNITUDE {
                Ok(v)
            } else {
                Err(err(
                    line,
                    CsvErrorKind::TooLarge {
                        column: column.into(),
                        value: header.text(&f, column).unwrap_or("").to_string(),
                        limit: MAX_MAGNITUDE,
                    },
                ))
            }
        };
        let t = bounded("t", header.number(&f, "t", line, path)?)?;
        let mut q = [0.0; 3];
        for (c, name) in CHANNELS.iter().enumerate() {
            if channels[c] {
                q[c] = bounded(name, header.number(&f, name, line, path)?)?;
            }
        }
        let continues = motions.last().is_some_and(|m| m.demo == demo);
        if continues {
            let m = motions.last_mut().expect("checked");
            if m.label != label {
                return Err(err(
                    line,
                    CsvErrorKind::LabelChanges {
                        demo: demo.into(),
                        label: m.label.clone(),
                        found: label.into(),
                    },
                ));
            }
            let previous = *m.t.last().expect("a motion has a first sample");
            if t <= previous {
                return Err(err(
                    line,
                    CsvErrorKind::UnorderedTime { demo: demo.into(), previous, t },
                ));
            }
            m.t.push(t);
            for (qc, v) in m.q.iter_mut().zip(q) {
                qc.push(v);
            }
        } else {
            if let Some(&first) = first_line.get(demo) {
                return Err(err(
                    line,
                    CsvErrorKind::NotContiguous { demo: demo.into(), first_line: first },
                ));
            }
            first_line.insert(demo.to_string(), line);
            motions.push(Motion {
                label: label.to_string(),
                demo: demo.to_string(),
                line,
                t: vec![t],
                q: [vec![q[0]], vec![q[1]], vec![q[2]]],
            });
        }
    }
    if motions.is_empty() {
        return Err(err(last_line, CsvErrorKind::NoRows));
    }
    // Checked once every row is read, so demos interleaved row by row are named as such (at
    // the row where one comes back), not as one-sample motions.
    if let Some(m) = motions.iter().find(|m| m.t.len() < 2) {
        return Err(err(
            m.line,
            CsvErrorKind::TooFewSamples { demo: m.demo.clone(), samples: m.t.len() },
        ));
    }
    Ok(MotionSet { channels, motions })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<MotionSet, CsvError> {
        parse_trajectory_csv(s, Path::new("m.csv"))
    }

    #[test]
    fn reads_1d_2d_3d_and_resamples_relative_to_start() {
        let s = parse("label,demo,t,x\nr,d1,0,5\nr,d1,1,6\nr,d1,3,8\n").unwrap();
        assert_eq!(s.channels, [true, false, false]);
        let r = s.motions[0].resample(4);
        assert_eq!(r[0], vec![0.0, 1.0, 2.0, 3.0]);
        let s = parse("demo,label,t,theta,x,y\r\nd1,a,0,0.1,1,2\r\n\r\nd1,a,0.5,0.2,2,4\r\nd2,b,0,0,0,0\nd2,b,1,1,1,1\n")
            .unwrap();
        assert_eq!(s.channels, [true, true, true]);
        assert_eq!(s.motions.len(), 2);
        assert_eq!(s.motions[0].q[2], vec![0.1, 0.2]);
        assert_eq!(s.motions[1].line, 5);
    }

    #[test]
    fn rest_at_the_ends_is_trimmed_and_time_can_be_arc_length() {
        // At rest at 0 until t = 3, moves to 10 by t = 5, rests there until t = 9.
        let x = [0.0, 0.01, 0.0, 0.0, 5.0, 10.0, 10.0, 9.99, 10.0, 10.0];
        let samples: Vec<[f64; 4]> =
            x.iter().enumerate().map(|(i, x)| [i as f64, *x, 0.0, 0.0]).collect();
        let m = Motion::from_samples("a", "d", &samples).unwrap();
        assert_eq!(m.active_span(0.0), (0, 9));
        assert_eq!(m.active_span(0.02), (3, 5));
        let p = Preprocess { samples: 3, parametrisation: Parametrisation::Time, rest: 0.02 };
        assert_eq!(m.preprocess(&p)[0], vec![0.0, 5.0, 10.0]);
        // A motion that does not move keeps every sample.
        let still: Vec<[f64; 4]> = (0..4).map(|i| [i as f64, 1.0, 2.0, 0.0]).collect();
        let s = Motion::from_samples("a", "s", &still).unwrap();
        assert_eq!(s.active_span(0.02), (0, 3));
        // Arc length: a fast first half and a slow second half give evenly spaced points.
        let uneven: Vec<[f64; 4]> = [0.0, 8.0, 9.0, 10.0]
            .iter()
            .enumerate()
            .map(|(i, x)| [i as f64, *x, 0.0, 0.0])
            .collect();
        let u = Motion::from_samples("a", "u", &uneven).unwrap();
        let arc = Preprocess { samples: 3, parametrisation: Parametrisation::ArcLength, rest: 0.0 };
        let r = u.preprocess(&arc);
        assert!((r[0][1] - 5.0).abs() < 1e-4, "{:?}", r[0]);
        assert_eq!(u.resample(3)[0][1], 8.5);
        assert!(Motion::from_samples("a", "h", &[[0.0, 1e300, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
            .is_err());
    }

    #[test]
    fn errors_name_the_line() {
        let line = |s: &str| parse(s).unwrap_err().line;
        let kind = |s: &str| parse(s).unwrap_err().kind;
        assert!(matches!(kind("label,demo,x\n"), CsvErrorKind::MissingColumn { .. }));
        assert_eq!(line("label,demo,t,x\na,d,0,1\na,d,1,zz\n"), 3);
        assert!(matches!(
            kind("label,demo,t,x\na,d,0,1\na,d,1,NaN\n"),
            CsvErrorKind::NotFinite { .. }
        ));
        assert_eq!(line("label,demo,t,x\na,d,0,1\na,e,0,1\na,e,1,1\n"), 2);
        assert!(matches!(
            kind("label,demo,t,x\na,d,0,1\na,d,0,2\n"),
            CsvErrorKind::UnorderedTime { .. }
        ));
        assert!(matches!(
            kind("label,demo,t,x\na,d,0,1\na,d,1,2\na,e,0,1\na,e,1,2\na,d,2,1\n"),
            CsvErrorKind::NotContiguous { first_line: 2, .. }
        ));
        // Demos interleaved row by row are named as such, not as one-sample motions.
        assert!(matches!(
            kind("label,demo,t,x\na,d,0,1\na,e,0,1\na,d,1,2\na,e,1,2\n"),
            CsvErrorKind::NotContiguous { first_line: 2, .. }
        ));
        assert_eq!(line("label,demo,t,x\na,d,0,1\na,d,1\n"), 3);
        assert_eq!(line(""), 1);
        assert!(matches!(kind("label,demo,t,x\n"), CsvErrorKind::NoRows));
        assert!(matches!(
            kind("label,demo,t,x\na,d,0,1\nb,d,1,1\n"),
            CsvErrorKind::LabelChanges { .. }
        ));
        let huge = parse("label,demo,t,x\na,d,0,1\na,d,1,-1e300\n").unwrap_err();
        assert_eq!(huge.line, 3);
        assert_eq!(
            huge.kind,
            CsvErrorKind::TooLarge { column: "x".into(), value: "-1e300".into(), limit: 1e100 }
        );
        assert!(parse("label,demo,t,x\na,d,0,1\na,d,1,1e99\n").is_ok());
    }
}

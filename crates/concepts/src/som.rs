//! A self-organising map (Kohonen) of the Action Space, beside k-means: the structure the
//! paper's Fig. 4 measures with quantization and topographic errors.
//!
//! Rectangular grid of `width × height` nodes, linearly initialised on the plane of the two
//! directions of largest spread (so training is deterministic and starts ordered), trained
//! online with a learning rate and a Gaussian neighbourhood that both decay exponentially.

use rand::seq::SliceRandom;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use super::ConceptError;

/// SOM training parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SomParams {
    /// Nodes along the grid's first axis.
    pub width: usize,
    /// Nodes along the grid's second axis.
    pub height: usize,
    /// Passes over the data.
    pub epochs: usize,
    /// At most this many updates in all (large data sets see a random subset per epoch:
    /// the map's quality saturates long before 10,000 points × 20 epochs).
    pub max_updates: usize,
    /// Initial learning rate (decays to 1 % of it).
    pub learning_rate: f64,
}

impl Default for SomParams {
    fn default() -> Self {
        SomParams { width: 8, height: 6, epochs: 20, max_updates: 40_000, learning_rate: 0.5 }
    }
}

/// A trained map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Som {
    /// Grid width.
    pub width: usize,
    /// Grid height.
    pub height: usize,
    /// Node weights, row-major (`node = row * width + col`), each of the data's dimension.
    pub nodes: Vec<Vec<f64>>,
    /// Mean distance from each training point to its best-matching node (data units).
    pub quantization_error: f64,
    /// Fraction of training points whose best and second-best nodes are not grid neighbours
    /// (8-neighbourhood).
    pub topographic_error: f64,
}

fn d2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

impl Som {
    /// Trains a map on `points` (at least 2, same dimension).
    pub fn train(points: &[Vec<f64>], p: &SomParams, seed: u64) -> Result<Som, ConceptError> {
        if p.width < 2
            || p.height < 1
            || p.epochs == 0
            || p.max_updates == 0
            || p.learning_rate.is_nan()
            || p.learning_rate <= 0.0
        {
            return Err(ConceptError::BadParameter(format!("SOM parameters out of range: {p:?}")));
        }
        if points.len() < 2 {
            return Err(ConceptError::TooFewExamples {
                what: "SOM".into(),
                found: points.len(),
                needed: 2,
            });
        }
        let dim = points[0].len();
        let n = points.len() as f64;
        let mean: Vec<f64> =
            (0..dim).map(|j| points.iter().map(|x| x[j]).sum::<f64>() / n).collect();
        // Linear initialisation: the two coordinates of largest spread (PCA coefficients are
        // already ordered by variance, so these are c1 and c2 in the Action Space).
        let sd: Vec<f64> = (0..dim)
            .map(|j| (points.iter().map(|x| (x[j] - mean[j]).powi(2)).sum::<f64>() / n).sqrt())
            .collect();
        let mut order: Vec<usize> = (0..dim).collect();
        order.sort_by(|a, b| sd[*b].total_cmp(&sd[*a]));
        let mut nodes = Vec::with_capacity(p.width * p.height);
        for r in 0..p.height {
            for c in 0..p.width {
                let mut w = mean.clone();
                let u = if p.width > 1 { c as f64 / (p.width - 1) as f64 * 2.0 - 1.0 } else { 0.0 };
                let v =
                    if p.height > 1 { r as f64 / (p.height - 1) as f64 * 2.0 - 1.0 } else { 0.0 };
                w[order[0]] += 2.0 * sd[order[0]] * u;
                if dim > 1 {
                    w[order[1]] += 2.0 * sd[order[1]] * v;
                }
                nodes.push(w);
            }
        }
        let mut som = Som {
            width: p.width,
            height: p.height,
            nodes,
            quantization_error: 0.0,
            topographic_error: 0.0,
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut idx: Vec<usize> = (0..points.len()).collect();
        let per_epoch = points.len().min(p.max_updates.div_ceil(p.epochs).max(1));
        let steps = (p.epochs * per_epoch) as f64;
        let sigma0 = (p.width.max(p.height) as f64) / 2.0;
        let sigma1 = 0.5f64;
        let mut step = 0.0;
        for _ in 0..p.epochs {
            idx.shuffle(&mut rng);
            for &i in &idx[..per_epoch] {
                let frac = step / steps;
                let lr = p.learning_rate * (0.01f64).powf(frac);
                let sigma = sigma0 * (sigma1 / sigma0).powf(frac);
                let (bmu, _) = som.best_two(&points[i]);
                let (br, bc) = (bmu / som.width, bmu % som.width);
                for (node, w) in som.nodes.iter_mut().enumerate() {
                    let (r, c) = (node / p.width, node % p.width);
                    let g2 = ((r as f64 - br as f64).powi(2) + (c as f64 - bc as f64).powi(2))
                        / (2.0 * sigma * sigma);
                    if g2 > 12.0 {
                        continue;
                    }
                    let h = lr * (-g2).exp();
                    for (wj, xj) in w.iter_mut().zip(&points[i]) {
                        *wj += h * (xj - *wj);
                    }
                }
                step += 1.0;
            }
        }
        let (qe, te) = som.errors(points);
        som.quantization_error = qe;
        som.topographic_error = te;
        Ok(som)
    }

    /// Indices of the best and second-best matching nodes of `x`.
    pub fn best_two(&self, x: &[f64]) -> (usize, usize) {
        let (mut b1, mut d1, mut b2, mut d2v) = (0, f64::INFINITY, 0, f64::INFINITY);
        for (i, w) in self.nodes.iter().enumerate() {
            let d = d2(x, w);
            if d < d1 {
                (b2, d2v, b1, d1) = (b1, d1, i, d);
            } else if d < d2v {
                (b2, d2v) = (i, d);
            }
        }
        (b1, b2)
    }

    /// Whether two nodes are neighbours on the grid (8-neighbourhood).
    pub fn adjacent(&self, a: usize, b: usize) -> bool {
        let (ra, ca) = ((a / self.width) as i64, (a % self.width) as i64);
        let (rb, cb) = ((b / self.width) as i64, (b % self.width) as i64);
        a != b && (ra - rb).abs() <= 1 && (ca - cb).abs() <= 1
    }

    /// Quantization error (mean distance to the best node) and topographic error (fraction of
    /// points whose two best nodes are not adjacent) of `points`.
    pub fn errors(&self, points: &[Vec<f64>]) -> (f64, f64) {
        let mut qe = 0.0;
        let mut bad = 0usize;
        for x in points {
            let (b1, b2) = self.best_two(x);
            qe += d2(x, &self.nodes[b1]).sqrt();
            if !self.adjacent(b1, b2) {
                bad += 1;
            }
        }
        let n = points.len().max(1) as f64;
        (qe / n, bad as f64 / n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_map_of_a_plane_is_ordered() {
        let pts: Vec<Vec<f64>> =
            (0..400).map(|i| vec![(i % 20) as f64 / 19.0, (i / 20) as f64 / 19.0, 0.0]).collect();
        let som = Som::train(&pts, &SomParams::default(), 3).unwrap();
        assert!(som.quantization_error < 0.12, "{}", som.quantization_error);
        assert!(som.topographic_error < 0.1, "{}", som.topographic_error);
    }
}

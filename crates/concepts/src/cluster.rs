//! k-means through linfa-clustering, seeded, on points given as rows.

use linfa::traits::Fit;
use linfa::DatasetBase;
use linfa_clustering::KMeans;
use ndarray::Array2;
use rand::SeedableRng;

use super::ConceptError;

/// k-means of `points` (all of dimension `dim`) into `k` clusters: the centroids and each
/// point's cluster. Deterministic for a given `seed`.
pub fn kmeans(
    points: &[&[f64]],
    dim: usize,
    k: usize,
    seed: u64,
) -> Result<(Vec<Vec<f64>>, Vec<usize>), ConceptError> {
    if k == 0 || points.len() < k {
        return Err(ConceptError::TooFewExamples {
            what: format!("k-means with k = {k}"),
            found: points.len(),
            needed: k.max(1),
        });
    }
    let mut data = Array2::<f64>::zeros((points.len(), dim));
    for (i, p) in points.iter().enumerate() {
        for (j, v) in p.iter().enumerate() {
            data[(i, j)] = *v;
        }
    }
    let rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let model = KMeans::params_with_rng(k, rng)
        .n_runs(4)
        .max_n_iterations(200)
        .tolerance(1e-6)
        .fit(&DatasetBase::from(data.clone()))
        .map_err(|e| ConceptError::Numeric { what: "k-means".into(), message: e.to_string() })?;
    let centroids: Vec<Vec<f64>> = model.centroids().outer_iter().map(|r| r.to_vec()).collect();
    // Assign by nearest centroid ourselves: it is what the regions will use.
    let assign = points
        .iter()
        .map(|p| {
            let mut best = (0, f64::INFINITY);
            for (c, cen) in centroids.iter().enumerate() {
                let d: f64 = p.iter().zip(cen).map(|(a, b)| (a - b) * (a - b)).sum();
                if d < best.1 {
                    best = (c, d);
                }
            }
            best.0
        })
        .collect();
    Ok((centroids, assign))
}

//! Each label's regions in the Action Space: one region or several (k-means while the label
//! does not fit, BIC against a split), shrunk towards a pooled covariance, their extent
//! calibrated by leave-one-out.

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};

use super::{action_domain, ActionParams};
use crate::cluster::kmeans;
use crate::region::{pooled_covariance, predictive_radius, PooledPrior};
use crate::{Concept, ConceptError, ConceptSet, Member};

/// Fits the regions of `groups` (label, members) in the action domain: with a pooled prior
/// (`params.pooled_prior > 0`) each covariance is shrunk towards the pooled within-region one,
/// whose inverse becomes the cells' metric; with `params.calibrate` every radius is the χ
/// predictive quantile at the coverage scaled by how much further (or nearer) the
/// leave-one-out distances fall than that model says (the larger ratio of its median and 90th
/// percentile): one scale for the whole space, because a region of 4 members says little about
/// its own tail.
fn fit_set(
    groups: Vec<(&str, Vec<Member>)>,
    params: &ActionParams,
) -> Result<ConceptSet, ConceptError> {
    let dim = params.k + params.roughness as usize;
    let mut set = ConceptSet::new(action_domain(params.k, params.roughness), params.region);
    let prior = if params.pooled_prior > 0.0 {
        let pts: Vec<Vec<&[f64]>> =
            groups.iter().map(|(_, g)| g.iter().map(|m| m.point.as_slice()).collect()).collect();
        pooled_covariance(&pts, dim).and_then(|(c, dof)| {
            let mut c = c;
            for i in 0..dim {
                c[(i, i)] += params.region.floor * params.region.floor;
            }
            PooledPrior::new(c, params.pooled_prior).map(|p| (p, dof))
        })
    } else {
        None
    };
    let (prior, pooled_dof) = match prior {
        Some((p, d)) => (Some(p), d as f64),
        None => (None, 0.0),
    };
    for (label, members) in groups {
        set.add(Concept::fit_with_prior(label, members, &params.region, prior.as_ref())?);
    }
    if let Some(p) = &prior {
        let inv = &p.precision;
        set.metric = Some((0..dim).map(|i| inv.row(i).iter().copied().collect()).collect());
    }
    if params.calibrate {
        let mut loo: Vec<f64> = set
            .concepts
            .iter()
            .flat_map(|c| c.leave_one_out(&params.region, prior.as_ref()))
            .filter(|d| d.is_finite())
            .collect();
        if !loo.is_empty() {
            loo.sort_by(f64::total_cmp);
            let mut sizes: Vec<usize> = set.concepts.iter().map(|c| c.members.len()).collect();
            sizes.sort_unstable();
            let n_typ = sizes[sizes.len() / 2];
            let dof_typ = (n_typ as f64 - 2.0) + if prior.is_some() { pooled_dof } else { 0.0 };
            // How much further held-out members fall than the model of the regions says,
            // at the median and in the tail (the first demonstrations of a shape, say, differ
            // from the later ones). Below 1 too: the regularised covariance (shrinkage,
            // floor, prior) can be wider than the members spread, and the radius then shrinks
            // to what they show.
            let mut inflation: f64 = 0.0;
            for q in [0.5, 0.9] {
                let found = loo[((loo.len() as f64 * q) as usize).min(loo.len() - 1)];
                let model = predictive_radius(dim, n_typ.saturating_sub(1).max(1), dof_typ, q);
                inflation = inflation.max(found / model);
            }
            for c in &mut set.concepts {
                let n = c.members.len();
                // The covariance's degrees of freedom: its own members' and, through the
                // prior, the pooled estimate's.
                let dof = (n as f64 - 1.0) + if prior.is_some() { pooled_dof } else { 0.0 };
                c.radius = predictive_radius(dim, n, dof, params.region.coverage) * inflation;
            }
        }
    }
    Ok(set)
}

/// The regions of a label split into `kl` groups by k-means (on √weight-scaled coordinates);
/// groups of fewer than 2 members are dropped.
fn split_label(
    members: &[Member],
    kl: usize,
    params: &ActionParams,
) -> Result<Vec<Vec<Member>>, ConceptError> {
    if kl == 1 {
        return Ok(vec![members.to_vec()]);
    }
    let domain = action_domain(params.k, params.roughness);
    let sw: Vec<f64> = domain.dimensions.iter().map(|d| d.weight.sqrt()).collect();
    let scaled: Vec<Vec<f64>> =
        members.iter().map(|m| m.point.iter().zip(&sw).map(|(x, w)| x * w).collect()).collect();
    let refs: Vec<&[f64]> = scaled.iter().map(|p| p.as_slice()).collect();
    let (_, assign) = kmeans(&refs, domain.len(), kl, params.seed)?;
    let mut groups = vec![Vec::new(); kl];
    for (m, g) in members.iter().zip(assign) {
        groups[g].push(m.clone());
    }
    Ok(groups.into_iter().filter(|g| g.len() >= 2).collect())
}

/// The Bayesian information criterion of `groups` of points as a mixture of Gaussians (hard
/// assignment, each group its own mean and covariance floored by `floor`): lower is a better
/// description once the parameters are paid for. A label whose members form two clusters
/// scores lower split in two than whole; one cluster cut in two by k-means does not.
fn bic(groups: &[Vec<Member>], floor: f64) -> f64 {
    let total: usize = groups.iter().map(Vec::len).sum();
    let Some(k) = groups.iter().flatten().next().map(|m| m.point.len()) else {
        return f64::INFINITY;
    };
    let kf = k as f64;
    let mut log_l = 0.0;
    for g in groups.iter().filter(|g| !g.is_empty()) {
        let n = g.len() as f64;
        let mut mean = DVector::<f64>::zeros(k);
        for m in g {
            mean += DVector::from_column_slice(&m.point);
        }
        mean /= n;
        let mut cov = DMatrix::<f64>::identity(k, k) * (floor * floor).max(1e-12);
        for m in g {
            let d = DVector::from_column_slice(&m.point) - &mean;
            cov += &d * d.transpose() / n;
        }
        let ln_det = cov.determinant().max(f64::MIN_POSITIVE).ln();
        log_l += -0.5 * n * (ln_det + kf * (2.0 * std::f64::consts::PI).ln() + kf)
            + n * (n / total as f64).ln();
    }
    let parameters = groups.len() as f64 * (kf + kf * (kf + 1.0) / 2.0) + groups.len() as f64 - 1.0;
    -2.0 * log_l + parameters * (total as f64).ln()
}

/// Fits each label's regions, splitting a label by k-means while too few of its training
/// points fall in its regions.
pub(super) fn fit_regions(
    by_label: &BTreeMap<&str, Vec<Member>>,
    params: &ActionParams,
) -> Result<ConceptSet, ConceptError> {
    let mut splits: BTreeMap<&str, usize> = by_label.keys().map(|l| (*l, 1)).collect();
    // k-means of a label into kl groups, computed once (it is deterministic).
    let mut memo: BTreeMap<(&str, usize), Vec<Vec<Member>>> = BTreeMap::new();
    let mut groups_of = |label: &'_ str, kl: usize| -> Result<Vec<Vec<Member>>, ConceptError> {
        let (key, members) = by_label.get_key_value(label).expect("a label of by_label");
        if let Some(g) = memo.get(&(*key, kl)) {
            return Ok(g.clone());
        }
        let g = split_label(members, kl, params)?;
        memo.insert((*key, kl), g.clone());
        Ok(g)
    };
    loop {
        let mut groups: Vec<(&str, Vec<Member>)> = Vec::new();
        for label in by_label.keys() {
            for g in groups_of(label, splits[label])? {
                groups.push((label, g));
            }
        }
        let set = fit_set(groups, params)?;
        let mut changed = false;
        for (label, members) in by_label {
            let kl = splits[label];
            // Only a label with many members is split: a region needs enough of them to
            // estimate its covariance, and a few demonstrations say nothing about modes.
            if kl >= params.max_regions_per_label
                || members.len() < (kl + 1) * params.min_region_members
            {
                continue;
            }
            let hits = members
                .iter()
                .filter(|m| set.classify(&m.point).map(|j| j.label() == *label).unwrap_or(false))
                .count();
            // Split while the label does not fit its regions, or while its members form more
            // clusters than it has regions (a convex region over two modes would claim the
            // empty space between them).
            let misfit = (hits as f64) < params.target_fit * members.len() as f64;
            if misfit
                || bic(&groups_of(label, kl + 1)?, params.region.floor)
                    < bic(&groups_of(label, kl)?, params.region.floor)
            {
                splits.insert(label, kl + 1);
                changed = true;
            }
        }
        if !changed {
            return Ok(set);
        }
    }
}

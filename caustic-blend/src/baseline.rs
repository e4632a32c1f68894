//! The baselines of paper §8.1 on the full photon set of an iteration: LAP (a permutation),
//! EMD and Sinkhorn (transport plans blended by displacement interpolation).

use caustic_assign::{Assigner, Emd, Lap, PlanEntry, Sinkhorn, Transport};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::blend::{Link, Links};
use crate::{AssignMethod, BlendError, BlendParams, Point};

/// The result of one chunk, in global indices.
enum Part {
    Perm(Vec<(usize, usize)>),
    Plan(Vec<Link>),
}

/// Assign photons `a` (fluxes `fa`) to samples `b` (fluxes `fb`) in chunks of at most
/// `params.baseline_chunk`, both sides cut by the same seeded random partition sizes.
pub(crate) fn assign(
    params: &BlendParams,
    a: &[Point],
    fa: &[f64],
    b: &[Point],
    fb: &[f64],
    seed: u64,
) -> Result<Links, BlendError> {
    let m = a.len();
    let chunks = m.div_ceil(params.baseline_chunk);
    let (ia, ib) = if chunks == 1 {
        ((0..m).collect::<Vec<_>>(), (0..m).collect::<Vec<_>>())
    } else {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (shuffled(m, &mut rng), shuffled(m, &mut rng))
    };
    let parts: Vec<Result<Part, BlendError>> = (0..chunks)
        .into_par_iter()
        .map(|g| {
            let (lo, hi) = (g * m / chunks, (g + 1) * m / chunks);
            solve(params, &ia[lo..hi], &ib[lo..hi], a, fa, b, fb)
        })
        .collect();
    if params.method == AssignMethod::Lap {
        let mut perm = vec![usize::MAX; m];
        for part in parts {
            if let Part::Perm(pairs) = part? {
                for (i, j) in pairs {
                    perm[i] = j;
                }
            }
        }
        Ok(Links::Perm(perm))
    } else {
        let mut links = Vec::new();
        for part in parts {
            if let Part::Plan(l) = part? {
                links.extend(l);
            }
        }
        links.sort_unstable_by_key(|l| (l.i, l.j));
        Ok(Links::Plan(links))
    }
}

fn shuffled(m: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let mut v: Vec<usize> = (0..m).collect();
    for k in (1..m).rev() {
        v.swap(k, rng.random_range(0..=k));
    }
    v
}

/// Weights proportional to `f`, or uniform where they sum to zero.
fn normalized(f: &[f64]) -> Vec<f64> {
    let total: f64 = f.iter().sum();
    if total > 0.0 {
        f.iter().map(|x| x / total).collect()
    } else {
        vec![1.0 / f.len() as f64; f.len()]
    }
}

fn solve(
    params: &BlendParams,
    ia: &[usize],
    ib: &[usize],
    a: &[Point],
    fa: &[f64],
    b: &[Point],
    fb: &[f64],
) -> Result<Part, BlendError> {
    let pa: Vec<Point> = ia.iter().map(|&i| a[i]).collect();
    let pb: Vec<Point> = ib.iter().map(|&j| b[j]).collect();
    let wa = normalized(&ia.iter().map(|&i| fa[i]).collect::<Vec<_>>());
    let wb = normalized(&ib.iter().map(|&j| fb[j]).collect::<Vec<_>>());
    let entries = match params.method {
        AssignMethod::Lap => {
            let perm = Lap::new().assign(&pa, &pb)?.perm;
            return Ok(Part::Perm(
                perm.iter()
                    .enumerate()
                    .map(|(k, &l)| (ia[k], ib[l]))
                    .collect(),
            ));
        }
        AssignMethod::Emd => Emd::new().transport(&pa, &wa, &pb, &wb)?.entries,
        AssignMethod::Sinkhorn => {
            Sinkhorn::new()
                .reg(params.sinkhorn_reg)
                .threshold(params.plan_prune)
                .transport(&pa, &wa, &pb, &wb)?
                .entries
        }
        AssignMethod::Ours => {
            return Err(BlendError::BadParameter {
                name: "method",
                value: 0.0,
                expected: "a baseline (lap, emd, sinkhorn) for the full-set assignment",
            });
        }
    };
    Ok(Part::Plan(plan_links(
        &entries,
        (ia, &pa),
        (ib, &pb),
        fa,
        fb,
        params.plan_prune,
    )))
}

/// Particles of a transport plan: entries below `prune` × their row's largest are dropped
/// (a column keeps at least its largest entry), then each kept entry's mass is rescaled to
/// the photon's flux over its row (`from`) and to the sample's flux over its column (`to`),
/// so flux is preserved exactly at t = 0 and t = 1 whatever the plan's marginal error.
///
/// A photon left without a particle (one of zero flux, which the plan gives no mass, or one
/// whose every entry fell below the solver's own threshold) still gets one: it moves to the
/// nearest sample of its chunk (the first on ties), carrying its flux at t = 0 and none at
/// t = 1. So every photon sits at its exact position at t = 0, every particle on a sample at
/// t = 1, and frames keep one barycenter per photon for the metrics. A photon with an entry
/// keeps its largest, so this adds nothing for ordinary inputs. The tuples are the chunk's
/// global indices and its (normalized) positions.
fn plan_links(
    entries: &[PlanEntry],
    (ia, pa): (&[usize], &[Point]),
    (ib, pb): (&[usize], &[Point]),
    fa: &[f64],
    fb: &[f64],
    prune: f64,
) -> Vec<Link> {
    let (n, k) = (ia.len(), ib.len());
    let mut row_max = vec![0.0f64; n];
    let mut col_best: Vec<Option<usize>> = vec![None; k];
    for (e_idx, e) in entries.iter().enumerate() {
        row_max[e.i] = row_max[e.i].max(e.mass);
        let better = col_best[e.j].is_none_or(|c| entries[c].mass < e.mass);
        if better {
            col_best[e.j] = Some(e_idx);
        }
    }
    let mut keep: Vec<bool> = entries
        .iter()
        .map(|e| e.mass > 0.0 && e.mass >= prune * row_max[e.i])
        .collect();
    for c in col_best.iter().flatten() {
        keep[*c] = true;
    }
    let (mut row_sum, mut col_sum) = (vec![0.0f64; n], vec![0.0f64; k]);
    for (e, &kp) in entries.iter().zip(&keep) {
        if kp {
            row_sum[e.i] += e.mass;
            col_sum[e.j] += e.mass;
        }
    }
    let mut links: Vec<Link> = entries
        .iter()
        .zip(&keep)
        .filter(|&(e, &kp)| kp && e.mass > 0.0)
        .map(|(e, _)| {
            let (gi, gj) = (ia[e.i], ib[e.j]);
            Link {
                i: gi,
                j: gj,
                from: fa[gi] * e.mass / row_sum[e.i],
                to: fb[gj] * e.mass / col_sum[e.j],
            }
        })
        .collect();
    for (r, _) in row_sum.iter().enumerate().filter(|&(_, &s)| s == 0.0) {
        let d2 = |b: &Point| (b[0] - pa[r][0]).powi(2) + (b[1] - pa[r][1]).powi(2);
        let mut best = 0;
        for (c, b) in pb.iter().enumerate().skip(1) {
            if d2(b) < d2(&pb[best]) {
                best = c;
            }
        }
        links.push(Link {
            i: ia[r],
            j: ib[best],
            from: fa[ia[r]],
            to: 0.0,
        });
    }
    links
}

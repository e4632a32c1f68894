//! Entropic optimal transport (`sinkhorn`), log-domain stabilized, DESIGN.md §2 "Baselines".
//!
//! Solves `min ⟨C, P⟩ − ε H(P)` over plans P with the given marginals, C_ij = ‖a_i − b_j‖,
//! H(P) = −Σ P_ij (ln P_ij − 1), by Sinkhorn's alternating scaling. The unique solution is
//! `P_ij = exp((f_i + g_j − C_ij)/ε)` for dual potentials f, g; this is the plan POT's
//! `ot.sinkhorn(a, b, C, ε)` converges to.
//!
//! # How it stays stable and fast
//!
//! * **Log-domain stabilization with absorption** (Schmitzer 2016): the plan is kept as
//!   `P = diag(e^α) K̃ diag(e^β)` with `K̃_ij = exp((f_i + g_j − C_ij)/ε)`. When a log-scaling
//!   |α_i| or |β_j| exceeds 200 it is absorbed into f, g and K̃ is rebuilt. Every rebuild also
//!   shifts f and g so that each row and each column of K̃ has maximum exactly 1 (the shift is
//!   carried by α, β, so the plan does not change; columns are only rescaled when their
//!   maximum is below e^−40). Hence no entry overflows, no row or column of K̃ underflows
//!   to zero, whatever ε (tested from 1 down to 10⁻³), and scalings are clamped to
//!   |α|, |β| ≤ 350 so that e^α never overflows in between.
//! * **One memory pass per iteration**: a row's sum `(K̃ v)_i` gives the new α_i at once, and
//!   the same row, still in cache, is added into the column sums `K̃ᵀ u` with the new u_i.
//! * **Safeguarded over-relaxation** (Thibault, Chizat, Dossal, Papadakis 2017; Lehmann et al.
//!   2021): α ← α + ω (α_sinkhorn − α) with ω ∈ [1, 2). ω starts at 1, is set after 10
//!   iterations from the observed contraction κ by Young's rule ω = 2 / (1 + √(1 − κ)), and is
//!   raised every 10 iterations from the rate observed under the current ω. Per coordinate,
//!   ω is reduced until the dual objective does not decrease, which keeps global convergence.
//!   It converges to the same fixed point as plain Sinkhorn, in 3–6× fewer iterations at
//!   ε = 10⁻².
//! * Rows are processed in parallel in fixed blocks whose partial column sums are added in
//!   block order: the result is bit-identical for any number of rayon threads.
//!
//! # Stopping rule
//!
//! After each iteration the current plan's marginal violation is measured exactly,
//! `err = (Σ_i |Σ_j P_ij − a_i| + Σ_j |Σ_i P_ij − b_j|) / total mass`, and the iteration
//! stops as soon as `err ≤ tol` (default 10⁻⁹) or after `max_iterations` (default 10 000)
//! iterations. This L1 criterion over both marginals is at least as strict as POT's at the
//! same threshold (POT: the Euclidean norm of the column violation alone). If the iteration
//! cap is hit first, the plan reached is returned as is: check `marginal_error`.
//!
//! # Sparse plan
//!
//! [`TransportPlan::entries`] keeps the entries with mass above
//! `threshold · total / (|A|·|B|)` (default `threshold` = 10⁻¹²). The dropped mass totals at
//! most `threshold · total`, so the sparse plan's marginals are within
//! `(tol + threshold) · total` of the weights in the L1 sense, and `cost` (taken over the kept
//! entries) is within `threshold · total · max C` of the dense plan's cost.

use crate::emd::{Geometry, Support, validate_weights};
use crate::{
    AssignError, Assigner, Assignment, EnergyParams, Norm, PlanEntry, Point, Transport,
    TransportPlan, info_for,
};
use rayon::prelude::*;

/// |α|, |β| above this are absorbed into the potentials (K̃ is rebuilt). Entries of K̃ that
/// underflow (< e^−708) then stand for plan entries below e^(−708 + 2·200) ≈ 10⁻¹³⁴: nothing.
const ABSORB: f64 = 200.0;
/// Hard clamp of the log-scalings between rebuilds (e^350 · |B| cannot overflow).
const CLAMP: f64 = 350.0;
/// Kernel columns whose maximum is below e^−COL_FLOOR are rescaled to maximum 1.
const COL_FLOOR: f64 = 40.0;
/// Iterations at ω = 1 before the first estimate of the contraction rate.
const WARMUP: usize = 10;
/// Iterations between two re-estimates of ω.
const WINDOW: usize = 10;
/// Largest relaxation parameter used.
const OMEGA_MAX: f64 = 1.99;

/// `sinkhorn`: entropic optimal transport with ground cost ‖a − b‖ (see the module docs).
///
/// As a [`Transport`] it returns the entropic plan (sparse, see its threshold). As an
/// [`Assigner`] it transports uniform weights 1/m between equal-size sets and rounds the plan
/// to the permutation maximizing Σ_i P_{i σ(i)} (an exact LAP on −P); `info.cost` is the
/// transport cost ⟨C, P⟩ of the entropic plan (not of the permutation), `plan` the entropic
/// plan, `info.marginal_error` that plan's (a plan stopped at the iteration cap is returned
/// as is: check it), and the energy is that of the permutation under the configured β and
/// norm.
///
/// ```
/// use caustic_assign::{Assigner, Emd, Sinkhorn};
/// let a: Vec<[f64; 2]> = (0..6).map(|i| [i as f64 * 0.1, 0.0]).collect();
/// let b: Vec<[f64; 2]> = (0..6).map(|i| [0.55 - i as f64 * 0.1, 0.3]).collect();
/// let s = Sinkhorn::new().reg(1e-3).assign(&a, &b).unwrap();
/// let e = Emd::new().assign(&a, &b).unwrap();
/// // the entropic cost is above the exact one and close to it at small ε
/// let (cs, ce) = (s.info.cost.unwrap(), e.info.cost.unwrap());
/// assert!(cs >= ce - 1e-9 && cs - ce < 1e-2);
/// assert_eq!(s.perm, e.perm);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinkhorn {
    params: EnergyParams,
    reg: f64,
    tol: f64,
    max_iterations: usize,
    threshold: f64,
}

impl Default for Sinkhorn {
    fn default() -> Self {
        Sinkhorn {
            params: EnergyParams::default(),
            reg: 1e-2,
            tol: 1e-9,
            max_iterations: 10_000,
            threshold: 1e-12,
        }
    }
}

impl Sinkhorn {
    /// ε = 10⁻², tol = 10⁻⁹, at most 10 000 iterations, threshold 10⁻¹², default β and norm.
    pub fn new() -> Self {
        Self::default()
    }

    /// Entropic regularization ε, in cost units (default 10⁻²). Must be finite and positive.
    pub fn reg(mut self, eps: f64) -> Self {
        self.reg = eps;
        self
    }

    /// Stop once the L1 marginal violation over total mass is ≤ `tol` (default 10⁻⁹). A
    /// value ≤ 0 or NaN never stops early, so `max_iterations` iterations run.
    pub fn tol(mut self, tol: f64) -> Self {
        self.tol = tol;
        self
    }

    /// Upper bound on iterations (default 10 000).
    pub fn max_iterations(mut self, max_iterations: usize) -> Self {
        self.max_iterations = max_iterations;
        self
    }

    /// Relative threshold of the sparse plan (default 10⁻¹²; negative or NaN counts as 0,
    /// which keeps every positive entry).
    pub fn threshold(mut self, threshold: f64) -> Self {
        self.threshold = threshold;
        self
    }

    /// β of the reported energy (default 4·10⁻⁴).
    pub fn beta(mut self, beta: f64) -> Self {
        self.params.beta = beta;
        self
    }

    /// Norm of the reported energy (default [`Norm::Frobenius`]).
    pub fn norm(mut self, norm: Norm) -> Self {
        self.params.norm = norm;
        self
    }

    fn check_reg(&self) -> Result<(), AssignError> {
        if self.reg.is_finite() && self.reg > 0.0 {
            Ok(())
        } else {
            Err(AssignError::BadRegularization(self.reg))
        }
    }

    /// Validate, then iterate to the stopping rule.
    fn solve(
        &self,
        source: &[Point],
        sw: &[f64],
        target: &[Point],
        tw: &[f64],
    ) -> Result<Solved, AssignError> {
        let (mass, target_mass) = validate_weights(source, sw, target, tw)?;
        self.check_reg()?;
        crate::error::check_dense("sinkhorn", source.len(), target.len())?;
        let sup = Support::new(sw, tw);
        let a: Vec<Point> = sup.src.iter().map(|&i| source[i]).collect();
        let b: Vec<Point> = sup.dst.iter().map(|&j| target[j]).collect();
        let geo = Geometry::new(&a, &b);
        let wa: Vec<f64> = sup.a.iter().map(|w| w / mass).collect();
        let wb: Vec<f64> = sup.b.iter().map(|w| w / target_mass).collect();
        let mut s = Solver::new(geo, wa, wb, self.reg);
        let tol = if self.tol.is_nan() { -1.0 } else { self.tol };
        let iterations = s.run(tol, self.max_iterations);
        let threshold = if self.threshold >= 0.0 {
            self.threshold
        } else {
            0.0
        };
        Ok(Solved {
            s,
            sup,
            mass,
            iterations,
            threshold,
        })
    }
}

/// A finished iteration and what is needed to report it.
struct Solved {
    s: Solver,
    sup: Support,
    mass: f64,
    iterations: usize,
    threshold: f64,
}

impl Solved {
    /// The thresholded plan in original indices, its cost and its largest marginal
    /// deviation from the weights `sw`, `tw` (original indices), in row order.
    fn plan(&self, sw: &[f64], tw: &[f64]) -> (Vec<PlanEntry>, f64, f64) {
        let s = &self.s;
        let n = s.n;
        let cut = self.threshold / (s.m as f64 * n as f64);
        let v: Vec<f64> = s.beta.iter().map(|x| x.exp()).collect();
        type Block = (Vec<PlanEntry>, f64, Vec<f64>, Vec<f64>);
        let blocks: Vec<Block> = (0..s.nblocks)
            .into_par_iter()
            .map(|blk| {
                let mut out = Vec::new();
                let mut cost = 0.0;
                let mut crow = vec![0.0; n];
                let mut cols = vec![0.0; n];
                let mut rows = Vec::new();
                for i in s.block_rows(blk) {
                    s.geo.cost_row(i, &mut crow);
                    let ui = s.alpha[i].exp();
                    let krow = &s.k[i * n..(i + 1) * n];
                    let mut row = 0.0;
                    for j in 0..n {
                        let p = krow[j] * ui * v[j];
                        if p > cut {
                            let mass = p * self.mass;
                            cost += mass * crow[j];
                            row += mass;
                            cols[j] += mass;
                            out.push(PlanEntry {
                                i: self.sup.src[i],
                                j: self.sup.dst[j],
                                mass,
                            });
                        }
                    }
                    rows.push(row);
                }
                (out, cost, rows, cols)
            })
            .collect();
        let mut entries = Vec::with_capacity(blocks.iter().map(|b| b.0.len()).sum());
        let mut cost = 0.0;
        let mut rows = Vec::with_capacity(s.m);
        let mut cols = vec![0.0; n];
        for (e, c, r, cs) in blocks {
            entries.extend(e);
            cost += c;
            rows.extend(r);
            for (x, y) in cols.iter_mut().zip(cs) {
                *x += y;
            }
        }
        // points of zero weight carry nothing and deviate by nothing
        let dev = |sums: &[f64], idx: &[usize], w: &[f64]| {
            sums.iter()
                .zip(idx)
                .map(|(x, &k)| (x - w[k]).abs())
                .fold(0.0f64, f64::max)
        };
        let err = dev(&rows, &self.sup.src, sw).max(dev(&cols, &self.sup.dst, tw));
        (entries, cost, err)
    }
}

impl Transport for Sinkhorn {
    /// The entropic plan; `iterations` counts Sinkhorn iterations (one u and one v update).
    ///
    /// Errors: those of [`Emd`](crate::Emd)'s transport (empty, non-finite or out-of-range
    /// sets, weight count, negative/NaN weights, zero total, unbalanced totals, sets too
    /// large for dense matrices), and [`AssignError::BadRegularization`] for ε ≤ 0 or
    /// non-finite.
    fn transport(
        &self,
        source: &[Point],
        source_weights: &[f64],
        target: &[Point],
        target_weights: &[f64],
    ) -> Result<TransportPlan, AssignError> {
        let start = std::time::Instant::now();
        let solved = self.solve(source, source_weights, target, target_weights)?;
        let (entries, cost, marginal_error) = solved.plan(source_weights, target_weights);
        Ok(TransportPlan {
            entries,
            cost,
            marginal_error,
            iterations: solved.iterations,
            seconds: start.elapsed().as_secs_f64(),
        })
    }
}

impl Assigner for Sinkhorn {
    fn name(&self) -> &'static str {
        "sinkhorn"
    }

    fn assign(&self, source: &[Point], target: &[Point]) -> Result<Assignment, AssignError> {
        let start = std::time::Instant::now();
        crate::validate_pair(source, target)?;
        self.params.validate()?;
        crate::error::check_dense("sinkhorn", source.len(), target.len())?;
        let m = source.len();
        let w = vec![1.0 / m as f64; m];
        let solved = self.solve(source, &w, target, &w)?;
        let (plan, cost, marginal_error) = solved.plan(&w, &w);
        // Round: maximize Σ P_iσ(i), i.e. an exact LAP on −m·P (entries in [−1, 0]).
        let s = &solved.s;
        let v: Vec<f64> = s.beta.iter().map(|x| x.exp()).collect();
        let mut neg = vec![0.0; m * m];
        neg.par_chunks_mut(m).enumerate().for_each(|(i, row)| {
            let ui = s.alpha[i].exp();
            let krow = &s.k[i * m..(i + 1) * m];
            for j in 0..m {
                row[j] = -(krow[j] * ui * v[j]) * m as f64;
            }
        });
        let sol = crate::lap::solve_dense(&neg, m)?;
        let mut info = info_for(
            "sinkhorn",
            source,
            target,
            &sol.row_to_col,
            self.params,
            Some(cost),
            solved.iterations,
            start,
        );
        // the rounded permutation hides a plan that never converged: report how far it is
        info.marginal_error = Some(marginal_error);
        Ok(Assignment {
            perm: sol.row_to_col,
            plan: Some(plan),
            info,
        })
    }
}

// ---------------------------------------------------------------------------------------------

/// Stabilized Sinkhorn state on the positive-weight support, masses normalized to 1.
struct Solver {
    geo: Geometry,
    m: usize,
    n: usize,
    eps: f64,
    a: Vec<f64>,
    b: Vec<f64>,
    ln_a: Vec<f64>,
    ln_b: Vec<f64>,
    /// Absorbed potentials (cost units).
    f: Vec<f64>,
    g: Vec<f64>,
    /// Log-scalings: P = diag(e^α) K̃ diag(e^β).
    alpha: Vec<f64>,
    beta: Vec<f64>,
    /// K̃, row-major m×n.
    k: Vec<f64>,
    rows_per_block: usize,
    nblocks: usize,
    /// Per-block partial column sums, nblocks × n.
    partial: Vec<f64>,
    colsum: Vec<f64>,
    v: Vec<f64>,
}

impl Solver {
    fn new(geo: Geometry, a: Vec<f64>, b: Vec<f64>, eps: f64) -> Self {
        let (m, n) = (a.len(), b.len());
        // At most 64 blocks (bounded scratch), at least 16 rows each; depends on m only.
        let rows_per_block = m.div_ceil(64).max(16);
        let nblocks = m.div_ceil(rows_per_block);
        let mut s = Solver {
            geo,
            m,
            n,
            eps,
            ln_a: a.iter().map(|x| x.ln()).collect(),
            ln_b: b.iter().map(|x| x.ln()).collect(),
            a,
            b,
            f: vec![0.0; m],
            g: vec![0.0; n],
            alpha: vec![0.0; m],
            beta: vec![0.0; n],
            k: vec![0.0; m * n],
            rows_per_block,
            nblocks,
            partial: vec![0.0; nblocks * n],
            colsum: vec![0.0; n],
            v: vec![0.0; n],
        };
        s.rebuild();
        s
    }

    fn block_rows(&self, blk: usize) -> std::ops::Range<usize> {
        let r0 = blk * self.rows_per_block;
        r0..(r0 + self.rows_per_block).min(self.m)
    }

    /// Absorb α, β into f, g and rebuild K̃ with every row maximum equal to 1 and every
    /// column maximum in [e^−40, 1].
    fn rebuild(&mut self) {
        let (n, eps) = (self.n, self.eps);
        for (f, a) in self.f.iter_mut().zip(&mut self.alpha) {
            *f += eps * *a;
            *a = 0.0;
        }
        for (g, b) in self.g.iter_mut().zip(&mut self.beta) {
            *g += eps * *b;
            *b = 0.0;
        }
        // One pass: K̃_ij = exp(E_ij − R_i), R_i the row maximum of the exponents
        // E_ij = (f_i + g_j − C_ij)/ε, computed in a row buffer while it is in cache; and the
        // per-block column maxima Q_j of E − R (so column j of K̃ has maximum e^{Q_j}).
        let rpb = self.rows_per_block;
        let (geo, f, g) = (&self.geo, &self.f, &self.g);
        let row_max: Vec<f64> = self
            .k
            .par_chunks_mut(rpb * n)
            .zip(self.partial.par_chunks_mut(n))
            .enumerate()
            .flat_map_iter(|(blk, (kb, cmax))| {
                cmax.fill(f64::NEG_INFINITY);
                let mut rmax = Vec::with_capacity(rpb);
                for (li, krow) in kb.chunks_mut(n).enumerate() {
                    let i = blk * rpb + li;
                    geo.cost_row(i, krow);
                    let fi = f[i];
                    let mut mx = f64::NEG_INFINITY;
                    for (x, gj) in krow.iter_mut().zip(g) {
                        *x = (fi + gj - *x) / eps;
                        mx = if *x > mx { *x } else { mx };
                    }
                    for (x, c) in krow.iter_mut().zip(cmax.iter_mut()) {
                        let e = *x - mx;
                        *c = if e > *c { e } else { *c };
                        *x = exp_nonpos(e);
                    }
                    rmax.push(mx);
                }
                rmax
            })
            .collect();
        let mut col_max = vec![f64::NEG_INFINITY; n];
        for part in self.partial.chunks(n) {
            for (c, p) in col_max.iter_mut().zip(part) {
                *c = c.max(*p);
            }
        }
        // Columns whose maximum is below e^−40 are rescaled to maximum 1. If one is below
        // e^−600, its entries may have underflowed: recompute those columns from E.
        let low = col_max.iter().fold(0.0f64, |a, &q| a.min(q));
        if low < -COL_FLOOR {
            let scale: Vec<f64> = col_max
                .iter()
                .map(|&q| if q < -COL_FLOOR { (-q).exp() } else { 1.0 })
                .collect();
            let (cm, sc) = (&col_max, &scale);
            let (f, g) = (&self.f, &self.g);
            self.k.par_chunks_mut(n).enumerate().for_each(|(i, krow)| {
                for (x, s) in krow.iter_mut().zip(sc) {
                    *x *= s;
                }
                if low < -600.0 {
                    let (ri, fi) = (row_max[i], f[i]);
                    for (j, x) in krow.iter_mut().enumerate() {
                        if cm[j] < -600.0 {
                            let e = (fi + g[j] - geo.cost(i, j)) / eps - ri;
                            *x = exp_nonpos(e - cm[j]);
                        }
                    }
                }
            });
        }
        // Shift the potentials; carry the shift in the scalings when it is moderate (the
        // plan is unchanged), otherwise restart that scaling at 0.
        for (i, &r) in row_max.iter().enumerate() {
            self.f[i] -= eps * r;
            if r.abs() <= ABSORB {
                self.alpha[i] = r;
            }
        }
        for (j, &q) in col_max.iter().enumerate() {
            if q < -COL_FLOOR {
                self.g[j] -= eps * q;
                if q.abs() <= ABSORB {
                    self.beta[j] = q;
                }
            }
        }
    }

    /// Iterate until the marginal violation is ≤ tol or `max_iter` iterations ran.
    fn run(&mut self, tol: f64, max_iter: usize) -> usize {
        let mut omega = 1.0f64;
        let mut steps: Vec<f64> = Vec::new();
        let mut it = 0;
        while it < max_iter {
            it += 1;
            let (err, step_u) = self.sweep(omega);
            if err <= tol {
                break;
            }
            let step_v = self.update_beta(omega);
            steps.push((step_u + step_v).sqrt());
            omega = next_omega(omega, &steps);
            let big = |x: &[f64]| x.iter().any(|v| v.abs() > ABSORB);
            if big(&self.alpha) || big(&self.beta) {
                self.rebuild();
            }
        }
        it
    }

    /// The u half-step, fused with the column sums of the new plan. Returns the L1 marginal
    /// violation of the plan (new α, current β) and Σ Δα².
    fn sweep(&mut self, omega: f64) -> (f64, f64) {
        let n = self.n;
        let rpb = self.rows_per_block;
        let theta = omega - 1.0;
        for (v, b) in self.v.iter_mut().zip(&self.beta) {
            *v = b.exp();
        }
        let (k, v, a, ln_a) = (&self.k, &self.v, &self.a, &self.ln_a);
        let stats: Vec<(f64, f64)> = self
            .alpha
            .par_chunks_mut(rpb)
            .zip(self.partial.par_chunks_mut(n))
            .enumerate()
            .map(|(blk, (al, part))| {
                part.fill(0.0);
                let (mut err, mut step) = (0.0, 0.0);
                // Rows go in groups of four: the dot products share the loads of v, the
                // column updates share the loads and stores of the partial sums.
                let r0 = blk * rpb;
                let mut li = 0;
                while li < al.len() {
                    let g = (al.len() - li).min(4);
                    let rows: [&[f64]; 4] = std::array::from_fn(|r| {
                        let i = r0 + li + r.min(g - 1);
                        &k[i * n..(i + 1) * n]
                    });
                    let c = dot4(rows, v);
                    let mut u = [0.0; 4];
                    for r in 0..g {
                        let i = r0 + li + r;
                        let ai = &mut al[li + r];
                        // t = ln(row sum / a_i); Sinkhorn sets α_i −= t, relaxation −= (1+θ)t
                        let old = *ai;
                        let t = old + c[r].ln() - ln_a[i];
                        let th = safe_theta(t, theta);
                        let new = (old - (1.0 + th) * t).clamp(-CLAMP, CLAMP);
                        step += (new - old) * (new - old);
                        *ai = new;
                        // the new row sum is a_i · e^{t + new − old}
                        err += a[i] * (t + (new - old)).exp_m1().abs();
                        u[r] = new.exp();
                    }
                    // rows repeated to fill a short group get weight 0
                    axpy4(part, rows, u);
                    li += g;
                }
                (err, step)
            })
            .collect();
        let mut err = 0.0;
        let mut step = 0.0;
        for (e, s) in stats {
            err += e;
            step += s;
        }
        self.colsum.fill(0.0);
        for part in self.partial.chunks(n) {
            for (c, p) in self.colsum.iter_mut().zip(part) {
                *c += p;
            }
        }
        for ((c, v), b) in self.colsum.iter().zip(&self.v).zip(&self.b) {
            err += (c * v - b).abs();
        }
        (err, step)
    }

    /// The v half-step from the column sums of the last sweep. Returns Σ Δβ².
    fn update_beta(&mut self, omega: f64) -> f64 {
        let theta = omega - 1.0;
        let mut step = 0.0;
        for j in 0..self.n {
            let t = self.beta[j] + self.colsum[j].ln() - self.ln_b[j];
            let th = safe_theta(t, theta);
            let new = (self.beta[j] - (1.0 + th) * t).clamp(-CLAMP, CLAMP);
            step += (new - self.beta[j]) * (new - self.beta[j]);
            self.beta[j] = new;
        }
        step
    }
}

/// The relaxation for the next iteration from the history of step norms.
fn next_omega(omega: f64, steps: &[f64]) -> f64 {
    let it = steps.len();
    let rate = |w: usize| (steps[it - 1] / steps[it - 1 - w]).powf(1.0 / w as f64);
    if it == WARMUP {
        // plain Sinkhorn contracts like κ; Young: ω* = 2 / (1 + √(1 − κ))
        let kappa = rate(5);
        if kappa.is_finite() && kappa > 0.0 {
            return young(kappa.min(1.0));
        }
    } else if it > WARMUP && (it - WARMUP).is_multiple_of(WINDOW) {
        // under ω the slow mode contracts like ρ with (ρ + ω − 1)² = ρ ω² κ
        let rho = rate(WINDOW);
        if rho.is_finite() && rho > 0.0 && rho < 1.0 {
            let kappa = ((rho + omega - 1.0).powi(2) / (rho * omega * omega)).min(1.0);
            let cand = young(kappa);
            if cand > omega {
                return omega + 0.5 * (cand - omega);
            }
        }
    }
    omega
}

fn young(kappa: f64) -> f64 {
    (2.0 / (1.0 + (1.0 - kappa).max(0.0).sqrt())).clamp(1.0, OMEGA_MAX)
}

/// Largest θ' ∈ {θ, θ/2, θ/4, …, 0} such that the relaxed step does not decrease the dual.
///
/// Along one coordinate the dual is φ(x) = a x − c eˣ (up to constants) with maximizer x*;
/// with t = x − x*, the step x ← x − (1 + θ') t keeps φ from decreasing iff
/// h(−θ' t) ≥ h(t) for h(s) = s − eˢ. For t ≥ 0 that holds for every θ' ≤ 1; for t = −τ < 0
/// it reads (e^{θ'τ} − 1 − θ'τ) ≤ (e^{−τ} − 1 + τ), evaluated with expm1 (well conditioned).
#[inline]
fn safe_theta(t: f64, theta: f64) -> f64 {
    if t >= 0.0 || theta <= 0.0 {
        return theta;
    }
    let tau = -t;
    let rhs = (-tau).exp_m1() + tau;
    let mut th = theta;
    while th >= 1e-3 {
        let x = th * tau;
        if x.exp_m1() - x <= rhs {
            return th;
        }
        th *= 0.5;
    }
    0.0
}

/// Σ_j x_rj y_j for four rows, two lanes each (fixed order).
#[inline]
fn dot4(x: [&[f64]; 4], y: &[f64]) -> [f64; 4] {
    let n = y.len();
    let mut acc = [[0.0f64; 2]; 4];
    let pairs = n / 2;
    for c in 0..pairs {
        let j = 2 * c;
        for l in 0..2 {
            let yj = y[j + l];
            for r in 0..4 {
                acc[r][l] += x[r][j + l] * yj;
            }
        }
    }
    let mut out = [0.0; 4];
    for r in 0..4 {
        out[r] = acc[r][0] + acc[r][1];
        for j in 2 * pairs..n {
            out[r] += x[r][j] * y[j];
        }
    }
    out
}

/// out += Σ_r s_r · x_r over four rows.
#[inline]
fn axpy4(out: &mut [f64], x: [&[f64]; 4], s: [f64; 4]) {
    for (j, o) in out.iter_mut().enumerate() {
        *o += (x[0][j] * s[0] + x[1][j] * s[1]) + (x[2][j] * s[2] + x[3][j] * s[3]);
    }
}

/// eˣ for x ≤ 0 (within 2 ulp of `f64::exp`; 0 below −708), written so that it vectorizes:
/// Cody–Waite reduction x = k ln2 + r, |r| ≤ ln2/2, a degree-13 Taylor polynomial for eʳ,
/// and 2ᵏ assembled from the exponent bits.
#[inline(always)]
pub(crate) fn exp_nonpos(x: f64) -> f64 {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000); // ln 2, high 32 bits
    const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76); // ln 2 − LN2_HI
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 · 2⁵², rounds to integer
    let xc = if x < -708.0 { -708.0 } else { x };
    let xc = if xc > 0.0 { 0.0 } else { xc };
    let t = xc * LOG2E + SHIFT;
    let kf = t - SHIFT;
    let ki = (t.to_bits() as i64).wrapping_sub(SHIFT.to_bits() as i64);
    let r = (xc - kf * LN2_HI) - kf * LN2_LO;
    let mut p = 1.0 / 6_227_020_800.0; // 1/13!
    p = p * r + 1.0 / 479_001_600.0;
    p = p * r + 1.0 / 39_916_800.0;
    p = p * r + 1.0 / 3_628_800.0;
    p = p * r + 1.0 / 362_880.0;
    p = p * r + 1.0 / 40_320.0;
    p = p * r + 1.0 / 5_040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    let scale = f64::from_bits(((ki + 1023) as u64) << 52);
    if x < -708.0 { 0.0 } else { p * scale }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_exp_matches_std() {
        let mut worst = 0.0f64;
        let mut x = -707.9;
        while x <= 0.0 {
            let (a, b) = (exp_nonpos(x), x.exp());
            worst = worst.max(((a - b) / b).abs());
            x += 0.0137;
        }
        assert!(worst < 4.5e-16, "worst relative error {worst:e}");
        assert_eq!(exp_nonpos(0.0), 1.0);
        assert_eq!(exp_nonpos(-800.0), 0.0);
        assert_eq!(exp_nonpos(f64::NEG_INFINITY), 0.0);
    }

    #[test]
    fn safeguard_never_decreases_the_dual() {
        // φ(x) = x − eˣ around x* = 0: relaxed steps from x = t must not go below φ(t)
        let h = |s: f64| s - s.exp();
        for &t in &[-40.0, -5.0, -1.0, -0.3, -1e-3, 1e-3, 0.5, 3.0, 30.0] {
            for &theta in &[0.0, 0.5, 0.9, 0.99] {
                let th = safe_theta(t, theta);
                assert!((0.0..=theta).contains(&th));
                assert!(h(-th * t) >= h(t) - 1e-15, "t {t} theta {theta} -> {th}");
            }
        }
        // small deviations keep the full relaxation
        assert_eq!(safe_theta(-1e-4, 0.9), 0.9);
    }
}

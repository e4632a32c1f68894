//! Exact linear assignment: `lap`, the β = 1 special case of the energy (paper §8.1).
//!
//! [`solve_dense`] is exact for any finite dense cost matrix. It runs in two stages:
//!
//! 1. an ε-scaled forward auction (Bertsekas) whose prices are nearly optimal duals;
//! 2. the shortest-augmenting-path algorithm of Jonker and Volgenant (1987) warm-started from
//!    those prices: every row takes its cheapest column, and the few rows that collide are
//!    augmented along shortest alternating paths, which makes the result exactly optimal.
//!
//! On the Euclidean costs of caustic-like point sets the classic cold-started JV
//! ([`solve_dense_jv`], kept as a reference) leaves half of the rows to the O(n²)-per-row
//! augmentation; the auction leaves almost none (n = 2000: about 50 instead of 1000).

use crate::{AssignError, Assigner, Assignment, EnergyParams, Norm, Point, info_for};
use faer::traits::pulp::{Arch, Simd, WithSimd};

const NONE: usize = usize::MAX;

/// An optimal assignment of a square cost matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct LapSolution {
    /// `row_to_col[i]` = column assigned to row i.
    pub row_to_col: Vec<usize>,
    /// Total cost `Σ_i c[i][row_to_col[i]]`.
    pub cost: f64,
    /// Column potentials v of an optimal dual: c_ij − v_j ≥ min_k (c_ik − v_k) for all i, j,
    /// with equality on the assignment.
    pub col_potential: Vec<f64>,
    /// Rows that went through the augmentation phase.
    pub augmentations: usize,
}

/// Minimize `Σ_i cost[i·n + row_to_col[i]]` over permutations, exactly.
///
/// `cost` is row-major n×n with finite entries. Costs so large that the auction's prices
/// could overflow (a range beyond about `f64::MAX / 100`) are solved by the cold-started JV
/// on the costs scaled by 2⁻⁸, which is exact but for subnormal costs; the potentials are
/// scaled back (shifted to centre them), and are ±∞ only where no shift makes them finite.
///
/// Errors: n = 0, `cost.len()` ≠ n² (n² overflowing included), a non-finite cost.
///
/// ```
/// use caustic_assign::lap::solve_dense;
/// let c = [4.0, 1.0, 3.0,
///          2.0, 0.0, 5.0,
///          3.0, 2.0, 2.0];
/// let s = solve_dense(&c, 3).unwrap();
/// assert_eq!(s.row_to_col, vec![1, 0, 2]);
/// assert_eq!(s.cost, 5.0);
/// ```
pub fn solve_dense(cost: &[f64], n: usize) -> Result<LapSolution, AssignError> {
    check_dense(cost, n)?;
    let (lo, hi) = min_max(cost);
    let range = hi - lo;
    if range <= 0.0 {
        // all costs equal: every permutation is optimal
        return Ok(jv(cost, n, Some(&vec![0.0; n])));
    }
    // ε down to 10⁻⁶ of the range per row: finer prices save no augmentations worth their
    // extra auction phases.
    let eps = (range * 0.25, range * 1e-6 / n as f64, 8.0);
    if !prices_fit(price_bound((lo, hi), (0.0, 0.0), eps)) {
        // costs near ±f64::MAX (hi − lo may be ∞): the auction's prices could reach ∞,
        // and JV warm-started from them is not optimal
        return Ok(jv_scaled(cost, n));
    }
    let (_, prices) = auction_bounded(cost, (lo, hi), n, vec![0.0; n], eps, true);
    let v: Vec<f64> = prices.iter().map(|p| -p).collect();
    Ok(jv(cost, n, Some(&v)))
}

/// The power of two [`jv_scaled`] scales costs by: ranges up to 2·`f64::MAX` come down to
/// `f64::MAX` / 128, far enough for JV's potentials and reduced costs (a few ranges).
const SCALE_DOWN: f64 = 1.0 / 256.0;

/// Cold JV on `cost` · [`SCALE_DOWN`], for costs too large for [`solve_dense`]'s auction. A
/// power-of-two scaling rounds nothing but subnormals, so JV takes the same steps as on the
/// costs themselves with an unbounded exponent; the cost is summed from the originals.
fn jv_scaled(cost: &[f64], n: usize) -> LapSolution {
    let scaled: Vec<f64> = cost.iter().map(|&c| c * SCALE_DOWN).collect();
    let mut sol = jv(&scaled, n, None);
    sol.cost = (0..n).map(|i| cost[i * n + sol.row_to_col[i]]).sum();
    // potentials are defined up to a common shift: centre them before scaling back, so
    // that they overflow only when their spread does
    let (lo, hi) = min_max(&sol.col_potential);
    let mid = lo / 2.0 + hi / 2.0;
    for v in &mut sol.col_potential {
        *v = (*v - mid) / SCALE_DOWN;
    }
    sol
}

/// The classic cold-started Jonker–Volgenant algorithm (column reduction, reduction transfer,
/// augmenting row reduction, augmentation). Exact; a reference beside [`solve_dense`].
pub fn solve_dense_jv(cost: &[f64], n: usize) -> Result<LapSolution, AssignError> {
    check_dense(cost, n)?;
    Ok(jv(cost, n, None))
}

/// [`solve_dense`] warm-started from given column potentials (for example those of a
/// previous, similar problem): fast when they are nearly optimal. The result is always a
/// permutation, optimal up to the rounding of the reduced costs `c − v`, about
/// n · ulp(max |v|): exact in practice while the potentials stay within ~10⁸ of the cost
/// scale, not beyond (costs in [0, 1), potentials up to 10¹⁵: 78 of 600 problems with
/// n ≤ 7 missed the optimum, by up to 0.18; up to 10¹²: none).
///
/// Errors: those of [`solve_dense`], `col_potential.len()` ≠ n
/// ([`AssignError::SizeMismatch`]), a non-finite potential ([`AssignError::NonFinitePrice`]).
pub fn solve_dense_warm(
    cost: &[f64],
    n: usize,
    col_potential: &[f64],
) -> Result<LapSolution, AssignError> {
    check_dense(cost, n)?;
    if col_potential.len() != n {
        return Err(AssignError::SizeMismatch {
            source_len: n,
            target_len: col_potential.len(),
        });
    }
    check_prices(col_potential)?;
    Ok(jv(cost, n, Some(col_potential)))
}

/// (min, max) of the values (NaN ignored, as by [`f64::min`]), in eight independent lanes:
/// a single running min is a chain of dependent operations, several times slower on the
/// m² entries of a cost matrix. The order does not matter to the result.
pub(crate) fn min_max(x: &[f64]) -> (f64, f64) {
    let mut acc = Bounds8::new();
    let chunks = x.chunks_exact(8);
    let rest = chunks.remainder();
    for ch in chunks {
        acc.add(ch);
    }
    acc.add(rest);
    acc.finish()
}

/// Running (min, max) in eight lanes. Plain comparisons rather than [`f64::min`]/`max`:
/// the lanes start at ±∞ and a NaN compares false, so a NaN is skipped exactly as those
/// skip it, while the compiler turns the comparisons into vector min/max instructions
/// (with `f64::min`'s NaN handling the loop stayed scalar: 8 instructions an entry, ~19 %
/// of `greedy`'s samples at m = 300 in Frank–Wolfe's cost fill, 2026-12-21).
#[derive(Clone, Copy)]
pub(crate) struct Bounds8 {
    lo: [f64; 8],
    hi: [f64; 8],
}

impl Bounds8 {
    #[inline(always)]
    pub(crate) fn new() -> Self {
        Self {
            lo: [f64::INFINITY; 8],
            hi: [f64::NEG_INFINITY; 8],
        }
    }

    /// Up to eight values, value k into lane k.
    #[inline(always)]
    pub(crate) fn add(&mut self, v: &[f64]) {
        for ((lo, hi), &x) in self.lo.iter_mut().zip(&mut self.hi).zip(v) {
            *lo = if x < *lo { x } else { *lo };
            *hi = if x > *hi { x } else { *hi };
        }
    }

    #[inline(always)]
    pub(crate) fn finish(&self) -> (f64, f64) {
        (
            self.lo.iter().fold(f64::INFINITY, |a, &b| a.min(b)),
            self.hi.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b)),
        )
    }
}

fn check_dense(cost: &[f64], n: usize) -> Result<(), AssignError> {
    if n == 0 {
        return Err(AssignError::Empty(crate::Side::Source));
    }
    // unchecked, n = 2³² would pass an empty slice (n² wraps to 0)
    if n.checked_mul(n) != Some(cost.len()) {
        return Err(AssignError::SizeMismatch {
            source_len: n,
            target_len: cost.len() / n,
        });
    }
    if let Some(k) = cost.iter().position(|c| !c.is_finite()) {
        return Err(AssignError::NonFiniteCost {
            row: k / n,
            col: k % n,
            value: cost[k],
        });
    }
    Ok(())
}

fn check_prices(prices: &[f64]) -> Result<(), AssignError> {
    match prices.iter().position(|p| !p.is_finite()) {
        Some(col) => Err(AssignError::NonFinitePrice {
            col,
            value: prices[col],
        }),
        None => Ok(()),
    }
}

/// JV from scratch (`warm = None`) or from column potentials `warm`: every row then takes its
/// cheapest column under those potentials if it is still free, which keeps the dual
/// feasible, and only the rows that collide go on to augmentation.
fn jv(c: &[f64], n: usize, warm: Option<&[f64]>) -> LapSolution {
    let row = |i: usize| &c[i * n..(i + 1) * n];
    let mut rowsol = vec![NONE; n];
    let mut colsol = vec![NONE; n];
    let mut v = vec![0.0f64; n];
    let mut free: Vec<usize> = Vec::with_capacity(n);
    if let Some(w) = warm {
        v.copy_from_slice(w);
        for (i, sol) in rowsol.iter_mut().enumerate() {
            let r = row(i);
            let (mut jmin, mut min) = (0, r[0] - v[0]);
            for (j, (&cij, &vj)) in r.iter().zip(&v).enumerate().skip(1) {
                let h = cij - vj;
                if h < min {
                    min = h;
                    jmin = j;
                }
            }
            if colsol[jmin] == NONE {
                colsol[jmin] = i;
                *sol = jmin;
            } else {
                free.push(i);
            }
        }
    } else {
        cold_start(c, n, &mut rowsol, &mut colsol, &mut v, &mut free);
    }

    // Augmenting row reduction, two rounds. A step budget guards against the slow cycling
    // that floating-point reductions can cause; leftovers go to the exact augmentation.
    for _round in 0..2 {
        let mut k = 0;
        let prv = std::mem::take(&mut free);
        let mut queue = prv;
        let mut budget = 4 * n + 16;
        while k < queue.len() {
            let i = queue[k];
            k += 1;
            if budget == 0 {
                free.push(i);
                continue;
            }
            budget -= 1;
            let r = row(i);
            let mut umin = r[0] - v[0];
            let mut j1 = 0;
            let mut usubmin = f64::INFINITY;
            let mut j2 = NONE;
            for j in 1..n {
                let h = r[j] - v[j];
                if h < usubmin {
                    if h >= umin {
                        usubmin = h;
                        j2 = j;
                    } else {
                        usubmin = umin;
                        umin = h;
                        j2 = j1;
                        j1 = j;
                    }
                }
            }
            let mut i0 = colsol[j1];
            let strict = umin < usubmin;
            if strict {
                v[j1] -= usubmin - umin;
            } else if i0 != NONE && j2 != NONE {
                j1 = j2;
                i0 = colsol[j2];
            }
            if i0 != NONE {
                rowsol[i0] = NONE;
            }
            rowsol[i] = j1;
            colsol[j1] = i;
            if i0 != NONE {
                if strict {
                    // reprocess the displaced row at once
                    k -= 1;
                    queue[k] = i0;
                } else {
                    free.push(i0);
                }
            }
        }
    }

    // Augmentation by shortest alternating paths (Dijkstra on reduced costs).
    let augmentations = free.len();
    let mut d = vec![0.0f64; n];
    let mut pred = vec![0usize; n];
    let mut collist: Vec<usize> = (0..n).collect();
    for &freerow in &free {
        let r = row(freerow);
        for j in 0..n {
            d[j] = r[j] - v[j];
            pred[j] = freerow;
            collist[j] = j;
        }
        let mut low = 0;
        let mut up = 0;
        let mut last = 0;
        let mut min = 0.0;
        let endofpath;
        'search: loop {
            if up == low {
                last = low;
                min = d[collist[up]];
                up += 1;
                // The scan runs from the old `up` to n while `up` moves: that is the algorithm.
                #[allow(clippy::mut_range_bound)]
                for k in up..n {
                    let j = collist[k];
                    let h = d[j];
                    if h <= min {
                        if h < min {
                            up = low;
                            min = h;
                        }
                        collist[k] = collist[up];
                        collist[up] = j;
                        up += 1;
                    }
                }
                for &j in &collist[low..up] {
                    if colsol[j] == NONE {
                        endofpath = j;
                        break 'search;
                    }
                }
            }
            let j1 = collist[low];
            low += 1;
            let i = colsol[j1];
            let ri = row(i);
            let h = ri[j1] - v[j1] - min;
            let mut k = up;
            while k < n {
                let j = collist[k];
                let v2 = ri[j] - v[j] - h;
                if v2 < d[j] {
                    pred[j] = i;
                    if v2 == min {
                        if colsol[j] == NONE {
                            endofpath = j;
                            break 'search;
                        }
                        collist[k] = collist[up];
                        collist[up] = j;
                        up += 1;
                    }
                    d[j] = v2;
                }
                k += 1;
            }
        }
        // Update the prices of the columns scanned before the last minimum search.
        for &j1 in &collist[..last] {
            v[j1] += d[j1] - min;
        }
        // Flip the alternating path.
        let mut j = endofpath;
        loop {
            let i = pred[j];
            colsol[j] = i;
            std::mem::swap(&mut rowsol[i], &mut j);
            if i == freerow {
                break;
            }
        }
    }

    let cost = (0..n).map(|i| c[i * n + rowsol[i]]).sum();
    LapSolution {
        row_to_col: rowsol,
        cost,
        col_potential: v,
        augmentations,
    }
}

/// Column reduction and reduction transfer (the opening of JV).
fn cold_start(
    c: &[f64],
    n: usize,
    rowsol: &mut [usize],
    colsol: &mut [usize],
    v: &mut [f64],
    free: &mut Vec<usize>,
) {
    let row = |i: usize| &c[i * n..(i + 1) * n];
    let mut matches = vec![0u32; n];

    // Column reduction, last column first (as in the original, for its tie behaviour).
    for j in (0..n).rev() {
        let mut imin = 0;
        let mut min = c[j];
        for i in 1..n {
            let h = c[i * n + j];
            if h < min {
                min = h;
                imin = i;
            }
        }
        v[j] = min;
        matches[imin] += 1;
        if matches[imin] == 1 {
            rowsol[imin] = j;
            colsol[j] = imin;
        } else if v[j] < v[rowsol[imin]] {
            let j1 = rowsol[imin];
            rowsol[imin] = j;
            colsol[j] = imin;
            colsol[j1] = NONE;
        } else {
            colsol[j] = NONE;
        }
    }

    // Reduction transfer from rows assigned once; collect free rows.
    for i in 0..n {
        if matches[i] == 0 {
            free.push(i);
        } else if matches[i] == 1 {
            let j1 = rowsol[i];
            let r = row(i);
            let mut min = f64::INFINITY;
            for j in 0..n {
                if j != j1 {
                    let h = r[j] - v[j];
                    if h < min {
                        min = h;
                    }
                }
            }
            if min.is_finite() {
                v[j1] -= min;
            }
        }
    }
    // Rows with matches > 1 keep one column and the rest of their columns stay free; those
    // rows are assigned, and the free rows above match the free columns in number.
}

/// `lap`: the permutation minimizing L(σ) = Σ ‖a_i − b_σ(i)‖, exactly.
///
/// β and the norm only affect the energy reported in [`crate::AssignInfo`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Lap {
    params: EnergyParams,
}

impl Lap {
    /// A LAP solver reporting energies with the default β and norm.
    pub fn new() -> Self {
        Self::default()
    }

    /// β of the reported energy.
    pub fn beta(mut self, beta: f64) -> Self {
        self.params.beta = beta;
        self
    }

    /// Norm of the reported energy.
    pub fn norm(mut self, norm: Norm) -> Self {
        self.params.norm = norm;
        self
    }
}

impl Assigner for Lap {
    fn name(&self) -> &'static str {
        "lap"
    }

    fn assign(&self, source: &[Point], target: &[Point]) -> Result<Assignment, AssignError> {
        let start = std::time::Instant::now();
        crate::validate_pair(source, target)?;
        self.params.validate()?;
        crate::error::check_dense("lap", source.len(), target.len())?;
        let c = crate::cross_distance(source, target);
        let sol = solve_dense(&c, source.len())?;
        let info = info_for(
            "lap",
            source,
            target,
            &sol.row_to_col,
            self.params,
            Some(sol.cost),
            sol.augmentations,
            start,
        );
        Ok(Assignment {
            perm: sol.row_to_col,
            plan: None,
            info,
        })
    }
}

/// A scalar a bid's row scan runs on: f64, or f32 for the auction phases whose ε dwarfs
/// its rounding (see [`auction_inline`]). The lane operations of pulp, by element type.
trait Lane<S: Simd>: Copy + PartialOrd + std::ops::Add<Output = Self> + Into<f64> {
    type V: Copy;
    type M: Copy;
    const LANES: usize;
    const INF: Self;
    fn of_index(k: usize) -> Self;
    fn split(x: &[Self]) -> (&[Self::V], &[Self]);
    fn splat(simd: S, x: Self) -> Self::V;
    /// The first `LANES` values as a vector (a plain load: pulp's partial loads are calls).
    fn load(x: &[Self]) -> Self::V;
    fn v_add(simd: S, a: Self::V, b: Self::V) -> Self::V;
    fn v_min(simd: S, a: Self::V, b: Self::V) -> Self::V;
    fn v_max(simd: S, a: Self::V, b: Self::V) -> Self::V;
    fn v_lt(simd: S, a: Self::V, b: Self::V) -> Self::M;
    fn v_eq(simd: S, a: Self::V, b: Self::V) -> Self::M;
    fn v_or(simd: S, a: Self::M, b: Self::M) -> Self::M;
    fn v_and(simd: S, a: Self::M, b: Self::M) -> Self::M;
    fn v_select(simd: S, m: Self::M, a: Self::V, b: Self::V) -> Self::V;
    /// The least lane (values are never NaN here).
    fn v_hmin(simd: S, a: Self::V) -> Self;
}

macro_rules! lane {
    ($t:ty, $v:ident, $m:ident, $lanes:ident, $split:ident, $splat:ident,
     $add:ident, $min:ident, $max:ident, $lt:ident, $eq:ident, $or:ident,
     $and:ident, $select:ident, $hmin:ident) => {
        impl<S: Simd> Lane<S> for $t {
            type V = S::$v;
            type M = S::$m;
            const LANES: usize = S::$lanes;
            const INF: Self = <$t>::INFINITY;
            #[inline(always)]
            fn of_index(k: usize) -> Self {
                k as $t
            }
            #[inline(always)]
            fn split(x: &[Self]) -> (&[Self::V], &[Self]) {
                S::$split(x)
            }
            #[inline(always)]
            fn splat(simd: S, x: Self) -> Self::V {
                simd.$splat(x)
            }
            #[inline(always)]
            fn load(x: &[Self]) -> Self::V {
                S::$split(x).0[0]
            }
            #[inline(always)]
            fn v_add(simd: S, a: Self::V, b: Self::V) -> Self::V {
                simd.$add(a, b)
            }
            #[inline(always)]
            fn v_min(simd: S, a: Self::V, b: Self::V) -> Self::V {
                simd.$min(a, b)
            }
            #[inline(always)]
            fn v_max(simd: S, a: Self::V, b: Self::V) -> Self::V {
                simd.$max(a, b)
            }
            #[inline(always)]
            fn v_lt(simd: S, a: Self::V, b: Self::V) -> Self::M {
                simd.$lt(a, b)
            }
            #[inline(always)]
            fn v_eq(simd: S, a: Self::V, b: Self::V) -> Self::M {
                simd.$eq(a, b)
            }
            #[inline(always)]
            fn v_or(simd: S, a: Self::M, b: Self::M) -> Self::M {
                simd.$or(a, b)
            }
            #[inline(always)]
            fn v_and(simd: S, a: Self::M, b: Self::M) -> Self::M {
                simd.$and(a, b)
            }
            #[inline(always)]
            fn v_select(simd: S, m: Self::M, a: Self::V, b: Self::V) -> Self::V {
                simd.$select(m, a, b)
            }
            #[inline(always)]
            fn v_hmin(simd: S, a: Self::V) -> Self {
                simd.$hmin(a)
            }
        }
    };
}

lane!(
    f64,
    f64s,
    m64s,
    F64_LANES,
    as_simd_f64s,
    splat_f64s,
    add_f64s,
    min_f64s,
    max_f64s,
    less_than_f64s,
    equal_f64s,
    or_m64s,
    and_m64s,
    select_f64s,
    reduce_min_f64s
);
lane!(
    f32,
    f32s,
    m32s,
    F32_LANES,
    as_simd_f32s,
    splat_f32s,
    add_f32s,
    min_f32s,
    max_f32s,
    less_than_f32s,
    equal_f32s,
    or_m32s,
    and_m32s,
    select_f32s,
    reduce_min_f32s
);

/// The cheapest column of `row + price` (the first on ties), its value and the second
/// lowest value: the scalar reference of [`best_two_simd`] and its path for short rows.
#[inline(always)]
fn best_two<T: Copy + PartialOrd + std::ops::Add<Output = T>>(
    row: &[T],
    price: &[T],
    inf: T,
) -> (usize, T, T) {
    let (mut jb, mut w1, mut w2) = (0, inf, inf);
    for (j, (&c, &q)) in row.iter().zip(price).enumerate() {
        let w = c + q;
        if w < w2 {
            if w < w1 {
                w2 = w1;
                w1 = w;
                jb = j;
            } else {
                w2 = w;
            }
        }
    }
    (jb, w1, w2)
}

/// Widest vector handled by [`best_two_simd`] (AVX-512 f32).
const MAX_LANES: usize = 16;

/// Independent (best, second, column) accumulators of [`best_two_simd`]: each step of one
/// depends on its previous step, so a single accumulator runs at the latency of that chain
/// rather than at the throughput of the loads (two chains: a scan of 300 entries 200 → 130
/// ns with 4 lanes, 100 → 85 ns with 8; more chains cost more in the merge than they save).
const CHAINS: usize = 2;

/// [`best_two`] on SIMD lanes: per lane and chain the best and second-best value and the
/// best's column, merged at the end with ties to the lowest column, so the result is
/// bit-identical to the scalar loop (the same sums, no FMA). The auction spends nearly all
/// its time here.
/// (Per-row candidate lists, exact because prices only rise — the two lowest of a list are
/// the row's when the list's second lowest is below the least value it left out — answered
/// only 36–47 % of the bids of `greedy` at n = 300: Frank–Wolfe's cost rows are dense near
/// their minimum, often more than 24 columns within 1 % of the cost range; with the lists'
/// upkeep the auction ran slower. A scan of the two lowest values by min/max alone, four
/// chains, then the column by a scalar search for the lowest: 232 ns against 112–152 ns
/// for a row of 300 f64, 2026-12-21.)
/// The lanes are merged by reductions (least value, least column at it, second least of the
/// rest), not by a scalar pass over stored lanes with a branch per lane: rows of a 300×300
/// matrix in L2, five interleaved rounds of 400k scans, 85–92 → 79–80 ns a scan; three
/// chains then 74–78 ns, four 78–80 (not taken: no gain end to end). `greedy_profile`
/// n = 300, six interleaved pairs of 21 runs: 22.5–23.8 → 21.2–22.2 ms, each pair lower,
/// the same energy (2026-12-21). Also tried, bit-identical too: no column in the scan (the
/// two lowest by min/max alone: 50 against 94 ns a row), then the first column at the least
/// value by a vector search of the row; `greedy_profile` was slower in 5 of 6 interleaved
/// pairs (19.6–22.0 → 20.8–24.7 ms).
#[inline(always)]
fn best_two_simd<S: Simd, T: Lane<S>>(simd: S, row: &[T], price: &[T]) -> (usize, T, T) {
    let lanes = T::LANES;
    if lanes == 1 || lanes > MAX_LANES || row.len() < 2 * lanes {
        return best_two(row, price, T::INF);
    }
    let (rh, rt) = T::split(row);
    let (ph, pt) = T::split(price);
    let inf = T::splat(simd, T::INF);
    let mut w1 = [inf; CHAINS];
    let mut w2 = [inf; CHAINS];
    let mut idx = [T::splat(simd, T::of_index(0)); CHAINS];
    let mut lane_j = [T::of_index(0); MAX_LANES];
    let mut jv = [T::splat(simd, T::of_index(0)); CHAINS];
    for (c, v) in jv.iter_mut().enumerate() {
        for (l, x) in lane_j.iter_mut().enumerate().take(lanes) {
            *x = T::of_index(c * lanes + l);
        }
        *v = T::load(&lane_j[..lanes]);
    }
    let step = T::splat(simd, T::of_index(CHAINS * lanes));
    #[inline(always)]
    fn update<S: Simd, T: Lane<S>>(
        simd: S,
        c: T::V,
        q: T::V,
        w1: &mut T::V,
        w2: &mut T::V,
        idx: &mut T::V,
        jv: T::V,
    ) {
        let w = T::v_add(simd, c, q);
        let lt = T::v_lt(simd, w, *w1);
        // the second lowest: w1 when w beats it, else w if lower (off the w1 → idx chain)
        *w2 = T::v_min(simd, *w2, T::v_max(simd, *w1, w));
        *idx = T::v_select(simd, lt, jv, *idx);
        *w1 = T::v_min(simd, *w1, w);
    }
    let full = rh.len() / CHAINS * CHAINS;
    for (cs, qs) in rh[..full]
        .chunks_exact(CHAINS)
        .zip(ph[..full].chunks_exact(CHAINS))
    {
        for k in 0..CHAINS {
            update::<S, T>(
                simd,
                cs[k],
                qs[k],
                &mut w1[k],
                &mut w2[k],
                &mut idx[k],
                jv[k],
            );
            jv[k] = T::v_add(simd, jv[k], step);
        }
    }
    // leftover vectors, one per chain, each still in column order within its chain
    for (k, (&c, &q)) in rh[full..].iter().zip(&ph[full..]).enumerate() {
        update::<S, T>(simd, c, q, &mut w1[k], &mut w2[k], &mut idx[k], jv[k]);
    }
    // fold the chains into chain 0, lane by lane: lowest value (ties to the lowest column)
    // and the second lowest of the four values
    for k in 1..CHAINS {
        let (b1, b2, bi) = (w1[k], w2[k], idx[k]);
        let (a1, a2, ai) = (w1[0], w2[0], idx[0]);
        let lt = T::v_lt(simd, b1, a1);
        let eq = T::v_eq(simd, b1, a1);
        let lower = T::v_lt(simd, bi, ai);
        let take_b = T::v_or(simd, lt, T::v_and(simd, eq, lower));
        w1[0] = T::v_select(simd, take_b, b1, a1);
        idx[0] = T::v_select(simd, take_b, bi, ai);
        w2[0] = T::v_min(simd, T::v_max(simd, a1, b1), T::v_min(simd, a2, b2));
    }
    // the best lane (lowest value, then lowest column) and the second lowest of the rest,
    // by reductions rather than a scalar pass over stored lanes, whose compares and
    // branches cost about as much as the scan of a 300-column row
    let (w1, w2, idx) = (w1[0], w2[0], idx[0]);
    let at_min = T::v_eq(simd, w1, T::splat(simd, T::v_hmin(simd, w1)));
    // +∞ stands for "no column" among the other lanes
    let jf = T::v_hmin(simd, T::v_select(simd, at_min, idx, inf));
    // lanes hold distinct columns, except lanes that never took a value (all +∞ then)
    let chosen = T::v_and(simd, at_min, T::v_eq(simd, idx, T::splat(simd, jf)));
    // the chosen lane's own bits (of ±0, say), as the scalar loop returns them
    let mut v1 = T::v_hmin(simd, T::v_select(simd, chosen, w1, inf));
    let mut v2 = T::v_hmin(simd, T::v_min(simd, T::v_select(simd, chosen, inf, w1), w2));
    let mut jb = Into::<f64>::into(jf) as usize;
    let off = rh.len() * lanes;
    for (k, (&c, &q)) in rt.iter().zip(pt).enumerate() {
        let w = c + q;
        if w < v2 {
            if w < v1 {
                v2 = v1;
                v1 = w;
                jb = off + k;
            } else {
                v2 = w;
            }
        }
    }
    (jb, v1, v2)
}

/// An auction phase scans its rows in f32 when ε ≥ `F32_EPS` · (R + 2 S), R the cost range
/// and S the prices' spread: costs less the least cost and prices less the least price, in
/// a power-of-two unit near R, rounded to f32 (prices are still kept and raised in f64). A
/// scanned value is then within 2⁻²³ · (R + its price above the least) of the exact one,
/// 1/32 of ε while prices rise by less than R + S in a phase: the phase keeps
/// ε-complementary slackness with ε inflated by under 1/16. Each phase re-bids every row,
/// so the last phase alone fixes the result's guarantee, and the last phases (small ε) run
/// in f64. Half the bytes and twice the lanes per scan (a row of 300 in isolation: 100 ns
/// against 149 ns). `lap` at n = 2000 (a 16 MB f32 matrix, which fits this machine's 32 MB
/// L3): medians of 11 interleaved criterion runs 343 → 293 ms. `greedy`'s warm Frank–Wolfe
/// auctions use it too since their prices are rescaled to the costs (`Prices::rescaled`):
/// before that, the changed price paths moved its results (`fgw_quality` sets 1 / 2: above
/// POT FGW's energy in 10 / 10 of 64 runs against 8 / 9); after, 8 / 9 still, three of
/// the 128 energies lower and none higher, and `greedy_profile` n = 300 lower in four
/// interleaved pairs of 31 runs (17.4–18.4 → 17.1–17.5 ms; 2026-12-21).
const F32_EPS: f64 = 1.0 / (1u64 << 17) as f64;

/// Prices spread over more than this many cost ranges keep a phase in f64 (the f32 values
/// stay far inside f32's range).
const F32_MAX_SPREAD: f64 = (1u64 << 20) as f64;

/// Below this size the f64 rows are cached anyway and the copies would cost more than
/// they save.
const F32_MIN_N: usize = 64;

/// An ε-optimal assignment by the forward auction algorithm with ε-scaling (Bertsekas).
///
/// Returns (row → column, column prices). The assignment costs at most n·`eps_end` more than
/// the optimum (ε-complementary slackness), or n·`eps_end`·(1 + 1/16) when `eps_end` is
/// coarse enough, about 2⁻¹⁷ of the cost range or more, for the last phase to scan in
/// single precision (n ≥ 64). `eps_start` should be about the cost range
/// divided by a few; each phase divides ε by `factor` and keeps the prices. `eps_end` is
/// raised to 10⁻¹³ of the largest cost magnitude and `factor` to 1.5 (finer buys only
/// rounding noise, or more phases). Used by the default optimizer's Frank–Wolfe steps,
/// which need a good linear minimizer, not an exact one (they accept a step only when the
/// true energy drops).
///
/// Errors: n = 0, `cost.len()` ≠ n², a non-finite cost (as [`solve_dense`]);
/// [`AssignError::BadAuctionParameter`] for an ε that is not finite and positive, a
/// `factor` that is not finite and above 1, or a schedule whose prices could overflow
/// (`price bound`: the largest |cost| and |price| plus 2·(phases + 1)·(cost range +
/// `eps_start`) must stay below `f64::MAX` / 4).
pub fn auction(
    cost: &[f64],
    n: usize,
    eps_start: f64,
    eps_end: f64,
    factor: f64,
) -> Result<(Vec<usize>, Vec<f64>), AssignError> {
    checked_auction(cost, n, None, (eps_start, eps_end, factor))
}

/// [`auction`] from given column prices (e.g. those of a nearby cost matrix): the result is
/// ε-optimal whatever the prices, up to the rounding of `cost + price` (prices many orders
/// of magnitude above the costs drown their differences); good prices only make it faster.
///
/// Errors: those of [`auction`], `prices.len()` ≠ n ([`AssignError::SizeMismatch`]), a
/// non-finite price ([`AssignError::NonFinitePrice`]).
pub fn auction_warm(
    cost: &[f64],
    n: usize,
    prices: Vec<f64>,
    eps_start: f64,
    eps_end: f64,
    factor: f64,
) -> Result<(Vec<usize>, Vec<f64>), AssignError> {
    checked_auction(cost, n, Some(prices), (eps_start, eps_end, factor))
}

/// The public auctions' validation, once before the run (the internal callers go to
/// [`auction_bounded`] with inputs that hold by construction). `prices`: `None` for zeros.
fn checked_auction(
    cost: &[f64],
    n: usize,
    prices: Option<Vec<f64>>,
    eps: (f64, f64, f64),
) -> Result<(Vec<usize>, Vec<f64>), AssignError> {
    // the costs first: n must be known sound before n prices are allocated
    check_dense(cost, n)?;
    let prices = match prices {
        Some(p) if p.len() != n => {
            return Err(AssignError::SizeMismatch {
                source_len: n,
                target_len: p.len(),
            });
        }
        Some(p) => {
            check_prices(&p)?;
            p
        }
        None => vec![0.0; n],
    };
    let bad = |name, value, rule| AssignError::BadAuctionParameter { name, value, rule };
    let (eps_start, eps_end, factor) = eps;
    for (name, value) in [("eps_start", eps_start), ("eps_end", eps_end)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(bad(name, value, "ε must be finite and positive"));
        }
    }
    if !(factor.is_finite() && factor > 1.0) {
        return Err(bad("factor", factor, "it must be finite and above 1"));
    }
    let bounds = min_max(cost);
    let reach = price_bound(bounds, min_max(&prices), eps);
    if !prices_fit(reach) {
        return Err(bad(
            "price bound",
            reach,
            "with these costs, prices and ε the prices could overflow (scale them down)",
        ));
    }
    Ok(auction_bounded(cost, bounds, n, prices, eps, true))
}

/// Largest [`price_bound`] an auction may run with: a 4× margin below `f64::MAX` for JV's
/// further steps from the auction's prices in [`solve_dense`].
const PRICE_LIMIT: f64 = f64::MAX / 4.0;

/// Whether a [`price_bound`] is at most [`PRICE_LIMIT`] (false for NaN: ∞ / ∞ ranges).
fn prices_fit(bound: f64) -> bool {
    bound <= PRICE_LIMIT
}

/// An upper bound on the magnitude of the costs plus prices an auction computes. Within a
/// phase a column's price rises to at most an unbid column's (its price at the phase's
/// start) plus 2·(range + ε), so over K phases the prices rise by at most 2K·(range +
/// ε_start). An unbounded run would overflow to ∞ prices and then bid forever.
fn price_bound(bounds: (f64, f64), prices: (f64, f64), eps: (f64, f64, f64)) -> f64 {
    let (lo, hi) = bounds;
    let (eps_start, eps_end, factor) = schedule(bounds, eps);
    // the phases of `auction_inline`, and one more (logarithms apart: their ratio may overflow)
    let phases = ((eps_start.ln() - eps_end.ln()) / factor.ln()).ceil() + 2.0;
    (-lo).max(hi).max(0.0)
        + prices.0.abs().max(prices.1.abs())
        + 2.0 * phases * ((hi - lo) + eps_start)
}

/// The ε schedule an auction runs: (first ε, last ε, factor), from the requested one.
#[inline(always)]
fn schedule(bounds: (f64, f64), (eps_start, eps_end, factor): (f64, f64, f64)) -> (f64, f64, f64) {
    // ε below ~1e-13 of the costs buys nothing but rounding noise
    let (lo, hi) = bounds;
    let scale = (-lo).max(hi).max(0.0);
    let eps_end = eps_end.max(scale * 1e-13).max(f64::MIN_POSITIVE);
    (eps_start.max(eps_end), eps_end, factor.max(1.5))
}

/// [`auction_warm`] given `bounds` = [`min_max`] of `cost`, which the caller computed where
/// it wrote the costs (a pass over n² values saved).
/// `eps`: (start, end, factor) as for [`auction`].
/// `single`: whether phases may scan in f32 (see [`F32_EPS`]).
pub(crate) fn auction_bounded(
    cost: &[f64],
    bounds: (f64, f64),
    n: usize,
    prices: Vec<f64>,
    eps: (f64, f64, f64),
    single: bool,
) -> (Vec<usize>, Vec<f64>) {
    Arch::new().dispatch(Auction {
        cost,
        bounds,
        n,
        prices,
        eps,
        single,
    })
}

/// One auction run, compiled for the widest SIMD the CPU has (runtime dispatch).
struct Auction<'a> {
    cost: &'a [f64],
    bounds: (f64, f64),
    n: usize,
    prices: Vec<f64>,
    eps: (f64, f64, f64),
    single: bool,
}

impl WithSimd for Auction<'_> {
    type Output = (Vec<usize>, Vec<f64>);

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        auction_inline(simd, self)
    }
}

/// Row i's bid for column j: its price rises by `inc + eps` (never a no-op: an increment below
/// the price's ulp would otherwise stall a price war forever), i takes j, and j's previous
/// owner goes back to the queue.
#[inline(always)]
fn award(
    p: &mut [f64],
    (owner, assigned, queue): (&mut [usize], &mut [usize], &mut Vec<usize>),
    i: usize,
    j: usize,
    (inc, eps): (f64, f64),
) {
    p[j] = (p[j] + inc + eps).max(p[j].next_up());
    let old = std::mem::replace(&mut owner[j], i);
    assigned[i] = j;
    if old != NONE {
        assigned[old] = NONE;
        queue.push(old);
    }
}

/// Each ε phase starts from an empty assignment. Keeping instead the pairs that already meet
/// the new ε's complementary slackness (valid: prices only rise within a phase) cost one f64
/// row scan per row per phase and saved no time (2026-12-21, `greedy_profile` n = 300, three
/// interleaved pairs of 21 runs: 38.9 / 41.7 / 41.1 ms without, 39.3 / 43.4 / 43.8 with; the
/// same energy).
/// A combined forward–reverse auction (unassigned columns bid for rows too, lowering their
/// prices, with row potentials kept in ε-complementary slackness; Bertsekas–Castañon) was
/// far worse on `greedy`'s Frank–Wolfe costs: switching direction after every new pair,
/// 1.40M forward and 1.46M reverse bids where the forward auction needs 167k (n = 300 bench
/// instance, 20 auctions); after each halving of the unassigned, 356k + 435k; and with
/// row potentials bounded from the row minima instead of scanned, it did not finish
/// (2026-12-21, not kept).
#[inline(always)]
fn auction_inline<S: Simd>(simd: S, run: Auction<'_>) -> (Vec<usize>, Vec<f64>) {
    let Auction {
        cost,
        bounds,
        n,
        prices: mut p,
        eps: (eps_start, eps_end, factor),
        single,
    } = run;
    let mut owner = vec![NONE; n];
    let mut assigned = vec![NONE; n];
    let mut queue: Vec<usize> = Vec::with_capacity(n);
    let (lo, hi) = bounds;
    let (mut eps, eps_end, factor) = schedule(bounds, (eps_start, eps_end, factor));
    // The single-precision costs (from `lo`), made when a phase first needs them, and prices
    // (from their least, per phase), in a power-of-two unit near the cost range, so that
    // f32 holds them whatever the scale of the costs.
    let range = hi - lo;
    let unit = if range > 0.0 && range.is_finite() {
        2f64.powi(range.log2().ceil() as i32)
    } else {
        f64::NAN // no f32 phase (below)
    };
    let mut c32: Vec<f32> = Vec::new();
    let mut p32: Vec<f32> = Vec::new();
    loop {
        owner.iter_mut().for_each(|o| *o = NONE);
        assigned.iter_mut().for_each(|a| *a = NONE);
        queue.clear();
        queue.extend((0..n).rev());
        // See [`F32_EPS`]: a phase scans in f32 when ε dwarfs the rounding of its values.
        let (pmin, pmax) = min_max(&p);
        let spread = pmax - pmin;
        if single
            && n >= F32_MIN_N
            && unit.is_finite()
            && spread <= F32_MAX_SPREAD * range
            && eps >= (range + 2.0 * spread) * F32_EPS
        {
            if c32.is_empty() {
                c32.extend(cost.iter().map(|&c| ((c - lo) / unit) as f32));
            }
            p32.clear();
            p32.extend(p.iter().map(|&x| ((x - pmin) / unit) as f32));
            while let Some(i) = queue.pop() {
                let (j1, w1, w2) = best_two_simd(simd, &c32[i * n..(i + 1) * n], &p32);
                let inc = if w2.is_finite() {
                    (f64::from(w2) - f64::from(w1)) * unit
                } else {
                    0.0
                };
                award(
                    &mut p,
                    (&mut owner, &mut assigned, &mut queue),
                    i,
                    j1,
                    (inc, eps),
                );
                p32[j1] = ((p[j1] - pmin) / unit) as f32;
            }
        } else {
            while let Some(i) = queue.pop() {
                let (j1, w1, w2) = best_two_simd(simd, &cost[i * n..(i + 1) * n], &p);
                let inc = if w2.is_finite() { w2 - w1 } else { 0.0 };
                award(
                    &mut p,
                    (&mut owner, &mut assigned, &mut queue),
                    i,
                    j1,
                    (inc, eps),
                );
            }
        }
        if eps <= eps_end {
            break;
        }
        eps = (eps / factor).max(eps_end);
    }
    (assigned, p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simd_best_two_equals_the_scalar_loop() {
        struct Check;
        impl WithSimd for Check {
            type Output = ();
            fn with_simd<S: Simd>(self, simd: S) {
                let mut s = 5u64;
                for len in 1..70 {
                    for levels in [3u64, 1000, 1 << 40] {
                        let mut r = || {
                            s ^= s << 13;
                            s ^= s >> 7;
                            s ^= s << 17;
                            (s % levels) as f64 * 0.25
                        };
                        let row: Vec<f64> = (0..len).map(|_| r()).collect();
                        let price: Vec<f64> = (0..len).map(|_| r()).collect();
                        let a = best_two(&row, &price, f64::INFINITY);
                        let b = best_two_simd(simd, &row, &price);
                        assert_eq!(
                            (a.0, a.1.to_bits(), a.2.to_bits()),
                            (b.0, b.1.to_bits(), b.2.to_bits()),
                            "len {len}"
                        );
                        // and on f32 lanes (twice as many), rounded values with ties
                        let row: Vec<f32> = row.iter().map(|&x| x as f32).collect();
                        let price: Vec<f32> = price.iter().map(|&x| x as f32).collect();
                        let a = best_two(&row, &price, f32::INFINITY);
                        let b = best_two_simd(simd, &row, &price);
                        assert_eq!(
                            (a.0, a.1.to_bits(), a.2.to_bits()),
                            (b.0, b.1.to_bits(), b.2.to_bits()),
                            "f32, len {len}"
                        );
                    }
                }
            }
        }
        Arch::new().dispatch(Check);
    }

    #[test]
    fn eight_lane_min_max_equals_a_fold() {
        let mut s = 11u64;
        for len in 0..40 {
            let x: Vec<f64> = (0..len)
                .map(|k| {
                    s ^= s << 13;
                    s ^= s >> 7;
                    s ^= s << 17;
                    if k % 7 == 3 {
                        f64::NAN
                    } else {
                        (s % 1000) as f64 - 500.0
                    }
                })
                .collect();
            let fold = x
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let got = min_max(&x);
            assert_eq!(
                (got.0.to_bits(), got.1.to_bits()),
                (fold.0.to_bits(), fold.1.to_bits()),
                "len {len}"
            );
        }
    }

    #[test]
    fn auction_is_eps_optimal() {
        // n = 40: f64 phases only; n = 150: f32 phases first. eps_end 1e-9: the last phases
        // run in f64; 2e-3 (of a range of 10, above 2⁻¹⁷ of it): every phase runs in f32,
        // within the documented (1 + 1/16).
        for (n, eps, slack) in [(40, 1e-9, 1.0), (150, 1e-9, 1.0), (150, 2e-3, 1.0625)] {
            let mut s = 99u64;
            // costs offset far from 0: the f32 scan works on the costs less their least
            let cost: Vec<f64> = (0..n * n)
                .map(|_| {
                    s ^= s << 13;
                    s ^= s >> 7;
                    s ^= s << 17;
                    1e4 + (s % 10_000) as f64 / 1000.0
                })
                .collect();
            let exact = solve_dense(&cost, n).unwrap().cost;
            let (perm, _) = auction(&cost, n, 2.5, eps, 7.0).unwrap();
            let mut seen = vec![false; n];
            assert!(perm.iter().all(|&j| !std::mem::replace(&mut seen[j], true)));
            let c: f64 = (0..n).map(|i| cost[i * n + perm[i]]).sum();
            let tol = 1e-12 * exact.abs();
            assert!(c >= exact - tol, "n {n}");
            assert!(
                c <= exact + n as f64 * eps * slack + tol,
                "n {n} eps {eps}: {c} vs {exact}"
            );
        }
    }
}

#[cfg(test)]
mod exactness {
    use super::*;

    fn xorshift(s: &mut u64) -> u64 {
        *s ^= *s << 13;
        *s ^= *s >> 7;
        *s ^= *s << 17;
        *s
    }

    fn brute(c: &[f64], n: usize) -> f64 {
        fn rec(c: &[f64], n: usize, i: usize, used: &mut [bool], acc: f64, best: &mut f64) {
            if i == n {
                *best = best.min(acc);
                return;
            }
            for j in 0..n {
                if !used[j] {
                    used[j] = true;
                    rec(c, n, i + 1, used, acc + c[i * n + j], best);
                    used[j] = false;
                }
            }
        }
        let mut best = f64::INFINITY;
        rec(c, n, 0, &mut vec![false; n], 0.0, &mut best);
        best
    }

    #[test]
    fn all_solvers_are_exact_on_small_matrices_with_ties() {
        let mut s = 7u64;
        for trial in 0..300 {
            let n = 1 + trial % 7;
            let levels = [3u64, 10, 1000][trial % 3];
            let c: Vec<f64> = (0..n * n)
                .map(|_| (xorshift(&mut s) % levels) as f64 * 0.5 - 1.0)
                .collect();
            let best = brute(&c, n);
            let pot: Vec<f64> = (0..n)
                .map(|_| (xorshift(&mut s) % 100) as f64 / 7.0)
                .collect();
            for sol in [
                solve_dense(&c, n).unwrap(),
                solve_dense_jv(&c, n).unwrap(),
                solve_dense_warm(&c, n, &pot).unwrap(),
            ] {
                let mut seen = vec![false; n];
                assert!(
                    sol.row_to_col
                        .iter()
                        .all(|&j| !std::mem::replace(&mut seen[j], true))
                );
                assert!(
                    (sol.cost - best).abs() < 1e-9,
                    "trial {trial}: {} vs {best}",
                    sol.cost
                );
            }
        }
    }

    #[test]
    fn dense_solvers_agree_on_larger_euclidean_problems() {
        let mut s = 3u64;
        for n in [50usize, 200] {
            let pts: Vec<[f64; 2]> = (0..2 * n)
                .map(|_| {
                    [
                        (xorshift(&mut s) % 10_000) as f64 / 5000.0 - 1.0,
                        (xorshift(&mut s) % 10_000) as f64 / 5000.0 - 1.0,
                    ]
                })
                .collect();
            let c = crate::cross_distance(&pts[..n], &pts[n..]);
            let (a, b) = (solve_dense(&c, n).unwrap(), solve_dense_jv(&c, n).unwrap());
            assert!((a.cost - b.cost).abs() < 1e-9 * b.cost);
            // dual feasibility of the returned potentials, with equality on the assignment
            for (i, &j) in a.row_to_col.iter().enumerate() {
                let r = &c[i * n..(i + 1) * n];
                let min = r
                    .iter()
                    .zip(&a.col_potential)
                    .map(|(x, v)| x - v)
                    .fold(f64::INFINITY, f64::min);
                assert!(r[j] - a.col_potential[j] <= min + 1e-9);
            }
        }
    }

    #[test]
    fn equal_costs_and_bad_potentials() {
        let c = vec![2.5; 16];
        assert_eq!(solve_dense(&c, 4).unwrap().cost, 10.0);
        assert!(solve_dense_warm(&c, 4, &[0.0; 3]).is_err());
        assert!(solve_dense_warm(&c, 4, &[0.0, f64::NAN, 0.0, 0.0]).is_err());
        assert!(matches!(
            solve_dense(&[1.0, f64::INFINITY, 0.0, 0.0], 2),
            Err(AssignError::NonFiniteCost { row: 0, col: 1, .. })
        ));
    }
}

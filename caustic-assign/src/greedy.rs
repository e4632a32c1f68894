//! `greedy`, the default structure-preserving optimizer (our design; the paper's Alg. 1 is
//! [`crate::PaperGreedy`]).
//!
//! 1. **Frank–Wolfe = iterated LAP.** Euclidean distance matrices are conditionally negative
//!    definite, so `−tr(D_A X D_B Xᵀ)` is concave on doubly stochastic X, and so are its square
//!    root and the linear displacement term added to it: Frank–Wolfe on the relaxed energy
//!    walks from permutation to permutation, one LAP on the linearized energy per step, and
//!    each accepted step lowers E. The LAPs are solved by an ε-scaled auction warm-started
//!    from the previous step's prices, rescaled to the step's weight of the gradient term,
//!    its coarse phases scanning in f32 (a good linear minimizer is enough; a step is accepted
//!    on the true energy), and the fixed point is confirmed by an exact LAP (Jonker–Volgenant
//!    from the auction's prices, so few augmentations). The gradient G = `D_A · D_B[σ, :]` is
//!    one matrix product, or an O(m²d) update when d entries of σ changed; it is carried from
//!    one stage to the next (it does not depend on the norm) instead of being recomputed.
//!    Frank–Wolfe's products, and the G it carries, are single precision, on distances in a
//!    power-of-two unit (its LAPs are only ε-optimal, with ε far above f32 rounding); the
//!    swap search gets an exact G, by an f64 product or an f64 update of the incumbent's.
//! 2. **Starts.** The centrality match (the first FW step from the barycenter J/m when
//!    displacement is ignored: the gradient is rank one, so it matches points by the rank of
//!    their total distance to the rest of their set); for m ≤ 128 also the barycenter step with
//!    displacement (POT's FGW start, run in parallel) and the paper's Alg. 1, both cheap there;
//!    for 128 < m ≤ 400, beside the centrality run (capped at 6 LAPs above m = 200), POT's
//!    fused Gromov–Wasserstein path (barycenter start, FW on the squared norm, then on the
//!    true energy), and only the better of the two goes on to the swap search; and the LAP
//!    on displacement alone when its energy already beats the best so far (it does when B is
//!    A up to small moves).
//! 3. **Swap search.** Best-improvement 2-swaps over maintained upper triangles of all O(m²)
//!    swap deltas (Taillard's update, DESIGN.md §2): after a swap of r and s, the delta of a
//!    pair {u, v} disjoint from {r, s} changes by `−4 (x_u − x_v)(y_u − y_v)` with
//!    `x_u = DA_ru − DA_su`, `y_u = P'_su − P'_ru`, and the 2m pairs touching r or s are
//!    recomputed in O(m), so one step costs O(m²) rather than the O(m³) of a sweep. The
//!    deltas are built in O(m²) from G. For the Frobenius norm the pair is chosen on the
//!    energy linearized in F; since √ is concave the linearization bounds the exact delta
//!    from above, so a pair that improves linearly improves exactly. Before stopping, every
//!    pair is checked with the exact delta.
//! 4. **Kick rounds** (default 2 for m ≤ 400, two at a time in parallel): shuffle the targets
//!    of a random point and its m/3 nearest neighbours, repair by (at most 3 steps of)
//!    Frank–Wolfe, from the incumbent's G (updated) and LAP prices, and the swap search; keep
//!    the result when it lowers E. For 128 < m ≤ 400 the first two are drawn from the better
//!    start's Frank–Wolfe result itself and repaired beside its swap search (when the LAP
//!    start cannot win), so that no thread waits on that search's O(m²) passes. Seeded, a
//!    fixed number of rounds and a fixed pairing, so the result depends on neither timing
//!    nor thread count. (It may depend on the CPU, which no test here covers: faer picks its
//!    matrix-product kernels by instruction set, AVX2 or AVX-512, whose blocking may round G
//!    differently in the last bits, and that can steer a LAP or a swap elsewhere.)
//!
//! E is recomputed from scratch at every start and at the end; a swap is accepted only when
//! its exact delta is below −10⁻¹² · E. The m×m work buffers of one assignment are recycled
//! (fresh ones cost their page faults, about as much as a pass over them).

use faer::traits::pulp::{Arch, Simd, WithSimd};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::energy::{cross_distance_into, delta_energy, diff_dot, distance_matrix_into};
use crate::lap::{Bounds8, auction_bounded, min_max, solve_dense, solve_dense_warm};
use crate::paper_greedy::ACCEPT_TOL;
use crate::{AssignError, Assigner, Assignment, EnergyParams, Norm, PaperGreedy, Point, info_for};

/// Up to this size (the subset assignment's, n = 300 by default) the optimizer spends more:
/// both relaxation starts and perturbation rounds.
const SMALL: usize = 400;

/// Kick rounds repaired in parallel from one incumbent.
const KICKS_PER_BATCH: usize = 2;

/// Frank–Wolfe steps that repair a kick before the swap search. More bought nothing: the
/// same energies on the n = 200 and 300 bench instances, every fixture test passing and
/// 100 % recovery; the time saved at n = 300 (one run: 92 → 69 ms) is within this
/// machine's noise in criterion. Restricted to the kicked rows and the columns they hold (a
/// LAP of that m/3 block a step, the rest of σ fixed): n = 300 about 22 → 18 ms, but the
/// repair mostly undid the kick: `fgw_quality` sets 1 / 2 above POT FGW in 13 / 13 of 64
/// (worst +4.1 % / +0.94 %), about what no kicks give, against 8 / 9 (2026-12-21).
/// 2 steps: `fgw_quality` the same (8 / 9, the same worst and median), but no time saved on
/// the bench instance (six interleaved pairs, 22.9–24.9 against 23.4–24.3 ms), and the
/// blend's subset assignments moved (Fig. 8 test, C → S kNN at t = 0.4: 0.663 → 0.656).
/// Without the exact LAP that confirms a kick's fixed point (`FwLimits::confirm`), a kick
/// took 3 LAPs where it took 4, `fgw_quality` was the same but for one run (+1.6·10⁻⁶
/// relative), and no time was saved (eight interleaved pairs of 31 runs, lower in 4;
/// 2026-12-21).
const KICK_FW_STEPS: usize = 3;

/// Up to this size, cheap there, the barycenter start and the paper's Alg. 1 are also run.
const PAPER_START_MAX: usize = 128;

/// LAPs of the centrality start's Frank–Wolfe run for CENTRALITY_CAP_FROM < m ≤ SMALL. There
/// the run goes on for about 20 steps gaining a little each, at 1–2 ms a step at m = 300,
/// and it rarely ends in the better basin (never on the bench instance); capped, it still
/// finds the basins that the m = 300 fixtures need and the kicks repair the rest. At
/// m = 150 a fixture needs 8 or more steps, cheap there, so smaller sizes run it out.
/// Capped, the run also takes the LAP start's LAP, so that both sides of the starts end
/// together (the other side runs the barycenter LAP and about 6 more; with the LAP start's
/// LAP there as well, that side ended about 1.3 ms after this one at n = 300). 5 steps
/// instead of 6 saved about as much again and left `fgw_quality` and the bench instance's
/// energy as they were, but moved the blend's subset assignments: the Fig. 8 test's C → S
/// kNN preservation at t = 0.4 fell from 0.671 to 0.617 (LAP/EMD 0.593), under its
/// asserted margin (2026-12-21).
/// 5 steps with the other side's squared-norm run capped at 4 LAPs (it took 5 on the bench
/// instance) shortens both sides: the bench energy stayed 0.332085 and `fgw_quality` 9 / 8
/// of 64 above FGW (this code's 8 / 9), but its median margin under FGW shrank (−2.8·10⁻⁴
/// against −5.2 / −3.8·10⁻⁴), for about 0.5 ms at n = 300 (eight interleaved pairs of 31
/// runs: lower in 5, medians 20.5 → 20.0 ms; 2026-12-21). Not kept.
const CENTRALITY_FW_STEPS: usize = 6;
const CENTRALITY_CAP_FROM: usize = 200;

/// Rows per block in the parallel matrix products: fixed, so results do not depend on the
/// number of threads.
const ROW_BLOCK: usize = 32;

/// The default optimizer of E (see the module documentation for the algorithm).
///
/// Memory: a few m×m f64 and f32 matrices while it runs. Up to m = 1024 they are kept
/// afterwards (at most 64 MiB of f64 and 32 MiB of f32 for the whole process) and reused by
/// the next assignment, which saves their page faults (about a tenth of the time at
/// m = 300); results never depend on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Greedy {
    params: EnergyParams,
    seed: u64,
    rounds: Option<usize>,
    neighbourhood: Option<usize>,
    max_fw_steps: usize,
    fw_tol: f64,
    lap_start: bool,
    barycenter_start: bool,
}

impl Default for Greedy {
    fn default() -> Self {
        Greedy {
            params: EnergyParams::default(),
            seed: 0,
            rounds: None,
            neighbourhood: None,
            max_fw_steps: 30,
            fw_tol: 1e-3,
            lap_start: true,
            barycenter_start: true,
        }
    }
}

impl Greedy {
    /// β = 4·10⁻⁴, Frobenius norm, seed 0, all starts, automatic perturbation rounds.
    pub fn new() -> Self {
        Self::default()
    }

    /// β ∈ [0, 1].
    pub fn beta(mut self, beta: f64) -> Self {
        self.params.beta = beta;
        self
    }

    /// The norm of S.
    pub fn norm(mut self, norm: Norm) -> Self {
        self.params.norm = norm;
        self
    }

    /// Seed of the perturbation rounds.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Iterated-local-search rounds after the starts (default: 2 for m ≤ 400, the sizes of
    /// the subset assignment, where they measurably help; 0 above, where each round costs
    /// more than it gains).
    pub fn rounds(mut self, rounds: usize) -> Self {
        self.rounds = Some(rounds);
        self
    }

    /// Points whose targets one round shuffles (default: a third of m, at least 8). A
    /// quarter measured 4–13 % faster at n = 300 with the bench instance's energy, but mixed
    /// on fresh pairs (`fgw_quality`, 2026-12-21: above POT FGW in 9 and 8 of 64 instead of
    /// 8 and 9, worst +4.0·10⁻² instead of +7.8·10⁻³ relative).
    pub fn neighbourhood(mut self, k: usize) -> Self {
        self.neighbourhood = Some(k.max(2));
        self
    }

    /// Maximum Frank–Wolfe (iterated LAP) steps per start (default 30).
    pub fn max_fw_steps(mut self, steps: usize) -> Self {
        self.max_fw_steps = steps;
        self
    }

    /// Stop a Frank–Wolfe run after a step that lowers E by less than this fraction
    /// (default 10⁻³; 0 runs each to its fixed point, at most `max_fw_steps`).
    pub fn fw_tol(mut self, tol: f64) -> Self {
        self.fw_tol = tol.max(0.0);
        self
    }

    /// Whether to try the LAP-on-displacement start (default true).
    pub fn lap_start(mut self, on: bool) -> Self {
        self.lap_start = on;
        self
    }

    /// Whether to try the relaxation starts (centrality; and barycenter for m ≤ 128), default
    /// true. Without them (and without the LAP start) the identity is the start.
    pub fn barycenter_start(mut self, on: bool) -> Self {
        self.barycenter_start = on;
        self
    }
}

/// A gradient product's element type. f64 for the swap search, whose deltas must be exact;
/// f32 for Frank–Wolfe, which only ranks LAP costs, solved by its auction to within
/// ε ≈ 3·10⁻⁷ of their range (m = 300), far above single precision's rounding. A
/// single-precision product of m = 300 in `ROW_BLOCK` rows ran in less than half the time
/// of the double one here (0.98 / 1.08 against 2.1 / 2.4 ms, two runs: half the bytes,
/// twice the lanes, and the 360 KB operand fits this machine's 512 KB L2). The f32 G is
/// kept in f32 too, in the unit of `Problem::scale32` (so it stays within f32's range at
/// any coordinate scale): stored in f64, each f32 product went through a temporary and a
/// widening pass, and the cost fill read twice the bytes (1.7 % fewer instructions under
/// cachegrind; `fgw_quality` 122 of 128 energies the same, four lower, two higher by at
/// most 7.6·10⁻⁵ relative, still 8 / 9 of 64 above FGW; 2026-12-21).
trait Scalar:
    faer::traits::ComplexField + Copy + Send + Sync + std::ops::Sub<Output = Self> + Pooled
{
    /// out (rows×m) ← or += A · B, sequentially.
    fn product(
        out: &mut [Self],
        a: faer::MatRef<'_, Self>,
        b: faer::MatRef<'_, Self>,
        acc: faer::Accum,
    );

    /// D_A and D_B in this type (f32: in the unit `scale32`).
    fn distances<'a>(pb: &Problem<'a>) -> (&'a [Self], &'a [Self]);
}

impl Scalar for f64 {
    fn product(
        out: &mut [f64],
        a: faer::MatRef<'_, f64>,
        b: faer::MatRef<'_, f64>,
        acc: faer::Accum,
    ) {
        let dst = faer::MatMut::from_row_major_slice_mut(out, a.nrows(), b.ncols());
        faer::linalg::matmul::matmul(dst, acc, a, b, 1.0, faer::Par::Seq);
    }

    fn distances<'a>(pb: &Problem<'a>) -> (&'a [f64], &'a [f64]) {
        (pb.da, pb.db)
    }
}

impl Scalar for f32 {
    fn product(
        out: &mut [f32],
        a: faer::MatRef<'_, f32>,
        b: faer::MatRef<'_, f32>,
        acc: faer::Accum,
    ) {
        let dst = faer::MatMut::from_row_major_slice_mut(out, a.nrows(), b.ncols());
        faer::linalg::matmul::matmul(dst, acc, a, b, 1.0, faer::Par::Seq);
    }

    fn distances<'a>(pb: &Problem<'a>) -> (&'a [f32], &'a [f32]) {
        (pb.da32, pb.db32)
    }
}

/// out (m×m) ← or += A (m×d) · B (d×m), row-major, in fixed row blocks of `ROW_BLOCK`, each
/// a sequential faer product: the result does not depend on the number of threads.
fn block_matmul<T: Scalar>(
    out: &mut [T],
    (a, b): (&[T], &[T]),
    m: usize,
    d: usize,
    acc: faer::Accum,
) {
    if d == 0 {
        if matches!(acc, faer::Accum::Replace) {
            out.fill(T::zero_impl());
        }
        return;
    }
    let bref = faer::MatRef::from_row_major_slice(b, d, m);
    out.par_chunks_mut(ROW_BLOCK * m)
        .enumerate()
        .for_each(|(blk, chunk)| {
            let rows = chunk.len() / m;
            let r0 = blk * ROW_BLOCK;
            let aref = faer::MatRef::from_row_major_slice(&a[r0 * d..(r0 + rows) * d], rows, d);
            T::product(chunk, aref, bref, acc);
        });
}

/// `d / s` in f32 and s, a power of two at or above the largest |d| (1 when all are 0):
/// the operand of single-precision products, within f32's range whatever the scale
/// of the coordinates.
fn single(d: &[f64], out: &mut Vec<f32>) -> f64 {
    // the largest |d| in eight lanes of plain comparisons (distances: no NaN), which
    // vectorize, where a fold of `f64::max` is one scalar chain
    let mut lanes = [0.0f64; 8];
    for ch in d.chunks(8) {
        for (l, &x) in lanes.iter_mut().zip(ch) {
            let a = x.abs();
            *l = if a > *l { a } else { *l };
        }
    }
    let big = lanes.iter().fold(0.0f64, |a, &x| a.max(x));
    let s = if big > 0.0 && big.is_finite() {
        2f64.powi(big.log2().ceil() as i32)
    } else {
        1.0
    };
    out.clear();
    // x / s = x · (1/s) exactly for a power of two s whose reciprocal is finite
    let inv = 1.0 / s;
    if inv.is_finite() {
        out.extend(d.iter().map(|&x| (x * inv) as f32));
    } else {
        out.extend(d.iter().map(|&x| (x / s) as f32));
    }
    s
}

/// (Q, the rows σ of D_B) or, given `old`, (D_A's columns `changed`, the rows
/// D_B[new_k] − D_B[old_k] of `changed`): the operands of a gradient or of its update.
fn gradient_operands<T: Scalar>(
    da: &[T],
    db: &[T],
    m: usize,
    new: &[usize],
    old: Option<(&[usize], &[usize])>,
    a: &mut Vec<T>,
    b: &mut Vec<T>,
) {
    match old {
        None => {
            for &pk in new {
                b.extend_from_slice(&db[pk * m..(pk + 1) * m]);
            }
        }
        Some((old, changed)) => {
            for &k in changed {
                let (nrow, orow) = (
                    &db[new[k] * m..(new[k] + 1) * m],
                    &db[old[k] * m..(old[k] + 1) * m],
                );
                b.extend(nrow.iter().zip(orow).map(|(&x, &y)| x - y));
            }
            for u in 0..m {
                let row = &da[u * m..(u + 1) * m];
                a.extend(changed.iter().map(|&k| row[k]));
            }
        }
    }
}

/// m×m buffers recycled within one assignment: a fresh one costs its page faults, about as
/// much as a pass over it, and an assignment goes through dozens. Handed out zeroed, or with
/// stale contents to a caller that writes all of it before reading, so which buffer a
/// caller gets never shows in a result.
/// Every buffer gets the capacity of the largest request (m²), so any buffer serves any
/// request without reallocating; untouched capacity costs nothing.
/// Small pools (up to [`SPARE_BUF_MAX`] values a buffer) also keep their buffers for the
/// next assignment in a process-wide spare list (at most [`SPARE_MAX`] values of each type):
/// the subset assignment is called again and again (every blend, every bench iteration),
/// and at n = 300 the page faults of fresh buffers were about a tenth of its CPU time.
/// The single-precision operands of Frank–Wolfe's products are pooled too: fresh, at
/// n = 300, they were about 4 MB an assignment, mostly made on rayon workers, whose malloc
/// arenas glibc trims when blocks are freed, so their pages faulted again on every
/// assignment (about 150 faults each). Pooled (2026-12-21, `greedy_profile`, five
/// interleaved pairs of 41 runs): medians 26.6–34.4 → 26.0–32.6 ms, each pair lower, and
/// no page faults after the first assignment.
struct Pool {
    bufs: std::sync::Mutex<Vec<Vec<f64>>>,
    bufs32: std::sync::Mutex<Vec<Vec<f32>>>,
    cap: usize,
}

/// Buffers of at most this many values go to the spare list (m ≤ 1024; 8 MiB each).
const SPARE_BUF_MAX: usize = 1 << 20;
/// Values of one type kept in the spare list at most (64 MiB of f64, 32 MiB of f32).
const SPARE_MAX: usize = 1 << 23;

/// Buffers left by earlier assignments (see [`Pool`]).
static SPARE: std::sync::Mutex<Vec<Vec<f64>>> = std::sync::Mutex::new(Vec::new());
static SPARE32: std::sync::Mutex<Vec<Vec<f32>>> = std::sync::Mutex::new(Vec::new());

/// An element type whose buffers a [`Pool`] recycles.
trait Pooled: Copy + Default + Send + 'static {
    /// The pool's list of free buffers of this type.
    fn list(pool: &Pool) -> &std::sync::Mutex<Vec<Vec<Self>>>;
    /// The process-wide spare list of this type.
    fn spare() -> &'static std::sync::Mutex<Vec<Vec<Self>>>;
}

impl Pooled for f64 {
    fn list(pool: &Pool) -> &std::sync::Mutex<Vec<Vec<f64>>> {
        &pool.bufs
    }
    fn spare() -> &'static std::sync::Mutex<Vec<Vec<f64>>> {
        &SPARE
    }
}

impl Pooled for f32 {
    fn list(pool: &Pool) -> &std::sync::Mutex<Vec<Vec<f32>>> {
        &pool.bufs32
    }
    fn spare() -> &'static std::sync::Mutex<Vec<Vec<f32>>> {
        &SPARE32
    }
}

fn lock<T>(m: &std::sync::Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The spare buffers of at least `cap` values (a smaller one would reallocate on first use:
/// those stay, a later, smaller assignment may take them).
fn take_spare<T: Pooled>(cap: usize) -> Vec<Vec<T>> {
    let mut bufs = Vec::new();
    if cap <= SPARE_BUF_MAX {
        let mut spare = lock(T::spare());
        let mut k = 0;
        while k < spare.len() {
            if spare[k].capacity() >= cap {
                bufs.push(spare.swap_remove(k));
            } else {
                k += 1;
            }
        }
    }
    bufs
}

/// Return a pool's buffers to the spare list, up to [`SPARE_MAX`] values in all.
fn keep_spare<T: Pooled>(bufs: Vec<Vec<T>>) {
    let mut spare = lock(T::spare());
    let mut held: usize = spare.iter().map(Vec::capacity).sum();
    for b in bufs {
        if held + b.capacity() > SPARE_MAX {
            break;
        }
        held += b.capacity();
        spare.push(b);
    }
}

impl Pool {
    fn new(cap: usize) -> Self {
        Pool {
            bufs: std::sync::Mutex::new(take_spare(cap)),
            bufs32: std::sync::Mutex::new(take_spare(cap)),
            cap,
        }
    }

    /// A zeroed buffer of `len` values.
    fn take<T: Pooled>(&self, len: usize) -> Buf<'_, T> {
        let mut b = self.take_overwritten(len);
        b.v.fill(T::default());
        b
    }

    /// A buffer of `len` values that the caller overwrites entirely before reading any:
    /// a recycled one keeps its old contents (zeroing m² values costs about a pass over
    /// them), so no result can depend on which buffer it gets either.
    fn take_overwritten<T: Pooled>(&self, len: usize) -> Buf<'_, T> {
        let mut v = {
            let mut list = lock(T::list(self));
            // Returned buffers keep their length, and growing one writes the new part: the
            // shortest at least `len` long needs no writes, else the longest the fewest.
            // (The last-returned one, whatever its length, had buffers of the swap-delta
            // triangles, m(m−1)/2, grown to m² about 9 times a run at n = 300; callgrind, runs
            // after the first: memset 2.8M → 0.6M of 340M instructions, 2026-12-21.)
            let pick = (0..list.len())
                .filter(|&k| list[k].len() >= len)
                .min_by_key(|&k| list[k].len())
                .or_else(|| (0..list.len()).max_by_key(|&k| list[k].len()));
            pick.map(|k| list.swap_remove(k)).unwrap_or_default()
        };
        v.reserve_exact(self.cap.max(len).saturating_sub(v.len()));
        v.resize(len, T::default());
        Buf { v, pool: self }
    }

    /// A copy of `x`.
    fn copy<T: Pooled>(&self, x: &[T]) -> Buf<'_, T> {
        let mut b = self.take(0);
        b.v.extend_from_slice(x);
        b
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        if self.cap > SPARE_BUF_MAX {
            return;
        }
        keep_spare(std::mem::take(
            self.bufs.get_mut().unwrap_or_else(|e| e.into_inner()),
        ));
        keep_spare(std::mem::take(
            self.bufs32.get_mut().unwrap_or_else(|e| e.into_inner()),
        ));
    }
}

/// A buffer of a [`Pool`], returned to it on drop.
struct Buf<'a, T: Pooled = f64> {
    v: Vec<T>,
    pool: &'a Pool,
}

impl<T: Pooled> std::ops::Deref for Buf<'_, T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.v
    }
}

impl<T: Pooled> std::ops::DerefMut for Buf<'_, T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.v
    }
}

impl<T: Pooled> Clone for Buf<'_, T> {
    fn clone(&self) -> Self {
        self.pool.copy(&self.v)
    }
}

impl<T: Pooled> Drop for Buf<'_, T> {
    fn drop(&mut self) {
        let v = std::mem::take(&mut self.v);
        if v.capacity() > 0 {
            lock(T::list(self.pool)).push(v);
        }
    }
}

/// The three distance matrices of one instance (row-major m×m).
#[derive(Clone, Copy)]
struct Problem<'a> {
    da: &'a [f64],
    db: &'a [f64],
    /// D_A / s_A and D_B / s_B rounded to f32, the operands of the single-precision
    /// products, and s_A · s_B; the scales are powers of two near the largest distances,
    /// so the products neither overflow nor underflow f32 at any coordinate scale.
    da32: &'a [f32],
    db32: &'a [f32],
    scale32: f64,
    c: &'a [f64],
    /// Cᵀ, so that column reads of C are row scans
    ct: &'a [f64],
    m: usize,
    pool: &'a Pool,
}

impl<'a> Problem<'a> {
    /// (F, L) of σ, O(m²) without square roots.
    fn terms(&self, perm: &[usize]) -> (f64, f64) {
        let (da, db, c, m) = (self.da, self.db, self.c, self.m);
        let mut f = 0.0;
        let mut l = 0.0;
        for i in 0..m {
            // D_A and D_B are symmetric with zero diagonals: the pairs j > i, counted twice
            let (darow, dbrow) = (
                &da[i * m + i + 1..(i + 1) * m],
                &db[perm[i] * m..(perm[i] + 1) * m],
            );
            let rest = &perm[i + 1..];
            let n = rest.len();
            // four partial sums: one would make this a chain of dependent additions
            let mut acc = [0.0f64; 4];
            let (dh, dt) = darow.split_at(n - n % 4);
            let (ph, pt) = rest.split_at(n - n % 4);
            for (dc, pc) in dh.chunks_exact(4).zip(ph.chunks_exact(4)) {
                for k in 0..4 {
                    let d = dc[k] - dbrow[pc[k]];
                    acc[k] += d * d;
                }
            }
            for (&x, &pj) in dt.iter().zip(pt) {
                let d = x - dbrow[pj];
                acc[0] += d * d;
            }
            f += (acc[0] + acc[1]) + (acc[2] + acc[3]);
            l += c[i * m + perm[i]];
        }
        (2.0 * f, l)
    }

    /// G = D_A · Q with Q_kj = D_B[σ_k][j]: G_uj is ∂(½ tr D_A X D_B Xᵀ)/∂X_uj at X = σ.
    /// In f64 exact; in f32 G / `scale32`, single precision throughout.
    fn gradient<T: Scalar>(&self, perm: &[usize]) -> Buf<'a, T> {
        let m = self.m;
        let (da, db) = T::distances(self);
        let mut g = self.pool.take_overwritten(m * m);
        let mut q = self.pool.take::<T>(0);
        gradient_operands(da, db, m, perm, None, &mut Vec::new(), &mut q.v);
        block_matmul(&mut g, (da, &q), m, m, faer::Accum::Replace);
        g
    }

    /// G of `old` made the G of `new`: an O(m²d) update when d entries differ, a full product
    /// when that is cheaper.
    fn update_gradient<T: Scalar>(&self, g: &mut Buf<'a, T>, old: &[usize], new: &[usize]) {
        let m = self.m;
        let changed: Vec<usize> = (0..m).filter(|&k| new[k] != old[k]).collect();
        let d = changed.len();
        if d == 0 {
            return;
        }
        if d * GRADIENT_UPDATE_MAX_DEN > m * GRADIENT_UPDATE_MAX_NUM {
            *g = self.gradient(new);
            return;
        }
        // G += D_A[:, changed] · (D_B[σ'_changed] − D_B[σ_changed]): an m×d by d×m product
        let (da, db) = T::distances(self);
        let (mut cols, mut delta) = (self.pool.take::<T>(0), self.pool.take::<T>(0));
        gradient_operands(
            da,
            db,
            m,
            new,
            Some((old, &changed[..])),
            &mut cols.v,
            &mut delta.v,
        );
        block_matmul(g, (&cols, &delta), m, d, faer::Accum::Add);
    }
}

/// A gradient update of d changed entries costs about d/m of a full product plus the
/// gathering: update while d ≤ 3m/4.
const GRADIENT_UPDATE_MAX_NUM: usize = 3;
const GRADIENT_UPDATE_MAX_DEN: usize = 4;

/// The swap-search state: σ, P = D_B(σ), and the upper triangles (packed row by row, see
/// [`tri`]) of the swap-delta matrices of F and L; also the exact gradient G of the
/// permutation the search started from, which the kicks update instead of recomputing.
#[derive(Clone)]
struct Search<'a> {
    m: usize,
    params: EnergyParams,
    pb: Problem<'a>,
    perm: Vec<usize>,
    p: Buf<'a>,
    df: Buf<'a>,
    dl: Buf<'a>,
    f: f64,
    l: f64,
    g: Buf<'a>,
    g_perm: Vec<usize>,
    /// LAP prices of the Frank–Wolfe run that led here (a warm start for the kicks' LAPs)
    prices: Option<Prices>,
}

/// An exact gradient G and the permutation it belongs to: what a kick's gradients are
/// updated from.
#[derive(Clone, Copy)]
struct Anchor<'s, 'a> {
    pb: Problem<'a>,
    g: &'s [f64],
    perm: &'s [usize],
}

impl<'a> Anchor<'_, 'a> {
    /// The exact G at `perm`, updated from the anchor's.
    fn gradient_at(&self, perm: &[usize]) -> Buf<'a> {
        let mut g = self.pb.pool.copy(self.g);
        self.pb.update_gradient(&mut g, self.perm, perm);
        g
    }

    /// Frank–Wolfe's single-precision G at `perm` (see [`Problem::gradient`]), from the
    /// anchor's rounded and updated in f32.
    fn gradient32_at(&self, perm: &[usize]) -> Buf<'a, f32> {
        let inv = 1.0 / self.pb.scale32;
        let mut g = self.pb.pool.take::<f32>(0);
        g.v.extend(self.g.iter().map(|&x| (x * inv) as f32));
        self.pb.update_gradient(&mut g, self.perm, perm);
        g
    }
}

impl<'a> Search<'a> {
    /// The state at σ, from G = D_A · D_B[σ, :] (computed when not given), O(m²) given G.
    fn new(pb: Problem<'a>, perm: Vec<usize>, g: Option<Buf<'a>>, params: EnergyParams) -> Self {
        let m = perm.len();
        let g = g.unwrap_or_else(|| pb.gradient(&perm));
        let mut s = Search {
            m,
            params,
            pb,
            g_perm: perm.clone(),
            perm,
            // all three are written in full by `rebuild`
            p: pb.pool.take_overwritten(m * m),
            df: pb.pool.take_overwritten(m * (m - 1) / 2),
            dl: pb.pool.take_overwritten(m * (m - 1) / 2),
            f: 0.0,
            l: 0.0,
            g,
            prices: None,
        };
        s.rebuild();
        s
    }

    /// The stored exact G and the permutation it belongs to.
    fn anchor(&self) -> Anchor<'_, 'a> {
        Anchor {
            pb: self.pb,
            g: &self.g,
            perm: &self.g_perm,
        }
    }

    /// Recompute everything from σ (= `g_perm`) and G, O(m²). With M_uv = G_{u,σ_v}
    /// (M = D_A · P), ΔF_uv = −4 (M_uv + M_vu − M_uu − M_vv) − 8 DA_uv P_uv; M_vu = Gᵀ_{σ_u, v}
    /// and C[v][σ_u] = Cᵀ[σ_u][v], so with one transpose of G every access is a row scan.
    fn rebuild(&mut self) {
        let m = self.m;
        let Problem { da, db, c, ct, .. } = self.pb;
        let perm = &self.perm;
        let g = &self.g;
        self.p.par_chunks_mut(m).enumerate().for_each(|(i, prow)| {
            let dbrow = &db[perm[i] * m..(perm[i] + 1) * m];
            for (pj, &k) in prow.iter_mut().zip(perm) {
                *pj = dbrow[k];
            }
        });
        let mut f = 0.0;
        let mut l = 0.0;
        for i in 0..m {
            let (darow, prow) = (&da[i * m..(i + 1) * m], &self.p[i * m..(i + 1) * m]);
            let mut row = 0.0;
            for j in 0..m {
                let d = darow[j] - prow[j];
                row += d * d;
            }
            f += row;
            l += c[i * m + perm[i]];
        }
        self.f = f;
        self.l = l;
        let mut gt = self.pb.pool.take_overwritten(m * m);
        transpose(&mut gt, g, m);
        let gdiag: Vec<f64> = (0..m).map(|v| g[v * m + perm[v]]).collect();
        let cdiag: Vec<f64> = (0..m).map(|v| c[v * m + perm[v]]).collect();
        let p = &self.p;
        tri_rows_mut(&mut self.df, m)
            .into_par_iter()
            .zip(tri_rows_mut(&mut self.dl, m))
            .enumerate()
            .for_each(|(u, (dfrow, dlrow))| {
                let pu = perm[u];
                let (grow, gtrow) = (&g[u * m..(u + 1) * m], &gt[pu * m..(pu + 1) * m]);
                let (darow, prow) = (&da[u * m..(u + 1) * m], &p[u * m..(u + 1) * m]);
                let (crow, ctrow) = (&c[u * m..(u + 1) * m], &ct[pu * m..(pu + 1) * m]);
                let (gu, cu) = (gdiag[u], cdiag[u]);
                for (w, (dfv, dlv)) in dfrow.iter_mut().zip(dlrow.iter_mut()).enumerate() {
                    let v = u + 1 + w;
                    *dfv = -4.0 * (grow[perm[v]] + gtrow[v] - gu - gdiag[v])
                        - 8.0 * darow[v] * prow[v];
                    *dlv = crow[perm[v]] + ctrow[v] - cu - cdiag[v];
                }
            });
    }

    fn energy(&self) -> f64 {
        self.params.combine(self.f, self.l, self.m)
    }

    /// ΔF of a pair from the rows of D_A and P, O(m).
    fn direct_df(&self, u: usize, v: usize) -> f64 {
        let m = self.m;
        let (dau, dav) = (
            &self.pb.da[u * m..(u + 1) * m],
            &self.pb.da[v * m..(v + 1) * m],
        );
        let (pu, pv) = (&self.p[u * m..(u + 1) * m], &self.p[v * m..(v + 1) * m]);
        let sum = diff_dot(dau, dav, pv, pu);
        -4.0 * (sum + 2.0 * dau[v] * pu[v])
    }

    fn direct_dl(&self, u: usize, v: usize) -> f64 {
        let (c, m, perm) = (self.pb.c, self.m, &self.perm);
        c[u * m + perm[v]] + c[v * m + perm[u]] - c[u * m + perm[u]] - c[v * m + perm[v]]
    }

    /// Weight of ΔF in the linearized energy change.
    fn f_weight(&self) -> f64 {
        let base = (1.0 - self.params.beta) / self.m as f64;
        match self.params.norm {
            Norm::Squared => base,
            Norm::Frobenius => base / (2.0 * self.f.sqrt()),
        }
    }

    /// Exchange σ_r and σ_s (r < s) and update all deltas, O(m²).
    fn apply(&mut self, r: usize, s: usize) {
        let m = self.m;
        let (r, s) = if r < s { (r, s) } else { (s, r) };
        let rs = tri(m, r, s);
        self.f = (self.f + self.df[rs]).max(0.0);
        self.l += self.dl[rs];
        self.perm.swap(r, s);
        for k in 0..m {
            self.p.swap(r * m + k, s * m + k);
        }
        for k in 0..m {
            self.p.swap(k * m + r, k * m + s);
        }
        // x_u = DA_ru − DA_su, y_u = P'_su − P'_ru
        let x: Vec<f64> = (0..m)
            .map(|u| self.pb.da[r * m + u] - self.pb.da[s * m + u])
            .collect();
        let y: Vec<f64> = (0..m)
            .map(|u| self.p[s * m + u] - self.p[r * m + u])
            .collect();
        let (x, y) = (&x, &y);
        tri_rows_mut(&mut self.df, m)
            .into_par_iter()
            .enumerate()
            .for_each(|(u, row)| {
                if u == r || u == s {
                    return;
                }
                Arch::new().dispatch(Rank2 {
                    row,
                    xu: x[u],
                    yu: y[u],
                    x: &x[u + 1..],
                    y: &y[u + 1..],
                });
            });
        // pairs touching r or s: recompute, the two of each k side by side
        let pair = |k: usize, t: usize| if k < t { (k, t) } else { (t, k) };
        let fresh: Vec<[f64; 4]> = (0..m)
            .into_par_iter()
            .map(|k| {
                if k == r || k == s {
                    return [0.0; 4];
                }
                let ((a, b), (c, d)) = (pair(k, r), pair(k, s));
                [
                    self.direct_df(a, b),
                    self.direct_dl(a, b),
                    self.direct_df(c, d),
                    self.direct_dl(c, d),
                ]
            })
            .collect();
        for (k, v) in fresh.iter().enumerate() {
            if k == r || k == s {
                continue;
            }
            for (t, d) in [(r, &v[..2]), (s, &v[2..])] {
                let (a, b) = pair(k, t);
                let i = tri(m, a, b);
                self.df[i] = d[0];
                self.dl[i] = d[1];
            }
        }
        self.df[rs] = self.direct_df(r, s);
        self.dl[rs] = self.direct_dl(r, s);
    }

    /// The pair with the lowest linearized ΔE: (score, r, s).
    fn best_linear(&self) -> (f64, usize, usize) {
        let m = self.m;
        let (wf, wl) = (self.f_weight(), self.params.beta);
        tri_rows(&self.df, m)
            .into_par_iter()
            .zip(tri_rows(&self.dl, m))
            .enumerate()
            .map(|(u, (dfrow, dlrow))| {
                let score = |df, dl| wf * df + wl * dl;
                match Arch::new().dispatch(RowMin(dfrow, dlrow, score)) {
                    Some((sc, w)) => (sc, u, u + 1 + w),
                    None => (f64::INFINITY, u, u),
                }
            })
            .reduce(|| (f64::INFINITY, usize::MAX, usize::MAX), min_pair)
    }

    /// The pair with the lowest exact ΔE.
    fn best_exact(&self) -> (f64, usize, usize) {
        let m = self.m;
        let (params, f) = (self.params, self.f);
        tri_rows(&self.df, m)
            .into_par_iter()
            .zip(tri_rows(&self.dl, m))
            .enumerate()
            .map(|(u, (dfrow, dlrow))| {
                let score = |df, dl| delta_energy(&params, f, df, dl, m);
                match Arch::new().dispatch(RowMin(dfrow, dlrow, score)) {
                    Some((sc, w)) => (sc, u, u + 1 + w),
                    None => (f64::INFINITY, u, u),
                }
            })
            .reduce(|| (f64::INFINITY, usize::MAX, usize::MAX), min_pair)
    }

    fn exact_delta(&self, r: usize, s: usize) -> f64 {
        let k = tri(self.m, r, s);
        delta_energy(&self.params, self.f, self.df[k], self.dl[k], self.m)
    }

    /// Best-improvement descent to a 2-swap local minimum; returns the number of swaps.
    fn descend(&mut self) -> usize {
        let mut steps = 0;
        loop {
            let tol = ACCEPT_TOL * self.energy().abs();
            let use_linear = !(self.params.norm == Norm::Frobenius && self.f <= 0.0);
            let mut cand = if use_linear {
                self.best_linear()
            } else {
                (f64::INFINITY, 0, 0)
            };
            if cand.0 >= -tol || self.exact_delta(cand.1, cand.2) >= -tol {
                cand = self.best_exact();
                if cand.0 >= -tol {
                    return steps;
                }
            }
            self.apply(cand.1, cand.2);
            steps += 1;
        }
    }
}

/// One row of the swap search's rank-2 update, `d_v −= 4 (x_u − x_v)(y_u − y_v)`, compiled for
/// the widest SIMD this CPU has (see [`crate::energy::diff_dot`]).
struct Rank2<'a> {
    row: &'a mut [f64],
    xu: f64,
    yu: f64,
    x: &'a [f64],
    y: &'a [f64],
}

impl WithSimd for Rank2<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) {
        let Rank2 { row, xu, yu, x, y } = self;
        for ((d, &xv), &yv) in row.iter_mut().zip(x).zip(y) {
            *d -= 4.0 * (xu - xv) * (yu - yv);
        }
    }
}

/// [`row_argmin`] compiled for the widest SIMD this CPU has (see [`crate::energy::diff_dot`]).
struct RowMin<'a, F>(&'a [f64], &'a [f64], F);

impl<F: Fn(f64, f64) -> f64> WithSimd for RowMin<'_, F> {
    type Output = Option<(f64, usize)>;
    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) -> Self::Output {
        row_argmin(self.0, self.1, self.2)
    }
}

/// The lowest `score(df[w], dl[w])` below +∞ and its first position w, as a sequential scan
/// with a strict `<` finds it, but in eight independent lanes of plain selects, so that the
/// compiler vectorizes the scores (the exact ΔE's square roots among them): lane k keeps its
/// first minimum, and the lanes merge to the lowest value, ties to the lowest position,
/// which is the first minimum of the row. NaN scores never win, as in the scan.
#[inline(always)]
fn row_argmin(df: &[f64], dl: &[f64], score: impl Fn(f64, f64) -> f64) -> Option<(f64, usize)> {
    const L: usize = 8;
    let mut bv = [f64::INFINITY; L];
    let mut bi = [usize::MAX; L];
    let n = df.len().min(dl.len());
    let body = n - n % L;
    for (c, (fc, lc)) in df[..body]
        .chunks_exact(L)
        .zip(dl[..body].chunks_exact(L))
        .enumerate()
    {
        for k in 0..L {
            let sc = score(fc[k], lc[k]);
            let better = sc < bv[k];
            bv[k] = if better { sc } else { bv[k] };
            bi[k] = if better { c * L + k } else { bi[k] };
        }
    }
    let mut best: Option<(f64, usize)> = None;
    for k in 0..L {
        if bi[k] != usize::MAX && best.is_none_or(|(v, i)| bv[k] < v || (bv[k] == v && bi[k] < i)) {
            best = Some((bv[k], bi[k]));
        }
    }
    for w in body..n {
        let sc = score(df[w], dl[w]);
        if sc < best.map_or(f64::INFINITY, |b| b.0) {
            best = Some((sc, w));
        }
    }
    best
}

/// Index of pair (u, v), u < v, in an upper triangle packed row by row: row u holds
/// v = u + 1 .. m.
fn tri(m: usize, u: usize, v: usize) -> usize {
    debug_assert!(u < v && v < m);
    u * (2 * m - u - 1) / 2 + (v - u - 1)
}

/// The rows of a packed upper triangle (see [`tri`]).
fn tri_rows(t: &[f64], m: usize) -> Vec<&[f64]> {
    let mut rows = Vec::with_capacity(m);
    let mut rest = t;
    for u in 0..m {
        let (row, r) = rest.split_at(m - u - 1);
        rows.push(row);
        rest = r;
    }
    rows
}

/// [`tri_rows`], mutable.
fn tri_rows_mut(t: &mut [f64], m: usize) -> Vec<&mut [f64]> {
    let mut rows = Vec::with_capacity(m);
    let mut rest = t;
    for u in 0..m {
        let (row, r) = rest.split_at_mut(m - u - 1);
        rows.push(row);
        rest = r;
    }
    rows
}

fn min_pair(a: (f64, usize, usize), b: (f64, usize, usize)) -> (f64, usize, usize) {
    // lowest score, ties to the lowest (u, v): associative and commutative, so any
    // reduction order gives the same pair
    if b.0 < a.0 || (b.0 == a.0 && (b.1, b.2) < (a.1, a.2)) {
        b
    } else {
        a
    }
}

/// Row-major m×m transpose, in tiles.
fn transpose(out: &mut [f64], a: &[f64], m: usize) {
    const T: usize = 32;
    for i0 in (0..m).step_by(T) {
        for j0 in (0..m).step_by(T) {
            for i in i0..(i0 + T).min(m) {
                for j in j0..(j0 + T).min(m) {
                    out[j * m + i] = a[i * m + j];
                }
            }
        }
    }
}

/// The first FW step from the barycenter J/m ignoring displacement: the gradient is then
/// rank one, −(D_A 1)(D_B 1)ᵀ, and its LAP matches points by rank of their total distance
/// to the rest of their set (rearrangement inequality).
fn centrality_match(da: &[f64], db: &[f64], m: usize) -> Vec<usize> {
    let rank = |d: &[f64]| {
        let sums: Vec<f64> = d.chunks(m).map(|r| r.iter().sum()).collect();
        let mut idx: Vec<usize> = (0..m).collect();
        idx.sort_by(|&x, &y| sums[x].total_cmp(&sums[y]).then(x.cmp(&y)));
        idx
    };
    let (ra, rb) = (rank(da), rank(db));
    let mut perm = vec![0; m];
    for (&i, &j) in ra.iter().zip(&rb) {
        perm[i] = j;
    }
    perm
}

/// The LAP step from the barycenter X = J/m on the relaxed energy with the displacement term
/// included (the start of POT's fused Gromov–Wasserstein solver): gradient
/// −4w (D_A 1)(D_B 1)ᵀ / m + β C, with w the weight of F at the relaxed F(J/m).
fn barycenter_step(pb: Problem<'_>, params: EnergyParams) -> Vec<usize> {
    let Problem { da, db, c, m, .. } = pb;
    let ra: Vec<f64> = da.chunks(m).map(|r| r.iter().sum()).collect();
    let rb: Vec<f64> = db.chunks(m).map(|r| r.iter().sum()).collect();
    let (sa, sb): (f64, f64) = (ra.iter().sum(), rb.iter().sum());
    let fa: f64 = da.iter().map(|x| x * x).sum();
    let fb: f64 = db.iter().map(|x| x * x).sum();
    let f_bary = (fa + fb - 2.0 * sa * sb / (m * m) as f64).max(0.0);
    let base = (1.0 - params.beta) / m as f64;
    let w = match params.norm {
        Norm::Frobenius if f_bary > 0.0 => base / (2.0 * f_bary.sqrt()),
        _ => base,
    };
    // written in full below
    let mut cost = pb.pool.take_overwritten(m * m);
    for i in 0..m {
        for j in 0..m {
            cost[i * m + j] = -4.0 * w * ra[i] * rb[j] / m as f64 + params.beta * c[i * m + j];
        }
    }
    lap_step(&cost, min_max(&cost), m, None).0
}

/// An ε-optimal LAP of a dense cost matrix by auction, ε relative to its range; from the
/// previous step's prices when given (the linearized costs of consecutive Frank–Wolfe steps
/// are close, so far fewer bids are needed from a smaller starting ε).
/// `bounds`: the smallest and largest cost (computed where the costs are written).
fn lap_step(
    cost: &[f64],
    bounds: (f64, f64),
    m: usize,
    warm: Option<Vec<f64>>,
) -> (Vec<usize>, Option<Vec<f64>>) {
    let (lo, hi) = bounds;
    let range = hi - lo;
    if range.is_nan() || range <= 0.0 {
        // every assignment costs the same
        return ((0..m).collect(), None);
    }
    let (warm_eps, end_eps) = if m <= SMALL {
        LAP_EPS_SMALL
    } else {
        LAP_EPS_LARGE
    };
    let eps_end = range * end_eps / m as f64;
    // Useful prices spread by at most the cost range (ε-complementary slackness bounds
    // p_j − p_k by c_ik − c_ij + ε); prices of very different costs, even rescaled (see
    // [`Prices::rescaled`]), would take the auction forever to correct in steps of ε: start
    // cold instead.
    let useful = |p: &[f64]| {
        let (a, b) = min_max(p);
        b - a <= 2.0 * range
    };
    let (perm, prices) = match warm {
        // Warm phases may scan in f32 (see `lap::F32_EPS`); cold ones stay in f64: in f32
        // too, `fgw_quality` went to 10 / 10 of 64 above FGW and was no faster.
        // (Bench instance, n = 300, 167k bids in all with the rescaled prices: cold starts
        // from column-reduced prices −min_i c_ij took 175k, cold starts at 0.1 / 0.05 of the
        // range 172k / 174k; ε factors of 5, 7 or 20 and a warm start at 10⁻³ measured no
        // clear difference in time. 2026-12-21, none kept.)
        Some(p) if p.len() == m && useful(&p) => {
            auction_bounded(cost, bounds, m, p, (range * warm_eps, eps_end, 10.0), true)
        }
        _ => auction_bounded(
            cost,
            bounds,
            m,
            vec![0.0; m],
            (range * 0.25, eps_end, 10.0),
            false,
        ),
    };
    (perm, Some(prices))
}

/// ε of the Frank–Wolfe LAPs relative to the cost range: (start when warm, end · m). FW
/// needs a good linear minimizer, not an exact one. Up to m = 400 a warm start at 3·10⁻³
/// (one at 10⁻³ after a kick, or 10⁻⁴ anywhere, runs into price wars) and the end at 10⁻⁴:
/// on fresh m = 300 pairs (`benches/peers/fgw_quality.py`, two sets of 64 runs) that left
/// the result above POT FGW's in 8 and 10 runs instead of 12 and 16 with the end at 10⁻²,
/// for about 10 % more time on the bench instance (and E 0.332085 instead of 0.332092).
/// The end at 3·10⁻⁴: 9 and 10 of 64 above FGW (this code's 8 and 9), E 0.332092, and only
/// 2.3 % fewer instructions (cachegrind, 1 thread, 2026-12-21): the last phase is not
/// where the auctions' time goes.
/// Above, the finer warm start takes FW closer to its fixed point, which saves swaps that
/// cost O(m²) each.
/// The warm auctions take 0.6–2.5 ms each at m = 300 here. An exact JV warm-started from the
/// previous step's prices instead (the cost matrix has changed by then, so many rows go
/// through augmentation) made the whole assignment 3× slower (2026-12-21: 110.8 against
/// 38.4 ms, same energy).
const LAP_EPS_SMALL: (f64, f64) = (3e-3, 1e-4);
const LAP_EPS_LARGE: (f64, f64) = (1e-3, 1e-4);

/// The column prices of an auction, with the weight w of the gradient term in the costs
/// −4w·G + β·C they were bid on.
#[derive(Clone)]
struct Prices {
    p: Vec<f64>,
    w: f64,
}

impl Prices {
    /// The prices as a warm start for the costs of weight `w`. With the Frobenius norm w =
    /// (1 − β) / (2m√F) changes with F from one LAP to the next, and a kick's F is not its
    /// incumbent's; the costs are nearly all gradient term (β is small), so their duals
    /// scale with w. Unscaled, the first ε phase of each warm auction spent its bids moving
    /// every price by the same factor. On the bench instance (n = 300): 197k → 167k bids
    /// over its 20 auctions (the first phases 45.6k → 18.7k), the same energy, and
    /// `greedy_profile` six interleaved pairs of 31 runs 19.9–20.5 → 18.3–19.2 ms, each pair
    /// lower; `fgw_quality` sets 1 / 2 still 8 / 9 of 64 above FGW, 125 of the 128 energies
    /// the same to the 6 digits it prints (one lower, two higher by at most 1.5·10⁻⁴
    /// relative; 2026-12-21). Any prices give an ε-optimal result: this only saves bids.
    fn rescaled(self, w: f64) -> Vec<f64> {
        let mut p = self.p;
        let k = w / self.w;
        if k != 1.0 && k.is_finite() {
            p.iter_mut().for_each(|x| *x *= k);
        }
        p
    }
}

/// How long a Frank–Wolfe run goes on.
#[derive(Clone, Copy)]
struct FwLimits {
    /// LAPs at most.
    max_steps: usize,
    /// Stop after a step that lowers E by less than this fraction.
    tol: f64,
    /// Confirm the fixed point with an exact LAP (the auction is only ε-optimal).
    confirm: bool,
}

/// A permutation with what a later stage reuses: its gradient G = D_A · D_B[σ, :] in single
/// precision, the column prices of the last LAP solved near it, its energy and the LAPs
/// spent on it.
struct Relaxed<'a> {
    perm: Vec<usize>,
    /// G / `scale32` in single precision (see [`Problem::gradient`])
    g: Buf<'a, f32>,
    prices: Option<Prices>,
    e: f64,
    laps: usize,
}

/// Frank–Wolfe on the concave relaxation, i.e. iterated LAP on the linearized energy, from
/// σ (with its gradient G and LAP prices when known). Each LAP is warm-started from the
/// previous prices and G is updated in O(m² d) when d entries of σ change.
fn frank_wolfe<'a>(
    pb: Problem<'a>,
    perm: Vec<usize>,
    g: Option<Buf<'a, f32>>,
    prices: Option<Prices>,
    params: EnergyParams,
    lim: FwLimits,
) -> Relaxed<'a> {
    let m = pb.m;
    let base = (1.0 - params.beta) / m as f64;
    let (mut f, mut l) = pb.terms(&perm);
    let mut r = Relaxed {
        g: g.unwrap_or_else(|| pb.gradient(&perm)),
        perm,
        prices,
        e: params.combine(f, l, m),
        laps: 0,
    };
    // written in full before each LAP
    let mut cost = pb.pool.take_overwritten(m * m);
    while r.laps < lim.max_steps {
        let w = match params.norm {
            Norm::Squared => base,
            Norm::Frobenius if f > 0.0 => base / (2.0 * f.sqrt()),
            Norm::Frobenius => break,
        };
        // G is kept in the unit scale32
        let bounds = fill_costs(&mut cost, &r.g, pb.c, -4.0 * w * pb.scale32, params.beta);
        let warm = r.prices.take().map(|pr| pr.rescaled(w));
        let (mut next, p) = lap_step(&cost, bounds, m, warm);
        let p = p.map(|p| Prices { p, w });
        r.laps += 1;
        let e = r.e;
        // the same permutation: the same terms, no O(m²) pass (on the n = 300 bench
        // instance, two of the 18 auctions and most confirming LAPs)
        let terms_of = |next: &[usize], perm: &[usize], f, l| {
            if next == perm { (f, l) } else { pb.terms(next) }
        };
        let (mut fn_, mut ln) = terms_of(&next, &r.perm, f, l);
        let mut en = params.combine(fn_, ln, m);
        if en >= e - ACCEPT_TOL * e.abs() {
            if !lim.confirm {
                r.prices = p;
                break;
            }
            // The auction is only ε-optimal: confirm the fixed point with an exact LAP,
            // warm-started from its prices (nearly optimal duals, so few augmentations).
            let sol = match &p {
                Some(pr) => {
                    let v: Vec<f64> = pr.p.iter().map(|x| -x).collect();
                    solve_dense_warm(&cost, m, &v)
                }
                None => solve_dense(&cost, m),
            };
            r.prices = p;
            next = match sol {
                Ok(sol) => sol.row_to_col,
                Err(_) => break,
            };
            r.laps += 1;
            (fn_, ln) = terms_of(&next, &r.perm, f, l);
            en = params.combine(fn_, ln, m);
            if en >= e - ACCEPT_TOL * e.abs() {
                break;
            }
        } else {
            r.prices = p;
        }
        pb.update_gradient(&mut r.g, &r.perm, &next);
        let gain = (e - en) / e.abs().max(f64::MIN_POSITIVE);
        r.perm = next;
        r.e = en;
        (f, l) = (fn_, ln);
        if gain < lim.tol {
            break;
        }
    }
    r
}

/// cost ← a·G + b·C and the (min, max) of the costs (the LAP needs them) in the same pass, in
/// 8 lanes as `min_max`, compiled for the widest SIMD this CPU has (see
/// [`crate::energy::diff_dot`]).
fn fill_costs(cost: &mut [f64], g: &[f32], c: &[f64], a: f64, b: f64) -> (f64, f64) {
    struct Op<'a> {
        cost: &'a mut [f64],
        g: &'a [f32],
        c: &'a [f64],
        a: f64,
        b: f64,
    }
    impl WithSimd for Op<'_> {
        type Output = (f64, f64);
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) -> (f64, f64) {
            let Op { cost, g, c, a, b } = self;
            let mut acc = Bounds8::new();
            let mut cch = cost.chunks_exact_mut(8);
            let mut gch = g.chunks_exact(8);
            let mut pch = c.chunks_exact(8);
            for ((ck, gk), pk) in (&mut cch).zip(&mut gch).zip(&mut pch) {
                let mut v = [0.0; 8];
                for k in 0..8 {
                    v[k] = a * f64::from(gk[k]) + b * pk[k];
                }
                ck.copy_from_slice(&v);
                acc.add(&v);
            }
            let (ct, gt, pt) = (cch.into_remainder(), gch.remainder(), pch.remainder());
            for ((ck, &gk), &pk) in ct.iter_mut().zip(gt).zip(pt) {
                *ck = a * f64::from(gk) + b * pk;
            }
            acc.add(ct);
            acc.finish()
        }
    }
    Arch::new().dispatch(Op { cost, g, c, a, b })
}

/// The swap search from a Frank–Wolfe result: (state at the local minimum, LAPs + swaps).
/// Its exact G comes from `near`'s when given (an update), else from a full product.
fn swap_search<'a>(
    pb: Problem<'a>,
    params: EnergyParams,
    r: Relaxed<'a>,
    near: Option<Anchor<'_, 'a>>,
) -> (Search<'a>, usize) {
    let g = match near {
        Some(n) => n.gradient_at(&r.perm),
        None => pb.gradient(&r.perm),
    };
    let mut s = Search::new(pb, r.perm, Some(g), params);
    s.prices = r.prices;
    let sw = s.descend();
    (s, r.laps + sw)
}

/// Replace `best` by each trial, in order, that lowers its energy by more than the acceptance
/// tolerance; returns the trials' LAPs and swaps.
fn keep_better<'a>(best: &mut Search<'a>, trials: Vec<(Search<'a>, usize)>) -> usize {
    let mut steps = 0;
    for (trial, k) in trials {
        steps += k;
        if trial.energy() < best.energy() - ACCEPT_TOL * best.energy().abs() {
            *best = trial;
        }
    }
    steps
}

/// Kicked permutations repaired side by side: Frank–Wolfe from the anchor's gradient (updated
/// in single precision) and `prices`, then the swap search from the anchor's exact G.
fn repair_kicks<'a>(
    pb: Problem<'a>,
    params: EnergyParams,
    lim: FwLimits,
    anchor: Anchor<'_, 'a>,
    prices: &Option<Prices>,
    perms: Vec<Vec<usize>>,
) -> Vec<(Search<'a>, usize)> {
    perms
        .into_par_iter()
        .map(|perm| {
            let g = anchor.gradient32_at(&perm);
            let r = frank_wolfe(pb, perm, Some(g), prices.clone(), params, lim);
            swap_search(pb, params, r, Some(anchor))
        })
        .collect()
}

/// The k nearest neighbours of point i in A (including i), by D_A.
fn neighbours(da: &[f64], m: usize, i: usize, k: usize) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..m).collect();
    let row = &da[i * m..(i + 1) * m];
    let k = k.min(m);
    idx.select_nth_unstable_by(k - 1, |&x, &y| row[x].total_cmp(&row[y]).then(x.cmp(&y)));
    idx.truncate(k);
    idx.sort_unstable();
    idx
}

impl Assigner for Greedy {
    fn name(&self) -> &'static str {
        "greedy"
    }

    fn assign(&self, source: &[Point], target: &[Point]) -> Result<Assignment, AssignError> {
        let start = std::time::Instant::now();
        crate::validate_pair(source, target)?;
        self.params.validate()?;
        crate::error::check_dense("greedy", source.len(), target.len())?;
        let m = source.len();
        if m == 1 {
            let info = info_for("greedy", source, target, &[0], self.params, None, 0, start);
            return Ok(Assignment {
                perm: vec![0],
                plan: None,
                info,
            });
        }
        let pool = Pool::new(m * m);
        let mut da = pool.take_overwritten(m * m);
        let mut db = pool.take_overwritten(m * m);
        let mut c = pool.take_overwritten(m * m);
        let mut ct = pool.take_overwritten(m * m);
        let (mut da32, mut db32) = (pool.take::<f32>(0), pool.take::<f32>(0));
        let ((sa, sb), ()) = rayon::join(
            || {
                rayon::join(
                    || {
                        distance_matrix_into(source, &mut da);
                        single(&da, &mut da32.v)
                    },
                    || {
                        distance_matrix_into(target, &mut db);
                        single(&db, &mut db32.v)
                    },
                )
            },
            || {
                cross_distance_into(source, target, &mut c);
                transpose(&mut ct, &c, m);
            },
        );
        let pb = Problem {
            da: &da,
            db: &db,
            da32: &da32,
            db32: &db32,
            scale32: sa * sb,
            c: &c,
            ct: &ct,
            m,
            pool: &pool,
        };
        let params = self.params;
        let limits = |cap: usize| FwLimits {
            max_steps: self.max_fw_steps.min(cap),
            tol: self.fw_tol,
            confirm: true,
        };

        let mut iterations = 0;
        let relax = |perm: Vec<usize>, g, prices, cap: usize| {
            frank_wolfe(pb, perm, g, prices, params, limits(cap))
        };
        let search = |r| swap_search(pb, params, r, None);
        // Frank–Wolfe from σ, then the swap search.
        let run = |perm: Vec<usize>, g, cap: usize| search(relax(perm, g, None, cap));
        let lap_candidate = || -> Result<Option<(Vec<usize>, f64)>, AssignError> {
            if !self.lap_start {
                return Ok(None);
            }
            let lap = if m <= PAPER_START_MAX || m > SMALL {
                solve_dense(&c, m)?.row_to_col
            } else {
                // a start needs no exact LAP: the swap search repairs the last ε
                lap_step(&c, min_max(&c), m, None).0
            };
            let (f, l) = pb.terms(&lap);
            Ok(Some((lap, params.combine(f, l, m))))
        };
        // Kick rounds (module documentation, 4.): in batches from the same incumbent,
        // repaired side by side (a fixed pairing, so the result does not depend on the number
        // of threads): shuffle the targets of a random point's k nearest neighbours, then
        // Frank–Wolfe (from the incumbent's gradient, updated) and the swap search repair
        // the rest.
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let k = self.neighbourhood.unwrap_or((m / 3).max(8)).min(m);
        let rounds = self.rounds.unwrap_or(if m <= SMALL { 2 } else { 0 });
        let mut done = 0;
        let kick = |rng: &mut ChaCha8Rng, base: &[usize], batch: usize| -> Vec<Vec<usize>> {
            (0..batch)
                .map(|_| {
                    let mut perm = base.to_vec();
                    let centre = rng.random_range(0..m);
                    let group = neighbours(&da, m, centre, k);
                    for t in (1..group.len()).rev() {
                        let q = rng.random_range(0..=t);
                        perm.swap(group[q], group[t]);
                    }
                    perm
                })
                .collect()
        };
        let kick_limits = limits(KICK_FW_STEPS);
        let mut best: Option<Search<'_>> = None;
        let mut lap = None;
        if self.barycenter_start && m <= PAPER_START_MAX {
            // the two relaxation starts are independent: run them side by side
            let (x, y) = rayon::join(
                || run(centrality_match(&da, &db, m), None, usize::MAX),
                || run(barycenter_step(pb, params), None, usize::MAX),
            );
            iterations += x.1 + y.1;
            best = Some(if y.0.energy() < x.0.energy() {
                y.0
            } else {
                x.0
            });
        } else if self.barycenter_start && m <= SMALL {
            // Two starts side by side. (a) The centrality match, FW capped above m = 200.
            // (b) The path POT's fused Gromov–Wasserstein solver takes (barycenter start,
            // Frank–Wolfe on the squared norm, where structure outweighs displacement far more
            // and FW converges in a few steps; no exact confirmation, it is only a start),
            // then continued on the true energy; it ends in a different basin, sometimes a
            // better one (the bench's n = 300 instance). Only the better of the two goes on to
            // the swap search (the kicks start from it): a second O(m²) build and descent
            // bought nothing.
            // Measured and not kept (`fgw_quality` sets 1 and 2, 2026-12-21): for the
            // Frobenius norm, a second squared run from the barycenter with POT's reweighted
            // β' = 1 / (1 + (1 − β) / (2β√F₁)), F₁ from the first run, before the
            // continuation. Runs above FGW's energy fell from 8 / 10 to 3 / 3 of 64, but on
            // the bench instance that run took 19 LAPs (about 50 ms; E 0.332085 → 0.331681);
            // capped at 4–8 LAPs it ended above the default there (0.333161). With F₁ taken
            // from the centrality match instead, 7–9 misses: β' needs F of a good solution.
            let squared = EnergyParams {
                norm: Norm::Squared,
                ..params
            };
            let fgw_path = || {
                let r = frank_wolfe(
                    pb,
                    barycenter_step(pb, squared),
                    None,
                    None,
                    squared,
                    FwLimits {
                        confirm: false,
                        ..limits(usize::MAX)
                    },
                );
                // G does not depend on the norm
                let laps = r.laps;
                // cold: warm from the squared run's prices, rescaled, took 169k bids in all
                // on the bench instance against 167k
                let mut t = relax(r.perm, Some(r.g), None, usize::MAX);
                t.laps += laps;
                t
            };
            let cent_cap = if m > CENTRALITY_CAP_FROM {
                CENTRALITY_FW_STEPS
            } else {
                usize::MAX
            };
            // The LAP start's LAP is a job of its own beside (a): the thread that is free
            // first takes it (the other one has stolen (b) by then, the older job).
            let ((x, l), y) = rayon::join(
                || {
                    rayon::join(
                        || relax(centrality_match(&da, &db, m), None, None, cent_cap),
                        lap_candidate,
                    )
                },
                fgw_path,
            );
            let l = l?;
            // the winner's LAPs are counted with its swaps below
            let (w, other_laps) = if y.e < x.e { (y, x.laps) } else { (x, y.laps) };
            iterations += other_laps;
            if rounds > 0 && l.as_ref().is_none_or(|(_, e_lap)| *e_lap >= w.e) {
                // The LAP start cannot win (it would have to beat the searched energy, which
                // is at most w's): the first kicks are drawn from w itself and repaired beside
                // w's swap search, all from w's exact G, so that the search's O(m²) passes do
                // not leave a thread idle between the starts and the kicks. (Before, kicks
                // came from the searched w; a timeline at n = 300 had that search at about
                // 3 ms of 25, its par_iter passes too fine to keep both threads busy.
                // `greedy_profile` eight interleaved pairs of 31 runs: lower in 7; 1.5 % more
                // instructions; `fgw_quality` 125 of 128 energies the same, two lower, one
                // higher by 2.5·10⁻⁵ relative; the Fig. 8 metrics and recovery unchanged;
                // 2026-12-21.)
                let g = pb.gradient(&w.perm);
                let batch = rounds.min(KICKS_PER_BATCH);
                let perms = kick(&mut rng, &w.perm, batch);
                let anchor = Anchor {
                    pb,
                    g: &g,
                    perm: &w.perm,
                };
                let ((mut s, sw), trials) = rayon::join(
                    || {
                        let mut s = Search::new(pb, w.perm.clone(), Some(pb.pool.copy(&g)), params);
                        s.prices = w.prices.clone();
                        let sw = s.descend();
                        (s, sw)
                    },
                    || repair_kicks(pb, params, kick_limits, anchor, &w.prices, perms),
                );
                iterations += w.laps + sw;
                iterations += keep_better(&mut s, trials);
                done = batch;
                lap = Some(None);
                best = Some(s);
            } else {
                lap = Some(l);
                let (s, k) = search(w);
                iterations += k;
                best = Some(s);
            }
        } else if self.barycenter_start {
            // above m = 400 one relaxation start: each costs more than it gains there
            let (x, steps) = run(centrality_match(&da, &db, m), None, usize::MAX);
            iterations += steps;
            best = Some(x);
        }
        if m <= PAPER_START_MAX {
            // Alg. 1 itself is one more start where its O(m³) sweeps are cheap.
            let id: Vec<usize> = (0..m).collect();
            let mut se =
                crate::SwapEnergy::from_matrices(da.to_vec(), db.to_vec(), c.to_vec(), id, params);
            let (acc, _) = PaperGreedy::new()
                .beta(params.beta)
                .norm(params.norm)
                .descend(&mut se);
            iterations += acc;
            let (s, steps) = run(se.perm().to_vec(), None, usize::MAX);
            iterations += steps;
            if best.as_ref().is_none_or(|b| s.energy() < b.energy()) {
                best = Some(s);
            }
        }
        let lap = match lap {
            Some(l) => l,
            None => lap_candidate()?,
        };
        if let Some((lap, e_lap)) = lap {
            // Worth a descent only when the displacement optimum already beats what we have
            // (it does when B is A up to small moves, as in the recovery benchmark).
            if best.as_ref().is_none_or(|b| e_lap < b.energy()) {
                let (s, steps) = run(lap, None, usize::MAX);
                iterations += steps;
                if best.as_ref().is_none_or(|b| s.energy() < b.energy()) {
                    best = Some(s);
                }
            }
        }
        let mut best = match best {
            Some(b) => b,
            None => {
                let (s, steps) = run((0..m).collect(), None, usize::MAX);
                iterations += steps;
                s
            }
        };

        while done < rounds {
            let batch = (rounds - done).min(KICKS_PER_BATCH);
            let perms = kick(&mut rng, &best.perm, batch);
            let trials = repair_kicks(pb, params, kick_limits, best.anchor(), &best.prices, perms);
            iterations += keep_better(&mut best, trials);
            done += batch;
        }
        let perm = best.perm.clone();
        let info = info_for(
            "greedy", source, target, &perm, params, None, iterations, start,
        );
        Ok(Assignment {
            perm,
            plan: None,
            info,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::energy_unchecked;
    use crate::energy::{cross_distance, distance_matrix};

    pub(super) fn problem<'a>(
        da: &'a [f64],
        db: &'a [f64],
        c: &'a [f64],
        ct: &'a [f64],
        pool: &'a Pool,
    ) -> Problem<'a> {
        // leaked: a test's few matrices, kept for the `Problem`'s lifetime
        let (mut da32, mut db32) = (Vec::new(), Vec::new());
        let (sa, sb) = (single(da, &mut da32), single(db, &mut db32));
        Problem {
            da,
            db,
            da32: Box::leak(da32.into_boxed_slice()),
            db32: Box::leak(db32.into_boxed_slice()),
            scale32: sa * sb,
            c,
            ct,
            m: ct.len().isqrt(),
            pool,
        }
    }

    pub(super) fn transposed(c: &[f64]) -> Vec<f64> {
        let m = c.len().isqrt();
        let mut ct = vec![0.0; m * m];
        transpose(&mut ct, c, m);
        ct
    }

    fn pts(n: usize, seed: u64) -> Vec<Point> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)])
            .collect()
    }

    #[test]
    fn buffers_left_by_earlier_assignments_never_show_in_a_result() {
        // Pools take the spare buffers of earlier assignments, stale contents and all (the
        // larger ones serve smaller sizes too); every result must be as from fresh memory.
        let run = |m: usize, seed: u64| {
            let r = Greedy::new()
                .assign(&pts(m, seed), &pts(m, seed + 1))
                .unwrap();
            (r.perm, r.info.energy.to_bits())
        };
        let first = [run(150, 1), run(37, 3), run(150, 5)];
        // interleaved sizes, so buffers written by one size are handed to another
        for _ in 0..2 {
            let again = [run(150, 1), run(37, 3), run(150, 5)];
            assert_eq!(again, first);
        }
        let spare = SPARE.lock().unwrap();
        assert!(spare.iter().map(Vec::capacity).sum::<usize>() <= SPARE_MAX);
    }

    #[test]
    fn gradients_of_both_precisions_and_their_updates_match_a_direct_sum() {
        // G_uj = Σ_k DA_uk DB_{σ_k j}, summed directly: the oracle of the blocked products
        // and of their O(m²d) updates (few and many changes, the latter a full product).
        let m = 70;
        let (a, b) = (pts(m, 11), pts(m, 12));
        let (da, db, c) = (
            distance_matrix(&a),
            distance_matrix(&b),
            cross_distance(&a, &b),
        );
        let ct = transposed(&c);
        let pool = Pool::new(m * m);
        let pb = problem(&da, &db, &c, &ct, &pool);
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let shuffled = |rng: &mut ChaCha8Rng, mut p: Vec<usize>, swaps: usize| {
            for _ in 0..swaps {
                let (u, v) = (rng.random_range(0..m), rng.random_range(0..m));
                p.swap(u, v);
            }
            p
        };
        let direct = |perm: &[usize]| -> Vec<f64> {
            let mut g = vec![0.0; m * m];
            for u in 0..m {
                for (k, &pk) in perm.iter().enumerate() {
                    for j in 0..m {
                        g[u * m + j] += da[u * m + k] * db[pk * m + j];
                    }
                }
            }
            g
        };
        let worst = |g: &[f64], want: &[f64]| {
            let scale = want.iter().fold(0.0f64, |s, x| s.max(x.abs()));
            g.iter()
                .zip(want)
                .fold(0.0f64, |w, (x, y)| w.max((x - y).abs()))
                / scale
        };
        let old = shuffled(&mut rng, (0..m).collect(), 200);
        let g = pb.gradient::<f64>(&old);
        assert!(worst(&g, &direct(&old)) < 1e-13, "f64 product");
        // f32: G / scale32, single precision throughout
        let s = pb.scale32;
        let widen = |g: &[f32]| g.iter().map(|&x| s * f64::from(x)).collect::<Vec<f64>>();
        let g32 = pb.gradient::<f32>(&old);
        let exact = direct(&old);
        assert!(worst(&widen(&g32), &exact) < 1e-5, "f32 product");
        // single precision is what it says: not exact
        assert!(worst(&widen(&g32), &exact) > 1e-12);
        let anchor = Anchor {
            pb,
            g: &g,
            perm: &old,
        };
        for swaps in [1, 5, 40] {
            let new = shuffled(&mut rng, old.clone(), swaps);
            let want = direct(&new);
            let mut h = pool.copy(&g);
            pb.update_gradient(&mut h, &old, &new);
            assert!(worst(&h, &want) < 1e-13, "f64 update, {swaps} swaps");
            let mut h32 = pool.copy(&g32);
            pb.update_gradient(&mut h32, &old, &new);
            assert!(
                worst(&widen(&h32), &want) < 1e-5,
                "f32 update, {swaps} swaps"
            );
            assert!(worst(&anchor.gradient_at(&new), &want) < 1e-13);
            let h32 = anchor.gradient32_at(&new);
            assert!(worst(&widen(&h32), &want) < 1e-5, "f32 from the anchor");
        }
    }

    #[test]
    fn maintained_deltas_equal_direct_recomputation() {
        for norm in [Norm::Frobenius, Norm::Squared] {
            let (a, b) = (pts(37, 1), pts(37, 2));
            let params = EnergyParams::new(0.05).norm(norm);
            let (da, db, c) = (
                distance_matrix(&a),
                distance_matrix(&b),
                cross_distance(&a, &b),
            );
            let ct = transposed(&c);
            let pool = Pool::new(37 * 37);
            let pb = problem(&da, &db, &c, &ct, &pool);
            let mut s = Search::new(pb, (0..37).collect(), None, params);
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            for _ in 0..60 {
                let (r, t) = (rng.random_range(0..37), rng.random_range(0..37));
                if r != t {
                    s.apply(r, t);
                }
            }
            let fresh = Search::new(pb, s.perm.clone(), None, params);
            for u in 0..37 {
                for v in (u + 1)..37 {
                    let k = tri(37, u, v);
                    assert!((s.df[k] - fresh.df[k]).abs() < 1e-9, "dF({u},{v})");
                    assert!((s.dl[k] - fresh.dl[k]).abs() < 1e-12, "dL({u},{v})");
                    assert!((s.df[k] - s.direct_df(u, v)).abs() < 1e-9);
                }
            }
            let e = energy_unchecked(&a, &b, &s.perm, params);
            assert!((s.energy() - e.energy).abs() < 1e-10);
            // and the deltas are those of SwapEnergy
            let se = crate::SwapEnergy::new(&a, &b, &s.perm, params).unwrap();
            for (u, v) in [(0, 1), (3, 30), (12, 36)] {
                let (df, dl) = se.swap_delta_terms(u, v).unwrap();
                assert!((df - s.df[tri(37, u, v)]).abs() < 1e-9);
                assert!((dl - s.dl[tri(37, u, v)]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn linearized_delta_bounds_exact_delta_from_above() {
        let (a, b) = (pts(25, 4), pts(25, 5));
        let params = EnergyParams::new(0.01);
        let (da, db, c) = (
            distance_matrix(&a),
            distance_matrix(&b),
            cross_distance(&a, &b),
        );
        let ct = transposed(&c);
        let pool = Pool::new(25 * 25);
        let s = Search::new(
            problem(&da, &db, &c, &ct, &pool),
            (0..25).collect(),
            None,
            params,
        );
        let (wf, wl) = (s.f_weight(), params.beta);
        for u in 0..25 {
            for v in (u + 1)..25 {
                let k = tri(25, u, v);
                let lin = wf * s.df[k] + wl * s.dl[k];
                assert!(s.exact_delta(u, v) <= lin + 1e-15);
            }
        }
    }
}

#[cfg(test)]
mod descent_tests {
    use super::*;
    use crate::energy::{cross_distance, distance_matrix};

    #[test]
    fn descent_ends_in_a_two_swap_local_minimum() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let a: Vec<Point> = (0..60)
            .map(|_| [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)])
            .collect();
        let b: Vec<Point> = (0..60)
            .map(|_| [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)])
            .collect();
        let params = EnergyParams::new(4e-4);
        let (da, db, c) = (
            distance_matrix(&a),
            distance_matrix(&b),
            cross_distance(&a, &b),
        );
        let ct = tests::transposed(&c);
        let pool = Pool::new(60 * 60);
        let pb = tests::problem(&da, &db, &c, &ct, &pool);
        let mut s = Search::new(pb, (0..60).collect(), None, params);
        let steps = s.descend();
        assert!(steps > 0);
        let mut se = crate::SwapEnergy::new(&a, &b, &s.perm, params).unwrap();
        let (acc, _) = crate::PaperGreedy::new().beta(4e-4).descend(&mut se);
        assert_eq!(acc, 0);
    }
}

//! The energy E(σ) of DESIGN.md §2 and its exact incremental swap deltas.
//!
//! ```text
//! E(σ) = (1 − β) · S(σ) / m + β · L(σ)
//! S(σ) = ‖D_A − D_B(σ)‖_F            (Norm::Frobenius, the paper's literal norm)
//!      = ‖D_A − D_B(σ)‖_F²           (Norm::Squared, the Koopmans–Beckmann form)
//! L(σ) = Σ_i ‖a_i − b_σ(i)‖
//! ```

use crate::error::{MAX_COORDINATE, MIN_EXTENT};
use crate::{AssignError, Point, Side};
use faer::traits::pulp::{Arch, Simd, WithSimd};

/// Which matrix norm measures structure distortion S.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub enum Norm {
    /// S = ‖D_A − D_B(σ)‖_F, the paper's "Frobenius norm" (default).
    #[default]
    Frobenius,
    /// S = ‖D_A − D_B(σ)‖_F², a quadratic assignment problem with a linear term.
    Squared,
}

impl Norm {
    /// The lowercase name used on the command line and in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Norm::Frobenius => "frobenius",
            Norm::Squared => "squared",
        }
    }

    /// S from the squared Frobenius distance F.
    #[inline]
    pub fn structure(self, f: f64) -> f64 {
        match self {
            Norm::Frobenius => f.max(0.0).sqrt(),
            Norm::Squared => f,
        }
    }
}

impl std::str::FromStr for Norm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "frobenius" => Ok(Norm::Frobenius),
            "squared" => Ok(Norm::Squared),
            other => Err(format!(
                "unknown norm '{other}' (expected frobenius or squared)"
            )),
        }
    }
}

impl std::fmt::Display for Norm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// β and the norm: the two parameters of E.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyParams {
    /// Weight of displacement against structure, in [0, 1]. Default 4·10⁻⁴ (paper §8.4).
    pub beta: f64,
    /// How S is measured. Default [`Norm::Frobenius`].
    pub norm: Norm,
}

impl Default for EnergyParams {
    fn default() -> Self {
        EnergyParams {
            beta: crate::DEFAULT_BETA,
            norm: Norm::Frobenius,
        }
    }
}

impl EnergyParams {
    /// Parameters with the given β and the default norm.
    pub fn new(beta: f64) -> Self {
        EnergyParams {
            beta,
            ..Self::default()
        }
    }

    /// Replace the norm.
    pub fn norm(mut self, norm: Norm) -> Self {
        self.norm = norm;
        self
    }

    /// Check β ∈ [0, 1].
    pub fn validate(&self) -> Result<(), AssignError> {
        if self.beta.is_finite() && (0.0..=1.0).contains(&self.beta) {
            Ok(())
        } else {
            Err(AssignError::BetaOutOfRange(self.beta))
        }
    }

    /// E from the squared Frobenius distance F, the displacement L and m.
    #[inline]
    pub fn combine(&self, f: f64, l: f64, m: usize) -> f64 {
        (1.0 - self.beta) * self.norm.structure(f) / m as f64 + self.beta * l
    }
}

/// The terms of E for one bijection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// E(σ).
    pub energy: f64,
    /// S(σ) under the chosen norm.
    pub structure: f64,
    /// L(σ) = Σ ‖a_i − b_σ(i)‖.
    pub displacement: f64,
    /// F(σ) = ‖D_A − D_B(σ)‖_F², whatever the norm.
    pub frobenius_sq: f64,
}

/// ‖p − q‖: `sqrt(dx² + dy²)` (several times faster than `hypot`, within an ulp of it),
/// falling back to `hypot` where the squares could overflow or lose precision to underflow.
#[inline]
pub(crate) fn dist(p: Point, q: Point) -> f64 {
    let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
    let s = dx * dx + dy * dy;
    if (1e-290..1e300).contains(&s) {
        s.sqrt()
    } else {
        dx.hypot(dy)
    }
}

/// Row-major m×m matrix of pairwise distances ‖p_i − p_j‖.
pub fn distance_matrix(points: &[Point]) -> Vec<f64> {
    let mut d = vec![0.0; points.len() * points.len()];
    distance_matrix_into(points, &mut d);
    d
}

/// [`distance_matrix`] written into `d` (m² values, any prior contents): the upper triangle
/// row by row, then mirrored.
pub(crate) fn distance_matrix_into(points: &[Point], d: &mut [f64]) {
    let m = points.len();
    for i in 0..m {
        d[i * m + i] = 0.0;
        dist_row(
            points[i],
            &points[i + 1..],
            &mut d[i * m + i + 1..(i + 1) * m],
        );
    }
    for i in 1..m {
        for j in 0..i {
            d[i * m + j] = d[j * m + i];
        }
    }
}

/// `out[k] = dist(p, qs[k])`, bit for bit: the squares and roots in one branch-free pass
/// (which vectorizes: `dist`'s range test per value kept the loop scalar, about 1.4 ms of
/// `greedy`'s set-up at n = 300), then the row again through `dist` in the rare case that a
/// square fell outside its fast range.
#[inline]
fn dist_row(p: Point, qs: &[Point], out: &mut [f64]) {
    let mut slow = false;
    for (o, q) in out.iter_mut().zip(qs) {
        let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
        let s = dx * dx + dy * dy;
        // the negation of `dist`'s range test (NaN included)
        slow |= !(1e-290..1e300).contains(&s);
        *o = s.sqrt();
    }
    if slow {
        for (o, &q) in out.iter_mut().zip(qs) {
            *o = dist(p, q);
        }
    }
}

/// Row-major |A|×|B| matrix of cross distances C_ij = ‖a_i − b_j‖.
pub fn cross_distance(a: &[Point], b: &[Point]) -> Vec<f64> {
    let mut c = vec![0.0; a.len() * b.len()];
    cross_distance_into(a, b, &mut c);
    c
}

/// [`cross_distance`] written into `c` (|A|·|B| values, any prior contents).
pub(crate) fn cross_distance_into(a: &[Point], b: &[Point], c: &mut [f64]) {
    for (row, &p) in c.chunks_exact_mut(b.len().max(1)).zip(a) {
        dist_row(p, b, row);
    }
}

/// Reject empty sets, non-finite coordinates ([`AssignError::NonFinite`]) and coordinates of
/// magnitude above [`MAX_COORDINATE`] ([`AssignError::OutOfRange`]), whose squared
/// distances could overflow.
pub fn validate_points(points: &[Point], side: Side) -> Result<(), AssignError> {
    if points.is_empty() {
        return Err(AssignError::Empty(side));
    }
    for (index, p) in points.iter().enumerate() {
        let (x, y) = (p[0], p[1]);
        if !(x.is_finite() && y.is_finite()) {
            return Err(AssignError::NonFinite { side, index, x, y });
        }
        if x.abs() > MAX_COORDINATE || y.abs() > MAX_COORDINATE {
            return Err(AssignError::OutOfRange { side, index, x, y });
        }
    }
    Ok(())
}

/// Reject a set spanning less than [`MIN_EXTENT`] but not 0 ([`AssignError::TinyExtent`]):
/// its distances, computed from squares, underflow, and the energy with them. (Transport
/// alone, `Emd::transport`, rescales its costs exactly and takes such sets.)
fn check_extent(points: &[Point], side: Side) -> Result<(), AssignError> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        for d in 0..2 {
            lo[d] = if p[d] < lo[d] { p[d] } else { lo[d] };
            hi[d] = if p[d] > hi[d] { p[d] } else { hi[d] };
        }
    }
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    if extent > 0.0 && extent < MIN_EXTENT {
        return Err(AssignError::TinyExtent { side, extent });
    }
    Ok(())
}

/// Validate two sets for a bijection: both non-empty, finite, within [`MAX_COORDINATE`],
/// spanning at least [`MIN_EXTENT`] (or nothing), equal in size.
pub fn validate_pair(a: &[Point], b: &[Point]) -> Result<(), AssignError> {
    validate_points(a, Side::Source)?;
    validate_points(b, Side::Target)?;
    check_extent(a, Side::Source)?;
    check_extent(b, Side::Target)?;
    if a.len() != b.len() {
        return Err(AssignError::SizeMismatch {
            source_len: a.len(),
            target_len: b.len(),
        });
    }
    Ok(())
}

/// Check that `perm` is a bijection of 0..m.
pub fn validate_perm(perm: &[usize], m: usize) -> Result<(), AssignError> {
    if perm.len() != m {
        return Err(AssignError::InvalidPermutation(format!(
            "it has {} entries but the point sets have {m}",
            perm.len()
        )));
    }
    let mut seen = vec![false; m];
    for (i, &j) in perm.iter().enumerate() {
        if j >= m {
            return Err(AssignError::InvalidPermutation(format!(
                "entry {i} is {j}, outside 0..{m}"
            )));
        }
        if std::mem::replace(&mut seen[j], true) {
            return Err(AssignError::InvalidPermutation(format!(
                "target index {j} is used twice (again at entry {i})"
            )));
        }
    }
    Ok(())
}

/// E(σ) from scratch, O(m²), after validating the inputs.
///
/// ```
/// use caustic_assign::{energy, EnergyParams};
/// let a = [[0.0, 0.0], [1.0, 0.0], [0.0, 2.0]];
/// // identity onto itself: no distortion, no displacement
/// let e = energy(&a, &a, &[0, 1, 2], EnergyParams::new(0.5)).unwrap();
/// assert_eq!(e.energy, 0.0);
/// ```
pub fn energy(
    a: &[Point],
    b: &[Point],
    perm: &[usize],
    params: EnergyParams,
) -> Result<Energy, AssignError> {
    validate_pair(a, b)?;
    params.validate()?;
    validate_perm(perm, a.len())?;
    Ok(energy_unchecked(a, b, perm, params))
}

/// E(σ) from scratch without validation (inputs already checked).
pub(crate) fn energy_unchecked(
    a: &[Point],
    b: &[Point],
    perm: &[usize],
    params: EnergyParams,
) -> Energy {
    let m = a.len();
    let mut f = 0.0;
    let mut l = 0.0;
    for i in 0..m {
        let bi = b[perm[i]];
        l += dist(a[i], bi);
        let mut row = 0.0;
        for j in (i + 1)..m {
            let d = dist(a[i], a[j]) - dist(bi, b[perm[j]]);
            row += d * d;
        }
        f += 2.0 * row;
    }
    Energy {
        energy: params.combine(f, l, m),
        structure: params.norm.structure(f),
        displacement: l,
        frobenius_sq: f,
    }
}

/// Σ_k (a1_k − a2_k)(b1_k − b2_k), with four independent accumulators (a fixed order, so the
/// result is reproducible).
///
/// Compiled for the widest SIMD this CPU has, by pulp's runtime dispatch (as the auction's
/// row scans): the loop is plain scalar code, which the compiler vectorizes only as wide as
/// the target allows, and the workspace builds for baseline x86-64 (SSE2). The bits of the
/// result are the same either way (neither reassociation nor FMA contraction is allowed),
/// only the vector width changes. The body must be inlined into the dispatched function
/// (`#[inline(always)]` on `with_simd` and what it calls): a closure handed to
/// `Arch::dispatch` stayed a call of its own, compiled for the baseline. `greedy` at
/// n = 300 under cachegrind (1 thread, AVX2 code): 613.9M → 587.6M instructions with this,
/// Frank–Wolfe's cost fill and the swap search's row updates and scans dispatched the same
/// way. (Building the whole workspace for x86-64-v3 instead: 571.1M, and `greedy_profile`
/// lower in 12 of 12 interleaved pairs, ratio 0.91; but `fcp_noise` at 100k was slower in
/// 12 of 16 pairs, by about 5 %, with 5.4 % fewer instructions, and binaries would need
/// AVX2; 2026-12-21.)
#[inline]
pub(crate) fn diff_dot(a1: &[f64], a2: &[f64], b1: &[f64], b2: &[f64]) -> f64 {
    struct Op<'a>([&'a [f64]; 4]);
    impl WithSimd for Op<'_> {
        type Output = f64;
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) -> f64 {
            let [a1, a2, b1, b2] = self.0;
            diff_dot_scalar(a1, a2, b1, b2)
        }
    }
    Arch::new().dispatch(Op([a1, a2, b1, b2]))
}

#[inline(always)]
fn diff_dot_scalar(a1: &[f64], a2: &[f64], b1: &[f64], b2: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let n = a1.len().min(a2.len()).min(b1.len()).min(b2.len());
    let body = n - n % 4;
    for (((x1, x2), y1), y2) in a1[..body]
        .chunks_exact(4)
        .zip(a2[..body].chunks_exact(4))
        .zip(b1[..body].chunks_exact(4))
        .zip(b2[..body].chunks_exact(4))
    {
        for (t, a) in acc.iter_mut().enumerate() {
            *a += (x1[t] - x2[t]) * (y1[t] - y2[t]);
        }
    }
    let mut sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for k in body..n {
        sum += (a1[k] - a2[k]) * (b1[k] - b2[k]);
    }
    sum
}

/// Exact change of E when two entries of σ are exchanged, given the changes of F and L.
///
/// For the Frobenius norm, √(F + ΔF) − √F is evaluated as ΔF / (√(F + ΔF) + √F), which keeps
/// its sign and relative accuracy when ΔF is tiny.
#[inline]
pub fn delta_energy(params: &EnergyParams, f: f64, df: f64, dl: f64, m: usize) -> f64 {
    let ds = match params.norm {
        Norm::Squared => df,
        Norm::Frobenius => {
            let nf = (f + df).max(0.0);
            let denom = nf.sqrt() + f.max(0.0).sqrt();
            if denom > 0.0 { (nf - f) / denom } else { 0.0 }
        }
    };
    (1.0 - params.beta) * ds / m as f64 + params.beta * dl
}

/// E(σ) maintained under swaps, with exact O(m) deltas (the paper's incremental update).
///
/// Stores D_A, the permuted target matrix `P_ij = D_B[σ_i][σ_j]` and C_ij = ‖a_i − b_j‖, so that
///
/// ```text
/// ΔF_rs = −4 Σ_{k≠r,s} (DA_rk − DA_sk)(P_sk − P_rk)
/// ΔL_rs = C_{r,σs} + C_{s,σr} − C_{r,σr} − C_{s,σs}
/// ```
///
/// reads two contiguous rows of each matrix.
///
/// ```
/// use caustic_assign::{energy, EnergyParams, SwapEnergy};
/// let a = [[0.0, 0.0], [1.0, 0.0], [0.0, 2.0], [3.0, 1.0]];
/// let b = [[0.1, 0.0], [0.0, 1.9], [1.0, 0.2], [2.0, 2.0]];
/// let p = EnergyParams::new(0.1);
/// let mut s = SwapEnergy::new(&a, &b, &[0, 1, 2, 3], p).unwrap();
/// let d = s.swap_delta(1, 2).unwrap();
/// let before = s.energy();
/// s.apply_swap(1, 2).unwrap();
/// let full = energy(&a, &b, s.perm(), p).unwrap().energy;
/// assert!((before + d - full).abs() < 1e-12);
/// assert!((s.energy() - full).abs() < 1e-12);
/// ```
#[derive(Debug, Clone)]
pub struct SwapEnergy {
    m: usize,
    params: EnergyParams,
    da: Vec<f64>,
    db: Vec<f64>,
    p: Vec<f64>,
    c: Vec<f64>,
    perm: Vec<usize>,
    f: f64,
    l: f64,
}

impl SwapEnergy {
    /// Build the evaluator for σ = `perm` (validated).
    pub fn new(
        a: &[Point],
        b: &[Point],
        perm: &[usize],
        params: EnergyParams,
    ) -> Result<Self, AssignError> {
        validate_pair(a, b)?;
        params.validate()?;
        validate_perm(perm, a.len())?;
        crate::error::check_dense("the swap evaluator", a.len(), b.len())?;
        Ok(Self::from_matrices(
            distance_matrix(a),
            distance_matrix(b),
            cross_distance(a, b),
            perm.to_vec(),
            params,
        ))
    }

    /// Build from precomputed D_A, D_B, C (row-major, m×m) and σ.
    pub(crate) fn from_matrices(
        da: Vec<f64>,
        db: Vec<f64>,
        c: Vec<f64>,
        perm: Vec<usize>,
        params: EnergyParams,
    ) -> Self {
        let m = perm.len();
        let mut s = SwapEnergy {
            m,
            params,
            da,
            db,
            p: vec![0.0; m * m],
            c,
            perm,
            f: 0.0,
            l: 0.0,
        };
        s.refresh();
        s
    }

    /// Number of points m.
    pub fn len(&self) -> usize {
        self.m
    }

    /// Always false: the sets are validated non-empty.
    pub fn is_empty(&self) -> bool {
        self.m == 0
    }

    /// The current σ.
    pub fn perm(&self) -> &[usize] {
        &self.perm
    }

    /// Parameters of E.
    pub fn params(&self) -> EnergyParams {
        self.params
    }

    /// Current F = ‖D_A − D_B(σ)‖_F².
    pub fn frobenius_sq(&self) -> f64 {
        self.f
    }

    /// Current L.
    pub fn displacement(&self) -> f64 {
        self.l
    }

    /// Current E.
    pub fn energy(&self) -> f64 {
        self.params.combine(self.f, self.l, self.m)
    }

    /// The current terms of E.
    pub fn terms(&self) -> Energy {
        Energy {
            energy: self.energy(),
            structure: self.params.norm.structure(self.f),
            displacement: self.l,
            frobenius_sq: self.f,
        }
    }

    /// Recompute P, F and L from scratch (O(m²)), discarding accumulated rounding.
    pub fn refresh(&mut self) {
        let m = self.m;
        let mut f = 0.0;
        let mut l = 0.0;
        for i in 0..m {
            let si = self.perm[i];
            let dbrow = &self.db[si * m..(si + 1) * m];
            let prow = &mut self.p[i * m..(i + 1) * m];
            let darow = &self.da[i * m..(i + 1) * m];
            for j in 0..m {
                let v = dbrow[self.perm[j]];
                prow[j] = v;
                let d = darow[j] - v;
                f += d * d;
            }
            l += self.c[i * m + si];
        }
        self.f = f;
        self.l = l;
    }

    /// [`AssignError::IndexOutOfRange`] unless r, s < m.
    fn check_swap(&self, r: usize, s: usize) -> Result<(), AssignError> {
        match [r, s].into_iter().find(|&k| k >= self.m) {
            Some(index) => Err(AssignError::IndexOutOfRange { index, len: self.m }),
            None => Ok(()),
        }
    }

    /// (ΔF, ΔL) of exchanging σ_r and σ_s, O(m).
    ///
    /// Errors: r or s ≥ m ([`AssignError::IndexOutOfRange`]).
    #[inline]
    pub fn swap_delta_terms(&self, r: usize, s: usize) -> Result<(f64, f64), AssignError> {
        self.check_swap(r, s)?;
        Ok(self.delta_terms(r, s))
    }

    /// Exact ΔE of exchanging σ_r and σ_s, O(m).
    ///
    /// Errors: r or s ≥ m ([`AssignError::IndexOutOfRange`]).
    #[inline]
    pub fn swap_delta(&self, r: usize, s: usize) -> Result<f64, AssignError> {
        self.check_swap(r, s)?;
        Ok(self.delta(r, s))
    }

    /// Exchange σ_r and σ_s and update F, L and P, O(m).
    ///
    /// Errors: r or s ≥ m ([`AssignError::IndexOutOfRange`]); σ is then unchanged.
    pub fn apply_swap(&mut self, r: usize, s: usize) -> Result<(), AssignError> {
        self.check_swap(r, s)?;
        self.swap(r, s);
        Ok(())
    }

    // Unchecked versions (r, s < m, else a slice index panics) for the searches, whose
    // loops run over 0..m: no bounds test on their O(m³) hot path.

    /// [`Self::swap_delta_terms`] for r, s < m.
    #[inline]
    pub(crate) fn delta_terms(&self, r: usize, s: usize) -> (f64, f64) {
        if r == s {
            return (0.0, 0.0);
        }
        let m = self.m;
        let dar = &self.da[r * m..(r + 1) * m];
        let das = &self.da[s * m..(s + 1) * m];
        let pr = &self.p[r * m..(r + 1) * m];
        let ps = &self.p[s * m..(s + 1) * m];
        // Sum over all k, then remove the k = r, s terms (each equals −DA_rs P_rs).
        let mut sum = diff_dot(dar, das, ps, pr);
        sum += 2.0 * dar[s] * pr[s];
        let df = -4.0 * sum;
        let (sr, ss) = (self.perm[r], self.perm[s]);
        let c = &self.c;
        let dl = c[r * m + ss] + c[s * m + sr] - c[r * m + sr] - c[s * m + ss];
        (df, dl)
    }

    /// [`Self::swap_delta`] for r, s < m.
    #[inline]
    pub(crate) fn delta(&self, r: usize, s: usize) -> f64 {
        let (df, dl) = self.delta_terms(r, s);
        delta_energy(&self.params, self.f, df, dl, self.m)
    }

    /// [`Self::apply_swap`] for r, s < m.
    pub(crate) fn swap(&mut self, r: usize, s: usize) {
        if r == s {
            return;
        }
        let (df, dl) = self.delta_terms(r, s);
        self.f = (self.f + df).max(0.0);
        self.l += dl;
        self.perm.swap(r, s);
        let m = self.m;
        // swap rows r and s of P, then columns r and s
        for k in 0..m {
            self.p.swap(r * m + k, s * m + k);
        }
        for k in 0..m {
            self.p.swap(k * m + r, k * m + s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrices_equal_pointwise_dist_bit_for_bit() {
        // ordinary points, and rows whose squares fall outside `dist`'s fast range (equal
        // points, differences near 1e-160, 1e-150 and 1e150), where the row takes the
        // slow path (below ~1e-154 the fast square loses bits to underflow)
        let mut s = 17u64;
        let mut r = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 2_000_001) as f64 / 1e6 - 1.0
        };
        let mut pts: Vec<Point> = (0..37).map(|_| [r(), r()]).collect();
        pts.push(pts[3]);
        pts.push([1e-150, -2e-150]);
        pts.push([3e-150, 1e-150]);
        pts.push([0.0, 0.0]);
        pts.push([1.234e-160, 3.1e-161]);
        pts.push([1e150, -1e150]);
        pts.push([-1e150, 0.5]);
        let m = pts.len();
        let d = distance_matrix(&pts);
        let c = cross_distance(&pts, &pts[5..]);
        for i in 0..m {
            for j in 0..m {
                assert_eq!(
                    d[i * m + j].to_bits(),
                    dist(pts[i], pts[j]).to_bits(),
                    "{i} {j}"
                );
            }
            for j in 5..m {
                let got = c[i * (m - 5) + j - 5];
                assert_eq!(got.to_bits(), dist(pts[i], pts[j]).to_bits(), "{i} {j}");
            }
        }
    }
}

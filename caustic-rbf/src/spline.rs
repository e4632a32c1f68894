//! Fitting (a dense symmetric indefinite solve with faer) and evaluation (rayon + SIMD).

use std::time::Instant;

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::lblt;
use faer::linalg::svd::{self, ComputeSvdVectors};
use faer::perm::PermRef;
use faer::{Conj, Mat, Par};
use rayon::prelude::*;

use crate::error::{Input, RbfError};
use crate::kernel::{Core, fill_kernel, psi_from_r2};

/// Number of polynomial terms: 1, x, y, x², xy, y².
pub const POLY_TERMS: usize = 6;

/// Points per rayon task of an evaluation (the split does not affect any result).
const CHUNK: usize = 512;

/// Largest number of centers: the fit assembles and factors a dense (n+6)×(n+6) `f64` system
/// (two copies, 4.3 GB at this size, and O(n³) work).
pub const MAX_CENTERS: usize = 16384;

/// Smallest accepted extent (larger side of the bounding box) of centers that do not all
/// coincide: below it the normalizing scale s has s² < 10⁻²⁰⁰, and the weights in input
/// units, ŵ/s², and every point at an ordinary distance overflow the normalized frame.
pub const MIN_CENTER_SPREAD: f64 = 1e-100;

/// Largest accepted distance of an evaluation point from the centers, in units of the
/// normalized frame x̂ = (x − m)/s (m the center of the centers' bounding box, s a power of
/// two at least its half side): ‖x̂‖∞ ≤ 10¹⁰⁰. Squared kernel distances then stay below
/// 10²⁰¹, far from overflow.
pub const MAX_EVAL_DISTANCE: f64 = 1e100;

/// Default relative tolerance of the unisolvence test, see [`Tps::rank_tolerance`].
pub const DEFAULT_RANK_TOLERANCE: f64 = 1e-10;

/// Fit parameters of a thin-plate spline: `Tps::new().smoothing(λ).fit(centers, values)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tps {
    smoothing: f64,
    rank_tolerance: f64,
}

impl Default for Tps {
    fn default() -> Self {
        Self {
            smoothing: 0.0,
            rank_tolerance: DEFAULT_RANK_TOLERANCE,
        }
    }
}

impl Tps {
    /// Interpolation (smoothing 0), rank tolerance [`DEFAULT_RANK_TOLERANCE`].
    pub fn new() -> Self {
        Self::default()
    }

    /// Smoothing λ ≥ 0, added to the diagonal of the kernel matrix: scipy's
    /// `RBFInterpolator(smoothing=λ)`. λ = 0 interpolates; λ > 0 trades fidelity at the
    /// centers for less bending (and then coincident centers are allowed). Any finite λ is
    /// accepted; as λ → ∞ the spline tends to the least-squares quadratic. Default 0.
    pub fn smoothing(mut self, smoothing: f64) -> Self {
        self.smoothing = smoothing;
        self
    }

    /// Relative tolerance τ of the unisolvence test: with the centers normalized into
    /// [−1, 1]², the 3-column matrix (1, x, y) and the 6-column matrix (1, x, y, x², xy, y²)
    /// must have their smallest singular value above τ times their largest, otherwise the
    /// centers are reported collinear or on one conic. Default 10⁻¹⁰.
    pub fn rank_tolerance(mut self, tol: f64) -> Self {
        self.rank_tolerance = tol;
        self
    }

    /// Fit y with `y(centers[i]) = values[i]` (exactly for smoothing 0).
    ///
    /// Errors, in this order of checks: [`RbfError::LengthMismatch`],
    /// [`RbfError::BadSmoothing`], [`RbfError::BadTolerance`], [`RbfError::NonFinite`],
    /// [`RbfError::TooFewCenters`], [`RbfError::TooManyCenters`] (above [`MAX_CENTERS`]),
    /// [`RbfError::DuplicateCenters`] (smoothing 0 only), [`RbfError::Extent`],
    /// [`RbfError::TinyExtent`] (below [`MIN_CENTER_SPREAD`]), [`RbfError::Collinear`],
    /// [`RbfError::OnConic`], [`RbfError::Singular`].
    pub fn fit(
        &self,
        centers: &[[f64; 2]],
        values: &[[f64; 2]],
    ) -> Result<ThinPlateSpline, RbfError> {
        let start = Instant::now();
        let n = centers.len();
        if values.len() != n {
            return Err(RbfError::LengthMismatch {
                centers: n,
                values: values.len(),
            });
        }
        let lambda = self.smoothing;
        if !(lambda.is_finite() && lambda >= 0.0) {
            return Err(RbfError::BadSmoothing(lambda));
        }
        let tol = self.rank_tolerance;
        if !(0.0..1.0).contains(&tol) {
            return Err(RbfError::BadTolerance(tol));
        }
        check_finite(centers, Input::Center)?;
        check_finite(values, Input::Value)?;
        if n < POLY_TERMS {
            return Err(RbfError::TooFewCenters(n));
        }
        if n > MAX_CENTERS {
            return Err(RbfError::TooManyCenters {
                n,
                max: MAX_CENTERS,
            });
        }
        if lambda == 0.0 {
            check_duplicates(centers)?;
        }
        let frame = Frame::of(centers)?;
        let hat: Vec<[f64; 2]> = centers.iter().map(|&c| frame.to_hat(c)).collect();
        check_unisolvent(&hat, &frame, tol)?;

        // Scaling the kernel's argument by 1/s changes ψ by a quadratic that the side
        // conditions annihilate, so the normalized system with λ/s² has the same solution
        // function (weights ŵ = s² w); see the crate docs.
        let lambda_hat = lambda * frame.inv_scale * frame.inv_scale;
        // A large λ would make the kernel block dwarf P and the condition estimate
        // meaningless: solve [[(K + λI)/μ, P], [Pᵀ, 0]] [u; a] = [d; 0], w = u/μ, with μ a
        // power of two near max(1, λ) (so the scaling itself is exact).
        // λ/s² overflows for a finite λ near f64::MAX and centers spanning less than 2. Past
        // 2^1023 the kernel weights, O(1/λ̂), are below f64's range of the data anyway (the
        // fit is the least-squares quadratic), so the largest power of two stands in for it
        // and keeps μ finite; every λ̂ that was finite keeps its bits.
        let lambda_hat = if lambda_hat.is_finite() {
            lambda_hat
        } else {
            f64::from_bits(2046 << 52) // 2^1023
        };
        let mu = pow2_at_least(lambda_hat.max(1.0));
        let (diagonal, inv_mu) = (lambda_hat * (1.0 / mu), 1.0 / mu);
        let system = System::assemble(&hat, values, diagonal, inv_mu);
        let solved = system.solve()?;

        let mut hwx = Vec::with_capacity(n);
        let mut hwy = Vec::with_capacity(n);
        let half_over_mu = 0.5 * inv_mu;
        for i in 0..n {
            hwx.push(half_over_mu * solved.x[(i, 0)]);
            hwy.push(half_over_mu * solved.x[(i, 1)]);
        }
        let mut poly = [[0.0; 2]; POLY_TERMS];
        for (k, p) in poly.iter_mut().enumerate() {
            *p = [solved.x[(n + k, 0)], solved.x[(n + k, 1)]];
        }
        let core = Core {
            shift: frame.shift,
            inv_scale: frame.inv_scale,
            cx: hat.iter().map(|p| p[0]).collect(),
            cy: hat.iter().map(|p| p[1]).collect(),
            hwx,
            hwy,
            poly,
        };
        Ok(ThinPlateSpline {
            centers: centers.to_vec(),
            scale: frame.scale,
            core,
            info: FitInfo {
                n,
                smoothing: lambda,
                residual: solved.residual,
                rcond: solved.rcond,
                seconds: start.elapsed().as_secs_f64(),
            },
        })
    }
}

/// What a fit reports beside the spline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitInfo {
    /// Number of centers n (the system is (n+6)×(n+6)).
    pub n: usize,
    /// Smoothing λ in the input coordinates.
    pub smoothing: f64,
    /// Normwise backward error of the solve after one step of iterative refinement,
    /// max over both right-hand sides of ‖b − A x‖∞ / (‖A‖∞ ‖x‖∞ + ‖b‖∞).
    pub residual: f64,
    /// Reciprocal 1-norm condition estimate of the normalized system (Hager–Higham),
    /// 1 / (‖A‖₁ · est ‖A⁻¹‖₁).
    pub rcond: f64,
    /// Wall-clock seconds of the fit, validation included.
    pub seconds: f64,
}

/// A fitted thin-plate spline y: ℝ² → ℝ², `y(x) = Σ_i w_i ψ(‖x − c_i‖) + Q(x)`.
///
/// Evaluation is parallel over points (rayon's current pool) and vectorized over blocks of
/// points; every point's value is computed by the same instruction sequence whatever the
/// thread count, block position or entry point, so results are bitwise reproducible.
#[derive(Debug, Clone, PartialEq)]
pub struct ThinPlateSpline {
    centers: Vec<[f64; 2]>,
    scale: f64,
    core: Core,
    info: FitInfo,
}

impl ThinPlateSpline {
    /// Interpolate `values` at `centers` (no smoothing): `Tps::new().fit(centers, values)`.
    pub fn fit(centers: &[[f64; 2]], values: &[[f64; 2]]) -> Result<Self, RbfError> {
        Tps::new().fit(centers, values)
    }

    /// y at every point, in parallel. Errors: [`RbfError::NonFinite`] for a NaN or infinite
    /// point, [`RbfError::TooFar`] for a point beyond [`MAX_EVAL_DISTANCE`],
    /// [`RbfError::Overflow`] where the value is not finite.
    pub fn evaluate(&self, points: &[[f64; 2]]) -> Result<Vec<[f64; 2]>, RbfError> {
        let mut out = vec![[0.0; 2]; points.len()];
        self.evaluate_into(points, &mut out)?;
        Ok(out)
    }

    /// y at every point, written into `out` (no allocation). Errors:
    /// [`RbfError::OutputLength`] when `out.len() != points.len()`, [`RbfError::NonFinite`]
    /// for a NaN or infinite point and [`RbfError::TooFar`] for a point beyond
    /// [`MAX_EVAL_DISTANCE`] (both checked before anything is written), and
    /// [`RbfError::Overflow`] for the first point whose value is not finite (then `out` holds
    /// the computed values, that one included).
    pub fn evaluate_into(&self, points: &[[f64; 2]], out: &mut [[f64; 2]]) -> Result<(), RbfError> {
        if out.len() != points.len() {
            return Err(RbfError::OutputLength {
                points: points.len(),
                out: out.len(),
            });
        }
        check_finite(points, Input::Point)?;
        self.check_reach(points)?;
        if points.len() <= CHUNK {
            self.core.eval_chunk(points, out);
        } else {
            out.par_chunks_mut(CHUNK)
                .zip(points.par_chunks(CHUNK))
                .for_each(|(o, p)| self.core.eval_chunk(p, o));
        }
        match out
            .iter()
            .position(|v| !(v[0].is_finite() && v[1].is_finite()))
        {
            Some(index) => Err(RbfError::Overflow {
                index,
                x: points[index][0],
                y: points[index][1],
            }),
            None => Ok(()),
        }
    }

    /// Reject points beyond [`MAX_EVAL_DISTANCE`] in the normalized frame (an overflowing
    /// (x − m)/s is ∞ and rejected too).
    fn check_reach(&self, points: &[[f64; 2]]) -> Result<(), RbfError> {
        let [sx, sy] = self.core.shift;
        let inv = self.core.inv_scale;
        let far = |p: &[f64; 2]| {
            !(((p[0] - sx) * inv).abs() <= MAX_EVAL_DISTANCE
                && ((p[1] - sy) * inv).abs() <= MAX_EVAL_DISTANCE)
        };
        match points.iter().position(far) {
            Some(index) => Err(RbfError::TooFar {
                index,
                x: points[index][0],
                y: points[index][1],
            }),
            None => Ok(()),
        }
    }

    /// y at one point (bitwise equal to that point's entry of [`Self::evaluate`]).
    pub fn evaluate_point(&self, point: [f64; 2]) -> Result<[f64; 2], RbfError> {
        let mut out = [[0.0; 2]];
        self.evaluate_into(&[point], &mut out)?;
        Ok(out[0])
    }

    /// The centers c_i, as given.
    pub fn centers(&self) -> &[[f64; 2]] {
        &self.centers
    }

    /// Number of centers n.
    pub fn num_centers(&self) -> usize {
        self.centers.len()
    }

    /// The kernel weights w_i of `y(x) = Σ w_i ψ(‖x − c_i‖) + Q(x)` in the input coordinates
    /// (scipy's `coeffs[:n]`). They satisfy Σ w_i q(c_i) = 0 for every monomial q of degree ≤ 2.
    pub fn weights(&self) -> Vec<[f64; 2]> {
        // ŵ = s² w, and the stored half weights are ½ ŵ.
        let f = 2.0 / (self.scale * self.scale);
        self.core
            .hwx
            .iter()
            .zip(&self.core.hwy)
            .map(|(&a, &b)| [a * f, b * f])
            .collect()
    }

    /// Coefficients of Q in the input coordinates, in the order 1, x, y, x², xy, y²
    /// (each an `[f64; 2]` for the two outputs).
    pub fn polynomial(&self) -> [[f64; 2]; POLY_TERMS] {
        let q: [[f64; 6]; 2] = std::array::from_fn(|d| {
            let c = std::array::from_fn(|k| self.core.poly[k][d]);
            expand_quadratic(&c, self.core.shift, self.scale)
        });
        std::array::from_fn(|k| [q[0][k], q[1][k]])
    }

    /// Fit diagnostics: size, smoothing, residual, condition estimate, seconds.
    pub fn info(&self) -> &FitInfo {
        &self.info
    }

    /// The smoothing λ the spline was fitted with.
    pub fn smoothing(&self) -> f64 {
        self.info.smoothing
    }
}

/// ψ(r) = r² ln r with ψ(0) = 0, computed as the spline computes it (½ r² ln r²), within a
/// few ulp of the exact value for |r| < 10¹⁵⁴ (beyond, r² overflows).
pub fn psi(r: f64) -> f64 {
    psi_from_r2(r * r)
}

fn check_finite(points: &[[f64; 2]], input: Input) -> Result<(), RbfError> {
    match points
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        Some(index) => Err(RbfError::NonFinite {
            input,
            index,
            x: points[index][0],
            y: points[index][1],
        }),
        None => Ok(()),
    }
}

fn check_duplicates(centers: &[[f64; 2]]) -> Result<(), RbfError> {
    // `+ 0.0` maps −0 to +0, so that total_cmp orders the same points as `==` equates.
    let key = |i: usize| [centers[i][0] + 0.0, centers[i][1] + 0.0];
    let mut order: Vec<usize> = (0..centers.len()).collect();
    order.sort_by(|&i, &j| {
        let (a, b) = (key(i), key(j));
        a[0].total_cmp(&b[0])
            .then(a[1].total_cmp(&b[1]))
            .then(i.cmp(&j))
    });
    let mut dup: Option<(usize, usize)> = None;
    for w in order.windows(2) {
        if centers[w[0]] == centers[w[1]] {
            let pair = (w[0].min(w[1]), w[0].max(w[1]));
            // report the pair with the smallest second index, independent of coordinates
            if dup.is_none_or(|d| (pair.1, pair.0) < (d.1, d.0)) {
                dup = Some(pair);
            }
        }
    }
    match dup {
        Some((first, second)) => Err(RbfError::DuplicateCenters {
            first,
            second,
            point: centers[first],
        }),
        None => Ok(()),
    }
}

/// The normalized frame x̂ = (x − shift) / scale: the bounding box's center and a power of
/// two at least its larger half side, so the centers lie in [−1, 1]² and scaling is exact.
struct Frame {
    shift: [f64; 2],
    scale: f64,
    inv_scale: f64,
}

impl Frame {
    fn of(points: &[[f64; 2]]) -> Result<Self, RbfError> {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in points {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let shift = [0.5 * lo[0] + 0.5 * hi[0], 0.5 * lo[1] + 0.5 * hi[1]];
        let half = (0.5 * hi[0] - 0.5 * lo[0]).max(0.5 * hi[1] - 0.5 * lo[1]);
        // Squared distances of up to 8 s² must stay finite.
        if half.is_nan() || half > 1e150 {
            return Err(RbfError::Extent(2.0 * half));
        }
        if half > 0.0 && 2.0 * half < MIN_CENTER_SPREAD {
            return Err(RbfError::TinyExtent(2.0 * half));
        }
        let scale = if half > 0.0 { pow2_at_least(half) } else { 1.0 };
        let inv_scale = 1.0 / scale;
        if !inv_scale.is_finite() {
            return Err(RbfError::Extent(2.0 * half));
        }
        Ok(Self {
            shift,
            scale,
            inv_scale,
        })
    }

    fn to_hat(&self, p: [f64; 2]) -> [f64; 2] {
        [
            (p[0] - self.shift[0]) * self.inv_scale,
            (p[1] - self.shift[1]) * self.inv_scale,
        ]
    }
}

/// The smallest power of two ≥ x, for finite x > 0 (x ≥ 2⁻¹⁰²² at least as 2⁻¹⁰²²).
fn pow2_at_least(x: f64) -> f64 {
    let mut s = 2f64.powi((x.log2().ceil() as i32).clamp(-1022, 1023));
    while s < x && s < f64::MAX / 2.0 {
        s *= 2.0;
    }
    while s / 2.0 >= x && s > f64::MIN_POSITIVE {
        s /= 2.0;
    }
    s
}

/// Monomials 1, x, y, x², xy, y² at p.
fn monomials(p: [f64; 2]) -> [f64; POLY_TERMS] {
    let [x, y] = p;
    [1.0, x, y, x * x, x * y, y * y]
}

/// Coefficients (1, x, y, x², xy, y²) of q(x̂) with x̂ = (x − shift)/scale, in x.
fn expand_quadratic(c: &[f64; 6], shift: [f64; 2], scale: f64) -> [f64; 6] {
    let [ax, ay] = shift;
    let (q1, q2) = (c[1] / scale, c[2] / scale);
    let s2 = scale * scale;
    let (q3, q4, q5) = (c[3] / s2, c[4] / s2, c[5] / s2);
    [
        c[0] - q1 * ax - q2 * ay + q3 * ax * ax + q4 * ax * ay + q5 * ay * ay,
        q1 - 2.0 * ax * q3 - ay * q4,
        q2 - ax * q4 - 2.0 * ay * q5,
        q3,
        q4,
        q5,
    ]
}

fn normalize_max<const K: usize>(mut c: [f64; K]) -> [f64; K] {
    let m = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if m > 0.0 {
        // sign convention: the largest-magnitude coefficient is positive
        let k = c.iter().position(|v| v.abs() == m).unwrap_or(0);
        let f = c[k].signum() / m;
        for v in &mut c {
            *v *= f;
        }
    }
    c
}

/// Singular values (descending) and the right singular vector of the smallest one, for a
/// tall matrix with k ≤ 6 columns (sequential, so the same bits on any thread count).
fn smallest_singular(a: &Mat<f64>) -> (Vec<f64>, Vec<f64>) {
    let (m, k) = (a.nrows(), a.ncols());
    let par = Par::Seq;
    let mut s = Diag::<f64>::zeros(k);
    let mut v = Mat::<f64>::zeros(k, k);
    let mut mem = MemBuffer::new(svd::svd_scratch::<f64>(
        m,
        k,
        ComputeSvdVectors::No,
        ComputeSvdVectors::Full,
        par,
        Default::default(),
    ));
    let ok = svd::svd(
        a.as_ref(),
        s.as_mut(),
        None,
        Some(v.as_mut()),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    );
    if ok.is_err() {
        // The SVD did not converge: report "no rank information" as a singular matrix.
        return (vec![0.0; k], vec![0.0; k]);
    }
    let sv: Vec<f64> = (0..k).map(|i| s[i]).collect();
    // singular values come sorted non-increasing
    let last = (0..k).map(|i| v[(i, k - 1)]).collect();
    (sv, last)
}

fn check_unisolvent(hat: &[[f64; 2]], frame: &Frame, tol: f64) -> Result<(), RbfError> {
    let n = hat.len();
    let deficient = |sv: &[f64]| {
        let (max, min) = (sv[0], sv[sv.len() - 1]);
        min.is_nan() || min <= tol * max
    };
    let lin = Mat::<f64>::from_fn(n, 3, |i, j| monomials(hat[i])[j]);
    let (sv, v) = smallest_singular(&lin);
    if deficient(&sv) {
        let [ax, ay] = frame.shift;
        let s = frame.scale;
        let line = [v[0] - v[1] / s * ax - v[2] / s * ay, v[1] / s, v[2] / s];
        return Err(RbfError::Collinear {
            line: normalize_max(line),
        });
    }
    let quad = Mat::<f64>::from_fn(n, POLY_TERMS, |i, j| monomials(hat[i])[j]);
    let (sv, v) = smallest_singular(&quad);
    if deficient(&sv) {
        let c: [f64; 6] = std::array::from_fn(|k| v[k]);
        return Err(RbfError::OnConic {
            conic: normalize_max(expand_quadratic(&c, frame.shift, frame.scale)),
        });
    }
    Ok(())
}

/// The (n+6)×(n+6) system [[K + λI, P], [Pᵀ, 0]] [w; a] = [d; 0] in the normalized frame.
struct System {
    a: Mat<f64>,
    b: Mat<f64>,
}

struct Solved {
    x: Mat<f64>,
    residual: f64,
    rcond: f64,
}

impl System {
    /// The system with kernel block `kernel_factor · K + diagonal · I` (`kernel_factor` a
    /// power of two, `diagonal` = λ̂ · `kernel_factor`).
    fn assemble(hat: &[[f64; 2]], values: &[[f64; 2]], diagonal: f64, kernel_factor: f64) -> Self {
        let n = hat.len();
        let dim = n + POLY_TERMS;
        let cx: Vec<f64> = hat.iter().map(|p| p[0]).collect();
        let cy: Vec<f64> = hat.iter().map(|p| p[1]).collect();
        let mut a = Mat::<f64>::zeros(dim, dim);
        fill_kernel(&cx, &cy, kernel_factor, &mut a);
        for j in 0..n {
            a[(j, j)] = diagonal;
        }
        for (i, &p) in hat.iter().enumerate() {
            for (k, m) in monomials(p).into_iter().enumerate() {
                a[(i, n + k)] = m;
                a[(n + k, i)] = m;
            }
        }
        let b = Mat::<f64>::from_fn(dim, 2, |i, d| if i < n { values[i][d] } else { 0.0 });
        Self { a, b }
    }

    fn solve(&self) -> Result<Solved, RbfError> {
        let dim = self.a.nrows();
        let par = Par::Seq;
        let mut l = self.a.clone();
        let mut subdiag = Diag::<f64>::zeros(dim);
        let mut fwd = vec![0usize; dim];
        let mut bwd = vec![0usize; dim];
        {
            let mut mem = MemBuffer::new(lblt::factor::cholesky_in_place_scratch::<usize, f64>(
                dim,
                par,
                Default::default(),
            ));
            lblt::factor::cholesky_in_place(
                l.as_mut(),
                subdiag.as_mut(),
                &mut fwd,
                &mut bwd,
                par,
                MemStack::new(&mut mem),
                Default::default(),
            );
        }
        let perm = PermRef::new_checked(&fwd, &bwd, dim);
        let mut mem = MemBuffer::new(lblt::solve::solve_in_place_scratch::<usize, f64>(
            dim, 2, par,
        ));
        let mut solve_in_place = |rhs: &mut Mat<f64>| {
            lblt::solve::solve_in_place_with_conj(
                l.as_ref(),
                l.diagonal(),
                subdiag.as_ref(),
                Conj::No,
                perm,
                rhs.as_mut(),
                par,
                MemStack::new(&mut mem),
            );
        };

        let mut x = self.b.clone();
        solve_in_place(&mut x);
        // One step of iterative refinement: x += A⁻¹ (b − A x).
        let mut r = self.residual(&x);
        solve_in_place(&mut r);
        for j in 0..x.ncols() {
            for i in 0..dim {
                x[(i, j)] += r[(i, j)];
            }
        }
        let r = self.residual(&x);

        let norm_inf_a = (0..dim)
            .map(|i| (0..dim).map(|j| self.a[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let mut residual = 0.0f64;
        for j in 0..x.ncols() {
            let col_max = |m: &Mat<f64>| (0..dim).map(|i| m[(i, j)].abs()).fold(0.0, f64::max);
            let denom = norm_inf_a * col_max(&x) + col_max(&self.b);
            let e = if denom > 0.0 {
                col_max(&r) / denom
            } else {
                0.0
            };
            residual = residual.max(e);
        }
        // A is symmetric: ‖A‖₁ = ‖A‖∞.
        let inv_norm = inverse_norm1_estimate(dim, &mut solve_in_place);
        let rcond = 1.0 / (norm_inf_a * inv_norm);
        let finite = (0..x.ncols()).all(|j| (0..dim).all(|i| x[(i, j)].is_finite()));
        if !finite || rcond.is_nan() || rcond < f64::EPSILON {
            return Err(RbfError::Singular {
                rcond: if rcond.is_finite() { rcond } else { 0.0 },
            });
        }
        Ok(Solved { x, residual, rcond })
    }

    /// b − A x, column by column (sequential, deterministic).
    fn residual(&self, x: &Mat<f64>) -> Mat<f64> {
        let dim = self.a.nrows();
        let mut r = self.b.clone();
        for c in 0..x.ncols() {
            for j in 0..dim {
                let xj = x[(j, c)];
                let col = self.a.col(j);
                for i in 0..dim {
                    r[(i, c)] -= col[i] * xj;
                }
            }
        }
        r
    }
}

/// Hager's 1-norm estimate of A⁻¹ for symmetric A (Higham's refinement, LAPACK `dlacon`):
/// a few solves with A instead of forming the inverse.
fn inverse_norm1_estimate(dim: usize, solve: &mut impl FnMut(&mut Mat<f64>)) -> f64 {
    let norm1 = |m: &Mat<f64>| (0..dim).map(|i| m[(i, 0)].abs()).sum::<f64>();
    let mut x = Mat::<f64>::from_fn(dim, 1, |_, _| 1.0 / dim as f64);
    let mut est = 0.0f64;
    let mut last_j = usize::MAX;
    for iter in 0..5 {
        let mut y = x.clone();
        solve(&mut y);
        let e = norm1(&y);
        if !e.is_finite() {
            return f64::INFINITY;
        }
        if iter > 0 && e <= est {
            break;
        }
        est = e;
        let mut z = Mat::<f64>::from_fn(dim, 1, |i, _| if y[(i, 0)] >= 0.0 { 1.0 } else { -1.0 });
        solve(&mut z);
        let (mut j, mut zmax) = (0, -1.0);
        for i in 0..dim {
            if z[(i, 0)].abs() > zmax {
                zmax = z[(i, 0)].abs();
                j = i;
            }
        }
        let ztx: f64 = (0..dim).map(|i| z[(i, 0)] * x[(i, 0)]).sum();
        if iter > 0 && (zmax <= ztx || j == last_j) {
            break;
        }
        last_j = j;
        x = Mat::<f64>::zeros(dim, 1);
        x[(j, 0)] = 1.0;
    }
    // Higham's alternating test vector guards against the estimate's known failure cases.
    let mut b = Mat::<f64>::from_fn(dim, 1, |i, _| {
        let s = if i % 2 == 0 { 1.0 } else { -1.0 };
        s * (1.0 + i as f64 / (dim.max(2) - 1) as f64)
    });
    solve(&mut b);
    est.max(2.0 * norm1(&b) / (3.0 * dim as f64))
}

//! # caustic-rbf
//!
//! Thin-plate spline interpolation in the plane, the displacement function of Günther et al.,
//! "Stylized Caustics: Progressive Rendering of Animated Caustics" (CGF 2016), **§5.2**
//! ("Interpolation"): the partial assignment ā_i ↦ b_σ̄(i) of the subsets becomes a smooth
//! map y: ℝ² → ℝ² that moves every source photon close to its counterpart.
//!
//! ```text
//! y(x) = Σ_i w_i ψ(‖x − c_i‖) + Q(x),   ψ(r) = r² ln r (ψ(0) = 0),
//! Q(x) = a₀ + a₁ x + a₂ y + a₃ x² + a₄ x y + a₅ y²,   Σ_i w_i q(c_i) = 0 for q ∈ {1, x, y, x², xy, y²}
//! ```
//!
//! for each of the two output coordinates: the (n+6)×(n+6) symmetric indefinite system
//! `[[K + λI, P], [Pᵀ, 0]] [w; a] = [d; 0]` with two right-hand sides, solved densely with
//! faer's Bunch–Kaufman LBLᵀ and one step of iterative refinement. This is the same function as
//! scipy's `RBFInterpolator(kernel='thin_plate_spline', degree=2, smoothing=λ)`.
//!
//! **Conditioning.** The fit works in the frame x̂ = (x − m)/s (m the bounding box's center,
//! s a power of two ≥ its larger half side, so centers lie in [−1, 1]²). Because
//! ψ(r/s) = ψ(r)/s² − (ln s / s²) r² and Σ_i w_i ‖x − c_i‖² ≡ 0 under the side conditions, the
//! normalized system with smoothing λ/s² has weights ŵ = s² w and exactly the same solution
//! function; [`ThinPlateSpline::weights`] and [`ThinPlateSpline::polynomial`] report w and Q in
//! the input coordinates.
//!
//! **Degenerate centers** are typed errors naming the cause ([`RbfError`]): two coincident
//! centers (by index), fewer than 6, all on one line, all on one conic (the 6 monomials are
//! dependent on the centers, found from the singular values of the normalized 6-column
//! polynomial matrix), non-finite inputs, mismatched lengths, and a numerically singular
//! system (reciprocal condition estimate below machine epsilon).
//!
//! **Limits.** At most [`MAX_CENTERS`] centers (the fit is dense); the centers' bounding box
//! spans at most 2·10¹⁵⁰ and, unless it is a single point, at least [`MIN_CENTER_SPREAD`];
//! evaluation points lie within [`MAX_EVAL_DISTANCE`] frame units of the box's center. Inside
//! these limits, for values below 10⁸⁰ in magnitude, every evaluation is finite; an evaluation
//! that overflows anyway is reported ([`RbfError::Overflow`]), never returned as NaN.
//!
//! **Evaluation** ([`ThinPlateSpline::evaluate`], [`ThinPlateSpline::evaluate_into`] with a
//! caller's buffer, [`ThinPlateSpline::evaluate_point`]) runs in parallel over points (rayon's
//! current pool) and, per block of points, loops over the centers in structure-of-arrays
//! layout with explicit SIMD (pulp's runtime dispatch: AVX-512, AVX2+FMA or scalar) and a
//! branch-free logarithm within 2 ulp of std's. Nothing is allocated per point. Every
//! operation is exactly rounded or fused, so a fitted spline evaluates bitwise identically for
//! any number of threads, any block position and any instruction set. The fit factorizes
//! sequentially, so it too is bitwise identical for any number of threads.
//!
//! ```
//! use caustic_rbf::{ThinPlateSpline, Tps};
//! // 3×3 grid of centers, displaced by a bend that is not quadratic
//! let centers: Vec<[f64; 2]> = (0..9).map(|i| [(i % 3) as f64, (i / 3) as f64]).collect();
//! let values: Vec<[f64; 2]> = centers
//!     .iter()
//!     .map(|c| [c[0] + 0.1 * (c[1] * 2.0).sin(), c[1] + 0.05 * c[0] * c[0] * c[1]])
//!     .collect();
//! let y = ThinPlateSpline::fit(&centers, &values).unwrap();
//! // it interpolates its centers …
//! for (c, v) in centers.iter().zip(&values) {
//!     let p = y.evaluate_point(*c).unwrap();
//!     assert!((p[0] - v[0]).abs() < 1e-12 && (p[1] - v[1]).abs() < 1e-12);
//! }
//! // … and a batch evaluation agrees bit for bit with single points
//! let grid: Vec<[f64; 2]> = (0..100).map(|i| [i as f64 * 0.02, 1.0 + (i as f64 * 0.3).sin()]).collect();
//! let out = y.evaluate(&grid).unwrap();
//! assert_eq!(out[37], y.evaluate_point(grid[37]).unwrap());
//! // smoothing trades fidelity at the centers for less bending
//! let smooth = Tps::new().smoothing(0.1).fit(&centers, &values).unwrap();
//! assert!(smooth.evaluate_point(centers[4]).unwrap() != y.evaluate_point(centers[4]).unwrap());
//! assert!(smooth.info().rcond > 1e-12);
//! ```

mod error;
mod kernel;
mod spline;

pub use error::{Input, RbfError};
pub use spline::{
    DEFAULT_RANK_TOLERANCE, FitInfo, MAX_CENTERS, MAX_EVAL_DISTANCE, MIN_CENTER_SPREAD, POLY_TERMS,
    ThinPlateSpline, Tps, psi,
};

/// A point of the plane.
pub type Point = [f64; 2];

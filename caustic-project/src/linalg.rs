//! Small 3-vector helpers and the 3×3 symmetric eigenproblem (cyclic Jacobi).
//!
//! Kept in-crate: the PCA needs one 3×3 eigendecomposition per iteration, and Jacobi is
//! deterministic, accurate to a few ulps for symmetric matrices and has no dependency.

/// A point or direction of space.
pub type Vec3 = [f64; 3];

#[inline(always)]
pub(crate) fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
pub(crate) fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
pub(crate) fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline(always)]
pub(crate) fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
pub(crate) fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
pub(crate) fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// `a / |a|`, or `None` when `a` is zero or not finite.
#[inline]
pub(crate) fn normalize(a: Vec3) -> Option<Vec3> {
    let n = norm(a);
    (n > 0.0 && n.is_finite()).then(|| scale(a, 1.0 / n))
}

/// Index of the first non-finite coordinate, if any.
pub(crate) fn first_non_finite(a: &[f64]) -> Option<(usize, f64)> {
    a.iter().copied().enumerate().find(|(_, v)| !v.is_finite())
}

/// Eigen-decomposition of a symmetric 3×3 matrix (only the upper triangle is read).
///
/// Returns eigenvalues in descending order and the matching unit eigenvectors (`vectors[k]`
/// belongs to `values[k]`), mutually orthogonal to rounding. The sign of each eigenvector is
/// whatever Jacobi produced; callers apply their own sign rule.
///
/// Works at every finite scale: the matrix is scaled by a power of two near its largest
/// entry before iterating, so the sums of squares in the stop test neither overflow nor
/// underflow (unscaled, entries above ~1e154 or below ~1e-162 pass it before any rotation).
/// Power-of-two scaling is exact, so at ordinary scales the result is bit-identical to the
/// unscaled iteration.
pub fn symmetric_eigen3(m: [[f64; 3]; 3]) -> ([f64; 3], [Vec3; 3]) {
    let max = [m[0][0], m[0][1], m[0][2], m[1][1], m[1][2], m[2][2]]
        .iter()
        .fold(0.0f64, |acc, v| acc.max(v.abs()));
    // Non-finite or zero matrices are iterated as given (NaN/∞ propagate, zero is diagonal).
    let e = if max.is_finite() && max > 0.0 {
        exponent(max)
    } else {
        0
    };
    let s = |v: f64| mul_pow2(v, -e);
    let mut a = [
        [s(m[0][0]), s(m[0][1]), s(m[0][2])],
        [s(m[0][1]), s(m[1][1]), s(m[1][2])],
        [s(m[0][2]), s(m[1][2]), s(m[2][2])],
    ];
    // Columns of v are the eigenvectors.
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..64 {
        let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        let diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
        if off == 0.0 || off <= 1e-36 * diag {
            break;
        }
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            let apq = a[p][q];
            if apq == 0.0 {
                continue;
            }
            // Rotation angle that annihilates a[p][q] (Rutishauser's stable form).
            let theta = (a[q][q] - a[p][p]) / (2.0 * apq);
            // For huge θ, θ² overflows and t → 0: a negligible a[p][q] is then just dropped.
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // A' = Jᵀ A J with J the Givens rotation in the (p, q) plane.
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            a[p] = std::array::from_fn(|k| c * rp[k] - s * rq[k]);
            a[q] = std::array::from_fn(|k| s * rp[k] + c * rq[k]);
            a[p][q] = 0.0;
            a[q][p] = 0.0;
            for row in v.iter_mut() {
                let vp = row[p];
                let vq = row[q];
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let vals = [a[0][0], a[1][1], a[2][2]].map(|v| mul_pow2(v, e));
    let mut order = [0usize, 1, 2];
    // Descending; ties keep Jacobi's order, so the result is deterministic.
    order.sort_by(|&i, &j| vals[j].total_cmp(&vals[i]));
    let col = |k: usize| [v[0][k], v[1][k], v[2][k]];
    (
        [vals[order[0]], vals[order[1]], vals[order[2]]],
        [col(order[0]), col(order[1]), col(order[2])],
    )
}

/// ⌊log₂ x⌋ for finite x > 0 (subnormals included). (caustic-project and caustic-target
/// each keep this and [`mul_pow2`]: the two crates share no dependency, DESIGN.md §1.)
fn exponent(x: f64) -> i32 {
    let biased = ((x.to_bits() >> 52) & 0x7ff) as i32;
    if biased == 0 {
        // Subnormal: normalize first (2^64 is exact).
        exponent(x * f64::from_bits((1023 + 64) << 52)) - 64
    } else {
        biased - 1023
    }
}

/// x · 2ⁿ, in steps whose factors are representable (2ⁿ alone is not for |n| > 1022);
/// exact unless the result over- or underflows.
fn mul_pow2(mut x: f64, mut n: i32) -> f64 {
    let pow2 = |k: i32| f64::from_bits(((k + 1023) as u64) << 52);
    while n > 1000 {
        x *= pow2(1000);
        n -= 1000;
    }
    while n < -1000 {
        x *= pow2(-1000);
        n += 1000;
    }
    x * pow2(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn residual(m: [[f64; 3]; 3], l: f64, x: Vec3) -> f64 {
        let mx = [
            m[0][0] * x[0] + m[0][1] * x[1] + m[0][2] * x[2],
            m[0][1] * x[0] + m[1][1] * x[1] + m[1][2] * x[2],
            m[0][2] * x[0] + m[1][2] * x[1] + m[2][2] * x[2],
        ];
        norm(sub(mx, scale(x, l)))
    }

    #[test]
    fn diagonal_matrix_is_sorted() {
        let (l, v) = symmetric_eigen3([[1.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 2.0]]);
        assert_eq!(l, [3.0, 2.0, 1.0]);
        assert_eq!(v[0].map(f64::abs), [0.0, 1.0, 0.0]);
        assert_eq!(v[1].map(f64::abs), [0.0, 0.0, 1.0]);
    }

    // The stop test's sums of squares used to overflow (or underflow) and end the iteration
    // before any rotation, returning the unrotated diagonal.
    #[test]
    fn extreme_scales_match_the_unit_scale_exactly() {
        let (l, _) = symmetric_eigen3([[1e160, 1e160, 0.0], [1e160, 1e160, 0.0], [0.0, 0.0, 1.0]]);
        assert!((l[0] / 2e160 - 1.0).abs() < 1e-15, "{l:?}");
        assert_eq!(l[1], 1.0);
        assert!(l[2].abs() <= 1e145, "{l:?}");
        let m = [[4.0, 1.0, -2.0], [1.0, 2.0, 0.5], [-2.0, 0.5, 3.0]];
        let (l1, v1) = symmetric_eigen3(m);
        for k in [-1000, -600, -540, 520, 600, 1000] {
            let mk = m.map(|row| row.map(|x| mul_pow2(x, k)));
            let (lk, vk) = symmetric_eigen3(mk);
            assert_eq!(lk, l1.map(|x| mul_pow2(x, k)), "2^{k}");
            assert_eq!(vk, v1, "2^{k}");
        }
        // Subnormal entries: the largest is 2^-1070, still diagonalized.
        let tiny = f64::from_bits(16);
        let (lt, _) = symmetric_eigen3([[tiny, tiny, 0.0], [tiny, tiny, 0.0], [0.0, 0.0, 0.0]]);
        assert_eq!(lt, [2.0 * tiny, 0.0, 0.0]);
    }

    #[test]
    fn exponent_and_mul_pow2() {
        assert_eq!(exponent(1.0), 0);
        assert_eq!(exponent(1.5), 0);
        assert_eq!(exponent(f64::MAX), 1023);
        assert_eq!(exponent(f64::MIN_POSITIVE), -1022);
        assert_eq!(exponent(f64::from_bits(1)), -1074);
        assert_eq!(mul_pow2(f64::from_bits(1), 1074), 1.0);
        assert_eq!(mul_pow2(1.0, -1074), f64::from_bits(1));
        assert_eq!(mul_pow2(1.5, 1023), 1.5 * 2f64.powi(1023));
    }

    #[test]
    fn dense_matrices_satisfy_av_eq_lv() {
        let ms = [
            [[4.0, 1.0, -2.0], [1.0, 2.0, 0.5], [-2.0, 0.5, 3.0]],
            [[1e-8, 3e-9, 0.0], [3e-9, 2e-8, 1e-9], [0.0, 1e-9, 5e-9]],
            [[1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]],
            [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]],
        ];
        for m in ms {
            let (l, v) = symmetric_eigen3(m);
            let scale_m = l[0].abs().max(l[2].abs());
            assert!(l[0] >= l[1] && l[1] >= l[2]);
            for k in 0..3 {
                assert!((norm(v[k]) - 1.0).abs() < 1e-14);
                assert!(residual(m, l[k], v[k]) <= 1e-14 * scale_m, "{m:?} {k}");
                for j in 0..k {
                    assert!(dot(v[k], v[j]).abs() < 1e-14);
                }
            }
            let trace = m[0][0] + m[1][1] + m[2][2];
            assert!((l.iter().sum::<f64>() - trace).abs() <= 1e-14 * scale_m);
        }
    }
}

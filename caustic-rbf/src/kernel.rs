//! The thin-plate kernel ψ(r) = r² ln r and the vectorized evaluation loop.
//!
//! ψ is computed from the squared distance, ψ = ½ · r² · ln(r²), with a branch-free natural
//! logarithm ([`ln_simd`]): std's `ln` is a libm call per distance, which is what makes a naive
//! evaluation slow. The logarithm is fdlibm's argument reduction to [√2/2, √2) and its
//! degree-14 odd minimax series in s = f/(2 + f), summed as 2s + s·R(s²) with fused
//! multiply-adds; it stays within 2 ulp of a correctly rounded ln.
//!
//! The loops are written once against pulp's portable [`Simd`] trait and run under its
//! runtime dispatch (AVX-512, AVX2+FMA, or one scalar lane), so they are explicitly vectorized
//! for the CPU at hand rather than left to the auto-vectorizer. Every operation is exactly
//! rounded IEEE arithmetic, a fused multiply-add (correctly rounded in hardware and in the
//! scalar fallback alike) or exact bit manipulation, so every lane, block position and
//! instruction set computes the same bits for the same point.

use faer::Mat;
use faer::traits::pulp::{self, Arch, Simd, WithSimd, bytemuck};

// fdlibm's constants, bit-exact.
const LG1: f64 = f64::from_bits(0x3fe55555_55555593);
const LG2: f64 = f64::from_bits(0x3fd99999_9997fa04);
const LG3: f64 = f64::from_bits(0x3fd24924_94229359);
const LG4: f64 = f64::from_bits(0x3fcc71c5_1d8e78af);
const LG5: f64 = f64::from_bits(0x3fc74664_96cb03de);
const LG6: f64 = f64::from_bits(0x3fc39a09_d078c69f);
const LG7: f64 = f64::from_bits(0x3fc2f112_df3e5244);

/// `(ix >> 52) << 32` in every 64-bit lane: the (offset) biased exponent in the high half.
#[inline(always)]
fn exponent_high<S: Simd>(simd: S, ix: S::u64s) -> S::u64s {
    if size_of::<S::u32s>() == size_of::<S::u64s>() {
        // Vector lanes: shift the high 32-bit half of each lane by 20 (the low half by 0, then
        // masked away); pulp has variable 32-bit shifts but no 64-bit ones.
        let halves: S::u32s = bytemuck::cast(ix);
        let amount: S::u32s = bytemuck::cast(simd.splat_u64s(20 << 32));
        let shifted: S::u64s = bytemuck::cast(simd.wrapping_dyn_shr_u32s(halves, amount));
        simd.and_u64s(shifted, simd.splat_u64s(0x0000_0fff_0000_0000))
    } else {
        // The one-lane scalar fallback (u32s is narrower than u64s there): the same bits.
        let v: u64 = bytemuck::cast(ix);
        bytemuck::cast((v >> 52) << 32)
    }
}

/// ln(x), lane-wise, for positive finite normal x. For 0 and subnormal x the result is finite,
/// between −745 and −708 (the exponent field reads as −1023); for negative, infinite or NaN x
/// it is meaningless.
#[inline(always)]
pub(crate) fn ln_simd<S: Simd>(simd: S, x: S::f64s) -> S::f64s {
    ln_simd_n(simd, [x])[0]
}

/// [`ln_simd`] of `V` vectors, each step issued for all of them before the next: the
/// logarithm is one long dependency chain (the division alone is ~13 cycles), and written
/// vector by vector the compiler ran the vectors of a block one after the other, leaving the
/// chain exposed. Lane-wise the operations are the same, so are the bits.
#[inline(always)]
fn ln_simd_n<S: Simd, const V: usize>(simd: S, x: [S::f64s; V]) -> [S::f64s; V] {
    let splat = |v: f64| simd.splat_f64s(v);
    // Shift the mantissa so that values ≥ √2 carry into the exponent: x = 2^k · m,
    // m ∈ [√2/2, √2).
    let ix = each::<_, V>(|v| {
        simd.add_u64s(
            simd.transmute_u64s_f64s(x[v]),
            simd.splat_u64s(0x3ff0_0000_0000_0000 - 0x3fe6_a09e_0000_0000),
        )
    });
    // k without an int→float conversion: the bits 0x4330…|(e << 32) are the double
    // 2^52 + e·2^32, so k = that · 2⁻³² − (2^20 + 1023), exactly.
    let dk = each::<_, V>(|v| {
        let e = simd.or_u64s(
            exponent_high(simd, ix[v]),
            simd.splat_u64s(0x4330_0000_0000_0000),
        );
        simd.mul_add_f64s(
            simd.transmute_f64s_u64s(e),
            splat(1.0 / 4_294_967_296.0),
            splat(-(1_048_576.0 + 1023.0)),
        )
    });
    let m = each::<_, V>(|v| {
        simd.transmute_f64s_u64s(simd.add_u64s(
            simd.and_u64s(ix[v], simd.splat_u64s(0x000f_ffff_ffff_ffff)),
            simd.splat_u64s(0x3fe6_a09e_0000_0000),
        ))
    });
    // ln(1 + f) = 2 atanh(s) = 2s + s·R(s²), s = f / (2 + f), |s| ≤ 0.1716, f = m − 1.
    // f is exact (Sterbenz), so 2 + f and m + 1 round the same real number: the same bits,
    // with one addition fewer on the chain.
    let s = each::<_, V>(|v| {
        simd.div_f64s(
            simd.sub_f64s(m[v], splat(1.0)),
            simd.add_f64s(m[v], splat(1.0)),
        )
    });
    let z = each::<_, V>(|v| simd.mul_f64s(s[v], s[v]));
    let w = each::<_, V>(|v| simd.mul_f64s(z[v], z[v]));
    // R = LG1 z + … + LG7 z⁷, Estrin-style to shorten the dependency chain.
    let p12 = each::<_, V>(|v| simd.mul_add_f64s(z[v], splat(LG2), splat(LG1)));
    let p34 = each::<_, V>(|v| simd.mul_add_f64s(z[v], splat(LG4), splat(LG3)));
    let p56 = each::<_, V>(|v| simd.mul_add_f64s(z[v], splat(LG6), splat(LG5)));
    let q = each::<_, V>(|v| simd.mul_add_f64s(w[v], splat(LG7), p56[v]));
    let q = each::<_, V>(|v| simd.mul_add_f64s(w[v], q[v], p34[v]));
    let r = each::<_, V>(|v| simd.mul_f64s(z[v], simd.mul_add_f64s(w[v], q[v], p12[v])));
    let ln_m = each::<_, V>(|v| simd.mul_add_f64s(s[v], r[v], simd.add_f64s(s[v], s[v])));
    // With a fused k·ln 2 the hi/lo split of ln 2 is not needed for ≤ 2 ulp.
    each::<_, V>(|v| simd.mul_add_f64s(dk[v], splat(std::f64::consts::LN_2), ln_m[v]))
}

/// `[f(0), …, f(V − 1)]`, inlined (a `dyn Fn` here was not always devirtualized: the kernel
/// matrix fill ran 5× slower).
#[inline(always)]
fn each<T, const V: usize>(f: impl FnMut(usize) -> T) -> [T; V] {
    std::array::from_fn(f)
}

/// r² · ln(r²), lane-wise, from r² ≥ 0. No mask is needed at r = 0: [`ln_simd`] is finite
/// there, so the product is −0 (or below 10⁻³⁰⁵ in magnitude for subnormal r²).
#[inline(always)]
fn r2_ln_r2_simd<S: Simd>(simd: S, r2: S::f64s) -> S::f64s {
    simd.mul_f64s(r2, ln_simd(simd, r2))
}

/// ln(x) by the same instructions as the vector lanes (one scalar lane).
#[cfg(test)]
pub(crate) fn ln_scalar(x: f64) -> f64 {
    ln_simd(pulp::Scalar::new(), x)
}

/// ψ(r) = r² ln r as a function of r² (ψ(0) = 0; −0.0 in fact), bit for bit as the spline
/// computes it.
pub(crate) fn psi_from_r2(r2: f64) -> f64 {
    let simd = pulp::Scalar::new();
    0.5 * r2_ln_r2_simd(simd, r2)
}

/// Vectors of points per block: two, so that the long dependency chain of the logarithm of
/// one vector overlaps with the other's.
const VECTORS: usize = 2;

/// Largest lane count (AVX-512: 8 doubles).
const MAX_LANES: usize = 8;

/// The fitted spline in the normalized frame x̂ = (x − shift) / scale, structure of arrays.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Core {
    pub shift: [f64; 2],
    pub inv_scale: f64,
    pub cx: Vec<f64>,
    pub cy: Vec<f64>,
    /// ½ ŵ: the ½ of ψ = ½ r² ln r² folded in (exact, a power of two).
    pub hwx: Vec<f64>,
    pub hwy: Vec<f64>,
    /// Polynomial coefficients (1, x̂, ŷ, x̂², x̂ŷ, ŷ²) for both outputs.
    pub poly: [[f64; 2]; 6],
}

impl Core {
    /// Evaluate `points` into `out` (same length), dispatching to the widest SIMD the CPU has.
    pub(crate) fn eval_chunk(&self, points: &[[f64; 2]], out: &mut [[f64; 2]]) {
        Arch::new().dispatch(EvalChunk {
            core: self,
            points,
            out,
        });
    }
}

struct EvalChunk<'a> {
    core: &'a Core,
    points: &'a [[f64; 2]],
    out: &'a mut [[f64; 2]],
}

impl WithSimd for EvalChunk<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let lanes = S::F64_LANES.min(MAX_LANES);
        let block = VECTORS * lanes;
        let core = self.core;
        let [sx, sy] = core.shift;
        let inv = core.inv_scale;
        let n = core.cx.len();
        let (cx, cy, wx, wy) = (&core.cx[..n], &core.cy[..n], &core.hwx[..n], &core.hwy[..n]);
        let splat = |v: f64| simd.splat_f64s(v);
        for (pb, ob) in self.points.chunks(block).zip(self.out.chunks_mut(block)) {
            // A short tail block repeats its last point; the extra lanes are discarded.
            let mut xs = [0.0f64; VECTORS * MAX_LANES];
            let mut ys = [0.0f64; VECTORS * MAX_LANES];
            for l in 0..block {
                let p = pb[l.min(pb.len() - 1)];
                xs[l] = (p[0] - sx) * inv;
                ys[l] = (p[1] - sy) * inv;
            }
            let px: [S::f64s; VECTORS] =
                std::array::from_fn(|v| simd.partial_load_f64s(&xs[v * lanes..(v + 1) * lanes]));
            let py: [S::f64s; VECTORS] =
                std::array::from_fn(|v| simd.partial_load_f64s(&ys[v * lanes..(v + 1) * lanes]));
            let mut ax = [splat(0.0); VECTORS];
            let mut ay = [splat(0.0); VECTORS];
            for i in 0..n {
                let (cxi, cyi, wxi, wyi) = (splat(cx[i]), splat(cy[i]), splat(wx[i]), splat(wy[i]));
                let r2: [S::f64s; VECTORS] = std::array::from_fn(|v| {
                    let dx = simd.sub_f64s(px[v], cxi);
                    let dy = simd.sub_f64s(py[v], cyi);
                    simd.mul_add_f64s(dx, dx, simd.mul_f64s(dy, dy))
                });
                let ln = ln_simd_n(simd, r2);
                for v in 0..VECTORS {
                    let k = simd.mul_f64s(r2[v], ln[v]);
                    ax[v] = simd.mul_add_f64s(wxi, k, ax[v]);
                    ay[v] = simd.mul_add_f64s(wyi, k, ay[v]);
                }
            }
            let p = &core.poly;
            for v in 0..VECTORS {
                let (x, y) = (px[v], py[v]);
                let m = [
                    splat(1.0),
                    x,
                    y,
                    simd.mul_f64s(x, x),
                    simd.mul_f64s(x, y),
                    simd.mul_f64s(y, y),
                ];
                for (d, acc) in [&mut ax[v], &mut ay[v]].into_iter().enumerate() {
                    let mut q = splat(p[0][d]);
                    for k in 1..6 {
                        q = simd.mul_add_f64s(splat(p[k][d]), m[k], q);
                    }
                    *acc = simd.add_f64s(*acc, q);
                }
            }
            let mut rx = [0.0f64; VECTORS * MAX_LANES];
            let mut ry = [0.0f64; VECTORS * MAX_LANES];
            for v in 0..VECTORS {
                simd.partial_store_f64s(&mut rx[v * lanes..(v + 1) * lanes], ax[v]);
                simd.partial_store_f64s(&mut ry[v * lanes..(v + 1) * lanes], ay[v]);
            }
            for (l, o) in ob.iter_mut().enumerate() {
                *o = [rx[l], ry[l]];
            }
        }
    }
}

/// `a[(i, j)] = factor · ψ(‖c_i − c_j‖)` for i, j < n (the leading n×n block of `a`,
/// symmetric, zero diagonal), computed by the same instructions as the evaluation. `factor`
/// is a power of two, so the scaling is exact.
pub(crate) fn fill_kernel(cx: &[f64], cy: &[f64], factor: f64, a: &mut Mat<f64>) {
    Arch::new().dispatch(FillKernel {
        cx,
        cy,
        half_factor: 0.5 * factor,
        a,
    });
}

struct FillKernel<'a> {
    cx: &'a [f64],
    cy: &'a [f64],
    half_factor: f64,
    a: &'a mut Mat<f64>,
}

impl WithSimd for FillKernel<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let lanes = S::F64_LANES.min(MAX_LANES);
        let n = self.cx.len();
        let (cx, cy) = (self.cx, &self.cy[..n]);
        let hf = simd.splat_f64s(self.half_factor);
        for j in 0..n {
            let col = &mut self.a.col_as_slice_mut(j)[..n];
            let (xj, yj) = (simd.splat_f64s(cx[j]), simd.splat_f64s(cy[j]));
            for ((o, xi), yi) in col
                .chunks_mut(lanes)
                .zip(cx.chunks(lanes))
                .zip(cy.chunks(lanes))
            {
                let dx = simd.sub_f64s(simd.partial_load_f64s(xi), xj);
                let dy = simd.sub_f64s(simd.partial_load_f64s(yi), yj);
                let r2 = simd.mul_add_f64s(dx, dx, simd.mul_f64s(dy, dy));
                let k = simd.mul_f64s(hf, r2_ln_r2_simd(simd, r2));
                simd.partial_store_f64s(o, k);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// ln on every lane of the dispatched SIMD path.
    fn ln_dispatched(xs: &[f64]) -> Vec<f64> {
        struct Ln<'a>(&'a [f64], &'a mut [f64]);
        impl WithSimd for Ln<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: Simd>(self, simd: S) {
                let lanes = S::F64_LANES;
                for (x, o) in self.0.chunks(lanes).zip(self.1.chunks_mut(lanes)) {
                    let v = ln_simd(simd, simd.partial_load_f64s(x));
                    simd.partial_store_f64s(o, v);
                }
            }
        }
        let mut out = vec![0.0; xs.len()];
        Arch::new().dispatch(Ln(xs, &mut out));
        out
    }

    #[test]
    fn ln_matches_std_within_two_ulp() {
        // log-spaced over the whole normal range, plus the neighbourhoods of 1 and of √2
        let mut xs = Vec::new();
        let mut x = f64::MIN_POSITIVE;
        while x < 1e300 {
            xs.extend([x, x * 1.000_000_1, x * std::f64::consts::SQRT_2, x * 1.7]);
            x *= 1.37;
        }
        for k in -2000..2000 {
            xs.push(1.0 + k as f64 * 1e-6);
            xs.push(std::f64::consts::SQRT_2 * (1.0 + k as f64 * 1e-13));
        }
        xs.extend([1.0, f64::MAX, 0.5, 2.0, 1e-300]);
        let fast = ln_dispatched(&xs);
        for (&t, &a) in xs.iter().zip(&fast) {
            let b = t.ln();
            if b == 0.0 {
                assert_eq!(a, 0.0, "{t}");
            } else {
                assert!(ulps(a, b) <= 2, "{t}: {a} vs {b} ({} ulp)", ulps(a, b));
            }
            // the scalar lane computes the same bits as the vector lanes
            assert_eq!(ln_scalar(t).to_bits(), a.to_bits(), "{t}");
        }
    }

    fn bits(v: &[[f64; 2]]) -> Vec<u64> {
        v.iter()
            .flat_map(|p| [p[0].to_bits(), p[1].to_bits()])
            .collect()
    }

    /// Scalar, AVX2+FMA and AVX-512 paths (those the CPU has) give the same bits.
    #[test]
    fn every_instruction_set_computes_the_same_bits() {
        let n = 37;
        let f = |i: usize, a: f64| (i as f64 * a).sin();
        let core = Core {
            shift: [0.1, -0.2],
            inv_scale: 0.5,
            cx: (0..n).map(|i| f(i, 0.7)).collect(),
            cy: (0..n).map(|i| f(i, 1.3)).collect(),
            hwx: (0..n).map(|i| f(i, 2.9) * 10.0).collect(),
            hwy: (0..n).map(|i| f(i, 0.3) - 0.1).collect(),
            poly: [
                [0.3, -1.0],
                [1.0, 0.2],
                [-0.5, 0.7],
                [0.01, 0.0],
                [0.2, 0.3],
                [-0.4, 0.05],
            ],
        };
        // 53 points: several full blocks and a ragged tail; two land exactly on centers
        let mut points: Vec<[f64; 2]> = (0..53)
            .map(|i| [3.0 * f(i, 0.11), 2.5 * f(i, 0.57)])
            .collect();
        points[5] = [
            core.cx[3] / core.inv_scale + 0.1,
            core.cy[3] / core.inv_scale - 0.2,
        ];
        points[52] = [
            core.cx[0] / core.inv_scale + 0.1,
            core.cy[0] / core.inv_scale - 0.2,
        ];
        let run = |simd: &dyn Fn(EvalChunk<'_>)| {
            let mut out = vec![[f64::NAN; 2]; points.len()];
            simd(EvalChunk {
                core: &core,
                points: &points,
                out: &mut out,
            });
            out
        };
        let scalar = run(&|op| op.with_simd(pulp::Scalar::new()));
        assert!(scalar.iter().flatten().all(|v| v.is_finite()));
        let mut dispatched = vec![[0.0; 2]; points.len()];
        core.eval_chunk(&points, &mut dispatched);
        assert_eq!(bits(&dispatched), bits(&scalar));
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(v3) = pulp::x86::V3::try_new() {
                assert_eq!(
                    bits(&run(&|op| Simd::vectorize(v3, op))),
                    bits(&scalar),
                    "AVX2"
                );
            }
            if let Some(v4) = pulp::x86::V4::try_new() {
                assert_eq!(
                    bits(&run(&|op| Simd::vectorize(v4, op))),
                    bits(&scalar),
                    "AVX-512"
                );
            }
        }
    }

    #[test]
    fn psi_limits() {
        assert_eq!(psi_from_r2(0.0), 0.0);
        assert_eq!(psi_from_r2(1.0), 0.0);
        assert!(psi_from_r2(1e-320).abs() < 1e-300);
        assert!(ln_scalar(0.0).is_finite() && ln_scalar(1e-320).is_finite());
        let r = 2.5f64;
        assert!((psi_from_r2(r * r) - r * r * r.ln()).abs() < 1e-15 * r * r);
    }

    #[test]
    fn kernel_matrix_is_symmetric_and_matches_psi() {
        let cx: Vec<f64> = (0..21).map(|i| (i as f64 * 0.37).sin()).collect();
        let cy: Vec<f64> = (0..21).map(|i| (i as f64 * 0.91).cos()).collect();
        let n = cx.len();
        let mut k = Mat::<f64>::from_fn(n + 2, n + 2, |_, _| 7.0);
        fill_kernel(&cx, &cy, 1.0, &mut k);
        for i in 0..n {
            for j in 0..n {
                assert_eq!(k[(i, j)].to_bits(), k[(j, i)].to_bits());
                let (dx, dy) = (cx[i] - cx[j], cy[i] - cy[j]);
                let want = psi_from_r2(dx.mul_add(dx, dy * dy));
                assert_eq!(k[(i, j)].to_bits(), want.to_bits());
            }
            // outside the leading block nothing is touched
            assert_eq!(k[(i, n)], 7.0);
            assert_eq!(k[(n + 1, i)], 7.0);
        }
        // a power-of-two factor scales exactly
        let mut k4 = Mat::<f64>::zeros(n, n);
        fill_kernel(&cx, &cy, 0.25, &mut k4);
        assert_eq!(k4[(3, 5)].to_bits(), (0.25 * k[(3, 5)]).to_bits());
    }
}

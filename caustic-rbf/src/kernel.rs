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
    let (s, dk) = ln_reduce(simd, [x]);
    ln_finish(simd, s, dk)[0]
}

/// The first half of [`ln_simd`], for `V` vectors: x = 2^k · m with m = 1 + f ∈ [√2/2, √2) →
/// (s = f / (2 + f), k as a double). Each step is issued for all vectors before the next
/// (the division alone has ~13 cycles of latency), and the evaluation runs the two halves as
/// separate passes over many centers, so that the out-of-order core overlaps many chains.
/// Lane-wise the operations are the same, so are the bits.
#[inline(always)]
fn ln_reduce<S: Simd, const V: usize>(simd: S, x: [S::f64s; V]) -> ([S::f64s; V], [S::f64s; V]) {
    let splat = |v: f64| simd.splat_f64s(v);
    // Shift the mantissa so that values ≥ √2 carry into the exponent.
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
    (s, dk)
}

/// The second half of [`ln_simd`]: ln = k · ln 2 + 2s + s · R(s²).
#[inline(always)]
fn ln_finish<S: Simd, const V: usize>(simd: S, s: [S::f64s; V], dk: [S::f64s; V]) -> [S::f64s; V] {
    let splat = |v: f64| simd.splat_f64s(v);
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

/// Vectors of points per block: four independent chains per center (in interleaved runs of
/// the rbf bench as fast as two or a little faster; the accumulators and points still fit the
/// registers).
const VECTORS: usize = 4;

/// Centers per tile of the evaluation's buffers (3 · TILE · VECTORS vectors, 12 KiB with
/// AVX2: they stay in L1 cache).
const TILE: usize = 32;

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
        // Per tile of centers: r², and s and k of the logarithm, VECTORS vectors per center.
        let zero = splat(0.0);
        let mut rbuf = [zero; TILE * VECTORS];
        let mut sbuf = [zero; TILE * VECTORS];
        let mut dbuf = [zero; TILE * VECTORS];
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
            let mut ax = [zero; VECTORS];
            let mut ay = [zero; VECTORS];
            for t0 in (0..n).step_by(TILE) {
                let len = TILE.min(n - t0) * VECTORS;
                let (rb, sb, db) = (&mut rbuf[..len], &mut sbuf[..len], &mut dbuf[..len]);
                // Two passes over the tile instead of one per center: the first, up to the
                // log's division, is a short loop without a carried dependency, so the
                // out-of-order core overlaps many centers' divisions; one center's whole chain
                // (~60 cycles, the division ~13 of them) was more than it could hide.
                let centers = t0..t0 + len / VECTORS;
                for (((r, s), d), i) in rb
                    .chunks_exact_mut(VECTORS)
                    .zip(sb.chunks_exact_mut(VECTORS))
                    .zip(db.chunks_exact_mut(VECTORS))
                    .zip(centers.clone())
                {
                    let (cxi, cyi) = (splat(cx[i]), splat(cy[i]));
                    let r2: [S::f64s; VECTORS] = std::array::from_fn(|v| {
                        let dx = simd.sub_f64s(px[v], cxi);
                        let dy = simd.sub_f64s(py[v], cyi);
                        simd.mul_add_f64s(dx, dx, simd.mul_f64s(dy, dy))
                    });
                    let (sv, dk) = ln_reduce(simd, r2);
                    r.copy_from_slice(&r2);
                    s.copy_from_slice(&sv);
                    d.copy_from_slice(&dk);
                }
                // Then the series and the weighted sums, accumulated in center order as one
                // center at a time would (2·VECTORS independent chains).
                for (((r, s), d), i) in rb
                    .chunks_exact(VECTORS)
                    .zip(sb.chunks_exact(VECTORS))
                    .zip(db.chunks_exact(VECTORS))
                    .zip(centers)
                {
                    let ln = ln_finish::<S, VECTORS>(
                        simd,
                        std::array::from_fn(|v| s[v]),
                        std::array::from_fn(|v| d[v]),
                    );
                    let (wxi, wyi) = (splat(wx[i]), splat(wy[i]));
                    for v in 0..VECTORS {
                        let kv = simd.mul_f64s(r[v], ln[v]);
                        ax[v] = simd.mul_add_f64s(wxi, kv, ax[v]);
                        ay[v] = simd.mul_add_f64s(wyi, kv, ay[v]);
                    }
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

    /// A spline core with n centers on a deterministic pseudo-random pattern.
    fn sample_core(n: usize, shift: [f64; 2], inv_scale: f64, wx_scale: f64) -> Core {
        let f = |i: usize, a: f64| (i as f64 * a).sin();
        Core {
            shift,
            inv_scale,
            cx: (0..n).map(|i| f(i, 0.7)).collect(),
            cy: (0..n).map(|i| f(i, 1.3)).collect(),
            hwx: (0..n).map(|i| f(i, 2.9) * wx_scale).collect(),
            hwy: (0..n).map(|i| f(i, 0.3) - 0.1).collect(),
            poly: [
                [0.3, -1.0],
                [1.0, 0.2],
                [-0.5, 0.7],
                [0.01, 0.0],
                [0.2, 0.3],
                [-0.4, 0.05],
            ],
        }
    }

    /// Scalar, AVX2+FMA and AVX-512 paths (those the CPU has) give the same bits.
    #[test]
    fn every_instruction_set_computes_the_same_bits() {
        let f = |i: usize, a: f64| (i as f64 * a).sin();
        let core = sample_core(37, [0.1, -0.2], 0.5, 10.0);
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

    /// The tiled passes compute exactly what a plain center-by-center sum does: the same
    /// operations in the same order, for center counts below, at and across tile borders.
    #[test]
    fn evaluation_equals_a_center_by_center_sum() {
        let f = |i: usize, a: f64| (i as f64 * a).sin();
        for n in [1, 5, TILE - 1, TILE, TILE + 1, 2 * TILE + 7, 3 * TILE] {
            let core = sample_core(n, [0.05, 0.1], 0.8, 1.0);
            let points: Vec<[f64; 2]> = (0..45).map(|i| [2.0 * f(i, 0.31), f(i, 0.77)]).collect();
            let mut out = vec![[f64::NAN; 2]; points.len()];
            core.eval_chunk(&points, &mut out);
            for (p, o) in points.iter().zip(&out) {
                let x = (p[0] - core.shift[0]) * core.inv_scale;
                let y = (p[1] - core.shift[1]) * core.inv_scale;
                let (mut ax, mut ay) = (0.0f64, 0.0f64);
                for i in 0..n {
                    let (dx, dy) = (x - core.cx[i], y - core.cy[i]);
                    let r2 = dx.mul_add(dx, dy * dy);
                    let k = r2 * ln_scalar(r2);
                    ax = core.hwx[i].mul_add(k, ax);
                    ay = core.hwy[i].mul_add(k, ay);
                }
                let m = [1.0, x, y, x * x, x * y, y * y];
                let want: [f64; 2] = std::array::from_fn(|d| {
                    let q = (1..6).fold(core.poly[0][d], |q, k| core.poly[k][d].mul_add(m[k], q));
                    [ax, ay][d] + q
                });
                assert_eq!(
                    [o[0].to_bits(), o[1].to_bits()],
                    want.map(f64::to_bits),
                    "n = {n}"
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

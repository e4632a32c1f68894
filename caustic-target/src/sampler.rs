//! Seeded, frame-coherent ξ: defined once by a seed, pushed through any number of
//! distributions.
//!
//! Speed comes from memory order, not arithmetic. A ξ in random order costs a search in a
//! random row of the conditional CDF (8 MB for a 1024² image), a chain of dependent cache
//! and TLB misses. The row is a monotone function of ξ[1] for *every* distribution, so ξ are
//! generated and mapped band by band of ξ[1] (the *processing order*; a band's rows are read
//! ahead once, in order, and then stay in L1) and only then put into their *output order* by
//! a gather of independent loads. ξ are never stored: they are regenerated from the seeded
//! stream (cheaper than reading 16 MB), and only the band layout is kept (each round's
//! shuffle of the output order is regenerated too). The processing buffer is shared by all
//! samplers of the process.

use std::sync::{Mutex, OnceLock};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::distribution::{ONE_MINUS_EPSILON, check_frames};
use crate::{Distribution2D, TargetError};

/// Bands are filled in parallel; the band-count pass of the i.i.d. draw reads its stream in
/// chunks of this many, so no result depends on the thread count.
const CHUNK: usize = 8192;

/// The most samples one [`Sampler`] draws: 2²⁷ = 134 217 728. A draw holds two buffers of
/// 16 bytes a sample (the processing order and the output), so the largest draw needs about
/// 4.3 GB; more is [`TargetError::TooManySamples`], reported before anything is allocated.
pub const MAX_SAMPLES: usize = 1 << 27;

/// Inverse-CDF sampling with the same ξ for every frame.
///
/// ξ come from `ChaCha8Rng::seed_from_u64(seed)` at fixed stream positions, so the same seed
/// gives the same bits on any number of threads. [0, 1)² is cut into B = ⌊√count⌉
/// horizontal bands of `ξ[1]`:
///
/// - i.i.d. (default): `count` independent uniform ξ. The band counts are multinomial (the
///   bands of `count` uniforms from stream 2), and each band's ξ are uniform within the band
///   (stream 0 from the band's first index), which makes an i.i.d. uniform set;
/// - stratified: exactly `count` cells of area 1/count, one jittered ξ each: bands whose
///   heights are their shares of the cells, cell counts per band differing by at most one
///   (see [`Strata`]); within a band the cells are visited with a golden-ratio stride from a
///   seeded offset.
///
/// The output order interleaves the bands in rounds: round w holds the w-th ξ of every band
/// (that has one), the bands in a fresh seeded random order each round. So any prefix of
/// k ≥ B samples takes about k/B samples from every band, and callers may take the first k
/// samples as a spread-out subset. (As a set, the i.i.d. samples are i.i.d.; as a sequence,
/// the samples of one round come from distinct bands.)
///
/// Frame coherence (paper §7): [`Sampler::sample_frames`] pushes the same ξ through every
/// frame's distribution, so sample i of frame k and of frame k + 1 come from the same ξ_i.
///
/// Defaults: seed 0, no stratification. At most [`MAX_SAMPLES`] samples.
///
/// ```
/// use caustic_target::{Distribution2D, LumaImage, Sampler};
/// let img = LumaImage::from_fn(8, 8, |x, y| (x + y) as f64).unwrap();
/// let d = Distribution2D::new(&img);
/// let sampler = Sampler::new(100).seed(3).stratified(true);
/// let a = sampler.sample(&d).unwrap();
/// assert_eq!(a, Sampler::new(100).seed(3).stratified(true).sample(&d).unwrap());
/// assert!(a.iter().all(|&p| d.pdf(p) > 0.0));
/// // sample i is ξ_i pushed through the distribution
/// let xi = sampler.xi().unwrap();
/// assert_eq!(a[17], d.sample(xi[17]).0);
/// ```
#[derive(Debug, Clone)]
pub struct Sampler {
    count: usize,
    seed: u64,
    stratified: bool,
    layout: OnceLock<Layout>,
}

/// What a drawn sampler keeps: where each band starts in processing order, the bands by
/// decreasing length (round w of the output order holds the first `rounds[w + 1] −
/// rounds[w]` of them, shuffled) and where each round starts in the output.
#[derive(Debug, Clone)]
struct Layout {
    starts: Vec<usize>,
    by_len: Vec<u32>,
    rounds: Vec<usize>,
}

impl Layout {
    fn new(starts: Vec<usize>) -> Self {
        let bands = starts.len() - 1;
        let len = |b: usize| starts[b + 1] - starts[b];
        let mut by_len: Vec<u32> = (0..bands as u32).collect();
        // stable: equal lengths stay in band order
        by_len.sort_by_key(|&b| std::cmp::Reverse(len(b as usize)));
        let longest = by_len.first().map_or(0, |&b| len(b as usize));
        let mut rounds = Vec::with_capacity(longest + 1);
        rounds.push(0);
        let mut active = bands;
        for w in 0..longest {
            while active > 0 && len(by_len[active - 1] as usize) <= w {
                active -= 1;
            }
            rounds.push(rounds[w] + active);
        }
        Self {
            starts,
            by_len,
            rounds,
        }
    }
}

/// The processing-order buffer of [`Sampler::sample`] and [`Sampler::xi`], shared by every
/// sampler of the process (the largest one used is kept), so a fresh sampler, as each
/// iteration of the renderer makes, does not fault in a new one.
static SCRATCH: Mutex<Vec<[f64; 2]>> = Mutex::new(Vec::new());

/// Runs `f` on a processing buffer of `count` points: [`SCRATCH`] when no other call holds
/// it, else a fresh one.
fn with_scratch<R>(count: usize, f: impl FnOnce(&mut [[f64; 2]]) -> R) -> R {
    let mut taken = SCRATCH
        .try_lock()
        .map(|mut s| std::mem::take(&mut *s))
        .unwrap_or_default();
    if taken.len() < count {
        taken.resize(count, [0.0; 2]);
    }
    let r = f(&mut taken[..count]);
    if let Ok(mut s) = SCRATCH.try_lock()
        && s.capacity() < taken.capacity()
    {
        *s = taken;
    }
    r
}

impl PartialEq for Sampler {
    fn eq(&self, other: &Self) -> bool {
        (self.count, self.seed, self.stratified) == (other.count, other.seed, other.stratified)
    }
}

impl Sampler {
    /// A sampler of `count` points, seed 0, no stratification. A count of 0 (or above
    /// [`MAX_SAMPLES`]) is reported when sampling.
    pub fn new(count: usize) -> Self {
        Self {
            count,
            seed: 0,
            stratified: false,
            layout: OnceLock::new(),
        }
    }

    /// The seed of ξ (default 0).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self.layout = OnceLock::new();
        self
    }

    /// Jittered stratification of ξ (default false).
    pub fn stratified(mut self, stratified: bool) -> Self {
        self.stratified = stratified;
        self.layout = OnceLock::new();
        self
    }

    /// The number of samples.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The band layout and output order, computed on first use and kept.
    fn layout(&self) -> Result<&Layout, TargetError> {
        if self.count == 0 {
            return Err(TargetError::ZeroCount);
        }
        if self.count > MAX_SAMPLES {
            return Err(TargetError::TooManySamples {
                count: self.count,
                max: MAX_SAMPLES,
            });
        }
        Ok(self.layout.get_or_init(|| {
            let starts = if self.stratified {
                let strata = Strata::new(self.count);
                (0..=strata.rows()).map(|r| strata.row_start(r)).collect()
            } else {
                iid_band_starts(self.count, self.seed)
            };
            Layout::new(starts)
        }))
    }

    /// ξ in output order: sample i of every frame is `dist.sample(xi[i])`.
    pub fn xi(&self) -> Result<Vec<[f64; 2]>, TargetError> {
        let layout = self.layout()?;
        Ok(with_scratch(self.count, |mapped| {
            self.fill(layout, mapped, |_, _| |u| u);
            gather(layout, self.seed, mapped)
        }))
    }

    /// `mapped[k] = f(ξ_k)` in processing order, band by band in parallel, where `f` is
    /// `band(lo, hi)` for the band's range `[lo, hi]` of `ξ[1]`.
    fn fill<T: Send, F: Fn([f64; 2]) -> T>(
        &self,
        layout: &Layout,
        mapped: &mut [T],
        band_map: impl Fn(f64, f64) -> F + Sync,
    ) {
        let (count, seed, bands) = (self.count, self.seed, layout.starts.len() - 1);
        let strata = Strata::new(count);
        split_bands(mapped, &layout.starts)
            .into_par_iter()
            .for_each(|(b, band)| {
                let start = layout.starts[b];
                // the range of ξ[1] below, rounding included (every step is monotone)
                let f = if self.stratified {
                    let end = start + band.len();
                    band_map(start as f64 / count as f64, end as f64 / count as f64)
                } else {
                    band_map(b as f64 / bands as f64, (b + 1) as f64 / bands as f64)
                };
                let mut rng = stream_at(seed, start);
                let next = |rng: &mut ChaCha8Rng| unit_f64(rng.next_u64());
                if self.stratified {
                    let len = band.len();
                    let stride = golden_stride(len);
                    let mut cell =
                        (mix(seed ^ mix(b as u64 ^ 0x2545_f491_4f6c_dd1d)) % len as u64) as usize;
                    debug_assert_eq!(strata.row_len(b), len);
                    for slot in band.iter_mut() {
                        let j = [next(&mut rng), next(&mut rng)];
                        let x = (cell as f64 + j[0]) / len as f64;
                        let y = (start as f64 + j[1] * len as f64) / count as f64;
                        *slot = f([x.min(ONE_MINUS_EPSILON), y.min(ONE_MINUS_EPSILON)]);
                        cell += stride;
                        if cell >= len {
                            cell -= len;
                        }
                    }
                } else {
                    for slot in band.iter_mut() {
                        let u0 = next(&mut rng);
                        let u1 = (b as f64 + next(&mut rng)) / bands as f64;
                        *slot = f([u0, u1.min(ONE_MINUS_EPSILON)]);
                    }
                }
            });
    }

    /// `count` points of `dist` (in its frame).
    pub fn sample(&self, dist: &Distribution2D) -> Result<Vec<[f64; 2]>, TargetError> {
        let layout = self.layout()?;
        Ok(with_scratch(self.count, |mapped| {
            self.fill(layout, mapped, |lo, hi| {
                let band = dist.band(lo, hi);
                move |u| band.sample_point(u)
            });
            gather(layout, self.seed, mapped)
        }))
    }

    /// `count` points of `dist` with their densities.
    pub fn sample_with_pdf(
        &self,
        dist: &Distribution2D,
    ) -> Result<Vec<([f64; 2], f64)>, TargetError> {
        let layout = self.layout()?;
        let mut mapped = vec![([0.0; 2], 0.0); self.count];
        self.fill(layout, &mut mapped, |lo, hi| {
            let band = dist.band(lo, hi);
            move |u| band.sample(u)
        });
        Ok(gather(layout, self.seed, &mapped))
    }

    /// The same ξ through every frame of an animated target: `result[k][i]` is ξ_i pushed
    /// through `frames[k]`. The frames must share one size.
    pub fn sample_frames(
        &self,
        frames: &[Distribution2D],
    ) -> Result<Vec<Vec<[f64; 2]>>, TargetError> {
        check_frames(frames.iter().map(|d| (d.width(), d.height())))?;
        frames.iter().map(|d| self.sample(d)).collect()
    }
}

/// `mapped` (processing order) in output order: round `w` takes the w-th element of every
/// band that has one, the bands in a fresh seeded random order each round (a Fisher–Yates
/// shuffle of the round's bands, by decreasing length and then index, with its own
/// counter-based generator [`RoundRng`] keyed by the seed and the round), so rounds are put
/// in order in parallel and no pattern repeats from round to round.
fn gather<T: Send + Sync + Copy + Default>(layout: &Layout, seed: u64, mapped: &[T]) -> Vec<T> {
    let mut out = vec![T::default(); mapped.len()];
    let mut rounds = Vec::with_capacity(layout.rounds.len() - 1);
    let mut rest = out.as_mut_slice();
    for w in 0..layout.rounds.len() - 1 {
        let (round, tail) = rest.split_at_mut(layout.rounds[w + 1] - layout.rounds[w]);
        rounds.push((w, round));
        rest = tail;
    }
    rounds
        .into_par_iter()
        .for_each_init(Vec::new, |sigma, (w, round)| {
            round_order(layout, seed, w, sigma);
            for (slot, &b) in round.iter_mut().zip(sigma.iter()) {
                *slot = mapped[layout.starts[b as usize] + w];
            }
        });
    out
}

/// The bands of round `w` in their shuffled order, into `sigma`.
fn round_order(layout: &Layout, seed: u64, w: usize, sigma: &mut Vec<u32>) {
    let active = layout.rounds[w + 1] - layout.rounds[w];
    sigma.clear();
    sigma.extend_from_slice(&layout.by_len[..active]);
    let mut rng = RoundRng::new(seed, w as u64);
    for i in (1..active).rev() {
        sigma.swap(i, rng.below(i as u64 + 1) as usize);
    }
}

/// The 53-bit uniform of a u64's top bits, in [0, 1).
#[inline]
fn unit_f64(x: u64) -> f64 {
    (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The seeded stream 0 positioned at ξ number `index` (4 words per ξ).
fn stream_at(seed: u64, index: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_word_pos(4 * index as u128);
    rng
}

/// SplitMix64's finalizer: a cheap, well-mixed 64-bit hash.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The number of bands for `count` ξ: ⌊√count⌉, at least 1.
fn band_count(count: usize) -> usize {
    ((count as f64).sqrt().round() as usize).clamp(1, count.max(1))
}

/// Band starts of the i.i.d. draw: the multinomial counts of `count` uniforms (stream 2,
/// one u64 each, counted in parallel chunks) over `band_count(count)` equal bands.
fn iid_band_starts(count: usize, seed: u64) -> Vec<usize> {
    let bands = band_count(count);
    let per_chunk: Vec<Vec<u32>> = (0..count.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(2);
            rng.set_word_pos(2 * (c * CHUNK) as u128);
            let mut hist = vec![0u32; bands];
            for _ in c * CHUNK..((c + 1) * CHUNK).min(count) {
                let b = (unit_f64(rng.next_u64()) * bands as f64) as usize;
                hist[b.min(bands - 1)] += 1;
            }
            hist
        })
        .collect();
    let mut starts = vec![0usize; bands + 1];
    for hist in &per_chunk {
        for (b, &h) in hist.iter().enumerate() {
            starts[b + 1] += h as usize;
        }
    }
    for b in 0..bands {
        starts[b + 1] += starts[b];
    }
    starts
}

/// The integer nearest `0.618·len` (at least 1) that is coprime to `len`: a stride that visits
/// every residue mod `len` once, in a well-spread order.
fn golden_stride(len: usize) -> usize {
    fn gcd(a: usize, b: usize) -> usize {
        if b == 0 { a } else { gcd(b, a % b) }
    }
    let mut a = ((len as f64 * 0.618_033_988_749_895).round() as usize).max(1);
    while gcd(a, len) != 1 {
        a += 1;
    }
    a % len.max(1)
}

/// `buf` cut into one mutable slice per band, tagged with the band's index.
fn split_bands<'a, T>(buf: &'a mut [T], starts: &[usize]) -> Vec<(usize, &'a mut [T])> {
    let mut slices = Vec::with_capacity(starts.len() - 1);
    let mut rest = buf;
    for b in 0..starts.len() - 1 {
        let (band, tail) = rest.split_at_mut(starts[b + 1] - starts[b]);
        slices.push((b, band));
        rest = tail;
    }
    slices
}

/// The generator of one round's shuffle in [`gather`]: SplitMix64 from a key of the
/// seed and the round, with Lemire's unbiased bounded draws.
struct RoundRng(u64);

impl RoundRng {
    fn new(seed: u64, round: u64) -> Self {
        Self(mix(seed ^ mix(round ^ 0x6a09_e667_f3bc_c909)))
    }

    #[inline]
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix(self.0)
    }

    /// Uniform in `0..n` (`n ≥ 1`), exactly (Lemire 2019, rejection on the low word).
    #[inline]
    fn below(&mut self, n: u64) -> u64 {
        let mut m = u128::from(self.next_u64()) * u128::from(n);
        if (m as u64) < n {
            let threshold = n.wrapping_neg() % n;
            while (m as u64) < threshold {
                m = u128::from(self.next_u64()) * u128::from(n);
            }
        }
        (m >> 64) as u64
    }
}

/// A partition of [0, 1)² into exactly `n` cells of area 1/n: `rows` horizontal bands, the
/// first `n mod rows` with `q + 1` cells and the rest with `q = n / rows`, each band as tall
/// as its share of the cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Strata {
    n: usize,
    rows: usize,
    q: usize,
    extra: usize,
}

impl Strata {
    /// The partition for `n ≥ 1` cells (`n = 0` is treated as 1).
    pub fn new(n: usize) -> Self {
        let n = n.max(1);
        let rows = ((n as f64).sqrt().round() as usize).clamp(1, n);
        Self {
            n,
            rows,
            q: n / rows,
            extra: n % rows,
        }
    }

    /// The number of cells.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always false: a partition has at least one cell.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The number of bands.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Cells in band `r`.
    pub fn row_len(&self, r: usize) -> usize {
        self.q + usize::from(r < self.extra)
    }

    /// Index of the first cell of band `r` (so band `r` spans y ∈ [start/n, (start + len)/n)).
    pub fn row_start(&self, r: usize) -> usize {
        r * self.q + r.min(self.extra)
    }

    /// (band, column) of cell `k`.
    pub fn cell(&self, k: usize) -> (usize, usize) {
        let big = self.extra * (self.q + 1);
        if k < big {
            (k / (self.q + 1), k % (self.q + 1))
        } else {
            let r = self.extra + (k - big) / self.q;
            (r, k - self.row_start(r))
        }
    }

    /// The cell containing ξ (the inverse of [`Strata::jitter`] up to rounding at cell edges).
    pub fn locate(&self, u: [f64; 2]) -> usize {
        let t = (u[1] * self.n as f64).floor().max(0.0) as usize;
        // the band whose [start, start + len) contains t
        let big = self.extra * (self.q + 1);
        let r = if t < big {
            t / (self.q + 1)
        } else {
            (self.extra + (t - big) / self.q).min(self.rows - 1)
        };
        let len = self.row_len(r);
        let c = ((u[0] * len as f64).floor().max(0.0) as usize).min(len - 1);
        self.row_start(r) + c
    }

    /// The point of cell `k` at jitter `j` ∈ [0, 1)².
    pub fn jitter(&self, k: usize, j: [f64; 2]) -> [f64; 2] {
        let (r, c) = self.cell(k);
        let len = self.row_len(r);
        let x = (c as f64 + j[0]) / len as f64;
        let y = (self.row_start(r) as f64 + j[1] * len as f64) / self.n as f64;
        [x.min(ONE_MINUS_EPSILON), y.min(ONE_MINUS_EPSILON)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strata_cells_partition_the_square() {
        for n in [1usize, 2, 3, 5, 10, 17, 99, 1000, 1001] {
            let s = Strata::new(n);
            let total: usize = (0..s.rows()).map(|r| s.row_len(r)).sum();
            assert_eq!(total, n);
            for k in 0..n {
                let (r, c) = s.cell(k);
                assert_eq!(s.row_start(r) + c, k);
                assert_eq!(s.locate(s.jitter(k, [0.5, 0.5])), k, "n = {n}, k = {k}");
            }
        }
    }
}

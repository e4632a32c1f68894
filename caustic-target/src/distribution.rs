//! The 2D piecewise-constant distribution of a luminance image (pbrt's `Distribution2D`:
//! a marginal over rows, a conditional over the columns of each row), sampled by the inverse
//! CDF method with a continuous position inside the chosen pixel.

use crate::{LumaImage, TargetError};

/// The largest f64 below 1: ξ and in-pixel offsets are clamped to it so a sample never lands
/// on the far edge of its pixel (which belongs to the next pixel).
pub const ONE_MINUS_EPSILON: f64 = 1.0 - f64::EPSILON / 2.0;

/// Coordinates of sample points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Frame {
    /// Image pixels: x to the right in [0, width], y down in [0, height]; pixel (i, j) covers
    /// [i, i + 1) × [j, j + 1).
    Pixel,
    /// Centered, y up, the longer side spanning [−1, 1] (the default): `x = (px − w/2)·s`,
    /// `y = (h/2 − py)·s` with `s = 2 / max(w, h)`.
    #[default]
    Unit,
}

/// Index of the bin `i` with `cdf[i] ≤ u < cdf[i + 1]` for `u` in [0, 1): the last entry of
/// `cdf[..n]` not above `u`, which is never an empty (zero-mass) bin. The reference for
/// [`find_bin_guided`].
#[cfg(test)]
fn find_bin(cdf: &[f64], u: f64) -> usize {
    let n = cdf.len() - 1;
    cdf[..n].partition_point(|&c| c <= u).saturating_sub(1)
}

/// The guide table of a CDF with `g` cells (Chen & Asau's cutpoint method): entry `k` is
/// `find_bin(cdf, k · (1/g))`, and entry `g` is the last bin. (Where `u · g` rounds across a
/// cell edge the search's bracket check catches it, so no entry needs to be exact.)
fn guide_table(cdf: &[f64], g: usize, out: &mut [u32]) {
    let n = cdf.len() - 1;
    let mut i = 0;
    let step = 1.0 / g as f64;
    for (k, slot) in out[..g].iter_mut().enumerate() {
        let t = k as f64 * step;
        while i + 1 < n && cdf[i + 1] <= t {
            i += 1;
        }
        *slot = i as u32;
    }
    out[g] = (n - 1) as u32;
}

/// Entries after each CDF (∞, so never ≤ ξ): [`find_bin_guided`] reads a fixed window of
/// this many entries from its guide's bin without a bounds branch.
pub(crate) const PAD: usize = 8;

/// [`find_bin`] through a guide table, for a CDF followed by [`PAD`] entries of ∞. The
/// answer for `u` in cell `k` is at or after `guide[k]`, usually within a few bins, so the
/// search counts the entries ≤ `u` in a fixed window starting at `guide[k]` (no
/// data-dependent branch on the common path: samples overlap in the pipeline) and falls back
/// to a binary search when the window does not bracket `u` (a bracket wider than the window,
/// or `u · g` rounded across a cell edge), so the result is exactly `find_bin`'s.
#[inline(always)]
fn find_bin_guided(cdf: &[f64], guide: &[u32], u: f64) -> usize {
    let g = guide.len() - 1;
    let k = ((u * g as f64) as usize).min(g - 1);
    let lo = guide[k] as usize;
    let window: &[f64; PAD] = cdf[lo..lo + PAD].try_into().expect("PAD entries");
    let below = window.iter().map(|&c| usize::from(c <= u)).sum::<usize>();
    if below.wrapping_sub(1) < PAD - 1 {
        lo + below - 1
    } else {
        find_bin_slow(cdf, u)
    }
}

/// [`find_bin`] on a padded CDF: the rare fallback of [`find_bin_guided`].
#[cold]
#[inline(never)]
fn find_bin_slow(cdf: &[f64], u: f64) -> usize {
    let n = cdf.len() - 1 - PAD;
    cdf[..n].partition_point(|&c| c <= u).saturating_sub(1)
}

/// Guide cells per conditional row: one per pixel, so the [`PAD`]-entry window of
/// [`find_bin_guided`] brackets ξ in every pixel brighter than about a sixth of its row's
/// mean (the binary-search fallback is left for the rare samples in darker ones).
#[inline]
fn conditional_cells(width: usize) -> usize {
    width
}

/// ξ clamped into [0, 1); NaN counts as 0.
#[inline]
fn clamp_unit(u: f64) -> f64 {
    if u >= 0.0 {
        u.min(ONE_MINUS_EPSILON)
    } else {
        0.0
    }
}

/// The inverse-CDF distribution of a [`LumaImage`]: pixel (i, j) is chosen with probability
/// `L(i, j) / Σ L`, and the point is placed inside it by the continuous remap of ξ within the
/// chosen CDF bin (pbrt's `SampleContinuous`), so distinct ξ give distinct points and the
/// map ξ → point is invertible on the support ([`Distribution2D::invert`]).
///
/// `ξ[1]` picks the row (marginal), `ξ[0]` the column within it (conditional). Points are in
/// the [`Frame`] chosen with [`Distribution2D::frame`] (default [`Frame::Unit`]).
///
/// Searches go through guide tables (Chen & Asau's cutpoint method: one cell per row for the
/// marginal, one per pixel for each conditional) and give exactly the bins of a binary
/// search (unit-tested against one), in O(1) expected steps without data-dependent branches.
///
/// ```
/// use caustic_target::{Distribution2D, Frame, LumaImage};
/// // a 2×1 image: the right pixel is three times as bright
/// let img = LumaImage::new(2, 1, vec![1.0, 3.0]).unwrap();
/// let d = Distribution2D::new(&img).frame(Frame::Pixel);
/// let (p, pdf) = d.sample([0.5, 0.5]);
/// assert!(p[0] > 1.0 && (pdf - 0.75).abs() < 1e-12);
/// let u = d.invert(p).unwrap();
/// assert!((u[0] - 0.5).abs() < 1e-12 && (u[1] - 0.5).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Distribution2D {
    width: usize,
    height: usize,
    frame: Frame,
    /// The image values, row-major.
    func: Vec<f64>,
    /// Σ of all values.
    total: f64,
    /// Marginal CDF over rows, `height + 1` entries from 0 to 1.
    marginal: Vec<f64>,
    /// Conditional CDFs, `width + 1` entries per row (all zero for a black row).
    conditional: Vec<f64>,
    /// Guide table of the marginal, `height + 1` entries.
    marginal_guide: Vec<u32>,
    /// Guide tables of the conditionals, `cells + 1` entries per row (`cells` =
    /// [`conditional_cells`]`(width)`).
    conditional_guide: Vec<u32>,
}

impl Distribution2D {
    /// Builds the marginal and conditional CDFs of an image (O(width × height)).
    pub fn new(image: &LumaImage) -> Self {
        let (w, h) = (image.width(), image.height());
        let func = image.data().to_vec();
        let stride = w + 1 + PAD;
        let mut conditional = vec![f64::INFINITY; h * stride];
        let mut row_sums = vec![0.0; h];
        let g = conditional_cells(w);
        let mut conditional_guide = vec![0; h * (g + 1)];
        // rows in parallel: each row's CDF and guide depend on that row alone
        use rayon::prelude::*;
        func.par_chunks_exact(w)
            .zip(conditional.par_chunks_exact_mut(stride))
            .zip(conditional_guide.par_chunks_exact_mut(g + 1))
            .zip(row_sums.par_iter_mut())
            .with_min_len(16)
            .for_each(|(((row, cdf), guide), sum)| {
                let mut acc = 0.0;
                cdf[0] = 0.0;
                for (i, &v) in row.iter().enumerate() {
                    acc += v;
                    cdf[i + 1] = acc;
                }
                *sum = acc;
                if acc > 0.0 {
                    cdf[..=w].iter_mut().for_each(|c| *c /= acc);
                    cdf[w] = 1.0;
                }
                guide_table(&cdf[..=w], g, guide);
            });
        let mut marginal = vec![f64::INFINITY; h + 1 + PAD];
        marginal[0] = 0.0;
        let mut acc = 0.0;
        for (j, s) in row_sums.iter().enumerate() {
            acc += s;
            marginal[j + 1] = acc;
        }
        // LumaImage guarantees 0 < acc < ∞.
        marginal[..=h].iter_mut().for_each(|c| *c /= acc);
        marginal[h] = 1.0;
        let mut marginal_guide = vec![0; h + 1];
        guide_table(&marginal[..=h], h, &mut marginal_guide);
        Self {
            width: w,
            height: h,
            frame: Frame::default(),
            func,
            total: acc,
            marginal,
            conditional,
            marginal_guide,
            conditional_guide,
        }
    }

    /// One distribution per frame of an animated target; all frames must share one size.
    pub fn frames(images: &[LumaImage]) -> Result<Vec<Self>, TargetError> {
        check_frames(images.iter().map(|i| (i.width(), i.height())))?;
        use rayon::prelude::*;
        Ok(images.par_iter().map(Self::new).collect())
    }

    /// The coordinates of points given and returned (default [`Frame::Unit`]).
    pub fn frame(mut self, frame: Frame) -> Self {
        self.frame = frame;
        self
    }

    /// The frame in use.
    pub fn coordinate_frame(&self) -> Frame {
        self.frame
    }

    /// Width of the image in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height of the image in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Length of one pixel side in frame units.
    pub fn pixel_size(&self) -> f64 {
        match self.frame {
            Frame::Pixel => 1.0,
            Frame::Unit => 2.0 / self.width.max(self.height) as f64,
        }
    }

    /// The frame's bounding box of the image, `[[x_min, y_min], [x_max, y_max]]`.
    pub fn bounds(&self) -> [[f64; 2]; 2] {
        let (w, h) = (self.width as f64, self.height as f64);
        match self.frame {
            Frame::Pixel => [[0.0, 0.0], [w, h]],
            // bottom-left and top-right corners (y up)
            Frame::Unit => [self.to_frame([0.0, h]), self.to_frame([w, 0.0])],
        }
    }

    /// Pixel coordinates to the frame's.
    #[inline]
    pub fn to_frame(&self, p: [f64; 2]) -> [f64; 2] {
        match self.frame {
            Frame::Pixel => p,
            Frame::Unit => {
                let s = self.pixel_size();
                [
                    (p[0] - self.width as f64 / 2.0) * s,
                    (self.height as f64 / 2.0 - p[1]) * s,
                ]
            }
        }
    }

    /// The frame's coordinates to pixel coordinates.
    #[inline]
    pub fn to_pixel(&self, p: [f64; 2]) -> [f64; 2] {
        match self.frame {
            Frame::Pixel => p,
            Frame::Unit => {
                let inv = self.width.max(self.height) as f64 / 2.0;
                [
                    p[0] * inv + self.width as f64 / 2.0,
                    self.height as f64 / 2.0 - p[1] * inv,
                ]
            }
        }
    }

    /// Maps ξ ∈ [0, 1)² to a point and its density (per unit area of the frame).
    ///
    /// ξ outside [0, 1) is clamped into it and NaN counts as 0, so this never fails. The map
    /// is monotone in each coordinate and continuous inside each pixel.
    #[inline]
    pub fn sample(&self, u: [f64; 2]) -> ([f64; 2], f64) {
        let (p, (i, j)) = self.sample_pixel(u);
        (
            self.to_frame(p),
            self.density(self.func[j * self.width + i]),
        )
    }

    /// The point of [`Distribution2D::sample`] without its density (which costs a read of
    /// the image, so this is faster when the density is not needed).
    #[inline]
    pub fn sample_point(&self, u: [f64; 2]) -> [f64; 2] {
        self.to_frame(self.sample_pixel(u).0)
    }

    /// [`Distribution2D::sample`] in pixel coordinates, with the chosen pixel.
    #[inline]
    fn sample_pixel(&self, u: [f64; 2]) -> ([f64; 2], (usize, usize)) {
        let (u0, u1) = (clamp_unit(u[0]), clamp_unit(u[1]));
        let j = find_bin_guided(&self.marginal, &self.marginal_guide, u1);
        self.pixel_in_row(j, u0, u1)
    }

    /// The pixel-frame point of ξ = (u0, u1) (both in [0, 1)) whose row `j` is known.
    #[inline(always)]
    fn pixel_in_row(&self, j: usize, u0: f64, u1: f64) -> ([f64; 2], (usize, usize)) {
        let (m0, m1) = (self.marginal[j], self.marginal[j + 1]);
        let cdf = self.row(j);
        let g = conditional_cells(self.width) + 1;
        let i = find_bin_guided(cdf, &self.conditional_guide[j * g..(j + 1) * g], u0);
        let (c0, c1) = (cdf[i], cdf[i + 1]);
        // one packed division for both offsets
        let dv = ((u1 - m0) / (m1 - m0)).min(ONE_MINUS_EPSILON);
        let du = ((u0 - c0) / (c1 - c0)).min(ONE_MINUS_EPSILON);
        ([i as f64 + du, j as f64 + dv], (i, j))
    }

    /// A sampler for ξ whose `ξ[1]` lies in `[lo, hi]` (a band of the [`crate::Sampler`]):
    /// the rows such ξ can select are found once, so each sample's marginal search is a
    /// count over a few entries. Gives exactly [`Distribution2D::sample`]'s results for ξ in
    /// the band (unit-tested).
    pub(crate) fn band(&self, lo: f64, hi: f64) -> Band<'_> {
        let (lo, hi) = (clamp_unit(lo), clamp_unit(hi));
        let j0 = find_bin_guided(&self.marginal, &self.marginal_guide, lo);
        let j1 = find_bin_guided(&self.marginal, &self.marginal_guide, hi);
        let narrow = j1 - j0 < PAD;
        // a tall band is one of few samples (bands hold equal shares of ξ[1]): reading all
        // its rows ahead would cost more than its searches
        if narrow {
            self.warm_rows(j0, j1);
        }
        Band {
            d: self,
            j0,
            narrow,
            lo,
            hi,
        }
    }

    /// Reads rows `j0..=j1` of the conditional CDFs and guides once, one entry per cache
    /// line: independent loads that overlap, where a band's random-order searches would meet
    /// each line's first miss one at a time.
    fn warm_rows(&self, j0: usize, j1: usize) {
        let stride = self.width + 1 + PAD;
        let g = conditional_cells(self.width) + 1;
        let cdf = &self.conditional[j0 * stride..(j1 + 1) * stride];
        let guide = &self.conditional_guide[j0 * g..(j1 + 1) * g];
        let a = cdf.iter().step_by(8).fold(0.0, |a, &c| a + c);
        let b = guide.iter().step_by(16).fold(0u32, |a, &c| a ^ c);
        std::hint::black_box((a, b));
    }

    /// The conditional CDF of row `j` with its [`PAD`] entries of ∞.
    #[inline]
    fn row(&self, j: usize) -> &[f64] {
        let stride = self.width + 1 + PAD;
        &self.conditional[j * stride..(j + 1) * stride]
    }

    /// The density of a pixel value per unit area of the frame.
    #[inline]
    fn density(&self, value: f64) -> f64 {
        let s = self.pixel_size();
        value / self.total / (s * s)
    }

    /// The pixel containing a frame point, or `None` outside the image.
    fn pixel_of(&self, p: [f64; 2]) -> Option<(usize, usize, [f64; 2])> {
        let q = self.to_pixel(p);
        let inside =
            (0.0..self.width as f64).contains(&q[0]) && (0.0..self.height as f64).contains(&q[1]);
        inside.then(|| {
            let i = (q[0] as usize).min(self.width - 1);
            let j = (q[1] as usize).min(self.height - 1);
            (i, j, q)
        })
    }

    /// The density at a frame point (per unit area of the frame); 0 outside the image.
    pub fn pdf(&self, p: [f64; 2]) -> f64 {
        match self.pixel_of(p) {
            Some((i, j, _)) => self.density(self.func[j * self.width + i]),
            None => 0.0,
        }
    }

    /// The probability of pixel (i, j) (0 outside the image).
    pub fn pixel_probability(&self, i: usize, j: usize) -> f64 {
        if i < self.width && j < self.height {
            self.func[j * self.width + i] / self.total
        } else {
            0.0
        }
    }

    /// The ξ that [`Distribution2D::sample`] maps to `p`: the exact inverse on the support
    /// (up to rounding), an error where the density is zero or outside the image.
    pub fn invert(&self, p: [f64; 2]) -> Result<[f64; 2], TargetError> {
        let outside = TargetError::OutsideSupport { x: p[0], y: p[1] };
        let (i, j, q) = self.pixel_of(p).ok_or(outside.clone())?;
        if self.func[j * self.width + i] <= 0.0 {
            return Err(outside);
        }
        let (m0, m1) = (self.marginal[j], self.marginal[j + 1]);
        let u1 = m0 + (q[1] - j as f64) * (m1 - m0);
        let cdf = self.row(j);
        let (c0, c1) = (cdf[i], cdf[i + 1]);
        let u0 = c0 + (q[0] - i as f64) * (c1 - c0);
        Ok([u0.min(ONE_MINUS_EPSILON), u1.min(ONE_MINUS_EPSILON)])
    }
}

/// [`Distribution2D::band`]: the distribution for ξ with `ξ[1]` in `[lo, hi]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Band<'a> {
    d: &'a Distribution2D,
    /// The row of `lo`.
    j0: usize,
    /// Whether the rows of the band are `j0..j0 + PAD`, so the [`PAD`] marginal entries after
    /// `j0` bracket every `ξ[1]` of the band.
    narrow: bool,
    lo: f64,
    hi: f64,
}

impl Band<'_> {
    /// The row of `u1` ∈ `[lo, hi]`: `j0` plus the entries after it that are ≤ `u1` (entries
    /// past the band's last row exceed `hi`), or the full search for a tall band.
    #[inline(always)]
    fn row_of(&self, u1: f64) -> usize {
        debug_assert!(self.lo <= u1 && u1 <= self.hi, "{u1} outside the band");
        if self.narrow {
            let j0 = self.j0;
            let window: &[f64; PAD] = self.d.marginal[j0 + 1..j0 + 1 + PAD]
                .try_into()
                .expect("PAD entries");
            j0 + window.iter().map(|&c| usize::from(c <= u1)).sum::<usize>()
        } else {
            find_bin_guided(&self.d.marginal, &self.d.marginal_guide, u1)
        }
    }

    /// [`Distribution2D::sample_point`] of ξ in the band.
    #[inline(always)]
    pub(crate) fn sample_point(&self, u: [f64; 2]) -> [f64; 2] {
        let (u0, u1) = (clamp_unit(u[0]), clamp_unit(u[1]));
        let j = self.row_of(u1);
        self.d.to_frame(self.d.pixel_in_row(j, u0, u1).0)
    }

    /// [`Distribution2D::sample`] of ξ in the band.
    #[inline(always)]
    pub(crate) fn sample(&self, u: [f64; 2]) -> ([f64; 2], f64) {
        let (u0, u1) = (clamp_unit(u[0]), clamp_unit(u[1]));
        let j = self.row_of(u1);
        let (p, (i, j)) = self.d.pixel_in_row(j, u0, u1);
        (
            self.d.to_frame(p),
            self.d.density(self.d.func[j * self.d.width + i]),
        )
    }
}

pub(crate) fn check_frames(
    mut sizes: impl Iterator<Item = (usize, usize)>,
) -> Result<(), TargetError> {
    let (width, height) = sizes.next().ok_or(TargetError::NoFrames)?;
    for (k, (fw, fh)) in sizes.enumerate() {
        if (fw, fh) != (width, height) {
            return Err(TargetError::FrameSizeMismatch {
                index: k + 1,
                width,
                height,
                found_width: fw,
                found_height: fh,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn cdf_of(values: &[f64]) -> Vec<f64> {
        let mut c = vec![0.0];
        let mut acc = 0.0;
        for v in values {
            acc += v;
            c.push(acc);
        }
        c.iter_mut().for_each(|x| *x /= acc);
        *c.last_mut().unwrap() = 1.0;
        c
    }

    /// The guide table is what its doc says, entry for entry (the guided search corrects a
    /// wrong guide by its bracket check, so mutations of the table survived the search tests:
    /// they cost only time).
    #[test]
    fn guide_entries_are_the_bins_of_their_cell_starts() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for case in 0..100 {
            let n = 1 + case % 37;
            let values: Vec<f64> = (0..n)
                .map(|k| if k % 5 == 3 { 0.0 } else { rng.random::<f64>() })
                .collect();
            if values.iter().all(|&v| v == 0.0) {
                continue;
            }
            let cdf = cdf_of(&values);
            let g = 1 + case % 23;
            let mut out = vec![u32::MAX; g + 1];
            guide_table(&cdf, g, &mut out);
            for (k, &entry) in out[..g].iter().enumerate() {
                let want = find_bin(&cdf, k as f64 * (1.0 / g as f64));
                assert_eq!(entry as usize, want, "case {case}, entry {k} of {g}");
            }
            assert_eq!(out[g] as usize, n - 1, "case {case}");
        }
    }

    #[test]
    fn guided_search_equals_binary_search() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for case in 0..300 {
            let n: usize = 1 + case % 37;
            // zeros, equal values and values over 30 orders of magnitude
            let values: Vec<f64> = (0..n)
                .map(|_| match rng.random_range(0..4) {
                    0 => 0.0,
                    1 => 1.0,
                    _ => 10f64.powf(rng.random_range(-15.0..15.0)),
                })
                .collect();
            if values.iter().all(|&v| v == 0.0) {
                continue;
            }
            let cdf = cdf_of(&values);
            let mut padded = cdf.clone();
            padded.extend([f64::INFINITY; PAD]);
            for g in [1, 2, n.div_ceil(4), n, 3 * n + 1] {
                let mut guide = vec![0; g + 1];
                guide_table(&cdf, g, &mut guide);
                let mut us: Vec<f64> = (0..200).map(|_| rng.random_range(0.0..1.0)).collect();
                // the hard cases: CDF values, cell edges and their neighbors
                for &c in &cdf {
                    us.extend([c, c.next_down(), c.next_up()]);
                }
                for k in 0..=g {
                    let t = k as f64 / g as f64;
                    us.extend([t, t.next_down(), t.next_up()]);
                }
                for u in us.into_iter().filter(|u| (0.0..1.0).contains(u)) {
                    let (a, b) = (find_bin(&cdf, u), find_bin_guided(&padded, &guide, u));
                    assert_eq!(a, b, "case {case}, g = {g}, u = {u}");
                    assert!(cdf[a] <= u && u < cdf[a + 1], "empty or wrong bin");
                }
            }
        }
    }

    #[test]
    fn band_sampling_equals_the_reference_path() {
        // random images with black pixels and black rows, random bands of ξ[1] (thin ones
        // inside a row, tall ones over many rows), ξ at the band's edges and inside it
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for case in 0..60 {
            let (w, h) = (1 + case % 13, 1 + (case * 7) % 29);
            let img = LumaImage::from_fn(w, h, |_, y| {
                let black_row = y % 5 == 3;
                if black_row || rng.random_range(0..3) == 0 {
                    0.0
                } else {
                    10f64.powf(rng.random_range(-6.0..6.0))
                }
            });
            let Ok(img) = img else { continue };
            let d = Distribution2D::new(&img).frame(if case % 2 == 0 {
                Frame::Pixel
            } else {
                Frame::Unit
            });
            for bands in [1usize, 2, 3, 7, h, 4 * h + 1, 1000] {
                for b in 0..bands {
                    let (lo, hi) = (b as f64 / bands as f64, (b + 1) as f64 / bands as f64);
                    let band = d.band(lo, hi);
                    let hi = hi.min(ONE_MINUS_EPSILON);
                    let mut u1s: Vec<f64> = (0..20).map(|_| rng.random_range(lo..hi)).collect();
                    u1s.extend([lo, lo.next_up(), hi, hi.next_down()]);
                    u1s.extend(d.marginal.iter().copied().filter(|m| (lo..=hi).contains(m)));
                    for u1 in u1s.into_iter().filter(|u| (lo..=hi).contains(u)) {
                        let u = [rng.random_range(0.0..1.0), u1];
                        assert_eq!(band.sample(u), d.sample(u), "case {case}, {bands} bands");
                        assert_eq!(band.sample_point(u), d.sample_point(u));
                    }
                }
            }
        }
    }
}

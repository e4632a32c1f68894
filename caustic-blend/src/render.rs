//! 2D frames: photons splatted with a kernel into a linear RGB raster, tonemapped to sRGB,
//! written as PNG, and sequences as an animated GIF.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use caustic_target::linear_to_srgb;
use image::RgbImage;
use rayon::prelude::*;

use crate::{BlendError, Frame, Point};

/// The splat kernel (both normalized so a splat deposits exactly its flux, see
/// [`Splatter`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Kernel {
    /// `1 − d²/r²` inside radius r (default).
    #[default]
    Epanechnikov,
    /// `exp(−d²/(2σ²))` with σ = r/3, cut at r.
    Gaussian,
    /// A disk of radius r (the paper's κ = 1/(πr²), Eq. 5).
    Disk,
}

impl Kernel {
    #[inline]
    fn weight(self, d2: f64, r2: f64) -> f64 {
        if d2 >= r2 {
            return 0.0;
        }
        match self {
            Kernel::Epanechnikov => 1.0 - d2 / r2,
            Kernel::Gaussian => (-4.5 * d2 / r2).exp(),
            Kernel::Disk => 1.0,
        }
    }
}

/// A linear RGB raster (row 0 at the top), accumulated irradiance per pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    width: usize,
    height: usize,
    data: Vec<[f64; 3]>,
    /// How many frames were accumulated (the mean is `data / count`, paper Eq. 6).
    count: usize,
}

/// The largest width or height of a [`Raster`] and a [`Splatter`] (a 16384² raster already
/// takes 6.4 GB).
pub const MAX_RASTER_SIDE: usize = 16384;

impl Raster {
    /// A black raster.
    ///
    /// # Panics
    ///
    /// If a side exceeds [`MAX_RASTER_SIDE`] (without the cap `width · height` could wrap
    /// around and give a raster without pixels); [`Raster::try_new`] returns an error instead.
    pub fn new(width: usize, height: usize) -> Raster {
        match Raster::try_new(width, height) {
            Ok(r) => r,
            Err(e) => panic!("{e}"),
        }
    }

    /// A black raster, or a [`BlendError::BadParameter`] when a side exceeds
    /// [`MAX_RASTER_SIDE`].
    pub fn try_new(width: usize, height: usize) -> Result<Raster, BlendError> {
        if width > MAX_RASTER_SIDE || height > MAX_RASTER_SIDE {
            return Err(BlendError::BadParameter {
                name: "image size",
                value: width.max(height) as f64,
                expected: "width and height at most 16384",
            });
        }
        Ok(Raster {
            width,
            height,
            data: vec![[0.0; 3]; width * height],
            count: 0,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The pixels, row-major, summed over accumulated frames.
    pub fn data(&self) -> &[[f64; 3]] {
        &self.data
    }

    /// Frames accumulated.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The mean over accumulated frames of pixel (x, y), or a
    /// [`BlendError::IndexOutOfRange`] outside the raster.
    pub fn mean(&self, x: usize, y: usize) -> Result<[f64; 3], BlendError> {
        // each coordinate on its own: x = width would otherwise read pixel (0, y + 1)
        for (name, index, len) in [("pixel x", x, self.width), ("pixel y", y, self.height)] {
            if index >= len {
                return Err(BlendError::IndexOutOfRange { name, index, len });
            }
        }
        let c = self.count.max(1) as f64;
        let p = self.data[y * self.width + x];
        Ok([p[0] / c, p[1] / c, p[2] / c])
    }

    /// Σ over pixels and channels of the mean raster, per channel.
    pub fn total(&self) -> [f64; 3] {
        let c = self.count.max(1) as f64;
        let mut s = [0.0; 3];
        for p in &self.data {
            for (acc, v) in s.iter_mut().zip(p) {
                *acc += v;
            }
        }
        [s[0] / c, s[1] / c, s[2] / c]
    }
}

/// Splats a [`Frame`] into a [`Raster`] over a view box of the plane.
///
/// Each particle deposits its flux (RGB, or scalar × `tint` for grey photons) over the
/// pixels within `radius` pixels of it, weighted by the kernel and normalized by the
/// discrete sum of its weights, so a particle whose footprint lies inside the image adds
/// exactly its flux (when the footprint misses every pixel center, the whole flux goes to
/// the nearest pixel). Particles outside the view are dropped. Sequential, so the result
/// does not depend on the thread count.
///
/// Defaults: radius 1.5 px, Epanechnikov, tint (1, 0.85, 0.6) (warm light), view [−1, 1]².
///
/// ```
/// use caustic_blend::{Frame, Splatter};
/// let f = Frame {
///     t: 0.0,
///     positions: vec![[0.0, 0.0], [0.5, -0.25]],
///     flux: vec![1.0, 2.0],
///     source: vec![0, 1],
///     bijective: true,
///     ..Frame::default()
/// };
/// let r = Splatter::new(64, 64).radius(3.0).tint([1.0, 1.0, 1.0]).render(&f).unwrap();
/// assert!((r.total()[0] - 3.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Splatter {
    width: usize,
    height: usize,
    view: [[f64; 2]; 2],
    radius: f64,
    kernel: Kernel,
    tint: [f64; 3],
}

impl Splatter {
    /// A `width × height` image of the view [−1, 1]² with the defaults above.
    pub fn new(width: usize, height: usize) -> Splatter {
        Splatter {
            width,
            height,
            view: [[-1.0, -1.0], [1.0, 1.0]],
            radius: 1.5,
            kernel: Kernel::Epanechnikov,
            tint: [1.0, 0.85, 0.6],
        }
    }

    /// The plane box `[[x_min, y_min], [x_max, y_max]]` shown (y up). It is fitted into the
    /// image keeping its aspect ratio, centered.
    pub fn view(mut self, bounds: [[f64; 2]; 2]) -> Self {
        self.view = bounds;
        self
    }

    /// Kernel radius in pixels (> 0).
    pub fn radius(mut self, px: f64) -> Self {
        self.radius = px;
        self
    }

    /// Kernel shape.
    pub fn kernel(mut self, kernel: Kernel) -> Self {
        self.kernel = kernel;
        self
    }

    /// Colour of grey (scalar-flux) photons.
    pub fn tint(mut self, rgb: [f64; 3]) -> Self {
        self.tint = rgb;
        self
    }

    /// Image width.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Image height.
    pub fn height(&self) -> usize {
        self.height
    }

    pub(crate) fn check(&self) -> Result<(), BlendError> {
        if self.width == 0
            || self.height == 0
            || self.width > MAX_RASTER_SIDE
            || self.height > MAX_RASTER_SIDE
        {
            return Err(BlendError::BadParameter {
                name: "image size",
                value: (self.width.min(self.height)) as f64,
                expected: "width and height in 1..=16384",
            });
        }
        if !(self.radius.is_finite() && self.radius > 0.0 && self.radius <= 256.0) {
            return Err(BlendError::BadParameter {
                name: "radius",
                value: self.radius,
                expected: "a kernel radius in (0, 256] pixels",
            });
        }
        let [lo, hi] = self.view;
        if !(lo.iter().chain(&hi).all(|v| v.is_finite()) && hi[0] > lo[0] && hi[1] > lo[1]) {
            return Err(BlendError::BadParameter {
                name: "view",
                value: hi[0] - lo[0],
                expected: "a finite box with x_max > x_min and y_max > y_min",
            });
        }
        // a finite box can still map to no pixel: a tiny one (1e-320 wide) makes the scale ∞,
        // a huge one (±1.7e308) makes it 0 or its center ∞, and to_pixel then gives NaN for
        // every particle, which would be dropped without a word
        let (scale, origin) = self.mapping();
        if !(scale.is_finite() && scale > 0.0 && origin.iter().all(|v| v.is_finite())) {
            return Err(BlendError::BadParameter {
                name: "view",
                value: hi[0] - lo[0],
                expected: "a box whose pixels per unit and center are finite and non-zero",
            });
        }
        if !self.tint.iter().all(|v| v.is_finite() && *v >= 0.0) {
            return Err(BlendError::BadParameter {
                name: "tint",
                value: self.tint[0],
                expected: "finite non-negative channels",
            });
        }
        Ok(())
    }

    /// Pixels per plane unit and the plane point at pixel (0, 0)'s corner.
    fn mapping(&self) -> (f64, Point) {
        let [lo, hi] = self.view;
        let scale = (self.width as f64 / (hi[0] - lo[0])).min(self.height as f64 / (hi[1] - lo[1]));
        let cx = (lo[0] + hi[0]) / 2.0 - self.width as f64 / 2.0 / scale;
        let cy = (lo[1] + hi[1]) / 2.0 + self.height as f64 / 2.0 / scale;
        (scale, [cx, cy])
    }

    /// A plane point in pixel coordinates (x right, y down).
    pub fn to_pixel(&self, p: Point) -> Point {
        let (s, o) = self.mapping();
        [(p[0] - o[0]) * s, (o[1] - p[1]) * s]
    }

    /// Splat one frame into a new raster.
    pub fn render(&self, frame: &Frame) -> Result<Raster, BlendError> {
        // the size first: Raster::new must not see a side above the cap
        self.check()?;
        let mut r = Raster::new(self.width, self.height);
        self.accumulate(frame, &mut r)?;
        Ok(r)
    }

    /// Splat one frame into `raster` (of this size) and count it.
    pub fn accumulate(&self, frame: &Frame, raster: &mut Raster) -> Result<(), BlendError> {
        self.check()?;
        if (raster.width, raster.height) != (self.width, self.height) {
            return Err(BlendError::BadParameter {
                name: "raster size",
                value: raster.width as f64,
                expected: "the splatter's width and height",
            });
        }
        let n = frame.len();
        if frame.flux.len() != n {
            return Err(BlendError::LengthMismatch {
                what: crate::What::Frame,
                points: n,
                values: frame.flux.len(),
                name: "fluxes",
            });
        }
        if let Some(rgb) = &frame.rgb
            && rgb.len() != n
        {
            return Err(BlendError::LengthMismatch {
                what: crate::What::Frame,
                points: n,
                values: rgb.len(),
                name: "colours",
            });
        }
        let (r, r2) = (self.radius, self.radius * self.radius);
        let (w, h) = (self.width as isize, self.height as isize);
        let mut weights = Vec::new();
        for k in 0..n {
            let q = self.to_pixel(frame.positions[k]);
            if !(q[0].is_finite() && q[1].is_finite()) {
                continue;
            }
            let f = frame.flux[k];
            let c = match &frame.rgb {
                Some(rgb) => rgb[k],
                None => [f * self.tint[0], f * self.tint[1], f * self.tint[2]],
            };
            if c == [0.0; 3] {
                continue;
            }
            let (x0, x1) = ((q[0] - r).floor() as isize, (q[0] + r).ceil() as isize);
            let (y0, y1) = ((q[1] - r).floor() as isize, (q[1] + r).ceil() as isize);
            if x1 < 0 || y1 < 0 || x0 >= w || y0 >= h {
                continue;
            }
            weights.clear();
            let mut sum = 0.0;
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let (dx, dy) = (x as f64 + 0.5 - q[0], y as f64 + 0.5 - q[1]);
                    let wt = self.kernel.weight(dx * dx + dy * dy, r2);
                    if wt > 0.0 {
                        sum += wt;
                        weights.push((x, y, wt));
                    }
                }
            }
            if sum == 0.0 {
                let (x, y) = (q[0].floor() as isize, q[1].floor() as isize);
                weights.push((x, y, 1.0));
                sum = 1.0;
            }
            for &(x, y, wt) in &weights {
                if (0..w).contains(&x) && (0..h).contains(&y) {
                    let px = &mut raster.data[(y * w + x) as usize];
                    let s = wt / sum;
                    px[0] += c[0] * s;
                    px[1] += c[1] * s;
                    px[2] += c[2] * s;
                }
            }
        }
        raster.count += 1;
        Ok(())
    }
}

/// Tonemapping of a [`Raster`]: `1 − exp(−exposure · v)` per channel, then sRGB encoding.
///
/// Keep one exposure for every frame of an animation ([`Tonemap::auto`] on one reference
/// frame), or the frames flicker.
///
/// ```
/// use caustic_blend::{Raster, Tonemap};
/// let r = Raster::new(4, 4);
/// let img = Tonemap::new(1.0).to_rgb8(&r);
/// assert_eq!(img.get_pixel(0, 0).0, [0, 0, 0]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tonemap {
    exposure: f64,
}

impl Tonemap {
    /// A fixed exposure (finite, positive; a bad value tonemaps everything black).
    pub fn new(exposure: f64) -> Tonemap {
        Tonemap { exposure }
    }

    /// The exposure that maps the 99th percentile of the lit pixels' largest channel to 1.5
    /// (78% of white), or 1 for a black raster.
    pub fn auto(raster: &Raster) -> Tonemap {
        let c = raster.count.max(1) as f64;
        let mut lit: Vec<f64> = raster
            .data
            .iter()
            .map(|p| p[0].max(p[1]).max(p[2]) / c)
            .filter(|&v| v > 0.0)
            .collect();
        if lit.is_empty() {
            return Tonemap::new(1.0);
        }
        let k = ((lit.len() as f64 * 0.99) as usize).min(lit.len() - 1);
        let (_, v, _) = lit.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
        Tonemap::new(1.5 / *v)
    }

    /// The exposure.
    pub fn exposure(&self) -> f64 {
        self.exposure
    }

    /// The 8-bit sRGB image of the raster's mean.
    pub fn to_rgb8(&self, raster: &Raster) -> RgbImage {
        let e = if self.exposure.is_finite() && self.exposure > 0.0 {
            self.exposure / raster.count.max(1) as f64
        } else {
            0.0
        };
        let mut img = RgbImage::new(raster.width as u32, raster.height as u32);
        for (px, v) in img.pixels_mut().zip(&raster.data) {
            for (out, &c) in px.0.iter_mut().zip(v) {
                let l = 1.0 - (-e * c).exp();
                *out = (linear_to_srgb(l).clamp(0.0, 1.0) * 255.0).round() as u8;
            }
        }
        img
    }
}

/// Write a PNG (through a temporary file in the same folder, renamed when complete, so a
/// failed write leaves no partial file).
pub fn save_png(image: &RgbImage, path: impl AsRef<Path>) -> Result<(), BlendError> {
    let path = path.as_ref();
    atomic_write(path, |tmp| {
        image
            .save_with_format(tmp, image::ImageFormat::Png)
            .map_err(|e| e.to_string())
    })
}

/// Write an animated GIF that loops forever, `delay_ms` per frame (through a temporary file,
/// as [`save_png`]). Frames must share one size.
pub fn save_gif(
    frames: &[RgbImage],
    delay_ms: u32,
    path: impl AsRef<Path>,
) -> Result<(), BlendError> {
    let path = path.as_ref();
    let Some(first) = frames.first() else {
        return Err(BlendError::Empty(crate::What::Frame));
    };
    if let Some(k) = frames
        .iter()
        .position(|f| f.dimensions() != first.dimensions())
    {
        return Err(BlendError::BadParameter {
            name: "GIF frame",
            value: k as f64,
            expected: "frames of one size",
        });
    }
    let (w, h) = first.dimensions();
    let (Ok(w), Ok(h)) = (u16::try_from(w), u16::try_from(h)) else {
        return Err(BlendError::BadParameter {
            name: "GIF frame side",
            value: w.max(h) as f64,
            expected: "at most 65535 pixels (the GIF format's limit)",
        });
    };
    // Palette quantization (NeuQuant, gif's `speed` 10) is most of the work and a function of
    // each frame alone: quantize in parallel, then write in order. The frames carry what
    // image's `GifEncoder::new_with_speed(_, 10)` gave them (delay in 10 ms units, disposal
    // to background), so the file is the same, byte for byte.
    let quantized: Vec<gif::Frame<'static>> = frames
        .par_iter()
        .map(|f| {
            let mut rgba: Vec<u8> = f.pixels().flat_map(|p| [p[0], p[1], p[2], 255]).collect();
            let mut frame = gif::Frame::from_rgba_speed(w, h, &mut rgba, 10);
            frame.delay = u16::try_from(delay_ms / 10).unwrap_or(u16::MAX);
            frame.dispose = gif::DisposalMethod::Background;
            frame
        })
        .collect();
    atomic_write(path, |tmp| {
        let file = File::create(tmp).map_err(|e| e.to_string())?;
        let mut enc =
            gif::Encoder::new(BufWriter::new(file), w, h, &[]).map_err(|e| e.to_string())?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| e.to_string())?;
        for frame in &quantized {
            enc.write_frame(frame).map_err(|e| e.to_string())?;
        }
        // the trailer, then the buffer's flush, with their errors (dropping would hide them)
        enc.into_inner()
            .map_err(|e| e.to_string())?
            .into_inner()
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}

fn atomic_write(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), BlendError> {
    let fail = |message: String| BlendError::Write {
        path: path.to_path_buf(),
        message,
    };
    let name = path
        .file_name()
        .ok_or_else(|| fail("not a file name".into()))?
        .to_string_lossy()
        .into_owned();
    let tmp: PathBuf = path.with_file_name(format!(".{name}.partial"));
    let result = write(&tmp).and_then(|()| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(fail)
}

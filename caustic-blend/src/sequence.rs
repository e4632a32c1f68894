//! A blend rendered as a sequence of 2D frames: PNG and `.npy` per frame, an animated GIF,
//! metrics per frame (what `caustic blend` writes).

use std::path::{Path, PathBuf};

use image::RgbImage;
use rayon::prelude::*;

use crate::render::{save_gif, save_png};
use crate::{
    Blend, BlendError, BuildInfo, Frame, FrameMetrics, IterationInfo, Photons, Raster, Splatter,
    Tonemap,
};

/// `frames` times evenly spaced over [0, 1] (`frames` ≥ 2: t = 0 and t = 1 included).
///
/// ```
/// assert_eq!(caustic_blend::uniform_times(5).unwrap(), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
/// assert!(caustic_blend::uniform_times(1).is_err());
/// ```
pub fn uniform_times(frames: usize) -> Result<Vec<f64>, BlendError> {
    if frames < 2 {
        return Err(BlendError::BadParameter {
            name: "frames",
            value: frames as f64,
            expected: "at least 2 (t = 0 and t = 1)",
        });
    }
    let last = (frames - 1) as f64;
    Ok((0..frames).map(|k| k as f64 / last).collect())
}

/// Renders a blend at a list of times.
///
/// For each time, `iterations` iterations (indices 0, 1, …: fresh ξ each, the same photons)
/// are splatted into one raster and averaged (paper Eq. 6, with a fixed kernel). One
/// exposure serves all frames: the smallest [`Tonemap::auto`] exposure over the frames, so
/// no frame clips more than 1% of its lit pixels and the frames do not flicker.
///
/// Defaults: 1 iteration, 120 ms per GIF frame.
///
/// ```
/// use caustic_blend::{Animator, Blend, BlendParams, Photons, Splatter, Target, sources};
/// use caustic_target::{Canvas, Shape};
/// let src = sources::nephroid(800, 1);
/// let blend = Blend::new(&src, Target::luma(&Canvas::new(48, 48).shape(Shape::Heart).unwrap()),
///     BlendParams::new().subset(40)).unwrap();
/// let splat = Splatter::new(32, 32).view(blend.view_bounds());
/// let seq = Animator::new(splat).run(&blend, &src, &[0.0, 0.5, 1.0]).unwrap();
/// assert_eq!(seq.images.len(), 3);
/// assert!(seq.metrics[0].knn_preservation == 1.0 && seq.metrics[0].tearing == 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Animator {
    splatter: Splatter,
    iterations: usize,
    delay_ms: u32,
}

/// What [`Animator::run`] produced.
#[derive(Debug, Clone)]
pub struct Sequence {
    /// The frames of iteration 0, one per time.
    pub frames: Vec<Frame>,
    /// Their metrics (against iteration 0's photons).
    pub metrics: Vec<FrameMetrics>,
    /// The tonemapped images.
    pub images: Vec<RgbImage>,
    /// The exposure used for every image.
    pub exposure: f64,
    /// Iteration 0's timings.
    pub iteration: IterationInfo,
    /// The blend's build report.
    pub build: BuildInfo,
    /// GIF delay per frame, milliseconds.
    pub delay_ms: u32,
}

impl Animator {
    /// Splat with `splatter`, 1 iteration per frame, 120 ms per GIF frame.
    pub fn new(splatter: Splatter) -> Animator {
        Animator {
            splatter,
            iterations: 1,
            delay_ms: 120,
        }
    }

    /// Iterations averaged per frame (≥ 1).
    pub fn iterations(mut self, n: usize) -> Self {
        self.iterations = n;
        self
    }

    /// GIF delay per frame, milliseconds.
    pub fn delay_ms(mut self, ms: u32) -> Self {
        self.delay_ms = ms;
        self
    }

    /// Blend `photons` with `blend` at every time of `times` (each in [0, 1]).
    pub fn run(
        &self,
        blend: &Blend,
        photons: &Photons,
        times: &[f64],
    ) -> Result<Sequence, BlendError> {
        if self.iterations == 0 {
            return Err(BlendError::BadParameter {
                name: "iterations",
                value: 0.0,
                expected: "at least 1",
            });
        }
        if times.is_empty() {
            return Err(BlendError::BadParameter {
                name: "times",
                value: 0.0,
                expected: "at least one time",
            });
        }
        if let Some(&t) = times.iter().find(|t| !(0.0..=1.0).contains(*t)) {
            return Err(BlendError::BadTime(t));
        }
        let first = blend.iteration(photons, 0)?;
        // the size before the rasters: Raster::new must not see a side above the cap
        self.splatter.check()?;
        let mut rasters: Vec<Raster> = times
            .iter()
            .map(|_| Raster::new(self.splatter.width(), self.splatter.height()))
            .collect();
        let mut frames = Vec::with_capacity(times.len());
        let mut metrics = Vec::with_capacity(times.len());
        for (&t, r) in times.iter().zip(&mut rasters) {
            let f = first.at(t)?;
            self.splatter.accumulate(&f, r)?;
            metrics.push(first.metrics(&f)?);
            frames.push(f);
        }
        let mut scratch = Frame::default();
        for k in 1..self.iterations {
            let it = blend.iteration(photons, k as u64)?;
            for (&t, r) in times.iter().zip(&mut rasters) {
                it.at_into(t, &mut scratch)?;
                self.splatter.accumulate(&scratch, r)?;
            }
        }
        let exposure = rasters
            .iter()
            .map(|r| Tonemap::auto(r).exposure())
            .fold(f64::INFINITY, f64::min);
        let tm = Tonemap::new(exposure);
        let images = rasters.iter().map(|r| tm.to_rgb8(r)).collect();
        Ok(Sequence {
            frames,
            metrics,
            images,
            exposure,
            iteration: first.info().clone(),
            build: blend.info().clone(),
            delay_ms: self.delay_ms,
        })
    }
}

impl Sequence {
    /// Write `frame_000.png …`, `frame_000.npy …` (float64 (k, 4): x, y, flux, source index)
    /// and `animation.gif` into `dir` (created if missing); returns the paths written.
    pub fn write(&self, dir: impl AsRef<Path>) -> Result<Vec<PathBuf>, BlendError> {
        let dir = dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|e| BlendError::Write {
            path: dir.to_path_buf(),
            message: e.to_string(),
        })?;
        let names: Vec<[PathBuf; 2]> = (0..self.frames.len())
            .map(|k| {
                [
                    dir.join(format!("frame_{k:03}.png")),
                    dir.join(format!("frame_{k:03}.npy")),
                ]
            })
            .collect();
        let gif = dir.join("animation.gif");
        // Each file is a function of its frame alone: the frames are encoded in parallel, and
        // the GIF beside them. Every file is attempted; the error reported is the first in the
        // order they were once written in (frames, then the GIF).
        let (frames, animation) = rayon::join(
            || {
                self.images
                    .par_iter()
                    .zip(&self.frames)
                    .zip(&names)
                    .map(|((img, f), [png, npy])| {
                        save_png(img, png)?;
                        write_npy(npy, &f.rows()?)
                    })
                    .collect::<Vec<Result<(), BlendError>>>()
            },
            || save_gif(&self.images, self.delay_ms, &gif),
        );
        frames.into_iter().collect::<Result<(), BlendError>>()?;
        animation?;
        let mut out: Vec<PathBuf> = names.into_iter().flatten().collect();
        out.push(gif);
        Ok(out)
    }
}

/// Write rows as a float64 `.npy` of shape (k, 4) (little endian, C order), through a
/// temporary file renamed when complete.
pub fn write_npy(path: impl AsRef<Path>, rows: &[[f64; 4]]) -> Result<(), BlendError> {
    let path = path.as_ref();
    let bytes = npy_bytes(rows);
    let tmp = path.with_extension("npy.partial");
    let res = std::fs::write(&tmp, &bytes).and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(BlendError::Write {
            path: path.to_path_buf(),
            message: e.to_string(),
        });
    }
    Ok(())
}

/// The bytes of a version 1.0 `.npy` file holding `rows` as float64 (k, 4).
pub fn npy_bytes(rows: &[[f64; 4]]) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, 4), }}",
        rows.len()
    );
    // magic (6) + version (2) + length (2) + header + '\n' is a multiple of 64
    let total = 10 + header.len() + 1;
    header.push_str(&" ".repeat(total.div_ceil(64) * 64 - total));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + rows.len() * 32);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for r in rows {
        for v in r {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

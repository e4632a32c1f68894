//! Shared plumbing of the figure programs in `src/bin/` (each reproduces one 2D figure of
//! Günther et al., "Stylized Caustics", CGF 2016): the output folder, panel images with
//! captions, contact sheets, and metrics tables written as Markdown and JSON.
//!
//! ```
//! let img = caustic_examples::caption(&image::RgbImage::new(64, 32), "t = 0.5").unwrap();
//! assert_eq!(img.dimensions(), (64, 32 + caustic_examples::CAPTION_HEIGHT));
//! ```

use std::path::{Path, PathBuf};

pub mod heart;

use caustic_blend::{BlendError, Frame, Splatter, Tonemap, save_png};
use caustic_target::Canvas;
use image::{Rgb, RgbImage};

/// Height of the caption strip under each panel, pixels.
pub const CAPTION_HEIGHT: u32 = 22;

/// The output folder: the first command-line argument, or `target/figures/<name>/`; created.
pub fn out_dir(name: &str) -> Result<PathBuf, BlendError> {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/figures").join(name));
    std::fs::create_dir_all(&dir).map_err(|e| BlendError::Write {
        path: dir.clone(),
        message: e.to_string(),
    })?;
    Ok(dir)
}

/// `image` with a caption strip below it (white DejaVu Sans Bold on black).
pub fn caption(image: &RgbImage, text: &str) -> Result<RgbImage, BlendError> {
    let (w, h) = image.dimensions();
    let mut out = RgbImage::new(w, h + CAPTION_HEIGHT);
    image::imageops::replace(&mut out, image, 0, 0);
    if !text.trim().is_empty() {
        // draw the text on a strip as wide as it needs, then paste it centered
        let strip_w = (text.chars().count() as u32 * 11).clamp(16, w.max(16));
        let label = Canvas::new(strip_w as usize, CAPTION_HEIGHT as usize)
            .margin(0.15)
            .text(text)?;
        let x0 = (w.saturating_sub(strip_w)) / 2;
        for y in 0..CAPTION_HEIGHT {
            for x in 0..strip_w.min(w) {
                let v = label.get(x as usize, y as usize).unwrap_or(0.0);
                let c = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
                out.put_pixel(x0 + x, h + y, Rgb([c, c, c]));
            }
        }
    }
    Ok(out)
}

/// Panels side by side, `cols` per row, 4 px gaps (grey).
pub fn sheet(panels: &[RgbImage], cols: usize) -> RgbImage {
    let cols = cols.max(1);
    let (pw, ph) = panels.first().map_or((1, 1), |p| p.dimensions());
    let rows = panels.len().div_ceil(cols);
    let gap = 4;
    let mut out = RgbImage::from_pixel(
        cols as u32 * (pw + gap) - gap,
        (rows as u32 * (ph + gap)).saturating_sub(gap).max(1),
        Rgb([40, 40, 40]),
    );
    for (k, p) in panels.iter().enumerate() {
        let (c, r) = ((k % cols) as u32, (k / cols) as u32);
        image::imageops::replace(
            &mut out,
            p,
            (c * (pw + gap)) as i64,
            (r * (ph + gap)) as i64,
        );
    }
    out
}

/// Splat and tonemap one frame with a fixed exposure.
pub fn picture(splat: &Splatter, frame: &Frame, tonemap: Tonemap) -> Result<RgbImage, BlendError> {
    Ok(tonemap.to_rgb8(&splat.render(frame)?))
}

/// Save a PNG named `name` in `dir` and say so on stderr.
pub fn save(dir: &Path, name: &str, image: &RgbImage) -> Result<PathBuf, BlendError> {
    let p = dir.join(name);
    save_png(image, &p)?;
    eprintln!("wrote {}", p.display());
    Ok(p)
}

/// A metrics table: a header and rows of cells, written as Markdown and as JSON (an array of
/// objects keyed by the header).
#[derive(Debug, Clone, Default)]
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<serde_json::Value>>,
}

impl Table {
    /// A table with these columns.
    pub fn new(header: &[&str]) -> Table {
        Table {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Add a row (one value per column).
    pub fn row(&mut self, cells: Vec<serde_json::Value>) {
        self.rows.push(cells);
    }

    /// The rows.
    pub fn rows(&self) -> &[Vec<serde_json::Value>] {
        &self.rows
    }

    /// The Markdown text (numbers with 4 significant digits).
    pub fn markdown(&self) -> String {
        let fmt = |v: &serde_json::Value| match v {
            serde_json::Value::Number(n) => {
                let x = n.as_f64().unwrap_or(f64::NAN);
                if n.is_i64() || n.is_u64() {
                    format!("{x}")
                } else if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e5) {
                    format!("{x:.3e}")
                } else {
                    format!("{x:.4}")
                }
            }
            serde_json::Value::String(s) => s.clone(),
            other => other.to_string(),
        };
        let mut s = format!("| {} |\n", self.header.join(" | "));
        s += &format!("|{}\n", "---|".repeat(self.header.len()));
        for r in &self.rows {
            s += &format!(
                "| {} |\n",
                r.iter().map(fmt).collect::<Vec<_>>().join(" | ")
            );
        }
        s
    }

    /// Write `<stem>.md` and `<stem>.json` into `dir`, and print the Markdown on stdout.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<(), BlendError> {
        let md = self.markdown();
        println!("{md}");
        let objs: Vec<serde_json::Value> = self
            .rows
            .iter()
            .map(|r| {
                serde_json::Value::Object(
                    self.header.iter().cloned().zip(r.iter().cloned()).collect(),
                )
            })
            .collect();
        let write = |name: String, text: String| {
            let p = dir.join(name);
            std::fs::write(&p, text).map_err(|e| BlendError::Write {
                path: p.clone(),
                message: e.to_string(),
            })?;
            eprintln!("wrote {}", p.display());
            Ok::<(), BlendError>(())
        };
        write(format!("{stem}.md"), md)?;
        write(
            format!("{stem}.json"),
            serde_json::to_string_pretty(&objs).unwrap_or_default(),
        )
    }
}

/// A JSON number.
pub fn num(x: f64) -> serde_json::Value {
    serde_json::json!(x)
}

/// A JSON string.
pub fn text(s: impl Into<String>) -> serde_json::Value {
    serde_json::Value::String(s.into())
}

/// Frames of one blend over several iterations (fresh photon sets, as a renderer traces),
/// splatted and averaged per time, with each iteration's metrics.
#[derive(Debug, Clone)]
pub struct Run {
    /// One raster per time, accumulated over the iterations.
    pub rasters: Vec<caustic_blend::Raster>,
    /// `metrics[k][i]`: iteration k at time i.
    pub metrics: Vec<Vec<caustic_blend::FrameMetrics>>,
    /// Each iteration's report.
    pub infos: Vec<caustic_blend::IterationInfo>,
}

impl Run {
    /// Mean over iterations of one metric at time index `i`.
    pub fn mean(&self, i: usize, f: impl Fn(&caustic_blend::FrameMetrics) -> f64) -> f64 {
        self.metrics.iter().map(|m| f(&m[i])).sum::<f64>() / self.metrics.len() as f64
    }

    /// Standard deviation over iterations of one metric at time index `i`.
    pub fn sd(&self, i: usize, f: impl Fn(&caustic_blend::FrameMetrics) -> f64) -> f64 {
        let mu = self.mean(i, &f);
        let n = self.metrics.len() as f64;
        (self
            .metrics
            .iter()
            .map(|m| (f(&m[i]) - mu).powi(2))
            .sum::<f64>()
            / n.max(1.0))
        .sqrt()
    }
}

/// Run `blend` on each photon set (iteration k gets ξ number k) at every time.
pub fn run(
    blend: &caustic_blend::Blend,
    photon_sets: &[caustic_blend::Photons],
    times: &[f64],
    splat: &Splatter,
) -> Result<Run, BlendError> {
    let mut rasters: Vec<_> = times
        .iter()
        .map(|_| caustic_blend::Raster::new(splat.width(), splat.height()))
        .collect();
    let (mut metrics, mut infos) = (Vec::new(), Vec::new());
    for (k, photons) in photon_sets.iter().enumerate() {
        let it = blend.iteration(photons, k as u64)?;
        let mut row = Vec::new();
        for (&t, r) in times.iter().zip(&mut rasters) {
            let f = it.at(t)?;
            splat.accumulate(&f, r)?;
            row.push(it.metrics(&f)?);
        }
        metrics.push(row);
        infos.push(it.info().clone());
    }
    Ok(Run {
        rasters,
        metrics,
        infos,
    })
}

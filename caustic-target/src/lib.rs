//! # caustic-target
//!
//! Target irradiance distributions for stylized caustics (Günther et al., "Stylized Caustics:
//! Progressive Rendering of Animated Caustics", CGF 2016): **§7 "Selection of Target
//! Distribution"** (a gray-scale image or luminance, sampled by the inverse CDF method, with
//! frame-coherent samples for animated targets) and the **alignment** at the end of §4 (mean
//! shift, rotation, 3σ scale match, user affine, fit into [−1, 1]²), as DESIGN.md §2 states.
//!
//! | step | items |
//! |---|---|
//! | load PNG / JPEG / EXR into linear Rec. 709 luminance | [`LumaImage::load`], [`LoadOptions`], [`srgb_to_linear`] |
//! | draw shapes and text (tiny-skia, DejaVu Sans Bold glyph outlines) | [`Canvas`], [`Shape`] |
//! | 2D piecewise-constant distribution: `sample`, `pdf`, `invert` | [`Distribution2D`], [`Frame`] |
//! | seeded, stratified, frame-coherent ξ | [`Sampler`], [`Strata`] |
//! | alignment into the source frame and [−1, 1]² | [`Align`], [`Alignment`], [`Affine2`] |
//!
//! Every [`LumaImage`] is a usable target (non-empty, finite, non-negative, not all black);
//! every bad input is a [`TargetError`] naming the cause (and the file where there is one).
//! Sampling is deterministic for a seed, on any number of rayon threads.
//!
//! Memory is bounded up front: an image file may declare at most [`MAX_PIXELS`] pixels
//! (checked from its header, for PNG, JPEG and EXR alike, before any pixel is decoded; and
//! by [`LumaImage::from_fn`] before it allocates), and
//! one [`Sampler`] draws at most [`MAX_SAMPLES`] samples.
//!
//! ```
//! use caustic_target::{Align, Canvas, Distribution2D, Sampler, Shape};
//! // a drawn target, its distribution, and 2000 stratified samples in the unit frame
//! let star = Canvas::new(96, 96).shape(Shape::Star).unwrap();
//! let dist = Distribution2D::new(&star);
//! let b = Sampler::new(2000).seed(7).stratified(true).sample(&dist).unwrap();
//! assert!(b.iter().all(|&p| dist.pdf(p) > 0.0));
//! // sample and invert are inverse maps
//! let u = dist.invert(b[0]).unwrap();
//! let (p, _) = dist.sample(u);
//! assert!((p[0] - b[0][0]).abs() < 1e-9 && (p[1] - b[0][1]).abs() < 1e-9);
//! // align the samples with a source set: both end up in [−1, 1]²
//! let a: Vec<[f64; 2]> = (0..500).map(|i| { let t = i as f64 * 0.1; [5.0 + t.cos(), 3.0 + 0.5 * t.sin()] }).collect();
//! let al = Align::new().angle(0.2).align(&a, &b).unwrap();
//! assert!(al.source.iter().chain(&al.target).all(|p| p[0].abs() <= 1.0 && p[1].abs() <= 1.0));
//! ```

mod align;
mod distribution;
mod draw;
mod error;
mod luma;
mod sampler;

pub use align::{Affine2, Align, Alignment, Spread};
pub use distribution::{Distribution2D, Frame, ONE_MINUS_EPSILON};
pub use draw::{Canvas, DEJAVU_SANS_BOLD, MAX_CANVAS_SIDE, Shape};
pub use error::{Side, TargetError};
pub use luma::{
    Alpha, Encoding, LoadOptions, LumaImage, MAX_PIXELS, REC709, linear_to_srgb, srgb_to_linear,
};
pub use sampler::{MAX_SAMPLES, Sampler, Strata};

/// A point of the plane.
pub type Point = [f64; 2];

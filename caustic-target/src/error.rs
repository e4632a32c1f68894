//! Typed errors of the target layer.

use std::path::PathBuf;

use thiserror::Error;

/// Which of the two point sets an alignment error refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The source set A (the projected caustic).
    Source,
    /// The target set B (samples of the target distribution).
    Target,
}

impl std::fmt::Display for Side {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Side::Source => "source",
            Side::Target => "target",
        })
    }
}

/// `"path: "` when an error has a file behind it, `""` otherwise.
fn at(path: &Option<PathBuf>) -> String {
    match path {
        Some(p) => format!("{}: ", p.display()),
        None => String::new(),
    }
}

/// Everything that can go wrong when loading, drawing, sampling or aligning a target.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TargetError {
    /// The file could not be read at all.
    #[error("{}: cannot read the file: {message}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },
    /// The bytes are not a PNG, JPEG or OpenEXR image.
    #[error("{}not a PNG, JPEG or OpenEXR image (first bytes {magic:02x?})", at(.path))]
    UnknownFormat {
        /// The file, when there is one.
        path: Option<PathBuf>,
        /// Up to the first 8 bytes.
        magic: Vec<u8>,
    },
    /// The bytes look like a known format but do not decode (truncated, corrupt).
    #[error("{}cannot decode the {format} image: {message}", at(.path))]
    Decode {
        /// The file, when there is one.
        path: Option<PathBuf>,
        /// `"PNG"`, `"JPEG"` or `"OpenEXR"`.
        format: &'static str,
        /// The decoder's message.
        message: String,
    },
    /// The image decodes but has a layout we cannot turn into luminance.
    #[error("{}unsupported {format} image: {message}", at(.path))]
    Unsupported {
        /// The file, when there is one.
        path: Option<PathBuf>,
        /// `"PNG"`, `"JPEG"` or `"OpenEXR"`.
        format: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The header declares more pixels than [`crate::MAX_PIXELS`].
    #[error("{}the {format} header declares {width}×{height} pixels, more than the {max} supported", at(.path))]
    TooLarge {
        /// The file, when there is one.
        path: Option<PathBuf>,
        /// `"PNG"`, `"JPEG"` or `"OpenEXR"`.
        format: &'static str,
        /// Declared width in pixels.
        width: usize,
        /// Declared height in pixels.
        height: usize,
        /// The most pixels allowed ([`crate::MAX_PIXELS`]).
        max: usize,
    },
    /// An image constructor was asked for more pixels than [`crate::MAX_PIXELS`].
    #[error("a {width}×{height} image has more than the {max} pixels supported")]
    TooManyPixels {
        /// Width in pixels.
        width: usize,
        /// Height in pixels.
        height: usize,
        /// The most pixels allowed ([`crate::MAX_PIXELS`]).
        max: usize,
    },
    /// The image has no pixels.
    #[error("{}the image is {width}×{height}: it has no pixels", at(.path))]
    EmptyImage {
        /// The file, when there is one.
        path: Option<PathBuf>,
        /// Width in pixels.
        width: usize,
        /// Height in pixels.
        height: usize,
    },
    /// A pixel buffer's length does not match width × height.
    #[error("the pixel buffer has {len} values but a {width}×{height} image needs {}", .width.saturating_mul(*.height))]
    SizeMismatch {
        /// Width in pixels.
        width: usize,
        /// Height in pixels.
        height: usize,
        /// Length of the buffer given.
        len: usize,
    },
    /// A pixel is NaN or infinite.
    #[error("{}pixel ({x}, {y}) is {value:?}: luminance must be finite", at(.path))]
    NonFinite {
        /// The file, when there is one.
        path: Option<PathBuf>,
        /// Column (0 = left).
        x: usize,
        /// Row (0 = top).
        y: usize,
        /// The value found.
        value: f64,
    },
    /// A pixel is negative.
    #[error("{}pixel ({x}, {y}) is {value:?}: luminance must be non-negative", at(.path))]
    Negative {
        /// The file, when there is one.
        path: Option<PathBuf>,
        /// Column (0 = left).
        x: usize,
        /// Row (0 = top).
        y: usize,
        /// The value found.
        value: f64,
    },
    /// Every pixel is zero: there is no distribution to sample.
    #[error("{}every pixel is zero (black, or transparent: luminance is multiplied by alpha): such a target has no distribution to sample", at(.path))]
    AllZero {
        /// The file, when there is one.
        path: Option<PathBuf>,
    },
    /// The pixel values sum to infinity in f64.
    #[error("{}the pixel values sum to infinity: rescale the image", at(.path))]
    SumOverflow {
        /// The file, when there is one.
        path: Option<PathBuf>,
    },
    /// Writing an output image failed.
    #[error("{}: cannot write the image: {message}", .path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The encoder's or the operating system's message.
        message: String,
    },
    /// A shape name that [`crate::Shape`] does not know.
    #[error("unknown shape {name:?}: known shapes are heart, star, ring, disk, square")]
    UnknownShape {
        /// The name given.
        name: String,
    },
    /// A canvas that cannot be drawn on.
    #[error("a {width}×{height} canvas cannot be drawn on: both sides must be in 1..={max}")]
    BadCanvas {
        /// Width in pixels.
        width: usize,
        /// Height in pixels.
        height: usize,
        /// The largest side allowed.
        max: usize,
    },
    /// A drawing or alignment parameter that is NaN, infinite or out of range.
    #[error("{name} = {value} is invalid: {expected}")]
    BadParameter {
        /// The parameter's name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        expected: &'static str,
    },
    /// A polygon with fewer than three vertices or a non-finite vertex.
    #[error("polygon: {0}")]
    BadPolygon(String),
    /// The text is empty or has only whitespace, so nothing would be drawn.
    #[error("the text is empty or only whitespace: nothing to draw")]
    EmptyText,
    /// The text, scaled down to fit the canvas, is too small to cover any pixel.
    #[error(
        "the text ({chars} characters on {lines} line(s)) is too long for a {width}×{height} canvas: scaled to fit, it covers no pixel; use shorter text or a larger canvas"
    )]
    TextTooSmall {
        /// Characters in the text.
        chars: usize,
        /// Lines of the text.
        lines: usize,
        /// Canvas width in pixels.
        width: usize,
        /// Canvas height in pixels.
        height: usize,
    },
    /// The font has no glyph for a character of the text.
    #[error("the font has no glyph for {ch:?} (U+{:04X})", *.ch as u32)]
    MissingGlyph {
        /// The character.
        ch: char,
    },
    /// The font file does not parse.
    #[error("cannot parse the font: {0}")]
    Font(String),
    /// A sample count of zero.
    #[error("the sample count is 0: ask for at least one sample")]
    ZeroCount,
    /// More samples than one sampler draws ([`crate::MAX_SAMPLES`]).
    #[error(
        "{count} samples asked for, but one sampler draws at most {max} (32 bytes of memory each)"
    )]
    TooManySamples {
        /// The count asked for.
        count: usize,
        /// The largest count allowed.
        max: usize,
    },
    /// An animated target without frames.
    #[error("an animated target needs at least one frame")]
    NoFrames,
    /// The frames of an animated target differ in size.
    #[error(
        "frame {index} is {found_width}×{found_height} but frame 0 is {width}×{height}: the frames of an animated target must share one size"
    )]
    FrameSizeMismatch {
        /// The frame that differs.
        index: usize,
        /// Frame 0's width.
        width: usize,
        /// Frame 0's height.
        height: usize,
        /// This frame's width.
        found_width: usize,
        /// This frame's height.
        found_height: usize,
    },
    /// A point passed to `invert` lies where the density is zero or outside the image.
    #[error("point ({x:?}, {y:?}) lies outside the distribution's support")]
    OutsideSupport {
        /// x coordinate.
        x: f64,
        /// y coordinate.
        y: f64,
    },
    /// A point set has no points.
    #[error("the {0} point set is empty")]
    EmptyPoints(Side),
    /// A point coordinate is NaN or infinite.
    #[error("{side} point {index} has a non-finite coordinate ({x:?}, {y:?})")]
    NonFinitePoint {
        /// Which set.
        side: Side,
        /// Index of the point.
        index: usize,
        /// x coordinate.
        x: f64,
        /// y coordinate.
        y: f64,
    },
    /// All points of a set coincide, so its spread σ is zero and no scale matches it.
    #[error("all {0} points coincide: its spread σ is zero, so no scale can match 3σ intervals")]
    DegenerateSpread(Side),
    /// A finite point set whose spread σ is larger than `f64::MAX` (coordinates near ±1e308).
    #[error("the {0} points' spread σ exceeds the largest f64: rescale the points")]
    SpreadOverflow(Side),
    /// A user affine transform that is singular or not finite.
    #[error("the affine transform {0} is singular or not finite")]
    BadAffine(String),
}

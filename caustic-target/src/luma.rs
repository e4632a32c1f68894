//! Luminance images in linear light: validation, loading (PNG, JPEG, OpenEXR), sRGB transfer
//! functions and output (16-bit PNG, float EXR).

use std::io::Cursor;
use std::path::Path;

use image::{DynamicImage, ImageFormat};

use crate::TargetError;

/// The most pixels (width × height) an image file may declare: 2²⁹ = 536 870 912, about
/// 23 170². [`LumaImage::load`] and [`LumaImage::decode`] read the declared size from the
/// header of every format (PNG, JPEG, OpenEXR) and return [`TargetError::TooLarge`] above it,
/// before any pixel is allocated, so a header that claims more than the file holds cannot
/// exhaust memory. [`LumaImage::from_fn`] applies the same limit before it allocates
/// ([`TargetError::TooManyPixels`]). A loaded image holds 8 bytes per pixel (f64) and its
/// [`crate::Distribution2D`] about as much again, so the largest image needs roughly 9 GB;
/// a 20000 × 20000 image (4·10⁸ pixels) is within the limit.
pub const MAX_PIXELS: usize = 1 << 29;

/// The decoders' working memory for an image of [`MAX_PIXELS`] pixels: 16-bit RGBA, 8 bytes
/// a pixel (the `image` crate's default of 512 MiB would refuse legitimate large images).
const MAX_DECODE_BYTES: u64 = MAX_PIXELS as u64 * 8;

/// Rec. 709 / sRGB luminance weights for linear R, G, B.
pub const REC709: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// The sRGB electro-optical transfer function: an encoded value in [0, 1] to linear light.
///
/// ```
/// use caustic_target::srgb_to_linear;
/// assert!((srgb_to_linear(128.0 / 255.0) - 0.2158605).abs() < 1e-6);
/// ```
pub fn srgb_to_linear(v: f64) -> f64 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// The inverse of [`srgb_to_linear`]: linear light in [0, 1] to an encoded sRGB value.
pub fn linear_to_srgb(v: f64) -> f64 {
    if v <= 0.0031308 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// How 8- and 16-bit pixel values encode light. Float images (EXR) are always linear.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Encoding {
    /// Values are sRGB-encoded and are decoded with [`srgb_to_linear`] (the default: PNG and
    /// JPEG files almost always are).
    #[default]
    Srgb,
    /// Values are already linear: `v / 255` (or `v / 65535`) is the light.
    Linear,
}

/// What an alpha channel does to the luminance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Alpha {
    /// Luminance × alpha (the default): the image composited over black, so a transparent
    /// pixel emits no light. Alpha is linear coverage and is never sRGB-decoded.
    #[default]
    Multiply,
    /// Alpha is dropped; only the color channels count.
    Ignore,
}

/// Options for [`LumaImage::load`] and [`LumaImage::decode`].
///
/// Defaults: [`Encoding::Srgb`], [`Alpha::Multiply`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LoadOptions {
    encoding: Encoding,
    alpha: Alpha,
}

impl LoadOptions {
    /// The defaults: sRGB-encoded 8/16-bit values, luminance multiplied by alpha.
    pub fn new() -> Self {
        Self::default()
    }

    /// How 8/16-bit values encode light (default [`Encoding::Srgb`]; ignored for EXR).
    pub fn encoding(mut self, encoding: Encoding) -> Self {
        self.encoding = encoding;
        self
    }

    /// Shorthand for `encoding(Encoding::Linear)` when `linear` is true.
    pub fn linear(self, linear: bool) -> Self {
        self.encoding(if linear {
            Encoding::Linear
        } else {
            Encoding::Srgb
        })
    }

    /// What alpha does (default [`Alpha::Multiply`]).
    pub fn alpha(mut self, alpha: Alpha) -> Self {
        self.alpha = alpha;
        self
    }
}

/// A luminance image in linear light, row-major with row 0 at the top.
///
/// Every `LumaImage` is a usable target: at least one pixel, all values finite and
/// non-negative, a positive and finite sum. Constructors check this and return a
/// [`TargetError`] naming the first offending pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct LumaImage {
    width: usize,
    height: usize,
    data: Vec<f64>,
}

impl LumaImage {
    /// An image from a row-major buffer of `width × height` linear luminance values.
    ///
    /// ```
    /// use caustic_target::{LumaImage, TargetError};
    /// let img = LumaImage::new(2, 1, vec![0.0, 1.0]).unwrap();
    /// assert_eq!(img.get(1, 0), Some(1.0));
    /// assert!(matches!(LumaImage::new(2, 1, vec![0.0, 0.0]), Err(TargetError::AllZero { .. })));
    /// ```
    pub fn new(width: usize, height: usize, data: Vec<f64>) -> Result<Self, TargetError> {
        Self::checked(width, height, data, None)
    }

    /// An image whose pixel (x, y) is `f(x, y)` (x to the right, y down).
    ///
    /// Errors: a zero side; more than [`MAX_PIXELS`] pixels ([`TargetError::TooManyPixels`],
    /// before anything is allocated); the value checks of [`LumaImage::new`].
    pub fn from_fn(
        width: usize,
        height: usize,
        mut f: impl FnMut(usize, usize) -> f64,
    ) -> Result<Self, TargetError> {
        if width == 0 || height == 0 {
            return Err(TargetError::EmptyImage {
                path: None,
                width,
                height,
            });
        }
        // Checked before allocating: an overflowing or huge capacity would abort or panic.
        let n = width
            .checked_mul(height)
            .filter(|&n| n <= MAX_PIXELS)
            .ok_or(TargetError::TooManyPixels {
                width,
                height,
                max: MAX_PIXELS,
            })?;
        let mut data = Vec::with_capacity(n);
        for y in 0..height {
            for x in 0..width {
                data.push(f(x, y));
            }
        }
        Self::new(width, height, data)
    }

    pub(crate) fn checked(
        width: usize,
        height: usize,
        data: Vec<f64>,
        path: Option<&Path>,
    ) -> Result<Self, TargetError> {
        let path = || path.map(Path::to_path_buf);
        if width == 0 || height == 0 {
            return Err(TargetError::EmptyImage {
                path: path(),
                width,
                height,
            });
        }
        if width.checked_mul(height) != Some(data.len()) {
            return Err(TargetError::SizeMismatch {
                width,
                height,
                len: data.len(),
            });
        }
        let mut sum = 0.0;
        for (i, &v) in data.iter().enumerate() {
            let (x, y) = (i % width, i / width);
            if !v.is_finite() {
                return Err(TargetError::NonFinite {
                    path: path(),
                    x,
                    y,
                    value: v,
                });
            }
            if v < 0.0 {
                return Err(TargetError::Negative {
                    path: path(),
                    x,
                    y,
                    value: v,
                });
            }
            sum += v;
        }
        if sum == 0.0 {
            return Err(TargetError::AllZero { path: path() });
        }
        if !sum.is_finite() {
            return Err(TargetError::SumOverflow { path: path() });
        }
        Ok(Self {
            width,
            height,
            data,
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

    /// The row-major pixel values, row 0 at the top.
    pub fn data(&self) -> &[f64] {
        &self.data
    }

    /// The pixel values, consuming the image.
    pub fn into_data(self) -> Vec<f64> {
        self.data
    }

    /// Pixel (x, y), or `None` outside the image.
    pub fn get(&self, x: usize, y: usize) -> Option<f64> {
        (x < self.width && y < self.height).then(|| self.data[y * self.width + x])
    }

    /// The largest pixel value (positive for every valid image).
    pub fn max(&self) -> f64 {
        self.data.iter().copied().fold(0.0, f64::max)
    }

    /// The sum of all pixel values.
    pub fn sum(&self) -> f64 {
        self.data.iter().sum()
    }

    /// Loads a PNG, JPEG or OpenEXR file (recognized by its first bytes, not its name).
    ///
    /// 8/16-bit gray, gray+alpha, RGB and RGBA are converted to linear Rec. 709 luminance
    /// ([`REC709`]) after sRGB decoding (unless [`Encoding::Linear`]); alpha follows
    /// [`Alpha`]. EXR is read as linear: channels R, G, B (luminance by [`REC709`]), else Y,
    /// else a single channel of any name; A multiplies when present. An EXR whose only
    /// channel is A (an alpha mask) is read as white with coverage A, so the value is A
    /// itself (not A²); with [`Alpha::Ignore`] such a file has no color left and is
    /// [`TargetError::Unsupported`]. A declared size above [`MAX_PIXELS`] is
    /// [`TargetError::TooLarge`], found from the header before any pixel is read. Errors
    /// name the path.
    pub fn load(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Self, TargetError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| TargetError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        decode_impl(&bytes, options, Some(path))
    }

    /// Decodes an in-memory PNG, JPEG or OpenEXR image; see [`LumaImage::load`].
    pub fn decode(bytes: &[u8], options: &LoadOptions) -> Result<Self, TargetError> {
        decode_impl(bytes, options, None)
    }

    /// 16-bit gray sRGB-encoded pixels, scaled so the brightest pixel is white.
    pub fn to_srgb16(&self) -> Vec<u16> {
        let max = self.max();
        self.data
            .iter()
            .map(|&v| {
                (linear_to_srgb(v / max) * 65535.0)
                    .round()
                    .clamp(0.0, 65535.0) as u16
            })
            .collect()
    }

    /// Writes a 16-bit gray PNG, sRGB-encoded and scaled so the brightest pixel is white, so
    /// that [`LumaImage::load`] with the default options reads back the same distribution
    /// (up to 16-bit quantization).
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<(), TargetError> {
        let path = path.as_ref();
        let write_err = |message: String| TargetError::Write {
            path: path.to_path_buf(),
            message,
        };
        let (w, h) = dims_u32(self.width, self.height).ok_or_else(|| {
            write_err(format!(
                "{}×{} is too large for PNG",
                self.width, self.height
            ))
        })?;
        let buf = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(w, h, self.to_srgb16())
            .ok_or_else(|| write_err("pixel buffer size mismatch".into()))?;
        buf.save_with_format(path, ImageFormat::Png)
            .map_err(|e| write_err(e.to_string()))
    }

    /// Writes a single-channel (`Y`) 32-bit float OpenEXR file of the linear values.
    ///
    /// Values are rounded to f32; those below its smallest subnormal (~1.4e-45) become 0.
    /// A value above f32's range (~3.4e38), or an image whose every value would become 0, is
    /// a [`TargetError::Write`] before the file is created, since [`LumaImage::load`] could
    /// not read it back; rescale such an image first.
    pub fn save_exr(&self, path: impl AsRef<Path>) -> Result<(), TargetError> {
        use exr::prelude::*;
        let path = path.as_ref();
        let write_err = |message: String| TargetError::Write {
            path: path.to_path_buf(),
            message,
        };
        if let Some(i) = self.data.iter().position(|&v| !(v as f32).is_finite()) {
            return Err(write_err(format!(
                "pixel ({}, {}) is {:?}, above the 32-bit float range of OpenEXR (~3.4e38)",
                i % self.width,
                i / self.width,
                self.data[i]
            )));
        }
        if self.data.iter().all(|&v| v as f32 == 0.0) {
            return Err(write_err(format!(
                "every pixel is below the 32-bit float range of OpenEXR (the largest is {:?}): \
                 the file would be all black",
                self.max()
            )));
        }
        let (w, data) = (self.width, &self.data);
        let channels = SpecificChannels::build()
            .with_channel("Y")
            .with_pixel_fn(|pos: Vec2<usize>| (data[pos.y() * w + pos.x()] as f32,));
        Image::from_channels((self.width, self.height), channels)
            .write()
            .to_file(path)
            .map_err(|e| write_err(e.to_string()))
    }
}

fn dims_u32(w: usize, h: usize) -> Option<(u32, u32)> {
    Some((u32::try_from(w).ok()?, u32::try_from(h).ok()?))
}

const EXR_MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];
const PNG_MAGIC: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
const JPEG_MAGIC: [u8; 3] = [0xff, 0xd8, 0xff];

fn decode_impl(
    bytes: &[u8],
    options: &LoadOptions,
    path: Option<&Path>,
) -> Result<LumaImage, TargetError> {
    let owned = || path.map(Path::to_path_buf);
    if bytes.starts_with(&EXR_MAGIC) {
        return decode_exr(bytes, options, path);
    }
    let (format, name) = if bytes.starts_with(&PNG_MAGIC) {
        (ImageFormat::Png, "PNG")
    } else if bytes.starts_with(&JPEG_MAGIC) {
        (ImageFormat::Jpeg, "JPEG")
    } else {
        return Err(TargetError::UnknownFormat {
            path: owned(),
            magic: bytes.iter().take(8).copied().collect(),
        });
    };
    let decode_err = |e: image::ImageError| TargetError::Decode {
        path: owned(),
        format: name,
        message: e.to_string(),
    };
    let reader = || image::ImageReader::with_format(Cursor::new(bytes), format);
    // the declared size first, so that no pixel is allocated for an absurd header
    let (dw, dh) = reader().into_dimensions().map_err(decode_err)?;
    check_declared(dw as usize, dh as usize, name, path)?;
    let mut reader = reader();
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    reader.limits(limits);
    let img = reader.decode().map_err(decode_err)?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let data = dynamic_to_luma(&img, options).ok_or_else(|| TargetError::Unsupported {
        path: owned(),
        format: name,
        message: format!("pixel layout {:?} is not gray, RGB or RGBA", img.color()),
    })?;
    LumaImage::checked(w, h, data, path)
}

/// [`TargetError::TooLarge`] when a header declares more than [`MAX_PIXELS`] pixels.
fn check_declared(
    width: usize,
    height: usize,
    format: &'static str,
    path: Option<&Path>,
) -> Result<(), TargetError> {
    if width.checked_mul(height).is_none_or(|n| n > MAX_PIXELS) {
        return Err(TargetError::TooLarge {
            path: path.map(Path::to_path_buf),
            format,
            width,
            height,
            max: MAX_PIXELS,
        });
    }
    Ok(())
}

/// Luminance of one pixel from channel values already in linear light.
fn luma_of(rgb: [f64; 3]) -> f64 {
    REC709[0] * rgb[0] + REC709[1] * rgb[1] + REC709[2] * rgb[2]
}

fn dynamic_to_luma(img: &DynamicImage, options: &LoadOptions) -> Option<Vec<f64>> {
    let srgb = options.encoding == Encoding::Srgb;
    let use_alpha = options.alpha == Alpha::Multiply;
    // 8-bit: a table, since every pixel shares 256 possible values.
    let lut8: Vec<f64> = (0..256)
        .map(|v| {
            let v = f64::from(v) / 255.0;
            if srgb { srgb_to_linear(v) } else { v }
        })
        .collect();
    let dec16 = |v: u16| {
        let v = f64::from(v) / 65535.0;
        if srgb { srgb_to_linear(v) } else { v }
    };
    let a8 = |a: u8| if use_alpha { f64::from(a) / 255.0 } else { 1.0 };
    let a16 = |a: u16| {
        if use_alpha {
            f64::from(a) / 65535.0
        } else {
            1.0
        }
    };
    let af = |a: f32| if use_alpha { f64::from(a) } else { 1.0 };
    let l8 = |p: &[u8]| {
        luma_of([
            lut8[p[0] as usize],
            lut8[p[1] as usize],
            lut8[p[2] as usize],
        ])
    };
    let l16 = |p: &[u16]| luma_of([dec16(p[0]), dec16(p[1]), dec16(p[2])]);
    let lf = |p: &[f32]| luma_of([f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]);
    Some(match img {
        DynamicImage::ImageLuma8(b) => b.pixels().map(|p| lut8[p.0[0] as usize]).collect(),
        DynamicImage::ImageLumaA8(b) => b
            .pixels()
            .map(|p| lut8[p.0[0] as usize] * a8(p.0[1]))
            .collect(),
        DynamicImage::ImageRgb8(b) => b.pixels().map(|p| l8(&p.0)).collect(),
        DynamicImage::ImageRgba8(b) => b.pixels().map(|p| l8(&p.0) * a8(p.0[3])).collect(),
        DynamicImage::ImageLuma16(b) => b.pixels().map(|p| dec16(p.0[0])).collect(),
        DynamicImage::ImageLumaA16(b) => b.pixels().map(|p| dec16(p.0[0]) * a16(p.0[1])).collect(),
        DynamicImage::ImageRgb16(b) => b.pixels().map(|p| l16(&p.0)).collect(),
        DynamicImage::ImageRgba16(b) => b.pixels().map(|p| l16(&p.0) * a16(p.0[3])).collect(),
        // Float buffers are linear by convention, whatever `encoding` says.
        DynamicImage::ImageRgb32F(b) => b.pixels().map(|p| lf(&p.0)).collect(),
        DynamicImage::ImageRgba32F(b) => b.pixels().map(|p| lf(&p.0) * af(p.0[3])).collect(),
        _ => return None,
    })
}

fn decode_exr(
    bytes: &[u8],
    options: &LoadOptions,
    path: Option<&Path>,
) -> Result<LumaImage, TargetError> {
    use exr::prelude::*;
    let owned = || path.map(Path::to_path_buf);
    let unsupported = |message: String| TargetError::Unsupported {
        path: owned(),
        format: "OpenEXR",
        message,
    };
    let decode_err = |e: exr::error::Error| TargetError::Decode {
        path: owned(),
        format: "OpenEXR",
        message: e.to_string(),
    };
    // the headers alone first: a declared data window larger than the file holds must not
    // reach the pixel allocation
    let meta =
        exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false).map_err(decode_err)?;
    for header in meta.headers.iter() {
        check_declared(
            header.layer_size.width(),
            header.layer_size.height(),
            "OpenEXR",
            path,
        )?;
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(Cursor::new(bytes))
        .map_err(decode_err)?;
    let layer = &image.layer_data;
    let (w, h) = (layer.size.width(), layer.size.height());
    let n = w.saturating_mul(h);
    let channels = &layer.channel_data.list;
    let find = |name: &str| {
        channels
            .iter()
            .find(|c| c.name.to_string().eq_ignore_ascii_case(name))
    };
    let values = |c: &AnyChannel<FlatSamples>| -> std::result::Result<Vec<f64>, TargetError> {
        let v: Vec<f64> = c.sample_data.values_as_f32().map(f64::from).collect();
        if v.len() != n {
            return Err(unsupported(format!(
                "channel {} has {} samples for {}×{} pixels (subsampled channels are not supported)",
                c.name,
                v.len(),
                w,
                h
            )));
        }
        Ok(v)
    };
    let mut luma = match (find("R"), find("G"), find("B"), find("Y")) {
        (Some(r), Some(g), Some(b), _) => {
            let (r, g, b) = (values(r)?, values(g)?, values(b)?);
            (0..n).map(|i| luma_of([r[i], g[i], b[i]])).collect()
        }
        (_, _, _, Some(y)) => values(y)?,
        // an alpha mask alone: white with coverage A, so the light is A (multiplying by A
        // again below would square it)
        _ if channels.len() == 1 && find("A").is_some() => {
            if options.alpha == Alpha::Ignore {
                return Err(unsupported(
                    "the only channel is A (alpha), and alpha is ignored: no color channel to read"
                        .to_string(),
                ));
            }
            return LumaImage::checked(w, h, values(&channels[0])?, path);
        }
        _ if channels.len() == 1 => values(&channels[0])?,
        _ => {
            let names: Vec<String> = channels.iter().map(|c| c.name.to_string()).collect();
            return Err(unsupported(format!(
                "no R, G, B or Y channel (channels: {})",
                names.join(", ")
            )));
        }
    };
    if options.alpha == Alpha::Multiply
        && let Some(a) = find("A")
    {
        let a = values(a)?;
        luma.iter_mut().zip(&a).for_each(|(l, a)| *l *= a);
    }
    LumaImage::checked(w, h, luma, path)
}

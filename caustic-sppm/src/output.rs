//! Images: linear EXR, tonemapped PNG (exposure, then Reinhard on luminance, then the sRGB
//! curve), animated GIF. Files are written to a temporary name and renamed, so a failed
//! write never leaves a partial file.

use crate::error::SppmError;
use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, RgbaImage};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Largest width or height of an [`Image`] that [`Image::new`] makes and the writers accept:
/// the renderer's limit ([`crate::RenderOptions::validate`]).
pub const MAX_IMAGE_SIDE: usize = 16384;

/// A linear-RGB image (radiance), rows top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width × height` RGB pixels, row-major from the top-left.
    pub pixels: Vec<[f32; 3]>,
}

/// The tone curve applied before the sRGB encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ToneCurve {
    /// Reinhard on luminance: `L' = L / (1 + L)`, colour scaled by `L'/L` (keeps hue;
    /// highlights roll off instead of clipping).
    Reinhard,
    /// Plain clipping to [0, 1].
    Clamp,
}

/// How linear radiance becomes 8-bit sRGB: `rgb · 2^exposure`, the curve, clamping, the sRGB
/// transfer function. Default: exposure 0, Reinhard.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tonemap {
    /// Exposure in stops (the image is scaled by 2^exposure first).
    pub exposure: f64,
    /// The tone curve.
    pub curve: ToneCurve,
}

impl Default for Tonemap {
    fn default() -> Self {
        Tonemap {
            exposure: 0.0,
            curve: ToneCurve::Reinhard,
        }
    }
}

impl Tonemap {
    /// Exposure `stops` with the Reinhard curve.
    pub fn new(stops: f64) -> Tonemap {
        Tonemap {
            exposure: stops,
            curve: ToneCurve::Reinhard,
        }
    }

    /// One pixel to 8-bit sRGB.
    pub fn apply(&self, rgb: [f32; 3]) -> [u8; 3] {
        let s = 2f64.powf(self.exposure);
        // NaN (a NaN pixel, or 0 · ∞) maps to 0 by `max`
        let mut c = rgb.map(|v| (v as f64 * s).max(0.0));
        if c.iter().any(|v| v.is_infinite()) {
            // overexposed past f64 (a huge exposure, an infinite pixel): white, not black
            return [255; 3];
        }
        if self.curve == ToneCurve::Reinhard {
            let l = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
            if l > 0.0 {
                let k = 1.0 / (1.0 + l);
                c = c.map(|v| v * k);
            }
        }
        c.map(|v| {
            let v = v.clamp(0.0, 1.0);
            let e = if v <= 0.003_130_8 {
                12.92 * v
            } else {
                1.055 * v.powf(1.0 / 2.4) - 0.055
            };
            (e * 255.0 + 0.5) as u8
        })
    }
}

fn write_atomic(path: &Path, f: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), SppmError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // keep the extension last: encoders choose the format by it
    let tmp = path.with_file_name(format!(
        ".{name}.partial.{}",
        path.extension().and_then(|e| e.to_str()).unwrap_or("tmp")
    ));
    let out = f(&tmp).and_then(|_| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    if let Err(message) = out {
        let _ = std::fs::remove_file(&tmp);
        return Err(SppmError::Output {
            path: path.to_path_buf(),
            message,
        });
    }
    Ok(())
}

impl Image {
    /// A black image.
    ///
    /// Panics if `width` or `height` exceeds [`MAX_IMAGE_SIDE`] (`width × height` once
    /// wrapped around in release builds and gave an image without pixels).
    pub fn new(width: usize, height: usize) -> Image {
        assert!(
            width <= MAX_IMAGE_SIDE && height <= MAX_IMAGE_SIDE,
            "Image::new({width}, {height}): a side exceeds MAX_IMAGE_SIDE ({MAX_IMAGE_SIDE})"
        );
        Image {
            width,
            height,
            pixels: vec![[0.0; 3]; width * height],
        }
    }

    /// Why the public fields do not describe a writable image: a side of 0 or above
    /// [`MAX_IMAGE_SIDE`], or not `width × height` pixels (the encoders panicked on those,
    /// or wrote empty frames).
    fn shape_error(&self) -> Option<String> {
        let (w, h) = (self.width, self.height);
        if w == 0 || h == 0 {
            Some(format!("the image is {w}x{h}: nothing to write"))
        } else if w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
            Some(format!(
                "the image is {w}x{h}: a side exceeds {MAX_IMAGE_SIDE} pixels"
            ))
        } else if self.pixels.len() != w * h {
            Some(format!(
                "the image is {w}x{h} but has {} pixels, not {}",
                self.pixels.len(),
                w * h
            ))
        } else {
            None
        }
    }

    /// [`Image::shape_error`] as the writers' error.
    fn check_shape(&self, path: &Path) -> Result<(), SppmError> {
        match self.shape_error() {
            None => Ok(()),
            Some(message) => Err(SppmError::Output {
                path: path.to_path_buf(),
                message,
            }),
        }
    }

    /// The pixel at column `x`, row `y` (0 = top); panics outside the image.
    pub fn get(&self, x: usize, y: usize) -> [f32; 3] {
        self.pixels[y * self.width + x]
    }
    /// Mean over all pixels per channel.
    pub fn mean(&self) -> [f64; 3] {
        let mut s = [0.0; 3];
        for p in &self.pixels {
            for k in 0..3 {
                s[k] += p[k] as f64;
            }
        }
        s.map(|v| v / self.pixels.len().max(1) as f64)
    }
    /// 8-bit sRGB, 3 bytes a pixel.
    pub fn to_srgb8(&self, tonemap: &Tonemap) -> Vec<u8> {
        self.pixels.iter().flat_map(|p| tonemap.apply(*p)).collect()
    }
    /// Writes linear RGB as 32-bit float EXR (RLE-compressed 64×64 tiles, the exr crate's
    /// default, but in increasing order: its parallel compressor otherwise writes the tiles
    /// as they finish, so the same image gave different bytes from run to run).
    /// Errors ([`SppmError::Output`]): an image without pixels, a side above
    /// [`MAX_IMAGE_SIDE`], `pixels.len() != width × height`, I/O.
    pub fn write_exr(&self, path: impl AsRef<Path>) -> Result<(), SppmError> {
        use exr::prelude::*;
        self.check_shape(path.as_ref())?;
        let encoding = Encoding {
            line_order: LineOrder::Increasing,
            ..Encoding::FAST_LOSSLESS
        };
        let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
            let p = self.pixels[y * self.width + x];
            (p[0], p[1], p[2])
        });
        write_atomic(path.as_ref(), |tmp| {
            Image::from_encoded_channels((self.width, self.height), encoding, channels)
                .write()
                .to_file(tmp)
                .map_err(|e| e.to_string())
        })
    }
    /// Writes a tonemapped 8-bit sRGB PNG.
    /// Errors: a NaN exposure ([`SppmError::BadOption`]); the image's shape as for
    /// [`Image::write_exr`], and I/O ([`SppmError::Output`]).
    pub fn write_png(&self, path: impl AsRef<Path>, tonemap: &Tonemap) -> Result<(), SppmError> {
        check_exposure(tonemap)?;
        self.check_shape(path.as_ref())?;
        let buf = self.to_srgb8(tonemap);
        write_atomic(path.as_ref(), |tmp| {
            image::save_buffer_with_format(
                tmp,
                &buf,
                self.width as u32,
                self.height as u32,
                image::ColorType::Rgb8,
                image::ImageFormat::Png,
            )
            .map_err(|e| e.to_string())
        })
    }
}

/// A NaN exposure would turn every pixel black without a word.
fn check_exposure(tonemap: &Tonemap) -> Result<(), SppmError> {
    if tonemap.exposure.is_nan() {
        return Err(SppmError::BadOption {
            name: "exposure",
            reason: "must be a number of stops, not NaN".into(),
        });
    }
    Ok(())
}

/// Writes the frames as a looping animated GIF, `delay_ms` per frame, tonemapped like the
/// PNGs. Errors: a NaN exposure, no frames, a frame whose shape [`Image::write_exr`] would
/// refuse, frames of different sizes, I/O.
pub fn write_gif(
    frames: &[Image],
    path: impl AsRef<Path>,
    tonemap: &Tonemap,
    delay_ms: u32,
) -> Result<(), SppmError> {
    check_exposure(tonemap)?;
    let path = path.as_ref();
    let fail = |message: String| SppmError::Output {
        path: path.to_path_buf(),
        message,
    };
    let Some(first) = frames.first() else {
        return Err(fail("no frames to write".into()));
    };
    for (k, f) in frames.iter().enumerate() {
        if let Some(m) = f.shape_error() {
            return Err(fail(format!("frame {k}: {m}")));
        }
    }
    if frames
        .iter()
        .any(|f| f.width != first.width || f.height != first.height)
    {
        return Err(fail("frames differ in size".into()));
    }
    write_atomic(path, |tmp| {
        let file = std::fs::File::create(tmp).map_err(|e| e.to_string())?;
        let mut enc = GifEncoder::new_with_speed(std::io::BufWriter::new(file), 10);
        enc.set_repeat(Repeat::Infinite)
            .map_err(|e| e.to_string())?;
        let delay = Delay::from_numer_denom_ms(delay_ms, 1);
        for f in frames {
            let rgba: Vec<u8> = f
                .to_srgb8(tonemap)
                .chunks_exact(3)
                .flat_map(|c| [c[0], c[1], c[2], 255])
                .collect();
            // the shapes were checked above; an empty default frame here wrote a blank GIF
            let img = RgbaImage::from_raw(f.width as u32, f.height as u32, rgba)
                .ok_or("frame buffer does not match its size")?;
            enc.encode_frame(Frame::from_parts(img, 0, 0, delay))
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tonemap_curve() {
        let t = Tonemap::default();
        assert_eq!(t.apply([0.0; 3]), [0, 0, 0]);
        // L = 1 → 0.5 → sRGB 0.735 → 188
        assert_eq!(t.apply([1.0; 3]), [188; 3]);
        let c = Tonemap {
            exposure: 1.0,
            curve: ToneCurve::Clamp,
        };
        assert_eq!(c.apply([0.5, 2.0, -1.0]), [255, 255, 0]);
        assert_eq!(t.apply([f32::NAN, 0.0, 0.0]), [0, 0, 0]);
        // past f64's range: white, not black (it was black)
        assert_eq!(Tonemap::new(1e300).apply([0.5; 3]), [255; 3]);
        assert_eq!(t.apply([f32::INFINITY, 0.0, 0.0]), [255; 3]);
        assert_eq!(Tonemap::new(1e300).apply([0.0; 3]), [0; 3]);
    }

    /// A NaN exposure is an error, not a black image.
    #[test]
    fn nan_exposure_is_refused() {
        let img = Image {
            width: 1,
            height: 1,
            pixels: vec![[1.0; 3]],
        };
        let dir = std::env::temp_dir().join(format!("caustic-sppm-nan-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("x.png");
        let e = img.write_png(&png, &Tonemap::new(f64::NAN)).unwrap_err();
        assert!(
            matches!(
                e,
                SppmError::BadOption {
                    name: "exposure",
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(!png.exists());
        let gif = dir.join("x.gif");
        assert!(write_gif(&[img], &gif, &Tonemap::new(f64::NAN), 100).is_err());
        assert!(!gif.exists());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_same_image_is_written_as_the_same_exr_bytes() {
        // 99 tiles whose RLE work differs (noise beside flat areas): the parallel compressor
        // finishes them out of order, and the file must not show it
        let (w, h) = (704, 576);
        let mut img = Image::new(w, h);
        let mut s = 7u64;
        for (k, p) in img.pixels.iter_mut().enumerate() {
            if (k / w / 64 + k % w / 64) % 3 == 0 {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                *p = [(s % 1000) as f32 / 7.0, (s % 977) as f32, 0.5];
            }
        }
        let dir = std::env::temp_dir().join(format!("caustic-sppm-exr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let first = dir.join("first.exr");
        img.write_exr(&first).unwrap();
        let want = std::fs::read(&first).unwrap();
        for k in 0..6 {
            let again = dir.join(format!("again{k}.exr"));
            img.write_exr(&again).unwrap();
            assert!(std::fs::read(&again).unwrap() == want, "write {k} differs");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    /// An image whose public fields disagree, or without pixels, is refused by every writer
    /// with an error naming the file, and nothing is written: the PNG encoder panicked on a
    /// short buffer, the EXR writer indexed out of bounds, and the GIF writer wrote blank
    /// frames and returned Ok.
    #[test]
    fn inconsistent_or_empty_images_are_refused() {
        let dir = std::env::temp_dir().join(format!("caustic-sppm-shape-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let short = Image {
            width: 4,
            height: 4,
            pixels: vec![[1.0; 3]; 3],
        };
        let huge = Image {
            width: MAX_IMAGE_SIDE + 1,
            height: 1,
            pixels: vec![[0.0; 3]; MAX_IMAGE_SIDE + 1],
        };
        let cases = [
            (short, "the image is 4x4 but has 3 pixels, not 16"),
            (Image::new(0, 0), "the image is 0x0: nothing to write"),
            (Image::new(3, 0), "the image is 3x0: nothing to write"),
            (huge, "the image is 16385x1: a side exceeds 16384 pixels"),
        ];
        let t = Tonemap::default();
        for (img, want) in &cases {
            for name in ["x.png", "x.exr", "x.gif"] {
                let path = dir.join(name);
                let e = match name {
                    "x.png" => img.write_png(&path, &t),
                    "x.exr" => img.write_exr(&path),
                    _ => write_gif(std::slice::from_ref(img), &path, &t, 10),
                }
                .unwrap_err();
                assert!(matches!(e, SppmError::Output { .. }), "{e:?}");
                let msg = e.to_string();
                assert!(msg.contains(name) && msg.ends_with(want), "{msg}");
                assert!(!path.exists(), "{name}: {want}");
            }
        }
        // a bad second frame is named
        let bad = cases[0].0.clone();
        let e = write_gif(&[Image::new(4, 4), bad], dir.join("y.gif"), &t, 10).unwrap_err();
        assert!(
            e.to_string()
                .ends_with("frame 1: the image is 4x4 but has 3 pixels, not 16")
        );
        assert!(!dir.join("y.gif").exists());
        std::fs::remove_dir_all(&dir).ok();
    }

    /// `Image::new` refuses sides beyond the renderer's limit instead of wrapping
    /// `width × height` (2³³ × 2³¹ gave 0 pixels in release builds).
    #[test]
    #[should_panic(expected = "a side exceeds MAX_IMAGE_SIDE")]
    fn image_new_refuses_oversized_sides() {
        let _ = Image::new(1 << 33, 1 << 31);
    }

    #[test]
    fn files_round_trip() {
        let dir = std::env::temp_dir().join(format!("caustic-sppm-out-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut img = Image::new(4, 3);
        img.pixels[5] = [0.25, 1.5, 3.0];
        img.write_exr(dir.join("a.exr")).unwrap();
        let back = exr::prelude::read_first_rgba_layer_from_file(
            dir.join("a.exr"),
            |res, _| vec![[0f32; 3]; res.width() * res.height()],
            |px: &mut Vec<[f32; 3]>, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                px[pos.y() * 4 + pos.x()] = [r, g, b]
            },
        )
        .unwrap();
        assert_eq!(back.layer_data.channel_data.pixels, img.pixels);
        img.write_png(dir.join("a.png"), &Tonemap::default())
            .unwrap();
        let png = image::open(dir.join("a.png")).unwrap().to_rgb8();
        assert_eq!(
            png.get_pixel(1, 1).0,
            Tonemap::default().apply(img.pixels[5])
        );
        write_gif(
            &[img.clone(), Image::new(4, 3)],
            dir.join("a.gif"),
            &Tonemap::default(),
            100,
        )
        .unwrap();
        assert!(std::fs::metadata(dir.join("a.gif")).unwrap().len() > 20);
        assert!(write_gif(&[], dir.join("b.gif"), &Tonemap::default(), 100).is_err());
        assert!(
            write_gif(
                &[img.clone(), Image::new(2, 2)],
                dir.join("b.gif"),
                &Tonemap::default(),
                100
            )
            .is_err()
        );
        assert!(!dir.join("b.gif").exists());
        // an unwritable path: an error naming it, no file left behind
        let e = img
            .write_png(dir.join("missing-dir").join("c.png"), &Tonemap::default())
            .unwrap_err();
        assert!(e.to_string().contains("c.png"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

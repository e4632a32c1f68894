//! Images: linear EXR, tonemapped PNG (exposure, then Reinhard on luminance, then the sRGB
//! curve), animated GIF. Files are written to a temporary name and renamed, so a failed
//! write never leaves a partial file.

use crate::error::SppmError;
use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, RgbaImage};
use serde::{Deserialize, Serialize};
use std::path::Path;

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
    pub fn new(width: usize, height: usize) -> Image {
        Image {
            width,
            height,
            pixels: vec![[0.0; 3]; width * height],
        }
    }
    /// The pixel at column `x`, row `y` (0 = top).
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
    pub fn write_exr(&self, path: impl AsRef<Path>) -> Result<(), SppmError> {
        use exr::prelude::*;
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
    /// Errors: a NaN exposure ([`SppmError::BadOption`]), I/O.
    pub fn write_png(&self, path: impl AsRef<Path>, tonemap: &Tonemap) -> Result<(), SppmError> {
        check_exposure(tonemap)?;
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
/// PNGs. Errors: a NaN exposure, no frames, frames of different sizes, I/O.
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
        let gif_frames = frames.iter().map(|f| {
            let rgba: Vec<u8> = f
                .to_srgb8(tonemap)
                .chunks_exact(3)
                .flat_map(|c| [c[0], c[1], c[2], 255])
                .collect();
            let img =
                RgbaImage::from_raw(f.width as u32, f.height as u32, rgba).unwrap_or_default();
            Frame::from_parts(img, 0, 0, delay)
        });
        enc.encode_frames(gif_frames).map_err(|e| e.to_string())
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

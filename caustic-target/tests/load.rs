//! Loading PNG, JPEG and EXR into linear luminance, sRGB decoding, output round trips, and
//! every bad image input.

mod common;

use caustic_target::{
    Alpha, Encoding, LoadOptions, LumaImage, MAX_PIXELS, REC709, TargetError, linear_to_srgb,
    srgb_to_linear,
};
use common::temp_dir;
use image::{ImageBuffer, Luma, LumaA, Rgb, Rgba};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn srgb_decoding_matches_known_values() {
    // IEC 61966-2-1: the linear segment ends at 0.04045 ↔ 0.0031308.
    assert!(close(srgb_to_linear(0.04045), 0.04045 / 12.92, 1e-15));
    assert!(close(srgb_to_linear(0.04045), 0.0031308, 1e-7));
    assert!(close(srgb_to_linear(0.5), 0.214_041_140_482_232_55, 1e-12));
    assert!(close(
        srgb_to_linear(128.0 / 255.0),
        0.215_860_500_113_899_26,
        1e-12
    ));
    assert!(close(
        srgb_to_linear(188.0 / 255.0),
        0.502_886_458_032_568_7,
        1e-9
    ));
    assert_eq!(srgb_to_linear(0.0), 0.0);
    assert!(close(srgb_to_linear(1.0), 1.0, 1e-15));
    for k in 0..=1000 {
        let v = k as f64 / 1000.0;
        assert!(close(linear_to_srgb(srgb_to_linear(v)), v, 1e-12), "{v}");
    }
}

#[test]
fn png_8bit_gray_decodes_srgb_or_linear() {
    let dir = temp_dir("png8");
    let vals: Vec<u8> = vec![0, 10, 128, 255, 64, 200];
    let path = dir.join("g.png");
    ImageBuffer::<Luma<u8>, _>::from_raw(3, 2, vals.clone())
        .unwrap()
        .save(&path)
        .unwrap();
    let img = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    assert_eq!((img.width(), img.height()), (3, 2));
    for (got, &v) in img.data().iter().zip(&vals) {
        assert!(close(*got, srgb_to_linear(f64::from(v) / 255.0), 1e-15));
    }
    let lin = LoadOptions::new().encoding(Encoding::Linear);
    let img = LumaImage::load(&path, &lin).unwrap();
    for (got, &v) in img.data().iter().zip(&vals) {
        assert!(close(*got, f64::from(v) / 255.0, 1e-15));
    }
    assert_eq!(lin, LoadOptions::new().linear(true));
}

#[test]
fn png_8bit_rgb_and_rgba_give_rec709_luminance() {
    let dir = temp_dir("png8rgb");
    let px = [[255u8, 0, 0], [0, 255, 0], [0, 0, 255], [128, 64, 32]];
    let rgb: Vec<u8> = px.iter().flatten().copied().collect();
    let path = dir.join("c.png");
    ImageBuffer::<Rgb<u8>, _>::from_raw(2, 2, rgb)
        .unwrap()
        .save(&path)
        .unwrap();
    let img = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    assert!(close(img.data()[0], REC709[0], 1e-15));
    assert!(close(img.data()[1], REC709[1], 1e-15));
    assert!(close(img.data()[2], REC709[2], 1e-15));
    let want: f64 = (0..3)
        .map(|c| REC709[c] * srgb_to_linear(f64::from(px[3][c]) / 255.0))
        .sum();
    assert!(close(img.data()[3], want, 1e-15));

    // alpha multiplies linear luminance (composited over black); Ignore drops it
    let alphas = [255u8, 0, 51, 128];
    let rgba: Vec<u8> = px
        .iter()
        .zip(alphas)
        .flat_map(|(p, a)| [p[0], p[1], p[2], a])
        .collect();
    let path = dir.join("a.png");
    ImageBuffer::<Rgba<u8>, _>::from_raw(2, 2, rgba)
        .unwrap()
        .save(&path)
        .unwrap();
    let with = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    let without = LumaImage::load(&path, &LoadOptions::new().alpha(Alpha::Ignore)).unwrap();
    for (k, &alpha) in alphas.iter().enumerate() {
        let a = f64::from(alpha) / 255.0;
        assert!(close(with.data()[k], img.data()[k] * a, 1e-15), "{k}");
        assert!(close(without.data()[k], img.data()[k], 1e-15), "{k}");
    }
    // gray + alpha
    let path = dir.join("la.png");
    ImageBuffer::<LumaA<u8>, _>::from_raw(2, 1, vec![255, 102, 128, 255])
        .unwrap()
        .save(&path)
        .unwrap();
    let la = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    assert!(close(la.data()[0], 0.4, 1e-15));
    assert!(close(la.data()[1], srgb_to_linear(128.0 / 255.0), 1e-15));
}

#[test]
fn png_16bit_gray_rgb_and_alpha() {
    let dir = temp_dir("png16");
    let vals: Vec<u16> = vec![0, 1, 1000, 32768, 65535, 40000];
    let path = dir.join("g16.png");
    ImageBuffer::<Luma<u16>, _>::from_raw(3, 2, vals.clone())
        .unwrap()
        .save(&path)
        .unwrap();
    let img = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    for (got, &v) in img.data().iter().zip(&vals) {
        assert!(close(*got, srgb_to_linear(f64::from(v) / 65535.0), 1e-15));
    }
    let img = LumaImage::load(&path, &LoadOptions::new().linear(true)).unwrap();
    for (got, &v) in img.data().iter().zip(&vals) {
        assert!(close(*got, f64::from(v) / 65535.0, 1e-15));
    }

    let path = dir.join("c16.png");
    ImageBuffer::<Rgb<u16>, _>::from_raw(1, 1, vec![65535u16, 30000, 0])
        .unwrap()
        .save(&path)
        .unwrap();
    let img = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    let want = REC709[0] + REC709[1] * srgb_to_linear(30000.0 / 65535.0);
    assert!(close(img.data()[0], want, 1e-15));

    let path = dir.join("a16.png");
    ImageBuffer::<Rgba<u16>, _>::from_raw(1, 1, vec![65535u16, 65535, 65535, 16384])
        .unwrap()
        .save(&path)
        .unwrap();
    let img = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    assert!(close(img.data()[0], 16384.0 / 65535.0, 1e-12));

    let path = dir.join("la16.png");
    ImageBuffer::<LumaA<u16>, _>::from_raw(1, 1, vec![65535u16, 32768])
        .unwrap()
        .save(&path)
        .unwrap();
    let img = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    assert!(close(img.data()[0], 32768.0 / 65535.0, 1e-12));
}

#[test]
fn jpeg_gray_and_rgb_round_trip_within_compression_error() {
    use image::codecs::jpeg::JpegEncoder;
    let dir = temp_dir("jpeg");
    let (w, h) = (32u32, 16u32);
    let gray: Vec<u8> = (0..w * h).map(|i| (40 + (i % w) * 5) as u8).collect();
    let mut bytes = Vec::new();
    JpegEncoder::new_with_quality(&mut bytes, 100)
        .encode(&gray, w, h, image::ExtendedColorType::L8)
        .unwrap();
    let path = dir.join("g.jpg");
    std::fs::write(&path, &bytes).unwrap();
    let img = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    assert_eq!((img.width(), img.height()), (32, 16));
    for (got, &v) in img.data().iter().zip(&gray) {
        let enc = linear_to_srgb(*got) * 255.0;
        assert!((enc - f64::from(v)).abs() <= 3.0, "{enc} vs {v}");
    }
    // the same bytes decode from memory too
    assert_eq!(LumaImage::decode(&bytes, &LoadOptions::new()).unwrap(), img);

    let rgb: Vec<u8> = (0..w * h).flat_map(|_| [200u8, 100, 50]).collect();
    let mut bytes = Vec::new();
    JpegEncoder::new_with_quality(&mut bytes, 100)
        .encode(&rgb, w, h, image::ExtendedColorType::Rgb8)
        .unwrap();
    let img = LumaImage::decode(&bytes, &LoadOptions::new()).unwrap();
    let want: f64 = [200.0, 100.0, 50.0]
        .iter()
        .zip(REC709)
        .map(|(v, k)| k * srgb_to_linear(v / 255.0))
        .sum();
    for got in img.data() {
        assert!((got - want).abs() / want < 0.03, "{got} vs {want}");
    }
}

#[test]
fn exr_rgb_rgba_and_y_read_as_linear() {
    let dir = temp_dir("exr");
    let path = dir.join("rgb.exr");
    let f = |x: usize, y: usize| (x as f32 * 0.5, y as f32 * 2.0, 0.25f32 + x as f32);
    exr::prelude::write_rgb_file(&path, 4, 3, f).unwrap();
    let img = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    assert_eq!((img.width(), img.height()), (4, 3));
    for y in 0..3 {
        for x in 0..4 {
            let (r, g, b) = f(x, y);
            let want =
                REC709[0] * f64::from(r) + REC709[1] * f64::from(g) + REC709[2] * f64::from(b);
            assert!(close(img.get(x, y).unwrap(), want, 1e-6), "({x}, {y})");
        }
    }
    // EXR is linear whatever the encoding option says
    let lin = LumaImage::load(&path, &LoadOptions::new().linear(true)).unwrap();
    assert_eq!(lin, img);

    let path = dir.join("rgba.exr");
    exr::prelude::write_rgba_file(&path, 2, 1, |x, _| {
        (1.0f32, 1.0f32, 1.0f32, x as f32 * 0.5 + 0.25)
    })
    .unwrap();
    let img = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    assert!(close(img.data()[0], 0.25, 1e-6) && close(img.data()[1], 0.75, 1e-6));
    let img = LumaImage::load(&path, &LoadOptions::new().alpha(Alpha::Ignore)).unwrap();
    assert!(close(img.data()[0], 1.0, 1e-6) && close(img.data()[1], 1.0, 1e-6));

    // our own single-channel Y output reads back exactly (f32)
    let src = LumaImage::from_fn(5, 4, |x, y| (x * 3 + y) as f64 * 0.125 + 1e-3).unwrap();
    let path = dir.join("y.exr");
    src.save_exr(&path).unwrap();
    let back = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    for (a, b) in back.data().iter().zip(src.data()) {
        assert!(close(*a, *b, 1e-6));
    }
}

#[test]
fn png_output_round_trips_through_the_default_loader() {
    let dir = temp_dir("pngout");
    let src = LumaImage::from_fn(9, 7, |x, y| ((x + 2 * y) % 5) as f64 * 0.7).unwrap();
    let path = dir.join("out.png");
    src.save_png(&path).unwrap();
    let back = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    let max = src.max();
    for (a, b) in back.data().iter().zip(src.data()) {
        assert!(close(*a, b / max, 2e-5), "{a} vs {}", b / max);
    }
}

fn expect_err(r: Result<LumaImage, TargetError>) -> TargetError {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    }
}

#[test]
fn missing_file_is_io_error_naming_the_path() {
    let path = temp_dir("missing").join("nope.png");
    let e = expect_err(LumaImage::load(&path, &LoadOptions::new()));
    assert!(matches!(&e, TargetError::Io { path: p, .. } if *p == path));
    assert!(e.to_string().contains("nope.png"), "{e}");
}

#[test]
fn garbage_bytes_are_unknown_format() {
    let path = temp_dir("garbage").join("garbage.png");
    std::fs::write(&path, b"this is not an image at all").unwrap();
    let e = expect_err(LumaImage::load(&path, &LoadOptions::new()));
    assert!(matches!(&e, TargetError::UnknownFormat { path: Some(p), .. } if *p == path));
    assert!(e.to_string().contains("garbage.png"), "{e}");
    let e = expect_err(LumaImage::decode(&[], &LoadOptions::new()));
    assert!(matches!(e, TargetError::UnknownFormat { path: None, .. }));
}

#[test]
fn truncated_png_jpeg_and_exr_are_decode_errors() {
    let dir = temp_dir("trunc");
    let src = LumaImage::from_fn(40, 30, |x, y| (x * y) as f64 + 1.0).unwrap();
    let png = dir.join("t.png");
    src.save_png(&png).unwrap();
    let exr = dir.join("t.exr");
    src.save_exr(&exr).unwrap();
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new(&mut jpeg)
        .encode(&[128u8; 64 * 64], 64, 64, image::ExtendedColorType::L8)
        .unwrap();
    let jpg = dir.join("t.jpg");
    std::fs::write(&jpg, &jpeg).unwrap();
    for (path, format) in [(&png, "PNG"), (&exr, "OpenEXR"), (&jpg, "JPEG")] {
        let bytes = std::fs::read(path).unwrap();
        let cut = dir.join(format!(
            "cut-{}",
            path.file_name().unwrap().to_string_lossy()
        ));
        std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
        let e = expect_err(LumaImage::load(&cut, &LoadOptions::new()));
        match &e {
            TargetError::Decode {
                path: Some(p),
                format: f,
                ..
            } => {
                assert_eq!(p, &cut);
                assert_eq!(*f, format);
            }
            other => panic!("{format}: expected a decode error, got {other:?}"),
        }
        assert!(e.to_string().contains("cut-t."), "{e}");
    }
}

#[test]
fn all_black_png_is_all_zero_error() {
    let path = temp_dir("black").join("black.png");
    ImageBuffer::<Luma<u8>, _>::from_raw(4, 4, vec![0u8; 16])
        .unwrap()
        .save(&path)
        .unwrap();
    let e = expect_err(LumaImage::load(&path, &LoadOptions::new()));
    assert!(matches!(&e, TargetError::AllZero { path: Some(p) } if *p == path));
    assert!(e.to_string().contains("black.png"));
    // fully transparent white is black too under the alpha rule
    let path = path.with_file_name("clear.png");
    ImageBuffer::<Rgba<u8>, _>::from_raw(1, 1, vec![255u8, 255, 255, 0])
        .unwrap()
        .save(&path)
        .unwrap();
    let e = expect_err(LumaImage::load(&path, &LoadOptions::new()));
    assert!(matches!(e, TargetError::AllZero { .. }));
}

#[test]
fn exr_with_nan_inf_or_negative_values_is_rejected_with_the_pixel() {
    let dir = temp_dir("exrbad");
    let path = dir.join("nan.exr");
    exr::prelude::write_rgb_file(&path, 3, 2, |x, y| {
        if (x, y) == (2, 1) {
            (f32::NAN, 0.0, 0.0)
        } else {
            (1.0f32, 1.0, 1.0)
        }
    })
    .unwrap();
    let e = expect_err(LumaImage::load(&path, &LoadOptions::new()));
    assert!(
        matches!(
            &e,
            TargetError::NonFinite {
                path: Some(_),
                x: 2,
                y: 1,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("nan.exr"));

    let path = dir.join("inf.exr");
    exr::prelude::write_rgb_file(&path, 2, 2, |x, _| {
        (if x == 1 { f32::INFINITY } else { 1.0 }, 0.0f32, 0.0f32)
    })
    .unwrap();
    let e = expect_err(LumaImage::load(&path, &LoadOptions::new()));
    assert!(
        matches!(e, TargetError::NonFinite { x: 1, y: 0, .. }),
        "{e:?}"
    );

    let path = dir.join("neg.exr");
    exr::prelude::write_rgb_file(&path, 2, 2, |x, y| {
        if (x, y) == (0, 1) {
            (-1.0f32, -1.0, -1.0)
        } else {
            (1.0f32, 1.0, 1.0)
        }
    })
    .unwrap();
    let e = expect_err(LumaImage::load(&path, &LoadOptions::new()));
    assert!(
        matches!(
            &e,
            TargetError::Negative {
                path: Some(_),
                x: 0,
                y: 1,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("neg.exr"));
}

#[test]
fn exr_without_usable_channels_is_unsupported() {
    use exr::prelude::*;
    let path = temp_dir("exrch").join("zw.exr");
    let channels = SpecificChannels::build()
        .with_channel("Z")
        .with_channel("W")
        .with_pixel_fn(|_p: Vec2<usize>| (1.0f32, 2.0f32));
    Image::from_channels((2, 2), channels)
        .write()
        .to_file(&path)
        .unwrap();
    let e = expect_err(LumaImage::load(&path, &LoadOptions::new()));
    assert!(
        matches!(
            &e,
            TargetError::Unsupported {
                format: "OpenEXR",
                ..
            }
        ),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("zw.exr") && msg.contains('Z') && msg.contains('W'),
        "{msg}"
    );
}

#[test]
fn constructor_rejects_every_bad_buffer() {
    assert!(matches!(
        LumaImage::new(0, 3, vec![]),
        Err(TargetError::EmptyImage {
            width: 0,
            height: 3,
            path: None
        })
    ));
    assert!(matches!(
        LumaImage::from_fn(3, 0, |_, _| 1.0),
        Err(TargetError::EmptyImage { .. })
    ));
    assert!(matches!(
        LumaImage::new(2, 2, vec![1.0; 3]),
        Err(TargetError::SizeMismatch {
            width: 2,
            height: 2,
            len: 3
        })
    ));
    assert!(matches!(
        LumaImage::new(2, 1, vec![1.0, f64::NAN]),
        Err(TargetError::NonFinite { x: 1, y: 0, .. })
    ));
    assert!(matches!(
        LumaImage::new(1, 2, vec![1.0, f64::NEG_INFINITY]),
        Err(TargetError::NonFinite { x: 0, y: 1, .. })
    ));
    assert!(matches!(
        LumaImage::new(2, 1, vec![1.0, -0.5]),
        Err(TargetError::Negative { x: 1, y: 0, .. })
    ));
    assert!(matches!(
        LumaImage::new(2, 1, vec![0.0, 0.0]),
        Err(TargetError::AllZero { path: None })
    ));
    assert!(matches!(
        LumaImage::new(2, 1, vec![f64::MAX, f64::MAX]),
        Err(TargetError::SumOverflow { .. })
    ));
    // -0.0 is zero, not negative
    assert!(LumaImage::new(2, 1, vec![-0.0, 1.0]).is_ok());
}

// `from_fn` used to allocate width × height values unchecked: a "capacity overflow" panic
// (or an abort) instead of an error.
#[test]
fn from_fn_rejects_more_than_max_pixels_before_allocating() {
    for (w, h) in [
        (1 << 61, 1),
        (usize::MAX, usize::MAX),
        (MAX_PIXELS + 1, 1),
        (1 << 15, 1 << 15),
    ] {
        let mut calls = 0;
        let r = LumaImage::from_fn(w, h, |_, _| {
            calls += 1;
            1.0
        });
        assert_eq!(
            r,
            Err(TargetError::TooManyPixels {
                width: w,
                height: h,
                max: MAX_PIXELS
            })
        );
        assert_eq!(calls, 0);
    }
}

// Values outside f32 used to be written as ∞ or 0, giving a file that `load` refuses.
#[test]
fn exr_output_refuses_values_outside_f32_without_writing() {
    let dir = temp_dir("exrrange");
    for (name, data) in [
        ("big", vec![1e300, 1.0]),
        ("tiny", vec![1e-50, 2e-50]),
        ("edge", vec![f64::from(f32::MAX) * 1.0000001, 0.0]),
    ] {
        let img = LumaImage::new(2, 1, data).unwrap();
        let path = dir.join(format!("{name}.exr"));
        let err = img.save_exr(&path).unwrap_err();
        assert!(matches!(err, TargetError::Write { .. }), "{name}: {err}");
        assert!(!path.exists(), "{name}: a file was written");
    }
    // The extremes that do fit read back (a value below f32's range alone becomes 0).
    let img = LumaImage::new(3, 1, vec![f64::from(f32::MAX), 1e-40, 1e-50]).unwrap();
    let path = dir.join("fits.exr");
    img.save_exr(&path).unwrap();
    let back = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    assert_eq!(
        back.data(),
        [f64::from(f32::MAX), f64::from(1e-40f32), 0.0].as_slice()
    );
}

#[test]
fn write_to_a_missing_folder_is_write_error() {
    let img = LumaImage::new(1, 1, vec![1.0]).unwrap();
    let path = temp_dir("wr").join("no/such/dir/x.png");
    assert!(matches!(
        img.save_png(&path),
        Err(TargetError::Write { .. })
    ));
    assert!(matches!(
        img.save_exr(path.with_extension("exr")),
        Err(TargetError::Write { .. })
    ));
}

/// An uncompressed scan-line EXR of float channels, written byte by byte (the layout of
/// /tmp/cli-audit/make_inputs.py), with a data window that may declare more than it holds.
/// `pixels[y][x][c]` is channel `names[c]`; the names must be sorted.
fn raw_exr(pixels: &[Vec<Vec<f32>>], names: &[&str], declared: Option<[i32; 4]>) -> Vec<u8> {
    let (h, w) = (pixels.len(), pixels[0].len());
    let attr = |name: &str, ty: &str, data: &[u8]| {
        let mut v = Vec::new();
        v.extend_from_slice(name.as_bytes());
        v.push(0);
        v.extend_from_slice(ty.as_bytes());
        v.push(0);
        v.extend_from_slice(&(data.len() as i32).to_le_bytes());
        v.extend_from_slice(data);
        v
    };
    let mut chl = Vec::new();
    for n in names {
        chl.extend_from_slice(n.as_bytes());
        chl.push(0);
        chl.extend_from_slice(&2i32.to_le_bytes()); // FLOAT
        chl.extend_from_slice(&[0, 0, 0, 0]); // pLinear + reserved
        chl.extend_from_slice(&1i32.to_le_bytes());
        chl.extend_from_slice(&1i32.to_le_bytes());
    }
    chl.push(0);
    let dw = declared.unwrap_or([0, 0, w as i32 - 1, h as i32 - 1]);
    let box2i: Vec<u8> = dw.iter().flat_map(|v| v.to_le_bytes()).collect();
    let mut hdr = vec![0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0];
    hdr.extend(attr("channels", "chlist", &chl));
    hdr.extend(attr("compression", "compression", &[0]));
    hdr.extend(attr("dataWindow", "box2i", &box2i));
    hdr.extend(attr("displayWindow", "box2i", &box2i));
    hdr.extend(attr("lineOrder", "lineOrder", &[0]));
    hdr.extend(attr("pixelAspectRatio", "float", &1f32.to_le_bytes()));
    hdr.extend(attr("screenWindowCenter", "v2f", &[0; 8]));
    hdr.extend(attr("screenWindowWidth", "float", &1f32.to_le_bytes()));
    hdr.push(0);
    let mut pos = hdr.len() + 8 * h;
    let (mut offsets, mut blocks) = (Vec::new(), Vec::new());
    for (y, row) in pixels.iter().enumerate() {
        let mut d = Vec::new();
        for c in 0..names.len() {
            for px in row {
                d.extend_from_slice(&px[c].to_le_bytes());
            }
        }
        offsets.extend_from_slice(&(pos as u64).to_le_bytes());
        blocks.extend_from_slice(&(y as i32).to_le_bytes());
        blocks.extend_from_slice(&(d.len() as i32).to_le_bytes());
        blocks.extend_from_slice(&d);
        pos += 8 + d.len();
    }
    hdr.extend(offsets);
    hdr.extend(blocks);
    hdr
}

#[test]
fn exr_declaring_more_pixels_than_allowed_is_rejected_before_reading_them() {
    // 32×32 pixels in the file, 100000×100000 declared: reading the pixels would allocate
    // 40 GB and abort
    let disk: Vec<Vec<Vec<f32>>> = (0..32)
        .map(|y: i32| {
            (0..32)
                .map(|x: i32| vec![f32::from(u8::from((x - 16).pow(2) + (y - 16).pow(2) < 100)); 3])
                .collect()
        })
        .collect();
    let bytes = raw_exr(&disk, &["B", "G", "R"], Some([0, 0, 99_999, 99_999]));
    let e = expect_err(LumaImage::decode(&bytes, &LoadOptions::new()));
    assert_eq!(
        e,
        TargetError::TooLarge {
            path: None,
            format: "OpenEXR",
            width: 100_000,
            height: 100_000,
            max: MAX_PIXELS,
        }
    );
    assert!(e.to_string().contains("100000×100000"), "{e}");
    // the same file with its true window reads
    let img = LumaImage::decode(&raw_exr(&disk, &["B", "G", "R"], None), &LoadOptions::new());
    assert_eq!(img.unwrap().width(), 32);
    // and a window just above the limit (one row more than 2²⁹ / 2¹⁵ rows) is too large
    let rows = (MAX_PIXELS >> 15) as i32;
    let bytes = raw_exr(&disk, &["B", "G", "R"], Some([0, 0, (1 << 15) - 1, rows]));
    assert!(matches!(
        LumaImage::decode(&bytes, &LoadOptions::new()),
        Err(TargetError::TooLarge { .. })
    ));
}

/// The CRC-32 of PNG chunks (ISO 3309).
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 == 1 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn png_declaring_more_pixels_than_allowed_is_too_large() {
    use image::ImageEncoder;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&[255], 1, 1, image::ExtendedColorType::L8)
        .unwrap();
    // IHDR: length (4), type (4), width, height at bytes 16..24, CRC over type + data
    png[16..20].copy_from_slice(&100_000u32.to_be_bytes());
    png[20..24].copy_from_slice(&100_000u32.to_be_bytes());
    let crc = crc32(&png[12..29]);
    png[29..33].copy_from_slice(&crc.to_be_bytes());
    let e = expect_err(LumaImage::decode(&png, &LoadOptions::new()));
    assert!(
        matches!(
            e,
            TargetError::TooLarge {
                format: "PNG",
                width: 100_000,
                height: 100_000,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn exr_with_only_an_alpha_channel_reads_alpha_as_the_value() {
    // 0.5 and 1.0: the brighter pixel holds 2/3 of the light, not 0.8 (A²)
    let px = vec![vec![vec![0.5f32], vec![1.0]]];
    let bytes = raw_exr(&px, &["A"], None);
    let img = LumaImage::decode(&bytes, &LoadOptions::new()).unwrap();
    assert_eq!(img.data(), &[0.5, 1.0]);
    // the same as a Y channel
    let y = LumaImage::decode(&raw_exr(&px, &["Y"], None), &LoadOptions::new()).unwrap();
    assert_eq!(img, y);
    // ignoring alpha leaves no color
    let e = expect_err(LumaImage::decode(
        &bytes,
        &LoadOptions::new().alpha(Alpha::Ignore),
    ));
    assert!(
        matches!(
            &e,
            TargetError::Unsupported {
                format: "OpenEXR",
                ..
            }
        ) && e.to_string().contains("only channel is A"),
        "{e}"
    );
    // Y with A still multiplies
    let px = vec![vec![vec![0.5f32, 2.0], vec![0.5, 4.0]]];
    let img = LumaImage::decode(&raw_exr(&px, &["A", "Y"], None), &LoadOptions::new()).unwrap();
    assert_eq!(img.data(), &[1.0, 2.0]);
}

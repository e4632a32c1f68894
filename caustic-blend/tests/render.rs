//! 2D frames: splatting conserves flux, the view maps as documented, tonemapping, and the
//! PNG, GIF and .npy files (read back).

use caustic_blend::{
    Animator, Blend, BlendError, BlendParams, Frame, Kernel, MAX_RASTER_SIDE, Raster, Splatter,
    Target, Tonemap, What, npy_bytes, save_gif, save_png, sources, uniform_times, write_npy,
};
use caustic_target::{Canvas, Shape};

fn frame(points: Vec<[f64; 2]>, flux: Vec<f64>) -> Frame {
    let n = points.len();
    Frame {
        t: 0.0,
        positions: points,
        flux,
        rgb: None,
        source: (0..n).collect(),
        bijective: true,
        seconds: 0.0,
    }
}

#[test]
fn splats_deposit_exactly_their_flux() {
    let pts: Vec<[f64; 2]> = (0..200)
        .map(|k| {
            [
                ((k * 37) % 100) as f64 / 100.0 * 1.2 - 0.6,
                ((k * 11) % 100) as f64 / 100.0 * 1.2 - 0.6,
            ]
        })
        .collect();
    let flux: Vec<f64> = (0..200).map(|k| 0.5 + (k % 7) as f64).collect();
    let total: f64 = flux.iter().sum();
    for kernel in [Kernel::Epanechnikov, Kernel::Gaussian, Kernel::Disk] {
        for radius in [0.3, 1.0, 2.5, 6.0] {
            let s = Splatter::new(90, 70)
                .radius(radius)
                .kernel(kernel)
                .tint([1.0, 0.5, 0.25]);
            let r = s.render(&frame(pts.clone(), flux.clone())).unwrap();
            let t = r.total();
            assert!(
                (t[0] - total).abs() < 1e-9 * total,
                "{kernel:?} r={radius}: {t:?}"
            );
            assert!((t[1] - 0.5 * total).abs() < 1e-9 * total);
            assert!((t[2] - 0.25 * total).abs() < 1e-9 * total);
        }
    }
}

#[test]
fn the_view_maps_y_up_and_keeps_the_aspect() {
    let s = Splatter::new(100, 50).view([[-1.0, -1.0], [1.0, 1.0]]);
    // 2 × 2 box in a 100 × 50 image: 25 px per unit, centered
    assert_eq!(s.to_pixel([0.0, 0.0]), [50.0, 25.0]);
    assert_eq!(s.to_pixel([1.0, 1.0]), [75.0, 0.0]);
    assert_eq!(s.to_pixel([-1.0, -1.0]), [25.0, 50.0]);
    // a particle at the top-left of the view lands in the top-left pixel area
    let r = Splatter::new(10, 10)
        .radius(0.5)
        .render(&frame(vec![[-0.95, 0.95]], vec![1.0]))
        .unwrap();
    assert!(r.mean(0, 0).unwrap()[0] > 0.0);
    // particles outside are dropped, not clamped
    let r = Splatter::new(10, 10)
        .render(&frame(vec![[5.0, 0.0]], vec![1.0]))
        .unwrap();
    assert_eq!(r.total(), [0.0; 3]);
}

#[test]
fn accumulation_averages_and_tonemapping_is_monotone() {
    let s = Splatter::new(16, 16).radius(2.0);
    let mut r = Raster::new(16, 16);
    s.accumulate(&frame(vec![[0.0, 0.0]], vec![1.0]), &mut r)
        .unwrap();
    s.accumulate(&frame(vec![[0.0, 0.0]], vec![3.0]), &mut r)
        .unwrap();
    assert_eq!(r.count(), 2);
    let t = r.total();
    assert!((t[0] - 2.0).abs() < 1e-12, "the mean of 1 and 3");
    let tm = Tonemap::auto(&r);
    assert!(tm.exposure() > 0.0);
    let img = tm.to_rgb8(&r);
    let center = img.get_pixel(8, 8).0[0];
    let edge = img.get_pixel(8, 10).0[0];
    assert!(center > edge && img.get_pixel(0, 0).0 == [0, 0, 0]);
    assert!(center < 255, "the 99th percentile maps below white");
    assert_eq!(Tonemap::auto(&Raster::new(4, 4)).exposure(), 1.0);
}

#[test]
fn bad_render_inputs_are_typed_errors() {
    let f = frame(vec![[0.0, 0.0]], vec![1.0]);
    assert!(matches!(
        Splatter::new(0, 10).render(&f),
        Err(BlendError::BadParameter { .. })
    ));
    assert!(matches!(
        Splatter::new(10, 10).radius(0.0).render(&f),
        Err(BlendError::BadParameter { name: "radius", .. })
    ));
    assert!(matches!(
        Splatter::new(10, 10)
            .view([[1.0, 0.0], [0.0, 1.0]])
            .render(&f),
        Err(BlendError::BadParameter { name: "view", .. })
    ));
    let mut r = Raster::new(5, 5);
    assert!(Splatter::new(10, 10).accumulate(&f, &mut r).is_err());
    let mut g = f.clone();
    g.flux.clear();
    assert!(matches!(
        Splatter::new(10, 10).render(&g),
        Err(BlendError::LengthMismatch { .. })
    ));
    assert!(matches!(
        save_gif(&[], 100, "/tmp/x.gif"),
        Err(BlendError::Empty(_))
    ));
    // wider than GIF's 16-bit sides: an error, and no file
    let wide = std::env::temp_dir().join(format!("caustic-wide-{}.gif", std::process::id()));
    assert!(matches!(
        save_gif(&[image::RgbImage::new(65_536, 1)], 100, &wide),
        Err(BlendError::BadParameter {
            name: "GIF frame side",
            ..
        })
    ));
    assert!(!wide.exists());
    let img = image::RgbImage::new(4, 4);
    let err = save_png(&img, "/nonexistent-dir/a.png").unwrap_err();
    assert!(matches!(err, BlendError::Write { .. }));
    assert!(!std::path::Path::new("/nonexistent-dir/.a.png.partial").exists());
    assert!(uniform_times(0).is_err());
}

/// A frame's public fields can disagree in length: colours are checked as fluxes are.
#[test]
fn colours_of_another_length_are_a_typed_error() {
    let mut f = frame(vec![[0.0; 2]; 3], vec![1.0; 3]);
    f.rgb = Some(vec![]);
    assert_eq!(
        Splatter::new(16, 16).render(&f).unwrap_err(),
        BlendError::LengthMismatch {
            what: What::Frame,
            points: 3,
            values: 0,
            name: "colours"
        }
    );
    f.rgb = Some(vec![[1.0; 3]; 3]);
    assert!(Splatter::new(16, 16).render(&f).is_ok());
}

/// Both coordinates are bounds-checked: (4, 0) of a 4 × 4 raster is not pixel (0, 1).
#[test]
fn pixels_outside_the_raster_are_typed_errors() {
    let r = Splatter::new(4, 4)
        .render(&frame(vec![[-0.75, 0.25]], vec![1.0]))
        .unwrap();
    assert!(r.mean(0, 1).unwrap()[0] > 0.0);
    assert_eq!(
        r.mean(4, 0).unwrap_err(),
        BlendError::IndexOutOfRange {
            name: "pixel x",
            index: 4,
            len: 4
        }
    );
    assert_eq!(
        r.mean(0, 4).unwrap_err(),
        BlendError::IndexOutOfRange {
            name: "pixel y",
            index: 4,
            len: 4
        }
    );
    assert_eq!(r.mean(3, 3).unwrap(), [0.0; 3]);
}

/// width · height wrapped in release builds (a 2³³ × 2³³ raster with no pixels); sides are
/// capped as the splatter's are.
#[test]
fn rasters_above_the_side_cap_are_refused() {
    for (w, h) in [
        (1usize << 33, 1usize << 33),
        (MAX_RASTER_SIDE + 1, 1),
        (1, usize::MAX),
    ] {
        assert!(
            matches!(
                Raster::try_new(w, h),
                Err(BlendError::BadParameter {
                    name: "image size",
                    ..
                })
            ),
            "{w} × {h}"
        );
        assert!(std::panic::catch_unwind(|| Raster::new(w, h)).is_err());
        let s = Splatter::new(w, h);
        assert!(matches!(
            s.render(&Frame::default()),
            Err(BlendError::BadParameter {
                name: "image size",
                ..
            })
        ));
    }
    let r = Raster::try_new(MAX_RASTER_SIDE, 1).unwrap();
    assert_eq!(
        (r.data().len(), r.width()),
        (MAX_RASTER_SIDE, MAX_RASTER_SIDE)
    );
    assert_eq!(Raster::new(0, 0).data().len(), 0);
    let photons = sources::c_caustic(300, 1);
    let star = Target::luma(&Canvas::new(48, 48).shape(Shape::Star).unwrap());
    let blend = Blend::new(&photons, star, BlendParams::new().subset(30)).unwrap();
    assert!(matches!(
        Animator::new(Splatter::new(1 << 33, 1 << 33)).run(&blend, &photons, &[0.5]),
        Err(BlendError::BadParameter {
            name: "image size",
            ..
        })
    ));
}

/// A finite view can still map no particle to a pixel (pixels per unit ∞ or 0, an
/// infinite center): refused, instead of a silently black image.
#[test]
fn views_without_a_finite_mapping_are_refused() {
    let f = frame(vec![[0.0, 0.0]], vec![1.0]);
    for view in [
        [[0.0, 0.0], [1e-320, 1e-320]],
        [[-1.7e308, -1.7e308], [1.7e308, 1.7e308]],
        [[1e308, 1e308], [1.7e308, 1.7e308]],
    ] {
        assert!(
            matches!(
                Splatter::new(8, 8).view(view).render(&f),
                Err(BlendError::BadParameter { name: "view", .. })
            ),
            "{view:?}"
        );
    }
    // small and large views that do map still render the particle
    for view in [
        [[-1e-300, -1e-300], [1e-300, 1e-300]],
        [[-1e300, -1e300], [1e300, 1e300]],
    ] {
        let r = Splatter::new(8, 8).view(view).render(&f).unwrap();
        assert!((r.total()[0] - 1.0).abs() < 1e-12, "{view:?}");
    }
}

#[test]
fn npy_files_have_numpys_layout() {
    let rows = vec![[1.0, -2.5, 0.125, 3.0], [0.0, 1e-300, f64::MAX, 0.0]];
    let b = npy_bytes(&rows);
    assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
    let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
    assert_eq!((10 + hl) % 64, 0, "header padded to 64 bytes");
    let header = std::str::from_utf8(&b[10..10 + hl]).unwrap();
    assert!(header.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 4), }"));
    assert!(header.ends_with('\n'));
    let data = &b[10 + hl..];
    assert_eq!(data.len(), 64);
    let v: Vec<f64> = data
        .chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(v, rows.iter().flatten().copied().collect::<Vec<_>>());
    let dir = std::env::temp_dir().join(format!("caustic-blend-npy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_npy(dir.join("x.npy"), &rows).unwrap();
    assert_eq!(std::fs::read(dir.join("x.npy")).unwrap(), b);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_sequence_writes_frames_npy_and_a_gif() {
    let src = sources::cardioid(3000, 1);
    let heart = Target::luma(&Canvas::new(64, 64).shape(Shape::Heart).unwrap());
    let blend = Blend::new(&src, heart, BlendParams::new().subset(60)).unwrap();
    let splat = Splatter::new(48, 40).view(blend.view_bounds());
    let times = uniform_times(4).unwrap();
    let seq = Animator::new(splat)
        .iterations(2)
        .run(&blend, &src, &times)
        .unwrap();
    assert_eq!(seq.frames.len(), 4);
    assert_eq!(seq.metrics[3].t, 1.0);
    assert!(seq.metrics[0].knn_preservation == 1.0 && seq.metrics[0].mean_path_length == 0.0);
    assert!(seq.metrics[3].mean_path_length > seq.metrics[1].mean_path_length);
    let dir = std::env::temp_dir().join(format!("caustic-blend-seq-{}", std::process::id()));
    let files = seq.write(&dir).unwrap();
    assert_eq!(files.len(), 9);
    let png = image::open(dir.join("frame_002.png")).unwrap().to_rgb8();
    assert_eq!(png.dimensions(), (48, 40));
    assert!(png.pixels().any(|p| p.0 != [0, 0, 0]));
    let gif = std::fs::read(dir.join("animation.gif")).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");
    let decoder = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(gif)).unwrap();
    use image::AnimationDecoder;
    assert_eq!(decoder.into_frames().count(), 4);
    let npy = std::fs::read(dir.join("frame_000.npy")).unwrap();
    let hl = u16::from_le_bytes([npy[8], npy[9]]) as usize;
    assert_eq!(npy.len() - 10 - hl, 3000 * 32);
    assert!(
        !std::fs::read_dir(&dir).unwrap().any(|e| e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .contains("partial"))
    );
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(matches!(
        Animator::new(splat).run(&blend, &src, &[0.5, 1.5]),
        Err(BlendError::BadTime(_))
    ));
}

/// `save_gif` quantizes frames in parallel with `gif` directly; the file must be the one that
/// image's own encoder writes with the same settings (speed 10, looping, the frame delay).
#[test]
fn the_gif_is_the_one_images_encoder_writes() {
    use image::codecs::gif::{GifEncoder, Repeat};
    let frames: Vec<image::RgbImage> = (0..5u32)
        .map(|k| {
            image::RgbImage::from_fn(37, 23, |x, y| {
                image::Rgb([
                    ((x * 7 + k * 40) % 256) as u8,
                    ((y * 11 + x * k) % 256) as u8,
                    ((x * y + 3 * k) % 256) as u8,
                ])
            })
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("caustic-blend-gif-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ours.gif");
    save_gif(&frames, 130, &path).unwrap();
    let ours = std::fs::read(&path).unwrap();
    let mut theirs = Vec::new();
    {
        let mut enc = GifEncoder::new_with_speed(&mut theirs, 10);
        enc.set_repeat(Repeat::Infinite).unwrap();
        for f in &frames {
            let rgba = image::DynamicImage::ImageRgb8(f.clone()).to_rgba8();
            let delay = image::Delay::from_numer_denom_ms(130, 1);
            enc.encode_frame(image::Frame::from_parts(rgba, 0, 0, delay))
                .unwrap();
        }
    }
    assert_eq!(ours, theirs);
    std::fs::remove_dir_all(&dir).unwrap();
}

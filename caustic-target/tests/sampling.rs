//! Inverse-CDF sampling: reference oracles, χ² tests, pdf, inversion, stratification,
//! frame coherence, uniqueness, determinism, and bad inputs.

mod common;

use caustic_target::{
    Canvas, Distribution2D, Frame, LumaImage, MAX_SAMPLES, Sampler, Strata, TargetError,
};
use common::{chi2, chi2_critical, fixture};
use proptest::prelude::*;

/// A 16×12 test image with a black row, a black column, a bright spot and a gradient.
fn test_image() -> LumaImage {
    LumaImage::from_fn(16, 12, |x, y| {
        if y == 3 || x == 9 {
            0.0
        } else if (x, y) == (2, 8) {
            20.0
        } else {
            0.2 + (x as f64 * 0.37 + y as f64 * 0.11).sin().abs()
        }
    })
    .unwrap()
}

/// Per-pixel sample counts of points in the pixel frame.
fn histogram(points: &[[f64; 2]], w: usize, h: usize) -> Vec<u64> {
    let mut counts = vec![0u64; w * h];
    for p in points {
        let (i, j) = (p[0] as usize, p[1] as usize);
        assert!(i < w && j < h, "{p:?} outside the image");
        counts[j * w + i] += 1;
    }
    counts
}

fn probabilities(img: &LumaImage) -> Vec<f64> {
    let s = img.sum();
    img.data().iter().map(|v| v / s).collect()
}

/// A linear-scan reference of pbrt's Distribution2D, written independently of the crate.
fn reference_sample(img: &LumaImage, u: [f64; 2]) -> [f64; 2] {
    let (w, h) = (img.width(), img.height());
    let rows: Vec<f64> = (0..h)
        .map(|j| (0..w).map(|i| img.get(i, j).unwrap()).sum())
        .collect();
    let total: f64 = rows.iter().sum();
    let pick = |weights: &[f64], sum: f64, u: f64| {
        let mut acc = 0.0;
        for (k, &wk) in weights.iter().enumerate() {
            let next = acc + wk / sum;
            if wk > 0.0 && (u < next || k + 1 == weights.len()) {
                return (k, ((u - acc) / (wk / sum)).clamp(0.0, 1.0));
            }
            acc = next;
        }
        unreachable!()
    };
    let (j, dv) = pick(&rows, total, u[1]);
    let row: Vec<f64> = (0..w).map(|i| img.get(i, j).unwrap()).collect();
    let (i, du) = pick(&row, rows[j], u[0]);
    [i as f64 + du, j as f64 + dv]
}

#[test]
fn matches_the_numpy_reference_fixture() {
    let f = fixture("inverse_cdf.json");
    let (w, h) = (
        f["width"].as_u64().unwrap() as usize,
        f["height"].as_u64().unwrap() as usize,
    );
    let data: Vec<f64> = f["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let img = LumaImage::new(w, h, data).unwrap();
    let d = Distribution2D::new(&img).frame(Frame::Pixel);
    let xi = f["xi"].as_array().unwrap();
    for (k, u) in xi.iter().enumerate() {
        let u = [u[0].as_f64().unwrap(), u[1].as_f64().unwrap()];
        let want = &f["points_pixel"][k];
        let (p, pdf) = d.sample(u);
        assert!(
            (p[0] - want[0].as_f64().unwrap()).abs() < 1e-10,
            "{k}: {p:?} vs {want}"
        );
        assert!(
            (p[1] - want[1].as_f64().unwrap()).abs() < 1e-10,
            "{k}: {p:?} vs {want}"
        );
        assert!((pdf - f["pdf_pixel"][k].as_f64().unwrap()).abs() < 1e-12);
    }
}

#[test]
fn matches_the_linear_scan_reference() {
    let img = test_image();
    let d = Distribution2D::new(&img).frame(Frame::Pixel);
    let xi = Sampler::new(5000).seed(1).xi().unwrap();
    for u in xi {
        let (p, _) = d.sample(u);
        let q = reference_sample(&img, u);
        assert!(
            (p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9,
            "{u:?}: {p:?} vs {q:?}"
        );
    }
}

fn chi2_of_sampler(img: &LumaImage, sampler: &Sampler) -> (f64, usize) {
    let d = Distribution2D::new(img).frame(Frame::Pixel);
    let pts = sampler.sample(&d).unwrap();
    chi2(
        &histogram(&pts, img.width(), img.height()),
        &probabilities(img),
    )
}

#[test]
fn histogram_passes_chi2_against_the_image() {
    // Significance α = 10⁻³ (critical values from scipy, tests/fixtures/chi2.json); the
    // seeds are fixed, so the test is deterministic, and a biased sampler fails it (below).
    let img = test_image();
    for stratified in [false, true] {
        let s = Sampler::new(200_000).seed(2016).stratified(stratified);
        let (stat, df) = chi2_of_sampler(&img, &s);
        eprintln!(
            "stratified = {stratified}: χ² = {stat:.1}, df = {df}, critical {:.1}",
            chi2_critical(df)
        );
        assert!(
            stat < chi2_critical(df),
            "stratified = {stratified}: χ² = {stat}, df = {df}"
        );
        // stratification reduces the variance of the counts well below the i.i.d. level
        if stratified {
            assert!(
                stat < df as f64 / 2.0,
                "stratified χ² {stat} is not below df/2 = {}",
                df / 2
            );
        }
    }
    // a drawn text target, whose many low-coverage edge pixels get pooled
    let s_img = Canvas::new(40, 40).text("S").unwrap();
    let (stat, df) = chi2_of_sampler(&s_img, &Sampler::new(300_000).seed(8));
    eprintln!(
        "text: χ² = {stat:.1}, df = {df}, critical {:.1}",
        chi2_critical(df)
    );
    assert!(stat < chi2_critical(df), "text: χ² = {stat}, df = {df}");
}

#[test]
fn chi2_test_rejects_a_biased_sampler() {
    // Samples of a 5 % perturbed image must fail the χ² test against the true image: the
    // test has the power to catch a small bias.
    let img = test_image();
    let biased = LumaImage::from_fn(16, 12, |x, y| {
        let v = img.get(x, y).unwrap();
        if x < 8 { v * 1.05 } else { v }
    })
    .unwrap();
    let d = Distribution2D::new(&biased).frame(Frame::Pixel);
    let pts = Sampler::new(200_000).seed(2016).sample(&d).unwrap();
    let (stat, df) = chi2(&histogram(&pts, 16, 12), &probabilities(&img));
    eprintln!("biased: χ² = {stat:.1}, df = {df}");
    assert!(
        stat > chi2_critical(df),
        "χ² = {stat} did not detect a 5% bias (df = {df})"
    );
}

#[test]
fn positions_inside_pixels_are_uniform() {
    let img = test_image();
    let d = Distribution2D::new(&img).frame(Frame::Pixel);
    let pts = Sampler::new(100_000).seed(5).sample(&d).unwrap();
    for axis in 0..2 {
        let mut counts = vec![0u64; 10];
        for p in &pts {
            counts[((p[axis].fract()) * 10.0) as usize] += 1;
        }
        let (stat, df) = chi2(&counts, &[0.1; 10]);
        assert!(stat < chi2_critical(df), "axis {axis}: χ² = {stat}");
    }
}

#[test]
fn pdf_matches_the_image_and_integrates_to_one() {
    let img = test_image();
    let (w, h) = (img.width(), img.height());
    for frame in [Frame::Pixel, Frame::Unit] {
        let d = Distribution2D::new(&img).frame(frame);
        let s = d.pixel_size();
        let sum = img.sum();
        // midpoint rule on a 4×4 grid inside each pixel
        let mut integral = 0.0;
        for j in 0..h {
            for i in 0..w {
                for a in 0..4 {
                    for b in 0..4 {
                        let q = [
                            i as f64 + (a as f64 + 0.5) / 4.0,
                            j as f64 + (b as f64 + 0.5) / 4.0,
                        ];
                        let p = d.to_frame(q);
                        let pdf = d.pdf(p);
                        let want = img.get(i, j).unwrap() / sum / (s * s);
                        assert!(
                            (pdf - want).abs() <= 1e-12 * want.max(1.0),
                            "{frame:?} ({i}, {j})"
                        );
                        integral += pdf * s * s / 16.0;
                    }
                }
                assert!((d.pixel_probability(i, j) - img.get(i, j).unwrap() / sum).abs() < 1e-15);
            }
        }
        assert!(
            (integral - 1.0).abs() < 1e-12,
            "{frame:?}: ∫ pdf = {integral}"
        );
        // outside the image the density is zero
        let [lo, hi] = d.bounds();
        assert_eq!(d.pdf([lo[0] - 1e-9, lo[1]]), 0.0);
        assert_eq!(d.pdf([hi[0] + 1.0, hi[1]]), 0.0);
        assert_eq!(d.pdf([f64::NAN, 0.0]), 0.0);
        // the pdf returned with a sample is the pdf at the sample
        for (p, pdf) in Sampler::new(1000).seed(3).sample_with_pdf(&d).unwrap() {
            assert_eq!(pdf, d.pdf(p));
        }
    }
}

#[test]
fn unit_frame_is_centered_y_up_with_the_longer_side_spanning_minus_one_to_one() {
    let img = LumaImage::from_fn(40, 20, |x, y| if x < 20 && y < 10 { 1.0 } else { 0.0 }).unwrap();
    let d = Distribution2D::new(&img);
    assert_eq!(d.coordinate_frame(), Frame::Unit);
    assert_eq!(d.bounds(), [[-1.0, -0.5], [1.0, 0.5]]);
    let pts = Sampler::new(10_000).seed(1).sample(&d).unwrap();
    // only the top-left quadrant is lit: x < 0 and y > 0 (y up)
    assert!(
        pts.iter()
            .all(|p| (-1.0..0.0).contains(&p[0]) && p[1] > 0.0 && p[1] <= 0.5)
    );
    let pixel = Distribution2D::new(&img).frame(Frame::Pixel);
    for u in [[0.1, 0.2], [0.7, 0.9], [0.0, 0.0]] {
        let (a, _) = d.sample(u);
        let (b, _) = pixel.sample(u);
        let back = d.to_pixel(a);
        assert!((back[0] - b[0]).abs() < 1e-12 && (back[1] - b[1]).abs() < 1e-12);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn invert_undoes_sample(u0 in 0.0f64..1.0, u1 in 0.0f64..1.0, unit in any::<bool>()) {
        let img = test_image();
        let frame = if unit { Frame::Unit } else { Frame::Pixel };
        let d = Distribution2D::new(&img).frame(frame);
        let (p, pdf) = d.sample([u0, u1]);
        prop_assert!(pdf > 0.0);
        let u = d.invert(p).unwrap();
        prop_assert!((u[0] - u0).abs() < 1e-12 && (u[1] - u1).abs() < 1e-12, "{:?} vs {:?}", u, [u0, u1]);
    }

    #[test]
    fn sample_undoes_invert_on_the_support(x in 0.0f64..16.0, y in 0.0f64..12.0) {
        let img = test_image();
        let d = Distribution2D::new(&img).frame(Frame::Pixel);
        let lit = img.get(x as usize, y as usize).unwrap() > 0.0;
        match d.invert([x, y]) {
            Ok(u) => {
                prop_assert!(lit);
                let (p, _) = d.sample(u);
                prop_assert!((p[0] - x).abs() < 1e-9 && (p[1] - y).abs() < 1e-9, "{:?} vs {:?}", p, [x, y]);
            }
            Err(e) => {
                prop_assert!(!lit);
                prop_assert_eq!(e, TargetError::OutsideSupport { x, y });
            }
        }
    }

    #[test]
    fn sample_is_monotone_in_each_coordinate(a in 0.0f64..1.0, b in 0.0f64..1.0, v in 0.0f64..1.0) {
        // ξ[1] orders rows (pixel y); within one row ξ[0] orders x.
        let img = test_image();
        let d = Distribution2D::new(&img).frame(Frame::Pixel);
        let (lo, hi) = (a.min(b), a.max(b));
        let (p, q) = (d.sample([v, lo]).0, d.sample([v, hi]).0);
        prop_assert!(p[1] <= q[1]);
        let (p, q) = (d.sample([lo, v]).0, d.sample([hi, v]).0);
        prop_assert!(p[0] <= q[0] && p[1] == q[1]);
    }

    #[test]
    fn random_images_match_the_reference(
        w in 1usize..6, h in 1usize..6, seed in any::<u64>(), zeros in 0u8..4,
    ) {
        let img = LumaImage::from_fn(w, h, |x, y| {
            let z = (x * 31 + y * 17 + seed as usize) % 7;
            if (z as u8) < zeros { 0.0 } else { 0.1 + z as f64 }
        });
        prop_assume!(img.is_ok());
        let img = img.unwrap();
        let d = Distribution2D::new(&img).frame(Frame::Pixel);
        for u in Sampler::new(64).seed(seed).xi().unwrap() {
            let (p, _) = d.sample(u);
            let q = reference_sample(&img, u);
            prop_assert!((p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9);
            prop_assert!(d.pdf(p) > 0.0);
        }
    }
}

#[test]
fn invert_outside_the_image_or_on_black_is_an_error() {
    let d = Distribution2D::new(&test_image()).frame(Frame::Pixel);
    for p in [
        [-0.1, 1.0],
        [16.0, 1.0],
        [1.0, 12.0],
        [f64::NAN, 1.0],
        [0.5, 3.5],
        [9.5, 0.5],
    ] {
        assert!(
            matches!(d.invert(p), Err(TargetError::OutsideSupport { .. })),
            "{p:?}"
        );
    }
}

#[test]
fn out_of_range_and_nan_xi_are_clamped_not_fatal() {
    let d = Distribution2D::new(&test_image()).frame(Frame::Pixel);
    for u in [
        [-1.0, 0.5],
        [2.0, 0.5],
        [0.5, f64::NAN],
        [f64::INFINITY, f64::NEG_INFINITY],
        [1.0, 1.0],
    ] {
        let (p, pdf) = d.sample(u);
        assert!(p[0] < 16.0 && p[1] < 12.0 && pdf > 0.0, "{u:?} -> {p:?}");
    }
    assert_eq!(d.sample([f64::NAN, f64::NAN]), d.sample([0.0, 0.0]));
}

#[test]
fn stratified_xi_cover_each_stratum_exactly_once() {
    for n in [1usize, 2, 3, 7, 10, 99, 100, 1000, 4099, 65_537] {
        let strata = Strata::new(n);
        let xi = Sampler::new(n)
            .seed(n as u64)
            .stratified(true)
            .xi()
            .unwrap();
        let mut hits = vec![0u32; n];
        for u in &xi {
            assert!(
                (0.0..1.0).contains(&u[0]) && (0.0..1.0).contains(&u[1]),
                "{u:?}"
            );
            hits[strata.locate(*u)] += 1;
        }
        assert!(
            hits.iter().all(|&c| c == 1),
            "n = {n}: a stratum is missed or hit twice"
        );
        // every cell has area 1/n: band heights are their shares of the cells
        let total: f64 = (0..strata.rows())
            .map(|r| strata.row_len(r) as f64 / n as f64)
            .sum();
        assert!((total - 1.0).abs() < 1e-12);
    }
}

#[test]
fn samples_come_in_a_spread_out_order() {
    // Any prefix of the samples covers the whole square: the first tenth hits all four
    // quadrants about equally (binomial σ ≈ 14 around 250), stratified or not.
    for stratified in [false, true] {
        let xi = Sampler::new(10_000)
            .seed(4)
            .stratified(stratified)
            .xi()
            .unwrap();
        let mut q = [0u32; 4];
        for u in &xi[..1000] {
            q[usize::from(u[0] >= 0.5) + 2 * usize::from(u[1] >= 0.5)] += 1;
        }
        assert!(
            q.iter().all(|&c| (190..310).contains(&c)),
            "{stratified}: {q:?}"
        );
    }
}

#[test]
fn same_xi_give_identical_samples_for_identical_frames() {
    let img = test_image();
    let frames = Distribution2D::frames(&[img.clone(), img.clone(), img]).unwrap();
    for stratified in [false, true] {
        let s = Sampler::new(5000).seed(9).stratified(stratified);
        let out = s.sample_frames(&frames).unwrap();
        assert_eq!(out.len(), 3);
        assert_eq!(out[0], out[1]);
        assert_eq!(out[1], out[2]);
        assert_eq!(out[0], s.sample(&frames[0]).unwrap());
    }
}

#[test]
fn samples_shift_with_a_shifted_image() {
    // frame 1 is frame 0 moved by (3, 2) pixels on a larger black canvas: the same ξ land
    // exactly 3 px right and 2 px down (2 px down = −2·s up in the unit frame)
    let base = test_image();
    let (w, h) = (24, 18);
    let place = |dx: usize, dy: usize| {
        LumaImage::from_fn(w, h, |x, y| {
            if x >= dx && y >= dy {
                base.get(x - dx, y - dy).unwrap_or(0.0)
            } else {
                0.0
            }
        })
        .unwrap()
    };
    let frames = [place(1, 1), place(4, 3)];
    for frame in [Frame::Pixel, Frame::Unit] {
        let d: Vec<Distribution2D> = Distribution2D::frames(&frames)
            .unwrap()
            .into_iter()
            .map(|d| d.frame(frame))
            .collect();
        let out = Sampler::new(20_000)
            .seed(6)
            .stratified(true)
            .sample_frames(&d)
            .unwrap();
        let s = d[0].pixel_size();
        let shift = match frame {
            Frame::Pixel => [3.0, 2.0],
            Frame::Unit => [3.0 * s, -2.0 * s],
        };
        for (a, b) in out[0].iter().zip(&out[1]) {
            assert!(
                (b[0] - a[0] - shift[0]).abs() < 1e-9,
                "{frame:?}: {a:?} → {b:?}"
            );
            assert!(
                (b[1] - a[1] - shift[1]).abs() < 1e-9,
                "{frame:?}: {a:?} → {b:?}"
            );
        }
    }
}

#[test]
fn no_two_samples_are_equal_in_a_million() {
    // a 4×4 image puts ~62,500 samples in each pixel: only the continuous in-pixel position
    // keeps them apart
    let img = LumaImage::from_fn(4, 4, |x, y| 1.0 + (x + y) as f64).unwrap();
    let d = Distribution2D::new(&img);
    for stratified in [false, true] {
        let mut pts = Sampler::new(1_000_000)
            .seed(1)
            .stratified(stratified)
            .sample(&d)
            .unwrap();
        pts.sort_unstable_by(|a, b| a.partial_cmp(b).unwrap());
        let dup = pts.windows(2).filter(|w| w[0] == w[1]).count();
        assert_eq!(dup, 0, "stratified = {stratified}");
    }
}

#[test]
fn output_is_identical_for_any_thread_count() {
    let img = Canvas::new(128, 96).text("S").unwrap();
    let d = Distribution2D::new(&img);
    let run = |threads: usize, stratified: bool| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                Sampler::new(100_003)
                    .seed(77)
                    .stratified(stratified)
                    .sample(&d)
                    .unwrap()
            })
    };
    for stratified in [false, true] {
        let one = run(1, stratified);
        let bits = |v: &[[f64; 2]]| {
            v.iter()
                .flat_map(|p| [p[0].to_bits(), p[1].to_bits()])
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&one), bits(&run(3, stratified)));
        assert_eq!(bits(&one), bits(&run(8, stratified)));
    }
}

#[test]
fn iid_xi_are_uniform_independent_and_shuffled() {
    let n = 200_000;
    let xi = Sampler::new(n).seed(1).xi().unwrap();
    assert_ne!(xi, Sampler::new(n).seed(2).xi().unwrap());
    // uniform on [0, 1)² with independent coordinates: χ² on a 20 × 20 grid (α = 10⁻³)
    let mut counts = vec![0u64; 400];
    for u in &xi {
        assert!((0.0..1.0).contains(&u[0]) && (0.0..1.0).contains(&u[1]));
        counts[(u[1] * 20.0) as usize * 20 + (u[0] * 20.0) as usize] += 1;
    }
    let (stat, df) = chi2(&counts, &[1.0 / 400.0; 400]);
    assert!(stat < chi2_critical(df), "χ² = {stat}, df = {df}");
    // the output order is shuffled: no serial correlation of ξ[1] (σ of r is 1/√n ≈ 0.0022)
    let mean = xi.iter().map(|u| u[1]).sum::<f64>() / n as f64;
    let var = xi.iter().map(|u| (u[1] - mean).powi(2)).sum::<f64>();
    let lag = xi
        .windows(2)
        .map(|w| (w[0][1] - mean) * (w[1][1] - mean))
        .sum::<f64>();
    assert!((lag / var).abs() < 0.012, "lag-1 correlation {}", lag / var);
    // and equal ξ never occur
    let mut sorted = xi.clone();
    sorted.sort_unstable_by(|a, b| a.partial_cmp(b).unwrap());
    assert!(sorted.windows(2).all(|w| w[0] != w[1]));
}

#[test]
fn sample_i_is_xi_i_through_the_distribution() {
    let d = Distribution2D::new(&test_image());
    for stratified in [false, true] {
        let s = Sampler::new(30_000).seed(12).stratified(stratified);
        let xi = s.xi().unwrap();
        let pts = s.sample_with_pdf(&d).unwrap();
        for (u, p) in xi.iter().zip(&pts) {
            assert_eq!(d.sample(*u), *p);
        }
    }
}

#[test]
fn bad_counts_and_frames_are_errors() {
    let d = Distribution2D::new(&test_image());
    assert_eq!(Sampler::new(0).sample(&d), Err(TargetError::ZeroCount));
    assert_eq!(
        Sampler::new(0).xi().map(|x| x.len()),
        Err(TargetError::ZeroCount)
    );
    assert_eq!(
        Sampler::new(5).sample_frames(&[]),
        Err(TargetError::NoFrames)
    );
    assert_eq!(Distribution2D::frames(&[]), Err(TargetError::NoFrames));
    // the cap is checked before any buffer is allocated: u32::MAX samples would need 137 GB
    for too_many in [MAX_SAMPLES + 1, u32::MAX as usize, u32::MAX as usize + 1] {
        let want = TargetError::TooManySamples {
            count: too_many,
            max: MAX_SAMPLES,
        };
        assert_eq!(Sampler::new(too_many).sample(&d), Err(want.clone()));
        assert_eq!(Sampler::new(too_many).xi().map(|x| x.len()), Err(want));
    }
    let other = Distribution2D::new(&LumaImage::new(2, 2, vec![1.0; 4]).unwrap());
    let e = Sampler::new(5)
        .sample_frames(&[d.clone(), d.clone(), other])
        .unwrap_err();
    assert_eq!(
        e,
        TargetError::FrameSizeMismatch {
            index: 2,
            width: 16,
            height: 12,
            found_width: 2,
            found_height: 2
        }
    );
    let e = Distribution2D::frames(&[test_image(), LumaImage::new(1, 1, vec![1.0]).unwrap()])
        .unwrap_err();
    assert!(matches!(e, TargetError::FrameSizeMismatch { index: 1, .. }));
}

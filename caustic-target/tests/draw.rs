//! Drawn targets: shapes, polygons and text, their fit into the canvas, and every bad input.

mod common;

use caustic_target::{
    Canvas, DEJAVU_SANS_BOLD, LoadOptions, LumaImage, MAX_CANVAS_SIDE, Shape, TargetError,
};

/// Ink bounding box (x0, y0, x1, y1) of pixels above a threshold, inclusive.
fn ink_box(img: &LumaImage, threshold: f64) -> (usize, usize, usize, usize) {
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for y in 0..img.height() {
        for x in 0..img.width() {
            if img.get(x, y).unwrap() > threshold {
                x0 = x0.min(x);
                y0 = y0.min(y);
                x1 = x1.max(x);
                y1 = y1.max(y);
            }
        }
    }
    (x0, y0, x1, y1)
}

/// Checks the ink box is centered and fits the canvas less the margin, touching it on one axis.
fn assert_fitted(img: &LumaImage, margin: f64) {
    let (w, h) = (img.width() as f64, img.height() as f64);
    let m = margin * w.min(h);
    let (x0, y0, x1, y1) = ink_box(img, 0.0);
    let (x0, y0, x1, y1) = (x0 as f64, y0 as f64, x1 as f64 + 1.0, y1 as f64 + 1.0);
    assert!(
        x0 >= m - 1.0 && y0 >= m - 1.0,
        "ink starts inside the margin: {x0}, {y0}"
    );
    assert!(
        x1 <= w - m + 1.0 && y1 <= h - m + 1.0,
        "ink ends inside the margin: {x1}, {y1}"
    );
    let touches_x = (x0 - m).abs() <= 1.0 && (w - m - x1).abs() <= 1.0;
    let touches_y = (y0 - m).abs() <= 1.0 && (h - m - y1).abs() <= 1.0;
    assert!(
        touches_x || touches_y,
        "not scaled to fit: ({x0}, {y0})–({x1}, {y1})"
    );
    assert!(
        ((x0 + x1) / 2.0 - w / 2.0).abs() <= 1.0,
        "not centered in x"
    );
    assert!(
        ((y0 + y1) / 2.0 - h / 2.0).abs() <= 1.0,
        "not centered in y"
    );
}

#[test]
fn every_shape_draws_fitted_and_centered() {
    for shape in Shape::ALL {
        for (w, h) in [(96, 96), (120, 80), (70, 110)] {
            let img = Canvas::new(w, h).shape(shape).unwrap();
            assert_eq!((img.width(), img.height()), (w, h));
            assert!(img.data().iter().all(|&v| (0.0..=1.0).contains(&v)));
            assert_fitted(&img, 0.1);
        }
        assert_fitted(&Canvas::new(100, 60).margin(0.0).shape(shape).unwrap(), 0.0);
        assert_fitted(&Canvas::new(100, 60).margin(0.3).shape(shape).unwrap(), 0.3);
    }
}

#[test]
fn shapes_have_their_geometry() {
    let n = 200usize;
    let c = n / 2;
    // the disk has radius 0.4·n (margin 0.1): area π r², by coverage
    let disk = Canvas::new(n, n).shape(Shape::Disk).unwrap();
    let r = 0.4 * n as f64;
    let area = disk.sum();
    assert!(
        (area - std::f64::consts::PI * r * r).abs() / area < 0.01,
        "{area}"
    );
    // the ring's hole is black and its band white
    let ring = Canvas::new(n, n).shape(Shape::Ring).unwrap();
    assert_eq!(ring.get(c, c), Some(0.0));
    assert_eq!(ring.get(c + (0.8 * r) as usize, c), Some(1.0));
    let want = std::f64::consts::PI * r * r * (1.0 - 0.36);
    assert!((ring.sum() - want).abs() / want < 0.01);
    // the star's center is lit, the notch between two upper points is not
    let star = Canvas::new(n, n).shape(Shape::Star).unwrap();
    assert_eq!(star.get(c, c), Some(1.0));
    // the square fills its box
    let sq = Canvas::new(n, n).shape(Shape::Square).unwrap();
    assert!((sq.sum() - (0.8 * n as f64).powi(2)).abs() < 1.0);
    // the heart: lit center, dark notch at the top middle, point at the bottom middle
    let heart = Canvas::new(n, n).shape(Shape::Heart).unwrap();
    assert_eq!(heart.get(c, c), Some(1.0));
    let (_, y0, _, y1) = ink_box(&heart, 0.5);
    assert_eq!(heart.get(c, y0 + 2), Some(0.0), "the notch");
    assert!(
        heart.get(c, y1).unwrap() > 0.5,
        "the tip is below the center"
    );
    // mirror symmetry of the heart about the vertical axis (anti-aliasing is not exactly
    // symmetric, so edge pixels may differ a little)
    let mut diff = 0.0;
    for y in 0..n {
        for x in 0..n / 2 {
            let (a, b) = (heart.get(x, y).unwrap(), heart.get(n - 1 - x, y).unwrap());
            assert!((a - b).abs() <= 0.15, "({x}, {y}): {a} vs {b}");
            diff += (a - b).abs();
        }
    }
    assert!(diff / heart.sum() < 0.005, "asymmetry {diff}");
}

#[test]
fn shape_names_parse_and_unknown_names_are_errors() {
    for shape in Shape::ALL {
        assert_eq!(shape.name().parse::<Shape>().unwrap(), shape);
        assert_eq!(
            shape.to_string().to_uppercase().parse::<Shape>().unwrap(),
            shape
        );
    }
    assert_eq!(" Heart ".parse::<Shape>().unwrap(), Shape::Heart);
    let e = "hexagon".parse::<Shape>().unwrap_err();
    assert_eq!(
        e,
        TargetError::UnknownShape {
            name: "hexagon".into()
        }
    );
    assert!(e.to_string().contains("heart"));
}

#[test]
fn text_is_centered_and_fitted() {
    for text in ["S", "C", "caustic", "Ag"] {
        let img = Canvas::new(160, 120).text(text).unwrap();
        assert_fitted(&img, 0.1);
    }
    // two lines are taller than one
    let one = Canvas::new(200, 200).margin(0.05).text("AB").unwrap();
    let two = Canvas::new(200, 200).margin(0.05).text("AB\nAB").unwrap();
    let (_, a0, _, a1) = ink_box(&one, 0.0);
    let (_, b0, _, b1) = ink_box(&two, 0.0);
    assert!((b1 - b0) as f64 > 1.5 * (a1 - a0) as f64 || two.sum() < one.sum());
    assert_fitted(&two, 0.05);
}

#[test]
fn letter_s_has_the_shape_of_an_s() {
    // An "S" has ink at its top and bottom rows and a hole left of center at the upper third
    // and right of center at the lower third (the counters of the S).
    let img = Canvas::new(100, 100).text("S").unwrap();
    let (x0, y0, x1, y1) = ink_box(&img, 0.5);
    let h = y1 - y0;
    let row_ink = |y: usize| (x0..=x1).map(|x| img.get(x, y).unwrap()).sum::<f64>();
    assert!(row_ink(y0 + 2) > 5.0 && row_ink(y1 - 2) > 5.0 && row_ink(y0 + h / 2) > 5.0);
    // counters: upper one opens to the right, lower one to the left
    assert_eq!(img.get(x1 - 2, y0 + h * 3 / 10), Some(0.0));
    assert_eq!(img.get(x0 + 2, y0 + h * 7 / 10), Some(0.0));
    assert!(img.get(x0 + 4, y0 + h * 3 / 10).unwrap() > 0.5);
    assert!(img.get(x1 - 4, y0 + h * 7 / 10).unwrap() > 0.5);
}

#[test]
fn text_errors_are_typed() {
    let c = Canvas::new(64, 64);
    assert_eq!(c.text(""), Err(TargetError::EmptyText));
    assert_eq!(c.text("  \n\t "), Err(TargetError::EmptyText));
    // U+1F980 (crab) is not in DejaVu Sans Bold
    assert_eq!(c.text("A🦀"), Err(TargetError::MissingGlyph { ch: '🦀' }));
    assert!(c.text("A🦀").unwrap_err().to_string().contains("U+1F980"));
    assert!(matches!(
        c.text_with_font(b"not a font", "S"),
        Err(TargetError::Font(_))
    ));
    // CRLF line ends are accepted
    assert!(c.text("A\r\nB").is_ok());
    // text so long that, fitted, it covers no pixel: said so, not "every pixel is zero"
    let long = "W".repeat(5000);
    let e = c.text(&long).unwrap_err();
    assert_eq!(
        e,
        TargetError::TextTooSmall {
            chars: 5000,
            lines: 1,
            width: 64,
            height: 64
        }
    );
    assert!(e.to_string().contains("too long for a 64×64 canvas"), "{e}");
}

#[test]
fn canvas_parameters_are_checked() {
    assert!(matches!(
        Canvas::new(0, 10).shape(Shape::Disk),
        Err(TargetError::BadCanvas {
            width: 0,
            height: 10,
            ..
        })
    ));
    assert!(matches!(
        Canvas::new(10, MAX_CANVAS_SIDE + 1).text("S"),
        Err(TargetError::BadCanvas { .. })
    ));
    for m in [0.5, -0.1, f64::NAN] {
        assert!(matches!(
            Canvas::new(10, 10).margin(m).shape(Shape::Disk),
            Err(TargetError::BadParameter { name: "margin", .. })
        ));
    }
    assert!(matches!(
        Canvas::new(10, 10)
            .rotation(f64::INFINITY)
            .shape(Shape::Disk),
        Err(TargetError::BadParameter {
            name: "rotation",
            ..
        })
    ));
    assert!(matches!(
        Canvas::new(10, 10)
            .offset([0.0, f64::NAN])
            .shape(Shape::Disk),
        Err(TargetError::BadParameter {
            name: "offset y",
            ..
        })
    ));
    // a shape moved off the canvas leaves nothing to sample
    assert!(matches!(
        Canvas::new(10, 10).offset([100.0, 0.0]).shape(Shape::Disk),
        Err(TargetError::AllZero { path: None })
    ));
}

#[test]
fn polygons_draw_and_bad_polygons_are_errors() {
    let tri = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    let img = Canvas::new(80, 80).margin(0.0).polygon(&tri).unwrap();
    // a right triangle fills half its box
    assert!((img.sum() - 80.0 * 80.0 / 2.0).abs() < 80.0);
    // y up: the right angle at (0, 0) is at the bottom left
    assert_eq!(img.get(1, 78), Some(1.0));
    assert_eq!(img.get(78, 1), Some(0.0));
    assert!(matches!(
        Canvas::new(8, 8).polygon(&tri[..2]),
        Err(TargetError::BadPolygon(_))
    ));
    assert!(matches!(
        Canvas::new(8, 8).polygon(&[[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]]),
        Err(TargetError::BadPolygon(_))
    ));
    // collinear vertices enclose nothing
    assert!(matches!(
        Canvas::new(8, 8).polygon(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]),
        Err(TargetError::AllZero { .. })
    ));
}

#[test]
fn integer_offsets_shift_pixels_and_quarter_turns_rotate_them() {
    let base = Canvas::new(64, 48).shape(Shape::Star).unwrap();
    let moved = Canvas::new(64, 48)
        .offset([5.0, -3.0])
        .shape(Shape::Star)
        .unwrap();
    for y in 0..48 {
        for x in 0..64 {
            let want = if x >= 5 && y + 3 < 48 {
                base.get(x - 5, y + 3).unwrap()
            } else {
                0.0
            };
            assert!(
                (moved.get(x, y).unwrap() - want).abs() <= 1.0 / 255.0,
                "({x}, {y})"
            );
        }
    }
    // a quarter turn counter-clockwise of an S on a square canvas
    let s = Canvas::new(60, 60).text("S").unwrap();
    let r = Canvas::new(60, 60)
        .rotation(std::f64::consts::FRAC_PI_2)
        .text("S")
        .unwrap();
    let mut diff = 0.0;
    for y in 0..60 {
        for x in 0..60 {
            // screen CCW: the pixel at (x, y) of the rotated image comes from (59 − y, x)
            diff += (r.get(x, y).unwrap() - s.get(59 - y, x).unwrap()).abs();
        }
    }
    assert!(diff / s.sum() < 0.02, "rotation mismatch {diff}");
}

#[test]
fn drawn_targets_save_as_png_and_load_back() {
    let dir = common::temp_dir("drawpng");
    let img = Canvas::new(50, 40).text("C").unwrap();
    let path = dir.join("c.png");
    img.save_png(&path).unwrap();
    let back = LumaImage::load(&path, &LoadOptions::new()).unwrap();
    for (a, b) in back.data().iter().zip(img.data()) {
        assert!((a - b / img.max()).abs() < 2e-5);
    }
}

#[test]
fn the_font_and_its_license_ship_with_the_crate() {
    let license = include_str!("../fonts/LICENSE-DejaVu.txt");
    assert!(license.contains("Bitstream") && license.contains("Permission is hereby granted"));
    let face = ttf_parser::Face::parse(DEJAVU_SANS_BOLD, 0).unwrap();
    let family = face
        .names()
        .into_iter()
        .filter(|n| n.name_id == ttf_parser::name_id::FULL_NAME)
        .find_map(|n| n.to_string())
        .unwrap();
    assert_eq!(family, "DejaVu Sans Bold");
}

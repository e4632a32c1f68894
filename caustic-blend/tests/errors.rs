//! Errors name the input they are about (`BlendError::input`), and the real cause: points
//! too large, too close together, coincident or collinear, in short numbers.

use caustic_blend::{Blend, BlendError, BlendParams, Photons, Target, What, sources};
use caustic_target::{Canvas, Shape};

fn heart() -> Target {
    Target::luma(&Canvas::new(48, 48).shape(Shape::Heart).unwrap())
}

fn build(src: Vec<[f64; 2]>, target: Target) -> BlendError {
    Blend::new(&Photons::new(src), target, BlendParams::new().subset(30)).unwrap_err()
}

fn arc() -> Vec<[f64; 2]> {
    sources::nephroid(200, 1).positions().to_vec()
}

#[test]
fn source_problems_are_about_the_source() {
    let e = build(vec![[1.0, 1.0]; 50], heart());
    assert!(
        matches!(
            e,
            BlendError::Coincident {
                what: What::Source,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(e.input(), Some(What::Source));

    let tiny: Vec<[f64; 2]> = arc()
        .iter()
        .map(|p| [p[0] * 1e-300, p[1] * 1e-300])
        .collect();
    let e = build(tiny, heart());
    assert!(
        matches!(
            e,
            BlendError::TinyExtent {
                what: What::Source,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("underflow") && e.to_string().len() < 120,
        "{e}"
    );

    let mut big = arc();
    big[5] = [1e308, -1e308];
    let e = build(big, heart());
    assert!(
        matches!(
            e,
            BlendError::OutOfRange {
                what: What::Source,
                index: 5,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("(1e308, -1e308)"), "{e}");
    assert_eq!(e.input(), Some(What::Source));

    let line: Vec<[f64; 2]> = (0..100).map(|i| [i as f64, 0.5 * i as f64 + 3.0]).collect();
    let e = build(line, heart());
    assert!(matches!(e, BlendError::DegenerateSource { .. }), "{e}");
    assert_eq!(e.input(), Some(What::Source));
    assert!(!e.to_string().contains("centers"), "{e}");
}

#[test]
fn target_problems_are_about_the_target() {
    let mut big = arc();
    big[7] = [0.0, 1e200];
    let e = Target::points(big).unwrap_err();
    assert!(
        matches!(
            e,
            BlendError::OutOfRange {
                what: What::Target,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(e.input(), Some(What::Target));

    let e = build(arc(), Target::points(vec![[2.0, 3.0]; 40]).unwrap());
    assert!(
        matches!(
            e,
            BlendError::Coincident {
                what: What::Target,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(e.input(), Some(What::Target));
}

#[test]
fn messages_print_short_numbers() {
    let e = Photons::with_flux(vec![[0.0, 0.0]], vec![-1e300]).unwrap_err();
    assert!(e.to_string().contains("-1e300"), "{e}");
    assert_eq!(e.input(), Some(What::Photons));
    assert!(BlendError::BadTime(1e300).to_string().contains("1e300"));
    assert_eq!(BlendError::BadTime(2.0).input(), None);
}

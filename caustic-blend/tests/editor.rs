//! The renderer's blend editor (feature `sppm`) on a scene with two caustics: each gets its
//! own target, and the frames are bitwise the same on any number of threads (the caustics
//! are blended side by side); and on `glass`, where every blended photon finds a receiver.
#![cfg(feature = "sppm")]

use caustic_blend::{BlendEditor, BlendParams, Target};
use caustic_sppm::{Image, RenderOptions, Scene, render};
use caustic_target::{Affine2, Canvas, Shape};

fn render_sphere(threads: usize) -> (Vec<Image>, usize) {
    let scene = Scene::builtin("sphere").unwrap();
    let opts = RenderOptions::new()
        .size(48, 36)
        .photons(60_000)
        .iterations(2)
        .frames(2);
    let shape = |s| Target::luma(&Canvas::new(96, 96).shape(s).unwrap());
    let params = BlendParams::new()
        .subset(80)
        .beta(2e-4)
        .affine(Affine2::scale(0.35));
    let mut editor = BlendEditor::new(vec![shape(Shape::Heart), shape(Shape::Star)], params);
    let frames = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| {
            render(&scene, &opts, &mut editor, &mut |_| {})
                .unwrap()
                .frames
        });
    (frames, editor.assignments().len())
}

#[test]
fn two_caustics_blend_to_their_targets_identically_on_any_thread_count() {
    let (one, blended) = render_sphere(1);
    assert_eq!(blended, 2, "both caustics of `sphere` get a target");
    // t = 1 moved the photons: the last frame is not the first
    assert_ne!(one[0], one[1]);
    for threads in [2, 3] {
        let (other, _) = render_sphere(threads);
        assert!(other == one, "{threads} threads");
    }
}

/// `glass` blended to text: at t = 1 every caustic photon lands on the table, none is
/// dropped for want of a receiver (the letters under the glass included; before the tumbler
/// was lifted off the table's plane, 11 % were dropped).
#[test]
fn glass_blended_to_text_drops_no_photon() {
    let scene = Scene::builtin("glass").unwrap();
    let opts = RenderOptions::new()
        .size(32, 32)
        .photons(30_000)
        .iterations(1)
        .frames(2);
    let text = Target::luma(&Canvas::new(256, 96).text("WHISKEY").unwrap());
    let mut editor = BlendEditor::new(vec![text], BlendParams::new().subset(80));
    let out = render(&scene, &opts, &mut editor, &mut |_| {}).unwrap();
    let last = out.stats.last().unwrap();
    assert_eq!(last.t, 1.0);
    assert!(last.caustic_photons > 1_000, "{last:?}");
    assert_eq!(last.dropped_photons, 0, "{last:?}");
}

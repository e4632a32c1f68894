//! Per-stage times of blended SPPM iterations of a built-in scene, every caustic with a
//! target (ring: a heart; sphere: a heart and a star, one per caustic), with fresh photons
//! each iteration (nothing reused from the editor's cache). Prints the median of each stage.
//!
//! `cargo run --release -p caustic-benches --example blend_scene [ring|sphere] [photons] [runs]`

use caustic_benches::median;
use caustic_blend::{BlendEditor, BlendParams, Target};
use caustic_sppm::{RenderOptions, Renderer, Scene};
use caustic_target::{Affine2, Canvas, Shape};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("sphere", String::as_str);
    let photons: usize = args.get(2).map_or(350_000, |s| s.parse().expect("photons"));
    let runs: usize = args.get(3).map_or(7, |s| s.parse().expect("runs"));
    let scene = Scene::builtin(name).expect("a built-in scene");
    let opts = RenderOptions::new()
        .size(320, 240)
        .photons(photons)
        .iterations(1_000_000);
    let shape = |s| Target::luma(&Canvas::new(512, 512).shape(s).expect("drawable"));
    let targets = match name {
        "sphere" => vec![shape(Shape::Heart), shape(Shape::Star)],
        _ => vec![shape(Shape::Heart)],
    };
    let params = BlendParams::new().beta(2e-4).affine(Affine2::scale(0.35));
    let mut editor = BlendEditor::new(targets, params);
    let mut r = Renderer::new(&scene, opts).expect("valid options");
    r.begin_frame(0, 0.5).expect("a finite t");
    r.iterate(&mut editor)
        .expect("first iteration builds the blends");
    let (mut total, mut edit, mut caustic) = (Vec::new(), Vec::new(), 0);
    for _ in 0..runs {
        let t = std::time::Instant::now();
        let s = r.iterate(&mut editor).expect("an iteration");
        total.push(t.elapsed().as_secs_f64() * 1e3);
        edit.push(s.seconds_editing * 1e3);
        caustic = s.caustic_photons;
    }
    println!(
        "{name}, {photons} photons emitted ({caustic} caustic, {} caustics blended): iteration median {:.1} ms, editing {:.1} ms",
        editor.assignments().len(),
        median(total),
        median(edit)
    );
}

//! Farthest-closest refinement on the blend bench's inputs (benches/benches/blend.rs): I =
//! y(A) for 100k fresh nephroid photons, B = 100k samples of a drawn "S", both in the
//! blend's normalized frame. Prints the wall time, a fingerprint of the result and the run's
//! counters; `dump DIR` also writes I and B as `.npy` (`fcp_blend_i.npy`, `fcp_blend_b.npy`).
//!
//! `cargo run --release -p caustic-benches --example fcp_blend [reps] [dump DIR]`

use caustic_benches::{fingerprint, write_npy};
use caustic_blend::{Blend, BlendParams, Target, sources};
use caustic_refine::FarthestClosest;
use caustic_target::{Canvas, Distribution2D, Sampler};

const M: usize = 100_000;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let reps: usize = args.get(1).map_or(5, |s| s.parse().unwrap());
    let image = Canvas::new(512, 512).text("S").unwrap();
    let build = sources::nephroid(20_000, 1);
    let blend = Blend::new(&build, Target::luma(&image), BlendParams::new()).unwrap();
    let photons = sources::nephroid(M, 2);
    let n = blend.normalization();
    let to_norm = blend.target_to_source().then(&n);
    let a: Vec<[f64; 2]> = photons.positions().iter().map(|&p| n.apply(p)).collect();
    let i = blend.spline().unwrap().evaluate(&a).unwrap();
    let b: Vec<[f64; 2]> = Sampler::new(M)
        .seed(9)
        .sample(&Distribution2D::new(&image))
        .unwrap()
        .iter()
        .map(|&p| to_norm.apply(p))
        .collect();
    if args.get(2).map(String::as_str) == Some("dump") {
        let dir = std::path::PathBuf::from(&args[3]);
        std::fs::create_dir_all(&dir).unwrap();
        let flat = |p: &[[f64; 2]]| p.iter().flat_map(|q| [q[0], q[1]]).collect::<Vec<_>>();
        write_npy(&dir.join("fcp_blend_i.npy"), &flat(&i), 2).unwrap();
        write_npy(&dir.join("fcp_blend_b.npy"), &flat(&b), 2).unwrap();
    }
    for _ in 0..reps {
        let t = std::time::Instant::now();
        let (perm, st) = FarthestClosest::new().matching(&i, &b).unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        println!("{ms:.1} ms, result {:016x}; {st:?}", fingerprint(&perm));
    }
}

//! **Fig. 8** of Günther et al. 2016: a C-shaped caustic blended into the letter S, and an
//! S-shaped caustic into the letter C, with linear assignment (LAP), the earth mover's
//! distance (EMD) and our method, w = 0 (linear paths, as in the paper's figure), shown at
//! t = 0.4 and 0.7; also ours with the default w = 0.5 and Sinkhorn (ε = 10⁻²), and in the
//! table ours with an interpolating spline (λ = 0, the paper's literal y) and the paper's
//! pipeline to the letter (σ̄ by its Alg. 1, λ = 0, w = 0).
//!
//! Every method sees the same inputs: `ITERATIONS` photon sets of `M` photons each (fresh
//! samples of the caustic, as a renderer traces them) and the same target samples (the same
//! ξ per iteration). LAP, EMD and Sinkhorn assign each full photon set (paper §8.1); ours
//! assigns n = 300 subsets once and refines every iteration. Panels average the iterations.
//! Writes `fig08_<C-S|S-C>.png` (rows LAP, EMD, ours w = 0, ours w = 0.5, Sinkhorn; columns
//! t = 0, 0.4, 0.7, 1)
//! and `fig08_metrics.{md,json}` (kNN preservation, tearing, mean path length at t = 0.4 and
//! 0.7, mean over iterations).
//!
//! The paper's pipeline to the letter keeps less structure than the baselines on these
//! metrics (2026-12-22): C → S at t = 0.4, kNN preservation 0.472 and tearing 0.264 against
//! LAP's 0.543 and 0.245 and EMD's 0.557 and 0.212; S → C 0.322 and 0.319 against 0.416 /
//! 0.383 and 0.447 / 0.339. The smoothing λ = 10⁻² and the path weight w = 0.5 are what put
//! ours ahead (the table's `ours w=0.5` rows).
//!
//! `cargo run --release -p caustic-examples --bin fig08 [OUT_DIR]` (default
//! `target/figures/fig08/`).

use caustic_blend::{
    AssignMethod, Blend, BlendError, BlendParams, Photons, Splatter, SubsetOptimizer, Target,
    Tonemap, sources,
};
use caustic_examples::{Table, caption, num, out_dir, run, save, sheet, text};
use caustic_target::Canvas;

/// A seeded caustic generator.
type Caustic = fn(usize, u64) -> Photons;

const M: usize = 2000;
const ITERATIONS: usize = 6;
const TIMES: [f64; 4] = [0.0, 0.4, 0.7, 1.0];

fn main() -> Result<(), BlendError> {
    let dir = out_dir("fig08")?;
    let canvas = Canvas::new(256, 256);
    let mut table = Table::new(&[
        "case",
        "method",
        "t",
        "knn_preservation",
        "tearing",
        "mean_path_length",
        "assign_seconds_per_iteration",
    ]);
    let cases: [(&str, Caustic, char); 2] = [
        ("C-S", sources::c_caustic, 'S'),
        ("S-C", sources::s_caustic, 'C'),
    ];
    for (name, caustic, letter) in cases {
        let target = Target::luma(&canvas.text(&letter.to_string())?);
        let sets: Vec<Photons> = (0..ITERATIONS)
            .map(|k| caustic(M, 100 + k as u64))
            .collect();
        let base = BlendParams::new().w(0.0).seed(7);
        let methods = [
            ("lap", base.method(AssignMethod::Lap), true),
            ("emd", base.method(AssignMethod::Emd), true),
            ("ours w=0", base, true),
            ("ours w=0.5", base.w(0.5), true),
            ("sinkhorn", base.method(AssignMethod::Sinkhorn), true),
            ("ours w=0 λ=0", base.smoothing(0.0), false),
            ("ours w=0.5 λ=0", base.w(0.5).smoothing(0.0), false),
            (
                "paper: Alg. 1 w=0 λ=0",
                base.smoothing(0.0).optimizer(SubsetOptimizer::PaperGreedy),
                false,
            ),
        ];
        let mut panels = Vec::new();
        let mut exposure = f64::INFINITY;
        let mut runs = Vec::new();
        for (label, params, show) in methods {
            let blend = Blend::new(&sets[0], target.clone(), params)?;
            let splat = Splatter::new(200, 200)
                .radius(1.6)
                .view(blend.view_bounds());
            let r = run(&blend, &sets, &TIMES, &splat)?;
            exposure = exposure.min(Tonemap::auto(&r.rasters[0]).exposure());
            let assign: f64 = r
                .infos
                .iter()
                .map(|i| i.seconds_assign + i.seconds_refine + i.seconds_evaluate)
                .sum::<f64>()
                / r.infos.len() as f64
                + blend.info().seconds_assign / ITERATIONS as f64;
            for (i, &t) in TIMES
                .iter()
                .enumerate()
                .filter(|(_, t)| **t == 0.4 || **t == 0.7)
            {
                table.row(vec![
                    text(name),
                    text(label),
                    num(t),
                    num(r.mean(i, |m| m.knn_preservation)),
                    num(r.mean(i, |m| m.tearing)),
                    num(r.mean(i, |m| m.mean_path_length)),
                    num(assign),
                ]);
            }
            if show {
                runs.push((label, r));
            }
        }
        let tm = Tonemap::new(exposure);
        for (label, r) in &runs {
            for (raster, t) in r.rasters.iter().zip(TIMES) {
                panels.push(caption(&tm.to_rgb8(raster), &format!("{label} t={t}"))?);
            }
        }
        save(
            &dir,
            &format!("fig08_{name}.png"),
            &sheet(&panels, TIMES.len()),
        )?;
    }
    table.write(&dir, "fig08_metrics")
}

//! **Fig. 10** of Günther et al. 2016: a symmetric cardioid caustic (a copper ring lit from a
//! point on its rim) blended into a heart, t = 0.8. β trades structure for displacement; with
//! β too small the symmetric problem may "flip" (paper: β = 10⁻⁴ flips, 2·10⁻⁴ does not).
//!
//! The case and its two flip measures (cusp → tip, mirror) are
//! [`caustic_examples::heart::HeartCase`].
//!
//! Swept over both subset optimizers (ours, [`SubsetOptimizer::Greedy`], and the paper's
//! Alg. 1, [`SubsetOptimizer::PaperGreedy`]) × β ∈ {10⁻⁵ … 10⁻²} × 10 seeds (subsets and
//! Greedy seeds). Writes `fig10.png` (rows: Alg. 1 at β = 10⁻⁴ and 2·10⁻⁴ at the first seed
//! where their outcomes differ, if any, else seed 0, then ours at 10⁻⁴ on that seed; columns
//! t = 0, 0.8, 1) and `fig10_flips.{md,json}` (per optimizer and β: flip counts of both
//! measures, mean subset energy).
//!
//! What it shows (2026-12-22): the paper's threshold is Alg. 1's. With Alg. 1 more than
//! half the off-axis photons are mirrored in 5 / 3 / 3 of 10 seeds at β = 10⁻⁵ / 5·10⁻⁵ /
//! 10⁻⁴ (at 10⁻⁴ seed 1 whole, share 0.88, seeds 2 and 7 about half, 0.50 and 0.54) and in
//! none from 2·10⁻⁴ on (largest share 0.25), as the paper reports. With ours, only at 10⁻⁵
//! (2 of 10; at 10⁻⁴ the largest share is 0.17): it stays out of the mirrored minimum down
//! to a tenth of the paper's β. The cusp → tip measure never fires (the flips seen are
//! mirror images, which keep the cusp on the axis). `examples/tests/fig10.rs` holds these
//! outcomes at β = 10⁻⁴ and 2·10⁻⁴.
//!
//! `cargo run --release -p caustic-examples --bin fig10 [OUT_DIR]` (default
//! `target/figures/fig10/`).

use caustic_blend::{Blend, BlendError, Photons, Splatter, SubsetOptimizer, Tonemap, sources};
use caustic_examples::heart::HeartCase;
use caustic_examples::{Table, caption, num, out_dir, run, save, sheet, text};

const M: usize = 20_000;
const SEEDS: u64 = 10;
const BETAS: [f64; 8] = [1e-5, 5e-5, 1e-4, 2e-4, 4e-4, 1e-3, 4e-3, 1e-2];
const TIMES: [f64; 3] = [0.0, 0.8, 1.0];

fn main() -> Result<(), BlendError> {
    let dir = out_dir("fig10")?;
    let case = HeartCase::new(256)?;
    let target = case.target.clone();
    let base = case.params();

    let mut table = Table::new(&[
        "optimizer",
        "beta",
        "seeds",
        "cusp_to_tip_flips",
        "mirror_flips",
        "mean_mirrored_share",
        "mean_subset_energy",
    ]);
    // per (optimizer, β): the outcome (cusp → tip, mirrored) of every seed
    let mut per_seed = Vec::new();
    for opt in SubsetOptimizer::ALL {
        for beta in BETAS {
            let (mut tip_flips, mut mirror_flips, mut share, mut energy) = (0, 0, 0.0, 0.0);
            let mut row = Vec::new();
            for seed in 0..SEEDS {
                let photons = sources::cardioid(M, 1000 + seed);
                let params = base.beta(beta).seed(seed).optimizer(opt);
                let blend = Blend::new(&photons, target.clone(), params)?;
                let (t, s) = case.flips(&blend, &photons)?;
                tip_flips += t as usize;
                mirror_flips += (s > 0.5) as usize;
                share += s / SEEDS as f64;
                energy += blend.info().assign.as_ref().map_or(0.0, |a| a.energy) / SEEDS as f64;
                row.push((t, s > 0.5));
            }
            eprintln!(
                "{opt} beta {beta:e}: cusp->tip {tip_flips}/{SEEDS}, mirror {mirror_flips}/{SEEDS}"
            );
            table.row(vec![
                text(opt.name()),
                num(beta),
                num(SEEDS as f64),
                num(tip_flips as f64),
                num(mirror_flips as f64),
                num(share),
                num(energy),
            ]);
            per_seed.push((opt, beta, row));
        }
    }
    table.write(&dir, "fig10_flips")?;

    // panels: the paper's pair (Alg. 1 at β = 1e-4 and 2e-4) at the first seed where their
    // outcomes differ, and ours at 1e-4 on the same seed
    let row_of = |o: SubsetOptimizer, b: f64| {
        &per_seed
            .iter()
            .find(|(x, y, _)| *x == o && *y == b)
            .expect("swept")
            .2
    };
    let paper = SubsetOptimizer::PaperGreedy;
    let (lo, hi) = (row_of(paper, 1e-4), row_of(paper, 2e-4));
    let differ = (0..SEEDS as usize).find(|&s| lo[s] != hi[s]);
    let seed = differ.unwrap_or(0) as u64;
    match differ {
        Some(_) => eprintln!("panels from seed {seed}, where Alg. 1 at β = 1e-4 and 2e-4 disagree"),
        None => eprintln!("Alg. 1 at β = 1e-4 and 2e-4 agree on every seed: panels from seed 0"),
    }
    let photons = sources::cardioid(M, 1000 + seed);
    let sets: Vec<Photons> = (0..4)
        .map(|k| sources::cardioid(M, 1000 + seed + 100 * k))
        .collect();
    let mut panels = Vec::new();
    let mut exposure = f64::INFINITY;
    let mut rasters = Vec::new();
    for (opt, beta) in [
        (paper, 1e-4),
        (paper, 2e-4),
        (SubsetOptimizer::Greedy, 1e-4),
    ] {
        let params = base.beta(beta).seed(seed).optimizer(opt);
        let blend = Blend::new(&photons, target.clone(), params)?;
        let (t, s) = case.flips(&blend, &photons)?;
        let splat = Splatter::new(220, 220)
            .radius(1.3)
            .view(blend.view_bounds());
        let r = run(&blend, &sets, &TIMES, &splat)?;
        exposure = exposure.min(Tonemap::auto(&r.rasters[0]).exposure());
        let label = match (t, s > 0.5) {
            (false, false) => "no flip",
            (true, false) => "cusp->tip",
            (false, true) => "mirrored",
            (true, true) => "both flips",
        };
        let name = if opt == paper { "Alg.1" } else { "ours" };
        rasters.push((format!("{name} b={beta:e}"), label, r));
    }
    let tm = Tonemap::new(exposure);
    for (name, label, r) in &rasters {
        for (raster, t) in r.rasters.iter().zip(TIMES) {
            panels.push(caption(
                &tm.to_rgb8(raster),
                &format!("{name} t={t} {label}"),
            )?);
        }
    }
    save(&dir, "fig10.png", &sheet(&panels, TIMES.len()))?;
    Ok(())
}

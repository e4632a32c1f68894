//! Paper Fig. 10: with the paper's Alg. 1 as the subset optimizer, the symmetric cardioid →
//! heart blend flips (mirrors) at β = 10⁻⁴ and not at 2·10⁻⁴, as the paper reports; with ours
//! it does not flip at 10⁻⁴ either. The case of `fig10` (20k photons, a 256² heart, seeds
//! 0–9), measured 2026-12-22 as the share of off-axis photons mirrored
//! ([`HeartCase::flips`]), per seed:
//!
//! | optimizer, β | shares | mean | largest |
//! |---|---|---|---|
//! | Alg. 1, 10⁻⁴ | 0.08 0.88 0.50 0.03 0.12 0.08 0.03 0.54 0.03 0.04 | 0.232 | 0.877 |
//! | Alg. 1, 2·10⁻⁴ | 0.04 0.02 0.08 0.03 0.02 0.05 0.08 0.25 0.01 0.04 | 0.061 | 0.254 |
//! | ours, 10⁻⁴ | 0.17 0.00 0.00 0.05 0.00 0.06 0.03 0.05 0.00 0.11 | 0.047 | 0.172 |
//!
//! So Alg. 1 mirrors seed 1 whole at 10⁻⁴ (seeds 2 and 7 about half); the test asserts one
//! whole flip there, none past half at 2·10⁻⁴ or with ours, and means with about half their
//! measured margins.

use caustic_blend::{Blend, SubsetOptimizer, sources};
use caustic_examples::heart::HeartCase;

const M: usize = 20_000;
const SEEDS: u64 = 10;

/// The mirrored share of each seed.
fn shares(case: &HeartCase, opt: SubsetOptimizer, beta: f64) -> Vec<f64> {
    (0..SEEDS)
        .map(|seed| {
            let photons = sources::cardioid(M, 1000 + seed);
            let p = case.params().beta(beta).seed(seed).optimizer(opt);
            let blend = Blend::new(&photons, case.target.clone(), p).unwrap();
            case.flips(&blend, &photons).unwrap().1
        })
        .collect()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn largest(x: &[f64]) -> f64 {
    x.iter().copied().fold(0.0, f64::max)
}

#[test]
fn alg1_flips_at_the_papers_beta_and_ours_does_not() {
    let case = HeartCase::new(256).unwrap();
    let paper_lo = shares(&case, SubsetOptimizer::PaperGreedy, 1e-4);
    let paper_hi = shares(&case, SubsetOptimizer::PaperGreedy, 2e-4);
    let ours_lo = shares(&case, SubsetOptimizer::Greedy, 1e-4);
    eprintln!(
        "Alg. 1 at 1e-4: {paper_lo:.3?}\nAlg. 1 at 2e-4: {paper_hi:.3?}\nours at 1e-4: {ours_lo:.3?}"
    );
    assert!(
        largest(&paper_lo) > 0.8,
        "Alg. 1 at β = 1e-4: no whole flip"
    );
    assert!(mean(&paper_lo) > 0.15, "Alg. 1 at β = 1e-4: mean share");
    assert!(largest(&paper_hi) < 0.5, "Alg. 1 at β = 2e-4 flipped");
    assert!(mean(&paper_hi) < 0.1, "Alg. 1 at β = 2e-4: mean share");
    assert!(largest(&ours_lo) < 0.5, "ours at β = 1e-4 flipped");
    assert!(mean(&ours_lo) < 0.1, "ours at β = 1e-4: mean share");
}

//! Paper Fig. 8 (C → S and S → C): our blend keeps more structure than LAP and EMD.
//!
//! Margins measured with the default parameters (w = 0.5, β = 4·10⁻⁴, n = 300, λ = 10⁻²),
//! m = 1000 photons, 128² letters, mean over seeds 0–2, and the smallest margin of any one of
//! seeds 0–7 (2026-12-21, code `f49535c`):
//!
//! | case | metric | ours | best of LAP, EMD | mean margin | smallest per-seed margin (8 seeds) |
//! |---|---|---|---|---|---|
//! | C → S | kNN preservation, t = 0.4 | 0.663 | 0.593 | 0.070 | −0.126 (seed 4; the others 0.040–0.072) |
//! | C → S | tearing, t = 0.4 | 0.107 | 0.194 | 0.087 | 0.029 |
//! | C → S | kNN preservation, t = 0.7 | 0.489 | 0.460 | 0.029 | 0.021 |
//! | C → S | tearing, t = 0.7 | 0.292 | 0.332 | 0.040 | 0.029 |
//! | S → C | tearing, t = 0.4 | 0.082 | 0.244 | 0.162 | 0.062 |
//! | S → C | kNN preservation, t = 0.7 | 0.527 | 0.427 | 0.100 | 0.012 |
//! | S → C | tearing, t = 0.7 | 0.216 | 0.403 | 0.188 | 0.079 |
//!
//! The test asserts about half of each mean margin over seeds 0–2. C → S kNN at t = 0.4 is
//! won in that mean but not on every seed: on seed 4 ours keeps 0.126 less than EMD. (When
//! these margins were first measured it was won on all 8 seeds, by 0.033 at least, and C → S
//! kNN at t = 0.7 was not asserted, its smallest margin then 0.003.) Not asserted because not
//! won: S → C kNN at t = 0.4 (ours 0.533 against EMD's 0.554 in the mean; it wins on one seed
//! of 8). With linear paths (w = 0, the figure's setting) ours is only level with LAP and EMD
//! on these metrics (see `examples/src/bin/fig08.rs`).

use caustic_blend::{AssignMethod, Blend, BlendParams, Photons, Target, sources};
use caustic_target::Canvas;

/// Mean (kNN, tearing) at t = 0.4 and 0.7 over seeds 0..3 for one method.
fn measure(src: fn(usize, u64) -> Photons, letter: &str, method: AssignMethod) -> [f64; 4] {
    let target = Target::luma(&Canvas::new(128, 128).text(letter).unwrap());
    let mut acc = [0.0; 4];
    for seed in 0..3u64 {
        let photons = src(1000, seed);
        let p = BlendParams::new().method(method).seed(seed);
        let it = Blend::new(&photons, target.clone(), p)
            .unwrap()
            .iteration(&photons, 0)
            .unwrap();
        for (k, t) in [0.4, 0.7].into_iter().enumerate() {
            let m = it.metrics(&it.at(t).unwrap()).unwrap();
            acc[2 * k] += m.knn_preservation / 3.0;
            acc[2 * k + 1] += m.tearing / 3.0;
        }
    }
    acc
}

fn compare(src: fn(usize, u64) -> Photons, letter: &str) -> ([f64; 4], [f64; 4]) {
    let ours = measure(src, letter, AssignMethod::Ours);
    let (lap, emd) = (
        measure(src, letter, AssignMethod::Lap),
        measure(src, letter, AssignMethod::Emd),
    );
    // the best baseline per metric: highest kNN, lowest tearing
    let best = [
        lap[0].max(emd[0]),
        lap[1].min(emd[1]),
        lap[2].max(emd[2]),
        lap[3].min(emd[3]),
    ];
    eprintln!("{letter}: ours {ours:?}, lap {lap:?}, emd {emd:?}");
    (ours, best)
}

#[test]
fn c_to_s_ours_keeps_more_structure_than_lap_and_emd() {
    let (ours, best) = compare(sources::c_caustic, "S");
    assert!(
        ours[0] > best[0] + 0.04,
        "kNN t=0.4: {} vs {}",
        ours[0],
        best[0]
    );
    assert!(
        ours[1] < best[1] - 0.05,
        "tearing t=0.4: {} vs {}",
        ours[1],
        best[1]
    );
    assert!(
        ours[2] > best[2] + 0.015,
        "kNN t=0.7: {} vs {}",
        ours[2],
        best[2]
    );
    assert!(
        ours[3] < best[3] - 0.02,
        "tearing t=0.7: {} vs {}",
        ours[3],
        best[3]
    );
}

#[test]
fn s_to_c_ours_tears_less_than_lap_and_emd() {
    let (ours, best) = compare(sources::s_caustic, "C");
    assert!(
        ours[1] < best[1] - 0.08,
        "tearing t=0.4: {} vs {}",
        ours[1],
        best[1]
    );
    assert!(
        ours[2] > best[2] + 0.04,
        "kNN t=0.7: {} vs {}",
        ours[2],
        best[2]
    );
    assert!(
        ours[3] < best[3] - 0.08,
        "tearing t=0.7: {} vs {}",
        ours[3],
        best[3]
    );
}

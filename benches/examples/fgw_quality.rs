//! `greedy` against POT's fused Gromov–Wasserstein on fresh instances, beyond the committed
//! fixtures: reads the pairs and POT's rounded permutations written by
//! `benches/peers/fgw_quality.py` and reports, per (β, norm) and overall, how often our
//! energy is above FGW's, by how much, and our time; also each pair where it is above
//! paper-greedy's (Alg. 1, which `greedy` runs as a start only up to m = 128).
//!
//! `cargo run --release -p caustic-benches --example fgw_quality [FILE [ROUNDS]]`
//! (FILE defaults to `target/fgw-quality.json`; ROUNDS sets `Greedy::rounds`, default automatic)

use caustic_assign::{Assigner, EnergyParams, Greedy, Norm, PaperGreedy, energy};
use caustic_benches::median;
use serde_json::Value;

fn points(v: &Value) -> Vec<[f64; 2]> {
    v.as_array()
        .expect("a list of points")
        .iter()
        .map(|p| [p[0].as_f64().expect("x"), p[1].as_f64().expect("y")])
        .collect()
}

/// Per run: (relative difference to FGW's energy, our milliseconds).
type Rows = Vec<(f64, f64)>;

/// (above FGW, pairs, worst relative difference, median relative difference, median ms).
fn summary(rows: &[(f64, f64)]) -> String {
    let rel: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let above = rel.iter().filter(|&&r| r > 1e-12).count();
    format!(
        "above FGW in {above:2} of {:2}, worst {:+.2e}, median {:+.2e} (relative); median {:.1} ms",
        rows.len(),
        rel.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        median(rel.clone()),
        median(rows.iter().map(|r| r.1).collect())
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let file = args
        .get(1)
        .map_or("target/fgw-quality.json", String::as_str);
    let rounds: Option<usize> = args.get(2).map(|s| s.parse().expect("ROUNDS: a count"));
    let text = std::fs::read_to_string(file).unwrap_or_else(|e| {
        panic!("{file}: {e} (write it with python3 benches/peers/fgw_quality.py)")
    });
    let v: Value = serde_json::from_str(&text).expect("the generator's JSON");
    let mut by_setting: Vec<((f64, String), Rows)> = Vec::new();
    let mut fgw_secs = Vec::new();
    let mut above_paper = Vec::new();
    for (k, case) in v["cases"].as_array().expect("cases").iter().enumerate() {
        let (a, b) = (points(&case["source"]), points(&case["target"]));
        for e in case["energies"].as_array().expect("energies") {
            let beta = e["beta"].as_f64().expect("beta");
            let name = e["norm"].as_str().expect("norm").to_string();
            let norm: Norm = name.parse().expect("a norm");
            let perm: Vec<usize> = e["fgw_perm"]
                .as_array()
                .expect("fgw_perm")
                .iter()
                .map(|x| x.as_u64().expect("an index") as usize)
                .collect();
            let fgw = energy(&a, &b, &perm, EnergyParams::new(beta).norm(norm))
                .expect("FGW's permutation")
                .energy;
            let mut g = Greedy::new().beta(beta).norm(norm);
            if let Some(r) = rounds {
                g = g.rounds(r);
            }
            let t = std::time::Instant::now();
            let ours = g.assign(&a, &b).expect("a valid pair").info.energy;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let rel = (ours - fgw) / fgw;
            let paper = PaperGreedy::new()
                .beta(beta)
                .norm(norm)
                .assign(&a, &b)
                .expect("a valid pair")
                .info
                .energy;
            if ours > paper * (1.0 + 1e-12) {
                above_paper.push(format!(
                    "pair {k} β = {beta:.0e} {name}: greedy {ours:.6} paper-greedy {paper:.6}"
                ));
            }
            println!(
                "pair {k:2} ({:7}, m = {}) β = {beta:.0e} {name:9}: greedy {ours:.6} FGW {fgw:.6} ({rel:+.2e}) {ms:6.1} ms",
                case["kind"].as_str().unwrap_or("?"),
                a.len()
            );
            fgw_secs.push(e["fgw_seconds"].as_f64().unwrap_or(f64::NAN));
            match by_setting.iter_mut().find(|s| s.0 == (beta, name.clone())) {
                Some(s) => s.1.push((rel, ms)),
                None => by_setting.push(((beta, name), vec![(rel, ms)])),
            }
        }
    }
    for ((beta, name), rows) in &by_setting {
        println!("β = {beta:.0e} {name:9}: {}", summary(rows));
    }
    let all: Rows = by_setting.iter().flat_map(|s| s.1.clone()).collect();
    println!(
        "all ({} pairs × settings): {}; POT FGW median {:.1} ms (its run, Python)",
        all.len(),
        summary(&all),
        median(fgw_secs) * 1e3
    );
    println!(
        "above paper-greedy's energy in {} of {}{}",
        above_paper.len(),
        all.len(),
        if above_paper.is_empty() { "" } else { ":" }
    );
    for line in &above_paper {
        println!("  {line}");
    }
}

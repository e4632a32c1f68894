//! `caustic assign` and `caustic energy` (DESIGN.md §4).

use std::path::{Path, PathBuf};
use std::time::Instant;

use caustic_assign::{
    AssignError, AssignInfo, Assigner, Emd, EnergyParams, Greedy, Lap, Norm, PaperGreedy, Side,
    Sinkhorn, Transport,
};
use clap::{Args, ValueEnum};
use serde_json::json;

use crate::error::{CliError, CliResult, num};
use crate::io::{PointSet, check_output, read_perm, read_points, write_npy_f64, write_npy_i64};

/// Assignment methods on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Our structure-preserving optimizer (default).
    Greedy,
    /// Alg. 1 of the paper, exactly as stated.
    PaperGreedy,
    /// Exact linear assignment on Euclidean costs (β = 1).
    Lap,
    /// Exact optimal transport (network simplex); writes a plan.
    Emd,
    /// Entropic optimal transport (log-domain Sinkhorn); writes a plan.
    Sinkhorn,
}

/// Matrix norms of the structure term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum NormArg {
    /// S = ‖D_A − D_B(σ)‖_F (default, the paper's).
    #[default]
    Frobenius,
    /// S = ‖D_A − D_B(σ)‖_F².
    Squared,
}

impl From<NormArg> for Norm {
    fn from(n: NormArg) -> Norm {
        match n {
            NormArg::Frobenius => Norm::Frobenius,
            NormArg::Squared => Norm::Squared,
        }
    }
}

/// `caustic assign`: assign a source point set to a target point set.
#[derive(Debug, Args)]
pub struct AssignArgs {
    /// Source points A: .npy (m, 2) or (m, 3) with a weight column, or .csv x,y[,w].
    #[arg(long, value_name = "A")]
    pub source: PathBuf,
    /// Target points B, same formats.
    #[arg(long, value_name = "B")]
    pub target: PathBuf,
    /// Assignment method.
    #[arg(long, value_enum, default_value_t = Method::Greedy)]
    pub method: Method,
    /// Weight β of displacement against structure, in [0, 1].
    #[arg(long, default_value_t = caustic_assign::DEFAULT_BETA, allow_hyphen_values = true)]
    pub beta: f64,
    /// Norm of the structure term.
    #[arg(long, value_enum, default_value_t)]
    pub norm: NormArg,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 0, allow_hyphen_values = true, value_parser = crate::cmd::blend::whole::<u64>)]
    pub seed: u64,
    /// Entropic regularization ε of `sinkhorn`.
    #[arg(long, default_value_t = 1e-2, allow_hyphen_values = true)]
    pub reg: f64,
    /// Output: int64 permutation (greedy, paper-greedy, lap) or float64 (k, 3) plan (emd,
    /// sinkhorn) as .npy, or as CSV text when named .csv or .txt.
    #[arg(long, value_name = "P")]
    pub out: Option<PathBuf>,
    /// Print one JSON object with the result on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `caustic energy`: evaluate E(σ) of a given permutation.
#[derive(Debug, Args)]
pub struct EnergyArgs {
    /// Source points A.
    #[arg(long, value_name = "A")]
    pub source: PathBuf,
    /// Target points B.
    #[arg(long, value_name = "B")]
    pub target: PathBuf,
    /// Permutation: .npy (m,) of integers (or whole floats) or .csv one index a line;
    /// perm[i] = target of source i.
    #[arg(long, value_name = "P")]
    pub perm: PathBuf,
    /// β in [0, 1].
    #[arg(long, default_value_t = caustic_assign::DEFAULT_BETA, allow_hyphen_values = true)]
    pub beta: f64,
    /// Norm of the structure term.
    #[arg(long, value_enum, default_value_t)]
    pub norm: NormArg,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn check_beta(beta: f64) -> CliResult<()> {
    if beta.is_finite() && (0.0..=1.0).contains(&beta) {
        Ok(())
    } else {
        Err(CliError::msg(format!(
            "--beta {} is outside [0, 1]",
            num(beta)
        )))
    }
}

/// `x` with `digits` decimals when that is short, else in exponent form with as many
/// (`{:.6}` of 1e20 spells out 27 digits, of 1e-9 only zeros).
pub(crate) fn fixed(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x:.digits$}")
    } else {
        format!("{x:.digits$e}")
    }
}

/// Turn a library error into one line naming the file it concerns.
fn explain(e: AssignError, source: &Path, target: &Path) -> CliError {
    let file = |side: Side| match side {
        Side::Source => source,
        Side::Target => target,
    };
    match e {
        AssignError::Empty(side) => CliError::file(file(side), "the point set is empty"),
        AssignError::SizeMismatch {
            source_len,
            target_len,
        } => CliError::file(
            target,
            format!(
                "has {target_len} points but the source {} has {source_len}: this method needs equal sizes",
                source.display()
            ),
        ),
        AssignError::NonFinite { side, index, .. } => CliError::file(
            file(side),
            format!("point {index} has a non-finite coordinate"),
        ),
        AssignError::OutOfRange { side, index, x, y } => CliError::file(
            file(side),
            format!(
                "point {index} = ({}, {}) has a coordinate of magnitude above 1e150 (squared distances would overflow)",
                num(x),
                num(y)
            ),
        ),
        AssignError::TooLarge {
            method,
            rows,
            cols,
            max,
        } => {
            let gb = rows as f64 * cols as f64 * 8e-9;
            if rows == cols {
                CliError::file(
                    source,
                    format!(
                        "has {rows} points: {method} needs dense {rows} × {rows} matrices ({} GB each); at most {max} points are supported (blend's subset pipeline handles more)",
                        num(gb)
                    ),
                )
            } else {
                CliError::file(
                    if rows >= cols { source } else { target },
                    format!(
                        "{rows} source × {cols} target points are too many for {method}: its dense matrices would take {} GB each; at most {max} × {max} pairs are supported",
                        num(gb)
                    ),
                )
            }
        }
        AssignError::BadWeight { side, index, value } => CliError::file(
            file(side),
            format!(
                "weight {index} is {}: weights must be finite and non-negative with a positive sum",
                num(value)
            ),
        ),
        AssignError::WeightCount { side, .. } => CliError::file(file(side), e.to_string()),
        AssignError::TinyExtent { side, extent } => CliError::file(
            file(side),
            format!(
                "the points span only {extent:.3e}, below {}: squared distances would underflow (scale the points up)",
                num(caustic_assign::MIN_EXTENT)
            ),
        ),
        other => CliError::msg(other.to_string()),
    }
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::Greedy => "greedy",
        Method::PaperGreedy => "paper-greedy",
        Method::Lap => "lap",
        Method::Emd => "emd",
        Method::Sinkhorn => "sinkhorn",
    }
}

/// Normalize a weight column to total mass 1 (both sides of a transport must balance).
fn normalized(set: &PointSet, path: &Path) -> CliResult<Vec<f64>> {
    let m = set.points.len();
    match &set.weights {
        None => Ok(vec![1.0 / m as f64; m]),
        Some(w) => {
            if let Some((i, &v)) = w.iter().enumerate().find(|(_, v)| v.is_nan() || **v < 0.0) {
                return Err(CliError::file(
                    path,
                    format!("weight {i} is {}: weights must be non-negative", num(v)),
                ));
            }
            let total: f64 = w.iter().sum();
            if total.is_nan() || total <= 0.0 || total.is_infinite() {
                return Err(CliError::file(
                    path,
                    format!(
                        "the weights sum to {}: need a positive finite total",
                        num(total)
                    ),
                ));
            }
            Ok(w.iter().map(|v| v / total).collect())
        }
    }
}

/// Run `caustic assign`.
pub fn run_assign(args: &AssignArgs) -> CliResult<()> {
    check_beta(args.beta)?;
    if args.method == Method::Sinkhorn
        && (args.reg.is_nan() || args.reg <= 0.0 || args.reg.is_infinite())
    {
        return Err(CliError::msg(format!(
            "--reg {} must be positive and finite",
            num(args.reg)
        )));
    }
    if let Some(out) = &args.out {
        check_output(out)?;
    }
    let a = read_points(&args.source)?;
    let b = read_points(&args.target)?;
    let norm: Norm = args.norm.into();
    let name = method_name(args.method);
    let start = Instant::now();
    let (src, tgt) = (&args.source, &args.target);

    let transport = matches!(args.method, Method::Emd | Method::Sinkhorn);
    let weighted = a.weights.is_some() || b.weights.is_some();
    if transport && (weighted || a.points.len() != b.points.len()) {
        // general transport: a plan between weighted sets of any sizes
        let (wa, wb) = (normalized(&a, src)?, normalized(&b, tgt)?);
        let plan = match args.method {
            Method::Emd => Emd::new().transport(&a.points, &wa, &b.points, &wb),
            _ => sinkhorn(args.reg).transport(&a.points, &wa, &b.points, &wb),
        }
        .map_err(|e| explain(e, src, tgt))?;
        let seconds = start.elapsed().as_secs_f64();
        if let Some(out) = &args.out {
            let flat: Vec<f64> = plan
                .entries
                .iter()
                .flat_map(|e| [e.i as f64, e.j as f64, e.mass])
                .collect();
            write_npy_f64(out, plan.entries.len(), 3, &flat)?;
        }
        eprintln!(
            "{name}: {} → {} points, {} plan entries, cost {}, marginal error {:.1e}, {:.3} s",
            a.points.len(),
            b.points.len(),
            plan.entries.len(),
            fixed(plan.cost, 6),
            plan.marginal_error,
            seconds
        );
        if args.method == Method::Sinkhorn && plan.iterations >= SINKHORN_MAX_ITERATIONS {
            unconverged(args.reg, plan.iterations, Some(plan.marginal_error));
        }
        if args.json {
            let v = json!({
                "method": name, "m": a.points.len(), "n": b.points.len(),
                "energy": null, "structure": null, "displacement": null,
                "beta": args.beta, "norm": norm.as_str(), "cost": plan.cost,
                "entries": plan.entries.len(), "marginal_error": plan.marginal_error,
                "iterations": plan.iterations, "seconds": seconds,
            });
            super::print_json(&v)?;
        }
        return Ok(());
    }
    if weighted {
        eprintln!("{name}: the weight column is ignored (the assignment is a bijection)");
    }
    let assigner: Box<dyn Assigner> = match args.method {
        Method::Greedy => Box::new(Greedy::new().beta(args.beta).norm(norm).seed(args.seed)),
        Method::PaperGreedy => Box::new(PaperGreedy::new().beta(args.beta).norm(norm)),
        Method::Lap => Box::new(Lap::new().beta(args.beta).norm(norm)),
        Method::Emd => Box::new(Emd::new().beta(args.beta).norm(norm)),
        Method::Sinkhorn => Box::new(sinkhorn(args.reg).beta(args.beta).norm(norm)),
    };
    let r = assigner
        .assign(&a.points, &b.points)
        .map_err(|e| explain(e, src, tgt))?;
    if let Some(out) = &args.out {
        match (&r.plan, transport) {
            (Some(plan), true) => {
                let flat: Vec<f64> = plan
                    .iter()
                    .flat_map(|e| [e.i as f64, e.j as f64, e.mass])
                    .collect();
                write_npy_f64(out, plan.len(), 3, &flat)?;
            }
            _ => {
                let perm: Vec<i64> = r.perm.iter().map(|&j| j as i64).collect();
                write_npy_i64(out, &perm)?;
            }
        }
    }
    let i = &r.info;
    if args.method == Method::Sinkhorn && i.iterations >= SINKHORN_MAX_ITERATIONS {
        unconverged(args.reg, i.iterations, i.marginal_error);
    }
    eprintln!(
        "{name}: m = {}, E = {} (S = {}, L = {}), β = {}, {}, {:.3} s{}",
        i.m,
        fixed(i.energy, 6),
        fixed(i.structure, 6),
        fixed(i.displacement, 6),
        num(i.beta),
        i.norm,
        i.seconds,
        args.out
            .as_ref()
            .map(|p| format!(", wrote {}", p.display()))
            .unwrap_or_default()
    );
    if args.json {
        super::print_json(&bijective_json(name, i))?;
    }
    Ok(())
}

/// `assign --json` of a bijective run: `cost` for the baselines, `marginal_error` for the
/// transport methods (their plan's, so an unconverged Sinkhorn shows).
fn bijective_json(name: &str, i: &AssignInfo) -> serde_json::Value {
    let mut v = json!({
        "method": name, "m": i.m, "energy": i.energy, "structure": i.structure,
        "displacement": i.displacement, "beta": i.beta, "norm": i.norm.as_str(),
        "iterations": i.iterations, "seconds": i.seconds,
    });
    if let Some(c) = i.cost {
        v["cost"] = json!(c);
    }
    if let Some(e) = i.marginal_error {
        v["marginal_error"] = json!(e);
    }
    v
}

/// Run `caustic energy`.
pub fn run_energy(args: &EnergyArgs) -> CliResult<()> {
    check_beta(args.beta)?;
    let a = read_points(&args.source)?;
    let b = read_points(&args.target)?;
    let perm = read_perm(&args.perm)?;
    let start = Instant::now();
    if perm.len() != a.points.len() {
        return Err(CliError::file(
            &args.perm,
            format!(
                "has {} entries but the source has {} points",
                perm.len(),
                a.points.len()
            ),
        ));
    }
    let params = EnergyParams::new(args.beta).norm(args.norm.into());
    let e = caustic_assign::energy(&a.points, &b.points, &perm, params).map_err(|e| match e {
        AssignError::InvalidPermutation(msg) => {
            CliError::file(&args.perm, format!("not a permutation: {msg}"))
        }
        other => explain(other, &args.source, &args.target),
    })?;
    let seconds = start.elapsed().as_secs_f64();
    eprintln!(
        "E = {} (S = {}, L = {}), β = {}, {}",
        fixed(e.energy, 9),
        fixed(e.structure, 9),
        fixed(e.displacement, 9),
        num(args.beta),
        params.norm
    );
    if args.json {
        let v = json!({
            "method": "energy", "m": a.points.len(), "energy": e.energy, "structure": e.structure,
            "displacement": e.displacement, "beta": args.beta, "norm": params.norm.as_str(),
            "seconds": seconds,
        });
        super::print_json(&v)?;
    }
    Ok(())
}

/// Sinkhorn's iteration cap here (the library's default).
const SINKHORN_MAX_ITERATIONS: usize = 10_000;

fn sinkhorn(reg: f64) -> Sinkhorn {
    Sinkhorn::new()
        .reg(reg)
        .max_iterations(SINKHORN_MAX_ITERATIONS)
}

/// Sinkhorn stopped at its cap before its marginals met the tolerance: the plan is returned
/// (as POT does), with a warning, since small ε converges slowly.
fn unconverged(reg: f64, iterations: usize, marginal_error: Option<f64>) {
    eprintln!(
        "sinkhorn: warning: not converged in {iterations} iterations{} at --reg {}; \
         a larger --reg converges faster",
        marginal_error
            .map(|e| format!(" (marginal error {e:.1e})"))
            .unwrap_or_default(),
        num(reg)
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bijective_json_gives_the_marginal_error_of_transport_methods() {
        let a: Vec<[f64; 2]> = (0..12).map(|k| [k as f64 * 0.1, (k % 3) as f64]).collect();
        let b: Vec<[f64; 2]> = a.iter().map(|p| [p[1] * 0.3, p[0] + 0.05]).collect();
        // ε = 10⁻⁶ does not converge in 50 iterations: the plan is far off its marginals
        let s = Sinkhorn::new().reg(1e-6).max_iterations(50);
        let s = s.assign(&a, &b).unwrap();
        let v = bijective_json("sinkhorn", &s.info);
        assert!(v["marginal_error"].as_f64().unwrap() > 1e-3, "{v}");
        assert!(v["cost"].is_f64());
        let e = Emd::new().assign(&a, &b).unwrap();
        assert_eq!(bijective_json("emd", &e.info)["marginal_error"], 0.0);
        let l = Lap::new().assign(&a, &b).unwrap();
        let v = bijective_json("lap", &l.info);
        assert!(
            v.get("marginal_error").is_none() && v["cost"].is_f64(),
            "{v}"
        );
    }
}

//! `caustic refine` (DESIGN.md §4): the refinement h: I → B of paper §5.2 (Alg. 2,
//! farthest closest point) and the alternatives of §8.2, from caustic-refine.

use std::path::{Path, PathBuf};
use std::time::Instant;

use caustic_refine::{
    Bidirectional, FarthestClosest, InverseCdf, Matching, RandomPermutation, RefineError, Refiner,
    Side,
};
use clap::{Args, ValueEnum};
use serde_json::json;

use crate::cmd::assign::fixed;
use crate::error::{CliError, CliResult, num};
use crate::io::{PointSet, check_output, read_points, write_npy_f64, write_npy_i64};

/// Refinement methods on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Alg. 2: repeatedly match the i farthest from its closest remaining b (default).
    FarthestClosest,
    /// A seeded uniform random bijection.
    Random,
    /// Pair I and B through a shared ξ of grid CDFs (2048 × 2048).
    InverseCdf,
    /// Closest point both ways; not bijective, writes a plan.
    Bidirectional,
}

/// `caustic refine`: map interpolated photons I onto target samples B.
#[derive(Debug, Args)]
pub struct RefineArgs {
    /// The interpolated photons I = y(A): .npy (m, 2) or .csv x,y (a weight column is ignored).
    #[arg(long, value_name = "I")]
    pub from: PathBuf,
    /// The target samples B, same formats.
    #[arg(long, value_name = "B")]
    pub to: PathBuf,
    /// Refinement method.
    #[arg(long, value_enum, default_value_t = Method::FarthestClosest)]
    pub method: Method,
    /// Seed of `random`.
    #[arg(long, default_value_t = 0, allow_hyphen_values = true, value_parser = crate::cmd::blend::whole::<u64>)]
    pub seed: u64,
    /// Output: int64 (m,) .npy with H[i] = index in B of h(I[i]); for `bidirectional` a
    /// float64 (k, 3) plan of rows (i, j, weight); CSV text when named .csv or .txt.
    #[arg(long, value_name = "H")]
    pub out: PathBuf,
    /// Print one JSON object with the result on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Turn a refinement error into one line naming the file it concerns.
fn explain(e: RefineError, from: &Path, to: &Path) -> CliError {
    let file = |side: Side| match side {
        Side::From => from,
        Side::To => to,
    };
    match e {
        RefineError::Empty(side) => CliError::file(file(side), "the point set is empty"),
        RefineError::SizeMismatch { from_len, to_len } => CliError::file(
            to,
            format!(
                "has {to_len} points but {} has {from_len}: this method needs equal sizes",
                from.display()
            ),
        ),
        RefineError::NonFinite { side, index, .. } => CliError::file(
            file(side),
            format!("point {index} has a non-finite coordinate"),
        ),
        RefineError::OutOfRange { side, index, x, y } => CliError::file(
            file(side),
            format!(
                "point {index} = ({}, {}) has a coordinate of magnitude above 1e150 (squared distances would overflow)",
                num(x),
                num(y)
            ),
        ),
        RefineError::TooLarge { side, len, max } => CliError::file(
            file(side),
            format!("has {len} points; at most {max} are supported"),
        ),
        other => CliError::msg(other.to_string()),
    }
}

fn read(path: &Path) -> CliResult<PointSet> {
    let set = read_points(path)?;
    if set.weights.is_some() {
        eprintln!("refine: the third column of {} is ignored", path.display());
    }
    Ok(set)
}

/// Run `caustic refine`.
pub fn run(args: &RefineArgs) -> CliResult<()> {
    check_output(&args.out)?;
    let start = Instant::now();
    let from = read(&args.from)?;
    let to = read(&args.to)?;
    let refiner: Box<dyn Refiner> = match args.method {
        Method::FarthestClosest => Box::new(FarthestClosest::new()),
        Method::Random => Box::new(RandomPermutation::new().seed(args.seed)),
        Method::InverseCdf => Box::new(InverseCdf::new()),
        Method::Bidirectional => Box::new(Bidirectional::new()),
    };
    let r = refiner
        .refine(&from.points, &to.points)
        .map_err(|e| explain(e, &args.from, &args.to))?;
    let entries = match &r.matching {
        Matching::Bijection(perm) => {
            let h: Vec<i64> = perm.iter().map(|&j| j as i64).collect();
            write_npy_i64(&args.out, &h)?;
            None
        }
        Matching::Plan(plan) => {
            let flat: Vec<f64> = plan
                .iter()
                .flat_map(|e| [e.i as f64, e.j as f64, e.weight])
                .collect();
            write_npy_f64(&args.out, plan.len(), 3, &flat)?;
            Some(plan.len())
        }
    };
    let seconds = start.elapsed().as_secs_f64();
    let i = &r.info;
    eprintln!(
        "{}: {} → {} points{}, displacement {}, max distance {}, {:.3} s; wrote {}",
        i.method,
        i.m,
        i.n,
        entries
            .map(|k| format!(", {k} plan entries"))
            .unwrap_or_default(),
        fixed(i.displacement, 6),
        fixed(i.max_distance, 6),
        i.seconds,
        args.out.display()
    );
    if args.json {
        let mut v = json!({
            "method": i.method, "m": i.m, "n": i.n, "bijective": refiner.is_bijective(),
            "displacement": i.displacement, "max_distance": i.max_distance,
            "queries": i.queries, "refine_seconds": i.seconds, "seconds": seconds,
        });
        if args.method == Method::Random {
            v["seed"] = json!(args.seed);
        }
        if let Some(k) = entries {
            v["entries"] = json!(k);
        }
        super::print_json(&v)?;
    }
    Ok(())
}

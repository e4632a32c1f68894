//! `caustic tps` (DESIGN.md §4): fit the thin-plate spline y on centers C → values V
//! (caustic-rbf, paper §5.2) and evaluate it at X.

use std::path::{Path, PathBuf};
use std::time::Instant;

use caustic_rbf::{Input, RbfError, Tps};
use clap::Args;
use serde_json::json;

use crate::error::{CliError, CliResult, num};
use crate::io::{check_output, read_points, read_xy, write_npy_f64};

/// `caustic tps`: fit a thin-plate spline and evaluate it.
#[derive(Debug, Args)]
pub struct TpsArgs {
    /// Centers ā_i: .npy float (n, 2) or .csv x,y.
    #[arg(long, value_name = "C")]
    pub centers: PathBuf,
    /// Values y(ā_i), one per center: .npy float (n, 2) or .csv x,y.
    #[arg(long, value_name = "V")]
    pub values: PathBuf,
    /// Points at which to evaluate y: .npy (k, 2) or .csv x,y (a weight column is ignored).
    #[arg(long, value_name = "X")]
    pub eval: PathBuf,
    /// Output: float64 (k, 2) .npy, y at every point of X (CSV text when named .csv or .txt).
    #[arg(long, value_name = "Y")]
    pub out: PathBuf,
    /// Smoothing λ ≥ 0 (0 interpolates the centers exactly).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub smoothing: f64,
    /// Print one JSON object with the result on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Turn a spline error into one line naming the file it concerns.
fn explain(e: RbfError, args: &TpsArgs) -> CliError {
    let file = |input: Input| -> &Path {
        match input {
            Input::Center => &args.centers,
            Input::Value => &args.values,
            Input::Point => &args.eval,
        }
    };
    match e {
        RbfError::LengthMismatch { centers, values } => CliError::file(
            &args.values,
            format!(
                "has {values} values but {} has {centers} centers: one value per center is needed",
                args.centers.display()
            ),
        ),
        RbfError::NonFinite { input, index, .. } => CliError::file(
            file(input),
            format!("{input} {index} has a non-finite coordinate"),
        ),
        RbfError::BadSmoothing(s) => CliError::msg(format!(
            "--smoothing {} must be finite and non-negative",
            num(s)
        )),
        RbfError::TooFar { index, x, y } => CliError::file(
            &args.eval,
            format!(
                "point {index} = ({}, {}) is too far from the centers (more than 1e100 times their extent): the spline overflows there",
                num(x),
                num(y)
            ),
        ),
        RbfError::Overflow { index, x, y } => CliError::file(
            &args.eval,
            format!(
                "the spline overflows at point {index} = ({}, {}): its value is not finite (are the values in {} huge?)",
                num(x),
                num(y),
                args.values.display()
            ),
        ),
        RbfError::TooManyCenters { n, max } => CliError::file(
            &args.centers,
            format!(
                "has {n} centers: the fit is a dense {0} × {0} solve; at most {max} centers are supported",
                n + 6
            ),
        ),
        // every degenerate-center error concerns the centers file
        e @ (RbfError::TooFewCenters(_)
        | RbfError::DuplicateCenters { .. }
        | RbfError::Collinear { .. }
        | RbfError::OnConic { .. }
        | RbfError::Extent(_)
        | RbfError::TinyExtent(_)
        | RbfError::Singular { .. }) => CliError::file(&args.centers, e.to_string()),
        other => CliError::msg(other.to_string()),
    }
}

/// Run `caustic tps`.
pub fn run(args: &TpsArgs) -> CliResult<()> {
    let lambda = args.smoothing;
    if !(lambda.is_finite() && lambda >= 0.0) {
        return Err(CliError::msg(format!(
            "--smoothing {} must be finite and non-negative",
            num(lambda)
        )));
    }
    check_output(&args.out)?;
    let start = Instant::now();
    let centers = read_xy(&args.centers)?;
    let values = read_xy(&args.values)?;
    let eval = read_points(&args.eval)?;
    if eval.weights.is_some() {
        eprintln!(
            "tps: the third column of {} is ignored",
            args.eval.display()
        );
    }
    let spline = Tps::new()
        .smoothing(lambda)
        .fit(&centers, &values)
        .map_err(|e| explain(e, args))?;
    let t_eval = Instant::now();
    let y = spline
        .evaluate(&eval.points)
        .map_err(|e| explain(e, args))?;
    let eval_seconds = t_eval.elapsed().as_secs_f64();
    let flat: Vec<f64> = y.iter().flatten().copied().collect();
    write_npy_f64(&args.out, y.len(), 2, &flat)?;
    let seconds = start.elapsed().as_secs_f64();
    let info = spline.info();
    eprintln!(
        "tps: {} centers, λ = {}, residual {:.1e}, rcond {:.1e}, fit {:.3} s; {} points in {:.3} s; wrote {}",
        info.n,
        num(info.smoothing),
        info.residual,
        info.rcond,
        info.seconds,
        y.len(),
        eval_seconds,
        args.out.display()
    );
    if args.json {
        let v = json!({
            "method": "tps", "m": info.n, "k": y.len(), "smoothing": info.smoothing,
            "residual": info.residual, "rcond": info.rcond, "fit_seconds": info.seconds,
            "eval_seconds": eval_seconds, "seconds": seconds,
        });
        super::print_json(&v)?;
    }
    Ok(())
}

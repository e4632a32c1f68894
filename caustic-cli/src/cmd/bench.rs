//! `caustic bench`: the paper's assignment benchmarks as JSON figures and PNG plots.
//!
//! - `recovery` (§8.5, Fig. 12): permutation-recovery score vs n for several β;
//! - `runtime` (§8.6, Fig. 13): seconds of the subset assignment vs n.

use std::path::{Path, PathBuf};

use caustic_benches::paper::{self, RecoveryMethod};
use clap::{Args, Subcommand};
use plotters::prelude::*;
use serde_json::json;

use crate::cmd::assign::fixed;
use crate::error::{CliError, CliResult, num};
use crate::io::write_atomic;

/// Which benchmark.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Fig. 12: recover a randomly permuted caustic; score = 1 − E(σ)/E(random).
    Recovery(RecoveryArgs),
    /// Fig. 13: seconds of the default optimizer and of Alg. 1 vs n.
    Runtime(RuntimeArgs),
}

/// Options of `caustic bench recovery`.
#[derive(Debug, Args)]
pub struct RecoveryArgs {
    /// Point counts n (at least 4 each).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "50,100,200,300",
        allow_hyphen_values = true
    )]
    pub sizes: Vec<usize>,
    /// Values of β.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1e-4,4e-4,4e-3",
        allow_hyphen_values = true
    )]
    pub betas: Vec<f64>,
    /// Seeds per (n, β): 0..seeds.
    #[arg(long, default_value_t = 20, allow_hyphen_values = true)]
    pub seeds: u64,
    /// Output directory (recovery.json, recovery.png).
    #[arg(long, default_value = "caustic-bench")]
    pub out: PathBuf,
    /// Also print the JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Options of `caustic bench runtime`.
#[derive(Debug, Args)]
pub struct RuntimeArgs {
    /// Point counts n.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "10,50,100,200,300,500,1000",
        allow_hyphen_values = true
    )]
    pub sizes: Vec<usize>,
    /// Repetitions per point (the median is reported), at least 1.
    #[arg(long, default_value_t = 3, allow_hyphen_values = true)]
    pub reps: usize,
    /// Largest n at which Alg. 1 runs (it is O(n³) per sweep: about 1.4 s at n = 1000 and
    /// 40 s at 2000 on 2 cores).
    #[arg(long, default_value_t = 1000, allow_hyphen_values = true)]
    pub max_paper_n: usize,
    /// Output directory (runtime.json, runtime.png).
    #[arg(long, default_value = "caustic-bench")]
    pub out: PathBuf,
    /// Also print the JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Run a benchmark.
pub fn run(cmd: &BenchCommand) -> CliResult<()> {
    match cmd {
        BenchCommand::Recovery(a) => recovery(a),
        BenchCommand::Runtime(a) => runtime(a),
    }
}

/// The output directory, created if needed; returns the folders this run created (so that a
/// failed run can remove them again, see [`discard_dir`]).
fn prepare_dir(dir: &Path) -> CliResult<Vec<PathBuf>> {
    if dir.exists() && !dir.is_dir() {
        return Err(CliError::file(dir, "exists and is not a directory"));
    }
    super::create_dirs(dir)
}

/// After a failure: remove the folders this run created, where they are empty.
fn discard_dir<T>(created: &[PathBuf], result: CliResult<T>) -> CliResult<T> {
    if result.is_err() {
        super::remove_created(created);
    }
    result
}

/// Point counts: each from `min` (the smallest n the benchmark means something at) to
/// [`MAX_DENSE_POINTS`](caustic_assign::MAX_DENSE_POINTS).
fn check_sizes(sizes: &[usize], min: usize, why: &str) -> CliResult<()> {
    if sizes.is_empty() {
        return Err(CliError::msg("--sizes needs at least one point count"));
    }
    let max = caustic_assign::MAX_DENSE_POINTS;
    if let Some(&n) = sizes.iter().find(|&&n| n < min) {
        return Err(CliError::msg(format!(
            "--sizes {n}: {why} needs at least {min} points"
        )));
    }
    if let Some(&n) = sizes.iter().find(|&&n| n > max) {
        return Err(CliError::msg(format!(
            "--sizes {n}: the assignment holds dense n × n matrices, at most {max} points are supported"
        )));
    }
    Ok(())
}

fn recovery(args: &RecoveryArgs) -> CliResult<()> {
    // With n < 4 a random permutation is too often the true one, and E(random) = 0 makes
    // the score 1 − E(σ)/E(random) undefined.
    check_sizes(&args.sizes, 4, "recovery")?;
    for &b in &args.betas {
        if !(b.is_finite() && (0.0..=1.0).contains(&b)) {
            return Err(CliError::msg(format!(
                "--betas {} is outside [0, 1]",
                num(b)
            )));
        }
    }
    if args.betas.is_empty() {
        return Err(CliError::msg("--betas needs at least one value"));
    }
    if args.seeds == 0 {
        return Err(CliError::msg("--seeds must be at least 1"));
    }
    let created = prepare_dir(&args.out)?;
    discard_dir(&created, recovery_in(args))
}

fn recovery_in(args: &RecoveryArgs) -> CliResult<()> {
    let methods = [
        RecoveryMethod::Greedy,
        RecoveryMethod::GreedyNoLapStart,
        RecoveryMethod::GreedyIdentityStart,
        RecoveryMethod::PaperGreedy,
    ];
    let start = std::time::Instant::now();
    let mut rows = Vec::new();
    for &n in &args.sizes {
        eprintln!("recovery: n = {n} …");
        rows.extend(paper::recovery(&[n], &args.betas, args.seeds, &methods));
    }
    if let Some(r) = rows
        .iter()
        .find(|r| !(r.mean.is_finite() && r.min.is_finite()))
    {
        return Err(CliError::msg(format!(
            "recovery: the score of {} at n = {}, β = {} is not finite (the random permutations' energy is 0); nothing written",
            r.method,
            r.n,
            num(r.beta)
        )));
    }
    for r in &rows {
        eprintln!(
            "  n = {:5}  β = {:7.1e}  {:24}  mean {:7.3}%  min {:7.3}%  {:.4} s",
            r.n,
            r.beta,
            r.method,
            100.0 * r.mean,
            100.0 * r.min,
            r.mean_seconds
        );
    }
    let v = json!({
        "benchmark": "recovery", "figure": "Fig. 12", "seeds": args.seeds,
        "seconds": start.elapsed().as_secs_f64(),
        "rows": rows.iter().map(|r| json!({
            "n": r.n, "beta": r.beta, "method": r.method, "mean_score": r.mean,
            "min_score": r.min, "scores": r.scores, "mean_seconds": r.mean_seconds,
        })).collect::<Vec<_>>(),
    });
    let json_path = args.out.join("recovery.json");
    let series: Vec<(String, Vec<(f64, f64)>)> = methods
        .iter()
        .flat_map(|m| args.betas.iter().map(move |&b| (*m, b)))
        .map(|(m, b)| {
            let pts = rows
                .iter()
                .filter(|r| r.method == m.name() && r.beta == b)
                .map(|r| (r.n as f64, 100.0 * r.mean))
                .collect();
            (format!("{} β={b:.0e}", m.name()), pts)
        })
        .collect();
    let png = args.out.join("recovery.png");
    let image = plot(
        &png,
        "Permutation recovery (Fig. 12)",
        "subset size n",
        "score (%)",
        &series,
        false,
    )?;
    write_both(&json_path, &v, &png, &image)?;
    eprintln!("wrote {} and {}", json_path.display(), png.display());
    if args.json {
        super::print_json(&v)?;
    }
    Ok(())
}

fn runtime(args: &RuntimeArgs) -> CliResult<()> {
    check_sizes(&args.sizes, 1, "runtime")?;
    if args.reps == 0 {
        return Err(CliError::msg("--reps must be at least 1"));
    }
    let created = prepare_dir(&args.out)?;
    discard_dir(&created, runtime_in(args))
}

fn runtime_in(args: &RuntimeArgs) -> CliResult<()> {
    let start = std::time::Instant::now();
    let mut rows = Vec::new();
    for &n in &args.sizes {
        eprintln!("runtime: n = {n} …");
        let r = paper::runtime(&[n], args.reps, args.max_paper_n);
        for row in &r {
            eprintln!(
                "  n = {:5}  {:13}  median {:.4} s  E = {}",
                row.n,
                row.method,
                row.median_seconds,
                fixed(row.energy, 6)
            );
        }
        rows.extend(r);
    }
    let v = json!({
        "benchmark": "runtime", "figure": "Fig. 13", "reps": args.reps,
        "seconds": start.elapsed().as_secs_f64(),
        "rows": rows.iter().map(|r| json!({
            "n": r.n, "method": r.method, "median_seconds": r.median_seconds,
            "seconds": r.seconds, "energy": r.energy,
        })).collect::<Vec<_>>(),
    });
    let json_path = args.out.join("runtime.json");
    let series: Vec<(String, Vec<(f64, f64)>)> = ["greedy", "paper-greedy"]
        .iter()
        .map(|m| {
            let pts = rows
                .iter()
                .filter(|r| r.method == *m)
                .map(|r| (r.n as f64, r.median_seconds))
                .collect();
            (m.to_string(), pts)
        })
        .collect();
    let png = args.out.join("runtime.png");
    let image = plot(
        &png,
        "Subset assignment time (Fig. 13)",
        "subset size n",
        "seconds",
        &series,
        true,
    )?;
    write_both(&json_path, &v, &png, &image)?;
    eprintln!("wrote {} and {}", json_path.display(), png.display());
    if args.json {
        super::print_json(&v)?;
    }
    Ok(())
}

/// Write the JSON figure and the PNG plot: both or neither (the PNG goes first; when the
/// JSON then fails, the PNG is removed again).
fn write_both(json_path: &Path, v: &serde_json::Value, png: &Path, image: &[u8]) -> CliResult<()> {
    write_atomic(png, |f| {
        image::write_buffer_with_format(
            &mut std::io::BufWriter::new(f),
            image,
            PLOT_W,
            PLOT_H,
            image::ExtendedColorType::Rgb8,
            image::ImageFormat::Png,
        )
        .map_err(std::io::Error::other)
    })?;
    let text = serde_json::to_string_pretty(v)
        .map_err(|e| CliError::file(json_path, format!("cannot encode: {e}")))?;
    write_atomic(json_path, |f| {
        use std::io::Write;
        writeln!(f, "{text}")
    })
    .inspect_err(|_| {
        let _ = std::fs::remove_file(png);
    })
}

const PLOT_W: u32 = 900;
const PLOT_H: u32 = 560;

/// The (lo, hi) range of finite values, widened to a non-empty interval.
fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        None
    } else if lo < hi {
        Some((lo, hi))
    } else {
        Some((lo - 1.0, lo + 1.0))
    }
}

/// A line plot of several series as an RGB buffer of `PLOT_W × PLOT_H`. Points with a
/// non-finite coordinate (or a non-positive one on a log axis) are left out, so the axis
/// ranges are always finite and non-empty; with no point left the plot is an error.
fn plot(
    dest: &Path,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[(String, Vec<(f64, f64)>)],
    log_y: bool,
) -> CliResult<Vec<u8>> {
    // plotters draws text with a registered font: the one caustic-target ships
    let _ = plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        caustic_target::DEJAVU_SANS_BOLD,
    );
    let (w, h) = (PLOT_W, PLOT_H);
    let keep = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0);
    let series: Vec<(String, Vec<(f64, f64)>)> = series
        .iter()
        .map(|(name, pts)| (name.clone(), pts.iter().copied().filter(keep).collect()))
        .collect();
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.1.iter().copied()).collect();
    let (Some((x0, x1)), Some((y0, y1))) = (
        finite_range(all.iter().map(|p| p.0)),
        finite_range(all.iter().map(|p| p.1)),
    ) else {
        return Err(CliError::file(dest, "no finite value to plot"));
    };
    let mut buf = vec![0u8; (w * h * 3) as usize];
    let mut draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let colors = [
            BLUE,
            RED,
            GREEN,
            MAGENTA,
            CYAN,
            BLACK,
            RGBColor(255, 140, 0),
            RGBColor(120, 60, 0),
            RGBColor(0, 120, 120),
        ];
        macro_rules! draw_series {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(xlabel)
                    .y_desc(ylabel)
                    .draw()?;
                for (k, (name, pts)) in series.iter().enumerate() {
                    let c = colors[k % colors.len()];
                    chart
                        .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
                        .label(name.as_str())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                        });
                    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .position(SeriesLabelPosition::LowerRight)
                    .draw()?;
            }};
        }
        let mut builder = ChartBuilder::on(&root);
        builder
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60);
        if log_y {
            let lo = (y0.max(1e-6) / 2.0).max(1e-6);
            let hi = (y1 * 2.0).max(lo * 10.0);
            draw_series!(builder.build_cartesian_2d(x0..x1, (lo..hi).log_scale())?);
        } else {
            let pad = ((y1 - y0) * 0.1).max(0.5);
            let hi = (y1 + pad).min(100.5).max(y0 + pad);
            draw_series!(builder.build_cartesian_2d(x0..x1, (y0 - pad)..hi)?);
        }
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| CliError::file(dest, format!("cannot draw the plot: {e}")))?;
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plots_leave_out_non_finite_points_and_never_hang() {
        let dest = Path::new("unused.png");
        // all NaN (the scores of `--sizes 1`): an error, not an endless tick search
        let nan = vec![(
            "a".to_string(),
            vec![(1.0, f64::NAN), (f64::NAN, f64::INFINITY)],
        )];
        let e = plot(dest, "t", "x", "y", &nan, false).unwrap_err();
        assert!(e.message.contains("no finite value"), "{}", e.message);
        assert!(plot(dest, "t", "x", "y", &nan, true).is_err());
        // NaN beside finite points, a single point, zeros on a log axis: all drawn
        let mixed = vec![
            ("a".to_string(), vec![(1.0, f64::NAN), (2.0, 50.0)]),
            ("b".to_string(), vec![(2.0, 0.0), (f64::NEG_INFINITY, 3.0)]),
        ];
        for log_y in [false, true] {
            let buf = plot(dest, "t", "x", "y", &mixed, log_y).unwrap();
            assert_eq!(buf.len(), (PLOT_W * PLOT_H * 3) as usize);
        }
    }
}

//! `caustic blend`: the paper's pipeline in the plane (§5.2–5.3), from a point set or an
//! image to a target, as PNG/npy frames, an animated GIF and per-frame structure metrics.

use std::path::{Path, PathBuf};
use std::time::Instant;

use caustic_blend::{
    Animator, AssignMethod, Blend, BlendError, BlendParams, Photons, RefineMethod, Splatter,
    SubsetOptimizer, Target, What, uniform_times,
};
use caustic_target::{Distribution2D, LoadOptions, LumaImage, Sampler};
use clap::{Args, ValueEnum};
use serde_json::json;

use crate::cmd::{Staging, check_frames};
use crate::error::{CliError, CliResult, num};
use crate::io::read_points;

/// A whole number for a count or seed flag; negative values reach this parser (clap's
/// `allow_hyphen_values`), so `-1` gets this message instead of "unexpected argument".
/// Exponent forms of whole numbers (`1e3`, `2.5e5`) count, up to 2⁵³.
pub(crate) fn whole<T: TryFrom<u64>>(s: &str) -> Result<T, String> {
    let bad =
        || "must be a non-negative whole number (0, 1, 2, …) that fits in 64 bits".to_string();
    T::try_from(parse_whole(s).ok_or_else(bad)?).map_err(|_| bad())
}

/// `s` as a whole number: plain digits (any u64), or written with an exponent or a fraction
/// point (`1e3`, `100.0`) and exactly representable (at most 2⁵³); None otherwise.
pub(crate) fn parse_whole(s: &str) -> Option<u64> {
    let s = s.trim();
    if let Ok(v) = s.parse::<u64>() {
        return Some(v);
    }
    let x: f64 = s.parse().ok()?;
    (x.is_finite() && x >= 0.0 && x.fract() == 0.0 && x <= 9_007_199_254_740_992.0)
        .then_some(x as u64)
}

/// The frame times without `--times` or `--frames`.
const DEFAULT_TIMES: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];

/// A number for a flag (negative and exponent forms such as `-1e-3` included).
pub(crate) fn real(s: &str) -> Result<f64, String> {
    s.trim()
        .parse()
        .map_err(|_| "must be a number (e.g. 0.5, -1e-3)".to_string())
}

/// Assignment of the blend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BlendMethod {
    /// The paper's pipeline: subset assignment, spline, refinement (default).
    Ours,
    /// LAP on the full photon set, linear paths.
    Lap,
    /// Exact optimal transport, displacement interpolation.
    Emd,
    /// Entropic optimal transport, displacement interpolation.
    Sinkhorn,
}

/// Optimizer of the subset assignment (`ours` only).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BlendOptimizer {
    /// Our optimizer (default): lower energies than Alg. 1.
    Greedy,
    /// The paper's Alg. 1, as its figures were made.
    PaperGreedy,
}

impl BlendOptimizer {
    /// The library's value.
    pub fn optimizer(self) -> SubsetOptimizer {
        match self {
            BlendOptimizer::Greedy => SubsetOptimizer::Greedy,
            BlendOptimizer::PaperGreedy => SubsetOptimizer::PaperGreedy,
        }
    }
}

/// Refinement of the blend (`ours` only).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BlendRefine {
    /// Farthest closest point, Alg. 2 (default).
    FarthestClosest,
    /// A random permutation.
    Random,
    /// Inverse-CDF matching.
    InverseCdf,
    /// Bidirectional closest point (not bijective).
    Bidirectional,
}

/// `caustic blend`.
#[derive(Debug, Args)]
pub struct BlendArgs {
    /// Source: .npy/.csv points (x, y[, flux]) or an image (PNG, JPEG, EXR) sampled with --count.
    #[arg(long, value_name = "S")]
    pub source: PathBuf,
    /// Target: an image (PNG, JPEG, EXR) or .npy/.csv points (x, y[, weight]).
    #[arg(long, value_name = "T")]
    pub target: PathBuf,
    /// Assignment method.
    #[arg(long, value_enum, default_value_t = BlendMethod::Ours)]
    pub method: BlendMethod,
    /// Optimizer of the subset assignment (`ours` only).
    #[arg(long, value_enum, default_value_t = BlendOptimizer::Greedy)]
    pub optimizer: BlendOptimizer,
    /// Refinement method (`ours` only: the baselines assign every photon directly).
    #[arg(long, value_enum, default_value_t = BlendRefine::FarthestClosest)]
    pub refine: BlendRefine,
    /// Times of the frames, comma-separated, each in [0, 1], one frame each in the order
    /// given (0,1,0 is a round trip) [default: 0,0.25,0.5,0.75,1].
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_parser = real,
        conflicts_with = "frames"
    )]
    pub times: Option<Vec<f64>>,
    /// Number of frames evenly spaced over [0, 1] (instead of --times): at least 2, at most
    /// 1000, and frames × width × height at most 2²⁷ (all frames are held in memory).
    #[arg(long, allow_hyphen_values = true, value_parser = whole::<usize>)]
    pub frames: Option<usize>,
    /// Path weight w: 0 = linear paths, 1 = spline through y(a).
    #[arg(long, default_value_t = caustic_blend::DEFAULT_W, allow_hyphen_values = true, value_parser = real)]
    pub w: f64,
    /// β of the subset assignment.
    #[arg(long, default_value_t = caustic_assign::DEFAULT_BETA, allow_hyphen_values = true, value_parser = real)]
    pub beta: f64,
    /// Subset size n.
    #[arg(long, default_value_t = caustic_blend::DEFAULT_SUBSET, allow_hyphen_values = true, value_parser = whole::<usize>)]
    pub subset: usize,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 0, allow_hyphen_values = true, value_parser = whole::<u64>)]
    pub seed: u64,
    /// Photons sampled from an image source.
    #[arg(long, default_value_t = 20_000, allow_hyphen_values = true, value_parser = whole::<usize>)]
    pub count: usize,
    /// Frame image size WxH, each side at most 16384.
    #[arg(long, default_value = "512x512", allow_hyphen_values = true)]
    pub size: String,
    /// Iterations (fresh target samples) averaged per frame.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true, value_parser = whole::<usize>)]
    pub iterations: usize,
    /// Output directory: frame_000.png …, animation.gif, and frame_000.npy …, float64 (k, 4)
    /// rows x, y, mass, source index (in source order for bijective methods).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print per-frame metrics and stage timings as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// An input that is neither an image nor a point set by its extension: one line that names
/// both kinds (the point-set reader alone would say only ".npy or .csv").
fn check_input_kind(path: &Path) -> CliResult<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if is_image(path) || matches!(ext.as_str(), "npy" | "csv" | "txt") || path.is_dir() {
        return Ok(());
    }
    Err(CliError::file(
        path,
        if ext.is_empty() {
            "has no extension: give .npy/.csv points or a PNG, JPEG or EXR image".to_string()
        } else {
            format!("unknown format '.{ext}': give .npy/.csv points or a PNG, JPEG or EXR image")
        },
    ))
}

fn is_image(path: &Path) -> bool {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    matches!(ext.as_str(), "png" | "jpg" | "jpeg" | "exr")
}

/// Parse `WxH` with both sides positive.
pub(crate) fn parse_size(s: &str, flag: &str) -> CliResult<(usize, usize)> {
    let bad = || {
        CliError::msg(format!(
            "{flag} '{s}' is not WxH with positive sides (e.g. 512x512)"
        ))
    };
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (usize, usize) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if w == 0 || h == 0 {
        return Err(bad());
    }
    if w > 16384 || h > 16384 {
        return Err(CliError::msg(format!(
            "{flag} '{s}': each side must be at most 16384 pixels"
        )));
    }
    Ok((w, h))
}

fn load_image(path: &Path) -> CliResult<LumaImage> {
    LumaImage::load(path, &LoadOptions::default()).map_err(|e| {
        CliError::file(
            path,
            e.to_string().replace(&format!("{}: ", path.display()), ""),
        )
    })
}

fn source_photons(args: &BlendArgs) -> CliResult<Photons> {
    check_input_kind(&args.source)?;
    if is_image(&args.source) {
        if args.count == 0 {
            return Err(CliError::msg("--count must be at least 1"));
        }
        let img = load_image(&args.source)?;
        let pts = Sampler::new(args.count)
            .seed(args.seed ^ 0x5eed)
            .sample(&Distribution2D::new(&img))
            .map_err(|e| CliError::file(&args.source, e.to_string()))?;
        return Ok(Photons::new(pts));
    }
    let set = read_points(&args.source)?;
    match set.weights {
        None => Ok(Photons::new(set.points)),
        Some(flux) => Photons::with_flux(set.points, flux)
            .map_err(|e| CliError::file(&args.source, describe(&e))),
    }
}

fn target(args: &BlendArgs) -> CliResult<Target> {
    check_input_kind(&args.target)?;
    if is_image(&args.target) {
        return Ok(Target::luma(&load_image(&args.target)?));
    }
    let set = read_points(&args.target)?;
    match set.weights {
        None => Target::points(set.points),
        Some(w) => Target::weighted_points(set.points, w),
    }
    .map_err(|e| CliError::file(&args.target, describe(&e)))
}

/// The problem in words for a message that already names the file (so without the
/// library's "source photons 3" / "target points" wording).
fn describe(e: &BlendError) -> String {
    match e {
        BlendError::Empty(_) => "the point set is empty".into(),
        BlendError::NonFinite { index, x, y, .. } => format!(
            "point {index} = ({}, {}) is not finite: coordinates must be finite",
            num(*x),
            num(*y)
        ),
        BlendError::OutOfRange { index, x, y, .. } => format!(
            "point {index} = ({}, {}) has a coordinate of magnitude above {} (squared distances would overflow)",
            num(*x),
            num(*y),
            num(caustic_blend::MAX_COORDINATE)
        ),
        BlendError::Coincident { x, y, .. } => format!(
            "all points coincide at ({}, {}): there is no spread to align",
            num(*x),
            num(*y)
        ),
        BlendError::TinyExtent { extent, .. } => format!(
            "the points span only {:.3e} (below {}, squared distances underflow): rescale them",
            extent,
            num(caustic_blend::MIN_EXTENT)
        ),
        BlendError::BadFlux {
            index, name, value, ..
        } => format!(
            "point {index} has {name} {}: it must be finite and non-negative",
            num(*value)
        ),
        BlendError::ZeroFlux { name, .. } => {
            format!("every {name} is zero: there is no light to blend")
        }
        BlendError::LengthMismatch {
            points,
            values,
            name,
            ..
        } => format!("{points} points but {values} {name}"),
        // the file is named: drop the "target: " of the wrapped error
        BlendError::Target(t) => t.to_string(),
        other => other.to_string(),
    }
}

/// Name the input an error is about (by the error's variant, not its words).
fn explain(e: BlendError, args: &BlendArgs) -> CliError {
    match e.input() {
        Some(What::Source | What::Photons) => CliError::file(&args.source, describe(&e)),
        Some(What::Target) => CliError::file(&args.target, describe(&e)),
        _ => match e {
            // a parameter the command line set: name its flag
            BlendError::BadParameter {
                name: name @ ("subset" | "w" | "beta" | "frames" | "iterations" | "times"),
                value,
                expected,
            } => CliError::msg(format!("--{name} {} is invalid: {expected}", num(value))),
            e => CliError::msg(e.to_string()),
        },
    }
}

/// Run `caustic blend`.
pub fn run(args: &BlendArgs) -> CliResult<()> {
    let start = Instant::now();
    let (width, height) = parse_size(&args.size, "--size")?;
    let (count, flag) = match (&args.times, args.frames) {
        (Some(t), _) => (t.len(), "--times"),
        (None, Some(n)) => (n, "--frames"),
        (None, None) => (DEFAULT_TIMES.len(), "--frames"),
    };
    check_frames(count, width, height, flag)?;
    let times = match (&args.times, args.frames) {
        (Some(t), _) => t.clone(),
        (None, Some(n)) => uniform_times(n).map_err(|e| CliError::msg(format!("--frames: {e}")))?,
        (None, None) => DEFAULT_TIMES.to_vec(),
    };
    if let Some(t) = times.iter().find(|t| !(0.0..=1.0).contains(*t)) {
        return Err(CliError::msg(format!(
            "--times: {} is outside [0, 1]",
            num(*t)
        )));
    }
    if times.is_empty() {
        return Err(CliError::msg("--times needs at least one time"));
    }
    if args.iterations == 0 {
        return Err(CliError::msg("--iterations must be at least 1"));
    }
    crate::cmd::assign::check_beta(args.beta)?;
    if !(0.0..=1.0).contains(&args.w) {
        return Err(CliError::msg(format!(
            "--w {} is outside [0, 1]",
            num(args.w)
        )));
    }
    if args.out.exists() && !args.out.is_dir() {
        return Err(CliError::file(&args.out, "exists and is not a directory"));
    }
    let photons = source_photons(args)?;
    let target = target(args)?;
    let params = BlendParams::new()
        .beta(args.beta)
        .subset(args.subset)
        .w(args.w)
        .seed(args.seed)
        .method(match args.method {
            BlendMethod::Ours => AssignMethod::Ours,
            BlendMethod::Lap => AssignMethod::Lap,
            BlendMethod::Emd => AssignMethod::Emd,
            BlendMethod::Sinkhorn => AssignMethod::Sinkhorn,
        })
        .optimizer(args.optimizer.optimizer())
        .refine(match args.refine {
            BlendRefine::FarthestClosest => RefineMethod::FarthestClosest,
            BlendRefine::Random => RefineMethod::Random,
            BlendRefine::InverseCdf => RefineMethod::InverseCdf,
            BlendRefine::Bidirectional => RefineMethod::Bidirectional,
        });
    params.validate().map_err(|e| explain(e, args))?;
    // all files into a staging folder in --out, moved in only when every one is written;
    // made before the work so that an unwritable --out is reported at once
    let staging = Staging::new(&args.out)?;
    let t_build = Instant::now();
    let blend = Blend::new(&photons, target, params).map_err(|e| explain(e, args))?;
    let seconds_build = t_build.elapsed().as_secs_f64();
    let splat = Splatter::new(width, height).view(blend.view_bounds());
    let t_frames = Instant::now();
    let seq = Animator::new(splat)
        .iterations(args.iterations)
        .run(&blend, &photons, &times)
        .map_err(|e| explain(e, args))?;
    let seconds_frames = t_frames.elapsed().as_secs_f64();
    let t_write = Instant::now();
    seq.write(staging.path()).map_err(|e| match e {
        BlendError::Write { path, message } => CliError::file(
            staging.final_path(&path),
            format!("cannot write: {message}"),
        ),
        e => CliError::file(&args.out, e.to_string()),
    })?;
    staging.commit(&["png", "npy"])?;
    let seconds_write = t_write.elapsed().as_secs_f64();
    if seq.build.subset != 0 && seq.build.subset < args.subset {
        eprintln!(
            "note: --subset {} is more than the source's {} distinct positions: the subset is all of them",
            args.subset, seq.build.subset
        );
    }
    for m in &seq.metrics {
        eprintln!(
            "t = {:.3}: kNN preservation {:.3}, tearing {:.3}, mean path {:.4}",
            m.t, m.knn_preservation, m.tearing, m.mean_path_length
        );
    }
    eprintln!(
        "blend: {} photons, {} frames into {} in {:.2} s",
        photons.len(),
        times.len(),
        args.out.display(),
        start.elapsed().as_secs_f64()
    );
    if args.json {
        let b = &seq.build;
        let it = &seq.iteration;
        let v = json!({
            "method": match args.method { BlendMethod::Ours => "ours", BlendMethod::Lap => "lap", BlendMethod::Emd => "emd", BlendMethod::Sinkhorn => "sinkhorn" },
            "refine": it.refine.map(|r| r.name()),
            "optimizer": (args.method == BlendMethod::Ours).then(|| args.optimizer.optimizer().name()),
            "m": photons.len(),
            "subset": b.subset,
            "beta": args.beta, "w": args.w, "seed": args.seed,
            "frames": seq.metrics.iter().map(|m| json!({
                "t": m.t, "knn_preservation": m.knn_preservation, "tearing": m.tearing,
                "mean_path_length": m.mean_path_length,
            })).collect::<Vec<_>>(),
            "timings": {
                "align": b.seconds_align, "subsets": b.seconds_subsets, "assign": b.seconds_assign,
                "fit": b.seconds_fit, "build": seconds_build,
                "sample": it.seconds_sample, "evaluate": it.seconds_evaluate,
                "refine": it.seconds_refine, "baseline_assign": it.seconds_assign,
                "frames": seconds_frames, "write": seconds_write,
            },
            "exposure": seq.exposure,
            "seconds": start.elapsed().as_secs_f64(),
        });
        super::print_json(&v)?;
    }
    Ok(())
}

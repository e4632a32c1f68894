//! `caustic sample` (DESIGN.md §4): inverse-CDF samples B of a target image (paper §7, from
//! caustic-target).

use std::path::{Path, PathBuf};
use std::time::Instant;

use caustic_target::{
    Distribution2D, Frame, LoadOptions, LumaImage, MAX_SAMPLES, Sampler, TargetError,
};
use clap::{Args, ValueEnum};
use serde_json::json;

use crate::error::{CliError, CliResult};
use crate::io::{check_output, write_npy_f64};

/// Coordinates of the samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum FrameArg {
    /// Centered, y up, the longer side spanning [−1, 1] (default).
    #[default]
    Unit,
    /// Pixels: x to the right in [0, width], y down in [0, height].
    Pixel,
}

impl FrameArg {
    fn name(self) -> &'static str {
        match self {
            FrameArg::Unit => "unit",
            FrameArg::Pixel => "pixel",
        }
    }
}

impl From<FrameArg> for Frame {
    fn from(f: FrameArg) -> Frame {
        match f {
            FrameArg::Unit => Frame::Unit,
            FrameArg::Pixel => Frame::Pixel,
        }
    }
}

/// `caustic sample`: draw target samples from an image's luminance.
#[derive(Debug, Args)]
pub struct SampleArgs {
    /// Target image: PNG, JPEG or OpenEXR (recognized by content).
    #[arg(long, value_name = "T")]
    pub image: PathBuf,
    /// Number of samples N, from 1 to 134217728 (2²⁷, caustic_target::MAX_SAMPLES: a draw
    /// takes 32 bytes of memory a sample, so the largest needs about 4.3 GB).
    #[arg(long, value_name = "N", value_parser = count, allow_hyphen_values = true)]
    pub count: usize,
    /// Seed of ξ, a whole number from 0 to 2⁶⁴ − 1.
    #[arg(long, default_value_t = 0, value_parser = seed, allow_hyphen_values = true)]
    pub seed: u64,
    /// Coordinates of the samples.
    #[arg(long, value_enum, default_value_t)]
    pub frame: FrameArg,
    /// Jittered stratification of ξ.
    #[arg(long)]
    pub stratified: bool,
    /// Treat 8/16-bit pixel values as linear light (default: sRGB-decode them; EXR is
    /// always linear).
    #[arg(long)]
    pub linear: bool,
    /// Output: float64 (N, 2) .npy, or comma-separated x,y rows for a .csv name.
    #[arg(long, value_name = "B")]
    pub out: Option<PathBuf>,
    /// Print one JSON object with the result on stdout.
    #[arg(long)]
    pub json: bool,
}

/// A whole-number flag value in `range` (as the message words it). Hyphen values reach this
/// parser (`-1`, `-1e3`), so a negative or fractional number is reported as out of range
/// instead of as an unknown flag.
fn whole(s: &str, range: &str) -> Result<u64, String> {
    let range = format!("must be a whole number from {range}");
    match crate::cmd::blend::parse_whole(s) {
        Some(v) => Ok(v),
        None if s.trim().parse::<f64>().is_ok() => Err(range),
        None => Err(format!(
            "'{}' is not a number ({range})",
            s.escape_default()
        )),
    }
}

/// `--count`: a whole number (0 and counts above [`MAX_SAMPLES`] are refused by [`run`], with
/// their own messages).
fn count(s: &str) -> Result<usize, String> {
    let v = whole(s, &format!("1 to {MAX_SAMPLES}"))?;
    Ok(usize::try_from(v).unwrap_or(usize::MAX))
}

/// `--seed`: any u64.
fn seed(s: &str) -> Result<u64, String> {
    whole(s, &format!("0 to {}", u64::MAX))
}

/// Turn a loading error into one line naming the image (the library's message already
/// starts with the path where it has one; it is moved into [`CliError::file`]).
fn explain_image(e: TargetError, image: &Path) -> CliError {
    let msg = match e {
        TargetError::Io { message, .. } => format!("cannot read: {message}"),
        other => {
            let s = other.to_string();
            let prefix = format!("{}: ", image.display());
            s.strip_prefix(&prefix).map(str::to_string).unwrap_or(s)
        }
    };
    CliError::file(image, msg)
}

/// Run `caustic sample`.
pub fn run(args: &SampleArgs) -> CliResult<()> {
    if args.count == 0 {
        return Err(CliError::msg(
            "--count 0: ask for at least one sample".to_string(),
        ));
    }
    if args.count > MAX_SAMPLES {
        return Err(CliError::msg(format!(
            "--count {} is too large: one draw holds at most {MAX_SAMPLES} samples (32 bytes of memory each)",
            args.count
        )));
    }
    if let Some(out) = &args.out {
        check_output(out)?;
    }
    let start = Instant::now();
    let options = LoadOptions::new().linear(args.linear);
    let image =
        LumaImage::load(&args.image, &options).map_err(|e| explain_image(e, &args.image))?;
    let dist = Distribution2D::new(&image).frame(args.frame.into());
    let points = Sampler::new(args.count)
        .seed(args.seed)
        .stratified(args.stratified)
        .sample(&dist)
        .map_err(|e| match e {
            TargetError::ZeroCount | TargetError::TooManySamples { .. } => {
                CliError::msg(format!("--count {}: {e}", args.count))
            }
            other => explain_image(other, &args.image),
        })?;
    if let Some(out) = &args.out {
        write_npy_f64(out, points.len(), 2, points.as_flattened())?;
    }
    let seconds = start.elapsed().as_secs_f64();
    let bounds = dist.bounds();
    eprintln!(
        "sample: {} points of {} ({}×{}), {} frame [{}, {}]×[{}, {}]{}, {:.3} s{}",
        points.len(),
        args.image.display(),
        dist.width(),
        dist.height(),
        args.frame.name(),
        bounds[0][0],
        bounds[1][0],
        bounds[0][1],
        bounds[1][1],
        if args.stratified { ", stratified" } else { "" },
        seconds,
        args.out
            .as_ref()
            .map(|p| format!("; wrote {}", p.display()))
            .unwrap_or_default()
    );
    if args.json {
        let v = json!({
            "method": "sample", "m": points.len(), "width": dist.width(),
            "height": dist.height(), "frame": args.frame.name(), "bounds": bounds,
            "stratified": args.stratified, "linear": args.linear, "seed": args.seed,
            "seconds": seconds,
        });
        super::print_json(&v)?;
    }
    Ok(())
}

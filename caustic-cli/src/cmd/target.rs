//! `caustic target`: draw a target image (text or a built-in shape) with caustic-target's
//! [`Canvas`] and write it as a 16-bit gray PNG that `caustic sample` reads back.

use std::path::PathBuf;
use std::time::Instant;

use caustic_target::{Canvas, MAX_CANVAS_SIDE, Shape};
use clap::{ArgGroup, Args, ValueEnum};

use crate::error::{CliError, CliResult};
use crate::io::{check_output_dir, write_png_gray16};

/// Built-in shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ShapeArg {
    /// The parametric heart.
    Heart,
    /// A five-pointed star.
    Star,
    /// An annulus (inner radius 0.6 of the outer).
    Ring,
    /// A filled disk.
    Disk,
    /// A filled square.
    Square,
}

impl From<ShapeArg> for Shape {
    fn from(s: ShapeArg) -> Shape {
        match s {
            ShapeArg::Heart => Shape::Heart,
            ShapeArg::Star => Shape::Star,
            ShapeArg::Ring => Shape::Ring,
            ShapeArg::Disk => Shape::Disk,
            ShapeArg::Square => Shape::Square,
        }
    }
}

/// `caustic target`: draw text or a shape into a PNG target.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("drawing").required(true).args(["text", "shape"])))]
pub struct TargetArgs {
    /// Text to draw in DejaVu Sans Bold; a newline in the value starts a new, centered line.
    #[arg(long, allow_hyphen_values = true)]
    pub text: Option<String>,
    /// A built-in shape.
    #[arg(long, value_enum)]
    pub shape: Option<ShapeArg>,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = "512x512", value_parser = parse_size,
          allow_hyphen_values = true)]
    pub size: (usize, usize),
    /// Output PNG.
    #[arg(long, value_name = "T.png", default_value = "target.png")]
    pub out: PathBuf,
}

/// Parse `WxH` with both sides in 1..=[`MAX_CANVAS_SIDE`].
fn parse_size(s: &str) -> Result<(usize, usize), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT such as 512x512, got '{s}'"))?;
    let side = |v: &str| -> Result<usize, String> {
        match v.trim().parse::<usize>() {
            Ok(n) if (1..=MAX_CANVAS_SIDE).contains(&n) => Ok(n),
            _ => Err(format!(
                "'{s}': both sides must be whole numbers in 1..={MAX_CANVAS_SIDE}"
            )),
        }
    };
    Ok((side(w)?, side(h)?))
}

/// Run `caustic target`.
pub fn run(args: &TargetArgs) -> CliResult<()> {
    let ext = args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ext != "png" {
        return Err(CliError::file(
            &args.out,
            "the target is written as PNG: give the output a .png name",
        ));
    }
    check_output_dir(&args.out)?;
    let start = Instant::now();
    let (w, h) = args.size;
    let canvas = Canvas::new(w, h);
    let (image, what) = match (&args.text, args.shape) {
        (Some(text), _) => (
            canvas
                .text(text)
                .map_err(|e| CliError::msg(format!("--text: {e}")))?,
            format!("text {text:?}"),
        ),
        (None, Some(shape)) => {
            let shape: Shape = shape.into();
            (
                canvas
                    .shape(shape)
                    .map_err(|e| CliError::msg(format!("--shape {shape}: {e}")))?,
                format!("shape {shape}"),
            )
        }
        // clap's group makes one of them required
        (None, None) => return Err(CliError::msg("give --text or --shape")),
    };
    // sizes were checked against MAX_CANVAS_SIDE, so they fit u32
    write_png_gray16(&args.out, w as u32, h as u32, &image.to_srgb16())?;
    eprintln!(
        "target: {what}, {w}×{h}, {:.3} s; wrote {}",
        start.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}

//! # caustic
//!
//! The command line of the caustic toolkit (DESIGN.md §4): the pieces of Günther et al.,
//! "Stylized Caustics" (CGF 2016) as commands that read and write numpy-compatible files.
//!
//! Every command prints human text on stderr and, with `--json`, one JSON object on stdout.
//! Bad input exits with status 1 and one line, `caustic: FILE: problem`; no output file is
//! written unless the command succeeds. A command line clap cannot parse exits with status
//! 2, and so does `caustic` (or `caustic bench`) without a subcommand, after printing the
//! help on stderr; `--help` and `--version` print on stdout and exit 0.

// The doc comments of the argument structs are clap's help text, plain text as printed by
// `--help` (`x,y[,w]`, `H[i]`), not Markdown: rustdoc would read the brackets as links.
#![allow(rustdoc::broken_intra_doc_links)]

mod cmd;
mod error;
mod io;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use error::CliError;

/// Blend rendered caustics into any target: assignment, splines, refinement, sampling,
/// blending and rendering (Günther et al., "Stylized Caustics", CGF 2016).
#[derive(Debug, Parser)]
#[command(name = "caustic", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Assign a source point set to a target (structure-preserving, LAP, EMD or Sinkhorn).
    Assign(cmd::assign::AssignArgs),
    /// Evaluate the energy E(σ) of a permutation.
    Energy(cmd::assign::EnergyArgs),
    /// Reproduce the paper's benchmarks (Fig. 12 recovery, Fig. 13 runtime) as JSON and PNG.
    #[command(subcommand)]
    Bench(cmd::bench::BenchCommand),
    /// Inverse-CDF samples of a target image's luminance (PNG, JPEG, EXR).
    Sample(cmd::sample::SampleArgs),
    /// Fit a thin-plate spline on centers → values and evaluate it at points.
    Tps(cmd::tps::TpsArgs),
    /// Refine interpolated photons onto target samples (farthest closest point and alternatives).
    Refine(cmd::refine::RefineArgs),
    /// Draw a target image (text or a shape) as a PNG.
    Target(cmd::target::TargetArgs),
    /// Blend a point set or image into a target in the plane: frames, GIF and structure metrics.
    Blend(Box<cmd::blend::BlendArgs>),
    /// Render a scene with SPPM, its caustics blended toward targets over an animation.
    Render(Box<cmd::render::RenderArgs>),
    /// The built-in default job: a caustic turning into a heart (writes caustic-demo/).
    Demo(cmd::render::DemoArgs),
}

fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Assign(a) => cmd::assign::run_assign(&a),
        Command::Energy(a) => cmd::assign::run_energy(&a),
        Command::Bench(b) => cmd::bench::run(&b),
        Command::Sample(a) => cmd::sample::run(&a),
        Command::Tps(a) => cmd::tps::run(&a),
        Command::Refine(a) => cmd::refine::run(&a),
        Command::Target(a) => cmd::target::run(&a),
        Command::Blend(a) => cmd::blend::run(&a),
        Command::Render(a) => cmd::render::run_render(&a),
        Command::Demo(a) => cmd::render::run_demo(&a),
    }
}

/// One line for a command-line parsing error (clap's own text spans several lines).
fn usage_line(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue};
    let first = e
        .to_string()
        .lines()
        .next()
        .unwrap_or("invalid arguments")
        .trim_start_matches("error: ")
        .to_string();
    match (
        e.get(ContextKind::ValidValue),
        e.get(ContextKind::InvalidArg),
    ) {
        (Some(ContextValue::Strings(v)), _) if !v.is_empty() => {
            format!("{first} (expected one of: {})", v.join(", "))
        }
        // "the following required arguments were not provided:" lists them on later lines
        (_, Some(ContextValue::Strings(v))) if first.ends_with(':') && !v.is_empty() => {
            format!("{first} {}", v.join(", "))
        }
        _ => first,
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            return match e.kind() {
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
                    let _ = e.print();
                    ExitCode::SUCCESS
                }
                // `caustic` or `caustic bench` alone: the help, on stderr, is a usage error
                ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                    eprint!("{}", e.render());
                    ExitCode::from(2)
                }
                _ => {
                    eprintln!("caustic: {} (see caustic --help)", usage_line(&e));
                    ExitCode::from(2)
                }
            };
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("caustic: {e}");
            ExitCode::FAILURE
        }
    }
}

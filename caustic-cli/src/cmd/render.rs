//! `caustic render` and `caustic demo`: SPPM renders of a scene, with its caustics blended
//! toward targets over an animation (paper §6–7).

use std::path::PathBuf;
use std::time::Instant;

use caustic_blend::{BlendParams, Target};
use caustic_sppm::{
    NoEdit, PhotonEditor, Progress, RenderOptions, Rendered, Scene, SppmError, Tonemap, render,
    write_gif,
};
use caustic_target::{Canvas, Shape};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde_json::json;

use crate::cmd::blend::{parse_size, real, whole};
use crate::cmd::{Staging, check_frames};
use crate::error::{CliError, CliResult, num};
use caustic_blend::BlendEditor;

/// The exposure range of `--exposure`, in stops: 2^±64 covers every radiance an f32
/// image holds; beyond it every pixel is black or white.
pub const MAX_EXPOSURE_STOPS: f64 = 64.0;

/// The range of `--target-scale` (relative to the automatic 3σ alignment).
pub const TARGET_SCALE_RANGE: (f64, f64) = (1e-3, 1e3);

/// `caustic render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// `builtin:ring`, `builtin:sphere`, `builtin:glass`, or a scene file (.toml).
    #[arg(long)]
    pub scene: String,
    /// A target per caustic, largest caustic first: an image (PNG, JPEG, EXR), `text:WORD`
    /// or `shape:heart|star|ring|disk|square`. Without targets the scene renders unedited;
    /// a caustic needs at least 64 photons an iteration to be blended.
    #[arg(long = "target", value_name = "T")]
    pub targets: Vec<String>,
    /// Frames over t = 0 … 1 (default 12 with targets, else 1; one frame is t = 0); at most
    /// 1000, and frames × width × height at most 2²⁷ (all frames are held in memory).
    #[arg(long, allow_hyphen_values = true, value_parser = whole::<usize>)]
    pub frames: Option<usize>,
    /// SPPM iterations per frame (default: the scene's).
    #[arg(long, allow_hyphen_values = true, value_parser = whole::<usize>)]
    pub iterations: Option<usize>,
    /// Photons emitted per iteration, 1 to 2^25 (default: the scene's).
    #[arg(long, allow_hyphen_values = true, value_parser = whole::<usize>)]
    pub photons: Option<usize>,
    /// Image size WxH, each side at most 16384 (default: the scene's).
    #[arg(long, allow_hyphen_values = true)]
    pub size: Option<String>,
    /// Seed of every random choice [default: the scene's `[render] seed`, else 0].
    #[arg(long, allow_hyphen_values = true, value_parser = whole::<u64>)]
    pub seed: Option<u64>,
    /// β of the caustic-to-target assignment, in [0, 1].
    #[arg(long, default_value_t = caustic_assign::DEFAULT_BETA, allow_hyphen_values = true, value_parser = real)]
    pub beta: f64,
    /// Path weight w of the blend, in [0, 1].
    #[arg(long, default_value_t = caustic_blend::DEFAULT_W, allow_hyphen_values = true, value_parser = real)]
    pub w: f64,
    /// Subset size n of the assignment, in [6, 16384].
    #[arg(long, default_value_t = caustic_blend::DEFAULT_SUBSET, allow_hyphen_values = true, value_parser = whole::<usize>)]
    pub subset: usize,
    /// Optimizer of the subset assignment.
    #[arg(long, value_enum, default_value_t = crate::cmd::blend::BlendOptimizer::Greedy)]
    pub optimizer: crate::cmd::blend::BlendOptimizer,
    /// Scale of the targets relative to their automatic 3σ alignment with the caustic, in
    /// [0.001, 1000].
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true, value_parser = real)]
    pub target_scale: f64,
    /// Rotation of the targets, degrees counter-clockwise in the supporting plane.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = real)]
    pub target_angle: f64,
    /// Exposure of the PNG/GIF frames, in stops, in [-64, 64].
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = real)]
    pub exposure: f64,
    /// Output directory: frame_000.exr (linear), frame_000.png, and animation.gif when there
    /// are 2 frames or more.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print per-frame statistics as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `caustic demo`: the built-in default job.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output directory.
    #[arg(long, default_value = "caustic-demo")]
    pub out: PathBuf,
    /// Print per-frame statistics as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The scene, its coinciding surfaces warned about on stderr (one line each).
fn load_scene(spec: &str) -> CliResult<Scene> {
    let scene = read_scene(spec)?;
    for w in scene.coincident_surfaces() {
        eprintln!("caustic: warning: {spec}: {w}");
    }
    if scene.objects().is_empty() {
        eprintln!(
            "caustic: warning: {spec}: the scene has no objects: the frames show only the background"
        );
    }
    Ok(scene)
}

fn read_scene(spec: &str) -> CliResult<Scene> {
    match spec.strip_prefix("builtin:") {
        Some(name) => {
            Scene::builtin(name).map_err(|e| CliError::msg(format!("--scene {spec}: {e}")))
        }
        None if spec.trim().is_empty() => Err(CliError::msg(
            "--scene is empty: give builtin:ring, builtin:sphere, builtin:glass or a .toml file",
        )),
        None => {
            let path = std::path::Path::new(spec);
            let text = if path.is_dir() {
                Err(CliError::file(spec, "is a directory, not a scene file"))
            } else {
                std::fs::read_to_string(path)
                    .map_err(|e| CliError::file(spec, format!("cannot read the scene: {e}")))
            }?;
            let base = path
                .parent()
                .map(std::path::Path::to_path_buf)
                .unwrap_or_default();
            scene_from_text(&text, spec, &base)
        }
    }
}

fn scene_from_text(text: &str, spec: &str, base: &std::path::Path) -> CliResult<Scene> {
    Scene::from_toml_str(text, spec, base).map_err(|e| {
        let text = e.to_string();
        // scene-file errors already start with the file name
        if text.starts_with(spec) {
            CliError::msg(text)
        } else {
            CliError::file(spec, text)
        }
    })
}

fn load_target(spec: &str) -> CliResult<Target> {
    if spec.trim().is_empty() {
        return Err(CliError::msg(
            "--target is empty: give an image (PNG, JPEG, EXR), text:WORD or shape:NAME",
        ));
    }
    let canvas = Canvas::new(512, 512);
    if let Some(text) = spec.strip_prefix("text:") {
        let img = canvas
            .text(text)
            .map_err(|e| CliError::msg(format!("--target {spec}: {e}")))?;
        return Ok(Target::luma(&img));
    }
    if let Some(name) = spec.strip_prefix("shape:") {
        let shape: Shape = name
            .parse()
            .map_err(|e| CliError::msg(format!("--target {spec}: {e}")))?;
        let img = canvas
            .shape(shape)
            .map_err(|e| CliError::msg(format!("--target {spec}: {e}")))?;
        return Ok(Target::luma(&img));
    }
    let img = caustic_target::LumaImage::load(spec, &caustic_target::LoadOptions::default())
        .map_err(|e| {
            // the library's message starts with the path; the line names it once
            let text = e.to_string();
            let text = text.strip_prefix(&format!("{spec}: ")).unwrap_or(&text);
            CliError::file(spec, text)
        })?;
    Ok(Target::luma(&img))
}

struct Job {
    scene: Scene,
    options: RenderOptions,
    targets: Vec<Target>,
    params: BlendParams,
    exposure: f64,
    out: PathBuf,
    json: bool,
    label: String,
    /// The `--target` values as given (for warnings).
    targets_given: Vec<String>,
}

fn run_job(job: Job) -> CliResult<()> {
    let start = Instant::now();
    job.options
        .validate()
        .map_err(|e| CliError::msg(e.to_string()))?;
    if job.options.photons == 0 {
        return Err(CliError::msg(
            "--photons 0: emit at least one photon per iteration",
        ));
    }
    if !(job.exposure.is_finite() && job.exposure.abs() <= MAX_EXPOSURE_STOPS) {
        return Err(CliError::msg(format!(
            "--exposure {} is outside [-{MAX_EXPOSURE_STOPS}, {MAX_EXPOSURE_STOPS}] stops",
            num(job.exposure)
        )));
    }
    check_frames(
        job.options.frames,
        job.options.width,
        job.options.height,
        "--frames",
    )?;
    // all files into a staging folder in --out, moved in only when every one is written;
    // made before the work so that an unwritable --out is reported at once
    let staging = Staging::new(&job.out)?;
    let total = (job.options.schedule().len() * job.options.iterations) as u64;
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:30}] {pos}/{len} iterations, {elapsed} elapsed, ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_message(job.label.clone());
    let mut progress = |p: &Progress| {
        bar.set_position(p.done as u64);
        bar.set_message(format!("{} frame {}/{}", job.label, p.frame + 1, p.frames));
    };
    let mut blend_editor =
        (!job.targets.is_empty()).then(|| BlendEditor::new(job.targets.clone(), job.params));
    let editor: &mut dyn PhotonEditor = match blend_editor.as_mut() {
        Some(e) => e,
        None => &mut NoEdit,
    };
    let rendered: Rendered =
        render(&job.scene, &job.options, editor, &mut progress).map_err(|e| match &e {
            SppmError::Editor { .. } => CliError::msg(format!("blending failed: {e}")),
            _ => CliError::msg(e.to_string()),
        })?;
    bar.finish_and_clear();
    let failed = |e: SppmError| match e {
        SppmError::Output { path, message } => CliError::file(
            staging.final_path(&path),
            format!("cannot write: {message}"),
        ),
        e => CliError::file(&job.out, e.to_string()),
    };
    let tonemap = Tonemap::new(job.exposure);
    // Each file is a function of its frame alone: the frames' EXR and PNG files are encoded
    // in parallel, beside the GIF; the error reported is the first in frame order, then the
    // GIF's.
    let (written, animation) = rayon::join(
        || {
            rendered
                .frames
                .par_iter()
                .enumerate()
                .map(|(k, img)| {
                    img.write_exr(staging.path().join(format!("frame_{k:03}.exr")))?;
                    img.write_png(staging.path().join(format!("frame_{k:03}.png")), &tonemap)
                })
                .collect::<Vec<Result<(), SppmError>>>()
        },
        || {
            if rendered.frames.len() > 1 {
                write_gif(
                    &rendered.frames,
                    staging.path().join("animation.gif"),
                    &tonemap,
                    120,
                )
            } else {
                Ok(())
            }
        },
    );
    for r in written {
        r.map_err(failed)?;
    }
    animation.map_err(failed)?;
    staging.commit(&["exr", "png"])?;
    if let Some(e) = &blend_editor {
        let used = e.assignments().len();
        for t in job.targets_given.iter().skip(used) {
            eprintln!(
                "caustic: warning: --target {t}: the scene has {used} caustic{} of at least {} photons an iteration to blend, so this target is not used{}",
                if used == 1 { "" } else { "s" },
                caustic_blend::MIN_PHOTONS,
                if used == 0 {
                    " (more --photons may help)"
                } else {
                    ""
                }
            );
        }
    }
    for s in &rendered.stats {
        eprintln!(
            "frame {:3} t = {:.3}: {} photons, {} caustic ({:.2} M/s), trace {:.2} s, blend {:.2} s, splat {:.2} s",
            s.frame,
            s.t,
            s.photons_emitted,
            s.caustic_photons,
            s.caustic_photons_per_second / 1e6,
            s.seconds_tracing,
            s.seconds_editing,
            s.seconds_splatting
        );
    }
    let seconds = start.elapsed().as_secs_f64();
    eprintln!(
        "{}: {} frame{} into {} in {:.1} s",
        job.label,
        rendered.frames.len(),
        if rendered.frames.len() == 1 { "" } else { "s" },
        job.out.display(),
        seconds
    );
    if job.json {
        let (build, rejected, assignments) = match &blend_editor {
            Some(e) => (
                e.seconds_build,
                e.rejected,
                e.assignments()
                    .iter()
                    .map(|(id, k)| json!({"light": id.light, "object": id.object, "target": k}))
                    .collect(),
            ),
            None => (0.0, 0, Vec::new()),
        };
        let v = json!({
            "method": "render", "scene": job.label,
            "m": rendered.stats.iter().map(|s| s.caustic_photons).sum::<u64>(),
            "frames": rendered.stats,
            "blend_build_seconds": build, "rejected_photons": rejected,
            "blended_caustics": assignments,
            "seconds": seconds,
        });
        super::print_json(&v)?;
    }
    Ok(())
}

fn blend_params(
    (beta, w, subset, seed): (f64, f64, usize, u64),
    scale: f64,
    angle_deg: f64,
) -> CliResult<BlendParams> {
    crate::cmd::assign::check_beta(beta)?;
    if !(0.0..=1.0).contains(&w) {
        return Err(CliError::msg(format!("--w {} is outside [0, 1]", num(w))));
    }
    let (lo, hi) = TARGET_SCALE_RANGE;
    if !(lo..=hi).contains(&scale) {
        return Err(CliError::msg(format!(
            "--target-scale {} is outside [{}, {}]",
            num(scale),
            num(lo),
            num(hi)
        )));
    }
    if !angle_deg.is_finite() {
        return Err(CliError::msg(format!(
            "--target-angle {} must be finite",
            num(angle_deg)
        )));
    }
    let p = BlendParams::new()
        .beta(beta)
        .w(w)
        .subset(subset)
        .seed(seed)
        .angle(angle_deg.to_radians())
        .affine(caustic_target::Affine2::scale(scale));
    p.validate().map_err(|e| CliError::msg(e.to_string()))?;
    Ok(p)
}

/// Run `caustic render`.
pub fn run_render(args: &RenderArgs) -> CliResult<()> {
    let params = blend_params(
        (args.beta, args.w, args.subset, 0),
        args.target_scale,
        args.target_angle,
    )?
    .optimizer(args.optimizer.optimizer());
    let size = args
        .size
        .as_deref()
        .map(|s| parse_size(s, "--size"))
        .transpose()?;
    let targets: Vec<Target> = args
        .targets
        .iter()
        .map(|t| load_target(t))
        .collect::<CliResult<_>>()?;
    for (flag, v) in [("--frames", args.frames), ("--iterations", args.iterations)] {
        if v == Some(0) {
            return Err(CliError::msg(format!("{flag} 0: at least 1 is needed")));
        }
    }
    let scene = load_scene(&args.scene)?;
    let seed = args.seed.unwrap_or(scene.render_options().seed);
    let params = params.seed(seed);
    let mut options = scene.render_options().clone().seed(seed);
    if let Some((w, h)) = size {
        options = options.size(w, h);
    }
    if let Some(k) = args.iterations {
        options = options.iterations(k);
    }
    if let Some(p) = args.photons {
        options = options.photons(p);
    }
    let frames = args
        .frames
        .unwrap_or(if targets.is_empty() { 1 } else { 12 });
    if frames == 1 && !targets.is_empty() {
        eprintln!(
            "caustic: warning: --frames 1 renders t = 0 only, where the caustic is as traced, so the targets are not shown (use 2 frames or more)"
        );
    }
    options = options.frames(frames);
    run_job(Job {
        scene,
        options,
        targets,
        params,
        exposure: args.exposure,
        out: args.out.clone(),
        json: args.json,
        label: args.scene.clone(),
        targets_given: args.targets.clone(),
    })
}

/// Run `caustic demo`: the copper ring's cardioid caustic (paper Fig. 10) turning into a
/// heart over 12 frames.
pub fn run_demo(args: &DemoArgs) -> CliResult<()> {
    let scene = load_scene("builtin:ring")?;
    let options = scene
        .render_options()
        .clone()
        .size(320, 240)
        .iterations(6)
        .photons(120_000)
        .frames(12);
    run_job(Job {
        scene,
        options,
        targets: vec![load_target("shape:heart")?],
        params: blend_params(
            (
                2e-4,
                caustic_blend::DEFAULT_W,
                caustic_blend::DEFAULT_SUBSET,
                0,
            ),
            0.35,
            0.0,
        )?,
        exposure: 0.0,
        out: args.out.clone(),
        json: args.json,
        label: "demo (builtin:ring → heart)".into(),
        targets_given: vec!["shape:heart".into()],
    })
}

//! `modal animate`: keyframe animation of a scene (`spacetime::Scene`, format in docs/cli.md)
//! written as glTF, PC2 or a frame sequence. The scene and every file it names are read and
//! validated, and the output name parsed, before any progress is drawn or any file written.

use crate::error::{CliError, Result};
use crate::output::{AnimateModel, AnimateOutput, AnimatePiece, JsonStyle, print_report};
use spacetime::export::{ExportOptions, Output, contact_sheet, uniform_times, write};
use spacetime::{PreprocessOptions, Scene};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `modal animate`.
#[derive(Debug, clap::Args)]
pub struct AnimateArgs {
    /// The scene (JSON, version 1; see docs/cli.md).
    pub scene: PathBuf,
    /// Output: OUT.glb, OUT.pc2, or a frame pattern DIR/frame_%04d.EXT (EXT: obj, ply, off,
    /// gltf, glb, msh).
    #[arg(short = 'o', long = "output")]
    pub output: String,
    /// Frames per second of the uniform sample grid from the first to the last keyframe.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Sample exactly these times (seconds, comma separated) instead of the --fps grid.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub times: Vec<f64>,
    /// Print a JSON report (frames, dim, timings, energies, keyframe error, kernel) on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write a contact sheet (PNG): evenly spaced shaded snapshots, keyframes marked.
    #[arg(long, value_name = "SHEET.png")]
    pub preview: Option<PathBuf>,
    /// Number of snapshots of the contact sheet.
    #[arg(long, default_value_t = 8)]
    pub preview_panels: usize,
    /// Keep the preprocess in this file: reuse it while the body, constraints, spaces and
    /// (reduced) poses are unchanged, else compute it and write the file.
    #[arg(long, value_name = "FILE.json")]
    pub preprocessed: Option<PathBuf>,
    /// glTF: always bake frames as morph targets (for viewers that cap active targets).
    #[arg(long)]
    pub bake: bool,
}

/// A progress bar whose message is the preprocess stage.
struct StageBar(indicatif::ProgressBar);

impl StageBar {
    fn new() -> StageBar {
        let b = indicatif::ProgressBar::new(0);
        b.set_style(
            indicatif::ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} ({elapsed})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        StageBar(b)
    }
}

impl eigen::Progress for StageBar {
    fn report(&self, stage: &str, done: u64, total: u64) {
        if self.0.message() != stage {
            self.0.set_message(stage.to_string());
        }
        self.0.set_length(total);
        self.0.set_position(done);
    }
}

/// The `piece_models` rows of the JSON report.
fn piece_models(prepared: &spacetime::Prepared, report: &spacetime::Report) -> Vec<AnimatePiece> {
    let anim = &prepared.animation;
    anim.pieces
        .iter()
        .enumerate()
        .map(|(p, piece)| {
            let knots =
                if piece.models.is_empty() { vec![piece.model] } else { piece.models.clone() };
            // Each model once, in knot order (knots with the same state share one).
            let mut list: Vec<usize> = Vec::with_capacity(knots.len());
            for m in knots {
                if !list.contains(&m) {
                    list.push(m);
                }
            }
            let models: Vec<AnimateModel> = list
                .iter()
                .map(|&i| {
                    let m = &anim.models[i];
                    let values = m.eigenvalues();
                    AnimateModel {
                        index: i,
                        linearised_at: prepared.model_states.get(i).cloned().unwrap_or_default(),
                        dim: m.dim(),
                        smallest_eigenvalue: values.first().copied().unwrap_or(f64::NAN),
                        negative_eigenvalues: values.iter().filter(|&&l| l < 0.0).count(),
                    }
                })
                .collect();
            AnimatePiece {
                method: if piece.models.is_empty() {
                    spacetime::Method::OnePoint
                } else {
                    anim.method
                },
                smallest_eigenvalue: models
                    .iter()
                    .map(|m| m.smallest_eigenvalue)
                    .fold(f64::INFINITY, f64::min),
                models,
                energy_f2: report.energy_f2_per_piece.get(p).copied().unwrap_or(f64::NAN),
            }
        })
        .collect()
}

/// Run `modal animate`.
pub fn run(args: &AnimateArgs) -> Result<()> {
    let output = Output::parse(&args.output)?;
    let scene = Scene::load(&args.scene)?;
    output.check(&scene.body)?;
    let (start, end) = scene.time_range();
    let times = if args.times.is_empty() {
        uniform_times(start, end, args.fps)?
    } else {
        if let Some(t) = args.times.iter().find(|t| !(t.is_finite() && **t >= start && **t <= end))
        {
            return Err(CliError::Usage(format!(
                "--times: {t} is outside the keyframe times [{start}, {end}]"
            )));
        }
        args.times.clone()
    };
    if let Some(p) = &args.preview
        && !p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        return Err(CliError::Usage(format!(
            "--preview {}: the sheet is a .png file",
            p.display()
        )));
    }
    for p in args.preview.iter().chain(&args.preprocessed) {
        spacetime::export::check_folder(p)?;
    }
    if args.preview_panels == 0 || args.preview_panels > 64 {
        return Err(CliError::Usage("--preview-panels must be in 1..=64".into()));
    }
    let bar = StageBar::new();
    let opts = PreprocessOptions::default();
    let prepared = match &args.preprocessed {
        Some(file) => scene.preprocess_cached(file, &opts, &bar),
        None => scene.preprocess(&opts, &bar).map(|p| (p, false)),
    };
    bar.0.finish_and_clear();
    let (prepared, preprocess_cached) = prepared?;
    // The first solve projects the keyframes; the second, with those projections cached, is
    // what an edit of times, weights, damping or stiffness costs (Algorithm 1's update).
    let mut cache = spacetime::Projection::new();
    let first = Instant::now();
    prepared.animation.solve_cached(&mut cache)?;
    let solve_seconds = first.elapsed().as_secs_f64();
    let update = Instant::now();
    let motion = prepared.animation.solve_cached(&mut cache)?;
    let update_seconds = update.elapsed().as_secs_f64();
    let report = motion.report(&prepared.animation)?;
    let fps = args.times.is_empty().then_some(args.fps);
    let written =
        write(&output, &scene.body, &motion, &times, &ExportOptions { bake: args.bake, fps })?;
    if let Some(sheet) = &args.preview {
        let png =
            contact_sheet(&scene.body, &motion, &scene.keyframe_times(), args.preview_panels, 240)?;
        mesh_core::io::write_atomic(sheet, &png)?;
    }
    let models = &prepared.animation.models;
    let out = AnimateOutput {
        frames: times.len(),
        dim: models.iter().map(|m| m.dim()).max().unwrap_or(0),
        dims: models.iter().map(|m| m.dim()).collect(),
        pieces: prepared.animation.pieces.len(),
        preprocess_seconds: prepared.seconds,
        preprocess_cached,
        update_seconds,
        solve_seconds,
        energy_f2: report.energy_f2,
        energy_f2_per_mode: report.energy_f2_per_mode.clone(),
        keyframe_error: report.keyframe_error,
        keyframe_errors: report.keyframe_errors.clone(),
        kernel_dim: models.first().map_or(0, |m| m.kernel().dim),
        morph_targets: written.morph_targets,
        baked: written.baked,
        files: written.files.len(),
        output: args.output.clone(),
        method: scene.method,
        piece_models: piece_models(&prepared, &report),
    };
    let json = args.json.then_some(JsonStyle::Pretty);
    print_report(&out, json, |w| {
        writeln!(
            w,
            "{} frames of {} piece(s), dim {:?}, kernel {}: preprocess {:.3} s, update {:.6} s",
            out.frames,
            out.pieces,
            out.dims,
            out.kernel_dim,
            out.preprocess_seconds,
            out.update_seconds
        )?;
        writeln!(w, "E_f2 {:.6e}, keyframe error {:.3e}", out.energy_f2, out.keyframe_error)?;
        if out.method != spacetime::Method::OnePoint {
            let lowest: Vec<String> =
                out.piece_models.iter().map(|p| format!("{:.4e}", p.smallest_eigenvalue)).collect();
            writeln!(w, "{}: smallest λ per piece [{}]", out.method.name(), lowest.join(", "))?;
        }
        writeln!(w, "wrote {} file(s): {}", out.files, out.output)
    })
}

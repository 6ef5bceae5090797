//! `cargo xtask draw`: pictures of a model at equilibrium.
//!
//! Solves one (model, posture, loads) scene and writes one picture, as SVG and PNG: the
//! dorsal and lateral views of [`extensor_figures::picture`], laid out from the equilibrium
//! by [`extensor_figures::picture::scene::of_equilibrium`].
//!
//! Files: `{out}/{model}_{posture}.svg` and `.png` (out defaults to results/draw/), both drawn
//! before either is written (see [`extensor_figures::plot::output::render`]).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use extensor_model::network::{Loads, Model, assemble};
use extensor_model::skeleton::Posture;
use extensor_model::{SolverOptions, solve};

use extensor_figures::picture::render;
use extensor_figures::picture::scene::{Caption, of_equilibrium};
use extensor_figures::plot::{output, text};

use super::CmdResult;
use super::scene::{NetworkArgs, load_model, parse_loads, resolve_posture};
use crate::paths;

/// Arguments of `cargo xtask draw`.
#[derive(Args)]
pub struct DrawArgs {
    /// The network.
    #[command(flatten)]
    pub network: NetworkArgs,
    /// Output folder (default: results/draw/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// File name stem (default: MODEL_POSTURE).
    #[arg(long)]
    pub name: Option<String>,
    /// Picture width in pixels (the height follows from the geometry).
    #[arg(long, default_value_t = 1800)]
    pub width: u32,
}

/// A file-name-safe version of `text`.
fn file_tag(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '-'
            }
        })
        .collect()
}

/// One picture to draw: a model at a posture under loads.
pub struct Drawn<'a> {
    /// The model (lesioned or not).
    pub model: &'a Model,
    /// What the posture is called in the title.
    pub posture_name: &'a str,
    /// The posture.
    pub posture: Posture,
    /// The muscle forces (N).
    pub loads: &'a Loads,
    /// The parameter file, for the title.
    pub params: Option<&'a Path>,
    /// A further part of the title's second line (e.g. the lesions).
    pub extra: Option<String>,
    /// Output folder.
    pub dir: &'a Path,
    /// File name stem.
    pub stem: &'a str,
    /// Width in pixels.
    pub width: u32,
}

/// Solves `d`'s equilibrium (a cold solve, on the network its loaded muscles reach) and
/// writes its dorsal and lateral pictures to DIR/STEM.svg and .png.
pub fn draw_model(d: &Drawn) -> Result<(), Box<dyn std::error::Error>> {
    let model = d.model;
    let scene = assemble(model, d.posture, d.loads)?;
    let opts = SolverOptions::default();
    let eq = solve(&scene, &opts).map_err(|e| format!("{}: {e}", model.source))?;
    let model_name = model.file.name.clone();
    let pic = of_equilibrium(
        &scene,
        &eq,
        &Caption {
            model: &model_name,
            posture_label: d.posture_name,
            posture: d.posture,
            params: d.params,
            extra: d.extra.as_deref(),
            tolerance_n: opts.tolerance,
        },
    );
    text::fonts()?;
    let layout = render::Layout::new(&pic, d.width);
    std::fs::create_dir_all(d.dir).map_err(|e| format!("{}: {e}", d.dir.display()))?;
    let drawing = render::Drawing {
        pic: &pic,
        lay: &layout,
    };
    output::render(&d.dir.join(d.stem), layout.size, &drawing)?;
    let svg_path = d.dir.join(format!("{}.svg", d.stem));
    let png_path = d.dir.join(format!("{}.png", d.stem));
    eprintln!(
        "{model_name} at {}: {} iterations, max residual {:.2e} N; wrote {} and {} ({}x{} px)",
        d.posture_name,
        eq.minimum.iterations,
        eq.minimum.max_residual,
        svg_path.display(),
        png_path.display(),
        layout.size.0,
        layout.size.1
    );
    Ok(())
}

/// Runs the command.
pub fn run(a: DrawArgs) -> CmdResult {
    if !(400..=10_000).contains(&a.width) {
        return Err(format!("--width {}: must be 400 to 10000 px", a.width).into());
    }
    let lesions = a.network.lesions.read()?;
    let model = load_model(&a.network.model, a.network.params.as_ref())?;
    let posture = resolve_posture(&a.network.posture)?;
    let loads = parse_loads(&model, a.network.load, a.network.muscles.as_deref())?;
    let (model, record) = lesions.apply(model, Some(posture))?;
    let loads = lesions.loads(record.as_ref(), loads);
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| paths::default_file("results/draw"));
    let stem = match &a.name {
        Some(n) => file_tag(n),
        None => format!(
            "{}_{}",
            file_tag(&model.file.name),
            file_tag(&a.network.posture)
        ),
    };
    let extra = (!lesions.is_empty()).then(|| format!("lesions: {}", lesions.specs().join(", ")));
    draw_model(&Drawn {
        model: &model,
        posture_name: &a.network.posture,
        posture,
        loads: &loads,
        params: a.network.params.as_deref(),
        extra,
        dir: &dir,
        stem: &stem,
        width: a.width,
    })?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_tags_are_safe() {
        assert_eq!(file_tag("mid-flexion"), "mid-flexion");
        assert_eq!(file_tag("45,45,10"), "45-45-10");
        assert_eq!(file_tag("a/b c"), "a-b-c");
        assert_eq!(file_tag("my_model"), "my_model");
    }
}

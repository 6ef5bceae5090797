//! `cargo xtask draw`: pictures of a model at equilibrium.
//!
//! Solves one (model, posture, loads) scene and writes one picture, as SVG and PNG: the
//! dorsal and lateral views of [`extensor_figures::picture`], laid out from the equilibrium
//! by [`extensor_figures::picture::scene::of_equilibrium`].
//!
//! Files: `{out}/{model}_{posture}.svg` and `.png` (out defaults to results/draw/), both drawn
//! before either is written (see [`extensor_figures::plot::output::render`]).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use extensor_model::network::assemble;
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

/// Runs the command.
pub fn run(a: DrawArgs) -> CmdResult {
    if !(400..=10_000).contains(&a.width) {
        return Err(format!("--width {}: must be 400 to 10000 px", a.width).into());
    }
    let model = load_model(&a.network.model, a.network.params.as_ref())?;
    let posture = resolve_posture(&a.network.posture)?;
    let loads = parse_loads(&model, a.network.load, a.network.muscles.as_deref())?;
    let scene = assemble(&model, posture, &loads)?;
    let opts = SolverOptions::default();
    let eq = solve(&scene, &opts).map_err(|e| format!("{}: {e}", model.source))?;

    let model_name = model.file.name.clone();
    let pic = of_equilibrium(
        &scene,
        &eq,
        &Caption {
            model: &model_name,
            posture_label: &a.network.posture,
            posture,
            params: a.network.params.as_deref(),
            tolerance_n: opts.tolerance,
        },
    );
    text::fonts()?;
    let layout = render::Layout::new(&pic, a.width);

    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| paths::default_file("results/draw"));
    let stem = match &a.name {
        Some(n) => file_tag(n),
        None => format!("{}_{}", file_tag(&model_name), file_tag(&a.network.posture)),
    };
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let drawing = render::Drawing {
        pic: &pic,
        lay: &layout,
    };
    output::render(&dir.join(&stem), layout.size, &drawing)?;
    let svg_path = dir.join(format!("{stem}.svg"));
    let png_path = dir.join(format!("{stem}.png"));
    eprintln!(
        "{model_name} at {}: {} iterations, max residual {:.2e} N; wrote {} and {} ({}x{} px)",
        a.network.posture,
        eq.minimum.iterations,
        eq.minimum.max_residual,
        svg_path.display(),
        png_path.display(),
        layout.size.0,
        layout.size.1
    );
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

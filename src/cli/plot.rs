//! `spikewalk plot`: figures of a run, study or lesion study directory, as SVG and PNG.

use std::path::PathBuf;

use clap::Args;

use spikewalk_plot::{default_out_dir, plot_directory};

/// Arguments of `spikewalk plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A run directory (spikewalk evolve; a --population-index run after spikewalk merge),
    /// a study directory (spikewalk study) or a lesion study directory (spikewalk lesion).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Where the figures go (created if needed; figures of the same names are replaced)
    /// [default: DIR/figures].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: PlotArgs) -> anyhow::Result<()> {
    let out = args.out.unwrap_or_else(|| default_out_dir(&args.dir));
    let report = plot_directory(&args.dir, &out)?;
    let figures = report.files.len() / 2;
    println!(
        "{} {}: {figures} figure{} in {}",
        report.kind,
        args.dir.display(),
        if figures == 1 { "" } else { "s" },
        out.display()
    );
    for file in &report.files {
        println!("  {}", file.display());
    }
    Ok(())
}

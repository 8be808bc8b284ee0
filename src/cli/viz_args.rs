//! Recording options shared by `evolve` and `replay`: where the Rerun recording goes and
//! how its replays are drawn (the drawing options serve `lesion` too).

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use spikewalk_viz::look::DEFAULT_VIEW_WIDTH;
use spikewalk_viz::{ColorBy, Look, Sink};

/// `--save`, `--connect`, `--spawn`, `--no-viz`.
#[derive(Debug, Args, Clone)]
pub struct VizArgs {
    /// Save the Rerun recording to this .rrd file (open it with `rerun FILE.rrd`, from
    /// `pip install rerun-sdk==0.36.3`). Default when no viewer is asked for.
    #[arg(long, value_name = "FILE.rrd")]
    pub save: Option<PathBuf>,
    /// Stream to a running Rerun viewer [default URL: rerun+http://127.0.0.1:9876/proxy].
    #[arg(long, value_name = "URL", num_args = 0..=1, conflicts_with = "spawn")]
    pub connect: Option<Option<String>>,
    /// Start a Rerun viewer (`rerun` on PATH) and stream to it.
    #[arg(long)]
    pub spawn: bool,
    /// Record nothing.
    #[arg(long, conflicts_with_all = ["save", "connect", "spawn"])]
    pub no_viz: bool,
    /// How replays are drawn.
    #[command(flatten)]
    pub look: LookArgs,
}

/// `--view-width`, `--masses`, `--color-by`: how replays are drawn.
#[derive(Debug, Args, Clone)]
pub struct LookArgs {
    /// Voxels a robot view spans across (at twice as wide as tall; the camera follows the
    /// robot at this scale, the same for every replay).
    #[arg(long, value_name = "VOXELS", default_value_t = f64::from(DEFAULT_VIEW_WIDTH))]
    pub view_width: f64,
    /// Also draw the robot's point masses.
    #[arg(long)]
    pub masses: bool,
    /// What tints the actuators: their actual length or the commanded target.
    #[arg(long, value_enum, default_value_t = ColorByArg::Length)]
    pub color_by: ColorByArg,
}

/// `--color-by` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorByArg {
    /// The actuator's length ÷ rest length (what the body does).
    Length,
    /// The commanded target (what the network asks for).
    Target,
}

impl LookArgs {
    /// The look, or a one-line error for a view width out of range.
    pub fn look(&self) -> anyhow::Result<Look> {
        let view_width = Look::checked_view_width(self.view_width).map_err(anyhow::Error::msg)?;
        Ok(Look {
            color_by: match self.color_by {
                ColorByArg::Length => ColorBy::Length,
                ColorByArg::Target => ColorBy::Target,
            },
            view_width,
            masses: self.masses,
        })
    }
}

impl VizArgs {
    /// The sink: `--no-viz` none; a viewer if asked for (plus a file with `--save`);
    /// otherwise a file, `--save` or `default_file`.
    pub fn sink(&self, default_file: &Path) -> Sink {
        if self.no_viz {
            return Sink::None;
        }
        let wants_viewer = self.connect.is_some() || self.spawn;
        let save = match (&self.save, wants_viewer) {
            (Some(path), _) => Some(path.clone()),
            (None, false) => Some(default_file.to_path_buf()),
            (None, true) => None,
        };
        Sink::from_options(save, self.connect.clone(), self.spawn)
    }
}

/// A one-line description of where a recording went, for the final message.
pub fn describe_sink(sink: &Sink) -> String {
    match sink {
        Sink::None => "no recording".to_owned(),
        Sink::Memory => "an in-memory recording".to_owned(),
        Sink::File(path) => format!(
            "recording saved to {} (open: rerun {})",
            path.display(),
            path.display()
        ),
        Sink::Live(_) => "recording streamed to the viewer".to_owned(),
        Sink::LiveAndFile(_, path) => {
            format!(
                "recording streamed to the viewer and saved to {}",
                path.display()
            )
        }
    }
}

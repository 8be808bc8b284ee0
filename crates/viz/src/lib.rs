//! Recording runs for the Rerun viewer (`docs/recording.md`): the only code that touches
//! Rerun.
//!
//! The simulation side knows nothing about Rerun. It sends plain [`VizMsg`]s through a
//! [`VizSender`] over a bounded channel to one logging thread, which owns the
//! `RecordingStream` and turns the messages into entities ([`paths`]) with the colours of
//! [`colors`], under the default layout of [`blueprint()`].
//!
//! ```no_run
//! use spikewalk_viz::{Recorder, RecorderOptions, Sink, VizMsg};
//! # fn main() -> Result<(), spikewalk_viz::VizError> {
//! let recorder = Recorder::start(
//!     Sink::File("run.rrd".into()),
//!     RecorderOptions::new("evolve seed=42 preset=paper", true),
//! )?;
//! let viz = recorder.sender();
//! viz.send(VizMsg::BestSoFar { generation: 0, pop: 3, fitness: 97.5 })?;
//! let finished = recorder.finish()?; // flushes and writes the file footer
//! assert_eq!(finished.dropped, 0);
//! # Ok(()) }
//! ```

pub mod bench;
pub mod blueprint;
pub mod colors;
mod columns;
pub mod evolution;
pub mod frames;
pub mod legend;
pub mod lesion;
mod logger;
pub mod look;
pub mod messages;
pub mod paths;
mod recorder;
pub mod replay;

use std::path::PathBuf;

pub use blueprint::blueprint;
pub use frames::{platform, robot_topology, world_voxels, ReplayRecorder, FRAME_BLOCK};
pub use look::{ColorBy, Look};
pub use messages::{
    EventLevel, FrameBlock, FrameLayout, FrameMut, FrameRef, MatrixPlot, Rect, ReplayId,
    RobotTopology, RunInfo, VizMsg, VoxelQuad, WorldVoxel,
};
#[cfg(test)]
pub(crate) use recorder::capture;
pub use recorder::{
    Finished, Live, Recorder, RecorderOptions, Sink, VizSender, CHANNEL_CAPACITY,
    DEFAULT_CONNECT_URL, FRAME_BLOCKS,
};

/// What can go wrong while recording.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// No viewer answered at the URL within the SDK's connect timeout.
    #[error(
        "no Rerun viewer at {url} (waited {waited_secs} s). Start one with 'rerun' \
         (pip install rerun-sdk==0.36.3), or use --spawn or --save FILE.rrd"
    )]
    NoViewer {
        /// The URL tried.
        url: String,
        /// How long the SDK tried to connect.
        waited_secs: u64,
    },
    /// The viewer could not be started.
    #[error("could not start a Rerun viewer: {0}")]
    Spawn(String),
    /// The URL is not a viewer's gRPC proxy URL.
    #[error("{0:?} is not a Rerun viewer URL (expected e.g. rerun+http://127.0.0.1:9876/proxy)")]
    BadUrl(String),
    /// The recording file could not be created.
    #[error("cannot write the recording {}: {source}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// Why.
        source: rerun::RecordingStreamError,
    },
    /// Rerun refused to log something.
    #[error("recording failed: {0}")]
    Log(#[from] rerun::RecordingStreamError),
    /// Writing the recorded data out failed.
    #[error("flushing the recording failed: {0}")]
    Flush(String),
    /// The recording file could not be written to its end, or moved to its name.
    #[error("writing the recording {} failed: {reason}", path.display())]
    Write {
        /// The file asked for.
        path: PathBuf,
        /// Why, as the OS says it.
        reason: String,
    },
    /// The logging thread could not be started.
    #[error("could not start the logging thread: {0}")]
    Thread(std::io::Error),
    /// The logging thread has stopped; [`Recorder::finish`] returns its error.
    #[error("the visualization logger has stopped")]
    LoggerStopped,
    /// The logging thread panicked.
    #[error("the visualization logger panicked")]
    LoggerPanicked,
    /// A frame or replay end named a replay that was not started (or already ended).
    #[error("replay {0} was not started")]
    UnknownReplay(u16),
    /// The world has no robot.
    #[error("the world has no robot to record")]
    NoRobot,
    /// A matrix's values do not match its labels.
    #[error("matrix {name}: {values} values for {rows} row and {columns} column labels")]
    MatrixShape {
        /// The matrix.
        name: String,
        /// Values given.
        values: usize,
        /// Row labels.
        rows: usize,
        /// Column labels.
        columns: usize,
    },
    /// The robot does not fit a frame.
    #[error("cannot record this robot: {0}")]
    Topology(String),
}

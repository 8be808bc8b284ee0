//! Where the recording goes, and the logging thread that owns it
//! (docs/recording.md §4, §5).
//!
//! ```text
//! sim thread ──VizMsg──▶ crossbeam bounded(1024) ──▶ logger thread (owns the RecordingStream)
//! ```

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU16, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use crossbeam_channel::{Receiver, Sender, TryRecvError, TrySendError};
use rerun::external::re_uri::RedapUri;
use rerun::log::ChunkBatcherConfig;
use rerun::sink::{FileSink, GrpcSink, LogSink, MemorySinkStorage};
use rerun::{RecordingStream, RecordingStreamBuilder, SpawnError, SpawnOptions};
use spikewalk_engine::runs::{PartialFile, RunError};

use super::blueprint::{blueprint, send_blueprint};
use super::logger::Logger;
use super::look::Look;
use super::messages::{FrameBlock, FrameLayout, ReplayId, VizMsg};
use super::paths;
use super::VizError;
use rerun::blueprint::BlueprintActivation;

/// Where a viewer is reached by default: `rerun` started on this machine.
pub const DEFAULT_CONNECT_URL: &str = rerun::DEFAULT_CONNECT_URL;
/// Messages the channel holds before evolution messages are dropped and replays wait.
pub const CHANNEL_CAPACITY: usize = 1024;
/// How long start-up waits for a viewer: the SDK gives up connecting after 5 s.
const CONNECT_WAIT: Duration = Duration::from_secs(6);
/// Batching for files and memory: chunks are cut by row count (at most 1024 rows per
/// entity) and at our own flushes (once per generation, at each replay's end), never by
/// time or by the SDK's byte estimate, which both vary between runs. So the same run gives
/// the same chunks, and `rerun rrd compare --unordered --ignore-timeline log_time` matches
/// two runs (the order of chunks in the file still varies). Live sinks keep the SDK's
/// low-latency default.
const REPRODUCIBLE_BATCHING: ChunkBatcherConfig = ChunkBatcherConfig {
    flush_tick: Duration::MAX,
    flush_num_bytes: u64::MAX,
    flush_num_rows: 1024,
    ..ChunkBatcherConfig::DEFAULT
};
/// Frame blocks a recorder owns: the simulation side fills them and the logger hands them
/// back once logged. When all are on their way, a replay waits for one to come back (as
/// it waits for room in the channel), so recording allocates nothing after the first
/// blocks are sized.
pub const FRAME_BLOCKS: usize = 8;
/// How long a spawned viewer may take to listen before the connection check starts.
const SPAWN_WAIT: Duration = Duration::from_secs(15);

/// A live viewer to stream to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Live {
    /// A viewer the user already started (`rerun`), at this URL (`--connect [URL]`).
    Connect(String),
    /// Start `rerun` from `PATH`, or reuse a viewer already on port 9876 (`--spawn`).
    Spawn,
}

/// Where the recording goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Sink {
    /// No recording and no logger thread: sending is a no-op (the fastest default).
    None,
    /// Kept in memory (tests): [`Finished::memory`] holds the messages.
    Memory,
    /// Written to an `.rrd` file (`--save FILE.rrd`).
    File(PathBuf),
    /// Streamed to a viewer.
    Live(Live),
    /// Streamed to a viewer and written to a file (`--save` with `--connect` or `--spawn`).
    LiveAndFile(Live, PathBuf),
}

impl Sink {
    /// The sink for the CLI options `--save`, `--connect [URL]` and `--spawn`
    /// (`connect = Some(None)` means `--connect` without a URL).
    pub fn from_options(
        save: Option<PathBuf>,
        connect: Option<Option<String>>,
        spawn: bool,
    ) -> Sink {
        let live = match connect {
            Some(url) => Some(Live::Connect(
                url.unwrap_or_else(|| DEFAULT_CONNECT_URL.to_owned()),
            )),
            None if spawn => Some(Live::Spawn),
            None => None,
        };
        match (live, save) {
            (None, None) => Sink::None,
            (None, Some(path)) => Sink::File(path),
            (Some(live), None) => Sink::Live(live),
            (Some(live), Some(path)) => Sink::LiveAndFile(live, path),
        }
    }
}

/// How a recording is set up.
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderOptions {
    /// Shown by the viewer, e.g. `evolve seed=42 preset=paper` or `replay gen049`.
    pub recording_name: String,
    /// Replay prefixes known up front, for the default blueprint (later replays update it).
    pub replays: Vec<String>,
    /// The recording holds an evolution run (the blueprint gets the fitness plot).
    pub evolution: bool,
    /// How replays are drawn: colours, camera, point masses.
    pub look: Look,
    /// Capacity of the channel to the logger.
    pub channel_capacity: usize,
}

impl RecorderOptions {
    /// Options for a recording named `recording_name`, with no replay known yet.
    pub fn new(recording_name: impl Into<String>, evolution: bool) -> Self {
        RecorderOptions {
            recording_name: recording_name.into(),
            replays: Vec::new(),
            evolution,
            look: Look::default(),
            channel_capacity: CHANNEL_CAPACITY,
        }
    }
}

/// What travels on the channel: messages, and the recorder's request to stop.
enum Envelope {
    Msg(VizMsg),
    Finish,
}

/// The simulation side's handle: cheap to clone, never touches Rerun.
///
/// [`Self::send`] applies the channel policy of docs/recording.md §5 by message kind:
/// * evolution summaries (`PopGeneration`, `PopulationBand`, `BestSoFar`, `Event`) use
///   `try_send`: when the channel is full the message is dropped and counted
///   ([`Self::dropped`]); evolution never waits for the viewer;
/// * everything else (run start and end, interruptions, replays) waits for room, because
///   a replay with missing frames would be wrong. A replay is then throttled to the logger.
///
/// Once the logger thread has stopped (after an error, see [`Recorder::finish`]), sends
/// return [`VizError::LoggerStopped`]; report it once and carry on without visualization.
#[derive(Clone)]
pub struct VizSender {
    tx: Option<Sender<Envelope>>,
    dropped: Arc<AtomicU64>,
    next_replay: Arc<AtomicU16>,
    blocks: Arc<BlockPool>,
}

/// The frame blocks of a recorder: those never used yet, and those the logger handed back.
struct BlockPool {
    /// Blocks not used yet, made when the recorder starts. Boxed like the blocks that
    /// travel the channels, so handing one out moves a pointer and allocates nothing.
    #[allow(clippy::vec_box)]
    unused: Mutex<Vec<Box<FrameBlock>>>,
    /// Blocks the logger has logged; `None` without a logger (tests, no recording), where a
    /// fresh block is made whenever none is unused.
    returned: Option<Receiver<Box<FrameBlock>>>,
}

impl BlockPool {
    fn new(returned: Option<Receiver<Box<FrameBlock>>>) -> Self {
        let blocks = if returned.is_some() { FRAME_BLOCKS } else { 0 };
        BlockPool {
            unused: Mutex::new((0..blocks).map(|_| Box::default()).collect()),
            returned,
        }
    }
}

/// Waits for the logger to hand a block back, polling rather than blocking: crossbeam
/// allocates a channel's list of waiting receivers (and the thread's waiting context) the
/// first time a receiver blocks, and whether the simulating thread ever waits depends on how
/// fast the logger is; a replay's allocations must not (tests/viz/alloc.rs). A block takes
/// the logger far longer to log than the 50 µs between polls (docs/performance.md §6).
fn wait_for_block(returned: &Receiver<Box<FrameBlock>>) -> Result<Box<FrameBlock>, VizError> {
    loop {
        match returned.try_recv() {
            Ok(block) => return Ok(block),
            Err(TryRecvError::Empty) => {
                std::thread::sleep(std::time::Duration::from_micros(50));
            }
            Err(TryRecvError::Disconnected) => return Err(VizError::LoggerStopped),
        }
    }
}

impl VizSender {
    fn disabled() -> Self {
        VizSender {
            tx: None,
            dropped: Arc::new(AtomicU64::new(0)),
            next_replay: Arc::new(AtomicU16::new(0)),
            blocks: Arc::new(BlockPool::new(None)),
        }
    }

    /// An empty block for `capacity` frames of `layout` of `replay`: one never used, or one
    /// the logger handed back (waiting for it when all are on their way).
    pub fn frame_block(
        &self,
        replay: ReplayId,
        layout: FrameLayout,
        capacity: usize,
    ) -> Result<Box<FrameBlock>, VizError> {
        let unused = self
            .blocks
            .unused
            .lock()
            .map_err(|_| VizError::LoggerPanicked)?
            .pop();
        let mut block = match (unused, &self.blocks.returned) {
            (Some(block), _) => block,
            (None, Some(returned)) => wait_for_block(returned)?,
            (None, None) => Box::default(),
        };
        block.reset(replay, layout, capacity);
        Ok(block)
    }

    /// False for [`Sink::None`]: callers can skip building frames altogether.
    pub fn is_enabled(&self) -> bool {
        self.tx.is_some()
    }

    /// Sends `msg` with the policy of its kind (see the type's docs).
    pub fn send(&self, msg: VizMsg) -> Result<(), VizError> {
        let Some(tx) = &self.tx else {
            return Ok(());
        };
        let droppable = matches!(
            msg,
            VizMsg::PopGeneration { .. }
                | VizMsg::PopulationBand { .. }
                | VizMsg::BestSoFar { .. }
                | VizMsg::Event { .. }
        );
        if droppable {
            match tx.try_send(Envelope::Msg(msg)) {
                Ok(()) => Ok(()),
                Err(TrySendError::Full(_)) => {
                    self.dropped.fetch_add(1, Ordering::Relaxed);
                    Ok(())
                }
                Err(TrySendError::Disconnected(_)) => Err(VizError::LoggerStopped),
            }
        } else {
            tx.send(Envelope::Msg(msg))
                .map_err(|_| VizError::LoggerStopped)
        }
    }

    /// A fresh id for the next replay of this recording.
    pub fn next_replay_id(&self) -> ReplayId {
        ReplayId(self.next_replay.fetch_add(1, Ordering::Relaxed))
    }

    /// Evolution messages dropped so far because the channel was full.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

/// What a finished recording reports.
pub struct Finished {
    /// Evolution messages dropped because the channel was full (the CLI warns with
    /// `warning: N visualization messages dropped`).
    pub dropped: u64,
    /// A live viewer went away during the run (the CLI warns once).
    pub viewer_disconnected: bool,
    /// The messages of a [`Sink::Memory`] recording.
    pub memory: Option<MemorySinkStorage>,
}

/// A running recording: the logger thread and the handle to feed it.
///
/// Finish it with [`Self::finish`] (dropping it does the same, ignoring errors): the logger
/// drains the channel, flushes, and drops the stream, which writes the `.rrd` footer.
///
/// Ctrl-C: let the handler only set a flag; at the next step or evaluation boundary send
/// [`VizMsg::Interrupted`], then call [`Self::finish`] and return from `main` (exit 130).
/// Never `std::process::exit` while a recorder is alive: the file would lack its footer.
pub struct Recorder {
    sender: VizSender,
    thread: Option<JoinHandle<Result<(), VizError>>>,
    memory: Option<MemorySinkStorage>,
    viewer_lost: Arc<AtomicBool>,
}

impl Recorder {
    /// Starts a recording into `sink` and its logger thread.
    ///
    /// For a live sink this first checks that a viewer answers, and returns
    /// [`VizError::NoViewer`] or [`VizError::Spawn`] before anything is recorded, and before
    /// any file is created.
    pub fn start(sink: Sink, options: RecorderOptions) -> Result<Recorder, VizError> {
        let (live_url, file) = match &sink {
            Sink::None => return Ok(Recorder::disabled()),
            Sink::Memory => (None, None),
            Sink::File(path) => (None, Some(path.clone())),
            Sink::Live(live) => (Some(viewer_url(live)?), None),
            Sink::LiveAndFile(live, path) => (Some(viewer_url(live)?), Some(path.clone())),
        };
        if let Some(url) = &live_url {
            probe_viewer(url).map_err(|e| match sink {
                Sink::Live(Live::Spawn) | Sink::LiveAndFile(Live::Spawn, _) => {
                    VizError::Spawn(format!(
                        "`rerun` started but no viewer answered at {url} (is there a display?). \
                         Use --save FILE.rrd instead"
                    ))
                }
                _ => e,
            })?;
        }

        let mut builder = RecordingStreamBuilder::new(paths::APP_ID)
            .recording_name(options.recording_name.clone())
            // Decided here, not by the RERUN environment variable.
            .enabled(true);
        if live_url.is_none() {
            builder = builder.batcher_config(REPRODUCIBLE_BATCHING);
        }
        // The recording is written under a temporary name and renamed once closed.
        let file = file
            .map(|path| {
                PartialFile::new(&path).map_err(|error| VizError::Write {
                    path: path.clone(),
                    reason: io_reason(error),
                })
            })
            .transpose()?;
        let mut memory = None;
        let rec: RecordingStream = match (&live_url, &file) {
            (None, None) => {
                let (rec, storage) = builder.memory()?;
                memory = Some(storage);
                rec
            }
            (None, Some(file)) => builder.save(file.path()).map_err(|source| VizError::File {
                path: file.target().to_path_buf(),
                source,
            })?,
            (Some(url), None) => builder.connect_grpc_opts(url.clone())?,
            (Some(url), Some(file)) => {
                let file_sink = FileSink::new(file.path()).map_err(|e| VizError::File {
                    path: file.target().to_path_buf(),
                    source: e.into(),
                })?;
                builder.set_sinks((GrpcSink::new(proxy_uri(url)?), file_sink))?
            }
        };

        // The layout of this kind of recording, active at once and the default: replays,
        // evolution runs and lesion studies share one application id, so a layout kept
        // from another kind of recording would not fit this one ("reset to default" in the
        // viewer brings it back after a change).
        send_blueprint(
            &rec,
            blueprint(&options.replays, options.evolution, &options.look),
            BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        )?;
        let viewer_lost = Arc::new(AtomicBool::new(false));
        let (recycle, returned) = crossbeam_channel::bounded(FRAME_BLOCKS);
        let logger = Logger::new(
            rec,
            options.look.clone(),
            options.replays.clone(),
            options.evolution,
            live_url.is_some(),
            Arc::clone(&viewer_lost),
            recycle,
        );
        let (tx, rx) = crossbeam_channel::bounded(options.channel_capacity.max(1));
        let thread = std::thread::Builder::new()
            .name("spikewalk-viz".to_owned())
            .spawn(move || run_logger(logger, rx, file))
            .map_err(VizError::Thread)?;
        Ok(Recorder {
            sender: VizSender {
                tx: Some(tx),
                blocks: Arc::new(BlockPool::new(Some(returned))),
                ..VizSender::disabled()
            },
            thread: Some(thread),
            memory,
            viewer_lost,
        })
    }

    /// A recorder that records nothing ([`Sink::None`]).
    pub fn disabled() -> Recorder {
        Recorder {
            sender: VizSender::disabled(),
            thread: None,
            memory: None,
            viewer_lost: Arc::new(AtomicBool::new(false)),
        }
    }

    /// A handle for the simulation side (clone it for other threads).
    pub fn sender(&self) -> VizSender {
        self.sender.clone()
    }

    /// True once a live viewer has gone away; the run goes on without live view.
    pub fn viewer_disconnected(&self) -> bool {
        self.viewer_lost.load(Ordering::Relaxed)
    }

    /// Drains the channel, flushes, closes the stream (writing the file's footer) and joins
    /// the logger thread. Returns the logger's error if it stopped early.
    ///
    /// Messages sent from other threads after this call are refused with
    /// [`VizError::LoggerStopped`].
    pub fn finish(mut self) -> Result<Finished, VizError> {
        let result = self.stop();
        result.map(|()| Finished {
            dropped: self.sender.dropped(),
            viewer_disconnected: self.viewer_disconnected(),
            memory: self.memory.take(),
        })
    }

    fn stop(&mut self) -> Result<(), VizError> {
        let Some(thread) = self.thread.take() else {
            return Ok(());
        };
        if let Some(tx) = self.sender.tx.take() {
            // Fails only when the logger already stopped; its result says why.
            let _ = tx.send(Envelope::Finish);
        }
        thread.join().map_err(|_| VizError::LoggerPanicked)?
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        // Best effort: an early return in the caller still gets a readable file.
        let _ = self.stop();
    }
}

/// The logger thread: logs until finished or until every sender is gone, then flushes and
/// drops the stream. On a logging error it stops taking messages but still closes the file.
fn run_logger(
    mut logger: Logger,
    rx: Receiver<Envelope>,
    file: Option<PartialFile>,
) -> Result<(), VizError> {
    let mut result = Ok(());
    loop {
        match rx.recv() {
            Ok(Envelope::Msg(msg)) => {
                if let Err(e) = logger.handle(msg) {
                    result = Err(e);
                    break;
                }
            }
            Ok(Envelope::Finish) => {
                // Whatever was queued before the finish request still belongs to the run.
                while let Ok(Envelope::Msg(msg)) = rx.try_recv() {
                    if let Err(e) = logger.handle(msg) {
                        result = Err(e);
                        break;
                    }
                }
                break;
            }
            Err(_) => break,
        }
    }
    drop(rx);
    // A replay cut short still gets the rows it was sent.
    let pending = logger.send_pending_rows();
    let flushed = logger.flush();
    // Dropping the stream is what writes the .rrd footer.
    drop(logger.into_stream());
    let result = result.and(pending).and(flushed);
    let Some(file) = file else {
        return result;
    };
    let path = file.target().to_path_buf();
    match result {
        Ok(()) => file.commit().map_err(|error| VizError::Write {
            path,
            reason: io_reason(error),
        }),
        // The SDK's file sink reports a write error only as its thread's end: the disk is
        // asked what is wrong, and the part written is removed.
        Err(error) => Err(VizError::Write {
            reason: file.abandon(&error.to_string()),
            path,
        }),
    }
}

/// What went wrong with a file, without its path (the error that carries it names it once).
fn io_reason(error: RunError) -> String {
    match error {
        RunError::Io { source, .. } => source.to_string(),
        other => other.to_string(),
    }
}

/// A sender whose messages stay in a channel, for unit tests of what the simulation side
/// sends; the returned function takes the messages sent so far.
#[cfg(test)]
pub(crate) fn capture() -> (VizSender, impl Fn() -> Vec<VizMsg>) {
    let (tx, rx) = crossbeam_channel::unbounded();
    let sender = VizSender {
        tx: Some(tx),
        ..VizSender::disabled()
    };
    let take = move || {
        rx.try_iter()
            .filter_map(|envelope| match envelope {
                Envelope::Msg(msg) => Some(msg),
                Envelope::Finish => None,
            })
            .collect()
    };
    (sender, take)
}

/// The URL to reach the viewer at; spawns it first for [`Live::Spawn`].
fn viewer_url(live: &Live) -> Result<String, VizError> {
    match live {
        Live::Connect(url) => {
            proxy_uri(url)?;
            Ok(url.clone())
        }
        Live::Spawn => {
            // Not `wait_for_bind`: a viewer that cannot bind trips a debug assertion in the
            // SDK; the probe that follows waits for the viewer instead.
            let options = SpawnOptions::default();
            let info = rerun::spawn(&options).map_err(|e| match e {
                SpawnError::ExecutableNotFoundInPath { .. }
                | SpawnError::ExecutableNotFound { .. } => VizError::Spawn(
                    "`rerun` is not on PATH. Install it with 'pip install rerun-sdk==0.36.3', \
                         or use --save FILE.rrd"
                        .to_owned(),
                ),
                SpawnError::Io(e) => VizError::Spawn(e.to_string()),
            })?;
            wait_for_port(info.port, SPAWN_WAIT);
            Ok(format!("rerun+http://127.0.0.1:{}/proxy", info.port))
        }
    }
}

/// Waits until something listens on the local `port`, at most `limit` (a viewer's window
/// and GPU set-up can take seconds).
fn wait_for_port(port: u16, limit: Duration) {
    let addr = std::net::SocketAddr::from(([127, 0, 0, 1], port));
    let started = std::time::Instant::now();
    while started.elapsed() < limit {
        if std::net::TcpStream::connect_timeout(&addr, Duration::from_millis(500)).is_ok() {
            return;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

fn proxy_uri(url: &str) -> Result<rerun::external::re_uri::ProxyUri, VizError> {
    match url.parse::<RedapUri>() {
        Ok(RedapUri::Proxy(uri)) => Ok(uri),
        _ => Err(VizError::BadUrl(url.to_owned())),
    }
}

/// Checks that a viewer answers at `url`, without recording anything: an empty gRPC sink
/// connects and flushes. The SDK gives up after its 5 s connect timeout.
fn probe_viewer(url: &str) -> Result<(), VizError> {
    let sink = GrpcSink::new(proxy_uri(url)?);
    sink.flush_blocking(CONNECT_WAIT)
        .map_err(|_| VizError::NoViewer {
            url: url.to_owned(),
            waited_secs: 5,
        })
}

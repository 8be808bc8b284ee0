//! Turns [`VizMsg`]s into Rerun rows (docs/recording.md §2): the only code that logs.
//!
//! Time rule: Rerun's time cursor is per thread and sticky, so every message logged with
//! `log` starts with `reset_time()` and then sets exactly the one timeline it needs.
//! Replay rows are buffered and sent as columns ([`super::columns`]) whose only timeline is
//! `step`.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use rerun::blueprint::{BlueprintActivation, BlueprintOpts};
use rerun::components::{MarkerShape, MediaType};
use rerun::datatypes::{TensorBuffer, TensorData};
use rerun::external::arrow::array::{ArrayRef, BooleanArray, StringArray, UInt64Array};
use rerun::external::arrow::buffer::ScalarBuffer;
use rerun::{
    AnyValues, Boxes2D, Color, LineStrips2D, RecordingStream, Scalars, SeriesLines, SeriesPoints,
    Tensor, TextDocument, TextLog, TextLogLevel,
};

use super::blueprint::blueprint_with_matrices;
use super::colors::{self, Rgb};
use super::columns::{ReplayColumns, RowStyle};
use super::messages::{
    EventLevel, Frame, MatrixPlot, Rect, ReplayId, RobotTopology, RunInfo, VizMsg,
    NEURONS_PER_NETWORK,
};
use super::paths::{self, PopStat, ReplayPaths};
use super::VizError;

/// What the voxels of actuators are coloured by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorBy {
    /// The actual length ratio (default): shows what the body does.
    #[default]
    Length,
    /// The commanded target (`--color-by target`): shows what the network asks for.
    Target,
}

/// How far past the robot the ground line reaches at replay start, in voxels.
const GROUND_BEHIND: f32 = 5.0;
const GROUND_AHEAD: f32 = 25.0;
/// Margin of the final ground line around the trajectory, in voxels.
const GROUND_MARGIN: f32 = 5.0;
/// Line radius of voxel outlines, in voxels.
const VOXEL_LINE_RADIUS: f32 = 0.03;
/// Radius of point masses, in voxels.
const MASS_RADIUS: f32 = 0.06;
/// Line radius of the ground line, in voxels.
const GROUND_RADIUS: f32 = 0.05;
/// Longest a live flush may take before the logger goes on without waiting.
const LIVE_FLUSH_TIMEOUT: Duration = Duration::from_secs(10);
/// Frames of a replay buffered before its rows are sent as columns, to a file and to a
/// live viewer (which shows them at once). Replays stream their frames while the episode
/// runs, so batches let the SDK encode and write alongside the simulation; the buffers
/// stay bounded (about 1.5 KB per Ubot frame).
const FILE_BATCH_FRAMES: usize = 256;
const LIVE_BATCH_FRAMES: usize = 25;

/// The styles of every drawn replay row.
fn row_style() -> RowStyle {
    RowStyle {
        voxel_radius: VOXEL_LINE_RADIUS,
        mass_radius: MASS_RADIUS,
        mass_color: color(colors::MASS),
    }
}

fn color(rgb: Rgb) -> Color {
    Color::from_rgb(rgb[0], rgb[1], rgb[2])
}

/// State of one replay while its frames arrive.
struct Replay {
    paths: ReplayPaths,
    generation: u64,
    every: u64,
    topology: Arc<RobotTopology>,
    platform: Arc<Vec<Rect>>,
    min_x: f32,
    max_x: f32,
    ground_logged: bool,
    /// Voxel indices in drawing order: passive voxels first, so that the actuators'
    /// colours stay on top where outlines share an edge.
    draw_order: Vec<usize>,
    strips: Vec<[[f32; 2]; 5]>,
    strip_colors: Vec<Color>,
    /// Rows not sent yet.
    columns: ReplayColumns,
}

/// The logging state: the stream plus what earlier messages set up.
pub(crate) struct Logger {
    rec: RecordingStream,
    color_by: ColorBy,
    replays: HashMap<ReplayId, Replay>,
    /// Prefixes shown by the current blueprint, oldest first.
    prefixes: Vec<String>,
    /// Names of the matrices shown by the current blueprint, in logging order.
    matrices: Vec<String>,
    evolution: bool,
    quantiles: bool,
    best: Option<f64>,
    platform_logged: bool,
    live: bool,
    viewer_lost: Arc<AtomicBool>,
}

impl Logger {
    /// A logger over `rec`, whose default blueprint already shows `prefixes`.
    pub(crate) fn new(
        rec: RecordingStream,
        color_by: ColorBy,
        prefixes: Vec<String>,
        evolution: bool,
        live: bool,
        viewer_lost: Arc<AtomicBool>,
    ) -> Self {
        // Files comparable between runs: no wall-clock or tick timeline on any row.
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        Logger {
            rec,
            color_by,
            replays: HashMap::new(),
            prefixes,
            matrices: Vec::new(),
            evolution,
            quantiles: false,
            best: None,
            platform_logged: false,
            live,
            viewer_lost,
        }
    }

    /// Logs one message.
    pub(crate) fn handle(&mut self, msg: VizMsg) -> Result<(), VizError> {
        match msg {
            VizMsg::RunStart(info) => self.run_start(&info),
            VizMsg::PopGeneration {
                pop,
                generation,
                best,
                mean,
                quantiles,
            } => self.pop_generation(pop, generation, best, mean, quantiles),
            VizMsg::BestSoFar {
                generation,
                pop,
                fitness,
            } => self.best_so_far(generation, pop, fitness),
            VizMsg::PopulationBand {
                generation,
                q25,
                median,
                q75,
            } => self.population_band(generation, [q25, median, q75]),
            VizMsg::Event {
                generation,
                level,
                text,
            } => self.event(generation, level, &text),
            VizMsg::ReplayStart {
                replay,
                prefix,
                generation,
                every,
                topology,
                platform,
            } => self.replay_start(replay, prefix, generation, every, topology, platform),
            VizMsg::Frame(frame) => self.frame(&frame),
            VizMsg::ReplayEnd {
                replay,
                fitness,
                displacement,
                steps,
                evaluated_fitness,
            } => self.replay_end(replay, fitness, displacement, steps, evaluated_fitness),
            VizMsg::Matrix(matrix) => self.matrix(&matrix),
            VizMsg::Interrupted { generation, step } => {
                let text = match step {
                    Some(step) => format!("interrupted at gen {generation}, step {step}"),
                    None => format!("interrupted at gen {generation}"),
                };
                self.send_pending_rows()?;
                self.event(generation, EventLevel::Warn, &text)?;
                self.flush()
            }
            VizMsg::RunEnd { generations } => {
                let text = match self.best {
                    Some(best) => format!("run end: {generations} generations, best {best:.3}"),
                    None => format!("run end: {generations} generations"),
                };
                self.send_pending_rows()?;
                self.event(generations.saturating_sub(1), EventLevel::Info, &text)?;
                self.flush()
            }
        }
    }

    /// Writes everything logged so far to the sinks. A live viewer that went away is noted,
    /// not fatal: the run goes on and the SDK drops what it cannot send.
    pub(crate) fn flush(&self) -> Result<(), VizError> {
        if self.live {
            if let Err(rerun::sink::SinkFlushError::Failed { .. }) =
                self.rec.flush_with_timeout(LIVE_FLUSH_TIMEOUT)
            {
                self.viewer_lost.store(true, Ordering::Relaxed);
            }
            Ok(())
        } else {
            self.rec
                .flush_blocking()
                .map_err(|e| VizError::Flush(e.to_string()))
        }
    }

    /// Consumes the logger, returning the stream (dropping it writes the file footer).
    pub(crate) fn into_stream(self) -> RecordingStream {
        self.rec
    }

    fn at_generation(&self, generation: u64) {
        self.rec.reset_time();
        self.rec
            .set_time_sequence(paths::GENERATION, clamp_i64(generation));
    }

    fn run_start(&mut self, info: &RunInfo) -> Result<(), VizError> {
        self.quantiles = info.log_quantiles;
        self.rec
            .send_property(paths::RUN_PROPERTY, &run_properties(info))?;
        for pop in 0..info.populations {
            let name = paths::population(pop);
            let mut stats = vec![(PopStat::Best, 2.0), (PopStat::Mean, 1.0)];
            if info.log_quantiles {
                stats.extend([(PopStat::Q25, 1.0), (PopStat::Q75, 1.0)]);
            }
            for (stat, width) in stats {
                self.rec.log_static(
                    paths::population_series(pop, stat),
                    &SeriesLines::new()
                        .with_names([format!("{name} {}", stat.name())])
                        .with_widths([width])
                        .with_colors([color(colors::population(pop))]),
                )?;
            }
        }
        for (path, name, width) in [
            (paths::BAND_Q25, "populations q25", 1.0),
            (paths::BAND_MEDIAN, "populations median", 2.0),
            (paths::BAND_Q75, "populations q75", 1.0),
        ] {
            self.rec.log_static(
                path,
                &SeriesLines::new()
                    .with_names([name])
                    .with_widths([width])
                    .with_colors([color(colors::POPULATION_BAND)]),
            )?;
        }
        self.rec.log_static(
            paths::BEST_SO_FAR,
            &SeriesLines::new()
                .with_names(["best so far"])
                .with_widths([3.0])
                .with_colors([color(colors::BEST_SO_FAR)]),
        )?;
        let text = format!(
            "run start: seed {}, preset {}, {} populations × {}, {} generations",
            info.seed, info.preset, info.populations, info.popsize, info.generations
        );
        self.event(0, EventLevel::Info, &text)?;
        if !self.evolution {
            self.evolution = true;
            self.send_blueprint()?;
        }
        Ok(())
    }

    fn pop_generation(
        &mut self,
        pop: u32,
        generation: u64,
        best: f64,
        mean: f64,
        quantiles: Option<[f64; 2]>,
    ) -> Result<(), VizError> {
        self.at_generation(generation);
        self.rec.log(
            paths::population_series(pop, PopStat::Best),
            &Scalars::single(best),
        )?;
        self.rec.log(
            paths::population_series(pop, PopStat::Mean),
            &Scalars::single(mean),
        )?;
        if let Some([q25, q75]) = quantiles {
            self.rec.log(
                paths::population_series(pop, PopStat::Q25),
                &Scalars::single(q25),
            )?;
            self.rec.log(
                paths::population_series(pop, PopStat::Q75),
                &Scalars::single(q75),
            )?;
        }
        Ok(())
    }

    fn best_so_far(&mut self, generation: u64, pop: u32, fitness: f64) -> Result<(), VizError> {
        self.at_generation(generation);
        self.rec
            .log(paths::BEST_SO_FAR, &Scalars::single(fitness))?;
        if self.best.is_none_or(|best| fitness < best) {
            self.best = Some(fitness);
            let text = format!(
                "gen {generation} {}: new best {fitness:.3}",
                paths::population(pop)
            );
            self.event(generation, EventLevel::Info, &text)?;
        }
        // Once per generation, so a killed run loses at most one generation of rows.
        self.flush()
    }

    fn population_band(&mut self, generation: u64, band: [f64; 3]) -> Result<(), VizError> {
        self.at_generation(generation);
        for (path, value) in [paths::BAND_Q25, paths::BAND_MEDIAN, paths::BAND_Q75]
            .into_iter()
            .zip(band)
        {
            self.rec.log(path, &Scalars::single(value))?;
        }
        Ok(())
    }

    fn event(&self, generation: u64, level: EventLevel, text: &str) -> Result<(), VizError> {
        self.at_generation(generation);
        let level = match level {
            EventLevel::Info => TextLogLevel::INFO,
            EventLevel::Warn => TextLogLevel::WARN,
        };
        self.rec
            .log(paths::EVENTS, &TextLog::new(text).with_level(level))?;
        Ok(())
    }

    fn replay_start(
        &mut self,
        replay: ReplayId,
        prefix: String,
        generation: u64,
        every: u32,
        topology: Arc<RobotTopology>,
        platform: Arc<Vec<Rect>>,
    ) -> Result<(), VizError> {
        topology.validate()?;
        if !self.platform_logged {
            self.platform_logged = true;
            self.rec.log_static(
                paths::PLATFORM,
                &Boxes2D::from_mins_and_sizes(
                    platform.iter().map(|r| [r.x, -(r.y + r.h)]),
                    platform.iter().map(|r| [r.w, r.h]),
                )
                .with_colors([color(colors::PLATFORM)]),
            )?;
        }
        let paths = ReplayPaths::new(&prefix);
        self.log_replay_styles(&paths, &topology)?;
        let mut draw_order: Vec<usize> = (0..topology.voxels.len()).collect();
        draw_order.sort_by_key(|&v| topology.voxels[v].actuator.is_some());
        let strip_colors = draw_order
            .iter()
            .map(|&v| color(colors::material(topology.voxels[v].kind)))
            .collect();
        let columns = ReplayColumns::new(
            topology.voxels.len(),
            topology.points,
            topology.actuators,
            topology.actuators * NEURONS_PER_NETWORK,
            topology.inputs_per_network,
        );
        self.replays.insert(
            replay,
            Replay {
                columns,
                paths,
                generation,
                every: u64::from(every.max(1)),
                strips: vec![[[0.0; 2]; 5]; topology.voxels.len()],
                draw_order,
                strip_colors,
                topology,
                platform,
                min_x: f32::INFINITY,
                max_x: f32::NEG_INFINITY,
                ground_logged: false,
            },
        );
        if !self.prefixes.contains(&prefix) {
            self.prefixes.push(prefix);
            self.send_blueprint()?;
        }
        Ok(())
    }

    /// The static styles of a replay's series: names, widths, colours and markers.
    fn log_replay_styles(
        &self,
        paths: &ReplayPaths,
        topology: &RobotTopology,
    ) -> Result<(), VizError> {
        let rec = &self.rec;
        rec.log_static(
            paths.fitness.as_str(),
            &SeriesLines::new()
                .with_names([format!(
                    "{} fitness",
                    paths::replay_short_name(&paths.prefix)
                )])
                .with_widths([2.0]),
        )?;
        for i in 0..topology.actuators {
            let c = color(colors::network(i));
            rec.log_static(
                paths.target[i].as_str(),
                &SeriesLines::new()
                    .with_names([format!("a{i} target")])
                    .with_widths([1.0])
                    .with_colors([c]),
            )?;
            rec.log_static(
                paths.length[i].as_str(),
                &SeriesLines::new()
                    .with_names([format!("a{i} length")])
                    .with_widths([2.0])
                    .with_colors([c]),
            )?;
            for k in 0..NEURONS_PER_NETWORK {
                let n = i * NEURONS_PER_NETWORK + k;
                let name = format!("a{i}.{}", paths::neuron_name(k));
                rec.log_static(
                    paths.spikes[n].as_str(),
                    &SeriesPoints::new()
                        .with_names([name.clone()])
                        .with_markers([MarkerShape::Square])
                        .with_marker_sizes([1.5])
                        .with_colors([c]),
                )?;
                rec.log_static(
                    paths.membrane[n].as_str(),
                    &SeriesLines::new()
                        .with_names([name])
                        .with_widths([1.0])
                        .with_colors([c]),
                )?;
            }
            for j in 0..topology.inputs_per_network {
                rec.log_static(
                    paths.inputs[i][j].as_str(),
                    &SeriesLines::new()
                        .with_names([format!("a{i}.d{j}")])
                        .with_widths([1.0])
                        .with_colors([c]),
                )?;
            }
        }
        Ok(())
    }

    /// A matrix as a static tensor whose dimensions carry the axis names, and its table.
    fn matrix(&mut self, matrix: &MatrixPlot) -> Result<(), VizError> {
        let (rows, columns) = (matrix.row_labels.len(), matrix.column_labels.len());
        if matrix.values.len() != rows * columns {
            return Err(VizError::MatrixShape {
                name: matrix.name.clone(),
                values: matrix.values.len(),
                rows,
                columns,
            });
        }
        // f32: the viewer colour-maps float textures; the table keeps the full values.
        let values: Vec<f32> = matrix.values.iter().map(|&v| v as f32).collect();
        let data = TensorData::new(
            vec![rows as u64, columns as u64],
            TensorBuffer::F32(ScalarBuffer::from(values)),
        )
        .with_dim_names([matrix.row_axis.as_str(), matrix.column_axis.as_str()]);
        self.rec.log_static(
            paths::matrix(&matrix.name),
            &Tensor::new(data).with_value_range(colormap_range(&matrix.values)),
        )?;
        self.rec.log_static(
            paths::matrix_table(&matrix.name),
            &TextDocument::new(matrix_markdown(matrix)).with_media_type(MediaType::markdown()),
        )?;
        if !self.matrices.contains(&matrix.name) {
            self.matrices.push(matrix.name.clone());
            self.send_blueprint()?;
        }
        Ok(())
    }

    fn send_blueprint(&self) -> Result<(), VizError> {
        self.rec.send_blueprint_opts(&BlueprintOpts {
            blueprint: blueprint_with_matrices(&self.prefixes, self.evolution, &self.matrices),
            activation: BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        })?;
        Ok(())
    }

    fn frame(&mut self, frame: &Frame) -> Result<(), VizError> {
        let Some(replay) = self.replays.get_mut(&frame.replay) else {
            return Err(VizError::UnknownReplay(frame.replay.0));
        };
        let topology = &replay.topology;
        let pos = &frame.pos[..topology.points];
        for p in pos {
            replay.min_x = replay.min_x.min(p[0]);
            replay.max_x = replay.max_x.max(p[0]);
        }
        if !replay.ground_logged {
            replay.ground_logged = true;
            log_ground(
                &self.rec,
                &replay.paths.ground,
                &replay.platform,
                replay.min_x - GROUND_BEHIND,
                replay.min_x + GROUND_AHEAD,
            )?;
        }

        let step = clamp_i64(frame.step);
        if frame.step.is_multiple_of(replay.every) {
            let flip = |p: usize| {
                let [x, y] = frame.pos[p];
                [x, -y]
            };
            for ((&v, strip), strip_color) in replay
                .draw_order
                .iter()
                .zip(replay.strips.iter_mut())
                .zip(replay.strip_colors.iter_mut())
            {
                let voxel = &topology.voxels[v];
                // Physics order TL, TR, BL, BR; a closed outline goes TL, TR, BR, BL, TL.
                let [tl, tr, bl, br] = voxel.corners.map(usize::from);
                *strip = [flip(tl), flip(tr), flip(br), flip(bl), flip(tl)];
                if let Some(a) = voxel.actuator {
                    let a = usize::from(a);
                    let drive = match self.color_by {
                        ColorBy::Length => colors::length_drive(frame.length[a]),
                        ColorBy::Target => colors::target_drive(frame.target[a]),
                    };
                    *strip_color = color(colors::diverging(drive));
                }
            }
            let mean_x = pos.iter().map(|p| f64::from(p[0])).sum::<f64>() / pos.len() as f64;
            let actuators = topology.actuators;
            replay.columns.push_drawn(
                step,
                &replay.strips,
                &replay.strip_colors,
                (0..pos.len()).map(flip),
                (mean_x, frame.fitness),
                (&frame.target[..actuators], &frame.length[..actuators]),
                &frame.membrane[..actuators * NEURONS_PER_NETWORK],
            );
        }

        // Spikes and input samples are sparse events: always at their exact steps.
        for n in 0..topology.actuators * NEURONS_PER_NETWORK {
            if frame.spiked(n) {
                replay.columns.push_spike(n, step);
            }
        }
        if let Some(inputs) = &frame.inputs {
            let width = topology.inputs_per_network;
            replay.columns.push_inputs(
                step,
                inputs
                    .iter()
                    .take(topology.actuators)
                    .map(|values| &values[..width]),
            );
        }
        replay.columns.count_frame();
        let batch = if self.live {
            LIVE_BATCH_FRAMES
        } else {
            FILE_BATCH_FRAMES
        };
        if replay.columns.frames() >= batch {
            replay
                .columns
                .send(&self.rec, &replay.paths, &row_style())?;
        }
        Ok(())
    }

    /// Sends the buffered rows of every open replay (before an interruption or the end).
    pub(crate) fn send_pending_rows(&mut self) -> Result<(), VizError> {
        for replay in self.replays.values_mut() {
            replay
                .columns
                .send(&self.rec, &replay.paths, &row_style())?;
        }
        Ok(())
    }

    fn replay_end(
        &mut self,
        replay: ReplayId,
        fitness: f64,
        displacement: f64,
        steps: u64,
        evaluated_fitness: Option<f64>,
    ) -> Result<(), VizError> {
        let Some(mut state) = self.replays.remove(&replay) else {
            return Err(VizError::UnknownReplay(replay.0));
        };
        state.columns.send(&self.rec, &state.paths, &row_style())?;
        if state.min_x <= state.max_x {
            // Static overwrites the start-time line: the default 2D bounds follow the robot.
            log_ground(
                &self.rec,
                &state.paths.ground,
                &state.platform,
                state.min_x - GROUND_MARGIN,
                state.max_x + GROUND_MARGIN,
            )?;
        }
        let name = paths::replay_short_name(&state.paths.prefix);
        let text = format!(
            "replay {name}: fitness {fitness:.2} (displacement {displacement:.2} voxels, {steps} steps)"
        );
        self.event(state.generation, EventLevel::Info, &text)?;
        if let Some(evaluated) = evaluated_fitness {
            if evaluated.to_bits() != fitness.to_bits() {
                let text = format!(
                    "replay {name}: replayed fitness {fitness} differs from the evaluated {evaluated}"
                );
                self.event(state.generation, EventLevel::Warn, &text)?;
            }
        }
        self.flush()
    }
}

/// The top surfaces of the platform's blocks between `from` and `to`, one strip per block.
fn log_ground(
    rec: &RecordingStream,
    path: &str,
    platform: &[Rect],
    from: f32,
    to: f32,
) -> Result<(), VizError> {
    let strips: Vec<[[f32; 2]; 2]> = platform
        .iter()
        .filter(|r| r.x < to && r.x + r.w > from)
        .map(|r| {
            let top = -(r.y + r.h);
            [[r.x.max(from), top], [(r.x + r.w).min(to), top]]
        })
        .collect();
    rec.log_static(
        path,
        &LineStrips2D::new(strips)
            .with_colors([color(colors::PLATFORM)])
            .with_radii([GROUND_RADIUS]),
    )?;
    Ok(())
}

/// A matrix as markdown: a title naming the axes, a table with the labels on both edges
/// and 3 significant digits (the CSV files keep them all), then the description.
fn matrix_markdown(matrix: &MatrixPlot) -> String {
    let mut text = format!(
        "**{}** (rows: {}, columns: {})\n\n|   |",
        matrix.name, matrix.row_axis, matrix.column_axis
    );
    for label in &matrix.column_labels {
        text.push_str(&format!(" {label} |"));
    }
    text.push_str("\n|---|");
    text.push_str(&"---:|".repeat(matrix.column_labels.len()));
    text.push('\n');
    let columns = matrix.column_labels.len().max(1);
    for (label, row) in matrix.row_labels.iter().zip(matrix.values.chunks(columns)) {
        text.push_str(&format!("| **{label}** |"));
        for &value in row {
            text.push_str(&format!(" {} |", cell(value)));
        }
        text.push('\n');
    }
    text.push_str(&format!("\n{}\n", matrix.description));
    text
}

/// The colour map's range: from 0 (or a negative minimum) to the largest finite value, so
/// that equal colours mean equal values within a matrix and 0 is always the darkest.
fn colormap_range(values: &[f64]) -> [f64; 2] {
    let finite = values.iter().copied().filter(|v| v.is_finite());
    let (low, high) = finite.fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if high > low {
        [low, high]
    } else {
        [low, low + 1.0]
    }
}

/// A table cell: 3 significant digits, `–` for a value that is not a number.
fn cell(value: f64) -> String {
    if value.is_nan() {
        "–".to_owned()
    } else if value == 0.0 {
        "0".to_owned()
    } else if value.abs() >= 1e-3 && value.abs() < 1e4 {
        let decimals = (2 - value.abs().log10().floor() as i32).max(0) as usize;
        format!("{value:.decimals$}")
    } else {
        format!("{value:.3e}")
    }
}

/// The run's settings as recording properties.
fn run_properties(info: &RunInfo) -> AnyValues {
    let text = |s: &str| -> ArrayRef { Arc::new(StringArray::from(vec![s])) };
    let number = |n: u64| -> ArrayRef { Arc::new(UInt64Array::from(vec![n])) };
    AnyValues::default()
        .with_component_from_data("seed", number(info.seed))
        .with_component_from_data("preset", text(&info.preset))
        .with_component_from_data("git_rev", text(&info.git_rev))
        .with_component_from_data("genome_len", number(info.genome_len))
        .with_component_from_data("populations", number(u64::from(info.populations)))
        .with_component_from_data("popsize", number(u64::from(info.popsize)))
        .with_component_from_data("generations", number(info.generations))
        .with_component_from_data("robot", text(&info.robot))
        .with_component_from_data("world", text(&info.world))
        .with_component_from_data("controller", text(&info.controller))
        .with_component_from_data("optimizer", text(&info.optimizer))
        .with_component_from_data("spikewalk_version", text(&info.spikewalk_version))
        .with_component_from_data("every", number(u64::from(info.every)))
        .with_component_from_data(
            "log_quantiles",
            Arc::new(BooleanArray::from(vec![info.log_quantiles])),
        )
}

fn clamp_i64(v: u64) -> i64 {
    i64::try_from(v).unwrap_or(i64::MAX)
}

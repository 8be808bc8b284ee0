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

use crossbeam_channel::Sender;
use rerun::blueprint::BlueprintActivation;
use rerun::components::{MarkerShape, MediaType, MeshFaceRendering};
use rerun::datatypes::{TensorBuffer, TensorData};
use rerun::external::arrow::array::{ArrayRef, BooleanArray, StringArray, UInt64Array};
use rerun::external::arrow::buffer::ScalarBuffer;
use rerun::{
    AnyValues, Color, LineStrips3D, Mesh3D, Points3D, RecordingStream, Scalars, SeriesLines,
    SeriesPoints, Tensor, TextDocument, TextLog, TextLogLevel,
};

use super::blueprint::{blueprint_with_matrices, send_blueprint};
use super::colors::{self, Rgb};
use super::columns::{DrawnRobot, ReplayColumns, RowStyle};
use super::legend;
use super::look::{ColorBy, Look};
use super::messages::{
    EventLevel, FrameBlock, FrameRef, MatrixPlot, ReplayId, RobotTopology, RunInfo, VizMsg,
    WorldVoxel,
};
use super::paths::{self, PopStat, ReplayPaths};
use super::VizError;

/// Radius of point masses, in voxels.
const MASS_RADIUS: f32 = 0.08;
/// How far each voxel's quad is shrunk toward its centre, as a fraction: the thin gaps
/// left between neighbours show where one voxel ends and the next begins.
const VOXEL_INSET: f32 = 0.04;
/// Depth of the robot in front of the world, so that it is never hidden by the terrain.
const ROBOT_Z: f32 = 0.01;
/// Depth of the marks and the legend, in front of everything else.
const OVERLAY_Z: f32 = 0.02;
/// Line radius of the distance marks, in voxels.
const MARK_RADIUS: f32 = 0.06;
/// Length of a distance mark into the ground, in voxels.
const MARK_DEPTH: f32 = 0.8;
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
    world: Arc<Vec<WorldVoxel>>,
    /// Height of the camera, fixed at the first frame: the ground under the robot's start
    /// plus the look's lift.
    camera_y: Option<f32>,
    /// The body's vertices (four per voxel) and their colours, rebuilt every drawn frame.
    vertices: Vec<[f32; 3]>,
    vertex_colors: Vec<Color>,
    /// Rows not sent yet.
    columns: ReplayColumns,
}

/// The logging state: the stream plus what earlier messages set up.
pub(crate) struct Logger {
    rec: RecordingStream,
    look: Look,
    replays: HashMap<ReplayId, Replay>,
    /// Prefixes shown by the current blueprint, oldest first.
    prefixes: Vec<String>,
    /// Names of the matrices shown by the current blueprint, in logging order.
    matrices: Vec<String>,
    evolution: bool,
    quantiles: bool,
    best: Option<f64>,
    world_logged: bool,
    marks_logged: bool,
    live: bool,
    viewer_lost: Arc<AtomicBool>,
    /// Where logged frame blocks go back to the simulation side.
    recycle: Sender<Box<FrameBlock>>,
}

impl Logger {
    /// A logger over `rec`, whose default blueprint already shows `prefixes`.
    pub(crate) fn new(
        rec: RecordingStream,
        look: Look,
        prefixes: Vec<String>,
        evolution: bool,
        live: bool,
        viewer_lost: Arc<AtomicBool>,
        recycle: Sender<Box<FrameBlock>>,
    ) -> Self {
        // Files comparable between runs: no wall-clock or tick timeline on any row.
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        Logger {
            rec,
            look,
            replays: HashMap::new(),
            prefixes,
            matrices: Vec::new(),
            evolution,
            quantiles: false,
            best: None,
            world_logged: false,
            marks_logged: false,
            live,
            viewer_lost,
            recycle,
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
                sigma,
            } => self.pop_generation(pop, generation, best, mean, quantiles, sigma),
            VizMsg::BestSoFar {
                generation,
                pop,
                fitness,
            } => self.best_so_far(generation, pop, fitness),
            VizMsg::PopulationBand {
                generation,
                min,
                q25,
                median,
                q75,
                max,
                sigma,
            } => self.population_band(generation, [min, q25, median, q75, max], sigma),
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
                world,
            } => self.replay_start(replay, prefix, generation, every, topology, world),
            VizMsg::Frames(block) => {
                let logged = block
                    .frames()
                    .try_for_each(|frame| self.frame(&block, frame));
                // Back to the simulation side for reuse; a full pool (never expected) or a
                // finished recording simply drops it.
                let _ = self.recycle.try_send(block);
                logged
            }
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
        let series = |path: String, name: String, width: f32, rgb: Rgb| {
            self.rec.log_static(
                path,
                &SeriesLines::new()
                    .with_names([name])
                    .with_widths([width])
                    .with_colors([color(rgb)]),
            )
        };
        for pop in 0..info.populations {
            let name = paths::population(pop);
            let mut stats = vec![(PopStat::Best, 2.0), (PopStat::Mean, 1.0)];
            if info.log_quantiles {
                stats.extend([(PopStat::Q25, 1.0), (PopStat::Q75, 1.0)]);
            }
            let rgb = colors::population(pop);
            for (stat, width) in stats {
                series(
                    paths::population_series(pop, stat),
                    format!("{name} {}", stat.name()),
                    width,
                    rgb,
                )?;
            }
            series(
                paths::population_sigma(pop),
                format!("{name} sigma"),
                1.0,
                rgb,
            )?;
        }
        for (path, name, width, rgb) in [
            (
                paths::BAND_MIN,
                "best population",
                1.0,
                colors::POPULATION_RANGE,
            ),
            (
                paths::BAND_Q25,
                "populations q25",
                1.5,
                colors::POPULATION_BAND,
            ),
            (
                paths::BAND_MEDIAN,
                "populations median",
                2.5,
                colors::POPULATION_BAND,
            ),
            (
                paths::BAND_Q75,
                "populations q75",
                1.5,
                colors::POPULATION_BAND,
            ),
            (
                paths::BAND_MAX,
                "worst population",
                1.0,
                colors::POPULATION_RANGE,
            ),
            (paths::BEST_SO_FAR, "best so far", 3.0, colors::BEST_SO_FAR),
            (paths::SIGMA_MIN, "sigma min", 1.0, colors::POPULATION_RANGE),
            (paths::SIGMA_MEDIAN, "sigma median", 2.5, colors::SIGMA),
            (paths::SIGMA_MAX, "sigma max", 1.0, colors::POPULATION_RANGE),
        ] {
            series(path.to_owned(), name.to_owned(), width, rgb)?;
        }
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
        sigma: Option<f64>,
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
        if let Some(sigma) = sigma {
            self.rec
                .log(paths::population_sigma(pop), &Scalars::single(sigma))?;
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

    fn population_band(
        &mut self,
        generation: u64,
        band: [f64; 5],
        sigma: Option<[f64; 3]>,
    ) -> Result<(), VizError> {
        self.at_generation(generation);
        let fitness = [
            paths::BAND_MIN,
            paths::BAND_Q25,
            paths::BAND_MEDIAN,
            paths::BAND_Q75,
            paths::BAND_MAX,
        ];
        for (path, value) in fitness.into_iter().zip(band) {
            self.rec.log(path, &Scalars::single(value))?;
        }
        if let Some(sigma) = sigma {
            let paths = [paths::SIGMA_MIN, paths::SIGMA_MEDIAN, paths::SIGMA_MAX];
            for (path, value) in paths.into_iter().zip(sigma) {
                self.rec.log(path, &Scalars::single(value))?;
            }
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
        world: Arc<Vec<WorldVoxel>>,
    ) -> Result<(), VizError> {
        topology.validate()?;
        if !self.world_logged {
            self.world_logged = true;
            self.log_world(&world)?;
            self.log_legend()?;
        }
        let layout = topology.layout();
        let paths = ReplayPaths::new(&prefix, layout);
        self.log_replay_styles(&paths, &topology)?;
        // Two triangles per voxel over its four vertices TL, TR, BL, BR, counter-clockwise
        // as seen from the eye; they never change, so they are logged once.
        // Sent as a static column rather than logged, so that it is written before the
        // first frames (logged rows wait in the batcher until the next flush): the viewer
        // never meets vertices without their triangles.
        let voxels = topology.voxels.len();
        let serialization = |e: rerun::SerializationError| VizError::Log(e.into());
        let triangles = Mesh3D::update_fields()
            .with_triangle_indices(quad_triangles(voxels))
            .columns([2 * voxels])
            .map_err(serialization)?;
        let faces = Mesh3D::update_fields()
            .with_face_rendering(MeshFaceRendering::DoubleSided)
            .columns([1])
            .map_err(serialization)?;
        self.rec.send_columns(
            paths.body.as_str(),
            std::iter::empty(),
            triangles.chain(faces),
        )?;
        let masses = if self.look.masses { layout.points } else { 0 };
        let columns = ReplayColumns::new(
            4 * voxels,
            masses,
            layout.actuators,
            layout.neurons(),
            layout.inputs_per_network,
        );
        self.replays.insert(
            replay,
            Replay {
                columns,
                paths,
                generation,
                every: u64::from(every.max(1)),
                vertices: vec![[0.0; 3]; 4 * voxels],
                vertex_colors: topology
                    .voxels
                    .iter()
                    .flat_map(|v| [color(colors::material(v.kind)); 4])
                    .collect(),
                topology,
                world,
                camera_y: None,
            },
        );
        if !self.prefixes.contains(&prefix) {
            self.prefixes.push(prefix);
            self.send_blueprint()?;
        }
        Ok(())
    }

    /// The world outside the robot, filled and coloured by material, once per recording.
    fn log_world(&self, world: &[WorldVoxel]) -> Result<(), VizError> {
        if world.is_empty() {
            return Ok(());
        }
        let vertices: Vec<[f32; 3]> = world
            .iter()
            .flat_map(|v| v.corners.map(|[x, y]| [x, y, 0.0]))
            .collect();
        let colors: Vec<Color> = world
            .iter()
            .flat_map(|v| [color(colors::material(v.kind)); 4])
            .collect();
        self.rec.log_static(
            paths::TERRAIN,
            &Mesh3D::new(vertices)
                .with_triangle_indices(quad_triangles(world.len()))
                .with_vertex_colors(colors)
                .with_face_rendering(MeshFaceRendering::DoubleSided),
        )?;
        Ok(())
    }

    /// Distance marks every [`paths::MARK_SPACING`] voxels from `start` (the robots' mean
    /// x at step 0) on the ground's top, labelled with the distance, once per recording.
    fn log_marks(&self, world: &[WorldVoxel], start: f32) -> Result<(), VizError> {
        let (left, right) = world
            .iter()
            .flat_map(|v| v.corners)
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), [x, _]| {
                (lo.min(x), hi.max(x))
            });
        if left > right {
            return Ok(());
        }
        let first = ((left - start) / paths::MARK_SPACING).ceil() as i64;
        let last = ((right - start) / paths::MARK_SPACING).floor() as i64;
        let mut strips = Vec::new();
        let mut anchors = Vec::new();
        let mut labels = Vec::new();
        for k in first..=last {
            let x = start + k as f32 * paths::MARK_SPACING;
            let Some(top) = ground_top(world, x) else {
                continue;
            };
            strips.push([[x, top, OVERLAY_Z], [x, top - MARK_DEPTH, OVERLAY_Z]]);
            anchors.push([x, top - MARK_DEPTH - 0.35, OVERLAY_Z]);
            labels.push(format!("{}", k * paths::MARK_SPACING as i64));
        }
        self.rec.log_static(
            paths::MARKS,
            &LineStrips3D::new(strips)
                .with_colors([color(colors::MARK)])
                .with_radii([MARK_RADIUS]),
        )?;
        self.rec.log_static(
            paths::MARK_LABELS,
            &Points3D::new(anchors)
                .with_radii([0.0])
                .with_colors([color(colors::MARK)])
                .with_labels(labels)
                .with_show_labels(true),
        )?;
        Ok(())
    }

    /// The material legend, once per recording, laid out by [`legend::layout`] for the
    /// legend's own view (which looks at it from the robot views' distance).
    fn log_legend(&self) -> Result<(), VizError> {
        let (swatches, labels) = legend::layout(self.look.view_height());
        let mut vertices = Vec::with_capacity(4 * swatches.len());
        let mut vertex_colors = Vec::with_capacity(4 * swatches.len());
        for swatch in &swatches {
            let [x, y] = swatch.top_left;
            let side = swatch.side;
            vertices.extend([
                [x, y, OVERLAY_Z],
                [x + side, y, OVERLAY_Z],
                [x, y - side, OVERLAY_Z],
                [x + side, y - side, OVERLAY_Z],
            ]);
            vertex_colors.extend([color(swatch.color); 4]);
        }
        self.rec.log_static(
            paths::LEGEND,
            &Mesh3D::new(vertices)
                .with_triangle_indices(quad_triangles(swatches.len()))
                .with_vertex_colors(vertex_colors)
                .with_face_rendering(MeshFaceRendering::DoubleSided),
        )?;
        self.rec.log_static(
            paths::LEGEND_LABELS,
            &Points3D::new(labels.iter().map(|l| [l.anchor[0], l.anchor[1], OVERLAY_Z]))
                .with_radii([0.0])
                .with_colors([color(colors::LEGEND_TEXT)])
                .with_labels(labels.into_iter().map(|l| l.text))
                .with_show_labels(true),
        )?;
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
            let per_network = topology.neurons_per_network;
            for k in 0..per_network {
                let n = i * per_network + k;
                let name = format!("a{i}.{}", paths::neuron_name(k, per_network));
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
        send_blueprint(
            &self.rec,
            blueprint_with_matrices(&self.prefixes, self.evolution, &self.matrices, &self.look),
            BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        )
    }

    fn frame(&mut self, block: &FrameBlock, frame: FrameRef<'_>) -> Result<(), VizError> {
        let Some(replay) = self.replays.get_mut(&block.replay()) else {
            return Err(VizError::UnknownReplay(block.replay().0));
        };
        let topology = &replay.topology;
        let points = topology.points;
        let mean_x = if points == 0 {
            0.0
        } else {
            (0..points).map(|p| f64::from(frame.pos(p)[0])).sum::<f64>() / points as f64
        };
        let (camera_y, marks) = match replay.camera_y {
            Some(y) => (y, None),
            None => {
                let ground = ground_top(&replay.world, mean_x as f32).unwrap_or_else(|| {
                    (0..points)
                        .map(|p| frame.pos(p)[1])
                        .fold(f32::INFINITY, f32::min)
                });
                let y = ground + self.look.camera_lift();
                replay.camera_y = Some(y);
                let marks = (!self.marks_logged).then(|| Arc::clone(&replay.world));
                (y, marks)
            }
        };
        if let Some(world) = marks {
            // The first replay's start is every replay's start: they share the world.
            self.marks_logged = true;
            self.log_marks(&world, mean_x as f32)?;
        }
        let replay = self
            .replays
            .get_mut(&block.replay())
            .expect("looked up above");
        let topology = &replay.topology;

        let step = clamp_i64(frame.step());
        if frame.step().is_multiple_of(replay.every) {
            let target = frame.target();
            let length = frame.length();
            for ((voxel, quad), quad_colors) in topology
                .voxels
                .iter()
                .zip(replay.vertices.chunks_exact_mut(4))
                .zip(replay.vertex_colors.chunks_exact_mut(4))
            {
                let corners = voxel.corners.map(|c| frame.pos(c as usize));
                let cx = corners.iter().map(|c| c[0]).sum::<f32>() / 4.0;
                let cy = corners.iter().map(|c| c[1]).sum::<f32>() / 4.0;
                for (vertex, [x, y]) in quad.iter_mut().zip(corners) {
                    *vertex = [
                        x + (cx - x) * VOXEL_INSET,
                        y + (cy - y) * VOXEL_INSET,
                        ROBOT_Z,
                    ];
                }
                if let Some(a) = voxel.actuator {
                    let a = a as usize;
                    let drive = match self.look.color_by {
                        ColorBy::Length => colors::length_drive(length[a]),
                        ColorBy::Target => colors::target_drive(target[a]),
                    };
                    quad_colors.fill(color(colors::tint(colors::material(voxel.kind), drive)));
                }
            }
            let masses = (0..if self.look.masses { points } else { 0 }).map(|p| {
                let [x, y] = frame.pos(p);
                [x, y, OVERLAY_Z]
            });
            replay.columns.push_drawn(
                step,
                DrawnRobot {
                    vertices: &replay.vertices,
                    colors: &replay.vertex_colors,
                    camera: [mean_x as f32, camera_y, 0.0],
                    masses,
                },
                (mean_x, frame.fitness()),
                (target, length),
                frame.membrane(),
            );
        }

        // Spikes and input samples are sparse events: always at their exact steps.
        for n in 0..topology.layout().neurons() {
            if frame.spiked(n) {
                replay.columns.push_spike(n, step);
            }
        }
        if let Some(inputs) = frame.inputs() {
            let width = topology.inputs_per_network.max(1);
            replay.columns.push_inputs(step, inputs.chunks(width));
        }
        replay.columns.count_frame();
        let batch = if self.live {
            LIVE_BATCH_FRAMES
        } else {
            FILE_BATCH_FRAMES
        };
        if replay.columns.frames() >= batch {
            let generation = self.evolution.then(|| clamp_i64(replay.generation));
            replay
                .columns
                .send(&self.rec, &replay.paths, &row_style(), generation)?;
        }
        Ok(())
    }

    /// Sends the buffered rows of every open replay (before an interruption or the end).
    pub(crate) fn send_pending_rows(&mut self) -> Result<(), VizError> {
        for replay in self.replays.values_mut() {
            let generation = self.evolution.then(|| clamp_i64(replay.generation));
            replay
                .columns
                .send(&self.rec, &replay.paths, &row_style(), generation)?;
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
        let generation = self.evolution.then(|| clamp_i64(state.generation));
        state
            .columns
            .send(&self.rec, &state.paths, &row_style(), generation)?;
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

/// Triangle indices of `quads` quads of four vertices each (TL, TR, BL, BR): two
/// triangles per quad, counter-clockwise seen from +z.
fn quad_triangles(quads: usize) -> Vec<[u32; 3]> {
    (0..quads as u32)
        .flat_map(|q| {
            let [tl, tr, bl, br] = [0, 1, 2, 3].map(|i| 4 * q + i);
            [[tl, bl, tr], [tr, bl, br]]
        })
        .collect()
}

/// The top of the highest world voxel under `x`, if any voxel is under it.
fn ground_top(world: &[WorldVoxel], x: f32) -> Option<f32> {
    world
        .iter()
        .filter(|v| {
            let (lo, hi) = v
                .corners
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), c| {
                    (lo.min(c[0]), hi.max(c[0]))
                });
            lo <= x && x <= hi
        })
        .flat_map(|v| v.corners.map(|c| c[1]))
        .fold(None, |top: Option<f32>, y| {
            Some(top.map_or(y, |t| t.max(y)))
        })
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

//! Shared helpers of the recording tests: a short replay of the real physics driven by a
//! made-up spiking controller, a made-up evolution, and readers for logged chunks.
#![allow(dead_code)]

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use std::sync::atomic::AtomicBool;

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use rerun::{StoreKind, TimelineName};
use spikewalk_engine::config::Config;
use spikewalk_engine::control::{ControlError, ControlProbe, Controller};
use spikewalk_engine::episode::EpisodeOutcome;
use spikewalk_engine::evaluate::{Evaluator, Job};
use spikewalk_physics::world::Scene;
use spikewalk_physics::Simulation;
use spikewalk_viz::replay::{send_record, RecordedEpisode, ReplayError};
use spikewalk_viz::{RunInfo, VizError, VizMsg, VizSender};

/// The paper's world: the 100-voxel platform with the Ubot at (3, 1).
pub fn ubot_sim() -> Simulation {
    let robots = super::files::root().join("robots");
    let scene = Scene::load(
        &robots.join("platform.json"),
        &robots.join("ubot.json"),
        (3, 1),
    )
    .expect("the shipped Ubot world loads");
    Simulation::from_scene(&scene)
}

/// Steps between the made-up controller's updates, at which it samples its inputs (the
/// paper's cadence, the `paper` preset's `control_every`).
pub const SAMPLE_EVERY: u64 = 12;
/// The Ubot's actuators, one network each.
pub const MAX_ACTUATORS: usize = 8;
/// Neurons of each made-up network: two hidden, one output (the paper's shape).
pub const NEURONS_PER_NETWORK: usize = 3;
/// Inputs of each made-up network: the two corner distances.
const INPUTS_PER_NETWORK: usize = 2;

/// What a synthetic replay produced, to compare with what was logged.
#[derive(Debug, Default)]
pub struct ReplayTruth {
    /// Spike count per global neuron.
    pub spikes: Vec<usize>,
    /// Steps at which inputs were sampled.
    pub samples: Vec<u64>,
    /// Physics position of point 0 at step 0.
    pub first_point: [f32; 2],
    /// Fitness at the end.
    pub fitness: f64,
}

/// A made-up but spiking controller: each network integrates its two corner distances into
/// three leaky neurons with different gains; the output neuron's spikes flip its actuator,
/// and a travelling wave on top makes the robot move. It is a real [`Controller`], so its
/// replay takes the path every replay takes (an episode record sent by `send_record`).
struct Toy {
    corners: Vec<[usize; 4]>,
    level: [f64; MAX_ACTUATORS * NEURONS_PER_NETWORK],
    target: [f64; MAX_ACTUATORS],
    inputs: [f64; MAX_ACTUATORS * INPUTS_PER_NETWORK],
    spikes: [f64; MAX_ACTUATORS * NEURONS_PER_NETWORK],
    levels: [f64; MAX_ACTUATORS * NEURONS_PER_NETWORK],
    thresholds: [f64; MAX_ACTUATORS * NEURONS_PER_NETWORK],
}

impl Toy {
    fn new(corners: &[[usize; 4]]) -> Self {
        Toy {
            corners: corners.to_vec(),
            level: [0.0; MAX_ACTUATORS * NEURONS_PER_NETWORK],
            target: [1.6; MAX_ACTUATORS],
            inputs: [0.0; MAX_ACTUATORS * INPUTS_PER_NETWORK],
            spikes: [0.0; MAX_ACTUATORS * NEURONS_PER_NETWORK],
            levels: [0.0; MAX_ACTUATORS * NEURONS_PER_NETWORK],
            thresholds: [2.0; MAX_ACTUATORS * NEURONS_PER_NETWORK],
        }
    }
}

impl Controller for Toy {
    fn actuator_count(&self) -> usize {
        MAX_ACTUATORS
    }

    fn genome_len(&self) -> usize {
        0
    }

    fn reset(&mut self, _genome: &[f64], _xs: &[f64], _ys: &[f64]) -> Result<(), ControlError> {
        *self = Toy::new(&self.corners);
        Ok(())
    }

    fn act(
        &mut self,
        step: usize,
        xs: &[f64],
        ys: &[f64],
        actions: &mut [f64],
    ) -> Result<(), ControlError> {
        // Corner distances of every actuator centre, as in docs/control.md §5.2.
        let last = xs.len() - 1;
        for (a, corners) in self.corners.iter().enumerate() {
            let cx = corners.iter().map(|&p| xs[p]).sum::<f64>() / 4.0;
            let cy = corners.iter().map(|&p| ys[p]).sum::<f64>() / 4.0;
            let d = |p: usize| ((cx - xs[p]).powi(2) + (cy - ys[p]).powi(2)).sqrt();
            self.inputs[a * INPUTS_PER_NETWORK] = d(0);
            self.inputs[a * INPUTS_PER_NETWORK + 1] = d(last);
        }
        for a in 0..MAX_ACTUATORS {
            let drive = self.inputs[a * INPUTS_PER_NETWORK] * 0.02
                + self.inputs[a * INPUTS_PER_NETWORK + 1] * 0.01;
            for k in 0..NEURONS_PER_NETWORK {
                let n = a * NEURONS_PER_NETWORK + k;
                let gain = 1.0 + 0.35 * k as f64 + 0.1 * a as f64;
                self.level[n] = self.level[n] * 0.98 + drive * gain * 12.0;
                self.levels[n] = self.level[n];
                let spiked = self.level[n] >= self.thresholds[n];
                self.spikes[n] = if spiked { 1.0 } else { 0.0 };
                if spiked {
                    self.level[n] = 0.0;
                    if k == NEURONS_PER_NETWORK - 1 {
                        self.target[a] = if self.target[a] > 1.0 { 0.6 } else { 1.6 };
                    }
                }
            }
        }
        for a in 0..MAX_ACTUATORS {
            let phase = step / 25 + a;
            if phase.is_multiple_of(2) {
                self.target[a] = 1.6;
            } else if phase % 4 == 1 {
                self.target[a] = 0.6;
            }
        }
        actions.copy_from_slice(&self.target);
        Ok(())
    }

    fn probe(&self) -> ControlProbe<'_> {
        ControlProbe {
            raw_inputs: &self.inputs,
            fed_inputs: &self.inputs,
            inputs_per_actuator: INPUTS_PER_NETWORK,
            spikes: &self.spikes,
            levels: &self.levels,
            thresholds: &self.thresholds,
            neurons_per_actuator: NEURONS_PER_NETWORK,
        }
    }
}

/// A controller that holds every actuator at one target.
pub struct Constant(pub f64);

impl Controller for Constant {
    fn actuator_count(&self) -> usize {
        MAX_ACTUATORS
    }

    fn genome_len(&self) -> usize {
        0
    }

    fn reset(&mut self, _genome: &[f64], _xs: &[f64], _ys: &[f64]) -> Result<(), ControlError> {
        Ok(())
    }

    fn act(
        &mut self,
        _step: usize,
        _xs: &[f64],
        _ys: &[f64],
        actions: &mut [f64],
    ) -> Result<(), ControlError> {
        actions.fill(self.0);
        Ok(())
    }
}

/// Simulates `steps` steps of the Ubot (the `paper` preset's world and cadence) driven by
/// `controller` and sends the replay under `prefix`, as every replay is sent (the episode's
/// record, through `send_record`). Returns the episode's outcome, its record included.
pub fn replay_with(
    viz: &VizSender,
    prefix: &str,
    generation: u64,
    steps: u64,
    every: u32,
    controller: &mut dyn Controller,
) -> Result<EpisodeOutcome, VizError> {
    let mut config = Config::builtin("paper").expect("the paper preset");
    config.steps = steps as usize;
    let evaluator = Evaluator::new(&config).expect("the paper preset builds");
    let outcome = evaluator
        .run(Job::one(&[]).record().controller(controller))
        .expect("the controller drives the Ubot")
        .remove(0);
    let record = outcome.record.as_ref().expect("a recorded job keeps it");
    let result = RecordedEpisode {
        fitness: outcome.fitness,
        displacement: outcome.displacement,
        evaluated_fitness: Some(outcome.fitness),
    };
    let never = AtomicBool::new(false);
    send_record(
        viz, &evaluator, prefix, generation, record, &result, every, &never,
    )
    .map_err(|error| match error {
        ReplayError::Viz(error) => error,
        other => panic!("the replay's episode failed: {other}"),
    })?;
    Ok(outcome)
}

/// [`replay_with`] the made-up spiking controller; returns what it did.
pub fn synthetic_replay(
    viz: &VizSender,
    prefix: &str,
    generation: u64,
    steps: u64,
    every: u32,
) -> Result<ReplayTruth, VizError> {
    let corners = {
        let config = Config::builtin("paper").expect("the paper preset");
        Evaluator::new(&config)
            .expect("the paper preset builds")
            .actuator_corners()
            .to_vec()
    };
    let outcome = replay_with(
        viz,
        prefix,
        generation,
        steps,
        every,
        &mut Toy::new(&corners),
    )?;
    let record = outcome.record.as_ref().expect("a recorded job keeps it");
    let mut truth = ReplayTruth {
        spikes: vec![0; MAX_ACTUATORS * NEURONS_PER_NETWORK],
        samples: record.control_steps.iter().map(|&s| s as u64).collect(),
        first_point: [record.xs[0] as f32, record.ys[0] as f32],
        fitness: outcome.fitness,
    };
    for update in 0..record.control_steps.len() {
        for (count, &spike) in truth.spikes.iter_mut().zip(record.spikes_at(update)) {
            *count += usize::from(spike == 1.0);
        }
    }
    Ok(truth)
}

/// Made-up properties of a run.
pub fn run_info(populations: u32) -> RunInfo {
    RunInfo {
        seed: 42,
        preset: "paper".into(),
        git_rev: "0123abc".into(),
        genome_len: 72,
        populations,
        popsize: 12,
        generations: 3,
        robot: "robots/ubot.json".into(),
        world: "robots/platform.json".into(),
        controller: "snn".into(),
        optimizer: "cma".into(),
        spikewalk_version: env!("CARGO_PKG_VERSION").into(),
        every: 1,
        log_quantiles: false,
    }
}

/// A made-up evolution: `generations` generations of `populations` populations whose best
/// fitness falls; returns the best-so-far per generation.
pub fn synthetic_evolution(
    viz: &VizSender,
    populations: u32,
    generations: u64,
) -> Result<Vec<f64>, VizError> {
    viz.send(VizMsg::RunStart(Box::new(run_info(populations))))?;
    let mut best_so_far = f64::INFINITY;
    let mut history = Vec::new();
    for generation in 0..generations {
        let mut best = (f64::INFINITY, 0);
        for pop in 0..populations {
            let fitness = 99.0 - generation as f64 * 0.7 - f64::from(pop) * 0.3;
            viz.send(VizMsg::PopGeneration {
                pop,
                generation,
                best: fitness,
                mean: fitness + 1.5,
                quantiles: None,
                sigma: Some(1.0 / (1.0 + generation as f64)),
            })?;
            if fitness < best.0 {
                best = (fitness, pop);
            }
        }
        let bests: Vec<f64> = (0..populations)
            .map(|pop| 99.0 - generation as f64 * 0.7 - f64::from(pop) * 0.3)
            .collect();
        let sigma = 1.0 / (1.0 + generation as f64);
        viz.send(VizMsg::PopulationBand {
            generation,
            min: bests.iter().copied().fold(f64::INFINITY, f64::min),
            q25: bests[bests.len() * 3 / 4],
            median: bests[bests.len() / 2],
            q75: bests[bests.len() / 4],
            max: bests.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            sigma: Some([sigma, sigma, sigma]),
        })?;
        best_so_far = best_so_far.min(best.0);
        history.push(best_so_far);
        viz.send(VizMsg::BestSoFar {
            generation,
            pop: best.1,
            fitness: best_so_far,
        })?;
    }
    Ok(history)
}

/// The data chunks of the recording (blueprint stores left out).
pub fn recording_chunks(msgs: &[LogMsg]) -> Vec<Chunk> {
    msgs.iter()
        .filter_map(|m| match m {
            LogMsg::ArrowMsg(store, arrow) if store.kind() == StoreKind::Recording => {
                Some(Chunk::from_arrow_msg(arrow).expect("a valid chunk"))
            }
            _ => None,
        })
        .collect()
}

/// Decodes an `.rrd` file with the SDK's decoder.
pub fn decode_rrd(path: &Path) -> Vec<LogMsg> {
    let file = std::fs::File::open(path).expect("the .rrd exists");
    DecoderApp::decode_lazy(std::io::BufReader::new(file))
        .map(|m| m.expect("every message decodes"))
        .collect()
}

/// An entity path as logged, without the leading slash.
pub fn path_of(chunk: &Chunk) -> String {
    chunk
        .entity_path()
        .to_string()
        .trim_start_matches('/')
        .to_owned()
}

/// Temporal rows per entity.
pub fn temporal_rows(chunks: &[Chunk]) -> BTreeMap<String, usize> {
    let mut rows = BTreeMap::new();
    for c in chunks.iter().filter(|c| !c.is_static()) {
        *rows.entry(path_of(c)).or_default() += c.num_rows();
    }
    rows
}

/// Entities with static rows.
pub fn static_entities(chunks: &[Chunk]) -> BTreeSet<String> {
    chunks
        .iter()
        .filter(|c| c.is_static())
        .map(path_of)
        .collect()
}

/// Timelines used by the chunks of one entity.
pub fn timelines_of(chunks: &[Chunk], path: &str) -> BTreeSet<String> {
    chunks
        .iter()
        .filter(|c| path_of(c) == path)
        .flat_map(|c| c.timelines().keys().map(|t| t.as_str().to_owned()))
        .collect()
}

/// `(time on timeline, value)` of every scalar row of one entity, time-sorted.
pub fn scalars_of(chunks: &[Chunk], path: &str, timeline: &'static str) -> Vec<(i64, f64)> {
    let component = rerun::Scalars::descriptor_scalars().component;
    let mut out = Vec::new();
    for c in chunks
        .iter()
        .filter(|c| path_of(c) == path && !c.is_static())
    {
        let times = c
            .timelines()
            .get(&TimelineName::from(timeline))
            .map(|t| t.times_raw().to_vec())
            .unwrap_or_default();
        for (t, values) in times
            .iter()
            .zip(c.iter_component::<rerun::components::Scalar>(component))
        {
            for v in values.iter() {
                out.push((*t, v.0 .0));
            }
        }
    }
    out.sort_by(|a, b| a.partial_cmp(b).expect("no NaN"));
    out
}

/// The text of every row of the `events` log, with its level.
pub fn events(chunks: &[Chunk]) -> Vec<(String, String)> {
    let text = rerun::TextLog::descriptor_text().component;
    let level = rerun::TextLog::descriptor_level().component;
    let mut out = Vec::new();
    for c in chunks.iter().filter(|c| path_of(c) == "events") {
        let texts = c.iter_component::<rerun::components::Text>(text);
        let levels = c.iter_component::<rerun::components::TextLogLevel>(level);
        for (t, l) in texts.zip(levels) {
            out.push((l[0].0.to_string(), t[0].0.to_string()));
        }
    }
    out
}

/// A fresh, empty directory for one test's files (see [`super::files::fresh_dir`]).
pub fn temp_dir(name: &str) -> super::files::TestDir {
    super::files::fresh_dir(name)
}

/// Runs the Rerun CLI, `rerun ARGS`. Where it is not installed this returns `None` and says
/// that the check is skipped, unless `SPIKEWALK_REQUIRE_RERUN` is set (`.ci/run` sets it):
/// there a missing CLI fails the test.
pub fn rerun_cli<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Option<std::process::Output> {
    match std::process::Command::new("rerun").args(args).output() {
        Ok(out) => Some(out),
        Err(error) => {
            assert!(
                std::env::var_os("SPIKEWALK_REQUIRE_RERUN").is_none(),
                "the Rerun CLI is required (SPIKEWALK_REQUIRE_RERUN) but cannot run: {error}; \
                 pip install rerun-sdk==0.36.3"
            );
            eprintln!(
                "SKIPPED: `rerun {}` (no `rerun` on PATH; pip install rerun-sdk==0.36.3)",
                args.first()
                    .map(|a| a.as_ref().to_string_lossy().into_owned())
                    .unwrap_or_default()
            );
            None
        }
    }
}

/// `rerun rrd verify FILES`: every file decodes with the viewer's own version and has its
/// footer (skipped as [`rerun_cli`] says).
pub fn verify_with_rerun_cli(files: &[&Path]) {
    let mut args: Vec<std::ffi::OsString> = vec!["rrd".into(), "verify".into()];
    args.extend(files.iter().map(|f| f.as_os_str().to_owned()));
    if let Some(out) = rerun_cli(&args) {
        assert!(
            out.status.success(),
            "rerun rrd verify {files:?}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

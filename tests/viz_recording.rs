//! What the logger writes for replays and evolution runs, checked against an in-memory
//! recording: entities, archetypes, row counts, timelines and values
//! (docs/recording.md §6).

mod viz_support;

use std::collections::BTreeSet;

use rerun::external::arrow::array::{Array as _, StringArray, UInt64Array};
use rerun::log::{Chunk, LogMsg};
use rerun::StoreKind;
use spikewalk::viz::paths::{self, PopStat};
use spikewalk::viz::{EventLevel, Recorder, RecorderOptions, ReplayId, Sink, VizError, VizMsg};
use viz_support::*;

/// Runs `body` against an in-memory recorder and returns every message it logged.
fn record(
    options: RecorderOptions,
    body: impl FnOnce(&spikewalk::viz::VizSender) -> Result<(), VizError>,
) -> Vec<LogMsg> {
    let recorder = Recorder::start(Sink::Memory, options).expect("memory recorder");
    body(&recorder.sender()).expect("sending works");
    let finished = recorder.finish().expect("the logger finished cleanly");
    assert_eq!(finished.dropped, 0);
    finished.memory.expect("memory storage").take()
}

fn replay_options(name: &str) -> RecorderOptions {
    RecorderOptions::new(name, false)
}

fn masses_at(chunks: &[Chunk], path: &str, step: i64) -> Vec<[f32; 2]> {
    let component = rerun::Points2D::descriptor_positions().component;
    for c in chunks
        .iter()
        .filter(|c| path_of(c) == path && !c.is_static())
    {
        let times = c.timelines()[&rerun::TimelineName::from("step")]
            .times_raw()
            .to_vec();
        for (t, row) in times
            .iter()
            .zip(c.iter_component::<rerun::components::Position2D>(component))
        {
            if *t == step {
                return row.iter().map(|p| [p.x(), p.y()]).collect();
            }
        }
    }
    panic!("no row of {path} at step {step}");
}

fn strips_at(chunks: &[Chunk], path: &str, step: i64) -> Vec<Vec<[f32; 2]>> {
    let component = rerun::LineStrips2D::descriptor_strips().component;
    for c in chunks
        .iter()
        .filter(|c| path_of(c) == path && !c.is_static())
    {
        let times = c.timelines()[&rerun::TimelineName::from("step")]
            .times_raw()
            .to_vec();
        for (t, row) in times
            .iter()
            .zip(c.iter_component::<rerun::components::LineStrip2D>(component))
        {
            if *t == step {
                return row
                    .iter()
                    .map(|s| s.0.iter().map(|p| [p.x(), p.y()]).collect())
                    .collect();
            }
        }
    }
    panic!("no row of {path} at step {step}");
}

#[test]
fn a_mass_at_physics_x_y_is_logged_at_x_minus_y() {
    let mut truth = None;
    let msgs = record(replay_options("replay y"), |viz| {
        truth = Some(synthetic_replay(viz, "replay/gen000", 0, 3, 1)?);
        Ok(())
    });
    let truth = truth.unwrap();
    let chunks = recording_chunks(&msgs);
    let masses = masses_at(&chunks, "replay/gen000/robot/masses", 0);
    assert_eq!(masses.len(), 32);
    // The Ubot's top-left point starts at physics (3, 6).
    assert_eq!(truth.first_point, [3.0, 6.0]);
    assert_eq!(masses[0], [3.0, -6.0]);
}

#[test]
fn each_voxel_is_a_closed_strip_in_tl_tr_br_bl_order() {
    let msgs = record(replay_options("replay strips"), |viz| {
        synthetic_replay(viz, "replay/gen000", 0, 2, 1).map(|_| ())
    });
    let chunks = recording_chunks(&msgs);
    let strips = strips_at(&chunks, "replay/gen000/robot/voxels", 0);
    assert_eq!(strips.len(), 17, "the Ubot has 17 voxels");
    for s in &strips {
        assert_eq!(s.len(), 5);
        assert_eq!(s[0], s[4], "closed");
        let [tl, tr, br, bl] = [s[0], s[1], s[2], s[3]];
        // Rerun's y points down: the top row has the smaller y.
        assert!(tl[0] < tr[0] && tl[1] == tr[1], "TL then TR: {s:?}");
        assert!(br[0] == tr[0] && br[1] > tr[1], "then BR below TR: {s:?}");
        assert!(bl[0] == tl[0] && bl[1] == br[1], "then BL: {s:?}");
        assert_eq!(tr[0] - tl[0], 1.0, "one voxel wide");
    }
}

#[test]
fn a_replay_logs_every_entity_of_the_spec_with_one_row_per_step() {
    let steps = 60;
    let mut truth = None;
    let msgs = record(replay_options("replay rows"), |viz| {
        truth = Some(synthetic_replay(viz, "replay/gen049", 49, steps, 1)?);
        Ok(())
    });
    let truth = truth.unwrap();
    let chunks = recording_chunks(&msgs);
    let rows = temporal_rows(&chunks);
    let r = "replay/gen049";
    let frames = steps as usize + 1;
    for entity in ["robot/voxels", "robot/masses", "robot/mean_x", "fitness"] {
        assert_eq!(rows[&format!("{r}/{entity}")], frames, "{entity}");
    }
    for i in 0..8 {
        assert_eq!(rows[&format!("{r}/actuators/a{i}/target")], frames);
        assert_eq!(rows[&format!("{r}/actuators/a{i}/length")], frames);
        for k in ["h0", "h1", "out"] {
            assert_eq!(rows[&format!("{r}/membrane/a{i}/{k}")], frames);
        }
        for d in ["d0", "d1"] {
            assert_eq!(rows[&format!("{r}/inputs/a{i}/{d}")], truth.samples.len());
        }
    }
    assert_eq!(truth.samples.len(), 6, "inputs sampled every 12 steps");
    let statics = static_entities(&chunks);
    for entity in [
        "world/platform".to_owned(),
        format!("{r}/ground"),
        format!("{r}/actuators/a3/target"),
        format!("{r}/actuators/a3/length"),
        format!("{r}/snn/a3/out"),
        format!("{r}/membrane/a3/h0"),
        format!("{r}/inputs/a3/d1"),
    ] {
        assert!(statics.contains(&entity), "static styles of {entity}");
    }
    let events = events(&chunks);
    assert!(
        events.iter().any(|(level, text)| level == "INFO"
            && text.starts_with("replay gen049: fitness ")
            && text.ends_with(&format!(" voxels, {steps} steps)"))),
        "{events:?}"
    );
    assert!(
        !events.iter().any(|(level, _)| level == "WARN"),
        "the replay reproduced its fitness: {events:?}"
    );
}

#[test]
fn the_raster_has_one_row_per_spike_valued_by_the_global_neuron_index() {
    let mut truth = None;
    let msgs = record(replay_options("raster"), |viz| {
        truth = Some(synthetic_replay(viz, "replay/gen001", 1, 80, 1)?);
        Ok(())
    });
    let truth = truth.unwrap();
    let chunks = recording_chunks(&msgs);
    let mut any = false;
    for n in 0..24 {
        let path = format!("replay/gen001/snn/a{}/{}", n / 3, paths::neuron_name(n % 3));
        let rows = scalars_of(&chunks, &path, "step");
        assert_eq!(rows.len(), truth.spikes[n], "{path}");
        assert!(rows.iter().all(|&(_, v)| v == n as f64), "{path}: {rows:?}");
        any |= !rows.is_empty();
    }
    assert!(any, "the made-up controller spikes");
}

#[test]
fn every_n_thins_the_per_step_rows_but_keeps_spikes_and_input_samples() {
    let mut truth = None;
    let msgs = record(replay_options("every"), |viz| {
        truth = Some(synthetic_replay(viz, "replay/gen002", 2, 40, 4)?);
        Ok(())
    });
    let truth = truth.unwrap();
    let chunks = recording_chunks(&msgs);
    let rows = temporal_rows(&chunks);
    assert_eq!(rows["replay/gen002/robot/voxels"], 11, "steps 0, 4, …, 40");
    let steps: Vec<i64> = scalars_of(&chunks, "replay/gen002/actuators/a0/length", "step")
        .iter()
        .map(|&(t, _)| t)
        .collect();
    assert_eq!(steps, (0..=40).step_by(4).collect::<Vec<i64>>());
    assert_eq!(rows["replay/gen002/inputs/a0/d0"], truth.samples.len());
    let spikes: usize = (0..24)
        .map(|n| {
            let path = format!("replay/gen002/snn/a{}/{}", n / 3, paths::neuron_name(n % 3));
            rows.get(&path).copied().unwrap_or(0)
        })
        .sum();
    assert_eq!(spikes, truth.spikes.iter().sum::<usize>());
}

#[test]
fn two_replays_in_one_recording_have_their_own_prefix_and_both_start_at_step_0() {
    let msgs = record(replay_options("side by side"), |viz| {
        synthetic_replay(viz, &paths::replay_of_generation(7), 7, 20, 1)?;
        synthetic_replay(viz, &paths::replay_of_generation(9), 9, 30, 1)?;
        Ok(())
    });
    let chunks = recording_chunks(&msgs);
    for (prefix, last) in [("replay/gen007", 20), ("replay/gen009", 30)] {
        let steps: Vec<i64> = scalars_of(&chunks, &format!("{prefix}/robot/mean_x"), "step")
            .iter()
            .map(|&(t, _)| t)
            .collect();
        assert_eq!(steps.first(), Some(&0), "{prefix}");
        assert_eq!(steps.last(), Some(&last), "{prefix}");
        assert_eq!(steps.len(), last as usize + 1);
    }
}

#[test]
fn fitness_rows_carry_only_generation_replay_rows_only_step_and_none_log_time() {
    let msgs = record(RecorderOptions::new("time rule", true), |viz| {
        synthetic_evolution(viz, 2, 2)?;
        synthetic_replay(viz, &paths::replay_of_generation(1), 1, 10, 1)?;
        // Evolution rows after a replay must not inherit its step.
        synthetic_evolution(viz, 2, 1)?;
        Ok(())
    });
    let chunks = recording_chunks(&msgs);
    let generation = BTreeSet::from(["generation".to_owned()]);
    let step = BTreeSet::from(["step".to_owned()]);
    let mut seen = 0;
    for c in chunks.iter().filter(|c| !c.is_static()) {
        let path = path_of(c);
        let timelines: BTreeSet<String> = c
            .timelines()
            .keys()
            .map(|t| t.as_str().to_owned())
            .collect();
        if path.starts_with("fitness/") || path == "events" {
            assert_eq!(timelines, generation, "{path}");
            seen += 1;
        } else if path.starts_with("replay/") {
            assert_eq!(timelines, step, "{path}");
            seen += 1;
        } else {
            panic!("unexpected temporal entity {path}");
        }
    }
    assert!(seen > 0);
    assert_eq!(timelines_of(&chunks, "fitness/best_so_far"), generation);
}

#[test]
fn an_evolution_run_logs_per_population_series_best_so_far_and_new_best_events() {
    let mut history = Vec::new();
    let msgs = record(RecorderOptions::new("evolve", true), |viz| {
        history = synthetic_evolution(viz, 3, 4)?;
        viz.send(VizMsg::Event {
            generation: 2,
            level: EventLevel::Info,
            text: "pop01: CMA-ES restart".into(),
        })?;
        viz.send(VizMsg::RunEnd { generations: 4 })
    });
    let chunks = recording_chunks(&msgs);
    let rows = temporal_rows(&chunks);
    for pop in 0..3 {
        assert_eq!(rows[&paths::population_series(pop, PopStat::Best)], 4);
        assert_eq!(rows[&paths::population_series(pop, PopStat::Mean)], 4);
        assert!(!rows.contains_key(&paths::population_series(pop, PopStat::Q25)));
    }
    let best = scalars_of(&chunks, "fitness/best_so_far", "generation");
    assert_eq!(
        best,
        history
            .iter()
            .enumerate()
            .map(|(g, &f)| (g as i64, f))
            .collect::<Vec<_>>()
    );
    let statics = static_entities(&chunks);
    assert!(statics.contains("fitness/pop02/best"));
    assert!(statics.contains("fitness/pop00/mean"));
    assert!(statics.contains("fitness/best_so_far"));
    let events = events(&chunks);
    let texts: Vec<&str> = events.iter().map(|(_, t)| t.as_str()).collect();
    assert!(texts[0].starts_with("run start: seed 42"), "{texts:?}");
    assert!(texts.contains(&"gen 0 pop02: new best 98.400"), "{texts:?}");
    assert!(texts.contains(&"gen 3 pop02: new best 96.300"), "{texts:?}");
    assert!(texts.contains(&"pop01: CMA-ES restart"), "{texts:?}");
    assert!(texts
        .last()
        .unwrap()
        .starts_with("run end: 4 generations, best 96.300"));
}

#[test]
fn run_properties_hold_seed_preset_git_rev_and_genome_len() {
    let msgs = record(RecorderOptions::new("properties", true), |viz| {
        viz.send(VizMsg::RunStart(Box::new(run_info(2))))
    });
    let chunks = recording_chunks(&msgs);
    let run = chunks
        .iter()
        .find(|c| path_of(c) == "__properties/run")
        .expect("the run property");
    assert!(run.is_static());
    let fields: BTreeSet<String> = run
        .components_identifiers()
        .map(|c| c.as_str().to_owned())
        .collect();
    for field in [
        "seed",
        "preset",
        "git_rev",
        "genome_len",
        "popsize",
        "every",
    ] {
        assert!(fields.contains(field), "{field} in {fields:?}");
    }
    let number = |field: &'static str| {
        let array = run.raw_component_array(field.into()).expect("present");
        array
            .as_any()
            .downcast_ref::<UInt64Array>()
            .expect("u64")
            .value(0)
    };
    assert_eq!(number("seed"), 42);
    assert_eq!(number("genome_len"), 72);
    let preset = run.raw_component_array("preset".into()).expect("present");
    let preset = preset.as_any().downcast_ref::<StringArray>().expect("text");
    assert_eq!(preset.len(), 1);
    assert_eq!(preset.value(0), "paper");
}

#[test]
fn the_default_blueprint_is_sent_when_the_recording_starts() {
    let recorder = Recorder::start(Sink::Memory, replay_options("blueprint")).unwrap();
    let msgs = recorder.finish().unwrap().memory.unwrap().take();
    let blueprint_store = msgs.iter().any(|m| {
        matches!(m, LogMsg::SetStoreInfo(info) if info.info.store_id.kind() == StoreKind::Blueprint)
    });
    assert!(blueprint_store, "a blueprint store");
    let activation = msgs.iter().find_map(|m| match m {
        LogMsg::BlueprintActivationCommand(cmd) => Some(cmd),
        _ => None,
    });
    let activation = activation.expect("an activation command");
    assert!(activation.make_default);
}

#[test]
fn a_new_replay_mid_run_re_sends_the_blueprint_as_active() {
    let msgs = record(RecorderOptions::new("evolve", true), |viz| {
        synthetic_replay(viz, &paths::replay_of_generation(4), 4, 2, 1).map(|_| ())
    });
    let activations: Vec<bool> = msgs
        .iter()
        .filter_map(|m| match m {
            LogMsg::BlueprintActivationCommand(cmd) => Some(cmd.make_active),
            _ => None,
        })
        .collect();
    assert_eq!(
        activations,
        vec![false, true],
        "default at start, active for the replay"
    );
}

#[test]
fn an_interruption_logs_a_warning_and_the_stream_still_closes_cleanly() {
    let msgs = record(RecorderOptions::new("interrupted", true), |viz| {
        synthetic_evolution(viz, 1, 2)?;
        viz.send(VizMsg::Interrupted {
            generation: 2,
            step: None,
        })
    });
    let chunks = recording_chunks(&msgs);
    let events = events(&chunks);
    assert_eq!(
        events.last(),
        Some(&("WARN".to_owned(), "interrupted at gen 2".to_owned()))
    );
    assert_eq!(
        timelines_of(&chunks, "events"),
        BTreeSet::from(["generation".to_owned()])
    );
}

#[test]
fn a_replay_that_does_not_reproduce_its_fitness_logs_a_warning() {
    let msgs = record(replay_options("mismatch"), |viz| {
        let sim = ubot_sim();
        let replay = spikewalk::viz::ReplayRecorder::start(viz, "replay/genome", 0, 1, &sim, 2)?;
        replay.end(93.25, 6.75, 0, Some(93.5))
    });
    let events = events(&recording_chunks(&msgs));
    assert!(
        events.iter().any(
            |(level, text)| level == "WARN" && text.contains("differs from the evaluated 93.5")
        ),
        "{events:?}"
    );
}

#[test]
fn a_frame_of_an_unknown_replay_stops_the_logger_with_an_error() {
    let recorder = Recorder::start(Sink::Memory, replay_options("unknown")).unwrap();
    let viz = recorder.sender();
    viz.send(VizMsg::Frame(Box::new(spikewalk::viz::Frame::new(
        ReplayId(9),
        0,
    ))))
    .unwrap();
    match recorder.finish() {
        Err(VizError::UnknownReplay(9)) => {}
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("the logger accepted a frame of a replay never started"),
    }
    assert!(matches!(
        viz.send(VizMsg::RunEnd { generations: 0 }),
        Err(VizError::LoggerStopped)
    ));
}

#[test]
fn the_none_sink_records_nothing_and_accepts_every_message() {
    let recorder = Recorder::start(Sink::None, replay_options("none")).unwrap();
    let viz = recorder.sender();
    assert!(!viz.is_enabled());
    synthetic_evolution(&viz, 2, 2).unwrap();
    let finished = recorder.finish().unwrap();
    assert!(finished.memory.is_none());
    assert_eq!(finished.dropped, 0);
}

#[test]
fn a_replay_longer_than_one_batch_of_columns_has_every_step_once_in_order() {
    let steps = 4200;
    let mut truth = None;
    let msgs = record(replay_options("long replay"), |viz| {
        truth = Some(synthetic_replay(viz, "replay/gen003", 3, steps, 1)?);
        Ok(())
    });
    let truth = truth.unwrap();
    let chunks = recording_chunks(&msgs);
    let fitness = scalars_of(&chunks, "replay/gen003/fitness", "step");
    let logged_steps: Vec<i64> = fitness.iter().map(|&(t, _)| t).collect();
    assert_eq!(logged_steps, (0..=steps as i64).collect::<Vec<_>>());
    assert_eq!(fitness.last().unwrap().1, truth.fitness);
    let voxel_chunks = chunks
        .iter()
        .filter(|c| path_of(c) == "replay/gen003/robot/voxels" && !c.is_static())
        .count();
    assert!(voxel_chunks > 1, "the replay spans several batches");
    assert_eq!(
        masses_at(&chunks, "replay/gen003/robot/masses", 1500).len(),
        32
    );
    assert_eq!(
        strips_at(&chunks, "replay/gen003/robot/voxels", 4200).len(),
        17
    );
    let samples = scalars_of(&chunks, "replay/gen003/inputs/a5/d1", "step");
    let sampled: Vec<u64> = samples.iter().map(|&(t, _)| t as u64).collect();
    assert_eq!(sampled, truth.samples);
}

#[test]
fn an_interruption_mid_replay_keeps_the_frames_already_sent() {
    let msgs = record(replay_options("cut replay"), |viz| {
        let mut sim = ubot_sim();
        let mut replay =
            spikewalk::viz::ReplayRecorder::start(viz, "replay/gen000", 0, 1, &sim, 2)?;
        for step in 0..40 {
            let sample = spikewalk::viz::ControllerSample::default();
            replay.record(&sim, step, &sample, 100.0 - step as f64)?;
            sim.step();
        }
        viz.send(VizMsg::Interrupted {
            generation: 0,
            step: Some(40),
        })
    });
    let chunks = recording_chunks(&msgs);
    let rows = temporal_rows(&chunks);
    assert_eq!(rows["replay/gen000/robot/voxels"], 40);
    assert_eq!(rows["replay/gen000/fitness"], 40);
    let events = events(&chunks);
    assert_eq!(
        events.last(),
        Some(&(
            "WARN".to_owned(),
            "interrupted at gen 0, step 40".to_owned()
        ))
    );
}

/// The scalar rows of every temporal entity, `(step, value bits)` (a membrane level is NaN
/// while the threshold is 0).
fn replay_rows(chunks: &[Chunk]) -> Vec<(String, Vec<(i64, u64)>)> {
    let rows = temporal_rows(chunks);
    rows.keys()
        .map(|entity| {
            let rows = scalars_of(chunks, entity, "step");
            let bits = rows.iter().map(|&(t, v)| (t, v.to_bits())).collect();
            (entity.clone(), bits)
        })
        .collect()
}

/// The recording error of a replay; any other failure fails the test.
fn viz_error(e: spikewalk::replay::ReplayError) -> VizError {
    match e {
        spikewalk::replay::ReplayError::Viz(e) => e,
        other => panic!("{other}"),
    }
}

#[test]
fn a_replay_streamed_while_simulating_logs_what_its_stored_record_logs() {
    use spikewalk::config::Config;
    use spikewalk::evaluate::Evaluator;
    use spikewalk::replay::{record_replay, send_record, RecordedEpisode, ReplayRequest};
    use std::sync::atomic::AtomicBool;

    let mut config = Config::builtin("paper").unwrap();
    config.steps = 150;
    let evaluator = Evaluator::new(&config).unwrap();
    let genome: Vec<f64> = (0..evaluator.genome_len())
        .map(|i| ((i * 37 % 11) as f64 - 5.0) * 0.3)
        .collect();
    let cancel = AtomicBool::new(false);
    let streamed = record(replay_options("streamed"), |viz| {
        let request = ReplayRequest {
            prefix: "replay/genome".to_owned(),
            generation: 0,
            genome: genome.clone(),
            evaluated_fitness: None,
        };
        record_replay(viz, &evaluator, &request, 1, &cancel)
            .map(|_| ())
            .map_err(viz_error)
    });
    let outcome = evaluator.evaluate(&genome, true).unwrap();
    let stored = record(replay_options("stored"), |viz| {
        let result = RecordedEpisode {
            fitness: outcome.fitness,
            displacement: outcome.displacement,
            evaluated_fitness: None,
        };
        let record = outcome.record.as_ref().unwrap();
        send_record(
            viz,
            &evaluator,
            "replay/genome",
            0,
            record,
            &result,
            1,
            &cancel,
        )
        .map(|_| ())
        .map_err(viz_error)
    });
    let (streamed, stored) = (recording_chunks(&streamed), recording_chunks(&stored));
    assert_eq!(temporal_rows(&streamed), temporal_rows(&stored));
    assert_eq!(temporal_rows(&streamed)["replay/genome/robot/masses"], 151);
    let (a, b) = (replay_rows(&streamed), replay_rows(&stored));
    assert_eq!(a.len(), b.len());
    for ((entity, rows_a), (_, rows_b)) in a.iter().zip(&b) {
        let first = rows_a.iter().zip(rows_b).position(|(x, y)| x != y);
        assert!(
            first.is_none(),
            "{entity}: rows differ from row {first:?} on"
        );
        assert_eq!(rows_a.len(), rows_b.len(), "{entity}");
    }
    for step in [0, 75, 150] {
        let path = "replay/genome/robot/masses";
        assert_eq!(
            masses_at(&streamed, path, step),
            masses_at(&stored, path, step)
        );
        let path = "replay/genome/robot/voxels";
        assert_eq!(
            strips_at(&streamed, path, step),
            strips_at(&stored, path, step)
        );
    }
    assert_eq!(events(&streamed), events(&stored));
}

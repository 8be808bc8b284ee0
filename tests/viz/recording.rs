//! What the logger writes for replays and evolution runs, checked against an in-memory
//! recording: entities, archetypes, row counts, timelines and values
//! (docs/recording.md §6).

use std::collections::BTreeSet;

use crate::support::viz::*;
use rerun::external::arrow::array::{Array as _, StringArray, UInt64Array};
use rerun::log::{Chunk, LogMsg};
use rerun::StoreKind;
use spikewalk_viz::paths::{self, PopStat};
use spikewalk_viz::{EventLevel, Recorder, RecorderOptions, ReplayId, Sink, VizError, VizMsg};

/// Runs `body` against an in-memory recorder and returns every message it logged.
fn record(
    options: RecorderOptions,
    body: impl FnOnce(&spikewalk_viz::VizSender) -> Result<(), VizError>,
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

fn replay_options_with_masses(name: &str) -> RecorderOptions {
    let mut options = RecorderOptions::new(name, false);
    options.look.masses = true;
    options
}

/// The rows of a 3D-position `component` of `path` at `step`.
fn positions_at(
    chunks: &[Chunk],
    path: &str,
    component: rerun::ComponentIdentifier,
    step: i64,
) -> Vec<[f32; 3]> {
    for c in chunks
        .iter()
        .filter(|c| path_of(c) == path && !c.is_static())
    {
        let times = c.timelines()[&rerun::TimelineName::from("step")]
            .times_raw()
            .to_vec();
        for (t, row) in times
            .iter()
            .zip(c.iter_component::<rerun::components::Position3D>(component))
        {
            if *t == step {
                return row.iter().map(|p| [p.x(), p.y(), p.z()]).collect();
            }
        }
    }
    panic!("no row of {path} at step {step}");
}

fn masses_at(chunks: &[Chunk], path: &str, step: i64) -> Vec<[f32; 3]> {
    positions_at(
        chunks,
        path,
        rerun::Points3D::descriptor_positions().component,
        step,
    )
}

/// The body's vertices at `step`, four per voxel (TL, TR, BL, BR).
fn body_at(chunks: &[Chunk], path: &str, step: i64) -> Vec<[f32; 3]> {
    positions_at(
        chunks,
        path,
        rerun::Mesh3D::descriptor_vertex_positions().component,
        step,
    )
}

/// The body's vertex colours at `step`.
fn body_colors_at(chunks: &[Chunk], path: &str, step: i64) -> Vec<[u8; 3]> {
    let component = rerun::Mesh3D::descriptor_vertex_colors().component;
    for c in chunks
        .iter()
        .filter(|c| path_of(c) == path && !c.is_static())
    {
        let times = c.timelines()[&rerun::TimelineName::from("step")]
            .times_raw()
            .to_vec();
        for (t, row) in times
            .iter()
            .zip(c.iter_component::<rerun::components::Color>(component))
        {
            if *t == step {
                return row
                    .iter()
                    .map(|c| {
                        let [r, g, b, _] = c.to_array();
                        [r, g, b]
                    })
                    .collect();
            }
        }
    }
    panic!("no row of {path} at step {step}");
}

/// The camera's translation at every logged step.
fn camera_of(chunks: &[Chunk], path: &str) -> Vec<(i64, [f32; 3])> {
    let component = rerun::Transform3D::descriptor_translation().component;
    let mut out = Vec::new();
    for c in chunks
        .iter()
        .filter(|c| path_of(c) == path && !c.is_static())
    {
        let times = c.timelines()[&rerun::TimelineName::from("step")]
            .times_raw()
            .to_vec();
        for (t, row) in times
            .iter()
            .zip(c.iter_component::<rerun::components::Translation3D>(component))
        {
            out.push((*t, row[0].0.into()));
        }
    }
    out.sort_by_key(|&(t, _)| t);
    out
}

/// The static triangle indices of a mesh entity.
fn triangles_of(chunks: &[Chunk], path: &str) -> Vec<[u32; 3]> {
    let component = rerun::Mesh3D::descriptor_triangle_indices().component;
    chunks
        .iter()
        .filter(|c| path_of(c) == path && c.is_static())
        .flat_map(|c| c.iter_component::<rerun::components::TriangleIndices>(component))
        .flat_map(|row| row.iter().map(|t| t.0.into()).collect::<Vec<[u32; 3]>>())
        .collect()
}

#[test]
fn a_point_at_physics_x_y_is_drawn_at_x_y_in_front_of_the_plane() {
    let mut truth = None;
    let msgs = record(replay_options_with_masses("replay xy"), |viz| {
        truth = Some(synthetic_replay(viz, "replay/gen000", 0, 3, 1)?);
        Ok(())
    });
    let truth = truth.unwrap();
    let chunks = recording_chunks(&msgs);
    let masses = masses_at(&chunks, "replay/gen000/robot/masses", 0);
    assert_eq!(masses.len(), 32);
    // The Ubot's top-left point starts at physics (3, 6); 3D views keep y up.
    assert_eq!(truth.first_point, [3.0, 6.0]);
    assert_eq!([masses[0][0], masses[0][1]], [3.0, 6.0]);
    assert!(masses[0][2] > 0.0, "in front of the robot and the world");
}

#[test]
fn each_voxel_is_a_filled_quad_of_two_triangles_slightly_inset() {
    let msgs = record(replay_options("replay quads"), |viz| {
        synthetic_replay(viz, "replay/gen000", 0, 2, 1).map(|_| ())
    });
    let chunks = recording_chunks(&msgs);
    let body = body_at(&chunks, "replay/gen000/robot/body", 0);
    assert_eq!(body.len(), 4 * 17, "the Ubot has 17 voxels");
    let triangles = triangles_of(&chunks, "replay/gen000/robot/body");
    assert_eq!(triangles.len(), 2 * 17);
    for (v, quad) in body.chunks(4).enumerate() {
        let [tl, tr, bl, br] = [quad[0], quad[1], quad[2], quad[3]];
        assert!(tl[0] < tr[0] && tl[1] == tr[1], "TL then TR: {quad:?}");
        assert!(bl[0] == tl[0] && bl[1] < tl[1], "BL below TL: {quad:?}");
        assert!(br[0] == tr[0] && br[1] == bl[1], "BR: {quad:?}");
        let width = tr[0] - tl[0];
        assert!(width < 1.0 && width > 0.9, "inset a little: {width}");
        let base = 4 * v as u32;
        assert_eq!(
            triangles[2 * v..2 * v + 2],
            [[base, base + 2, base + 1], [base + 1, base + 2, base + 3]],
            "counter-clockwise seen from the eye"
        );
    }
}

#[test]
fn voxels_take_their_material_colour_and_actuators_a_tint_of_theirs() {
    use spikewalk_viz::colors;
    let msgs = record(replay_options("replay colours"), |viz| {
        synthetic_replay(viz, "replay/gen000", 0, 60, 1).map(|_| ())
    });
    let chunks = recording_chunks(&msgs);
    let topology = spikewalk_viz::robot_topology(ubot_sim().model(), 2, 3).unwrap();
    for step in [0, 60] {
        let colours = body_colors_at(&chunks, "replay/gen000/robot/body", step);
        assert_eq!(colours.len(), 4 * 17);
        for (voxel, quad) in topology.voxels.iter().zip(colours.chunks(4)) {
            assert!(quad.iter().all(|c| *c == quad[0]), "one colour per voxel");
            let base = colors::material(voxel.kind);
            if voxel.actuator.is_none() {
                assert_eq!(quad[0], base, "{:?}", voxel.kind);
            } else if step == 0 {
                assert_eq!(quad[0], base, "an actuator at rest: {:?}", voxel.kind);
            }
        }
    }
    // Driven for 60 steps, the actuators are no longer at rest.
    let driven = body_colors_at(&chunks, "replay/gen000/robot/body", 60);
    let tinted = topology
        .voxels
        .iter()
        .zip(driven.chunks(4))
        .filter(|(v, quad)| v.actuator.is_some() && quad[0] != colors::material(v.kind))
        .count();
    assert_eq!(tinted, 8, "every actuator shows its state");
}

#[test]
fn the_camera_follows_the_robots_mean_x_at_a_fixed_height_above_the_ground() {
    let msgs = record(replay_options("camera"), |viz| {
        synthetic_replay(viz, "replay/gen000", 0, 120, 1).map(|_| ())
    });
    let chunks = recording_chunks(&msgs);
    let camera = camera_of(&chunks, "replay/gen000/camera");
    let mean_x = scalars_of(&chunks, "replay/gen000/robot/mean_x", "step");
    assert_eq!(camera.len(), 121);
    let lift = spikewalk_viz::Look::default().camera_lift();
    for ((t, [x, y, z]), (s, mean)) in camera.iter().zip(&mean_x) {
        assert_eq!(t, s);
        assert_eq!(f64::from(*x), f64::from(*mean as f32), "step {t}");
        assert_eq!(*y, 1.0 + lift, "the platform's top is at y = 1");
        assert_eq!(*z, 0.0);
    }
    assert!(
        camera.last().unwrap().1[0] != camera[0].1[0],
        "the robot moved and the camera with it"
    );
}

#[test]
fn the_world_is_filled_and_marked_every_ten_voxels_from_the_start() {
    let msgs = record(replay_options("world"), |viz| {
        synthetic_replay(viz, "replay/gen000", 0, 2, 1).map(|_| ())
    });
    let chunks = recording_chunks(&msgs);
    assert_eq!(
        triangles_of(&chunks, "world/terrain").len(),
        2 * 100,
        "the platform's 100 voxels"
    );
    let labels_component = rerun::Points3D::descriptor_labels().component;
    let positions_component = rerun::Points3D::descriptor_positions().component;
    let marks = chunks
        .iter()
        .find(|c| path_of(c) == "world/marks/labels" && c.is_static())
        .expect("mark labels");
    let labels: Vec<String> = marks
        .iter_component::<rerun::components::Text>(labels_component)
        .flat_map(|row| row.iter().map(|t| t.0.to_string()).collect::<Vec<_>>())
        .collect();
    let anchors: Vec<[f32; 3]> = marks
        .iter_component::<rerun::components::Position3D>(positions_component)
        .flat_map(|row| {
            row.iter()
                .map(|p| [p.x(), p.y(), p.z()])
                .collect::<Vec<_>>()
        })
        .collect();
    // The Ubot's mean x starts at 5.5 (x = 3 … 8): marks at 5.5 + 10 k on 0 … 100.
    assert_eq!(labels.first().map(String::as_str), Some("0"));
    assert_eq!(labels[1], "10");
    assert_eq!(labels.last().map(String::as_str), Some("90"));
    assert_eq!(anchors.len(), labels.len());
    for (k, anchor) in anchors.iter().enumerate() {
        assert_eq!(anchor[0], 5.5 + 10.0 * k as f32);
        assert!(anchor[1] < 1.0, "below the ground's top");
    }
    assert!(static_entities(&chunks).contains("world/marks"));
}

#[test]
fn a_replay_outside_an_evolution_is_drawn_on_the_step_timeline_only() {
    let msgs = record(replay_options("step only"), |viz| {
        synthetic_replay(viz, "replay/gen000", 0, 5, 1).map(|_| ())
    });
    let chunks = recording_chunks(&msgs);
    let step = BTreeSet::from(["step".to_owned()]);
    assert_eq!(timelines_of(&chunks, "replay/gen000/robot/body"), step);
    assert_eq!(timelines_of(&chunks, "replay/gen000/camera"), step);
}

#[test]
fn point_masses_are_recorded_only_when_asked_for() {
    let without = record(replay_options("no masses"), |viz| {
        synthetic_replay(viz, "replay/gen000", 0, 5, 1).map(|_| ())
    });
    let with = record(replay_options_with_masses("masses"), |viz| {
        synthetic_replay(viz, "replay/gen000", 0, 5, 1).map(|_| ())
    });
    let path = "replay/gen000/robot/masses";
    assert!(!temporal_rows(&recording_chunks(&without)).contains_key(path));
    assert_eq!(temporal_rows(&recording_chunks(&with))[path], 6);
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
    for entity in ["robot/body", "camera", "robot/mean_x", "fitness"] {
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
    assert_eq!(
        truth.samples,
        [0, 12, 24, 36, 48],
        "inputs sampled every 12 steps (the control updates before step 60)"
    );
    let statics = static_entities(&chunks);
    for entity in [
        "world/terrain".to_owned(),
        "world/marks".to_owned(),
        format!("{r}/robot/body"),
        "legend".to_owned(),
        "legend/labels".to_owned(),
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
        let path = format!(
            "replay/gen001/snn/a{}/{}",
            n / 3,
            paths::neuron_name(n % 3, 3)
        );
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
    assert_eq!(rows["replay/gen002/robot/body"], 11, "steps 0, 4, …, 40");
    assert_eq!(rows["replay/gen002/camera"], 11);
    let steps: Vec<i64> = scalars_of(&chunks, "replay/gen002/actuators/a0/length", "step")
        .iter()
        .map(|&(t, _)| t)
        .collect();
    assert_eq!(steps, (0..=40).step_by(4).collect::<Vec<i64>>());
    assert_eq!(rows["replay/gen002/inputs/a0/d0"], truth.samples.len());
    let spikes: usize = (0..24)
        .map(|n| {
            let path = format!(
                "replay/gen002/snn/a{}/{}",
                n / 3,
                paths::neuron_name(n % 3, 3)
            );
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
fn fitness_rows_carry_only_generation_replay_rows_step_and_none_log_time() {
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
        if path.starts_with("fitness/") || path.starts_with("sigma/") || path == "events" {
            assert_eq!(timelines, generation, "{path}");
            seen += 1;
        } else if path.ends_with("/robot/body") || path.ends_with("/camera") {
            // In an evolution the drawn robot also stands at its generation, for the
            // dashboard.
            let both = BTreeSet::from(["generation".to_owned(), "step".to_owned()]);
            assert_eq!(timelines, both, "{path}");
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
fn the_dashboard_series_are_the_band_with_min_and_max_and_sigma_for_1_2_and_30_populations() {
    for populations in [1, 2, 30] {
        let msgs = record(RecorderOptions::new("dashboard", true), |viz| {
            synthetic_evolution(viz, populations, 3).map(|_| ())
        });
        let chunks = recording_chunks(&msgs);
        let rows = temporal_rows(&chunks);
        for band in ["min", "q25", "median", "q75", "max"] {
            let path = format!("fitness/populations/{band}");
            assert_eq!(rows[&path], 3, "{path} with {populations} populations");
        }
        for band in ["min", "median", "max"] {
            assert_eq!(rows[&format!("sigma/populations/{band}")], 3);
        }
        for pop in 0..populations {
            assert_eq!(rows[&paths::population_sigma(pop)], 3);
            assert_eq!(rows[&paths::population_series(pop, PopStat::Best)], 3);
        }
        let min = scalars_of(&chunks, "fitness/populations/min", "generation");
        let max = scalars_of(&chunks, "fitness/populations/max", "generation");
        for ((_, low), (_, high)) in min.iter().zip(&max) {
            assert!(low <= high);
        }
        let statics = static_entities(&chunks);
        for path in [
            "fitness/populations/min",
            "fitness/populations/max",
            "sigma/populations/median",
        ] {
            assert!(statics.contains(path), "style of {path}");
        }
    }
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
        vec![true, true],
        "active at start, and again with the replay's view"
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
        let replay =
            spikewalk_viz::ReplayRecorder::start(viz, "replay/genome", 0, 1, sim.model(), 2, 3)?;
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
    let mut block = spikewalk_viz::FrameBlock::new(ReplayId(9), Default::default(), 1);
    block.push(0);
    viz.send(VizMsg::Frames(Box::new(block))).unwrap();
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
    let body_chunks = chunks
        .iter()
        .filter(|c| path_of(c) == "replay/gen003/robot/body" && !c.is_static())
        .count();
    assert!(body_chunks > 1, "the replay spans several batches");
    assert_eq!(
        body_at(&chunks, "replay/gen003/robot/body", 1500).len(),
        4 * 17
    );
    assert_eq!(camera_of(&chunks, "replay/gen003/camera").len(), 4201);
    let samples = scalars_of(&chunks, "replay/gen003/inputs/a5/d1", "step");
    let sampled: Vec<u64> = samples.iter().map(|&(t, _)| t as u64).collect();
    assert_eq!(sampled, truth.samples);
}

#[test]
fn an_interruption_mid_replay_keeps_the_frames_already_sent() {
    let msgs = record(replay_options("cut replay"), |viz| {
        let mut sim = ubot_sim();
        let mut replay =
            spikewalk_viz::ReplayRecorder::start(viz, "replay/gen000", 0, 1, sim.model(), 2, 3)?;
        let n = sim.robot_point_count();
        let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
        for step in 0..40 {
            sim.robot_positions(&mut xs, &mut ys);
            let mut frame = replay.next_frame(step)?;
            frame.set_positions(&xs, &ys);
            frame.set_fitness(100.0 - step as f64);
            sim.step();
        }
        // Frames go out a block at a time: what the interrupted replay made is sent first.
        replay.flush()?;
        viz.send(VizMsg::Interrupted {
            generation: 0,
            step: Some(40),
        })
    });
    let chunks = recording_chunks(&msgs);
    let rows = temporal_rows(&chunks);
    assert_eq!(rows["replay/gen000/robot/body"], 40);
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
fn viz_error(e: spikewalk_viz::replay::ReplayError) -> VizError {
    match e {
        spikewalk_viz::replay::ReplayError::Viz(e) => e,
        other => panic!("{other}"),
    }
}

#[test]
fn a_replay_streamed_while_simulating_logs_what_its_stored_record_logs() {
    use spikewalk_engine::config::Config;
    use spikewalk_engine::evaluate::Evaluator;
    use spikewalk_viz::replay::{record_replay, send_record, RecordedEpisode, ReplayRequest};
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
    let outcome = evaluator
        .run(spikewalk_engine::evaluate::Job::one(&genome).record())
        .unwrap()
        .remove(0);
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
    assert_eq!(temporal_rows(&streamed)["replay/genome/robot/body"], 151);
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
        let path = "replay/genome/robot/body";
        assert_eq!(body_at(&streamed, path, step), body_at(&stored, path, step));
        assert_eq!(
            body_colors_at(&streamed, path, step),
            body_colors_at(&stored, path, step)
        );
    }
    assert_eq!(
        camera_of(&streamed, "replay/genome/camera"),
        camera_of(&stored, "replay/genome/camera")
    );
    assert_eq!(events(&streamed), events(&stored));
}

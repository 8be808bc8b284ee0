//! Recording a real evolution run and real replays: the observer's messages reach the
//! recording (per-population series, the band, best so far, replays), and the `evolve` and
//! `replay` commands write .rrd files that decode.

use crate::support::cli::spikewalk;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use crate::support::viz::*;
use spikewalk_engine::config::Config;
use spikewalk_engine::evolve::{Evolution, EvolutionSettings, NoObserver};
use spikewalk_viz::evolution::RecordingObserver;
use spikewalk_viz::paths::{self, PopStat};
use spikewalk_viz::{Recorder, RecorderOptions, Sink};

fn small_config() -> Config {
    let mut config = Config::builtin("paper").unwrap();
    config.steps = 48;
    config.optimizer.populations = 2;
    config.optimizer.generations = 3;
    config.optimizer.popsize = 4;
    config
}

#[test]
fn an_evolution_run_records_every_population_the_band_and_its_replays() {
    let dir = temp_dir("viz-evolve-memory");
    let evolution = Evolution::create(EvolutionSettings {
        config: small_config(),
        out_dir: dir.join("run"),
        population_index: None,
        threads: 1,
        program: Default::default(),
    })
    .unwrap();
    let recorder = Recorder::start(Sink::Memory, RecorderOptions::new("test", true)).unwrap();
    let cancel = Arc::new(AtomicBool::new(false));
    let mut progress = NoObserver;
    let mut observer = RecordingObserver::new(
        &mut progress,
        recorder.sender(),
        evolution.evaluator().clone(),
        Some(2),
        Arc::clone(&cancel),
    );
    let outcome = evolution.run(&mut observer, &cancel).unwrap();
    assert!(observer.into_error().is_none());
    let finished = recorder.finish().unwrap();
    assert_eq!(finished.dropped, 0);
    let chunks = recording_chunks(&finished.memory.unwrap().take());
    let rows = temporal_rows(&chunks);
    for pop in 0..2 {
        for stat in [PopStat::Best, PopStat::Mean] {
            let path = paths::population_series(pop, stat);
            assert_eq!(rows.get(&path), Some(&3), "{path}: one row per generation");
        }
    }
    for path in [
        paths::BAND_MIN,
        paths::BAND_Q25,
        paths::BAND_MEDIAN,
        paths::BAND_Q75,
        paths::BAND_MAX,
        paths::BEST_SO_FAR,
        paths::SIGMA_MIN,
        paths::SIGMA_MEDIAN,
        paths::SIGMA_MAX,
    ] {
        assert_eq!(rows.get(path), Some(&3), "{path}");
    }
    for pop in 0..2 {
        let path = paths::population_sigma(pop);
        assert_eq!(rows.get(&path), Some(&3), "{path}: CMA-ES's step size");
    }
    let sigma = scalars_of(&chunks, paths::SIGMA_MEDIAN, paths::GENERATION);
    assert_eq!(
        sigma[0].1,
        small_config().optimizer.sigma,
        "sampled with the initial sigma"
    );
    let best = scalars_of(&chunks, paths::BEST_SO_FAR, paths::GENERATION);
    assert_eq!(best.last().unwrap().1, outcome.best.unwrap().fitness);
    // --replay-every 2 replays after generation index 1; the end replays generation 2.
    let replays: Vec<String> = rows
        .keys()
        .filter_map(|p| p.strip_prefix("replay/"))
        .filter_map(|p| p.split('/').next())
        .map(str::to_owned)
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    assert_eq!(replays, ["gen001", "gen002"]);
    let events = events(&chunks);
    assert!(
        events.iter().any(|(_, t)| t.contains("new best")),
        "{events:?}"
    );
    assert!(
        !events.iter().any(|(level, _)| level == "WARN"),
        "replays reproduce the evaluated fitness: {events:?}"
    );
}

#[test]
fn a_view_width_out_of_range_is_refused_in_one_line_before_any_work() {
    let output = spikewalk(&[
        "replay",
        "--genome",
        "no-such-genome.json",
        "--view-width",
        "1",
    ]);
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("--view-width must be between 4 and 400 voxels"),
        "{stderr}"
    );
}

#[test]
fn evolve_and_replay_write_recordings_that_decode() {
    let dir = temp_dir("viz-evolve-cli");
    let run = dir.join("run");
    let run_str = run.to_str().unwrap();
    let output = spikewalk(&[
        "evolve",
        "--preset",
        "paper",
        "--populations",
        "2",
        "--generations",
        "2",
        "--popsize",
        "4",
        "--steps",
        "36",
        "--threads",
        "1",
        "--out",
        run_str,
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let evolve_rrd = run.join("recording.rrd");
    assert!(!decode_rrd(&evolve_rrd).is_empty());

    let replay_rrd = dir.join("replay.rrd");
    let output = spikewalk(&[
        "replay",
        "--run",
        run_str,
        "--generations",
        "0,1,best",
        "--masses",
        "--view-width",
        "30",
        "--save",
        replay_rrd.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(
        stdout.matches("reproduces the evaluated fitness").count(),
        3,
        "{stdout}"
    );
    let chunks = recording_chunks(&decode_rrd(&replay_rrd));
    let rows = temporal_rows(&chunks);
    for prefix in ["replay/gen000", "replay/gen001", "replay/best"] {
        assert_eq!(
            rows.get(&format!("{prefix}/robot/masses")),
            Some(&37),
            "--masses draws the point masses of {prefix}"
        );
    }
    crate::support::viz::verify_with_rerun_cli(&[&evolve_rrd, &replay_rrd]);

    let none = spikewalk(&["replay", "--run", run_str, "--no-viz"]);
    assert!(none.status.success());
    let bad = spikewalk(&["replay", "--run", run_str, "--generations", "7"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no population"));
}

//! End to end: recordings saved to `.rrd` files read back whole, and live sinks fail early
//! and clearly when no viewer is there (docs/recording.md §4, §6).

use std::collections::BTreeSet;
use std::io::BufReader;
use std::path::Path;
use std::time::{Duration, Instant};

use crate::support::viz::*;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::LogMsg;
use rerun::StoreKind;
use spikewalk_viz::{paths, Live, Recorder, RecorderOptions, Sink, VizError, VizMsg};

/// Whether the file ends with an RRD footer (what `rerun rrd verify` insists on).
fn has_footer(path: &Path) -> bool {
    let file = std::fs::File::open(path).unwrap();
    let mut messages = DecoderApp::decode_lazy(BufReader::new(file));
    for msg in messages.by_ref() {
        let _ = msg.expect("decodes");
    }
    !messages.rrd_manifests().expect("manifests").is_empty()
}

/// Copies the file to `$SPIKEWALK_KEEP_RRD/` when set, to look at it in the viewer.
fn keep(path: &Path) {
    if let Some(dir) = std::env::var_os("SPIKEWALK_KEEP_RRD") {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::copy(path, Path::new(&dir).join(path.file_name().unwrap())).unwrap();
    }
}

#[test]
fn a_saved_run_with_a_replay_reads_back_with_its_entities_rows_and_timelines() {
    let dir = temp_dir("viz-e2e");
    let path = dir.join("evolve_and_replay.rrd");
    let recorder = Recorder::start(
        Sink::File(path.clone()),
        RecorderOptions::new("evolve seed=42 preset=paper", true),
    )
    .unwrap();
    let viz = recorder.sender();
    synthetic_evolution(&viz, 3, 3).unwrap();
    let truth = synthetic_replay(&viz, &paths::replay_of_generation(2), 2, 300, 1).unwrap();
    viz.send(VizMsg::RunEnd { generations: 3 }).unwrap();
    drop(viz);
    let finished = recorder.finish().unwrap();
    assert_eq!(finished.dropped, 0);

    let msgs = decode_rrd(&path);
    let app = msgs.iter().find_map(|m| match m {
        LogMsg::SetStoreInfo(info) if info.info.store_id.kind() == StoreKind::Recording => {
            Some(info.info.store_id.application_id().to_string())
        }
        _ => None,
    });
    assert_eq!(app.as_deref(), Some("spikewalk"));
    assert!(
        msgs.iter()
            .any(|m| matches!(m, LogMsg::BlueprintActivationCommand(_))),
        "the blueprint is in the file"
    );
    let chunks = recording_chunks(&msgs);
    let rows = temporal_rows(&chunks);
    let r = "replay/gen002";
    assert_eq!(rows[&format!("{r}/robot/body")], 301);
    assert_eq!(rows[&format!("{r}/camera")], 301);
    assert_eq!(rows[&format!("{r}/actuators/a7/length")], 301);
    assert_eq!(rows[&format!("{r}/membrane/a7/out")], 301);
    assert_eq!(rows[&format!("{r}/inputs/a0/d0")], truth.samples.len());
    assert_eq!(rows["fitness/pop00/best"], 3);
    assert_eq!(rows["fitness/pop02/mean"], 3);
    assert_eq!(rows["fitness/best_so_far"], 3);
    let spikes: usize = rows
        .iter()
        .filter(|(p, _)| p.starts_with(&format!("{r}/snn/")))
        .map(|(_, n)| n)
        .sum();
    assert_eq!(spikes, truth.spikes.iter().sum::<usize>());
    assert_eq!(
        timelines_of(&chunks, &format!("{r}/actuators/a0/length")),
        BTreeSet::from(["step".to_owned()])
    );
    assert_eq!(
        timelines_of(&chunks, &format!("{r}/robot/body")),
        BTreeSet::from(["step".to_owned(), "generation".to_owned()]),
        "the evolution's replayed robot also stands at its generation"
    );
    assert_eq!(
        timelines_of(&chunks, "fitness/pop01/best"),
        BTreeSet::from(["generation".to_owned()])
    );
    assert!(static_entities(&chunks).contains("world/terrain"));
    let events = events(&chunks);
    assert!(events
        .iter()
        .any(|(_, t)| t.starts_with("replay gen002: fitness ")));

    assert!(has_footer(&path), "finish() wrote the footer");
    crate::support::viz::verify_with_rerun_cli(&[&path]);
    keep(&path);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn an_interrupted_run_leaves_a_complete_readable_file() {
    let dir = temp_dir("viz-interrupt");
    let path = dir.join("interrupted.rrd");
    let recorder = Recorder::start(
        Sink::File(path.clone()),
        RecorderOptions::new("evolve interrupted", true),
    )
    .unwrap();
    let viz = recorder.sender();
    synthetic_evolution(&viz, 2, 2).unwrap();
    viz.send(VizMsg::Interrupted {
        generation: 2,
        step: Some(17),
    })
    .unwrap();
    recorder.finish().unwrap();

    let events = events(&recording_chunks(&decode_rrd(&path)));
    assert_eq!(
        events.last(),
        Some(&(
            "WARN".to_owned(),
            "interrupted at gen 2, step 17".to_owned()
        ))
    );
    assert!(has_footer(&path));
    crate::support::viz::verify_with_rerun_cli(&[&path]);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn dropping_a_recorder_without_finish_still_closes_the_file() {
    let dir = temp_dir("viz-drop");
    let path = dir.join("dropped.rrd");
    {
        let recorder = Recorder::start(
            Sink::File(path.clone()),
            RecorderOptions::new("dropped", true),
        )
        .unwrap();
        synthetic_evolution(&recorder.sender(), 1, 2).unwrap();
    }
    assert_eq!(
        temporal_rows(&recording_chunks(&decode_rrd(&path)))["fitness/pop00/best"],
        2
    );
    assert!(has_footer(&path));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn no_viewer_at_the_url_is_a_clear_error_before_any_file_is_created() {
    // A port nobody listens on: bound once to find it free, then released.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let dir = temp_dir("viz-noviewer");
    let path = dir.join("never.rrd");
    let started = Instant::now();
    let result = Recorder::start(
        Sink::LiveAndFile(Live::Connect(url.clone()), path.clone()),
        RecorderOptions::new("live", true),
    );
    let waited = started.elapsed();
    let err = match result {
        Err(err) => err,
        Ok(_) => panic!("a recorder without a viewer"),
    };
    assert!(matches!(err, VizError::NoViewer { .. }), "{err:?}");
    assert_eq!(
        err.to_string(),
        format!(
            "no Rerun viewer at {url} (waited 5 s). Start one with 'rerun' \
             (pip install rerun-sdk==0.36.3), or use --spawn or --save FILE.rrd"
        )
    );
    assert!(
        waited >= Duration::from_secs(4) && waited < Duration::from_secs(9),
        "gave up after {waited:?}"
    );
    assert!(!path.exists(), "no file for a run that did not start");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_url_that_is_not_a_viewer_proxy_is_refused_at_once() {
    let result = Recorder::start(
        Sink::Live(Live::Connect("http://127.0.0.1:9876".into())),
        RecorderOptions::new("live", false),
    );
    assert!(matches!(result, Err(VizError::BadUrl(_))));
}

#[test]
fn cli_options_map_to_sinks() {
    use std::path::PathBuf;
    let file = PathBuf::from("run.rrd");
    assert_eq!(Sink::from_options(None, None, false), Sink::None);
    assert_eq!(
        Sink::from_options(Some(file.clone()), None, false),
        Sink::File(file.clone())
    );
    assert_eq!(
        Sink::from_options(None, Some(None), false),
        Sink::Live(Live::Connect("rerun+http://127.0.0.1:9876/proxy".into()))
    );
    assert_eq!(
        Sink::from_options(Some(file.clone()), None, true),
        Sink::LiveAndFile(Live::Spawn, file)
    );
}

#[test]
fn the_same_run_saved_twice_gives_the_same_chunks() {
    let dir = temp_dir("viz-golden");
    let save = |name: &str| {
        let path = dir.join(name);
        let recorder = Recorder::start(
            Sink::File(path.clone()),
            RecorderOptions::new("golden", true),
        )
        .unwrap();
        let viz = recorder.sender();
        synthetic_evolution(&viz, 2, 2).unwrap();
        synthetic_replay(&viz, &paths::replay_of_generation(1), 1, 1000, 1).unwrap();
        drop(viz);
        recorder.finish().unwrap();
        path
    };
    let (a, b) = (save("a.rrd"), save("b.rrd"));
    let shape = |path: &Path| {
        let mut chunks: Vec<(String, usize, bool)> = recording_chunks(&decode_rrd(path))
            .iter()
            .map(|c| (path_of(c), c.num_rows(), c.is_static()))
            .collect();
        chunks.sort();
        chunks
    };
    assert_eq!(shape(&a), shape(&b), "no time-based chunking");
    let mut compare: Vec<std::ffi::OsString> = ["rrd", "compare", "--unordered"]
        .into_iter()
        .chain(["--ignore-timeline", "log_time"])
        .map(Into::into)
        .collect();
    compare.extend([a.clone().into_os_string(), b.clone().into_os_string()]);
    if let Some(out) = rerun_cli(&compare) {
        assert!(
            out.status.success(),
            "rerun rrd compare: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_file_that_cannot_be_created_is_an_error_naming_it() {
    let dir = temp_dir("viz-unwritable");
    // A directory cannot be opened as a file.
    let path = dir.to_path_buf();
    let err = match Recorder::start(Sink::File(path.clone()), RecorderOptions::new("x", false)) {
        Err(err) => err,
        Ok(_) => panic!("recording into a directory"),
    };
    assert!(matches!(err, VizError::Write { .. }), "{err:?}");
    assert_eq!(
        err.to_string(),
        format!(
            "writing the recording {} failed: is a directory, not a file",
            path.display()
        )
    );
    std::fs::remove_dir_all(dir).ok();
}

//! The recording's share of `spikewalk bench`: a replay's wall time with and without a
//! recording, measured in alternation in one process (the engine's `bench` module has the
//! physics and evaluation figures).

use std::time::Instant;

use spikewalk_engine::bench::{sample_genomes, Figure};
use spikewalk_engine::evaluate::{Evaluator, Job};

use crate::replay::{record_replay, ReplayError, ReplayRequest};
use crate::{Recorder, RecorderOptions, Sink};

/// Wall times (ms) of replaying one genome: the episode with its full per-step record
/// ("plain"), and the same replay sent to a recorder writing `recording` (.rrd) and closed.
/// The two kinds of run alternate, so that a slower stretch of the machine hits both, and
/// the overhead is the median of each pair's `recorded / plain - 1` (%). Returns the plain
/// times, the recorded times, the overhead and the size of the recorded file.
pub fn replay_wall_times(
    evaluator: &Evaluator,
    recording: &std::path::Path,
    runs: usize,
) -> Result<[Figure; 4], ReplayError> {
    let genome = sample_genomes(1, evaluator.genome_len(), 13).remove(0);
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let mut plain = Vec::with_capacity(runs);
    let mut recorded = Vec::with_capacity(runs);
    let mut sizes = Vec::with_capacity(runs);
    for _ in 0..runs {
        let start = Instant::now();
        evaluator.run(Job::one(&genome).record())?;
        plain.push(start.elapsed().as_secs_f64() * 1e3);

        let start = Instant::now();
        let recorder = Recorder::start(
            Sink::File(recording.to_path_buf()),
            RecorderOptions::new("bench", false),
        )?;
        let request = ReplayRequest {
            prefix: crate::paths::replay_of_file("bench"),
            generation: 0,
            genome: genome.clone(),
            evaluated_fitness: None,
        };
        record_replay(&recorder.sender(), evaluator, &request, 1, &cancel)?;
        recorder.finish()?;
        recorded.push(start.elapsed().as_secs_f64() * 1e3);
        // The file is closed: its size is final.
        let bytes = std::fs::metadata(recording).map_or(0, |m| m.len());
        sizes.push(bytes as f64 / 1e6);
    }
    let overhead = plain
        .iter()
        .zip(&recorded)
        .map(|(plain, recorded)| (recorded / plain - 1.0) * 100.0)
        .collect();
    Ok([
        Figure::new("replay wall time, no recording", "ms", plain),
        Figure::new("replay wall time, recorded to .rrd", "ms", recorded),
        Figure::new(
            "recording overhead (median of recorded / plain - 1 per run pair)",
            "%",
            overhead,
        ),
        Figure::new("recorded replay's .rrd file", "MB", sizes),
    ])
}

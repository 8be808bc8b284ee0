//! How `evolve` shows a run's progress: a progress bar on a terminal, plain log lines
//! otherwise (a batch job's log file). Both go to stderr; stdout keeps the final result.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressState, ProgressStyle};

use spikewalk_engine::evolve::{
    EvaluationProgress, EvolutionObserver, GenerationReport, RunEvent, RunOutcome, RunStart,
};
use spikewalk_engine::numeric::Readable;

/// The observer for this process's stderr: a bar on a terminal, plain lines otherwise.
pub fn stderr_observer() -> Box<dyn EvolutionObserver> {
    if std::io::stderr().is_terminal() {
        Box::new(BarProgress::default())
    } else {
        Box::new(PlainProgress::default())
    }
}

/// Evaluations still to come after `report`: the populations still running, for every
/// generation left.
fn remaining_evaluations(report: &GenerationReport, per_population: usize) -> u64 {
    let running = report
        .populations
        .iter()
        .filter(|p| p.stopped.is_none())
        .count();
    let generations_left = report.generations.saturating_sub(report.generation + 1);
    (running as u64)
        .saturating_mul(per_population as u64)
        .saturating_mul(generations_left as u64)
}

fn generation_message(report: &GenerationReport) -> String {
    format!(
        "gen {}/{} best {:.3} (so far {:.3})",
        report.generation + 1,
        report.generations,
        Readable(report.best.fitness),
        Readable(report.best_so_far.fitness)
    )
}

/// An indicatif bar over all evaluations of the run: generation, evaluations per second,
/// best fitness and ETA.
#[derive(Default)]
struct BarProgress {
    bar: Option<ProgressBar>,
    per_population: usize,
}

impl EvolutionObserver for BarProgress {
    fn on_start(&mut self, start: &RunStart) {
        self.per_population = start.evaluations_per_population;
        let generations_left = start.generations.saturating_sub(start.first_generation);
        let total =
            (start.evaluations_per_generation() as u64).saturating_mul(generations_left as u64);
        let style =
            ProgressStyle::with_template("{msg} [{bar:20}] {pos}/{len} evals {rate} ETA {eta}")
                .expect("a valid template")
                .with_key(
                    "rate",
                    |state: &ProgressState, w: &mut dyn std::fmt::Write| {
                        let _ = write!(w, "{:.1}/s", state.per_sec());
                    },
                )
                .progress_chars("=> ");
        let bar = ProgressBar::new(total)
            .with_style(style)
            .with_message(format!(
                "gen {}/{}",
                start.first_generation + 1,
                start.generations
            ));
        bar.enable_steady_tick(Duration::from_millis(500));
        self.bar = Some(bar);
    }

    fn on_evaluation(&mut self, _progress: &EvaluationProgress) {
        if let Some(bar) = &self.bar {
            bar.inc(1);
        }
    }

    fn on_generation(&mut self, report: &GenerationReport) {
        if let Some(bar) = &self.bar {
            // The generation now in flight, and the best so far.
            bar.set_message(format!(
                "gen {}/{} best {:.3}",
                (report.generation + 2).min(report.generations),
                report.generations,
                Readable(report.best_so_far.fitness)
            ));
            bar.set_length(
                bar.position()
                    .saturating_add(remaining_evaluations(report, self.per_population)),
            );
        }
    }

    fn on_event(&mut self, event: &RunEvent) {
        match &self.bar {
            Some(bar) => bar.println(event.to_string()),
            None => eprintln!("{event}"),
        }
    }

    fn on_finish(&mut self, _outcome: &RunOutcome) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

/// One line per generation and per event, for logs.
#[derive(Default)]
struct PlainProgress {
    per_population: usize,
    first_generation: usize,
}

impl EvolutionObserver for PlainProgress {
    fn on_start(&mut self, start: &RunStart) {
        self.per_population = start.evaluations_per_population;
        self.first_generation = start.first_generation;
        eprintln!(
            "evolving {} of {} populations x {} generations x {} evaluations on {} threads into {}",
            start.populations.len(),
            start.population_count,
            start.generations,
            start.evaluations_per_population,
            start.threads,
            start.out_dir.display()
        );
    }

    fn on_generation(&mut self, report: &GenerationReport) {
        let seconds = report.session_elapsed.as_secs_f64();
        let rate = report.session_evaluations as f64 / seconds.max(1e-9);
        let eta = remaining_evaluations(report, self.per_population) as f64 / rate.max(1e-9);
        eprintln!(
            "{}; {} evals in {:.1} s, {:.1} evals/s, ETA {:.0} s",
            generation_message(report),
            report.evaluations,
            report.elapsed.as_secs_f64(),
            rate,
            eta
        );
    }

    fn on_event(&mut self, event: &RunEvent) {
        eprintln!("{event}");
    }
}

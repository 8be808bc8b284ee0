//! The command line's tests (package `spikewalk`): every subcommand run as a user runs it,
//! its refusals and messages, signals, figures, and the documents the code cites.

mod support;

mod docs_references;
mod episode_physics;
mod evolve_cli;
mod evolve_tasks;
mod full_disk;
mod lesion_cli;
mod lesion_viz;
mod limits;
mod messages;
mod optim_cli;
mod plot_cli;
mod plot_figures;
mod stop_signals;
mod study_cli;
mod trace;
mod viz_evolve;

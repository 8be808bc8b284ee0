//! The engine's tests (crate `spikewalk-engine`): controllers, episodes, evaluation,
//! optimizers, evolution runs, lesion studies, studies, parsers, and two results pinned to
//! the bit.

mod support;

mod control_config;
mod control_episode;
mod control_episode_alloc;
mod control_genome;
mod control_sine;
mod control_snn;
mod control_telemetry;
mod evaluate_lockstep;
mod evogym_tasks;
mod evolve_driver;
mod evolve_integrity;
mod evolve_pruning;
mod lesion_controls;
mod lesion_measures;
mod lesion_output;
mod lesion_silence;
mod optim_acceptance;
mod optim_bounds;
mod optim_cma;
mod optim_ipop;
mod optim_rmhc;
mod optim_sep_cma;
mod optim_state;
mod parser_fuzz;
mod pinned_results;
mod python_random;
mod run_files_fuzz;
mod runs_damage;
mod study;
mod task_runs;

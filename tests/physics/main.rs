//! The physics' tests (crate `spikewalk-physics`): worlds built and stepped exactly as EvoGym
//! builds and steps them, checked against data measured with EvoGym in `tests/reference/`.

mod support;

mod api;
mod bare_ground;
mod batch;
mod container_order;
mod reference;
mod restore;
mod task_worlds;
mod world_validation;

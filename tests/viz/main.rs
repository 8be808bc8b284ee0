//! The recording tests (crate `spikewalk-viz`): what replays and runs send to Rerun and what
//! the written `.rrd` files hold.

mod support;

mod alloc;
mod any_robot;
mod frames;
mod recording;
mod rrd;

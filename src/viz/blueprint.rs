//! The default layout a user sees on opening a recording (spec §3), built in Rust.

use rerun::blueprint::{
    Blueprint, ContainerLike, Grid, Horizontal, Spatial2DView, Tabs, TextLogView, TimePanel,
    TimeSeriesView, Vertical,
};

use super::paths::{self, ReplayPaths};

/// The default blueprint for a recording holding `replays` (prefixes, oldest first) and,
/// when `evolution` is set, the fitness plots of an evolution run.
///
/// Left (3 parts of 5): one robot view per replay, all on the shared `step` cursor, so
/// generations move side by side. Right: the newest replay's network on top (spikes,
/// membranes and inputs; one tab per replay, newest first so it is the one shown), its
/// actuator lengths, the fitness plot and the event log. The time panel selects `step`
/// when there is a replay, `generation` otherwise.
pub fn blueprint(replays: &[String], evolution: bool) -> Blueprint {
    let replay_paths: Vec<ReplayPaths> = replays.iter().map(|r| ReplayPaths::new(r)).collect();

    let mut right: Vec<ContainerLike> = Vec::new();
    let mut right_shares: Vec<f32> = Vec::new();
    if let Some(newest) = replay_paths.last() {
        let tabs: Vec<ContainerLike> = replay_paths
            .iter()
            .rev()
            .map(|r| network_tab(r).into())
            .collect();
        right.push(Tabs::new(tabs).with_name("network").into());
        right_shares.push(3.0);
        let short = paths::replay_short_name(&newest.prefix);
        right.push(
            TimeSeriesView::new(format!("actuators {short}"))
                .with_origin(newest.actuators_root())
                .into(),
        );
        right_shares.push(1.5);
    }
    if evolution || !replay_paths.is_empty() {
        let mut contents = Vec::new();
        if evolution {
            contents.push(format!("/{}/**", paths::FITNESS));
        }
        contents.extend(replay_paths.iter().map(|r| format!("/{}", r.fitness)));
        right.push(
            TimeSeriesView::new("fitness")
                .with_origin("/")
                .with_contents(contents)
                .into(),
        );
        right_shares.push(1.0);
    }
    right.push(TextLogView::new("events").with_origin(paths::EVENTS).into());
    right_shares.push(1.0);
    let right = Vertical::new(right).with_row_shares(right_shares);

    let root: ContainerLike = if replay_paths.is_empty() {
        right.into()
    } else {
        let robots: Vec<ContainerLike> =
            replay_paths.iter().map(|r| robot_view(r).into()).collect();
        let left: ContainerLike = match robots.len() {
            1 => robots.into_iter().next().expect("one view"),
            2..=3 => Vertical::new(robots).into(),
            _ => Grid::new(robots).with_grid_columns(2).into(),
        };
        Horizontal::new([left, right.into()])
            .with_column_shares([3.0, 2.0])
            .into()
    };

    let timeline = if replay_paths.is_empty() {
        paths::GENERATION
    } else {
        paths::STEP
    };
    Blueprint::new(root).with_time_panel(TimePanel::new().with_timeline(timeline))
}

/// The robot of one replay with its ground line.
fn robot_view(replay: &ReplayPaths) -> Spatial2DView {
    Spatial2DView::new(paths::replay_title(&replay.prefix))
        .with_origin(replay.prefix.as_str())
        .with_contents(["$origin/robot/**", "$origin/ground"])
}

/// One replay's network: the spike raster, the membrane levels and the inputs.
fn network_tab(replay: &ReplayPaths) -> Vertical {
    let short = paths::replay_short_name(&replay.prefix);
    Vertical::new([
        TimeSeriesView::new(format!("spikes {short}"))
            .with_origin(replay.snn_root())
            .into(),
        TimeSeriesView::new(format!("membrane {short}"))
            .with_origin(replay.membrane_root())
            .into(),
        TimeSeriesView::new(format!("inputs {short}"))
            .with_origin(replay.inputs_root())
            .into(),
    ])
    .with_name(short)
    .with_row_shares([2.0, 1.0, 1.0])
}

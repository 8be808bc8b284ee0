//! The default layout a user sees on opening a recording (docs/recording.md §3), built in
//! Rust.

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Grid, Horizontal, SelectionPanel, Spatial2DView,
    Tabs, TensorView, TextDocumentView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

use super::paths::{self, ReplayPaths};

/// The default blueprint for a recording holding `replays` (prefixes, oldest first) and,
/// when `evolution` is set, the fitness plots of an evolution run.
///
/// Left (3 parts of 5): one robot view per replay (alone, stacked for 2–3, a 2-column grid
/// from 4), all on the shared `step` cursor, so generations move side by side. Right: tabs
/// with the spike raster, membranes and inputs of every replay (newest first, its raster
/// shown), the newest replay's actuator lengths, the fitness plot (evolution per
/// generation, each replay's fitness so far per step) and the event log. The time panel
/// selects `step` when there is a replay, `generation` otherwise; side panels start
/// collapsed.
pub fn blueprint(replays: &[String], evolution: bool) -> Blueprint {
    blueprint_with_matrices(replays, evolution, &[])
}

/// [`blueprint()`] plus, when `matrices` (names, see [`paths::matrix`]) is not empty, a
/// `matrices` tab group at the bottom right: per matrix its colour-mapped tensor (rows and
/// columns named by the dimension names) beside its table of labels and values. From 7
/// replays on (a lesion study's intact run and one per actuator) the robot views form a
/// 3-column grid.
pub fn blueprint_with_matrices(
    replays: &[String],
    evolution: bool,
    matrices: &[String],
) -> Blueprint {
    let replay_paths: Vec<ReplayPaths> = replays.iter().map(|r| ReplayPaths::new(r)).collect();

    // With matrices (a lesion study) they take the bottom right and the robot grid gives
    // up some width; the newest replay's actuators and the events become network tabs.
    let with_matrices = !matrices.is_empty();
    let mut right: Vec<ContainerLike> = Vec::new();
    let mut right_shares: Vec<f32> = Vec::new();
    let mut events = Some(TextLogView::new("events").with_origin(paths::EVENTS));
    if let Some(newest) = replay_paths.last() {
        // One tab per view, newest replay first; its raster is the tab shown.
        let mut tabs: Vec<ContainerLike> = Vec::new();
        let mut active = None;
        for replay in replay_paths.iter().rev() {
            for view in network_views(replay) {
                let view: ContainerLike = view.into();
                if let (None, ContainerLike::View(v)) = (&active, &view) {
                    active = Some(v.blueprint_path().to_string());
                }
                tabs.push(view);
            }
        }
        let short = paths::replay_short_name(&newest.prefix);
        let mut actuators = Some(
            TimeSeriesView::new(format!("actuators {short}")).with_origin(newest.actuators_root()),
        );
        if with_matrices {
            tabs.extend(actuators.take().map(ContainerLike::from));
            tabs.extend(events.take().map(ContainerLike::from));
        }
        let mut network = Tabs::new(tabs).with_name("network");
        if let Some(active) = active {
            network = network.with_active_tab(active);
        }
        right.push(network.into());
        right_shares.push(3.0);
        if let Some(actuators) = actuators {
            right.push(actuators.into());
            right_shares.push(2.0);
        }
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
        right_shares.push(match (replay_paths.is_empty(), with_matrices) {
            (true, _) => 2.0,
            (false, true) => 2.0,
            (false, false) => 1.0,
        });
    }
    if with_matrices {
        let tabs: Vec<ContainerLike> = matrices
            .iter()
            .map(|name| matrix_views(name).into())
            .collect();
        right.push(Tabs::new(tabs).with_name("matrices").into());
        right_shares.push(6.0);
    }
    if let Some(events) = events {
        right.push(events.into());
        // Events sit on the generation timeline, so they are empty while `step` is shown.
        right_shares.push(if replay_paths.is_empty() { 1.0 } else { 0.7 });
    }
    let right = Vertical::new(right).with_row_shares(right_shares);

    let root: ContainerLike = if replay_paths.is_empty() {
        right.into()
    } else {
        let robots: Vec<ContainerLike> =
            replay_paths.iter().map(|r| robot_view(r).into()).collect();
        let left: ContainerLike = match robots.len() {
            1 => robots.into_iter().next().expect("one view"),
            2..=3 => Vertical::new(robots).into(),
            4..=6 => Grid::new(robots).with_grid_columns(2).into(),
            _ => Grid::new(robots).with_grid_columns(3).into(),
        };
        Horizontal::new([left, right.into()])
            .with_column_shares(if with_matrices {
                [5.0, 6.0]
            } else {
                [3.0, 2.0]
            })
            .into()
    };

    let timeline = if replay_paths.is_empty() {
        paths::GENERATION
    } else {
        paths::STEP
    };
    // Side panels collapsed: the views get the whole window; one click opens them.
    Blueprint::new(root)
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
        .with_time_panel(
            TimePanel::new()
                .with_timeline(timeline)
                .with_state(PanelState::Collapsed),
        )
}

/// The robot of one replay with its ground line.
fn robot_view(replay: &ReplayPaths) -> Spatial2DView {
    Spatial2DView::new(paths::replay_title(&replay.prefix))
        .with_origin(replay.prefix.as_str())
        .with_contents(["$origin/robot/**", "$origin/ground"])
}

/// One matrix: its tensor beside its table.
fn matrix_views(name: &str) -> Horizontal {
    Horizontal::new([
        ContainerLike::from(TensorView::new(name).with_origin(paths::matrix(name))),
        TextDocumentView::new(format!("{name} values"))
            .with_origin(paths::matrix_table(name))
            .into(),
    ])
    .with_column_shares([2.0, 3.0])
    .with_name(name)
}

/// One replay's network views: the spike raster, the membrane levels and the inputs.
fn network_views(replay: &ReplayPaths) -> [TimeSeriesView; 3] {
    let short = paths::replay_short_name(&replay.prefix);
    [
        TimeSeriesView::new(format!("spikes {short}")).with_origin(replay.snn_root()),
        TimeSeriesView::new(format!("membrane {short}")).with_origin(replay.membrane_root()),
        TimeSeriesView::new(format!("inputs {short}")).with_origin(replay.inputs_root()),
    ]
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use rerun::blueprint::BlueprintActivation;
    use rerun::external::arrow::array::{Array as _, StringArray};
    use rerun::log::{Chunk, LogMsg};

    use super::*;

    /// `(entity path, value)` of every text `component` row of the blueprint store.
    fn texts(bp: &Blueprint, component: &'static str) -> Vec<(String, String)> {
        let (rec, storage) = rerun::RecordingStreamBuilder::new(paths::APP_ID)
            .enabled(true)
            .memory()
            .unwrap();
        bp.send(&rec, BlueprintActivation::default()).unwrap();
        let mut out = Vec::new();
        for msg in storage.take() {
            let LogMsg::ArrowMsg(store, arrow) = msg else {
                continue;
            };
            if store.kind() != rerun::StoreKind::Blueprint {
                continue;
            }
            let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
            if let Some(values) = chunk.raw_component_array(component.into()) {
                let values = values.as_any().downcast_ref::<StringArray>().unwrap();
                for i in 0..values.len() {
                    out.push((chunk.entity_path().to_string(), values.value(i).to_owned()));
                }
            }
        }
        out
    }

    fn view_names(bp: &Blueprint) -> BTreeSet<String> {
        texts(bp, "ViewBlueprint:display_name")
            .into_iter()
            .map(|(_, name)| name)
            .collect()
    }

    #[test]
    fn two_replays_get_a_robot_view_each_and_their_network_tabs_newest_first() {
        let replays = [
            paths::replay_of_generation(7),
            paths::replay_of_generation(9),
        ];
        let bp = blueprint(&replays, true);
        let expected: BTreeSet<String> = [
            "gen 007 (best)",
            "gen 009 (best)",
            "spikes gen009",
            "membrane gen009",
            "inputs gen009",
            "spikes gen007",
            "membrane gen007",
            "inputs gen007",
            "actuators gen009",
            "fitness",
            "events",
        ]
        .map(str::to_owned)
        .into();
        assert_eq!(view_names(&bp), expected);
        let origins: BTreeSet<String> = texts(&bp, "ViewBlueprint:space_origin")
            .into_iter()
            .map(|(_, origin)| origin)
            .collect();
        assert!(origins.contains("/replay/gen009/snn"), "{origins:?}");
        assert!(origins.contains("/replay/gen007"), "{origins:?}");
        let spikes_view = texts(&bp, "ViewBlueprint:display_name")
            .into_iter()
            .find(|(_, name)| name == "spikes gen009")
            .map(|(path, _)| path)
            .unwrap();
        let active = texts(&bp, "ContainerBlueprint:active_tab");
        assert_eq!(active.len(), 1);
        assert_eq!(
            format!("/{}", active[0].1.trim_start_matches('/')),
            spikes_view
        );
        let timeline = texts(&bp, "TimePanelBlueprint:timeline");
        assert_eq!(timeline.len(), 1);
        assert_eq!(timeline[0].1, "step");
    }

    #[test]
    fn matrices_get_a_tensor_and_a_table_each_beside_nine_robot_views() {
        let mut replays = vec![paths::replay_of_file(paths::INTACT)];
        replays.extend((0..8).map(|i| paths::replay_of_lesion(&format!("a{i}"))));
        let matrices = ["input_mad".to_owned(), "transfer_entropy".to_owned()];
        let bp = blueprint_with_matrices(&replays, false, &matrices);
        let names = view_names(&bp);
        for name in [
            "input_mad",
            "input_mad values",
            "transfer_entropy",
            "transfer_entropy values",
            "intact",
            "a0 silenced",
            "a7 silenced",
        ] {
            assert!(names.contains(name), "{name} missing from {names:?}");
        }
        let origins: BTreeSet<String> = texts(&bp, "ViewBlueprint:space_origin")
            .into_iter()
            .map(|(_, origin)| origin)
            .collect();
        assert!(origins.contains("/matrices/input_mad"), "{origins:?}");
        assert!(origins.contains("/matrices/input_mad/table"), "{origins:?}");
        let classes: Vec<String> = texts(&bp, "ViewBlueprint:class_identifier")
            .into_iter()
            .map(|(_, class)| class)
            .collect();
        assert_eq!(classes.iter().filter(|c| *c == "Tensor").count(), 2);
        assert_eq!(classes.iter().filter(|c| *c == "TextDocument").count(), 2);
    }

    #[test]
    fn an_evolution_without_replays_shows_fitness_and_events_on_the_generation_timeline() {
        let bp = blueprint(&[], true);
        let expected: BTreeSet<String> = ["fitness", "events"].map(str::to_owned).into();
        assert_eq!(view_names(&bp), expected);
        assert_eq!(texts(&bp, "TimePanelBlueprint:timeline")[0].1, "generation");
    }

    #[test]
    fn a_replay_without_evolution_still_plots_its_fitness_so_far() {
        let bp = blueprint(&[paths::replay_of_file("genome")], false);
        let names = view_names(&bp);
        assert!(names.contains("genome"), "{names:?}");
        assert!(names.contains("fitness"), "{names:?}");
        assert!(names.contains("spikes genome"), "{names:?}");
    }
}

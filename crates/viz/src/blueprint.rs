//! The default layout a user sees on opening a recording (docs/recording.md §3), built in Rust.
//!
//! Replays are drawn in 3D views looking straight at the plane from a camera that follows
//! each robot; the SDK's blueprint builder cannot set a 3D view's eye, background or grid,
//! so [`Layout`] keeps those view properties beside the blueprint and [`send_blueprint`]
//! adds them to the blueprint's messages.

use rerun::blueprint::components::{BackgroundKind, Eye3DKind, LoopMode, PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Grid, Horizontal,
    SelectionPanel, Spatial3DView, Tabs, TensorView, TextDocumentView, TextLogView, TimePanel,
    TimeSeriesView, Vertical,
};
use rerun::external::re_log_types::{BlueprintActivationCommand, EntityPath, LogMsg};
use rerun::{AsComponents, RecordingStream, RecordingStreamBuilder, SerializedComponentBatch};

use super::colors;
use super::look::Look;
use super::paths::{self, ReplayPaths};
use super::VizError;

/// Frames per second a replay plays at on opening: 1000 steps (3 s of simulated time) in
/// 10 s, slow enough to follow a gait.
const PLAY_FPS: f64 = 100.0;

/// The name of the material legend's view.
pub const LEGEND_VIEW: &str = "materials";

/// Column shares of the robot views and the legend: wide enough for "horizontal actuator"
/// when the robots have 5/11 of a 1280-pixel window (a lesion study).
const LEGEND_SHARES: [f32; 2] = [3.0, 1.0];

/// A blueprint and the view properties its builder cannot express.
pub struct Layout {
    /// The containers, views and panels.
    pub blueprint: Blueprint,
    /// `(view property path, archetype)`: the 3D views' eyes, backgrounds, grids.
    properties: Vec<(EntityPath, Vec<SerializedComponentBatch>)>,
}

impl Layout {
    /// The view property entities, for tests: `view/<id>/EyeControls3D` and friends.
    pub fn property_paths(&self) -> Vec<String> {
        self.properties.iter().map(|(p, _)| p.to_string()).collect()
    }
}

/// Sends `layout` to `rec` as a blueprint with `activation`: the blueprint's own messages
/// with the view properties added before its activation.
pub fn send_blueprint(
    rec: &RecordingStream,
    layout: Layout,
    activation: BlueprintActivation,
) -> Result<(), VizError> {
    let (messages, command) = blueprint_messages(&layout, activation)?;
    rec.send_blueprint(messages, command);
    Ok(())
}

/// The messages of `layout`'s blueprint store and the command that activates it.
pub fn blueprint_messages(
    layout: &Layout,
    activation: BlueprintActivation,
) -> Result<(Vec<LogMsg>, BlueprintActivationCommand), VizError> {
    // The builder sends into a recording; a memory one hands its messages back.
    let (capture, storage) = RecordingStreamBuilder::new(paths::APP_ID)
        .enabled(true)
        .memory()?;
    layout.blueprint.send(&capture, activation)?;
    capture
        .flush_blocking()
        .map_err(|e| VizError::Flush(e.to_string()))?;
    let mut messages = Vec::new();
    let mut command = None;
    for msg in storage.take() {
        match msg {
            LogMsg::BlueprintActivationCommand(c) => command = Some(c),
            msg if msg.store_id().is_blueprint() => messages.push(msg),
            _ => {}
        }
    }
    let command = command.ok_or_else(|| VizError::Flush("no blueprint was built".into()))?;
    // The properties go into the same blueprint store, on its `blueprint` timeline.
    let (props, prop_storage) = RecordingStreamBuilder::new(paths::APP_ID)
        .enabled(true)
        .blueprint()
        .memory()?;
    props.set_time_sequence("blueprint", 0);
    for (path, batches) in &layout.properties {
        props.log_serialized_batches(path.clone(), false, batches.iter().cloned())?;
    }
    props
        .flush_blocking()
        .map_err(|e| VizError::Flush(e.to_string()))?;
    for msg in prop_storage.take() {
        if let LogMsg::ArrowMsg(_, arrow) = msg {
            messages.push(LogMsg::ArrowMsg(command.blueprint_id.clone(), arrow));
        }
    }
    Ok((messages, command))
}

/// The default layout for a recording holding `replays` (prefixes, oldest first) and,
/// when `evolution` is set, the dashboard of an evolution run.
///
/// A replay recording: left, the robots (one view each, stacked, in a grid from 4) above
/// the newest replay's actuator lengths; right, tabs with the spike raster, membranes and
/// inputs of every replay (newest first, its raster shown), the fitness so far and the
/// event log. It opens playing on the `step` timeline.
///
/// An evolution recording: left, the dashboard (best so far and the band of the
/// populations' best fitness: min, quartiles, max; below it CMA-ES's sigma), with every
/// population's own series in a second tab; right, the replays of the best genome and
/// their network views, and the events. It opens on the `generation` timeline.
pub fn blueprint(replays: &[String], evolution: bool, look: &Look) -> Layout {
    blueprint_with_matrices(replays, evolution, &[], look)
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
    look: &Look,
) -> Layout {
    let replay_paths: Vec<ReplayPaths> = replays.iter().map(|r| ReplayPaths::roots(r)).collect();
    let mut properties = Vec::new();
    let robots = robot_views(&replay_paths, look, &mut properties);
    let newest = replay_paths.last();
    let with_matrices = !matrices.is_empty();

    let network = newest.map(|_| network_tabs(&replay_paths));
    let actuators = newest.map(|newest| {
        let short = paths::replay_short_name(&newest.prefix);
        TimeSeriesView::new(format!("actuators {short}")).with_origin(newest.actuators_root())
    });
    let events = TextLogView::new("events").with_origin(paths::EVENTS);
    let replay_fitness = (!replay_paths.is_empty()).then(|| {
        TimeSeriesView::new("fitness so far")
            .with_origin("/")
            .with_contents(replay_paths.iter().map(|r| format!("/{}", r.fitness)))
    });

    let root: ContainerLike = if evolution {
        let dashboard = dashboard();
        match robots {
            None => Horizontal::new([dashboard, events.into()])
                .with_column_shares([3.0, 1.0])
                .into(),
            Some(robots) => {
                let mut details: Vec<ContainerLike> = Vec::new();
                if let Some(ContainerLike::Tabs(tabs)) = network.map(ContainerLike::from) {
                    details.push(tabs.into());
                }
                details.extend(actuators.map(ContainerLike::from));
                details.extend(replay_fitness.map(ContainerLike::from));
                // The dashboard opens on `generation`, where the events are what this
                // corner has to show; the replay's plots are a tab away.
                let events: ContainerLike = events.into();
                let active = match &events {
                    ContainerLike::View(v) => Some(v.blueprint_path().to_string()),
                    _ => None,
                };
                details.push(events);
                let mut details_tabs = Tabs::new(details);
                if let Some(active) = active {
                    details_tabs = details_tabs.with_active_tab(active);
                }
                let right =
                    Vertical::new([robots, details_tabs.into()]).with_row_shares([3.0, 2.0]);
                Horizontal::new([dashboard, right.into()])
                    .with_column_shares([1.0, 1.0])
                    .into()
            }
        }
    } else if with_matrices {
        let mut tabs: Vec<ContainerLike> = network.into_iter().map(ContainerLike::from).collect();
        tabs.extend(actuators.map(ContainerLike::from));
        tabs.push(events.into());
        let matrix_tabs: Vec<ContainerLike> = matrices
            .iter()
            .map(|name| matrix_views(name).into())
            .collect();
        let mut right: Vec<ContainerLike> = vec![Tabs::new(tabs).with_name("network").into()];
        right.extend(replay_fitness.map(ContainerLike::from));
        right.push(Tabs::new(matrix_tabs).with_name("matrices").into());
        let right = Vertical::new(right).with_row_shares([3.0, 2.0, 6.0]);
        let left = robots.unwrap_or_else(|| Vertical::new([]).into());
        Horizontal::new([left, right.into()])
            .with_column_shares([5.0, 6.0])
            .into()
    } else {
        let mut right: Vec<ContainerLike> = network.into_iter().map(ContainerLike::from).collect();
        right.extend(replay_fitness.map(ContainerLike::from));
        right.push(events.into());
        let shares = if right.len() == 3 {
            vec![3.0, 2.0, 1.0]
        } else {
            vec![1.0]
        };
        let right = Vertical::new(right).with_row_shares(shares);
        match robots {
            None => right.into(),
            Some(robots) => {
                // One robot gets a view about twice as wide as tall; several share more height.
                let robot_share = if replay_paths.len() == 1 { 3.0 } else { 4.0 };
                let mut left = vec![robots];
                left.extend(actuators.map(ContainerLike::from));
                let left = Vertical::new(left).with_row_shares([robot_share, 1.5]);
                Horizontal::new([left.into(), right.into()])
                    .with_column_shares([3.0, 2.0])
                    .into()
            }
        }
    };

    let playing = !replay_paths.is_empty() && !evolution;
    let timeline = if playing {
        paths::STEP
    } else {
        paths::GENERATION
    };
    let mut time_panel = TimePanel::new()
        .with_timeline(timeline)
        .with_state(PanelState::Collapsed);
    if playing {
        time_panel = time_panel
            .with_play_state(PlayState::Playing)
            .with_loop_mode(LoopMode::All)
            .with_fps(PLAY_FPS);
    }
    // Side panels collapsed: the views get the whole window; one click opens them.
    let blueprint = Blueprint::new(root)
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
        .with_time_panel(time_panel);
    Layout {
        blueprint,
        properties,
    }
}

/// The robots: one 3D view per replay, stacked (a grid from 4 replays on), all at the
/// look's scale, so that robots side by side compare as distances; to their right the
/// material legend in a view of its own, the same for every number of replays
/// (docs/recording.md §3).
fn robot_views(
    replays: &[ReplayPaths],
    look: &Look,
    properties: &mut Vec<(EntityPath, Vec<SerializedComponentBatch>)>,
) -> Option<ContainerLike> {
    let views: Vec<ContainerLike> = replays
        .iter()
        .map(|replay| with_eye(robot_view(replay).into(), look, properties))
        .collect();
    let robots = match views.len() {
        0 => return None,
        1 => views.into_iter().next().expect("one view"),
        2..=3 => Vertical::new(views).into(),
        4..=6 => Grid::new(views).with_grid_columns(2).into(),
        _ => Grid::new(views).with_grid_columns(3).into(),
    };
    let legend = Spatial3DView::new(LEGEND_VIEW)
        .with_origin(paths::LEGEND)
        .with_contents([format!("/{}/**", paths::LEGEND)]);
    let legend = with_eye(legend.into(), look, properties);
    Some(
        Horizontal::new([robots, legend])
            .with_column_shares(LEGEND_SHARES)
            .into(),
    )
}

/// `view` with its eye, background and grid (see [`robot_view_properties`]) added to
/// `properties`.
fn with_eye(
    view: ContainerLike,
    look: &Look,
    properties: &mut Vec<(EntityPath, Vec<SerializedComponentBatch>)>,
) -> ContainerLike {
    if let ContainerLike::View(v) = &view {
        properties.extend(robot_view_properties(&v.blueprint_path(), look));
    }
    view
}

/// The robot of one replay: its body and the world, seen from its camera.
fn robot_view(replay: &ReplayPaths) -> Spatial3DView {
    Spatial3DView::new(paths::replay_title(&replay.prefix))
        .with_origin(replay.camera.as_str())
        .with_contents([
            format!("/{}/**", paths::TERRAIN),
            format!("/{}/**", paths::MARKS),
            format!("/{}/robot/**", replay.prefix),
        ])
}

/// A robot view's eye (straight at the plane from the camera entity, at the look's
/// distance), its background and no grid or axes.
fn robot_view_properties(
    view: &EntityPath,
    look: &Look,
) -> Vec<(EntityPath, Vec<SerializedComponentBatch>)> {
    use rerun::external::re_sdk_types::blueprint::archetypes::{
        Background, EyeControls3D, LineGrid3D, SpatialInformation,
    };
    let [r, g, b] = colors::BACKGROUND;
    let property = |name: &str, archetype: &dyn AsComponents| {
        (
            view.join(&EntityPath::from_single_string(name)),
            archetype.as_serialized_batches(),
        )
    };
    vec![
        property(
            "EyeControls3D",
            &EyeControls3D::new()
                .with_kind(Eye3DKind::Orbital)
                .with_position([0.0, 0.0, look.eye_distance()])
                .with_look_target([0.0, 0.0, 0.0])
                .with_eye_up([0.0, 1.0, 0.0]),
        ),
        property(
            "Background",
            &Background::new(BackgroundKind::SolidColor)
                .with_color(rerun::Color::from_rgb(r, g, b)),
        ),
        property("LineGrid3D", &LineGrid3D::new().with_visible(false)),
        property(
            "SpatialInformation",
            &SpatialInformation::update_fields()
                .with_show_axes(false)
                .with_show_bounding_box(false),
        ),
    ]
}

/// The evolution dashboard: the fitness summary over sigma, and every population's own
/// series in a second tab (the summary shown).
fn dashboard() -> ContainerLike {
    let fitness =
        TimeSeriesView::new("fitness: best so far, populations' best (min, quartiles, max)")
            .with_origin(format!("/{}", paths::FITNESS))
            .with_contents([
                format!("/{}", paths::BEST_SO_FAR),
                format!("/{}/**", paths::BAND_ROOT),
            ]);
    let sigma = TimeSeriesView::new("sigma (min, median, max over populations)")
        .with_origin(format!("/{}", paths::SIGMA))
        .with_contents([format!("/{}/**", paths::SIGMA_BAND_ROOT)]);
    let summary: ContainerLike = Vertical::new([fitness.into(), sigma.into()])
        .with_row_shares([3.0, 2.0])
        .with_name("summary")
        .into();
    let per_population_fitness = TimeSeriesView::new("fitness per population")
        .with_origin(format!("/{}", paths::FITNESS))
        .with_contents([
            "$origin/**".to_owned(),
            format!("- /{}", paths::BEST_SO_FAR),
            format!("- /{}/**", paths::BAND_ROOT),
        ]);
    let per_population_sigma = TimeSeriesView::new("sigma per population")
        .with_origin(format!("/{}", paths::SIGMA))
        .with_contents([
            "$origin/**".to_owned(),
            format!("- /{}/**", paths::SIGMA_BAND_ROOT),
        ]);
    let per_population: ContainerLike =
        Vertical::new([per_population_fitness.into(), per_population_sigma.into()])
            .with_row_shares([3.0, 2.0])
            .with_name("per population")
            .into();
    // The first tab, the summary, is the one shown.
    Tabs::new([summary, per_population])
        .with_name("evolution")
        .into()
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

/// Every replay's network views in tabs, newest replay first; its raster is the tab shown.
fn network_tabs(replays: &[ReplayPaths]) -> Tabs {
    let mut tabs: Vec<ContainerLike> = Vec::new();
    let mut active = None;
    for replay in replays.iter().rev() {
        for view in network_views(replay) {
            let view: ContainerLike = view.into();
            if let (None, ContainerLike::View(v)) = (&active, &view) {
                active = Some(v.blueprint_path().to_string());
            }
            tabs.push(view);
        }
    }
    let mut network = Tabs::new(tabs).with_name("network");
    if let Some(active) = active {
        network = network.with_active_tab(active);
    }
    network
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

    use rerun::external::arrow::array::{Array as _, StringArray};
    use rerun::log::Chunk;

    use super::*;

    /// The blueprint store's chunks, view properties included.
    fn chunks(layout: &Layout) -> Vec<Chunk> {
        let (messages, _) = blueprint_messages(layout, BlueprintActivation::default()).unwrap();
        messages
            .iter()
            .filter_map(|msg| match msg {
                LogMsg::ArrowMsg(_, arrow) => Some(Chunk::from_arrow_msg(arrow).unwrap()),
                _ => None,
            })
            .collect()
    }

    /// `(entity path, value)` of every text `component` row of the blueprint store.
    fn texts(layout: &Layout, component: &'static str) -> Vec<(String, String)> {
        let mut out = Vec::new();
        for chunk in chunks(layout) {
            if let Some(values) = chunk.raw_component_array(component.into()) {
                if let Some(values) = values.as_any().downcast_ref::<StringArray>() {
                    for i in 0..values.len() {
                        out.push((chunk.entity_path().to_string(), values.value(i).to_owned()));
                    }
                }
            }
        }
        out
    }

    fn view_names(layout: &Layout) -> BTreeSet<String> {
        texts(layout, "ViewBlueprint:display_name")
            .into_iter()
            .map(|(_, name)| name)
            .collect()
    }

    /// The view named `name`: its blueprint path.
    fn view_path(layout: &Layout, name: &str) -> String {
        texts(layout, "ViewBlueprint:display_name")
            .into_iter()
            .find(|(_, n)| n == name)
            .map(|(path, _)| path)
            .unwrap_or_else(|| panic!("no view {name}"))
    }

    /// The contents queries of the view named `name`.
    fn contents(layout: &Layout, name: &str) -> Vec<String> {
        let path = format!("{}/ViewContents", view_path(layout, name));
        texts(layout, "ViewContents:query")
            .into_iter()
            .filter(|(p, _)| *p == path)
            .map(|(_, q)| q)
            .collect()
    }

    const FITNESS: &str = "fitness: best so far, populations' best (min, quartiles, max)";
    const SIGMA: &str = "sigma (min, median, max over populations)";

    #[test]
    fn two_replays_get_a_robot_view_each_and_their_network_tabs_newest_first() {
        let replays = [
            paths::replay_of_generation(7),
            paths::replay_of_generation(9),
        ];
        let layout = blueprint(&replays, false, &Look::default());
        let expected: BTreeSet<String> = [
            "best of gen 007",
            "best of gen 009",
            "spikes gen009",
            "membrane gen009",
            "inputs gen009",
            "spikes gen007",
            "membrane gen007",
            "inputs gen007",
            "actuators gen009",
            "fitness so far",
            "events",
            LEGEND_VIEW,
        ]
        .map(str::to_owned)
        .into();
        assert_eq!(view_names(&layout), expected);
        let origins: BTreeSet<String> = texts(&layout, "ViewBlueprint:space_origin")
            .into_iter()
            .map(|(_, origin)| origin)
            .collect();
        assert!(origins.contains("/replay/gen009/snn"), "{origins:?}");
        assert!(origins.contains("/replay/gen007/camera"), "{origins:?}");
        let spikes_view = view_path(&layout, "spikes gen009");
        let active = texts(&layout, "ContainerBlueprint:active_tab");
        assert_eq!(active.len(), 1);
        assert_eq!(
            format!("/{}", active[0].1.trim_start_matches('/')),
            spikes_view
        );
        let timeline = texts(&layout, "TimePanelBlueprint:timeline");
        assert_eq!(timeline.len(), 1);
        assert_eq!(timeline[0].1, "step");
    }

    #[test]
    fn robot_views_look_at_the_plane_from_their_camera_and_the_legend_has_a_view_of_its_own() {
        let replays = [
            paths::replay_of_generation(0),
            paths::replay_of_file("best"),
        ];
        let look = Look {
            view_width: 30.0,
            ..Look::default()
        };
        let layout = blueprint(&replays, false, &look);
        let first = contents(&layout, "best of gen 000");
        assert!(first.contains(&"/world/terrain/**".to_owned()), "{first:?}");
        assert!(first.contains(&"/world/marks/**".to_owned()), "{first:?}");
        assert!(first.contains(&"/replay/gen000/robot/**".to_owned()));
        let second = contents(&layout, "best");
        assert!(second.contains(&"/replay/best/robot/**".to_owned()));
        for view in [&first, &second] {
            assert!(!view.iter().any(|q| q.contains("legend")), "{view:?}");
        }
        assert_eq!(contents(&layout, LEGEND_VIEW), ["/legend/**".to_owned()]);
        // Each robot view and the legend's have their eye, background, grid and axes set.
        let properties = layout.property_paths();
        for name in ["best of gen 000", "best", LEGEND_VIEW] {
            let view = view_path(&layout, name);
            for property in [
                "EyeControls3D",
                "Background",
                "LineGrid3D",
                "SpatialInformation",
            ] {
                let path = format!("{view}/{property}");
                assert!(properties.contains(&path), "{path} in {properties:?}");
            }
        }
        // The eye stands straight in front of the camera at the look's distance.
        let eye = chunks(&layout)
            .into_iter()
            .find(|c| c.entity_path().to_string().ends_with("EyeControls3D"))
            .unwrap();
        let position = eye
            .iter_component::<rerun::components::Position3D>(
                rerun::external::re_sdk_types::blueprint::archetypes::EyeControls3D::descriptor_position()
                    .component,
            )
            .next()
            .unwrap()[0];
        assert_eq!([position.x(), position.y()], [0.0, 0.0]);
        assert!((position.z() - look.eye_distance()).abs() < 1e-6);
    }

    #[test]
    fn the_dashboard_shows_the_summary_and_keeps_every_population_in_a_second_tab() {
        let layout = blueprint(&[], true, &Look::default());
        let names = view_names(&layout);
        for name in [
            FITNESS,
            SIGMA,
            "fitness per population",
            "sigma per population",
            "events",
        ] {
            assert!(names.contains(name), "{name} in {names:?}");
        }
        assert_eq!(
            contents(&layout, FITNESS),
            ["/fitness/best_so_far", "/fitness/populations/**"]
        );
        assert_eq!(contents(&layout, SIGMA), ["/sigma/populations/**"]);
        let per_population = contents(&layout, "fitness per population");
        assert!(per_population.contains(&"- /fitness/populations/**".to_owned()));
        assert!(per_population.contains(&"- /fitness/best_so_far".to_owned()));
        let tabs: Vec<String> = texts(&layout, "ContainerBlueprint:display_name")
            .into_iter()
            .map(|(_, name)| name)
            .collect();
        assert!(tabs.contains(&"summary".to_owned()), "{tabs:?}");
        assert!(tabs.contains(&"per population".to_owned()), "{tabs:?}");
        assert_eq!(
            texts(&layout, "TimePanelBlueprint:timeline")[0].1,
            "generation"
        );
    }

    #[test]
    fn the_final_replay_of_an_evolution_sits_beside_its_curves() {
        let layout = blueprint(&[paths::replay_of_generation(19)], true, &Look::default());
        let names = view_names(&layout);
        for name in [FITNESS, SIGMA, "best of gen 019", "spikes gen019", "events"] {
            assert!(names.contains(name), "{name} in {names:?}");
        }
        // The evolution opens on its own timeline, with the events beside the replay.
        assert_eq!(
            texts(&layout, "TimePanelBlueprint:timeline")[0].1,
            "generation"
        );
        let events = view_path(&layout, "events");
        assert!(
            texts(&layout, "ContainerBlueprint:active_tab")
                .iter()
                .any(|(_, tab)| format!("/{}", tab.trim_start_matches('/')) == events),
            "the events are the tab shown"
        );
    }

    #[test]
    fn matrices_get_a_tensor_and_a_table_each_beside_nine_robot_views() {
        let mut replays = vec![paths::replay_of_file(paths::INTACT)];
        replays.extend((0..8).map(|i| paths::replay_of_lesion(&format!("a{i}"))));
        let matrices = ["input_mad".to_owned(), "transfer_entropy".to_owned()];
        let layout = blueprint_with_matrices(&replays, false, &matrices, &Look::default());
        let names = view_names(&layout);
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
        let origins: BTreeSet<String> = texts(&layout, "ViewBlueprint:space_origin")
            .into_iter()
            .map(|(_, origin)| origin)
            .collect();
        assert!(origins.contains("/matrices/input_mad"), "{origins:?}");
        assert!(origins.contains("/matrices/input_mad/table"), "{origins:?}");
        let classes: Vec<String> = texts(&layout, "ViewBlueprint:class_identifier")
            .into_iter()
            .map(|(_, class)| class)
            .collect();
        assert_eq!(classes.iter().filter(|c| *c == "Tensor").count(), 2);
        assert_eq!(classes.iter().filter(|c| *c == "TextDocument").count(), 2);
        // Nine robots and the legend.
        assert_eq!(classes.iter().filter(|c| *c == "3D").count(), 10);
    }

    #[test]
    fn a_replay_without_evolution_plays_on_the_step_timeline() {
        let layout = blueprint(&[paths::replay_of_file("genome")], false, &Look::default());
        let names = view_names(&layout);
        assert!(names.contains("genome"), "{names:?}");
        assert!(names.contains("fitness so far"), "{names:?}");
        assert!(names.contains("spikes genome"), "{names:?}");
        assert_eq!(texts(&layout, "TimePanelBlueprint:timeline")[0].1, "step");
    }
}

//! Every entity path, timeline and name the recording uses (docs/recording.md §2), in one
//! place.

use super::messages::FrameLayout;

/// Rerun application id: a saved `.rbl` layout applies to recordings with the same id.
pub const APP_ID: &str = "spikewalk";
/// Timeline of evolution rows: the CMA-ES generation, 0-based.
pub const GENERATION: &str = "generation";
/// Timeline of replay rows: the step within a replay; every replay starts at 0.
pub const STEP: &str = "step";
/// Text log of the run.
pub const EVENTS: &str = "events";
/// Every voxel of the world outside the robot (terrain, platform), filled, static.
pub const TERRAIN: &str = "world/terrain";
/// The material legend's swatches, static, shown in a view of their own (`legend`).
pub const LEGEND: &str = "legend";
/// The legend's labels: the materials' names and what the actuators' shades mean.
pub const LEGEND_LABELS: &str = "legend/labels";
/// Distance marks on the ground every [`MARK_SPACING`] voxels from the robots' start, static.
pub const MARKS: &str = "world/marks";
/// Their labels (`0`, `10`, `20`, … voxels).
pub const MARK_LABELS: &str = "world/marks/labels";
/// Voxels between two distance marks.
pub const MARK_SPACING: f32 = 10.0;
/// Root of the evolution plots.
pub const FITNESS: &str = "fitness";
/// Minimum fitness over all populations and generations so far.
pub const BEST_SO_FAR: &str = "fitness/best_so_far";
/// The populations' best fitness quantiles across populations, per generation.
pub const BAND_Q25: &str = "fitness/populations/q25";
/// Median of the populations' best fitness.
pub const BAND_MEDIAN: &str = "fitness/populations/median";
/// 75 % quantile of the populations' best fitness.
pub const BAND_Q75: &str = "fitness/populations/q75";
/// The lowest (best) of the populations' best fitness.
pub const BAND_MIN: &str = "fitness/populations/min";
/// The highest (worst) of the populations' best fitness.
pub const BAND_MAX: &str = "fitness/populations/max";
/// Every band path, as the fitness view lists them.
pub const BAND_ROOT: &str = "fitness/populations";
/// Root of CMA-ES's step sizes: one series per population and the spread across them.
pub const SIGMA: &str = "sigma";
/// The spread of the populations' step sizes per generation.
pub const SIGMA_BAND_ROOT: &str = "sigma/populations";
/// Smallest step size across populations.
pub const SIGMA_MIN: &str = "sigma/populations/min";
/// Median step size across populations.
pub const SIGMA_MEDIAN: &str = "sigma/populations/median";
/// Largest step size across populations.
pub const SIGMA_MAX: &str = "sigma/populations/max";
/// Name of the recording property that holds the run's settings (`/__properties/run`).
pub const RUN_PROPERTY: &str = "run";
/// Root of all replays.
pub const REPLAY_ROOT: &str = "replay";
/// Root of the labelled matrices (the lesion study's influence matrices).
pub const MATRIX_ROOT: &str = "matrices";
/// Name of the intact episode's replay in a lesion recording (`replay/intact`).
pub const INTACT: &str = "intact";

/// A population's name, `pop03`: zero-padded to at least two digits.
pub fn population(pop: u32) -> String {
    format!("pop{pop:02}")
}

/// The statistics plotted per population.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PopStat {
    /// Best fitness of the generation.
    Best,
    /// Mean fitness of the generation.
    Mean,
    /// 25 % quantile.
    Q25,
    /// 75 % quantile.
    Q75,
}

impl PopStat {
    /// The last path component: `best`, `mean`, `q25`, `q75`.
    pub fn name(self) -> &'static str {
        match self {
            PopStat::Best => "best",
            PopStat::Mean => "mean",
            PopStat::Q25 => "q25",
            PopStat::Q75 => "q75",
        }
    }
}

/// `fitness/pop03/best` and friends.
pub fn population_series(pop: u32, stat: PopStat) -> String {
    format!("{FITNESS}/{}/{}", population(pop), stat.name())
}

/// `sigma/pop03`: population 3's step size per generation.
pub fn population_sigma(pop: u32) -> String {
    format!("{SIGMA}/{}", population(pop))
}

/// Prefix of the replay of the best-so-far genome after generation `generation`:
/// `replay/gen049`.
pub fn replay_of_generation(generation: u64) -> String {
    format!("{REPLAY_ROOT}/gen{generation:03}")
}

/// Prefix of the replay of population `pop`'s best genome of generation `generation`:
/// `replay/gen049_pop03`.
pub fn replay_of_population(generation: u64, pop: u32) -> String {
    format!("{REPLAY_ROOT}/gen{generation:03}_{}", population(pop))
}

/// Prefix of the replay of a genome file: `replay/{label}` (`genome` when it has no
/// generation).
pub fn replay_of_file(label: &str) -> String {
    format!("{REPLAY_ROOT}/{label}")
}

/// Prefix of the replay of the episode with actuator `label` silenced: `replay/lesion_a3`.
pub fn replay_of_lesion(label: &str) -> String {
    format!("{REPLAY_ROOT}/lesion_{label}")
}

/// The colour-mapped tensor of matrix `name`: `matrices/input_mad`.
pub fn matrix(name: &str) -> String {
    format!("{MATRIX_ROOT}/{name}")
}

/// The table (labels and values, markdown) of matrix `name`: `matrices/input_mad/table`.
pub fn matrix_table(name: &str) -> String {
    format!("{MATRIX_ROOT}/{name}/table")
}

/// Short name of a replay for view titles: the prefix's last component (`gen049`).
pub fn replay_short_name(prefix: &str) -> &str {
    prefix.rsplit('/').next().unwrap_or(prefix)
}

/// Human title of a replay: `best of gen 049` (the best genome of generation 49, not "the
/// best generation"), `gen 049 pop03`, or the label itself.
pub fn replay_title(prefix: &str) -> String {
    let short = replay_short_name(prefix);
    if let Some(label) = short.strip_prefix("lesion_") {
        return format!("{label} silenced");
    }
    let Some(rest) = short.strip_prefix("gen") else {
        return short.to_owned();
    };
    match rest.split_once('_') {
        None if is_digits(rest) => format!("best of gen {rest}"),
        Some((generation, pop)) if is_digits(generation) => format!("gen {generation} {pop}"),
        _ => short.to_owned(),
    }
}

fn is_digits(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit())
}

/// Name of neuron `k` of a network of `per_network` neurons: the hidden neurons `h0`,
/// `h1`, … and the last one, the output, `out`.
pub fn neuron_name(k: usize, per_network: usize) -> String {
    if k + 1 == per_network {
        "out".to_owned()
    } else {
        format!("h{k}")
    }
}

/// Every entity path of one replay, built once at replay start so frames format nothing.
#[derive(Debug, Clone)]
pub struct ReplayPaths {
    /// The prefix `R`.
    pub prefix: String,
    /// `R/camera`: follows the robot; the robot view looks from it.
    pub camera: String,
    /// `R/robot/body`: the robot's voxels, filled.
    pub body: String,
    /// `R/robot/masses`: the point masses (with `--masses`).
    pub masses: String,
    /// `R/robot/mean_x`: mean x of the point masses.
    pub mean_x: String,
    /// `R/fitness`: fitness of the episode so far.
    pub fitness: String,
    /// `R/actuators/a{i}/target`.
    pub target: Vec<String>,
    /// `R/actuators/a{i}/length`.
    pub length: Vec<String>,
    /// `R/snn/a{i}/{h0,h1,…,out}`, by global neuron index.
    pub spikes: Vec<String>,
    /// `R/membrane/a{i}/{h0,h1,…,out}`, by global neuron index.
    pub membrane: Vec<String>,
    /// `R/inputs/a{i}/d{j}`, `[actuator][input]`.
    pub inputs: Vec<Vec<String>>,
}

impl ReplayPaths {
    /// All paths under `prefix` for frames of `layout`.
    pub fn new(prefix: &str, layout: FrameLayout) -> Self {
        let per_network = layout.neurons_per_network;
        let neuron = |root: &str, n: usize| {
            format!(
                "{prefix}/{root}/a{}/{}",
                n / per_network,
                neuron_name(n % per_network, per_network)
            )
        };
        ReplayPaths {
            prefix: prefix.to_owned(),
            camera: format!("{prefix}/camera"),
            body: format!("{prefix}/robot/body"),
            masses: format!("{prefix}/robot/masses"),
            mean_x: format!("{prefix}/robot/mean_x"),
            fitness: format!("{prefix}/fitness"),
            target: (0..layout.actuators)
                .map(|i| format!("{prefix}/actuators/a{i}/target"))
                .collect(),
            length: (0..layout.actuators)
                .map(|i| format!("{prefix}/actuators/a{i}/length"))
                .collect(),
            spikes: (0..layout.neurons()).map(|n| neuron("snn", n)).collect(),
            membrane: (0..layout.neurons())
                .map(|n| neuron("membrane", n))
                .collect(),
            inputs: (0..layout.actuators)
                .map(|i| {
                    (0..layout.inputs_per_network)
                        .map(|j| format!("{prefix}/inputs/a{i}/d{j}"))
                        .collect()
                })
                .collect(),
        }
    }

    /// Paths of a replay whose layout is not known (the blueprint's view origins).
    pub fn roots(prefix: &str) -> Self {
        Self::new(prefix, FrameLayout::default())
    }

    /// Origin of the spike raster view.
    pub fn snn_root(&self) -> String {
        format!("{}/snn", self.prefix)
    }

    /// Origin of the membrane view.
    pub fn membrane_root(&self) -> String {
        format!("{}/membrane", self.prefix)
    }

    /// Origin of the inputs view.
    pub fn inputs_root(&self) -> String {
        format!("{}/inputs", self.prefix)
    }

    /// Origin of the actuator view.
    pub fn actuators_root(&self) -> String {
        format!("{}/actuators", self.prefix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generation_seven_gets_a_zero_padded_replay_prefix() {
        assert_eq!(replay_of_generation(7), "replay/gen007");
        assert_eq!(replay_of_population(7, 3), "replay/gen007_pop03");
        assert_eq!(replay_of_generation(1234), "replay/gen1234");
        assert_eq!(population_series(12, PopStat::Best), "fitness/pop12/best");
        assert_eq!(population_series(123, PopStat::Q75), "fitness/pop123/q75");
    }

    #[test]
    fn replay_titles_say_which_genome_they_show() {
        assert_eq!(replay_title("replay/gen049"), "best of gen 049");
        assert_eq!(replay_title("replay/gen049_pop03"), "gen 049 pop03");
        assert_eq!(replay_title("replay/genome"), "genome");
        assert_eq!(replay_short_name("replay/gen049"), "gen049");
        assert_eq!(replay_title(&replay_of_lesion("a3")), "a3 silenced");
        assert_eq!(replay_title(&replay_of_file(INTACT)), "intact");
    }

    #[test]
    fn matrices_sit_under_their_root_with_their_tables_below() {
        assert_eq!(matrix("input_mad"), "matrices/input_mad");
        assert_eq!(matrix_table("input_mad"), "matrices/input_mad/table");
        assert_eq!(replay_of_lesion("a7"), "replay/lesion_a7");
    }

    #[test]
    fn neuron_paths_follow_the_global_index() {
        let layout = FrameLayout {
            points: 32,
            actuators: 8,
            neurons_per_network: 3,
            inputs_per_network: 2,
        };
        let paths = ReplayPaths::new("replay/gen001", layout);
        assert_eq!(paths.spikes[0], "replay/gen001/snn/a0/h0");
        assert_eq!(paths.spikes[11], "replay/gen001/snn/a3/out");
        assert_eq!(paths.membrane[23], "replay/gen001/membrane/a7/out");
        assert_eq!(paths.inputs[2][1], "replay/gen001/inputs/a2/d1");
        assert_eq!(paths.target[5], "replay/gen001/actuators/a5/target");
        assert_eq!(paths.spikes.len(), 24);
    }

    #[test]
    fn any_network_shape_gets_one_path_per_neuron_and_input() {
        let layout = FrameLayout {
            points: 121,
            actuators: 20,
            neurons_per_network: 5,
            inputs_per_network: 7,
        };
        let paths = ReplayPaths::new("replay/genome", layout);
        assert_eq!(paths.spikes.len(), 100);
        assert_eq!(paths.spikes[5], "replay/genome/snn/a1/h0");
        assert_eq!(paths.spikes[8], "replay/genome/snn/a1/h3");
        assert_eq!(paths.membrane[99], "replay/genome/membrane/a19/out");
        assert_eq!(paths.inputs[19][6], "replay/genome/inputs/a19/d6");
        assert_eq!(paths.length.len(), 20);
    }
}

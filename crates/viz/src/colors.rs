//! Every colour of the recording (docs/recording.md §2.2), as plain RGB triples.

use spikewalk_engine::world::VoxelType;

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// Rigid voxels: EvoGym's near-black.
pub const RIGID: Rgb = [38, 38, 38];
/// Soft voxels: EvoGym's light grey.
pub const SOFT: Rgb = [191, 191, 191];
/// Horizontal actuators at rest: EvoGym's orange.
pub const HORIZONTAL: Rgb = [253, 142, 62];
/// Vertical actuators at rest: EvoGym's blue.
pub const VERTICAL: Rgb = [109, 175, 214];
/// Fixed voxels (terrain, platform): a warm dark grey, apart from the robot's rigid black.
pub const FIXED: Rgb = [96, 86, 76];
/// Point masses.
pub const MASS: Rgb = [200, 30, 30];
/// The robot views' background: EvoGym's white, slightly dimmed.
pub const BACKGROUND: Rgb = [246, 246, 244];
/// The legend's labels.
pub const LEGEND_TEXT: Rgb = [70, 70, 70];
/// The distance marks on the ground.
pub const MARK: Rgb = [230, 230, 225];
/// The best-so-far fitness line: white, black made visible on the viewer's
/// dark background.
pub const BEST_SO_FAR: Rgb = [255, 255, 255];
/// The band of the populations' best fitness (quantiles across populations).
pub const POPULATION_BAND: Rgb = [120, 170, 230];
/// The outer band: the best and the worst population.
pub const POPULATION_RANGE: Rgb = [110, 110, 120];
/// CMA-ES's step size.
pub const SIGMA: Rgb = [240, 180, 60];

/// tab10, one colour per network `a0..a7`.
pub const NETWORK: [Rgb; 8] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
];

/// tab20, one colour per population (repeating after 20).
const POPULATION: [Rgb; 20] = [
    [31, 119, 180],
    [174, 199, 232],
    [255, 127, 14],
    [255, 187, 120],
    [44, 160, 44],
    [152, 223, 138],
    [214, 39, 40],
    [255, 152, 150],
    [148, 103, 189],
    [197, 176, 213],
    [140, 86, 75],
    [196, 156, 148],
    [227, 119, 194],
    [247, 182, 210],
    [127, 127, 127],
    [199, 199, 199],
    [188, 189, 34],
    [219, 219, 141],
    [23, 190, 207],
    [158, 218, 229],
];

/// Colour of network (actuator) `i`.
pub fn network(i: usize) -> Rgb {
    NETWORK[i % NETWORK.len()]
}

/// Colour of population `pop`.
pub fn population(pop: u32) -> Rgb {
    POPULATION[pop as usize % POPULATION.len()]
}

/// The measured plateau of a fully driven actuator: about 1.25 expanding, 0.745 contracting.
const LENGTH_PLATEAU: f32 = 0.25;
/// How far full drive moves an actuator's colour toward white (expanding) or black
/// (contracting).
const TINT: f32 = 0.6;

/// Drive `s ∈ [−1, 1]` of an actuator whose length is `ratio` times its rest length.
pub fn length_drive(ratio: f32) -> f32 {
    ((ratio - 1.0) / LENGTH_PLATEAU).clamp(-1.0, 1.0)
}

/// Drive `s ∈ [−1, 1]` of a commanded target: 1.6 is +1, 0.6 is −1.
pub fn target_drive(target: f32) -> f32 {
    let s = if target >= 1.0 {
        (target - 1.0) / 0.6
    } else {
        (target - 1.0) / 0.4
    };
    s.clamp(-1.0, 1.0)
}

/// `base` tinted by drive `s` (clamped to [−1, 1], NaN as 0): expanding (s > 0) lighter,
/// toward white; contracting (s < 0) darker, toward black; at rest the material's colour.
pub fn tint(base: Rgb, s: f32) -> Rgb {
    let s = if s.is_nan() { 0.0 } else { s.clamp(-1.0, 1.0) };
    let toward = if s >= 0.0 { 255.0 } else { 0.0 };
    let amount = TINT * s.abs();
    base.map(|c| {
        let c = f32::from(c);
        (c + (toward - c) * amount).round() as u8
    })
}

/// Colour of a voxel's material at rest.
pub fn material(kind: VoxelType) -> Rgb {
    match kind {
        VoxelType::Soft => SOFT,
        VoxelType::HorizontalActuator => HORIZONTAL,
        VoxelType::VerticalActuator => VERTICAL,
        VoxelType::Fixed => FIXED,
        VoxelType::Rigid | VoxelType::Empty => RIGID,
    }
}

/// The legend's entries: a name and the colour of each material (actuators at rest).
pub const LEGEND: [(&str, Rgb); 5] = [
    ("rigid", RIGID),
    ("soft", SOFT),
    ("horizontal actuator", HORIZONTAL),
    ("vertical actuator", VERTICAL),
    ("fixed", FIXED),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_actuator_at_rest_has_its_material_colour() {
        assert_eq!(tint(HORIZONTAL, 0.0), HORIZONTAL);
        assert_eq!(tint(VERTICAL, f32::NAN), VERTICAL);
        assert_eq!(material(VoxelType::HorizontalActuator), HORIZONTAL);
        assert_eq!(material(VoxelType::Fixed), FIXED);
    }

    #[test]
    fn expanding_lightens_and_contracting_darkens_up_to_full_drive() {
        // Full drive moves each channel 60 % of the way to white or black.
        assert_eq!(tint([100, 200, 0], 1.0), [193, 233, 153]);
        assert_eq!(tint([100, 200, 0], -1.0), [40, 80, 0]);
        assert_eq!(tint([100, 200, 0], 0.5), [147, 217, 77]);
        assert_eq!(
            tint([100, 200, 0], 3.0),
            tint([100, 200, 0], 1.0),
            "clamped"
        );
        assert_eq!(
            tint([100, 200, 0], -7.0),
            tint([100, 200, 0], -1.0),
            "clamped"
        );
    }

    #[test]
    fn full_drive_is_the_measured_plateau_or_the_extreme_target() {
        assert_eq!(length_drive(1.25), 1.0);
        assert!((length_drive(0.75) + 1.0).abs() < 1e-6);
        assert_eq!(length_drive(1.0), 0.0);
        assert_eq!(length_drive(1.5), 1.0);
        assert_eq!(length_drive(0.5), -1.0);
        assert_eq!(target_drive(1.6), 1.0);
        assert!((target_drive(0.6) + 1.0).abs() < 1e-6);
    }

    #[test]
    fn every_material_has_its_own_colour_in_the_legend() {
        let colours: std::collections::BTreeSet<Rgb> = LEGEND.iter().map(|e| e.1).collect();
        assert_eq!(colours.len(), LEGEND.len());
    }

    #[test]
    fn networks_have_the_tab10_colours() {
        assert_eq!(network(0), [31, 119, 180]);
        assert_eq!(network(7), [127, 127, 127]);
        assert_ne!(population(0), population(1));
    }
}

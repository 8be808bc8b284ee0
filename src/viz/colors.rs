//! Every colour of the recording (docs/recording.md §2.2), as plain RGB triples.

use crate::world::VoxelType;

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// Rigid voxels.
pub const RIGID: Rgb = [64, 64, 64];
/// Soft voxels.
pub const SOFT: Rgb = [160, 160, 160];
/// Point masses.
pub const MASS: Rgb = [96, 96, 96];
/// The platform and the ground line.
pub const PLATFORM: Rgb = [128, 128, 128];
/// The best-so-far fitness line: white, so that it shows on the viewer's dark background.
pub const BEST_SO_FAR: Rgb = [255, 255, 255];
/// The band of the populations' best fitness (quantiles across populations).
pub const POPULATION_BAND: Rgb = [150, 150, 150];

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

/// Blue–white–red: −1 contracting blue, 0 neutral white, +1 expanding red. `s` is clamped.
pub fn diverging(s: f32) -> Rgb {
    let s = if s.is_nan() { 0.0 } else { s.clamp(-1.0, 1.0) };
    let channel = |v: f32| (255.0 * v).round() as u8;
    if s >= 0.0 {
        [255, channel(1.0 - s), channel(1.0 - s)]
    } else {
        [channel(1.0 + s), channel(1.0 + s), 255]
    }
}

/// Colour of a passive voxel by material (actuators are coloured by [`diverging`]).
pub fn material(kind: VoxelType) -> Rgb {
    match kind {
        VoxelType::Soft => SOFT,
        _ => RIGID,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colormap_gives_the_specified_colours() {
        assert_eq!(diverging(-1.0), [0, 0, 255]);
        assert_eq!(diverging(-0.5), [128, 128, 255]);
        assert_eq!(diverging(0.0), [255, 255, 255]);
        assert_eq!(diverging(0.5), [255, 128, 128]);
        assert_eq!(diverging(1.0), [255, 0, 0]);
    }

    #[test]
    fn the_colormap_clamps_beyond_full_drive() {
        assert_eq!(diverging(-3.0), diverging(-1.0));
        assert_eq!(diverging(7.5), diverging(1.0));
        assert_eq!(length_drive(1.5), 1.0);
        assert_eq!(length_drive(0.5), -1.0);
    }

    #[test]
    fn full_drive_gives_full_colour() {
        assert_eq!(length_drive(1.25), 1.0);
        assert!((length_drive(0.75) + 1.0).abs() < 1e-6);
        assert_eq!(length_drive(1.0), 0.0);
        assert_eq!(target_drive(1.6), 1.0);
        assert!((target_drive(0.6) + 1.0).abs() < 1e-6);
        assert_eq!(diverging(target_drive(1.6)), [255, 0, 0]);
        assert_eq!(diverging(target_drive(0.6)), [0, 0, 255]);
    }

    #[test]
    fn networks_have_the_tab10_colours() {
        assert_eq!(network(0), [31, 119, 180]);
        assert_eq!(network(7), [127, 127, 127]);
        assert_ne!(population(0), population(1));
    }
}

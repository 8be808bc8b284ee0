//! The material legend (docs/recording.md §3): where its swatches and labels go in the
//! legend's own view.
//!
//! The viewer draws labels at a fixed size in pixels while everything else scales with the
//! view, so labels side by side collide once a view is small (a grid of replays). The legend
//! therefore has a view of its own beside the robots, one entry under the other: every label
//! has a row to itself, and two labels can only touch if the view is shorter than
//! [`MIN_VIEW_PIXELS`].

use super::colors::{self, Rgb};

/// Rows of the layout: per material its label and its swatches, then three lines saying what
/// the actuators' shades mean.
const ROWS: usize = 2 * colors::LEGEND.len() + NOTE.len();

/// The lines under the materials.
const NOTE: [&str; 3] = ["actuators:", "darker = contracted", "lighter = expanded"];

/// Height in logical pixels of a label's box in the viewer: Rerun 0.36 draws a point's label
/// above the point, in a box about 19 pixels tall. A row is at least this tall.
pub const LABEL_PIXELS: f32 = 20.0;

/// The shortest legend view (in logical pixels) whose labels keep apart: a label's height and
/// a tenth per row, and a row's worth of margin. The layouts of docs/recording.md §3 give the legend about
/// 400 pixels or more in a 1280x720 window.
pub const MIN_VIEW_PIXELS: f32 = (ROWS as f32 + 1.0) * LABEL_PIXELS * 1.1;

/// One coloured square of the legend, in the view's plane (x right, y up, origin at its
/// centre).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Swatch {
    /// Its top-left corner.
    pub top_left: [f32; 2],
    /// Its side.
    pub side: f32,
    /// Its colour.
    pub color: Rgb,
}

/// One label: the point its text stands on, and the text.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// The middle of the bottom of its box (the viewer draws the text above its point).
    pub anchor: [f32; 2],
    /// The text.
    pub text: String,
}

/// The legend laid out for a view `height` world units tall, in rows from the top: each
/// material's name standing on the bottom of a row, its swatch (an actuator's three:
/// contracted, at rest, expanded) centred on the row below, then the note's lines.
pub fn layout(height: f32) -> (Vec<Swatch>, Vec<Label>) {
    let row = height / (ROWS as f32 + 1.0);
    // The middle of row r, and its bottom (where a label stands).
    let middle = |r: usize| height / 2.0 - (r as f32 + 1.0) * row;
    let y = |r: usize| middle(r) - row / 2.0;
    let side = 0.6 * row;
    let mut swatches = Vec::new();
    let mut labels = Vec::new();
    for (i, (name, rgb)) in colors::LEGEND.into_iter().enumerate() {
        labels.push(Label {
            anchor: [0.0, y(2 * i)],
            text: name.to_owned(),
        });
        let shades: &[f32] = if name.contains("actuator") {
            &[-1.0, 0.0, 1.0]
        } else {
            &[0.0]
        };
        let left = -side * shades.len() as f32 / 2.0;
        for (j, &s) in shades.iter().enumerate() {
            swatches.push(Swatch {
                top_left: [left + j as f32 * side, middle(2 * i + 1) + side / 2.0],
                side,
                color: colors::tint(rgb, s),
            });
        }
    }
    for (k, line) in NOTE.iter().enumerate() {
        labels.push(Label {
            anchor: [0.0, y(2 * colors::LEGEND.len() + k)],
            text: (*line).to_owned(),
        });
    }
    (swatches, labels)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box `[min_x, min_y, max_x, max_y]`.
    type Box2 = [f32; 4];

    fn intersect(a: Box2, b: Box2) -> bool {
        a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
    }

    /// A label's box in world units, in a view `pixels` tall showing `height` units:
    /// [`LABEL_PIXELS`] tall above its anchor, a generous 8 pixels per character wide.
    fn text_box(label: &Label, height: f32, pixels: f32) -> Box2 {
        let unit = height / pixels;
        let half_w = (label.text.chars().count() as f32 * 8.0 + 8.0) * unit / 2.0;
        let [x, y] = label.anchor;
        [x - half_w, y, x + half_w, y + LABEL_PIXELS * unit]
    }

    #[test]
    fn no_two_labels_and_no_label_and_swatch_intersect_down_to_the_smallest_view() {
        let height = 17.0;
        let (swatches, labels) = layout(height);
        assert_eq!(labels.len(), colors::LEGEND.len() + NOTE.len());
        for pixels in [MIN_VIEW_PIXELS, 400.0, 1000.0] {
            let boxes: Vec<Box2> = labels.iter().map(|l| text_box(l, height, pixels)).collect();
            for (i, a) in boxes.iter().enumerate() {
                for (j, b) in boxes.iter().enumerate().skip(i + 1) {
                    assert!(
                        !intersect(*a, *b),
                        "{:?} and {:?} overlap in a {pixels} px view",
                        labels[i].text,
                        labels[j].text
                    );
                }
                for s in &swatches {
                    let [x, y] = s.top_left;
                    let square = [x, y - s.side, x + s.side, y];
                    assert!(
                        !intersect(*a, square),
                        "{:?} covers a swatch",
                        labels[i].text
                    );
                }
            }
        }
        // Everything inside the view, and in order from the top down.
        for label in &labels {
            let [_, bottom, _, top] = text_box(label, height, MIN_VIEW_PIXELS);
            assert!(bottom > -height / 2.0 && top < height / 2.0, "{label:?}");
        }
        assert!(labels.windows(2).all(|w| w[0].anchor[1] > w[1].anchor[1]));
    }

    #[test]
    fn an_actuator_shows_its_contracted_resting_and_expanded_shades() {
        let (swatches, _) = layout(10.0);
        // rigid, soft, 3 + 3 actuator shades, fixed.
        assert_eq!(swatches.len(), 1 + 1 + 3 + 3 + 1);
        let horizontal = colors::LEGEND[2].1;
        let shades: Vec<Rgb> = swatches[2..5].iter().map(|s| s.color).collect();
        assert_eq!(
            shades,
            [-1.0, 0.0, 1.0]
                .map(|s| colors::tint(horizontal, s))
                .to_vec()
        );
    }
}

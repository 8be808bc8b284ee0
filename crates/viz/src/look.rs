//! How replays are drawn: what actuators are tinted by, how much of the world a robot view
//! shows, whether point masses are drawn. The robot views are 3D views looking straight at
//! the plane (Rerun's 2D views cannot fill a polygon), with a camera that follows the robot.

/// What the voxels of actuators are tinted by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorBy {
    /// The actual length ratio (default): shows what the body does.
    #[default]
    Length,
    /// The commanded target (`--color-by target`): shows what the network asks for.
    Target,
}

/// Voxels a robot view spans across by default (`--view-width`).
pub const DEFAULT_VIEW_WIDTH: f32 = 20.0;
/// Narrowest and widest view a user may ask for, in voxels.
pub const VIEW_WIDTH_RANGE: (f32, f32) = (4.0, 400.0);
/// A robot view is expected twice as wide as tall: `view_width` voxels across shows
/// `view_width / VIEW_ASPECT` voxels from bottom to top, whatever the view's shape (a
/// wider view shows more of the terrain, at the same scale).
pub const VIEW_ASPECT: f32 = 2.0;
/// The viewer's vertical field of view of a 3D view (Rerun's default eye, 55°).
const FOV_Y_DEGREES: f32 = 55.0;
/// Where the ground sits in a robot view: this fraction of the view's height is below the
/// ground's top at the robot's start, the rest above it.
const GROUND_FRACTION: f32 = 0.2;

/// How replays are drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Look {
    /// What actuators are tinted by (`--color-by`).
    pub color_by: ColorBy,
    /// Voxels a robot view of twice its height spans across (`--view-width`); the same for
    /// every replay of a recording, so that robots side by side share one scale.
    pub view_width: f32,
    /// Also record and draw the point masses (`--masses`).
    pub masses: bool,
}

impl Default for Look {
    fn default() -> Self {
        Look {
            color_by: ColorBy::default(),
            view_width: DEFAULT_VIEW_WIDTH,
            masses: false,
        }
    }
}

impl Look {
    /// `view_width`, or a one-line reason why it cannot be used.
    pub fn checked_view_width(view_width: f64) -> Result<f32, String> {
        let (low, high) = VIEW_WIDTH_RANGE;
        if view_width.is_finite() && (f64::from(low)..=f64::from(high)).contains(&view_width) {
            Ok(view_width as f32)
        } else {
            Err(format!(
                "--view-width must be between {low} and {high} voxels, not {}",
                spikewalk_engine::numeric::Readable(view_width)
            ))
        }
    }

    /// Voxels the robot view shows from bottom to top.
    pub fn view_height(&self) -> f32 {
        self.view_width / VIEW_ASPECT
    }

    /// How far the eye is from the plane: the distance at which the viewer's field of view
    /// spans [`Self::view_height`].
    pub fn eye_distance(&self) -> f32 {
        self.view_height() / 2.0 / (FOV_Y_DEGREES.to_radians() / 2.0).tan()
    }

    /// Height of the camera's centre above the ground's top.
    pub fn camera_lift(&self) -> f32 {
        self.view_height() * (0.5 - GROUND_FRACTION)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_view_spans_twenty_voxels_at_its_aspect_with_the_ground_low() {
        let look = Look::default();
        assert_eq!(look.view_height(), 10.0);
        let half_height = look.eye_distance() * (27.5f32).to_radians().tan();
        assert!((half_height - 5.0).abs() < 1e-4, "{half_height}");
        assert!((look.camera_lift() - 3.0).abs() < 1e-6);
    }

    #[test]
    fn a_view_width_outside_its_range_is_refused_with_the_range() {
        assert_eq!(Look::checked_view_width(30.0), Ok(30.0));
        let error = Look::checked_view_width(0.5).unwrap_err();
        assert!(error.contains("between 4 and 400"), "{error}");
        assert!(Look::checked_view_width(f64::NAN).is_err());
        // Beyond f32's range the message shows the value given, not an overflow.
        let huge = Look::checked_view_width(1e300).unwrap_err();
        assert!(huge.ends_with("not 1e300"), "{huge}");
    }
}

//! What a contact sheet looks like: panel size, grid, camera, colours and the timeline.

use crate::camera::View;

/// An sRGB colour, `[red, green, blue]`, each 0–255 (always drawn opaque).
pub type Rgb = [u8; 3];

/// Options of [`contact_sheet`](crate::contact_sheet). Build with [`Default`] and the `with_*`
/// methods (the struct is `#[non_exhaustive]`, so fields may be added without breaking
/// callers); the fields are public to read or set after construction.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct SheetOptions {
    /// Side of each square panel, px (default 240, at most [`MAX_PANEL_SIZE`](crate::MAX_PANEL_SIZE)).
    pub panel_size: u32,
    /// Panels per row; `None` (default) puts all panels in one row. Values above the number of
    /// snapshots are clamped to it.
    pub columns: Option<usize>,
    /// The camera (default [`View::default`], a three-quarter view).
    pub view: View,
    /// Gap around and between panels, px (default 12).
    pub margin: u32,
    /// Colour of the sheet and of every panel's empty space (default white).
    pub background: Rgb,
    /// Base colour of surfaces before shading (default a steel blue).
    pub surface_color: Rgb,
    /// Colour of rod strokes (default a dark slate blue); their dots are drawn darker.
    pub rod_color: Rgb,
    /// Colour of keyframe panels' border and corner marker and of the timeline's keyframe
    /// diamonds (default orange).
    pub keyframe_color: Rgb,
    /// Keyframe times marked as diamonds on every timeline. Empty (default): the times of the
    /// snapshots whose `keyframe` flag is set.
    pub keyframe_times: Vec<f64>,
    /// The interval the timeline spans. `None` (default): from the earliest to the latest of
    /// the snapshot and keyframe times. Times outside it are drawn at its ends.
    pub time_range: Option<(f64, f64)>,
    /// Draw a timeline strip under each panel (default true). Off, the sheet is a plain grid of
    /// pictures, e.g. for thumbnails.
    pub timeline: bool,
    /// Draw a faint floor under the object (default true): the rectangle spanned by the union
    /// bounding box's x and z ranges at its lowest y, extended by 10% of the box's largest
    /// side; a line in the front view.
    pub floor: bool,
    /// Draw the object's shadow on the floor (default true): every element projected straight
    /// down (along −y) onto it, a light fill, so heights read in the three-quarter view; drawn
    /// only with the floor, and not when the floor is seen edge-on (elevation near 0).
    pub shadow: bool,
    /// Outline every triangle with a thin darker line (default false: at 240 px the edges of a
    /// fine mesh darken it more than they help).
    pub edges: bool,
}

impl Default for SheetOptions {
    fn default() -> Self {
        SheetOptions {
            panel_size: 240,
            columns: None,
            view: View::default(),
            margin: 12,
            background: [255, 255, 255],
            surface_color: [112, 156, 210],
            rod_color: [62, 92, 140],
            keyframe_color: [240, 136, 24],
            keyframe_times: Vec::new(),
            time_range: None,
            timeline: true,
            floor: true,
            shadow: true,
            edges: false,
        }
    }
}

impl SheetOptions {
    /// Sets [`panel_size`](Self::panel_size).
    pub fn with_panel_size(mut self, px: u32) -> Self {
        self.panel_size = px;
        self
    }
    /// Sets [`columns`](Self::columns) to `Some(columns)`.
    pub fn with_columns(mut self, columns: usize) -> Self {
        self.columns = Some(columns);
        self
    }
    /// Sets [`view`](Self::view).
    pub fn with_view(mut self, view: View) -> Self {
        self.view = view;
        self
    }
    /// Sets [`margin`](Self::margin).
    pub fn with_margin(mut self, px: u32) -> Self {
        self.margin = px;
        self
    }
    /// Sets [`background`](Self::background).
    pub fn with_background(mut self, color: Rgb) -> Self {
        self.background = color;
        self
    }
    /// Sets [`surface_color`](Self::surface_color).
    pub fn with_surface_color(mut self, color: Rgb) -> Self {
        self.surface_color = color;
        self
    }
    /// Sets [`rod_color`](Self::rod_color).
    pub fn with_rod_color(mut self, color: Rgb) -> Self {
        self.rod_color = color;
        self
    }
    /// Sets [`keyframe_color`](Self::keyframe_color).
    pub fn with_keyframe_color(mut self, color: Rgb) -> Self {
        self.keyframe_color = color;
        self
    }
    /// Sets [`keyframe_times`](Self::keyframe_times).
    pub fn with_keyframe_times(mut self, times: impl Into<Vec<f64>>) -> Self {
        self.keyframe_times = times.into();
        self
    }
    /// Sets [`time_range`](Self::time_range) to `Some((start, end))`.
    pub fn with_time_range(mut self, start: f64, end: f64) -> Self {
        self.time_range = Some((start, end));
        self
    }
    /// Sets [`timeline`](Self::timeline).
    pub fn with_timeline(mut self, on: bool) -> Self {
        self.timeline = on;
        self
    }
    /// Sets [`floor`](Self::floor).
    pub fn with_floor(mut self, on: bool) -> Self {
        self.floor = on;
        self
    }
    /// Sets [`shadow`](Self::shadow).
    pub fn with_shadow(mut self, on: bool) -> Self {
        self.shadow = on;
        self
    }
    /// Sets [`edges`](Self::edges).
    pub fn with_edges(mut self, on: bool) -> Self {
        self.edges = on;
        self
    }
}

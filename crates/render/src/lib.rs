//! # render
//!
//! Contact sheets of animated meshes and rods, drawn with [`tiny_skia`] and encoded as PNG:
//! the `--preview` picture of `modal animate`, the figures of `docs/spacetime/`, and
//! thumbnails. Input is plain data — a [`Geometry`] (triangles or segments indexing points)
//! and a list of [`Snapshot`]s (positions at a time, keyframe or not) — so the crate depends
//! on no other crate of the workspace.
//!
//! A sheet is a grid of square panels, one per snapshot ([`SheetLayout`]). All panels share one
//! orthographic projection ([`View`]) fitted to the union bounding box of every snapshot, so
//! motion reads against a fixed frame, over a faint floor with the object's shadow straight
//! below it (so heights read in the three-quarter view). Surfaces are flat-shaded by
//! Lambert's law (two-sided, fixed light, ambient term) and painted back to front by centroid
//! depth; rods are thick round-capped strokes with dots at their points. Keyframe panels get a
//! border and a corner marker; a timeline under each panel marks the keyframe times with
//! diamonds and the panel's own time with a tick (no text, so no fonts).
//!
//! ```
//! use render::{Geometry, SheetOptions, Snapshot, View, contact_sheet_pixmap};
//!
//! // A pendulum of two segments, swinging over three snapshots (the first and last keyframes).
//! let poses: Vec<Vec<[f64; 3]>> = [0.0f64, 0.4, 0.8]
//!     .iter()
//!     .map(|&a| vec![[0.0, 0.0, 0.0], [a.sin(), -a.cos(), 0.0], [2.0 * a.sin(), -2.0 * a.cos(), 0.0]])
//!     .collect();
//! let snapshots: Vec<Snapshot> = poses
//!     .iter()
//!     .enumerate()
//!     .map(|(i, p)| Snapshot::new(p, i as f64 * 0.5, i != 1))
//!     .collect();
//! let opts = SheetOptions::default().with_view(View::front()).with_panel_size(120);
//! let sheet = contact_sheet_pixmap(Geometry::Segments(&[[0, 1], [1, 2]]), &snapshots, &opts)?;
//! // Three 120 px panels in a row with 12 px margins, each over a 15 px timeline.
//! assert_eq!((sheet.width(), sheet.height()), (3 * 120 + 4 * 12, 120 + 15 + 2 * 12));
//! # Ok::<(), render::Error>(())
//! ```

pub mod camera;
pub mod error;
mod fit;
pub mod layout;
pub mod options;
mod panel;
pub mod sheet;
pub mod snapshot;
mod timeline;

pub use camera::View;
pub use error::{Error, Result};
pub use layout::{MAX_PANEL_SIZE, MAX_PIXELS, SheetLayout, timeline_height};
pub use options::{Rgb, SheetOptions};
pub use sheet::{contact_sheet, contact_sheet_pixmap};
pub use snapshot::{Geometry, Snapshot};
/// The raster library the sheets are drawn with, re-exported so callers of
/// [`contact_sheet_pixmap`] can name [`tiny_skia::Pixmap`] without depending on it.
pub use tiny_skia;

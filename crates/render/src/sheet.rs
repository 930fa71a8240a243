//! The contact sheet: validation, the common fit, and the panels and timelines composed on one
//! pixmap.

use tiny_skia::{Pixmap, PixmapPaint, Transform};

use crate::error::{Error, Result};
use crate::fit::{Fit, padding};
use crate::layout::SheetLayout;
use crate::options::SheetOptions;
use crate::panel::{dot_radius, draw_panel};
use crate::snapshot::{Geometry, Snapshot, validate_snapshots};
use crate::timeline::{Times, draw_timeline};

/// Draws the contact sheet of `snapshots` (see [`contact_sheet_pixmap`]) and encodes it as PNG
/// (8-bit RGBA).
pub fn contact_sheet(
    geometry: Geometry,
    snapshots: &[Snapshot],
    opts: &SheetOptions,
) -> Result<Vec<u8>> {
    contact_sheet_pixmap(geometry, snapshots, opts)?
        .encode_png()
        .map_err(|e| Error::Png(e.to_string()))
}

/// Draws the contact sheet of `snapshots`: one panel per snapshot, laid out by
/// [`SheetLayout::new`], each showing `geometry` at that snapshot's positions through one
/// orthographic projection common to all panels (the union bounding box of every snapshot
/// after the view's rotation, plus the floor, fitted into the panel with an 8% margin), so
/// motion reads against a fixed frame. Keyframe snapshots get a border and corner marker in
/// the keyframe colour; under each panel the timeline shows the range, the keyframe times and
/// the panel's time.
///
/// Every input is validated before drawing (see [`Error`]); degenerate geometry (coincident
/// points, zero-area triangles, no elements) draws what there is without failing.
pub fn contact_sheet_pixmap(
    geometry: Geometry,
    snapshots: &[Snapshot],
    opts: &SheetOptions,
) -> Result<Pixmap> {
    let layout = SheetLayout::new(snapshots.len(), opts)?;
    let basis = opts.view.basis()?;
    let points = validate_snapshots(snapshots)?;
    geometry.validate(points)?;
    let times = Times::new(snapshots, opts)?;

    let too_large = || Error::ImageTooLarge {
        width: u64::from(layout.width),
        height: u64::from(layout.height),
        max_pixels: crate::MAX_PIXELS,
    };
    let mut sheet = Pixmap::new(layout.width, layout.height).ok_or_else(too_large)?;
    let mut panel = Pixmap::new(layout.panel, layout.panel).ok_or_else(too_large)?;
    let [r, g, b] = opts.background;
    let background = tiny_skia::Color::from_rgba8(r, g, b, 255);
    sheet.fill(background);

    let reach = match geometry {
        Geometry::Segments(_) => f64::from(dot_radius(layout.panel)),
        Geometry::Triangles(_) => 1.0,
    };
    let fit = Fit::new(snapshots, basis, layout.panel, padding(layout.panel, reach), opts.floor);
    for (i, s) in snapshots.iter().enumerate() {
        panel.fill(background);
        draw_panel(&mut panel, geometry, s.positions, s.keyframe, &fit, opts);
        let (x, y) = layout.panel_origin(i);
        sheet.draw_pixmap(
            x as i32,
            y as i32,
            panel.as_ref(),
            &PixmapPaint::default(),
            Transform::identity(),
            None,
        );
        if layout.timeline > 0 {
            let (tx, ty) = layout.timeline_origin(i);
            let origin = (tx as f32, ty as f32);
            let size = (layout.panel as f32, layout.timeline as f32);
            draw_timeline(&mut sheet, origin, size, &times, s.time, opts);
        }
    }
    Ok(sheet)
}

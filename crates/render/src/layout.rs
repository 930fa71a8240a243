//! Where the panels and timelines lie on the sheet: a grid of `columns × rows` cells, each a
//! square panel over its timeline strip, with `margin` px around and between them.

use crate::error::{Error, Result};
use crate::options::SheetOptions;

/// Largest accepted panel side, px.
pub const MAX_PANEL_SIZE: u32 = 4096;

/// Largest accepted sheet, width × height in pixels (2²⁶ ≈ 67 Mpx, 256 MiB of RGBA).
pub const MAX_PIXELS: u64 = 1 << 26;

/// Height of the timeline strip under a panel of side `panel` px: `max(12, panel / 8)` px
/// (30 px at the default 240), or 0 when the timeline is off.
pub fn timeline_height(panel: u32, timeline: bool) -> u32 {
    if timeline { (panel / 8).max(12) } else { 0 }
}

/// The pixel layout of a sheet of `panels` snapshots:
/// `width = columns·panel + (columns + 1)·margin` and
/// `height = rows·(panel + timeline) + (rows + 1)·margin`, with panels filled row by row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub struct SheetLayout {
    /// Sheet width, px.
    pub width: u32,
    /// Sheet height, px.
    pub height: u32,
    /// Panels per row.
    pub columns: usize,
    /// Number of rows, `⌈panels / columns⌉`.
    pub rows: usize,
    /// Panel side, px.
    pub panel: u32,
    /// Timeline strip height, px (0 when off).
    pub timeline: u32,
    /// Gap around and between cells, px.
    pub margin: u32,
}

impl SheetLayout {
    /// The layout of `panels` snapshots under `opts`, or the error that the options or the
    /// size cause (zero or oversized panel, zero columns, no panels, sheet over [`MAX_PIXELS`]).
    pub fn new(panels: usize, opts: &SheetOptions) -> Result<Self> {
        if panels == 0 {
            return Err(Error::NoSnapshots);
        }
        let panel = opts.panel_size;
        if panel == 0 {
            return Err(Error::ZeroPanelSize);
        }
        if panel > MAX_PANEL_SIZE {
            return Err(Error::PanelTooLarge { size: panel, max: MAX_PANEL_SIZE });
        }
        let columns = match opts.columns {
            Some(0) => return Err(Error::ZeroColumns),
            Some(c) => c.min(panels),
            None => panels,
        };
        let rows = panels.div_ceil(columns);
        let timeline = timeline_height(panel, opts.timeline);
        let margin = u64::from(opts.margin);
        // Saturating arithmetic: an absurd count or margin saturates and fails the cap below.
        let extent = |cells: usize, cell: u64| {
            (cells as u64)
                .saturating_mul(cell)
                .saturating_add((cells as u64 + 1).saturating_mul(margin))
        };
        let width = extent(columns, u64::from(panel));
        let height = extent(rows, u64::from(panel) + u64::from(timeline));
        if width.saturating_mul(height) > MAX_PIXELS {
            return Err(Error::ImageTooLarge { width, height, max_pixels: MAX_PIXELS });
        }
        // Both fit in u32: each is at least 1 and their product is at most 2²⁶.
        Ok(SheetLayout {
            width: width as u32,
            height: height as u32,
            columns,
            rows,
            panel,
            timeline,
            margin: opts.margin,
        })
    }

    /// Top-left corner `(x, y)` of panel `i` (row `i / columns`, column `i % columns`), px.
    pub fn panel_origin(&self, i: usize) -> (u32, u32) {
        let col = (i % self.columns) as u32;
        let row = (i / self.columns) as u32;
        (
            self.margin + col * (self.panel + self.margin),
            self.margin + row * (self.panel + self.timeline + self.margin),
        )
    }

    /// Top-left corner `(x, y)` of panel `i`'s timeline strip, directly under the panel, px.
    pub fn timeline_origin(&self, i: usize) -> (u32, u32) {
        let (x, y) = self.panel_origin(i);
        (x, y + self.panel)
    }
}

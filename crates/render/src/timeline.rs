//! The timeline strip under each panel: a line over the time range, a diamond at every
//! keyframe time, and a tick with a triangle at the panel's own time. It stands in for text
//! labels (the crate draws no fonts).

use tiny_skia::Pixmap;

use crate::error::{Error, Result};
use crate::options::SheetOptions;
use crate::panel::{fill_polygon, mix, paint, scaled, stroke_polyline};
use crate::snapshot::Snapshot;

/// The times every timeline shows: the keyframe times and the spanned range.
pub(crate) struct Times {
    /// Keyframe times (the options' list, or the keyframe snapshots' times).
    pub keyframes: Vec<f64>,
    /// `(start, end)`, `start ≤ end`.
    pub range: (f64, f64),
}

impl Times {
    /// The keyframe times and range of `opts` (defaults from the validated `snapshots`),
    /// checked finite and ordered.
    pub fn new(snapshots: &[Snapshot], opts: &SheetOptions) -> Result<Times> {
        if let Some((index, &time)) =
            opts.keyframe_times.iter().enumerate().find(|(_, t)| !t.is_finite())
        {
            return Err(Error::NonFiniteKeyframeTime { index, time });
        }
        let keyframes = if opts.keyframe_times.is_empty() {
            snapshots.iter().filter(|s| s.keyframe).map(|s| s.time).collect()
        } else {
            opts.keyframe_times.clone()
        };
        let range = match opts.time_range {
            Some((start, end)) => {
                if !(start.is_finite() && end.is_finite() && start <= end) {
                    return Err(Error::InvalidTimeRange { start, end });
                }
                (start, end)
            }
            None => {
                let all = snapshots.iter().map(|s| s.time).chain(keyframes.iter().copied());
                let lo = all.clone().fold(f64::INFINITY, f64::min);
                let hi = all.fold(f64::NEG_INFINITY, f64::max);
                (lo, hi)
            }
        };
        Ok(Times { keyframes, range })
    }

    /// Position of time `t` along the range as a fraction in [0, 1] (clamped; ½ for an empty
    /// range). Halved operands keep `end − start` finite for any finite times.
    pub fn fraction(&self, t: f64) -> f64 {
        let (a, b) = (self.range.0 / 2.0, self.range.1 / 2.0);
        let span = b - a;
        if span > 0.0 { ((t / 2.0 - a) / span).clamp(0.0, 1.0) } else { 0.5 }
    }
}

/// Draws the timeline of the snapshot at `time` into the `width × height` px strip at `(x0, y0)`
/// of the sheet.
pub(crate) fn draw_timeline(
    pm: &mut Pixmap,
    (x0, y0): (f32, f32),
    (width, height): (f32, f32),
    times: &Times,
    time: f64,
    opts: &SheetOptions,
) {
    let d = 0.2 * height; // diamond half-diagonal: 6 px under a 240 px panel
    let inset = (0.06 * width).max(d + 2.0);
    let ly = y0 + 0.4 * height;
    let x_of = |t: f64| x0 + inset + (times.fraction(t) as f32) * (width - 2.0 * inset);
    let line = paint(mix(opts.background, [0, 0, 0], 0.32), true);
    stroke_polyline(
        pm,
        &[[x0 + inset, ly], [x0 + width - inset, ly]],
        false,
        (height / 16.0).max(1.5),
        &line,
    );

    let fill = paint(opts.keyframe_color, true);
    let rim = paint(scaled(opts.keyframe_color, 0.7), true);
    for &t in &times.keyframes {
        let x = x_of(t);
        let diamond = [[x, ly - d], [x + d, ly], [x, ly + d], [x - d, ly]];
        fill_polygon(pm, &diamond, &fill);
        stroke_polyline(pm, &diamond, true, 1.0, &rim);
    }

    let dark = paint(mix(opts.background, [0, 0, 0], 0.85), true);
    let x = x_of(time);
    stroke_polyline(
        pm,
        &[[x, ly - 1.2 * d], [x, ly + 1.2 * d]],
        false,
        (height / 14.0).max(1.5),
        &dark,
    );
    let top = ly + 1.35 * d;
    fill_polygon(
        pm,
        &[[x, top], [x + 0.9 * d, top + 1.3 * d], [x - 0.9 * d, top + 1.3 * d]],
        &dark,
    );
}

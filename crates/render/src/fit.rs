//! The one projection shared by every panel of a sheet: world points → camera coordinates →
//! panel pixels, fitted to the union bounding box of all snapshots (and the floor), so motion
//! reads against a fixed frame.

use crate::camera::rotate;
use crate::snapshot::Snapshot;

/// Fraction of the panel side left empty on each side of the fitted bounding box.
const PAD_FRACTION: f64 = 0.08;

/// The floor extends this fraction of the object's largest extent beyond its footprint.
const FLOOR_OVERHANG: f64 = 0.1;

/// Smallest projected extent the fit divides by, in normalised world units (where the widest
/// axis of the bounding box spans 2): a smaller one is a line of points seen end-on or a single
/// point, and dividing by it would blow rounding noise (~1e-16) up to the panel's size.
const MIN_EXTENT: f64 = 1e-6;

/// A floor drawn less than this many pixels tall (a view from near its own plane) is a line:
/// shadows on it would pile up into a bar, so none are drawn.
const MIN_SHADOW_FLOOR_PX: f32 = 3.0;

/// The fitted projection: a world point `p` maps to camera coordinates
/// `c = B · ((p − centre) · s₁ · s₂)` (`B` the view's frame, `s₁ s₂` scaling the centred
/// bounding box to half-width 1, in two factors so a subnormal extent cannot overflow), then
/// to panel pixels `(panel/2 + k (c₀ − m₀), panel/2 − k (c₁ − m₁))` with `m` the centre of the
/// union screen bounding box and `k` the scale that fits its larger side into the panel less
/// the padding.
pub(crate) struct Fit {
    basis: [[f64; 3]; 3],
    centre: [f64; 3],
    s1: f64,
    s2: f64,
    screen_centre: [f64; 2],
    scale: f64,
    half_panel: f64,
    /// The floor's corners in panel pixels, if drawn and not degenerate.
    pub floor: Option<[[f32; 2]; 4]>,
    /// The floor's height in the normalised world (its lowest y), if drawn and at least
    /// [`MIN_SHADOW_FLOOR_PX`] tall on screen (so shadows show).
    floor_y: Option<f64>,
}

impl Fit {
    /// Fits the projection to all `snapshots` (validated: non-empty, equal lengths, finite) in a
    /// panel of side `panel` px with `pad_px` px at least left on each side; `floor` adds the
    /// floor's corners to the fitted box.
    pub fn new(
        snapshots: &[Snapshot],
        basis: [[f64; 3]; 3],
        panel: u32,
        pad_px: f64,
        floor: bool,
    ) -> Fit {
        let points = || snapshots.iter().flat_map(|s| s.positions.iter());
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in points() {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let mut centre = [0.0; 3];
        let mut max_abs = 0.0f64;
        for k in 0..3 {
            if lo[k] <= hi[k] {
                // Halves first: (lo + hi) / 2 overflows for coordinates near ±f64::MAX.
                centre[k] = lo[k] / 2.0 + hi[k] / 2.0;
                max_abs = max_abs.max(hi[k] - centre[k]).max(centre[k] - lo[k]);
            }
        }
        // 2⁶⁰⁰ lifts a subnormal extent to where its reciprocal is finite.
        let s1 = if max_abs > 0.0 && max_abs < 1e-290 { 2f64.powi(600) } else { 1.0 };
        let s2 = if max_abs > 0.0 { 1.0 / (max_abs * s1) } else { 1.0 };
        let mut fit = Fit {
            basis,
            centre,
            s1,
            s2,
            screen_centre: [0.0; 2],
            scale: 1.0,
            half_panel: f64::from(panel) / 2.0,
            floor: None,
            floor_y: None,
        };

        // The floor: the normalised bounding box's x–z footprint at its lowest y, enlarged.
        let mut floor_world = None;
        if floor && max_abs > 0.0 {
            let n_lo = fit.normalise(lo);
            let n_hi = fit.normalise(hi);
            let extent = (0..3).map(|k| n_hi[k] - n_lo[k]).fold(0.0, f64::max);
            let o = FLOOR_OVERHANG * extent;
            let (x0, x1, z0, z1) = (n_lo[0] - o, n_hi[0] + o, n_lo[2] - o, n_hi[2] + o);
            let y = n_lo[1];
            fit.floor_y = Some(y);
            floor_world = Some([[x0, y, z0], [x1, y, z0], [x1, y, z1], [x0, y, z1]]);
        }

        let mut s_lo = [f64::INFINITY; 2];
        let mut s_hi = [f64::NEG_INFINITY; 2];
        let mut include = |c: [f64; 3]| {
            for k in 0..2 {
                s_lo[k] = s_lo[k].min(c[k]);
                s_hi[k] = s_hi[k].max(c[k]);
            }
        };
        for p in points() {
            include(rotate(&basis, fit.normalise(*p)));
        }
        if let Some(f) = &floor_world {
            for &c in f {
                include(rotate(&basis, c));
            }
        }
        fit.screen_centre = [s_lo[0] / 2.0 + s_hi[0] / 2.0, s_lo[1] / 2.0 + s_hi[1] / 2.0];
        let extent = (s_hi[0] - s_lo[0]).max(s_hi[1] - s_lo[1]).max(MIN_EXTENT);
        let avail = (f64::from(panel) - 2.0 * pad_px).max(1.0);
        fit.scale = avail / extent;
        fit.floor = floor_world.map(|f| f.map(|c| fit.pixel(rotate(&basis, c))));
        if let Some(f) = &fit.floor {
            let ys = f.map(|c| c[1]);
            let tall = ys.iter().fold(f32::NEG_INFINITY, |a, &b| a.max(b))
                - ys.iter().fold(f32::INFINITY, |a, &b| a.min(b));
            if tall < MIN_SHADOW_FLOOR_PX {
                fit.floor_y = None;
            }
        }
        fit
    }

    /// `(p − centre) · s₁ · s₂`: the point in the normalised world (bounding box centred at 0,
    /// half-width 1 along its widest axis).
    fn normalise(&self, p: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| (p[k] - self.centre[k]) * self.s1 * self.s2)
    }

    /// Camera coordinates of a world point (normalised world, rotated): right, up, depth.
    pub fn camera(&self, p: [f64; 3]) -> [f64; 3] {
        rotate(&self.basis, self.normalise(p))
    }

    /// Camera coordinates of the shadow of a world point: its vertical projection onto the
    /// floor, `(x, y_floor, z)` in the normalised world, rotated; `None` without a floor or when
    /// the floor is seen edge-on.
    pub fn shadow(&self, p: [f64; 3]) -> Option<[f64; 3]> {
        let y = self.floor_y?;
        let [x, _, z] = self.normalise(p);
        Some(rotate(&self.basis, [x, y, z]))
    }

    /// Panel pixel coordinates of camera coordinates `c` (y grows downwards).
    pub fn pixel(&self, c: [f64; 3]) -> [f32; 2] {
        [
            (self.half_panel + self.scale * (c[0] - self.screen_centre[0])) as f32,
            (self.half_panel - self.scale * (c[1] - self.screen_centre[1])) as f32,
        ]
    }
}

/// Padding of a panel of side `panel` px whose strokes reach `reach_px` px beyond the points:
/// `max(8% of the side, reach + 1)`.
pub(crate) fn padding(panel: u32, reach_px: f64) -> f64 {
    (PAD_FRACTION * f64::from(panel)).max(reach_px + 1.0)
}

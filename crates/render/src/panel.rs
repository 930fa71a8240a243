//! Drawing one snapshot into its panel: the floor, the shaded geometry, and the keyframe marks.

use tiny_skia::{FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

use crate::fit::Fit;
use crate::options::{Rgb, SheetOptions};
use crate::snapshot::Geometry;

/// Ambient term of the shading: a face edge-on to the light keeps this fraction of its colour.
const AMBIENT: f64 = 0.32;

/// Direction towards the light in camera coordinates (right, up, towards the viewer), not
/// normalised: from the upper left, in front of the viewer, so faces turned up-left are
/// brightest and a face square to the viewer gets `|l̂_z| ≈ 0.66`.
const LIGHT: [f64; 3] = [-0.45, 0.6, 0.66];

/// Stroke width of rod segments in a panel of side `panel` px: `panel / 40` (6 px at 240).
pub(crate) fn rod_width(panel: u32) -> f32 {
    (panel as f32 / 40.0).max(1.0)
}

/// Radius of the dots at rod points: 0.85 × the stroke width.
pub(crate) fn dot_radius(panel: u32) -> f32 {
    0.85 * rod_width(panel)
}

/// Lambert's law, two-sided, with an ambient term: `AMBIENT + (1 − AMBIENT) |n̂ · l|` for the
/// (unnormalised) camera-space normal `n`; `None` for a zero normal (a zero-area triangle).
pub(crate) fn lambert(n: [f64; 3]) -> Option<f64> {
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let len = norm(n);
    if !(len > 0.0 && len.is_finite()) {
        return None;
    }
    let cos = (n[0] * LIGHT[0] + n[1] * LIGHT[1] + n[2] * LIGHT[2]) / (len * norm(LIGHT));
    Some(AMBIENT + (1.0 - AMBIENT) * cos.abs().min(1.0))
}

/// `c · f`, rounded, per channel (`f ≤ 1` darkens).
pub(crate) fn scaled(c: Rgb, f: f64) -> Rgb {
    c.map(|v| (f64::from(v) * f).round().clamp(0.0, 255.0) as u8)
}

/// `(1 − f) a + f b`, rounded, per channel.
pub(crate) fn mix(a: Rgb, b: Rgb, f: f64) -> Rgb {
    [0, 1, 2].map(|k| {
        (f64::from(a[k]) * (1.0 - f) + f64::from(b[k]) * f).round().clamp(0.0, 255.0) as u8
    })
}

/// An opaque paint of colour `c`, anti-aliased if `aa`.
pub(crate) fn paint(c: Rgb, aa: bool) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(c[0], c[1], c[2], 255);
    p.anti_alias = aa;
    p
}

/// Fills the closed polygon `pts` (nothing if it has no area tiny-skia can build a path for).
pub(crate) fn fill_polygon(pm: &mut Pixmap, pts: &[[f32; 2]], p: &Paint) {
    if let Some(path) = polygon(pts, true) {
        pm.fill_path(&path, p, FillRule::Winding, Transform::identity(), None);
    }
}

/// Strokes the polyline `pts` (closed if `close`) with width `w` and round caps and joins.
pub(crate) fn stroke_polyline(pm: &mut Pixmap, pts: &[[f32; 2]], close: bool, w: f32, p: &Paint) {
    if let Some(path) = polygon(pts, close) {
        let s = Stroke {
            width: w,
            line_cap: LineCap::Round,
            line_join: LineJoin::Round,
            ..Stroke::default()
        };
        pm.stroke_path(&path, p, &s, Transform::identity(), None);
    }
}

fn polygon(pts: &[[f32; 2]], close: bool) -> Option<tiny_skia::Path> {
    let (first, rest) = pts.split_first()?;
    let mut b = PathBuilder::new();
    b.move_to(first[0], first[1]);
    for q in rest {
        b.line_to(q[0], q[1]);
    }
    if close {
        b.close();
    }
    b.finish()
}

/// Fills the axis-aligned rectangle `[x, x + w) × [y, y + h)` exactly (no anti-aliasing).
pub(crate) fn fill_rect(pm: &mut Pixmap, x: f32, y: f32, w: f32, h: f32, c: Rgb) {
    if let Some(r) = Rect::from_xywh(x, y, w, h) {
        pm.fill_rect(r, &paint(c, false), Transform::identity(), None);
    }
}

/// Draws one snapshot into `pm` (a panel-sized pixmap already cleared to the background):
/// the floor, then the geometry through the common `fit`, then the keyframe border and corner
/// marker, or a thin grey frame for an ordinary snapshot.
pub(crate) fn draw_panel(
    pm: &mut Pixmap,
    geometry: Geometry,
    positions: &[[f64; 3]],
    keyframe: bool,
    fit: &Fit,
    opts: &SheetOptions,
) {
    let panel = opts.panel_size;
    if let Some(floor) = &fit.floor {
        fill_polygon(pm, floor, &paint(mix(opts.background, [120, 120, 120], 0.08), true));
        stroke_polyline(
            pm,
            floor,
            true,
            1.0,
            &paint(mix(opts.background, [90, 90, 90], 0.3), true),
        );
    }

    let cam: Vec<[f64; 3]> = positions.iter().map(|&p| fit.camera(p)).collect();
    let px: Vec<[f32; 2]> = cam.iter().map(|&c| fit.pixel(c)).collect();
    if opts.shadow {
        // `None` when the fit has no floor to cast onto (off, degenerate, or seen edge-on).
        let shade: Option<Vec<[f32; 2]>> =
            positions.iter().map(|&p| fit.shadow(p).map(|c| fit.pixel(c))).collect();
        if let Some(shade) = shade.filter(|s| !s.is_empty()) {
            draw_shadow(pm, geometry, &shade, panel, mix(opts.background, [70, 70, 80], 0.22));
        }
    }
    match geometry {
        Geometry::Triangles(tris) => draw_triangles(pm, tris, &cam, &px, opts),
        Geometry::Segments(segs) => draw_segments(pm, segs, &cam, &px, panel, opts.rod_color),
    }

    let p = panel as f32;
    if keyframe {
        let bw = (panel / 80).max(2) as f32;
        let c = opts.keyframe_color;
        fill_rect(pm, 0.0, 0.0, p, bw, c);
        fill_rect(pm, 0.0, p - bw, p, bw, c);
        fill_rect(pm, 0.0, 0.0, bw, p, c);
        fill_rect(pm, p - bw, 0.0, bw, p, c);
        let m = (p / 7.0).max(4.0);
        fill_polygon(pm, &[[p - m, 0.0], [p, 0.0], [p, m]], &paint(c, false));
    } else {
        let c = mix(opts.background, [0, 0, 0], 0.18);
        fill_rect(pm, 0.0, 0.0, p, 1.0, c);
        fill_rect(pm, 0.0, p - 1.0, p, 1.0, c);
        fill_rect(pm, 0.0, 0.0, 1.0, p, c);
        fill_rect(pm, p - 1.0, 0.0, 1.0, p, c);
    }
}

/// The elements' shadows (their points' pixels `px` on the floor) in one flat colour, as one
/// path: the union of the triangles, each turned counter-clockwise on screen so the non-zero
/// winding rule fills every overlap (a closed surface's top and bottom would otherwise cancel),
/// or the segments stroked rod-wide. One rasterisation, so no seams between neighbours.
fn draw_shadow(pm: &mut Pixmap, geometry: Geometry, px: &[[f32; 2]], panel: u32, c: Rgb) {
    let p = paint(c, true);
    let mut b = PathBuilder::new();
    match geometry {
        Geometry::Triangles(tris) => {
            for t in tris {
                let [a, mut q, mut r] = t.map(|k| px[k]);
                let area2 = (q[0] - a[0]) * (r[1] - a[1]) - (q[1] - a[1]) * (r[0] - a[0]);
                if area2 < 0.0 {
                    std::mem::swap(&mut q, &mut r);
                }
                b.move_to(a[0], a[1]);
                b.line_to(q[0], q[1]);
                b.line_to(r[0], r[1]);
                b.close();
            }
            if let Some(path) = b.finish() {
                pm.fill_path(&path, &p, FillRule::Winding, Transform::identity(), None);
            }
        }
        Geometry::Segments(segs) => {
            for s in segs {
                let [a, q] = s.map(|k| px[k]);
                b.move_to(a[0], a[1]);
                b.line_to(q[0], q[1]);
            }
            if let Some(path) = b.finish() {
                let s = Stroke {
                    width: rod_width(panel),
                    line_cap: LineCap::Round,
                    ..Stroke::default()
                };
                pm.stroke_path(&path, &p, &s, Transform::identity(), None);
            }
        }
    }
}

/// Painter's algorithm: triangles sorted by the depth of their centroid, farthest first (a
/// stable sort, so equal depths keep their input order), each filled with its Lambert shade.
fn draw_triangles(
    pm: &mut Pixmap,
    tris: &[[usize; 3]],
    cam: &[[f64; 3]],
    px: &[[f32; 2]],
    opts: &SheetOptions,
) {
    let mut order: Vec<(f64, usize)> = tris
        .iter()
        .enumerate()
        .map(|(i, t)| ((cam[t[0]][2] + cam[t[1]][2] + cam[t[2]][2]) / 3.0, i))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (_, i) in order {
        let [a, b, c] = tris[i].map(|k| cam[k]);
        let (u, v) = ([0, 1, 2].map(|k| b[k] - a[k]), [0, 1, 2].map(|k| c[k] - a[k]));
        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        let Some(shade) = lambert(n) else { continue };
        let colour = scaled(opts.surface_color, shade);
        let pts = tris[i].map(|k| px[k]);
        fill_polygon(pm, &pts, &paint(colour, true));
        // A hairline (tiny-skia's fast 1 px anti-aliased line) of the fill colour closes the
        // seams of background that anti-aliasing leaves between neighbours; with `edges`, a
        // darker one outlines the triangle.
        let edge = if opts.edges { scaled(colour, 0.62) } else { colour };
        stroke_polyline(pm, &pts, true, 0.0, &paint(edge, true));
    }
}

/// Rod segments as thick round-capped strokes, farthest first (by midpoint depth), then a dot
/// at every point a segment uses, farthest first (by depth, then index).
fn draw_segments(
    pm: &mut Pixmap,
    segs: &[[usize; 2]],
    cam: &[[f64; 3]],
    px: &[[f32; 2]],
    panel: u32,
    colour: Rgb,
) {
    let mut order: Vec<(f64, usize)> =
        segs.iter().enumerate().map(|(i, s)| ((cam[s[0]][2] + cam[s[1]][2]) / 2.0, i)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let stroke = paint(colour, true);
    for (_, i) in order {
        stroke_polyline(pm, &segs[i].map(|k| px[k]), false, rod_width(panel), &stroke);
    }
    let mut used = vec![false; cam.len()];
    for s in segs {
        used[s[0]] = true;
        used[s[1]] = true;
    }
    let mut dots: Vec<(f64, usize)> =
        (0..cam.len()).filter(|&k| used[k]).map(|k| (cam[k][2], k)).collect();
    dots.sort_by(|a, b| a.0.total_cmp(&b.0));
    let r = dot_radius(panel);
    let (rim, core) = (paint(scaled(colour, 0.55), true), paint(mix(colour, [255; 3], 0.55), true));
    for (_, k) in dots {
        let [x, y] = px[k];
        if let Some(c) = PathBuilder::from_circle(x, y, r) {
            pm.fill_path(&c, &rim, FillRule::Winding, Transform::identity(), None);
        }
        if let Some(c) = PathBuilder::from_circle(x, y, 0.45 * r) {
            pm.fill_path(&c, &core, FillRule::Winding, Transform::identity(), None);
        }
    }
}

//! Contact sheets checked through their pixels: layout and PNG round trip, coverage, keyframe
//! marks, painter's order, the common frame, the timeline, determinism, degenerate input.

use render::tiny_skia::Pixmap;
use render::{Geometry, Rgb, SheetLayout, SheetOptions, Snapshot, View, contact_sheet};
use render::{contact_sheet_pixmap, timeline_height};

const WHITE: Rgb = [255, 255, 255];

/// The colour of pixel `(x, y)` (every pixel is opaque, so premultiplied = straight).
fn rgb(pm: &Pixmap, x: u32, y: u32) -> Rgb {
    let p = pm.pixel(x, y).unwrap();
    assert_eq!(p.alpha(), 255, "pixel ({x}, {y}) not opaque");
    [p.red(), p.green(), p.blue()]
}

/// The pixels of the square `[x0 + inset, x0 + size − inset)²` with their colours.
fn square(pm: &Pixmap, (x0, y0): (u32, u32), size: u32, inset: u32) -> Vec<(u32, u32, Rgb)> {
    let mut v = Vec::new();
    for y in y0 + inset..y0 + size - inset {
        for x in x0 + inset..x0 + size - inset {
            v.push((x - x0, y - y0, rgb(pm, x, y)));
        }
    }
    v
}

/// A triangle in the x–y plane whose projection in the front view covers the centre of the
/// bounding box [−1, 1]².
fn big_triangle() -> Vec<[f64; 3]> {
    vec![[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]]
}

#[test]
fn png_round_trip_has_the_layout_size() {
    let pos = big_triangle();
    let snaps: Vec<Snapshot> = (0..5).map(|i| Snapshot::new(&pos, i as f64, i == 2)).collect();
    let tri = [[0, 1, 2]];
    let opts = SheetOptions::default().with_panel_size(100).with_columns(2).with_margin(7);
    let png = contact_sheet(Geometry::Triangles(&tri), &snaps, &opts).unwrap();
    let back = Pixmap::decode_png(&png).unwrap();
    // 2 columns × 100 px + 3 margins of 7; ⌈5/2⌉ = 3 rows × (100 + max(12, 100/8)) + 4 margins.
    assert_eq!((back.width(), back.height()), (2 * 100 + 3 * 7, 3 * (100 + 12) + 4 * 7));
    assert_eq!(timeline_height(100, true), 12);
    // The decoded image is the drawn one, pixel for pixel (PNG is lossless).
    let drawn = contact_sheet_pixmap(Geometry::Triangles(&tri), &snaps, &opts).unwrap();
    assert_eq!(back.data(), drawn.data());

    // Defaults: one row of 240 px panels, 12 px margins, 30 px timelines.
    let png = contact_sheet(Geometry::Triangles(&tri), &snaps[..3], &SheetOptions::default());
    let back = Pixmap::decode_png(&png.unwrap()).unwrap();
    assert_eq!((back.width(), back.height()), (3 * 240 + 4 * 12, 240 + 30 + 2 * 12));
    // Without timelines, thumbnails: exactly the panel.
    let thumb = SheetOptions::default().with_timeline(false).with_margin(0).with_panel_size(64);
    let pm = contact_sheet_pixmap(Geometry::Triangles(&tri), &snaps[..1], &thumb).unwrap();
    assert_eq!((pm.width(), pm.height()), (64, 64));
}

#[test]
fn layout_places_panels_row_by_row() {
    let opts = SheetOptions::default().with_panel_size(50).with_columns(3).with_margin(4);
    let l = SheetLayout::new(7, &opts).unwrap();
    assert_eq!((l.columns, l.rows, l.timeline), (3, 3, 12));
    // Panel 4 is row 1, column 1.
    assert_eq!(l.panel_origin(4), (4 + 54, 4 + (50 + 12 + 4)));
    assert_eq!(l.timeline_origin(4), (4 + 54, 4 + 66 + 50));
    // More columns than panels: clamped to the panel count.
    assert_eq!(SheetLayout::new(2, &opts).unwrap().columns, 2);
}

#[test]
fn panel_centre_is_covered_by_a_triangle_and_empty_without_elements() {
    let pos = big_triangle();
    let snaps = [Snapshot::new(&pos, 0.0, false)];
    let opts = SheetOptions::default().with_view(View::front()).with_floor(false);
    let l = SheetLayout::new(1, &opts).unwrap();
    let (x, y) = l.panel_origin(0);
    let (cx, cy) = (x + l.panel / 2, y + l.panel / 2);
    let full = contact_sheet_pixmap(Geometry::Triangles(&[[0, 1, 2]]), &snaps, &opts).unwrap();
    assert_ne!(rgb(&full, cx, cy), WHITE);
    let empty = contact_sheet_pixmap(Geometry::Triangles(&[]), &snaps, &opts).unwrap();
    assert_eq!(rgb(&empty, cx, cy), WHITE);
    // Inside the panel's 1 px frame nothing at all is drawn without elements.
    assert!(square(&empty, (x, y), l.panel, 1).iter().all(|p| p.2 == WHITE));
    let empty = contact_sheet_pixmap(Geometry::Segments(&[]), &snaps, &opts).unwrap();
    assert!(square(&empty, (x, y), l.panel, 1).iter().all(|p| p.2 == WHITE));
    // A segment from (−1, −1) to (0, 1) passes through its midpoint (−0.5, 0), drawn at
    // 0.5 · 100.8 px left of the centre: the box [−1, 1]² fills 240 − 2 · 19.2 = 201.6 px
    // (8% padding each side), 100.8 px per unit.
    let seg = contact_sheet_pixmap(Geometry::Segments(&[[0, 2]]), &snaps, &opts).unwrap();
    assert_ne!(rgb(&seg, cx - 50, cy), WHITE);
    assert_eq!(rgb(&seg, cx + 50, cy), WHITE);
}

#[test]
fn keyframe_panels_and_only_they_have_the_border_colour() {
    let magenta: Rgb = [200, 30, 170];
    let pos = big_triangle();
    let snaps = [Snapshot::new(&pos, 0.0, true), Snapshot::new(&pos, 1.0, false)];
    let opts = SheetOptions::default().with_keyframe_color(magenta);
    let pm = contact_sheet_pixmap(Geometry::Triangles(&[[0, 1, 2]]), &snaps, &opts).unwrap();
    let l = SheetLayout::new(2, &opts).unwrap();
    let count = |i: usize| {
        square(&pm, l.panel_origin(i), l.panel, 0).iter().filter(|p| p.2 == magenta).count()
    };
    // The border alone is 4 × (240 − 3) × 3 px of exact colour; the corner marker adds more.
    assert!(count(0) >= 4 * 237 * 3, "keyframe panel has {} border pixels", count(0));
    assert_eq!(count(1), 0);
    // The corner marker: the top-right corner just inside the border.
    let (x, y) = l.panel_origin(0);
    assert_eq!(rgb(&pm, x + l.panel - 8, y + 8), magenta);
}

#[test]
fn painter_draws_the_nearer_triangle_on_top_in_any_order() {
    // Two triangles with the same front-view projection (so they overlap everywhere) at
    // different depths and tilts: far n ∝ (1, −0.5, 4), near n ∝ (0, −2, 4), so their Lambert
    // shades differ.
    let pos = vec![
        [-1.0, -1.0, -1.0],
        [1.0, -1.0, -1.5],
        [0.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
        [1.0, -1.0, 1.0],
        [0.0, 1.0, 2.0],
    ];
    let (far, near) = ([0, 1, 2], [3, 4, 5]);
    let snaps = [Snapshot::new(&pos, 0.0, false)];
    let opts = SheetOptions::default().with_view(View::front()).with_floor(false);
    let l = SheetLayout::new(1, &opts).unwrap();
    let (x, y) = l.panel_origin(0);
    let (cx, cy) = (x + l.panel / 2, y + l.panel / 2);
    let at_centre = |tris: &[[usize; 3]]| {
        let pm = contact_sheet_pixmap(Geometry::Triangles(tris), &snaps, &opts).unwrap();
        rgb(&pm, cx, cy)
    };
    let (near_alone, far_alone) = (at_centre(&[near]), at_centre(&[far]));
    assert_ne!(near_alone, far_alone);
    assert_ne!(near_alone, WHITE);
    assert_eq!(at_centre(&[near, far]), near_alone);
    assert_eq!(at_centre(&[far, near]), near_alone);

    // Seen from behind (azimuth 180°) the other one is nearer.
    let back = opts.clone().with_view(View::new(180.0, 0.0));
    let behind = |tris: &[[usize; 3]]| {
        let pm = contact_sheet_pixmap(Geometry::Triangles(tris), &snaps, &back).unwrap();
        rgb(&pm, cx, cy)
    };
    assert_eq!(behind(&[near, far]), behind(&[far]));
    assert_eq!(behind(&[far, near]), behind(&[far]));
}

#[test]
fn same_input_gives_the_same_bytes() {
    let pos: Vec<[f64; 3]> =
        (0..30).map(|i| [(i as f64 * 0.7).sin(), (i as f64 * 1.3).cos(), i as f64 * 0.1]).collect();
    let tris: Vec<[usize; 3]> = (0..28).map(|i| [i, i + 1, i + 2]).collect();
    let snaps = [Snapshot::new(&pos, 0.0, true), Snapshot::new(&pos, 1.0, false)];
    let opts = SheetOptions::default().with_edges(true);
    let a = contact_sheet(Geometry::Triangles(&tris), &snaps, &opts).unwrap();
    let b = contact_sheet(Geometry::Triangles(&tris), &snaps, &opts).unwrap();
    assert_eq!(a, b);
}

/// Centroid `(x, y)` of the non-background pixels inside panel `i` (its frame excluded).
fn ink_centroid(pm: &Pixmap, l: &SheetLayout, i: usize) -> (f64, f64) {
    let ink: Vec<_> =
        square(pm, l.panel_origin(i), l.panel, 2).into_iter().filter(|p| p.2 != WHITE).collect();
    assert!(!ink.is_empty());
    let n = ink.len() as f64;
    (
        ink.iter().map(|p| f64::from(p.0)).sum::<f64>() / n,
        ink.iter().map(|p| f64::from(p.1)).sum::<f64>() / n,
    )
}

#[test]
fn a_translation_moves_the_drawing_in_the_common_frame() {
    // The unit triangle at x ∈ [0, 1], then translated by +3 in x: the union box is 4 × 1, so
    // the common scale is (240 − 2 · 19.2) / 4 = 50.4 px per unit (8% padding) and the drawing
    // moves 3 · 50.4 = 151.2 px right, not at all down.
    let a = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0]];
    let b: Vec<[f64; 3]> = a.iter().map(|p| [p[0] + 3.0, p[1], p[2]]).collect();
    let snaps = [Snapshot::new(&a, 0.0, false), Snapshot::new(&b, 1.0, false)];
    let opts = SheetOptions::default().with_view(View::front()).with_floor(false);
    let pm = contact_sheet_pixmap(Geometry::Triangles(&[[0, 1, 2]]), &snaps, &opts).unwrap();
    let l = SheetLayout::new(2, &opts).unwrap();
    let (c0, c1) = (ink_centroid(&pm, &l, 0), ink_centroid(&pm, &l, 1));
    // The two drawings differ only by the sub-pixel phase of their edges, which moves the
    // centroid of the touched pixels by well under one pixel.
    assert!((c1.0 - c0.0 - 151.2).abs() < 1.0, "shift {}", c1.0 - c0.0);
    assert!((c1.1 - c0.1).abs() < 1.0);

    // Rods too, and upwards in y (screen y grows downwards).
    let up: Vec<[f64; 3]> = a.iter().map(|p| [p[0], p[1] + 2.0, p[2]]).collect();
    let snaps = [Snapshot::new(&a, 0.0, false), Snapshot::new(&up, 1.0, false)];
    let pm = contact_sheet_pixmap(Geometry::Segments(&[[0, 1], [1, 2]]), &snaps, &opts).unwrap();
    let (c0, c1) = (ink_centroid(&pm, &l, 0), ink_centroid(&pm, &l, 1));
    // Box 1 × 3: scale (240 − 2 · 19.2) / 3 = 67.2 px per unit; 2 units up = 134.4 px.
    assert!((c0.1 - c1.1 - 134.4).abs() < 1.0, "shift {}", c0.1 - c1.1);
    assert!((c1.0 - c0.0).abs() < 1.0);
}

/// Mean x (relative to the strip) of the timeline pixels darker than the marker threshold.
fn marker_x(pm: &Pixmap, l: &SheetLayout, i: usize) -> f64 {
    let (x0, y0) = l.timeline_origin(i);
    let mut xs = Vec::new();
    for y in y0..y0 + l.timeline {
        for x in x0..x0 + l.panel {
            let [r, g, b] = rgb(pm, x, y);
            if u32::from(r) + u32::from(g) + u32::from(b) < 3 * 80 {
                xs.push(f64::from(x - x0));
            }
        }
    }
    assert!(!xs.is_empty(), "no marker in timeline {i}");
    xs.iter().sum::<f64>() / xs.len() as f64
}

#[test]
fn timeline_marks_the_panel_time_and_the_keyframes() {
    let pos = big_triangle();
    let snaps: Vec<Snapshot> =
        [0.0, 0.5, 1.0].iter().map(|&t| Snapshot::new(&pos, t, false)).collect();
    let kf: Rgb = [10, 200, 20];
    let opts = SheetOptions::default().with_keyframe_color(kf);
    let tri = [[0, 1, 2]];
    let pm = contact_sheet_pixmap(Geometry::Triangles(&tri), &snaps, &opts).unwrap();
    let l = SheetLayout::new(3, &opts).unwrap();
    let xs: Vec<f64> = (0..3).map(|i| marker_x(&pm, &l, i)).collect();
    // The marker of t = 0.5 is at the middle of the strip (the marker is symmetric about its
    // time; 0.5 px for the pixel centres' offset), and the markers run left to right.
    assert!((xs[1] - 119.5).abs() < 1.0, "{xs:?}");
    assert!(xs[0] < xs[1] - 80.0 && xs[2] > xs[1] + 80.0, "{xs:?}");
    // No keyframes anywhere: no keyframe colour in the strips.
    let kf_pixels = |pm: &Pixmap, i: usize| {
        let (x0, y0) = l.timeline_origin(i);
        (y0..y0 + l.timeline)
            .flat_map(|y| (x0..x0 + l.panel).map(move |x| (x, y)))
            .filter(|&(x, y)| rgb(pm, x, y) == kf)
            .count()
    };
    assert_eq!(kf_pixels(&pm, 1), 0);
    // Keyframe times given: diamonds in every strip, also of non-keyframe panels; and a time
    // range that puts t = 0.5 at the left end moves that marker there.
    let opts = opts.with_keyframe_times([0.25, 0.75]).with_time_range(0.5, 1.5);
    let pm = contact_sheet_pixmap(Geometry::Triangles(&tri), &snaps, &opts).unwrap();
    assert!(kf_pixels(&pm, 1) > 20);
    assert!((marker_x(&pm, &l, 0) - marker_x(&pm, &l, 1)).abs() < 1e-9);
    // Default keyframe times: those of the snapshots flagged as keyframes.
    let flagged = [snaps[0], Snapshot::new(&pos, 0.5, true), snaps[2]];
    let opts = SheetOptions::default().with_keyframe_color(kf);
    let pm = contact_sheet_pixmap(Geometry::Triangles(&tri), &flagged, &opts).unwrap();
    assert!(kf_pixels(&pm, 0) > 20);
}

#[test]
fn degenerate_geometry_still_renders() {
    let same = vec![[2.0, 3.0, 4.0]; 4];
    let snaps = [Snapshot::new(&same, 0.0, true), Snapshot::new(&same, 0.0, false)];
    let tris = [[0, 1, 2], [1, 2, 3], [0, 0, 0]];
    for view in [View::default(), View::front()] {
        let opts = SheetOptions::default().with_view(view);
        contact_sheet(Geometry::Triangles(&tris), &snaps, &opts).unwrap();
        contact_sheet(Geometry::Triangles(&[]), &snaps, &opts).unwrap();
        // Coincident rod points: the dots are drawn at the panel centre.
        let pm = contact_sheet_pixmap(Geometry::Segments(&[[0, 1], [2, 2]]), &snaps, &opts);
        let pm = pm.unwrap();
        let l = SheetLayout::new(2, &opts).unwrap();
        let (x, y) = l.panel_origin(1);
        assert_ne!(rgb(&pm, x + l.panel / 2, y + l.panel / 2), WHITE);
    }
    // Collinear points: zero-area triangles, drawn as nothing; a line of points seen end-on.
    let line: Vec<[f64; 3]> = (0..4).map(|i| [0.0, 0.0, i as f64]).collect();
    let snaps = [Snapshot::new(&line, 0.0, false)];
    let opts = SheetOptions::default().with_view(View::front()).with_floor(false);
    let pm = contact_sheet_pixmap(Geometry::Triangles(&[[0, 1, 2], [1, 2, 3]]), &snaps, &opts);
    let pm = pm.unwrap();
    let l = SheetLayout::new(1, &opts).unwrap();
    assert!(square(&pm, l.panel_origin(0), l.panel, 1).iter().all(|p| p.2 == WHITE));
}

#[test]
fn the_picture_does_not_depend_on_the_units() {
    // Scaling by a power of two is exact through the normalisation, so the pixels agree bit
    // for bit at 2⁹⁰⁰ (coordinates near 1e271).
    let base: Vec<[f64; 3]> =
        vec![[0.0, 0.0, 0.0], [1.0, 0.2, 0.3], [0.4, 1.1, -0.5], [1.3, 1.0, 0.8]];
    let tris = [[0, 1, 2], [1, 3, 2]];
    let render = |pos: &[[f64; 3]]| {
        let snaps = [Snapshot::new(pos, 0.0, false), Snapshot::new(pos, 1.0, true)];
        contact_sheet_pixmap(Geometry::Triangles(&tris), &snaps, &SheetOptions::default()).unwrap()
    };
    let big: Vec<[f64; 3]> = base.iter().map(|p| p.map(|c| c * 2f64.powi(900))).collect();
    assert_eq!(render(&base).data(), render(&big).data());
    // Near the ends of the f64 range (±f64::MAX, subnormals) the picture is still drawn.
    let l = SheetLayout::new(2, &SheetOptions::default()).unwrap();
    let (x, y) = l.panel_origin(0);
    let huge: Vec<[f64; 3]> = big_triangle().iter().map(|p| p.map(|c| c * f64::MAX)).collect();
    let tiny: Vec<[f64; 3]> = big_triangle().iter().map(|p| p.map(|c| c * 1e-310)).collect();
    for pos in [huge, tiny] {
        let snaps = [Snapshot::new(&pos, 0.0, false), Snapshot::new(&pos, 1.0, false)];
        let opts = SheetOptions::default().with_view(View::front());
        let pm = contact_sheet_pixmap(Geometry::Triangles(&[[0, 1, 2]]), &snaps, &opts).unwrap();
        assert_ne!(rgb(&pm, x + l.panel / 2, y + l.panel / 2), WHITE);
    }
}

#[test]
fn shadows_fall_on_the_floor_below_a_lifted_object() {
    // A horizontal triangle on the floor (y = 0), then lifted to y = 1.
    let low = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
    let high: Vec<[f64; 3]> = low.iter().map(|p| [p[0], 1.0, p[2]]).collect();
    let snaps = [Snapshot::new(&low, 0.0, false), Snapshot::new(&high, 1.0, false)];
    let tri = [[0, 1, 2]];
    let l = SheetLayout::new(2, &SheetOptions::default()).unwrap();
    let changed = |view: View, panel: usize| {
        let on = SheetOptions::default().with_view(view);
        let off = on.clone().with_shadow(false);
        let a = contact_sheet_pixmap(Geometry::Triangles(&tri), &snaps, &on).unwrap();
        let b = contact_sheet_pixmap(Geometry::Triangles(&tri), &snaps, &off).unwrap();
        let (sa, sb) = (
            square(&a, l.panel_origin(panel), l.panel, 0),
            square(&b, l.panel_origin(panel), l.panel, 0),
        );
        let diff: Vec<(u32, u32)> =
            sa.iter().zip(&sb).filter(|(p, q)| p.2 != q.2).map(|(p, _)| (p.0, p.1)).collect();
        diff
    };
    // Three-quarter view: the lifted triangle casts a shadow of many pixels, below it on the
    // screen; the one on the floor covers its own shadow but for its anti-aliased edge pixels,
    // which blend with the shadow instead of the floor: a band about 2 px wide along a
    // perimeter of about 250 px (measured: ~480 against ~2900 for the lifted one's shadow).
    let lifted = changed(View::default(), 1);
    assert!(lifted.len() > 2000, "{} shadow pixels", lifted.len());
    let grounded = changed(View::default(), 0);
    assert!(grounded.len() < lifted.len() / 4, "{} vs {}", grounded.len(), lifted.len());
    // The shadow is below the lifted triangle on the screen (screen y grows downwards): the
    // triangle's pixels are those that differ from a sheet without elements.
    let opts = SheetOptions::default().with_shadow(false);
    let with = contact_sheet_pixmap(Geometry::Triangles(&tri), &snaps, &opts).unwrap();
    let without = contact_sheet_pixmap(Geometry::Triangles(&[]), &snaps, &opts).unwrap();
    let (a, b) = (
        square(&with, l.panel_origin(1), l.panel, 0),
        square(&without, l.panel_origin(1), l.panel, 0),
    );
    let object: Vec<f64> =
        a.iter().zip(&b).filter(|(p, q)| p.2 != q.2).map(|(p, _)| f64::from(p.1)).collect();
    let object_y = object.iter().sum::<f64>() / object.len() as f64;
    let shadow_y = lifted.iter().map(|p| f64::from(p.1)).sum::<f64>() / lifted.len() as f64;
    assert!(shadow_y > object_y + 20.0, "shadow at y {shadow_y}, object at {object_y}");
    // Front view: the floor is seen edge-on, so no shadow at all.
    assert!(changed(View::front(), 1).is_empty());
}

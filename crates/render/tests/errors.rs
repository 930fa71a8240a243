//! Every error variant, from the input that causes it, with the context it names; none of
//! them panics.

use render::{
    Error, Geometry, MAX_PANEL_SIZE, MAX_PIXELS, SheetLayout, SheetOptions, Snapshot, View,
};
use render::{contact_sheet, contact_sheet_pixmap};

fn tri() -> Vec<[f64; 3]> {
    vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
}

const T: Geometry<'static> = Geometry::Triangles(&[[0, 1, 2]]);

fn err(geometry: Geometry, snaps: &[Snapshot], opts: &SheetOptions) -> Error {
    let e = contact_sheet(geometry, snaps, opts).unwrap_err();
    // Both entry points validate the same way.
    assert_eq!(contact_sheet_pixmap(geometry, snaps, opts).unwrap_err().to_string(), e.to_string());
    e
}

#[test]
fn input_errors_name_where_the_problem_is() {
    let ok = tri();
    let opts = SheetOptions::default();
    assert_eq!(err(T, &[], &opts), Error::NoSnapshots);

    let short = vec![[0.0; 3]; 2];
    let snaps = [
        Snapshot::new(&ok, 0.0, false),
        Snapshot::new(&ok, 1.0, false),
        Snapshot::new(&short, 2.0, false),
    ];
    let e = err(T, &snaps, &opts);
    assert_eq!(e, Error::SnapshotLength { snapshot: 2, len: 2, expected: 3 });
    assert!(e.to_string().contains("snapshot 2"));

    let snaps = [Snapshot::new(&ok, 0.0, false)];
    let e = err(Geometry::Triangles(&[[0, 1, 2], [0, 5, 1]]), &snaps, &opts);
    assert_eq!(e, Error::IndexOutOfRange { element: 1, index: 5, points: 3 });
    assert!(e.to_string().contains("element 1") && e.to_string().contains("point 5"));
    let e = err(Geometry::Segments(&[[3, 0]]), &snaps, &opts);
    assert_eq!(e, Error::IndexOutOfRange { element: 0, index: 3, points: 3 });

    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut p = tri();
        p[2][1] = bad;
        let snaps = [Snapshot::new(&ok, 0.0, false), Snapshot::new(&p, 1.0, false)];
        assert_eq!(err(T, &snaps, &opts), Error::NonFiniteCoordinate { snapshot: 1, point: 2 });
    }

    let snaps = [Snapshot::new(&ok, 0.0, false), Snapshot::new(&ok, f64::INFINITY, false)];
    assert!(matches!(err(T, &snaps, &opts), Error::NonFiniteTime { snapshot: 1, .. }));

    let snaps = [Snapshot::new(&ok, 0.0, false)];
    let o = SheetOptions::default().with_keyframe_times([0.0, f64::NAN]);
    assert!(matches!(err(T, &snaps, &o), Error::NonFiniteKeyframeTime { index: 1, .. }));
    let o = SheetOptions::default().with_time_range(1.0, 0.0);
    assert_eq!(err(T, &snaps, &o), Error::InvalidTimeRange { start: 1.0, end: 0.0 });
    let o = SheetOptions::default().with_time_range(0.0, f64::NAN);
    assert!(matches!(err(T, &snaps, &o), Error::InvalidTimeRange { .. }));
    // An empty range (start = end) is fine: every marker sits in the middle.
    contact_sheet(T, &snaps, &SheetOptions::default().with_time_range(1.0, 1.0)).unwrap();

    let o = SheetOptions::default().with_view(View::new(30.0, f64::NAN));
    assert!(matches!(err(T, &snaps, &o), Error::NonFiniteView { .. }));
}

#[test]
fn size_errors_are_caught_before_allocating() {
    let ok = tri();
    let snaps: Vec<Snapshot> = (0..5).map(|i| Snapshot::new(&ok, i as f64, false)).collect();
    let o = SheetOptions::default().with_panel_size(0);
    assert_eq!(err(T, &snaps, &o), Error::ZeroPanelSize);
    let o = SheetOptions::default().with_panel_size(MAX_PANEL_SIZE + 1);
    assert_eq!(
        err(T, &snaps, &o),
        Error::PanelTooLarge { size: MAX_PANEL_SIZE + 1, max: MAX_PANEL_SIZE }
    );
    let o = SheetOptions::default().with_columns(0);
    assert_eq!(err(T, &snaps, &o), Error::ZeroColumns);
    // Five 4096 px panels in a row: 5 · 4096 + 6 · 12 = 20 552 by 4096 + 512 + 24 = 4 632 px,
    // ≈ 95 Mpx > 2²⁶.
    let o = SheetOptions::default().with_panel_size(MAX_PANEL_SIZE);
    let e = err(T, &snaps, &o);
    assert_eq!(e, Error::ImageTooLarge { width: 20_552, height: 4_632, max_pixels: MAX_PIXELS });
    // The cap is inclusive: 2 × 2 panels of 4096 px with no margin or timeline are 8192² = 2²⁶
    // px exactly; one pixel of margin more is over.
    let o = o.with_columns(2).with_margin(0).with_timeline(false);
    assert_eq!(SheetLayout::new(4, &o).unwrap().width, 8192);
    assert!(matches!(SheetLayout::new(4, &o.with_margin(1)), Err(Error::ImageTooLarge { .. })));
    // An absurd margin saturates instead of overflowing.
    let o = SheetOptions::default().with_margin(u32::MAX);
    assert!(matches!(err(T, &snaps, &o), Error::ImageTooLarge { .. }));
    // Many snapshots: the cap, not the allocator, says no (70 000 panels of 240 px).
    let many: Vec<Snapshot> = (0..70_000).map(|i| Snapshot::new(&ok, i as f64, false)).collect();
    assert!(matches!(err(T, &many, &SheetOptions::default()), Error::ImageTooLarge { .. }));
}

//! The crate's single error type. Every variant is a property of the input and is detected
//! before any pixel is drawn; each says where the problem is (which snapshot, point, element or
//! option), so a caller can point the user at it. Nothing in this crate panics on user data.

/// Result alias of `render`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Errors of validating the geometry, the snapshots and the sheet options.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The snapshot list is empty: a sheet needs at least one panel.
    #[error("no snapshots to draw")]
    NoSnapshots,
    /// A snapshot has a different number of points from snapshot 0 (all snapshots are poses of
    /// one model).
    #[error("snapshot {snapshot} has {len} points, snapshot 0 has {expected}")]
    SnapshotLength {
        /// Index of the offending snapshot.
        snapshot: usize,
        /// Its number of points.
        len: usize,
        /// The number of points of snapshot 0.
        expected: usize,
    },
    /// An element (triangle or segment) names a point that does not exist.
    #[error("element {element} refers to point {index}, but the snapshots have {points} points")]
    IndexOutOfRange {
        /// Index of the element in the geometry's list.
        element: usize,
        /// The out-of-range point index it holds.
        index: usize,
        /// The number of points of every snapshot.
        points: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("snapshot {snapshot}, point {point}: a coordinate is not finite")]
    NonFiniteCoordinate {
        /// Index of the snapshot.
        snapshot: usize,
        /// Index of the point in it.
        point: usize,
    },
    /// A snapshot's time is NaN or infinite.
    #[error("snapshot {snapshot}: time {time} is not finite")]
    NonFiniteTime {
        /// Index of the snapshot.
        snapshot: usize,
        /// Its time.
        time: f64,
    },
    /// An entry of [`SheetOptions::keyframe_times`](crate::SheetOptions::keyframe_times) is NaN
    /// or infinite.
    #[error("keyframe time {index} is {time}, not finite")]
    NonFiniteKeyframeTime {
        /// Index in `keyframe_times`.
        index: usize,
        /// The value.
        time: f64,
    },
    /// [`SheetOptions::time_range`](crate::SheetOptions::time_range) is not finite or has
    /// `start > end`.
    #[error("time range [{start}, {end}] is not a finite interval with start ≤ end")]
    InvalidTimeRange {
        /// Start of the range.
        start: f64,
        /// End of the range.
        end: f64,
    },
    /// A view angle is NaN or infinite.
    #[error("view angles must be finite (azimuth {azimuth_deg}°, elevation {elevation_deg}°)")]
    NonFiniteView {
        /// The azimuth given, degrees.
        azimuth_deg: f64,
        /// The elevation given, degrees.
        elevation_deg: f64,
    },
    /// The panel size is 0 px.
    #[error("panel size is 0 px")]
    ZeroPanelSize,
    /// The panel size exceeds [`MAX_PANEL_SIZE`](crate::MAX_PANEL_SIZE).
    #[error("panel size {size} px exceeds the cap of {max} px")]
    PanelTooLarge {
        /// The size asked for, px.
        size: u32,
        /// The cap, px.
        max: u32,
    },
    /// [`SheetOptions::columns`](crate::SheetOptions::columns) is `Some(0)`.
    #[error("the sheet needs at least one column")]
    ZeroColumns,
    /// The whole sheet would exceed [`MAX_PIXELS`](crate::MAX_PIXELS).
    #[error("the sheet would be {width} × {height} px, over the cap of {max_pixels} pixels")]
    ImageTooLarge {
        /// Width the layout asks for, px.
        width: u64,
        /// Height the layout asks for, px.
        height: u64,
        /// The cap on width × height.
        max_pixels: u64,
    },
    /// The PNG encoder failed (it writes to memory, so this means a bug in the encoder, not
    /// bad input; kept as an error rather than a panic).
    #[error("PNG encoding failed: {0}")]
    Png(String),
}

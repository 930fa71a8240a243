//! The three kinds of patch of the layout (thesis §4.4): face, fillet and node patches. Its own
//! module so that [`crate::fillets`] and [`crate::layout`] both use it without depending on each
//! other.

/// The kind of a patch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PatchKind {
    /// A flat face patch (a primitive).
    Face,
    /// A fillet patch along a feature edge.
    Fillet,
    /// A node patch around a node point.
    Node,
}

impl PatchKind {
    /// Lower-case name (`"face"`, `"fillet"`, `"node"`), the JSON spelling.
    pub fn name(self) -> &'static str {
        match self {
            PatchKind::Face => "face",
            PatchKind::Fillet => "fillet",
            PatchKind::Node => "node",
        }
    }
}

//! # patchlayout
//!
//! The feature graph and the patch layout of CAD meshes from their principal curvatures
//! (thesis chapter 4, Algorithm 3 and §4.3–4.4; the curvature is [`mesh_core::curvature`]).
//!
//! Pipeline ([`patch_layout`]):
//! 1. [`mesh_core::curvature::face_curvature`]: per-triangle principal curvatures from the
//!    Hildebrandt–Polthier shape operator (§4.3.1);
//! 2. [`primitives`]: flat primitives `|κmax| < τ`;
//! 3. [`region_growing`]: priority-queue region growing over the whole mesh;
//! 4. [`feature_graph`]: node points and feature edges (region boundaries);
//! 5. [`layout`]: offset nodes ([`nearest`]), node curves ([`plane_slice`]), face / fillet / node
//!    patches and the layout [`curves`].
//!
//! Thresholds default to multiples of a reference curvature measured on the mesh
//! ([`thresholds`]). Feature edges are smoothed by descent on the alignment energy (eq. 4.2,
//! [`smoothing`]); offset curves come from the distance function along them
//! ([`offset_curves`], straightest-geodesic rays from [`geodesic_trace`]). Not implemented (see
//! `docs/patchlayout.md`): labelling by the offset curves (face patches are the primitives),
//! shortest (rather than straightest) geodesic connections between smoothed samples, and fast
//! marching (Dijkstra, as in the thesis).
//!
//! ```
//! use mesh_core::generate::{rounded_box, RoundedBoxParams};
//! let mesh = rounded_box(&RoundedBoxParams::default())?.mesh;
//! let layout = patchlayout::patch_layout(&mesh, &patchlayout::LayoutOptions::default(),
//!     &mesh_core::NoProgress)?;
//! assert_eq!(layout.patches.counts, [6, 12, 8]);
//! # Ok::<(), patchlayout::Error>(())
//! ```

pub mod curves;
pub mod error;
pub mod feature_graph;
pub mod fillets;
pub mod geodesic_trace;
pub mod layout;
pub mod nearest;
pub mod offset_curves;
pub mod offset_nodes;
pub mod patch_kind;
pub mod pipeline;
pub mod plane_slice;
pub mod primitives;
pub mod region_growing;
pub mod smoothing;
pub mod thresholds;

pub use error::{Error, Result};
pub use layout::Patches;
pub use patch_kind::PatchKind;
pub use pipeline::{Layout, LayoutOptions, patch_layout};

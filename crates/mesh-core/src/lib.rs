//! # mesh-core
//!
//! The base crate of the `modal` workspace: validated triangle and tetrahedral meshes
//! ([`TriMesh`], [`TetMesh`]), their topology ([`Topology`]), discrete differential geometry
//! (areas, face normals, angles and cotan weights in [`geometry`], masses in [`mass`]; vertex
//! normals, dihedral angles, the cotan mean curvature and the Hildebrandt–Polthier principal
//! curvatures in [`curvature`]), sparse assembly into faer matrices with MatrixMarket I/O, mesh
//! file I/O by extension ([`io`]), an explicit [`repair`] step, and the parametrised surface and
//! solid generators used as test oracles ([`generate`]).
//!
//! Conventions (see `docs/architecture.md`): `f64` throughout, `nalgebra` for small geometry,
//! `faer` for sparse matrices, counter-clockwise triangles, 0-based indices.
//!
//! ```
//! use mesh_core::{generate, Topology};
//! let sphere = generate::icosphere(&generate::IcosphereParams { subdivisions: 2, radius: 1.0 })
//!     .unwrap()
//!     .mesh;
//! let topo = Topology::new(&sphere);
//! assert_eq!(topo.euler_characteristic(), 2);
//! ```

pub mod attributes;
pub mod color;
pub mod curvature;
pub mod error;
pub mod generate;
pub mod geometry;
pub mod io;
pub mod mass;
pub mod mtx;
mod parallel;
pub mod repair;
pub mod sparse;
pub mod stiffness;
pub mod tetmesh;
pub mod topology;
pub mod trimesh;

pub use attributes::{ScalarField, VertexAttributes};
pub use eigen::{progress, rng};
pub use error::{Error, Location, Result};
pub use progress::{NoProgress, Progress};
pub use tetmesh::TetMesh;
pub use topology::Topology;
pub use trimesh::{DEGENERACY_TOLERANCE, TriMesh, Vec3};

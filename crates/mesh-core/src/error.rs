//! The crate's single error type.
//!
//! Every variant carries enough context (element index, file path, line or byte offset) for a user
//! to find and fix the offending input.

use std::fmt;
use std::path::PathBuf;

/// Result alias used throughout `mesh-core`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Where in a file a parse error was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// A 1-based line number of a text file.
    Line(usize),
    /// A 0-based byte offset into a binary file.
    Byte(u64),
    /// The error concerns the file as a whole (for example a missing section).
    File,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Byte(b) => write!(f, "byte {b}"),
            Location::File => write!(f, "file"),
        }
    }
}

/// Errors of mesh construction, validation, I/O, sparse assembly and generators.
///
/// Validation errors name the element (triangle or tetrahedron index, 0-based) or vertex; file
/// errors name the path and the line or byte offset. To fix validation errors in data you do not
/// control, run [`crate::repair`] explicitly.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {vertex}: coordinate {axis} is not finite ({value})")]
    NonFiniteCoordinate {
        /// Vertex index.
        vertex: usize,
        /// Axis 0, 1 or 2.
        axis: usize,
        /// The offending value.
        value: f64,
    },
    /// An element refers to a vertex that does not exist.
    #[error(
        "{kind} {element}: vertex index {index} is out of range (the mesh has {n_vertices} vertices)"
    )]
    IndexOutOfRange {
        /// "triangle" or "tetrahedron".
        kind: &'static str,
        /// Element index.
        element: usize,
        /// The offending vertex index.
        index: usize,
        /// Number of vertices in the mesh.
        n_vertices: usize,
    },
    /// An element uses the same vertex twice.
    #[error("{kind} {element}: vertex {vertex} appears more than once")]
    RepeatedVertex {
        /// "triangle" or "tetrahedron".
        kind: &'static str,
        /// Element index.
        element: usize,
        /// The repeated vertex.
        vertex: usize,
    },
    /// A triangle has (numerically) zero area.
    #[error(
        "triangle {element}: zero area ({area:e}; vertices {vertices:?}); repair the mesh (mesh_core::repair, or --repair in the modal CLI) to drop it"
    )]
    DegenerateTriangle {
        /// Triangle index.
        element: usize,
        /// Its area.
        area: f64,
        /// Its vertex indices.
        vertices: [usize; 3],
    },
    /// A tetrahedron has (numerically) zero volume.
    #[error(
        "tetrahedron {element}: zero volume ({volume:e}; vertices {vertices:?}); repair the mesh (mesh_core::repair, or --repair in the modal CLI) to drop it"
    )]
    DegenerateTetrahedron {
        /// Tetrahedron index.
        element: usize,
        /// Its signed volume.
        volume: f64,
        /// Its vertex indices.
        vertices: [usize; 4],
    },
    /// A mesh has no elements.
    #[error("the mesh has no {kind}s")]
    Empty {
        /// "triangle" or "tetrahedron".
        kind: &'static str,
    },
    /// A file could not be parsed.
    #[error("{}: {location}: {reason}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Line or byte offset.
        location: Location,
        /// What is wrong.
        reason: String,
    },
    /// A file's content was parsed but the mesh it describes is invalid.
    #[error("{}: {source}", path.display())]
    InvalidMeshInFile {
        /// The file.
        path: PathBuf,
        /// The validation error.
        #[source]
        source: Box<Error>,
    },
    /// An operating-system I/O error.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file extension does not name a supported format, or the format cannot hold this data.
    #[error("{}: {reason}", path.display())]
    UnsupportedFormat {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A generator or algorithm parameter is out of its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Parameter name, as spelled in the API and the CLI.
        name: &'static str,
        /// Why it is invalid and what range is accepted.
        reason: String,
    },
    /// Two arrays that must have the same length do not.
    #[error("{what}: expected length {expected}, got {got}")]
    LengthMismatch {
        /// What was being checked.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// An edge shared by three or more triangles: the dihedral angle is undefined (the
    /// Hildebrandt–Polthier shape operator of [`crate::curvature`] needs a manifold mesh).
    #[error(
        "edge {edge} (vertices {a}–{b}) is shared by {faces} triangles: the shape operator needs a manifold mesh (boundaries are allowed)"
    )]
    NonManifoldEdge {
        /// Edge index (`Topology::edges` order).
        edge: usize,
        /// First vertex.
        a: usize,
        /// Second vertex.
        b: usize,
        /// Number of incident triangles.
        faces: usize,
    },
    /// Two neighbouring triangles are oriented inconsistently: the dihedral angle has no sign.
    #[error(
        "edge {edge} (vertices {a}–{b}): its two triangles {f1} and {f2} are oriented inconsistently (orient the mesh first)"
    )]
    InconsistentOrientation {
        /// Edge index.
        edge: usize,
        /// First vertex.
        a: usize,
        /// Second vertex.
        b: usize,
        /// First triangle.
        f1: usize,
        /// Second triangle.
        f2: usize,
    },
    /// Sparse matrix assembly failed (an index outside the declared shape).
    #[error("sparse assembly: {reason}")]
    Sparse {
        /// Why.
        reason: String,
    },
}

impl Error {
    /// Attach a file path to a validation error raised while loading that file.
    pub fn in_file(self, path: impl Into<PathBuf>) -> Error {
        match self {
            e @ (Error::Parse { .. }
            | Error::Io { .. }
            | Error::InvalidMeshInFile { .. }
            | Error::UnsupportedFormat { .. }) => e,
            e => Error::InvalidMeshInFile { path: path.into(), source: Box::new(e) },
        }
    }

    /// Shorthand for a [`Error::Parse`] error.
    pub fn parse(path: impl Into<PathBuf>, location: Location, reason: impl Into<String>) -> Error {
        Error::Parse { path: path.into(), location, reason: reason.into() }
    }
}

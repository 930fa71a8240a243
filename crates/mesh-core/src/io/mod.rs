//! Mesh file I/O, with the format chosen by file extension.
//!
//! | format | extensions | reads | writes | attributes kept |
//! |---|---|---|---|---|
//! | Wavefront OBJ | `.obj` | triangle mesh (polygons fan-triangulated) | triangle mesh | normals (`vn`), RGB colours (`v x y z r g b`) |
//! | Stanford PLY | `.ply` | ASCII and both binary encodings | all three encodings | normals, RGBA colours, every scalar field (as `double`) |
//! | Object File Format | `.off` | `OFF`, `COFF`, `NOFF`, `CNOFF` (ASCII) | the same | normals, RGBA colours |
//! | glTF 2.0 | `.gltf`, `.glb` | every triangle primitive of the scene, node transforms applied | one mesh, one node | normals, colours, scalar fields as `_NAME` (all `f32`) |
//! | Gmsh | `.msh` | ASCII v2.2 and v4.1: tetrahedra, or triangles when there are no tetrahedra | v2.2 or v4.1 | none |
//! | TetGen | `.node` + `.ele` | tetrahedral mesh, 0- or 1-based | tetrahedral mesh (1-based) | scalar fields as node attributes |
//!
//! Reading has two stages. [`read_raw`] / [`read_bytes_raw`] parse the file into a
//! [`RawMeshFile`]: syntax errors, truncation and indices out of range are errors here, but the
//! elements are not validated, so a file with degenerate or duplicate elements, repeated
//! vertices or non-finite coordinates still loads. [`RawMeshFile::validate`] then checks it with
//! [`TriMesh::new`] / [`TetMesh::new`], and [`RawMeshFile::repair`] instead cleans it explicitly
//! with [`crate::repair`], keeping the attributes per vertex. [`read`] is `read_raw(path)?
//! .validate()`. Every error names the file and, for syntax errors, the line (text) or byte offset
//! (binary). Malformed input never panics, and counts declared in headers are checked against the
//! data actually present before anything is allocated for them.
//!
//! Writing a [`TetMesh`] to a surface format (OBJ, PLY, OFF, glTF) writes its boundary surface
//! ([`TetMesh::boundary_faces`]) with the interior vertices removed (attributes follow the kept
//! vertices). Attributes a format cannot hold are silently not written (see the table). Files are
//! written through [`write_atomic`], so a failed write never leaves a half-written file behind.
//!
//! ```no_run
//! use mesh_core::io;
//! use std::path::Path;
//! let (mesh, attributes) = io::read_tri(Path::new("bunny.obj"))?;
//! io::write_tri(Path::new("bunny.ply"), &mesh, &attributes)?;
//!
//! // A scanned file with a zero-area triangle: `read` refuses it, `repair` cleans it.
//! let raw = io::read_raw(Path::new("scan.obj"))?;
//! let (file, report) = raw.repair(&mesh_core::repair::RepairOptions::default())?;
//! println!("dropped degenerate triangles {:?}", report.degenerate_elements);
//! io::write(Path::new("scan_clean.obj"), &file.mesh, &file.attributes, &Default::default())?;
//! # Ok::<(), mesh_core::Error>(())
//! ```

pub mod gltf;
pub mod gltf_morph;
pub mod msh;
pub mod obj;
pub mod off;
pub mod ply;
pub mod tetgen;

mod surface;
mod text;

use crate::attributes::{ScalarField, VertexAttributes};
use crate::error::{Error, Result};
use crate::repair::{RepairOptions, RepairReport, repair_tets, repair_triangles};
use crate::tetmesh::TetMesh;
use crate::trimesh::{TriMesh, Vec3};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A mesh read from a file: either a triangle mesh or a tetrahedral mesh.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyMesh {
    /// A triangle (surface) mesh, from OBJ, PLY, OFF, glTF, or a `.msh` file without tetrahedra.
    Tri(TriMesh),
    /// A tetrahedral (volume) mesh, from `.msh` or TetGen `.node`/`.ele`.
    Tet(TetMesh),
}

impl AnyMesh {
    /// Vertex positions.
    pub fn positions(&self) -> &[Vec3] {
        match self {
            AnyMesh::Tri(m) => m.positions(),
            AnyMesh::Tet(m) => m.positions(),
        }
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.positions().len()
    }

    /// Number of elements (triangles or tetrahedra).
    pub fn n_elements(&self) -> usize {
        match self {
            AnyMesh::Tri(m) => m.n_triangles(),
            AnyMesh::Tet(m) => m.n_tets(),
        }
    }

    /// `"triangle mesh"` or `"tetrahedral mesh"`, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            AnyMesh::Tri(_) => "triangle mesh",
            AnyMesh::Tet(_) => "tetrahedral mesh",
        }
    }
}

impl From<TriMesh> for AnyMesh {
    fn from(m: TriMesh) -> Self {
        AnyMesh::Tri(m)
    }
}

impl From<TetMesh> for AnyMesh {
    fn from(m: TetMesh) -> Self {
        AnyMesh::Tet(m)
    }
}

/// The content of a mesh file: the mesh and its per-vertex attributes (one entry per vertex of
/// `mesh` in every present array).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshFile {
    /// The mesh.
    pub mesh: AnyMesh,
    /// Normals, colours and scalar fields found in the file (empty when it has none).
    pub attributes: VertexAttributes,
    /// Tetrahedra whose vertex order the reader reversed to make every signed volume positive
    /// ([`crate::tetmesh::orient_positive`]); 0 for triangle meshes.
    pub reoriented_tets: usize,
}

impl MeshFile {
    /// The triangle mesh and its attributes; a tetrahedral mesh is an
    /// [`Error::UnsupportedFormat`] error naming `path` (the file this came from).
    pub fn into_tri(self, path: &Path) -> Result<(TriMesh, VertexAttributes)> {
        match self.mesh {
            AnyMesh::Tri(m) => Ok((m, self.attributes)),
            AnyMesh::Tet(_) => Err(Error::UnsupportedFormat {
                path: path.to_path_buf(),
                reason:
                    "the file holds a tetrahedral mesh, not a triangle mesh (read it with io::read \
                     or io::read_tet; TetMesh::surface gives its boundary)"
                        .into(),
            }),
        }
    }

    /// The tetrahedral mesh (attributes dropped); a triangle mesh is an
    /// [`Error::UnsupportedFormat`] error naming `path`.
    pub fn into_tet(self, path: &Path) -> Result<TetMesh> {
        match self.mesh {
            AnyMesh::Tet(m) => Ok(m),
            AnyMesh::Tri(_) => Err(Error::UnsupportedFormat {
                path: path.to_path_buf(),
                reason: "the file holds a triangle mesh, not a tetrahedral mesh".into(),
            }),
        }
    }
}

/// Elements as read, before validation: vertex-index triples or quadruples (0-based).
#[derive(Debug, Clone, PartialEq)]
pub enum RawElements {
    /// Triangles (OBJ, PLY, OFF, glTF, or a `.msh` file without tetrahedra).
    Triangles(Vec<[usize; 3]>),
    /// Tetrahedra (`.msh`, TetGen).
    Tetrahedra(Vec<[usize; 4]>),
}

impl RawElements {
    /// Number of elements.
    pub fn len(&self) -> usize {
        match self {
            RawElements::Triangles(t) => t.len(),
            RawElements::Tetrahedra(t) => t.len(),
        }
    }

    /// True when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A file's content before [`TriMesh`] / [`TetMesh`] validation, as [`read_raw`] returns it.
///
/// What the parsers have already checked: the syntax, every declared count, and every element
/// index (each is below `positions.len()`; OBJ, OFF, PLY, glTF, Gmsh and TetGen all reject an
/// out-of-range index as a parse error). What is *not* checked yet, so that the file can be
/// loaded and then repaired: degenerate elements (zero area or volume, see
/// [`crate::DEGENERACY_TOLERANCE`]), elements repeating a vertex, duplicate elements, coincident
/// and unreferenced vertices, an empty element list, and non-finite coordinates (NaN or
/// infinite, as `nan` / `inf` in a text file or a NaN in a binary one): those are errors only in
/// [`RawMeshFile::validate`], while [`RawMeshFile::repair`] drops the elements touching a
/// non-finite vertex and then the vertex itself.
///
/// Every present attribute array has one entry per position. The fields are public, so a
/// `RawMeshFile` may also be built by hand (for example from an in-memory array) to be validated
/// or repaired; both then check the attribute lengths and the element indices.
#[derive(Debug, Clone, PartialEq)]
pub struct RawMeshFile {
    /// Vertex positions, in file order (unreferenced and coincident vertices included).
    pub positions: Vec<Vec3>,
    /// The elements, in file order (polygons already fan-triangulated).
    pub elements: RawElements,
    /// Normals, colours and scalar fields, one entry per position in every present array.
    pub attributes: VertexAttributes,
    /// The file the content was read from, named in every error of [`RawMeshFile::validate`] and
    /// [`RawMeshFile::repair`]. For a TetGen pair it is the `.node` file, and errors about the
    /// tetrahedra name the `.ele` file of the pair instead (found by changing the extension).
    pub path: PathBuf,
}

impl RawMeshFile {
    /// Validate the content with [`TriMesh::new`] / [`TetMesh::new`]: exactly what [`read`] does
    /// after parsing. The first violation is returned as [`Error::InvalidMeshInFile`] naming the
    /// file and wrapping the error that names the element or vertex
    /// ([`Error::DegenerateTriangle`], [`Error::NonFiniteCoordinate`], …). An attribute array
    /// whose length differs from the number of positions is an [`Error::LengthMismatch`] (in the
    /// same wrapper); parsed files never have one.
    pub fn validate(self) -> Result<MeshFile> {
        let RawMeshFile { positions, elements, attributes, path } = self;
        let mut reoriented_tets = 0;
        let mesh = match elements {
            RawElements::Triangles(t) => TriMesh::new(positions, t).map(AnyMesh::Tri),
            RawElements::Tetrahedra(mut t) => {
                reoriented_tets = crate::tetmesh::orient_positive(&positions, &mut t);
                TetMesh::new(positions, t).map(AnyMesh::Tet)
            }
        }
        .map_err(|e| in_file(&path, e))?;
        attributes.check_len(mesh.n_vertices()).map_err(|e| e.in_file(&path))?;
        Ok(MeshFile { mesh, attributes, reoriented_tets })
    }

    /// Repair the content with [`repair_triangles`] / [`repair_tets`] (see [`crate::repair`] for
    /// the steps and their order) and carry the attributes along, so that every array (normals,
    /// colours, each scalar field) stays one entry per vertex of the repaired mesh.
    ///
    /// Attributes follow [`RepairReport::vertex_map`]: output vertex `j` gets the values of the
    /// one input vertex `i` with `vertex_map[i] == Some(j)`. When coincident vertices are merged,
    /// the kept vertex is the lowest index of the group, so its attributes are kept and those of
    /// the vertices merged into it are dropped (they are not averaged).
    ///
    /// Errors name the file ([`Error::InvalidMeshInFile`]): an attribute array of the wrong
    /// length, nothing valid left after the repair ([`Error::Empty`]), or, with some repairs
    /// switched off in `options`, an element [`TriMesh::new`] / [`TetMesh::new`] still rejects
    /// (its element and vertex indices are then those of the repaired mesh, not of the file).
    /// An invalid `options.merge_distance` is an [`Error::InvalidParameter`], not about the file.
    pub fn repair(self, options: &RepairOptions) -> Result<(MeshFile, RepairReport)> {
        let RawMeshFile { positions, elements, attributes, path } = self;
        attributes.check_len(positions.len()).map_err(|e| e.in_file(&path))?;
        let mut reoriented_tets = 0;
        let repaired = match elements {
            RawElements::Triangles(t) => {
                repair_triangles(positions, t, options).map(|(m, r)| (AnyMesh::Tri(m), r))
            }
            RawElements::Tetrahedra(t) => {
                // Oriented after the repair, on the elements and positions it keeps (a merge
                // within a distance can turn a tetrahedron over).
                repair_tets(positions, t, options).and_then(|(m, r)| {
                    let (p, mut t) = m.into_parts();
                    reoriented_tets = crate::tetmesh::orient_positive(&p, &mut t);
                    Ok((AnyMesh::Tet(TetMesh::new(p, t)?), r))
                })
            }
        };
        let (mesh, report) = repaired.map_err(|e| match e {
            e @ Error::InvalidParameter { .. } => e,
            e => in_file(&path, e),
        })?;
        // Cannot fail: the lengths were checked above.
        let attributes = remap_attributes(&attributes, &report).map_err(|e| e.in_file(&path))?;
        Ok((MeshFile { mesh, attributes, reoriented_tets }, report))
    }
}

/// Attach `path` to a validation error of the content read from it. For a TetGen pair (`path`
/// ends in `.node` or `.ele`) a coordinate error names the `.node` file and any other error the
/// `.ele` file, as [`tetgen::parse`] does.
fn in_file(path: &Path, e: Error) -> Error {
    if Format::from_path(path).ok() != Some(Format::TetGen) {
        return e.in_file(path);
    }
    let (node, ele) = tetgen::pair_paths(path);
    match e {
        Error::NonFiniteCoordinate { .. } => e.in_file(node),
        e => e.in_file(ele),
    }
}

/// The attributes of the vertices kept by a repair, in output order.
fn remap_attributes(a: &VertexAttributes, report: &RepairReport) -> Result<VertexAttributes> {
    let normals = a.normals.as_deref().map(|n| report.remap_vertex_values(n)).transpose()?;
    let colors = a.colors.as_deref().map(|c| report.remap_vertex_values(c)).transpose()?;
    let scalars = a
        .scalars
        .iter()
        .map(|s| {
            let values = report.remap_vertex_values(&s.values)?;
            Ok(ScalarField { name: s.name.clone(), values })
        })
        .collect::<Result<_>>()?;
    Ok(VertexAttributes { normals, colors, scalars })
}

/// A supported file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// Stanford PLY (`.ply`), ASCII or binary.
    Ply,
    /// Object File Format (`.off`).
    Off,
    /// glTF 2.0 with a JSON document (`.gltf`).
    Gltf,
    /// glTF 2.0 binary container (`.glb`).
    Glb,
    /// Gmsh mesh (`.msh`), ASCII v2.2 or v4.1.
    Msh,
    /// TetGen `.node` + `.ele` pair (either extension names the pair).
    TetGen,
}

impl Format {
    /// Every format, in a fixed order.
    pub const ALL: [Format; 7] = [
        Format::Obj,
        Format::Ply,
        Format::Off,
        Format::Gltf,
        Format::Glb,
        Format::Msh,
        Format::TetGen,
    ];

    /// The format named by the extension of `path` (case-insensitive); `.node` and `.ele` both
    /// mean [`Format::TetGen`].
    pub fn from_path(path: &Path) -> Result<Format> {
        let Some(ext) = path.extension().and_then(|e| e.to_str()) else {
            return Err(Error::UnsupportedFormat {
                path: path.to_path_buf(),
                reason: format!("no file extension; {}", Self::SUPPORTED),
            });
        };
        match ext.to_ascii_lowercase().as_str() {
            "obj" => Ok(Format::Obj),
            "ply" => Ok(Format::Ply),
            "off" => Ok(Format::Off),
            "gltf" => Ok(Format::Gltf),
            "glb" => Ok(Format::Glb),
            "msh" => Ok(Format::Msh),
            "node" | "ele" => Ok(Format::TetGen),
            _ => Err(Error::UnsupportedFormat {
                path: path.to_path_buf(),
                reason: format!("unknown extension `.{ext}`; {}", Self::SUPPORTED),
            }),
        }
    }

    const SUPPORTED: &'static str =
        "supported extensions: .obj .ply .off .gltf .glb .msh .node/.ele (TetGen)";

    /// A short human-readable name (`"OBJ"`, `"PLY"`, `"OFF"`, `"glTF"`, `"GLB"`, `"Gmsh"`,
    /// `"TetGen"`).
    pub fn name(&self) -> &'static str {
        match self {
            Format::Obj => "OBJ",
            Format::Ply => "PLY",
            Format::Off => "OFF",
            Format::Gltf => "glTF",
            Format::Glb => "GLB",
            Format::Msh => "Gmsh",
            Format::TetGen => "TetGen",
        }
    }

    /// True for the formats that hold only a surface (a [`TetMesh`] is written as its boundary).
    pub fn is_surface_only(&self) -> bool {
        matches!(self, Format::Obj | Format::Ply | Format::Off | Format::Gltf | Format::Glb)
    }
}

/// Encoding of PLY output.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PlyEncoding {
    /// `binary_little_endian 1.0` (the default: compact and exact).
    #[default]
    BinaryLittleEndian,
    /// `binary_big_endian 1.0`.
    BinaryBigEndian,
    /// `ascii 1.0`, with shortest round-trip decimal numbers (still exact).
    Ascii,
}

/// Version of Gmsh `.msh` output (always ASCII).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MshVersion {
    /// Version 2.2, the most widely read one (the default).
    #[default]
    V22,
    /// Version 4.1, the current Gmsh format (with a minimal `$Entities` section).
    V41,
}

/// Options of [`write()`].
#[derive(Clone, Debug, Default)]
pub struct WriteOptions {
    /// Encoding of `.ply` files.
    pub ply_encoding: PlyEncoding,
    /// Version of `.msh` files.
    pub msh_version: MshVersion,
}

/// Read a mesh file; the format is chosen by [`Format::from_path`]. This is
/// `read_raw(path)?.validate()`: see [`read_raw`] to load a file with degenerate elements and
/// [`RawMeshFile::repair`] it.
///
/// For TetGen either file of the pair may be given; the other is found by changing the
/// extension.
pub fn read(path: &Path) -> Result<MeshFile> {
    read_raw(path)?.validate()
}

/// Read a mesh file without validating the mesh (see [`RawMeshFile`] for what is and is not
/// checked); the format is chosen by [`Format::from_path`]. Parse errors are the same as those
/// of [`read`].
///
/// For TetGen either file of the pair may be given; the other is found by changing the
/// extension, and [`RawMeshFile::path`] is the `.node` file.
pub fn read_raw(path: &Path) -> Result<RawMeshFile> {
    let format = Format::from_path(path)?;
    if format == Format::TetGen {
        let (node_path, ele_path) = tetgen::pair_paths(path);
        let node = read_file(&node_path, path)?;
        let ele = read_file(&ele_path, path)?;
        return tetgen::parse_raw(&node, &ele, &node_path, &ele_path);
    }
    let bytes = read_file(path, path)?;
    read_bytes_raw(&bytes, format, path)
}

/// Read a triangle mesh and its attributes. A file holding a tetrahedral mesh is an
/// [`Error::UnsupportedFormat`] error (use [`read`] or [`read_tet`], and
/// [`TetMesh::surface`] for its boundary).
pub fn read_tri(path: &Path) -> Result<(TriMesh, VertexAttributes)> {
    read(path)?.into_tri(path)
}

/// Read a tetrahedral mesh (its attributes, if any, are dropped; use [`read`] to keep them). A
/// file holding a triangle mesh is an [`Error::UnsupportedFormat`] error.
pub fn read_tet(path: &Path) -> Result<TetMesh> {
    read(path)?.into_tet(path)
}

/// Parse the content of a file already in memory. `path` is used for error messages (and, for
/// `.gltf`, to find external `.bin` buffers next to it). This is
/// `read_bytes_raw(bytes, format, path)?.validate()`.
///
/// [`Format::TetGen`] needs two files, so it is an [`Error::UnsupportedFormat`] error here: use
/// [`tetgen::parse`] with both texts, or [`read`].
pub fn read_bytes(bytes: &[u8], format: Format, path: &Path) -> Result<MeshFile> {
    read_bytes_raw(bytes, format, path)?.validate()
}

/// Parse the content of a file already in memory without validating the mesh (see
/// [`RawMeshFile`]); `path` becomes [`RawMeshFile::path`]. Parse errors are those of
/// [`read_bytes`], and [`Format::TetGen`] is an error here too (use [`tetgen::parse_raw`]).
pub fn read_bytes_raw(bytes: &[u8], format: Format, path: &Path) -> Result<RawMeshFile> {
    match format {
        Format::Obj => obj::parse_raw(bytes, path),
        Format::Ply => ply::parse_raw(bytes, path),
        Format::Off => off::parse_raw(bytes, path),
        Format::Glb if !looks_like_glb_or_json(bytes) => Err(Error::parse(
            path,
            crate::Location::Byte(0),
            "not a GLB file: it does not start with the `glTF` magic",
        )),
        Format::Gltf | Format::Glb => gltf::parse_raw(bytes, path),
        Format::Msh => msh::parse_raw(bytes, path),
        Format::TetGen => Err(Error::UnsupportedFormat {
            path: path.to_path_buf(),
            reason: "a TetGen mesh is a .node/.ele pair: use io::read with a path, or io::tetgen::parse \
                     with both texts"
                .into(),
        }),
    }
}

/// A borrowed mesh of either kind (lets [`write_tri`] write without copying the mesh).
#[derive(Clone, Copy)]
pub(crate) enum MeshRef<'a> {
    Tri(&'a TriMesh),
    Tet(&'a TetMesh),
}

impl<'a> MeshRef<'a> {
    pub(crate) fn of(mesh: &'a AnyMesh) -> Self {
        match mesh {
            AnyMesh::Tri(m) => MeshRef::Tri(m),
            AnyMesh::Tet(m) => MeshRef::Tet(m),
        }
    }

    pub(crate) fn positions(self) -> &'a [Vec3] {
        match self {
            MeshRef::Tri(m) => m.positions(),
            MeshRef::Tet(m) => m.positions(),
        }
    }
}

/// Serialise a mesh to the bytes of one file of `format` (see [`write()`] for what is written).
/// [`Format::TetGen`] produces two files: use [`tetgen::to_bytes`].
pub fn to_bytes(
    mesh: &AnyMesh,
    attributes: &VertexAttributes,
    format: Format,
    options: &WriteOptions,
) -> Result<Vec<u8>> {
    bytes_of(MeshRef::of(mesh), attributes, format, options)
}

fn bytes_of(
    mesh: MeshRef<'_>,
    attributes: &VertexAttributes,
    format: Format,
    options: &WriteOptions,
) -> Result<Vec<u8>> {
    attributes.check_len(mesh.positions().len())?;
    match format {
        Format::Msh => msh::elements_to_bytes(mesh, options.msh_version),
        Format::TetGen => Err(Error::InvalidParameter {
            name: "format",
            reason: "a TetGen mesh is two files (.node and .ele): use io::tetgen::to_bytes".into(),
        }),
        Format::Obj | Format::Ply | Format::Off | Format::Gltf | Format::Glb => {
            let (tri, attrs) = surface::as_surface(mesh, attributes)?;
            match format {
                Format::Obj => obj::to_bytes(&tri, &attrs),
                Format::Ply => ply::to_bytes(&tri, &attrs, options.ply_encoding),
                Format::Off => off::to_bytes(&tri, &attrs),
                Format::Gltf => gltf::to_bytes(&tri, &attrs, false),
                _ => gltf::to_bytes(&tri, &attrs, true),
            }
        }
    }
}

/// Serialise a **deformed frame** of `mesh`: its connectivity on `positions` (one per vertex, in
/// the mesh's order), as one file of `format` — what [`to_bytes`] writes for the mesh moved to
/// `positions`. Elements are not re-validated (an animation frame may flatten or invert them;
/// they are written as they are); positions must be finite. A tetrahedral mesh written to a
/// surface format becomes its boundary, as in [`write()`].
pub fn frame_to_bytes(
    mesh: &AnyMesh,
    positions: &[Vec3],
    format: Format,
    options: &WriteOptions,
) -> Result<Vec<u8>> {
    let none = VertexAttributes::default();
    match mesh {
        AnyMesh::Tri(m) => bytes_of(
            MeshRef::Tri(&m.deformed_unchecked(positions.to_vec())?),
            &none,
            format,
            options,
        ),
        AnyMesh::Tet(m) => bytes_of(
            MeshRef::Tet(&m.deformed_unchecked(positions.to_vec())?),
            &none,
            format,
            options,
        ),
    }
}

/// Write a mesh; the format is chosen by [`Format::from_path`].
///
/// A [`TetMesh`] written to a surface format becomes its boundary surface (interior vertices
/// removed). A [`TriMesh`] cannot be written as TetGen. Attributes must have one entry per vertex
/// ([`Error::LengthMismatch`] otherwise). For TetGen both `.node` and `.ele` are written.
pub fn write(
    path: &Path,
    mesh: &AnyMesh,
    attributes: &VertexAttributes,
    options: &WriteOptions,
) -> Result<()> {
    write_ref(path, MeshRef::of(mesh), attributes, options)
}

/// Write a triangle mesh with default [`WriteOptions`].
pub fn write_tri(path: &Path, mesh: &TriMesh, attributes: &VertexAttributes) -> Result<()> {
    write_ref(path, MeshRef::Tri(mesh), attributes, &WriteOptions::default())
}

fn write_ref(
    path: &Path,
    mesh: MeshRef<'_>,
    attributes: &VertexAttributes,
    options: &WriteOptions,
) -> Result<()> {
    let format = Format::from_path(path)?;
    if format == Format::TetGen {
        let MeshRef::Tet(tet) = mesh else {
            return Err(Error::UnsupportedFormat {
                path: path.to_path_buf(),
                reason: "TetGen .node/.ele files hold tetrahedral meshes; this is a triangle mesh"
                    .into(),
            });
        };
        let (node, ele) = tetgen::to_bytes(tet, attributes)?;
        let (node_path, ele_path) = tetgen::pair_paths(path);
        write_atomic(&node_path, &node)?;
        return write_atomic(&ele_path, &ele);
    }
    let bytes = bytes_of(mesh, attributes, format, options)?;
    write_atomic(path, &bytes)
}

/// Write `bytes` to `path` atomically: write a temporary file in the same directory, flush it to
/// disk, then rename it over `path`. Readers see either the old file or the complete new one.
///
/// The new file gets default permissions (an existing file's permissions are not kept). On error
/// the temporary file is removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let io_err = |source: std::io::Error| Error::Io { path: path.to_path_buf(), source };
    let Some(name) = path.file_name() else {
        return Err(io_err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the path has no file name",
        )));
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut attempt = 0;
    let (tmp, mut file) = loop {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".{}.{}.{n}.tmp", name.to_string_lossy(), std::process::id()));
        match std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => break (tmp, f),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempt < 100 => {
                attempt += 1
            }
            Err(e) => return Err(io_err(e)),
        }
    };
    let result = file.write_all(bytes).and_then(|()| file.sync_all());
    drop(file);
    if let Err(e) = result.and_then(|()| std::fs::rename(&tmp, path)) {
        let _ = std::fs::remove_file(&tmp);
        return Err(io_err(e));
    }
    // Make the rename itself durable (best effort: not every platform can open a directory).
    #[cfg(unix)]
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// A `.glb` file starts with the `glTF` magic; a misnamed `.gltf` with `{`.
fn looks_like_glb_or_json(bytes: &[u8]) -> bool {
    bytes.starts_with(b"glTF") || bytes.iter().find(|b| !b.is_ascii_whitespace()) == Some(&b'{')
}

/// Read a whole file; `requested` is the path the caller asked for, named in the message when it
/// differs (the other file of a TetGen pair).
pub(crate) fn read_file(path: &Path, requested: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| {
        let source = if path == requested {
            e
        } else {
            let name =
                requested.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            std::io::Error::new(e.kind(), format!("{e} (needed to read {name})"))
        };
        Error::Io { path: PathBuf::from(path), source }
    })
}

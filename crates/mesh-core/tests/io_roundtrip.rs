//! Round trips through every format, hand-written texts of each format, and the valid fixtures.
//!
//! The meshes are built by hand (not with `mesh_core::generate`) so this file tests I/O only.

use mesh_core::io::{self, AnyMesh, Format, MeshFile, MshVersion, PlyEncoding, WriteOptions};
use mesh_core::{Error, ScalarField, TetMesh, TriMesh, Vec3, VertexAttributes};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------------------------
// Hand-made meshes

/// Coordinates with full 53-bit mantissas, so that any loss of precision shows.
fn awkward(p: Vec3) -> Vec3 {
    p * (1.0 + 1.0 / 3.0) + Vec3::new(0.1, -1.0 / 7.0, 1e-7)
}

fn octahedron() -> (TriMesh, VertexAttributes) {
    let raw = [
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, -1.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.0, 0.0, -1.0),
    ];
    let tris = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    let mesh = TriMesh::new(raw.iter().map(|&p| awkward(p)).collect(), tris).unwrap();
    let attributes = VertexAttributes {
        normals: Some(raw.to_vec()),
        colors: Some((0..6u8).map(|i| [i * 40, 255 - i * 30, 7 * i, 100 + i]).collect()),
        scalars: vec![
            ScalarField {
                name: "mode_1".into(),
                values: (0..6).map(|i| (i as f64).sin() * 1e-3).collect(),
            },
            ScalarField { name: "height".into(), values: raw.iter().map(|p| p.z / 3.0).collect() },
        ],
    };
    (mesh, attributes)
}

/// The unit cube split into 5 tetrahedra (all 8 vertices on the boundary).
fn cube_tets() -> TetMesh {
    let p: Vec<Vec3> = (0..8)
        .map(|v| awkward(Vec3::new((v & 1) as f64, ((v >> 1) & 1) as f64, ((v >> 2) & 1) as f64)))
        .collect();
    // The five-tetrahedron split of a cube as often written, with both orientations; the
    // readers make every tetrahedron positive, so the round trips start from that form.
    let mut tets = vec![[1, 2, 4, 7], [0, 1, 2, 4], [3, 1, 2, 7], [5, 1, 4, 7], [6, 2, 4, 7]];
    assert!(mesh_core::tetmesh::orient_positive(&p, &mut tets) > 0);
    TetMesh::new(p, tets).unwrap()
}

fn tri_of(f: &MeshFile) -> &TriMesh {
    match &f.mesh {
        AnyMesh::Tri(m) => m,
        AnyMesh::Tet(_) => panic!("expected a triangle mesh"),
    }
}

fn tet_of(f: &MeshFile) -> &TetMesh {
    match &f.mesh {
        AnyMesh::Tet(m) => m,
        AnyMesh::Tri(_) => panic!("expected a tetrahedral mesh"),
    }
}

fn assert_bits_eq(a: &[Vec3], b: &[Vec3], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: length");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        for k in 0..3 {
            assert_eq!(
                x[k].to_bits(),
                y[k].to_bits(),
                "{what}: vertex {i} axis {k}: {} vs {}",
                x[k],
                y[k]
            );
        }
    }
}

fn assert_scalars_bits_eq(a: &[ScalarField], b: &[ScalarField]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.name, y.name);
        for (u, v) in x.values.iter().zip(&y.values) {
            assert!(
                u.to_bits() == v.to_bits() || (u.is_nan() && v.is_nan()),
                "{}: {u} vs {v}",
                x.name
            );
        }
    }
}

/// A fresh directory under the system temporary directory.
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mesh-core-io-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn via_bytes(
    mesh: &AnyMesh,
    a: &VertexAttributes,
    format: Format,
    options: &WriteOptions,
) -> MeshFile {
    let bytes = io::to_bytes(mesh, a, format, options).unwrap();
    let name = format!("mem.{}", format.name().to_lowercase());
    io::read_bytes(&bytes, format, Path::new(&name)).unwrap()
}

// ---------------------------------------------------------------------------------------------
// Round trips

#[test]
fn ply_round_trip_is_bit_exact_in_every_encoding() {
    let (mesh, attrs) = octahedron();
    for enc in [PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian] {
        let options = WriteOptions { ply_encoding: enc, ..Default::default() };
        let f = via_bytes(&AnyMesh::Tri(mesh.clone()), &attrs, Format::Ply, &options);
        let m = tri_of(&f);
        assert_bits_eq(m.positions(), mesh.positions(), "positions");
        assert_eq!(m.triangles(), mesh.triangles());
        assert_bits_eq(
            f.attributes.normals.as_ref().unwrap(),
            attrs.normals.as_ref().unwrap(),
            "normals",
        );
        assert_eq!(f.attributes.colors, attrs.colors);
        assert_scalars_bits_eq(&f.attributes.scalars, &attrs.scalars);
    }
}

#[test]
fn obj_round_trip_is_bit_exact() {
    let (mesh, attrs) = octahedron();
    let f = via_bytes(&AnyMesh::Tri(mesh.clone()), &attrs, Format::Obj, &WriteOptions::default());
    let m = tri_of(&f);
    assert_bits_eq(m.positions(), mesh.positions(), "positions");
    assert_eq!(m.triangles(), mesh.triangles());
    assert_bits_eq(
        f.attributes.normals.as_ref().unwrap(),
        attrs.normals.as_ref().unwrap(),
        "normals",
    );
    // OBJ colours are RGB only: alpha comes back as 255. Scalars cannot be stored.
    let rgb = |c: &[[u8; 4]]| c.iter().map(|c| [c[0], c[1], c[2]]).collect::<Vec<_>>();
    assert_eq!(rgb(f.attributes.colors.as_ref().unwrap()), rgb(attrs.colors.as_ref().unwrap()));
    assert!(f.attributes.colors.unwrap().iter().all(|c| c[3] == 255));
    assert!(f.attributes.scalars.is_empty());
}

#[test]
fn off_round_trip_is_bit_exact() {
    let (mesh, attrs) = octahedron();
    let f = via_bytes(&AnyMesh::Tri(mesh.clone()), &attrs, Format::Off, &WriteOptions::default());
    let m = tri_of(&f);
    assert_bits_eq(m.positions(), mesh.positions(), "positions");
    assert_eq!(m.triangles(), mesh.triangles());
    assert_bits_eq(
        f.attributes.normals.as_ref().unwrap(),
        attrs.normals.as_ref().unwrap(),
        "normals",
    );
    assert_eq!(f.attributes.colors, attrs.colors);
    // Without attributes: plain OFF.
    let plain = io::to_bytes(
        &AnyMesh::Tri(mesh.clone()),
        &VertexAttributes::default(),
        Format::Off,
        &WriteOptions::default(),
    )
    .unwrap();
    assert!(plain.starts_with(b"OFF\n"));
}

#[test]
fn gltf_and_glb_round_trip_to_f32_precision() {
    // glTF stores positions, normals and scalars as f32, so the round trip is exact only to f32
    // precision: compare against the f32-rounded originals with a relative tolerance of 1e-7.
    let (mesh, attrs) = octahedron();
    for format in [Format::Gltf, Format::Glb] {
        let f = via_bytes(&AnyMesh::Tri(mesh.clone()), &attrs, format, &WriteOptions::default());
        let m = tri_of(&f);
        assert_eq!(m.triangles(), mesh.triangles());
        for (a, b) in m.positions().iter().zip(mesh.positions()) {
            assert!((a - b).norm() <= 1e-7 * b.norm().max(1.0), "{a} vs {b}");
            for k in 0..3 {
                assert_eq!(a[k], f64::from(b[k] as f32), "positions are the f32-rounded values");
            }
        }
        for (a, b) in
            f.attributes.normals.as_ref().unwrap().iter().zip(attrs.normals.as_ref().unwrap())
        {
            assert!((a - b).norm() <= 1e-6);
        }
        assert_eq!(f.attributes.colors, attrs.colors, "colours are 8-bit in both");
        assert_eq!(f.attributes.scalars.len(), 2);
        for (a, b) in f.attributes.scalars.iter().zip(&attrs.scalars) {
            assert_eq!(a.name, b.name, "original names are restored from extras");
            for (u, v) in a.values.iter().zip(&b.values) {
                assert_eq!(*u, f64::from(*v as f32));
            }
        }
    }
}

#[test]
fn gltf_output_is_valid_for_the_gltf_crate() {
    let (mesh, attrs) = octahedron();
    for format in [Format::Gltf, Format::Glb] {
        let bytes =
            io::to_bytes(&AnyMesh::Tri(mesh.clone()), &attrs, format, &WriteOptions::default())
                .unwrap();
        let g = gltf::Gltf::from_slice(&bytes).expect("the gltf crate accepts our output");
        let prim = g.meshes().next().unwrap().primitives().next().unwrap();
        let pos = prim.get(&gltf::Semantic::Positions).unwrap();
        assert_eq!(pos.count(), 6);
        assert!(pos.min().is_some() && pos.max().is_some());
        let names: Vec<String> = prim.attributes().map(|(s, _)| s.to_string()).collect();
        assert!(
            names.contains(&"_MODE_1".to_string()) && names.contains(&"_HEIGHT".to_string()),
            "{names:?}"
        );
    }
}

#[test]
fn msh_round_trips_tet_and_tri_meshes_exactly() {
    let tet = cube_tets();
    for version in [MshVersion::V22, MshVersion::V41] {
        let options = WriteOptions { msh_version: version, ..Default::default() };
        let f = via_bytes(
            &AnyMesh::Tet(tet.clone()),
            &VertexAttributes::default(),
            Format::Msh,
            &options,
        );
        let m = tet_of(&f);
        assert_bits_eq(m.positions(), tet.positions(), "positions");
        assert_eq!(m.tets(), tet.tets());
        let (tri, _) = octahedron();
        let f = via_bytes(
            &AnyMesh::Tri(tri.clone()),
            &VertexAttributes::default(),
            Format::Msh,
            &options,
        );
        assert_eq!(tri_of(&f), &tri);
    }
}

#[test]
fn tetgen_round_trip_through_files_keeps_scalars_and_names() {
    let tet = cube_tets();
    let attrs = VertexAttributes {
        scalars: vec![ScalarField {
            name: "temperature".into(),
            values: (0..8).map(|i| i as f64 / 3.0).collect(),
        }],
        ..Default::default()
    };
    let dir = temp_dir("tetgen");
    let path = dir.join("cube.node");
    io::write(&path, &AnyMesh::Tet(tet.clone()), &attrs, &WriteOptions::default()).unwrap();
    assert!(dir.join("cube.ele").exists());
    // Either file of the pair reads the mesh.
    for p in [path.clone(), dir.join("cube.ele")] {
        let f = io::read(&p).unwrap();
        assert_eq!(tet_of(&f), &tet);
        assert_scalars_bits_eq(&f.attributes.scalars, &attrs.scalars);
    }
    assert_eq!(io::read_tet(&path).unwrap(), tet);
    let e = io::read_tri(&path).unwrap_err();
    assert!(
        matches!(e, Error::UnsupportedFormat { .. }) && e.to_string().contains("tetrahedral"),
        "{e}"
    );
    let e = io::write(
        &dir.join("tri.node"),
        &AnyMesh::Tri(octahedron().0),
        &VertexAttributes::default(),
        &WriteOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, Error::UnsupportedFormat { .. }), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn tet_mesh_to_surface_formats_writes_the_boundary() {
    let tet = cube_tets();
    let surface = tet.surface().unwrap(); // every cube vertex is on the boundary
    let attrs = VertexAttributes {
        scalars: vec![ScalarField { name: "s".into(), values: (0..8).map(f64::from).collect() }],
        ..Default::default()
    };
    for format in [Format::Obj, Format::Ply, Format::Off] {
        let f = via_bytes(&AnyMesh::Tet(tet.clone()), &attrs, format, &WriteOptions::default());
        assert_eq!(tri_of(&f), &surface, "{format:?}");
        assert_eq!(tri_of(&f).n_triangles(), 12);
    }
    let f = via_bytes(&AnyMesh::Tet(tet.clone()), &attrs, Format::Glb, &WriteOptions::default());
    assert_eq!(tri_of(&f).triangles(), surface.triangles());
}

#[test]
fn tet_boundary_drops_interior_vertices_and_their_attributes() {
    // A tetrahedron split at an interior point: vertex 4 is not on the boundary.
    let p = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.2, 0.2, 0.2),
    ];
    let tets = vec![[4, 1, 2, 3], [0, 4, 2, 3], [0, 1, 4, 3], [0, 1, 2, 4]];
    let tet = TetMesh::new(p, tets).unwrap();
    let attrs = VertexAttributes {
        scalars: vec![ScalarField { name: "s".into(), values: vec![0.0, 1.0, 2.0, 3.0, 4.0] }],
        ..Default::default()
    };
    let f = via_bytes(&AnyMesh::Tet(tet), &attrs, Format::Ply, &WriteOptions::default());
    assert_eq!(tri_of(&f).n_vertices(), 4);
    assert_eq!(f.attributes.scalars[0].values, vec![0.0, 1.0, 2.0, 3.0]);
}

#[test]
fn write_and_read_through_files_for_every_surface_format() {
    let (mesh, attrs) = octahedron();
    let dir = temp_dir("files");
    for ext in ["obj", "ply", "off", "gltf", "glb", "msh", "PLY"] {
        let path = dir.join(format!("octa.{ext}"));
        io::write_tri(&path, &mesh, &attrs).unwrap();
        let (m, _) = io::read_tri(&path).unwrap();
        assert_eq!(m.triangles(), mesh.triangles(), "{ext}");
    }
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn write_atomic_replaces_and_reports_errors_with_the_path() {
    let dir = temp_dir("atomic");
    let path = dir.join("x.txt");
    io::write_atomic(&path, b"one").unwrap();
    io::write_atomic(&path, b"two").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"two");
    let bad = dir.join("no-such-dir").join("y.txt");
    let e = io::write_atomic(&bad, b"x").unwrap_err();
    assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("y.txt"), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn attribute_length_mismatch_and_bad_names_are_errors() {
    let (mesh, mut attrs) = octahedron();
    attrs.scalars[0].values.pop();
    let e =
        io::to_bytes(&AnyMesh::Tri(mesh.clone()), &attrs, Format::Ply, &WriteOptions::default())
            .unwrap_err();
    assert!(matches!(e, Error::LengthMismatch { .. }), "{e}");
    for bad in ["has space", "x", "red", ""] {
        let a = VertexAttributes {
            scalars: vec![ScalarField { name: bad.into(), values: vec![0.0; 6] }],
            ..Default::default()
        };
        let e =
            io::to_bytes(&AnyMesh::Tri(mesh.clone()), &a, Format::Ply, &WriteOptions::default())
                .unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { .. }), "{bad:?}: {e}");
    }
    let a = VertexAttributes {
        scalars: vec![
            ScalarField { name: "a-b".into(), values: vec![0.0; 6] },
            ScalarField { name: "A_B".into(), values: vec![0.0; 6] },
        ],
        ..Default::default()
    };
    assert!(io::to_bytes(&AnyMesh::Tri(mesh), &a, Format::Glb, &WriteOptions::default()).is_err());
}

#[test]
fn format_from_path() {
    assert_eq!(Format::from_path(Path::new("a/b.OBJ")).unwrap(), Format::Obj);
    assert_eq!(Format::from_path(Path::new("a.1.ele")).unwrap(), Format::TetGen);
    assert_eq!(Format::from_path(Path::new("m.glb")).unwrap(), Format::Glb);
    for bad in ["m.stl", "noext"] {
        let e = Format::from_path(Path::new(bad)).unwrap_err();
        assert!(matches!(e, Error::UnsupportedFormat { .. }) && e.to_string().contains(bad), "{e}");
    }
    for f in Format::ALL {
        assert!(!f.name().is_empty());
    }
    let e = io::read_bytes(b"", Format::TetGen, Path::new("x.node")).unwrap_err();
    assert!(matches!(e, Error::UnsupportedFormat { .. }));
}

// ---------------------------------------------------------------------------------------------
// Hand-written texts

fn parse_text(text: &str, name: &str) -> MeshFile {
    let path = Path::new(name);
    io::read_bytes(text.as_bytes(), Format::from_path(path).unwrap(), path).unwrap()
}

#[test]
fn msh_22_with_physical_names_lines_triangles_and_sparse_tags() {
    let text = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n3 1 \"solid\"\n$EndPhysicalNames\n\
                $Nodes\n5\n10 0 0 0\n20 1 0 0\n30 0 1 0\n40 0 0 1\n99 5 5 5\n$EndNodes\n\
                $Elements\n4\n1 15 2 0 1 10\n2 1 2 0 1 10 20\n3 2 2 0 1 10 20 30\n4 4 2 1 1 10 20 30 40\n$EndElements\n";
    let f = parse_text(text, "a.msh");
    let m = tet_of(&f);
    assert_eq!(m.n_vertices(), 5);
    assert_eq!(m.tets(), &[[0, 1, 2, 3]]);
    // Without the tetrahedron, the triangle makes a triangle mesh.
    let text =
        text.replace("$Elements\n4\n", "$Elements\n3\n").replace("4 4 2 1 1 10 20 30 40\n", "");
    let f = parse_text(&text, "a.msh");
    assert_eq!(tri_of(&f).triangles(), &[[0, 1, 2]]);
}

#[test]
fn msh_41_with_entities_and_blocks() {
    let text = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n1 0 0 1\n1 0 0 0 0 0\n1 0 0 0 1 1 1 0 0\n$EndEntities\n\
                $Nodes\n2 5 1 7\n0 1 0 1\n7\n0 0 0\n3 1 0 4\n1\n2\n3\n4\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n$EndNodes\n\
                $Elements\n2 3 1 3\n0 1 15 1\n1 7\n3 1 4 2\n2 7 1 2 3\n3 1 2 3 4\n$EndElements\n";
    let f = parse_text(text, "b.msh");
    let m = tet_of(&f);
    assert_eq!(m.n_vertices(), 5);
    assert_eq!(m.tets(), &[[0, 1, 2, 3], [1, 2, 3, 4]]);
    assert_eq!(m.positions()[4], Vec3::new(1.0, 1.0, 1.0));
}

#[test]
fn tetgen_zero_and_one_based_with_attributes_markers_and_comments() {
    let node0 = "# comment\n5 3 1 1\n0 0 0 0 7.5 1\n1 1 0 0 7.5 1\n2 0 1 0 7.5 1\n3 0 0 1 7.5 1  # trailing\n4 1 1 1 2.0 0\n";
    let ele0 = "2 4 1\n0 0 1 2 3 -1\n1 1 2 3 4 -1\n";
    let node1 = "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n";
    let ele1 = "1 4\n1 1 2 3 4\n";
    let (np, ep) = (Path::new("m.node"), Path::new("m.ele"));
    let f = io::tetgen::parse(node0.as_bytes(), ele0.as_bytes(), np, ep).unwrap();
    assert_eq!(tet_of(&f).tets(), &[[0, 1, 2, 3], [1, 2, 3, 4]]);
    assert_eq!(f.attributes.scalars[0].name, "attribute_0");
    assert_eq!(f.attributes.scalars[0].values, vec![7.5, 7.5, 7.5, 7.5, 2.0]);
    let f = io::tetgen::parse(node1.as_bytes(), ele1.as_bytes(), np, ep).unwrap();
    assert_eq!(tet_of(&f).tets(), &[[0, 1, 2, 3]]);
    // A 1-based .ele referring to point 0 is out of range.
    let e = io::tetgen::parse(node1.as_bytes(), b"1 4\n1 0 1 2 3\n", np, ep).unwrap_err();
    assert!(e.to_string().contains("m.ele") && e.to_string().contains("line 2"), "{e}");
}

#[test]
fn off_with_comments_and_polygons() {
    let text = "# a square pyramid\nOFF\n# counts\n5 5 8\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1 # apex\n\
                4 3 2 1 0\n3 0 1 4\n3 1 2 4\n3 2 3 4\n3 3 0 4\n";
    let f = parse_text(text, "p.off");
    let m = tri_of(&f);
    assert_eq!(m.n_triangles(), 6);
    assert_eq!(&m.triangles()[..2], &[[3, 2, 1], [3, 1, 0]]);
}

#[test]
fn obj_with_quads_negative_indices_groups_and_normals() {
    let text = "# cube face and a triangle\nmtllib none.mtl\no first\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
                vn 0 0 1\nvt 0 0\nusemtl m\nf -4/1/1 -3/1/1 -2/1/1 -1/1/1\ng second\nv 0 0 1\nvn 0 0 1\nf 1//2 2//2 5//2\ns off\nl 1 2\n";
    let f = parse_text(text, "q.obj");
    let m = tri_of(&f);
    assert_eq!(m.n_vertices(), 5, "vertices are shared across groups and kept in file order");
    assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3], [0, 1, 4]]);
    // Vertices 0 and 1 get two different normal indices with the same value: still consistent.
    assert_eq!(f.attributes.normals.unwrap(), vec![Vec3::new(0.0, 0.0, 1.0); 5]);
}

#[test]
fn ascii_ply_with_extra_elements_lists_and_float_colours() {
    let text = "ply\nformat ascii 1.0\ncomment extra elements before and after\nelement material 2\nproperty list uchar float coeffs\n\
                property int id\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty float red\n\
                property float green\nproperty float blue\nproperty list uchar int junk\nproperty double quality\n\
                element face 1\nproperty uchar flags\nproperty list uchar uint vertex_index\nproperty list uchar float texcoord\n\
                element edge 1\nproperty int a\nproperty int b\nend_header\n\
                3 0.5 0.25 1 7\n0 5\n\
                0 0 0 1 0 0 2 9 9 0.5\n1 0 0 0 1 0 0 1.5\n1 1 0 0 0 1 1 9 2.5\n0 1 0 1 1 1 0 3.5\n\
                0 4 0 1 2 3 2 0.1 0.2\n0 1\n";
    let f = parse_text(text, "x.ply");
    let m = tri_of(&f);
    assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3]]);
    assert_eq!(f.attributes.colors.unwrap()[3], [255, 255, 255, 255]);
    assert_eq!(f.attributes.scalars.len(), 1);
    assert_eq!(f.attributes.scalars[0].name, "quality");
    assert_eq!(f.attributes.scalars[0].values, vec![0.5, 1.5, 2.5, 3.5]);
}

#[test]
fn binary_ply_skips_other_elements_and_list_properties() {
    for big in [false, true] {
        let u32b = |v: u32| if big { v.to_be_bytes() } else { v.to_le_bytes() };
        let f32b = |v: f32| if big { v.to_be_bytes() } else { v.to_le_bytes() };
        let enc = if big { "binary_big_endian" } else { "binary_little_endian" };
        let mut b = format!(
            "ply\nformat {enc} 1.0\nelement junk 2\nproperty list uint uchar stuff\nelement vertex 3\nproperty float x\n\
             property float y\nproperty float z\nproperty ushort count\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n"
        )
        .into_bytes();
        // junk: lists of 3 and 0 bytes
        b.extend(u32b(3));
        b.extend([1, 2, 3]);
        b.extend(u32b(0));
        for (i, p) in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]].iter().enumerate() {
            for x in p {
                b.extend(f32b(*x));
            }
            b.extend(if big {
                (i as u16 * 10).to_be_bytes()
            } else {
                (i as u16 * 10).to_le_bytes()
            });
        }
        b.push(3);
        for i in [0u32, 1, 2] {
            b.extend(u32b(i));
        }
        let f = io::read_bytes(&b, Format::Ply, Path::new("b.ply")).unwrap();
        assert_eq!(tri_of(&f).triangles(), &[[0, 1, 2]]);
        assert_eq!(f.attributes.scalars[0].values, vec![0.0, 10.0, 20.0]);
        // Every truncation is a clean error naming a byte offset.
        for cut in 0..b.len() {
            let e = io::read_bytes(&b[..cut], Format::Ply, Path::new("b.ply")).unwrap_err();
            assert!(e.to_string().contains("b.ply"), "{e}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Valid fixtures

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/meshes").join(name)
}

/// Node 0 (translation 10,0,0) → node 1 (rotation 90° about z, scale 2) holds the triangle
/// (0,0,0), (1,0,0), (0,1,0); root node 2 (a column-major matrix translating by 0,0,5) holds it
/// again. Expected positions worked out by hand.
const HIERARCHY_EXPECTED: [[f64; 3]; 6] = [
    [10.0, 0.0, 0.0],
    [10.0, 2.0, 0.0],
    [8.0, 0.0, 0.0],
    [0.0, 0.0, 5.0],
    [1.0, 0.0, 5.0],
    [0.0, 1.0, 5.0],
];

#[test]
fn gltf_fixture_with_node_hierarchy_and_trs() {
    for name in ["hierarchy.gltf", "hierarchy_external.gltf", "hierarchy.glb"] {
        let f = io::read(&fixture(name)).unwrap();
        let m = tri_of(&f);
        assert_eq!(m.n_vertices(), 6, "{name}");
        for (p, e) in m.positions().iter().zip(HIERARCHY_EXPECTED) {
            assert!((p - Vec3::from(e)).norm() < 1e-6, "{name}: {p} vs {e:?}");
        }
        assert_eq!(m.triangles(), &[[0, 1, 2], [3, 4, 5]], "{name}");
        // The rotation keeps counter-clockwise order: the normal still points to +z.
        let [a, b, c] = m.corners(0);
        assert!((b - a).cross(&(c - a)).z > 0.0);
    }
}

#[test]
fn other_valid_fixtures_load() {
    let f = io::read(&fixture("cube_quads.obj")).unwrap();
    assert_eq!(tri_of(&f).n_triangles(), 12);
    let f = io::read(&fixture("two_tets.msh")).unwrap();
    assert_eq!(tet_of(&f).n_tets(), 2);
    let f = io::read(&fixture("two_tets.ele")).unwrap();
    assert_eq!(tet_of(&f).n_tets(), 2);
    let f = io::read(&fixture("strip_and_fan.gltf")).unwrap();
    let m = tri_of(&f);
    // A 4-index strip (2 triangles) and a 5-index fan (3 triangles); the points primitive is
    // skipped.
    assert_eq!(m.n_triangles(), 5);
    for t in 0..m.n_triangles() {
        let [a, b, c] = m.corners(t);
        assert!((b - a).cross(&(c - a)).z > 0.0, "triangle {t} is counter-clockwise");
    }
}

// ---------------------------------------------------------------------------------------------
// Property tests

fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![-1e3f64..1e3, -1e-3f64..1e-3, Just(-0.0), Just(1e-300), (-1e15f64..1e15),]
}

fn random_mesh() -> impl Strategy<Value = (TriMesh, VertexAttributes)> {
    (3usize..12)
        .prop_flat_map(|n| {
            let points = prop::collection::vec([coordinate(), coordinate(), coordinate()], n);
            let tris = prop::collection::vec([0..n, 0..n, 0..n], 1..16);
            let names = prop::collection::btree_set("[a-z][a-z0-9_]{0,6}", 0..3);
            let values = prop::collection::vec(prop::num::f64::ANY, n * 3);
            (points, tris, names, values)
        })
        .prop_filter_map("valid mesh", |(points, tris, names, values)| {
            let n = points.len();
            let positions = points.into_iter().map(Vec3::from).collect();
            let tris: Vec<[usize; 3]> =
                tris.into_iter().filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]).collect();
            let mesh = TriMesh::new(positions, tris).ok()?;
            let reserved = ["x", "y", "z", "nx", "ny", "nz", "red", "green", "blue", "alpha"];
            let scalars = names
                .into_iter()
                .filter(|s| !reserved.contains(&s.as_str()))
                .enumerate()
                .map(|(k, name)| ScalarField { name, values: values[k * n..(k + 1) * n].to_vec() })
                .collect();
            Some((mesh, VertexAttributes { scalars, ..Default::default() }))
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn prop_ply_round_trip_bit_exact((mesh, attrs) in random_mesh()) {
        let encodings =
            [PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian];
        for enc in encodings {
            let options = WriteOptions { ply_encoding: enc, ..Default::default() };
            let f = via_bytes(&AnyMesh::Tri(mesh.clone()), &attrs, Format::Ply, &options);
            let m = tri_of(&f);
            assert_bits_eq(m.positions(), mesh.positions(), "positions");
            prop_assert_eq!(m.triangles(), mesh.triangles());
            assert_scalars_bits_eq(&f.attributes.scalars, &attrs.scalars);
        }
    }

    #[test]
    fn prop_obj_round_trip_bit_exact((mesh, _attrs) in random_mesh()) {
        let none = VertexAttributes::default();
        let f = via_bytes(&AnyMesh::Tri(mesh.clone()), &none, Format::Obj, &WriteOptions::default());
        let m = tri_of(&f);
        assert_bits_eq(m.positions(), mesh.positions(), "positions");
        prop_assert_eq!(m.triangles(), mesh.triangles());
    }
}

// ---------------------------------------------------------------------------------------------
// Deformed frames (animation export)

#[test]
fn a_deformed_frame_with_a_flattened_tet_is_written_as_is() {
    let rest = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
    ];
    let mesh = AnyMesh::Tet(TetMesh::new(rest, vec![[0, 1, 2, 3]]).unwrap());
    // The apex pushed into the base plane: zero volume, which TetMesh::new rejects.
    let frame: Vec<Vec3> = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.25, 0.25, 0.0]]
        .iter()
        .map(|p| awkward(Vec3::new(p[0], p[1], p[2])))
        .collect();
    let opts = WriteOptions::default();
    let bytes = io::frame_to_bytes(&mesh, &frame, Format::Msh, &opts).unwrap();
    let raw = io::read_bytes_raw(&bytes, Format::Msh, Path::new("frame.msh")).unwrap();
    // Full precision: the coordinates come back bit for bit, in the mesh's order.
    assert_eq!(raw.positions, frame);
    let text = String::from_utf8(bytes).unwrap();
    assert!(text.starts_with("$MeshFormat\n2.2 0 8\n"));
    assert!(text.contains("\n1 4 2 1 1 1 2 3 4\n"), "tet in the model's order");
    // The same frame as a surface: the boundary's four (flat) faces.
    let obj = io::frame_to_bytes(&mesh, &frame, Format::Obj, &opts).unwrap();
    let faces = String::from_utf8(obj).unwrap().lines().filter(|l| l.starts_with("f ")).count();
    assert_eq!(faces, 4);
    // Wrong count and non-finite positions are errors.
    assert!(matches!(
        io::frame_to_bytes(&mesh, &frame[..3], Format::Msh, &opts),
        Err(Error::LengthMismatch { .. })
    ));
    let mut nan = frame.clone();
    nan[2].y = f64::NAN;
    assert!(io::frame_to_bytes(&mesh, &nan, Format::Msh, &opts).is_err());
}

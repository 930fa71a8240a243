//! The raw reading stage: files with degenerate or duplicate elements, coincident or unreferenced
//! vertices and non-finite coordinates load with `io::read_raw`, are refused by `io::read` (and
//! `RawMeshFile::validate`) with an error naming the file and the element, and are cleaned by
//! `RawMeshFile::repair`, with the attributes following the surviving vertices.

use mesh_core::io::{self, AnyMesh, Format, MeshFile, RawElements, RawMeshFile, WriteOptions};
use mesh_core::repair::{RepairOptions, RepairReport};
use mesh_core::{Error, TetMesh, TriMesh, Vec3};
use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mesh-core-io-raw-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write_file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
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

/// The inner validation error of an `InvalidMeshInFile`, after checking it names `file`.
fn inner<'a>(e: &'a Error, file: &str) -> &'a Error {
    let msg = e.to_string();
    assert!(msg.contains(file), "the message does not name {file}: {msg}");
    match e {
        Error::InvalidMeshInFile { source, .. } => source,
        other => panic!("expected InvalidMeshInFile, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// A dirty triangle mesh, as OBJ and as PLY
//
//  index  position   used by
//  0      (0,0,0)    t0 t2 t3
//  1      (1,0,0)    t0 t1 t2 t3 t4 t5
//  2      (0,1,0)    t0 t1 t3
//  3      (1,1,0)    t1
//  4      (2,0,0)    t2 t5
//  5      (5,5,5)    nothing: unreferenced
//  6      (1,1,0)    t4: coincident with 3, merged into it
//  7      (2,1,0)    t4 t5
//
//  t0 [0,1,2]  kept
//  t1 [1,3,2]  kept
//  t2 [0,1,4]  zero area (0, 1, 4 are collinear)
//  t3 [2,1,0]  duplicate of t0 (opposite orientation)
//  t4 [1,6,7]  kept, becomes [1,3,7]
//  t5 [1,7,4]  kept

const DIRTY_POSITIONS: [[f64; 3]; 8] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [1.0, 1.0, 0.0],
    [2.0, 0.0, 0.0],
    [5.0, 5.0, 5.0],
    [1.0, 1.0, 0.0],
    [2.0, 1.0, 0.0],
];
const DIRTY_TRIANGLES: [[usize; 3]; 6] =
    [[0, 1, 2], [1, 3, 2], [0, 1, 4], [2, 1, 0], [1, 6, 7], [1, 7, 4]];

/// Output vertex → input vertex after the repair.
const SURVIVORS: [usize; 6] = [0, 1, 2, 3, 4, 7];
/// The last two triangles come out reversed: they ran edge 1→3 the same way as [1, 3, 2] (two
/// against two, so the first triangle's orientation is kept).
const REPAIRED_TRIANGLES: [[usize; 3]; 4] = [[0, 1, 2], [1, 3, 2], [1, 5, 3], [1, 4, 5]];

/// A distinct colour per input vertex (alpha 255, as OBJ stores none).
fn dirty_color(v: usize) -> [u8; 4] {
    let v = v as u8;
    [10 + 30 * v, 250 - 20 * v, 3 * v * v, 255]
}

/// A distinct scalar per input vertex.
fn dirty_quality(v: usize) -> f64 {
    0.25 + 10.0 * v as f64
}

fn dirty_obj() -> String {
    let mut s = String::from("# a dirty mesh\n");
    for (v, p) in DIRTY_POSITIONS.iter().enumerate() {
        let c = dirty_color(v);
        let unit = |k: usize| f64::from(c[k]) / 255.0;
        s += &format!("v {} {} {} {:?} {:?} {:?}\n", p[0], p[1], p[2], unit(0), unit(1), unit(2));
    }
    for t in DIRTY_TRIANGLES {
        s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

fn dirty_ply() -> String {
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty double x\nproperty double y\n\
         property double z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
         property float quality\nelement face {}\nproperty list uchar int vertex_indices\n\
         end_header\n",
        DIRTY_POSITIONS.len(),
        DIRTY_TRIANGLES.len()
    );
    for (v, p) in DIRTY_POSITIONS.iter().enumerate() {
        let [r, g, b, _] = dirty_color(v);
        s += &format!("{} {} {} {r} {g} {b} {}\n", p[0], p[1], p[2], dirty_quality(v));
    }
    for t in DIRTY_TRIANGLES {
        s += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
    }
    s
}

fn assert_dirty_report(r: &RepairReport) {
    assert_eq!(r.invalid_elements, Vec::<usize>::new());
    assert_eq!(r.merged_vertices, 1);
    assert_eq!(r.collapsed_elements, Vec::<usize>::new());
    assert_eq!(r.degenerate_elements, vec![2]);
    assert_eq!(r.duplicate_elements, vec![3]);
    // The unreferenced vertex 5 and vertex 6, unused once merged into 3.
    assert_eq!(r.removed_vertices, 2);
    assert_eq!(r.reoriented_elements, 2);
    assert_eq!(
        r.vertex_map,
        vec![Some(0), Some(1), Some(2), Some(3), Some(4), None, None, Some(5)]
    );
    assert!(!r.is_clean());
}

fn assert_dirty_repaired(m: &TriMesh) {
    let want: Vec<Vec3> = SURVIVORS
        .iter()
        .map(|&v| Vec3::new(DIRTY_POSITIONS[v][0], DIRTY_POSITIONS[v][1], DIRTY_POSITIONS[v][2]))
        .collect();
    assert_eq!(m.positions(), &want[..]);
    assert_eq!(m.triangles(), &REPAIRED_TRIANGLES[..]);
}

fn assert_raw_dirty(raw: &RawMeshFile, path: &Path) {
    assert_eq!(raw.path, path);
    assert_eq!(raw.positions.len(), DIRTY_POSITIONS.len());
    assert_eq!(raw.elements, RawElements::Triangles(DIRTY_TRIANGLES.to_vec()));
    assert_eq!(raw.elements.len(), 6);
}

#[test]
fn obj_with_dirt_is_refused_by_read_and_repaired_from_read_raw() {
    let dir = temp_dir("obj");
    let path = write_file(&dir, "dirty.obj", &dirty_obj());

    // `read` refuses it, naming the file and the first bad element.
    let e = io::read(&path).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("triangle 2: zero area"), "{msg}");
    assert!(
        matches!(
            inner(&e, "dirty.obj"),
            Error::DegenerateTriangle { element: 2, vertices: [0, 1, 4], .. }
        ),
        "{e:?}"
    );
    // `read_raw` loads everything, in file order.
    let raw = io::read_raw(&path).unwrap();
    assert_raw_dirty(&raw, &path);
    let colors = raw.attributes.colors.as_ref().unwrap();
    assert_eq!(colors, &(0..8).map(dirty_color).collect::<Vec<_>>());
    // `validate` is exactly `read`.
    assert_eq!(raw.clone().validate().unwrap_err().to_string(), msg);

    let (file, report) = raw.repair(&RepairOptions::default()).unwrap();
    assert_dirty_report(&report);
    let mesh = tri_of(&file);
    assert_dirty_repaired(mesh);
    let want: Vec<[u8; 4]> = SURVIVORS.iter().map(|&v| dirty_color(v)).collect();
    assert_eq!(file.attributes.colors.as_ref().unwrap(), &want);
    assert!(file.attributes.normals.is_none() && file.attributes.scalars.is_empty());

    // The repaired mesh writes and reads back as is.
    let out = dir.join("clean.obj");
    io::write(&out, &file.mesh, &file.attributes, &WriteOptions::default()).unwrap();
    let back = io::read(&out).unwrap();
    assert_eq!(back, file);
    assert!(io::read_raw(&out).unwrap().repair(&RepairOptions::default()).unwrap().1.is_clean());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ply_with_dirt_keeps_scalars_and_colours_of_the_surviving_vertices() {
    let dir = temp_dir("ply");
    let path = write_file(&dir, "dirty.ply", &dirty_ply());

    let e = io::read(&path).unwrap_err();
    assert!(matches!(inner(&e, "dirty.ply"), Error::DegenerateTriangle { element: 2, .. }), "{e}");

    let raw = io::read_raw(&path).unwrap();
    assert_raw_dirty(&raw, &path);
    assert_eq!(raw.attributes.scalars.len(), 1);
    assert_eq!(raw.attributes.scalars[0].values, (0..8).map(dirty_quality).collect::<Vec<_>>());

    let (file, report) = raw.repair(&RepairOptions::default()).unwrap();
    assert_dirty_report(&report);
    assert_dirty_repaired(tri_of(&file));
    let quality = file.attributes.scalar("quality").unwrap();
    assert_eq!(quality.values, vec![0.25, 10.25, 20.25, 30.25, 40.25, 70.25]);
    let colors = file.attributes.colors.as_ref().unwrap();
    assert_eq!(colors, &SURVIVORS.iter().map(|&v| dirty_color(v)).collect::<Vec<_>>());
    // Vertex 5 of the output is input vertex 7, not the removed 5 or 6.
    assert_eq!(colors[5], dirty_color(7));
    assert_eq!(tri_of(&file).positions()[5], Vec3::new(2.0, 1.0, 0.0));

    // Round trip through every PLY encoding: bit-exact, attributes included.
    for enc in [
        io::PlyEncoding::Ascii,
        io::PlyEncoding::BinaryLittleEndian,
        io::PlyEncoding::BinaryBigEndian,
    ] {
        let out = dir.join(format!("clean_{enc:?}.ply"));
        let options = WriteOptions { ply_encoding: enc, ..Default::default() };
        io::write(&out, &file.mesh, &file.attributes, &options).unwrap();
        assert_eq!(io::read(&out).unwrap(), file, "{enc:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn read_bytes_raw_matches_read_raw_and_read_bytes_matches_read() {
    let path = Path::new("mem/dirty.ply");
    let bytes = dirty_ply().into_bytes();
    let raw = io::read_bytes_raw(&bytes, Format::Ply, path).unwrap();
    assert_raw_dirty(&raw, path);
    let e = io::read_bytes(&bytes, Format::Ply, path).unwrap_err();
    assert_eq!(e.to_string(), raw.validate().unwrap_err().to_string());
    let e = io::read_bytes_raw(b"", Format::TetGen, path).unwrap_err();
    assert!(matches!(e, Error::UnsupportedFormat { .. }), "{e}");
}

#[test]
fn parse_errors_stay_errors_at_the_raw_stage() {
    let p = Path::new("bad.obj");
    let cases = [
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "line 4"), // out of range
        ("v 0 0 0\nv 1 0 0\nf 1 2\n", "line 3"),            // two corners
        ("v 0 0 x\n", "line 1"),                            // not a number
        ("v 0 0 0 0\n", "line 1"),                          // w = 0
    ];
    for (text, line) in cases {
        let e = io::read_bytes_raw(text.as_bytes(), Format::Obj, p).unwrap_err();
        assert!(matches!(e, Error::Parse { .. }), "{text:?}: {e}");
        assert!(e.to_string().contains(line) && e.to_string().contains("bad.obj"), "{e}");
    }
    // Truncated binary PLY, out-of-range OFF index, undefined msh node.
    let ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
                property float y\nproperty float z\nelement face 1\n\
                property list uchar int vertex_indices\nend_header\n\0\0\0\0";
    assert!(matches!(
        io::read_bytes_raw(ply, Format::Ply, Path::new("t.ply")),
        Err(Error::Parse { .. })
    ));
    let off = b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n";
    assert!(matches!(
        io::read_bytes_raw(off, Format::Off, Path::new("t.off")),
        Err(Error::Parse { .. })
    ));
    let msh = b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n$EndNodes\n\
                $Elements\n1\n1 4 0 1 2 3 99\n$EndElements\n";
    assert!(matches!(
        io::read_bytes_raw(msh, Format::Msh, Path::new("t.msh")),
        Err(Error::Parse { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Tetrahedra

/// Node tags 10..=60; tets: e0 good, e1 flat (all in z = 0), e2 e0 permuted, e3 good.
const DIRTY_MSH: &str = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n6\n\
    10 0 0 0\n20 1 0 0\n30 0 1 0\n40 0 0 1\n50 1 1 0\n60 1 1 1\n$EndNodes\n\
    $Elements\n5\n1 15 2 0 1 10\n2 4 2 1 1 10 20 30 40\n3 4 2 1 1 10 20 30 50\n\
    4 4 2 1 1 20 10 40 30\n5 4 2 1 1 20 30 40 60\n$EndElements\n";

#[test]
fn msh_with_a_flat_and_a_duplicate_tet_is_repaired() {
    let dir = temp_dir("msh");
    let path = write_file(&dir, "dirty.msh", DIRTY_MSH);

    let e = io::read(&path).unwrap_err();
    assert!(e.to_string().contains("tetrahedron 1: zero volume"), "{e}");
    assert!(
        matches!(
            inner(&e, "dirty.msh"),
            Error::DegenerateTetrahedron { element: 1, vertices: [0, 1, 2, 4], .. }
        ),
        "{e:?}"
    );
    assert!(io::read_tet(&path).is_err());

    let raw = io::read_raw(&path).unwrap();
    assert_eq!(raw.positions.len(), 6);
    assert_eq!(
        raw.elements,
        RawElements::Tetrahedra(vec![[0, 1, 2, 3], [0, 1, 2, 4], [1, 0, 3, 2], [1, 2, 3, 5]])
    );
    let (file, report) = raw.repair(&RepairOptions::default()).unwrap();
    assert_eq!(report.degenerate_elements, vec![1]);
    assert_eq!(report.duplicate_elements, vec![2]);
    assert!(report.invalid_elements.is_empty() && report.collapsed_elements.is_empty());
    assert_eq!(report.merged_vertices, 0);
    // Node 50 was used only by the flat tet.
    assert_eq!(report.removed_vertices, 1);
    assert_eq!(report.vertex_map, vec![Some(0), Some(1), Some(2), Some(3), None, Some(4)]);
    let mesh = tet_of(&file);
    assert_eq!(mesh.tets(), &[[0, 1, 2, 3], [1, 2, 3, 4]]);
    assert_eq!(mesh.positions()[4], Vec3::new(1.0, 1.0, 1.0));

    for version in [io::MshVersion::V22, io::MshVersion::V41] {
        let out = dir.join(format!("clean_{version:?}.msh"));
        let options = WriteOptions { msh_version: version, ..Default::default() };
        io::write(&out, &file.mesh, &file.attributes, &options).unwrap();
        assert_eq!(&io::read_tet(&out).unwrap(), mesh, "{version:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tetgen_raw_pair_keeps_naming_the_right_file() {
    let dir = temp_dir("tetgen");
    let node =
        "6 3 1 0\n1 0 0 0 0.5\n2 1 0 0 1.5\n3 0 1 0 2.5\n4 0 0 1 3.5\n5 1 1 0 4.5\n6 nan 0 0 5.5\n";
    let ele = "3 4 0\n1 1 2 3 4\n2 1 2 3 5\n3 2 3 4 6\n";
    write_file(&dir, "m.node", node);
    let ele_path = write_file(&dir, "m.ele", ele);

    // Validation checks coordinates first: the NaN is reported against the .node file.
    let e = io::read(&ele_path).unwrap_err();
    assert!(
        matches!(inner(&e, "m.node"), Error::NonFiniteCoordinate { vertex: 5, axis: 0, .. }),
        "{e}"
    );
    let raw = io::read_raw(&ele_path).unwrap();
    assert_eq!(raw.path, dir.join("m.node"));

    // Without the NaN, the flat tet is reported against the .ele file.
    let mut finite = raw.clone();
    finite.positions[5].x = 0.0;
    let e = finite.validate().unwrap_err();
    assert!(matches!(inner(&e, "m.ele"), Error::DegenerateTetrahedron { element: 1, .. }), "{e}");

    let (file, report) = raw.repair(&RepairOptions::default()).unwrap();
    assert_eq!(report.invalid_elements, vec![2]);
    assert_eq!(report.degenerate_elements, vec![1]);
    assert_eq!(report.removed_vertices, 2);
    assert_eq!(tet_of(&file).tets(), &[[0, 1, 2, 3]]);
    assert_eq!(file.attributes.scalars[0].values, vec![0.5, 1.5, 2.5, 3.5]);

    let out = dir.join("clean.node");
    io::write(&out, &file.mesh, &file.attributes, &WriteOptions::default()).unwrap();
    assert_eq!(io::read(&out).unwrap(), file);
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------------
// Non-finite coordinates

#[test]
fn nan_vertex_drops_its_triangle_and_itself() {
    let dir = temp_dir("nan");
    // Vertex 4 (1-based 5) is NaN and used only by the last triangle.
    let text = "v 0 0 0 0 0 0\nv 1 0 0 0.2 0.2 0.2\nv 0 1 0 0.4 0.4 0.4\nv 1 1 0 0.6 0.6 0.6\n\
                v nan 2 0 0.8 0.8 0.8\nv 0 0 1 1 1 1\n\
                f 1 2 3\nf 2 4 3\nf 3 4 5\nf 1 3 6\n";
    let path = write_file(&dir, "nan.obj", text);

    let e = io::read(&path).unwrap_err();
    assert!(
        matches!(inner(&e, "nan.obj"), Error::NonFiniteCoordinate { vertex: 4, axis: 0, .. }),
        "{e}"
    );

    let raw = io::read_raw(&path).unwrap();
    assert!(raw.positions[4].x.is_nan());
    let (file, report) = raw.repair(&RepairOptions::default()).unwrap();
    assert_eq!(report.invalid_elements, vec![2]);
    assert_eq!(report.removed_vertices, 1);
    assert_eq!(report.merged_vertices, 0);
    assert_eq!(report.vertex_map, vec![Some(0), Some(1), Some(2), Some(3), None, Some(4)]);
    let mesh = tri_of(&file);
    assert_eq!(mesh.triangles(), &[[0, 1, 2], [1, 3, 2], [0, 2, 4]]);
    assert!(mesh.positions().iter().all(|p| p.iter().all(|c| c.is_finite())));
    let grey = |g: u8| [g, g, g, 255];
    assert_eq!(
        file.attributes.colors.as_ref().unwrap(),
        &vec![grey(0), grey(51), grey(102), grey(153), grey(255)]
    );

    let out = dir.join("clean.ply");
    io::write(&out, &file.mesh, &file.attributes, &WriteOptions::default()).unwrap();
    assert_eq!(io::read(&out).unwrap(), file);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn validation_only_files_of_the_bad_corpus_load_raw() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/bad");
    for name in [
        "obj_degenerate.obj",
        "obj_nan_coordinate.obj",
        "obj_inf_coordinate.obj",
        "obj_repeated_vertex.obj",
        "off_nan.off",
        "ply_nan_binary.ply",
        "ply_inf_coordinate.ply",
        "msh_degenerate_tet.msh",
        "gltf_nan_position.gltf",
    ] {
        let path = dir.join(name);
        let read_err = io::read(&path).unwrap_err().to_string();
        let raw = io::read_raw(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(raw.validate().unwrap_err().to_string(), read_err, "{name}");
    }
    // Files without a single valid element stay errors after the repair, naming the file.
    let e = io::read_raw(&dir.join("msh_degenerate_tet.msh"))
        .unwrap()
        .repair(&RepairOptions::default())
        .unwrap_err();
    assert!(matches!(inner(&e, "msh_degenerate_tet.msh"), Error::Empty { .. }), "{e}");
}

// ---------------------------------------------------------------------------------------------
// Hand-made raw files and options

#[test]
fn hand_made_raw_files_are_checked() {
    let raw = RawMeshFile {
        positions: vec![Vec3::zeros(), Vec3::x(), Vec3::y()],
        elements: RawElements::Triangles(vec![[0, 1, 2], [0, 1, 9]]),
        attributes: mesh_core::VertexAttributes {
            colors: Some(vec![[1, 2, 3, 4]; 3]),
            ..Default::default()
        },
        path: PathBuf::from("hand.obj"),
    };
    let e = raw.clone().validate().unwrap_err();
    assert!(
        matches!(inner(&e, "hand.obj"), Error::IndexOutOfRange { element: 1, index: 9, .. }),
        "{e}"
    );
    let (file, report) = raw.clone().repair(&RepairOptions::default()).unwrap();
    assert_eq!(report.invalid_elements, vec![1]);
    assert_eq!(file.attributes.colors.unwrap().len(), 3);

    // Attribute arrays of the wrong length.
    let mut short = raw.clone();
    short.elements = RawElements::Triangles(vec![[0, 1, 2]]);
    short.attributes.colors = Some(vec![[0; 4]; 2]);
    let e = short.clone().validate().unwrap_err();
    assert!(
        matches!(inner(&e, "hand.obj"), Error::LengthMismatch { expected: 3, got: 2, .. }),
        "{e}"
    );
    let e = short.repair(&RepairOptions::default()).unwrap_err();
    assert!(matches!(inner(&e, "hand.obj"), Error::LengthMismatch { .. }), "{e}");

    // A bad option is not the file's fault.
    let bad = RepairOptions { merge_distance: Some(-1.0), ..Default::default() };
    let e = raw.repair(&bad).unwrap_err();
    assert!(matches!(e, Error::InvalidParameter { name: "merge_distance", .. }), "{e}");
}

#[test]
fn repairs_switched_off_leave_validation_errors_naming_the_file() {
    let raw = io::read_bytes_raw(dirty_obj().as_bytes(), Format::Obj, Path::new("d.obj")).unwrap();
    let keep_degenerate = RepairOptions { drop_degenerate: false, ..Default::default() };
    let e = raw.clone().repair(&keep_degenerate).unwrap_err();
    assert!(matches!(inner(&e, "d.obj"), Error::DegenerateTriangle { element: 2, .. }), "{e}");

    // No merging and no removal: every vertex survives, the attributes unchanged.
    let only_elements =
        RepairOptions { merge_distance: None, remove_unreferenced: false, ..Default::default() };
    let (file, report) = raw.clone().repair(&only_elements).unwrap();
    assert_eq!(report.vertex_map, (0..8).map(Some).collect::<Vec<_>>());
    assert_eq!(file.attributes, raw.attributes);
    assert_eq!(tri_of(&file).triangles(), &[[0, 1, 2], [1, 3, 2], [1, 6, 7], [1, 7, 4]]);
}

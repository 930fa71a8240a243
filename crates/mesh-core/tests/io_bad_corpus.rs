//! Every file of `fixtures/bad` must be rejected by `io::read` with an error that names the file,
//! and none may panic. See `fixtures/bad/README.md` for what is wrong with each file.

use mesh_core::io;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/bad");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n != "README.md"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_bad_file_is_a_clean_error_naming_the_file() {
    let files = corpus();
    assert!(files.len() >= 25, "the corpus has only {} files", files.len());
    let mut failures = Vec::new();
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        match catch_unwind(AssertUnwindSafe(|| io::read(path))) {
            Err(_) => failures.push(format!("{name}: PANICKED")),
            Ok(Ok(_)) => failures.push(format!("{name}: was accepted")),
            Ok(Err(e)) => {
                let msg = e.to_string();
                // A TetGen pair is read together: an error in the other file of the pair names
                // that file, which shares this file's stem.
                let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
                let tetgen =
                    matches!(path.extension().and_then(|e| e.to_str()), Some("node" | "ele"));
                if !(msg.contains(&name) || (tetgen && msg.contains(&stem))) {
                    failures.push(format!("{name}: message does not name the file: {msg}"));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} files failed:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

#[test]
fn the_readme_lists_every_file() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/bad");
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    for path in corpus() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        assert!(readme.contains(&format!("`{name}`")), "README.md does not describe {name}");
    }
}

#[test]
fn truncating_valid_files_never_panics() {
    // Every prefix of a valid file of each format: an error or (rarely) a smaller valid mesh, but
    // never a panic.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/meshes");
    for name in
        ["hierarchy.glb", "hierarchy.gltf", "cube_quads.obj", "two_tets.msh", "strip_and_fan.gltf"]
    {
        let path = dir.join(name);
        let bytes = std::fs::read(&path).unwrap();
        let format = io::Format::from_path(&path).unwrap();
        for cut in 0..bytes.len() {
            let r = catch_unwind(AssertUnwindSafe(|| io::read_bytes(&bytes[..cut], format, &path)));
            assert!(r.is_ok(), "{name} cut at {cut} panicked");
        }
    }
}

mod mutations {
    //! Random byte edits of valid files of every format: the reader may accept or reject the
    //! result, but must never panic.
    use super::*;
    use mesh_core::io::{AnyMesh, Format, PlyEncoding, WriteOptions};
    use mesh_core::{ScalarField, TriMesh, Vec3, VertexAttributes};
    use proptest::prelude::*;

    fn samples() -> Vec<(Format, Vec<u8>)> {
        let p = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ];
        let mesh = AnyMesh::Tri(
            TriMesh::new(p.clone(), vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]).unwrap(),
        );
        let attrs = VertexAttributes {
            normals: Some(p.clone()),
            colors: Some(vec![[1, 2, 3, 4]; 4]),
            scalars: vec![ScalarField { name: "s".into(), values: vec![0.5; 4] }],
        };
        let tet = AnyMesh::Tet(mesh_core::TetMesh::new(p, vec![[0, 1, 2, 3]]).unwrap());
        let mut out = Vec::new();
        for enc in
            [PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian]
        {
            let o = WriteOptions { ply_encoding: enc, ..Default::default() };
            out.push((Format::Ply, io::to_bytes(&mesh, &attrs, Format::Ply, &o).unwrap()));
        }
        for f in [Format::Obj, Format::Off, Format::Gltf, Format::Glb] {
            out.push((f, io::to_bytes(&mesh, &attrs, f, &WriteOptions::default()).unwrap()));
        }
        for v in [io::MshVersion::V22, io::MshVersion::V41] {
            let o = WriteOptions { msh_version: v, ..Default::default() };
            out.push((Format::Msh, io::to_bytes(&tet, &attrs, Format::Msh, &o).unwrap()));
        }
        out
    }

    #[derive(Debug, Clone)]
    enum Edit {
        Set(usize, u8),
        Insert(usize, u8),
        Delete(usize),
    }

    fn edit() -> impl Strategy<Value = Edit> {
        let byte =
            prop_oneof![any::<u8>(), Just(b' '), Just(b'\n'), Just(b'9'), Just(b'-'), Just(0xff)];
        prop_oneof![
            (any::<usize>(), byte.clone()).prop_map(|(i, b)| Edit::Set(i, b)),
            (any::<usize>(), byte).prop_map(|(i, b)| Edit::Insert(i, b)),
            any::<usize>().prop_map(Edit::Delete),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn mutated_files_never_panic(
            which in 0usize..9,
            edits in prop::collection::vec(edit(), 1..6),
        ) {
            let (format, mut bytes) = samples().swap_remove(which);
            for e in edits {
                let n = bytes.len().max(1);
                match e {
                    Edit::Set(i, b) if !bytes.is_empty() => bytes[i % n] = b,
                    Edit::Delete(i) if !bytes.is_empty() => {
                        bytes.remove(i % n);
                    }
                    Edit::Insert(i, b) => bytes.insert(i % (bytes.len() + 1), b),
                    Edit::Set(..) | Edit::Delete(_) => {}
                }
            }
            let path = Path::new("mutated.bin");
            let r = catch_unwind(AssertUnwindSafe(|| io::read_bytes(&bytes, format, path)));
            prop_assert!(r.is_ok(), "{:?} reader panicked", format);
        }
    }
}

//! The feature graph and patch layout on rounded boxes against the generator's ground truth
//! (`mesh_core::generate::rounded_box_labels`), plus bad-input behaviour.

use mesh_core::generate::{
    IcosphereParams, PlateParams, RoundedBoxParams, icosphere, plate, rounded_box,
    rounded_box_labels,
};
use mesh_core::{NoProgress, TriMesh, Vec3};
use patchlayout::{Error, Layout, LayoutOptions, PatchKind, patch_layout};
use test_support::rounded_box::kind_matches;

fn agreement(layout: &Layout, params: &RoundedBoxParams) -> f64 {
    let truth = rounded_box_labels(params).unwrap();
    let ok =
        layout.patches.kind.iter().zip(&truth).filter(|(k, t)| kind_matches(**k, t.kind)).count();
    ok as f64 / truth.len() as f64
}

/// Every patch id maps to exactly one ground-truth patch for most of its triangles, and the map
/// is one-to-one: the layout has the generator's patches, not just the right counts.
fn patches_match_one_to_one(layout: &Layout, params: &RoundedBoxParams) {
    let truth = rounded_box_labels(params).unwrap();
    let n = layout.patches.patch_kind.len();
    let mut votes = vec![std::collections::BTreeMap::<usize, usize>::new(); n];
    for (&p, t) in layout.patches.patch.iter().zip(&truth) {
        *votes[p].entry(t.patch).or_default() += 1;
    }
    let mut image: Vec<usize> =
        votes.iter().map(|v| *v.iter().max_by_key(|(_, c)| **c).map(|(k, _)| k).unwrap()).collect();
    image.sort_unstable();
    image.dedup();
    assert_eq!(image.len(), n, "two layout patches map onto the same true patch");
}

#[test]
fn rounded_box_has_6_12_8_patches_matching_the_ground_truth() {
    for (resolution, segments) in [(8, 4), (16, 8)] {
        let params = RoundedBoxParams { resolution, segments, ..Default::default() };
        let mesh = rounded_box(&params).unwrap().mesh;
        let layout = patch_layout(&mesh, &LayoutOptions::default(), &NoProgress).unwrap();
        assert_eq!(layout.patches.counts, [6, 12, 8]);
        // The feature graph of a box: 8 nodes with 3 regions each, 12 feature edges between
        // distinct nodes.
        assert_eq!(layout.graph.n_regions, 6);
        assert_eq!(layout.graph.nodes.len(), 8);
        assert!(layout.graph.nodes.iter().all(|n| n.regions.len() == 3));
        assert_eq!(layout.graph.edges.len(), 12);
        assert!(layout.graph.edges.iter().all(|e| matches!(e.ends, Some([a, b]) if a != b)));
        // Issue #7: ≥ 95 % of the labels agree with the construction.
        let a = agreement(&layout, &params);
        assert!(a >= 0.95, "res {resolution}: agreement {a}");
        patches_match_one_to_one(&layout, &params);
        // 3 offset nodes per node, each a vertex of the right primitive.
        assert_eq!(layout.patches.offset_nodes.len(), 24);
        // Curves: 12 feature edges, 6 face boundaries, 8 × 3 node curves, 2 × 12 offset curves.
        let count = |k| layout.patches.curves.iter().filter(|c| c.kind == k).count();
        use patchlayout::curves::CurveKind;
        assert_eq!(count(CurveKind::Feature), 12);
        assert_eq!(count(CurveKind::Node), 24);
        assert!(count(CurveKind::Boundary) >= 6);
        assert_eq!(count(CurveKind::Offset), 24);
    }
}

#[test]
fn unequal_box_and_deterministic_growth() {
    let params =
        RoundedBoxParams { size: [3.0, 2.0, 1.0], radius: 0.25, segments: 6, resolution: 6 };
    let mesh = rounded_box(&params).unwrap().mesh;
    let a = patch_layout(&mesh, &LayoutOptions::default(), &NoProgress).unwrap();
    assert_eq!(a.patches.counts, [6, 12, 8]);
    assert!(agreement(&a, &params) >= 0.95);
    patches_match_one_to_one(&a, &params);
    // Bit-identical on a second run (priority queue ties broken by insertion order).
    let b = patch_layout(&mesh, &LayoutOptions::default(), &NoProgress).unwrap();
    assert_eq!(a, b);
}

#[test]
fn noisy_box_keeps_the_layout() {
    // Every coordinate jittered by up to δ (r = 0.2, flat grid spacing h = 0.075). Flat
    // triangles then read |κmax| ≈ δ/h² (0.36 at δ = 0.002, 0.9 at 0.005) against τ ≈ 2. Four
    // seeds per level: exact 6/12/8 patches, and labels within one triangle row of the
    // tangency lines (≈ 5 % of the 2976 triangles per row moved): ≥ 95 % at δ = 0.002,
    // ≥ 90 % at δ = 0.004 (measured 98.7–99.3 % and 94.2–95.7 %).
    let params = RoundedBoxParams { resolution: 8, segments: 4, ..Default::default() };
    let clean = rounded_box(&params).unwrap().mesh;
    for (delta, min) in [(0.002, 0.95), (0.004, 0.90)] {
        for seed in 1..=4 {
            let mesh = mesh_core::generate::jittered(&clean, delta, seed).unwrap();
            let layout = patch_layout(&mesh, &LayoutOptions::default(), &NoProgress).unwrap();
            let a = agreement(&layout, &params);
            eprintln!(
                "noisy δ {delta} seed {seed}: counts {:?} agreement {a:.4}",
                layout.patches.counts
            );
            assert_eq!(layout.patches.counts, [6, 12, 8], "δ {delta} seed {seed}");
            assert!(a >= min, "δ {delta} seed {seed}: agreement {a}");
        }
    }
}

#[test]
fn no_flat_region_reports_the_curvature_range() {
    let sphere = icosphere(&IcosphereParams { subdivisions: 2, radius: 1.0 }).unwrap().mesh;
    let opts = LayoutOptions { tau: Some(0.1), ..Default::default() };
    let e = patch_layout(&sphere, &opts, &NoProgress).unwrap_err();
    match &e {
        // The sphere's per-triangle curvature is 1 ± 0.05 (curvature tests).
        Error::NoFlatRegion { tau, min, max } => {
            assert_eq!(*tau, 0.1);
            assert!(*min > 0.9 && *max < 1.1, "{min} {max}");
        }
        e => panic!("unexpected {e}"),
    }
    assert!(e.to_string().contains("no flat region"), "{e}");
    let bad = LayoutOptions { tau: Some(-1.0), ..Default::default() };
    assert!(matches!(
        patch_layout(&sphere, &bad, &NoProgress),
        Err(Error::InvalidParameter { name: "tau", .. })
    ));
}

#[test]
fn open_and_non_manifold_meshes() {
    // An open flat plate: one primitive, no feature, everything a face patch.
    let m = plate(&PlateParams::default()).unwrap().mesh;
    let layout = patch_layout(&m, &LayoutOptions::default(), &NoProgress).unwrap();
    assert_eq!(layout.patches.counts, [1, 0, 0]);
    // An open plate folded by 90° with a rounded fold (r = 0.1): two faces and one fillet that
    // runs into the boundary at both ends (boundary nodes get no node patch).
    let bent = mesh_core::generate::bent_plate(&mesh_core::generate::BentPlateParams {
        fillet_radius: 0.1,
        fillet_segments: 6,
        ..Default::default()
    })
    .unwrap()
    .mesh;
    let layout = patch_layout(&bent, &LayoutOptions::default(), &NoProgress).unwrap();
    assert_eq!(layout.patches.counts, [2, 1, 0]);
    assert_eq!(layout.graph.nodes.len(), 2);
    assert!(layout.graph.nodes.iter().all(|n| n.regions.len() == 2));
    // Three triangles on one edge: a typed error naming the edge.
    let p = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.5, 1.0, 0.0),
        Vec3::new(0.5, -1.0, 0.0),
        Vec3::new(0.5, 0.0, 1.0),
    ];
    let m = TriMesh::new(p, vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]]).unwrap();
    let e = patch_layout(&m, &LayoutOptions::default(), &NoProgress).unwrap_err();
    assert!(
        matches!(e, Error::Mesh(mesh_core::Error::NonManifoldEdge { a: 0, b: 1, faces: 3, .. })),
        "{e}"
    );
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/patchlayout/gmsh_lpart.obj");
    let (mesh, _) = mesh_core::io::read_tri(&path).unwrap();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| patch_layout(&mesh, &LayoutOptions::default(), &NoProgress).unwrap())
    };
    assert_eq!(run(1), run(3));
}

#[test]
fn very_short_feature_edges_are_skipped_and_their_node_areas_merged() {
    // 2×1×0.5 with r = 0.2: the fillets along z are 0.1 long, and at resolution 3 the two end
    // nodes of the two z-fillets at x = 0 find the same nearest vertex of the 0.6 × 0.1 end
    // face: thesis §4.4.1, such an edge is not offset.
    let params = RoundedBoxParams { size: [2.0, 1.0, 0.5], resolution: 3, ..Default::default() };
    let mesh = rounded_box(&params).unwrap().mesh;
    let layout = patch_layout(&mesh, &LayoutOptions::default(), &NoProgress).unwrap();
    let skipped: Vec<usize> =
        (0..layout.graph.edges.len()).filter(|&e| layout.patches.skipped[e]).collect();
    assert_eq!(skipped.len(), 2, "skipped {skipped:?}");
    let p = &layout.patches;
    for &e in &skipped {
        let fe = &layout.graph.edges[e];
        // Short: shorter than the fillet radius plus the two corner zones.
        let pos = mesh.positions();
        let len: f64 = fe.vertices.windows(2).map(|w| (pos[w[1]] - pos[w[0]]).norm()).sum();
        assert!(len < 0.6, "edge {e} is {len} long");
        // One node area at both ends, and no offset curve for the edge.
        let [a, b] = fe.ends.unwrap();
        let node_patch = |k: usize| {
            let v = layout.graph.nodes[k].vertex;
            mesh_core::Topology::new(&mesh)
                .vertex_faces(v)
                .iter()
                .map(|&f| p.patch[f])
                .find(|&id| p.patch_kind[id] == PatchKind::Node)
        };
        assert!(node_patch(a).is_some());
        assert_eq!(node_patch(a), node_patch(b), "edge {e}: ends in different node areas");
        assert!(layout.offset_curves.iter().all(|c| c.feature_edge != e));
    }
}

#[test]
fn build_feature_graph_checks_the_curvature_length() {
    let mesh = rounded_box(&RoundedBoxParams::default()).unwrap().mesh;
    let topo = mesh_core::Topology::new(&mesh);
    let curv = mesh_core::curvature::face_curvature(&mesh, &topo).unwrap();
    let short = &curv[..curv.len() - 3];
    let e = patchlayout::pipeline::build_feature_graph(&topo, short, 1.0, 1.0, 1.0, 4).unwrap_err();
    assert!(
        matches!(e, Error::LengthMismatch { expected, got, .. }
            if expected == curv.len() && got == curv.len() - 3),
        "{e}"
    );
}

#[test]
#[should_panic(expected = "flat_primitives: one curvature per triangle")]
fn flat_primitives_panics_on_a_short_curvature_array() {
    let mesh = rounded_box(&RoundedBoxParams::default()).unwrap().mesh;
    let topo = mesh_core::Topology::new(&mesh);
    let curv = mesh_core::curvature::face_curvature(&mesh, &topo).unwrap();
    patchlayout::primitives::flat_primitives(&topo, &curv[1..], 1.0, 4);
}

#[test]
#[should_panic(expected = "grow_regions: ")]
fn grow_regions_panics_on_a_short_primitive_array() {
    let mesh = rounded_box(&RoundedBoxParams::default()).unwrap().mesh;
    let topo = mesh_core::Topology::new(&mesh);
    let curv = mesh_core::curvature::face_curvature(&mesh, &topo).unwrap();
    let primitive = vec![patchlayout::primitives::NONE; curv.len() - 1];
    patchlayout::region_growing::grow_regions(&topo, &curv, &primitive, 1.0, 1.0);
}

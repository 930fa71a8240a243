//! Feature-curve smoothing (eq. 4.2) on the rounded box: the energy drops, the node points stay,
//! the points stay on the surface, and the jagged feature curves of an irregular mesh become
//! straight.

use mesh_core::generate::{RoundedBoxParams, rounded_box};
use mesh_core::{NoProgress, Vec3};
use patchlayout::smoothing::{
    Field, SmoothingOptions, closest_point_on_triangle, project_near, smooth_feature_curve,
};
use patchlayout::{Error, LayoutOptions, patch_layout};

/// Distance from the inner box [r, s − r]: exactly r on the smooth rounded box.
fn dist_inner(x: &Vec3, size: [f64; 3], r: f64) -> f64 {
    let c = Vec3::from_fn(|a, _| x[a].clamp(r, size[a] - r));
    (x - c).norm()
}

/// Largest distance of the points of the middle 60 % of the curve (away from the unstable
/// corners) from their least-squares line (mean and principal axis).
fn deviation_from_straight(points: &[Vec3]) -> f64 {
    let n = points.len();
    let mid = &points[n / 5..n - n / 5];
    let mean = mid.iter().sum::<Vec3>() / mid.len() as f64;
    let cov =
        mid.iter().fold(nalgebra::Matrix3::zeros(), |c, p| c + (p - mean) * (p - mean).transpose());
    let eig = cov.symmetric_eigen();
    let k = eig.eigenvalues.imax();
    let d: Vec3 = eig.eigenvectors.column(k).into();
    mid.iter()
        .map(|p| {
            let v = p - mean;
            (v - d * v.dot(&d)).norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn closest_point_regions() {
    let (a, b, c) = (Vec3::zeros(), Vec3::x(), Vec3::y());
    let q = |x: Vec3| closest_point_on_triangle(&x, &a, &b, &c);
    // Interior: the barycentric formula rounds (1 ulp).
    assert!((q(Vec3::new(0.2, 0.3, 5.0)) - Vec3::new(0.2, 0.3, 0.0)).norm() < 1e-15);
    assert_eq!(q(Vec3::new(-1.0, -1.0, 0.0)), a); // vertex
    assert_eq!(q(Vec3::new(0.5, -2.0, 1.0)), Vec3::new(0.5, 0.0, 0.0)); // edge ab
    assert_eq!(q(Vec3::new(1.0, 1.0, 0.0)), Vec3::new(0.5, 0.5, 0.0)); // edge bc
}

#[test]
fn smoothing_straightens_the_box_feature_edges() {
    let params = RoundedBoxParams::default();
    let mesh = rounded_box(&params).unwrap().mesh;
    let raw =
        patch_layout(&mesh, &LayoutOptions { smoothing: None, ..Default::default() }, &NoProgress)
            .unwrap();
    let layout = patch_layout(&mesh, &LayoutOptions::default(), &NoProgress).unwrap();
    assert_eq!(layout.smoothed.len(), 12);
    let r = params.radius;
    for (k, (s, e)) in layout.smoothed.iter().zip(&raw.graph.edges).enumerate() {
        assert!(s.energy_initial > 0.0, "edge {k}: the raw chain zig-zags, E > 0");
        eprintln!("box edge {k}: E {:.3e} → {:.3e}", s.energy_initial, s.energy_final);
        // The descent never increases E (steps are halved until it decreases). Where the raw
        // chain zig-zags (the long fillets, E ≈ 5e-2) it removes most of the misalignment
        // (measured: to 26–29 %, the rest sits at the ends, where the fixed node in the corner's
        // centre is off the fillet's κmin line; half required); the short fillets start nearly
        // aligned (E < 1e-3) and may not move.
        assert!(
            s.energy_final <= s.energy_initial,
            "edge {k}: {} → {}",
            s.energy_initial,
            s.energy_final
        );
        if s.energy_initial > 1e-2 {
            assert!(
                s.energy_final <= 0.5 * s.energy_initial,
                "edge {k}: {} → {}",
                s.energy_initial,
                s.energy_final
            );
        }
        let p = mesh.positions();
        assert_eq!(s.points[0], p[e.vertices[0]]);
        assert_eq!(*s.points.last().unwrap(), p[*e.vertices.last().unwrap()]);
        for x in &s.points {
            // On the mesh (closest triangle by brute force; 1e-12 ≫ round-off of the
            // projection) and hence within the chordal sag inside the smooth box.
            let on_mesh = (0..mesh.n_triangles())
                .map(|t| {
                    let [a, b, c] = mesh.corners(t);
                    (closest_point_on_triangle(x, &a, &b, &c) - x).norm()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(on_mesh < 1e-12, "edge {k}: point {x:?} is {on_mesh} off the mesh");
            assert!(dist_inner(x, params.size, r) <= r + 1e-12);
        }
    }
    // The layout's feature curves are the smoothed ones, joined by geodesics: every segment lies
    // in one triangle, so its midpoint is on the mesh (a chord across a 22.5° fillet facet
    // pair would be up to 0.0038 inside).
    assert_eq!(layout.patches.curves[0].points, layout.smoothed[0].path);
    for s in &layout.smoothed {
        assert!(s.path.len() >= s.points.len());
        for w in s.path.windows(2) {
            let m = 0.5 * (w[0] + w[1]);
            let off = (0..mesh.n_triangles())
                .map(|t| {
                    let [a, b, c] = mesh.corners(t);
                    (closest_point_on_triangle(&m, &a, &b, &c) - m).norm()
                })
                .fold(f64::INFINITY, f64::min);
            // Round-off of the crossing points (1e-12 ≪ the 0.0038 chord sag).
            assert!(off < 1e-12, "segment midpoint {m:?} is {off} off the mesh");
        }
    }
}

#[test]
fn smoothing_straightens_the_jagged_feature_edges_of_the_gmsh_box() {
    // The irregular gmsh mesh: region boundaries zig-zag along the whole fillet.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/patchlayout/gmsh_box.obj");
    let (mesh, _) = mesh_core::io::read_tri(&path).unwrap();
    let layout = patch_layout(&mesh, &LayoutOptions::default(), &NoProgress).unwrap();
    let p = mesh.positions();
    let mut ratios = Vec::new();
    for (k, (s, e)) in layout.smoothed.iter().zip(&layout.graph.edges).enumerate() {
        let raw: Vec<Vec3> = e.vertices.iter().map(|&v| p[v]).collect();
        let (before, after) = (deviation_from_straight(&raw), deviation_from_straight(&s.points));
        eprintln!(
            "gmsh edge {k}: E {:.3e} → {:.3e}, deviation {before:.4} → {after:.4}",
            s.energy_initial, s.energy_final
        );
        // Measured: to ≤ 1 % of the start; half required.
        assert!(
            s.energy_final <= 0.5 * s.energy_initial,
            "edge {k}: energy {} → {}",
            s.energy_initial,
            s.energy_final
        );
        ratios.push(after / before);
    }
    ratios.sort_by(f64::total_cmp);
    // The median feature edge is at least twice as straight (deviation from its best-fit line
    // over the middle 60 %).
    let median = ratios[ratios.len() / 2];
    assert!(median <= 0.5, "median straightness ratio {median}");
}

#[test]
fn smoothing_does_not_depend_on_the_signs_of_the_line_field() {
    // X is a line field: flipping dir_min on every other triangle must not change the smoothed
    // curves at all (the sign matching along the curve undoes it; averaging unmatched
    // directions would not).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/patchlayout/gmsh_box.obj");
    let (mesh, _) = mesh_core::io::read_tri(&path).unwrap();
    let layout = patch_layout(&mesh, &LayoutOptions::default(), &NoProgress).unwrap();
    let topo = mesh_core::Topology::new(&mesh);
    let mut flipped = layout.curvature.clone();
    for c in flipped.iter_mut().step_by(2) {
        c.dir_min = -c.dir_min;
    }
    let opts = SmoothingOptions::default();
    let run = |curv: &[mesh_core::curvature::Principal]| {
        patchlayout::pipeline::smooth_feature_edges(
            &mesh,
            &topo,
            curv,
            layout.stability,
            &layout.graph,
            &opts,
            &NoProgress,
        )
        .unwrap()
    };
    let (a, b) = (run(&layout.curvature), run(&flipped));
    assert_eq!(a, b);
    assert_eq!(a, layout.smoothed);
}

/// The default rounded box with one unreferenced vertex appended at its centre (inside the
/// bounding box, so the mesh-scaled thresholds do not change).
fn box_with_isolated_vertex() -> (mesh_core::TriMesh, usize) {
    let mesh = rounded_box(&RoundedBoxParams::default()).unwrap().mesh;
    let (lo, hi) = mesh.bounding_box();
    let mut p = mesh.positions().to_vec();
    p.push((lo + hi) / 2.0);
    let iso = p.len() - 1;
    (mesh_core::TriMesh::new(p, mesh.triangles().to_vec()).unwrap(), iso)
}

#[test]
fn an_isolated_vertex_is_a_typed_error_of_smoothing_and_ignored_by_the_pipeline() {
    let (mesh, iso) = box_with_isolated_vertex();
    // The pipeline never routes a feature curve through a vertex without triangles.
    let layout = patch_layout(&mesh, &LayoutOptions::default(), &NoProgress).unwrap();
    assert_eq!(layout.patches.counts, [6, 12, 8]);
    let topo = mesh_core::Topology::new(&mesh);
    let field = Field::new(&mesh, &topo, &layout.curvature, layout.stability).unwrap();
    let opts = SmoothingOptions::default();
    let chain = &layout.graph.edges[0].vertices;
    assert!(smooth_feature_curve(&field, chain, &opts).is_ok());
    let through = [chain[0], iso, chain[1]];
    let e = smooth_feature_curve(&field, &through, &opts).unwrap_err();
    assert!(matches!(e, Error::IsolatedVertex { vertex, .. } if vertex == iso), "{e}");
    let outside = [chain[0], iso + 1];
    let e = smooth_feature_curve(&field, &outside, &opts).unwrap_err();
    assert!(
        matches!(e, Error::VertexOutOfRange { vertex, n_vertices, .. }
            if vertex == iso + 1 && n_vertices == iso + 1),
        "{e}"
    );
}

#[test]
fn a_field_needs_one_curvature_per_triangle_of_its_mesh() {
    let mesh = rounded_box(&RoundedBoxParams::default()).unwrap().mesh;
    let topo = mesh_core::Topology::new(&mesh);
    let curv = mesh_core::curvature::face_curvature(&mesh, &topo).unwrap();
    let nf = mesh.n_triangles();
    let e = Field::new(&mesh, &topo, &curv[..nf - 1], 1.0).err().unwrap();
    assert!(
        matches!(e, Error::LengthMismatch { expected, got, .. } if expected == nf && got == nf - 1),
        "{e}"
    );
    let (other, _) = box_with_isolated_vertex();
    let e = Field::new(&other, &topo, &curv, 1.0).err().unwrap();
    assert!(matches!(e, Error::LengthMismatch { .. }), "{e}");
}

#[test]
#[should_panic(expected = "project_near: triangle")]
fn project_near_panics_on_a_triangle_outside_the_mesh() {
    let mesh = rounded_box(&RoundedBoxParams::default()).unwrap().mesh;
    let topo = mesh_core::Topology::new(&mesh);
    project_near(&mesh, &topo, &Vec3::zeros(), mesh.n_triangles());
}

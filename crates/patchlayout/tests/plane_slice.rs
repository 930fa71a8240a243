//! Plane–mesh slicing: closed loops on closed meshes, open chains ending on the boundary, every
//! point exactly on the plane.

use mesh_core::generate::{IcosphereParams, PlateParams, icosphere, plate};
use mesh_core::{Topology, Vec3};
use patchlayout::plane_slice::plane_slice;

#[test]
fn sphere_slice_is_one_closed_circle() {
    let m = icosphere(&IcosphereParams { subdivisions: 4, radius: 1.0 }).unwrap().mesh;
    let topo = Topology::new(&m);
    let all: Vec<usize> = (0..m.n_triangles()).collect();
    let (p0, n) = (Vec3::new(0.0, 0.0, 0.3), Vec3::new(0.0, 0.0, 1.0));
    let lines = plane_slice(&m, &topo, &all, &p0, &n);
    assert_eq!(lines.len(), 1);
    let l = &lines[0];
    assert_eq!(l.first(), l.last(), "closed loop repeats its first point");
    let r = (1.0f64 - 0.09).sqrt();
    for x in l {
        // On the plane to round-off of the linear interpolation (|s| ≤ 1, 1e-15 relative).
        assert!((x.z - 0.3).abs() < 1e-14, "{x:?}");
        // Inside the sphere, by at most the chordal sag of a level-4 icosphere edge
        // (≈ 0.077 long: r (1 − cos(0.077/2)) ≈ 7.5e-4; 1e-3 with margin).
        let rho = (x.x * x.x + x.y * x.y).sqrt();
        assert!(rho <= r + 1e-12 && rho >= r - 1e-3 * 1.5, "rho {rho} vs {r}");
    }
    // The loop's length approaches 2πr (within 0.1 %, the polygon's chordal shortfall).
    let len: f64 = l.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    assert!((len / (std::f64::consts::TAU * r) - 1.0).abs() < 1e-3, "length {len}");
}

#[test]
fn plate_slice_is_an_open_chain_through_a_vertex_row() {
    // The plane x = 0.5 passes exactly through a row of vertices of the 16×16 plate: the
    // symbolic perturbation must still give one open chain from boundary to boundary.
    let m = plate(&PlateParams::default()).unwrap().mesh;
    let topo = Topology::new(&m);
    let all: Vec<usize> = (0..m.n_triangles()).collect();
    let lines = plane_slice(&m, &topo, &all, &Vec3::new(0.5, 0.0, 0.0), &Vec3::x());
    assert_eq!(lines.len(), 1);
    let l = &lines[0];
    assert_ne!(l.first(), l.last());
    let (lo, hi) = m.bounding_box();
    let ys: Vec<f64> = [l[0].y, l[l.len() - 1].y].to_vec();
    assert!(
        ys.iter().any(|&y| (y - lo.y).abs() < 1e-12)
            && ys.iter().any(|&y| (y - hi.y).abs() < 1e-12)
    );
    for x in l {
        // The perturbation ε = 1e-12 of the mesh size moves crossings by at most that much.
        assert!((x.x - 0.5).abs() < 1e-11, "{x:?}");
    }
}

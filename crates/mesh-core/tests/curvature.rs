//! Principal curvatures against analytic surfaces: sphere (1/R), cylinder (1/R, 0, κmin along the
//! axis) and torus (κ1 = 1/r, κ2 = cos v / (R + r cos v)), each at three resolutions and with
//! jittered vertices kept on the surface.
//!
//! Error measure: over vertices (or triangles, evaluated at the centroid projected onto the
//! surface), the maximum and the root mean square of `|κ_est − κ_exact|` for each of κmax and
//! κmin, and the angle between `dir_min` and the exact κmin direction.
//! Reference numbers: `docs/patchlayout_reference.md` §2 (independent numpy
//! implementation of the same operator on the same kinds of meshes).

use mesh_core::curvature::{Principal, face_curvature, vertex_curvature};
use mesh_core::generate::{IcosphereParams, TorusParams, icosphere, torus};
use mesh_core::{Topology, TriMesh, Vec3};
use std::f64::consts::TAU;

/// splitmix64: deterministic jitter without a dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn sym(&mut self) -> f64 {
        2.0 * self.next() - 1.0
    }
}

fn max_rms(err: &[f64]) -> (f64, f64) {
    let max = err.iter().fold(0.0f64, |a, &e| a.max(e.abs()));
    let rms = (err.iter().map(|e| e * e).sum::<f64>() / err.len() as f64).sqrt();
    (max, rms)
}

fn angle_deg(d: &Vec3, axis: &Vec3) -> f64 {
    d.dot(axis).abs().min(1.0).acos().to_degrees()
}

fn percentile(mut v: Vec<f64>, q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// Cylinder of radius 1 around z, `n` segments around, height 2π/n·rows-spacing grid,
/// optional tangential jitter (fraction of the spacing) applied in (θ, z) so vertices stay on it.
/// Open at both ends: only vertices two rows away from the boundary are measured.
fn cylinder(n: usize, rows: usize, jitter: f64, seed: u64) -> (TriMesh, Vec<bool>) {
    let h = TAU / n as f64;
    let mut rng = Rng(seed);
    let mut pos = Vec::new();
    let mut interior = Vec::new();
    for j in 0..=rows {
        for i in 0..n {
            let (mut th, mut z) = (i as f64 * h, j as f64 * h);
            if j > 0 && j < rows {
                th += jitter * h * 0.5 * rng.sym();
                z += jitter * h * 0.5 * rng.sym();
            }
            pos.push(Vec3::new(th.cos(), th.sin(), z));
            interior.push(j >= 2 && j + 2 <= rows);
        }
    }
    let id = |i: usize, j: usize| j * n + i % n;
    let mut tris = Vec::new();
    for j in 0..rows {
        for i in 0..n {
            tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (TriMesh::new(pos, tris).unwrap(), interior)
}

fn jitter_sphere(m: &TriMesh, amount: f64, seed: u64) -> TriMesh {
    // Move each vertex tangentially by up to `amount` × the mean edge length, then back onto
    // the unit sphere: the exact curvature stays 1.
    let topo = Topology::new(m);
    let p = m.positions();
    let mean: f64 = topo.edges().iter().map(|&[a, b]| (p[a] - p[b]).norm()).sum::<f64>()
        / topo.n_edges() as f64;
    let mut rng = Rng(seed);
    let q = p
        .iter()
        .map(|x| {
            let d = Vec3::new(rng.sym(), rng.sym(), rng.sym()) * (amount * mean);
            (x + d - x * x.dot(&d)).normalize()
        })
        .collect();
    m.with_positions(q).unwrap()
}

fn errors(est: &[Principal], exact: &[(f64, f64)], keep: &[bool]) -> ((f64, f64), (f64, f64)) {
    let mut e1 = Vec::new();
    let mut e2 = Vec::new();
    for ((p, &(k1, k2)), &k) in est.iter().zip(exact).zip(keep) {
        if k {
            e1.push(p.kmax - k1);
            e2.push(p.kmin - k2);
        }
    }
    (max_rms(&e1), max_rms(&e2))
}

#[test]
fn sphere_three_resolutions_and_jittered() {
    let mut last_rms = f64::INFINITY;
    for (level, jitter) in [(2, 0.0), (3, 0.0), (4, 0.0), (3, 0.25)] {
        let m = icosphere(&IcosphereParams { subdivisions: level, radius: 1.0 }).unwrap().mesh;
        let m = if jitter > 0.0 { jitter_sphere(&m, jitter, 7) } else { m };
        let topo = Topology::new(&m);
        let v = vertex_curvature(&m, &topo).unwrap();
        let f = face_curvature(&m, &topo).unwrap();
        let all_v = vec![true; v.len()];
        let all_f = vec![true; f.len()];
        let ((vmax, vrms), (vmax2, _)) = errors(&v, &vec![(1.0, 1.0); v.len()], &all_v);
        let ((fmax, frms), (fmax2, _)) = errors(&f, &vec![(1.0, 1.0); f.len()], &all_f);
        eprintln!(
            "sphere L{level} jitter {jitter}: vertex max {vmax:.4}/{vmax2:.4} rms {vrms:.4}; face max {fmax:.4}/{fmax2:.4} rms {frms:.4}"
        );
        if jitter == 0.0 {
            // docs/patchlayout_reference.md §2: vertex max 0.135/0.143/0.145, per-tri max ≤ 0.047
            // and rms 0.027/0.013/0.007; 0.16 and 0.06 leave ~10–25 % margin for the different
            // vertex-normal weighting.
            assert!(vmax < 0.16 && vmax2 < 0.16, "L{level}: vertex max {vmax} {vmax2}");
            assert!(fmax < 0.06 && fmax2 < 0.06, "L{level}: face max {fmax} {fmax2}");
            // The per-triangle rms must shrink with refinement (it halves per level in
            // docs/patchlayout_reference.md §2).
            assert!(frms < 0.8 * last_rms, "L{level}: rms {frms} did not shrink from {last_rms}");
            last_rms = frms;
        } else {
            // Jittered: pointwise errors grow (HP converges as a measure,
            // docs/patchlayout_reference.md §2). The reference's jittered cylinder has per-tri rms
            // 0.046–0.057 at 60 % jitter; we allow 0.07 here (measured 0.042 at 25 % jitter of the
            // mean edge).
            assert!(frms < 0.07, "jittered sphere rms {frms}");
        }
        // Umbilic: the mean trace is 2/R up to the inscribed polyhedron's bias (1.5 % at L2,
        // shrinking 4× per level; 0.04 = 2 % of 2).
        let mean: f64 = f.iter().map(|p| p.kmax + p.kmin).sum::<f64>() / f.len() as f64;
        assert!((mean - 2.0).abs() < 0.04, "L{level}: mean trace {mean}");
    }
}

#[test]
fn cylinder_regular_is_exact_and_jittered_is_close() {
    let axis = Vec3::z();
    for n in [16, 32, 64] {
        let (m, interior) = cylinder(n, 12, 0.0, 0);
        let topo = Topology::new(&m);
        let v = vertex_curvature(&m, &topo).unwrap();
        let ((e1, _), (e2, _)) = errors(&v, &vec![(1.0, 0.0); v.len()], &interior);
        // docs/patchlayout_reference.md §2: exact (< 1e-4) on the regular grid.
        // H(e) = 2 sin(φ/2)·|e| makes the ring edges' integrated curvature exact; what remains is
        // round-off.
        assert!(e1 < 1e-4 && e2 < 1e-4, "n = {n}: {e1} {e2}");
        for (p, &k) in v.iter().zip(&interior) {
            if k {
                assert!(angle_deg(&p.dir_min, &axis) < 1e-4, "dir_min {:?}", p.dir_min);
            }
        }
        // Jittered by 60 % of the spacing (docs/patchlayout_reference.md §2: per-tri max
        // 0.16/0.41/0.30, rms 0.057/0.050/0.046; directions median 2–3°, p95 5.5–9°).
        let (m, interior_v) = cylinder(n, 12, 0.6, 11 + n as u64);
        let topo = Topology::new(&m);
        let f = face_curvature(&m, &topo).unwrap();
        let keep: Vec<bool> =
            m.triangles().iter().map(|t| t.iter().all(|&v| interior_v[v])).collect();
        let ((fmax, frms), (_, frms2)) = errors(&f, &vec![(1.0, 0.0); f.len()], &keep);
        let angles: Vec<f64> = f
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(p, _)| angle_deg(&p.dir_min, &axis))
            .collect();
        let (med, p95) = (percentile(angles.clone(), 0.5), percentile(angles, 0.95));
        eprintln!(
            "cylinder n={n} jittered: face max {fmax:.3} rms {frms:.3}/{frms2:.3}, dir median {med:.2}° p95 {p95:.2}°"
        );
        // 1.5× the reference's worst values (different random jitter).
        assert!(fmax < 0.6 && frms < 0.09 && frms2 < 0.09, "n = {n}: {fmax} {frms} {frms2}");
        assert!(med < 4.5 && p95 < 13.5, "n = {n}: direction median {med}° p95 {p95}°");
    }
}

#[test]
fn torus_three_resolutions_and_jittered() {
    let (big, small) = (2.0, 0.5);
    let mut last = f64::INFINITY;
    for (nu, nv) in [(32, 8), (64, 16), (128, 32)] {
        let g = torus(&TorusParams { major_radius: big, minor_radius: small, nu, nv }).unwrap();
        let m = g.mesh;
        let topo = Topology::new(&m);
        let v = vertex_curvature(&m, &topo).unwrap();
        let exact: Vec<(f64, f64)> = m
            .positions()
            .iter()
            .map(|x| {
                let rho = (x.x * x.x + x.y * x.y).sqrt();
                let cos_v = (rho - big) / small;
                (1.0 / small, cos_v / rho)
            })
            .collect();
        let all = vec![true; v.len()];
        let ((e1, _), (e2, _)) = errors(&v, &exact, &all);
        eprintln!("torus {nu}x{nv}: vertex max κ1 {e1:.4} κ2 {e2:.4}");
        // docs/patchlayout_reference.md §2: 64×16: κ1 0.021, κ2 0.031; 128×32: 0.0055, 0.0078
        // (second order on this regular grid); 32×8 is not tabulated: 4× the 64×16 bound.
        let bound = match nu {
            32 => (0.1, 0.13),
            64 => (0.025, 0.035),
            _ => (0.0065, 0.009),
        };
        assert!(e1 < bound.0 && e2 < bound.1, "{nu}x{nv}: {e1} {e2}");
        assert!(e1.max(e2) < 0.6 * last, "no convergence: {e1} {e2} after {last}");
        last = e1.max(e2);
        // κmin runs along the big circle: dir_min ⟂ the tube meridian plane's normal… i.e.
        // dir_min is parallel to the u-tangent (−sin u, cos u, 0).
        for (x, p) in m.positions().iter().zip(&v) {
            let t = Vec3::new(-x.y, x.x, 0.0).normalize();
            assert!(angle_deg(&p.dir_min, &t) < 1.0, "dir_min {:?} vs {t:?}", p.dir_min);
        }
    }
    // Jittered 64×16 (vertices moved along the surface in (u, v) by up to 30 % of the
    // spacing): per-triangle values (centroid projected to the torus) within 0.15 rms.
    let (nu, nv) = (64, 16);
    let mut rng = Rng(5);
    let mut pos = Vec::new();
    let mut uv = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let u = (i as f64 + 0.3 * rng.sym()) * TAU / nu as f64;
            let w = (j as f64 + 0.3 * rng.sym()) * TAU / nv as f64;
            uv.push((u, w));
            let r = big + small * w.cos();
            pos.push(Vec3::new(r * u.cos(), r * u.sin(), small * w.sin()));
        }
    }
    let g = torus(&TorusParams { major_radius: big, minor_radius: small, nu, nv }).unwrap();
    let m = g.mesh.with_positions(pos).unwrap();
    let topo = Topology::new(&m);
    let f = face_curvature(&m, &topo).unwrap();
    let exact: Vec<(f64, f64)> = m
        .triangles()
        .iter()
        .map(|t| {
            let c: Vec3 = t.iter().map(|&v| m.positions()[v]).sum::<Vec3>() / 3.0;
            let rho = (c.x * c.x + c.y * c.y).sqrt();
            let cos_v = ((rho - big) / small).clamp(-1.0, 1.0);
            let rho = big + small * cos_v;
            (1.0 / small, cos_v / rho)
        })
        .collect();
    let ((e1, r1), (e2, r2)) = errors(&f, &exact, &vec![true; f.len()]);
    eprintln!("torus jittered: face max {e1:.3}/{e2:.3} rms {r1:.3}/{r2:.3}");
    assert!(r1 < 0.15 && r2 < 0.15, "jittered torus rms {r1} {r2}");
    let _ = uv;
}

#[test]
fn trace_equals_the_cotan_mean_curvature_normal() {
    // tr S(p)·A(p) = ⟨N(p), ∇_p Area⟩ with ∇_p Area = ½ Σ_q (cot α + cot β)(p − q), exactly
    // (docs/patchlayout_reference.md §1, checked there to 1e-16), on a jittered irregular torus.
    let g = torus(&TorusParams { major_radius: 2.0, minor_radius: 0.7, nu: 24, nv: 12 }).unwrap();
    let mut rng = Rng(3);
    let q: Vec<Vec3> = g
        .mesh
        .positions()
        .iter()
        .map(|x| x + 0.05 * Vec3::new(rng.sym(), rng.sym(), rng.sym()))
        .collect();
    let m = g.mesh.with_positions(q).unwrap();
    let topo = Topology::new(&m);
    let (s, n) = mesh_core::curvature::vertex_shape_operators(&m, &topo).unwrap();
    let p = m.positions();
    let mut grad = vec![Vec3::zeros(); p.len()];
    let mut area = vec![0.0; p.len()];
    for t in m.triangles() {
        for k in 0..3 {
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            // The angle at c is opposite edge ab.
            let w = 0.5 * mesh_core::geometry::cot_at(&p[a], &p[b], &p[c]);
            grad[a] += w * (p[a] - p[b]);
            grad[b] += w * (p[b] - p[a]);
            area[a] += 0.5 * (p[b] - p[a]).cross(&(p[c] - p[a])).norm() / 3.0;
        }
    }
    for v in 0..p.len() {
        let lhs = s[v].trace() * area[v];
        let rhs = n[v].dot(&grad[v]);
        // Round-off of sums of ~6 edge terms of size |e|² ≈ 0.3: 1e-12 absolute.
        assert!((lhs - rhs).abs() < 1e-12, "vertex {v}: {lhs} vs {rhs}");
    }
}

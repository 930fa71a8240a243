//! Feature-curve smoothing (thesis §4.3.3, eq. 4.2): gradient descent of the alignment energy of a
//! feature edge with respect to the κmin direction field, node points fixed, with equidistant
//! resampling and projection back onto the surface after every step.
//!
//! For a polyline `p_0 … p_m` with segments `e_i = p_{i+1} − p_i`, lying in triangles with
//! normals `n_i` and unit κmin directions `X_i`, and `Y_i = n_i × X_i` (the direction across the
//! field):
//!
//! `E = ½ Σ_i ⟨e_i, Y_i⟩² / ‖e_i‖`, `a_i = ⟨ê_i, Y_i⟩`,
//! `∂E/∂e_i = a_i Y_i − ½ a_i² ê_i`, `∂E/∂p_j = g_{j−1} − g_j` (the exact gradient for the field
//! held fixed; the thesis drops the `½ a_i² ê_i` term).
//!
//! `E` vanishes when every segment runs along `X`. As in the thesis, `X_i = (X(q_i) +
//! X(q_{i+1}))/2` averages the field at the segment's samples, so the line field must be
//! **sign-matched** along the curve; and near the nodes, where the triangles are unstable
//! (`|κmax| − |κmin| < t`, spherical or hyperbolic corners with arbitrary `X`), the stable
//! direction is **extended** from the nearest stable sample of the curve (the matching of
//! Kälberer et al. 2007, restricted to the curve). A curve without a stable sample is left as
//! it is.
//!
//! Each iteration: gradient projected onto the triangles' tangent planes, a step of at most
//! `step · h` (`h` the resampling spacing), projection of every point onto the closest point of
//! the triangles within two rings of its previous triangle, resampling to equal arc length with
//! the ends kept and projection again; the step is halved until `E` decreases, so `E` is
//! monotone and every returned point lies on the mesh. Consecutive points are joined by straight
//! chords (no geodesic connections: the chords are at most `h` long and stay within `O(h² κ)` of
//! the surface).

use crate::error::{Error, Result};
use crate::geodesic_trace::{Surface, trace_straightest_path};
use mesh_core::curvature::Principal;
use mesh_core::geometry::face_normals;
use mesh_core::{Topology, TriMesh, Vec3};

/// Options of [`smooth_feature_curve`].
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothingOptions {
    /// Gradient steps (default 60).
    pub iterations: usize,
    /// Largest point move per step, in units of the spacing `h` (default 0.3).
    pub step: f64,
    /// Stop when a step lowers `E` by less than this fraction of the initial energy
    /// (default 1e-4: later steps move points by far less than the mesh spacing).
    pub tolerance: f64,
}

impl Default for SmoothingOptions {
    fn default() -> Self {
        SmoothingOptions { iterations: 60, step: 0.3, tolerance: 1e-4 }
    }
}

/// A smoothed feature curve.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothedCurve {
    /// Points on the surface; the first and last are the (fixed) node points.
    pub points: Vec<Vec3>,
    /// The triangle of every point.
    pub faces: Vec<usize>,
    /// Energy of the resampled input.
    pub energy_initial: f64,
    /// Energy at the end.
    pub energy_final: f64,
    /// Steps taken (a step is skipped once no decrease is found).
    pub iterations: usize,
    /// The samples joined by straightest geodesics: `points` with every edge crossing in
    /// between, a polyline lying on the mesh (each segment inside one triangle).
    pub path: Vec<Vec3>,
}

/// The context shared by all curves of a mesh: normals, the κmin field and its stability.
pub struct Field<'a> {
    mesh: &'a TriMesh,
    topo: &'a Topology,
    normal: Vec<Vec3>,
    dir: Vec<Vec3>,
    stable: Vec<bool>,
}

impl<'a> Field<'a> {
    /// The per-triangle κmin directions `X_f` and their stability `|κmax| − |κmin| ≥ t`, from
    /// one [`Principal`] per triangle of `mesh` (`mesh_core::curvature::face_curvature`).
    ///
    /// Errors: [`Error::LengthMismatch`] if `curvature` does not have one entry per triangle or
    /// `topo` is not the topology of `mesh`.
    pub fn new(
        mesh: &'a TriMesh,
        topo: &'a Topology,
        curvature: &[Principal],
        stability: f64,
    ) -> Result<Field<'a>> {
        for (what, got) in [
            ("per-triangle curvatures of the smoothing field", curvature.len()),
            ("triangles of the topology (Topology::new of this mesh)", topo.n_faces()),
        ] {
            if got != mesh.n_triangles() {
                return Err(Error::LengthMismatch { what, expected: mesh.n_triangles(), got });
            }
        }
        if topo.n_vertices() != mesh.n_vertices() {
            return Err(Error::LengthMismatch {
                what: "vertices of the topology (Topology::new of this mesh)",
                expected: mesh.n_vertices(),
                got: topo.n_vertices(),
            });
        }
        let normal = face_normals(mesh);
        let dir = curvature.iter().map(|c| c.dir_min).collect();
        let stable = curvature.iter().map(|c| c.kmax.abs() - c.kmin.abs() >= stability).collect();
        Ok(Field { mesh, topo, normal, dir, stable })
    }

    /// Per segment: `Y_i = n_i × X_i / ‖X_i‖` and its weight. The samples' directions
    /// `X(q_i) = X_{f_i}` are sign-matched along the curve over the stable samples (each flipped
    /// to agree with the previous stable one: the line field has no sign, eq. 4.2 averages it),
    /// unstable samples take the matched direction of the nearest stable sample (projected into
    /// their tangent plane), and `X_i = (X(q_i) + X(q_{i+1}))/2`. With no stable sample on the
    /// curve every weight is 0.
    fn segment_fields(&self, f: &[usize]) -> Vec<(Vec3, f64)> {
        let m = f.len();
        let mut x: Vec<Vec3> = f.iter().map(|&g| self.dir[g]).collect();
        let stable: Vec<bool> = f.iter().map(|&g| self.stable[g]).collect();
        let mut last: Option<Vec3> = None;
        for i in 0..m {
            if stable[i] {
                if last.is_some_and(|l| x[i].dot(&l) < 0.0) {
                    x[i] = -x[i];
                }
                last = Some(x[i]);
            }
        }
        if last.is_none() {
            return vec![(Vec3::zeros(), 0.0); m.saturating_sub(1)];
        }
        // Nearest stable sample by index (forward and backward passes).
        let mut prev = vec![None; m];
        let mut next = vec![None; m];
        let mut seen = None;
        for i in 0..m {
            if stable[i] {
                seen = Some(i);
            }
            prev[i] = seen;
        }
        seen = None;
        for i in (0..m).rev() {
            if stable[i] {
                seen = Some(i);
            }
            next[i] = seen;
        }
        for i in 0..m {
            if stable[i] {
                continue;
            }
            let j = match (prev[i], next[i]) {
                (Some(a), Some(b)) => {
                    if i - a <= b - i {
                        a
                    } else {
                        b
                    }
                }
                (Some(a), None) => a,
                (None, Some(b)) => b,
                (None, None) => continue,
            };
            let n = self.normal[f[i]];
            let t = x[j] - n * n.dot(&x[j]);
            if t.norm() > 1e-12 {
                x[i] = t.normalize();
            }
        }
        (0..m - 1)
            .map(|i| {
                let xi = x[i] + x[i + 1];
                let n = self.normal[f[i]];
                let xi = xi - n * n.dot(&xi);
                let l = xi.norm();
                if l <= 1e-12 { (Vec3::zeros(), 0.0) } else { (n.cross(&(xi / l)), 1.0) }
            })
            .collect()
    }

    /// `E` of a polyline with samples in triangles `f`.
    fn energy(&self, p: &[Vec3], f: &[usize]) -> f64 {
        self.segment_fields(f)
            .iter()
            .enumerate()
            .map(|(i, &(y, w))| {
                let e = p[i + 1] - p[i];
                let l = e.norm();
                if l == 0.0 { 0.0 } else { 0.5 * w * e.dot(&y).powi(2) / l }
            })
            .sum()
    }

    /// `∂E/∂p_j` for the field held fixed, projected onto the tangent plane of `p_j`'s triangle.
    fn gradient(&self, p: &[Vec3], f: &[usize]) -> Vec<Vec3> {
        let m = p.len();
        let mut g = vec![Vec3::zeros(); m];
        for (i, (y, w)) in self.segment_fields(f).into_iter().enumerate() {
            let e = p[i + 1] - p[i];
            let l = e.norm();
            if l == 0.0 {
                continue;
            }
            let eh = e / l;
            let a = eh.dot(&y);
            let gi = w * (a * y - 0.5 * a * a * eh);
            g[i + 1] += gi;
            g[i] -= gi;
        }
        for (gj, &fj) in g.iter_mut().zip(f) {
            let n = self.normal[fj];
            *gj -= n * n.dot(gj);
        }
        g
    }

    /// The closest point to `x` on the triangles within two vertex rings of `f`.
    fn project(&self, x: &Vec3, f: usize) -> (Vec3, usize) {
        project_near(self.mesh, self.topo, x, f)
    }
}

/// The closest point to `x` on the triangles within two vertex rings of triangle `f`, and the
/// triangle it lies in (the first such triangle in index order on ties).
///
/// # Panics
///
/// If `f` is not a triangle of `mesh`, or `topo` is not the topology of `mesh` (an internal
/// kernel: its callers pass triangles they found on the mesh).
#[track_caller]
pub fn project_near(mesh: &TriMesh, topo: &Topology, x: &Vec3, f: usize) -> (Vec3, usize) {
    assert!(
        f < mesh.n_triangles() && topo.n_faces() == mesh.n_triangles(),
        "project_near: triangle {f} of a mesh with {} triangles (topology of {})",
        mesh.n_triangles(),
        topo.n_faces()
    );
    let tris = mesh.triangles();
    let mut ring: Vec<usize> = vec![f];
    for _ in 0..2 {
        let mut next = ring.clone();
        for &g in &ring {
            for &v in &tris[g] {
                next.extend_from_slice(topo.vertex_faces(v));
            }
        }
        next.sort_unstable();
        next.dedup();
        ring = next;
    }
    let mut best = (f64::INFINITY, *x, f);
    for g in ring {
        let [a, b, c] = mesh.corners(g);
        let q = closest_point_on_triangle(x, &a, &b, &c);
        let d = (q - x).norm_squared();
        if d < best.0 {
            best = (d, q, g);
        }
    }
    (best.1, best.2)
}

/// Closest point of triangle `abc` to `x` (Voronoi regions of vertices, edges and interior).
pub fn closest_point_on_triangle(x: &Vec3, a: &Vec3, b: &Vec3, c: &Vec3) -> Vec3 {
    let (ab, ac, ax) = (b - a, c - a, x - a);
    let (d1, d2) = (ab.dot(&ax), ac.dot(&ax));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bx = x - b;
    let (d3, d4) = (ab.dot(&bx), ac.dot(&bx));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cx = x - c;
    let (d5, d6) = (ab.dot(&cx), ac.dot(&cx));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Resample a polyline to `n + 1` points at equal arc length (ends kept); each new point takes
/// the triangle of the input point it falls after.
fn resample(p: &[Vec3], f: &[usize], n: usize) -> (Vec<Vec3>, Vec<usize>) {
    let mut s = vec![0.0];
    for w in p.windows(2) {
        s.push(s[s.len() - 1] + (w[1] - w[0]).norm());
    }
    let total = s[s.len() - 1];
    let mut out = Vec::with_capacity(n + 1);
    let mut faces = Vec::with_capacity(n + 1);
    let mut k = 0;
    for i in 0..=n {
        let target = total * i as f64 / n as f64;
        while k + 2 < s.len() && s[k + 1] < target {
            k += 1;
        }
        let len = s[k + 1] - s[k];
        let t = if len > 0.0 { ((target - s[k]) / len).clamp(0.0, 1.0) } else { 0.0 };
        out.push(p[k] + (p[k + 1] - p[k]) * t);
        faces.push(if t < 0.5 { f[k] } else { f[k + 1] });
    }
    out[0] = p[0];
    out[n] = p[p.len() - 1];
    faces[0] = f[0];
    faces[n] = f[f.len() - 1];
    (out, faces)
}

/// Smooth one feature edge given as a mesh-vertex chain (see the module documentation). The
/// spacing `h` is the mean length of the chain's edges; chains of fewer than 3 vertices are
/// returned unchanged. Each chain vertex starts in its first incident triangle.
///
/// Errors: [`Error::VertexOutOfRange`] for a chain vertex outside the mesh,
/// [`Error::IsolatedVertex`] for one that belongs to no triangle.
pub fn smooth_feature_curve(
    field: &Field<'_>,
    chain: &[usize],
    options: &SmoothingOptions,
) -> Result<SmoothedCurve> {
    let what = "feature-curve chain";
    let n_vertices = field.mesh.n_vertices();
    let mut p0 = Vec::with_capacity(chain.len());
    let mut f0 = Vec::with_capacity(chain.len());
    for &v in chain {
        if v >= n_vertices {
            return Err(Error::VertexOutOfRange { what, vertex: v, n_vertices });
        }
        let &[f, ..] = field.topo.vertex_faces(v) else {
            return Err(Error::IsolatedVertex { what, vertex: v });
        };
        p0.push(field.mesh.positions()[v]);
        f0.push(f);
    }
    let length: f64 = p0.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    if chain.len() < 3 || length == 0.0 {
        let e = if chain.len() >= 2 { field.energy(&p0, &f0) } else { 0.0 };
        // Consecutive chain vertices share a mesh edge: the chain is already on the mesh.
        let path = p0.clone();
        return Ok(SmoothedCurve {
            points: p0,
            faces: f0,
            energy_initial: e,
            energy_final: e,
            iterations: 0,
            path,
        });
    }
    let segments = chain.len() - 1;
    let h = length / segments as f64;
    // Equidistant samples at about the chain's own spacing.
    let (mut p, mut f) = resample(&p0, &f0, segments);
    let energy_initial = field.energy(&p, &f);
    let mut energy = energy_initial;
    let mut iterations = 0;
    for _ in 0..options.iterations {
        let g = field.gradient(&p, &f);
        let gmax = g.iter().map(|v| v.norm()).fold(0.0f64, f64::max);
        if gmax == 0.0 {
            break;
        }
        let mut step = options.step * h / gmax;
        let mut accepted = None;
        for _ in 0..8 {
            let mut q = p.clone();
            let mut qf = f.clone();
            for j in 1..q.len() - 1 {
                let (x, face) = field.project(&(p[j] - g[j] * step), f[j]);
                q[j] = x;
                qf[j] = face;
            }
            let (mut q, mut qf) = resample(&q, &qf, segments);
            // Resampled points lie on chords: put them back on the surface.
            for j in 1..q.len() - 1 {
                (q[j], qf[j]) = field.project(&q[j], qf[j]);
            }
            let e = field.energy(&q, &qf);
            if e < energy {
                accepted = Some((q, qf, e));
                break;
            }
            step *= 0.5;
        }
        match accepted {
            Some((q, qf, e)) => {
                let drop = energy - e;
                p = q;
                f = qf;
                energy = e;
                iterations += 1;
                if drop < options.tolerance * energy_initial {
                    break;
                }
            }
            None => break,
        }
    }
    let path = geodesic_connections(field, &p, &f);
    Ok(SmoothedCurve {
        points: p,
        faces: f,
        energy_initial,
        energy_final: energy,
        iterations,
        path,
    })
}

/// Join consecutive samples by straightest geodesics: trace from a sample towards the next one;
/// while the trace ends in another triangle than the next sample's, trace again from where it
/// ended (the miss shrinks like `O(len² κ)` per round, at most 4 rounds); the last piece lies in
/// the next sample's triangle. Falls back to the chord if a trace makes no progress.
fn geodesic_connections(field: &Field<'_>, p: &[Vec3], f: &[usize]) -> Vec<Vec3> {
    let surface = Surface { mesh: field.mesh, topo: field.topo, normals: &field.normal };
    let mut out = vec![p[0]];
    for j in 0..p.len().saturating_sub(1) {
        let target = p[j + 1];
        // Triangles the target lies in (it may sit on an edge or at a vertex).
        let [a, b, c] = field.mesh.corners(f[j + 1]);
        let scale = (b - a).norm() + (c - a).norm();
        let holds = |g: usize| {
            let [x, y, z] = field.mesh.corners(g);
            (closest_point_on_triangle(&target, &x, &y, &z) - target).norm() <= 1e-10 * scale
        };
        let (mut cur, mut face) = field.project(&p[j], f[j]);
        for _ in 0..4 {
            let d = target - cur;
            let len = d.norm();
            if len <= 1e-12 * scale || holds(face) {
                break;
            }
            let mut piece = Vec::new();
            let end = trace_straightest_path(&surface, face, cur, d, len, &mut piece);
            if end.length <= 0.0 {
                break;
            }
            out.extend(piece);
            out.push(end.point);
            (cur, face) = (end.point, end.face);
        }
        out.push(target);
    }
    out.dedup_by(|x, y| (*x - *y).norm() == 0.0);
    out
}

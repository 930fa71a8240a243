//! The explicit repair step: never applied silently, always reported.
//!
//! [`repair_triangles`] turns raw, possibly invalid data into a valid [`TriMesh`] by, in this
//! order: dropping elements that reference missing or non-finite vertices; merging coincident
//! vertices (optional, within a distance); dropping elements that repeat a vertex; dropping
//! degenerate elements (see [`crate::DEGENERACY_TOLERANCE`]); dropping duplicate elements (same
//! vertex set, either orientation; the first is kept); removing unreferenced vertices; for
//! triangles, orienting every orientable component consistently ([`orient_consistently`]).
//! Every step is reported in [`RepairReport`] with the original indices of what it removed.

use crate::error::{Error, Result};
use crate::tetmesh::{TetMesh, signed_volume_of};
use crate::trimesh::{DEGENERACY_TOLERANCE, TriMesh, Vec3, max_edge_len2, triangle_area};
use std::collections::{HashMap, HashSet};

/// Which repairs to apply.
#[derive(Debug, Clone, PartialEq)]
pub struct RepairOptions {
    /// Merge vertices closer than this distance (`None`: no merging; `Some(0.0)`: exactly
    /// coincident only). Merged vertices take the position of the lowest index.
    pub merge_distance: Option<f64>,
    /// Drop zero-area triangles / zero-volume tetrahedra.
    pub drop_degenerate: bool,
    /// Drop elements with the same vertex set as an earlier element.
    pub drop_duplicates: bool,
    /// Triangles: orient every orientable component consistently, reversing the fewest
    /// triangles ([`orient_consistently`]); a non-orientable component is left as it is.
    pub reorient: bool,
    /// Remove vertices no element uses (indices are compacted, order kept).
    pub remove_unreferenced: bool,
}

impl Default for RepairOptions {
    fn default() -> Self {
        RepairOptions {
            merge_distance: Some(0.0),
            drop_degenerate: true,
            drop_duplicates: true,
            reorient: true,
            remove_unreferenced: true,
        }
    }
}

/// What a repair changed. Element indices refer to the input element list.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RepairReport {
    /// Elements dropped for an out-of-range index or a non-finite vertex.
    pub invalid_elements: Vec<usize>,
    /// Number of vertices merged into another one.
    pub merged_vertices: usize,
    /// Elements dropped because (after merging) they repeat a vertex.
    pub collapsed_elements: Vec<usize>,
    /// Elements dropped as degenerate.
    pub degenerate_elements: Vec<usize>,
    /// Elements dropped as duplicates of an earlier element.
    pub duplicate_elements: Vec<usize>,
    /// Number of unreferenced vertices removed.
    pub removed_vertices: usize,
    /// Number of triangles whose vertex order was reversed to orient their component
    /// consistently (the last step, on the repaired triangles).
    pub reoriented_elements: usize,
    /// For each input vertex, its index in the output (`None` if removed). Surviving vertices
    /// keep their input order, and no two input vertices share an output index: a vertex merged
    /// into another one maps to `None` when unreferenced vertices are removed (its elements now
    /// use the vertex it was merged into), to its own, now unreferenced, output vertex otherwise.
    pub vertex_map: Vec<Option<usize>>,
}

impl RepairReport {
    /// True when nothing was changed.
    pub fn is_clean(&self) -> bool {
        self.invalid_elements.is_empty()
            && self.merged_vertices == 0
            && self.collapsed_elements.is_empty()
            && self.degenerate_elements.is_empty()
            && self.duplicate_elements.is_empty()
            && self.removed_vertices == 0
            && self.reoriented_elements == 0
    }

    /// Carry per-vertex data (a normal, a colour, a scalar per input vertex) over to the output
    /// vertices: entry `j` of the result is `values[i]` for the input vertex `i` with
    /// `vertex_map[i] == Some(j)`, i.e. `values` with the entries of removed vertices left out.
    ///
    /// `values` must have one entry per input vertex ([`Error::LengthMismatch`] otherwise).
    pub fn remap_vertex_values<T: Clone>(&self, values: &[T]) -> Result<Vec<T>> {
        if values.len() != self.vertex_map.len() {
            return Err(Error::LengthMismatch {
                what: "per-vertex values to remap",
                expected: self.vertex_map.len(),
                got: values.len(),
            });
        }
        let mut out: Vec<(usize, T)> = self
            .vertex_map
            .iter()
            .zip(values)
            .filter_map(|(to, v)| to.map(|j| (j, v.clone())))
            .collect();
        // Already in order for reports made by this module; a hand-made map may not be.
        out.sort_by_key(|&(j, _)| j);
        Ok(out.into_iter().map(|(_, v)| v).collect())
    }
}

/// Repair raw triangle data into a valid mesh. Fails only when nothing valid is left.
pub fn repair_triangles(
    positions: Vec<Vec3>,
    triangles: Vec<[usize; 3]>,
    opts: &RepairOptions,
) -> Result<(TriMesh, RepairReport)> {
    let (p, elems, mut report) =
        repair_generic(positions, triangles, opts, |p, t: &[usize; 3]| {
            let a = triangle_area(p, t);
            a <= DEGENERACY_TOLERANCE * max_edge_len2(p, t) || a == 0.0
        })?;
    let mesh = TriMesh::new(p, elems)?;
    if !opts.reorient {
        return Ok((mesh, report));
    }
    let (mesh, flipped) = orient_consistently(mesh)?;
    report.reoriented_elements = flipped;
    Ok((mesh, report))
}

/// Orient each connected component of `mesh` consistently (every interior manifold edge
/// traversed in opposite directions by its two triangles), by a breadth-first walk over the
/// manifold edges from the component's first triangle; then, per component, the orientation
/// that reverses fewer triangles is kept (ties: the first triangle's). A component found
/// non-orientable (a Möbius strip) is left unchanged. Returns the mesh and the number of
/// triangles reversed (vertex order `[a, b, c]` → `[a, c, b]`).
pub fn orient_consistently(mesh: TriMesh) -> Result<(TriMesh, usize)> {
    let topo = crate::Topology::new(&mesh);
    if topo.is_oriented() {
        return Ok((mesh, 0));
    }
    let tris = mesh.triangles();
    let nf = tris.len();
    // Whether triangle t runs a → b.
    let runs =
        |t: &[usize; 3], a: usize, b: usize| (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b);
    let mut flip: Vec<Option<bool>> = vec![None; nf];
    let mut order = Vec::with_capacity(nf);
    let mut orientable = Vec::new();
    for start in 0..nf {
        if flip[start].is_some() {
            continue;
        }
        flip[start] = Some(false);
        let first = order.len();
        order.push(start);
        let mut ok = true;
        let mut head = first;
        while head < order.len() {
            let f = order[head];
            head += 1;
            for &e in &topo.face_edges()[f] {
                let faces = topo.edge_faces(e);
                if faces.len() != 2 {
                    continue;
                }
                let g = if faces[0] == f { faces[1] } else { faces[0] };
                let [a, b] = topo.edges()[e];
                let dir_f = runs(&tris[f], a, b) != flip[f].unwrap_or(false);
                let want = runs(&tris[g], a, b) == dir_f;
                match flip[g] {
                    None => {
                        flip[g] = Some(want);
                        order.push(g);
                    }
                    Some(x) if x != want => ok = false,
                    Some(_) => {}
                }
            }
        }
        orientable.push((first, order.len(), ok));
    }
    let mut out = tris.to_vec();
    let mut flipped = 0;
    for (lo, hi, ok) in orientable {
        if !ok {
            continue;
        }
        let comp = &order[lo..hi];
        let n_flip = comp.iter().filter(|&&f| flip[f] == Some(true)).count();
        let invert = 2 * n_flip > comp.len();
        for &f in comp {
            if flip[f].unwrap_or(false) != invert {
                out[f].swap(1, 2);
                flipped += 1;
            }
        }
    }
    let (p, _) = mesh.into_parts();
    Ok((TriMesh::new(p, out)?, flipped))
}

/// Repair raw tetrahedral data into a valid mesh (see [`repair_triangles`]).
pub fn repair_tets(
    positions: Vec<Vec3>,
    tets: Vec<[usize; 4]>,
    opts: &RepairOptions,
) -> Result<(TetMesh, RepairReport)> {
    let (p, elems, report) = repair_generic(positions, tets, opts, |p, t: &[usize; 4]| {
        let v = signed_volume_of(p, t).abs();
        let mut l: f64 = 0.0;
        for i in 0..4 {
            for j in i + 1..4 {
                l = l.max((p[t[i]] - p[t[j]]).norm());
            }
        }
        v <= DEGENERACY_TOLERANCE * l * l * l || v == 0.0
    })?;
    Ok((TetMesh::new(p, elems)?, report))
}

/// Merge map: each vertex to its representative (lowest index within `dist`), via a hash grid.
fn merge_map(p: &[Vec3], dist: f64) -> Vec<usize> {
    let mut rep: Vec<usize> = (0..p.len()).collect();
    if dist == 0.0 {
        let mut seen: HashMap<[u64; 3], usize> = HashMap::with_capacity(p.len());
        for (i, q) in p.iter().enumerate() {
            // +0.0 and −0.0 are the same point.
            let key = [q.x + 0.0, q.y + 0.0, q.z + 0.0].map(f64::to_bits);
            rep[i] = *seen.entry(key).or_insert(i);
        }
        return rep;
    }
    let cell = |q: &Vec3| [q.x, q.y, q.z].map(|c| (c / dist).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::with_capacity(p.len());
    for (i, q) in p.iter().enumerate() {
        let c = cell(q);
        let mut best = i;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        for &j in list {
                            if (p[j] - q).norm() <= dist && rep[j] < best {
                                best = rep[j];
                            }
                        }
                    }
                }
            }
        }
        rep[i] = best;
        grid.entry(c).or_default().push(i);
    }
    rep
}

type Repaired<const N: usize> = (Vec<Vec3>, Vec<[usize; N]>, RepairReport);

fn repair_generic<const N: usize>(
    positions: Vec<Vec3>,
    elems: Vec<[usize; N]>,
    opts: &RepairOptions,
    degenerate: impl Fn(&[Vec3], &[usize; N]) -> bool,
) -> Result<Repaired<N>> {
    let n = positions.len();
    let finite: Vec<bool> = positions.iter().map(|q| q.iter().all(|c| c.is_finite())).collect();
    let mut report = RepairReport::default();
    let mut kept: Vec<(usize, [usize; N])> = Vec::with_capacity(elems.len());
    for (e, t) in elems.into_iter().enumerate() {
        if t.iter().any(|&v| v >= n || !finite[v]) {
            report.invalid_elements.push(e);
        } else {
            kept.push((e, t));
        }
    }
    if let Some(d) = opts.merge_distance {
        if !(d.is_finite() && d >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "merge_distance",
                reason: format!("must be finite and >= 0, got {d}"),
            });
        }
        let rep = merge_map(&positions, d);
        report.merged_vertices = (0..n).filter(|&i| rep[i] != i && finite[i]).count();
        for (_, t) in kept.iter_mut() {
            for v in t.iter_mut() {
                *v = rep[*v];
            }
        }
    }
    kept.retain(|(e, t)| {
        let repeated = (0..N).any(|i| t[..i].contains(&t[i]));
        if repeated {
            report.collapsed_elements.push(*e);
        }
        !repeated
    });
    if opts.drop_degenerate {
        kept.retain(|(e, t)| {
            let d = degenerate(&positions, t);
            if d {
                report.degenerate_elements.push(*e);
            }
            !d
        });
    }
    if opts.drop_duplicates {
        let mut seen: HashSet<[usize; N]> = HashSet::with_capacity(kept.len());
        kept.retain(|(e, t)| {
            let mut key = *t;
            key.sort_unstable();
            let fresh = seen.insert(key);
            if !fresh {
                report.duplicate_elements.push(*e);
            }
            fresh
        });
    }
    let mut used = vec![!opts.remove_unreferenced; n];
    for (_, t) in &kept {
        for &v in t {
            used[v] = true;
        }
    }
    let mut map = vec![None; n];
    let mut out_pos = Vec::with_capacity(n);
    for i in 0..n {
        if used[i] {
            map[i] = Some(out_pos.len());
            out_pos.push(positions[i]);
        }
    }
    report.removed_vertices = n - out_pos.len();
    let out_elems: Vec<[usize; N]> =
        kept.into_iter().map(|(_, t)| t.map(|v| map[v].unwrap_or(0))).collect();
    report.vertex_map = map;
    Ok((out_pos, out_elems, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vec3 {
        Vec3::new(x, y, 0.0)
    }

    #[test]
    fn inconsistent_triangles_are_reoriented_by_the_fewest_flips() {
        // A strip of four triangles, the second and third reversed (clockwise seen from +z):
        // two against two, so the first triangle's orientation is kept and two are reversed.
        let p = vec![v(0., 0.), v(1., 0.), v(2., 0.), v(0., 1.), v(1., 1.), v(2., 1.)];
        let t = vec![[0, 1, 4], [0, 3, 4], [1, 4, 2], [2, 5, 4]];
        let before = TriMesh::new(p.clone(), t.clone()).unwrap();
        assert!(!crate::Topology::new(&before).is_oriented());
        let (m, r) = repair_triangles(p.clone(), t.clone(), &RepairOptions::default()).unwrap();
        assert_eq!(r.reoriented_elements, 2);
        assert!(crate::Topology::new(&m).is_oriented());
        assert_eq!(m.triangles()[0], [0, 1, 4]);
        assert_eq!(m.triangles()[3], [2, 5, 4]);
        // Switched off, nothing moves.
        let off = RepairOptions { reorient: false, ..Default::default() };
        let (m, r) = repair_triangles(p, t, &off).unwrap();
        assert_eq!((r.reoriented_elements, m.triangles()[1]), (0, [0, 3, 4]));
    }

    #[test]
    fn a_moebius_strip_is_left_as_it_is() {
        // Five quads around a twisted band: no consistent orientation exists.
        let n = 5;
        let mut p = Vec::new();
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let (c, s) = (a.cos(), a.sin());
            let h = 0.5 * a;
            for w in [-0.3, 0.3] {
                let r = 1.0 + w * h.cos();
                p.push(Vec3::new(r * c, r * s, w * h.sin()));
            }
        }
        let mut t = Vec::new();
        for i in 0..n {
            let (a0, a1) = (2 * i, 2 * i + 1);
            // The last quad joins the first with the sides swapped (the half twist).
            let (b0, b1) = if i + 1 < n { (2 * i + 2, 2 * i + 3) } else { (1, 0) };
            t.push([a0, b0, b1]);
            t.push([a0, b1, a1]);
        }
        let (m, r) = repair_triangles(p, t.clone(), &RepairOptions::default()).unwrap();
        assert_eq!(r.reoriented_elements, 0);
        assert_eq!(m.triangles(), &t[..]);
        assert!(!crate::Topology::new(&m).is_oriented());
    }

    #[test]
    fn repairs_everything_and_reports_it() {
        let p =
            vec![v(0., 0.), v(1., 0.), v(0., 1.), v(1., 0.), v(2., 0.), v(9., 9.), v(f64::NAN, 0.)];
        let t = vec![
            [0, 1, 2],  // ok
            [0, 3, 2],  // duplicate after merging 3 -> 1
            [0, 1, 4],  // degenerate (collinear)
            [0, 1, 1],  // repeated vertex
            [0, 1, 17], // out of range
            [0, 6, 2],  // non-finite vertex
        ];
        let (m, r) = repair_triangles(p, t, &RepairOptions::default()).unwrap();
        assert_eq!(m.n_triangles(), 1);
        assert_eq!(m.n_vertices(), 3);
        assert_eq!(r.invalid_elements, vec![4, 5]);
        assert_eq!(r.merged_vertices, 1);
        assert_eq!(r.collapsed_elements, vec![3]);
        assert_eq!(r.degenerate_elements, vec![2]);
        assert_eq!(r.duplicate_elements, vec![1]);
        assert_eq!(r.removed_vertices, 4);
        assert_eq!(r.vertex_map[2], Some(2));
        assert!(!r.is_clean());
    }

    #[test]
    fn near_merge_uses_distance() {
        let p = vec![v(0., 0.), v(1., 0.), v(0., 1.), v(1e-9, 1.0)];
        let t = vec![[0, 1, 2], [0, 1, 3]];
        let (m, r) = repair_triangles(
            p,
            t,
            &RepairOptions { merge_distance: Some(1e-6), ..Default::default() },
        )
        .unwrap();
        assert_eq!(m.n_triangles(), 1);
        assert_eq!(r.merged_vertices, 1);
    }

    #[test]
    fn clean_input_is_untouched() {
        let p = vec![v(0., 0.), v(1., 0.), v(0., 1.)];
        let (m, r) =
            repair_triangles(p.clone(), vec![[0, 1, 2]], &RepairOptions::default()).unwrap();
        assert!(r.is_clean());
        assert_eq!(m.positions(), &p[..]);
    }
}

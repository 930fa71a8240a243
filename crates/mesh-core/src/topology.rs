//! Combinatorial topology of a triangle mesh: unique edges with their incident faces, vertex→face
//! incidence, one-rings, boundary edges and ordered boundary loops, connected components,
//! manifoldness, orientation consistency, Euler characteristic and genus.
//!
//! Conventions: local edge `k` of triangle `[a, b, c]` runs from corner `k` to corner `k + 1`
//! (`ab`, `bc`, `ca`). Edges are stored once, as `[i, j]` with `i < j`, sorted lexicographically,
//! so edge indices are deterministic. Counts such as the Euler characteristic use the *referenced*
//! vertices only (a tetrahedral mesh's surface keeps its interior vertices, unreferenced).

use crate::trimesh::TriMesh;

/// Topology of a [`TriMesh`], computed once by [`Topology::new`] in `O(F log F)`.
#[derive(Debug, Clone)]
pub struct Topology {
    n_vertices: usize,
    n_faces: usize,
    edges: Vec<[usize; 2]>,
    edge_face_offsets: Vec<usize>,
    edge_face_list: Vec<usize>,
    face_edges: Vec<[usize; 3]>,
    vertex_face_offsets: Vec<usize>,
    vertex_face_list: Vec<usize>,
    vertex_edge_offsets: Vec<usize>,
    vertex_edge_list: Vec<usize>,
    referenced: Vec<bool>,
    component_of_vertex: Vec<usize>,
    n_components: usize,
    boundary_loops: Vec<Vec<usize>>,
    nonmanifold_vertices: Vec<usize>,
    inconsistent_edges: Vec<usize>,
}

/// Marker for "no component" (unreferenced vertices).
pub const NO_COMPONENT: usize = usize::MAX;

impl Topology {
    /// Build the topology of `mesh`.
    pub fn new(mesh: &TriMesh) -> Topology {
        let tris = mesh.triangles();
        let nv = mesh.n_vertices();
        let nf = tris.len();

        // Half-edges keyed by their undirected edge, sorted: groups of equal keys are edges.
        let mut half: Vec<(u64, u32)> = Vec::with_capacity(3 * nf);
        for (f, t) in tris.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                half.push((edge_key(a.min(b), a.max(b)), (3 * f + k) as u32));
            }
        }
        sort_unstable(&mut half);

        let mut edges = Vec::with_capacity(half.len() / 2 + 1);
        let mut edge_face_offsets = Vec::with_capacity(half.len() / 2 + 2);
        let mut edge_face_list = Vec::with_capacity(half.len());
        let mut face_edges = vec![[0usize; 3]; nf];
        let mut inconsistent_edges = Vec::new();
        let mut i = 0;
        while i < half.len() {
            let key = half[i].0;
            let e = edges.len();
            edges.push(key_edge(key));
            edge_face_offsets.push(edge_face_list.len());
            let mut j = i;
            while j < half.len() && half[j].0 == key {
                let he = half[j].1 as usize;
                face_edges[he / 3][he % 3] = e;
                edge_face_list.push(he / 3);
                j += 1;
            }
            if j - i == 2 {
                // Consistent orientation: the two faces traverse the edge in opposite directions.
                let d0 = half_edge_forward(tris, half[i].1 as usize);
                let d1 = half_edge_forward(tris, half[i + 1].1 as usize);
                if d0 == d1 {
                    inconsistent_edges.push(e);
                }
            }
            i = j;
        }
        edge_face_offsets.push(edge_face_list.len());

        let (vertex_face_offsets, vertex_face_list) =
            csr(nv, tris.iter().enumerate().flat_map(|(f, t)| t.iter().map(move |&v| (v, f))));
        let (vertex_edge_offsets, vertex_edge_list) =
            csr(nv, edges.iter().enumerate().flat_map(|(e, &[a, b])| [(a, e), (b, e)].into_iter()));
        let mut referenced = vec![false; nv];
        for t in tris {
            for &v in t {
                referenced[v] = true;
            }
        }

        let (component_of_vertex, n_components) = components(nv, &edges, &referenced);

        let mut topo = Topology {
            n_vertices: nv,
            n_faces: nf,
            edges,
            edge_face_offsets,
            edge_face_list,
            face_edges,
            vertex_face_offsets,
            vertex_face_list,
            vertex_edge_offsets,
            vertex_edge_list,
            referenced,
            component_of_vertex,
            n_components,
            boundary_loops: Vec::new(),
            nonmanifold_vertices: Vec::new(),
            inconsistent_edges,
        };
        topo.boundary_loops = topo.compute_boundary_loops(tris);
        topo.nonmanifold_vertices = topo.compute_nonmanifold_vertices();
        topo
    }

    /// Number of vertices of the mesh (referenced or not).
    pub fn n_vertices(&self) -> usize {
        self.n_vertices
    }

    /// Number of vertices used by at least one triangle.
    pub fn n_referenced_vertices(&self) -> usize {
        self.referenced.iter().filter(|&&r| r).count()
    }

    /// Whether each vertex is used by at least one triangle.
    pub fn referenced(&self) -> &[bool] {
        &self.referenced
    }

    /// Number of triangles.
    pub fn n_faces(&self) -> usize {
        self.n_faces
    }

    /// Number of unique undirected edges.
    pub fn n_edges(&self) -> usize {
        self.edges.len()
    }

    /// Unique edges `[i, j]`, `i < j`, sorted lexicographically.
    pub fn edges(&self) -> &[[usize; 2]] {
        &self.edges
    }

    /// The triangles incident to edge `e` (one for a boundary edge, two for an interior manifold
    /// edge, more for a non-manifold edge), in increasing order.
    pub fn edge_faces(&self, e: usize) -> &[usize] {
        &self.edge_face_list[self.edge_face_offsets[e]..self.edge_face_offsets[e + 1]]
    }

    /// For each triangle, the edge index of its local edges `ab`, `bc`, `ca`.
    pub fn face_edges(&self) -> &[[usize; 3]] {
        &self.face_edges
    }

    /// Index of the edge joining `a` and `b`, if any (binary search in the sorted edge list).
    pub fn find_edge(&self, a: usize, b: usize) -> Option<usize> {
        let key = [a.min(b), a.max(b)];
        self.edges.binary_search(&key).ok()
    }

    /// Triangles incident to vertex `v`, in increasing order.
    pub fn vertex_faces(&self, v: usize) -> &[usize] {
        &self.vertex_face_list[self.vertex_face_offsets[v]..self.vertex_face_offsets[v + 1]]
    }

    /// Edges incident to vertex `v`, in increasing order.
    pub fn vertex_edges(&self, v: usize) -> &[usize] {
        &self.vertex_edge_list[self.vertex_edge_offsets[v]..self.vertex_edge_offsets[v + 1]]
    }

    /// The one-ring of `v`: its edge neighbours, in increasing vertex order.
    pub fn one_ring(&self, v: usize) -> Vec<usize> {
        self.vertex_edges(v)
            .iter()
            .map(|&e| {
                let [a, b] = self.edges[e];
                if a == v { b } else { a }
            })
            .collect()
    }

    /// Number of triangles incident to edge `e`.
    pub fn edge_valence(&self, e: usize) -> usize {
        self.edge_face_offsets[e + 1] - self.edge_face_offsets[e]
    }

    /// Edges with exactly one incident triangle, in increasing order.
    pub fn boundary_edges(&self) -> Vec<usize> {
        (0..self.n_edges()).filter(|&e| self.edge_valence(e) == 1).collect()
    }

    /// Per vertex: lies on a boundary edge.
    pub fn vertex_on_boundary(&self) -> Vec<bool> {
        let mut b = vec![false; self.n_vertices];
        for e in self.boundary_edges() {
            let [i, j] = self.edges[e];
            b[i] = true;
            b[j] = true;
        }
        b
    }

    /// Ordered boundary loops as vertex cycles (first vertex not repeated), each following the
    /// orientation of its triangles (the surface lies to the left). Loops are ordered by their
    /// smallest boundary half-edge; at a vertex where several boundary curves touch, the outgoing
    /// boundary edge with the smallest index is taken first.
    pub fn boundary_loops(&self) -> &[Vec<usize>] {
        &self.boundary_loops
    }

    /// Number of boundary loops.
    pub fn n_boundary_loops(&self) -> usize {
        self.boundary_loops.len()
    }

    /// Connected components of referenced vertices (two vertices are connected when an edge
    /// joins them). Components are numbered in order of their smallest vertex.
    pub fn n_components(&self) -> usize {
        self.n_components
    }

    /// Component of each vertex ([`NO_COMPONENT`] for unreferenced vertices).
    pub fn vertex_components(&self) -> &[usize] {
        &self.component_of_vertex
    }

    /// Component of each triangle.
    pub fn face_components(&self, mesh: &TriMesh) -> Vec<usize> {
        mesh.triangles().iter().map(|t| self.component_of_vertex[t[0]]).collect()
    }

    /// Edges with three or more incident triangles.
    pub fn nonmanifold_edges(&self) -> Vec<usize> {
        (0..self.n_edges()).filter(|&e| self.edge_valence(e) > 2).collect()
    }

    /// Vertices whose incident triangles do not form a single fan (a disk or half-disk), for
    /// example the apex shared by two cones, or a vertex on a non-manifold edge.
    pub fn nonmanifold_vertices(&self) -> &[usize] {
        &self.nonmanifold_vertices
    }

    /// True when no edge is non-manifold and no vertex is non-manifold.
    pub fn is_manifold(&self) -> bool {
        self.nonmanifold_vertices.is_empty() && self.nonmanifold_edges().is_empty()
    }

    /// Edges shared by two triangles that traverse them in the same direction.
    pub fn inconsistent_edges(&self) -> &[usize] {
        &self.inconsistent_edges
    }

    /// True when every interior manifold edge is traversed in opposite directions by its two
    /// triangles (orientation consistency; non-manifold edges are not considered here).
    pub fn is_oriented(&self) -> bool {
        self.inconsistent_edges.is_empty()
    }

    /// True when there is no boundary edge.
    pub fn is_closed(&self) -> bool {
        (0..self.n_edges()).all(|e| self.edge_valence(e) != 1)
    }

    /// Euler characteristic χ = V − E + F over referenced vertices.
    pub fn euler_characteristic(&self) -> i64 {
        self.n_referenced_vertices() as i64 - self.n_edges() as i64 + self.n_faces as i64
    }

    /// Total genus, the sum of [`Topology::component_genera`]: `g = (2c − χ − b)/2` with c
    /// components and b boundary loops, for a consistently oriented manifold mesh, closed or
    /// with boundary; `None` otherwise.
    pub fn genus(&self) -> Option<i64> {
        self.component_genera().map(|g| g.iter().sum())
    }

    /// The genus of each connected component (indexed as [`Topology::vertex_components`]):
    /// `g_c = (2 − χ_c − b_c)/2` with `χ_c = V_c − E_c + F_c` and `b_c` boundary loops (the
    /// classification of compact orientable surfaces: a disk 0, an annulus 0, a torus with a
    /// hole 1). `None` unless the mesh is manifold and consistently oriented (a non-orientable
    /// surface, a Möbius strip, has no genus in this sense), or when some `2 − χ_c − b_c` is
    /// odd or negative (which a manifold oriented mesh never gives).
    pub fn component_genera(&self) -> Option<Vec<i64>> {
        if !(self.is_oriented() && self.is_manifold()) {
            return None;
        }
        let c = self.n_components;
        // 2 − χ − b per component: start at 2, subtract V, add E, subtract F, subtract b.
        let mut twice = vec![2i64; c];
        for v in 0..self.n_vertices {
            if self.referenced[v] {
                twice[self.component_of_vertex[v]] -= 1;
            }
        }
        for e in &self.edges {
            twice[self.component_of_vertex[e[0]]] += 1;
        }
        for fe in &self.face_edges {
            twice[self.component_of_vertex[self.edges[fe[0]][0]]] -= 1;
        }
        for l in &self.boundary_loops {
            if let Some(&v) = l.first() {
                twice[self.component_of_vertex[v]] -= 1;
            }
        }
        twice.iter().map(|&t| (t >= 0 && t % 2 == 0).then_some(t / 2)).collect()
    }

    fn compute_boundary_loops(&self, tris: &[[usize; 3]]) -> Vec<Vec<usize>> {
        // Directed boundary half-edges (from, to) in triangle orientation.
        let mut out: Vec<(usize, usize)> = Vec::new();
        for e in self.boundary_edges() {
            let f = self.edge_faces(e)[0];
            let t = tris[f];
            let k = (0..3).find(|&k| self.face_edges[f][k] == e).unwrap_or(0);
            out.push((t[k], t[(k + 1) % 3]));
        }
        out.sort_unstable();
        let mut used = vec![false; out.len()];
        let mut loops = Vec::new();
        for start in 0..out.len() {
            if used[start] {
                continue;
            }
            let mut cycle = Vec::new();
            let mut cur = start;
            loop {
                used[cur] = true;
                let (a, b) = out[cur];
                cycle.push(a);
                // Next: the unused boundary half-edge leaving b with the smallest target.
                let lo = out.partition_point(|&(x, _)| x < b);
                match (lo..out.len()).take_while(|&i| out[i].0 == b).find(|&i| !used[i]) {
                    Some(n) => cur = n,
                    None => break,
                }
            }
            loops.push(cycle);
        }
        loops
    }

    fn compute_nonmanifold_vertices(&self) -> Vec<usize> {
        // A vertex is manifold when its faces form one fan: union the faces around v that share
        // a two-face edge containing v, and count the classes. Runs in parallel over vertices;
        // the result is collected in vertex order, so it is the same for any thread count.
        let flags = crate::parallel::map_range(self.n_vertices, |v| self.is_nonmanifold_vertex(v));
        (0..self.n_vertices).filter(|&v| flags[v]).collect()
    }

    fn is_nonmanifold_vertex(&self, v: usize) -> bool {
        let faces = self.vertex_faces(v);
        if faces.len() <= 1 {
            return false;
        }
        let mut parent = [0usize; 32];
        let mut heap: Vec<usize>;
        let parent: &mut [usize] = if faces.len() <= 32 {
            &mut parent[..faces.len()]
        } else {
            heap = vec![0; faces.len()];
            &mut heap
        };
        for (i, p) in parent.iter_mut().enumerate() {
            *p = i;
        }
        fn find(p: &mut [usize], mut x: usize) -> usize {
            while p[x] != x {
                p[x] = p[p[x]];
                x = p[x];
            }
            x
        }
        let mut classes = faces.len();
        for &e in self.vertex_edges(v) {
            let ef = self.edge_faces(e);
            if ef.len() > 2 {
                return true;
            }
            if ef.len() == 2 {
                let (Ok(a), Ok(b)) = (faces.binary_search(&ef[0]), faces.binary_search(&ef[1]))
                else {
                    continue;
                };
                let (ra, rb) = (find(parent, a), find(parent, b));
                if ra != rb {
                    parent[ra] = rb;
                    classes -= 1;
                }
            }
        }
        classes > 1
    }
}

fn edge_key(a: usize, b: usize) -> u64 {
    ((a as u64) << 32) | b as u64
}

fn key_edge(k: u64) -> [usize; 2] {
    [(k >> 32) as usize, (k & 0xffff_ffff) as usize]
}

/// Direction of half-edge `he` relative to its sorted key: true when it runs from low to high.
fn half_edge_forward(tris: &[[usize; 3]], he: usize) -> bool {
    let t = tris[he / 3];
    let k = he % 3;
    t[k] < t[(k + 1) % 3]
}

fn sort_unstable(v: &mut [(u64, u32)]) {
    // Keys are unique (the half-edge id breaks ties), so an unstable sort is deterministic.
    #[cfg(feature = "parallel")]
    {
        use rayon::slice::ParallelSliceMut;
        v.par_sort_unstable();
    }
    #[cfg(not(feature = "parallel"))]
    v.sort_unstable();
}

/// Compressed rows from (row, value) pairs; values within a row keep their increasing order
/// because pairs are produced in increasing value order.
fn csr(n: usize, pairs: impl Iterator<Item = (usize, usize)> + Clone) -> (Vec<usize>, Vec<usize>) {
    let mut offsets = vec![0usize; n + 1];
    for (r, _) in pairs.clone() {
        offsets[r + 1] += 1;
    }
    for i in 0..n {
        offsets[i + 1] += offsets[i];
    }
    let mut fill = offsets.clone();
    let mut list = vec![0usize; offsets[n]];
    for (r, x) in pairs {
        list[fill[r]] = x;
        fill[r] += 1;
    }
    (offsets, list)
}

/// Connected components of referenced vertices via union–find over edges.
fn components(nv: usize, edges: &[[usize; 2]], referenced: &[bool]) -> (Vec<usize>, usize) {
    let mut parent: Vec<usize> = (0..nv).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for &[a, b] in edges {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent[ra.max(rb)] = ra.min(rb);
        }
    }
    let mut label = vec![NO_COMPONENT; nv];
    let mut n = 0;
    for v in 0..nv {
        if !referenced[v] {
            continue;
        }
        let r = find(&mut parent, v);
        if label[r] == NO_COMPONENT {
            label[r] = n;
            n += 1;
        }
        label[v] = label[r];
    }
    (label, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trimesh::Vec3;

    fn mesh(p: &[[f64; 3]], t: &[[usize; 3]]) -> TriMesh {
        TriMesh::new(p.iter().map(|q| Vec3::new(q[0], q[1], q[2])).collect(), t.to_vec()).unwrap()
    }

    fn tetrahedron() -> TriMesh {
        mesh(
            &[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
            &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
    }

    #[test]
    fn closed_tetrahedron() {
        let t = Topology::new(&tetrahedron());
        assert_eq!(t.n_edges(), 6);
        assert_eq!(t.euler_characteristic(), 2);
        assert!(t.is_closed() && t.is_oriented() && t.is_manifold());
        assert_eq!(t.genus(), Some(0));
        assert_eq!(t.n_components(), 1);
        assert!(t.boundary_loops().is_empty());
        assert_eq!(t.one_ring(0), vec![1, 2, 3]);
    }

    #[test]
    fn square_boundary_loop_is_ordered_ccw() {
        let m = mesh(
            &[[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
            &[[0, 1, 2], [0, 2, 3]],
        );
        let t = Topology::new(&m);
        assert_eq!(t.boundary_loops(), &[vec![0, 1, 2, 3]]);
        assert_eq!(t.euler_characteristic(), 1);
        // A disk: χ = 1, one boundary loop.
        assert_eq!(t.genus(), Some(0));
        assert_eq!(t.edge_faces(t.find_edge(0, 2).unwrap()), &[0, 1]);
    }

    #[test]
    fn flipped_face_is_inconsistent() {
        let m = mesh(
            &[[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]],
            &[[0, 1, 2], [0, 3, 2]],
        );
        let t = Topology::new(&m);
        assert!(!t.is_oriented());
        assert_eq!(t.inconsistent_edges(), &[t.find_edge(0, 2).unwrap()]);
    }

    #[test]
    fn bowtie_vertex_and_fin_edge_are_nonmanifold() {
        // Two triangles touching at vertex 0 only.
        let m = mesh(
            &[[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [-1., 0., 0.], [-1., -1., 0.]],
            &[[0, 1, 2], [0, 3, 4]],
        );
        let t = Topology::new(&m);
        assert_eq!(t.nonmanifold_vertices(), &[0]);
        assert!(t.nonmanifold_edges().is_empty());
        assert_eq!(t.n_components(), 1);
        // Three triangles on one edge.
        let m = mesh(
            &[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., -1., 0.], [0., 0., 1.]],
            &[[0, 1, 2], [1, 0, 3], [0, 1, 4]],
        );
        let t = Topology::new(&m);
        assert_eq!(t.nonmanifold_edges(), vec![t.find_edge(0, 1).unwrap()]);
        assert!(!t.is_manifold());
        assert_eq!(t.genus(), None);
    }

    #[test]
    fn two_components_and_unreferenced_vertex() {
        let mut p: Vec<[f64; 3]> = vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]];
        p.push([5., 5., 5.]); // unreferenced
        p.extend([[3., 0., 0.], [4., 0., 0.], [3., 1., 0.]]);
        let m = mesh(&p, &[[0, 1, 2], [4, 5, 6]]);
        let t = Topology::new(&m);
        assert_eq!(t.n_components(), 2);
        assert_eq!(t.vertex_components()[3], NO_COMPONENT);
        assert_eq!(t.vertex_components()[4], 1);
        assert_eq!(t.euler_characteristic(), 2);
        assert_eq!(t.n_boundary_loops(), 2);
        // Two disks.
        assert_eq!(t.component_genera(), Some(vec![0, 0]));
    }

    #[test]
    fn genus_with_boundary_per_component() {
        use crate::generate::{TorusParams, torus};
        let g = torus(&TorusParams { nu: 12, nv: 8, ..Default::default() }).unwrap();
        let (p, tris) = (g.mesh.positions().to_vec(), g.mesh.triangles().to_vec());
        // A torus with one triangle removed: χ = −1, one boundary loop, genus 1.
        let holed = TriMesh::new(p.clone(), tris[1..].to_vec()).unwrap();
        let t = Topology::new(&holed);
        assert_eq!((t.euler_characteristic(), t.n_boundary_loops()), (-1, 1));
        assert_eq!(t.component_genera(), Some(vec![1]));
        // Beside it, a disk of one triangle (a second component): genera [1, 0], total 1.
        let mut p2 = p.clone();
        let base = p2.len();
        p2.extend([Vec3::new(9.0, 0.0, 0.0), Vec3::new(10.0, 0.0, 0.0), Vec3::new(9.0, 1.0, 0.0)]);
        let mut t2 = tris[1..].to_vec();
        t2.push([base, base + 1, base + 2]);
        let t = Topology::new(&TriMesh::new(p2, t2).unwrap());
        assert_eq!(t.component_genera(), Some(vec![1, 0]));
        assert_eq!(t.genus(), Some(1));
        // An annulus (a catenoid piece): χ = 0, two boundary loops, genus 0.
        let cat = crate::generate::catenoid(&Default::default()).unwrap();
        let t = Topology::new(&cat.mesh);
        assert_eq!((t.euler_characteristic(), t.n_boundary_loops()), (0, 2));
        assert_eq!(t.component_genera(), Some(vec![0]));
    }
}

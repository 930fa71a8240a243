//! The cotan mean curvature of every vertex (Meyer et al. 2003; used by the stability index of
//! minimal and cmc surfaces, thesis §3.5).

use crate::error::{Error, Result};
use crate::sparse::SparseMatrix;
use crate::trimesh::Vec3;

/// The discrete mean curvature `H_i = ⟨(S x)_i, N_i⟩ / (2 m_i)` of every vertex, from the cotan
/// stiffness `s` ([`crate::stiffness::cotan_stiffness`]), the positions `x`, the lumped masses
/// `m` ([`crate::mass::lumped_mass`]) and unit vertex normals `N`.
///
/// The cotan area gradient `(S x)_i` is the integrated mean-curvature normal `2 H_i N_i m_i`
/// (Meyer et al. 2003: `H N = ½ M⁻¹ S x`, i.e. `−½ Δx` with the cotan Laplacian), so `H` is
/// positive on a sphere with outward normals (`1/R` up to the discretisation error). The
/// products `(S x)_i` are summed column by column in index order.
///
/// Errors: [`Error::LengthMismatch`] unless `s` is `n × n` and `mass` and `normals` have
/// length `n = positions.len()`.
pub fn vertex_mean_curvature(
    s: &SparseMatrix,
    positions: &[Vec3],
    mass: &[f64],
    normals: &[Vec3],
) -> Result<Vec<f64>> {
    let n = positions.len();
    for (what, got) in [
        ("stiffness rows (one per position)", s.nrows()),
        ("stiffness columns (one per position)", s.ncols()),
        ("masses (one per position)", mass.len()),
        ("normals (one per position)", normals.len()),
    ] {
        if got != n {
            return Err(Error::LengthMismatch { what, expected: n, got });
        }
    }
    let mut sx = vec![Vec3::zeros(); n];
    for (j, pj) in positions.iter().enumerate() {
        for (i, &v) in s.row_idx_of_col(j).zip(s.val_of_col(j)) {
            sx[i] += v * pj;
        }
    }
    Ok(sx.iter().zip(normals).zip(mass).map(|((g, n), m)| g.dot(n) / (2.0 * m)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curvature::{NormalWeighting, vertex_normals};
    use crate::generate::{IcosphereParams, icosphere};

    #[test]
    fn a_sphere_has_h_one_over_r() {
        for radius in [1.0, 4.0] {
            let g = icosphere(&IcosphereParams { subdivisions: 3, radius }).unwrap();
            let m = &g.mesh;
            let s = crate::stiffness::cotan_stiffness(m).unwrap();
            let mass = crate::mass::lumped_mass(m);
            let n = vertex_normals(m, NormalWeighting::Uniform);
            let h = vertex_mean_curvature(&s, m.positions(), &mass, &n).unwrap();
            let total: f64 = mass.iter().sum();
            let mean = h.iter().zip(&mass).map(|(h, m)| h * m).sum::<f64>() / total;
            // The inscribed level-3 icosphere: mass-weighted mean H = 1/R up to its O(h²)
            // error (measured 0.9995 / R).
            assert!((mean * radius - 1.0).abs() < 5e-3, "R = {radius}: mean H {mean}");
            assert!(h.iter().all(|&x| x > 0.0));
        }
    }

    #[test]
    fn wrong_lengths_are_typed_errors() {
        let g = icosphere(&IcosphereParams { subdivisions: 1, radius: 1.0 }).unwrap();
        let m = &g.mesh;
        let s = crate::stiffness::cotan_stiffness(m).unwrap();
        let mass = crate::mass::lumped_mass(m);
        let n = vertex_normals(m, NormalWeighting::Uniform);
        let nv = m.n_vertices();
        let short = &m.positions()[..nv - 1];
        let e = vertex_mean_curvature(&s, short, &mass[..nv - 1], &n[..nv - 1]).unwrap_err();
        assert!(matches!(e, Error::LengthMismatch { got, .. } if got == nv), "{e}");
        let e = vertex_mean_curvature(&s, m.positions(), &mass[..3], &n).unwrap_err();
        assert!(matches!(e, Error::LengthMismatch { got: 3, .. }), "{e}");
        let e = vertex_mean_curvature(&s, m.positions(), &mass, &n[..5]).unwrap_err();
        assert!(matches!(e, Error::LengthMismatch { got: 5, .. }), "{e}");
    }
}

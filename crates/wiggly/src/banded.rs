//! A banded LU with partial pivoting (row-equilibrated) for the `O(m)` solves.
//!
//! The banded solver stores row `i` for columns `i − kl ..= i + ku + kl` (the extra `kl` columns
//! hold the fill-in from row interchanges), costs `O(n · kl · (ku + kl))`, and never allocates
//! after construction: `reset` reuses the buffers for the next system of the same or smaller
//! size.

use crate::error::{Error, Result};

/// Pivot threshold after row equilibration (every row scaled to max-norm 1). A system whose
/// pivot falls below it is reported as singular: well above rounding (`~n ε`), well below any
/// pivot of a system with a unique, representable solution that we met in tests.
pub(crate) const PIVOT_TOL: f64 = 1e-14;

/// An `n×n` band matrix with `kl` sub- and `ku` super-diagonals, factored in place.
#[derive(Debug, Clone)]
pub(crate) struct Banded {
    n: usize,
    kl: usize,
    ku: usize,
    w: usize,
    a: Vec<f64>,
    scale: Vec<f64>,
    piv: Vec<usize>,
}

impl Banded {
    /// An empty matrix; call [`Banded::reset`] before use.
    pub fn new() -> Banded {
        Banded { n: 0, kl: 0, ku: 0, w: 1, a: Vec::new(), scale: Vec::new(), piv: Vec::new() }
    }

    /// Zeroes the matrix for a new `n×n` system with the given bandwidths (reuses memory).
    pub fn reset(&mut self, n: usize, kl: usize, ku: usize) {
        self.n = n;
        self.kl = kl;
        self.ku = ku;
        self.w = 2 * kl + ku + 1;
        self.a.clear();
        self.a.resize(n * self.w, 0.0);
        self.scale.clear();
        self.scale.resize(n, 1.0);
        self.piv.clear();
        self.piv.resize(n, 0);
    }

    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        i * self.w + (j + self.kl - i)
    }

    /// Adds `v` to entry `(i, j)`, which must lie inside the band (`j + kl ≥ i`, `j ≤ i + ku`).
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(j + self.kl >= i && j <= i + self.ku, "({i},{j}) outside band");
        let k = self.idx(i, j);
        self.a[k] += v;
    }

    /// Factors `P A = L U` with row equilibration and partial pivoting. `context` names the
    /// system in the error.
    pub fn factor(&mut self, context: &'static str) -> Result<()> {
        let (n, kl, ku, w) = (self.n, self.kl, self.ku, self.w);
        for i in 0..n {
            // Row i holds columns i−kl ..= i+ku at offsets (j + kl − i) ∈ [0, kl + ku].
            let row = &mut self.a[i * w..(i + 1) * w];
            let m = row.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if m == 0.0 || !m.is_finite() {
                return Err(Error::Singular { context, row: i, pivot: 0.0 });
            }
            let s = 1.0 / m;
            self.scale[i] = s;
            for x in row.iter_mut() {
                *x *= s;
            }
        }
        for k in 0..n {
            let last = (k + kl).min(n - 1);
            let mut p = k;
            let mut best = self.a[self.idx(k, k)].abs();
            for i in k + 1..=last {
                let v = self.a[self.idx(i, k)].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if best.is_nan() || best < PIVOT_TOL {
                return Err(Error::Singular { context, row: k, pivot: best });
            }
            self.piv[k] = p;
            let cmax = (k + ku + kl).min(n - 1);
            if p != k {
                for j in k..=cmax {
                    let (x, y) = (self.idx(k, j), self.idx(p, j));
                    self.a.swap(x, y);
                }
            }
            let (top, bot) = self.a.split_at_mut((k + 1) * w);
            let rk = &top[k * w..];
            let d = rk[kl];
            // Columns k+1 ..= cmax of row k, at offsets kl+1 ..= cmax − k + kl.
            let urow = &rk[kl + 1..=cmax - k + kl];
            for i in k + 1..=last {
                let ri = &mut bot[(i - k - 1) * w..(i - k) * w];
                let ik = k + kl - i;
                let l = ri[ik] / d;
                ri[ik] = l;
                if l != 0.0 {
                    let base = k + 1 + kl - i;
                    for (x, &u) in ri[base..base + urow.len()].iter_mut().zip(urow) {
                        *x -= l * u;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place (after [`Banded::factor`]).
    pub fn solve(&self, b: &mut [f64]) {
        let (n, kl, ku, w) = (self.n, self.kl, self.ku, self.w);
        for (bi, s) in b.iter_mut().zip(&self.scale) {
            *bi *= s;
        }
        for k in 0..n {
            let p = self.piv[k];
            if p != k {
                b.swap(k, p);
            }
            let bk = b[k];
            for i in k + 1..=(k + kl).min(n - 1) {
                b[i] -= self.a[i * w + k + kl - i] * bk;
            }
        }
        for i in (0..n).rev() {
            let row = &self.a[i * w..(i + 1) * w];
            let hi = (i + ku + kl).min(n - 1);
            let mut acc = b[i];
            for (&a, &x) in row[kl + 1..=hi - i + kl].iter().zip(&b[i + 1..=hi]) {
                acc -= a * x;
            }
            b[i] = acc / row[kl];
        }
    }
}

/// Solves the tridiagonal system with sub-diagonal `dl` (`dl[i]` at `(i+1, i)`), diagonal `d`
/// and super-diagonal `du` (`du[i]` at `(i, i+1)`) in place for every right-hand side in
/// `rhs`, by Gaussian elimination with partial pivoting (LAPACK `dgtsv`) after row
/// equilibration; `du2` is scratch for the fill-in. Same pivot test as [`Banded::factor`]. All
/// slices have length `n` (`dl`, `du`: the last entry is unused).
pub(crate) fn tridiag_solve_multi(
    dl: &mut [f64],
    d: &mut [f64],
    du: &mut [f64],
    du2: &mut [f64],
    rhs: &mut [&mut [f64]],
    context: &'static str,
) -> Result<()> {
    let n = d.len();
    for i in 0..n {
        let mut m = d[i].abs();
        if i > 0 {
            m = m.max(dl[i - 1].abs());
        }
        if i + 1 < n {
            m = m.max(du[i].abs());
        }
        if m == 0.0 || !m.is_finite() {
            return Err(Error::Singular { context, row: i, pivot: 0.0 });
        }
        let s = 1.0 / m;
        d[i] *= s;
        for b in rhs.iter_mut() {
            b[i] *= s;
        }
        if i > 0 {
            dl[i - 1] *= s;
        }
        if i + 1 < n {
            du[i] *= s;
        }
    }
    let sing = |row: usize, pivot: f64| Err(Error::Singular { context, row, pivot });
    for i in 0..n.saturating_sub(1) {
        du2[i] = 0.0;
        if d[i].abs() >= dl[i].abs() {
            if d[i].is_nan() || d[i].abs() < PIVOT_TOL {
                return sing(i, d[i].abs());
            }
            let f = dl[i] / d[i];
            d[i + 1] -= f * du[i];
            for b in rhs.iter_mut() {
                b[i + 1] -= f * b[i];
            }
        } else {
            // Interchange rows i and i+1.
            let f = d[i] / dl[i];
            d[i] = dl[i];
            let t = d[i + 1];
            d[i + 1] = du[i] - f * t;
            if i + 2 < n {
                du2[i] = du[i + 1];
                du[i + 1] *= -f;
            }
            du[i] = t;
            for b in rhs.iter_mut() {
                let bt = b[i];
                b[i] = b[i + 1];
                b[i + 1] = bt - f * b[i + 1];
            }
        }
    }
    if n > 0 && (d[n - 1].is_nan() || d[n - 1].abs() < PIVOT_TOL) {
        return sing(n - 1, d[n - 1].abs());
    }
    for b in rhs.iter_mut() {
        for i in (0..n).rev() {
            let mut acc = b[i];
            if i + 1 < n {
                acc -= du[i] * b[i + 1];
            }
            if i + 2 < n {
                acc -= du2[i] * b[i + 2];
            }
            b[i] = acc / d[i];
        }
    }
    Ok(())
}

/// Solves the dense `n×n` system (`n ≤ 4`) stored as `a[i][0..n]` with right-hand side
/// `a[i][4]`, by row equilibration and partial pivoting; returns the first two unknowns.
pub(crate) fn dense_solve(
    a: &mut [[f64; 5]; 4],
    n: usize,
    context: &'static str,
) -> Result<[f64; 2]> {
    for (i, row) in a.iter_mut().enumerate().take(n) {
        let m = row[..n].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if m == 0.0 || !m.is_finite() {
            return Err(Error::Singular { context, row: i, pivot: 0.0 });
        }
        for x in row.iter_mut() {
            *x /= m;
        }
    }
    for k in 0..n {
        let p = (k..n).max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs())).unwrap_or(k);
        a.swap(k, p);
        let d = a[k][k];
        if d.is_nan() || d.abs() < PIVOT_TOL {
            return Err(Error::Singular { context, row: k, pivot: d.abs() });
        }
        for i in k + 1..n {
            let f = a[i][k] / d;
            for j in k..5 {
                a[i][j] -= f * a[k][j];
            }
        }
    }
    let mut x = [0.0; 4];
    for i in (0..n).rev() {
        let mut acc = a[i][4];
        for j in i + 1..n {
            acc -= a[i][j] * x[j];
        }
        x[i] = acc / a[i][i];
    }
    Ok([x[0], x[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn banded_matches_dense() {
        // A random-ish 9×9 band matrix with kl = 2, ku = 1 that needs pivoting.
        let n = 9;
        let (kl, ku) = (2, 1);
        let mut dense = vec![vec![0.0; n]; n];
        let mut b = Banded::new();
        b.reset(n, kl, ku);
        for i in 0..n {
            for j in i.saturating_sub(kl)..=(i + ku).min(n - 1) {
                let v = ((i * 7 + j * 3) % 11) as f64 - 5.0 + if i == j { 0.0 } else { 0.5 };
                dense[i][j] = v;
                b.add(i, j, v);
            }
        }
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64) - 3.5).collect();
        let mut rhs: Vec<f64> =
            (0..n).map(|i| (0..n).map(|j| dense[i][j] * x_true[j]).sum()).collect();
        b.factor("test").unwrap();
        b.solve(&mut rhs);
        for i in 0..n {
            assert!((rhs[i] - x_true[i]).abs() < 1e-12, "{i}: {} {}", rhs[i], x_true[i]);
        }
    }

    #[test]
    fn tridiagonal_matches_banded() {
        let n = 7;
        let dl0: Vec<f64> = (0..n).map(|i| 3.0 - (i as f64) * 0.9).collect();
        let d0: Vec<f64> =
            (0..n).map(|i| if i % 3 == 0 { 0.1 } else { 2.0 - i as f64 * 0.3 }).collect();
        let du0: Vec<f64> = (0..n).map(|i| 1.0 + (i as f64) * 0.5).collect();
        let rhs: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut band = Banded::new();
        band.reset(n, 1, 1);
        for i in 0..n {
            band.add(i, i, d0[i]);
            if i + 1 < n {
                band.add(i + 1, i, dl0[i]);
                band.add(i, i + 1, du0[i]);
            }
        }
        band.factor("t").unwrap();
        let mut x1 = rhs.clone();
        band.solve(&mut x1);
        let (mut dl, mut d, mut du, mut du2, mut x2) = (dl0, d0, du0, vec![0.0; n], rhs);
        tridiag_solve_multi(&mut dl, &mut d, &mut du, &mut du2, &mut [&mut x2], "t").unwrap();
        for i in 0..n {
            assert!(
                (x1[i] - x2[i]).abs() < 1e-13 * (1.0 + x1[i].abs()),
                "{i}: {} {}",
                x1[i],
                x2[i]
            );
        }
    }

    #[test]
    fn singular_is_detected() {
        let mut b = Banded::new();
        b.reset(3, 1, 1);
        for (i, j, v) in [(0, 0, 1.0), (0, 1, 2.0), (1, 0, 2.0), (1, 1, 4.0), (2, 2, 1.0)] {
            b.add(i, j, v);
        }
        assert!(matches!(b.factor("t"), Err(Error::Singular { .. })));
    }
}

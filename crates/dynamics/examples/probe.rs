use dynamics::model::MeshModel;
use dynamics::shell::ShellParams;
use dynamics::stvk::{Material, StvkParams};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::*;
use faer::{Conj, Mat, Par, Side};
use mesh_core::generate::{TetBoxParams, TorusParams, tet_box, torus};
use spectral::eigen::{EigenOptions, Mass, Shift, lowest_eigenpairs, shifted};
use std::time::Instant;

fn nd_order(k: &mesh_core::sparse::SparseMatrix, pos: &[f64], leaf: usize) -> Vec<usize> {
    let nv = k.nrows() / 3;
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); nv];
    for j in 0..k.ncols() {
        for &i in k.row_idx_of_col_raw(j) {
            let (a, b) = (i / 3, j / 3);
            if a != b {
                adj[b].push(a);
            }
        }
    }
    for a in adj.iter_mut() {
        a.sort_unstable();
        a.dedup();
    }
    let mut order = Vec::with_capacity(nv);
    let mut part = vec![0u32; nv];
    let mut next_id = 1u32;
    fn rec(
        set: Vec<usize>,
        id: u32,
        adj: &[Vec<usize>],
        pos: &[f64],
        part: &mut [u32],
        next: &mut u32,
        order: &mut Vec<usize>,
        leaf: usize,
    ) {
        if set.len() <= leaf {
            order.extend(set);
            return;
        }
        // axis of largest extent
        let mut lo = [f64::MAX; 3];
        let mut hi = [f64::MIN; 3];
        for &v in &set {
            for d in 0..3 {
                lo[d] = lo[d].min(pos[3 * v + d]);
                hi[d] = hi[d].max(pos[3 * v + d]);
            }
        }
        let ax = (0..3).max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b]))).unwrap();
        let mut s = set.clone();
        s.sort_by(|&a, &b| pos[3 * a + ax].total_cmp(&pos[3 * b + ax]));
        let half = s.len() / 2;
        let (ia, ib) = (*next, *next + 1);
        *next += 2;
        for (r, &v) in s.iter().enumerate() {
            part[v] = if r < half { ia } else { ib };
        }
        // separator: vertices of A adjacent to B
        let mut a_set = Vec::new();
        let mut b_set = Vec::new();
        let mut sep = Vec::new();
        for &v in &s {
            if part[v] == ia && adj[v].iter().any(|&u| part[u] == ib) {
                sep.push(v);
            }
        }
        for &v in &sep {
            part[v] = u32::MAX;
        }
        for &v in &s {
            if part[v] == ia {
                a_set.push(v)
            } else if part[v] == ib {
                b_set.push(v)
            }
        }
        let _ = id;
        rec(a_set, ia, adj, pos, part, next, order, leaf);
        rec(b_set, ib, adj, pos, part, next, order, leaf);
        order.extend(sep);
    }
    rec((0..nv).collect(), 0, &adj, pos, &mut part, &mut next_id, &mut order, leaf);
    order.iter().flat_map(|&v| [3 * v, 3 * v + 1, 3 * v + 2]).collect()
}

fn main() {
    let which = std::env::args().nth(1).unwrap_or("shell".into());
    let model = if which == "shell" {
        let t = torus(&TorusParams { nu: 200, nv: 140, ..Default::default() }).unwrap().mesh;
        MeshModel::shell(&t, &ShellParams::default(), 9.81).unwrap()
    } else {
        let b = tet_box(&TetBoxParams { size: [1.0, 1.0, 1.0], n: [26, 26, 25] }).unwrap().mesh;
        let p =
            StvkParams { material: Material::Young { young: 1000.0, poisson: 0.3 }, density: 1.0 };
        MeshModel::stvk(&b, &p, 9.81).unwrap()
    };
    if std::env::var("ASM").is_ok() {
        for _ in 0..5 {
            let t = Instant::now();
            let k = model.potential.rest_hessian().unwrap();
            let t1 = t.elapsed().as_secs_f64();
            let g = model.potential.gradient(&model.rest).unwrap();
            println!(
                "rest hessian {t1:.3} s, gradient {:.3} s ({} {})",
                t.elapsed().as_secs_f64() - t1,
                k.nrows(),
                g.len()
            );
        }
        return;
    }
    let k = model.potential.rest_hessian().unwrap();
    let n = k.nrows();
    let m = Mass::Diagonal(&model.mass);
    let tr = spectral::eigen::diagonal_of(&k).iter().sum::<f64>() / model.mass.iter().sum::<f64>();
    let sigma = -1e-8 * tr;
    let a = shifted(&k, &m, sigma).unwrap();
    println!("n {n} nnz(K) {}", k.val().len());
    faer::set_global_parallelism(Par::Seq);
    let fwd = nd_order(&k, &model.rest, 64);
    let mut inv = vec![0usize; n];
    for (i, &p) in fwd.iter().enumerate() {
        inv[p] = i;
    }
    let p1 = faer::perm::PermRef::new_checked(&fwd, &inv, n);

    for (name, ord) in [("amd", SymmetricOrdering::Amd), ("nd-fwd", SymmetricOrdering::Custom(p1))]
        .into_iter()
        .filter(|_| std::env::var("FACT").is_ok())
    {
        let t = Instant::now();
        let sym = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            ord,
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::AUTO,
                ..Default::default()
            },
        )
        .unwrap();
        let ts = t.elapsed().as_secs_f64();
        let kind = match sym.raw() {
            SymbolicCholeskyRaw::Simplicial(_) => "simplicial".to_string(),
            SymbolicCholeskyRaw::Supernodal(s) => format!("supernodal {}", s.n_supernodes()),
        };
        let mut vals = vec![0.0; sym.len_val()];
        let par = if name == "amd" { Par::Seq } else { Par::rayon(2) };
        let mut mem =
            MemBuffer::new(sym.factorize_numeric_llt_scratch::<f64>(par, Default::default()));
        let t = Instant::now();
        sym.factorize_numeric_llt(
            &mut vals,
            a.as_ref(),
            Side::Lower,
            Default::default(),
            par,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .unwrap();
        let tn = t.elapsed().as_secs_f64();
        println!(
            "{name}: symbolic {ts:.3} s, numeric {tn:.3} s, len_val {} ({kind})",
            sym.len_val()
        );
        for (nr, par) in [(8usize, Par::Seq), (8, Par::rayon(2))] {
            let mut x = Mat::<f64>::from_fn(n, nr, |i, j| ((i * 31 + j * 17) % 97) as f64);
            let mut mem = MemBuffer::new(sym.solve_in_place_scratch::<f64>(nr, par));
            let t = Instant::now();
            let reps = 3;
            for _ in 0..reps {
                LltRef::new(&sym, &vals).solve_in_place_with_conj(
                    Conj::No,
                    x.as_mut(),
                    par,
                    MemStack::new(&mut mem),
                );
            }
            let dt = t.elapsed().as_secs_f64() / reps as f64;
            println!("  solve {nr} rhs {par:?}: {:.4} s ({:.2} ms/rhs)", dt, 1e3 * dt / nr as f64);
        }
    }
    let cfgs: Vec<(usize, Option<usize>)> = std::env::args()
        .skip(2)
        .map(|a| {
            let mut it = a.split(',');
            (it.next().unwrap().parse().unwrap(), it.next().map(|x| x.parse().unwrap()))
        })
        .collect();
    for (block, md) in cfgs {
        let opts = EigenOptions {
            shift: Shift::Below(sigma),
            block: Some(block),
            max_dim: md,
            certify: std::env::var("CERT").is_ok(),
            ..Default::default()
        };
        if std::env::var("MT").is_ok() {
            faer::set_global_parallelism(Par::rayon(2));
        }
        let t = Instant::now();
        let kk: usize = std::env::var("KK").map(|v| v.parse().unwrap()).unwrap_or(20);
        let info = lowest_eigenpairs(&k, m, kk, &opts).unwrap();
        let s = &info.stats;
        println!(
            "block {block} md {md:?}: {:.3} s; fact {} {:.3}, solves {} {:.3}, ortho {:.3}, rr {:.3}, restart {:.3}, cert {:.3} {} wait {:.3}, restarts {} n={} {:?}",
            t.elapsed().as_secs_f64(),
            s.factorizations,
            s.factor_seconds,
            s.solves,
            s.solve_seconds,
            s.ortho_seconds,
            s.rayleigh_ritz_seconds,
            s.restart_seconds,
            s.certify_seconds,
            s.certify_concurrent,
            s.certify_wait_seconds,
            info.iterations,
            info.values.len(),
            s.inertia
        );
    }
}

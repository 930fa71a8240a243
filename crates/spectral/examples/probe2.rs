use faer::Par;
use mesh_core::generate::{IcosphereParams, icosphere};
use mesh_core::mass::lumped_mass;
use mesh_core::stiffness::cotan_stiffness;
use spectral::eigen::{EigenOptions, Mass, lowest_eigenpairs, relative_residuals};
use std::time::Instant;
fn main() {
    let mesh = icosphere(&IcosphereParams { subdivisions: 6, radius: 1.0 }).unwrap().mesh;
    let s = cotan_stiffness(&mesh).unwrap();
    let m = lumped_mass(&mesh);
    faer::set_global_parallelism(Par::Seq);
    for a in std::env::args().skip(1) {
        let mut it = a.split(',');
        let k: usize = it.next().unwrap().parse().unwrap();
        let md: Option<usize> = it.next().map(|x| x.parse().unwrap());
        let blk: Option<usize> = it.next().map(|x| x.parse().unwrap());
        let tol: f64 = std::env::var("TOL").map(|v| v.parse().unwrap()).unwrap_or(1e-12);
        let slice: usize = std::env::var("SLICE").map(|v| v.parse().unwrap()).unwrap_or(200);
        let opts = EigenOptions { max_dim: md, block: blk, tol, slice, ..Default::default() };
        let t = Instant::now();
        let info = lowest_eigenpairs(&s, Mass::Diagonal(&m), k, &opts).unwrap();
        let dt = t.elapsed().as_secs_f64();
        let rr = relative_residuals(&s, &Mass::Diagonal(&m), &info.values, info.vectors.as_ref());
        let st = &info.stats;
        println!(
            "k {k} md {md:?}: {dt:.3} s; solves {} {:.3}, ortho {:.3}, rr {:.3}, restart {:.3}, cert {:.3}; restarts {}, n {}, relres {:.1e} orth {:.1e} basis {}",
            st.solves,
            st.solve_seconds,
            st.ortho_seconds,
            st.rayleigh_ritz_seconds,
            st.restart_seconds,
            st.certify_seconds,
            info.iterations,
            info.values.len(),
            rr.iter().cloned().fold(0.0, f64::max),
            info.orthogonality_error,
            st.max_dim
        );
    }
}

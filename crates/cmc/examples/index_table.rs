//! The index, nullity and lowest Jacobi eigenvalues of the fixture surfaces (docs/oracles.md §2–5),
//! with averaged, area-weighted and exact normals, and the mean-curvature spread.
//!
//! Run: `cargo run --release -p cmc --example index_table`.

use cmc::{
    IndexOptions, JACOBI_T, Method, Normals, jacobi_operator, mean_curvature_spread,
    stability_index_checked,
};
use mesh_core::curvature::NormalWeighting;
use mesh_core::generate::{self, Generated};
use std::f64::consts::PI;

fn row(name: &str, g: &Generated) -> Result<(), Box<dyn std::error::Error>> {
    let choices = [
        Normals::Weighted(NormalWeighting::Uniform),
        Normals::Weighted(NormalWeighting::Area),
        Normals::Given(g.normals.clone().ok_or("no exact normals")?),
    ];
    for normals in choices {
        let op = jacobi_operator(&g.mesh, &normals, JACOBI_T)?;
        let methods: &[Method] = if op.n() <= 3000 {
            &[Method::Inertia, Method::Eigen, Method::Dense]
        } else {
            &[Method::Inertia, Method::Eigen]
        };
        let counts = stability_index_checked(&op, methods, &IndexOptions::default())?;
        let e = &counts[1];
        let spread = mean_curvature_spread(&op);
        let neg = e.negative_eigenvalues.clone().unwrap_or_default();
        let zero = e.zero_eigenvalues.clone().unwrap_or_default();
        println!(
            "{name:<28} {:<8} n={:<6} index {} nullity {}  neg {:?} zero {:?} +min {:.5} ε {:.2e}  H-spread {:.4}  ({:.2} s inertia, {:.2} s eigen)",
            normals.name(),
            op.n(),
            e.index,
            e.nullity,
            neg.iter().map(|x| format!("{x:.5}")).collect::<Vec<_>>(),
            zero.iter().map(|x| format!("{x:.2e}")).collect::<Vec<_>>(),
            e.smallest_positive.unwrap_or(f64::NAN),
            e.epsilon,
            spread.relative_spread,
            counts[0].seconds,
            counts[1].seconds,
        );
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    use generate::*;
    for a in [1.0, 1.5, 2.0] {
        row(&format!("catenoid a={a}"), &catenoid(&CatenoidParams::symmetric(a))?)?;
    }
    for r in [0.9, 1.1, 1.5, 2.0] {
        row(&format!("enneper r={r}"), &enneper(&EnneperParams { r, ..Default::default() })?)?;
    }
    for r in [1.2, 1.45] {
        let p = EnneperParams { r, n_power: 2, nr: 24, ntheta: 96 };
        row(&format!("enneper n=2 r={r}"), &enneper(&p)?)?;
    }
    for rho in [0.6, 0.42, 0.2] {
        let p = TrinoidParams { rho, subdivisions: 4 };
        row(&format!("trinoid rho={rho}"), &trinoid(&p)?)?;
    }
    for s in [2, 3, 4] {
        let p = IcosphereParams { subdivisions: s, radius: 1.0 };
        row(&format!("sphere level {s}"), &icosphere(&p)?)?;
    }
    for nr in [8, 12, 24] {
        let p = SphericalCapParams { nr, ..Default::default() };
        row(&format!("hemisphere nr={nr}"), &spherical_cap(&p)?)?;
    }
    for deg in [60.0, 120.0, 150.0] {
        let p = SphericalCapParams { theta: deg * PI / 180.0, nr: 16, radius: 1.0 };
        row(&format!("cap {deg}°"), &spherical_cap(&p)?)?;
    }
    row("plate", &plate(&PlateParams::default())?)?;
    Ok(())
}

//! The clamped StVK bar against Euler–Bernoulli under refinement (docs/oracles.md §7):
//! `cargo run --release -p modal-dynamics --example cantilever` (the reference and the run are in
//! `test_support::cantilever`).

fn main() -> Result<(), dynamics::Error> {
    println!(
        "{:>10} {:>8} {:>14} {:>14} {:>9} {:>14} {:>14} {:>9}",
        "cells", "tets", "lambda1", "EB1", "err1", "lambda2", "EB2", "err2"
    );
    for (nl, ns) in [(10, 1), (20, 2), (40, 4), (80, 8)] {
        let r = test_support::cantilever::cantilever(1.0, 0.1, nl, ns, 1000.0, 1.0)?;
        let e = |j: usize| r.bending[j] / r.oracle[j] - 1.0;
        println!(
            "{:>10} {:>8} {:>14.6e} {:>14.6e} {:>9.4} {:>14.6e} {:>14.6e} {:>9.4}",
            format!("{nl}x{ns}x{ns}"),
            r.tets,
            r.bending[0],
            r.oracle[0],
            e(0),
            r.bending[1],
            r.oracle[1],
            e(1)
        );
    }
    Ok(())
}

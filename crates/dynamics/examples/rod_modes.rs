//! Thesis figure 2.2: the vibration modes of a planar 4-link rod (unit point masses, fixed
//! root, hanging rest state) with gravity g = 9.81 and without. Writes `docs/rod_modes.svg`:
//! `cargo run -p dynamics --example rod_modes [OUT.svg]`.

use dynamics::chain::Rod;
use dynamics::dense_modes::rod_linear_model;
use std::fmt::Write as _;

fn panel(svg: &mut String, rod: &Rod, x0: f64, title: &str) -> Result<Vec<f64>, dynamics::Error> {
    let rest = rod.rest_state();
    let lin = rod_linear_model(rod, &rest, &dynamics::kernel::KernelOptions::default())?;
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="20" font-size="14" font-family="sans-serif">{title}</text>"#,
        x0 + 10.0
    );
    let scale = 40.0;
    for (j, phi) in lin.modes.iter().enumerate() {
        let cx = x0 + 60.0 + 110.0 * j as f64;
        let to_svg = |p: &[f64; 2]| (cx + scale * p[0], 50.0 + scale * -p[1]);
        let poly = |x: &[f64]| -> String {
            rod.points(x)
                .iter()
                .map(|p| {
                    let (a, b) = to_svg(p);
                    format!("{a:.2},{b:.2}")
                })
                .collect::<Vec<_>>()
                .join(" ")
        };
        let _ = writeln!(
            svg,
            r##"<polyline points="{}" fill="none" stroke="#bbb" stroke-width="3"/>"##,
            poly(&rest)
        );
        // Amplitude: the largest angle change 0.3 rad.
        let m = phi.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for (s, colour) in [(0.3, "#1f5fbf"), (-0.3, "#e07b00")] {
            let x: Vec<f64> = rest.iter().zip(phi).map(|(r, p)| r + s * p / m).collect();
            let _ = writeln!(
                svg,
                r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="1.5"/>"#,
                poly(&x)
            );
        }
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="235" font-size="11" font-family="sans-serif" text-anchor="middle">λ{} = {:.3}</text>"#,
            cx,
            j + 1,
            lin.eigenvalues[j]
        );
    }
    Ok(lin.eigenvalues)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "docs/rod_modes.svg".into());
    let mut svg = String::from(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="960" height="250" viewBox="0 0 960 250"><rect width="960" height="250" fill="white"/>"#,
    );
    let with = Rod::uniform(4, 4.0, 1.0, 0.5, 9.81, false)?;
    let without = Rod::uniform(4, 4.0, 1.0, 0.5, 0.0, false)?;
    let a = panel(&mut svg, &with, 0.0, "g = 9.81")?;
    let b = panel(&mut svg, &without, 480.0, "g = 0")?;
    svg.push_str("</svg>\n");
    mesh_core::io::write_atomic(std::path::Path::new(&out), svg.as_bytes())?;
    println!("with gravity:    {a:.4?}\nwithout gravity: {b:.4?}\nwrote {out}");
    Ok(())
}

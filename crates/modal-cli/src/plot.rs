//! A small SVG line plot for `modal wiggly --plot` (presentation only: it scales and draws the
//! numbers it is given). Layout after the thesis' figures 2.6–2.8: the curve, the keyframes as
//! dots, the boundary tangents, and the squared artificial force as a light grey area on its own
//! axis (right).

use std::fmt::Write as _;

/// A tangent drawn as a short segment through `(t, value)` with the given slope.
#[derive(Debug, Clone, Copy)]
pub struct Tangent {
    /// Time.
    pub t: f64,
    /// Value at `t`.
    pub value: f64,
    /// Slope `dω/dt`.
    pub slope: f64,
}

/// Everything the plot shows.
#[derive(Debug, Clone)]
pub struct Plot {
    /// Title line.
    pub title: String,
    /// Sample times (ascending).
    pub t: Vec<f64>,
    /// `ω` at the sample times.
    pub value: Vec<f64>,
    /// `f²` at the sample times.
    pub force_sq: Vec<f64>,
    /// Keyframes `(t_k, κ_k)`.
    pub keyframes: Vec<(f64, f64)>,
    /// Soft position targets `(t, target)`.
    pub soft: Vec<(f64, f64)>,
    /// Boundary tangents.
    pub tangents: Vec<Tangent>,
}

const WIDTH: f64 = 820.0;
const HEIGHT: f64 = 500.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 80.0;
const TOP: f64 = 70.0;
const BOTTOM: f64 = 60.0;
/// Half-length of a drawn tangent, in pixels.
const TANGENT_PX: f64 = 45.0;

const CURVE: &str = "#1f5fa8";
const KEY: &str = "#111111";
const TANGENT: &str = "#c0392b";
const SOFT: &str = "#e67e22";
const FORCE_FILL: &str = "#d9d9d9";
const FORCE_LINE: &str = "#b3b3b3";

/// A linear map from data to pixels.
#[derive(Debug, Clone, Copy)]
struct Axis {
    lo: f64,
    hi: f64,
    p0: f64,
    p1: f64,
}

impl Axis {
    fn map(&self, x: f64) -> f64 {
        self.p0 + (x - self.lo) / (self.hi - self.lo) * (self.p1 - self.p0)
    }
    /// Pixels per data unit (signed).
    fn scale(&self) -> f64 {
        (self.p1 - self.p0) / (self.hi - self.lo)
    }
}

/// Finite `(lo, hi)` of the finite values, widened when empty or flat.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        (0.0, 1.0)
    } else if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        let w = if hi == 0.0 { 1.0 } else { 0.5 * hi.abs() };
        (lo - w, hi + w)
    } else {
        (lo, hi)
    }
}

/// About `n` round tick positions in `[lo, hi]` (steps 1, 2, 5 × 10^k).
fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let raw = (hi - lo) / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|f| f * mag).find(|&s| s >= raw).unwrap_or(mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last)
        .map(|k| k as f64 * step)
        .map(|x| if x.abs() < 1e-9 * step { 0.0 } else { x })
        .collect()
}

/// A number for labels and titles: at most 4 decimals or 3 significant digits in scientific
/// notation, no trailing zeros.
pub fn label(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{x:.2e}");
        return s.replace(".00e", "e").replace("0e", "e");
    }
    let s = format!("{x:.4}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Escapes text for SVG.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

impl Plot {
    /// The SVG document.
    pub fn to_svg(&self) -> String {
        let (x0, x1) = (LEFT, WIDTH - RIGHT);
        let (y0, y1) = (HEIGHT - BOTTOM, TOP);
        let (tlo, thi) = range(self.t.iter().copied());
        let (vlo, vhi) = range(
            self.value
                .iter()
                .copied()
                .chain(self.keyframes.iter().map(|k| k.1))
                .chain(self.soft.iter().map(|k| k.1)),
        );
        let pad = 0.08 * (vhi - vlo);
        // A little room left and right, so the boundary tangents show in full.
        let tpad = 0.04 * (thi - tlo);
        let tx = Axis { lo: tlo - tpad, hi: thi + tpad, p0: x0, p1: x1 };
        let vy = Axis { lo: vlo - pad, hi: vhi + pad, p0: y0, p1: y1 };
        let fmax = self.force_sq.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max);
        let fy = Axis { lo: 0.0, hi: if fmax > 0.0 { fmax * 1.05 } else { 1.0 }, p0: y0, p1: y1 };

        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="24" text-anchor="middle" font-size="14">{}</text>"#,
            0.5 * (x0 + x1),
            esc(&self.title)
        );
        let _ = writeln!(
            s,
            r#"<defs><clipPath id="plot-area"><rect x="{x0}" y="{y1}" width="{:.1}" height="{:.1}"/></clipPath></defs>"#,
            x1 - x0,
            y0 - y1
        );

        // Squared artificial force: grey area on the right axis, drawn first (underneath).
        if !self.t.is_empty() {
            let mut d = format!("M {:.2} {:.2}", tx.map(self.t[0]), fy.map(0.0));
            for (&t, &f) in self.t.iter().zip(&self.force_sq) {
                if f.is_finite() {
                    let _ = write!(d, " L {:.2} {:.2}", tx.map(t), fy.map(f));
                }
            }
            let _ = write!(d, " L {:.2} {:.2} Z", tx.map(self.t[self.t.len() - 1]), fy.map(0.0));
            let _ = writeln!(
                s,
                r#"<path class="force-squared" d="{d}" fill="{FORCE_FILL}" fill-opacity="0.7" stroke="{FORCE_LINE}" stroke-width="1"/>"#
            );
        }

        // Grid, axes, ticks and labels.
        let _ = writeln!(s, r##"<g class="grid" stroke="#eeeeee" stroke-width="1">"##);
        for t in ticks(tx.lo, tx.hi, 8) {
            let x = tx.map(t);
            let _ = writeln!(s, r#"<line x1="{x:.2}" y1="{y0}" x2="{x:.2}" y2="{y1}"/>"#);
        }
        for v in ticks(vy.lo, vy.hi, 6) {
            let y = vy.map(v);
            let _ = writeln!(s, r#"<line x1="{x0}" y1="{y:.2}" x2="{x1}" y2="{y:.2}"/>"#);
        }
        let _ = writeln!(s, "</g>");
        let _ = writeln!(
            s,
            r#"<rect x="{x0}" y="{y1}" width="{:.1}" height="{:.1}" fill="none" stroke="black"/>"#,
            x1 - x0,
            y0 - y1
        );
        if vy.lo < 0.0 && vy.hi > 0.0 {
            let y = vy.map(0.0);
            let _ = writeln!(
                s,
                r##"<line x1="{x0}" y1="{y:.2}" x2="{x1}" y2="{y:.2}" stroke="#999999" stroke-dasharray="4 3"/>"##
            );
        }
        let _ = writeln!(s, r#"<g class="ticks">"#);
        for t in ticks(tx.lo, tx.hi, 8) {
            let x = tx.map(t);
            let _ = writeln!(
                s,
                r#"<line x1="{x:.2}" y1="{y0}" x2="{x:.2}" y2="{:.1}" stroke="black"/><text x="{x:.2}" y="{:.1}" text-anchor="middle">{}</text>"#,
                y0 + 5.0,
                y0 + 19.0,
                label(t)
            );
        }
        for v in ticks(vy.lo, vy.hi, 6) {
            let y = vy.map(v);
            let _ = writeln!(
                s,
                r#"<line x1="{:.1}" y1="{y:.2}" x2="{x0}" y2="{y:.2}" stroke="black"/><text x="{:.1}" y="{:.2}" text-anchor="end">{}</text>"#,
                x0 - 5.0,
                x0 - 8.0,
                y + 4.0,
                label(v)
            );
        }
        for f in ticks(fy.lo, fy.hi, 5) {
            let y = fy.map(f);
            let _ = writeln!(
                s,
                r##"<line x1="{x1}" y1="{y:.2}" x2="{:.1}" y2="{y:.2}" stroke="#888888"/><text x="{:.1}" y="{:.2}" fill="#777777">{}</text>"##,
                x1 + 5.0,
                x1 + 8.0,
                y + 4.0,
                label(f)
            );
        }
        let _ = writeln!(s, "</g>");
        let ym = 0.5 * (y0 + y1);
        let _ = writeln!(
            s,
            r#"<text class="axis-label" x="{:.1}" y="{:.1}" text-anchor="middle">time t</text>"#,
            0.5 * (x0 + x1),
            HEIGHT - 16.0
        );
        let _ = writeln!(
            s,
            r#"<text class="axis-label" x="18" y="{ym:.1}" text-anchor="middle" transform="rotate(-90 18 {ym:.1})">mode coordinate ω(t)</text>"#
        );
        let xr = WIDTH - 16.0;
        let _ = writeln!(
            s,
            r##"<text class="axis-label" x="{xr}" y="{ym:.1}" text-anchor="middle" fill="#777777" transform="rotate(90 {xr} {ym:.1})">squared artificial force f(t)²</text>"##
        );

        // The spline.
        let _ = writeln!(s, r#"<g clip-path="url(#plot-area)">"#);
        let mut d = String::new();
        let mut pen_down = false;
        for (&t, &v) in self.t.iter().zip(&self.value) {
            if !v.is_finite() {
                pen_down = false;
                continue;
            }
            let cmd = if pen_down { 'L' } else { 'M' };
            let _ = write!(d, "{cmd} {:.2} {:.2} ", tx.map(t), vy.map(v));
            pen_down = true;
        }
        let _ = writeln!(
            s,
            r#"<path class="spline" d="{}" fill="none" stroke="{CURVE}" stroke-width="2"/>"#,
            d.trim_end()
        );
        // Boundary tangents: fixed length on screen, whatever the slope.
        for tg in &self.tangents {
            let (dx, dy) = (tx.scale(), vy.scale() * tg.slope);
            let norm = dx.hypot(dy);
            if !norm.is_finite() || norm == 0.0 {
                continue;
            }
            let (ux, uy) = (TANGENT_PX * dx / norm, TANGENT_PX * dy / norm);
            let (cx, cy) = (tx.map(tg.t), vy.map(tg.value));
            let _ = writeln!(
                s,
                r#"<line class="tangent" x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{TANGENT}" stroke-width="2.5" stroke-linecap="round"/>"#,
                cx - ux,
                cy - uy,
                cx + ux,
                cy + uy
            );
        }
        let _ = writeln!(s, "</g>");
        for &(t, v) in &self.soft {
            let (x, y) = (tx.map(t), vy.map(v));
            let _ = writeln!(
                s,
                r#"<path class="soft" d="M {:.2} {y:.2} L {x:.2} {:.2} L {:.2} {y:.2} L {x:.2} {:.2} Z" fill="white" stroke="{SOFT}" stroke-width="2"/>"#,
                x - 6.0,
                y - 6.0,
                x + 6.0,
                y + 6.0
            );
        }
        for &(t, v) in &self.keyframes {
            let _ = writeln!(
                s,
                r#"<circle class="keyframe" cx="{:.2}" cy="{:.2}" r="4.5" fill="{KEY}"/>"#,
                tx.map(t),
                vy.map(v)
            );
        }

        // Legend: one row between the title and the frame.
        let mut entries: Vec<(&str, String)> = vec![
            (
                "spline ω(t)",
                format!(
                    r#"<line x1="0" y1="0" x2="22" y2="0" stroke="{CURVE}" stroke-width="2"/>"#
                ),
            ),
            ("keyframes", format!(r#"<circle cx="11" cy="0" r="4.5" fill="{KEY}"/>"#)),
            (
                "boundary tangents",
                format!(
                    r#"<line x1="2" y1="5" x2="20" y2="-5" stroke="{TANGENT}" stroke-width="2.5"/>"#
                ),
            ),
            (
                "f(t)² (right axis)",
                format!(
                    r#"<rect x="0" y="-6" width="22" height="12" fill="{FORCE_FILL}" stroke="{FORCE_LINE}"/>"#
                ),
            ),
        ];
        if !self.soft.is_empty() {
            entries.push((
                "soft targets",
                format!(r#"<path d="M 5 0 L 11 -6 L 17 0 L 11 6 Z" fill="white" stroke="{SOFT}" stroke-width="2"/>"#),
            ));
        }
        let _ = writeln!(s, r#"<g class="legend">"#);
        let mut lx = x0;
        for (name, glyph) in &entries {
            let _ = writeln!(
                s,
                r#"<g transform="translate({lx:.1} 48)">{glyph}<text x="30" y="4">{}</text></g>"#,
                esc(name)
            );
            // Advance by the glyph, the gap and roughly 7 px per character.
            lx += 50.0 + 7.0 * name.chars().count() as f64;
        }
        let _ = writeln!(s, "</g>");
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        let t = ticks(0.0, 1.0, 5);
        assert_eq!(t.len(), 6);
        assert!(t.iter().enumerate().all(|(i, &x)| (x - 0.2 * i as f64).abs() < 1e-12));
        let t = ticks(-3.7, 12.2, 8);
        assert!(t.iter().all(|&x| (-3.7..=12.2).contains(&x)));
        assert_eq!(label(0.5), "0.5");
        assert_eq!(label(2.0), "2");
        assert_eq!(label(1.5e-6), "1.5e-6");
    }

    #[test]
    fn svg_is_one_document() {
        let p = Plot {
            title: "a < b & c".into(),
            t: vec![0.0, 0.5, 1.0],
            value: vec![0.0, 1.0, 0.0],
            force_sq: vec![0.0, 2.0, 0.0],
            keyframes: vec![(0.0, 0.0), (1.0, 0.0)],
            soft: vec![(0.5, 0.8)],
            tangents: vec![Tangent { t: 0.0, value: 0.0, slope: 1e6 }],
        };
        let svg = p.to_svg();
        assert!(svg.starts_with("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("a &lt; b &amp; c"));
        assert_eq!(svg.matches("<svg").count(), 1);
    }
}

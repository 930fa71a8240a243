//! Colour maps for per-vertex scalar fields written to PLY or glTF.

/// Diverging map as in the thesis figures: blue for positive values, white at zero, orange for
/// negative values, scaled by the largest magnitude (a zero field is all white). Linear in
/// sRGB between white and the end colours; alpha 255. Non-finite values map to mid grey.
pub fn diverging(values: &[f64]) -> Vec<[u8; 4]> {
    const BLUE: [f64; 3] = [33.0, 102.0, 172.0];
    const ORANGE: [f64; 3] = [230.0, 97.0, 1.0];
    let scale = values.iter().filter(|v| v.is_finite()).fold(0.0f64, |a, v| a.max(v.abs()));
    values
        .iter()
        .map(|&v| {
            if !v.is_finite() {
                return [128, 128, 128, 255];
            }
            let s = if scale > 0.0 { (v / scale).clamp(-1.0, 1.0) } else { 0.0 };
            let end = if s >= 0.0 { BLUE } else { ORANGE };
            let a = s.abs();
            let c = |k: usize| (255.0 * (1.0 - a) + end[k] * a).round() as u8;
            [c(0), c(1), c(2), 255]
        })
        .collect()
}

/// Sequential map from white (minimum) to blue (maximum), for non-negative fields such as
/// distances and signatures.
pub fn sequential(values: &[f64]) -> Vec<[u8; 4]> {
    const BLUE: [f64; 3] = [33.0, 102.0, 172.0];
    let finite = values.iter().copied().filter(|v| v.is_finite());
    let lo = finite.clone().fold(f64::INFINITY, f64::min);
    let hi = finite.fold(f64::NEG_INFINITY, f64::max);
    values
        .iter()
        .map(|&v| {
            if !v.is_finite() {
                return [128, 128, 128, 255];
            }
            let a = if hi > lo { (v - lo) / (hi - lo) } else { 0.0 };
            let c = |k: usize| (255.0 * (1.0 - a) + BLUE[k] * a).round() as u8;
            [c(0), c(1), c(2), 255]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diverging_ends_and_zero() {
        let c = diverging(&[2.0, 0.0, -2.0, f64::NAN]);
        assert_eq!(c[0], [33, 102, 172, 255]);
        assert_eq!(c[1], [255, 255, 255, 255]);
        assert_eq!(c[2], [230, 97, 1, 255]);
        assert_eq!(c[3], [128, 128, 128, 255]);
        assert_eq!(diverging(&[0.0, 0.0])[0], [255, 255, 255, 255]);
        let s = sequential(&[1.0, 3.0]);
        assert_eq!(s[0], [255, 255, 255, 255]);
        assert_eq!(s[1], [33, 102, 172, 255]);
    }
}

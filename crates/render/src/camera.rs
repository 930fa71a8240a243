//! The orthographic camera: a rotation of the world into screen-right, screen-up and
//! towards-the-viewer axes, with the world's +y up on the screen.

use crate::error::{Error, Result};

/// An orthographic camera orbiting the object: the eye direction (from the object towards the
/// viewer) is `d = (sin a cos e, sin e, cos a cos e)` for azimuth `a` about the world's +y axis
/// and elevation `e` above the x–z plane. Screen right is `r = (cos a, 0, −sin a)` and screen up
/// `u = d × r = (−sin a sin e, cos e, −cos a sin e)`, so `(r, u, d)` is a right-handed
/// orthonormal frame and the world's +y projects upwards for every `|e| < 90°`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Rotation of the eye about the world's +y axis, degrees; 0 looks down −z.
    pub azimuth_deg: f64,
    /// Height of the eye above the x–z plane, degrees; 0 looks horizontally.
    pub elevation_deg: f64,
}

impl Default for View {
    /// A three-quarter view from the front right and a little above: azimuth 30°, elevation
    /// 20°, so the fronts, sides and tops of a shape all show.
    fn default() -> Self {
        View { azimuth_deg: 30.0, elevation_deg: 20.0 }
    }
}

impl View {
    /// The camera with the given azimuth and elevation, degrees (see [`View`]).
    pub fn new(azimuth_deg: f64, elevation_deg: f64) -> Self {
        View { azimuth_deg, elevation_deg }
    }

    /// Looking down −z with +x right and +y up (azimuth 0, elevation 0): the view of planar
    /// models in the x–y plane, such as the chapter-2 rods.
    pub fn front() -> Self {
        View { azimuth_deg: 0.0, elevation_deg: 0.0 }
    }

    /// The camera frame `[r, u, d]` (screen right, screen up, towards the viewer) as world
    /// vectors; an error if an angle is not finite.
    pub fn basis(&self) -> Result<[[f64; 3]; 3]> {
        if !(self.azimuth_deg.is_finite() && self.elevation_deg.is_finite()) {
            return Err(Error::NonFiniteView {
                azimuth_deg: self.azimuth_deg,
                elevation_deg: self.elevation_deg,
            });
        }
        let (sa, ca) = self.azimuth_deg.to_radians().sin_cos();
        let (se, ce) = self.elevation_deg.to_radians().sin_cos();
        Ok([[ca, 0.0, -sa], [-sa * se, ce, -ca * se], [sa * ce, se, ca * ce]])
    }

    /// Camera coordinates `(p·r, p·u, p·d)` of a world point `p`: screen right, screen up, and
    /// depth (larger is nearer the viewer). An error if an angle is not finite.
    pub fn camera_coordinates(&self, p: [f64; 3]) -> Result<[f64; 3]> {
        Ok(rotate(&self.basis()?, p))
    }
}

/// `(p·b₀, p·b₁, p·b₂)`: the coordinates of `p` in the frame `b`.
pub(crate) fn rotate(b: &[[f64; 3]; 3], p: [f64; 3]) -> [f64; 3] {
    let dot = |v: &[f64; 3]| v[0] * p[0] + v[1] * p[1] + v[2] * p[2];
    [dot(&b[0]), dot(&b[1]), dot(&b[2])]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frame is orthonormal and right-handed (`r × u = d`) for any angles, to rounding
    /// (1e-15: a few ulps of products of sines and cosines of magnitude ≤ 1).
    #[test]
    fn basis_is_orthonormal_and_right_handed() {
        for &(a, e) in &[(0.0, 0.0), (30.0, 20.0), (-135.0, 60.0), (400.0, -10.0)] {
            let [r, u, d] = View::new(a, e).basis().unwrap();
            let dot = |x: [f64; 3], y: [f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
            for (x, y, want) in [(r, r, 1.0), (u, u, 1.0), (d, d, 1.0), (r, u, 0.0), (r, d, 0.0)] {
                assert!((dot(x, y) - want).abs() < 1e-15);
            }
            let cross =
                [r[1] * u[2] - r[2] * u[1], r[2] * u[0] - r[0] * u[2], r[0] * u[1] - r[1] * u[0]];
            for k in 0..3 {
                assert!((cross[k] - d[k]).abs() < 1e-15);
            }
        }
    }

    /// The front view is the identity; the default view puts +y up and sees +x on the right.
    #[test]
    fn front_is_identity_and_y_is_up() {
        let p = [1.0, 2.0, 3.0];
        assert_eq!(View::front().camera_coordinates(p).unwrap(), p);
        let v = View::default();
        assert!(v.camera_coordinates([0.0, 1.0, 0.0]).unwrap()[1] > 0.9);
        assert!(v.camera_coordinates([1.0, 0.0, 0.0]).unwrap()[0] > 0.8);
        assert!(View::new(f64::NAN, 0.0).basis().is_err());
    }
}

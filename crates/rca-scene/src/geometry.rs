//! Surface geometry: signed distance from a particle centre to a surface, positive on the
//! burden side. A particle of radius `r` touches the surface when `distance < r`, with overlap
//! `r − distance`.

use serde::Deserialize;

use rca_model::compensated::EXACT_BELOW;

/// An infinite plane through `point` with unit normal pointing into the burden.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneGeom {
    /// A point of the plane, m.
    pub point: [f64; 3],
    /// Normal towards the burden (normalised on load).
    pub normal: [f64; 3],
}

/// A vertical electrode: a solid cylinder of `radius` about the vertical line through `axis`,
/// ending below in a hemisphere whose lowest point is at `tip_z`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElectrodeGeom {
    /// `[x, y]` of the axis, m.
    pub axis: [f64; 2],
    /// Height of the lowest point of the tip, m.
    pub tip_z: f64,
    /// Electrode radius, m.
    pub radius: f64,
}

/// A vertical cylindrical wall of `radius` about `axis`, the burden inside it.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderGeom {
    /// `[x, y]` of the axis, m.
    pub axis: [f64; 2],
    /// Inner radius, m.
    pub radius: f64,
}

/// One of the analytic surface shapes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Geometry {
    /// See [`PlaneGeom`].
    Plane(PlaneGeom),
    /// See [`ElectrodeGeom`].
    Electrode(ElectrodeGeom),
    /// See [`CylinderGeom`].
    Cylinder(CylinderGeom),
}

impl Geometry {
    /// Signed distance in m from `p` to the surface, positive on the burden side.
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        match self {
            Geometry::Plane(g) => {
                (p[0] - g.point[0]) * g.normal[0]
                    + (p[1] - g.point[1]) * g.normal[1]
                    + (p[2] - g.point[2]) * g.normal[2]
            }
            Geometry::Electrode(g) => {
                let dx = p[0] - g.axis[0];
                let dy = p[1] - g.axis[1];
                let centre_z = g.tip_z + g.radius;
                let rho = dx.hypot(dy);
                if p[2] >= centre_z {
                    rho - g.radius
                } else {
                    rho.hypot(p[2] - centre_z) - g.radius
                }
            }
            Geometry::Cylinder(g) => g.radius - (p[0] - g.axis[0]).hypot(p[1] - g.axis[1]),
        }
    }

    /// Overlap `r − distance(p)` (m) of a particle of radius `r` centred at `p`, with a
    /// relative error below 1e-12 however small it is: where the plain result is within
    /// `rca_model::compensated::EXACT_BELOW` of the lengths it comes from, it is recomputed exactly from the
    /// coordinates as given (double-double differences and products, the sphere forms as
    /// `(S² − |d|²) / (S + |d|)`; `rca_model::compensated`).
    pub fn overlap(&self, p: [f64; 3], r: f64) -> f64 {
        let delta = r - self.distance(p);
        let scale = match self {
            Geometry::Plane(g) => {
                r + (0..3)
                    .map(|k| ((p[k] - g.point[k]) * g.normal[k]).abs())
                    .sum::<f64>()
            }
            Geometry::Electrode(g) => r + g.radius + g.tip_z.abs(),
            Geometry::Cylinder(g) => r + g.radius,
        };
        if delta.abs() < EXACT_BELOW * scale {
            self.exact_overlap(p, r)
        } else {
            delta
        }
    }

    #[cold]
    fn exact_overlap(&self, p: [f64; 3], r: f64) -> f64 {
        use rca_model::compensated::{Dd, dot, gap, two_diff, two_sum};
        match self {
            Geometry::Plane(g) => {
                let d = [0, 1, 2].map(|k| two_diff(p[k], g.point[k]));
                let dist = dot(&d, &g.normal);
                Dd::diff(r, 0.0, dist.hi(), dist.lo()).value()
            }
            Geometry::Electrode(g) => {
                let dx = two_diff(p[0], g.axis[0]);
                let dy = two_diff(p[1], g.axis[1]);
                let s = two_sum(r, g.radius);
                let (cz, cz_lo) = two_sum(g.tip_z, g.radius);
                if p[2] >= cz {
                    gap(s, &[dx, dy])
                } else {
                    let (h, l) = two_diff(p[2], cz);
                    gap(s, &[dx, dy, two_sum(h, l - cz_lo)])
                }
            }
            Geometry::Cylinder(g) => {
                let dx = two_diff(p[0], g.axis[0]);
                let dy = two_diff(p[1], g.axis[1]);
                -gap(two_diff(g.radius, r), &[dx, dy])
            }
        }
    }

    /// The shape's key in `scene.toml`, for messages.
    pub fn name(&self) -> &'static str {
        match self {
            Geometry::Plane(_) => "plane",
            Geometry::Electrode(_) => "electrode",
            Geometry::Cylinder(_) => "cylinder",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        let e = Geometry::Electrode(ElectrodeGeom {
            axis: [1.0, 0.0],
            tip_z: 0.5,
            radius: 0.25,
        });
        assert!((e.distance([1.0, 0.0, 0.4]) - 0.1).abs() < 1e-15); // below the tip
        assert!((e.distance([1.5, 0.0, 2.0]) - 0.25).abs() < 1e-15); // beside the shaft
        assert!((e.distance([1.0, 0.3, 0.75]) - 0.05).abs() < 1e-15); // tip equator
        let p = Geometry::Plane(PlaneGeom {
            point: [0.0, 0.0, 1.0],
            normal: [0.0, 0.0, 1.0],
        });
        assert_eq!(p.distance([3.0, 4.0, 1.5]), 0.5);
        let c = Geometry::Cylinder(CylinderGeom {
            axis: [0.0, 0.0],
            radius: 2.0,
        });
        assert_eq!(c.distance([0.0, 1.5, 9.0]), 0.5);
    }
}

//! Walls: the analytic surfaces of the scene (plane, vertical electrode with a hemispherical
//! tip, vertical cylinder; `rca_scene::Geometry`) and triangle meshes (ASCII STL) for surfaces
//! the scene gives only as a mesh. A wall is an infinite-radius, infinite-mass partner at rest
//! (`fix_wall_gran_base.h`: `R* = Ri`, `m* = mi`, wall velocity 0). Lengths in m.

use std::path::Path;

use rca_scene::Geometry;

use crate::DemError;
use crate::vec3::{V3, dot, norm, scale, sub};

/// One triangle, vertices in m.
pub type Tri = [V3; 3];

/// The shape of a wall.
#[derive(Clone, Debug)]
pub enum Shape {
    /// An analytic surface of the scene; the burden is on its positive side.
    Analytic(Geometry),
    /// A triangle mesh (two-sided); the deepest triangle is the contact.
    Mesh(Vec<Tri>),
}

/// A wall with the mesh id the wall contact dump reports for it.
#[derive(Clone, Debug)]
pub struct Wall {
    /// Scene surface name.
    pub name: String,
    /// Mesh id in `walls_*.local` (the scene's `mesh` index); `None` = not dumped.
    pub mesh_id: Option<u32>,
    /// Geometry.
    pub shape: Shape,
}

/// A particle touching a wall.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WallHit {
    /// Particle centre minus contact point, m (points from the wall into the burden).
    pub delta: V3,
    /// `|delta|` (distance centre to wall), m, in (0, radius).
    pub r: f64,
    /// Contact point on the wall, m.
    pub point: V3,
    /// Triangle index in the mesh (0 for analytic walls).
    pub tri: u32,
}

impl Wall {
    /// Signed distance of `x` from the wall (positive on the burden side; meshes: unsigned),
    /// with the unit normal pointing from the wall towards `x`.
    fn distance_normal(&self, x: V3) -> (f64, V3, u32) {
        match &self.shape {
            Shape::Analytic(g) => analytic(g, x),
            Shape::Mesh(tris) => {
                let mut best = (f64::INFINITY, [0.0, 0.0, 1.0], 0u32);
                for (k, t) in tris.iter().enumerate() {
                    let cp = closest_point_on_triangle(x, t);
                    let d = sub(x, cp);
                    let dd = norm(d);
                    if dd < best.0 && dd > 0.0 {
                        best = (dd, scale(d, 1.0 / dd), k as u32);
                    }
                }
                best
            }
        }
    }

    /// The contact of a sphere of `radius` centred at `x`, if it touches (`0 < d < radius`).
    #[inline]
    pub fn hit(&self, x: V3, radius: f64) -> Option<WallHit> {
        let (d, n, tri) = self.distance_normal(x);
        if d > 0.0 && d < radius {
            let delta = scale(n, d);
            Some(WallHit {
                delta,
                r: d,
                point: sub(x, delta),
                tri,
            })
        } else {
            None
        }
    }

    /// Signed distance (m): negative means the centre is behind the wall (a lost particle).
    pub fn signed_distance(&self, x: V3) -> f64 {
        self.distance_normal(x).0
    }
}

fn analytic(g: &Geometry, p: V3) -> (f64, V3, u32) {
    match g {
        Geometry::Plane(pl) => {
            let n = pl.normal;
            let len = norm(n);
            let n = scale(n, 1.0 / len);
            (dot(sub(p, pl.point), n), n, 0)
        }
        Geometry::Electrode(e) => {
            let dx = p[0] - e.axis[0];
            let dy = p[1] - e.axis[1];
            let cz = e.tip_z + e.radius;
            // √(x² + y²), not hypot: no overflow at furnace sizes, and a fifth of the cost.
            let rho = (dx * dx + dy * dy).sqrt();
            if p[2] >= cz {
                let n = if rho > 0.0 {
                    [dx / rho, dy / rho, 0.0]
                } else {
                    [1.0, 0.0, 0.0]
                };
                (rho - e.radius, n, 0)
            } else {
                let dz = p[2] - cz;
                let l = (rho * rho + dz * dz).sqrt();
                let n = if l > 0.0 {
                    [dx / l, dy / l, dz / l]
                } else {
                    [0.0, 0.0, -1.0]
                };
                (l - e.radius, n, 0)
            }
        }
        Geometry::Cylinder(c) => {
            let dx = p[0] - c.axis[0];
            let dy = p[1] - c.axis[1];
            let rho = (dx * dx + dy * dy).sqrt();
            let n = if rho > 0.0 {
                [-dx / rho, -dy / rho, 0.0]
            } else {
                [1.0, 0.0, 0.0]
            };
            (c.radius - rho, n, 0)
        }
    }
}

/// Closest point of triangle `t` to `p` (Ericson, Real-Time Collision Detection §5.1.5).
pub fn closest_point_on_triangle(p: V3, t: &Tri) -> V3 {
    let [a, b, c] = *t;
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return crate::vec3::add(a, scale(ab, v));
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return crate::vec3::add(a, scale(ac, w));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return crate::vec3::add(b, scale(sub(c, b), w));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    crate::vec3::add(a, crate::vec3::add(scale(ab, v), scale(ac, w)))
}

/// Reads an ASCII STL file (the format `rca furnace` writes). Errors are
/// [`DemError::Input`], naming the file (and the line of a bad vertex).
pub fn read_stl(path: &Path) -> Result<Vec<Tri>, DemError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| DemError::Input(format!("{}: {e}", path.display())))?;
    let mut tris = Vec::new();
    let mut cur: Vec<V3> = Vec::with_capacity(3);
    for (ln, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        if it.next() == Some("vertex") {
            let mut v = [0.0; 3];
            for c in &mut v {
                *c = it.next().and_then(|s| s.parse().ok()).ok_or_else(|| {
                    DemError::Input(format!("{}:{}: bad vertex line", path.display(), ln + 1))
                })?;
            }
            cur.push(v);
            if cur.len() == 3 {
                tris.push([cur[0], cur[1], cur[2]]);
                cur.clear();
            }
        }
    }
    if !cur.is_empty() || tris.is_empty() {
        return Err(DemError::Input(format!(
            "{}: not an ASCII STL with whole triangles",
            path.display()
        )));
    }
    Ok(tris)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rca_scene::{ElectrodeGeom, PlaneGeom};

    #[test]
    fn analytic_distances_agree_with_the_scene() {
        let shapes = [
            Geometry::Electrode(ElectrodeGeom {
                axis: [1.0, 0.0],
                tip_z: 0.5,
                radius: 0.25,
            }),
            Geometry::Plane(PlaneGeom {
                point: [0.0; 3],
                normal: [0.866, -0.5, 0.0],
            }),
            Geometry::Cylinder(rca_scene::CylinderGeom {
                axis: [0.0, 0.0],
                radius: 2.0,
            }),
        ];
        for g in shapes {
            let w = Wall {
                name: "w".into(),
                mesh_id: None,
                shape: Shape::Analytic(g),
            };
            for p in [
                [1.0, 0.1, 0.3],
                [1.3, 0.2, 1.0],
                [0.5, 0.2, 0.1],
                [1.1, -0.1, 0.6],
            ] {
                let (d, n, _) = w.distance_normal(p);
                let g_d = match g {
                    // PlaneGeom in the scene is normalised on load; normalise here too.
                    Geometry::Plane(pl) => {
                        let l = norm(pl.normal);
                        dot(sub(p, pl.point), pl.normal) / l
                    }
                    _ => g.distance(p),
                };
                assert!((d - g_d).abs() < 1e-14, "{d} {g_d}");
                // The normal is the gradient: moving along it changes d by the step.
                let h = 1e-7;
                let (d2, _, _) = w.distance_normal(crate::vec3::add(p, scale(n, h)));
                assert!((d2 - d - h).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn mesh_plane_matches_analytic_plane() {
        let tris = vec![
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
            [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
        ];
        let w = Wall {
            name: "m".into(),
            mesh_id: Some(3),
            shape: Shape::Mesh(tris),
        };
        let h = w.hit([0.3, 0.6, 0.004], 0.005).expect("touches");
        assert!((h.r - 0.004).abs() < 1e-15);
        assert_eq!(h.tri, 1);
        assert!(w.hit([0.3, 0.6, 0.006], 0.005).is_none());
        // Beyond an edge the closest point is on the edge.
        let h = w.hit([1.003, 0.5, 0.004], 0.006).expect("edge");
        assert!((h.r - 0.005).abs() < 1e-12);
    }
}

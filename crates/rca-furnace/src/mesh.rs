//! Triangulated sector surfaces, in model units, with normals towards the burden.

use std::f64::consts::PI;

use crate::case::FurnaceCase;

/// One facet; vertices counter-clockwise seen from the burden side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle(pub [[f64; 3]; 3]);

impl Triangle {
    /// Unit normal by the right-hand rule (towards the burden).
    pub fn normal(&self) -> [f64; 3] {
        let [a, b, c] = self.0;
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        n.map(|c| c / len)
    }

    /// Centroid.
    pub fn centroid(&self) -> [f64; 3] {
        let [a, b, c] = self.0;
        [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0)
    }
}

/// A named mesh.
#[derive(Clone, Debug)]
pub struct Mesh {
    /// Surface name (as in the scene).
    pub name: &'static str,
    /// Facets.
    pub triangles: Vec<Triangle>,
}

/// Splits a quad `a b c d` (counter-clockwise from the burden side) into two triangles.
fn quad(out: &mut Vec<Triangle>, a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) {
    out.push(Triangle([a, b, c]));
    out.push(Triangle([a, c, d]));
}

/// A grid over `(s, t) ∈ [0, 1]²` mapped by `f`, `ns × nt` cells; `f` must be oriented so that
/// `∂f/∂s × ∂f/∂t` points towards the burden.
fn grid(ns: usize, nt: usize, f: impl Fn(f64, f64) -> [f64; 3]) -> Vec<Triangle> {
    let mut out = Vec::with_capacity(2 * ns * nt);
    for i in 0..ns {
        for j in 0..nt {
            let (s0, s1) = (i as f64 / ns as f64, (i + 1) as f64 / ns as f64);
            let (t0, t1) = (j as f64 / nt as f64, (j + 1) as f64 / nt as f64);
            quad(&mut out, f(s0, t0), f(s1, t0), f(s1, t1), f(s0, t1));
        }
    }
    out
}

/// Number of cells so that no cell edge is longer than `h`.
fn cells(length: f64, h: f64) -> usize {
    ((length / h).ceil() as usize).max(1)
}

/// The five sector meshes, in the order of [`crate::MESHES`]. `segments` is the number of
/// facets around half the electrode circumference; other surfaces use facets of about the
/// same size (at least 24 over the sector's arc).
pub fn sector_meshes(case: &FurnaceCase, segments: usize) -> Vec<Mesh> {
    let alpha = PI / 3.0;
    let rf = case.model(case.furnace_radius);
    let re = case.model(case.electrode_radius);
    let p = case.model(case.pitch_radius);
    let tip = case.model(case.tip_height);
    let top = case.top();
    let seg = segments.max(8);
    // Flat surfaces need few facets (only the base's outer arc is curved); the outer wall
    // gets 48 facets over the 60° arc, the electrode `seg` over its half circumference.
    let n_arc = 48;
    let n_r = 8;
    let n_z = 8;
    let h = PI * re / seg as f64;
    let n_wall_z = cells(top, rf * alpha / n_arc as f64);

    // Base z = 0, normal +z: s along the radius, t along the azimuth.
    let base = grid(n_r, n_arc, |s, t| {
        let (r, a) = (s * rf, t * alpha);
        [r * a.cos(), r * a.sin(), 0.0]
    });
    // 60° plane, normal (sin α, −cos α, 0) into the sector: s along the radius, t up.
    let symmetry = grid(n_r, n_z, |s, t| {
        let r = s * rf;
        [r * alpha.cos(), r * alpha.sin(), t * top]
    });
    // 0° plane y = 0, normal +y: s up, t along x.
    let electrode_plane = grid(n_z, n_r, |s, t| [t * rf, 0.0, s * top]);
    // Outer wall, normal inwards: s up, t along the azimuth.
    let wall = grid(n_wall_z, n_arc, |s, t| {
        let a = t * alpha;
        [rf * a.cos(), rf * a.sin(), s * top]
    });
    // Electrode, the half with y ≥ 0: φ from 0 to π around its axis, normal outwards.
    let zc = tip + re;
    let mut electrode = grid(seg, cells(top - zc, h), |s, t| {
        let phi = s * PI;
        [p + re * phi.cos(), re * phi.sin(), zc + t * (top - zc)]
    });
    let n_psi = (seg / 2).max(4);
    electrode.extend(grid(seg, n_psi, |s, t| {
        // φ around the axis; ψ from the pole (t = 0) to the equator (t = 1).
        let phi = s * PI;
        let psi = t * PI / 2.0;

        [
            p + re * psi.sin() * phi.cos(),
            re * psi.sin() * phi.sin(),
            zc - re * psi.cos(),
        ]
    }));
    // Grids can produce zero-area triangles at the pole and the base centre; drop them.
    let clean = |v: Vec<Triangle>| -> Vec<Triangle> {
        v.into_iter()
            .filter(|t| t.normal().iter().all(|c| c.is_finite()))
            .collect()
    };
    vec![
        Mesh {
            name: "base",
            triangles: clean(base),
        },
        Mesh {
            name: "electrode",
            triangles: clean(electrode),
        },
        Mesh {
            name: "symmetry",
            triangles: clean(symmetry),
        },
        Mesh {
            name: "electrode_plane",
            triangles: clean(electrode_plane),
        },
        Mesh {
            name: "wall",
            triangles: clean(wall),
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::write::scene_geometry;

    #[test]
    fn vertices_lie_on_the_scene_surfaces_and_normals_face_the_burden() {
        let case = FurnaceCase::base();
        let scene = scene_geometry(&case);
        for mesh in sector_meshes(&case, 24) {
            assert!(mesh.triangles.len() > 50, "{}", mesh.name);
            let g = scene[mesh.name];
            for t in &mesh.triangles {
                for v in t.0 {
                    assert!(
                        g.distance(v).abs() < 1e-12,
                        "{}: vertex {v:?} off the surface by {}",
                        mesh.name,
                        g.distance(v)
                    );
                }
                // A point 1 cm along the normal (beyond any facet sag) is on the burden side.
                let c = t.centroid();
                let n = t.normal();
                let probe = [c[0] + 1e-2 * n[0], c[1] + 1e-2 * n[1], c[2] + 1e-2 * n[2]];
                assert!(
                    g.distance(probe) > 0.0,
                    "{}: normal {n:?} at {c:?} points out of the burden",
                    mesh.name
                );
            }
        }
    }
}

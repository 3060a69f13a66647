//! Velocity Verlet for translation and rotation as LIGGGHTS `fix nve/sphere` does it
//! (LAMMPS `fix_nve_sphere.cpp`, inherited unchanged): with `dtf = dt/2` and the solid-sphere
//! inertia factor 0.4,
//!
//! ```text
//! initial_integrate:  v += dtf F/m;  x += dt v;  ω += dtf/(0.4 m r²) T
//! final_integrate:    v += dtf F/m;  ω += dtf/(0.4 m r²) T   (in the engine's force pass)
//! ```
//!
//! Units: m, m/s, rad/s, N, N m, kg, s.

use rayon::prelude::*;

use crate::vec3::V3;

/// Moment of inertia of a solid sphere over `m r²`.
pub(crate) const INERTIA: f64 = 0.4;
const MIN_LEN: usize = 256;

/// First half: kick with the old forces, drift, kick the spin. Returns whether some particle
/// listed in `build.0` (positions at the last neighbour build, m) is now farther from it than
/// its reach `build.1[i]` (m).
pub fn initial(
    dt: f64,
    x: &mut [V3],
    v: &mut [V3],
    omega: &mut [V3],
    f: &[V3],
    t: &[V3],
    radius: &[f64],
    mass: &[f64],
    build: (&[V3], &[f64]),
) -> bool {
    let dtf = 0.5 * dt;
    let dtfrotate = dtf / INERTIA;
    let (x_build, reach) = build;
    x.par_iter_mut()
        .zip(v.par_iter_mut())
        .zip(omega.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_LEN)
        .map(|(i, ((x, v), w))| {
            let dtfm = dtf / mass[i];
            for k in 0..3 {
                v[k] += dtfm * f[i][k];
                x[k] += dt * v[k];
            }
            let dtirotate = dtfrotate / (radius[i] * radius[i] * mass[i]);
            for k in 0..3 {
                w[k] += dtirotate * t[i][k];
            }
            x_build.get(i).is_some_and(|b| {
                let d = [x[0] - b[0], x[1] - b[1], x[2] - b[2]];
                d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > reach[i] * reach[i]
            })
        })
        .reduce(|| false, |a, b| a || b)
}

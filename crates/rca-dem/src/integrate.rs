//! Velocity Verlet for translation and rotation as LIGGGHTS `fix nve/sphere` does it
//! (LAMMPS `fix_nve_sphere.cpp`, inherited unchanged): with `dtf = dt/2` and the solid-sphere
//! inertia factor 0.4,
//!
//! ```text
//! initial_integrate:  v += dtf F/m;  x += dt v;  ω += dtf/(0.4 m r²) T
//! final_integrate:    v += dtf F/m;  ω += dtf/(0.4 m r²) T
//! ```
//!
//! Units: m, m/s, rad/s, N, N m, kg, s.

use rayon::prelude::*;

use crate::vec3::V3;

const INERTIA: f64 = 0.4;
const MIN_LEN: usize = 256;

/// First half: kick with the old forces, drift, kick the spin.
pub fn initial(
    dt: f64,
    x: &mut [V3],
    v: &mut [V3],
    omega: &mut [V3],
    f: &[V3],
    t: &[V3],
    radius: &[f64],
    mass: &[f64],
) {
    let dtf = 0.5 * dt;
    let dtfrotate = dtf / INERTIA;
    x.par_iter_mut()
        .zip(v.par_iter_mut())
        .zip(omega.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(i, ((x, v), w))| {
            let dtfm = dtf / mass[i];
            for k in 0..3 {
                v[k] += dtfm * f[i][k];
                x[k] += dt * v[k];
            }
            let dtirotate = dtfrotate / (radius[i] * radius[i] * mass[i]);
            for k in 0..3 {
                w[k] += dtirotate * t[i][k];
            }
        });
}

/// Second half: kick velocity and spin with the new forces.
pub fn final_(
    dt: f64,
    v: &mut [V3],
    omega: &mut [V3],
    f: &[V3],
    t: &[V3],
    radius: &[f64],
    mass: &[f64],
) {
    let dtf = 0.5 * dt;
    let dtfrotate = dtf / INERTIA;
    v.par_iter_mut()
        .zip(omega.par_iter_mut())
        .enumerate()
        .with_min_len(MIN_LEN)
        .for_each(|(i, (v, w))| {
            let dtfm = dtf / mass[i];
            for k in 0..3 {
                v[k] += dtfm * f[i][k];
            }
            let dtirotate = dtfrotate / (radius[i] * radius[i] * mass[i]);
            for k in 0..3 {
                w[k] += dtirotate * t[i][k];
            }
        });
}

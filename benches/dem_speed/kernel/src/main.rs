//! ns per contact of `rca_dem::contact::hertz_history` on 2048 random touching pairs of
//! the 1/6 furnace (45 mm spheres, overlap up to 0.2 %), each evaluated 20 000 times.

use rca_dem::contact::{ContactIn, ContactTable, hertz_history};
use std::time::Instant;
fn main() {
    let t = ContactTable::new(&[4e8, 4e8, 5e6], &[0.25; 3], &[0.75; 9], &[0.75; 9], None).unwrap();
    let n = 2048;
    let mut cs = Vec::new();
    let mut sh = Vec::new();
    let mut s: u64 = 12345;
    let mut u = || { s ^= s << 13; s ^= s >> 7; s ^= s << 17; (s >> 11) as f64 / (1u64 << 53) as f64 };
    for _ in 0..n {
        let r = 0.0225;
        let dir = [u() - 0.5, u() - 0.5, u() - 0.5];
        let l = (dir[0]*dir[0]+dir[1]*dir[1]+dir[2]*dir[2]).sqrt();
        let d = 2.0 * r * (1.0 - 0.002 * u());
        cs.push(ContactIn { delta: dir.map(|x| x / l * d), r: d, radi: r, radj: r, mi: 0.08, mj: 0.04,
            vrel: [u()-0.5, u()-0.5, u()-0.5], omega_i: [u(), u(), u()], omega_j: [u(), u(), u()], itype: 1, jtype: 2, is_wall: false });
        sh.push([1e-6 * (u() - 0.5), 1e-6 * (u()-0.5), 1e-6*(u()-0.5)]);
    }
    let reps = 20000;
    let t0 = Instant::now();
    let mut acc = 0.0;
    for _ in 0..reps {
        for k in 0..n {
            let mut s = sh[k];
            let o = hertz_history(&t, &cs[k], &mut s, true, 1.6e-4);
            acc += o.force[0];
        }
    }
    let dt = t0.elapsed().as_secs_f64();
    println!("{:.2} ns per contact ({acc})", dt / (reps * n) as f64 * 1e9);
}

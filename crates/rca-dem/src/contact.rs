//! The contact law of LIGGGHTS 3.8 `pair_style gran model hertz tangential history` (and
//! `fix wall/gran` with the same models), written from the installed headers
//! (`/usr/include/liggghts/`, identical to LIGGGHTS-PUBLIC 3.8.0 `src/`):
//!
//! * material mixing, `global_properties.cpp`: `Y* = 1/((1−νi²)/Yi + (1−νj²)/Yj)`,
//!   `G* = 1/(2(2−νi)(1+νi)/Yi + 2(2−νj)(1+νj)/Yj)`, `β = ln e/√(ln²e + π²)`;
//! * kinematics, `surface_model_default.h`: `en = (xi − xj)/r`, `vn = (vi − vj)·en`,
//!   `vt = vr − vn en`, contact radii `cr = R − δ/2`, `wr = (cri ωi + crj ωj)/r`,
//!   `vtr = vt − wr × (xi − xj)`;
//! * normal force, `normal_model_hertz.h`: `R* = RiRj/(Ri+Rj)` (wall: `Ri`),
//!   `m* = mimj/(mi+mj)` (`pair_gran_base.h`; wall: `mi`, `fix_wall_gran_base.h`),
//!   `kn = 4/3 Y* √(R*δ)`, `kt = 8 G* √(R*δ)`, `Sn = 2 Y* √(R*δ)`,
//!   `γn = −2 √(5/6) β √(Sn m*)`, `γt = −2 √(5/6) β √(kt m*)`, `Fn = kn δ − γn vn` (no
//!   `limitForce`: Fn may go negative at the end of a damped contact, as in LIGGGHTS);
//! * tangential force, `tangential_model_history.h`: `ξ += vtr dt`, `ξ −= (ξ·en) en`,
//!   `Ft = −kt ξ`; if `kt|ξ| > μ|Fn|`: `Ft ← Ft μ|Fn|/(kt|ξ|)`, `ξ = −Ft/kt`; else
//!   `Ft −= γt vtr`; torques `Ti = −cri (en × Ft)`, `Tj = −crj (en × Ft)`; the history is
//!   zeroed when the surfaces separate;
//! * rolling friction (optional), `rolling_model_cdt.h`: `Tr = μr kn δ R* ω̂rel` with the
//!   component along `en` removed, `Ti −= Tr`, `Tj += Tr` (wall: `ω̂ = wr/|wr|`).
//!
//! Units: SI (m, kg, s, N, Pa).

use crate::vec3::{V3, ZERO, add, cross, dot, scale, sub};

/// √(5/6) exactly as `normal_model_hertz.h` writes it.
const SQRT_FIVE_OVER_SIX: f64 = 0.912_870_929_175_276_855_761_616_304_668;

/// Per-type-pair coefficients, indexed by atom type (1-based; row and column 0 unused).
#[derive(Clone, Debug)]
pub struct ContactTable {
    n: usize,
    yeff: Vec<f64>,
    geff: Vec<f64>,
    beta: Vec<f64>,
    mu: Vec<f64>,
    mu_roll: Vec<f64>,
}

/// Errors in the material description.
#[derive(Debug, thiserror::Error)]
pub enum MaterialError {
    /// A value is out of the range LIGGGHTS accepts.
    #[error("{0}")]
    Range(String),
}

impl ContactTable {
    /// From per-type Young's modulus (Pa) and Poisson ratio, and per-type-pair restitution and
    /// friction (row-major `n × n`, type `k` at index `k − 1`), as `fix property/global` gives
    /// them. `mu_roll` is the rolling friction coefficient per pair (`None` = no rolling
    /// friction). Checks the ranges LIGGGHTS checks (`global_properties.cpp`) and symmetry.
    pub fn new(
        youngs: &[f64],
        poisson: &[f64],
        restitution: &[f64],
        friction: &[f64],
        mu_roll: Option<&[f64]>,
    ) -> Result<Self, MaterialError> {
        let n = youngs.len();
        let bad = |s: String| Err(MaterialError::Range(s));
        if poisson.len() != n || restitution.len() != n * n || friction.len() != n * n {
            return bad(format!(
                "{n} types need {n} Poisson ratios and {} restitution and friction values, got {}, {}, {}",
                n * n,
                poisson.len(),
                restitution.len(),
                friction.len()
            ));
        }
        if let Some(r) = mu_roll
            && r.len() != n * n
        {
            return bad(format!(
                "rolling friction needs {} values, got {}",
                n * n,
                r.len()
            ));
        }
        for k in 0..n {
            if !(youngs[k].is_finite() && youngs[k] > 0.0) {
                return bad(format!(
                    "youngsModulus of type {} must be > 0, got {}",
                    k + 1,
                    youngs[k]
                ));
            }
            if !(0.0..=0.5).contains(&poisson[k]) {
                return bad(format!(
                    "poissonsRatio of type {} must be in [0, 0.5], got {}",
                    k + 1,
                    poisson[k]
                ));
            }
        }
        for i in 0..n {
            for j in 0..n {
                let (e, m) = (restitution[i * n + j], friction[i * n + j]);
                if !(e > 0.05 && e <= 1.0) {
                    return bad(format!(
                        "coefficientRestitution {}-{} must be in (0.05, 1], got {e}",
                        i + 1,
                        j + 1
                    ));
                }
                if !(m.is_finite() && m >= 0.0) {
                    return bad(format!(
                        "coefficientFriction {}-{} must be >= 0, got {m}",
                        i + 1,
                        j + 1
                    ));
                }
                if e != restitution[j * n + i] || m != friction[j * n + i] {
                    return bad(format!(
                        "type-pair coefficients {}-{} are not symmetric",
                        i + 1,
                        j + 1
                    ));
                }
            }
        }
        let m = n + 1;
        let mut t = ContactTable {
            n,
            yeff: vec![0.0; m * m],
            geff: vec![0.0; m * m],
            beta: vec![0.0; m * m],
            mu: vec![0.0; m * m],
            mu_roll: vec![0.0; m * m],
        };
        for i in 1..=n {
            for j in 1..=n {
                let (yi, yj, vi, vj) =
                    (youngs[i - 1], youngs[j - 1], poisson[i - 1], poisson[j - 1]);
                let k = i * m + j;
                t.yeff[k] = 1. / ((1. - vi.powi(2)) / yi + (1. - vj.powi(2)) / yj);
                t.geff[k] =
                    1. / (2. * (2. - vi) * (1. + vi) / yi + 2. * (2. - vj) * (1. + vj) / yj);
                let le = restitution[(i - 1) * n + (j - 1)].ln();
                t.beta[k] = le / (le.powi(2) + std::f64::consts::PI.powi(2)).sqrt();
                t.mu[k] = friction[(i - 1) * n + (j - 1)];
                t.mu_roll[k] = mu_roll.map_or(0.0, |r| r[(i - 1) * n + (j - 1)]);
            }
        }
        Ok(t)
    }

    /// Number of atom types (particle types and wall types).
    pub fn ntypes(&self) -> usize {
        self.n
    }

    #[inline]
    fn idx(&self, i: u32, j: u32) -> usize {
        i as usize * (self.n + 1) + j as usize
    }

    /// Effective Young's modulus `Y*` of a type pair, Pa.
    pub fn yeff(&self, i: u32, j: u32) -> f64 {
        self.yeff[self.idx(i, j)]
    }
    /// `β = ln e/√(ln²e + π²)` of a type pair.
    pub fn beta(&self, i: u32, j: u32) -> f64 {
        self.beta[self.idx(i, j)]
    }
    /// Whether any pair has rolling friction.
    pub fn has_rolling(&self) -> bool {
        self.mu_roll.iter().any(|&m| m > 0.0)
    }
}

/// Geometry and kinematics of one touching contact, from particle `i`'s side. For a wall,
/// `j` is the wall (infinite radius and mass, at rest): set `is_wall`.
#[derive(Clone, Copy, Debug)]
pub struct ContactIn {
    /// `xi − xj` (pair) or `xi − contact point` (wall), m.
    pub delta: V3,
    /// `|delta|`, m.
    pub r: f64,
    /// Radius of i, m.
    pub radi: f64,
    /// Radius of j, m (ignored for walls).
    pub radj: f64,
    /// Mass of i, kg.
    pub mi: f64,
    /// Mass of j, kg (ignored for walls).
    pub mj: f64,
    /// Velocity of i minus velocity of j, m/s.
    pub vrel: V3,
    /// Angular velocity of i, rad/s.
    pub omega_i: V3,
    /// Angular velocity of j, rad/s (zero for walls).
    pub omega_j: V3,
    /// Atom type of i.
    pub itype: u32,
    /// Atom type of j (the wall type for walls).
    pub jtype: u32,
    /// Wall contact.
    pub is_wall: bool,
}

/// What a contact does to the two bodies.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactOut {
    /// Force on i, N (on j: the opposite).
    pub force: V3,
    /// Torque on i, N m.
    pub torque_i: V3,
    /// Torque on j, N m.
    pub torque_j: V3,
    /// Normal force magnitude (signed: elastic + damping), N.
    pub fn_: f64,
}

/// The Hertz/tangential-history force of one touching contact (`r < radsum`). `shear` is the
/// contact's tangential history (m), updated in place when `update` (LIGGGHTS'
/// `shearupdate`, off in the set-up force computation of a run); `dt` in s.
#[inline]
pub fn hertz_history(
    t: &ContactTable,
    c: &ContactIn,
    shear: &mut V3,
    update: bool,
    dt: f64,
) -> ContactOut {
    if c.is_wall {
        hertz::<true>(t, c, shear, update, dt)
    } else {
        hertz::<false>(t, c, shear, update, dt)
    }
}

/// [`hertz_history`] with the pair/wall choice made at compile time (the engine's loops call
/// this, so neither carries the other's branches). `c.is_wall` is ignored.
#[inline(always)]
pub(crate) fn hertz<const WALL: bool>(
    t: &ContactTable,
    c: &ContactIn,
    shear: &mut V3,
    update: bool,
    dt: f64,
) -> ContactOut {
    let pc = PairConst::new::<WALL>(t, c);
    hertz_with::<WALL>(t, c, &pc, shear, update, dt)
}

/// What a contact's force needs of the two bodies besides their motion: constant while the
/// pair stays in the neighbour list (radii, masses and types do not change), so the engine
/// computes it once per list build, with the same arithmetic as [`hertz_history`].
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PairConst {
    /// `Ri + Rj` (wall: `Ri`), m.
    pub radsum: f64,
    /// `R*`, m.
    pub reff: f64,
    /// `m*`, kg.
    pub meff: f64,
    /// Index of the type pair in the coefficient table.
    pub coef: u32,
}

impl PairConst {
    #[inline(always)]
    pub(crate) fn new<const WALL: bool>(t: &ContactTable, c: &ContactIn) -> Self {
        PairConst {
            radsum: if WALL { c.radi } else { c.radi + c.radj },
            reff: if WALL {
                c.radi
            } else {
                c.radi * c.radj / (c.radi + c.radj)
            },
            meff: if WALL {
                c.mi
            } else {
                c.mi * c.mj / (c.mi + c.mj)
            },
            coef: t.idx(c.itype, c.jtype) as u32,
        }
    }
}

/// [`hertz`] with the pair's constants given (`pc` must be `PairConst::new` of `c`).
#[inline(always)]
pub(crate) fn hertz_with<const WALL: bool>(
    t: &ContactTable,
    c: &ContactIn,
    pc: &PairConst,
    shear: &mut V3,
    update: bool,
    dt: f64,
) -> ContactOut {
    let k = pc.coef as usize;
    let rinv = 1.0 / c.r;
    let en = scale(c.delta, rinv);
    let radsum = pc.radsum;
    let deltan = radsum - c.r;

    // surface_model_default.h
    let vn = dot(c.vrel, en);
    let vt = sub(c.vrel, scale(en, vn));
    let (cri, crj, wr) = if WALL {
        let cr = c.radi - 0.5 * deltan;
        (cr, 0.0, scale(c.omega_i, cr * rinv))
    } else {
        let cri = c.radi - 0.5 * deltan;
        let crj = c.radj - 0.5 * deltan;
        (
            cri,
            crj,
            scale(add(scale(c.omega_i, cri), scale(c.omega_j, crj)), rinv),
        )
    };
    let vtr = sub(vt, cross(wr, c.delta));

    // normal_model_hertz.h
    let (reff, meff) = (pc.reff, pc.meff);
    let sqrtval = (reff * deltan).sqrt();
    let sn = 2. * t.yeff[k] * sqrtval;
    let st = 8. * t.geff[k] * sqrtval;
    let kn = 4. / 3. * t.yeff[k] * sqrtval;
    let kt = st;
    let gamman = -2. * SQRT_FIVE_OVER_SIX * t.beta[k] * (sn * meff).sqrt();
    let gammat = -2. * SQRT_FIVE_OVER_SIX * t.beta[k] * (st * meff).sqrt();
    let fn_ = kn * deltan - gamman * vn;

    // tangential_model_history.h
    if update {
        shear[0] += vtr[0] * dt;
        shear[1] += vtr[1] * dt;
        shear[2] += vtr[2] * dt;
        let rsht = dot(*shear, en);
        shear[0] -= rsht * en[0];
        shear[1] -= rsht * en[1];
        shear[2] -= rsht * en[2];
    }
    let shrmag = dot(*shear, *shear).sqrt();
    let mut ft = [-(kt * shear[0]), -(kt * shear[1]), -(kt * shear[2])];
    let ft_shear = kt * shrmag;
    let ft_friction = t.mu[k] * fn_.abs();
    if ft_shear > ft_friction {
        if shrmag != 0.0 {
            let ratio = ft_friction / ft_shear;
            ft = scale(ft, ratio);
            if update {
                *shear = [-ft[0] / kt, -ft[1] / kt, -ft[2] / kt];
            }
        } else {
            ft = ZERO;
        }
    } else {
        ft = sub(ft, scale(vtr, gammat));
    }
    let tor = cross(en, ft);
    let mut torque_i = scale(tor, -cri);
    let mut torque_j = scale(tor, -crj);

    // rolling_model_cdt.h
    let mu_r = t.mu_roll[k];
    if mu_r > 0.0 {
        let w = if WALL { wr } else { sub(c.omega_i, c.omega_j) };
        let wmag = dot(w, w).sqrt();
        if wmag > 0.0 {
            let mut tr = scale(w, mu_r * kn * deltan * reff / wmag);
            let tn = dot(tr, en);
            tr = sub(tr, scale(en, tn));
            torque_i = sub(torque_i, tr);
            if !WALL {
                torque_j = add(torque_j, tr);
            }
        }
    }

    ContactOut {
        force: add(scale(en, fn_), ft),
        torque_i,
        torque_j,
        fn_,
    }
}

/// The analytic Hertz contact duration `t_c = 2.868 (m*²/(R* Y*² v))^(1/5)` of a head-on impact
/// at relative speed `v` without damping (Hertz; e.g. Johnson, Contact Mechanics §11.4), s. The
/// constant is `2 ∫₀¹ (1 − x^(5/2))^(−1/2) dx · (15/16)^(2/5) = 2.94328 · 0.97453 = 2.86833`.
pub fn hertz_contact_time(meff: f64, reff: f64, yeff: f64, v: f64) -> f64 {
    HERTZ_TIME_CONSTANT * (meff * meff / (reff * yeff * yeff * v)).powf(0.2)
}

/// The dimensionless constant of [`hertz_contact_time`].
const HERTZ_TIME_CONSTANT: f64 = 2.868_33;

#[cfg(test)]
mod tests {
    use super::*;

    fn table(e: f64, mu: f64) -> ContactTable {
        ContactTable::new(&[5e6, 5e6], &[0.25, 0.25], &[e; 4], &[mu; 4], None).expect("table")
    }

    #[test]
    fn mixing_matches_liggghts_formulas() {
        let t = table(0.75, 0.5);
        assert!((t.yeff(1, 2) - 5e6 / (2.0 * (1.0 - 0.0625))).abs() < 1e-6);
        let le = 0.75f64.ln();
        assert!(
            (t.beta(1, 1) - le / (le * le + std::f64::consts::PI.powi(2)).sqrt()).abs() < 1e-15
        );
        assert!(ContactTable::new(&[5e6], &[0.25], &[0.04], &[0.5], None).is_err());
        assert!(
            ContactTable::new(
                &[5e6, 5e6],
                &[0.25, 0.25],
                &[0.5, 0.6, 0.5, 0.5],
                &[0.5; 4],
                None
            )
            .is_err()
        );
    }

    #[test]
    fn static_normal_force_is_hertz() {
        let t = table(1.0, 0.5);
        let (r, d) = (0.01, 1e-5);
        let c = ContactIn {
            delta: [0.0, 0.0, 2.0 * r - d],
            r: 2.0 * r - d,
            radi: r,
            radj: r,
            mi: 1.0,
            mj: 1.0,
            vrel: ZERO,
            omega_i: ZERO,
            omega_j: ZERO,
            itype: 1,
            jtype: 2,
            is_wall: false,
        };
        let mut s = ZERO;
        let out = hertz_history(&t, &c, &mut s, true, 1e-6);
        let expect = 4.0 / 3.0 * t.yeff(1, 2) * (0.5 * r).sqrt() * d.powf(1.5);
        assert!((out.fn_ - expect).abs() < 1e-12 * expect);
        assert!((out.force[2] - expect).abs() < 1e-12 * expect);
    }

    #[test]
    fn hertz_constant() {
        // 2 ∫0^1 (1 − x^(5/2))^(−1/2) dx by the substitution x = 1 − u², midpoint rule.
        let n = 200_000;
        let mut s = 0.0;
        for k in 0..n {
            let u = (k as f64 + 0.5) / n as f64;
            let x: f64 = 1.0 - u * u;
            s += 2.0 * u / (1.0 - x.powf(2.5)).sqrt() / n as f64;
        }
        let c = 2.0 * s * (15.0f64 / 16.0).powf(0.4);
        // Against the constant the code uses, through the function itself (m* = R* = Y* = v = 1).
        assert_eq!(hertz_contact_time(1.0, 1.0, 1.0, 1.0), HERTZ_TIME_CONSTANT);
        assert!((c - HERTZ_TIME_CONSTANT).abs() < 2e-4, "{c}");
    }
}

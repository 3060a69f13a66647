// Particle consumption around electrode tips: the rate law of docs/model.md §5
// (Reynolds et al. 2021, eqs. 7, 10-13), header-only, no LIGGGHTS includes.
//
// This is a line-by-line transcription of crates/rca-model/src/consumption.rs.
// The floating-point operations are written in the SAME order as the Rust code
// so that both give the same bits (compile with -ffp-contract=off so that no
// fused multiply-add is formed; expm1/sqrt come from the same libm):
//
//   theta(d)  = (2.0*d - 1.0)/(d*d),          d = max(delta, 1)
//   theta < theta_rxn:              p_c = 0,                p_m = 0
//   theta_rxn <= theta < theta_melt: p_c = pc_max/(d2*d2),  p_m = 0      (d2 = d*d)
//   theta >= theta_melt:            p_c = pc_max/(d2*d2),
//                                   p_m = pm_max*(theta-theta_melt)/(1.0-theta_melt)
//   removal probability in dt seconds = -expm1(-p*dt) = 1 - exp(-p dt)
//
// Rates are "particles per particle per second" (1/s). delta = r/R_e is the
// distance from the tip-sphere centre in units of the tip radius; points inside
// the tip (delta < 1) are taken at delta = 1 (fmax also maps NaN to 1, like
// Rust's f64::max).
#ifndef RCA_CONSUME_LAW_H
#define RCA_CONSUME_LAW_H

#include <cmath>
#include <cstdio>
#include <string>

namespace rca_consume {

// Consumption rates at one point, 1/s.
struct Rates {
  double reductant;  // p_c, reaction (reductant) rate
  double ore;        // p_m, melting (ore) rate
};

// Dimensionless temperature theta = 2/delta - 1/delta^2 (1 at the tip surface).
inline double theta(double delta) {
  const double d = std::fmax(delta, 1.0);
  return (2.0 * d - 1.0) / (d * d);
}

// The delta >= 1 at which theta takes the value th (0 < th <= 1): (1 + sqrt(1 - th))/th.
inline double zone_radius(double th) {
  return (1.0 + std::sqrt(1.0 - th)) / th;
}

// Probability that a particle with rate p (1/s) is removed in dt seconds: 1 - exp(-p dt).
inline double removal_probability(double p, double dt) {
  return -std::expm1(-p * dt);
}

struct ConsumptionLaw {
  double theta_rxn;   // dimensionless reaction temperature (base case 0.45)
  double theta_melt;  // dimensionless ore melting temperature (base case 0.7)
  double pc_max;      // peak reductant consumption rate, 1/s (base case 0.3)
  double pm_max;      // peak ore consumption rate, 1/s (base case 0.3)

  ConsumptionLaw() : theta_rxn(0.45), theta_melt(0.7), pc_max(0.3), pm_max(0.3) {}
  ConsumptionLaw(double th_rxn, double th_melt, double pc, double pm)
      : theta_rxn(th_rxn), theta_melt(th_melt), pc_max(pc), pm_max(pm) {}

  // Same checks as the Rust validate(): 0 < theta_rxn <= theta_melt < 1 and
  // finite rates >= 0. Returns "" when valid, else the reason.
  std::string validate() const {
    char buf[256];
    if (!(theta_rxn > 0.0 && theta_rxn <= theta_melt && theta_melt < 1.0)) {
      std::snprintf(buf, sizeof buf,
                    "need 0 < theta_rxn <= theta_melt < 1, got theta_rxn = %g, theta_melt = %g",
                    theta_rxn, theta_melt);
      return buf;
    }
    const char *names[2] = {"pc_max", "pm_max"};
    const double vals[2] = {pc_max, pm_max};
    for (int k = 0; k < 2; k++) {
      if (!(std::isfinite(vals[k]) && vals[k] >= 0.0)) {
        std::snprintf(buf, sizeof buf, "%s must be a finite rate >= 0 (1/s), got %g", names[k],
                      vals[k]);
        return buf;
      }
    }
    return std::string();
  }

  // Rates at dimensionless distance delta from the tip centre.
  Rates rates(double delta) const {
    const double d = std::fmax(delta, 1.0);
    const double th = theta(d);
    Rates r;
    if (th < theta_rxn) {
      r.reductant = 0.0;
      r.ore = 0.0;
      return r;
    }
    const double d2 = d * d;
    r.reductant = pc_max / (d2 * d2);
    if (th >= theta_melt)
      r.ore = pm_max * (th - theta_melt) / (1.0 - theta_melt);
    else
      r.ore = 0.0;
    return r;
  }
};

}  // namespace rca_consume

#endif

// fix consume/electrode: removes particles around electrode tips at the rates
// of the consumption law in consume_law.h (docs/model.md §5).
//
//   fix ID group consume/electrode N seed SEED tip cx cy cz R [tip cx cy cz R ...]
//       theta_rxn V theta_melt V pc_max V pm_max V reductant T [T ...] ore T [T ...]
//       [region REGION-ID] [verbose yes|no]
//
// Built into the liggghts_consume driver (liggghts_consume.cpp), which registers
// the style in Modify's fix map. See docs/liggghts_fix.md.
#ifndef RCA_FIX_CONSUME_ELECTRODE_H
#define RCA_FIX_CONSUME_ELECTRODE_H

#include <vector>

#include "consume_law.h"
#include "fix.h"

namespace LAMMPS_NS {

class FixConsumeElectrode : public Fix {
 public:
  FixConsumeElectrode(class LAMMPS *, int, char **);
  ~FixConsumeElectrode();
  int setmask();
  void init();
  void pre_exchange();
  double compute_vector(int);

  // rates (1/s) at position x, using the nearest tip (smallest delta = largest rates)
  rca_consume::Rates rates_at(const double *x, double *delta_out = 0) const;

 private:
  int nevery_;                       // action interval N (steps)
  class RanPark *random_;
  std::vector<double> tips_;         // cx cy cz R per tip
  rca_consume::ConsumptionLaw law_;
  std::vector<int> kind_;            // per type 1..ntypes: 0 untouched, 1 reductant, 2 ore
  char *idregion_;
  int iregion_;
  bool verbose_;
  double totals_[4];                 // cumulative global: n_red, n_ore, m_red, m_ore

  void schedule_next();
};

}  // namespace LAMMPS_NS

#endif

// fix consume/electrode: see fix_consume_electrode.h and docs/liggghts_fix.md.
//
// Deletion follows LIGGGHTS' own pattern (docs/liggghts.md §3-4):
//  * force_reneighbor = 1 and next_reneighbor set in the constructor (and fixed
//    up in init()), so Neighbor::decide() re-neighbours on every action step;
//  * the work is done in pre_exchange(), only when next_reneighbor == ntimestep
//    (pre_exchange runs on every re-neighbouring step). fix contacthistory* runs
//    its pre_exchange first (Modify::list_init_pre_exchange), so pair shear
//    history is already in per-atom arrays and moves with avec->copy;
//  * atom i is deleted with avec->copy(nlocal-1, i, 1) and nlocal--, i is then
//    examined again (it now holds the former last atom);
//  * natoms is recomputed with MPI_Allreduce, the atom map rebuilt
//    (nghost = 0; map_init(); map_set()); ids are never renumbered.
#include "fix_consume_electrode.h"

#include <mpi.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "modify.h"
#include "random_park.h"
#include "region.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {

// Messages are formatted into a static buffer (Error::all() does not return).
// Note: LIGGGHTS 3.8's Error::all sometimes prints a second line of garbage bytes
// followed by "(file:line)"; stock errors do it too, it is not this buffer.
char errbuf[2048];

void fail_plain(Error *error, const std::string &msg) {
  std::snprintf(errbuf, sizeof errbuf, "%s", msg.c_str());
  error->all(FLERR, errbuf);
}

// strict number parsing with a clear message (force->numeric gives a generic one)
double parse_double(Error *error, const char *what, const char *s) {
  char *end = 0;
  errno = 0;
  double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
    fail_plain(error, std::string("fix consume/electrode: ") + what +
                          " expects a finite number, got '" + s + "'");
  }
  return v;
}

bool is_integer(const char *s) {
  if (!*s) return false;
  const char *p = s;
  if (*p == '+' || *p == '-') p++;
  if (!*p) return false;
  for (; *p; p++)
    if (*p < '0' || *p > '9') return false;
  return true;
}

long parse_long(Error *error, const char *what, const char *s) {
  if (!is_integer(s)) {
    fail_plain(error, std::string("fix consume/electrode: ") + what +
                          " expects an integer, got '" + s + "'");
  }
  errno = 0;
  long v = std::strtol(s, 0, 10);
  if (errno == ERANGE) {
    fail_plain(error, std::string("fix consume/electrode: ") + what + " out of range: '" + s + "'");
  }
  return v;
}

const char *const USAGE =
    "fix ID group consume/electrode N seed SEED tip cx cy cz R [tip cx cy cz R ...] "
    "theta_rxn V theta_melt V pc_max V pm_max V reductant T [T ...] ore T [T ...] "
    "[region REGION-ID] [verbose yes|no]";

void fail(Error *error, const std::string &what) {
  std::snprintf(errbuf, sizeof errbuf, "fix consume/electrode: %s\n  usage: %s", what.c_str(), USAGE);
  error->all(FLERR, errbuf);
}

}  // namespace

/* ---------------------------------------------------------------------- */

FixConsumeElectrode::FixConsumeElectrode(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg), nevery_(0), random_(0), idregion_(0), iregion_(-1), verbose_(false) {
  for (int k = 0; k < 4; k++) totals_[k] = 0.0;

  if (narg < 6) fail(error, "not enough arguments");
  long n = parse_long(error, "N (action interval in steps)", arg[3]);
  if (n <= 0 || n > 1000000000L) fail(error, "N (action interval in steps) must be > 0 (and <= 1e9)");
  nevery_ = (int)n;
  if (std::strcmp(arg[4], "seed") != 0)
    fail(error, std::string("expected keyword 'seed' after N, got '") + arg[4] + "'");
  if (!is_integer(arg[5]) || std::strtol(arg[5], 0, 10) <= 0)
    fail(error, std::string("SEED must be a positive integer (prime > 10000), got '") + arg[5] + "'");
  const char *seedstr = arg[5];

  // type classification: 0 untouched, 1 reductant, 2 ore
  const int ntypes = atom->ntypes;
  kind_.assign(ntypes + 1, 0);

  bool have[4] = {false, false, false, false};  // theta_rxn theta_melt pc_max pm_max
  bool have_red = false, have_ore = false;
  double vals[4] = {0, 0, 0, 0};
  const char *names[4] = {"theta_rxn", "theta_melt", "pc_max", "pm_max"};

  int iarg = 6;
  while (iarg < narg) {
    const char *kw = arg[iarg];
    int which = -1;
    for (int k = 0; k < 4; k++)
      if (std::strcmp(kw, names[k]) == 0) which = k;
    if (std::strcmp(kw, "tip") == 0) {
      if (iarg + 5 > narg) fail(error, "'tip' needs 4 values: cx cy cz R (m)");
      double cx = parse_double(error, "tip cx", arg[iarg + 1]);
      double cy = parse_double(error, "tip cy", arg[iarg + 2]);
      double cz = parse_double(error, "tip cz", arg[iarg + 3]);
      double r = parse_double(error, "tip R", arg[iarg + 4]);
      if (!(r > 0.0)) fail(error, "tip radius R must be > 0 (m)");
      tips_.push_back(cx);
      tips_.push_back(cy);
      tips_.push_back(cz);
      tips_.push_back(r);
      iarg += 5;
    } else if (which >= 0) {
      if (iarg + 2 > narg) fail(error, std::string("'") + kw + "' needs a value");
      if (have[which]) fail(error, std::string("'") + kw + "' given twice");
      vals[which] = parse_double(error, kw, arg[iarg + 1]);
      have[which] = true;
      iarg += 2;
    } else if (std::strcmp(kw, "reductant") == 0 || std::strcmp(kw, "ore") == 0) {
      const bool red = (kw[0] == 'r');
      if (red ? have_red : have_ore) fail(error, std::string("'") + kw + "' given twice");
      int k = iarg + 1, count = 0;
      while (k < narg && is_integer(arg[k])) {
        long t = std::strtol(arg[k], 0, 10);
        if (t < 1 || t > ntypes) {
          char buf[200];
          std::snprintf(buf, sizeof buf, "%s type %ld out of range 1..%d (atom types)", kw, t,
                        ntypes);
          fail(error, buf);
        }
        if (kind_[t] != 0) {
          char buf[200];
          std::snprintf(buf, sizeof buf, "type %ld listed twice (reductant and ore types must be distinct)", t);
          fail(error, buf);
        }
        kind_[t] = red ? 1 : 2;
        k++;
        count++;
      }
      if (count == 0) fail(error, std::string("'") + kw + "' needs at least one atom type");
      if (red) have_red = true; else have_ore = true;
      iarg = k;
    } else if (std::strcmp(kw, "region") == 0) {
      if (iarg + 2 > narg) fail(error, "'region' needs a region ID");
      if (idregion_) fail(error, "'region' given twice");
      int ir = domain->find_region(arg[iarg + 1]);
      if (ir == -1) fail(error, std::string("region ID '") + arg[iarg + 1] + "' does not exist");
      idregion_ = new char[std::strlen(arg[iarg + 1]) + 1];
      std::strcpy(idregion_, arg[iarg + 1]);
      iarg += 2;
    } else if (std::strcmp(kw, "verbose") == 0) {
      if (iarg + 2 > narg) fail(error, "'verbose' needs yes or no");
      if (std::strcmp(arg[iarg + 1], "yes") == 0) verbose_ = true;
      else if (std::strcmp(arg[iarg + 1], "no") == 0) verbose_ = false;
      else fail(error, std::string("'verbose' expects yes or no, got '") + arg[iarg + 1] + "'");
      iarg += 2;
    } else {
      fail(error, std::string("unknown keyword '") + kw + "'");
    }
  }
  if (tips_.empty()) fail(error, "at least one 'tip cx cy cz R' is required");
  for (int k = 0; k < 4; k++)
    if (!have[k]) fail(error, std::string("missing '") + names[k] + " V'");
  if (!have_red) fail(error, "missing 'reductant T [T ...]'");
  if (!have_ore) fail(error, "missing 'ore T [T ...]'");
  law_ = rca_consume::ConsumptionLaw(vals[0], vals[1], vals[2], vals[3]);
  std::string bad = law_.validate();
  if (!bad.empty()) fail(error, bad);

  // RNG: one Park-Miller stream per rank. The LIGGGHTS constructor validates the
  // user seed (prime > 10000, checked on rank 0) and adds comm->me (proc_shift);
  // neighbouring Park-Miller seeds give nearly equal first numbers, so the
  // per-rank seed is then hashed (RanPark::reset(seed, coord), Jenkins
  // one-at-a-time, with a 5-draw warm-up) to decorrelate the ranks.
  random_ = new RanPark(lmp, seedstr, true);
  double salt[3] = {(double)comm->me, (double)comm->nprocs, 7.0};
  random_->reset(random_->state(), salt);

  // global output vector: n_red, n_ore, m_red (kg), m_ore (kg), cumulative, summed over ranks
  vector_flag = 1;
  size_vector = 4;
  global_freq = 1;
  extvector = 1;

  // deletion pattern of fix insert / fix multisphere
  force_reneighbor = 1;
  next_reneighbor = -1;
  schedule_next();
}

/* ---------------------------------------------------------------------- */

FixConsumeElectrode::~FixConsumeElectrode() {
  delete random_;
  delete[] idregion_;
}

/* ---------------------------------------------------------------------- */

int FixConsumeElectrode::setmask() {
  int mask = 0;
  mask |= PRE_EXCHANGE;
  return mask;
}

/* ----------------------------------------------------------------------
   first action step: the next multiple of N after the current step
------------------------------------------------------------------------- */

void FixConsumeElectrode::schedule_next() {
  const bigint now = update->ntimestep;
  next_reneighbor = (now / nevery_) * nevery_ + nevery_;
}

/* ---------------------------------------------------------------------- */

void FixConsumeElectrode::init() {
  for (int i = 0; i < modify->nfix; i++) {
    const char *st = modify->fix[i]->style;
    if (std::strncmp(st, "multisphere", 11) == 0)
      error->all(FLERR, "fix consume/electrode: fix multisphere is not supported "
                        "(it would delete single spheres of a body)");
  }
  if (idregion_) {
    iregion_ = domain->find_region(idregion_);
    if (iregion_ == -1)
      error->all(FLERR, "fix consume/electrode: region ID for the fix does not exist any more");
  }
  if ((int)kind_.size() != atom->ntypes + 1)
    error->all(FLERR, "fix consume/electrode: number of atom types changed since the fix was defined");
  // after reset_timestep or a run that ended between actions, keep the schedule on multiples of N
  if (next_reneighbor <= update->ntimestep) schedule_next();
}

/* ---------------------------------------------------------------------- */

rca_consume::Rates FixConsumeElectrode::rates_at(const double *x, double *delta_out) const {
  double dmin = 0.0;
  const int ntip = (int)(tips_.size() / 4);
  for (int k = 0; k < ntip; k++) {
    const double *t = &tips_[4 * k];
    const double dx = x[0] - t[0], dy = x[1] - t[1], dz = x[2] - t[2];
    const double delta = std::sqrt(dx * dx + dy * dy + dz * dz) / t[3];
    if (k == 0 || delta < dmin) dmin = delta;
  }
  if (delta_out) *delta_out = dmin;
  return law_.rates(dmin);
}

/* ---------------------------------------------------------------------- */

void FixConsumeElectrode::pre_exchange() {
  if (next_reneighbor != update->ntimestep) return;
  next_reneighbor += nevery_;

  const double dt_action = nevery_ * update->dt;  // seconds per action
  Region *region = 0;
  if (iregion_ >= 0) {
    region = domain->regions[iregion_];
    region->prematch();
  }

  AtomVec *avec = atom->avec;
  double **x = atom->x;
  int *mask = atom->mask;
  int *type = atom->type;
  double *rmass = atom->rmass_flag ? atom->rmass : 0;
  double *mass = atom->mass;
  int nlocal = atom->nlocal;

  double local[4] = {0.0, 0.0, 0.0, 0.0};
  int i = 0;
  while (i < nlocal) {
    bool del = false;
    const int k = kind_[type[i]];
    if (k != 0 && (mask[i] & groupbit) && (!region || region->match(x[i][0], x[i][1], x[i][2]))) {
      const rca_consume::Rates r = rates_at(x[i]);
      const double p = (k == 1) ? r.reductant : r.ore;
      if (p > 0.0) {
        const double prob = rca_consume::removal_probability(p, dt_action);
        if (random_->uniform() < prob) {
          del = true;
          const double m = rmass ? rmass[i] : mass[type[i]];
          local[k - 1] += 1.0;
          local[k + 1] += m;
        }
      }
    }
    if (del) {
      // x, mask, type, rmass point into the atom arrays, so they follow the copy
      avec->copy(nlocal - 1, i, 1);
      nlocal--;
    } else {
      i++;
    }
  }
  atom->nlocal = nlocal;

  double global[4];
  MPI_Allreduce(local, global, 4, MPI_DOUBLE, MPI_SUM, world);
  for (int q = 0; q < 4; q++) totals_[q] += global[q];

  bigint nblocal = atom->nlocal;
  MPI_Allreduce(&nblocal, &atom->natoms, 1, MPI_LMP_BIGINT, MPI_SUM, world);

  if (atom->map_style) {
    atom->nghost = 0;
    atom->map_init();
    atom->map_set();
  }

  if (verbose_ && comm->me == 0 && (global[0] > 0.0 || global[1] > 0.0)) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "fix consume/electrode: step " BIGINT_FORMAT
                  " removed %.0f reductant + %.0f ore atoms, natoms now " BIGINT_FORMAT "\n",
                  update->ntimestep, global[0], global[1], atom->natoms);
    if (screen) std::fputs(buf, screen);
    if (logfile) std::fputs(buf, logfile);
  }
}

/* ---------------------------------------------------------------------- */

double FixConsumeElectrode::compute_vector(int n) {
  if (n < 0 || n >= 4) return 0.0;
  return totals_[n];
}

// rate_table: prints the consumption law of consume_law.h for a list of deltas.
//
//   rate_table theta_rxn theta_melt pc_max pm_max dt < deltas.txt
//
// reads whitespace-separated deltas from stdin and prints, for each, one line
//   delta theta p_c p_m prob_c prob_m
// with %.17g (prob = 1 - exp(-p dt), via expm1). Used by a Rust test that
// compares the C++ law with crates/rca-model (consumption.rs).
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "consume_law.h"

static double parse(const char *name, const char *s) {
  char *end = 0;
  errno = 0;
  double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || errno == ERANGE) {
    std::fprintf(stderr, "rate_table: %s: not a number: '%s'\n", name, s);
    std::exit(2);
  }
  return v;
}

int main(int argc, char **argv) {
  if (argc != 6) {
    std::fprintf(stderr,
                 "usage: rate_table theta_rxn theta_melt pc_max pm_max dt < deltas.txt\n"
                 "prints 'delta theta p_c p_m prob_c prob_m' per delta (%%.17g)\n");
    return 2;
  }
  rca_consume::ConsumptionLaw law(parse("theta_rxn", argv[1]), parse("theta_melt", argv[2]),
                                  parse("pc_max", argv[3]), parse("pm_max", argv[4]));
  const double dt = parse("dt", argv[5]);
  std::string err = law.validate();
  if (!err.empty()) {
    std::fprintf(stderr, "rate_table: %s\n", err.c_str());
    return 2;
  }
  char tok[256];
  while (std::scanf("%255s", tok) == 1) {
    const double delta = parse("delta", tok);
    const rca_consume::Rates r = law.rates(delta);
    std::printf("%.17g %.17g %.17g %.17g %.17g %.17g\n", delta, rca_consume::theta(delta),
                r.reductant, r.ore, rca_consume::removal_probability(r.reductant, dt),
                rca_consume::removal_probability(r.ore, dt));
  }
  return 0;
}

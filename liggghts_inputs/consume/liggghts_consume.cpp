// liggghts_consume: the stock LIGGGHTS executable plus the fix style
// "consume/electrode" (fix_consume_electrode.cpp), linked against the Debian
// libliggghts (LIGGGHTS-PUBLIC 3.8.0).
//
// main() is the stock LIGGGHTS main (src/main.cpp): MPI_Init, new LAMMPS with
// the unchanged command line (-in -var -log -screen -echo -partition -plog
// -pscreen -reorder -nocite -help), input->file(), delete, MPI_Finalize. The only
// addition is one entry in Modify's fix-style map, made between construction
// and reading the input, so stock decks give byte-identical output.
//
// Modify::fix_map is private in 3.8 (not protected), so a derived class cannot
// reach it. The member pointer is taken through an explicit template
// instantiation: access checking does not apply to names used in the template
// arguments of an explicit instantiation (C++11 [temp.explicit]/12). Standard
// C++, no patched header (docs/liggghts.md §3).
//
// The registration is made on the Modify object that exists at start-up; an
// input-script `clear` creates a new Modify and the style is then unknown.
#include <mpi.h>

#include <map>
#include <string>

#include "fix_consume_electrode.h"
#include "input.h"
#include "lammps.h"
#include "modify.h"

using namespace LAMMPS_NS;

namespace {

typedef Fix *(*FixCreator)(LAMMPS *, int, char **);
typedef std::map<std::string, FixCreator> FixMap;

struct FixMapTag {
  typedef FixMap *Modify::*type;
  friend type get_member(FixMapTag);
};

template <typename Tag, typename Tag::type M>
struct Rob {
  friend typename Tag::type get_member(Tag) { return M; }
};

template struct Rob<FixMapTag, &Modify::fix_map>;

Fix *create_fix_consume_electrode(LAMMPS *lmp, int narg, char **arg) {
  return new FixConsumeElectrode(lmp, narg, arg);
}

}  // namespace

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);

  LAMMPS *lammps = new LAMMPS(argc, argv, MPI_COMM_WORLD);
  FixMap *fix_map = lammps->modify->*get_member(FixMapTag());
  (*fix_map)["consume/electrode"] = &create_fix_consume_electrode;
  lammps->input->file();
  delete lammps;

  MPI_Finalize();
}

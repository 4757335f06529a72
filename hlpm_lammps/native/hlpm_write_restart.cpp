// hlpm/write_restart FILE: a restart file of the system as it is, the system left untouched
// (hlpm_write_restart.h).

#include "hlpm_write_restart.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "input.h"

#include <algorithm>
#include <mpi.h>
#include <string>

using namespace LAMMPS_NS;

void HlpmWriteRestart::command(int narg, char **arg)
{
  if (narg != 1) error->all(FLERR, "Illegal hlpm/write_restart command: hlpm/write_restart FILE");
  if (!domain->box_exist) error->all(FLERR, "hlpm/write_restart before the simulation box is defined");
  if (domain->triclinic) error->all(FLERR, "hlpm/write_restart: an orthogonal box only");
  const std::string file = arg[0];  // (input->one() below reuses the parser's buffers)

  int periodic[3] = {domain->xperiodic, domain->yperiodic, domain->zperiodic}, out = 0, any = 0;
  double **x = atom->x;
  for (int i = 0; i < atom->nlocal && !out; ++i)
    for (int d = 0; d < domain->dimension; ++d)
      if (periodic[d] && (x[i][d] < domain->boxlo[d] || x[i][d] >= domain->boxhi[d])) out = 1;
  MPI_Allreduce(&out, &any, 1, MPI_INT, MPI_MAX, world);
  if (any) error->all(FLERR, "hlpm/write_restart: an atom outside the box in a periodic dimension (use write_restart)");

  double lo[3], hi[3];
  std::copy(domain->boxlo, domain->boxlo + 3, lo);
  std::copy(domain->boxhi, domain->boxhi + 3, hi);
  domain->reset_box();  // the box write_restart stores: shrink-wrapped around the atoms now
  input->one("write_restart " + file + " noinit");
  std::copy(lo, lo + 3, domain->boxlo);  // the live box again, and what derives from it
  std::copy(hi, hi + 3, domain->boxhi);
  domain->set_global_box();
  domain->set_local_box();
}

// hlpm_lammps plugin: the broken pairs watched for contact (hlpm_contact.h).

#include "hlpm_contact.h"

#include "atom.h"
#include "comm.h"

#include <mpi.h>

using namespace LAMMPS_NS;
using namespace HLPM;

void ContactWatch::broke(int i1, int i2)
{
  fresh.push_back({i1, i2});
}

void ContactWatch::rebuilt()
{
  pending.clear();
  fresh.clear();
}

void ContactWatch::start()
{
  merge_fresh();
}

// the pairs broken since the last look into pending (a rebuild since has dropped them already)
void ContactWatch::merge_fresh()
{
  pending.insert(pending.end(), fresh.begin(), fresh.end());
  fresh.clear();
}

bool ContactWatch::near_after_comm(double cutsq)
{
  merge_fresh();
  int mine = pending.empty() ? 0 : 1, any = 0;
  MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, world);
  if (!any) return false;
  comm->forward_comm();  // current ghost positions (the Verlet comm comes after post_integrate)
  return near(cutsq);
}

bool ContactWatch::near(double cutsq)
{
  merge_fresh();
  double **x = atom->x;
  int mine = 0, any = 0;
  for (const auto &p : pending) {
    double rsq = 0.0;
    for (int k = 0; k < 3; k++) rsq += (x[p[0]][k] - x[p[1]][k]) * (x[p[0]][k] - x[p[1]][k]);
    if (rsq < cutsq) {
      mine = 1;
      break;
    }
  }
  MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, world);
  return any != 0;
}

double ContactWatch::memory_usage() const
{
  return (double) (pending.capacity() + fresh.capacity()) * sizeof(std::array<int, 2>);
}

// fix hlpm/sum: the sum of an equal-style variable over every step (fix_hlpm_sum.h).

#include "fix_hlpm_sum.h"

#include "comm.h"
#include "error.h"
#include "hlpm_common.h"
#include "input.h"
#include "update.h"
#include "variable.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
constexpr const char *STYLE = "fix hlpm/sum";
}

FixHlpmSum::FixHlpmSum(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  if (narg != 4 || std::strncmp(arg[3], "v_", 2) != 0 || !arg[3][2])
    error->all(FLERR, "Illegal fix hlpm/sum command: fix ID group hlpm/sum v_name");
  name = arg[3] + 2;
  nevery = 1;
  restart_global = 1;
  vector_flag = 1;
  size_vector = 2;
  global_freq = 1;
  extvector = 0;
}

int FixHlpmSum::setmask()
{
  return END_OF_STEP;
}

void FixHlpmSum::init()
{
  ivar = input->variable->find(name.c_str());
  if (ivar < 0) error->all(FLERR, "fix hlpm/sum: no variable named {}", name);
  if (!input->variable->equalstyle(ivar)) error->all(FLERR, "fix hlpm/sum: variable {} is not equal-style", name);
}

void FixHlpmSum::setup(int)
{
  if (!started) add();  // the first run's set-up: step 0's value
}

void FixHlpmSum::end_of_step()
{
  add();
}

double FixHlpmSum::compute_vector(int n)
{
  return n == 0 ? sum : first;
}

void FixHlpmSum::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  double list[4] = {sum, first, (double) started, (double) last};
  HLPM::write_fix_record(fp, STYLE, list, 4);
}

void FixHlpmSum::restart(char *buf)
{
  double list[4];
  HLPM::read_fix_record(lmp, STYLE, buf, list, 4);
  sum = list[0];
  first = list[1];
  started = (int) list[2];
  last = (bigint) list[3];
}

void FixHlpmSum::add()
{
  if (update->ntimestep == last) return;  // a set-up of a later run at the same step
  ivar = input->variable->find(name.c_str());  // (a variable may be redefined between runs)
  if (ivar < 0) error->all(FLERR, "fix hlpm/sum: no variable named {}", name);
  double v = input->variable->compute_equal(ivar);
  if (!started) first = v;
  started = 1;
  sum += v;
  last = update->ntimestep;
}

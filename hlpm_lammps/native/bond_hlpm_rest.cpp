// The base of the bond styles that take keyword rest d_X d_Y d_Z (bond_hlpm_rest.h).

#include "bond_hlpm_rest.h"

#include "hlpm_common.h"

#include "atom.h"
#include "error.h"

#include <cstring>

using namespace LAMMPS_NS;

void BondHlpmRest::settings(int narg, char **arg)
{
  names.clear();
  if (narg == 0) return;
  if (narg != 4 || std::strcmp(arg[0], "rest") != 0)
    error->all(FLERR, "Illegal {} command: {} [rest d_X d_Y d_Z]", style, style);
  for (int d = 1; d < 4; d++) {
    if (std::strncmp(arg[d], "d_", 2) != 0 || !arg[d][2])
      error->all(FLERR, "{} rest: {} is no per-atom property d_name", style, arg[d]);
    names.emplace_back(arg[d] + 2);
  }
}

void BondHlpmRest::init_style()
{
  for (size_t d = 0; d < names.size(); d++) {
    int flag, cols;
    index[d] = atom->find_custom(names[d].c_str(), flag, cols);
    if (index[d] < 0 || flag != 1 || cols != 0)
      error->all(FLERR, "{} rest needs fix property/atom d_{} (ghost yes)", style, names[d]);
  }
}

void BondHlpmRest::sites()
{
  if (!sited()) return;
  for (int d = 0; d < 3; d++) site[d] = atom->dvector[index[d]];
}

// rank 0's: the count, then each name (its length with the terminating zero, its bytes)
void BondHlpmRest::write_restart_settings(FILE *fp)
{
  int n = (int) names.size();
  std::fwrite(&n, sizeof(int), 1, fp);
  for (const auto &name : names) {
    int len = (int) name.size() + 1;
    std::fwrite(&len, sizeof(int), 1, fp);
    std::fwrite(name.c_str(), sizeof(char), len, fp);
  }
}

void BondHlpmRest::read_restart_settings(FILE *fp)
{
  int n = 0;
  HLPM::read_shared(lmp, fp, &n, 1);
  if (n != 0 && n != 3) error->all(FLERR, "{}: a restart record with {} rest properties", style, n);
  names.clear();
  for (int d = 0; d < n; d++) {
    int len = 0;
    HLPM::read_shared(lmp, fp, &len, 1);
    if (len < 2 || len > 256) error->all(FLERR, "{}: a rest property name of {} bytes in the restart", style, len);
    std::vector<char> name(len);
    HLPM::read_shared(lmp, fp, name.data(), len);
    name[len - 1] = '\0';
    names.emplace_back(name.data());
  }
}

// Bond's own (per-atom energy and virial) and the properties' names
double BondHlpmRest::memory_usage()
{
  double bytes = Bond::memory_usage();
  for (const auto &name : names) bytes += (double) name.capacity();
  return bytes;
}

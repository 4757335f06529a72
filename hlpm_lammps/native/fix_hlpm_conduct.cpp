// fix hlpm/conduct: thermal conduction along the bonds (fix_hlpm_conduct.h).

#include "fix_hlpm_conduct.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "hlpm_common.h"
#include "memory.h"
#include "neighbor.h"
#include "update.h"

#include <algorithm>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
constexpr const char *STYLE = "fix hlpm/conduct";
}

FixHlpmConduct::FixHlpmConduct(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
  if (narg < 7)
    error->all(FLERR, "Illegal fix hlpm/conduct command: fix ID group hlpm/conduct Nevery dt mC|d_mC G1 [G2 ...] "
               "[source Q|d_Q] [convection hA|d_hA T_gas] [scale N t1 f1 ... tN fN]");
  nevery = HLPM::integer(lmp, STYLE, "Nevery", arg[3]);
  dt = HLPM::number(lmp, STYLE, "dt", arg[4]);
  mC = 0.0;
  value(arg[5], "mC", mC, mC_name);
  source = hA = gas = 0.0;
  for (int k = 6; k < narg; k++) {
    if (std::strcmp(arg[k], "source") == 0 && k + 1 < narg) {
      value(arg[++k], "source Q", source, source_name);
      continue;
    }
    if (std::strcmp(arg[k], "convection") == 0 && k + 2 < narg) {
      value(arg[++k], "convection hA", hA, hA_name);
      gas = HLPM::number(lmp, STYLE, "convection T_gas", arg[++k]);
      continue;
    }
    if (std::strcmp(arg[k], "scale") == 0 && k + 1 < narg) {
      int n = HLPM::integer(lmp, STYLE, "scale N", arg[++k]);
      if (n < 1 || k + 2 * n >= narg) error->all(FLERR, "fix hlpm/conduct: scale N t1 f1 ... tN fN");
      for (int p = 0; p < n; p++) {
        scale_t.push_back(HLPM::number(lmp, STYLE, "scale t", arg[++k]));
        scale_f.push_back(HLPM::number(lmp, STYLE, "scale f", arg[++k]));
        if (p && scale_t[p] <= scale_t[p - 1]) error->all(FLERR, "fix hlpm/conduct: scale times must increase");
      }
      continue;
    }
    G.push_back(HLPM::number(lmp, STYLE, "conductance G", arg[k]));
  }
  if (nevery <= 0 || dt <= 0.0 || (mC_name.empty() && mC <= 0.0))
    error->all(FLERR, "fix hlpm/conduct: Nevery, dt and mC must be > 0");
  if ((int) G.size() != atom->nbondtypes)
    error->all(FLERR, "fix hlpm/conduct: one conductance per bond type ({} given, {} types)", G.size(), atom->nbondtypes);
  comm_forward = 1;
  comm_reverse = 1;
}

FixHlpmConduct::~FixHlpmConduct()
{
  memory->destroy(heat);
}

int FixHlpmConduct::setmask()
{
  return INITIAL_INTEGRATE;
}

void FixHlpmConduct::initial_integrate(int)
{
  if ((update->ntimestep - 1) % nevery) return;  // ntimestep: the step now begun
  T = HLPM::double_property(atom, error, "T", STYLE);
  if (atom->nmax > nmax) {
    nmax = atom->nmax;
    memory->destroy(heat);
    memory->create(heat, nmax, "hlpm/conduct:heat");
  }
  comm->forward_comm(this);  // the ghosts' temperatures
  int nall = atom->nlocal + atom->nghost;
  for (int i = 0; i < nall; i++) heat[i] = 0.0;
  int **bl = neighbor->bondlist;
  for (int n = 0; n < neighbor->nbondlist; n++) {
    int i = bl[n][0], j = bl[n][1], t = bl[n][2];
    if (t <= 0) continue;
    double q = G[t - 1] * (T[j] - T[i]);
    heat[i] += q;
    heat[j] -= q;
  }
  if (force->newton_bond) comm->reverse_comm(this);  // the ghosts' shares to their owners
  int *mask = atom->mask;
  double *Q = per_atom(source_name), *H = per_atom(hA_name), *M = per_atom(mC_name);
  double factor = source_factor(((update->ntimestep - 1) / nevery) * dt);
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    double q = factor * (Q ? Q[i] : source), h = H ? H[i] : hA, c = M ? M[i] : mC;
    if (c <= 0.0) error->one(FLERR, "fix hlpm/conduct: heat capacity d_{} <= 0 on atom {}", mC_name, atom->tag[i]);
    T[i] += dt * (heat[i] + q + h * (gas - T[i])) / c;
  }
  comm->forward_comm(this);  // the ghosts follow (bond_style hlpm/thermal reads them)
}

int FixHlpmConduct::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  for (int i = 0; i < n; i++) buf[i] = T[list[i]];
  return n;
}

void FixHlpmConduct::unpack_forward_comm(int n, int first, double *buf)
{
  for (int i = 0; i < n; i++) T[first + i] = buf[i];
}

int FixHlpmConduct::pack_reverse_comm(int n, int first, double *buf)
{
  for (int i = 0; i < n; i++) buf[i] = heat[first + i];
  return n;
}

void FixHlpmConduct::unpack_reverse_comm(int n, int *list, double *buf)
{
  for (int i = 0; i < n; i++) heat[list[i]] += buf[i];
}

double FixHlpmConduct::memory_usage()
{
  return (double) nmax * sizeof(double);  // heat
}

// the sources' factor at heating time t (the start of this heat step): linear between the
// table's points, constant beyond them, 1 without a table
double FixHlpmConduct::source_factor(double t) const
{
  int n = (int) scale_t.size();
  if (!n) return 1.0;
  if (t <= scale_t[0]) return scale_f[0];
  if (t >= scale_t[n - 1]) return scale_f[n - 1];
  int p = (int) (std::upper_bound(scale_t.begin(), scale_t.end(), t) - scale_t.begin());
  double w = (t - scale_t[p - 1]) / (scale_t[p] - scale_t[p - 1]);
  return scale_f[p - 1] + w * (scale_f[p] - scale_f[p - 1]);
}

// a number, or a per-atom property d_name in its place
void FixHlpmConduct::value(const char *arg, const char *what, double &number, std::string &name)
{
  if (std::strncmp(arg, "d_", 2) == 0 && arg[2]) name = arg + 2;
  else number = HLPM::number(lmp, STYLE, what, arg);
}

double *FixHlpmConduct::per_atom(const std::string &name)
{
  return name.empty() ? nullptr : HLPM::double_property(atom, error, name, STYLE);
}

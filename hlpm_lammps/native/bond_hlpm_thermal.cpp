// bond_style hlpm/thermal: a harmonic bond whose rest length follows its temperature
// (bond_hlpm_thermal.h).

#include "bond_hlpm_thermal.h"

#include "atom.h"
#include "error.h"
#include "force.h"
#include "hlpm_common.h"
#include "memory.h"
#include "neighbor.h"

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

namespace {
constexpr const char *STYLE = "bond_style hlpm/thermal";
constexpr int MAX_POINTS = 100000;  // a soften table's largest point count a restart may hold
}

BondHlpmThermal::~BondHlpmThermal()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(k);
    memory->destroy(r0);
    memory->destroy(alpha);
    memory->destroy(tref);
  }
}

void BondHlpmThermal::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  double *T = temperatures();
  sites();
  double **x = atom->x, **f = atom->f;
  int **bl = neighbor->bondlist;
  int nlocal = atom->nlocal, newton = force->newton_bond;
  for (int n = 0; n < neighbor->nbondlist; n++) {
    int i1 = bl[n][0], i2 = bl[n][1], t = bl[n][2];
    double dx = x[i1][0] - x[i2][0], dy = x[i1][1] - x[i2][1], dz = x[i1][2] - x[i2][2];
    double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    double dr = r - rest_length(t, i1, i2, T[i1], T[i2]);
    double rk = stiffness(t, T[i1], T[i2]) * dr;
    double fbond = r > 0.0 ? -2.0 * rk / r : 0.0;
    double ebond = eflag ? rk * dr : 0.0;
    if (newton || i1 < nlocal) {
      f[i1][0] += dx * fbond;
      f[i1][1] += dy * fbond;
      f[i1][2] += dz * fbond;
    }
    if (newton || i2 < nlocal) {
      f[i2][0] -= dx * fbond;
      f[i2][1] -= dy * fbond;
      f[i2][2] -= dz * fbond;
    }
    if (evflag) ev_tally(i1, i2, nlocal, newton, ebond, fbond, dx, dy, dz);
  }
}

void BondHlpmThermal::coeff(int narg, char **arg)
{
  const char *usage = "bond_coeff for hlpm/thermal: type K r0 alpha T_ref [soften N T1 f1 ... TN fN]";
  if (narg != 5 && !(narg >= 9 && std::strcmp(arg[5], "soften") == 0)) error->all(FLERR, usage);
  std::vector<double> Ts, fs;
  if (narg > 5) {
    int npt = HLPM::integer(lmp, STYLE, "soften N", arg[6]);
    if (npt < 1 || narg != 7 + 2 * npt) error->all(FLERR, usage);
    for (int m = 0; m < npt; m++) {
      Ts.push_back(HLPM::number(lmp, STYLE, "soften T", arg[7 + 2 * m]));
      fs.push_back(HLPM::number(lmp, STYLE, "soften f", arg[8 + 2 * m]));
      if (fs.back() < 0.0) error->all(FLERR, "bond_coeff for hlpm/thermal: soften factors must be >= 0");
      if (m > 0 && !(Ts[m] > Ts[m - 1])) error->all(FLERR, "bond_coeff for hlpm/thermal: soften temperatures must increase");
    }
  }
  double k_one = HLPM::number(lmp, STYLE, "K", arg[1]);
  double r0_one = HLPM::number(lmp, STYLE, "r0", arg[2]);
  double alpha_one = HLPM::number(lmp, STYLE, "alpha", arg[3]);
  double tref_one = HLPM::number(lmp, STYLE, "T_ref", arg[4]);
  if (!allocated) allocate();
  int lo, hi;
  utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, lo, hi, error);
  for (int t = lo; t <= hi; t++) {
    k[t] = k_one;
    r0[t] = r0_one;
    alpha[t] = alpha_one;
    tref[t] = tref_one;
    softT[t] = Ts;
    softf[t] = fs;
    setflag[t] = 1;
  }
}

double BondHlpmThermal::equilibrium_distance(int t)
{
  return r0[t];
}

// a header (tag, type count), the coefficients, then per type the table's point count (int) and
// its T_k and f_k, then the keyword rest's names
void BondHlpmThermal::write_restart(FILE *fp)
{
  int n = atom->nbondtypes;
  HLPM::write_style_header(fp, STYLE, n);
  for (double *v : {k, r0, alpha, tref}) std::fwrite(&v[1], sizeof(double), n, fp);
  for (int t = 1; t <= n; t++) {
    int npt = (int) softT[t].size();
    std::fwrite(&npt, sizeof(int), 1, fp);
    std::fwrite(softT[t].data(), sizeof(double), npt, fp);
    std::fwrite(softf[t].data(), sizeof(double), npt, fp);
  }
  write_restart_settings(fp);
}

void BondHlpmThermal::read_restart(FILE *fp)
{
  int n = atom->nbondtypes;
  HLPM::read_style_header(lmp, fp, STYLE, n);
  allocate();
  for (double *v : {k, r0, alpha, tref}) HLPM::read_shared(lmp, fp, &v[1], n);
  for (int t = 1; t <= n; t++) {
    int npt = 0;
    HLPM::read_shared(lmp, fp, &npt, 1);
    if (npt < 0 || npt > MAX_POINTS) error->all(FLERR, "{}: a damaged restart file (a soften table of {} points)", STYLE, npt);
    softT[t].resize(npt);
    softf[t].resize(npt);
    HLPM::read_shared(lmp, fp, softT[t].data(), npt);
    HLPM::read_shared(lmp, fp, softf[t].data(), npt);
    setflag[t] = 1;
  }
  read_restart_settings(fp);
}

double BondHlpmThermal::single(int t, double rsq, int i, int j, double &fforce)
{
  double *T = temperatures();
  sites();
  double r = std::sqrt(rsq);
  double dr = r - rest_length(t, i, j, T[i], T[j]);
  double rk = stiffness(t, T[i], T[j]) * dr;
  fforce = r > 0.0 ? -2.0 * rk / r : 0.0;
  return rk * dr;
}

// Bond's own (per-atom energy and virial) plus the per-type coefficients and tables
double BondHlpmThermal::memory_usage()
{
  double bytes = BondHlpmRest::memory_usage();
  int n = atom->nbondtypes + 1;
  bytes += (double) n * (4 * sizeof(double) + sizeof(int));
  for (size_t t = 0; t < softT.size(); t++) bytes += (double) (softT[t].capacity() + softf[t].capacity()) * sizeof(double);
  return bytes;
}

double BondHlpmThermal::soften(int t, double Tbar) const
{
  const std::vector<double> &Ts = softT[t], &fs = softf[t];
  if (Ts.empty()) return 1.0;
  if (Tbar <= Ts.front()) return fs.front();
  if (Tbar >= Ts.back()) return fs.back();
  size_t m = std::upper_bound(Ts.begin(), Ts.end(), Tbar) - Ts.begin();  // Ts[m-1] <= Tbar < Ts[m]
  double w = (Tbar - Ts[m - 1]) / (Ts[m] - Ts[m - 1]);
  return fs[m - 1] + w * (fs[m] - fs[m - 1]);
}

void BondHlpmThermal::allocate()
{
  if (allocated) {  // (read_restart after coeff: the arrays again, fresh)
    memory->destroy(setflag);
    memory->destroy(k);
    memory->destroy(r0);
    memory->destroy(alpha);
    memory->destroy(tref);
  }
  allocated = 1;
  int n = atom->nbondtypes + 1;
  memory->create(k, n, "hlpm/thermal:k");
  memory->create(r0, n, "hlpm/thermal:r0");
  memory->create(alpha, n, "hlpm/thermal:alpha");
  memory->create(tref, n, "hlpm/thermal:tref");
  memory->create(setflag, n, "hlpm/thermal:setflag");
  for (int t = 0; t < n; t++) setflag[t] = 0;
  softT.assign(n, std::vector<double>());
  softf.assign(n, std::vector<double>());
}

double *BondHlpmThermal::temperatures()
{
  return HLPM::double_property(atom, error, "T", STYLE);
}

// bond_style hlpm/softening: a cohesive bond with linear softening and a per-bond history
// (bond_hlpm_softening.h); the history is fix hlpm/damage's.

#include "bond_hlpm_softening.h"

#include "fix_hlpm_damage.h"
#include "hlpm_common.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

namespace {
constexpr const char *STYLE = "bond_style hlpm/softening";
}

BondHlpmSoftening::BondHlpmSoftening(LAMMPS *lmp) : Bond(lmp)
{
  single_extra = 1;  // svector[0] = h
  svector = new double[1];
}

BondHlpmSoftening::~BondHlpmSoftening()
{
  delete[] svector;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(k);
    memory->destroy(r0);
    memory->destroy(d0);
    memory->destroy(df);
  }
}

void BondHlpmSoftening::init_style()
{
  if (!force->newton_bond) error->all(FLERR, "bond_style hlpm/softening needs newton_bond on (the history lives on the bond's owner)");
  if (!comm->ghost_velocity)
    error->all(FLERR, "bond_style hlpm/softening needs comm_modify vel yes (the dissipated half kick reads the ghosts' velocities)");
  auto fixes = modify->get_fix_by_style("^hlpm/damage$");
  if (fixes.size() != 1)
    error->all(FLERR, "bond_style hlpm/softening needs exactly one fix hlpm/damage (the bonds' history), not {}", fixes.size());
  damage = dynamic_cast<FixHlpmDamage *>(fixes[0]);
}

double BondHlpmSoftening::law(int t, double r, double h, double &fbond) const
{
  double dr = r - r0[t];
  if (dr <= 0.0) {  // compression: bond_style harmonic's arithmetic, undamaged whatever h
    double rk = k[t] * dr;
    fbond = r > 0.0 ? -2.0 * rk / r : 0.0;
    return rk * dr;
  }
  double s = secant(t, h);
  fbond = -s * dr / r;
  return 0.5 * s * dr * dr;
}

int BondHlpmSoftening::slot(int i, tagint partner, int t) const
{
  for (int m = 0; m < atom->num_bond[i]; m++)
    if (atom->bond_atom[i][m] == partner && atom->bond_type[i][m] == t) return m;
  return -1;
}

void BondHlpmSoftening::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  double **x = atom->x, **v = atom->v, **f = atom->f;
  double **hist = damage->hist;  // (re-read at each pass: a grown array is a new one)
  tagint *tag = atom->tag;
  int **bondlist = neighbor->bondlist;
  int nbondlist = neighbor->nbondlist, nlocal = atom->nlocal, newton = force->newton_bond;
  double half_dt = 0.5 * update->dt;
  double dissipated = 0.0;
  bigint ndamaged = 0;

  for (int n = 0; n < nbondlist; n++) {
    int i1 = bondlist[n][0], i2 = bondlist[n][1], t = bondlist[n][2];
    int m = slot(i1, tag[i2], t);  // (newton_bond on: i1 is the local atom that stores the bond)
    if (m < 0)
      error->one(FLERR, "bond_style hlpm/softening: the bond {}-{} of type {} is in no bond slot of atom {}", tag[i1],
                 tag[i2], t, tag[i1]);
    double del[3];
    for (int d = 0; d < 3; d++) del[d] = x[i1][d] - x[i2][d];
    double r = std::sqrt(del[0] * del[0] + del[1] * del[1] + del[2] * del[2]);
    double dr = r - r0[t];
    double h = hist[i1][m];
    double fbond;
    double ebond = law(t, r, h, fbond);
    if (dr > h && dr > d0[t]) {  // damage grows: the new secant applies; what the old one held more is dissipated
      double e_old = ebond, f_old = fbond;
      h = hist[i1][m] = dr;
      ebond = law(t, r, h, fbond);
      double dot = 0.0;
      for (int d = 0; d < 3; d++) dot += del[d] * (v[i1][d] - v[i2][d]);
      dissipated += (e_old - ebond) + half_dt * (f_old - fbond) * dot;
    }
    if (h > d0[t]) ndamaged++;

    if (newton || i1 < nlocal)
      for (int d = 0; d < 3; d++) f[i1][d] += del[d] * fbond;
    if (newton || i2 < nlocal)
      for (int d = 0; d < 3; d++) f[i2][d] -= del[d] * fbond;
    if (evflag) ev_tally(i1, i2, nlocal, newton, eflag ? ebond : 0.0, fbond, del[0], del[1], del[2]);
  }
  damage->tally(dissipated, ndamaged);
}

void BondHlpmSoftening::coeff(int narg, char **arg)
{
  if (narg != 5) error->all(FLERR, "bond_coeff for hlpm/softening: type K r0 d0 df");
  double k_one = HLPM::number(lmp, STYLE, "K", arg[1]);
  double r0_one = HLPM::number(lmp, STYLE, "r0", arg[2]);
  double d0_one = HLPM::number(lmp, STYLE, "d0", arg[3]);
  double df_one = HLPM::number(lmp, STYLE, "df", arg[4]);
  if (k_one <= 0.0 || r0_one <= 0.0) error->all(FLERR, "bond_style hlpm/softening: K and r0 must be > 0");
  if (!(d0_one > 0.0 && d0_one < df_one)) error->all(FLERR, "bond_style hlpm/softening: needs 0 < d0 < df");
  if (!allocated) allocate();
  int lo, hi;
  utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, lo, hi, error);
  for (int t = lo; t <= hi; t++) {
    k[t] = k_one;
    r0[t] = r0_one;
    d0[t] = d0_one;
    df[t] = df_one;
    setflag[t] = 1;
  }
}

double BondHlpmSoftening::equilibrium_distance(int t)
{
  return r0[t];
}

void BondHlpmSoftening::write_restart(FILE *fp)
{
  int n = atom->nbondtypes;
  HLPM::write_style_header(fp, STYLE, n);
  for (double *v : {k, r0, d0, df}) std::fwrite(&v[1], sizeof(double), n, fp);
}

void BondHlpmSoftening::read_restart(FILE *fp)
{
  int n = atom->nbondtypes;
  HLPM::read_style_header(lmp, fp, STYLE, n);
  allocate();
  for (double *v : {k, r0, d0, df}) HLPM::read_shared(lmp, fp, &v[1], n);
  for (int t = 1; t <= n; t++) setflag[t] = 1;
}

void BondHlpmSoftening::write_data(FILE *fp)
{
  for (int t = 1; t <= atom->nbondtypes; t++)
    std::fprintf(fp, "%d %.17g %.17g %.17g %.17g\n", t, k[t], r0[t], d0[t], df[t]);
}

// the law at the bond's current history, unchanged; a pair that stores no such bond (bond_write
// passes atom types) gets the undamaged law
double BondHlpmSoftening::single(int t, double rsq, int i, int j, double &fforce)
{
  double h = 0.0;
  bool alive = false;  // (single() may be called between runs, after an unfix)
  for (int n = 0; n < modify->nfix && !alive; n++) alive = modify->fix[n] == damage;
  int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  if (alive && i >= 0 && j >= 0 && i < nall && j < nall) {
    int m = i < nlocal ? slot(i, atom->tag[j], t) : -1;
    if (m >= 0) h = damage->hist[i][m];
    else if (j < nlocal && (m = slot(j, atom->tag[i], t)) >= 0) h = damage->hist[j][m];
  }
  svector[0] = h;
  return law(t, std::sqrt(rsq), h, fforce);
}

void *BondHlpmSoftening::extract(const char *str, int &dim)
{
  dim = 1;
  if (std::strcmp(str, "k") == 0) return (void *) k;
  if (std::strcmp(str, "r0") == 0) return (void *) r0;
  return nullptr;
}

// Bond's own (per-atom energy and virial) and the per-type coefficients
double BondHlpmSoftening::memory_usage()
{
  return Bond::memory_usage() + (double) (atom->nbondtypes + 1) * (4 * sizeof(double) + sizeof(int));
}

void BondHlpmSoftening::allocate()
{
  if (allocated) {  // (read_restart after coeff: the arrays again, fresh)
    memory->destroy(setflag);
    memory->destroy(k);
    memory->destroy(r0);
    memory->destroy(d0);
    memory->destroy(df);
  }
  allocated = 1;
  int n = atom->nbondtypes + 1;
  memory->create(k, n, "hlpm/softening:k");
  memory->create(r0, n, "hlpm/softening:r0");
  memory->create(d0, n, "hlpm/softening:d0");
  memory->create(df, n, "hlpm/softening:df");
  memory->create(setflag, n, "hlpm/softening:setflag");
  for (int t = 0; t < n; t++) setflag[t] = 0;
}

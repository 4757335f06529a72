// bond_style hlpm/harmonic: bond_style harmonic with fix hlpm/break's stretch check in its force
// pass (bond_hlpm_harmonic.h).

#include "bond_hlpm_harmonic.h"

#include "fix_hlpm_break.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neighbor.h"
#include "update.h"

#include <cstring>
#include <limits>

using namespace LAMMPS_NS;
using HLPM::Candidate;

namespace {
constexpr const char *STYLE = "bond_style hlpm/harmonic";
}

BondHlpmHarmonic::~BondHlpmHarmonic()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(k);
    memory->destroy(r0);
  }
}

void BondHlpmHarmonic::arm(FixHlpmBreak *fix, int type, double cutsq)
{
  if (step != update->ntimestep) armed.clear();
  step = update->ntimestep;
  for (const auto &a : armed)
    if (a.type == type) error->all(FLERR, "bond_style hlpm/harmonic: two fix hlpm/break on bond type {}", type);
  armed.push_back({fix, type, cutsq});
}

void BondHlpmHarmonic::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  sites();
  if (atom->x != paged[0] || neighbor->bondlist != paged[1] || neighbor->anglelist != paged[2]) pages();
  bool check = !armed.empty() && step == update->ntimestep;
  if (!check) {
    armed.clear();
    if (domain->dimension == 2) eval<2, false>(eflag);
    else eval<3, false>(eflag);
    return;
  }
  cut.assign(atom->nbondtypes + 1, std::numeric_limits<double>::infinity());
  for (const auto &a : armed) cut[a.type] = a.cutsq;
  cands.clear();
  if (domain->dimension == 2) eval<2, true>(eflag);
  else eval<3, true>(eflag);
  for (const auto &a : armed)
    if (a.fix) a.fix->fused_check(cands);  // (none: a set-up's pass, FixHlpmBreak::setup_pre_force)
  armed.clear();
  HLPM::drop_gone(neighbor, cands);
  double *f = atom->f[0];
  const double *x = atom->x[0];
  int nlocal = atom->nlocal, newton = force->newton_bond;
  for (const auto &c : cands) {
    if (c.gone) continue;
    double del[3];
    for (int d = 0; d < 3; d++) del[d] = x[3 * c.b[0] + d] - x[3 * c.b[1] + d];
    if (domain->dimension == 2) one<2>(c.b[0], c.b[1], c.b[2], c.rsq, del, f, nlocal, newton, eflag);
    else one<3>(c.b[0], c.b[1], c.b[2], c.rsq, del, f, nlocal, newton, eflag);
  }
}

template <int DIM, bool CHECK> void BondHlpmHarmonic::eval(int eflag)
{
  const double *__restrict x = atom->x[0];  // contiguous n x 3 (memory->create), as the bond list
  double *__restrict f = atom->f[0];
  int nb = neighbor->nbondlist, nlocal = atom->nlocal, newton = force->newton_bond;
  const int *bl = nb ? neighbor->bondlist[0] : nullptr;
  for (int n = 0; n < nb; n++) {
    int i1 = bl[3 * n], i2 = bl[3 * n + 1], t = bl[3 * n + 2];
    double del[3] = {0.0, 0.0, 0.0};
    for (int d = 0; d < DIM; d++) del[d] = x[3 * i1 + d] - x[3 * i2 + d];
    double rsq = del[0] * del[0] + del[1] * del[1];
    if (DIM == 3) rsq += del[2] * del[2];
    if (CHECK) {
      double s = sited() ? rsq * stretch_scale(i1, i2, t) : rsq;
      if (s > cut[t]) {
        cands.push_back({n, {i1, i2, t}, rsq, s, false});
        continue;
      }
    }
    one<DIM>(i1, i2, t, rsq, del, f, nlocal, newton, eflag);
  }
}

// one bond's force (and energy and virial)
template <int DIM>
void BondHlpmHarmonic::one(int i1, int i2, int t, double rsq, const double *del, double *f, int nlocal, int newton, int eflag)
{
  double fbond;
  double ebond = law(t, rsq, rest(i1, i2, t), fbond);
  if (newton || i1 < nlocal)
    for (int d = 0; d < DIM; d++) f[3 * i1 + d] += del[d] * fbond;
  if (newton || i2 < nlocal)
    for (int d = 0; d < DIM; d++) f[3 * i2 + d] -= del[d] * fbond;
  if (evflag) ev_tally(i1, i2, nlocal, newton, eflag ? ebond : 0.0, fbond, del[0], del[1], del[2]);
}

void BondHlpmHarmonic::coeff(int narg, char **arg)
{
  if (narg != 3) error->all(FLERR, "bond_coeff for hlpm/harmonic: type K r0");
  double k_one = HLPM::number(lmp, STYLE, "K", arg[1]);
  double r0_one = HLPM::number(lmp, STYLE, "r0", arg[2]);
  if (!allocated) allocate();
  int lo, hi;
  utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, lo, hi, error);
  for (int t = lo; t <= hi; t++) {
    k[t] = k_one;
    r0[t] = r0_one;
    setflag[t] = 1;
  }
}

double BondHlpmHarmonic::equilibrium_distance(int t)
{
  return r0[t];
}

void BondHlpmHarmonic::write_restart(FILE *fp)
{
  int n = atom->nbondtypes;
  HLPM::write_style_header(fp, STYLE, n);
  for (double *v : {k, r0}) std::fwrite(&v[1], sizeof(double), n, fp);
  write_restart_settings(fp);
}

void BondHlpmHarmonic::read_restart(FILE *fp)
{
  int n = atom->nbondtypes;
  HLPM::read_style_header(lmp, fp, STYLE, n);
  allocate();
  for (double *v : {k, r0}) HLPM::read_shared(lmp, fp, &v[1], n);
  for (int t = 1; t <= n; t++) setflag[t] = 1;
  read_restart_settings(fp);
}

void BondHlpmHarmonic::write_data(FILE *fp)
{
  for (int t = 1; t <= atom->nbondtypes; t++) std::fprintf(fp, "%d %.17g %.17g\n", t, k[t], r0[t]);
}

double BondHlpmHarmonic::single(int t, double rsq, int i1, int i2, double &fforce)
{
  sites();
  return law(t, rsq, rest(i1, i2, t), fforce);
}

void *BondHlpmHarmonic::extract(const char *str, int &dim)
{
  dim = 1;
  if (std::strcmp(str, "k") == 0) return (void *) k;
  if (std::strcmp(str, "r0") == 0) return (void *) r0;
  return nullptr;
}

// Bond's own (per-atom energy and virial), the per-type coefficients and this check's candidates
double BondHlpmHarmonic::memory_usage()
{
  double bytes = BondHlpmRest::memory_usage() + (double) (atom->nbondtypes + 1) * (2 * sizeof(double) + sizeof(int));
  return bytes + (double) cut.capacity() * sizeof(double) + (double) cands.capacity() * sizeof(Candidate);
}

// huge pages for the arrays of every step's passes (a grown array is a new one: again then)
void BondHlpmHarmonic::pages()
{
  size_t n = atom->nmax, nl = atom->nlocal;
  for (double **a : {atom->x, atom->v, atom->f})
    if (a) HLPM::huge_pages(a[0], 3 * n * sizeof(double));
  HLPM::huge_pages(neighbor->get_xhold() ? neighbor->get_xhold()[0] : nullptr, 3 * nl * sizeof(double));
  HLPM::huge_pages(atom->type, n * sizeof(int));
  HLPM::huge_pages(atom->mask, n * sizeof(int));
  if (neighbor->nbondlist) HLPM::huge_pages(neighbor->bondlist[0], 3 * (size_t) neighbor->nbondlist * sizeof(int));
  if (neighbor->nanglelist) HLPM::huge_pages(neighbor->anglelist[0], 4 * (size_t) neighbor->nanglelist * sizeof(int));
  paged[0] = atom->x;
  paged[1] = neighbor->bondlist;
  paged[2] = neighbor->anglelist;
}

void BondHlpmHarmonic::allocate()
{
  if (allocated) {  // (read_restart after coeff: the arrays again, fresh)
    memory->destroy(setflag);
    memory->destroy(k);
    memory->destroy(r0);
  }
  allocated = 1;
  int n = atom->nbondtypes + 1;
  memory->create(k, n, "hlpm/harmonic:k");
  memory->create(r0, n, "hlpm/harmonic:r0");
  memory->create(setflag, n, "hlpm/harmonic:setflag");
  for (int t = 0; t < n; t++) setflag[t] = 0;
}

// angle_style hlpm/cosine: E = K (cos theta - cos theta0)^2 (angle_hlpm_cosine.h).

#include "angle_hlpm_cosine.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "hlpm_common.h"
#include "memory.h"
#include "neighbor.h"

#include <algorithm>
#include <cmath>

using namespace LAMMPS_NS;

namespace {
constexpr const char *STYLE = "angle_style hlpm/cosine";
constexpr int BLOCK = 16;  // angles per block of eval()
}

AngleHlpmCosine::~AngleHlpmCosine()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(k);
    memory->destroy(theta0);
    memory->destroy(c0);
  }
}

void AngleHlpmCosine::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  if (domain->dimension == 2) eval<2>(eflag);  // z is 0 throughout: its terms are exact zeros, skipped
  else eval<3>(eflag);
}

// In blocks of BLOCK angles: gather the arms, then the arithmetic over the block in loops the
// compiler vectorises (no scatter in them), then add the forces in the list's order.  Each
// angle's arithmetic is the same as one at a time; only the instructions that carry it change.
template <int DIM> void AngleHlpmCosine::eval(int eflag)
{
  const double *__restrict x = atom->x[0];  // contiguous n x 3 (memory->create), as the lists below
  double *__restrict f = atom->f[0];
  const int *al = neighbor->nanglelist ? neighbor->anglelist[0] : nullptr;
  int nal = neighbor->nanglelist, nlocal = atom->nlocal, newton = force->newton_bond;
  alignas(64) double d1[3][BLOCK], d2[3][BLOCK], f1[3][BLOCK], f3[3][BLOCK], kb[BLOCK], cb[BLOCK], eb[BLOCK];
  int centre = -1;
  double fc[3] = {0.0, 0.0, 0.0};
  for (int n0 = 0; n0 < nal; n0 += BLOCK) {
    int m = std::min(BLOCK, nal - n0);
    for (int j = 0; j < BLOCK; j++) {
      if (j < m) {
        const int *a = al + 4 * (n0 + j);
        for (int d = 0; d < DIM; d++) {
          d1[d][j] = x[3 * a[0] + d] - x[3 * a[1] + d];
          d2[d][j] = x[3 * a[2] + d] - x[3 * a[1] + d];
        }
        kb[j] = k[a[3]];
        cb[j] = c0[a[3]];
      } else {  // padding: a right angle without stiffness (no force, no NaN)
        for (int d = 0; d < DIM; d++) d1[d][j] = d2[d][j] = 0.0;
        d1[0][j] = d2[1][j] = 1.0;
        kb[j] = cb[j] = 0.0;
      }
    }
    for (int j = 0; j < BLOCK; j++) {
      double rsq1 = d1[0][j] * d1[0][j] + d1[1][j] * d1[1][j];
      double rsq2 = d2[0][j] * d2[0][j] + d2[1][j] * d2[1][j];
      double dot = d1[0][j] * d2[0][j] + d1[1][j] * d2[1][j];
      if (DIM == 3) {
        rsq1 += d1[2][j] * d1[2][j];
        rsq2 += d2[2][j] * d2[2][j];
        dot += d1[2][j] * d2[2][j];
      }
      double q = 1.0 / (rsq1 * rsq2), ir = std::sqrt(q);  // 1 / (r1 r2)
      double c = dot * ir;
      c = c < -1.0 ? -1.0 : c;
      c = c > 1.0 ? 1.0 : c;
      double dc = c - cb[j];
      double tk = kb[j] * dc;
      double a = 2.0 * tk;
      double a11 = a * c * q * rsq2, a12 = -a * ir, a22 = a * c * q * rsq1;  // a c / r1^2, -a / (r1 r2), a c / r2^2
      for (int d = 0; d < DIM; d++) {
        f1[d][j] = a11 * d1[d][j] + a12 * d2[d][j];
        f3[d][j] = a22 * d2[d][j] + a12 * d1[d][j];
      }
      eb[j] = tk * dc;
    }
    for (int j = 0; j < m; j++) {
      const int *a = al + 4 * (n0 + j);
      int i1 = a[0], i2 = a[1], i3 = a[2];
      if (i2 != centre) {
        if (centre >= 0)
          for (int d = 0; d < DIM; d++) f[3 * centre + d] += fc[d];
        centre = i2;
        fc[0] = fc[1] = fc[2] = 0.0;
      }
      if (newton || i1 < nlocal)
        for (int d = 0; d < DIM; d++) f[3 * i1 + d] += f1[d][j];
      if (newton || i2 < nlocal)
        for (int d = 0; d < DIM; d++) fc[d] -= f1[d][j] + f3[d][j];
      if (newton || i3 < nlocal)
        for (int d = 0; d < DIM; d++) f[3 * i3 + d] += f3[d][j];
      if (evflag) {
        double g1[3] = {0.0, 0.0, 0.0}, g3[3] = {0.0, 0.0, 0.0}, e1[3] = {0.0, 0.0, 0.0}, e2[3] = {0.0, 0.0, 0.0};
        for (int d = 0; d < DIM; d++) {
          g1[d] = f1[d][j];
          g3[d] = f3[d][j];
          e1[d] = d1[d][j];
          e2[d] = d2[d][j];
        }
        ev_tally(i1, i2, i3, nlocal, newton, eflag ? eb[j] : 0.0, g1, g3, e1[0], e1[1], e1[2], e2[0], e2[1], e2[2]);
      }
    }
  }
  if (centre >= 0)
    for (int d = 0; d < DIM; d++) f[3 * centre + d] += fc[d];
}

void AngleHlpmCosine::coeff(int narg, char **arg)
{
  if (narg != 3) error->all(FLERR, "angle_coeff for hlpm/cosine: type K theta0 (degrees)");
  double k_one = HLPM::number(lmp, STYLE, "K", arg[1]);
  double theta0_one = HLPM::number(lmp, STYLE, "theta0", arg[2]);
  if (!allocated) allocate();
  int lo, hi;
  utils::bounds(FLERR, arg[0], 1, atom->nangletypes, lo, hi, error);
  for (int t = lo; t <= hi; t++) {
    k[t] = k_one;
    theta0[t] = (M_PI / 180.0) * theta0_one;  // as LAMMPS converts (DEG2RAD * degrees)
    c0[t] = std::cos(theta0[t]);
    setflag[t] = 1;
  }
}

double AngleHlpmCosine::equilibrium_angle(int t)
{
  return theta0[t];
}

void AngleHlpmCosine::write_restart(FILE *fp)
{
  int n = atom->nangletypes;
  HLPM::write_style_header(fp, STYLE, n);
  for (double *v : {k, theta0}) std::fwrite(&v[1], sizeof(double), n, fp);
}

void AngleHlpmCosine::read_restart(FILE *fp)
{
  int n = atom->nangletypes;
  HLPM::read_style_header(lmp, fp, STYLE, n);
  allocate();
  for (double *v : {k, theta0}) HLPM::read_shared(lmp, fp, &v[1], n);
  for (int t = 1; t <= n; t++) {
    c0[t] = std::cos(theta0[t]);
    setflag[t] = 1;
  }
}

void AngleHlpmCosine::write_data(FILE *fp)
{
  for (int t = 1; t <= atom->nangletypes; t++) std::fprintf(fp, "%d %.17g %.17g\n", t, k[t], theta0[t] * 180.0 / M_PI);
}

double AngleHlpmCosine::single(int t, int i1, int i2, int i3)
{
  double **x = atom->x;
  double d1[3], d2[3];
  for (int d = 0; d < 3; d++) {
    d1[d] = x[i1][d] - x[i2][d];
    d2[d] = x[i3][d] - x[i2][d];
  }
  double rsq1 = d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2];
  double rsq2 = d2[0] * d2[0] + d2[1] * d2[1] + d2[2] * d2[2];
  double c = (d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2]) * std::sqrt(1.0 / (rsq1 * rsq2));
  c = std::max(-1.0, std::min(1.0, c));
  double dc = c - c0[t];
  return k[t] * dc * dc;
}

// Angle's own (per-atom energy and virial) plus the per-type coefficients
double AngleHlpmCosine::memory_usage()
{
  return Angle::memory_usage() + (double) (atom->nangletypes + 1) * (3 * sizeof(double) + sizeof(int));
}

void AngleHlpmCosine::allocate()
{
  if (allocated) {  // (read_restart after coeff: the arrays again, fresh)
    memory->destroy(setflag);
    memory->destroy(k);
    memory->destroy(theta0);
    memory->destroy(c0);
  }
  allocated = 1;
  int n = atom->nangletypes + 1;
  memory->create(k, n, "hlpm/cosine:k");
  memory->create(theta0, n, "hlpm/cosine:theta0");
  memory->create(c0, n, "hlpm/cosine:c0");
  memory->create(setflag, n, "hlpm/cosine:setflag");
  for (int t = 0; t < n; t++) setflag[t] = 0;
}

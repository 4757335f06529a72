// hlpm_lammps plugin: the topology edits of a bond or angle removal (hlpm_topology.h).

#include "hlpm_topology.h"

#include "angle.h"
#include "atom.h"
#include "error.h"
#include "fix_hlpm_damage.h"
#include "force.h"
#include "hlpm_common.h"
#include "modify.h"
#include "neighbor.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

using namespace LAMMPS_NS;
using namespace HLPM;

namespace {
constexpr double STEP = 1e-6;  // central-difference displacement, in arm lengths
}

void Topology::forget_bond(int i, tagint t, int btype)
{
  int *num = atom->num_bond;
  for (int m = 0; m < num[i]; m++) {
    if (atom->bond_atom[i][m] != t || atom->bond_type[i][m] != btype) continue;
    for (int k = m; k < num[i] - 1; k++) {
      atom->bond_atom[i][k] = atom->bond_atom[i][k + 1];
      atom->bond_type[i][k] = atom->bond_type[i][k + 1];
    }
    for (Fix *f : modify->get_fix_by_style("^hlpm/damage$"))  // the bonds' histories shift with their slots
      if (auto *damage = dynamic_cast<FixHlpmDamage *>(f)) damage->shift(i, m, num[i]);
    num[i]--;
    break;
  }
  int *ns = atom->nspecial[i];
  if (ns[1] != ns[0] || ns[2] != ns[0])
    error->one(FLERR, "fix hlpm/break needs special_bonds weights of 1 for 1-3 and 1-4 neighbours");
  tagint *s = atom->special[i];
  for (int m = 0; m < ns[0]; m++) {
    if (s[m] != t) continue;
    for (int k = m; k < ns[0] - 1; k++) s[k] = s[k + 1];
    ns[0]--;
    ns[1]--;
    ns[2]--;
    break;
  }
}

double Topology::forget_pairs(const std::vector<tagint> &mypairs, int btype, double **vel, double half_dt, double &counted)
{
  int nlocal = atom->nlocal;
  tagint *tag = atom->tag;
  std::vector<tagint> all = gather_pairs(lmp, mypairs, true);
  std::set<std::pair<tagint, tagint>> gone;
  for (size_t k = 0; k < all.size(); k += 2) gone.emplace(all[k], all[k + 1]);
  for (const auto &p : gone) {
    int i = atom->map(p.first), j = atom->map(p.second);
    if (i >= 0 && i < nlocal) forget_bond(i, p.second, btype);
    if (j >= 0 && j < nlocal) forget_bond(j, p.first, btype);
  }
  if (!atom->nangles || !force->angle) return 0.0;
  auto broken = [&](int a, int b) { return gone.count({std::min(tag[a], tag[b]), std::max(tag[a], tag[b])}) > 0; };
  return remove_angles_where(vel, half_dt, counted, [&](const int *a) { return broken(a[0], a[1]) || broken(a[1], a[2]); });
}

bool Topology::angle_outside(const int *a, double lo, double hi) const
{
  double **x = atom->x;
  double d1[3], d2[3];
  for (int k = 0; k < 3; k++) {
    d1[k] = x[a[0]][k] - x[a[1]][k];
    d2[k] = x[a[2]][k] - x[a[1]][k];
  }
  double r1 = std::sqrt(d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2]);
  double r2 = std::sqrt(d2[0] * d2[0] + d2[1] * d2[1] + d2[2] * d2[2]);
  double c = (d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2]) / (r1 * r2);
  double theta = std::acos(std::max(-1.0, std::min(1.0, c)));
  return theta < lo || theta > hi;
}

void Topology::forget_angle(int i, tagint t1, tagint t2, tagint t3)
{
  int *num = atom->num_angle;
  for (int m = 0; m < num[i]; m++) {
    if (atom->angle_atom1[i][m] != t1 || atom->angle_atom2[i][m] != t2 || atom->angle_atom3[i][m] != t3) continue;
    for (int k = m; k < num[i] - 1; k++) {
      atom->angle_type[i][k] = atom->angle_type[i][k + 1];
      atom->angle_atom1[i][k] = atom->angle_atom1[i][k + 1];
      atom->angle_atom2[i][k] = atom->angle_atom2[i][k + 1];
      atom->angle_atom3[i][k] = atom->angle_atom3[i][k + 1];
    }
    num[i]--;
    break;
  }
}

double Topology::remove_angles_where(double **vel, double half_dt, double &counted,
                                     const std::function<bool(const int *)> &hit)
{
  int **al = neighbor->anglelist;
  int nal = neighbor->nanglelist;
  int nlocal = atom->nlocal, newton = force->newton_bond;
  tagint *tag = atom->tag;
  double energy = 0.0;
  int kept = 0;  // the entries kept shift down in their order (HLPM::drop_gone's reason)
  for (int n = 0; n < nal; n++) {
    int a1 = al[n][0], a2 = al[n][1], a3 = al[n][2], type = al[n][3];
    if (!hit(al[n])) {
      if (kept != n)
        for (int k = 0; k < 4; k++) al[kept][k] = al[n][k];
      kept++;
      continue;
    }
    double w = newton ? 1.0 : ((a1 < nlocal) + (a2 < nlocal) + (a3 < nlocal)) / 3.0;
    energy += w * (force->angle->single(type, a1, a2, a3) + half_dt * angle_power(vel, type, a1, a2, a3));
    counted += w;
    for (int a : {a1, a2, a3})
      if (a < nlocal) forget_angle(a, tag[a1], tag[a2], tag[a3]);
  }
  neighbor->nanglelist = kept;
  return energy;
}

double Topology::angle_power(double **vel, int type, int a1, int a2, int a3)
{
  double **x = atom->x;
  double d1[3], d3[3], r1 = 0.0, r3 = 0.0, u1 = 0.0, u3 = 0.0;
  for (int k = 0; k < 3; k++) {
    d1[k] = vel[a1][k] - vel[a2][k];
    d3[k] = vel[a3][k] - vel[a2][k];
    r1 += (x[a1][k] - x[a2][k]) * (x[a1][k] - x[a2][k]);
    r3 += (x[a3][k] - x[a2][k]) * (x[a3][k] - x[a2][k]);
    u1 += d1[k] * d1[k];
    u3 += d3[k] * d3[k];
  }
  double speed = std::sqrt(std::max(u1, u3));
  if (speed == 0.0) return 0.0;
  double h = STEP * std::sqrt(std::min(r1, r3)) / speed;
  double x1[3], x3[3];
  for (int k = 0; k < 3; k++) {
    x1[k] = x[a1][k];
    x3[k] = x[a3][k];
  }
  double u[2];
  for (int s = 0; s < 2; s++) {
    double sign = s == 0 ? 1.0 : -1.0;
    for (int k = 0; k < 3; k++) {
      x[a1][k] = x1[k] + sign * h * d1[k];
      x[a3][k] = x3[k] + sign * h * d3[k];
    }
    u[s] = force->angle->single(type, a1, a2, a3);
  }
  for (int k = 0; k < 3; k++) {
    x[a1][k] = x1[k];
    x[a3][k] = x3[k];
  }
  return -(u[0] - u[1]) / (2.0 * h);
}

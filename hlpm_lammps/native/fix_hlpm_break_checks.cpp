// fix hlpm/break's whole-check removals (fix_hlpm_break.h): burning (with exposure), compression
// and the angle limits, each a pass over this rank's own bond or angle list at a check; the
// stretch check and the fix's protocol are in fix_hlpm_break.cpp.

#include "fix_hlpm_break.h"

#include "bond_hlpm_harmonic.h"

#include "atom.h"
#include "comm.h"
#include "force.h"
#include "neighbor.h"
#include "update.h"

#include <algorithm>

using namespace LAMMPS_NS;
using HLPM::Candidate;
using HLPM::distsq;

// burn: every bond of ours with a burning end out, its angles with it, its other ends exposed;
// returns whether any rank burnt one (then mine holds this rank's share, [3] the bonds burnt)
bool FixHlpmBreak::burn(double *mine)
{
  int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  for (int i = 0; i < nall; i++) burnt[i] = (Tb[i] > 0.0 && T[i] >= Tb[i]) ? 1 : 0;
  bool expose = !hA_name.empty();
  double before = mine[1];
  bool any = remove_bonds(
      mine, [&](const int *b) { return burnt[b[0]] || burnt[b[1]]; },
      [&] {
        if (!expose) return;
        for (int i = 0; i < nall; i++) best[i] = 0.0;  // 1: an exposed end
        hA = per_atom(hA_name);  // the ghosts' are current: only this fix changes d_hA, and it forward-comms them
      },
      [&](const int *b) {  // the fire reaches the end a burning atom that faced it leaves open
        if (!expose) return;
        int i1 = b[0], i2 = b[1];
        if (!burnt[i1] && burnt[i2] && hA[i2] > 0.0) best[i1] = 1.0;
        if (!burnt[i2] && burnt[i1] && hA[i1] > 0.0) best[i2] = 1.0;
      });
  if (!any) return false;
  mine[3] += mine[1] - before;
  if (expose) {
    commflag = 1;
    if (force->newton_bond) comm->reverse_comm(this);  // the exposed ghosts to their owners
    hA = per_atom(hA_name);
    double *hAx = per_atom(hAx_name);
    for (int i = 0; i < nlocal; i++)
      if (best[i] > 0.0) hA[i] = std::max(hA[i], hAx[i]);
    commflag = 4;
    comm->forward_comm(this);  // the ghosts' d_hA follow
  }
  return true;
}

// compress: every bond of ours shorter than Rmin out, all in this check; returns whether any
// rank crushed one (then mine holds this rank's share, [4] the bonds crushed); with bond_style
// hlpm/harmonic rest, r^2 (r0 / r_rest)^2 is measured against Rmin^2, as the stretch check does
bool FixHlpmBreak::crush(double *mine)
{
  double **x = atom->x;
  double before = mine[1];
  if (fused) fused->sites();
  auto measure = [&](const int *b) { return distsq(x, b[0], b[1]) * (fused ? fused->stretch_scale(b[0], b[1], btype) : 1.0); };
  if (!remove_bonds(mine, [&](const int *b) { return measure(b) < compsq; }, [] {}, [](const int *) {}))
    return false;
  mine[4] += mine[1] - before;
  return true;
}

// every bond of ours that gone(list entry) picks, all in this check (burning, compression):
// accounted and logged as the stretch check's breaks, every rank told (Topology::forget_pairs).
// begin() runs on every rank once any rank has such a bond, each(entry) on each before it goes.
// Returns whether any rank removed one (then mine holds this rank's share).
bool FixHlpmBreak::remove_bonds(double *mine, const BondTest &gone, const std::function<void()> &begin,
                                const std::function<void(const int *)> &each)
{
  std::vector<Candidate> cands;  // every one goes
  int **bondlist = neighbor->bondlist;
  for (int n = 0; n < neighbor->nbondlist; n++) {
    const int *b = bondlist[n];
    if (ours(b) && gone(b)) cands.push_back({n, {b[0], b[1], b[2]}, distsq(atom->x, b[0], b[1]), 0.0, true});
  }
  int here = cands.empty() ? 0 : 1, any = 0;
  MPI_Allreduce(&here, &any, 1, MPI_INT, MPI_MAX, world);
  if (!any) return false;
  prepare();
  begin();
  double half_dt = 0.5 * update->dt;
  tagint *tag = atom->tag;
  std::vector<tagint> mypairs;
  for (const auto &c : cands) {
    each(c.b);
    account(c.b, c.rsq, half_dt, mine);
    mypairs.push_back(std::min(tag[c.b[0]], tag[c.b[1]]));
    mypairs.push_back(std::max(tag[c.b[0]], tag[c.b[1]]));
  }
  HLPM::drop_gone(neighbor, cands);
  mine[0] += topology.forget_pairs(mypairs, btype, vel, half_dt, mine[2]);
  return true;
}

// angles: every angle outside [theta_lo, theta_hi] out, its bonds kept; returns whether any
// rank had one (then mine[5] holds this rank's count)
bool FixHlpmBreak::clip(double *mine)
{
  if (!atom->nangles || !force->angle) return false;
  int **al = neighbor->anglelist;
  int nal = neighbor->nanglelist;
  int here = 0, any = 0;
  for (int n = 0; n < nal && !here; n++)
    if (topology.angle_outside(al[n], theta_lo, theta_hi)) here = 1;
  MPI_Allreduce(&here, &any, 1, MPI_INT, MPI_MAX, world);
  if (!any) return false;
  prepare();
  mine[0] += topology.remove_angles_where(vel, 0.5 * update->dt, mine[5], [this](const int *a) { return topology.angle_outside(a, theta_lo, theta_hi); });
  return true;
}

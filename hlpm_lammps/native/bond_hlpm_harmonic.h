/* -*- c++ -*- */
// bond_style hlpm/harmonic: LAMMPS' bond_style harmonic (E = K (r - r0)^2, K and r0 per type, the
// same arithmetic term by term, so the same forces to the last bit) with fix hlpm/break's stretch
// check fused into its force pass.  At a step where a fix hlpm/break checks (it arms the style in
// post_integrate), the pass sets aside every bond of an armed type with r^2 > Rmax^2 instead of
// applying its force; the fixes then run their stretch check and angle limits on those
// candidates alone (FixHlpmBreak::fused_check, in the fixes' order), the broken ones leave the bond
// list, and the survivors' forces are applied.  The check sees the positions after the drift, as
// in post_integrate, and removes before any force of the step is applied, as there; it saves the
// check's own pass over the bond list and the positions at every check.  In 2D the z terms (exact
// zeros) are skipped.

#ifndef LMP_BOND_HLPM_HARMONIC_H
#define LMP_BOND_HLPM_HARMONIC_H

#include "bond_hlpm_rest.h"
#include "hlpm_common.h"

#include <cmath>
#include <vector>

namespace LAMMPS_NS {

class FixHlpmBreak;

class BondHlpmHarmonic : public BondHlpmRest {
 public:
  BondHlpmHarmonic(LAMMPS *lmp) : BondHlpmRest(lmp, "bond_style hlpm/harmonic") {}
  ~BondHlpmHarmonic() override;
  void compute(int, int) override;
  void coeff(int, char **) override;
  double equilibrium_distance(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;
  double single(int, double, int, int, double &) override;
  void *extract(const char *, int &) override;
  double memory_usage() override;

  // fix hlpm/break's stretch factor of the bond i1-i2 of type t: (r0 / r_rest)^2 (1 unless sited;
  // sites() first, outside a force pass)
  double stretch_scale(int i1, int i2, int t) const { return sited() ? r0[t] * r0[t] / rest_sq(i1, i2) : 1.0; }

  // fix (checking bond type type, breaking past r^2 = cutsq) checks at this step's force pass;
  // fix nullptr: the pass sets those bonds aside and applies them after the others, unchecked
  void arm(FixHlpmBreak *fix, int type, double cutsq);

 private:
  struct Armed {
    FixHlpmBreak *fix;
    int type;
    double cutsq;
  };
  double *k = nullptr, *r0 = nullptr;
  std::vector<Armed> armed;  // the fixes checking at step, in their order
  bigint step = -1;
  std::vector<double> cut;  // per bond type: the r^2 past which the force pass sets a bond aside
  std::vector<HLPM::Candidate> cands;  // this check's candidates, in the bond list's order
  const void *paged[3] = {nullptr, nullptr, nullptr};  // x, the bond and the angle list when pages() last ran

  // the rest length of the bond i1-i2 of type t
  double rest(int i1, int i2, int t) const { return sited() ? std::sqrt(rest_sq(i1, i2)) : r0[t]; }
  template <int DIM, bool CHECK> void eval(int eflag);
  // a bond of type t and rest length rr at r^2 = rsq: its energy, and fbond = F / r, as bond_style
  // harmonic computes them
  double law(int t, double rsq, double rr, double &fbond) const
  {
    double r = std::sqrt(rsq);
    double dr = r - rr;
    double rk = k[t] * dr;
    fbond = r > 0.0 ? -2.0 * rk / r : 0.0;
    return rk * dr;
  }
  template <int DIM>
  void one(int i1, int i2, int t, double rsq, const double *del, double *f, int nlocal, int newton, int eflag);
  void pages();
  void allocate();
};

}    // namespace LAMMPS_NS

#endif

/* -*- c++ -*- */
// bond_style hlpm/thermal; bond_coeff t K r0 alpha T_ref [soften N T1 f1 ... TN fN]: harmonic,
// E = K f(Tbar) (r - r_t)^2, with the rest length following the bond's temperature,
// r_t = r0 (1 + alpha (Tbar - T_ref)), Tbar = (T_i + T_j) / 2 and T the per-atom property d_T
// (thermal strain, docs/physics.md#thermal-lattice).  soften: the stiffness's factor against
// temperature, f piecewise linear in Tbar through the N >= 1 points (T_k, f_k), T_k strictly
// increasing, f_k >= 0, and constant beyond the first and the last point (f = f_1 for Tbar <= T_1,
// f_N for Tbar >= T_N); without it f = 1.  The force is -dE/dr at fixed temperatures,
// F = -2 K f(Tbar) (r - r_t) along the bond (> 0 pushing apart), as single() gives it too; the
// tables go into restart files with the coefficients.  rest_length() gives fix hlpm/break r_t.
//
// bond_style hlpm/thermal rest d_X d_Y d_Z: r0 is each bond's own, the distance between its atoms'
// reference sites (BondHlpmRest, as bond_style hlpm/harmonic rest), in place of the type's; the
// type's r0 stays the nominal length fix hlpm/break's Rmax is written for (its stretch measure
// r^2 (r0 / r_t)^2 then holds both the thermal and the site's own length).

#ifndef LMP_BOND_HLPM_THERMAL_H
#define LMP_BOND_HLPM_THERMAL_H

#include "bond_hlpm_rest.h"

#include <cmath>
#include <vector>

namespace LAMMPS_NS {

class BondHlpmThermal : public BondHlpmRest {
 public:
  BondHlpmThermal(LAMMPS *lmp) : BondHlpmRest(lmp, "bond_style hlpm/thermal") {}
  ~BondHlpmThermal() override;
  void compute(int, int) override;
  void coeff(int, char **) override;
  double equilibrium_distance(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  double single(int, double, int, int, double &) override;
  double memory_usage() override;

  // r_t of the bond i1-i2 of type t, its atoms at temperatures Ti and Tj (K):
  // r0 (1 + alpha (Tbar - T_ref)), r0 the type's or (keyword rest) the bond's own (sites() first,
  // outside a force pass)
  double rest_length(int t, int i1, int i2, double Ti, double Tj) const
  {
    double base = sited() ? std::sqrt(rest_sq(i1, i2)) : r0[t];
    return base * (1.0 + alpha[t] * (0.5 * (Ti + Tj) - tref[t]));
  }

  // K f(Tbar) of a bond of type t between atoms at temperatures Ti and Tj (energy / distance^2)
  double stiffness(int t, double Ti, double Tj) const { return k[t] * soften(t, 0.5 * (Ti + Tj)); }

  // f(Tbar): 1 without a table, else piecewise linear through its points, clamped at both ends
  double soften(int t, double Tbar) const;

 private:
  double *k = nullptr, *r0 = nullptr, *alpha = nullptr, *tref = nullptr;
  std::vector<std::vector<double>> softT, softf;  // per type: the soften table's T_k and f_k

  void allocate();
  double *temperatures();
};

}    // namespace LAMMPS_NS

#endif

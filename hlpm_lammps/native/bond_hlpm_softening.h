/* -*- c++ -*- */
// bond_style hlpm/softening; bond_coeff t K r0 d0 df: a cohesive bond with linear softening and
// a per-bond history h (the largest stretch dr = r - r0 it has reached, m), kept by fix
// hlpm/damage (exactly one; newton_bond on; comm_modify vel yes, for the ghosts' velocities).
// K > 0 is bond_style harmonic's prefactor (E = K dr^2 while elastic), r0 > 0, 0 < d0 < df (m).
// The secant stiffness s(h) is 2K while h <= d0, 2K d0 (df - h) / (h (df - d0)) between, 0 from
// df on: in tension (dr > 0) F = -s(h) dr along the bond, E = s(h) dr^2 / 2 (unloading and
// reloading along the secant through the origin); in compression (dr <= 0) bond_style
// harmonic's law, at the undamaged stiffness whatever h.  The envelope F = 2K d0 (df - h) /
// (df - d0) falls linearly from 2K d0 at d0 to 0 at df; the area under it, K d0 df, is the
// bond's fracture energy.  At each force pass a bond with dr > h and dr > d0 is damaged further:
// h = dr (irreversible), the force and energy are the new secant's, and fix hlpm/damage's [1]
// gets what the step took: the energy at the old h less that at the new one, plus dt/2 times the
// power the lost force would have had on the half-step velocities (fix hlpm/break's account of
// a removal).  No break check of its own: fix hlpm/break checks with its own pass.  single()
// (compute bond/local, fix hlpm/break's account) gives the law at the slot's current h without
// changing it, and svector[0] = h (compute bond/local ... b1).

#ifndef LMP_BOND_HLPM_SOFTENING_H
#define LMP_BOND_HLPM_SOFTENING_H

#include "bond.h"

namespace LAMMPS_NS {

class FixHlpmDamage;

class BondHlpmSoftening : public Bond {
 public:
  BondHlpmSoftening(LAMMPS *lmp);
  ~BondHlpmSoftening() override;
  void compute(int, int) override;
  void coeff(int, char **) override;
  void init_style() override;
  double equilibrium_distance(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;
  double single(int, double, int, int, double &) override;
  void *extract(const char *, int &) override;
  double memory_usage() override;

 private:
  double *k = nullptr, *r0 = nullptr, *d0 = nullptr, *df = nullptr;
  FixHlpmDamage *damage = nullptr;

  // the secant stiffness at history h (the reference engine's expression, term by term)
  double secant(int t, double h) const
  {
    if (h <= d0[t]) return 2.0 * k[t];
    if (h >= df[t]) return 0.0;
    return 2.0 * k[t] * d0[t] * (df[t] - h) / (h * (df[t] - d0[t]));
  }
  // a bond of type t at length r and history h: its energy, and fbond = F / r
  double law(int t, double r, double h, double &fbond) const;
  // the slot of the bond of type t to the atom with ID partner in local atom i, or -1
  int slot(int i, tagint partner, int t) const;
  void allocate();
};

}    // namespace LAMMPS_NS

#endif

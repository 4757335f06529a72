/* -*- c++ -*- */
// The base of the bond styles that take keyword rest d_X d_Y d_Z (bond_style hlpm/harmonic and
// hlpm/thermal), as LAMMPS' BondBPM is of its BPM bond styles.  With the keyword, each bond's rest
// length is the distance between its atoms' reference sites, the per-atom properties d_X d_Y d_Z
// (fix property/atom ... ghost yes, set once: a jittered lattice's start positions), in place of
// its type's r0; without it, nothing changes.  The base takes the style's settings, finds the
// properties at init_style(), and writes and reads their names in the style's restart record
// (write_restart_settings() / read_restart_settings(), called by the style's own write_restart()
// and read_restart()).

#ifndef LMP_BOND_HLPM_REST_H
#define LMP_BOND_HLPM_REST_H

#include "bond.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class BondHlpmRest : public Bond {
 public:
  BondHlpmRest(LAMMPS *lmp, const char *style) : Bond(lmp), style(style) {}
  void settings(int, char **) override;
  void init_style() override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  double memory_usage() override;

  // whether rest lengths come from the atoms' reference sites (keyword rest)
  bool sited() const { return !names.empty(); }
  // the sites' arrays now (a grown atom array is a new one): at each force pass, and by a caller
  // of rest_sq() outside it
  void sites();

 protected:
  // |X_i1 - X_i2|^2 of the reference sites
  double rest_sq(int i1, int i2) const
  {
    double dx = site[0][i1] - site[0][i2], dy = site[1][i1] - site[1][i2], dz = site[2][i1] - site[2][i2];
    return dx * dx + dy * dy + dz * dz;
  }

 private:
  const char *style;  // "bond_style hlpm/...", for the errors
  std::vector<std::string> names;  // the properties' names, d_ dropped (empty: no keyword rest)
  int index[3] = {-1, -1, -1};  // their places in atom->dvector
  const double *site[3] = {nullptr, nullptr, nullptr};
};

}    // namespace LAMMPS_NS

#endif

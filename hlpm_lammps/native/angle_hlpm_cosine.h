/* -*- c++ -*- */
// angle_style hlpm/cosine: E = K (cos theta - cos theta0)^2 (LAMMPS' cosine/squared form; angle_coeff
// T K theta0_deg).  hlpm_lammps' cheaper angular spring (interaction.angle_form = "cosine",
// docs/physics.md#angular-form): no acos per angle (a third of harmonic's time here), and the same
// stiffness as harmonic K_h (theta - theta0)^2 at theta0 when K = K_h / sin^2 theta0.  One division
// and one square root per angle (1 / (r1^2 r2^2) and its root), flat position and force arrays, and
// the centre atom's force summed over its consecutive angles before it is stored; in 2D the z terms
// (exact zeros) are not computed.

#ifndef LMP_ANGLE_HLPM_COSINE_H
#define LMP_ANGLE_HLPM_COSINE_H

#include "angle.h"

namespace LAMMPS_NS {

class AngleHlpmCosine : public Angle {
 public:
  AngleHlpmCosine(LAMMPS *lmp) : Angle(lmp) {}
  ~AngleHlpmCosine() override;
  void compute(int, int) override;
  void coeff(int, char **) override;
  double equilibrium_angle(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;
  double single(int, int, int, int) override;
  double memory_usage() override;

 private:
  double *k = nullptr, *theta0 = nullptr, *c0 = nullptr;

  template <int DIM> void eval(int eflag);
  void allocate();
};

}    // namespace LAMMPS_NS

#endif

/* -*- c++ -*- ----------------------------------------------------------
   fix ID group hlpm/sum v_name: the sum of an equal-style variable over every step (the first
   run's set-up step included), restart-able.  Vector: [1] the sum, [2] the value at the first
   step.  hlpm_lammps sums a load's power with it (its work, by the trapezoid rule:
   dt ([1] - ([2] + now) / 2)).
------------------------------------------------------------------------- */

#ifndef LMP_FIX_HLPM_SUM_H
#define LMP_FIX_HLPM_SUM_H

#include "fix.h"

#include <string>

namespace LAMMPS_NS {

class FixHlpmSum : public Fix {
 public:
  FixHlpmSum(LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  std::string name;
  int ivar = -1;
  double sum = 0.0, first = 0.0;
  int started = 0;
  bigint last = -1;

  void add();
};

}    // namespace LAMMPS_NS

#endif

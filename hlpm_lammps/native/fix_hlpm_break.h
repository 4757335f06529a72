// fix ID group hlpm/break Nevery btype Rmax [contact Rc] [log|append FILE] [burn d_Tb [expose d_hA d_hAx]]
//                         [compress Rmin] [angles theta_c theta_t]
//
// The bond-breaking check of hlpm_lammps (docs/physics.md#failure-and-bond-breaking), a LAMMPS plugin that takes
// the place of fix bond/break with the same rule, plus an exact count of what each removal takes
// from KE + PE, and without fix bond/break's costs on every break (a scan of every owned atom's
// special list per broken bond, and a neighbour-list rebuild).
//
// Every Nevery steps, after the drift (post_integrate), a bond of type btype between two atoms
// of the group is a candidate when s > Rmax^2, s its measure of stretch: s = r^2 with any bond
// style but bond_style hlpm/thermal; with hlpm/thermal (the active style itself, not a sub-style
// of hybrid) s = r^2 / (r_t / r0_t)^2, the MECHANICAL stretch, r_t the bond's rest length at its
// end atoms' current d_T (BondHlpmThermal::rest_length, ghosts' d_T included) and r0_t the type's
// r0, so that a free thermal expansion breaks nothing; with bond_style hlpm/harmonic rest (rest
// lengths from reference sites) s = r^2 (r0_t / r_rest)^2, so each bond breaks at the type's strain
// (compress measures the same s).  Each atom picks, among its candidates
// whose s is within a relative 1e-9 of its largest, the first in a fixed pseudo-random order of
// bonds (rank(): a hash of the two IDs), a rule that no bond order, processor count or round-off
// in the last digits changes; a bond breaks when both of its atoms picked it, so an atom loses at
// most one bond of this type per check (by its stretch).  The angles on a broken bond go with it.
//
// burn d_Tb: d_Tb is a per-atom burning temperature (K; fix property/atom d_Tb ghost yes, needs
// d_T too); an atom burns when Tb > 0 and d_T >= Tb (Tb <= 0: it never burns).  At every check,
// before the stretch check, EVERY bond of type btype between two atoms of the group with at least
// one burning end breaks, all in this check (the one-break-per-atom rule is the stretch check's
// alone); these are logged, counted in [1] [2] [5], their angles removed with them and their
// energy counted in [3] exactly like the stretch check's; that check then runs on the bonds left.
// expose d_hA d_hAx (with burn): each end of a bond broken by burning that does not burn itself,
// and whose burning partner faced the fire (d_hA > 0 at the check), is exposed to the fire in turn,
// d_hA = max(d_hA, d_hAx) (W/K: d_hAx the convection conductance the atom gets when exposed, for
// fix hlpm/conduct ... convection d_hA T_gas); an atom burning behind an intact shield (heated
// through it, never facing the gas) exposes nothing.  The owner of each end sets it (reverse comm
// from the rank holding the bond), then the ghosts follow (forward comm).
//
// Energy: each removal adds to vector element 3 the bond's (and its angles') energy at the check
// positions plus dt/2 times the power of their forces on the half-step velocities (the second
// half kick those forces no longer give).  Bond forces are the bond style's own (Bond::single);
// an angle's power is -dU/dt along the atoms' relative velocities, by a central difference of
// Angle::single over a displacement of 1e-6 of the arm length (relative error ~1e-10).
//
// The broken bond and angles are taken out of the atoms' topology and out of the neighbour
// bond and angle lists in place, and the two atoms out of each other's 1-2 special list (the
// fix requires special_bonds weights of 1 for 1-3 and 1-4, so that LAMMPS stores no 1-3 or 1-4
// neighbours).  No rebuild follows, unless a broken pair is within the contact cut-off Rc
// (keyword contact): the pair lists leave out bonded pairs, so a broken pair has no contact
// term until the next rebuild; the fix checks every broken pair since the last rebuild at every
// step and forces a rebuild the step one comes within Rc, so that its contact force is never
// missed.
//
// compress Rmin: at every check, after burning and before the stretch check, EVERY bond of ours
// shorter than Rmin breaks (compression failure), all in this check, logged, counted in [1] [2]
// [6], its angles and energy with it as above.
// angles theta_c theta_t (radians, 0 <= theta_c < theta_t <= pi): at every check, after this
// fix's bond checks, every angle (any type) whose angle at its centre atom lies outside
// [theta_c, theta_t] is removed, its bonds kept; counted in [7], its energy in [3] as above.
// The fix of the last bond type takes it, so that it runs after every bond check.  Both checks
// stay distributed: each rank looks at its own bond and angle lists; only the removed pairs are
// gathered (every rank then drops the angles on them, as burning does).
//
// log FILE (append FILE): each broken bond as a line "step id1 id2" (id1 < id2), a new file (or
// appended to one, for the fixes of further bond types), written by rank 0 at each check.
//
// Vector (global, intensive): [1] bonds broken at this step, [2] bonds broken so far,
// [3] energy the removals took so far (energy units), [4] angles removed so far, [5] bonds broken
// by burning so far (in [1] and [2] too), [6] bonds broken in compression so far (in [1] and [2]
// too), [7] angles removed by the angle limits so far (not in [4]).  All but [1] carry over
// write_restart / read_restart (a restart record written by another version of the fix is an
// error, not a misread).
//
// Cost: a check that removes nothing reads the bond list and the positions once (and the angle
// list, with angles); the per-atom work arrays are touched only when something is removed.  With
// bond_style hlpm/harmonic (below; what hlpm_lammps' decks use for harmonic bonds) the stretch
// check and the angle limits run inside the bond force pass instead, on the bonds that pass sets
// aside: no pass of their own (keyword contact then needs Rc < Rmax; one fix per bond type).
// Burning and compression keep their place in post_integrate, so with several bond types every
// type's burning and compression now come before the first type's stretch check: the same bonds
// break, but an angle on bonds of two types removed at one check may be counted in another
// fix's [4] and [3] (the totals are the same).
// The bond and angle styles must be single styles (bond_style hybrid keeps its own copies of the
// bond list, in which a removed bond would go on pulling): init() refuses hybrid.

#ifndef LMP_FIX_HLPM_BREAK_H
#define LMP_FIX_HLPM_BREAK_H

#include "fix.h"
#include "hlpm_common.h"
#include "hlpm_contact.h"
#include "hlpm_topology.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace LAMMPS_NS {

class BondHlpmHarmonic;
class BondHlpmThermal;

class FixHlpmBreak : public Fix {
 public:
  FixHlpmBreak(LAMMPS *, int, char **);
  ~FixHlpmBreak() override;
  int setmask() override;
  void init() override;
  void setup_post_neighbor() override;
  void setup_pre_force(int) override;
  void post_neighbor() override;
  void post_integrate() override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  double compute_vector(int) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

  // the stretch check and the angle limits on the bonds bond_style hlpm/harmonic's force pass set
  // aside (cands: this step's candidates of every armed type; the broken ones marked gone), on the
  // positions after the drift as in post_integrate, a rebuild since then included
  void fused_check(std::vector<HLPM::Candidate> &cands);

 private:
  int btype, nmax, commflag;
  double cutsq, contactsq, released;
  double *best;
  tagint *partner;
  double **vel;
  int *burnt;  // 1 for an atom (owned or ghost) that burns at this check
  bigint nstep, ntotal, nangles, nburnt, ncrushed, nclipped, laststep;
  double compsq = -1.0;  // compress: Rmin^2 (< 0: no compression failure)
  double theta_lo = 0.0, theta_hi = M_PI;  // angles: the limits (rad)
  bool clipping = false;
  bool ready = false;  // this check's partner[] zeroed and vel[] filled (owned and ghosts)
  BondHlpmHarmonic *fused = nullptr;  // the active bond style when it is hlpm/harmonic
  double held[6];  // a fused check's shares from post_integrate (burning, compression) ...
  bool held_active = false;  // ... and whether any rank removed a bond there
  std::vector<tagint> logged;  // this check's broken pairs (lower ID first) to log
  FILE *logfile;  // rank 0's
  int logging = 0;
  std::string burn_name, hA_name, hAx_name;  // per-atom properties of burn and expose
  BondHlpmThermal *thermal = nullptr;  // the active bond style when it is hlpm/thermal
  double *T = nullptr, *Tb = nullptr, *hA = nullptr;  // this check's d_T, d_Tb, d_hA
  HLPM::Topology topology;
  HLPM::ContactWatch contact;  // keyword contact: the pairs broken since the last rebuild

  using BondTest = std::function<bool(const int *)>;  // a bond list entry picked (or not)

  void finish(const double *mine, bool active);
  double *per_atom(const std::string &name);
  void grow();
  void prepare();
  bool ours(const int *b) const;
  double mechanical(int i1, int i2) const;
  bool candidate(const int *b, double &s, double &rsq) const;
  void account(const int *b, double rsq, double half_dt, double *mine);
  bool burn(double *mine);
  bool crush(double *mine);
  bool remove_bonds(double *mine, const BondTest &gone, const std::function<void()> &begin,
                    const std::function<void(const int *)> &each);
  bool clip(double *mine);
  std::vector<HLPM::Candidate> collect() const;
  bool stretch(double *mine, std::vector<HLPM::Candidate> &cands);
  void pick(int i, tagint t);
  bool mutual(int i, int j) const;
  double remove_angles_on(double half_dt, double &counted, const std::function<bool(int, int)> &gone);
  void write_log(bigint step);
};

}    // namespace LAMMPS_NS

#endif

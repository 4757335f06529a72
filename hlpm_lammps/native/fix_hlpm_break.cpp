// fix ID group hlpm/break Nevery btype Rmax [contact Rc] [log|append FILE] [burn d_Tb [expose d_hA d_hAx]]
//                         [compress Rmin] [angles theta_c theta_t]
//
// The bond-breaking check of hlpm_lammps (docs/physics.md#breaking), a LAMMPS plugin that takes
// the place of fix bond/break with the same rule, plus an exact count of what each removal takes
// from KE + PE, and without fix bond/break's costs on every break (a scan of every owned atom's
// special list per broken bond, and a neighbour-list rebuild).
//
// Every Nevery steps, after the drift (post_integrate), a bond of type btype between two atoms
// of the group is a candidate when s > Rmax^2, s its measure of stretch: s = r^2 with any bond
// style but bond_style hlpm/thermal; with hlpm/thermal (the active style itself, not a sub-style
// of hybrid) s = r^2 / (r_t / r0_t)^2, the MECHANICAL stretch, r_t the bond's rest length at its
// end atoms' current d_T (BondHlpmThermal::rest_length, ghosts' d_T included) and r0_t the type's
// r0, so that a free thermal expansion breaks nothing.  Each atom picks, among its candidates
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
// write_restart / read_restart (a restart file of a version before [6] cannot be read: 6 values
// are expected).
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
//
// Built by hlpm_lammps (hlpm_lammps/plugin.py) against the headers of the LAMMPS it runs with.

#include "angle.h"
#include "atom.h"
#include "bond.h"
#include "utils.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix.h"
#include "force.h"
#include "input.h"
#include "variable.h"
#include "memory.h"
#include "modify.h"
#include "output.h"
#include "neighbor.h"
#include "update.h"

#include <mpi.h>
#include <sys/mman.h>
#include <algorithm>
#include <array>
#include <limits>
#include <set>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {

constexpr double TIE = 1e-9;     // relative window of the stretch measure s within which candidates tie
constexpr double STEP = 1e-6;    // central-difference displacement, in arm lengths

// the per-atom property d_name (fix property/atom d_name, one double per atom), or an error naming
// the style that needs it
double *double_property(Atom *atom, Error *error, const std::string &name, const char *style)
{
  int flag, cols;
  int index = atom->find_custom(name.c_str(), flag, cols);
  if (index < 0 || flag != 1 || cols != 0) error->all(FLERR, "{} needs fix property/atom d_{} (ghost yes)", style, name);
  return atom->dvector[index];
}

// n values of a style's restart record, read from fp on rank 0 and sent to every rank (the
// read_restart of bond_style hlpm/thermal and angle_style hlpm/cosine)
template <class T> void read_shared(LAMMPS *lmp, FILE *fp, T *v, int n)
{
  if (n <= 0) return;
  if (lmp->comm->me == 0) utils::sfread(FLERR, v, sizeof(T), n, fp, nullptr, lmp->error);
  MPI_Bcast(v, n * (int) sizeof(T), MPI_BYTE, 0, lmp->world);
}

// Huge pages for an array the force pass streams: the 2 MiB pages inside [p, p + bytes) are
// advised (MADV_HUGEPAGE) and collapsed now (MADV_COLLAPSE, Linux 6.1 on), so that a pass over
// 1e6 particles' positions, forces and bonds does not miss the TLB on every 4 KiB page.  Nothing
// is asked where the machine's transparent huge pages are off ("[never]"); where the kernel has
// none to give (no Linux, an older kernel, no free huge page) the calls fail and nothing changes.
bool huge_pages_allowed()
{
  static const bool allowed = [] {
    FILE *fp = std::fopen("/sys/kernel/mm/transparent_hugepage/enabled", "r");
    if (!fp) return false;
    char line[128] = {0};
    bool never = std::fgets(line, sizeof(line), fp) && std::strstr(line, "[never]");
    std::fclose(fp);
    return !never;
  }();
  return allowed;
}

void huge_pages(const void *p, size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (!huge_pages_allowed()) return;
  const uintptr_t huge = uintptr_t(2) << 20;
  uintptr_t lo = ((uintptr_t) p + huge - 1) & ~(huge - 1), hi = ((uintptr_t) p + bytes) & ~(huge - 1);
  if (!p || hi <= lo) return;
  if (madvise((void *) lo, hi - lo, MADV_HUGEPAGE) != 0) return;
#ifndef MADV_COLLAPSE
#define MADV_COLLAPSE 25
#endif
  madvise((void *) lo, hi - lo, MADV_COLLAPSE);
#endif
}

class BondHlpmThermal;  // below: its rest lengths give fix hlpm/break the mechanical stretch
class BondHlpmHarmonic;  // below: its force pass sets the stretch check's candidates aside

// a bond list entry a check set aside (stretch, burning, compression): its place in the list,
// the entry (i1, i2, type), r^2, the stretch measure s, and whether the check broke it
struct Candidate {
  int pos;
  int b[3];
  double rsq, s;
  bool gone;
};

// the entries of the neighbour bond list that broke (gone; cands in the list's order) out of it
void drop_gone(Neighbor *neighbor, const std::vector<Candidate> &cands)
{
  int **bondlist = neighbor->bondlist;
  int nbondlist = neighbor->nbondlist;
  for (auto c = cands.rbegin(); c != cands.rend(); ++c) {  // from the end: every place above pos is settled
    if (!c->gone) continue;
    nbondlist--;
    for (int k = 0; k < 3; k++) bondlist[c->pos][k] = bondlist[nbondlist][k];
  }
  neighbor->nbondlist = nbondlist;
}

class FixHlpmBreak : public Fix {
 public:
  FixHlpmBreak(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
  {
    const char *usage = "Illegal fix hlpm/break command: fix ID group hlpm/break Nevery btype Rmax [contact Rc] [log|append FILE] "
                        "[burn d_Tb [expose d_hA d_hAx]] [compress Rmin] [angles theta_c theta_t]";
    if (narg < 6) error->all(FLERR, usage);
    nevery = std::atoi(arg[3]);
    btype = std::atoi(arg[4]);
    double rmax = std::atof(arg[5]);
    if (nevery <= 0 || rmax <= 0.0) error->all(FLERR, "fix hlpm/break: Nevery and Rmax must be > 0");
    if (btype < 1 || btype > atom->nbondtypes) error->all(FLERR, "fix hlpm/break: invalid bond type");
    cutsq = rmax * rmax;
    contactsq = -1.0;
    logfile = nullptr;
    for (int iarg = 6; iarg < narg; iarg += 2) {
      if (iarg + 1 >= narg) error->all(FLERR, usage);
      if (std::strcmp(arg[iarg], "contact") == 0) {
        double rc = std::atof(arg[iarg + 1]);
        contactsq = rc * rc;
      } else if (std::strcmp(arg[iarg], "log") == 0 || std::strcmp(arg[iarg], "append") == 0) {
        bool fresh = arg[iarg][0] == 'l';
        if (comm->me == 0) {
          if (fresh) {
            FILE *head = std::fopen(arg[iarg + 1], "w");
            if (head) {
              std::fputs("# step id1 id2 (bond broken at this step; ids 1-based)\n", head);
              std::fclose(head);
            }
          }
          logfile = std::fopen(arg[iarg + 1], "a");  // O_APPEND: other writers (the driver) may append too
          if (!logfile) error->one(FLERR, "fix hlpm/break: cannot open its log file");
        }
        logging = 1;
      } else if (std::strcmp(arg[iarg], "compress") == 0) {
        double rmin = std::atof(arg[iarg + 1]);
        if (rmin <= 0.0 || rmin >= rmax) error->all(FLERR, "fix hlpm/break: compress needs 0 < Rmin < Rmax");
        compsq = rmin * rmin;
      } else if (std::strcmp(arg[iarg], "angles") == 0) {
        if (iarg + 2 >= narg) error->all(FLERR, usage);
        theta_lo = std::atof(arg[iarg + 1]);
        theta_hi = std::atof(arg[iarg + 2]);
        if (!(theta_lo >= 0.0 && theta_lo < theta_hi && theta_hi <= M_PI))
          error->all(FLERR, "fix hlpm/break: angles needs 0 <= theta_c < theta_t <= pi (radians)");
        clipping = true;
        iarg++;
      } else if (std::strcmp(arg[iarg], "burn") == 0) {
        burn_name = property(arg[iarg + 1]);
      } else if (std::strcmp(arg[iarg], "expose") == 0) {
        if (iarg + 2 >= narg) error->all(FLERR, usage);
        hA_name = property(arg[iarg + 1]);
        hAx_name = property(arg[iarg + 2]);
        iarg++;
      } else error->all(FLERR, usage);
    }
    if (!hA_name.empty() && burn_name.empty()) error->all(FLERR, "fix hlpm/break: expose needs burn");
    if (atom->molecular != Atom::MOLECULAR) error->all(FLERR, "fix hlpm/break needs a molecular atom style");
    force_reneighbor = 1;
    next_reneighbor = -1;
    restart_global = 1;  // the counts and the energy carry over a write_restart / read_restart
    vector_flag = 1;
    size_vector = 7;
    global_freq = 1;
    extvector = 0;
    comm_forward = 4;
    comm_reverse = 1;
    nmax = 0;
    best = nullptr;
    partner = nullptr;
    vel = nullptr;
    burnt = nullptr;
    nstep = 0;
    laststep = -1;
    ntotal = nangles = nburnt = ncrushed = nclipped = 0;
    released = 0.0;
    seen = -1;
  }

  ~FixHlpmBreak() override
  {
    memory->destroy(best);
    memory->destroy(partner);
    memory->destroy(vel);
    memory->destroy(burnt);
    if (logfile) std::fclose(logfile);
  }

  int setmask() override { return POST_INTEGRATE; }

  void init() override;  // below the bond styles: finds the active one

  void post_integrate() override
  {
    bigint step = update->ntimestep;
    bool check = (step % nevery == 0);
    if (neighbor->ncalls != seen) pending.clear();  // a rebuild has put every pending pair in the pair lists
    seen = neighbor->ncalls;
    merge_fresh();  // broken at the last force pass (fused), unless a rebuild has come since
    if (!check) {
      if (contactsq >= 0.0) watch_pending();
      return;
    }
    bool early = !burn_name.empty() || compsq > 0.0;  // checks that run here, on the positions after the drift
    if (!fused || early) comm->forward_comm();  // (the Verlet comm comes after post_integrate)
    grow();
    ready = false;
    T = Tb = nullptr;
    if (thermal || !burn_name.empty()) {
      T = per_atom("T");
      if (!burn_name.empty()) Tb = per_atom(burn_name);
      commflag = 3;
      comm->forward_comm(this);  // the ghosts' d_T (and d_Tb), whoever last changed them
    }

    double mine[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};  // energy, bonds, angles, bonds burnt, crushed, angles clipped
    bool active = false;
    if (Tb) active = burn(mine);
    if (compsq > 0.0) active = crush(mine) || active;
    if (fused) {  // the stretch check and the angle limits: fused_check(), from the bond style's force pass
      std::copy(mine, mine + 6, held);
      held_active = active;
      arm_fused();
    } else {
      std::vector<Candidate> cands = collect();
      active = stretch(mine, cands) || active;
      drop_gone(neighbor, cands);
      if (clipping) active = clip(mine) || active;
      finish(mine, active);
    }
    if (contactsq < 0.0) return;
    if (fused && !early) watch_pending();  // the ghosts' positions are the last step's here
    else watch_contact();
  }

  void arm_fused();  // below BondHlpmHarmonic: this step's check goes to its force pass

  // the stretch check and the angle limits on the bonds bond_style hlpm/harmonic's force pass set
  // aside (cands: this step's candidates of every armed type; the broken ones marked gone), on the
  // positions after the drift as in post_integrate, a rebuild since then included
  void fused_check(std::vector<Candidate> &cands)
  {
    grow();
    ready = false;  // a rebuild may have renumbered the atoms since post_integrate
    double mine[6];
    std::copy(held, held + 6, mine);
    bool active = stretch(mine, cands) || held_active;
    if (clipping) active = clip(mine) || active;
    finish(mine, active);
  }

  // this check's shares summed over the ranks into the fix's counts, and its breaks logged
  void finish(const double *mine, bool active)
  {
    bigint step = update->ntimestep;
    if (active) {
      double all[6];
      MPI_Allreduce(mine, all, 6, MPI_DOUBLE, MPI_SUM, world);
      nstep = (bigint) std::llround(all[1]);
      bigint nang = (bigint) std::llround(all[2]), nclip = (bigint) std::llround(all[5]);
      ntotal += nstep;
      nangles += nang;
      nburnt += (bigint) std::llround(all[3]);
      ncrushed += (bigint) std::llround(all[4]);
      nclipped += nclip;
      released += all[0];
      atom->nbonds -= nstep;
      atom->nangles -= nang + nclip;
      laststep = step;
      if (logging) write_log(step);
    }
  }

  void write_restart(FILE *fp) override
  {
    if (comm->me != 0) return;
    double list[6] = {(double) ntotal, (double) nangles, released, (double) nburnt, (double) ncrushed, (double) nclipped};
    int size = sizeof(list);
    std::fwrite(&size, sizeof(int), 1, fp);
    std::fwrite(list, sizeof(double), 6, fp);
  }

  void restart(char *buf) override
  {
    auto *list = (double *) buf;
    ntotal = (bigint) list[0];
    nangles = (bigint) list[1];
    released = list[2];
    nburnt = (bigint) list[3];
    ncrushed = (bigint) list[4];
    nclipped = (bigint) list[5];
  }

  double compute_vector(int n) override
  {
    switch (n) {
      case 0: return laststep == update->ntimestep ? (double) nstep : 0.0;
      case 1: return (double) ntotal;
      case 2: return released;
      case 3: return (double) nangles;
      case 4: return (double) nburnt;
      case 5: return (double) ncrushed;
      default: return (double) nclipped;
    }
  }

  int pack_forward_comm(int n, int *list, double *buf, int, int *) override
  {
    int m = 0;
    for (int i = 0; i < n; i++) {
      int j = list[i];
      if (commflag == 1) buf[m++] = best[j];
      else if (commflag == 2) {
        buf[m++] = ubuf(partner[j]).d;
        buf[m++] = vel[j][0];
        buf[m++] = vel[j][1];
        buf[m++] = vel[j][2];
      } else if (commflag == 3) {
        buf[m++] = T[j];
        if (Tb) buf[m++] = Tb[j];
      } else buf[m++] = hA[j];
    }
    return m;
  }

  void unpack_forward_comm(int n, int first, double *buf) override
  {
    int m = 0;
    for (int i = first; i < first + n; i++) {
      if (commflag == 1) best[i] = buf[m++];
      else if (commflag == 2) {
        partner[i] = (tagint) ubuf(buf[m++]).i;
        vel[i][0] = buf[m++];
        vel[i][1] = buf[m++];
        vel[i][2] = buf[m++];
      } else if (commflag == 3) {
        T[i] = buf[m++];
        if (Tb) Tb[i] = buf[m++];
      } else hA[i] = buf[m++];
    }
  }

  int pack_reverse_comm(int n, int first, double *buf) override
  {
    int m = 0;
    for (int i = first; i < first + n; i++) buf[m++] = commflag == 1 ? best[i] : ubuf(partner[i]).d;
    return m;
  }

  void unpack_reverse_comm(int n, int *list, double *buf) override
  {
    for (int i = 0; i < n; i++) {
      int j = list[i];
      if (commflag == 1) best[j] = std::max(best[j], buf[i]);
      else pick(j, (tagint) ubuf(buf[i]).i);
    }
  }

 private:
  int btype, nmax, commflag;
  double cutsq, contactsq, released;
  double *best;
  tagint *partner;
  double **vel;
  int *burnt;  // 1 for an atom (owned or ghost) that burns at this check
  bigint nstep, ntotal, nangles, nburnt, ncrushed, nclipped, laststep, seen;
  double compsq = -1.0;  // compress: Rmin^2 (< 0: no compression failure)
  double theta_lo = 0.0, theta_hi = M_PI;  // angles: the limits (rad)
  bool clipping = false;
  bool ready = false;  // this check's partner[] zeroed and vel[] filled (owned and ghosts)
  std::vector<std::array<int, 2>> pending;  // broken pairs (local indices) since the last rebuild
  std::vector<std::array<int, 2>> fresh;  // broken pairs not yet in pending (those of the force pass, when fused)
  bigint fresh_builds = -1;  // neighbor->ncalls when fresh was filled
  BondHlpmHarmonic *fused = nullptr;  // the active bond style when it is hlpm/harmonic
  double held[6];  // a fused check's shares from post_integrate (burning, compression) ...
  bool held_active = false;  // ... and whether any rank removed a bond there
  std::vector<tagint> logged;  // this check's broken pairs (lower ID first) to log
  FILE *logfile;  // rank 0's
  int logging = 0;
  std::string burn_name, hA_name, hAx_name;  // per-atom properties of burn and expose
  BondHlpmThermal *thermal = nullptr;  // the active bond style when it is hlpm/thermal
  double *T = nullptr, *Tb = nullptr, *hA = nullptr;  // this check's d_T, d_Tb, d_hA

  static std::string property(const char *arg)
  {
    if (std::strncmp(arg, "d_", 2) != 0 || !arg[2]) return std::string();
    return std::string(arg + 2);
  }

  double *per_atom(const std::string &name)
  {
    if (name.empty()) error->all(FLERR, "fix hlpm/break: burn and expose take per-atom properties d_name");
    return double_property(atom, error, name, "fix hlpm/break");
  }

  void grow()
  {
    if (atom->nmax <= nmax) return;
    nmax = atom->nmax;
    memory->destroy(best);
    memory->destroy(partner);
    memory->destroy(vel);
    memory->destroy(burnt);
    memory->create(best, nmax, "hlpm/break:best");
    memory->create(partner, nmax, "hlpm/break:partner");
    memory->create(vel, nmax, 3, "hlpm/break:vel");
    memory->create(burnt, nmax, "hlpm/break:burnt");
  }

  // this check's partner[] zeroed and the half-step velocities in vel[], the ghosts' included
  // (account() and angle_power() read them): once per check, and only once something goes
  void prepare()
  {
    if (ready) return;
    int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
    for (int i = 0; i < nall; i++) partner[i] = 0;
    for (int i = 0; i < nlocal; i++)
      for (int k = 0; k < 3; k++) vel[i][k] = atom->v[i][k];
    commflag = 2;
    comm->forward_comm(this);
    ready = true;
  }

  bool ours(const int *b) const
  {
    if (b[2] != btype) return false;
    if (igroup == 0) return true;  // group all: no mask to read
    int *mask = atom->mask;
    return (mask[b[0]] & groupbit) && (mask[b[1]] & groupbit);
  }

  static double distsq(double **x, int i1, int i2)
  {
    double dx = x[i1][0] - x[i2][0], dy = x[i1][1] - x[i2][1], dz = x[i1][2] - x[i2][2];
    return dx * dx + dy * dy + dz * dz;
  }

  // (r0_t / r_t)^2 of a bond of type btype at its end atoms' d_T: s = r^2 times this
  double mechanical(int i1, int i2) const;  // below BondHlpmThermal

  // a bond of ours whose stretch measure s exceeds Rmax^2; rsq its r^2
  bool candidate(const int *b, double &s, double &rsq) const
  {
    if (!ours(b)) return false;
    rsq = distsq(atom->x, b[0], b[1]);
    s = thermal ? rsq * mechanical(b[0], b[1]) : rsq;
    return s > cutsq;
  }

  // the energy, the half-kick power and the log line of a bond being removed (list entry b)
  void account(const int *b, double rsq, double half_dt, double *mine)
  {
    int i1 = b[0], i2 = b[1], nlocal = atom->nlocal, newton = force->newton_bond;
    double **x = atom->x;
    tagint *tag = atom->tag;
    double w = newton ? 1.0 : 0.5 * ((i1 < nlocal) + (i2 < nlocal));
    double fbond = 0.0;
    double e = force->bond->single(b[2], rsq, i1, i2, fbond);
    double power = 0.0;
    for (int k = 0; k < 3; k++) power += fbond * (x[i1][k] - x[i2][k]) * (vel[i1][k] - vel[i2][k]);
    mine[0] += w * (e + half_dt * power);
    mine[1] += w;
    if (logging) {
      int lo = tag[i1] < tag[i2] ? i1 : i2;  // newton_bond off: the entry beside the lower ID's owner
      if (newton || lo < nlocal) {
        logged.push_back(std::min(tag[i1], tag[i2]));
        logged.push_back(std::max(tag[i1], tag[i2]));
      }
    }
    if (contactsq >= 0.0) {
      fresh.push_back({i1, i2});
      fresh_builds = neighbor->ncalls;
    }
  }

  // burn: every bond of ours with a burning end out, its angles with it, its other ends exposed;
  // returns whether any rank burnt one (then mine holds this rank's share, [3] the bonds burnt)
  bool burn(double *mine)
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
  // rank crushed one (then mine holds this rank's share, [4] the bonds crushed)
  bool crush(double *mine)
  {
    double **x = atom->x;
    double before = mine[1];
    if (!remove_bonds(mine, [&](const int *b) { return distsq(x, b[0], b[1]) < compsq; }, [] {}, [](const int *) {}))
      return false;
    mine[4] += mine[1] - before;
    return true;
  }

  // every bond of ours that gone(list entry) picks, all in this check (burning, compression):
  // accounted and logged as the stretch check's breaks, every rank told (forget_everywhere).
  // begin() runs on every rank once any rank has such a bond, each(entry) on each before it goes.
  // Returns whether any rank removed one (then mine holds this rank's share).
  template <class Gone, class Begin, class Each> bool remove_bonds(double *mine, Gone gone, Begin begin, Each each)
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
    drop_gone(neighbor, cands);
    mine[0] += forget_everywhere(mypairs, half_dt, mine[2]);
    return true;
  }

  // every rank learns every pair (lower ID first) in mypairs, this rank's removals: the owners of
  // both ends forget it, the angle lists drop the angles on it (an angle may sit on a rank that
  // holds neither the bond nor its end atoms); returns those angles' energy, counts them in counted
  double forget_everywhere(const std::vector<tagint> &mypairs, double half_dt, double &counted)
  {
    int nlocal = atom->nlocal;
    tagint *tag = atom->tag;
    int n = (int) mypairs.size(), nprocs = comm->nprocs;
    std::vector<int> counts(nprocs), offsets(nprocs);
    MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
    int total = 0;
    for (int p = 0; p < nprocs; p++) {
      offsets[p] = total;
      total += counts[p];
    }
    std::vector<tagint> all(std::max(total, 1));
    MPI_Allgatherv(mypairs.data(), n, MPI_LMP_TAGINT, all.data(), counts.data(), offsets.data(), MPI_LMP_TAGINT, world);
    std::set<std::pair<tagint, tagint>> gone;
    for (int k = 0; k < total; k += 2) gone.emplace(all[k], all[k + 1]);
    for (const auto &p : gone) {
      int i = atom->map(p.first), j = atom->map(p.second);
      if (i >= 0 && i < nlocal) forget_bond(i, p.second);
      if (j >= 0 && j < nlocal) forget_bond(j, p.first);
    }
    if (!atom->nangles || !force->angle) return 0.0;
    return remove_angles(half_dt, counted, [&](int a, int b) {
      return gone.count({std::min(tag[a], tag[b]), std::max(tag[a], tag[b])}) > 0;
    });
  }

  // angles: every angle outside [theta_lo, theta_hi] out, its bonds kept; returns whether any
  // rank had one (then mine[5] holds this rank's count)
  bool clip(double *mine)
  {
    if (!atom->nangles || !force->angle) return false;
    int **al = neighbor->anglelist;
    int nal = neighbor->nanglelist;
    int here = 0, any = 0;
    for (int n = 0; n < nal && !here; n++)
      if (outside(al[n])) here = 1;
    MPI_Allreduce(&here, &any, 1, MPI_INT, MPI_MAX, world);
    if (!any) return false;
    prepare();
    mine[0] += remove_angles_where(0.5 * update->dt, mine[5], [this](const int *a) { return outside(a); });
    return true;
  }

  // whether an angle list entry's angle at its centre atom lies outside the limits
  bool outside(const int *a) const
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
    return theta < theta_lo || theta > theta_hi;
  }

  // this check's stretch candidates among the bonds left (the unfused check's scan)
  std::vector<Candidate> collect() const
  {
    std::vector<Candidate> cands;
    int **bondlist = neighbor->bondlist;
    for (int n = 0; n < neighbor->nbondlist; n++) {
      double s, rsq;
      if (candidate(bondlist[n], s, rsq)) cands.push_back({n, {bondlist[n][0], bondlist[n][1], bondlist[n][2]}, rsq, s, false});
    }
    return cands;
  }

  // the stretch check on the candidates (ours among cands): the mutual picks marked gone, their
  // atoms' topology and their angles updated (the caller takes them out of the bond list);
  // returns whether any rank had a candidate
  bool stretch(double *mine, std::vector<Candidate> &cands)
  {
    tagint *tag = atom->tag;
    int ncand = 0, anycand = 0;
    for (const auto &c : cands)
      if (ours(c.b)) {
        ncand = 1;
        break;
      }
    MPI_Allreduce(&ncand, &anycand, 1, MPI_INT, MPI_MAX, world);
    if (!anycand) return false;
    prepare();
    int nall = atom->nlocal + atom->nghost;
    for (int i = 0; i < nall; i++) best[i] = 0.0;

    // pass 1: each atom's largest candidate s
    for (const auto &c : cands) {
      if (!ours(c.b)) continue;
      best[c.b[0]] = std::max(best[c.b[0]], c.s);
      best[c.b[1]] = std::max(best[c.b[1]], c.s);
    }
    commflag = 1;
    if (force->newton_bond) comm->reverse_comm(this);
    comm->forward_comm(this);

    // pass 2: each atom's pick, the first in rank() order among its near-largest candidates
    for (const auto &c : cands) {
      if (!ours(c.b)) continue;
      int i1 = c.b[0], i2 = c.b[1];
      if (c.s >= best[i1] * (1.0 - TIE)) pick(i1, tag[i2]);
      if (c.s >= best[i2] * (1.0 - TIE)) pick(i2, tag[i1]);
    }
    commflag = 2;
    if (force->newton_bond) comm->reverse_comm(this);
    comm->forward_comm(this);  // picks and half-step velocities to the ghosts

    // pass 3: the mutual picks go, and the angles on them, counting what they held
    double half_dt = 0.5 * update->dt;
    int nlocal = atom->nlocal;
    for (auto &c : cands) {
      if (!ours(c.b) || !mutual(c.b[0], c.b[1])) continue;
      account(c.b, c.rsq, half_dt, mine);
      c.gone = true;
    }
    for (int i = 0; i < nlocal; i++) {
      if (!partner[i]) continue;
      int j = atom->map(partner[i]);
      if (j >= 0 && partner[j] == tag[i]) forget_bond(i, partner[i]);
    }
    if (atom->nangles && force->angle)
      mine[0] += remove_angles(half_dt, mine[2], [this](int a, int b) { return mutual(a, b); });
    return true;
  }

  // a fixed pseudo-random order of bonds (splitmix64 of the two IDs): tied bonds of a symmetric
  // lattice break in parallel, not one chain at a time as an order by ID would make them
  static uint64_t rank(tagint a, tagint b)
  {
    uint64_t lo = (uint64_t) std::min(a, b), hi = (uint64_t) std::max(a, b);
    uint64_t z = (lo << 32) + hi + 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  void pick(int i, tagint t)
  {
    if (!t) return;
    if (!partner[i]) {
      partner[i] = t;
      return;
    }
    tagint me = atom->tag[i];
    uint64_t a = rank(me, t), b = rank(me, partner[i]);
    if (a < b || (a == b && t < partner[i])) partner[i] = t;
  }

  bool mutual(int i, int j) const { return partner[i] == atom->tag[j] && partner[j] == atom->tag[i]; }

  // the bond to atom t out of local atom i's topology (if i stores it) and t out of i's specials
  void forget_bond(int i, tagint t)
  {
    int *num = atom->num_bond;
    for (int m = 0; m < num[i]; m++) {
      if (atom->bond_atom[i][m] != t || atom->bond_type[i][m] != btype) continue;
      for (int k = m; k < num[i] - 1; k++) {
        atom->bond_atom[i][k] = atom->bond_atom[i][k + 1];
        atom->bond_type[i][k] = atom->bond_type[i][k + 1];
      }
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

  // the angles on a broken bond (gone(a, b): the bond between local or ghost atoms a and b has
  // broken) out of the angle list and the topology, as remove_angles_where
  template <class Gone> double remove_angles(double half_dt, double &counted, Gone gone)
  {
    return remove_angles_where(half_dt, counted, [&](const int *a) { return gone(a[0], a[1]) || gone(a[1], a[2]); });
  }

  // the angles whose list entry hit(entry) picks out of the angle list and the topology; returns
  // their energy plus half kick (weighted as the angle style weights them), adds their count to
  // counted
  template <class Hit> double remove_angles_where(double half_dt, double &counted, Hit hit)
  {
    int **al = neighbor->anglelist;
    int nal = neighbor->nanglelist;
    int nlocal = atom->nlocal, newton = force->newton_bond;
    tagint *tag = atom->tag;
    double energy = 0.0;
    for (int n = 0; n < nal;) {
      int a1 = al[n][0], a2 = al[n][1], a3 = al[n][2], type = al[n][3];
      if (!hit(al[n])) {
        n++;
        continue;
      }
      double w = newton ? 1.0 : ((a1 < nlocal) + (a2 < nlocal) + (a3 < nlocal)) / 3.0;
      energy += w * (force->angle->single(type, a1, a2, a3) + half_dt * angle_power(type, a1, a2, a3));
      counted += w;
      for (int a : {a1, a2, a3})
        if (a < nlocal) forget_angle(a, tag[a1], tag[a2], tag[a3]);
      for (int k = 0; k < 4; k++) al[n][k] = al[nal - 1][k];
      nal--;
    }
    neighbor->nanglelist = nal;
    return energy;
  }

  // sum F.v of an angle's forces: -dU/dt along the arms' relative velocities (central difference)
  double angle_power(int type, int a1, int a2, int a3)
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

  void forget_angle(int i, tagint t1, tagint t2, tagint t3)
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

  // this check's broken pairs, gathered on rank 0 and appended to the log in ID order
  void write_log(bigint step)
  {
    int n = (int) logged.size(), nprocs = comm->nprocs;
    std::vector<int> counts(nprocs), offsets(nprocs);
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, world);
    int total = 0;
    if (comm->me == 0)
      for (int p = 0; p < nprocs; p++) {
        offsets[p] = total;
        total += counts[p];
      }
    std::vector<tagint> all(std::max(total, 1));
    MPI_Gatherv(logged.data(), n, MPI_LMP_TAGINT, all.data(), counts.data(), offsets.data(), MPI_LMP_TAGINT, 0, world);
    logged.clear();
    if (comm->me != 0 || total == 0) return;
    std::vector<std::pair<tagint, tagint>> pairs;
    for (int k = 0; k < total; k += 2) pairs.emplace_back(all[k], all[k + 1]);
    std::sort(pairs.begin(), pairs.end());
    for (const auto &p : pairs) std::fprintf(logfile, BIGINT_FORMAT " " TAGINT_FORMAT " " TAGINT_FORMAT "\n", step, p.first, p.second);
    std::fflush(logfile);
  }

  // the pairs broken since the last look into pending, unless a rebuild (a run's set-up included)
  // has come since they broke: then they are in the pair lists, and their local indices stale
  void merge_fresh()
  {
    if (fresh_builds == neighbor->ncalls) pending.insert(pending.end(), fresh.begin(), fresh.end());
    fresh.clear();
  }

  // watch_contact after a forward comm of the positions, when any rank has a pending pair
  void watch_pending()
  {
    merge_fresh();
    int mine = pending.empty() ? 0 : 1, any = 0;
    MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, world);
    if (!any) return;
    comm->forward_comm();  // current ghost positions (the Verlet comm comes after post_integrate)
    watch_contact();
  }

  // a rebuild this step if a pair broken since the last one has come within the contact cut-off
  void watch_contact()
  {
    merge_fresh();
    double **x = atom->x;
    int mine = 0, any = 0;
    for (const auto &p : pending) {
      double rsq = 0.0;
      for (int k = 0; k < 3; k++) rsq += (x[p[0]][k] - x[p[1]][k]) * (x[p[0]][k] - x[p[1]][k]);
      if (rsq < contactsq) {
        mine = 1;
        break;
      }
    }
    MPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, world);
    if (any) next_reneighbor = update->ntimestep;
  }
};

// fix ID group hlpm/sum v_name: the sum of an equal-style variable over every step (the first
// run's set-up step included), restart-able.  Vector: [1] the sum, [2] the value at the first step.
// hlpm_lammps sums a load's power with it (its work, by the trapezoid rule: dt ([1] - ([2] + now)/2)).
class FixHlpmSum : public Fix {
 public:
  FixHlpmSum(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
  {
    if (narg != 4 || std::strncmp(arg[3], "v_", 2) != 0) error->all(FLERR, "Illegal fix hlpm/sum command: fix ID group hlpm/sum v_name");
    name = arg[3] + 2;
    nevery = 1;
    restart_global = 1;
    vector_flag = 1;
    size_vector = 2;
    global_freq = 1;
    extvector = 0;
    sum = first = 0.0;
    started = 0;
    last = -1;
  }

  int setmask() override { return END_OF_STEP; }

  void setup(int) override
  {
    if (!started) add();  // the first run's set-up: step 0's value
  }

  void end_of_step() override { add(); }

  double compute_vector(int n) override { return n == 0 ? sum : first; }

  void write_restart(FILE *fp) override
  {
    if (comm->me != 0) return;
    double list[4] = {sum, first, (double) started, (double) last};
    int size = sizeof(list);
    std::fwrite(&size, sizeof(int), 1, fp);
    std::fwrite(list, sizeof(double), 4, fp);
  }

  void restart(char *buf) override
  {
    auto *list = (double *) buf;
    sum = list[0];
    first = list[1];
    started = (int) list[2];
    last = (bigint) list[3];
  }

 private:
  std::string name;
  double sum, first;
  int started;
  bigint last;

  void add()
  {
    if (update->ntimestep == last) return;  // a set-up of a later run at the same step
    int ivar = input->variable->find(name.c_str());
    if (ivar < 0) error->all(FLERR, "fix hlpm/sum: no such variable");
    double v = input->variable->compute_equal(ivar);
    if (!started) first = v;
    started = 1;
    sum += v;
    last = update->ntimestep;
  }
};

// fix ID group hlpm/nve [rebuild] [unseen fixID ...]: fix nve's velocity Verlet (per-type masses),
// the same arithmetic to the last bit, in one pass over the atoms per step instead of two: the
// step's arrays stream from memory once, which is most of an elastic step's cost past the cache
// (docs/scaling.md).
// - The second half kick of step n, v += dt/2 f/m, is put off to the first of step n + 1 (v +=
//   dt/2 f/m twice, then the drift x += dt v), unless step n is one at which something may read the
//   velocities: the last step of a run, an output step (thermo, dump or restart: Output::next), or
//   a step at which some fix's end_of_step runs, other than the fixes named after unseen (whose
//   end_of_step reads no velocity).  Everything within a step (post_integrate, the force pass,
//   post_force) sees what it sees under fix nve: x at n + 1 and v at n + 1/2.  A run that stops
//   before its last step (a time-out) gets the owed half kick in post_run.
// - In 2D it also does fix enforce2d's work on its group (f_z and v_z zeroed before each kick, z
//   not drifted), so that a 2D deck needs no enforce2d pass.
// - rebuild (group all only): the fix makes LAMMPS' decision of neigh_modify every 1 delay 0 check
//   yes (rebuild the step some atom is more than half the skin from where it was at the last
//   build) at the same steps, without its pass over x and the positions at that build at every step:
//   the sum over the drifts since the last build (or since the last exact look) of dt max|v| bounds
//   every atom's displacement, so LAMMPS' own comparison (Neighbor::check_distance's arithmetic)
//   runs only at a step where that bound passes half the skin, and then sets the bound to the
//   largest displacement it found; and at the first step of every run (run pre no skips the
//   set-up: atoms moved between runs, by set or by write_restart's exchange, are seen there as
//   LAMMPS' check sees them).  Each drift adds DBL_EPSILON times the box's largest coordinate (plus
//   the skin) to the bound, the most its round-off can move an atom beyond dt |v|.  The deck turns
//   LAMMPS' own check off but keeps its copy of the positions: neigh_modify every 1000000000
//   delay 0 check yes.  Nothing else may move atoms (no other time-integrating fix).
class FixHlpmNve : public Fix {
 public:
  FixHlpmNve(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
  {
    time_integrate = 1;
    for (int k = 3; k < narg; ++k) {
      if (std::strcmp(arg[k], "rebuild") == 0) {
        rebuild = true;
        continue;
      }
      if (std::strcmp(arg[k], "unseen") != 0 || k + 1 >= narg)
        error->all(FLERR, "Illegal fix hlpm/nve command: fix ID group hlpm/nve [rebuild] [unseen fixID ...]");
      while (++k < narg) unseen.emplace_back(arg[k]);
    }
    if (rebuild) {
      if (igroup != 0) error->all(FLERR, "fix hlpm/nve rebuild: the group must be all (every atom that moves)");
      force_reneighbor = 1;
      next_reneighbor = -1;
    }
  }

  int setmask() override { return INITIAL_INTEGRATE | FINAL_INTEGRATE | POST_RUN; }

  void init() override
  {
    reset_dt();
    flat = domain->dimension == 2;
    if (atom->rmass_flag) error->all(FLERR, "fix hlpm/nve: per-type masses only (an atom style without rmass)");
    if (rebuild && domain->box_change && (domain->xperiodic || domain->yperiodic || (!flat && domain->zperiodic)))
      error->all(FLERR, "fix hlpm/nve rebuild: a periodic box that changes needs LAMMPS' own check (neigh_modify every 1)");
    if (rebuild && !neighbor->dist_check)
      error->all(FLERR, "fix hlpm/nve rebuild needs neigh_modify check yes (the positions at the last build)");
    if (rebuild && neighbor->includegroup)
      error->all(FLERR, "fix hlpm/nve rebuild: no neigh_modify include (its check covers the group's atoms only)");
    for (int i = 0; rebuild && i < modify->nfix; ++i)
      if (modify->fix[i] != this && modify->fix[i]->time_integrate)
        error->all(FLERR, "fix hlpm/nve rebuild: fix {} moves atoms too, which the bound on the drift does not see",
                   modify->fix[i]->id);
    watched.clear();  // (an unseen ID that names no fix, yet, is no error: it can only cost a pass)
    for (int i = 0; i < modify->nfix; ++i) {
      Fix *fix = modify->fix[i];
      if (fix == this || !(modify->fmask[i] & END_OF_STEP)) continue;
      if (std::find(unseen.begin(), unseen.end(), fix->id) == unseen.end()) watched.push_back(fix);
    }
  }

  void reset_dt() override
  {
    dtv = update->dt;
    dtf = 0.5 * update->dt * force->ftm2v;
  }

  void initial_integrate(int) override
  {
    const double vmax2 = owed ? step<2>() : step<1>();
    owed = false;
    if (!rebuild) return;
    double all;
    MPI_Allreduce(&vmax2, &all, 1, MPI_DOUBLE, MPI_MAX, world);
    if (neighbor->lastcall != built) {  // built since the last drift: displacements count from there
      built = neighbor->lastcall;
      moved = 0.0;
      double far = neighbor->skin;  // the largest |coordinate| an atom can reach (the box, reset at a build, plus the skin)
      for (int d = 0; d < 3; ++d) far = std::max(far, std::max(std::fabs(domain->boxlo[d]), std::fabs(domain->boxhi[d])) + neighbor->skin);
      slop = DBL_EPSILON * far;
    }
    moved += dtv * std::sqrt(all) + slop;
    if (update->ntimestep == update->firststep + 1 || moved > 0.5 * neighbor->skin * (1.0 - 1e-9)) look();
  }

  void final_integrate() override
  {
    if (seen(update->ntimestep)) kick();
    else owed = true;
  }

  void post_run() override
  {
    if (owed) kick();
    owed = false;
  }

 private:
  double dtv = 0.0, dtf = 0.0;
  bool flat = false, rebuild = false;
  bool owed = false;                 // step n's second half kick waits for step n + 1
  bigint built = -1;                 // neighbor->lastcall at the last drift
  double moved = 0.0;                // a bound on every atom's displacement since that build
  double slop = 0.0;                 // the most a drift's round-off adds beyond dt |v|, for that build's box
  std::vector<std::string> unseen;   // fixes whose end_of_step reads no velocity
  std::vector<Fix *> watched;        // every other fix with an end_of_step

  bool seen(bigint n) const
  {
    if (n == update->laststep || n == output->next) return true;
    for (Fix *fix : watched)
      if (n % fix->nevery == 0) return true;
    return false;
  }

  // KICKS half kicks (1, or 2 with the one owed), then the drift; returns the largest |v|^2
  template <int KICKS> double step()
  {
    double **x = atom->x, **v = atom->v, **f = atom->f, *mass = atom->mass;
    const int *type = atom->type, *mask = atom->mask, n = atom->nlocal, dims = flat ? 2 : 3;
    double vmax2 = 0.0;
    for (int i = 0; i < n; ++i) {
      if (!(mask[i] & groupbit)) continue;
      const double dtfm = dtf / mass[type[i]];
      if (flat) f[i][2] = v[i][2] = 0.0;
      double vsq = 0.0;
      for (int d = 0; d < dims; ++d) {
        for (int k = 0; k < KICKS; ++k) v[i][d] += dtfm * f[i][d];
        x[i][d] += dtv * v[i][d];
        vsq += v[i][d] * v[i][d];
      }
      vmax2 = std::max(vmax2, vsq);
    }
    return vmax2;
  }

  // LAMMPS' check: a rebuild at this step when some atom is more than skin / 2 from its position
  // at the last build (the same arithmetic as Neighbor::check_distance); else the bound restarts
  // from the largest displacement
  void look()
  {
    double **x = atom->x, **xhold = neighbor->get_xhold();
    const double trigger = 0.25 * neighbor->skin * neighbor->skin;
    double most = 0.0, all;
    for (int i = 0; i < atom->nlocal; ++i) {
      const double dx = x[i][0] - xhold[i][0], dy = x[i][1] - xhold[i][1], dz = x[i][2] - xhold[i][2];
      most = std::max(most, dx * dx + dy * dy + dz * dz);
    }
    MPI_Allreduce(&most, &all, 1, MPI_DOUBLE, MPI_MAX, world);
    if (all > trigger) next_reneighbor = update->ntimestep;
    else moved = std::sqrt(all);
  }

  // fix nve's final_integrate (with enforce2d's zeroing in 2D)
  void kick()
  {
    double **v = atom->v, **f = atom->f, *mass = atom->mass;
    const int *type = atom->type, *mask = atom->mask, n = atom->nlocal, dims = flat ? 2 : 3;
    for (int i = 0; i < n; ++i) {
      if (!(mask[i] & groupbit)) continue;
      const double dtfm = dtf / mass[type[i]];
      if (flat) f[i][2] = v[i][2] = 0.0;
      for (int d = 0; d < dims; ++d) v[i][d] += dtfm * f[i][d];
    }
  }
};

// fix ID group hlpm/conduct Nevery dt mC G1 [G2 ...] [source Q] [convection hA T_gas]
//     [scale N t1 f1 ... tN fN]: thermal
// conduction along the bonds (docs/physics.md#thermal-lattice).  At the start of every block of
// Nevery mechanical steps, i.e. in initial_integrate of steps 1, Nevery+1, 2 Nevery+1, ... (the
// steps n with (n - 1) % Nevery == 0, n the new step's number), each atom of the group advances
// its temperature, the per-atom property d_T (fix property/atom d_T ghost yes), by one
// forward-Euler step of dt (s): T += dt (sum_j G_t (T_j - T_i) + Q + hA (T_gas - T_i)) / mC, over
// its intact bonds of type t (a broken bond conducts nothing), every term from the temperatures
// before the step; atoms outside the group keep theirs (held).  The ghosts get the new
// temperatures at once (forward comm), so that bond_style hlpm/thermal's force pass of that same
// step and fix hlpm/break's check see them.  mC (J/K) is the atom's heat capacity, G_t (W/K) each
// bond type's conductance, Q (W) a heat source on each atom of the group (volumetric heating P_d
// times the atom's volume), hA (W/K) each atom's convection to a gas at T_gas (K; a face exposed
// to a fire: h_c times its tributary area).  mC, Q and hA are numbers or per-atom properties
// d_name (fix property/atom d_name; mC then > 0 on every atom of the group), so that one fix
// carries every flux of a step from the same temperatures (two fixes would split the step).
// scale: the sources' time table; heat step k (k = 1, 2, ...) multiplies every Q by f(t), t =
// (k - 1) dt the heating time at its start, f linear between the points (t increasing, s) and
// constant beyond them (a microwave switched on and off; forward Euler takes the rate at the
// step's start).  The reference engine's kernel is hlpm_lammps/thermal.py's Conduction; tests/test_thermal.py compares
// the two.
class FixHlpmConduct : public Fix {
 public:
  FixHlpmConduct(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
  {
    if (narg < 7) error->all(FLERR, "Illegal fix hlpm/conduct command: fix ID group hlpm/conduct Nevery dt mC|d_mC G1 [G2 ...] [source Q|d_Q] [convection hA|d_hA T_gas]");
    nevery = std::atoi(arg[3]);
    dt = std::atof(arg[4]);
    mC = 0.0;
    value(arg[5], mC, mC_name);
    source = hA = gas = 0.0;
    for (int k = 6; k < narg; k++) {
      if (std::strcmp(arg[k], "source") == 0 && k + 1 < narg) {
        value(arg[++k], source, source_name);
        continue;
      }
      if (std::strcmp(arg[k], "convection") == 0 && k + 2 < narg) {
        value(arg[++k], hA, hA_name);
        gas = std::atof(arg[++k]);
        continue;
      }
      if (std::strcmp(arg[k], "scale") == 0 && k + 1 < narg) {
        int n = std::atoi(arg[++k]);
        if (n < 1 || k + 2 * n >= narg) error->all(FLERR, "fix hlpm/conduct: scale N t1 f1 ... tN fN");
        for (int p = 0; p < n; p++) {
          scale_t.push_back(std::atof(arg[++k]));
          scale_f.push_back(std::atof(arg[++k]));
          if (p && scale_t[p] <= scale_t[p - 1]) error->all(FLERR, "fix hlpm/conduct: scale times must increase");
        }
        continue;
      }
      G.push_back(std::atof(arg[k]));
    }
    if (nevery <= 0 || dt <= 0.0 || (mC_name.empty() && mC <= 0.0))
      error->all(FLERR, "fix hlpm/conduct: Nevery, dt and mC must be > 0");
    if ((int) G.size() != atom->nbondtypes) error->all(FLERR, "fix hlpm/conduct: one conductance per bond type");
    comm_forward = 1;
    comm_reverse = 1;
    nmax = 0;
    heat = nullptr;
  }

  ~FixHlpmConduct() override { memory->destroy(heat); }

  int setmask() override { return INITIAL_INTEGRATE; }

  void initial_integrate(int) override
  {
    if ((update->ntimestep - 1) % nevery) return;  // ntimestep: the step now begun
    T = double_property(atom, error, "T", "fix hlpm/conduct");
    if (atom->nmax > nmax) {
      nmax = atom->nmax;
      memory->destroy(heat);
      memory->create(heat, nmax, "hlpm/conduct:heat");
    }
    comm->forward_comm(this);  // the ghosts' temperatures
    int nall = atom->nlocal + atom->nghost;
    for (int i = 0; i < nall; i++) heat[i] = 0.0;
    int **bl = neighbor->bondlist;
    for (int n = 0; n < neighbor->nbondlist; n++) {
      int i = bl[n][0], j = bl[n][1], t = bl[n][2];
      if (t <= 0) continue;
      double q = G[t - 1] * (T[j] - T[i]);
      heat[i] += q;
      heat[j] -= q;
    }
    if (force->newton_bond) comm->reverse_comm(this);  // the ghosts' shares to their owners
    int *mask = atom->mask;
    double *Q = per_atom(source_name), *H = per_atom(hA_name), *M = per_atom(mC_name);
    double factor = source_factor(((update->ntimestep - 1) / nevery) * dt);
    for (int i = 0; i < atom->nlocal; i++) {
      if (!(mask[i] & groupbit)) continue;
      double q = factor * (Q ? Q[i] : source), h = H ? H[i] : hA, c = M ? M[i] : mC;
      if (c <= 0.0) error->one(FLERR, "fix hlpm/conduct: heat capacity d_{} <= 0 on atom {}", mC_name, atom->tag[i]);
      T[i] += dt * (heat[i] + q + h * (gas - T[i])) / c;
    }
    comm->forward_comm(this);  // the ghosts follow (bond_style hlpm/thermal reads them)
  }

  int pack_forward_comm(int n, int *list, double *buf, int, int *) override
  {
    for (int i = 0; i < n; i++) buf[i] = T[list[i]];
    return n;
  }

  void unpack_forward_comm(int n, int first, double *buf) override
  {
    for (int i = 0; i < n; i++) T[first + i] = buf[i];
  }

  int pack_reverse_comm(int n, int first, double *buf) override
  {
    for (int i = 0; i < n; i++) buf[i] = heat[first + i];
    return n;
  }

  void unpack_reverse_comm(int n, int *list, double *buf) override
  {
    for (int i = 0; i < n; i++) heat[list[i]] += buf[i];
  }

 private:
  double dt, mC, source, hA, gas;
  std::vector<double> scale_t, scale_f;  // the sources' time table (heating time s, factor)

  // the sources' factor at heating time t (the start of this heat step): linear between the
  // table's points, constant beyond them, 1 without a table
  double source_factor(double t) const
  {
    int n = (int) scale_t.size();
    if (!n) return 1.0;
    if (t <= scale_t[0]) return scale_f[0];
    if (t >= scale_t[n - 1]) return scale_f[n - 1];
    int p = (int) (std::upper_bound(scale_t.begin(), scale_t.end(), t) - scale_t.begin());
    double w = (t - scale_t[p - 1]) / (scale_t[p] - scale_t[p - 1]);
    return scale_f[p - 1] + w * (scale_f[p] - scale_f[p - 1]);
  }

  std::string source_name, hA_name, mC_name;  // per-atom properties in place of the numbers

  static void value(const char *arg, double &number, std::string &name)
  {
    if (std::strncmp(arg, "d_", 2) == 0) name = arg + 2;
    else number = std::atof(arg);
  }

  double *per_atom(const std::string &name)
  {
    return name.empty() ? nullptr : double_property(atom, error, name, "fix hlpm/conduct");
  }
  std::vector<double> G;
  double *T = nullptr, *heat;
  int nmax;
};

// bond_style hlpm/thermal; bond_coeff t K r0 alpha T_ref [soften N T1 f1 ... TN fN]: harmonic,
// E = K f(Tbar) (r - r_t)^2, with the rest length following the bond's temperature,
// r_t = r0 (1 + alpha (Tbar - T_ref)), Tbar = (T_i + T_j) / 2 and T the per-atom property d_T
// (thermal strain, docs/physics.md#thermal-lattice).  soften: the stiffness's factor against
// temperature, f piecewise linear in Tbar through the N >= 1 points (T_k, f_k), T_k strictly
// increasing, f_k >= 0, and constant beyond the first and the last point (f = f_1 for Tbar <= T_1,
// f_N for Tbar >= T_N); without it f = 1.  The force is -dE/dr at fixed temperatures,
// F = -2 K f(Tbar) (r - r_t) along the bond (> 0 pushing apart), as single() gives it too; the
// tables go into restart files with the coefficients.  rest_length() gives fix hlpm/break r_t.
class BondHlpmThermal : public Bond {
 public:
  BondHlpmThermal(LAMMPS *lmp) : Bond(lmp) {}

  ~BondHlpmThermal() override
  {
    if (allocated) {
      memory->destroy(setflag);
      memory->destroy(k);
      memory->destroy(r0);
      memory->destroy(alpha);
      memory->destroy(tref);
    }
  }

  void compute(int eflag, int vflag) override
  {
    ev_init(eflag, vflag);
    double *T = temperatures();
    double **x = atom->x, **f = atom->f;
    int **bl = neighbor->bondlist;
    int nlocal = atom->nlocal, newton = force->newton_bond;
    for (int n = 0; n < neighbor->nbondlist; n++) {
      int i1 = bl[n][0], i2 = bl[n][1], t = bl[n][2];
      double dx = x[i1][0] - x[i2][0], dy = x[i1][1] - x[i2][1], dz = x[i1][2] - x[i2][2];
      double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      double dr = r - rest_length(t, T[i1], T[i2]);
      double rk = stiffness(t, T[i1], T[i2]) * dr;
      double fbond = r > 0.0 ? -2.0 * rk / r : 0.0;
      double ebond = eflag ? rk * dr : 0.0;
      if (newton || i1 < nlocal) {
        f[i1][0] += dx * fbond;
        f[i1][1] += dy * fbond;
        f[i1][2] += dz * fbond;
      }
      if (newton || i2 < nlocal) {
        f[i2][0] -= dx * fbond;
        f[i2][1] -= dy * fbond;
        f[i2][2] -= dz * fbond;
      }
      if (evflag) ev_tally(i1, i2, nlocal, newton, ebond, fbond, dx, dy, dz);
    }
  }

  void coeff(int narg, char **arg) override
  {
    const char *usage = "bond_coeff for hlpm/thermal: type K r0 alpha T_ref [soften N T1 f1 ... TN fN]";
    if (narg != 5 && !(narg >= 9 && std::strcmp(arg[5], "soften") == 0)) error->all(FLERR, usage);
    std::vector<double> Ts, fs;
    if (narg > 5) {
      int npt = std::atoi(arg[6]);
      if (npt < 1 || narg != 7 + 2 * npt) error->all(FLERR, usage);
      for (int m = 0; m < npt; m++) {
        Ts.push_back(std::atof(arg[7 + 2 * m]));
        fs.push_back(std::atof(arg[8 + 2 * m]));
        if (fs.back() < 0.0) error->all(FLERR, "bond_coeff for hlpm/thermal: soften factors must be >= 0");
        if (m > 0 && !(Ts[m] > Ts[m - 1])) error->all(FLERR, "bond_coeff for hlpm/thermal: soften temperatures must increase");
      }
    }
    if (!allocated) allocate();
    int lo, hi;
    utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, lo, hi, error);
    for (int t = lo; t <= hi; t++) {
      k[t] = std::atof(arg[1]);
      r0[t] = std::atof(arg[2]);
      alpha[t] = std::atof(arg[3]);
      tref[t] = std::atof(arg[4]);
      softT[t] = Ts;
      softf[t] = fs;
      setflag[t] = 1;
    }
  }

  double equilibrium_distance(int t) override { return r0[t]; }

  // coefficients, then per type the table's point count (int) and its T_k and f_k
  void write_restart(FILE *fp) override
  {
    int n = atom->nbondtypes;
    for (double *v : {k, r0, alpha, tref}) std::fwrite(&v[1], sizeof(double), n, fp);
    for (int t = 1; t <= n; t++) {
      int npt = (int) softT[t].size();
      std::fwrite(&npt, sizeof(int), 1, fp);
      std::fwrite(softT[t].data(), sizeof(double), npt, fp);
      std::fwrite(softf[t].data(), sizeof(double), npt, fp);
    }
  }

  void read_restart(FILE *fp) override
  {
    allocate();
    int n = atom->nbondtypes;
    for (double *v : {k, r0, alpha, tref}) read_shared(lmp, fp, &v[1], n);
    for (int t = 1; t <= n; t++) {
      int npt = 0;
      read_shared(lmp, fp, &npt, 1);
      softT[t].resize(npt);
      softf[t].resize(npt);
      read_shared(lmp, fp, softT[t].data(), npt);
      read_shared(lmp, fp, softf[t].data(), npt);
      setflag[t] = 1;
    }
  }

  double single(int t, double rsq, int i, int j, double &fforce) override
  {
    double *T = temperatures();
    double r = std::sqrt(rsq);
    double dr = r - rest_length(t, T[i], T[j]);
    double rk = stiffness(t, T[i], T[j]) * dr;
    fforce = r > 0.0 ? -2.0 * rk / r : 0.0;
    return rk * dr;
  }

  // r_t of a bond of type t between atoms at temperatures Ti and Tj (K): r0 (1 + alpha (Tbar - T_ref))
  double rest_length(int t, double Ti, double Tj) const
  {
    return r0[t] * (1.0 + alpha[t] * (0.5 * (Ti + Tj) - tref[t]));
  }

  // K f(Tbar) of a bond of type t between atoms at temperatures Ti and Tj (energy / distance^2)
  double stiffness(int t, double Ti, double Tj) const { return k[t] * soften(t, 0.5 * (Ti + Tj)); }

  // f(Tbar): 1 without a table, else piecewise linear through its points, clamped at both ends
  double soften(int t, double Tbar) const
  {
    const std::vector<double> &Ts = softT[t], &fs = softf[t];
    if (Ts.empty()) return 1.0;
    if (Tbar <= Ts.front()) return fs.front();
    if (Tbar >= Ts.back()) return fs.back();
    size_t m = std::upper_bound(Ts.begin(), Ts.end(), Tbar) - Ts.begin();  // Ts[m-1] <= Tbar < Ts[m]
    double w = (Tbar - Ts[m - 1]) / (Ts[m] - Ts[m - 1]);
    return fs[m - 1] + w * (fs[m] - fs[m - 1]);
  }

 private:
  double *k = nullptr, *r0 = nullptr, *alpha = nullptr, *tref = nullptr;
  std::vector<std::vector<double>> softT, softf;  // per type: the soften table's T_k and f_k

  void allocate()
  {
    allocated = 1;
    int n = atom->nbondtypes + 1;
    memory->create(k, n, "hlpm/thermal:k");
    memory->create(r0, n, "hlpm/thermal:r0");
    memory->create(alpha, n, "hlpm/thermal:alpha");
    memory->create(tref, n, "hlpm/thermal:tref");
    memory->create(setflag, n, "hlpm/thermal:setflag");
    for (int t = 0; t < n; t++) setflag[t] = 0;
    softT.assign(n, std::vector<double>());
    softf.assign(n, std::vector<double>());
  }

  double *temperatures() { return double_property(atom, error, "T", "bond_style hlpm/thermal"); }
};

// angle_style hlpm/cosine: E = K (cos theta - cos theta0)^2 (LAMMPS' cosine/squared form; angle_coeff
// T K theta0_deg).  hlpm_lammps' cheaper angular spring (interaction.angle_form = "cosine",
// docs/physics.md#angular-form): no acos per angle (a third of harmonic's time here), and the same
// stiffness as harmonic K_h (theta - theta0)^2 at theta0 when K = K_h / sin^2 theta0.  One division
// and one square root per angle (1 / (r1^2 r2^2) and its root), flat position and force arrays, and
// the centre atom's force summed over its consecutive angles before it is stored; in 2D the z terms
// (exact zeros) are not computed.
class AngleHlpmCosine : public Angle {
 public:
  AngleHlpmCosine(LAMMPS *lmp) : Angle(lmp) {}

  ~AngleHlpmCosine() override
  {
    if (allocated) {
      memory->destroy(setflag);
      memory->destroy(k);
      memory->destroy(theta0);
      memory->destroy(c0);
    }
  }

  void compute(int eflag, int vflag) override
  {
    ev_init(eflag, vflag);
    if (domain->dimension == 2) eval<2>(eflag);  // z is 0 throughout: its terms are exact zeros, skipped
    else eval<3>(eflag);
  }

  // In blocks of BLOCK angles: gather the arms, then the arithmetic over the block in loops the
  // compiler vectorises (no scatter in them), then add the forces in the list's order.  Each
  // angle's arithmetic is the same as one at a time; only the instructions that carry it change.
  static constexpr int BLOCK = 16;

  template <int DIM> void eval(int eflag)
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

  void coeff(int narg, char **arg) override
  {
    if (narg != 3) error->all(FLERR, "angle_coeff for hlpm/cosine: type K theta0 (degrees)");
    if (!allocated) allocate();
    int lo, hi;
    utils::bounds(FLERR, arg[0], 1, atom->nangletypes, lo, hi, error);
    for (int t = lo; t <= hi; t++) {
      k[t] = std::atof(arg[1]);
      theta0[t] = (M_PI / 180.0) * std::atof(arg[2]);  // as LAMMPS converts (DEG2RAD * degrees)
      c0[t] = std::cos(theta0[t]);
      setflag[t] = 1;
    }
  }

  double equilibrium_angle(int t) override { return theta0[t]; }

  void write_restart(FILE *fp) override
  {
    int n = atom->nangletypes;
    for (double *v : {k, theta0}) std::fwrite(&v[1], sizeof(double), n, fp);
  }

  void read_restart(FILE *fp) override
  {
    allocate();
    int n = atom->nangletypes;
    for (double *v : {k, theta0}) read_shared(lmp, fp, &v[1], n);
    for (int t = 1; t <= n; t++) {
      c0[t] = std::cos(theta0[t]);
      setflag[t] = 1;
    }
  }

  void write_data(FILE *fp) override
  {
    for (int t = 1; t <= atom->nangletypes; t++) std::fprintf(fp, "%d %.17g %.17g\n", t, k[t], theta0[t] * 180.0 / M_PI);
  }

  double single(int t, int i1, int i2, int i3) override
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

 private:
  double *k = nullptr, *theta0 = nullptr, *c0 = nullptr;

  void allocate()
  {
    allocated = 1;
    int n = atom->nangletypes + 1;
    memory->create(k, n, "hlpm/cosine:k");
    memory->create(theta0, n, "hlpm/cosine:theta0");
    memory->create(c0, n, "hlpm/cosine:c0");
    memory->create(setflag, n, "hlpm/cosine:setflag");
    for (int t = 0; t < n; t++) setflag[t] = 0;
  }
};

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
class BondHlpmHarmonic : public Bond {
 public:
  BondHlpmHarmonic(LAMMPS *lmp) : Bond(lmp) {}

  ~BondHlpmHarmonic() override
  {
    if (allocated) {
      memory->destroy(setflag);
      memory->destroy(k);
      memory->destroy(r0);
    }
  }

  // fix (checking bond type type, breaking past r^2 = cutsq) checks at this step's force pass
  void arm(FixHlpmBreak *fix, int type, double cutsq)
  {
    if (step != update->ntimestep) armed.clear();
    step = update->ntimestep;
    for (const auto &a : armed)
      if (a.type == type) error->all(FLERR, "bond_style hlpm/harmonic: two fix hlpm/break on bond type {}", type);
    armed.push_back({fix, type, cutsq});
  }

  void compute(int eflag, int vflag) override
  {
    ev_init(eflag, vflag);
    if (atom->x != paged[0] || neighbor->bondlist != paged[1] || neighbor->anglelist != paged[2]) pages();
    bool check = !armed.empty() && step == update->ntimestep;
    if (!check) {
      armed.clear();
      if (domain->dimension == 2) eval<2, false>(eflag);
      else eval<3, false>(eflag);
      return;
    }
    cut.assign(atom->nbondtypes + 1, std::numeric_limits<double>::infinity());
    for (const auto &a : armed) cut[a.type] = a.cutsq;
    cands.clear();
    if (domain->dimension == 2) eval<2, true>(eflag);
    else eval<3, true>(eflag);
    for (const auto &a : armed) a.fix->fused_check(cands);
    armed.clear();
    drop_gone(neighbor, cands);
    double *f = atom->f[0];
    const double *x = atom->x[0];
    int nlocal = atom->nlocal, newton = force->newton_bond;
    for (const auto &c : cands) {
      if (c.gone) continue;
      double del[3];
      for (int d = 0; d < 3; d++) del[d] = x[3 * c.b[0] + d] - x[3 * c.b[1] + d];
      if (domain->dimension == 2) one<2>(c.b[0], c.b[1], c.b[2], c.rsq, del, f, nlocal, newton, eflag);
      else one<3>(c.b[0], c.b[1], c.b[2], c.rsq, del, f, nlocal, newton, eflag);
    }
  }

  template <int DIM, bool CHECK> void eval(int eflag)
  {
    const double *__restrict x = atom->x[0];  // contiguous n x 3 (memory->create), as the bond list
    double *__restrict f = atom->f[0];
    int nb = neighbor->nbondlist, nlocal = atom->nlocal, newton = force->newton_bond;
    const int *bl = nb ? neighbor->bondlist[0] : nullptr;
    for (int n = 0; n < nb; n++) {
      int i1 = bl[3 * n], i2 = bl[3 * n + 1], t = bl[3 * n + 2];
      double del[3] = {0.0, 0.0, 0.0};
      for (int d = 0; d < DIM; d++) del[d] = x[3 * i1 + d] - x[3 * i2 + d];
      double rsq = del[0] * del[0] + del[1] * del[1];
      if (DIM == 3) rsq += del[2] * del[2];
      if (CHECK && rsq > cut[t]) {
        cands.push_back({n, {i1, i2, t}, rsq, rsq, false});
        continue;
      }
      one<DIM>(i1, i2, t, rsq, del, f, nlocal, newton, eflag);
    }
  }

  // a bond of type t at r^2 = rsq: its energy, and fbond = F / r, as bond_style harmonic computes them
  double law(int t, double rsq, double &fbond) const
  {
    double r = std::sqrt(rsq);
    double dr = r - r0[t];
    double rk = k[t] * dr;
    fbond = r > 0.0 ? -2.0 * rk / r : 0.0;
    return rk * dr;
  }

  // one bond's force (and energy and virial)
  template <int DIM>
  void one(int i1, int i2, int t, double rsq, const double *del, double *f, int nlocal, int newton, int eflag)
  {
    double fbond;
    double ebond = law(t, rsq, fbond);
    if (newton || i1 < nlocal)
      for (int d = 0; d < DIM; d++) f[3 * i1 + d] += del[d] * fbond;
    if (newton || i2 < nlocal)
      for (int d = 0; d < DIM; d++) f[3 * i2 + d] -= del[d] * fbond;
    if (evflag) ev_tally(i1, i2, nlocal, newton, eflag ? ebond : 0.0, fbond, del[0], del[1], del[2]);
  }

  void coeff(int narg, char **arg) override
  {
    if (narg != 3) error->all(FLERR, "bond_coeff for hlpm/harmonic: type K r0");
    if (!allocated) allocate();
    int lo, hi;
    utils::bounds(FLERR, arg[0], 1, atom->nbondtypes, lo, hi, error);
    for (int t = lo; t <= hi; t++) {
      k[t] = utils::numeric(FLERR, arg[1], false, lmp);
      r0[t] = utils::numeric(FLERR, arg[2], false, lmp);
      setflag[t] = 1;
    }
  }

  double equilibrium_distance(int t) override { return r0[t]; }

  void write_restart(FILE *fp) override
  {
    int n = atom->nbondtypes;
    for (double *v : {k, r0}) std::fwrite(&v[1], sizeof(double), n, fp);
  }

  void read_restart(FILE *fp) override
  {
    allocate();
    int n = atom->nbondtypes;
    for (double *v : {k, r0}) read_shared(lmp, fp, &v[1], n);
    for (int t = 1; t <= n; t++) setflag[t] = 1;
  }

  void write_data(FILE *fp) override
  {
    for (int t = 1; t <= atom->nbondtypes; t++) std::fprintf(fp, "%d %.17g %.17g\n", t, k[t], r0[t]);
  }

  double single(int t, double rsq, int, int, double &fforce) override { return law(t, rsq, fforce); }

  void *extract(const char *str, int &dim) override
  {
    dim = 1;
    if (std::strcmp(str, "k") == 0) return (void *) k;
    if (std::strcmp(str, "r0") == 0) return (void *) r0;
    return nullptr;
  }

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
  std::vector<Candidate> cands;  // this check's candidates, in the bond list's order
  const void *paged[3] = {nullptr, nullptr, nullptr};  // x, the bond and the angle list when pages() last ran

  // huge pages for the arrays of every step's passes (a grown array is a new one: again then)
  void pages()
  {
    size_t n = atom->nmax, nl = atom->nlocal;
    for (double **a : {atom->x, atom->v, atom->f})
      if (a) huge_pages(a[0], 3 * n * sizeof(double));
    huge_pages(neighbor->get_xhold() ? neighbor->get_xhold()[0] : nullptr, 3 * nl * sizeof(double));
    huge_pages(atom->type, n * sizeof(int));
    huge_pages(atom->mask, n * sizeof(int));
    if (neighbor->nbondlist) huge_pages(neighbor->bondlist[0], 3 * (size_t) neighbor->nbondlist * sizeof(int));
    if (neighbor->nanglelist) huge_pages(neighbor->anglelist[0], 4 * (size_t) neighbor->nanglelist * sizeof(int));
    paged[0] = atom->x;
    paged[1] = neighbor->bondlist;
    paged[2] = neighbor->anglelist;
  }

  void allocate()
  {
    allocated = 1;
    int n = atom->nbondtypes + 1;
    memory->create(k, n, "hlpm/harmonic:k");
    memory->create(r0, n, "hlpm/harmonic:r0");
    memory->create(setflag, n, "hlpm/harmonic:setflag");
    for (int t = 0; t < n; t++) setflag[t] = 0;
  }
};

// fix hlpm/break's uses of the bond styles (which have to be complete here)
void FixHlpmBreak::init()
{
  thermal = dynamic_cast<BondHlpmThermal *>(force->bond);  // hybrid sub-styles: not found, r^2 it is
  fused = dynamic_cast<BondHlpmHarmonic *>(force->bond);
  if (fused && contactsq >= cutsq)  // a pair broken at the force pass would be in contact at once
    error->all(FLERR, "fix hlpm/break with bond_style hlpm/harmonic needs a contact cut-off below Rmax");
}

void FixHlpmBreak::arm_fused()
{
  fused->arm(this, btype, cutsq);
}

double FixHlpmBreak::mechanical(int i1, int i2) const
{
  double ratio = thermal->equilibrium_distance(btype) / thermal->rest_length(btype, T[i1], T[i2]);
  return ratio * ratio;
}

}    // namespace

extern "C" {
typedef void *(lammpsplugin_factory2)(void *, int, char **);
typedef struct {
  const char *version, *style, *name, *info, *author;
  union {
    void *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;
} lammpsplugin_t;
typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);

static void *creator(void *lmp, int argc, char **argv)
{
  return (void *) new FixHlpmBreak((LAMMPS *) lmp, argc, argv);
}

static void *conduct_creator(void *lmp, int argc, char **argv)
{
  return (void *) new FixHlpmConduct((LAMMPS *) lmp, argc, argv);
}

static void *thermal_bond_creator(void *lmp)
{
  return (void *) new BondHlpmThermal((LAMMPS *) lmp);
}

static void *harmonic_bond_creator(void *lmp)
{
  return (void *) new BondHlpmHarmonic((LAMMPS *) lmp);
}

static void *cosine_angle_creator(void *lmp)
{
  return (void *) new AngleHlpmCosine((LAMMPS *) lmp);
}

static void *nve_creator(void *lmp, int argc, char **argv)
{
  return (void *) new FixHlpmNve((LAMMPS *) lmp, argc, argv);
}

static void *sum_creator(void *lmp, int argc, char **argv)
{
  return (void *) new FixHlpmSum((LAMMPS *) lmp, argc, argv);
}

void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  lammpsplugin_t p;
  p.version = HLPM_LAMMPS_VERSION;
  p.style = "fix";
  p.name = "hlpm/break";
  p.info = "bond breaking with an exact energy count (hlpm_lammps)";
  p.author = "hlpm_lammps";
  p.creator.v2 = (lammpsplugin_factory2 *) &creator;
  p.handle = handle;
  (*(lammpsplugin_regfunc) regfunc)(&p, lmp);
  p.name = "hlpm/conduct";
  p.info = "thermal conduction along the bonds (hlpm_lammps)";
  p.creator.v2 = (lammpsplugin_factory2 *) &conduct_creator;
  (*(lammpsplugin_regfunc) regfunc)(&p, lmp);
  p.style = "bond";
  p.name = "hlpm/thermal";
  p.info = "harmonic bond whose rest length follows its temperature (hlpm_lammps)";
  p.creator.v1 = (void *) &thermal_bond_creator;
  (*(lammpsplugin_regfunc) regfunc)(&p, lmp);
  p.name = "hlpm/harmonic";
  p.info = "bond_style harmonic with fix hlpm/break's stretch check in its force pass (hlpm_lammps)";
  p.creator.v1 = (void *) &harmonic_bond_creator;
  (*(lammpsplugin_regfunc) regfunc)(&p, lmp);
  p.style = "angle";
  p.name = "hlpm/cosine";
  p.info = "angular spring K (cos theta - cos theta0)^2 (hlpm_lammps)";
  p.creator.v1 = (void *) &cosine_angle_creator;
  (*(lammpsplugin_regfunc) regfunc)(&p, lmp);
  p.style = "fix";
  p.name = "hlpm/sum";
  p.info = "the sum of a variable over every step, restart-able (hlpm_lammps)";
  p.creator.v2 = (lammpsplugin_factory2 *) &sum_creator;
  (*(lammpsplugin_regfunc) regfunc)(&p, lmp);
  p.name = "hlpm/nve";
  p.info = "fix nve in one pass per step (hlpm_lammps)";
  p.creator.v2 = (lammpsplugin_factory2 *) &nve_creator;
  (*(lammpsplugin_regfunc) regfunc)(&p, lmp);
}
}

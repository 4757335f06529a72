// fix hlpm/break: the bond-breaking check of hlpm_lammps (fix_hlpm_break.h says what it does).

#include "fix_hlpm_break.h"

#include "bond_hlpm_harmonic.h"
#include "bond_hlpm_thermal.h"

#include "angle.h"
#include "atom.h"
#include "bond.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neighbor.h"
#include "update.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <utility>

using namespace LAMMPS_NS;
using namespace FixConst;
using HLPM::Candidate;
using HLPM::distsq;

namespace {

constexpr double TIE = 1e-9;  // relative window of the stretch measure s within which candidates tie
constexpr const char *STYLE = "fix hlpm/break";

// a fixed pseudo-random order of bonds (splitmix64 of the two IDs): tied bonds of a symmetric
// lattice break in parallel, not one chain at a time as an order by ID would make them
uint64_t rank(tagint a, tagint b)
{
  uint64_t lo = (uint64_t) std::min(a, b), hi = (uint64_t) std::max(a, b);
  uint64_t z = (lo << 32) + hi + 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// the name of a per-atom property argument d_name ("" when arg is not one)
std::string property(const char *arg)
{
  if (std::strncmp(arg, "d_", 2) != 0 || !arg[2]) return std::string();
  return std::string(arg + 2);
}

}    // namespace

FixHlpmBreak::FixHlpmBreak(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg), topology(lmp), contact(lmp)
{
  const char *usage = "Illegal fix hlpm/break command: fix ID group hlpm/break Nevery btype Rmax [contact Rc] [log|append FILE] "
                      "[burn d_Tb [expose d_hA d_hAx]] [compress Rmin] [angles theta_c theta_t]";
  if (narg < 6) error->all(FLERR, usage);
  nevery = HLPM::integer(lmp, STYLE, "Nevery", arg[3]);
  btype = HLPM::integer(lmp, STYLE, "btype", arg[4]);
  double rmax = HLPM::number(lmp, STYLE, "Rmax", arg[5]);
  if (nevery <= 0 || rmax <= 0.0) error->all(FLERR, "fix hlpm/break: Nevery and Rmax must be > 0");
  if (btype < 1 || btype > atom->nbondtypes) error->all(FLERR, "fix hlpm/break: invalid bond type {}", btype);
  cutsq = rmax * rmax;
  contactsq = -1.0;
  logfile = nullptr;
  for (int iarg = 6; iarg < narg; iarg += 2) {
    if (iarg + 1 >= narg) error->all(FLERR, usage);
    if (std::strcmp(arg[iarg], "contact") == 0) {
      double rc = HLPM::number(lmp, STYLE, "contact Rc", arg[iarg + 1]);
      if (rc < 0.0) error->all(FLERR, "fix hlpm/break: contact needs Rc >= 0");
      contactsq = rc * rc;
    } else if (std::strcmp(arg[iarg], "log") == 0 || std::strcmp(arg[iarg], "append") == 0) {
      bool fresh_log = arg[iarg][0] == 'l';
      if (comm->me == 0) {
        if (fresh_log) {
          FILE *head = std::fopen(arg[iarg + 1], "w");
          if (head) {
            std::fputs("# step id1 id2 (bond broken at this step; ids 1-based)\n", head);
            std::fclose(head);
          }
        }
        logfile = std::fopen(arg[iarg + 1], "a");  // O_APPEND: other writers (the driver) may append too
        if (!logfile) error->one(FLERR, "fix hlpm/break: cannot open its log file {}", arg[iarg + 1]);
      }
      logging = 1;
    } else if (std::strcmp(arg[iarg], "compress") == 0) {
      double rmin = HLPM::number(lmp, STYLE, "compress Rmin", arg[iarg + 1]);
      if (rmin <= 0.0 || rmin >= rmax) error->all(FLERR, "fix hlpm/break: compress needs 0 < Rmin < Rmax");
      compsq = rmin * rmin;
    } else if (std::strcmp(arg[iarg], "angles") == 0) {
      if (iarg + 2 >= narg) error->all(FLERR, usage);
      theta_lo = HLPM::number(lmp, STYLE, "angles theta_c", arg[iarg + 1]);
      theta_hi = HLPM::number(lmp, STYLE, "angles theta_t", arg[iarg + 2]);
      if (!(theta_lo >= 0.0 && theta_lo < theta_hi && theta_hi <= M_PI))
        error->all(FLERR, "fix hlpm/break: angles needs 0 <= theta_c < theta_t <= pi (radians)");
      clipping = true;
      iarg++;
    } else if (std::strcmp(arg[iarg], "burn") == 0) {
      burn_name = property(arg[iarg + 1]);
      if (burn_name.empty()) error->all(FLERR, "fix hlpm/break: burn takes a per-atom property d_name");
    } else if (std::strcmp(arg[iarg], "expose") == 0) {
      if (iarg + 2 >= narg) error->all(FLERR, usage);
      hA_name = property(arg[iarg + 1]);
      hAx_name = property(arg[iarg + 2]);
      if (hA_name.empty() || hAx_name.empty()) error->all(FLERR, "fix hlpm/break: expose takes per-atom properties d_hA d_hAx");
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
}

FixHlpmBreak::~FixHlpmBreak()
{
  memory->destroy(best);
  memory->destroy(partner);
  memory->destroy(vel);
  memory->destroy(burnt);
  if (logfile) std::fclose(logfile);
}

int FixHlpmBreak::setmask()
{
  return POST_INTEGRATE | POST_NEIGHBOR | PRE_FORCE;
}

// a run's set-up (pre yes) at a step this fix checks: the force pass sets the bonds past Rmax
// aside and applies them after the others, unchecked, as the fused check did at that step, so
// that a run resumed from a restart written there sums each atom's forces in the same order as
// the run that went on (a pass after a check breaks nothing that the check left)
void FixHlpmBreak::setup_pre_force(int)
{
  if (fused && update->ntimestep % nevery == 0) fused->arm(nullptr, btype, cutsq);
}

// every neighbour-list build, a run's set-up included (a set-up with pre no builds none): the
// pairs broken before it are in the pair lists now
void FixHlpmBreak::setup_post_neighbor()
{
  contact.rebuilt();
}

void FixHlpmBreak::post_neighbor()
{
  contact.rebuilt();
}

void FixHlpmBreak::init()
{
  if (!force->bond) error->all(FLERR, "fix hlpm/break needs a bond style");
  HLPM::refuse_hybrid(lmp, STYLE);
  if (force->special_lj[2] != 1.0 || force->special_lj[3] != 1.0 || force->special_coul[2] != 1.0 ||
      force->special_coul[3] != 1.0)
    error->all(FLERR, "fix hlpm/break needs special_bonds weights of 1 for 1-3 and 1-4 neighbours (it edits the 1-2 "
               "lists alone)");
  thermal = dynamic_cast<BondHlpmThermal *>(force->bond);
  fused = dynamic_cast<BondHlpmHarmonic *>(force->bond);
  if (fused && contactsq >= cutsq)  // a pair broken at the force pass would be in contact at once
    error->all(FLERR, "fix hlpm/break with bond_style hlpm/harmonic needs a contact cut-off below Rmax");
}

void FixHlpmBreak::post_integrate()
{
  bigint step = update->ntimestep;
  bool check = (step % nevery == 0);
  contact.start();  // (pairs broken at the last force pass, when fused, join the pending ones)
  if (!check) {
    if (contactsq >= 0.0 && contact.near_after_comm(contactsq)) next_reneighbor = step;
    return;
  }
  bool early = !burn_name.empty() || compsq > 0.0;  // checks that run here, on the positions after the drift
  if (!fused || early) comm->forward_comm();  // (the Verlet comm comes after post_integrate)
  grow();
  ready = false;
  T = Tb = nullptr;
  if (thermal) thermal->sites();  // (keyword rest: mechanical() reads the sites)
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
    fused->arm(this, btype, cutsq);
  } else {
    std::vector<Candidate> cands = collect();
    active = stretch(mine, cands) || active;
    HLPM::drop_gone(neighbor, cands);
    if (clipping) active = clip(mine) || active;
    finish(mine, active);
  }
  if (contactsq < 0.0) return;
  bool near = (fused && !early) ? contact.near_after_comm(contactsq)  // the ghosts' positions are the last step's here
                                : contact.near(contactsq);
  if (near) next_reneighbor = step;
}

void FixHlpmBreak::fused_check(std::vector<Candidate> &cands)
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
void FixHlpmBreak::finish(const double *mine, bool active)
{
  bigint step = update->ntimestep;
  if (!active) return;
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

void FixHlpmBreak::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  double list[6] = {(double) ntotal, (double) nangles, released, (double) nburnt, (double) ncrushed, (double) nclipped};
  HLPM::write_fix_record(fp, STYLE, list, 6);
}

void FixHlpmBreak::restart(char *buf)
{
  double list[6];
  HLPM::read_fix_record(lmp, STYLE, buf, list, 6);
  ntotal = (bigint) list[0];
  nangles = (bigint) list[1];
  released = list[2];
  nburnt = (bigint) list[3];
  ncrushed = (bigint) list[4];
  nclipped = (bigint) list[5];
}

double FixHlpmBreak::compute_vector(int n)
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

int FixHlpmBreak::pack_forward_comm(int n, int *list, double *buf, int, int *)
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

void FixHlpmBreak::unpack_forward_comm(int n, int first, double *buf)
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

int FixHlpmBreak::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) buf[m++] = commflag == 1 ? best[i] : ubuf(partner[i]).d;
  return m;
}

void FixHlpmBreak::unpack_reverse_comm(int n, int *list, double *buf)
{
  for (int i = 0; i < n; i++) {
    int j = list[i];
    if (commflag == 1) best[j] = std::max(best[j], buf[i]);
    else pick(j, (tagint) ubuf(buf[i]).i);
  }
}

// the per-atom work arrays (best, partner, vel, burnt) and the pending pairs
double FixHlpmBreak::memory_usage()
{
  double bytes = (double) nmax * (sizeof(double) + sizeof(tagint) + 3 * sizeof(double) + sizeof(int));
  bytes += contact.memory_usage();
  bytes += (double) logged.capacity() * sizeof(tagint);
  return bytes;
}

double *FixHlpmBreak::per_atom(const std::string &name)
{
  if (name.empty()) error->all(FLERR, "fix hlpm/break: burn and expose take per-atom properties d_name");
  return HLPM::double_property(atom, error, name, STYLE);
}

void FixHlpmBreak::grow()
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
// (account() and the angles' power read them): once per check, and only once something goes
void FixHlpmBreak::prepare()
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

bool FixHlpmBreak::ours(const int *b) const
{
  if (b[2] != btype) return false;
  if (igroup == 0) return true;  // group all: no mask to read
  int *mask = atom->mask;
  return (mask[b[0]] & groupbit) && (mask[b[1]] & groupbit);
}

// (r0_t / r_t)^2 of a bond of type btype at its end atoms' d_T: s = r^2 times this
double FixHlpmBreak::mechanical(int i1, int i2) const
{
  double ratio = thermal->equilibrium_distance(btype) / thermal->rest_length(btype, i1, i2, T[i1], T[i2]);
  return ratio * ratio;
}

// a bond of ours whose stretch measure s exceeds Rmax^2; rsq its r^2
bool FixHlpmBreak::candidate(const int *b, double &s, double &rsq) const
{
  if (!ours(b)) return false;
  rsq = distsq(atom->x, b[0], b[1]);
  s = thermal ? rsq * mechanical(b[0], b[1]) : rsq;  // (hlpm/harmonic, rest or not, checks in its force pass)
  return s > cutsq;
}

// the energy, the half-kick power and the log line of a bond being removed (list entry b)
void FixHlpmBreak::account(const int *b, double rsq, double half_dt, double *mine)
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
  if (contactsq >= 0.0) contact.broke(i1, i2);
}

// this check's stretch candidates among the bonds left (the unfused check's scan)
std::vector<Candidate> FixHlpmBreak::collect() const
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
bool FixHlpmBreak::stretch(double *mine, std::vector<Candidate> &cands)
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
    if (j >= 0 && partner[j] == tag[i]) topology.forget_bond(i, partner[i], btype);
  }
  if (atom->nangles && force->angle)
    mine[0] += remove_angles_on(half_dt, mine[2], [this](int a, int b) { return mutual(a, b); });
  return true;
}

void FixHlpmBreak::pick(int i, tagint t)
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

bool FixHlpmBreak::mutual(int i, int j) const
{
  return partner[i] == atom->tag[j] && partner[j] == atom->tag[i];
}

// the angles on a broken bond (gone(a, b): the bond between local or ghost atoms a and b has
// broken) out of the angle list and the topology (Topology::remove_angles_where)
double FixHlpmBreak::remove_angles_on(double half_dt, double &counted, const std::function<bool(int, int)> &gone)
{
  return topology.remove_angles_where(vel, half_dt, counted, [&](const int *a) { return gone(a[0], a[1]) || gone(a[1], a[2]); });
}

// this check's broken pairs, gathered on rank 0 and appended to the log in ID order
void FixHlpmBreak::write_log(bigint step)
{
  std::vector<tagint> all = HLPM::gather_pairs(lmp, logged, false);
  logged.clear();
  if (comm->me != 0 || all.empty()) return;
  std::vector<std::pair<tagint, tagint>> pairs;
  for (size_t k = 0; k < all.size(); k += 2) pairs.emplace_back(all[k], all[k + 1]);
  std::sort(pairs.begin(), pairs.end());
  for (const auto &p : pairs) std::fprintf(logfile, BIGINT_FORMAT " " TAGINT_FORMAT " " TAGINT_FORMAT "\n", step, p.first, p.second);
  std::fflush(logfile);
}

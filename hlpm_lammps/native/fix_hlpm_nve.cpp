// fix hlpm/nve: fix nve's velocity Verlet in one pass per step, and the rebuild decisions of
// neigh_modify every 1 delay 0 check yes (fix_hlpm_nve.h).

#include "fix_hlpm_nve.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "modify.h"
#include "neighbor.h"
#include "output.h"
#include "update.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
constexpr int NEVER = 1000000000;  // neighbor->every while the fix decides: a step count no run reaches
}

FixHlpmNve::FixHlpmNve(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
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

FixHlpmNve::~FixHlpmNve()
{
  if (deck_every && neighbor && neighbor->every == NEVER) neighbor->every = deck_every;  // LAMMPS' own check again
}

int FixHlpmNve::setmask()
{
  return INITIAL_INTEGRATE | FINAL_INTEGRATE | POST_RUN;
}

void FixHlpmNve::init()
{
  reset_dt();
  flat = domain->dimension == 2;
  if (atom->rmass_flag) error->all(FLERR, "fix hlpm/nve: per-type masses only (an atom style without rmass)");
  if (rebuild) {
    if (domain->box_change && (domain->xperiodic || domain->yperiodic || (!flat && domain->zperiodic)))
      error->all(FLERR, "fix hlpm/nve rebuild: a periodic box that changes needs LAMMPS' own check (fix nve)");
    bool taken = deck_every && neighbor->every == NEVER;
    if ((!taken && neighbor->every != 1) || neighbor->delay != 0 || !neighbor->dist_check)
      error->all(FLERR, "fix hlpm/nve rebuild makes the decisions of neigh_modify every 1 delay 0 check yes, which the "
                 "deck must set (it has every {} delay {} check {})", taken ? 1 : neighbor->every, neighbor->delay,
                 neighbor->dist_check ? "yes" : "no");
    if (neighbor->includegroup)
      error->all(FLERR, "fix hlpm/nve rebuild: no neigh_modify include (its check covers the group's atoms only)");
    for (int i = 0; i < modify->nfix; ++i)
      if (modify->fix[i] != this && modify->fix[i]->time_integrate)
        error->all(FLERR, "fix hlpm/nve rebuild: fix {} moves atoms too, which the bound on the drift does not see",
                   modify->fix[i]->id);
    if (!taken) deck_every = neighbor->every;
    // a run: this fix decides (modify->init() runs before neighbor->init(), which reads every);
    // minimize, PRD, NEB and the like set every themselves (they save and force it before
    // modify->init(), and this fix's initial_integrate does not run for them): left as they set it
    if (update->whichflag == 1) neighbor->every = NEVER;
  }
  watched.clear();  // (an unseen ID that names no fix, yet, is no error: it can only cost a pass)
  for (int i = 0; i < modify->nfix; ++i) {
    Fix *fix = modify->fix[i];
    if (fix == this || !(modify->fmask[i] & END_OF_STEP)) continue;
    if (std::find(unseen.begin(), unseen.end(), fix->id) == unseen.end()) watched.push_back(fix);
  }
}

void FixHlpmNve::reset_dt()
{
  dtv = update->dt;
  dtf = 0.5 * update->dt * force->ftm2v;
}

void FixHlpmNve::initial_integrate(int)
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

void FixHlpmNve::final_integrate()
{
  if (seen(update->ntimestep)) kick();
  else owed = true;
}

void FixHlpmNve::post_run()
{
  if (owed) kick();
  owed = false;
}

bool FixHlpmNve::seen(bigint n) const
{
  if (n == update->laststep || n == output->next) return true;
  for (Fix *fix : watched)
    if (n % fix->nevery == 0) return true;
  return false;
}

// KICKS half kicks (1, or 2 with the one owed), then the drift; returns the largest |v|^2
template <int KICKS> double FixHlpmNve::step()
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
void FixHlpmNve::look()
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
void FixHlpmNve::kick()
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

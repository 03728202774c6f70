// The `liquidbridge` fix. Syntax (README, "LIGGGHTS fix"):
//   fix ID group liquidbridge surface_tension S contact_angle T1 .. Tn
//       [capillary LAW] [viscous NORMAL TANGENTIAL | viscous off] [viscosity ETA]
//       [rupture CRITERION] [dynamic_rupture yes|no] [formation film|contact] [min_gap_factor F]
//       [film_thickness H | liquid_content PERCENT | liquid_content_per_particle PERCENT | liquid_volume L]
//       [liquid_density RHO]
//       [walls MESH_ID ...] [wall_contact_angle T] [wall_film H] [wire_radius R1 .. Rm]
//       [radii R1 ...]
//       [transfer parabola|young-laplace] [transfer_points N] [reach F]

#include "fix_liquid_bridge.h"

#include <mpi.h>

#include <cstring>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_mesh_surface.h"
#include "fix_neighlist_mesh.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "tri_mesh.h"
#include "update.h"

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {

// Bridges per atom the exchange buffer holds at first; it grows when an atom holds more.
const int EXCHANGE_BRIDGES_AT_START = 32;
// Per element: the wall's film thickness (m) and its liquid (m3): the film and the wall's shares
// of the bridges it holds, spread over the wall by area, so that a mesh dump sums to the wall's
// part of the fraction retained.
const char *ELEMENT_PROPERTIES[2] = {"liquid_film", "liquid_volume"};

// A panic inside the core ends the run as any LIGGGHTS error does, with its message.
void core_failed(void *ctx, const char *message) { static_cast<Error *>(ctx)->one(FLERR, message); }

// Element t of a wall (ctx: its MeshLists) as the core reads it: its id, nodes and normal, and
// the nodes' velocities.
int mesh_element(void *ctx, int t, double *out) {
  const FixLiquidBridge::MeshLists *lists = static_cast<const FixLiquidBridge::MeshLists *>(ctx);
  for (int k = 0; k < 3; k++) lists->mesh->node(t, k, out + 3 * k);
  lists->mesh->surfaceNorm(t, out + 9);
  return lists->mesh->id(t);
}

const int *mesh_listed(void *ctx, int t, int *n) {
  const std::vector<int> &near = static_cast<const FixLiquidBridge::MeshLists *>(ctx)->candidates->get_contact_list(t);
  *n = static_cast<int>(near.size());
  return near.empty() ? NULL : &near[0];
}

void mesh_velocities(void *ctx, int t, double *out) {
  const FixLiquidBridge::MeshLists *lists = static_cast<const FixLiquidBridge::MeshLists *>(ctx);
  for (int k = 0; k < 3; k++)
    for (int d = 0; d < 3; d++) out[3 * k + d] = lists->node_v[t][k][d];
}

int map_tag(void *ctx, int tag) { return static_cast<LAMMPS *>(ctx)->atom->map(tag); }

int closest_image_in(void *ctx, int i, int j) { return static_cast<LAMMPS *>(ctx)->domain->closest_image(i, j); }

}  // namespace

FixLiquidBridge::FixLiquidBridge(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg),
      core(wetdem_fix_new()),
      forwarding(WETDEM_FORWARD_LIQUID),
      reach(0.0),
      list(NULL),
      peratom(NULL),
      exported(-1),
      outputs_stale(true),
      atoms_left(false),
      totals_step(-1) {
  if (!atom->sphere_flag || !atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Fix liquidbridge needs atom_style sphere (radius, mass, omega, torque)");
  if (atom->map_style == 0)
    error->all(FLERR, "Fix liquidbridge needs an atom map (atom_modify map array)");
  wetdem_on_failure(&core_failed, error);

  // The arguments after the style name are the core's to parse and check (src/liggghts/ffi/arguments.rs).
  if (wetdem_fix_configure(core, arg + 3, narg - 3, atom->ntypes, message, sizeof(message)) != 0)
    error->all(FLERR, (std::string("Illegal fix liquidbridge command: ") + message).c_str());
  // The reach widens no neighbour list: bridged pairs are found through the atom map and bridged
  // walls in the core's grid, and the films that form new bridges are thinner than the skin.
  reach = wetdem_fix_reach(core);
  for (int k = 0; k < wetdem_fix_wall_count(core); k++) wall_ids.push_back(wetdem_fix_wall_id(core, k));
  find_walls();

  peratom_flag = 1;
  size_peratom_cols = WETDEM_OUTPUT_COLUMNS;
  peratom_freq = 1;
  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 7;
  global_freq = 1;
  extscalar = 0;
  extvector = 0;
  restart_global = 1;
  restart_peratom = 1;
  create_attribute = 1;
  comm_forward = 2;

  grow_arrays(atom->nmax);
  atom->add_callback(0);
  atom->add_callback(1);
  for (int i = 0; i < atom->nlocal; i++) set_arrays(i);
  const WetdemAtoms atoms = atom_view();
  const WetdemRanks all = ranks();
  neighbor->register_contact_dist_factor(wetdem_fix_start(core, &atoms, &all));
  comm->maxexchange_fix += wetdem_fix_atom_record_size(0);
  reserve_exchange(EXCHANGE_BRIDGES_AT_START);
}

// LIGGGHTS sizes its exchange buffer from comm->maxexchange_fix at the start of every exchange.
void FixLiquidBridge::reserve_exchange(int bridges) {
  if (bridges <= exchange_bridges) return;
  comm->maxexchange_fix += wetdem_fix_atom_record_size(bridges) - wetdem_fix_atom_record_size(exchange_bridges);
  exchange_bridges = bridges;
}

void FixLiquidBridge::setup_pre_exchange() { pre_exchange(); }

void FixLiquidBridge::pre_exchange() { reserve_exchange(wetdem_fix_most_bridges_per_atom(core)); }

FixLiquidBridge::~FixLiquidBridge() {
  comm->maxexchange_fix -= wetdem_fix_atom_record_size(exchange_bridges);
  atom->delete_callback(id, 0);
  atom->delete_callback(id, 1);
  memory->destroy(peratom);
  wetdem_fix_free(core);
}

// A wall whose fix mesh/surface was removed (unfix) after the first run is gone for good: its
// bridges rupture at the next step and its liquid stays booked to it, as when the native engine
// removes a wall (the feed bin's plate pulled out at release).
void FixLiquidBridge::find_walls() {
  const bool first = walls.empty();
  walls.resize(wall_ids.size(), NULL);
  for (size_t k = 0; k < wall_ids.size(); k++) {
    Fix *found = modify->find_fix_id(wall_ids[k].c_str());
    FixMeshSurface *mesh = found ? dynamic_cast<FixMeshSurface *>(found) : NULL;
    if (!mesh && first) {
      snprintf(message, sizeof(message),
               "Illegal fix liquidbridge command: keyword 'walls': '%s' is not the ID of a fix mesh/surface",
               wall_ids[k].c_str());
      error->all(FLERR, message);
    }
    if (!mesh && walls[k] && comm->me == 0) {
      snprintf(message, sizeof(message),
               "Fix liquidbridge: wall '%s' was removed: its bridges rupture, its liquid stays booked to it",
               wall_ids[k].c_str());
      error->message(FLERR, message);
    }
    walls[k] = mesh;
  }
}

int FixLiquidBridge::setmask() { return POST_FORCE | PRE_EXCHANGE; }

void FixLiquidBridge::init() {
  if (force->newton_pair) error->all(FLERR, "Fix liquidbridge needs 'newton off' (as granular LIGGGHTS runs do)");
  find_walls();
  for (size_t k = 0; k < walls.size(); k++) {
    if (!walls[k]) continue;
    if (!walls[k]->meshNeighlist()) {
      snprintf(message, sizeof(message),
               "Fix liquidbridge: wall '%s' is not used by any fix wall/gran (its neighbour list finds the wall contacts)",
               wall_ids[k].c_str());
      error->all(FLERR, message);
    }
    TriMesh *mesh = walls[k]->triMesh();
    for (int p = 0; p < 2; p++)
      if (!mesh->prop().getElementProperty<ScalarContainer<double> >(ELEMENT_PROPERTIES[p]))
        mesh->prop().addElementProperty<ScalarContainer<double> >(ELEMENT_PROPERTIES[p], "comm_exchange_borders",
                                                                   "frame_invariant", "restart_no");
  }
  set_wall_areas();

  int irequest = neighbor->request(this);
  neighbor->requests[irequest]->pair = 0;
  neighbor->requests[irequest]->fix = 1;
  neighbor->requests[irequest]->half = 0;
  neighbor->requests[irequest]->gran = 1;
}

void FixLiquidBridge::init_list(int, NeighList *ptr) { list = ptr; }

// A bridged partner must be a ghost: within the reach times the largest contact distance. And
// LIGGGHTS sends granular ghosts only within about half the ghost cutoff plus the atom's radius
// (the contact point of two touching spheres lies between them): the factor 2 undoes that halving.
double FixLiquidBridge::extend_cut_ghost() { return 2.0 * reach * (neighbor->cutneighmax - neighbor->skin); }

void FixLiquidBridge::setup(int vflag) {
  set_wall_areas();
  post_force(vflag);
}

// This rank's elements of every present wall, for the core's sums over all ranks.
void FixLiquidBridge::set_wall_areas() {
  std::vector<double> elements;
  std::vector<int> present(walls.size(), 0);
  for (size_t w = 0; w < walls.size(); w++) {
    if (!walls[w]) continue;
    present[w] = 1;
    TriMesh *mesh = walls[w]->triMesh();
    for (int t = 0; t < mesh->sizeLocal(); t++) {
      const double record[3] = {static_cast<double>(mesh->id(t)), static_cast<double>(w), mesh->areaElem(t)};
      elements.insert(elements.end(), record, record + 3);
    }
  }
  const WetdemRanks all = ranks();
  wetdem_fix_set_wall_areas(core, elements.empty() ? NULL : &elements[0], static_cast<int>(elements.size() / 3),
                            present.empty() ? NULL : &present[0], &all);
}

// LIGGGHTS's arrays and the fix's as the core reads them.
WetdemAtoms FixLiquidBridge::atom_view() {
  const bool periodic = domain->xperiodic || domain->yperiodic || domain->zperiodic;
  WetdemAtoms atoms;
  atoms.nlocal = atom->nlocal;
  atoms.tag = atom->tag;
  atoms.type = atom->type;
  atoms.mask = atom->mask;
  atoms.groupbit = groupbit;
  atoms.x = atom->x;
  atoms.v = atom->v;
  atoms.omega = atom->omega;
  atoms.f = atom->f;
  atoms.torque = atom->torque;
  atoms.radius = atom->radius;
  atoms.rmass = atom->rmass;
  atoms.fix = peratom;
  atoms.map = &map_tag;
  atoms.closest_image = periodic ? &closest_image_in : NULL;
  atoms.ctx = lmp;
  return atoms;
}

// The collectives the core asks for (ctx: the fix).
void FixLiquidBridge::allreduce(void *ctx, double *values, int n, int op) {
  MPI_Allreduce(MPI_IN_PLACE, values, n, MPI_DOUBLE, op == 0 ? MPI_SUM : MPI_MAX, static_cast<FixLiquidBridge *>(ctx)->world);
}

void FixLiquidBridge::allgather_counts(void *ctx, int n, int *counts) {
  MPI_Allgather(&n, 1, MPI_INT, counts, 1, MPI_INT, static_cast<FixLiquidBridge *>(ctx)->world);
}

void FixLiquidBridge::allgatherv(void *ctx, const double *mine, int n, const int *counts, double *all) {
  FixLiquidBridge *fix = static_cast<FixLiquidBridge *>(ctx);
  std::vector<int> offsets(fix->comm->nprocs, 0);
  for (size_t p = 1; p < offsets.size(); p++) offsets[p] = offsets[p - 1] + counts[p - 1];
  MPI_Allgatherv(const_cast<double *>(mine), n, MPI_DOUBLE, all, const_cast<int *>(counts), &offsets[0], MPI_DOUBLE,
                 fix->world);
}

void FixLiquidBridge::forward(void *ctx, int what) {
  FixLiquidBridge *fix = static_cast<FixLiquidBridge *>(ctx);
  fix->forwarding = what;
  fix->comm->forward_comm_fix(fix);
}

WetdemRanks FixLiquidBridge::ranks() {
  WetdemRanks all;
  all.nprocs = comm->nprocs;
  all.allreduce = &allreduce;
  all.allgather_counts = &allgather_counts;
  all.allgatherv = &allgatherv;
  all.forward = &forward;
  all.ctx = this;
  return all;
}

// Each wall's elements as LIGGGHTS's wall neighbour lists give atoms to them.
std::vector<WetdemWall> FixLiquidBridge::wall_views() {
  std::vector<WetdemWall> views(walls.size());
  mesh_lists.resize(walls.size());
  for (size_t w = 0; w < walls.size(); w++) {
    WetdemWall &view = views[w];
    view.present = walls[w] != NULL;
    if (!walls[w]) continue;
    MeshLists &lists = mesh_lists[w];
    lists.mesh = walls[w]->triMesh();
    lists.candidates = walls[w]->meshNeighlist();
    MultiVectorContainer<double, 3, 3> *node_v =
        lists.mesh->prop().getElementProperty<MultiVectorContainer<double, 3, 3> >("v");
    lists.node_v = node_v ? node_v->begin() : NULL;
    view.nelements = lists.mesh->sizeLocal() + lists.mesh->sizeGhost();
    // Most elements have no atom near: found here, they cost the core no call.
    lists.listed.clear();
    for (int t = 0; t < view.nelements; t++)
      if (!lists.candidates->get_contact_list(t).empty()) lists.listed.push_back(t);
    view.element = &mesh_element;
    view.velocities = lists.node_v ? &mesh_velocities : NULL;
    view.listed = &mesh_listed;
    view.listed_elements = lists.listed.empty() ? NULL : &lists.listed[0];
    view.nlisted = static_cast<int>(lists.listed.size());
    view.ctx = &lists;
  }
  return views;
}

void FixLiquidBridge::post_force(int) {
  WetdemNeighbours neighbours;
  neighbours.inum = list->inum;
  neighbours.ilist = list->ilist;
  neighbours.numneigh = list->numneigh;
  neighbours.firstneigh = list->firstneigh;
  neighbours.neighmask = NEIGHMASK;
  const std::vector<WetdemWall> views = wall_views();
  WetdemStep step;
  // Verlet::setup calls post_force again at the start of every run: forces only, then.
  step.advance = update->setupflag == 0;
  step.recount = outputs_stale;
  step.rebuilt = neighbor->ago == 0;
  step.atoms_left = atoms_left;
  step.integrated = 0;
  for (int k = 0; k < modify->nfix; k++)
    if (strncmp(modify->fix[k]->style, "nve", 3) == 0) step.integrated |= modify->fix[k]->groupbit;
  step.step = update->ntimestep;
  step.dt = update->dt;
  step.cutoff = neighbor->cutneighmax;
  step.skin = neighbor->skin;
  step.contact_distance_factor = neighbor->contactDistanceFactor;
  step.neighbours = &neighbours;
  step.walls = views.empty() ? NULL : &views[0];
  step.nwalls = static_cast<int>(views.size());
  const WetdemAtoms atoms = atom_view();
  const WetdemRanks all = ranks();
  const int stop = wetdem_fix_post_force(core, &atoms, &step, &all, message, sizeof(message));
  if (stop == WETDEM_STOP_ALL) error->all(FLERR, message);
  if (stop == WETDEM_STOP_ONE) error->one(FLERR, message);
  atoms_left = false;
  outputs_stale = false;
  refresh_wall_films();
}

// The walls' films and liquid as per-element properties, for LIGGGHTS's mesh dumps.
void FixLiquidBridge::refresh_wall_films() {
  for (size_t w = 0; w < walls.size(); w++) {
    if (!walls[w]) continue;
    TriMesh *mesh = walls[w]->triMesh();
    ScalarContainer<double> *film = mesh->prop().getElementProperty<ScalarContainer<double> >(ELEMENT_PROPERTIES[0]);
    ScalarContainer<double> *held = mesh->prop().getElementProperty<ScalarContainer<double> >(ELEMENT_PROPERTIES[1]);
    const double h = wetdem_fix_wall_film(core, static_cast<int>(w));
    const double per_area = wetdem_fix_wall_liquid_per_area(core, static_cast<int>(w));
    const int n = mesh->sizeLocal() + mesh->sizeGhost();
    for (int t = 0; t < n; t++) {
      (*film)(t) = h;
      (*held)(t) = per_area * mesh->areaElem(t);
    }
  }
}

double FixLiquidBridge::compute_scalar() { return compute_vector(0) + compute_vector(1); }

double FixLiquidBridge::compute_vector(int n) {
  if (totals_step != update->ntimestep) {
    totals_step = update->ntimestep;
    const WetdemAtoms atoms = atom_view();
    const WetdemRanks all = ranks();
    wetdem_fix_totals(core, &atoms, &all, totals);
  }
  return totals[n];
}

void FixLiquidBridge::grow_arrays(int nmax) {
  outputs_stale = true;
  memory->grow(peratom, nmax, WETDEM_ATOM_COLUMNS, "liquidbridge:peratom");
  array_atom = peratom;
}

// With delflag LIGGGHTS overwrites j because it leaves this rank: by exchange (packed just
// before) or deleted (fix delete, delete_atoms ...), whose liquid the ledger books as removed.
// AtomVec::copy has already overwritten atom->tag[j] with i's tag: j's own is in own_tag.
void FixLiquidBridge::copy_arrays(int i, int j, int delflag) {
  const double *gone = peratom[j];
  if (delflag && j != exported && j < atom->nlocal && gone[WETDEM_COLUMN_LIQUID] >= 0.0)
    wetdem_fix_atom_deleted(core, static_cast<int>(gone[WETDEM_COLUMN_OWN_TAG]), gone[WETDEM_COLUMN_LIQUID]);
  exported = -1;
  memcpy(peratom[j], peratom[i], WETDEM_ATOM_COLUMNS * sizeof(double));
}

// New atoms (fix insert/*, create_atoms) get their initial liquid at the next step, once their
// radius and mass are set.
void FixLiquidBridge::set_arrays(int i) {
  outputs_stale = true;
  for (int c = 0; c < WETDEM_ATOM_COLUMNS; c++) peratom[i][c] = 0.0;
  peratom[i][WETDEM_COLUMN_LIQUID] = -1.0;
  peratom[i][WETDEM_COLUMN_OWN_TAG] = -1.0;
}

int FixLiquidBridge::pack_exchange(int i, double *buf) {
  exported = i;
  atoms_left = true;
  // The bridges stay here too: a partner of this rank still needs them; the next step forgets
  // those left with no atom here.
  const WetdemAtoms atoms = atom_view();
  const int n = wetdem_fix_pack_atom(core, &atoms, i, buf, wetdem_fix_atom_record_size(exchange_bridges));
  if (n < 0) error->one(FLERR, "Fix liquidbridge: an atom holds more bridges than the exchange buffer was grown for");
  return n;
}

int FixLiquidBridge::unpack_atom(int i, const double *buf) {
  outputs_stale = true;
  const WetdemAtoms atoms = atom_view();
  const int n = wetdem_fix_unpack_atom(core, &atoms, i, buf, message, sizeof(message));
  if (n < 0) error->one(FLERR, message);
  return n;
}

int FixLiquidBridge::unpack_exchange(int nlocal, double *buf) { return unpack_atom(nlocal, buf); }

// A restart record is its size, then the atom's record; LIGGGHTS sized it by size_restart(i).
int FixLiquidBridge::pack_restart(int i, double *buf) {
  const WetdemAtoms atoms = atom_view();
  const int n = wetdem_fix_pack_atom(core, &atoms, i, buf + 1, size_restart(i) - 1);
  if (n < 0) error->one(FLERR, "Fix liquidbridge: an atom's bridges changed while LIGGGHTS wrote the restart file");
  buf[0] = 1 + n;
  return 1 + n;
}

void FixLiquidBridge::unpack_restart(int nlocal, int nth) {
  double *extra = atom->extra[nlocal];
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[m]);
  unpack_atom(nlocal, extra + m + 1);
}

int FixLiquidBridge::size_restart(int i) { return 1 + wetdem_fix_atom_record_size_of(core, atom->tag[i]); }

// The largest record of any atom on any rank (rank 0 writes it into the file's header).
int FixLiquidBridge::maxsize_restart() {
  int mine = 1 + wetdem_fix_atom_record_size(wetdem_fix_most_bridges_per_atom(core)), most = 0;
  MPI_Allreduce(&mine, &most, 1, MPI_INT, MPI_MAX, world);
  return most;
}

void FixLiquidBridge::write_restart(FILE *fp) {
  std::vector<double> data(4 + walls.size());
  const WetdemRanks all = ranks();
  const int n = wetdem_fix_restart_record(core, &all, &data[0]);
  if (comm->me != 0) return;
  const int size = static_cast<int>(n * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(&data[0], sizeof(double), n, fp);
}

void FixLiquidBridge::restart(char *buf) {
  if (wetdem_fix_restart(core, reinterpret_cast<double *>(buf), comm->me, message, sizeof(message)) != 0)
    error->all(FLERR, message);
}

// The columns the core forwards (WETDEM_FORWARD_*). LIGGGHTS 3.8's Comm::forward_comm_fix expects
// the values per atom back, not the total.
int FixLiquidBridge::forwarded(int *first) const {
  *first = forwarding == WETDEM_FORWARD_SCALES ? WETDEM_COLUMN_SCALE : WETDEM_COLUMN_LIQUID;
  return forwarding == WETDEM_FORWARD_SCALES ? 1 : 2;
}

int FixLiquidBridge::pack_comm(int n, int *sendlist, double *buf, int, int *) {
  int first;
  const int width = forwarded(&first);
  for (int k = 0; k < n; k++) memcpy(buf + width * k, peratom[sendlist[k]] + first, width * sizeof(double));
  return width;
}

void FixLiquidBridge::unpack_comm(int n, int begin, double *buf) {
  int first;
  const int width = forwarded(&first);
  for (int k = 0; k < n; k++) memcpy(peratom[begin + k] + first, buf + width * k, width * sizeof(double));
}

double FixLiquidBridge::memory_usage() { return atom->nmax * WETDEM_ATOM_COLUMNS * sizeof(double); }

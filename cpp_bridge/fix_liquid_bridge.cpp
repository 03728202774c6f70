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

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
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

// Per-atom outputs: liquid, film thickness, bridges, liquid in them, their liquid as if ruptured.
const int OUTPUT_COLUMNS = WETDEM_OUTPUT_COLUMNS;
// Bridges per atom the exchange buffer holds at first; it grows when an atom holds more.
const int EXCHANGE_BRIDGES_AT_START = 32;
// How much thicker than at the start of a run the films may grow before the neighbour lists no
// longer cover them (list_films).
const double FILM_GROWTH = 4.0;
// Per element: the wall's film thickness (m) and the liquid it holds (m3, film x element area).
const char *ELEMENT_PROPERTIES[2] = {"liquid_film", "liquid_volume"};
enum { COMM_LIQUID, COMM_SCALE };

// A panic inside the core ends the run as any LIGGGHTS error does, with its message.
void core_failed(void *ctx, const char *message) { static_cast<Error *>(ctx)->one(FLERR, message); }

int tag_is_local(void *ctx, int tag) {
  Atom *atom = static_cast<Atom *>(ctx);
  int i = atom->map(tag);
  return i >= 0 && i < atom->nlocal;
}

int tag_exists(void *ctx, int tag) { return static_cast<Atom *>(ctx)->map(tag) >= 0; }

int atom_index(void *ctx, int tag) { return static_cast<Atom *>(ctx)->map(tag); }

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

// What the core's particle passes call back into.
struct MapContext {
  Atom *atom;
  Domain *domain;
};

int map_tag(void *ctx, int tag) { return static_cast<MapContext *>(ctx)->atom->map(tag); }

int closest_image_in(void *ctx, int i, int j) { return static_cast<MapContext *>(ctx)->domain->closest_image(i, j); }

// The scale this step's formations may draw on an atom, as its owner decided it.
struct ScaleLookup {
  Atom *atom;
  const double *scale;
};

double scale_of_tag(void *ctx, int tag) {
  const ScaleLookup *lookup = static_cast<const ScaleLookup *>(ctx);
  const int i = lookup->atom->map(tag);
  return i >= 0 ? lookup->scale[i] : 1.0;
}

}  // namespace

FixLiquidBridge::FixLiquidBridge(LAMMPS *lmp, int narg, char **arg)
    : Fix(lmp, narg, arg),
      core(wetdem_fix_new()),
      reach(0.0),
      comm_mode(COMM_LIQUID),
      list(NULL),
      liquid_added(0.0),
      liquid(NULL),
      scale(NULL),
      film(NULL),
      nbridges(NULL),
      own_tag(NULL),
      outputs(NULL),
      exported(-1),
      totals_step(-1),
      atoms_last_step(0.0),
      outputs_stale(true),
      atoms_left(false) {
  if (!atom->sphere_flag || !atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Fix liquidbridge needs atom_style sphere (radius, mass, omega, torque)");
  if (atom->map_style == 0)
    error->all(FLERR, "Fix liquidbridge needs an atom map (atom_modify map array)");
  wetdem_on_failure(&core_failed, error);

  // The reach widens no neighbour list: bridged pairs are found through the atom map and bridged
  // walls in the core's grid, and the films that form new bridges are thinner than the skin.
  parse(narg, arg);

  peratom_flag = 1;
  size_peratom_cols = OUTPUT_COLUMNS;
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
  comm_forward = 3;

  grow_arrays(atom->nmax);
  atom->add_callback(0);
  atom->add_callback(1);
  for (int i = 0; i < atom->nlocal; i++) set_arrays(i);
  decide_charge_film();
  list_films();
  // An atom's exchange record: its liquid, then its packed bridges.
  comm->maxexchange_fix += 1 + wetdem_fix_packed_size_max(0);
  reserve_exchange(EXCHANGE_BRIDGES_AT_START);
}

// LIGGGHTS sizes its exchange buffer from comm->maxexchange_fix at the start of every exchange.
void FixLiquidBridge::reserve_exchange(int bridges) {
  if (bridges <= exchange_bridges) return;
  comm->maxexchange_fix += wetdem_fix_packed_size_max(bridges) - wetdem_fix_packed_size_max(exchange_bridges);
  exchange_bridges = bridges;
}

void FixLiquidBridge::setup_pre_exchange() { pre_exchange(); }

void FixLiquidBridge::pre_exchange() { reserve_exchange(wetdem_fix_most_bridges_per_atom(core)); }

FixLiquidBridge::~FixLiquidBridge() {
  comm->maxexchange_fix -= 1 + wetdem_fix_packed_size_max(exchange_bridges);
  atom->delete_callback(id, 0);
  atom->delete_callback(id, 1);
  memory->destroy(liquid);
  memory->destroy(scale);
  memory->destroy(film);
  memory->destroy(nbridges);
  memory->destroy(own_tag);
  memory->destroy(outputs);
  wetdem_fix_free(core);
}

// The arguments after the style name are the core's to parse and check (src/ffi/arguments.rs).
void FixLiquidBridge::parse(int narg, char **arg) {
  if (wetdem_fix_configure(core, arg + 3, narg - 3, atom->ntypes, message, sizeof(message)) != 0) {
    error->all(FLERR, (std::string("Illegal fix liquidbridge command: ") + message).c_str());
  }
  reach = wetdem_fix_reach(core);
  for (int k = 0; k < wetdem_fix_wall_count(core); k++) wall_ids.push_back(wetdem_fix_wall_id(core, k));
  find_walls();
  wall_liquid.assign(walls.size(), -1.0);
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
      char msg[300];
      snprintf(msg, sizeof(msg), "Illegal fix liquidbridge command: keyword 'walls': '%s' is not the ID of a fix mesh/surface",
               wall_ids[k].c_str());
      error->all(FLERR, msg);
    }
    if (!mesh && walls[k] && comm->me == 0) {
      char msg[300];
      snprintf(msg, sizeof(msg), "Fix liquidbridge: wall '%s' was removed: its bridges rupture, its liquid stays booked to it",
               wall_ids[k].c_str());
      error->message(FLERR, msg);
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
      char msg[300];
      snprintf(msg, sizeof(msg),
               "Fix liquidbridge: wall '%s' is not used by any fix wall/gran (its neighbour list finds the wall contacts)",
               wall_ids[k].c_str());
      error->all(FLERR, msg);
    }
    TriMesh *mesh = walls[k]->triMesh();
    for (int p = 0; p < 2; p++)
      if (!mesh->prop().getElementProperty<ScalarContainer<double> >(ELEMENT_PROPERTIES[p]))
        mesh->prop().addElementProperty<ScalarContainer<double> >(ELEMENT_PROPERTIES[p], "comm_exchange_borders",
                                                                   "frame_invariant", "restart_no");
  }
  compute_wall_areas();
  for (size_t k = 0; k < walls.size(); k++) {
    if (wall_liquid[k] < 0.0) {
      wall_liquid[k] = wetdem_fix_initial_wall_film(core) * wall_area[k];
      liquid_added += wall_liquid[k];
    }
  }
  sync_walls();

  int irequest = neighbor->request(this);
  neighbor->requests[irequest]->pair = 0;
  neighbor->requests[irequest]->fix = 1;
  neighbor->requests[irequest]->half = 0;
  neighbor->requests[irequest]->gran = 1;
}

void FixLiquidBridge::init_list(int, NeighList *ptr) { list = ptr; }

// The thickest wall film now.
double FixLiquidBridge::thickest_wall_film() const {
  double thickest = 0.0;
  for (size_t w = 0; w < walls.size(); w++) thickest = std::max(thickest, wetdem_fix_wall_film(core, static_cast<int>(w)));
  return thickest;
}

// New bridges form where films touch, so the neighbour lists (granular contact distance times
// LIGGGHTS's contact distance factor, plus the skin) must hold every pair and wall element within
// the films' reach: a film h_i and a wall film h_w are covered while h_i + h_w <= (factor - 1) r_i.
// The factor is set once, before LIGGGHTS sizes its lists, for films FILM_GROWTH times the
// initial ones; post_force stops a run whose films grow beyond it. Without atoms yet (inserted
// during the run) nothing bounds the films, and the lists reach as far as the bridges.
void FixLiquidBridge::list_films() {
  double *radius = atom->radius, *rmass = atom->rmass;
  const double wall_film = wetdem_fix_initial_wall_film(core);
  double ratio = 0.0, count = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    const double h = liquid[i] >= 0.0 ? film[i]
                                      : wetdem_fix_film_thickness(radius[i], wetdem_fix_initial_liquid(core, radius[i], rmass[i]));
    ratio = std::max(ratio, (h + wall_film) / radius[i]);
    count += 1.0;
  }
  double all[2] = {0.0, 0.0}, mine[2] = {ratio, count};
  MPI_Allreduce(&mine[0], &all[0], 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&mine[1], &all[1], 1, MPI_DOUBLE, MPI_SUM, world);
  neighbor->register_contact_dist_factor(all[1] > 0.0 ? 1.0 + FILM_GROWTH * all[0] : reach);
}

// Stops the run when a film outgrows what the neighbour lists cover (list_films).
void FixLiquidBridge::check_films_listed() {
  const double covered = neighbor->contactDistanceFactor - 1.0;
  const double wall_film = thickest_wall_film();
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit) || film[i] + wall_film <= covered * atom->radius[i]) continue;
    char msg[400];
    snprintf(msg, sizeof(msg),
             "Fix liquidbridge: at step " BIGINT_FORMAT " the film of atom %d (%g m, walls %g m) reaches beyond the "
             "neighbour lists (contact distance factor %g covers %g m for its radius %g m): new bridges could be "
             "missed; raise it with 'neigh_modify contact_distance_factor' to at least %g",
             update->ntimestep, atom->tag[i], film[i], wall_film, neighbor->contactDistanceFactor,
             covered * atom->radius[i], atom->radius[i], 1.0 + FILM_GROWTH * (film[i] + wall_film) / atom->radius[i]);
    error->one(FLERR, msg);
  }
}

// A bridged partner must be a ghost: within the reach times the largest contact distance. And
// LIGGGHTS sends granular ghosts only within about half the ghost cutoff plus the atom's radius
// (the contact point of two touching spheres lies between them): the factor 2 undoes that halving.
double FixLiquidBridge::extend_cut_ghost() { return 2.0 * reach * (neighbor->cutneighmax - neighbor->skin); }

void FixLiquidBridge::setup(int vflag) {
  compute_wall_areas();
  sync_walls();
  post_force(vflag);
}

// Every rank keeps a copy of every wall's liquid in the core.
void FixLiquidBridge::sync_walls() {
  for (size_t k = 0; k < walls.size(); k++) wetdem_fix_set_wall(core, static_cast<int>(k), wall_area[k], wall_liquid[k]);
}

// liquid_content: one film for the whole charge, from the group's particles when the fix is
// created, or from the first particles a group that was empty then receives.
void FixLiquidBridge::decide_charge_film() {
  if (!wetdem_fix_charge_pending(core)) return;
  double *radius = atom->radius, *rmass = atom->rmass;
  int *mask = atom->mask;
  std::vector<double> mine;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit) || liquid[i] >= 0.0) continue;
    mine.push_back(radius[i]);
    mine.push_back(rmass[i]);
  }
  const std::vector<double> all = gather(mine);
  if (all.empty()) return;
  wetdem_fix_set_charge(core, &all[0], static_cast<int>(all.size() / 2));
}

void FixLiquidBridge::initialise_new_liquid() {
  decide_charge_film();
  double *radius = atom->radius, *rmass = atom->rmass;
  int *mask = atom->mask;
  double added = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (liquid[i] >= 0.0) continue;
    liquid[i] = (mask[i] & groupbit) ? wetdem_fix_initial_liquid(core, radius[i], rmass[i]) : 0.0;
    film[i] = wetdem_fix_film_thickness(radius[i], liquid[i]);
    nbridges[i] = 0.0;
    own_tag[i] = atom->tag[i];
    added += liquid[i];
  }
  double added_all = 0.0;
  MPI_Allreduce(&added, &added_all, 1, MPI_DOUBLE, MPI_SUM, world);
  liquid_added += added_all;
}

void FixLiquidBridge::post_force(int) {
  // Verlet::setup calls post_force again at the start of every run: forces only, then.
  const bool advance = update->setupflag == 0;
  initialise_new_liquid();
  comm_mode = COMM_LIQUID;
  comm->forward_comm_fix(this);

  double count = atom->nlocal, natoms = 0.0;
  MPI_Allreduce(&count, &natoms, 1, MPI_DOUBLE, MPI_SUM, world);
  const bool deleted = natoms < atoms_last_step;
  if (deleted) check_tags_kept();
  if (advance) atoms_last_step = natoms;
  // Setup passes book nothing: the deleted atoms wait for the first advancing step.
  const int n_removed = advance ? static_cast<int>(removed_tags.size()) : 0;
  wetdem_fix_step_begin(core, n_removed ? &removed_tags[0] : NULL, n_removed ? &removed_liquid[0] : NULL, n_removed,
                        &tag_is_local, &tag_exists, atom, atoms_left ? 1 : 0, deleted ? 1 : 0);
  atoms_left = false;
  if (advance) {
    removed_tags.clear();
    removed_liquid.clear();
  }

  check_films_listed();
  pair_contacts();
  wall_contacts();
  if (advance) finish_step();
  refresh_outputs();
}

// Bridges, removals and ledgers are keyed by atom ID: `delete_atoms ... compress yes` renumbers
// the survivors, which would hand their bridges and liquid to other atoms.
void FixLiquidBridge::check_tags_kept() {
  int renumbered = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if (own_tag[i] >= 0 && own_tag[i] != atom->tag[i]) renumbered = 1;
  int any = 0;
  MPI_Allreduce(&renumbered, &any, 1, MPI_INT, MPI_MAX, world);
  if (any)
    error->all(FLERR,
               "Fix liquidbridge: atom IDs were renumbered (delete_atoms ... compress yes?); bridges are keyed by "
               "atom ID: delete atoms with 'compress no'");
}

// The core walks this rank's bridges in key order, finding both atoms through the atom map (each
// atom's sum runs over its partners in tag order, whatever the rank count), then the neighbour
// pairs whose films touch, for new bridges.
// The atoms as the core's passes read them; the core calls back with the atom map, and for
// periodic boxes the domain.
WetdemAtoms FixLiquidBridge::atom_view(void *context) {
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
  atoms.liquid = liquid;
  atoms.film = film;
  atoms.nbridges = nbridges;
  atoms.map = &map_tag;
  atoms.closest_image = periodic ? &closest_image_in : NULL;
  atoms.ctx = context;
  return atoms;
}

void FixLiquidBridge::pair_contacts() {
  MapContext context = {atom, domain};
  const WetdemAtoms atoms = atom_view(&context);
  wetdem_fix_pair_bridges(core, &atoms);

  WetdemNeighbours neighbours;
  neighbours.inum = list->inum;
  neighbours.ilist = list->ilist;
  neighbours.numneigh = list->numneigh;
  neighbours.firstneigh = list->firstneigh;
  neighbours.neighmask = NEIGHMASK;
  wetdem_fix_pair_formations(core, &atoms, &neighbours);
  check_overlaps();
}

// The native engine's stability guard: contact overlaps past the core's limit mean the time
// step is too coarse for the stiffness (forces are no longer the contact law's).
void FixLiquidBridge::check_overlaps() {
  double fraction;
  int tag_i, tag_j;
  if (!wetdem_fix_deepest_overlap(core, &fraction, &tag_i, &tag_j)) return;
  char msg[400];
  snprintf(msg, sizeof(msg),
           "Fix liquidbridge: at step " BIGINT_FORMAT " atoms %d and %d overlap by %.0f%% of the smaller radius, "
           "beyond %.0f%%: the timestep (%g s) is too large for the contact stiffness (use a fraction of the "
           "contact time: LIGGGHTS warns about the Rayleigh and Hertz times at 'run'), or atoms were created "
           "overlapping",
           update->ntimestep, tag_i, tag_j, 100.0 * fraction, 100.0 * wetdem_overlap_limit(), update->dt);
  error->one(FLERR, msg);
}

// Each atom's wall bridges act after its particle bridges, in wall order; the core finds each
// atom's closest element of a wall among those LIGGGHTS's wall neighbour lists give it and,
// for a bridged atom, in its own grid of the wall's elements, rebuilt with the lists.
void FixLiquidBridge::wall_contacts() {
  if (walls.empty()) return;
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
  MapContext context = {atom, domain};
  const WetdemAtoms atoms = atom_view(&context);
  wetdem_fix_wall_pass(core, &atoms, &views[0], static_cast<int>(views.size()), neighbor->ago == 0 ? 1 : 0,
                       neighbor->cutneighmax, neighbor->skin);
}

// Every rank gets all ranks' events, sorted by (wall, tag): sums over them are then bit for bit
// the same whatever the rank count.
std::vector<FixLiquidBridge::WallEvent> FixLiquidBridge::gather_sorted(const std::vector<WallEvent> &events) {
  std::vector<double> mine;
  for (size_t k = 0; k < events.size(); k++) {
    const double record[4] = {events[k].tag, events[k].wall, events[k].gain, events[k].demand};
    mine.insert(mine.end(), record, record + 4);
  }
  const std::vector<double> recv = gather(mine);
  std::vector<WallEvent> all(recv.size() / 4);
  for (size_t k = 0; k < all.size(); k++) {
    WallEvent e = {recv[4 * k], recv[4 * k + 1], recv[4 * k + 2], recv[4 * k + 3]};
    all[k] = e;
  }
  std::sort(all.begin(), all.end());
  return all;
}

// LIGGGHTS's own mesh area is summed in rank order; this one in element-id order.
void FixLiquidBridge::compute_wall_areas() {
  std::vector<WallEvent> elements;
  for (size_t w = 0; w < walls.size(); w++) {
    if (!walls[w]) continue;
    TriMesh *mesh = walls[w]->triMesh();
    for (int t = 0; t < mesh->sizeLocal(); t++) {
      WallEvent e = {static_cast<double>(mesh->id(t)), static_cast<double>(w), mesh->areaElem(t), 0.0};
      elements.push_back(e);
    }
  }
  const std::vector<WallEvent> all = gather_sorted(elements);
  // A removed wall keeps the area its liquid was spread over.
  wall_area.resize(walls.size(), 0.0);
  for (size_t w = 0; w < walls.size(); w++)
    if (walls[w]) wall_area[w] = 0.0;
  // Before the mesh is first distributed every rank holds all of it: count each element once.
  for (size_t k = 0; k < all.size(); k++)
    if (k == 0 || all[k].wall != all[k - 1].wall || all[k].tag != all[k - 1].tag)
      wall_area[static_cast<int>(all[k].wall)] += all[k].gain;
}

// The second half of the two-phase update (the core's recipe for ranks with newton off): each
// owner decides how much of its atoms' liquid this step's formations may draw and tells the
// ranks holding them as ghosts; walls are scaled and booked from all ranks' requests and changes.
void FixLiquidBridge::finish_step() {
  const int nlocal = atom->nlocal;
  wetdem_fix_owner_scales(core, atom->tag, liquid, nlocal, scale);
  comm_mode = COMM_SCALE;
  comm->forward_comm_fix(this);
  if (!walls.empty()) {
    std::vector<double> mine(4 * wetdem_fix_wall_request_count(core));
    if (!mine.empty()) wetdem_fix_wall_requests(core, &mine[0]);
    const std::vector<double> all = gather(mine);
    wetdem_fix_set_wall_requests(core, all.empty() ? NULL : &all[0], static_cast<int>(all.size() / 4));
  }
  ScaleLookup lookup = {atom, scale};
  const double lost_here = wetdem_fix_finish_step(core, &scale_of_tag, &lookup);

  double *radius = atom->radius;
  const int changes = wetdem_fix_change_count(core);
  for (int k = 0; k < changes; k++) {
    const int i = atom->map(wetdem_fix_change_tag(core, k));
    if (i < 0 || i >= nlocal) continue;
    liquid[i] = wetdem_fix_change_apply(core, k, liquid[i]);
    film[i] = wetdem_fix_film_thickness(radius[i], liquid[i]);
  }
  if (!walls.empty()) {
    std::vector<double> mine(4 * wetdem_fix_wall_change_count(core));
    if (!mine.empty()) wetdem_fix_wall_changes(core, &mine[0]);
    const std::vector<double> all = gather(mine);
    wetdem_fix_apply_wall_changes(core, all.empty() ? NULL : &all[0], static_cast<int>(all.size() / 4));
    for (size_t w = 0; w < walls.size(); w++) wall_liquid[w] = wetdem_fix_wall_liquid(core, static_cast<int>(w));
  }

  double lost = 0.0;
  MPI_Allreduce(&lost_here, &lost, 1, MPI_DOUBLE, MPI_SUM, world);
  if (lost > 0.0) {
    char msg[300];
    snprintf(msg, sizeof(msg),
             "Fix liquidbridge: %.0f bridge(s) lost their partner before rupturing (a particle beyond the ghost "
             "cutoff, a wall farther than the reach); raise the fix's 'reach' (now %g) or the neighbor skin",
             lost, reach);
    error->all(FLERR, msg);
  }
}

// Every rank gets all ranks' values, in rank order.
std::vector<double> FixLiquidBridge::gather(const std::vector<double> &mine) {
  const int count = static_cast<int>(mine.size());
  std::vector<int> counts(comm->nprocs), offsets(comm->nprocs, 0);
  MPI_Allgather(&count, 1, MPI_INT, &counts[0], 1, MPI_INT, world);
  int total = 0;
  for (int p = 0; p < comm->nprocs; p++) {
    offsets[p] = total;
    total += counts[p];
  }
  std::vector<double> all(total);
  if (total == 0) return all;
  std::vector<double> send(mine);
  send.push_back(0.0);  // a valid send buffer when this rank has none
  MPI_Allgatherv(&send[0], count, MPI_DOUBLE, &all[0], &counts[0], &offsets[0], MPI_DOUBLE, world);
  return all;
}

void FixLiquidBridge::refresh_outputs() {
  // An atom's bridge columns change only with the store or when the atom arrives here (they
  // travel with it when LIGGGHTS reorders its arrays): the core recounts them then.
  wetdem_fix_atom_outputs(core, &atom_index, atom, atom->nlocal, outputs_stale ? 1 : 0, liquid, film, outputs,
                          nbridges);
  outputs_stale = false;
  for (size_t w = 0; w < walls.size(); w++) {
    if (!walls[w]) continue;
    TriMesh *mesh = walls[w]->triMesh();
    ScalarContainer<double> *film = mesh->prop().getElementProperty<ScalarContainer<double> >(ELEMENT_PROPERTIES[0]);
    ScalarContainer<double> *held = mesh->prop().getElementProperty<ScalarContainer<double> >(ELEMENT_PROPERTIES[1]);
    const double h = wetdem_fix_wall_film(core, static_cast<int>(w));
    const int n = mesh->sizeLocal() + mesh->sizeGhost();
    for (int t = 0; t < n; t++) {
      (*film)(t) = h;
      (*held)(t) = h * mesh->areaElem(t);
    }
  }
}

void FixLiquidBridge::update_totals() {
  if (totals_step == update->ntimestep) return;
  totals_step = update->ntimestep;
  double local[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
  double bridges[4];
  wetdem_fix_totals(core, &tag_is_local, atom, bridges);
  local[0] = bridges[0];
  local[1] = bridges[1];
  local[3] = bridges[2];
  local[4] = bridges[3];
  for (int i = 0; i < atom->nlocal; i++) local[2] += liquid[i];
  double all[5];
  MPI_Allreduce(local, all, 5, MPI_DOUBLE, MPI_SUM, world);
  double on_walls = 0.0;
  for (size_t w = 0; w < walls.size(); w++) on_walls += wall_liquid[w];
  totals[0] = all[0];
  totals[1] = all[1];
  totals[2] = all[2];
  totals[3] = on_walls;
  totals[4] = all[3];
  // Bridge liquid of deleted atoms left with them.
  totals[5] = all[2] + on_walls + all[3] + all[4];
  totals[6] = liquid_added;
}

double FixLiquidBridge::compute_scalar() {
  update_totals();
  return totals[0] + totals[1];
}

double FixLiquidBridge::compute_vector(int n) {
  update_totals();
  return totals[n];
}

void FixLiquidBridge::grow_arrays(int nmax) {
  outputs_stale = true;
  memory->grow(liquid, nmax, "liquidbridge:liquid");
  memory->grow(scale, nmax, "liquidbridge:scale");
  memory->grow(film, nmax, "liquidbridge:film");
  memory->grow(nbridges, nmax, "liquidbridge:nbridges");
  memory->grow(own_tag, nmax, "liquidbridge:own_tag");
  memory->grow(outputs, nmax, OUTPUT_COLUMNS, "liquidbridge:outputs");
  array_atom = outputs;
}

// With delflag LIGGGHTS overwrites j because it leaves this rank: by exchange (packed just
// before) or deleted (fix delete, delete_atoms ...), whose liquid the ledger books as removed.
// AtomVec::copy has already overwritten atom->tag[j] with i's tag: j's own is in own_tag.
void FixLiquidBridge::copy_arrays(int i, int j, int delflag) {
  if (delflag && j != exported && j < atom->nlocal && liquid[j] >= 0.0) {
    removed_tags.push_back(own_tag[j]);
    removed_liquid.push_back(liquid[j]);
  }
  exported = -1;
  liquid[j] = liquid[i];
  film[j] = film[i];
  nbridges[j] = nbridges[i];
  own_tag[j] = own_tag[i];
  for (int k = 0; k < OUTPUT_COLUMNS; k++) outputs[j][k] = outputs[i][k];
}

// New atoms (fix insert/*, create_atoms) get their initial liquid at the next step, once their
// radius and mass are set.
void FixLiquidBridge::set_arrays(int i) {
  outputs_stale = true;
  liquid[i] = -1.0;
  film[i] = 0.0;
  nbridges[i] = 0.0;
  own_tag[i] = -1;
  for (int k = 0; k < OUTPUT_COLUMNS; k++) outputs[i][k] = 0.0;
}

int FixLiquidBridge::pack_exchange(int i, double *buf) {
  exported = i;
  atoms_left = true;
  buf[0] = liquid[i];
  // The bridges stay here too: a partner of this rank still needs them; the next step forgets
  // those left with no atom here.
  const int n = wetdem_fix_pack_bridges(core, atom->tag[i], buf + 1, wetdem_fix_packed_size_max(exchange_bridges));
  if (n < 0) error->one(FLERR, "Fix liquidbridge: an atom holds more bridges than the exchange buffer was grown for");
  return 1 + n;
}

void FixLiquidBridge::unpack_bridges(const double *buf, int n) {
  if (wetdem_fix_unpack_bridges(core, buf, n, message, sizeof(message)) != 0) {
    char msg[600];
    snprintf(msg, sizeof(msg), "Fix liquidbridge: bad bridge record: %s", message);
    error->one(FLERR, msg);
  }
}

int FixLiquidBridge::unpack_exchange(int nlocal, double *buf) {
  outputs_stale = true;
  liquid[nlocal] = buf[0];
  film[nlocal] = wetdem_fix_film_thickness(atom->radius[nlocal], liquid[nlocal]);
  const int n = wetdem_fix_packed_size_max(static_cast<int>(buf[1]));
  unpack_bridges(buf + 1, n);
  nbridges[nlocal] = wetdem_fix_bridge_count(core, atom->tag[nlocal]);
  own_tag[nlocal] = atom->tag[nlocal];
  return 1 + n;
}

int FixLiquidBridge::pack_restart(int i, double *buf) {
  // LIGGGHTS sized the record by size_restart(i).
  const int n = wetdem_fix_pack_bridges(core, atom->tag[i], buf + 2, wetdem_fix_packed_size(core, atom->tag[i]));
  if (n < 0) error->one(FLERR, "Fix liquidbridge: an atom's bridges changed while LIGGGHTS wrote the restart file");
  buf[0] = 2 + n;
  buf[1] = liquid[i];
  return 2 + n;
}

void FixLiquidBridge::unpack_restart(int nlocal, int nth) {
  outputs_stale = true;
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  const int size = static_cast<int>(extra[nlocal][m]);
  liquid[nlocal] = extra[nlocal][m + 1];
  film[nlocal] = wetdem_fix_film_thickness(atom->radius[nlocal], liquid[nlocal]);
  unpack_bridges(&extra[nlocal][m + 2], size - 2);
  nbridges[nlocal] = wetdem_fix_bridge_count(core, atom->tag[nlocal]);
  own_tag[nlocal] = atom->tag[nlocal];
}

int FixLiquidBridge::size_restart(int i) { return 2 + wetdem_fix_packed_size(core, atom->tag[i]); }

// The largest record of any atom on any rank (rank 0 writes it into the file's header).
int FixLiquidBridge::maxsize_restart() {
  int mine = 2 + wetdem_fix_packed_size_max(wetdem_fix_most_bridges_per_atom(core)), most = 0;
  MPI_Allreduce(&mine, &most, 1, MPI_INT, MPI_MAX, world);
  return most;
}

// Global state: the ledger's reference (the liquid put in), the liquid that left with deleted
// atoms (all ranks'), and the liquid on each wall. The record starts with a negative layout tag;
// a record of an earlier wetdem starts with its wall count and holds no removed liquid.
static const double RESTART_LAYOUT = -2.0;

void FixLiquidBridge::write_restart(FILE *fp) {
  double removed = wetdem_fix_removed(core), removed_all = 0.0;
  MPI_Allreduce(&removed, &removed_all, 1, MPI_DOUBLE, MPI_SUM, world);
  if (comm->me != 0) return;
  std::vector<double> data;
  data.push_back(RESTART_LAYOUT);
  data.push_back(static_cast<double>(walls.size()));
  data.push_back(liquid_added);
  data.push_back(removed_all);
  for (size_t w = 0; w < walls.size(); w++) data.push_back(wall_liquid[w]);
  int size = static_cast<int>(data.size() * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(&data[0], sizeof(double), data.size(), fp);
}

void FixLiquidBridge::restart(char *buf) {
  double *data = reinterpret_cast<double *>(buf);
  const bool tagged = data[0] == RESTART_LAYOUT;
  if (!tagged) {
    if (comm->me == 0)
      error->warning(FLERR, "Fix liquidbridge: a restart file of an earlier wetdem: the liquid that left with deleted "
                            "atoms before it is not in the ledger (f_ID[6])");
  } else {
    data++;
  }
  const size_t nwalls = static_cast<size_t>(data[0]);
  if (nwalls != walls.size()) {
    char msg[300];
    snprintf(msg, sizeof(msg), "Fix liquidbridge: the restart file has liquid for %zu wall(s), this fix lists %zu",
             nwalls, walls.size());
    error->all(FLERR, msg);
  }
  liquid_added = data[1];
  const double *wall_data = data + (tagged ? 3 : 2);
  // The removed liquid is a sum over ranks: one rank holds it.
  if (tagged && comm->me == 0) wetdem_fix_restore_removed(core, data[2]);
  for (size_t w = 0; w < nwalls; w++) wall_liquid[w] = wall_data[w];
}

// LIGGGHTS 3.8's Comm::forward_comm_fix expects the values per atom back, not the total.
int FixLiquidBridge::pack_comm(int n, int *sendlist, double *buf, int, int *) {
  if (comm_mode == COMM_SCALE) {
    for (int k = 0; k < n; k++) buf[k] = scale[sendlist[k]];
    return 1;
  }
  for (int k = 0; k < n; k++) {
    const int i = sendlist[k];
    buf[3 * k] = liquid[i];
    buf[3 * k + 1] = film[i];
    buf[3 * k + 2] = nbridges[i];
  }
  return 3;
}

void FixLiquidBridge::unpack_comm(int n, int first, double *buf) {
  if (comm_mode == COMM_SCALE) {
    for (int k = 0; k < n; k++) scale[first + k] = buf[k];
    return;
  }
  for (int k = 0; k < n; k++) {
    liquid[first + k] = buf[3 * k];
    film[first + k] = buf[3 * k + 1];
    nbridges[first + k] = buf[3 * k + 2];
  }
}

double FixLiquidBridge::memory_usage() { return atom->nmax * ((4 + OUTPUT_COLUMNS) * sizeof(double) + sizeof(int)); }

// The `liquidbridge` fix: LIGGGHTS's side of wetdem's liquid bridges. It gathers each contact's
// geometry and velocities, hands them to the Rust core (wetdem_ffi.h) and applies the returned
// forces and liquid transfers; per-atom liquid lives in LIGGGHTS arrays (migrating, restartable),
// the bridges in the core's per-rank store keyed by atom tags.
#ifndef WETDEM_FIX_LIQUID_BRIDGE_H
#define WETDEM_FIX_LIQUID_BRIDGE_H

#include <cstdio>
#include <string>
#include <vector>

#include "fix.h"
#include "wetdem_ffi.h"

namespace LAMMPS_NS {

class FixLiquidBridge : public Fix {
 public:
  FixLiquidBridge(class LAMMPS *lmp, int narg, char **arg);
  ~FixLiquidBridge();
  static const char *style_name() { return "liquidbridge"; }

  int setmask();
  void init();
  void init_list(int id, class NeighList *ptr);
  void setup(int vflag);
  void post_force(int vflag);
  void setup_pre_exchange();
  void pre_exchange();
  double extend_cut_ghost();

  double compute_scalar();
  double compute_vector(int n);

  void grow_arrays(int nmax);
  void copy_arrays(int i, int j, int delflag);
  void set_arrays(int i);
  int pack_exchange(int i, double *buf);
  int unpack_exchange(int nlocal, double *buf);
  int pack_restart(int i, double *buf);
  void unpack_restart(int nlocal, int nth);
  int size_restart(int i);
  int maxsize_restart();
  void write_restart(FILE *fp);
  void restart(char *buf);
  int pack_comm(int n, int *list, double *buf, int pbc_flag, int *pbc);
  void unpack_comm(int n, int first, double *buf);
  double memory_usage();

 // One wall as the core's wall pass reads it.
  struct MeshLists {
    class TriMesh *mesh;
    class FixNeighlistMesh *candidates;  // LIGGGHTS's wall neighbour list
    double ***node_v;                     // the nodes' velocities, NULL for a mesh at rest
    std::vector<int> listed;              // the elements whose lists are not empty
  };

 private:
  // One element's area, gathered from all ranks and summed in element-id order.
  struct WallEvent {
    double tag, wall, gain, demand;
    bool operator<(const WallEvent &o) const { return wall < o.wall || (wall == o.wall && tag < o.tag); }
  };

  void reserve_exchange(int bridges);
  void parse(int narg, char **arg);
  void find_walls();
  void decide_charge_film();
  void initialise_new_liquid();
  void check_tags_kept();
  WetdemAtoms atom_view(void *context);
  void pair_contacts();
  void wall_contacts();
  void list_films();
  void check_films_listed();
  void check_overlaps();
  double thickest_wall_film() const;
  std::vector<WallEvent> gather_sorted(const std::vector<WallEvent> &events);
  std::vector<double> gather(const std::vector<double> &mine);
  void compute_wall_areas();
  void sync_walls();
  void unpack_bridges(const double *buf, int n);
  void finish_step();
  void refresh_outputs();
  void update_totals();

  WetdemFix *core;
  char message[512];
  double reach;
  int comm_mode;  // which per-atom value pack_comm sends

  class NeighList *list;
  std::vector<std::string> wall_ids;
  std::vector<class FixMeshSurface *> walls;
  std::vector<double> wall_liquid, wall_area;  // wall_liquid: the core's, kept for restarts
  double liquid_added;  // initial plus inserted liquid: what the ledger must add up to

  double *liquid;  // per-atom liquid volume (ghosts: forwarded each step)
  double *scale;   // per-atom share of requested liquid granted this step (ghosts: forwarded)
  double *film;      // film thickness of that liquid (ghosts: forwarded)
  double *nbridges;  // bridges held at the start of the step (ghosts: forwarded)
  int *own_tag;      // the atom's ID when its liquid was set: tells a renumbering apart
  double **outputs;  // liquid, film thickness, bridges, liquid in them, their liquid as if ruptured

  std::vector<MeshLists> mesh_lists;  // per wall, set every step

  int exported;                      // the atom pack_exchange packed last (it leaves next)
  std::vector<int> removed_tags;     // atoms deleted here since the last step
  std::vector<double> removed_liquid;  // and their liquid
  bigint totals_step;
  double atoms_last_step;
  bool outputs_stale;           // an atom arrived or was created since
  bool atoms_left;              // an atom left this rank (exchange) since the last step
  double totals[7];
  // Bridges per atom the exchange buffer holds (comm->maxexchange_fix counts them): grows
  // before an exchange to the most any atom here holds.
  int exchange_bridges = 0;
};

}  // namespace LAMMPS_NS

#endif

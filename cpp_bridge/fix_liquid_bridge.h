// The `liquidbridge` fix: LIGGGHTS's side of wetdem's liquid bridges. It adapts LIGGGHTS to the
// Rust core (wetdem_ffi.h): views of its arrays, neighbour lists and meshes, its collectives, and
// one call into the core per hook. Per-atom liquid lives in LIGGGHTS arrays (migrating,
// restartable), the bridges in the core's per-rank store keyed by atom tags.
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
  static void allreduce(void *ctx, double *values, int n, int op);
  static void allgather_counts(void *ctx, int n, int *counts);
  static void allgatherv(void *ctx, const double *mine, int n, const int *counts, double *all);
  static void forward(void *ctx, int what);
  void reserve_exchange(int bridges);
  void find_walls();
  WetdemAtoms atom_view();
  WetdemRanks ranks();
  std::vector<WetdemWall> wall_views();
  void set_wall_areas();
  void refresh_wall_films();
  int unpack_atom(int i, const double *buf);
  int forwarded(int *first) const;

  WetdemFix *core;
  int forwarding;  // which per-atom arrays pack_comm sends (WETDEM_FORWARD_*)
  char message[1024];
  double reach;

  class NeighList *list;
  std::vector<std::string> wall_ids;
  std::vector<class FixMeshSurface *> walls;

  // Per atom, the fix's outputs and state (WETDEM_ATOM_COLUMNS, wetdem_ffi.h): one array that
  // LIGGGHTS grows, copies and dumps (the outputs, its first columns) as one; ghosts get the
  // columns the core forwards.
  double **peratom;

  std::vector<MeshLists> mesh_lists;  // per wall, set every step

  int exported;        // the atom pack_exchange packed last (it leaves next)
  bool outputs_stale;  // an atom arrived or was created since the last step
  bool atoms_left;     // an atom left this rank (exchange) since the last step
  bigint totals_step;
  double totals[7];
  // Bridges per atom the exchange buffer holds (comm->maxexchange_fix counts them): grows
  // before an exchange to the most any atom here holds.
  int exchange_bridges = 0;
};

}  // namespace LAMMPS_NS

#endif

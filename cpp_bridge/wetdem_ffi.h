/* The Rust C ABI (src/ffi) that the liquid-bridge fix calls: the laws, the bridge store and the
   per-contact kernel. C++ only gathers LIGGGHTS's data into these structs and applies results. */
#ifndef WETDEM_FFI_H
#define WETDEM_FFI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct WetdemFix WetdemFix;

/* The atoms of this rank, local then ghost: LIGGGHTS's arrays and the fix's own. */
typedef struct {
  int nlocal;
  const int *tag, *type, *mask;
  int groupbit;
  const double *const *x, *const *v, *const *omega;
  double *const *f, *const *torque;
  const double *radius, *liquid, *film, *nbridges;
  int (*map)(void *ctx, int tag);                /* local or ghost index of a tag, or -1 */
  int (*closest_image)(void *ctx, int i, int j); /* NULL without periodic boundaries */
  void *ctx;
} WetdemAtoms;

/* A half neighbour list of local atoms. */
typedef struct {
  int inum;
  const int *ilist, *numneigh;
  const int *const *firstneigh;
  int neighmask;
} WetdemNeighbours;

/* One wall as LIGGGHTS holds it on this rank, local then ghost elements (present 0: its fix
   mesh/surface was removed, its bridges rupture). */
typedef struct {
  int present;
  int nelements;
  /* element t's id; its three nodes into out[0 .. 9), its unit normal into out[9 .. 12) */
  int (*element)(void *ctx, int t, double *out);
  /* the velocities of element t's nodes into out[0 .. 9); NULL for a mesh at rest */
  void (*velocities)(void *ctx, int t, double *out);
  /* the local atoms LIGGGHTS's wall neighbour list gives element t, their count in *n */
  const int *(*listed)(void *ctx, int t, int *n);
  /* the nlisted elements whose lists are not empty, ascending */
  const int *listed_elements;
  int nlisted;
  void *ctx;
} WetdemWall;

/* What a panic inside the core calls with its message (NULL: none; then it prints the message
   and aborts): a handler that ends the process, as LIGGGHTS's error->one does. */
void wetdem_on_failure(void (*handler)(void *ctx, const char *message), void *ctx);

WetdemFix *wetdem_fix_new(void);
void wetdem_fix_free(WetdemFix *fix);
/* The fix's arguments after its style name, for ntypes atom types: 0, or 1 with a message
   naming the keyword in msg. Then the reach and the walls' fix mesh/surface IDs, in order. */
int wetdem_fix_configure(WetdemFix *fix, const char *const *words, int n, int ntypes, char *msg, size_t len);
double wetdem_fix_reach(const WetdemFix *fix);
int wetdem_fix_wall_count(const WetdemFix *fix);
const char *wetdem_fix_wall_id(const WetdemFix *fix, int wall);

/* liquid_content: 1 while the charge's common film is undecided. set_charge decides it from the
   (radius, mass) pairs of all the charge's particles, all ranks' in any order (2 n doubles);
   an empty charge decides nothing. */
int wetdem_fix_charge_pending(const WetdemFix *fix);
void wetdem_fix_set_charge(WetdemFix *fix, const double *particles, int n);
double wetdem_fix_initial_liquid(const WetdemFix *fix, double radius, double mass);
double wetdem_fix_initial_wall_film(const WetdemFix *fix);
double wetdem_fix_film_thickness(double radius, double liquid);

/* Walls: every rank keeps a copy of every wall's liquid (index from 0). */
void wetdem_fix_set_wall(WetdemFix *fix, int wall, double area, double liquid);
double wetdem_fix_wall_liquid(const WetdemFix *fix, int wall);
double wetdem_fix_wall_film(const WetdemFix *fix, int wall);
/* The liquid that left with this rank's deleted atoms; a restart gives the ranks' sum back to
   one rank. */
double wetdem_fix_removed(const WetdemFix *fix);
void wetdem_fix_restore_removed(WetdemFix *fix, double volume);
/* One step (crate::liquid's recipe for ranks with newton off):
   step_begin books the atoms this rank deleted since the last step (tags and liquid), forgets
   bridges with no atom of this rank when atoms left it (exchange) and, when atoms were deleted,
   ends the bridges of partners that no longer exist; then pair_bridges, pair_formations and wall_pass (each records formations and
   ruptures); owner_scales for the local
   atoms, forwarded to ghosts; wall_requests of all ranks to set_wall_requests; finish_step
   (returns how many bridges were not presented: a partner beyond the ghost cutoff, a wall
   beyond its neighbour list);
   change_* for the local atoms; wall_changes of all ranks to apply_wall_changes. Wall records
   are 4 doubles each. */
void wetdem_fix_step_begin(WetdemFix *fix, const int *removed_tags, const double *removed_liquid, int n_removed,
                           int (*is_local)(void *, int), int (*exists)(void *, int), void *ctx, int atoms_left,
                           int atoms_deleted);
/* Every particle bridge of this rank in key order (holds or ruptures it, adds its forces to the
   local atoms of the pair), then every pair of the list whose films touch and that has none. */
void wetdem_fix_pair_bridges(WetdemFix *fix, const WetdemAtoms *atoms);
void wetdem_fix_pair_formations(WetdemFix *fix, const WetdemAtoms *atoms, const WetdemNeighbours *list);
/* The deepest overlap of two of the fix's atoms in the last pair_formations beyond
   wetdem_overlap_limit() (a fraction of the smaller radius): 1 and the fraction and tags, or 0. */
int wetdem_fix_deepest_overlap(const WetdemFix *fix, double *fraction, int *tag_i, int *tag_j);
double wetdem_overlap_limit(void);
/* Every local atom in the group meets the closest element of each wall its film reaches (the
   wall's neighbour list) and of each wall it is bridged with (the fix's grid of the wall's
   elements, within reach); the bridge's force and torque are added to the atom's. rebuilt:
   LIGGGHTS rebuilt its neighbour lists since the last call; cutoff and skin: its neighbour
   cutoff and skin. */
void wetdem_fix_wall_pass(WetdemFix *fix, const WetdemAtoms *atoms, const WetdemWall *walls, int nwalls,
                          int rebuilt, double cutoff, double skin);
void wetdem_fix_owner_scales(const WetdemFix *fix, const int *tags, const double *holdings, int n, double *scales);
int wetdem_fix_wall_request_count(const WetdemFix *fix);
void wetdem_fix_wall_requests(const WetdemFix *fix, double *buf);
void wetdem_fix_set_wall_requests(WetdemFix *fix, const double *all, int n);
long wetdem_fix_finish_step(WetdemFix *fix, double (*scale_of)(void *, int), void *ctx);
int wetdem_fix_change_count(const WetdemFix *fix);
int wetdem_fix_change_tag(const WetdemFix *fix, int k);
double wetdem_fix_change_apply(const WetdemFix *fix, int k, double liquid);
int wetdem_fix_wall_change_count(const WetdemFix *fix);
void wetdem_fix_wall_changes(const WetdemFix *fix, double *buf);
void wetdem_fix_apply_wall_changes(WetdemFix *fix, const double *all, int n);

int wetdem_fix_bridge_count(const WetdemFix *fix, int tag);
/* The fix's per-atom outputs of the nlocal local atoms, outputs[i][0 .. WETDEM_OUTPUT_COLUMNS):
   liquid, film thickness, bridges, the liquid in them (half of each particle bridge, all of a
   wall bridge), what the atom gets back should they all rupture now. The bridge columns and
   nbridges are recounted when the store changed or when recount is set (atoms arrived);
   index_of is LIGGGHTS's atom map. */
#define WETDEM_OUTPUT_COLUMNS 5
void wetdem_fix_atom_outputs(WetdemFix *fix, int (*index_of)(void *ctx, int tag), void *ctx, int nlocal,
                             int recount, const double *liquid, const double *film, double *const *outputs,
                             double *nbridges);
/* One atom's bridges as a flat f64 buffer (count first), for exchange and restart; the store
   keeps them. pack returns the doubles written, or -1 if over cap. */
int wetdem_fix_most_bridges_per_atom(const WetdemFix *fix);
int wetdem_fix_packed_size(const WetdemFix *fix, int tag);
int wetdem_fix_packed_size_max(int bridges);
int wetdem_fix_pack_bridges(const WetdemFix *fix, int tag, double *buf, int cap);
int wetdem_fix_unpack_bridges(WetdemFix *fix, const double *buf, int n, char *msg, size_t len);

/* Sums over this rank's bridges, a bridge with an atom of another rank counting half:
   [particle-particle bridges, wall bridges, liquid in bridges, liquid removed with deleted atoms]. */
void wetdem_fix_totals(const WetdemFix *fix, int (*is_local)(void *, int), void *ctx, double *out4);

#ifdef __cplusplus
}
#endif

#endif

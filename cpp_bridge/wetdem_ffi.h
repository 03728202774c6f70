/* The Rust C ABI (src/liggghts/ffi) that the liquid-bridge fix calls: the laws, the bridge store and the
   per-contact kernel, the fix's policies. C++ only adapts LIGGGHTS: views of its arrays, lists and
   meshes, its collectives, one call per hook. */
#ifndef WETDEM_FFI_H
#define WETDEM_FFI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct WetdemFix WetdemFix;

/* The fix's per-atom array, one row of WETDEM_ATOM_COLUMNS per atom: first its outputs (liquid,
   film thickness, bridges, the liquid in them (half of each particle bridge, all of a wall
   bridge), what the atom gets back should they all rupture now), then its state: the liquid
   (below 0: not given yet) and film thickness at the start of the step, the share of
   the liquid asked of it that the atom gives this step, the tag the fix first saw it with (-1
   before). */
#define WETDEM_OUTPUT_COLUMNS 5
#define WETDEM_COLUMN_LIQUID 5
#define WETDEM_COLUMN_SCALE 7
#define WETDEM_COLUMN_OWN_TAG 8
#define WETDEM_ATOM_COLUMNS 9

/* The atoms of this rank, local then ghost: LIGGGHTS's arrays and the fix's. */
typedef struct {
  int nlocal;
  const int *tag, *type, *mask;
  int groupbit;
  const double *const *x, *const *v, *const *omega;
  double *const *f, *const *torque;
  const double *radius, *rmass;
  double *const *fix;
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

/* What the core asks of the other ranks; every rank makes the same calls in the same order. */
#define WETDEM_FORWARD_LIQUID 0 /* the columns liquid, film */
#define WETDEM_FORWARD_SCALES 1 /* the column scale */
typedef struct {
  int nprocs;
  /* n values summed (op 0) or maximised (op 1) over all ranks, in place */
  void (*allreduce)(void *ctx, double *values, int n, int op);
  /* every rank's n into counts (nprocs of them), in rank order */
  void (*allgather_counts)(void *ctx, int n, int *counts);
  /* every rank's n values concatenated in rank order into all, counts[p] from rank p */
  void (*allgatherv)(void *ctx, const double *mine, int n, const int *counts, double *all);
  /* LIGGGHTS's forward communication of the per-atom arrays WETDEM_FORWARD_* names */
  void (*forward)(void *ctx, int what);
  void *ctx;
} WetdemRanks;

/* One step as LIGGGHTS has it. */
typedef struct {
  int advance;    /* 0 in the setup passes of a run: forces only */
  int recount;    /* atoms moved in LIGGGHTS's arrays or arrived since the last step */
  int rebuilt;    /* the neighbour lists were rebuilt since the last step */
  int atoms_left; /* atoms left this rank by exchange since the last step */
  int integrated; /* group bits of the fixes that move atoms by their forces (nve, nve/sphere, ...) */
  int64_t step;
  double dt;
  double cutoff, skin, contact_distance_factor; /* LIGGGHTS's neighbour lists */
  const WetdemNeighbours *neighbours;           /* the fix's list */
  const WetdemWall *walls;
  int nwalls;
} WetdemStep;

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

/* At the fix's creation: decides the charge's common film (liquid_content) from the group's atoms
   and returns the contact distance factor the neighbour lists need for the films to grow 4-fold. */
double wetdem_fix_start(WetdemFix *fix, const WetdemAtoms *atoms, const WetdemRanks *ranks);
/* The walls' areas from every rank's elements (n records of id, wall, area) and which walls are
   present; the first call without a restart gives every wall its initial film. */
void wetdem_fix_set_wall_areas(WetdemFix *fix, const double *elements, int n, const int *present,
                               const WetdemRanks *ranks);
/* One step: new atoms' liquid, deleted atoms and atoms that left, the checks that stop the run
   (films beyond the lists, overlaps past the stability limit, renumbered atoms, lost bridges),
   every particle bridge in key order, the neighbour pairs that may form one, every atom against
   each wall, the liquid update across ranks, the outputs. Returns 0, or WETDEM_STOP_ONE (this
   rank alone found it: error->one) or WETDEM_STOP_ALL (every rank did: error->all) with the
   message in msg. */
#define WETDEM_STOP_ONE 1
#define WETDEM_STOP_ALL 2
int wetdem_fix_post_force(WetdemFix *fix, const WetdemAtoms *atoms, const WetdemStep *step,
                          const WetdemRanks *ranks, char *msg, size_t len);
/* LIGGGHTS deleted this local atom (its tag as the fix first saw it, and its liquid). */
void wetdem_fix_atom_deleted(WetdemFix *fix, int tag, double liquid);
/* Over all ranks: particle-particle bridges, wall bridges, liquid on particles, on walls, in
   bridges, all of it with what left with deleted atoms, and all that was put in (7 doubles). */
void wetdem_fix_totals(const WetdemFix *fix, const WetdemAtoms *atoms, const WetdemRanks *ranks, double *out);
/* The global restart record (every rank calls it, rank 0 writes it): out holds 4 doubles and one
   per wall; returns the count. restart reads one back on rank `rank`: 0, or 1 with a message. */
int wetdem_fix_restart_record(const WetdemFix *fix, const WetdemRanks *ranks, double *out);
int wetdem_fix_restart(WetdemFix *fix, const double *record, int rank, char *msg, size_t len);

double wetdem_fix_wall_film(const WetdemFix *fix, int wall);
/* The wall's liquid per unit area: its film and its shares of the bridges it holds. */
double wetdem_fix_wall_liquid_per_area(const WetdemFix *fix, int wall);
/* An atom's record for exchange and restart: its liquid, then its bridges (count first); the
   store keeps them. record_size: the doubles of a record of that many bridges; pack returns the
   doubles written, or -1 past cap; unpack gives atom i its liquid, film and bridges and returns
   the doubles read, or -1 with a message. */
int wetdem_fix_most_bridges_per_atom(const WetdemFix *fix);
int wetdem_fix_atom_record_size(int bridges);
int wetdem_fix_atom_record_size_of(const WetdemFix *fix, int tag);
int wetdem_fix_pack_atom(const WetdemFix *fix, const WetdemAtoms *atoms, int i, double *buf, int cap);
int wetdem_fix_unpack_atom(WetdemFix *fix, const WetdemAtoms *atoms, int i, const double *buf, char *msg, size_t len);

#ifdef __cplusplus
}
#endif

#endif

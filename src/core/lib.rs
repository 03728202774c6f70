//! wetdem's physics core: one liquid bridge ([`bridge`]: capillary and viscous forces, rupture,
//! formation volume, film, transfer ratio, the exact Young-Laplace solver) and many bridges
//! ([`liquid`]: the bridge store, the two-phase update of a time step, the liquid ledger).
//!
//! Both engines, the native DEM and the LIGGGHTS fix, run these laws and this bookkeeping and
//! nothing of their own, so what they share is here: the closest point of a wall triangle
//! ([`geometry`]), the stability guard on overlaps ([`overlap`]), neighbour cells
//! ([`spatial`]), files never left half-written ([`output`]). No plotting, no command line.

pub mod bridge;
pub mod geometry;
pub mod hashing;
pub mod liquid;
pub mod output;
pub mod overlap;
pub mod spatial;

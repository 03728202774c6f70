//! The native DEM engine: particles, contact laws, mesh walls and their motion, neighbour grid,
//! time integration and scenes.
//!
//! It runs the same contact laws as LIGGGHTS 3.8 (`hooke/stiffness`, `tangential history`,
//! `rolling_friction cdt|epsd2`, `nve/sphere`), so that runs of the two engines can be compared;
//! walls are triangle meshes or exact shapes (cylindrical wires, tubes, discs).

pub mod apparatus;
mod cells;
pub mod checkpoint;
pub mod contact;
pub mod dump;
pub mod engine;
pub mod material;
pub mod mesh;
mod pairs;
pub mod scene;
pub mod start;
pub mod stl;
pub mod wall;
pub mod wet;

/// Vectors in the engine: the bridge core's.
pub use wetdem_core::bridge::Vec3;

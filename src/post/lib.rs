//! Post-processing: dump readers (LIGGGHTS `dump custom` text, VTK legacy and XML), the
//! analyses a screening study reports (fraction retained, liquid distribution, characteristic
//! numbers), the comparison of two runs and of two groups of runs by their seed bands.
//!
//! Reading streams: files are read in parallel (rayon), each snapshot is reduced to a few numbers
//! as soon as it is parsed and then dropped, so a run of thousands of dump files needs memory for
//! a few snapshots only.

pub mod analysis;
pub mod compare;
pub mod ensemble;
pub mod error;
pub mod legacy;
pub mod plot;
pub mod report;
pub mod snapshot;
pub mod source;
pub mod text;
pub mod vtk_model;
pub mod xml;

pub use error::{Location, ReadError};
pub use snapshot::{Snapshot, Table};

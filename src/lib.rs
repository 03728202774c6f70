//! wetdem: liquid bridges for DEM simulations of moist screening.
//!
//! One physics core ([`bridge`], [`liquid`]: the crate wetdem-core) serves three users: the
//! LIGGGHTS fix and host ([`liggghts`], wetdem-liggghts), the native engine ([`dem`] with its
//! [`apparatus`], wetdem-dem) and the post-processor ([`post`], wetdem-post). Data flows one way:
//! scene -> engine -> dumps -> post. This crate is what joins them: a screening run with its
//! outputs ([`screening`]), a scene written as a LIGGGHTS case ([`liggghts_case`]), the Table 4
//! campaign ([`campaign`]), the validation report ([`validation`]) and the `wetdem` command.

pub use wetdem_core::{bridge, geometry, liquid, output, overlap, spatial};
pub use wetdem_dem::{self as dem, apparatus};
pub use wetdem_liggghts::{self as liggghts, ffi};
pub use wetdem_post::{self as post, plot};

pub mod campaign;
pub mod liggghts_case;
pub mod screening;
pub mod validation;

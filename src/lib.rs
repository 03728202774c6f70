//! wetdem: liquid bridges for DEM simulations of moist screening.
//!
//! One physics core ([`bridge`], [`liquid`]) serves three users: the LIGGGHTS fix
//! ([`ffi`], [`liggghts`]), the native engine ([`dem`], [`apparatus`]) and the
//! post-processor ([`post`]). Data flows one way: scene -> engine -> dumps -> post.

pub mod apparatus;
pub mod bridge;
pub mod campaign;
pub mod dem;
pub mod ffi;
mod hashing;
pub mod liggghts;
pub mod liquid;
pub mod output;
pub mod plot;
pub mod post;
pub mod spatial;
pub mod validation;

//! The `wetdem` command links the LIGGGHTS shim when wetdem-liggghts built it: its tests and the
//! binary then see `cfg(wetdem_liggghts)`, and the linker keeps the C ABI the shim calls (see
//! src/liggghts/build.rs for why it would otherwise drop it).

use std::env;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(wetdem_liggghts)");
    println!("cargo::rerun-if-changed=build.rs");
    if env::var("DEP_WETDEM_LIGGGHTS_SHIM_AVAILABLE").is_err() {
        return;
    }
    println!("cargo::rustc-cfg=wetdem_liggghts");
    let symbols = env::var("DEP_WETDEM_LIGGGHTS_SHIM_SYMBOLS").unwrap_or_default();
    for symbol in symbols.split(',').filter(|s| !s.is_empty()) {
        println!("cargo::rustc-link-arg=-Wl,--undefined={symbol}");
    }
}

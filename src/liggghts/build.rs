//! Builds the LIGGGHTS shim (`cpp_bridge/` at the top of the source tree) and the bindings to
//! LIGGGHTS's C library API when Debian's LIGGGHTS headers are present; without them the rest of
//! wetdem builds unchanged and `wetdem liggghts` explains what to install. Dependents learn which
//! through this package's `links` metadata (`available`, and the `symbols` a binary linking the
//! shim must keep).

use std::env;
use std::fs;
use std::path::{Path, PathBuf};

const DEFAULT_LIGGGHTS_INCLUDE: &str = "/usr/include/liggghts";
const MPI_INCLUDE: &str = "/usr/lib/x86_64-linux-gnu/openmpi/include";
const SHIM: &str = "../../cpp_bridge";
const FFI: &str = "ffi";
const DPKG_LIST: &str = "/var/lib/dpkg/info/libliggghts-dev:amd64.list";

fn main() {
    println!("cargo::rustc-check-cfg=cfg(wetdem_liggghts)");
    println!("cargo::rerun-if-changed=build.rs");
    // Another header location, or a missing one to build without LIGGGHTS on a machine that has it.
    println!("cargo::rerun-if-env-changed=WETDEM_LIGGGHTS_INCLUDE");
    let include = env::var("WETDEM_LIGGGHTS_INCLUDE")
        .unwrap_or_else(|_| DEFAULT_LIGGGHTS_INCLUDE.to_string());
    let liggghts_include = include.as_str();
    println!("cargo::rerun-if-changed={SHIM}");
    println!("cargo::rerun-if-changed={FFI}");
    println!("cargo::rerun-if-changed={liggghts_include}/library.h");
    // Debian installs the headers with their release timestamps, older than any earlier build:
    // the package's file list, written at install time, tells that LIGGGHTS came or went.
    println!("cargo::rerun-if-changed={DPKG_LIST}");

    let have_headers = Path::new(liggghts_include).join("library.h").is_file()
        && Path::new(MPI_INCLUDE).join("mpi.h").is_file();
    if !have_headers {
        println!(
            "cargo::warning=LIGGGHTS headers not found in {liggghts_include} (or mpi.h in {MPI_INCLUDE}): \
             building wetdem without the LIGGGHTS fix"
        );
        return;
    }

    let sources: Vec<PathBuf> = fs::read_dir(SHIM)
        .expect("cpp_bridge/ is part of the source tree")
        .map(|e| e.expect("readable cpp_bridge entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "cpp"))
        .collect();
    cc::Build::new()
        .cpp(true)
        .std("c++11")
        .files(&sources)
        .include(liggghts_include)
        .include(MPI_INCLUDE)
        .include(SHIM)
        // The C bindings of MPI suffice; the C++ ones would need libmpi_cxx.
        .define("OMPI_SKIP_MPICXX", None)
        // LIGGGHTS's headers trigger many of these; they are not ours to fix.
        .flag_if_supported("-Wno-unused-parameter")
        .flag_if_supported("-Wno-deprecated-copy")
        .warnings(false)
        .compile("wetdem_liggghts_shim");
    println!("cargo::rustc-link-lib=dylib=liggghts");
    println!("cargo::rustc-link-lib=dylib=mpi");

    // The shim calls the Rust C ABI (ffi/) by name, but the linker sees the shim after the
    // wetdem rlib and would not go back for objects nothing had asked for yet: declaring every
    // exported symbol undefined up front makes it pull them in (and keeps them through
    // --gc-sections). That holds for this package's tests; binaries of other packages take the
    // list from the `symbols` metadata.
    let symbols = ffi_symbols(Path::new(FFI));
    for symbol in &symbols {
        println!("cargo::rustc-link-arg=-Wl,--undefined={symbol}");
    }
    println!("cargo::metadata=symbols={}", symbols.join(","));

    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    bindgen::Builder::default()
        .header(format!("{SHIM}/host.h"))
        .clang_arg(format!("-I{liggghts_include}"))
        .clang_arg(format!("-I{MPI_INCLUDE}"))
        .allowlist_function("lammps_.*")
        .allowlist_function("wetdem_host_.*")
        .generate()
        .expect("bindgen over cpp_bridge/host.h")
        .write_to_file(out.join("liggghts_sys.rs"))
        .expect("writing the LIGGGHTS bindings");

    // The C declarations of the Rust C ABI as the shim sees them; ffi/header.rs checks at
    // compile time that each exported function has the header's signature (the functions are
    // declared over the crate's own types) and each struct the header's layout.
    let ffi_header = || bindgen::Builder::default().header(format!("{SHIM}/wetdem_ffi.h"));
    ffi_header()
        .allowlist_function("wetdem_.*")
        .blocklist_type("Wetdem.*")
        .generate()
        .expect("bindgen over cpp_bridge/wetdem_ffi.h")
        .write_to_file(out.join("wetdem_ffi_functions.rs"))
        .expect("writing the C ABI's declarations");
    ffi_header()
        .allowlist_type("Wetdem.*")
        .allowlist_var("WETDEM_.*")
        .blocklist_type("WetdemFix")
        .layout_tests(false)
        .generate()
        .expect("bindgen over cpp_bridge/wetdem_ffi.h")
        .write_to_file(out.join("wetdem_ffi_types.rs"))
        .expect("writing the C ABI's structs");
    let checks: String = symbols
        .iter()
        .map(|f| format!("let _ = [declared::{f}, crate::ffi::{f}];\n"))
        .collect();
    fs::write(
        out.join("wetdem_ffi_signatures.rs"),
        format!("{{\n{checks}}}\n"),
    )
    .expect("writing the signature checks");

    println!("cargo::rustc-cfg=wetdem_liggghts");
    println!("cargo::metadata=available=1");
}

/// Names of the `#[no_mangle] extern "C"` functions in the Rust C ABI.
fn ffi_symbols(dir: &Path) -> Vec<String> {
    let mut symbols = Vec::new();
    for entry in fs::read_dir(dir).expect("ffi/ is part of the source tree") {
        let path = entry.expect("readable ffi/ entry").path();
        if path.extension().is_none_or(|x| x != "rs") {
            continue;
        }
        let text = fs::read_to_string(&path).expect("readable ffi/ source");
        for line in text.lines() {
            let line = line.trim_start();
            if let Some(rest) = line
                .strip_prefix("pub unsafe extern \"C\" fn ")
                .or_else(|| line.strip_prefix("pub extern \"C\" fn "))
            {
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    symbols.push(name);
                }
            }
        }
    }
    symbols.sort();
    symbols
}

//! `cpp_bridge/wetdem_ffi.h` against this crate's C ABI, checked when the shim is built: every
//! exported function has the header's signature, every struct the header's layout. A
//! disagreement does not compile, and the error names the function or the field.

// bindgen's names are C's; `WetdemFix` is opaque to C, only ever behind a pointer.
#![allow(
    dead_code,
    non_camel_case_types,
    non_snake_case,
    improper_ctypes,
    clippy::all
)]

/// The header's functions, declared over this crate's types.
mod declared {
    use super::super::{WetdemAtoms, WetdemFix, WetdemRanks, WetdemStep};
    include!(concat!(env!("OUT_DIR"), "/wetdem_ffi_functions.rs"));
}

/// The header's structs as C lays them out.
mod header {
    include!(concat!(env!("OUT_DIR"), "/wetdem_ffi_types.rs"));
}

/// Each exported function beside its declaration: an array needs one type for both.
fn signatures() {
    include!(concat!(env!("OUT_DIR"), "/wetdem_ffi_signatures.rs"));
}

/// The size of the field `project` reaches.
const fn field_size<S, F>(_project: fn(&S) -> &F) -> usize {
    std::mem::size_of::<F>()
}

const _: () = assert!(header::WETDEM_OUTPUT_COLUMNS as usize == super::OUTPUT_COLUMNS);
const _: () = assert!(header::WETDEM_ATOM_COLUMNS as usize == super::atoms::Column::COUNT);
const _: () =
    assert!(header::WETDEM_COLUMN_LIQUID as isize == super::atoms::Column::Liquid as isize);
const _: () = assert!(header::WETDEM_COLUMN_SCALE as isize == super::atoms::Column::Scale as isize);
const _: () =
    assert!(header::WETDEM_COLUMN_OWN_TAG as isize == super::atoms::Column::OwnTag as isize);
const _: () = assert!(header::WETDEM_STOP_ONE as i32 == super::STOP_ONE);
const _: () = assert!(header::WETDEM_STOP_ALL as i32 == super::STOP_ALL);
const _: () = assert!(header::WETDEM_FORWARD_LIQUID as i32 == super::ranks::Forward::Liquid as i32);
const _: () = assert!(header::WETDEM_FORWARD_SCALES as i32 == super::ranks::Forward::Scales as i32);

macro_rules! same_layout {
    ($t:ident { $($ours:ident = $c:ident),* $(,)? }) => {
        const _: () = {
            use std::mem::{align_of, offset_of, size_of};
            assert!(size_of::<super::$t>() == size_of::<header::$t>(), concat!(stringify!($t), ": size"));
            assert!(align_of::<super::$t>() == align_of::<header::$t>(), concat!(stringify!($t), ": alignment"));
            $(assert!(
                offset_of!(super::$t, $ours) == offset_of!(header::$t, $c)
                    && field_size(|s: &super::$t| &s.$ours) == field_size(|s: &header::$t| &s.$c),
                concat!(stringify!($t), ".", stringify!($ours), ": offset or size")
            );)*
        };
    };
}

same_layout!(WetdemWall {
    present = present, nelements = nelements, element = element, velocities = velocities,
    listed = listed, listed_elements = listed_elements, nlisted = nlisted, ctx = ctx,
});
same_layout!(WetdemAtoms {
    nlocal = nlocal, tag = tag, atom_type = type_, mask = mask, groupbit = groupbit, x = x,
    v = v, omega = omega, f = f, torque = torque, radius = radius, rmass = rmass,
    fix = fix, map = map, closest_image = closest_image, ctx = ctx,
});
same_layout!(WetdemRanks {
    nprocs = nprocs, allreduce = allreduce, allgather_counts = allgather_counts,
    allgatherv = allgatherv, forward = forward, ctx = ctx,
});
same_layout!(WetdemStep {
    advance = advance, recount = recount, rebuilt = rebuilt, atoms_left = atoms_left,
    integrated = integrated, step = step, dt = dt, cutoff = cutoff, skin = skin,
    contact_distance_factor = contact_distance_factor, neighbours = neighbours, walls = walls,
    nwalls = nwalls,
});
same_layout!(WetdemNeighbours {
    inum = inum, ilist = ilist, numneigh = numneigh, firstneigh = firstneigh,
    neighmask = neighmask,
});

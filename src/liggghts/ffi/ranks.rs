//! What the fix asks of the other MPI ranks, through the shim (`WetdemRanks` in wetdem_ffi.h):
//! sums and maxima, every rank's records in rank order, and LIGGGHTS's forward communication of
//! the fix's per-atom arrays to ghosts. Every rank makes the same calls in the same order.

use std::ffi::{c_int, c_void};

/// `op` of `allreduce`.
const SUM: c_int = 0;
const MAX: c_int = 1;

/// `what` of `forward`.
#[repr(i32)]
#[derive(Clone, Copy)]
pub enum Forward {
    /// Liquid and film thickness.
    Liquid = 0,
    /// The formation scales the owners decided.
    Scales = 1,
}

#[repr(C)]
pub struct WetdemRanks {
    pub nprocs: c_int,
    /// `n` values summed (`op` 0) or maximised (`op` 1) over all ranks, in place.
    pub allreduce: extern "C" fn(*mut c_void, *mut f64, c_int, c_int),
    /// Every rank's `n` into `counts` (`nprocs` of them), in rank order.
    pub allgather_counts: extern "C" fn(*mut c_void, c_int, *mut c_int),
    /// Every rank's `n` values concatenated in rank order into `all`, as `counts` says.
    pub allgatherv: extern "C" fn(*mut c_void, *const f64, c_int, *const c_int, *mut f64),
    /// LIGGGHTS's forward communication of the arrays `what` names.
    pub forward: extern "C" fn(*mut c_void, c_int),
    pub ctx: *mut c_void,
}

/// Safe calls over [`WetdemRanks`].
pub struct Ranks<'a> {
    raw: &'a WetdemRanks,
}

impl<'a> Ranks<'a> {
    /// # Safety
    /// The callbacks are valid with `ctx` for the lifetime `'a`, and every rank calls the same
    /// collectives in the same order.
    pub unsafe fn new(raw: &'a WetdemRanks) -> Self {
        Ranks { raw }
    }

    fn reduce<const N: usize>(&self, mut values: [f64; N], op: c_int) -> [f64; N] {
        self.reduce_in_place(&mut values, op);
        values
    }

    fn reduce_in_place(&self, values: &mut [f64], op: c_int) {
        (self.raw.allreduce)(self.raw.ctx, values.as_mut_ptr(), values.len() as c_int, op);
    }

    /// `values` summed over all ranks, element by element, in place.
    pub fn sum_each(&self, values: &mut [f64]) {
        self.reduce_in_place(values, SUM);
    }

    pub fn sums<const N: usize>(&self, values: [f64; N]) -> [f64; N] {
        self.reduce(values, SUM)
    }

    pub fn sum(&self, value: f64) -> f64 {
        self.sums([value])[0]
    }

    pub fn max(&self, value: f64) -> f64 {
        self.reduce([value], MAX)[0]
    }

    /// Every rank's values, concatenated in rank order.
    pub fn gather(&self, mine: &[f64]) -> Vec<f64> {
        let mut counts: Vec<c_int> = vec![0; self.raw.nprocs.max(1) as usize];
        let n = mine.len() as c_int;
        (self.raw.allgather_counts)(self.raw.ctx, n, counts.as_mut_ptr());
        let total: usize = counts.iter().map(|&c| c.max(0) as usize).sum();
        let mut all = vec![0.0; total];
        if total > 0 {
            // A valid send buffer when this rank has nothing.
            let none = [0.0];
            let send = if mine.is_empty() { &none[..] } else { mine };
            let send = send.as_ptr();
            (self.raw.allgatherv)(self.raw.ctx, send, n, counts.as_ptr(), all.as_mut_ptr());
        }
        all
    }

    pub fn forward(&self, what: Forward) {
        (self.raw.forward)(self.raw.ctx, what as c_int)
    }
}

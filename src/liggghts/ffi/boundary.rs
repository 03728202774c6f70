//! What crosses the C boundary besides data: never a panic. Every exported function runs its
//! body through [`guarded`]; a panic becomes a call of the failure handler the shim registered
//! (LIGGGHTS's `error->one`, which ends the run with the message on screen and in the log),
//! or, without one, the message on stderr and an abort.

use std::any::Any;
use std::ffi::{c_char, c_void, CString};
use std::panic::{self, AssertUnwindSafe};
use std::sync::{Mutex, PoisonError};

/// Reports `message` and ends the process; it does not return.
pub type FailureHandler = unsafe extern "C" fn(ctx: *mut c_void, message: *const c_char);

#[derive(Clone, Copy)]
struct Failure {
    handler: FailureHandler,
    /// The handler's context, an address the shim owns.
    ctx: usize,
}

static FAILURE: Mutex<Option<Failure>> = Mutex::new(None);

/// Registers what a panic inside the core calls (NULL: none).
#[no_mangle]
pub extern "C" fn wetdem_on_failure(handler: Option<FailureHandler>, ctx: *mut c_void) {
    let failure = handler.map(|handler| Failure {
        handler,
        ctx: ctx as usize,
    });
    *FAILURE.lock().unwrap_or_else(PoisonError::into_inner) = failure;
}

/// `body`'s value; its panic, if any, goes to the failure handler.
pub(super) fn guarded<T>(body: impl FnOnce() -> T) -> T {
    match panic::catch_unwind(AssertUnwindSafe(body)) {
        Ok(value) => value,
        Err(payload) => fail(payload.as_ref()),
    }
}

fn fail(payload: &(dyn Any + Send)) -> ! {
    let what = payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("a panic without a message");
    let text = format!("wetdem core failed: {what}").replace('\0', " ");
    let message = CString::new(text).expect("NUL bytes replaced");
    let failure = *FAILURE.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some(f) = failure {
        // SAFETY: the shim registered a handler that takes a NUL-terminated message and its
        // own context.
        unsafe { (f.handler)(f.ctx as *mut c_void, message.as_ptr()) };
    }
    eprintln!("{}", message.to_string_lossy());
    std::process::abort()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::{wetdem_fix_new, wetdem_fix_wall_id};
    use std::os::unix::process::ExitStatusExt;
    use std::process::{Command, Output};

    /// Set in the child process that provokes the panic.
    const CHILD: &str = "WETDEM_BOUNDARY_CHILD";

    unsafe extern "C" fn report_and_exit(_ctx: *mut c_void, message: *const c_char) {
        eprintln!(
            "handler: {}",
            std::ffi::CStr::from_ptr(message).to_string_lossy()
        );
        std::process::exit(3);
    }

    /// In the child: a fix without walls asked for its eighth wall's ID (an index out of
    /// range inside the core). In the parent: that test run again as a child.
    fn provoke(test: &str, handler: Option<FailureHandler>) -> Output {
        if std::env::var_os(CHILD).is_some() {
            wetdem_on_failure(handler, std::ptr::null_mut());
            // SAFETY: the fix is live; the index is the fault this test is about.
            unsafe { wetdem_fix_wall_id(wetdem_fix_new(), 7) };
            unreachable!("the failure ends the process");
        }
        let exe = std::env::current_exe().unwrap();
        Command::new(exe)
            .args(["--exact", test, "--nocapture", "--test-threads", "1"])
            .env(CHILD, "1")
            .output()
            .unwrap()
    }

    #[test]
    fn a_panic_in_the_core_reaches_the_shims_failure_handler_with_its_message() {
        let test = "ffi::boundary::tests::a_panic_in_the_core_reaches_the_shims_failure_handler_with_its_message";
        let out = provoke(test, Some(report_and_exit));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{stderr}");
        assert!(
            stderr.contains("handler: wetdem core failed: index out of bounds"),
            "{stderr}"
        );
    }

    #[test]
    fn a_panic_without_a_handler_prints_its_message_and_aborts() {
        let test = "ffi::boundary::tests::a_panic_without_a_handler_prints_its_message_and_aborts";
        let out = provoke(test, None);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.signal(), Some(6), "{stderr}");
        assert!(
            stderr.contains("wetdem core failed: index out of bounds"),
            "{stderr}"
        );
    }
}

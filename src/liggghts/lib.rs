//! wetdem's LIGGGHTS side: the `liquidbridge` fix ([`ffi`], the C ABI the C++ shim in
//! `cpp_bridge/` calls) and the host that runs LIGGGHTS in-process through its C library API with
//! the fix registered (this module). It depends on the core alone, so the static library a
//! LIGGGHTS built by hand links is the fix and nothing else.
//!
//! Debian's LIGGGHTS is a shared library; wetdem is the host program: it opens an instance
//! (`lammps_open` on `MPI_COMM_WORLD`), adds the `liquidbridge` fix style to that instance's
//! style map, runs the input script with `lammps_file`, closes it and shuts MPI down. LIGGGHTS
//! writes its own log and thermo output as usual. Any error in the script makes LIGGGHTS call
//! `exit(1)` from inside the library, so what can be checked beforehand is checked here.

pub mod ffi;

use std::fmt;
use std::fs;
use std::path::PathBuf;

/// What to install when this build has no LIGGGHTS support.
pub const INSTALL_HINT: &str = "this wetdem was built without LIGGGHTS support (no headers in \
/usr/include/liggghts at build time). On Debian 12: `apt-get install liggghts libliggghts-dev \
libopenmpi-dev openmpi-bin libclang-dev`, then rebuild wetdem (`cargo build --release`).";

/// True when this build can run LIGGGHTS (its headers were present at build time).
pub const AVAILABLE: bool = cfg!(wetdem_liggghts);

/// The fix style this host adds to LIGGGHTS.
pub const FIX_STYLE: &str = "liquidbridge";

/// One LIGGGHTS run: an input script and its `-var NAME VALUE` definitions.
#[derive(Debug, Clone)]
pub struct Run {
    pub script: PathBuf,
    pub vars: Vec<(String, String)>,
    /// LIGGGHTS's own one-value switches, as given (`-log FILE`, `-echo screen`, `-screen none`).
    pub switches: Vec<(String, String)>,
}

/// The switches of the `liggghts` executable that `wetdem liggghts` passes on (each takes one
/// value); `-in FILE` names the script.
pub const SWITCHES: [&str; 3] = ["-log", "-echo", "-screen"];

#[derive(Debug)]
pub enum LiggghtsError {
    Unavailable,
    Script { path: PathBuf, reason: String },
    Variable { name: String, reason: String },
    Mpi { call: &'static str, code: i32 },
    Launch { program: String, reason: String },
    Failed { program: String, status: String },
}

impl fmt::Display for LiggghtsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LiggghtsError::Unavailable => f.write_str(INSTALL_HINT),
            LiggghtsError::Script { path, reason } => write!(f, "{}: {reason}", path.display()),
            LiggghtsError::Variable { name, reason } => write!(f, "-var {name}: {reason}"),
            LiggghtsError::Mpi { call, code } => {
                write!(f, "{call} failed with MPI error code {code}")
            }
            LiggghtsError::Launch { program, reason } => {
                write!(f, "cannot start {program}: {reason}")
            }
            LiggghtsError::Failed { program, status } => write!(f, "{program} {status}"),
        }
    }
}

impl std::error::Error for LiggghtsError {}

impl Run {
    /// Checks what LIGGGHTS would otherwise only find by exiting: the script must be a readable
    /// text file, and variable names must be single words (LIGGGHTS splits its command line on
    /// blanks).
    pub fn validate(&self) -> Result<(), LiggghtsError> {
        let script_error = |reason: String| LiggghtsError::Script {
            path: self.script.clone(),
            reason,
        };
        let meta = fs::metadata(&self.script)
            .map_err(|e| script_error(format!("cannot read the input script: {e}")))?;
        if !meta.is_file() {
            return Err(script_error(
                "the input script is not a regular file".into(),
            ));
        }
        let bytes = fs::read(&self.script)
            .map_err(|e| script_error(format!("cannot read the input script: {e}")))?;
        if let Err(e) = std::str::from_utf8(&bytes) {
            let line = 1 + bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
            return Err(script_error(format!("line {line}: not UTF-8 text")));
        }
        if bytes.contains(&0) {
            return Err(script_error("contains a NUL byte".into()));
        }
        for (name, value) in &self.vars {
            let bad = |reason: &str| LiggghtsError::Variable {
                name: name.clone(),
                reason: reason.into(),
            };
            if name.is_empty()
                || name
                    .chars()
                    .any(|c| !(c.is_ascii_alphanumeric() || c == '_'))
            {
                return Err(bad("a variable name is letters, digits and underscores"));
            }
            if value.contains('\0') {
                return Err(bad("the value contains a NUL byte"));
            }
        }
        Ok(())
    }

    /// The argument vector LIGGGHTS's command-line parser sees (its own `-var` syntax).
    fn liggghts_args(&self) -> Vec<String> {
        let mut args = vec!["wetdem-liggghts".to_string()];
        for (name, value) in &self.vars {
            args.extend(["-var".to_string(), name.clone(), value.clone()]);
        }
        for (switch, value) in &self.switches {
            // Debian's LIGGGHTS 3.8 writes to its screen unchecked while it reads a mesh
            // (`InputMeshTri::meshtrifile`): with `-screen none` every `fix mesh/surface`
            // crashes it. /dev/null is as silent.
            let value = match (switch.as_str(), value.as_str()) {
                ("-screen", "none") => "/dev/null",
                _ => value,
            };
            args.extend([switch.clone(), value.to_string()]);
        }
        args
    }

    /// Runs the script in this process (one MPI rank of however many `mpirun` started).
    pub fn run_in_process(&self) -> Result<(), LiggghtsError> {
        self.validate()?;
        let session = SessionBase::for_new_job();
        if let Some(base) = session.path() {
            // Before MPI_Init, in the one thread that starts LIGGGHTS.
            std::env::set_var(TMPDIR_BASE, base);
        }
        host::run(&self.script, &self.liggghts_args())
    }

    /// Runs the script on `ranks` MPI ranks by starting this program again under `mpirun`.
    pub fn run_under_mpirun(&self, ranks: usize) -> Result<(), LiggghtsError> {
        self.validate()?;
        if !AVAILABLE {
            return Err(LiggghtsError::Unavailable);
        }
        let exe = std::env::current_exe().map_err(|e| LiggghtsError::Launch {
            program: "wetdem".into(),
            reason: e.to_string(),
        })?;
        let session = SessionBase::for_new_job();
        let mut cmd = std::process::Command::new("mpirun");
        cmd.arg("-np").arg(ranks.to_string());
        if let Some(base) = session.path() {
            cmd.env(TMPDIR_BASE, base);
        }
        if running_as_root() {
            // Open MPI refuses root unless told so; containers and CI run as root.
            cmd.args(["--allow-run-as-root", "--oversubscribe"]);
            cmd.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
                .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
        }
        cmd.arg(exe).arg("liggghts").arg(&self.script);
        for (name, value) in &self.vars {
            cmd.arg("-var").arg(name).arg(value);
        }
        for (switch, value) in &self.switches {
            cmd.arg(switch).arg(value);
        }
        let status = cmd.status().map_err(|e| LiggghtsError::Launch {
            program: "mpirun (package openmpi-bin)".into(),
            reason: e.to_string(),
        })?;
        if status.success() {
            Ok(())
        } else {
            Err(LiggghtsError::Failed {
                program: format!("mpirun -np {ranks}"),
                status: status.to_string(),
            })
        }
    }
}

/// Open MPI's parameter for where a job's session directory tree goes (by default /tmp).
const TMPDIR_BASE: &str = "OMPI_MCA_orte_tmpdir_base";

/// Open MPI 4 fails now and then when jobs start on one node at the same moment ("A call to
/// mkdir was unable to create the desired directory ... File exists" in orte_init,
/// open-mpi/ompi#8510): they race to create the same session directory in /tmp. Each job wetdem
/// starts, a run in this process or an `mpirun`, gets a base of its own, removed when the job
/// ends; unless the user chose one, or this process is a rank of an `mpirun`'s job.
struct SessionBase(Option<PathBuf>);

impl SessionBase {
    fn for_new_job() -> SessionBase {
        let chosen = std::env::var_os(TMPDIR_BASE).is_some();
        let a_rank = std::env::var_os("OMPI_COMM_WORLD_SIZE").is_some();
        if chosen || a_rank {
            return SessionBase(None);
        }
        let temp = std::env::temp_dir();
        forget_ended_jobs(&temp);
        let base = temp.join(format!("{SESSION_PREFIX}{}", std::process::id()));
        SessionBase(fs::create_dir_all(&base).ok().map(|()| base))
    }

    fn path(&self) -> Option<&std::path::Path> {
        self.0.as_deref()
    }
}

const SESSION_PREFIX: &str = "wetdem-ompi-";

/// A job that LIGGGHTS ended with `exit(1)` left its base behind, emptied by Open MPI: the empty
/// bases of processes that have ended are removed (`remove_dir` removes nothing else).
fn forget_ended_jobs(temp: &std::path::Path) {
    let Ok(entries) = fs::read_dir(temp) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let pid = name.to_str().and_then(|n| n.strip_prefix(SESSION_PREFIX));
        if pid.is_some_and(|pid| !std::path::Path::new("/proc").join(pid).exists()) {
            let _ = fs::remove_dir(entry.path());
        }
    }
}

impl Drop for SessionBase {
    fn drop(&mut self) {
        if let Some(base) = &self.0 {
            let _ = fs::remove_dir_all(base);
        }
    }
}

fn running_as_root() -> bool {
    use std::os::unix::fs::MetadataExt;
    fs::metadata("/proc/self")
        .map(|m| m.uid() == 0)
        .unwrap_or(false)
}

#[cfg(wetdem_liggghts)]
#[allow(
    non_camel_case_types,
    non_snake_case,
    non_upper_case_globals,
    dead_code,
    clippy::all
)]
mod sys {
    include!(concat!(env!("OUT_DIR"), "/liggghts_sys.rs"));
}

#[cfg(wetdem_liggghts)]
mod host {
    use super::{sys, LiggghtsError};
    use std::ffi::{c_char, c_void, CString};
    use std::path::Path;

    pub fn run(script: &Path, args: &[String]) -> Result<(), LiggghtsError> {
        let script_c = CString::new(script.as_os_str().as_encoded_bytes()).map_err(|_| {
            LiggghtsError::Script {
                path: script.to_path_buf(),
                reason: "the path contains a NUL byte".into(),
            }
        })?;
        let args_c: Vec<CString> = args
            .iter()
            .map(|a| CString::new(a.as_str()).expect("validated: no NUL in arguments"))
            .collect();
        let mut argv: Vec<*mut c_char> = args_c.iter().map(|a| a.as_ptr() as *mut c_char).collect();
        argv.push(std::ptr::null_mut());

        // SAFETY: plain MPI and LIGGGHTS library calls in the order the library documents
        // (init, open, file, close, finalize); argv and the script path outlive the calls.
        unsafe {
            sys::wetdem_host_line_buffered_screen();
            let code = sys::wetdem_host_mpi_init();
            if code != 0 {
                return Err(LiggghtsError::Mpi {
                    call: "MPI_Init",
                    code,
                });
            }
            let mut lmp: *mut c_void = std::ptr::null_mut();
            sys::lammps_open(
                args.len() as i32,
                argv.as_mut_ptr(),
                sys::wetdem_host_comm_world(),
                &mut lmp,
            );
            sys::wetdem_host_register_fix(lmp);
            sys::lammps_file(lmp, script_c.as_ptr() as *mut c_char);
            sys::lammps_close(lmp);
            let code = sys::wetdem_host_mpi_finalize();
            if code != 0 {
                return Err(LiggghtsError::Mpi {
                    call: "MPI_Finalize",
                    code,
                });
            }
        }
        Ok(())
    }
}

#[cfg(not(wetdem_liggghts))]
mod host {
    use super::LiggghtsError;
    use std::path::Path;

    pub fn run(_script: &Path, _args: &[String]) -> Result<(), LiggghtsError> {
        Err(LiggghtsError::Unavailable)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_script_and_the_variable() {
        let missing = Run {
            script: "/nonexistent/in.wet".into(),
            vars: vec![],
            switches: Vec::new(),
        };
        let e = missing.validate().unwrap_err().to_string();
        assert!(e.starts_with("/nonexistent/in.wet: cannot read"), "{e}");

        let dir = tempfile::tempdir().unwrap();
        let script = dir.path().join("in.ok");
        fs::write(&script, "units si\n").unwrap();
        let bad_var = Run {
            script: script.clone(),
            vars: vec![("a b".into(), "1".into())],
            switches: Vec::new(),
        };
        assert!(bad_var
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("-var a b:"));
        let ok = Run {
            script,
            vars: vec![("speed".into(), "0.001".into())],
            switches: vec![("-log".into(), "none".into())],
        };
        ok.validate().unwrap();
        assert_eq!(
            ok.liggghts_args(),
            ["wetdem-liggghts", "-var", "speed", "0.001", "-log", "none"]
        );

        let binary = dir.path().join("in.bin");
        fs::write(&binary, b"units si\n\xff\n").unwrap();
        let e = Run {
            script: binary,
            vars: vec![],
            switches: Vec::new(),
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.ends_with("line 2: not UTF-8 text"), "{e}");
    }
}

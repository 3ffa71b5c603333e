//! Where the CLI's output goes, made safe to pipe and checked before the work.
//!
//! * **Standard output that a closed pipe does not break.** `throwlab reproduce | head`
//!   closes the pipe after ten lines; `println!` would then panic ("failed printing to
//!   stdout: Broken pipe", exit 101) and, where a command prints before it writes, lose its
//!   files. [`say!`] writes through [`write_stdout`]: the first write that fails marks
//!   standard output closed, later writes are dropped, and the command goes on to write its
//!   files. A closed pipe ends the command quietly with success (what `head` expects of a
//!   producer); any other failure of standard output (a full disk under a redirect) is
//!   reported by [`stdout_error`] when the command has done its work.
//! * **Output paths checked before the work** ([`output_folder`], [`output_file`]): a path
//!   that cannot be written is an error before minutes of tuning or mapping, not after.

use std::fmt;
use std::io::Write as _;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::CliError;

static CLOSED: AtomicBool = AtomicBool::new(false);
static FAILURE: Mutex<Option<std::io::Error>> = Mutex::new(None);

/// Writes `args` to standard output unless an earlier write failed (see the module doc).
pub fn write_stdout(args: fmt::Arguments<'_>) {
    if CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.flush()) {
        CLOSED.store(true, Ordering::Relaxed);
        if e.kind() != std::io::ErrorKind::BrokenPipe
            && let Ok(mut failure) = FAILURE.lock()
        {
            failure.get_or_insert(e);
        }
    }
}

/// Drops every later write to standard output, as a closed pipe does (for the in-process
/// fuzz, whose thousands of throws would flood the test log).
#[cfg(test)]
pub fn close_stdout() {
    CLOSED.store(true, Ordering::Relaxed);
}

/// The failure of standard output other than a closed pipe, if there was one.
pub fn stdout_error() -> Option<CliError> {
    let source = FAILURE.lock().ok()?.take()?;
    Some(CliError::Io {
        action: "write",
        path: "standard output".into(),
        source,
    })
}

/// `println!` through [`write_stdout`].
macro_rules! say {
    () => {
        $crate::output::write_stdout(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::output::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}
pub(crate) use say;

/// Name of the probe file [`output_folder`] and [`output_file`] create and remove.
const PROBE: &str = ".throwlab-write-check";

fn probe_writable(dir: &Path) -> Result<(), CliError> {
    let probe = dir.join(PROBE);
    std::fs::write(&probe, b"").map_err(CliError::io("write in", dir))?;
    std::fs::remove_file(&probe).map_err(CliError::io("write in", dir))
}

/// Creates the output folder `dir` (and its parents) and checks that files can be
/// written in it, before any work.
pub fn output_folder(dir: &Path) -> Result<(), CliError> {
    if dir.exists() && !dir.is_dir() {
        return Err(CliError::NotAFolder { path: dir.into() });
    }
    std::fs::create_dir_all(dir).map_err(CliError::io("create", dir))?;
    probe_writable(dir)
}

/// Checks, before any work, that the output file `file` can be written: not a folder,
/// in a folder that exists (none is created for a path the user gave) and is writable.
pub fn output_file(file: &Path) -> Result<(), CliError> {
    if file.is_dir() {
        return Err(CliError::FolderNotFile { path: file.into() });
    }
    let dir = match file.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(CliError::NoSuchFolder { path: dir.into() });
    }
    probe_writable(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_paths_are_refused_before_the_work() {
        let tmp = std::env::temp_dir().join(format!("throwlab-output-{}", std::process::id()));
        output_folder(&tmp).unwrap();
        assert!(tmp.is_dir());
        assert!(matches!(
            output_file(&tmp),
            Err(CliError::FolderNotFile { .. })
        ));
        let missing = tmp.join("no/such/x.toml");
        assert!(matches!(
            output_file(&missing),
            Err(CliError::NoSuchFolder { .. })
        ));
        assert!(
            !tmp.join("no").exists(),
            "no folder is created for a given file"
        );
        let file = tmp.join("x.toml");
        output_file(&file).unwrap();
        std::fs::write(&file, "").unwrap();
        assert!(matches!(
            output_folder(&file),
            Err(CliError::NotAFolder { .. })
        ));
        assert!(!tmp.join(PROBE).exists());
        std::fs::remove_dir_all(&tmp).unwrap();
    }
}

//! Output files, one rule for every output the user names:
//!
//! - a regular file (or a name that does not exist yet) is written whole to a temporary file
//!   beside the target, then renamed over it, so a reader never sees half a file and a failed
//!   run leaves no partial one;
//! - a FIFO or a character device (`/dev/null`, a terminal) is written directly: replacing it
//!   by a regular file would break it;
//! - a directory, a block device or a socket is refused (exit 3);
//! - an output that is the same file as any input of the run (the model, `--input` field
//!   data), by device and inode, so through symlinks, hard links and any spelling, is refused
//!   (exit 3).
//!
//! The temporary file is created new (never through an existing name), its name fits the file
//! system's 255-byte name limit, and it is removed on every error and on SIGINT, SIGTERM and
//! SIGHUP (a signal handler that only calls `unlink`, which is async-signal-safe).

use crate::Failure;
use std::ffi::CString;
use std::fs::{File, Metadata, OpenOptions};
use std::io::Write;
use std::os::unix::ffi::OsStrExt;
use std::os::unix::fs::{FileTypeExt, MetadataExt, OpenOptionsExt};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicPtr, Ordering};
use std::sync::{Mutex, Once};

/// The inputs of this run: (device, inode, as given).
static INPUTS: Mutex<Vec<(u64, u64, PathBuf)>> = Mutex::new(Vec::new());

/// The temporary file being written, for the signal handler (a leaked C string, or null).
static PENDING: AtomicPtr<libc::c_char> = AtomicPtr::new(std::ptr::null_mut());

/// The longest file name most file systems take (NAME_MAX).
const NAME_MAX: usize = 255;

/// Records a file the run reads, so that no output may replace it.
pub fn register_input(path: &Path, meta: &Metadata) {
    if let Ok(mut list) = INPUTS.lock() {
        list.push((meta.dev(), meta.ino(), path.to_path_buf()));
    }
}

fn unwritable(path: &Path, why: impl std::fmt::Display) -> Failure {
    Failure { code: 3, message: format!("error: cannot write `{}`: {why}", path.display()) }
}

/// Writes `text` to `path` by the rule above. `model_file` is refused as a target as well (it
/// is also registered when loaded).
pub fn write_atomic(path: &Path, text: &str, model_file: &Path) -> Result<(), Failure> {
    let target = std::fs::metadata(path).ok(); // follows symlinks
    if let Some(meta) = &target {
        let same_as_model =
            std::fs::metadata(model_file).is_ok_and(|m| (m.dev(), m.ino()) == (meta.dev(), meta.ino()));
        let input = INPUTS
            .lock()
            .ok()
            .and_then(|l| {
                l.iter().find(|(d, i, _)| (*d, *i) == (meta.dev(), meta.ino())).map(|(_, _, p)| p.clone())
            })
            .or_else(|| same_as_model.then(|| model_file.to_path_buf()));
        if let Some(input) = input {
            let mut f = unwritable(
                path,
                format!(
                    "it is the input `{}` of this run (refusing to overwrite an input with output)",
                    input.display()
                ),
            );
            // the model file as an output was a usage error (exit 2) before outputs had their
            // own code, and `cli_runs::run_arguments_are_checked` holds it to that
            if same_as_model {
                f.code = 2;
            }
            return Err(f);
        }
        let kind = meta.file_type();
        if kind.is_dir() {
            return Err(unwritable(path, "it is a directory"));
        }
        if kind.is_fifo() {
            return write_fifo(path, text);
        }
        if kind.is_char_device() {
            // written in place: the device gets the text
            return OpenOptions::new()
                .write(true)
                .open(path)
                .and_then(|mut f| f.write_all(text.as_bytes()).and_then(|()| f.flush()))
                .map_err(|e| unwritable(path, e));
        }
        if !kind.is_file() {
            let what = if kind.is_block_device() { "a block device" } else { "not a regular file" };
            return Err(unwritable(
                path,
                format!("it is {what}; outputs go to regular files, FIFOs or character devices"),
            ));
        }
    }
    replace(path, text)
}

/// How long an output FIFO may wait for a reader before it is refused.
const FIFO_WAIT: std::time::Duration = std::time::Duration::from_secs(1);

/// Writes `text` into the FIFO `path` in place, for its reader; refused (exit 3) when no process
/// opens it for reading within [`FIFO_WAIT`] (a blocking open would wait forever).
fn write_fifo(path: &Path, text: &str) -> Result<(), Failure> {
    let start = std::time::Instant::now();
    let mut file = loop {
        // non-blocking: fails with ENXIO while there is no reader
        match OpenOptions::new().write(true).custom_flags(libc::O_NONBLOCK).open(path) {
            Ok(f) => break f,
            Err(e) if e.raw_os_error() == Some(libc::ENXIO) && start.elapsed() < FIFO_WAIT => {
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            Err(e) if e.raw_os_error() == Some(libc::ENXIO) => {
                return Err(unwritable(
                    path,
                    format!("it is a FIFO that no process reads (waited {} s)", FIFO_WAIT.as_secs_f64()),
                ));
            }
            Err(e) => return Err(unwritable(path, e)),
        }
    };
    // blocking writes from here: the reader takes the text at its own pace
    use std::os::fd::AsRawFd;
    let fd = file.as_raw_fd();
    // SAFETY: fcntl on a descriptor this function owns, only changing its status flags.
    unsafe {
        let flags = libc::fcntl(fd, libc::F_GETFL);
        if flags != -1 {
            libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_NONBLOCK);
        }
    }
    file.write_all(text.as_bytes()).and_then(|()| file.flush()).map_err(|e| unwritable(path, e))
}

/// What identifies an output's target file: device and inode where it exists, else the
/// canonical path it would be created at (symlinks followed, `.` and `..` resolved).
#[derive(Clone, Debug, PartialEq, Eq)]
enum Target {
    Inode(u64, u64),
    Path(PathBuf),
    /// A character device: writing it twice is harmless (`/dev/null`).
    Device,
}

fn target_of(path: &Path) -> Target {
    if let Ok(meta) = std::fs::metadata(path) {
        if meta.file_type().is_char_device() {
            return Target::Device;
        }
        return Target::Inode(meta.dev(), meta.ino());
    }
    // a dangling symlink creates its target: follow it (a bounded number of links)
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::read_link(&p) {
            Ok(next) => p = p.parent().map(|d| d.join(&next)).unwrap_or(next),
            Err(_) => break,
        }
    }
    let parent = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let dir = std::fs::canonicalize(parent).unwrap_or_else(|_| parent.to_path_buf());
    Target::Path(p.file_name().map(|n| dir.join(n)).unwrap_or(dir))
}

/// Refuses (exit 3) two outputs of one run that name the same file, by any spelling or through
/// symlinks and hard links: the second would overwrite the first. Character devices such as
/// `/dev/null` may be named twice.
pub fn check_distinct(outputs: &[(&str, &Path)]) -> Result<(), Failure> {
    let targets: Vec<Target> = outputs.iter().map(|(_, p)| target_of(p)).collect();
    for (k, t) in targets.iter().enumerate() {
        if *t == Target::Device {
            continue;
        }
        if let Some(first) = targets[..k].iter().position(|u| u == t) {
            let (flag, path) = outputs[k];
            return Err(unwritable(
                path,
                format!(
                    "{flag} names the same file as {} `{}`",
                    outputs[first].0,
                    outputs[first].1.display()
                ),
            ));
        }
    }
    Ok(())
}

/// Writes a temporary file beside `path` and renames it over `path`.
fn replace(path: &Path, text: &str) -> Result<(), Failure> {
    install_handlers();
    let (tmp, mut file) = create_temp(path).map_err(|e| unwritable(path, e))?;
    let written = file.write_all(text.as_bytes()).and_then(|()| file.sync_data()).and_then(|()| {
        drop(file);
        std::fs::rename(&tmp, path)
    });
    let result = written.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        unwritable(path, e)
    });
    PENDING.store(std::ptr::null_mut(), Ordering::SeqCst);
    result
}

/// A new file `.NAME.tmp-PID[-K]` beside `path`, NAME cut to fit the name limit.
fn create_temp(path: &Path) -> std::io::Result<(PathBuf, File)> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let pid = std::process::id();
    for k in 0..100u32 {
        let suffix = if k == 0 { format!(".tmp-{pid}") } else { format!(".tmp-{pid}-{k}") };
        let room = NAME_MAX - 1 - suffix.len();
        let mut cut = name.len().min(room);
        while !name.is_char_boundary(cut) {
            cut -= 1;
        }
        let tmp = path.with_file_name(format!(".{}{suffix}", &name[..cut]));
        // registered before it exists, so that a signal during the creation removes it too
        let c = CString::new(tmp.as_os_str().as_bytes()).map_err(std::io::Error::other)?;
        PENDING.store(c.into_raw(), Ordering::SeqCst);
        match OpenOptions::new().write(true).create_new(true).mode(0o644).open(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                PENDING.store(std::ptr::null_mut(), Ordering::SeqCst);
                continue;
            }
            Err(e) => {
                PENDING.store(std::ptr::null_mut(), Ordering::SeqCst);
                return Err(e);
            }
        }
    }
    Err(std::io::Error::other("no free temporary file name"))
}

extern "C" fn on_signal(sig: libc::c_int) {
    let p = PENDING.swap(std::ptr::null_mut(), Ordering::SeqCst);
    // SAFETY: `p` is null or a leaked, NUL-terminated C string that is never freed; unlink,
    // signal and raise are async-signal-safe.
    unsafe {
        if !p.is_null() {
            libc::unlink(p);
        }
        libc::signal(sig, libc::SIG_DFL);
        libc::raise(sig);
    }
}

fn install_handlers() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for sig in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
            // SAFETY: installs a handler that is async-signal-safe (see on_signal).
            unsafe {
                let mut action: libc::sigaction = std::mem::zeroed();
                action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
                libc::sigemptyset(&mut action.sa_mask);
                libc::sigaction(sig, &action, std::ptr::null_mut());
            }
        }
    });
}

/// A closed stdout (`dragline check f.loop >&-`) is an error (exit 3), as a full one is. The
/// Rust runtime opens `/dev/null` read-write on a standard descriptor it finds closed (so that
/// no file the run opens takes its number); a shell's `>/dev/null` opens it write-only. So a
/// stdout that is `/dev/null` opened read-write is taken as closed.
pub fn standard_streams() -> Result<(), Failure> {
    use std::os::fd::AsRawFd;
    let fd = std::io::stdout().as_raw_fd();
    // SAFETY: fcntl(F_GETFL) and fstat only query the descriptor.
    let (flags, stat) = unsafe {
        let mut stat: libc::stat = std::mem::zeroed();
        (libc::fcntl(fd, libc::F_GETFL), libc::fstat(fd, &mut stat).eq(&0).then_some(stat))
    };
    let closed = match stat {
        None => true,
        Some(st) => {
            let dev_null = std::fs::metadata("/dev/null").ok().map(|m| MetadataExt::rdev(&m));
            (st.st_mode & libc::S_IFMT) == libc::S_IFCHR
                && Some(st.st_rdev) == dev_null
                && flags != -1
                && (flags & libc::O_ACCMODE) == libc::O_RDWR
        }
    };
    if closed {
        return Err(Failure { code: 3, message: "error: cannot write to stdout: it is closed".into() });
    }
    Ok(())
}

/// Checks an input file before it is read: a regular file (not a FIFO or a device, which could
/// block or never end) of at most `max` bytes. Registers it as an input. Exit 2 otherwise.
pub fn check_input(path: &Path, what: &str, max: u64) -> Result<(), Failure> {
    let meta = std::fs::metadata(path)
        .map_err(|e| Failure::usage(format!("error: cannot read {what} `{}`: {e}", path.display())))?;
    let kind = meta.file_type();
    if kind.is_dir() {
        return Err(Failure::usage(format!("error: `{}` is a directory, not {what}", path.display())));
    }
    if !kind.is_file() {
        return Err(Failure::usage(format!(
            "error: `{}` is not a regular file (a FIFO, a device or a socket); {what} must be a file",
            path.display()
        )));
    }
    if meta.len() > max {
        return Err(Failure::usage(format!(
            "error: `{}` has {} bytes; {what} may have at most {max} bytes ({} MiB)",
            path.display(),
            meta.len(),
            max >> 20
        )));
    }
    register_input(path, &meta);
    Ok(())
}

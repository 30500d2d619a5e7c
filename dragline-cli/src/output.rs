//! Output files: written whole to a temporary file beside the target, then renamed over it, so
//! a reader never sees half a file and a failed run leaves no partial one.

use crate::Failure;
use std::path::Path;

/// Writes `text` to `path` atomically. Refuses to overwrite the model file itself.
pub fn write_atomic(path: &Path, text: &str, model_file: &Path) -> Result<(), Failure> {
    if same_file(path, model_file) {
        return Err(Failure::usage(format!(
            "error: refusing to overwrite the model file `{}` with output",
            path.display()
        )));
    }
    let unwritable = |e: std::io::Error| Failure {
        code: 3,
        message: format!("error: cannot write `{}`: {e}", path.display()),
    };
    if path.is_dir() {
        return Err(Failure {
            code: 3,
            message: format!("error: cannot write `{}`: it is a directory", path.display()),
        });
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, text).map_err(unwritable)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        unwritable(e)
    })
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

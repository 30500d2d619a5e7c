//! The generated code is warning-free as plain source, not only behind the macro.
//!
//! Clippy skips most lints in macro-expanded code, so a crate that calls `dragline::mechanism!`
//! proves little. Instead, every `models/*.loop` is expanded exactly as the macro expands it
//! (and once more forced into the large model's sparse layout, plus the large-model test's chain)
//! (the `dragline expand` source plus the macro's `SOURCE` constant), formatted, and written
//! as one module of a scratch crate under `target/expand-check/` that denies warnings, every
//! clippy lint in `clippy::all` and missing docs. `cargo clippy --all-targets` (so the
//! generated `#[cfg(test)]` module is linted too) must pass on it.
//!
//! The scratch crate depends on `dragline-core` alone, renamed `dragline` (the generated code
//! names only `::dragline` items that `dragline-core` provides at its root), with the
//! workspace's `Cargo.lock`, `--offline`, and its own target directory so it neither waits
//! for the outer cargo's lock nor touches the network.

use dragline_codegen::emit::{emit, EmitOptions, JacobianStorage};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

#[test]
fn generated_code_passes_clippy_as_plain_source() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let krate = root.join("target/expand-check");
    fs::create_dir_all(krate.join("src")).expect("create the scratch crate");

    let mut lib = String::from(LIB_HEADER);
    // every shipped model as the macro expands it, and forced into the large model's layout;
    // the 80-coordinate chain of the large-model test, large by size
    let mut files: Vec<(PathBuf, JacobianStorage, &str)> = Vec::new();
    for path in models(&root.join("models")) {
        files.push((path.clone(), JacobianStorage::Auto, ""));
        files.push((path, JacobianStorage::Sparse, "_sparse"));
    }
    files.push((root.join("tests/models/fourbar_chain40.loop"), JacobianStorage::Auto, ""));
    for (path, storage, suffix) in files {
        let module = format!("{}{suffix}", module_name(&path));
        write_if_changed(&krate.join(format!("src/{module}.rs")), &expand(&path, storage));
        lib.push_str(&format!("\npub mod {module};"));
    }
    lib.push('\n');
    write_if_changed(&krate.join("src/lib.rs"), &lib);
    let core = root.join("dragline-core");
    write_if_changed(&krate.join("Cargo.toml"), &manifest(&core));
    fs::copy(root.join("Cargo.lock"), krate.join("Cargo.lock")).expect("copy Cargo.lock");

    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .args(["clippy", "--all-targets", "--offline", "--", "-D", "warnings"])
        .current_dir(&krate)
        .env("CARGO_TARGET_DIR", root.join("target/expand-check-target"))
        .env("CARGO_TERM_COLOR", "never")
        .output()
        .expect("run cargo clippy");
    assert!(
        out.status.success(),
        "cargo clippy failed on the generated code in {}:\n{}",
        krate.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The scratch crate's root: strict lints; one `pub mod` per model follows.
const LIB_HEADER: &str = "\
//! Code generated from every `models/*.loop` by dragline's `tests/it/expand_clippy.rs`.
#![deny(warnings)]
#![deny(clippy::all)]
#![deny(missing_docs)]
";

/// Every `.loop` file in `dir`, sorted.
fn models(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = fs::read_dir(dir)
        .expect("models/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "loop"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no models in {}", dir.display());
    files
}

/// The formatted source `dragline::mechanism!` generates for `path`, as a documented module.
fn expand(path: &Path, jacobian: JacobianStorage) -> String {
    let src = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let label = path.display().to_string();
    let c = dragline_lang::compile(&src)
        .unwrap_or_else(|d| panic!("{}", dragline_lang::syntax::diag::render_all(&d, &label, &src)));
    let opts = EmitOptions { source_path: Some(label.clone()), jacobian, ..EmitOptions::default() };
    let file: syn::File = syn::parse2(emit(&c.model, &c.derived, &opts))
        .unwrap_or_else(|e| panic!("{label}: the generated code does not parse: {e}"));
    format!("//! Generated from `{label}`.\n\n{}", prettyplease::unparse(&file))
}

/// A module name for a model file: its stem, made an identifier.
fn module_name(path: &Path) -> String {
    let stem = path.file_stem().expect("a file name").to_string_lossy();
    let name: String = stem.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
    if name.starts_with(|c: char| c.is_ascii_digit()) {
        format!("m_{name}")
    } else {
        name
    }
}

/// The scratch crate's manifest: its own workspace, the runtime by path under the name the
/// generated code uses.
fn manifest(core: &Path) -> String {
    format!(
        "[package]\nname = \"dragline-expand-check\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\
         publish = false\n\n[workspace]\n\n[dependencies]\n\
         dragline = {{ package = \"dragline-core\", path = {:?}, default-features = false }}\n",
        core.display().to_string()
    )
}

/// Writes `text` unless the file already holds it, so a warm run re-checks nothing new.
fn write_if_changed(path: &Path, text: &str) {
    if fs::read_to_string(path).is_ok_and(|old| old == text) {
        return;
    }
    fs::write(path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

//! Hostile inputs (issue 12, items 8-11): outputs that are FIFOs, devices or inputs; grids too
//! large to run; model files that are not regular files; odd field data and arguments. Device
//! nodes are made with `mknod` in a scratch directory, never the real `/dev` ones.

use crate::common::*;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Runs `dragline ARGS` in the workspace root, killed after `secs` (then `None`).
fn dragline_timeout(args: &[&str], secs: u64) -> Option<Output> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_dragline"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(secs) {
        if child.try_wait().unwrap().is_some() {
            return Some(child.wait_with_output().unwrap());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn no_panic(o: &Output) {
    let e = stderr(o);
    assert!(!e.contains("panicked") && o.status.code().is_some(), "panic or signal: {:?} {e}", o.status);
}

/// The four-bar with its crank angle as field data (t = 0 .. 1 s).
fn fourbar_supplied(dir: &Path) -> (PathBuf, PathBuf) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let src = std::fs::read_to_string(root.join("models/fourbar.loop")).unwrap();
    let src = src.replace("input theta2(t) = 2*pi*t", "input theta2(t) supplied");
    let model = dir.join("fourbar_supplied.loop");
    std::fs::write(&model, src).unwrap();
    let mut data = String::from("t,value\n");
    for k in 0..=20 {
        let t = 0.05 * k as f64;
        data.push_str(&format!("{t},{}\n", 2.0 * std::f64::consts::PI * t));
    }
    let csv = dir.join("theta2.csv");
    std::fs::write(&csv, data).unwrap();
    (model, csv)
}

fn mknod(path: &Path, major: u32, minor: u32) -> bool {
    Command::new("mknod")
        .args([s(path), "c", &major.to_string(), &minor.to_string()])
        .status()
        .is_ok_and(|st| st.success())
}

// ---- item 8: outputs

#[test]
fn csv_to_a_fifo_is_written_into_it_not_replaced() {
    let dir = scratch("hostile-fifo");
    let fifo = dir.join("out.fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap_or_default())
    };
    let o = dragline_timeout(
        &["track", "models/fourbar.loop", "--t-end", "0.1", "--dt", "0.05", "--csv", s(&fifo)],
        20,
    )
    .expect("finishes");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "still a FIFO");
    let text = reader.join().unwrap();
    assert!(text.starts_with("t,"), "the reader got the CSV: {text:?}");
}

#[test]
fn csv_to_a_character_device_is_written_into_it_not_replaced() {
    let dir = scratch("hostile-chardev");
    let null = dir.join("null");
    if !mknod(&null, 1, 3) {
        eprintln!("mknod is not permitted here: skipped");
        return;
    }
    let o = dragline(&["track", "models/fourbar.loop", "--t-end", "0.1", "--dt", "0.05", "--csv", s(&null)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&null).unwrap().file_type().is_char_device(), "still a device node");
}

#[test]
fn an_output_naming_an_input_is_refused_with_exit_3() {
    let dir = scratch("hostile-inputs");
    let (model, csv) = fourbar_supplied(&dir);
    let data_before = std::fs::read(&csv).unwrap();
    let model_before = std::fs::read(&model).unwrap();
    let input = format!("theta2={}", s(&csv));
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink(&csv, &link).unwrap();
    let spelled = format!("{}/./../{}/theta2.csv", s(&dir), dir.file_name().unwrap().to_str().unwrap());
    let model_link = dir.join("model_link.loop");
    std::os::unix::fs::symlink(&model, &model_link).unwrap();
    for target in [s(&csv), s(&link), &spelled, s(&model), s(&model_link)] {
        for flag in ["--csv", "--json-out", "--plot"] {
            let o = dragline(&[
                "track",
                s(&model),
                "--t-end",
                "1",
                "--dt",
                "0.1",
                "--input",
                &input,
                flag,
                target,
            ]);
            // the model file keeps the exit 2 it had (cli_runs::run_arguments_are_checked)
            let code = if target.ends_with(".loop") { 2 } else { 3 };
            assert_eq!(o.status.code(), Some(code), "{flag} {target}: {}", stderr(&o));
            assert!(stderr(&o).contains("input"), "{}", stderr(&o));
        }
    }
    assert_eq!(std::fs::read(&csv).unwrap(), data_before, "field data unchanged");
    assert_eq!(std::fs::read(&model).unwrap(), model_before, "model unchanged");
}

#[test]
fn a_long_output_name_keeps_its_temporary_name_within_the_limit() {
    let dir = scratch("hostile-longname");
    let out = dir.join(format!("{}.csv", "a".repeat(250)));
    let o = dragline(&["track", "models/fourbar.loop", "--t-end", "0.1", "--dt", "0.05", "--csv", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("t,"));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "no temporary file left");
}

#[test]
fn a_failed_output_leaves_no_temporary_file() {
    let dir = scratch("hostile-notmp");
    let out = dir.join("out.csv");
    std::fs::create_dir(&out).unwrap(); // a directory: refused
    let good = dir.join("good.csv");
    let o = dragline(&[
        "track",
        "models/fourbar.loop",
        "--t-end",
        "0.1",
        "--dt",
        "0.05",
        "--csv",
        s(&good),
        "--json-out",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains(".tmp-")), "{names:?}");
}

#[test]
fn sigterm_while_writing_leaves_no_temporary_file() {
    // a run that writes about 50 MB of output at its end: SIGTERM at fractions of its measured
    // duration, several of which land while a temporary file exists
    let dir = scratch("hostile-sigterm");
    let out = |k: &str| dir.join(format!("o.{k}"));
    let run = || {
        Command::new(env!("CARGO_BIN_EXE_dragline"))
            .args(["track", "models/fourbar.loop", "--t-end", "50", "--dt", "0.001"])
            .args(["--csv", s(&out("csv")), "--json-out", s(&out("json")), "--plot", s(&out("svg"))])
            .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap()
    };
    let start = Instant::now();
    run().wait().unwrap();
    let whole = start.elapsed();
    for fraction in (0..16).map(|k| 0.5 + 0.03 * f64::from(k)) {
        for k in ["csv", "json", "svg"] {
            let _ = std::fs::remove_file(out(k));
        }
        let mut child = run();
        std::thread::sleep(whole.mul_f64(fraction));
        unsafe_kill(child.id());
        let _ = child.wait();
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.contains(".tmp-")), "killed at {fraction} of the run: {names:?}");
    }
}

fn unsafe_kill(pid: u32) {
    let _ = Command::new("kill").args(["-TERM", &pid.to_string()]).status();
}

// ---- item 9: grids

#[test]
fn grids_too_large_are_refused_with_exit_2_and_never_hang() {
    let cases: &[&[&str]] = &[
        &["track", "models/dragline.loop", "--t-end", "1e19", "--dt", "1"],
        &["track", "models/dragline.loop", "--t-end", "1e300", "--dt", "1"],
        &["track", "models/dragline.loop", "--t-end", "10", "--dt", "1e-9"],
        &[
            "integrate",
            "models/fourbar.loop",
            "--alpha",
            "6",
            "--beta",
            "9",
            "--t-end",
            "10",
            "--dt",
            "5e-324",
        ],
        &[
            "integrate",
            "models/fourbar.loop",
            "--alpha",
            "6",
            "--beta",
            "9",
            "--method",
            "dopri",
            "--t-end",
            "1e300",
            "--dt",
            "1e299",
        ],
        &["report", "models/fourbar.loop", "--t-end", "10", "--dt", "1e-9", "--out", "/nonexistent/never"],
    ];
    for args in cases {
        let o = dragline_timeout(args, 10).unwrap_or_else(|| panic!("hangs: {args:?}"));
        no_panic(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
    let o = dragline(&["track", "models/dragline.loop", "--t-end", "10", "--dt", "1e-9"]);
    assert!(stderr(&o).contains("10000000001 points"), "{}", stderr(&o));
}

// ---- item 10: model files that are not regular files

#[test]
fn a_fifo_or_device_as_the_model_is_refused_with_exit_2() {
    let dir = scratch("hostile-model");
    let fifo = dir.join("model.loop");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let zero = dir.join("zero.loop");
    let mut targets = vec![fifo.clone()];
    if mknod(&zero, 1, 5) {
        targets.push(zero);
    }
    for t in &targets {
        let o = dragline_timeout(&["check", s(t)], 10).unwrap_or_else(|| panic!("hangs on {t:?}"));
        no_panic(&o);
        assert_eq!(o.status.code(), Some(2), "{t:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
    }
    // field data as a FIFO too
    let (model, _) = fourbar_supplied(&dir);
    let input = format!("theta2={}", s(&fifo));
    let o = dragline_timeout(&["track", s(&model), "--t-end", "1", "--dt", "0.1", "--input", &input], 10)
        .expect("does not block on a FIFO");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn a_huge_model_file_is_refused_with_its_size() {
    let dir = scratch("hostile-bigmodel");
    let big = dir.join("big.loop");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(17 << 20).unwrap(); // sparse, 17 MiB of NUL
    let o = dragline_timeout(&["check", s(&big)], 10).expect("finishes");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("at most"), "{}", stderr(&o));
}

// ---- item 11: field data, lists, numbers, stdout

fn track_with_data(dir: &Path, data: &[u8]) -> Output {
    let (model, csv) = fourbar_supplied(dir);
    std::fs::write(&csv, data).unwrap();
    let input = format!("theta2={}", s(&csv));
    dragline(&["track", s(&model), "--t-end", "1", "--dt", "0.1", "--input", &input])
}

fn ramp(eol: &str, bom: bool) -> Vec<u8> {
    let mut text = if bom { String::from("\u{feff}") } else { String::new() };
    text.push_str(&format!("t,value{eol}"));
    for k in 0..=10 {
        let t = 0.1 * k as f64;
        text.push_str(&format!("{t},{}{eol}", 2.0 * std::f64::consts::PI * t));
    }
    text.into_bytes()
}

#[test]
fn field_data_with_a_bom_or_lone_cr_line_ends_is_read() {
    let dir = scratch("hostile-bom");
    for (eol, bom) in [("\n", true), ("\r", false), ("\r", true), ("\r\n", true)] {
        let o = track_with_data(&dir, &ramp(eol, bom));
        assert_eq!(o.status.code(), Some(0), "eol {eol:?} bom {bom}: {}", stderr(&o));
    }
}

#[test]
fn a_loop_file_with_lone_cr_line_ends_is_read() {
    let dir = scratch("hostile-cr");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let src = std::fs::read_to_string(root.join("models/fourbar.loop")).unwrap().replace('\n', "\r");
    let model = dir.join("cr.loop");
    std::fs::write(&model, src).unwrap();
    let o = dragline(&["check", s(&model)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_nul_cell_and_an_overflowing_value_get_file_and_line() {
    let dir = scratch("hostile-nul");
    let o = track_with_data(&dir, b"t,value\n0,0\n0.5,\x001\n1,6.28\n");
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("theta2.csv:3: error:") && e.contains("\\0") && !e.contains('\0'), "{e:?}");
    let o = track_with_data(&dir, b"t,value\n0,0\n0.5,1e999\n1,6.28\n");
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("theta2.csv:3: error:") && e.contains("infinity"), "{e:?}");
}

#[test]
fn empty_list_entries_are_an_error() {
    for q in ["1,,,,1", "1,", ",1", "1,,1"] {
        let o = dragline(&["eval", "models/fourbar.loop", "--q", q]);
        assert_eq!(o.status.code(), Some(2), "--q {q}: {}", stderr(&o));
        assert!(stderr(&o).contains("empty"), "{}", stderr(&o));
    }
}

#[test]
fn huge_numbers_print_in_exponent_form() {
    let dir = scratch("hostile-digits");
    let o = track_with_data(&dir, b"t,value\n1e299,0\n1e300,1\n");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    let longest = e.split(|c: char| !c.is_ascii_digit()).map(str::len).max().unwrap_or(0);
    assert!(longest < 20, "a {longest}-digit number: {e}");
    let o = dragline(&["track", "models/fourbar.loop", "--t-end", "1e300", "--dt", "1e299"]);
    let e = stderr(&o);
    let longest = e.split(|c: char| !c.is_ascii_digit()).map(str::len).max().unwrap_or(0);
    assert!(longest < 20, "a {longest}-digit number: {e}");
}

#[test]
fn a_closed_stdout_is_exit_3() {
    let o = Command::new("sh")
        .args(["-c", "exec \"$0\" check models/fourbar.loop >&-", env!("CARGO_BIN_EXE_dragline")])
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
}

#[test]
fn a_closed_stderr_does_not_leak_into_an_output_file() {
    let dir = scratch("hostile-stderr");
    let out = dir.join("out.csv");
    // a warning-producing run (dragline leaves a bound) with stderr closed
    let o = Command::new("sh")
        .args([
            "-c",
            "exec \"$0\" track models/dragline.loop --t-end 10 --dt 0.5 --csv \"$1\" 2>&-",
            env!("CARGO_BIN_EXE_dragline"),
            s(&out),
        ])
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("t,") && !text.contains("bound"), "{}", &text[..200.min(text.len())]);
}

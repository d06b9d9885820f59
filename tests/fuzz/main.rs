//! Every file reader fed random and mutated input: it must answer each with a value or an
//! error, never a panic, an abort (a refused allocation, a stack overflow) or a hang.
//!
//! A custom harness (`harness = false`), because an abort cannot be caught in the process it
//! happens in: the parent runs each reader's cases in a child process of this same binary and
//! reports a child that dies. In the child,
//!
//! - inputs come from proptest with a seeded ChaCha generator, so a run is repeatable: random
//!   bytes, random runs of the tokens the formats give meaning to, and (mostly) real files of
//!   the repository mutated by bit flips, byte writes, insertions, deletions, duplicated and
//!   spliced chunks, truncation, extreme numbers (`nan`, `1e308`, `4294967295`, ...) written
//!   over a number, and, for binary formats, extreme values written over header fields and
//!   over the values after a parameter's name;
//! - each input is written to a file before it is read (so that it survives an abort of the
//!   child), a panic hook records any panic (also one that a reader catches itself, as the
//!   mesh loading does around mesh-loader), and a failing input is shrunk by proptest and saved;
//! - a global allocator refuses any allocation that would take the live heap above
//!   [`MEMORY_LIMIT`], so an unbounded size from the input aborts the child instead of the
//!   machine;
//! - a watchdog thread ends the child when one case runs longer than the case time limit.
//!
//! Adding a reader is one row of [`targets`]. Environment: `AXISCAL_FUZZ_CASES` (cases per
//! reader), `AXISCAL_FUZZ_SEED`, `AXISCAL_FUZZ_JOBS` (children at once),
//! `AXISCAL_FUZZ_CASE_S` (the watchdog's limit), `AXISCAL_FUZZ_REPLAY=FILE` (read FILE once
//! with the named reader, in process); arguments name the readers to run (substrings).

use std::alloc::{GlobalAlloc, Layout, System};
use std::borrow::Cow;
use std::fmt::Display;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestError, TestRng, TestRunner};

use axiscal::calibration::{CalibrationOptions, Method, calibrate};
use axiscal::io::recordings::detect::detect;
use axiscal::io::recordings::joint_log::JointLog;
use axiscal::io::recordings::point_list::{NameTable, Naming, read_point_list};
use axiscal::io::recordings::{Format, LengthUnit, Limits, Recording, c3d_bytes, parse_recording};

/// The live heap a child may hold: an allocation beyond it means a size taken from the input
/// without a bound (the largest seed, 1.1 MB of COLLADA, parses in far less).
const MEMORY_LIMIT: usize = 1 << 30;

/// Cases per reader in `cargo test`: the whole harness in about 40 s in debug on 2 cores.
const DEFAULT_CASES: u32 = 300;

/// Seconds one case may run (debug build, the largest seeds) before it counts as a hang.
const DEFAULT_CASE_S: u64 = 20;

mod guards;
mod inputs;
mod readers;

use guards::*;
use inputs::*;
use readers::*;

// ---------------------------------------------------------------------------------------------
// Running

fn env_number<T: std::str::FromStr>(name: &str, default: T) -> T {
    match std::env::var(name) {
        Ok(value) => value
            .parse()
            .unwrap_or_else(|_| panic!("{name}={value} is not a number")),
        Err(_) => default,
    }
}

fn all_targets() -> &'static [Target] {
    static TARGETS: OnceLock<Vec<Target>> = OnceLock::new();
    TARGETS.get_or_init(targets)
}

/// Where failing inputs and each child's working file go.
fn out_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz")
}

/// A failing input's file: the reader's name, the kind of failure, the format's extension.
fn saved_path(target: &Target, kind: &str) -> PathBuf {
    out_dir().join(format!("{}-{kind}-{}", target.name, target.file))
}

/// The 32-byte ChaCha seed of one reader's run.
fn rng_seed(name: &str, seed: u64) -> [u8; 32] {
    let mut state = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64 ^ seed, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    let mut out = [0u8; 32];
    for chunk in out.chunks_exact_mut(8) {
        // splitmix64
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        chunk.copy_from_slice(&(z ^ (z >> 31)).to_le_bytes());
    }
    out
}

/// The child: one reader's cases; the exit status says how they went.
fn child(target: &'static Target) -> ExitCode {
    let cases = env_number("AXISCAL_FUZZ_CASES", DEFAULT_CASES);
    let seed = env_number("AXISCAL_FUZZ_SEED", 1u64);
    let work = out_dir().join(target.name);
    std::fs::create_dir_all(&work).expect("the fuzz working folder");
    let input = work.join(target.file);
    let clock = Instant::now();
    watchdog(
        Duration::from_secs(env_number("AXISCAL_FUZZ_CASE_S", DEFAULT_CASE_S)),
        input.clone(),
        saved_path(target, "hang"),
        clock,
    );
    record_panics();
    let seeds = Arc::new(seed_bytes(target));
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_time: 60_000,
        max_shrink_iters: 2_000,
        rng_algorithm: RngAlgorithm::ChaCha,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &rng_seed(target.name, seed));
    let mut runner = TestRunner::new_with_rng(config, rng);
    let accepted = AtomicU64::new(0);
    let largest = AtomicUsize::new(0);
    let result = runner.run(&inputs(target, seeds), |bytes| {
        std::fs::write(&input, &bytes).expect("the fuzz input file");
        largest.fetch_max(bytes.len(), Ordering::Relaxed);
        *PANIC.lock().unwrap_or_else(|e| e.into_inner()) = None;
        STARTED_MS.store(clock.elapsed().as_millis() as u64 + 1, Ordering::Relaxed);
        let read = std::panic::catch_unwind(|| (target.read)(&bytes, &input));
        STARTED_MS.store(0, Ordering::Relaxed);
        // Also a panic the reader caught itself (axiscal's mesh loader turns one of the mesh
        // library's into a warning): a reader must not panic at all.
        if let Some(panic) = PANIC.lock().unwrap_or_else(|e| e.into_inner()).take() {
            return Err(TestCaseError::fail(panic));
        }
        if matches!(read, Ok(Ok(()))) {
            accepted.fetch_add(1, Ordering::Relaxed);
        }
        Ok(())
    });
    let summary = format!(
        "{:<20} {cases:>7} cases {:>7} read without error, largest input {:>8} B, peak heap {:>6.1} MB, {:>6.1} s",
        target.name,
        accepted.load(Ordering::Relaxed),
        largest.load(Ordering::Relaxed),
        PEAK.load(Ordering::Relaxed) as f64 / 1e6,
        clock.elapsed().as_secs_f64(),
    );
    match result {
        Ok(()) => {
            println!("{summary}");
            ExitCode::SUCCESS
        }
        Err(TestError::Fail(reason, bytes)) => {
            let saved = saved_path(target, "panic");
            std::fs::write(&saved, &bytes).expect("the failing input");
            println!(
                "{summary}\nFAIL {}: {reason}\n  the shrunk input ({} B) is saved at {}\n  replay it: AXISCAL_FUZZ_REPLAY={} cargo test --test fuzz -- {} (found with AXISCAL_FUZZ_SEED={seed} AXISCAL_FUZZ_CASES={cases})",
                target.name,
                bytes.len(),
                saved.display(),
                saved.display(),
                target.name,
            );
            ExitCode::FAILURE
        }
        Err(TestError::Abort(reason)) => {
            println!(
                "{summary}\nFAIL {}: proptest aborted: {reason}",
                target.name
            );
            ExitCode::FAILURE
        }
    }
}

/// Reads the file `AXISCAL_FUZZ_REPLAY` names once with each selected reader, in process.
fn replay(file: &Path, selected: &[&'static Target]) -> ExitCode {
    let bytes = std::fs::read(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    for target in selected {
        let work = out_dir().join(target.name);
        std::fs::create_dir_all(&work).expect("the fuzz working folder");
        let input = work.join(target.file);
        std::fs::write(&input, &bytes).expect("the fuzz input file");
        match (target.read)(&bytes, &input) {
            Ok(()) => println!("{}: read without error", target.name),
            Err(error) => println!("{}: refused: {error}", target.name),
        }
    }
    ExitCode::SUCCESS
}

/// How a child that did not exit by itself ended, from its status and its last words.
fn death(status: std::process::ExitStatus, stderr: &str) -> String {
    use std::os::unix::process::ExitStatusExt;
    let why = if stderr.contains("memory allocation of") {
        format!("an allocation over the {} MiB bound", MEMORY_LIMIT >> 20)
    } else if stderr.contains("overflowed its stack") {
        "a stack overflow".to_owned()
    } else {
        "an abort".to_owned()
    };
    match status.signal() {
        Some(signal) => format!("killed by signal {signal} ({why})"),
        None => format!("exit status {status}"),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Ok(name) = std::env::var("AXISCAL_FUZZ_CHILD") {
        let target = all_targets()
            .iter()
            .find(|t| t.name == name)
            .expect("a known reader");
        return child(target);
    }
    // Arguments that are not flags select readers by substring, as test filters do.
    let filters: Vec<&String> = args.iter().filter(|a| !a.starts_with('-')).collect();
    let selected: Vec<&'static Target> = all_targets()
        .iter()
        .filter(|t| filters.is_empty() || filters.iter().any(|f| t.name.contains(f.as_str())))
        .collect();
    if let Ok(file) = std::env::var("AXISCAL_FUZZ_REPLAY") {
        return replay(Path::new(&file), &selected);
    }
    std::fs::create_dir_all(out_dir()).expect("the fuzz folder");
    let jobs = env_number(
        "AXISCAL_FUZZ_JOBS",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
    );
    println!(
        "fuzzing {} readers, {} cases each (AXISCAL_FUZZ_CASES), seed {} (AXISCAL_FUZZ_SEED), {jobs} at a time",
        selected.len(),
        env_number("AXISCAL_FUZZ_CASES", DEFAULT_CASES),
        env_number("AXISCAL_FUZZ_SEED", 1u64),
    );
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            scope.spawn(|| {
                while let Some(target) = selected.get(next.fetch_add(1, Ordering::Relaxed)) {
                    let output = Command::new(std::env::current_exe().expect("this test binary"))
                        .env("AXISCAL_FUZZ_CHILD", target.name)
                        .output()
                        .expect("the child starts");
                    let stderr = String::from_utf8_lossy(&output.stderr);
                    let mut report = String::from_utf8_lossy(&output.stdout).into_owned();
                    if !output.status.success() {
                        if output.status.code().is_none() {
                            let saved = saved_path(target, "crash");
                            let _ = std::fs::copy(
                                out_dir().join(target.name).join(target.file),
                                &saved,
                            );
                            report.push_str(&format!(
                                "FAIL {}: {}; the input is saved at {}\n",
                                target.name,
                                death(output.status, &stderr),
                                saved.display()
                            ));
                        }
                        report.push_str(&stderr);
                        failures
                            .lock()
                            .unwrap_or_else(|e| e.into_inner())
                            .push(target.name);
                    }
                    print!("{report}");
                    let _ = std::io::stdout().flush();
                }
            });
        }
    });
    let failures = failures.into_inner().unwrap_or_else(|e| e.into_inner());
    if failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        println!("readers that failed: {}", failures.join(", "));
        ExitCode::FAILURE
    }
}

//! Studies on two MPI ranks give the files of the threaded run, byte for byte: optimise, sweep
//! and Monte Carlo, and a study killed under `mpirun` and resumed. Built only with the `mpi`
//! feature (`cargo test --release -p btcs-cli --features mpi --test mpi`, which `.ci/run`
//! does); it needs `mpirun` (Debian: openmpi-bin) and fails, not skips, without it.

#![cfg(feature = "mpi")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("btcs-mpi-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `mpirun -n 2 btcs ARGS` (oversubscribed: CI has two cores; allowed as root, as CI runs).
fn mpirun(args: &[&str]) -> Command {
    let mut c = Command::new("mpirun");
    c.args(["-n", "2", "--oversubscribe", env!("CARGO_BIN_EXE_btcs")])
        .args(args)
        .current_dir(root())
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_rmaps_base_oversubscribe", "1");
    c
}

fn run(mut c: Command) -> Output {
    let o = c.output().expect("mpirun (Debian package openmpi-bin) is needed for the MPI tests");
    assert!(
        o.status.success(),
        "{:?} failed:\n{}{}",
        c,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn btcs(args: &[&str]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_btcs"));
    c.args(args).current_dir(root());
    run(c)
}

/// Every file under `a` equals its namesake under `b`, byte for byte, but what says how the
/// invocation ran: its record (`provenance.json`) and the lines that give a run's wall time
/// (`"wall_s"` in a run's `summary.json`, "… s wall." in its `report.md`).
fn same_files(a: &Path, b: &Path) {
    let mut names = Vec::new();
    collect(a, a, &mut names);
    assert!(!names.is_empty());
    for n in names {
        if n.file_name().is_some_and(|f| f == "provenance.json") {
            continue;
        }
        let timeless = |bytes: Vec<u8>| -> Vec<u8> {
            match String::from_utf8(bytes) {
                Ok(t) => {
                    t.lines().filter(|l| !l.contains("wall")).collect::<Vec<_>>().join("\n").into_bytes()
                }
                Err(e) => e.into_bytes(),
            }
        };
        let x = timeless(std::fs::read(a.join(&n)).unwrap());
        let y = std::fs::read(b.join(&n)).map(timeless);
        assert!(
            y.as_ref().is_ok_and(|y| *y == x),
            "{} differs between the threaded and the MPI run",
            n.display()
        );
    }
}

fn collect(base: &Path, dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            collect(base, &p, out);
        } else {
            out.push(p.strip_prefix(base).unwrap().to_path_buf());
        }
    }
}

const STUDY: &str = "examples/optimise/pad-transition.toml";
const SMALL: [&str; 4] = ["--set", "optimise.population=6", "--set", "optimise.generations=2"];

#[test]
fn a_study_on_two_ranks_writes_the_threaded_files() {
    let dir = scratch("optimise");
    let (threads, ranks) = (dir.join("threads"), dir.join("ranks"));
    let mut args = vec!["optimise", STUDY, "-q", "--jobs", "1", "--out"];
    btcs(&[&args[..], &[threads.to_str().unwrap()], &SMALL[..]].concat());
    args.push(ranks.to_str().unwrap());
    run({
        let mut c = mpirun(&args);
        c.args(SMALL);
        c
    });
    same_files(&threads, &ranks);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_and_a_monte_carlo_on_two_ranks_write_the_threaded_files() {
    let dir = scratch("sweep-mc");
    let sweep = [
        "sweep",
        "examples/verification/hslm-resonance.toml",
        "--speeds",
        "200:320:10",
        "-q",
        "--jobs",
        "1",
        "--out",
    ];
    let (a, b) = (dir.join("sweep-threads"), dir.join("sweep-ranks"));
    btcs(&[&sweep[..], &[a.to_str().unwrap()]].concat());
    run(mpirun(&[&sweep[..], &[b.to_str().unwrap()]].concat()));
    same_files(&a, &b);
    let mc =
        ["montecarlo", STUDY, "-n", "7", "--scatter", "speed=normal(83,2)", "-q", "--jobs", "1", "--out"];
    let (a, b) = (dir.join("mc-threads"), dir.join("mc-ranks"));
    btcs(&[&mc[..], &[a.to_str().unwrap()]].concat());
    run(mpirun(&[&mc[..], &[b.to_str().unwrap()]].concat()));
    same_files(&a, &b);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The process of MPI rank `rank` whose command line holds `marker`.
fn rank_process(rank: u32, marker: &str) -> Option<u32> {
    for e in std::fs::read_dir("/proc").ok()?.flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else { continue };
        let cmdline = std::fs::read(e.path().join("cmdline")).unwrap_or_default();
        let environ = std::fs::read(e.path().join("environ")).unwrap_or_default();
        let has = |bytes: &[u8], what: &str| bytes.split(|&b| b == 0).any(|w| w == what.as_bytes());
        if String::from_utf8_lossy(&cmdline).contains(marker)
            && has(&environ, &format!("OMPI_COMM_WORLD_RANK={rank}"))
        {
            return Some(pid);
        }
    }
    None
}

#[test]
fn a_study_whose_worker_rank_dies_says_what_was_lost_and_resumes_to_the_uninterrupted_result() {
    let dir = scratch("resume");
    let (whole, killed) = (dir.join("whole"), dir.join("killed"));
    let gens = ["--set", "optimise.population=6", "--set", "optimise.generations=4"];
    btcs(
        &[&["optimise", STUDY, "-q", "--jobs", "1", "--out", whole.to_str().unwrap()][..], &gens[..]]
            .concat(),
    );
    // Start on two ranks and, once the first checkpoint is there, kill rank 1 outright
    // (SIGKILL: nothing of it runs after): mpirun ends the job, rank 0 names what was being
    // computed; then resume on two ranks.
    let args = [&["optimise", STUDY, "-q", "--jobs", "1", "--out", killed.to_str().unwrap()][..], &gens[..]]
        .concat();
    let child = mpirun(&args).stderr(std::process::Stdio::piped()).spawn().expect("mpirun");
    let started = Instant::now();
    while !killed.join("checkpoint.json").exists() && started.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(20));
    }
    // Well inside the next round (a round of this study takes about a second), where designs
    // are in flight: between rounds nothing is lost and rank 0 ends without a word.
    std::thread::sleep(Duration::from_millis(200));
    let worker = rank_process(1, killed.to_str().unwrap()).expect("rank 1 of the job");
    let _ = Command::new("kill").args(["-KILL", &worker.to_string()]).status();
    let o = child.wait_with_output().unwrap();
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "the job went on without its rank 1");
    assert!(
        said.contains("rank 1: item") && said.contains("--resume") && said.contains("rank 1"),
        "rank 0 did not say what was lost:\n{said}"
    );
    // The kill came before the end (else this test proves nothing about resuming).
    assert!(!killed.join("results.json").exists(), "the study finished before the kill");
    run(mpirun(&[&args[..], &["--resume"][..]].concat()));
    same_files(&whole, &killed);
    let _ = std::fs::remove_dir_all(&dir);
}

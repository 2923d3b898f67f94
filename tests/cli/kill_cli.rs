//! SIGKILL at pseudo-random points of a `run` and of a `sweep`, repeated for a bounded time:
//! nothing of the command's own clean-up runs, yet the folder is always one run's complete
//! output. A `run` killed over a folder that holds a complete earlier run leaves, once the
//! next command opened the folder (one that writes it, or a `compare` that reads it: either
//! rolls a commit cut short forward, `io::journal`), exactly the earlier run's files or
//! exactly the new run's, manifest included, byte for byte; before that, nothing visible
//! has changed unless the kill fell in the commit's renames. Half the kills fall at random
//! points of the whole run, half in its commit, whose renames the test hook
//! `DSS_NN_FAULT_COMMIT_PAUSE_MS` slows down. A killed sweep (some kills in its slowed
//! commit) always resumes to the files of the uninterrupted one, byte for byte.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use dss_nn::io::journal::JOURNAL;
use dss_nn::io::lock::{FolderLock, LOCK_FILE};

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");
const PAUSE: &str = "DSS_NN_FAULT_COMMIT_PAUSE_MS";

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-kill-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// SplitMix64: the kill points, reproducible from the seed printed on failure.
struct Points(u64);

impl Points {
    fn next_ms(&mut self, max: u64) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        (z ^ (z >> 31)) % max
    }
}

/// A folder's visible state: its files and folders (not the hidden ones) with their bytes;
/// `run.json` by the `--set` of its command line (its other keys are the invocation: the
/// output folder, the peak memory), a folder by its name.
fn state(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return BTreeMap::new();
    };
    entries
        .map(|e| e.unwrap())
        .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
        .map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let bytes = if e.file_type().unwrap().is_dir() {
                Vec::new()
            } else {
                std::fs::read(e.path()).unwrap()
            };
            let bytes = if name == "run.json" {
                let text = String::from_utf8_lossy(&bytes).into_owned();
                let seed = text.find("sensors.seed=").map(|at| &text[at..at + 14]);
                seed.unwrap_or("no seed").as_bytes().to_vec()
            } else {
                bytes
            };
            (name, bytes)
        })
        .collect()
}

/// The folder's hidden names but the lock file (reused, never an output: `io::lock`).
fn hidden(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') && n != LOCK_FILE)
        .collect()
}

/// What the next command into the folder does first: take its lock (rolling a commit cut
/// short forward, removing the killed command's temporaries), here released at once.
fn open(dir: &Path) {
    if dir.is_dir() {
        drop(FolderLock::acquire(dir).unwrap());
    }
}

fn run_cmd(out: &Path, seed: usize, pause: bool) -> Command {
    let mut c = Command::new(BIN);
    c.arg("run")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml"))
        .args([
            "--quiet",
            "--no-plots",
            "--controllers",
            "lqr,lqr-nn-emod",
            "--set",
        ])
        .arg(format!("sensors.seed={seed}"))
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    if pause {
        c.env(PAUSE, "40");
    }
    c
}

fn kill_after(mut cmd: Command, ms: u64) -> bool {
    let mut child = cmd.spawn().unwrap();
    std::thread::sleep(Duration::from_millis(ms));
    let finished = child.try_wait().unwrap().is_some();
    let _ = child.kill(); // SIGKILL
    child.wait().unwrap();
    finished
}

/// Kills `cmd` `ms` after its commit journal appeared in `dir` (it renames its files then).
fn kill_in_commit(mut cmd: Command, dir: &Path, ms: u64) -> bool {
    let mut child = cmd.spawn().unwrap();
    let t0 = Instant::now();
    while !std::fs::read_to_string(dir.join(JOURNAL)).is_ok_and(|j| j.contains("\"commit\"")) {
        if child.try_wait().unwrap().is_some() || t0.elapsed() > Duration::from_secs(60) {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(Duration::from_millis(ms));
    let finished = child.try_wait().unwrap().is_some();
    let _ = child.kill(); // SIGKILL
    child.wait().unwrap();
    finished
}

#[test]
fn a_run_killed_anywhere_leaves_exactly_the_earlier_or_the_new_run() {
    let d = tmp("run");
    // the two states: runs with sensor seeds 1 and 2 (seeds of one digit: see `state`)
    let refs: Vec<BTreeMap<String, Vec<u8>>> = [1, 2]
        .iter()
        .map(|&seed| {
            let r = d.join(format!("ref-{seed}"));
            assert!(run_cmd(&r, seed, false).status().unwrap().success());
            state(&r)
        })
        .collect();
    assert_ne!(refs[0]["summary.csv"], refs[1]["summary.csv"]);
    let x = d.join("x");
    let t = Instant::now();
    assert!(run_cmd(&x, 1, false).status().unwrap().success());
    let run_ms = t.elapsed().as_millis() as u64;
    assert_eq!(state(&x), refs[0]);
    let renames = refs[0].len() as u64;
    // kill points over the whole run and a little after; with the paused renames, over
    // the commit
    let span = (run_ms * 5 / 4).max(50);
    let seed = 0x5eed_u64;
    let mut points = Points(seed);
    let t0 = Instant::now();
    let (mut kills, mut completed, mut mid_commit) = (0, 0, 0);
    // the state the folder holds: refs[cur]
    let mut cur = 0;
    while t0.elapsed() < Duration::from_secs(12) {
        let target = 1 - cur;
        let pause = kills % 2 == 1;
        let (ms, finished) = if pause {
            let ms = points.next_ms(renames * 40);
            (ms, kill_in_commit(run_cmd(&x, target + 1, true), &x, ms))
        } else {
            let ms = points.next_ms(span);
            (ms, kill_after(run_cmd(&x, target + 1, false), ms))
        };
        kills += 1;
        let ctx = format!("seed {seed:#x}, kill {kills} after {ms} ms (in the commit: {pause})");
        let journal = std::fs::read_to_string(x.join(JOURNAL)).unwrap_or_default();
        let committing = journal.contains("\"commit\"");
        let now = state(&x);
        if committing {
            // killed during the renames: each file is the earlier run's or the new one's
            mid_commit += 1;
            for (name, bytes) in &now {
                assert!(
                    refs.iter().any(|r| r.get(name) == Some(bytes)),
                    "{ctx}: {name} is neither run's ({} bytes)",
                    bytes.len()
                );
            }
        } else if !finished {
            // no commit journal: the earlier run whole, or the new one whole when the kill
            // came after its commit ended but before the process exited (its last output
            // and teardown): never a mix
            assert!(
                now == refs[cur] || now == refs[target],
                "{ctx}: changed outside its commit"
            );
        }
        // the next command opens the folder: one run's files, whole, and nothing else;
        // every other commit cut short is completed by a `compare` that reads the folder
        if committing && mid_commit % 2 == 0 {
            let o = Command::new(BIN)
                .arg("compare")
                .arg(&x)
                .arg(d.join("ref-1"))
                .args(["--quiet", "--no-plots", "--out"])
                .arg(d.join("compare"))
                .output()
                .unwrap();
            assert!(
                o.status.success(),
                "{ctx}: compare: {}",
                String::from_utf8_lossy(&o.stderr)
            );
        } else {
            open(&x);
        }
        let now = state(&x);
        let matched = if now == refs[target] {
            target
        } else {
            assert_eq!(now, refs[cur], "{ctx}: neither the earlier nor the new run");
            cur
        };
        if committing || finished {
            assert_eq!(matched, target, "{ctx}: a decided commit was not completed");
        }
        assert!(hidden(&x).is_empty(), "{ctx}: left {:?}", hidden(&x));
        completed += usize::from(finished);
        cur = matched;
    }
    eprintln!(
        "{kills} runs killed: {completed} had completed, {mid_commit} in the middle of their \
         renames"
    );
    assert!(
        kills - completed >= 5,
        "only {} runs killed midway in 12 s",
        kills - completed
    );
    assert!(
        mid_commit >= 3,
        "only {mid_commit} kills in the renames: the commit was not tested"
    );
    // a run to the end: exactly its files, the killed commands' temporaries gone
    assert!(run_cmd(&x, 2, false).status().unwrap().success());
    assert_eq!(state(&x), refs[1], "seed {seed:#x}: after {kills} kills");
    assert!(hidden(&x).is_empty());
}

fn sweep_cmd(sc: &Path, out: &Path, resume: bool, pause: bool) -> Command {
    let mut c = Command::new(BIN);
    c.arg("sweep")
        .arg(sc)
        .args(["--quiet", "--threads", "1", "--out"])
        .arg(out);
    if resume {
        c.arg("--resume");
    }
    if pause {
        c.env(PAUSE, "40");
    }
    c.stdout(Stdio::null()).stderr(Stdio::null());
    c
}

#[test]
fn a_sweep_killed_anywhere_and_resumed_again_and_again_ends_with_the_uninterrupted_files() {
    let d = tmp("sweep");
    std::fs::create_dir_all(&d).unwrap();
    let sc = d.join("sweep.toml");
    std::fs::write(
        &sc,
        "name = \"kill\"\ncontrollers = [\"lqr\", \"lqr-nn-emod\"]\n\
         [signal]\nduration = 1.0\nramp_time = 1.0\ndelays = [0.0, 0.3]\n\
         [sweep]\nsamples = 12\nseed = 9\n\
         [[sweep.params]]\npath = \"truth.body.mass_scale\"\nuniform = { lo = 0.9, hi = 1.3 }\n\
         [[sweep.params]]\npath = \"sensors.seed\"\nuniform = { lo = 1, hi = 1000 }\n",
    )
    .unwrap();
    let full = d.join("full");
    let t = Instant::now();
    assert!(
        sweep_cmd(&sc, &full, false, false)
            .status()
            .unwrap()
            .success()
    );
    let span = (t.elapsed().as_millis() as u64 * 3 / 2).max(50);
    let mut want = state(&full);
    want.remove("run.json");
    let seed = 0xc0ffee_u64;
    let mut points = Points(seed);
    let t0 = Instant::now();
    let mut round = 0;
    while t0.elapsed() < Duration::from_secs(8) {
        let y = d.join(format!("y-{round}"));
        // a fresh sweep killed, then resumed and killed, a few times, then resumed to the end
        let mut resume = false;
        for i in 0..3 {
            let pause = (round + i) % 2 == 1;
            let ms = points.next_ms(span + if pause { 8 * 40 } else { 0 });
            kill_after(sweep_cmd(&sc, &y, resume, pause), ms);
            resume = true;
            // opened again: no sweep file, or all of them (the sweep's own or none)
            open(&y);
            let mut now = state(&y);
            now.remove("run.json");
            now.remove("sweep-partial");
            let ctx = format!("seed {seed:#x}, round {round}, kill {i}");
            assert!(
                now.is_empty() || now == want,
                "{ctx}: a part of the sweep's files: {:?}",
                now.keys()
            );
            assert!(hidden(&y).is_empty(), "{ctx}: left {:?}", hidden(&y));
        }
        let o = sweep_cmd(&sc, &y, true, false).output().unwrap();
        assert!(
            o.status.success(),
            "seed {seed:#x}, round {round}: the resume failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let mut got = state(&y);
        got.remove("run.json");
        assert_eq!(got, want, "seed {seed:#x}, round {round}");
        assert!(hidden(&y).is_empty());
        round += 1;
    }
    assert!(round >= 2, "only {round} rounds in 8 s");
}

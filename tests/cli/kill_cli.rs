//! SIGKILL at pseudo-random points of a `run` and of a `sweep`, repeated for a bounded time:
//! nothing of the command's own clean-up runs, yet every file of the folder is complete, the
//! earlier or the new one (the folder's files change one rename at a time), the manifest
//! lists them all, the next command clears the killed one's temporaries, and a killed sweep
//! always resumes to the files of the uninterrupted one, byte for byte.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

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

/// The folder's files (hidden ones too) with their bytes; `run.json` (the command line and
/// peak memory of its command) by its presence only.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return BTreeMap::new();
    };
    entries
        .map(|e| {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            let bytes = if name == "run.json" || e.file_type().unwrap().is_dir() {
                Vec::new()
            } else {
                std::fs::read(e.path()).unwrap()
            };
            (name, bytes)
        })
        .collect()
}

fn run_cmd(out: &Path, seed: u32) -> Command {
    let mut c = Command::new(BIN);
    c.arg("run")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml"))
        .args(["--quiet", "--controllers", "lqr,lqr-nn-emod", "--set"])
        .arg(format!("sensors.seed={seed}"))
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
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

#[test]
fn a_run_killed_anywhere_leaves_complete_files_of_either_run_and_the_next_cleans_up() {
    let d = tmp("run");
    // the two states: runs with sensor seeds 1 and 2
    let refs: Vec<BTreeMap<String, Vec<u8>>> = [1, 2]
        .iter()
        .map(|&seed| {
            let r = d.join(format!("ref-{seed}"));
            assert!(run_cmd(&r, seed).status().unwrap().success());
            contents(&r)
        })
        .collect();
    assert_ne!(refs[0]["summary.csv"], refs[1]["summary.csv"]);
    let x = d.join("x");
    let t = Instant::now();
    assert!(run_cmd(&x, 1).status().unwrap().success());
    // kill points over the whole run and a little after
    let span = (t.elapsed().as_millis() as u64 * 5 / 4).max(50);
    let seed = 0x5eed_u64;
    let mut points = Points(seed);
    let t0 = Instant::now();
    let (mut kills, mut completed) = (0, 0);
    while t0.elapsed() < Duration::from_secs(8) {
        let target = 1 + kills % 2;
        let ms = points.next_ms(span);
        let finished = kill_after(run_cmd(&x, target as u32), ms);
        kills += 1;
        let now = contents(&x);
        let listed = dss_nn::io::manifest::read_manifest(&x);
        for (name, bytes) in &now {
            let ctx = format!("seed {seed:#x}, kill {kills} after {ms} ms: {name}");
            if name == "manifest.txt" || name == ".dss-nn.lock" {
                continue;
            }
            if let Some(listed_name) = name.strip_prefix('.') {
                // a temporary file of the killed command, of a listed name
                let of = listed_name.split(".tmp-").next().unwrap();
                assert!(
                    of == "manifest.txt" || listed.iter().any(|l| l == of),
                    "{ctx}: stray hidden file"
                );
                continue;
            }
            assert!(
                listed.contains(name),
                "{ctx}: not in the manifest {listed:?}"
            );
            assert!(
                refs.iter().any(|r| r.get(name) == Some(bytes)),
                "{ctx}: neither run's file ({} bytes)",
                bytes.len()
            );
        }
        if finished {
            completed += 1;
            let mut want = refs[target - 1].clone();
            want.insert("run.json".into(), Vec::new());
            let mut got = now.clone();
            got.remove(".dss-nn.lock");
            assert_eq!(got, want, "seed {seed:#x}: a completed run's folder");
        }
    }
    eprintln!("{kills} runs killed, {completed} of them had completed");
    assert!(
        kills - completed >= 5,
        "only {} runs killed midway in 8 s",
        kills - completed
    );
    // a run to the end: exactly its files, the killed commands' temporaries gone
    assert!(run_cmd(&x, 2).status().unwrap().success());
    let mut got = contents(&x);
    got.remove(".dss-nn.lock");
    assert_eq!(got, refs[1], "seed {seed:#x}: after {kills} kills");
}

fn sweep_cmd(sc: &Path, out: &Path, resume: bool) -> Command {
    let mut c = Command::new(BIN);
    c.arg("sweep")
        .arg(sc)
        .args(["--quiet", "--threads", "1", "--out"])
        .arg(out);
    if resume {
        c.arg("--resume");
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
    assert!(sweep_cmd(&sc, &full, false).status().unwrap().success());
    let span = (t.elapsed().as_millis() as u64 * 3 / 2).max(50);
    let mut want = contents(&full);
    want.remove("run.json");
    let seed = 0xc0ffee_u64;
    let mut points = Points(seed);
    let t0 = Instant::now();
    let mut round = 0;
    while t0.elapsed() < Duration::from_secs(8) {
        let y = d.join(format!("y-{round}"));
        // a fresh sweep killed, then resumed and killed, a few times, then resumed to the end
        let mut resume = false;
        for _ in 0..3 {
            kill_after(sweep_cmd(&sc, &y, resume), points.next_ms(span));
            resume = true;
        }
        let o = sweep_cmd(&sc, &y, true).output().unwrap();
        assert!(
            o.status.success(),
            "seed {seed:#x}, round {round}: the resume failed"
        );
        let mut got = contents(&y);
        got.remove("run.json");
        got.remove(".dss-nn.lock");
        assert_eq!(got, want, "seed {seed:#x}, round {round}");
        round += 1;
    }
    assert!(round >= 2, "only {round} rounds in 8 s");
}

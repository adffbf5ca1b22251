//! `cargo xtask peers [--sizes 10,50,100] [--sizes hinfsyn=10,30] [--routines care,lyap]
//! [--budget S] [--with-libslicot] [--report]`: per-call timings of robctl against its peers (SLICOT
//! through slycot, scipy, python-control) on the same machine in the same run, by the method
//! of `../shared/peers/README.md` ("Timing a robctl routine against its peer, fairly"):
//!
//! 1. the venv comes from PyPI through `sh ../shared/peers/setup.sh target/peers/venv`
//!    (`WITH_LIBSLICOT=1` with `--with-libslicot`, which apt-gets Debian's SLICOT 5.0 for
//!    AB09CD and AB13AD, routines slycot 0.7.1 does not wrap); it is (re)built whenever its
//!    Python cannot import the peer packages, so a fresh checkout needs only Rust and Python 3;
//! 2. the problems are generated here from fixed seeds (module `problems`; the reductions use
//!    the slicot-mor models at n = 120, 270, 348) and written to `target/peers/problems/`;
//!    both sides read the same files;
//! 3. single-threaded on both sides: `OMP_NUM_THREADS=OPENBLAS_NUM_THREADS=MKL_NUM_THREADS=1`
//!    in Python's environment before it starts (the script checks `threadpoolctl`), and
//!    `RAYON_NUM_THREADS=1` for the Rust timing process (a child of this one);
//! 4. warm-up, then the median (and minimum) of ≥ 3 calls and ≥ 1 s of calls (one timed
//!    call when the warm-up took over 20 s);
//! 5. only the call is timed (inputs prepared outside the timed region);
//! 6. routine by routine, Python then Rust, alternating.
//!
//! Sizes: a plain `--sizes` list applies to the kernels (freqresp … zeros; default
//! 10, 50, 100, 200); `hinfsyn` (10, 30, 60, 100), `hsvd`/`balred`/`hankelmr` (120, 270, 348)
//! and `h1` (300000 samples) keep their defaults unless given as `--sizes routine=list`.
//!
//! Output: a table on stdout, `target/peers/ratios.md` and `target/peers/ratios.json`
//! (a list of `{"routine","n","robctl_s","peer","peer_s","ratio"}`, medians in seconds,
//! ratio = robctl / peer), and `target/peers/results.json` with both sides' raw records. The
//! report also lists what each side returned (γ and the independently computed closed-loop
//! norm for hinfsyn, HSVs, reduction errors, H1 bins, Riccati residuals), so that a ratio is
//! read only where both solved the same problem.
//!
//! `results.json` is rewritten after every routine with `"complete": false` (`true` once the
//! run has finished), so an interrupted run keeps what it measured; `--report` prints the
//! table of the given routines and sizes from that file without measuring anything.

mod problems;
mod rust_side;
mod table;

pub use rust_side::rust_child;

use crate::util::repo_root;
use problems::{ROUTINES, default_sizes, h1_data, problem};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use table::{check_line, join, markdown};

fn cpu_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}

fn write_atomic(path: &Path, text: &str) -> Result<(), String> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Entry point; returns the exit code.
pub fn main(args: &[String]) -> i32 {
    match run(args) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("peers: {e}");
            1
        }
    }
}

/// Parses `10,50` into sizes.
fn parse_sizes(v: &str) -> Result<Vec<usize>, String> {
    v.split(',')
        .map(|s| {
            s.trim()
                .parse::<usize>()
                .map_err(|e| format!("--sizes {v:?}: {e}"))
        })
        .collect()
}

/// The routines to run and the sizes of each.
fn plan(
    routines: &[String],
    common: Option<&Vec<usize>>,
    per_routine: &[(String, Vec<usize>)],
) -> Vec<(String, Vec<usize>)> {
    routines
        .iter()
        .map(|r| {
            let sizes = per_routine
                .iter()
                .rev()
                .find(|(name, _)| name == r)
                .map(|(_, s)| s.clone())
                .or_else(|| {
                    // A plain `--sizes` list sets the sizes of the kernels (issue 3), whose
                    // defaults are the same list; hinfsyn, the reductions and h1 keep theirs.
                    common
                        .filter(|_| default_sizes(r) == default_sizes("lyap"))
                        .cloned()
                })
                .unwrap_or_else(|| default_sizes(r));
            (r.clone(), sizes)
        })
        .collect()
}

const USAGE: &str = "usage: cargo xtask peers [--sizes 10,50] [--sizes hinfsyn=10,30] \
    [--routines care,lyap] [--budget S] [--with-libslicot] [--report]";

/// True when the venv's Python imports every peer package.
fn venv_ok(python: &Path) -> bool {
    python.exists()
        && Command::new(python)
            .args(["-c", "import numpy, scipy, control, slycot, threadpoolctl"])
            .output()
            .is_ok_and(|o| o.status.success())
}

fn setup_venv(root: &Path, libslicot: bool) -> Result<(), String> {
    eprintln!(
        "==> {}sh ../shared/peers/setup.sh target/peers/venv",
        if libslicot { "WITH_LIBSLICOT=1 " } else { "" }
    );
    let mut c = Command::new("sh");
    c.current_dir(root)
        .arg("../shared/peers/setup.sh")
        .arg("target/peers/venv");
    if libslicot {
        c.env("WITH_LIBSLICOT", "1");
    }
    let st = c.status().map_err(|e| format!("setup.sh: {e}"))?;
    if !st.success() {
        return Err(format!("setup.sh failed ({st})"));
    }
    Ok(())
}

/// JSON lines of a child's stdout.
fn json_lines(bytes: &[u8]) -> Vec<Value> {
    String::from_utf8_lossy(bytes)
        .lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .collect()
}

/// Builds the venv if needed, writes the problems and times both sides, routine by routine;
/// returns the Rust and the peer records.
fn measure(
    plan: &[(String, Vec<usize>)],
    budget: f64,
    libslicot: bool,
) -> Result<(Vec<Value>, Vec<Value>), String> {
    let root = repo_root();
    let dir = root.join("target/peers");
    let python = dir.join("venv/bin/python");
    std::fs::create_dir_all(dir.join("problems")).map_err(|e| e.to_string())?;
    // A fresh machine has no venv; a half-built one (interrupted pip) is rebuilt too.
    if libslicot || !venv_ok(&python) {
        setup_venv(&root, libslicot)?;
    }
    let script = root.join("peers/time_peers.py");
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let (mut rust, mut peer) = (Vec::new(), Vec::new());
    for (r, sizes) in plan {
        let mut files: Vec<PathBuf> = Vec::new();
        for &n in sizes {
            let prob = problem(r, n)?;
            if let Some(name) = prob["data_file"].as_str() {
                let bytes: Vec<u8> = h1_data(n, prob["seed"].as_u64().unwrap_or(0))
                    .iter()
                    .flat_map(|x| x.to_le_bytes())
                    .collect();
                let path = dir.join("problems").join(name);
                let tmp = path.with_extension("tmp");
                std::fs::write(&tmp, bytes).map_err(|e| format!("{}: {e}", tmp.display()))?;
                std::fs::rename(&tmp, &path).map_err(|e| format!("{}: {e}", path.display()))?;
            }
            let p = dir.join(format!("problems/{r}_n{n}.json"));
            write_atomic(&p, &prob.to_string())?;
            files.push(p);
        }
        // Python first, then Rust, routine by routine.
        eprintln!("==> peers: {r} (python)");
        let out = Command::new(&python)
            .arg(&script)
            .args(&files)
            .env("OMP_NUM_THREADS", "1")
            .env("OPENBLAS_NUM_THREADS", "1")
            .env("MKL_NUM_THREADS", "1")
            .env("PEERS_BUDGET", budget.to_string())
            .output()
            .map_err(|e| format!("{}: {e}", python.display()))?;
        eprint!("{}", String::from_utf8_lossy(&out.stderr));
        if !out.status.success() {
            return Err(format!("time_peers.py failed on {r}"));
        }
        peer.extend(json_lines(&out.stdout));
        eprintln!("==> peers: {r} (robctl)");
        let out = Command::new(&exe)
            .arg("__peers-rust")
            .args(&files)
            .env("RAYON_NUM_THREADS", "1")
            .env("XTASK_PEERS_BUDGET", budget.to_string())
            .output()
            .map_err(|e| e.to_string())?;
        eprint!("{}", String::from_utf8_lossy(&out.stderr));
        for v in json_lines(&out.stdout) {
            if let Some(err) = v.get("error") {
                eprintln!("peers: robctl {r} n={}: {err}", v["n"]);
            }
            rust.push(v);
        }
        // Saved after every routine, so an interrupted run keeps what it measured.
        let raw = serde_json::json!({"robctl": rust, "peers": peer, "complete": false});
        write_atomic(&dir.join("results.json"), &raw.to_string())?;
    }
    Ok((rust, peer))
}

fn run(args: &[String]) -> Result<(), String> {
    let mut common: Option<Vec<usize>> = None;
    let mut per_routine: Vec<(String, Vec<usize>)> = Vec::new();
    let mut routines: Vec<String> = ROUTINES.iter().map(|s| s.to_string()).collect();
    let mut libslicot = false;
    let mut budget = 1.0f64;
    let mut report_only = false;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--sizes" => {
                let v = it.next().ok_or("--sizes needs a list")?;
                match v.split_once('=') {
                    Some((r, list)) if ROUTINES.contains(&r) => {
                        per_routine.push((r.to_string(), parse_sizes(list)?));
                    }
                    Some((r, _)) => return Err(format!("--sizes: unknown routine {r:?}")),
                    None => common = Some(parse_sizes(v)?),
                }
            }
            "--routines" => {
                let v = it.next().ok_or("--routines needs a list")?;
                routines = v.split(',').map(|s| s.trim().to_string()).collect();
                if let Some(bad) = routines.iter().find(|r| !ROUTINES.contains(&r.as_str())) {
                    return Err(format!(
                        "unknown routine {bad:?} (known: {})",
                        ROUTINES.join(", ")
                    ));
                }
            }
            "--budget" => {
                budget = it
                    .next()
                    .and_then(|s| s.parse().ok())
                    .ok_or("--budget needs seconds")?;
            }
            "--with-libslicot" => libslicot = true,
            "--report" => report_only = true,
            other => return Err(format!("unknown argument {other:?}; {USAGE}")),
        }
    }
    let plan = plan(&routines, common.as_ref(), &per_routine);
    let dir = repo_root().join("target/peers");
    let (rust, peer) = if report_only {
        let path = dir.join("results.json");
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let v: Value =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        if v["complete"] != Value::Bool(true) {
            eprintln!(
                "peers: {} is from an interrupted run; routines it lacks show as missing",
                path.display()
            );
        }
        let list = |k: &str| v[k].as_array().cloned().unwrap_or_default();
        (list("robctl"), list("peers"))
    } else {
        measure(&plan, budget, libslicot)?
    };
    let rows = join(&rust, &peer, &plan);
    let checks: Vec<String> = plan
        .iter()
        .flat_map(|(r, sizes)| sizes.iter().map(move |&n| (r, n)))
        .filter_map(|(r, n)| check_line(r, n, &rust, &peer))
        .collect();
    let date = Command::new("date")
        .args(["-u", "+%Y-%m-%d %H:%M UTC"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    let threads = peer
        .iter()
        .find_map(|v| v.get("blas_threads").cloned())
        .unwrap_or(Value::Null);
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|t| t.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into());
    let header = format!(
        "Peer timings, {date}, {} ({} logical cores, load average {load} at the end). Medians per \
         call; single-threaded (OMP/OPENBLAS/MKL_NUM_THREADS=1, RAYON_NUM_THREADS=1; BLAS threads \
         seen by threadpoolctl: {threads}). Produced by `cargo xtask peers{}`; on a shared \
         machine the figures are indicative.",
        cpu_name(),
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        args.iter().map(|a| format!(" {a}")).collect::<String>()
    );
    let md = markdown(&rows, &header, &checks);
    print!("{md}");
    write_atomic(&dir.join("ratios.md"), &md)?;
    let j = Value::Array(rows.iter().map(table::Ratio::to_json).collect());
    write_atomic(
        &dir.join("ratios.json"),
        &serde_json::to_string_pretty(&j).map_err(|e| e.to_string())?,
    )?;
    if report_only {
        // results.json is the input here; it stays as the run left it.
        eprintln!("peers: wrote target/peers/ratios.md and ratios.json from results.json");
        return Ok(());
    }
    let raw = serde_json::json!({"robctl": rust, "peers": peer, "complete": true});
    write_atomic(
        &dir.join("results.json"),
        &serde_json::to_string_pretty(&raw).map_err(|e| e.to_string())?,
    )?;
    eprintln!(
        "peers: wrote target/peers/ratios.md, ratios.json and results.json (both sides' raw records)"
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_sizes_set_the_kernels_only() {
        let r: Vec<String> = ["lyap", "hinfsyn", "h1"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let p = plan(&r, Some(&vec![10]), &[("hinfsyn".into(), vec![5])]);
        assert_eq!(p[0].1, vec![10]);
        assert_eq!(p[1].1, vec![5]);
        assert_eq!(p[2].1, vec![300_000]);
        assert_eq!(plan(&r, None, &[])[1].1, vec![10, 30, 60, 100]);
    }

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_sizes("10, 50").expect("ok"), vec![10, 50]);
        assert!(parse_sizes("10,x").is_err());
    }
}

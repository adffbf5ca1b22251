//! Shared helpers of the analysis tests: a reader for SLICOT example data (Fortran
//! list-directed input, `shared/benchmarks/slicot-examples/READ_ORDER.md`), the loader of the
//! peer reference cases (`shared/peers/SCHEMA.md`) and the one-to-one matching of §6.
#![allow(dead_code)]
#![allow(clippy::unwrap_used)] // Test helpers: a malformed reference file should panic.

use nalgebra::DMatrix;
use robctl_lti::{Complex64, StateSpace};
use serde_json::Value;

/// `shared/` seen from this crate.
pub fn shared(rel: &str) -> String {
    format!("{}/../../shared/{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// A Fortran list-directed reader: each `item` starts on a new line, values are separated by
/// blanks, commas or line breaks, and the rest of the line where an item ends is discarded.
pub struct ListReader {
    lines: Vec<String>,
    line: usize,
}

impl ListReader {
    /// Reads `data/<name>.dat` and skips the title line.
    pub fn slicot(name: &str) -> Self {
        let p = shared(&format!("benchmarks/slicot-examples/data/{name}.dat"));
        let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"));
        ListReader {
            lines: text.lines().map(str::to_string).collect(),
            line: 1,
        }
    }

    /// The next `count` values as text (one READ).
    pub fn item(&mut self, count: usize) -> Vec<String> {
        let mut out = Vec::new();
        while out.len() < count {
            let l = self
                .lines
                .get(self.line)
                .unwrap_or_else(|| panic!("data ended while reading {count} values"));
            self.line += 1;
            for t in l.split(|c: char| c.is_whitespace() || c == ',') {
                if !t.is_empty() && out.len() < count {
                    out.push(t.to_string());
                }
            }
        }
        out
    }

    /// `count` reals of one READ.
    pub fn reals(&mut self, count: usize) -> Vec<f64> {
        self.item(count).iter().map(|t| fortran_f64(t)).collect()
    }

    /// A `rows×cols` matrix given row by row.
    pub fn matrix_rows(&mut self, rows: usize, cols: usize) -> DMatrix<f64> {
        let v = self.reals(rows * cols);
        DMatrix::from_row_slice(rows, cols, &v)
    }

    /// `A` (n×n), `B` (n×m), `C` (p×n), `D` (p×m), each given row by row, in that order.
    pub fn system_rows(
        &mut self,
        n: usize,
        m: usize,
        p: usize,
    ) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let a = self.matrix_rows(n, n);
        let b = self.matrix_rows(n, m);
        let c = self.matrix_rows(p, n);
        let d = self.matrix_rows(p, m);
        (a, b, c, d)
    }

    /// A `rows×cols` matrix given column by column.
    pub fn matrix_cols(&mut self, rows: usize, cols: usize) -> DMatrix<f64> {
        let v = self.reals(rows * cols);
        DMatrix::from_column_slice(rows, cols, &v)
    }
}

/// Parses a Fortran real (`1.0`, `0.5D+06`, `2`).
pub fn fortran_f64(t: &str) -> f64 {
    t.replace(['D', 'd'], "E")
        .parse()
        .unwrap_or_else(|e| panic!("bad real {t:?}: {e}"))
}

/// The text of `results/<name>.res`.
pub fn slicot_result(name: &str) -> String {
    let p = shared(&format!("benchmarks/slicot-examples/results/{name}.res"));
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"))
}

/// The numbers on the non-empty lines that follow the first line containing `heading`, up to
/// the next empty line (or text line). Returns one `Vec` per line.
pub fn block_after(res: &str, heading: &str) -> Vec<Vec<f64>> {
    let mut it = res.lines().skip_while(|l| !l.contains(heading));
    it.next()
        .unwrap_or_else(|| panic!("heading {heading:?} not found"));
    let mut out = Vec::new();
    for l in it {
        let t = l.trim();
        if t.is_empty() {
            if out.is_empty() {
                continue;
            }
            break;
        }
        let nums: Option<Vec<f64>> = t
            .split_whitespace()
            .map(|w| w.replace(['D', 'd'], "E").parse::<f64>().ok())
            .collect();
        match nums {
            Some(v) => out.push(v),
            None if out.is_empty() => continue, // a column-title line
            None => break,
        }
    }
    out
}

/// Loads `peers/refs-public/<kind>.json` (or its parts) and returns the cases.
pub fn peer_cases(kind: &str) -> Vec<Value> {
    let dir = shared("peers/refs-public");
    let whole = format!("{dir}/{kind}.json");
    let mut files = Vec::new();
    if std::path::Path::new(&whole).exists() {
        files.push(whole);
    } else {
        for i in 1.. {
            let p = format!("{dir}/{kind}_part{i}.json");
            if !std::path::Path::new(&p).exists() {
                break;
            }
            files.push(p);
        }
    }
    assert!(!files.is_empty(), "no reference file for {kind}");
    let mut cases = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let v: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["schema"], "peers-refs/1");
        cases.extend(v["cases"].as_array().unwrap().iter().cloned());
    }
    cases
}

/// A real matrix (array of rows) with the given shape (empty shapes allowed).
pub fn json_matrix(v: &Value, rows: usize, cols: usize) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(rows, cols);
    if rows == 0 || cols == 0 {
        return m;
    }
    for (i, r) in v.as_array().unwrap().iter().enumerate() {
        for (j, x) in r.as_array().unwrap().iter().enumerate() {
            m[(i, j)] = x.as_f64().unwrap();
        }
    }
    m
}

/// A state-space system `{"n","m","p","dt","A","B","C","D"}`.
pub fn json_sys(v: &Value) -> StateSpace {
    let n = v["n"].as_u64().unwrap() as usize;
    let m = v["m"].as_u64().unwrap() as usize;
    let p = v["p"].as_u64().unwrap() as usize;
    let dt = v["dt"].as_f64().unwrap();
    let a = json_matrix(&v["A"], n, n);
    let b = json_matrix(&v["B"], n, m);
    let c = json_matrix(&v["C"], p, n);
    let d = json_matrix(&v["D"], p, m);
    if dt > 0.0 {
        StateSpace::new_discrete(a, b, c, d, dt).unwrap()
    } else {
        StateSpace::new(a, b, c, d).unwrap()
    }
}

/// A complex vector `{"re": [..], "im": [..]}`.
pub fn json_cvec(v: &Value) -> Vec<Complex64> {
    let re = v["re"].as_array().unwrap();
    let im = v["im"].as_array().unwrap();
    re.iter()
        .zip(im)
        .map(|(r, i)| Complex64::new(r.as_f64().unwrap(), i.as_f64().unwrap()))
        .collect()
}

/// A vector of reals or of integers.
pub fn json_f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// A vector of non-negative integers.
pub fn json_usizes(v: &Value) -> Vec<usize> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect()
}

/// SCHEMA §6: is there a perfect one-to-one matching of `ours` to `reference` with
/// `|ours[a] − reference[b]| ≤ tol[b]`? Bipartite matching by augmenting paths (Kuhn), so
/// clustered elements are handled exactly.
pub fn match_sets(ours: &[Complex64], reference: &[Complex64], tol: &[f64]) -> bool {
    if ours.len() != reference.len() {
        return false;
    }
    let n = ours.len();
    let adj: Vec<Vec<usize>> = (0..n)
        .map(|b| {
            (0..n)
                .filter(|&a| (ours[a] - reference[b]).norm() <= tol[b])
                .collect()
        })
        .collect();
    let mut owner: Vec<Option<usize>> = vec![None; n];
    fn augment(
        b: usize,
        adj: &[Vec<usize>],
        seen: &mut [bool],
        owner: &mut [Option<usize>],
    ) -> bool {
        for &a in &adj[b] {
            if seen[a] {
                continue;
            }
            seen[a] = true;
            if owner[a].is_none() || augment(owner[a].unwrap(), adj, seen, owner) {
                owner[a] = Some(b);
                return true;
            }
        }
        false
    }
    (0..n).all(|b| {
        let mut seen = vec![false; n];
        augment(b, &adj, &mut seen, &mut owner)
    })
}

/// Sorted copy of a multiset of integers.
pub fn sorted(mut v: Vec<usize>) -> Vec<usize> {
    v.sort_unstable();
    v
}

//! Runs hinfsyn on every COMPleib plant with nx ≤ 100 (`shared/benchmarks/compleib/`) and
//! prints the table of `README.md` (acceptance rule: `tests/common/compleib.rs`).
//!
//! ```text
//! cargo run -p robctl-hinf --example compleib            # all 112 plants
//! cargo run -p robctl-hinf --example compleib -- AC4 HE5 # a selection
//! ```
#![allow(clippy::unwrap_used)] // harness: a panic is the failure report

#[path = "../tests/common/compleib.rs"]
mod compleib;

fn main() {
    let names: Vec<String> = std::env::args().skip(1).collect();
    let refs: Vec<_> = compleib::refs()
        .into_iter()
        .filter(|r| names.is_empty() || names.contains(&r.name))
        .collect();
    let mut rows = Vec::new();
    for r in &refs {
        let row = compleib::run(r);
        eprintln!(
            "{:<10} nx {:>3} {:?} γ {:?} norm {:?} {:.2} s {}",
            row.name, row.nx, row.verdict, row.gamma, row.verified, row.secs, row.note
        );
        rows.push(row);
    }
    let count = |v: compleib::Verdict, regular: bool| {
        rows.iter()
            .zip(&refs)
            .filter(|(row, r)| row.verdict == v && r.regular == regular)
            .count()
    };
    use compleib::Verdict::{Fail, NoRef, Pass};
    println!("{}", compleib::table(&rows));
    println!(
        "regular: {} pass, {} fail; singular/other: {} pass, {} fail, {} without reference; total time {:.1} s",
        count(Pass, true),
        count(Fail, true),
        count(Pass, false),
        count(Fail, false),
        count(NoRef, false),
        rows.iter().map(|r| r.secs).sum::<f64>()
    );
}

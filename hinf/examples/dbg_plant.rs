#![allow(clippy::unwrap_used, missing_docs)]
#[path = "../tests/common/compleib.rs"]
mod compleib;
use robctl_hinf::{HinfOptions, hinfsyn};
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = &args[0];
    let eps: f64 = args[1].parse().unwrap();
    let p = compleib::plant(name);
    let g: Option<f64> = args.get(2).map(|v| v.parse().unwrap());
    let o = HinfOptions {
        gamma: g,
        regularize: if eps > 0.0 { Some(eps) } else { None },
        ..HinfOptions::default()
    };
    match hinfsyn(&p, &o) {
        Ok(s) => {
            for t in &s.history {
                println!("{:.6e} {} {}", t.gamma, t.accepted, t.why);
            }
            println!("gamma {}", s.gamma);
        }
        Err(e) => println!("ERR {e}"),
    }
}

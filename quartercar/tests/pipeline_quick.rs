//! Smoke test of the quick pipeline (60 s records): the report has every key of
//! `targets.json` as a finite number, and the H1 block count of a 60 s record (145 blocks
//! belong to 300 s only).

use robctl_quartercar::figures::{FIGURES, write_figures};
use robctl_quartercar::pipeline::{PipelineOptions, run};
use robctl_quartercar::report::{
    TARGETS_PATH, compare, load_targets, lookup, to_json, write_report, write_report_with_figures,
};
use robctl_quartercar::rig::{Rig, RigConfig};

#[test]
fn quick_pipeline_report_is_complete_and_finite() {
    let rig = Rig::new(RigConfig::default()).unwrap();
    let opts = PipelineOptions {
        seconds: 60.0,
        ..PipelineOptions::default()
    };
    let res = run(&rig, &opts, |_| {}).unwrap();
    let doc = to_json(&res);

    // Welch: (60000 − 4096) / 2048 + 1 = 28 blocks, not the 145 of a 300 s record.
    let blocks = lookup(&doc, "identification.h1_blocks").and_then(|v| v.as_u64());
    assert_eq!(blocks, Some((60_000 - 4096) / 2048 + 1));

    let targets = load_targets(TARGETS_PATH).unwrap();
    for (id, key, val, _, _, _) in compare(&doc, &targets) {
        let v = val.unwrap_or_else(|| panic!("{id}: key {key} missing"));
        assert!(v.is_finite(), "{id}: {key} = {v}");
    }
    // The returned controller is the best iterate and never worse than D = I.
    let f = &res.design.figures;
    assert!(f.mu_best <= f.mu_iter0);
    assert!(res.design.k_discrete.is_stable().unwrap());
    let stages = [
        "experiment",
        "h1",
        "fit",
        "uncertainty",
        "validation",
        "synthesis",
        "closed_loop",
    ];
    for stage in stages {
        let s = lookup(&doc, &format!("stage_seconds.{stage}")).and_then(|v| v.as_f64());
        assert!(s.is_some_and(|s| s >= 0.0), "stage_seconds.{stage}");
    }
    assert_eq!(lookup(&doc, "seed.road").and_then(|v| v.as_u64()), Some(1));
    // Structural: 6 + 6 states for the 2 × 2 common-denominator model and one Padé state.
    assert_eq!(res.identified.fit.model.nx(), 13);
    assert!(
        res.uncertainty
            .weights
            .iter()
            .all(|w| w.sys.is_stable().unwrap())
    );

    let dir = std::env::temp_dir().join(format!("robctl-pipeline-quick-{}", std::process::id()));
    write_report(&dir, &doc, Some(&targets)).unwrap();
    let back: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(back, doc);
    assert!(
        std::fs::read_to_string(dir.join("report.md"))
            .unwrap()
            .contains("| S3 |")
    );

    // The figures of the run: every file written, with drawn lines, and linked from the report.
    let figs = write_figures(&dir, rig.config(), &res).unwrap();
    assert_eq!(figs.len(), FIGURES.len());
    write_report_with_figures(&dir, &doc, Some(&targets), &figs).unwrap();
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    for (file, _) in &figs {
        let svg = std::fs::read_to_string(dir.join(file)).unwrap();
        assert!(svg.contains("<polyline"), "{file} has no line");
        assert!(
            html.contains(&format!("<img src=\"{file}\"")),
            "{file} not in report.html"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

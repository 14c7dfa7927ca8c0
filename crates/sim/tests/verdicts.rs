//! The study's verdicts as a value: `summary.md` embeds exactly what `verdicts_md` renders from
//! `verdicts`, and a verdict's line reads as the committed docs/results/summary.md's.

use ratefuse_sim::StandProfile;
use ratefuse_sim::experiment::{StudyConfig, run_study};
use ratefuse_sim::summary::{Verdict, summary_md, verdicts, verdicts_md};

#[test]
fn summary_embeds_the_rendered_verdicts() {
    let cfg = StudyConfig {
        rates_deg_s: vec![0.001, 0.01, 100.0, 1000.0],
        windows_s: vec![0.1, 0.01],
        ..StudyConfig::quick(8, 3)
    };
    let study = run_study(&StandProfile::default(), &cfg, &|| ()).unwrap();
    let v = verdicts(&study);
    assert_eq!(v.len(), cfg.scenarios.len() * cfg.windows_s.len());
    let md = summary_md(&study, "test", 1.0);
    // the section as `ratefuse reproduce` used to cut it out of the text
    let start = md.find("### Verdicts").unwrap();
    let end = start + md[start..].find("\nWhy:").unwrap();
    assert_eq!(&md[start..end], verdicts_md(&v));
    assert!(md.contains(&format!("\n\n{}\nWhy:", verdicts_md(&v))));
    for x in &v {
        let line = x.to_string();
        assert!(md.contains(&format!("\n- {line}\n")), "{line}");
        assert_eq!(x.low_claim_met, line.contains("25-30 % is met"), "{line}");
        assert_eq!(x.high_claim_met, line.contains(">10x is met"), "{line}");
    }
}

#[test]
fn a_verdict_reads_as_the_committed_summary() {
    let v = Verdict {
        scenario: "random_only",
        window_s: 0.1,
        low_vs_switching: 3.64,
        low_vs_best_single: 1.25,
        high_vs_switching: 5.0,
        high_vs_best_single: 1.48,
        low_claim_met: true,
        high_claim_met: false,
    };
    assert_eq!(
        verdicts_md(&[v]),
        "### Verdicts\n\n- random_only, T = 0.1 s: low rates 3.64x over switching (73 % lower error: the paper's 25-30 % is met), 1.25x over the best single ML sensor; high rates 5.00x over switching (the paper's >10x is not met), 1.48x over the best single ML sensor.\n"
    );
    let worse = Verdict { low_vs_switching: 0.8, low_claim_met: false, ..v };
    assert!(
        worse
            .to_string()
            .contains("0.80x over switching (25 % higher error: the paper's 25-30 % is not met)")
    );
    assert_eq!(verdicts_md(&[]), "### Verdicts\n\n");
}

//! The core against the packages engineers would use instead: filterpy's Kalman filter,
//! allantools' overlapping Allan deviation, scikit-learn's Gaussian mixture. The vectors are
//! committed, made by `scripts/gen_reference_vectors.py` (its header names the command).

use nalgebra::Matrix2;
use ratefuse_core::KalmanCv;
use ratefuse_core::allan::oadev;
use ratefuse_core::em::{EmOptions, fit_mixture};

fn rows(name: &str) -> Vec<Vec<String>> {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect()
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

/// filterpy and the core compute the same expressions in the same order up to rounding; 1e-9
/// relative (to the larger of the value and the state's scale) leaves room for the different
/// association of the 2x2 products over 400 steps and nothing more.
#[test]
fn kalman_matches_filterpy() {
    let data = rows("kalman_filterpy.csv");
    let mut kf = KalmanCv::new(0.1, 0.5, Matrix2::new(1e-2, 0.0, 0.0, 1.0), 1e-4).unwrap();
    let mut worst = 0.0_f64;
    for r in data.iter().skip(1) {
        let v: Vec<f64> = r[1..].iter().map(|s| num(s)).collect();
        kf.predict(v[0]).unwrap();
        match r[0].as_str() {
            "angle" => kf.update_angle(v[1], v[2]).unwrap(),
            "rate" => kf.update_rate(v[1], v[2]).unwrap(),
            k => panic!("unknown kind {k}"),
        }
        let p = kf.covariance();
        for (got, want, scale) in [
            (kf.angle(), v[3], 1.0),
            (kf.rate(), v[4], 1.0),
            (p.m11, v[5], v[5].abs()),
            (p.m12, v[6], (v[5] * v[7]).sqrt()),
            (p.m22, v[7], v[7].abs()),
        ] {
            let rel = (got - want).abs() / scale.max(want.abs());
            worst = worst.max(rel);
        }
    }
    eprintln!("kalman vs filterpy: worst relative difference {worst:e}");
    assert!(worst < 1e-9, "worst relative difference {worst:e}");
}

/// Same formula, different summation (sliding window sums against cumulative phase sums):
/// 1e-10 relative is what the rounding of 4000-term sums allows.
#[test]
fn allan_deviation_matches_allantools() {
    let data = rows("allan_allantools.csv");
    let y: Vec<f64> = data.iter().filter(|r| r[0] == "y").map(|r| num(&r[1])).collect();
    assert_eq!(y.len(), 4000);
    let mut checked = 0;
    for r in data.iter().filter(|r| r[0] == "result") {
        let m: usize = r[1].parse().unwrap();
        let want = num(&r[3]);
        let (got, n) = oadev(&y, 0.01, m).unwrap();
        assert_eq!(n.to_string(), r[4], "terms at m={m}");
        eprintln!("oadev m={m}: relative difference {:e}", (got - want).abs() / want);
        assert!((got - want).abs() <= 1e-10 * want, "m={m}: {got:e} vs {want:e}");
        checked += 1;
    }
    assert_eq!(checked, 11);
}

/// Our EM's log-likelihood is no worse than scikit-learn's best of 10 k-means starts (to 1e-9
/// relative: the same optimum reached by different iterations), and the parameters agree
/// with the generating ones within 4 standard errors of their sampling distribution
/// (well-separated components, so the complete-data formulas are accurate).
#[test]
fn em_is_no_worse_than_sklearn_and_recovers_the_mixture() {
    let data = rows("em_sklearn.csv");
    let x: Vec<f64> = data.iter().filter(|r| r[0] == "x").map(|r| num(&r[1])).collect();
    let truth: Vec<[f64; 3]> = data
        .iter()
        .filter(|r| r[0] == "true")
        .map(|r| [num(&r[1]), num(&r[2]), num(&r[3])])
        .collect();
    let sk_ll = data.iter().find(|r| r[0] == "loglike").map(|r| num(&r[1])).unwrap();
    let fit = fit_mixture::<f64, 5>(&x, None, 3, &EmOptions::default()).unwrap();
    eprintln!("EM loglike {} vs sklearn {sk_ll}", fit.loglike);
    assert!(fit.converged);
    assert!(fit.loglike >= sk_ll - 1e-9 * sk_ll.abs(), "ours {} sklearn {sk_ll}", fit.loglike);
    let n = x.len() as f64;
    let m = fit.mixture;
    let mut idx: Vec<usize> = (0..3).collect();
    idx.sort_by(|&a, &b| m.means()[a].total_cmp(&m.means()[b]));
    for (t, &j) in truth.iter().zip(&idx) {
        let (w, mu, s) = (m.weights()[j], m.means()[j], m.sigmas()[j]);
        let nj = n * t[0];
        assert!(
            (w - t[0]).abs() < 4.0 * (t[0] * (1.0 - t[0]) / n).sqrt(),
            "weight {w} vs {}",
            t[0]
        );
        assert!((mu - t[1]).abs() < 4.0 * t[2] / nj.sqrt(), "mean {mu} vs {}", t[1]);
        assert!((s - t[2]).abs() < 4.0 * t[2] / (2.0 * nj).sqrt(), "sigma {s} vs {}", t[2]);
    }
}

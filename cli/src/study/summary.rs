//! Aggregation over seeds, the verdicts on the paper's claims, and the study's tables
//! (docs/metrics.md, "Study").
#![forbid(unsafe_code)]

use std::fmt::Write as _;

use quadrotor::control::Method;

use super::metrics::RunMetrics;
use super::runner::METHODS;

/// One run of the study.
#[derive(Clone, Debug, PartialEq)]
pub struct RunRow {
    pub condition: String,
    pub method: Method,
    pub seed_index: u32,
    pub sensor_seed: u64,
    pub turbulence_seed: u64,
    pub metrics: RunMetrics,
}

impl RunRow {
    /// A metric as the verdicts see it: +∞ for a diverged run.
    pub fn judged(&self, f: fn(&RunMetrics) -> f64) -> f64 {
        if self.metrics.diverged.is_some() {
            f64::INFINITY
        } else {
            f(&self.metrics)
        }
    }
}

/// A verdict on one claim in one condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The claim holds in every common seed.
    Holds,
    /// The claim is false in every common seed.
    Fails,
    /// True in some seeds, false in others.
    Mixed,
    /// Not judged here (or no common seed).
    NotApplicable,
}

impl Verdict {
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Fails => "fails",
            Verdict::Mixed => "mixed",
            Verdict::NotApplicable => "n/a",
        }
    }
}

/// The verdict rule. `improved` and each of `baselines` are (seed index, value) lists, values
/// with +∞ for a diverged run. The claim "improved BP's value is lower" is evaluated on each
/// seed index present in `improved` and in every baseline (the common seeds): true on a seed
/// when the improved value is strictly lower than every baseline's value on that seed. Holds:
/// true on every common seed; fails: false on every common seed; mixed: otherwise; n/a: no
/// common seed. Two diverged runs (∞ vs ∞) make the claim false on that seed.
pub fn verdict(improved: &[(u32, f64)], baselines: &[&[(u32, f64)]]) -> Verdict {
    let (mut yes, mut no) = (0, 0);
    for (seed, v) in improved {
        let others: Option<Vec<f64>> =
            baselines.iter().map(|b| b.iter().find(|(s, _)| s == seed).map(|(_, x)| *x)).collect();
        let Some(others) = others else { continue };
        // NaN (a metric with no samples) compares false: the claim is not shown on that seed.
        if others.iter().all(|o| *v < *o) {
            yes += 1;
        } else {
            no += 1;
        }
    }
    match (yes, no) {
        (0, 0) => Verdict::NotApplicable,
        (_, 0) => Verdict::Holds,
        (0, _) => Verdict::Fails,
        _ => Verdict::Mixed,
    }
}

/// The three verdicts of one condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Verdicts {
    /// RMS 3-D error below both baselines'.
    pub tracking: Verdict,
    /// max |e_z| below both baselines' (model-error conditions only).
    pub robustness: Verdict,
    /// HF RMS of U1 below 2-SMC's.
    pub chattering: Verdict,
}

fn series(rows: &[RunRow], condition: &str, method: Method, f: fn(&RunMetrics) -> f64) -> Vec<(u32, f64)> {
    rows.iter()
        .filter(|r| r.condition == condition && r.method == method)
        .map(|r| (r.seed_index, r.judged(f)))
        .collect()
}

fn rms_e(m: &RunMetrics) -> f64 {
    m.rms_e
}
fn max_ez(m: &RunMetrics) -> f64 {
    m.max_ez
}
fn hf_u1(m: &RunMetrics) -> f64 {
    m.hf_u1
}

/// The verdicts of `condition` from its runs.
pub fn verdicts(rows: &[RunRow], condition: &str, model_error: bool) -> Verdicts {
    let s = |m, f| series(rows, condition, m, f);
    let judge = |f: fn(&RunMetrics) -> f64| {
        verdict(&s(Method::ImprovedBp, f), &[&s(Method::TwoSmc, f), &s(Method::StandardBp, f)])
    };
    Verdicts {
        tracking: judge(rms_e),
        robustness: if model_error { judge(max_ez) } else { Verdict::NotApplicable },
        chattering: verdict(&s(Method::ImprovedBp, hf_u1), &[&s(Method::TwoSmc, hf_u1)]),
    }
}

/// Median (mean of the two middle values for an even count), smallest and largest value; NaN
/// for no values. +∞ sorts last.
pub fn median_range(v: &[f64]) -> (f64, f64, f64) {
    let mut v: Vec<f64> = v.to_vec();
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let med = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
    (med, v[0], v[n - 1])
}

/// One row of the summary: a condition and a method.
#[derive(Clone, Debug, PartialEq)]
pub struct SummaryRow {
    pub condition: String,
    pub method: Method,
    pub runs: usize,
    pub diverged: usize,
    /// (median, min, max) over seeds; diverged runs as +∞.
    pub rms_e: (f64, f64, f64),
    pub max_ez: (f64, f64, f64),
    pub hf_u1: (f64, f64, f64),
    /// Over seeds, of the flown part; NaN under direct actuation.
    pub sat: (f64, f64, f64),
    pub verdicts: Verdicts,
}

/// The summary of `rows` for the conditions `conditions` = (name, model_error), in that order,
/// each with the three methods.
pub fn summarize(rows: &[RunRow], conditions: &[(&str, bool)]) -> Vec<SummaryRow> {
    let mut out = Vec::new();
    for &(c, model_error) in conditions {
        let v = verdicts(rows, c, model_error);
        for m in METHODS {
            let of: Vec<&RunRow> = rows.iter().filter(|r| r.condition == c && r.method == m).collect();
            let col = |f: fn(&RunMetrics) -> f64| median_range(&of.iter().map(|r| r.judged(f)).collect::<Vec<_>>());
            let sats: Vec<f64> = of.iter().filter_map(|r| r.metrics.sat_fraction).collect();
            out.push(SummaryRow {
                condition: c.to_string(),
                method: m,
                runs: of.len(),
                diverged: of.iter().filter(|r| r.metrics.diverged.is_some()).count(),
                rms_e: col(rms_e),
                max_ez: col(max_ez),
                hf_u1: col(hf_u1),
                sat: if sats.is_empty() { (f64::NAN, f64::NAN, f64::NAN) } else { median_range(&sats) },
                verdicts: v,
            });
        }
    }
    out
}

/// A number for a CSV: Rust's shortest round-trip form; "inf"; empty for NaN.
fn num(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else if v.is_infinite() {
        "inf".into()
    } else {
        format!("{v}")
    }
}

/// study.csv: one row per run.
pub fn runs_csv(rows: &[RunRow]) -> String {
    let mut s = String::from(
        "condition,method,seed_index,sensor_seed,turbulence_seed,samples,rms_e_m,max_abs_ez_m,hf_rms_u1_n,\
         sat_fraction,diverged,diverged_at_s,note\n",
    );
    for r in rows {
        let m = &r.metrics;
        let (div, at, note) = match &m.diverged {
            Some((t, why)) => ("1", num(*t), why.replace([',', '\n', '"'], " ")),
            None => ("0", String::new(), String::new()),
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{div},{at},{note}",
            r.condition,
            r.method.name(),
            r.seed_index,
            r.sensor_seed,
            r.turbulence_seed,
            m.samples,
            num(m.rms_e),
            num(m.max_ez),
            num(m.hf_u1),
            num(m.sat_fraction.unwrap_or(f64::NAN)),
        );
    }
    s
}

/// summary.csv: one row per condition × method.
pub fn summary_csv(rows: &[SummaryRow]) -> String {
    let mut s = String::from("condition,method,runs,diverged");
    for m in ["rms_e_m", "max_abs_ez_m", "hf_rms_u1_n", "sat_fraction"] {
        let _ = write!(s, ",{m}_median,{m}_min,{m}_max");
    }
    s.push_str(",tracking_gain,robustness,chattering\n");
    for r in rows {
        let _ = write!(s, "{},{},{},{}", r.condition, r.method.name(), r.runs, r.diverged);
        for (a, b, c) in [r.rms_e, r.max_ez, r.hf_u1, r.sat] {
            let _ = write!(s, ",{},{},{}", num(a), num(b), num(c));
        }
        let v = r.verdicts;
        let _ = writeln!(s, ",{},{},{}", v.tracking.word(), v.robustness.word(), v.chattering.word());
    }
    s
}

/// 4 significant digits, in `unit_scale` units; "diverged" for +∞.
fn sig(v: f64, unit_scale: f64) -> String {
    if v.is_nan() {
        "—".into()
    } else if v.is_infinite() {
        "diverged".into()
    } else {
        let x = v * unit_scale;
        if x == 0.0 {
            "0".into()
        } else if x.abs() >= 1e4 || x.abs() < 1e-3 {
            format!("{x:.3e}")
        } else {
            let d = (3 - x.abs().log10().floor() as i32).max(0) as usize;
            format!("{x:.d$}")
        }
    }
}

fn cell(v: (f64, f64, f64), scale: f64, several: bool) -> String {
    if several && v.1 != v.2 {
        format!("{} [{} – {}]", sig(v.0, scale), sig(v.1, scale), sig(v.2, scale))
    } else {
        sig(v.0, scale)
    }
}

/// The short table: one row per condition, the medians of the three methods side by side
/// (2-SMC / standard BP / improved BP), and the verdicts.
pub fn compact_markdown(rows: &[SummaryRow]) -> String {
    let mut s = String::from(
        "| condition | RMS 3-D error [mm] | max \\|e_z\\| [mm] | HF RMS U1 [N] | tracking gain | robustness | less \
         chattering |\n|---|---|---|---|---|---|---|\n",
    );
    let mut conds: Vec<&str> = Vec::new();
    for r in rows {
        if !conds.contains(&r.condition.as_str()) {
            conds.push(&r.condition);
        }
    }
    for c in conds {
        let of: Vec<&SummaryRow> =
            METHODS.iter().filter_map(|m| rows.iter().find(|r| r.condition == c && r.method == *m)).collect();
        let three =
            |f: fn(&SummaryRow) -> f64, scale: f64| of.iter().map(|r| sig(f(r), scale)).collect::<Vec<_>>().join(" / ");
        let v = of.last().map(|r| r.verdicts);
        let w = |f: fn(Verdicts) -> Verdict| v.map_or("n/a", |v| f(v).word());
        let _ = writeln!(
            s,
            "| {c} | {} | {} | {} | {} | {} | {} |",
            three(|r| r.rms_e.0, 1e3),
            three(|r| r.max_ez.0, 1e3),
            three(|r| r.hf_u1.0, 1.0),
            w(|v| v.tracking),
            w(|v| v.robustness),
            w(|v| v.chattering)
        );
    }
    s
}

/// summary.md: the table per condition × method (median [min – max] over seeds), then the
/// verdicts per condition.
pub fn summary_markdown(rows: &[SummaryRow], descriptions: &[(&str, &str)]) -> String {
    let mut s = String::new();
    s.push_str(
        "| condition | method | RMS 3-D error [mm] | max \\|e_z\\| [mm] | HF RMS U1 [N] | rotors saturated | diverged |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let several = r.runs > 1;
        let sat = if r.sat.0.is_nan() { "—".to_string() } else { cell(r.sat, 100.0, several) + " %" };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {}/{} |",
            r.condition,
            r.method.name(),
            cell(r.rms_e, 1e3, several),
            cell(r.max_ez, 1e3, several),
            cell(r.hf_u1, 1.0, several),
            sat,
            r.diverged,
            r.runs
        );
    }
    s.push_str(
        "\nVerdicts on the paper's claims (rules in docs/metrics.md, \"Study\"): tracking gain = improved BP's \
         RMS error below both baselines'; robustness = its max |e_z| below both baselines' (model-error \
         conditions); chattering = its HF RMS of U1 below 2-SMC's.\n\n\
         A diverged run counts as infinitely bad, so a claim can hold only because a baseline diverged: the last \
         column counts the diverged runs of each method.\n\n\
         | condition | what | tracking gain | robustness to model error | less chattering | diverged (2-SMC / std BP / \
         improved BP) |\n|---|---|---|---|---|---|\n",
    );
    for r in rows.iter().filter(|r| r.method == Method::ImprovedBp) {
        let d = descriptions.iter().find(|(n, _)| *n == r.condition).map(|(_, d)| *d).unwrap_or("");
        let div =
            |m: Method| rows.iter().find(|x| x.condition == r.condition && x.method == m).map_or(0, |x| x.diverged);
        let v = r.verdicts;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} / {} / {} of {} |",
            r.condition,
            d,
            v.tracking.word(),
            v.robustness.word(),
            v.chattering.word(),
            div(Method::TwoSmc),
            div(Method::StandardBp),
            r.diverged,
            r.runs
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdict_rule_on_constructed_values() {
        let inf = f64::INFINITY;
        let a: &[(u32, f64)] = &[(0, 2.0), (1, 2.0), (2, 2.0)];
        let b: &[(u32, f64)] = &[(0, 3.0), (1, 3.0), (2, 3.0)];
        // lower than both on every seed
        assert_eq!(verdict(&[(0, 1.0), (1, 1.0), (2, 1.9)], &[a, b]), Verdict::Holds);
        // between the baselines on every seed: the claim (lower than both) is false every time
        assert_eq!(verdict(&[(0, 2.5), (1, 2.5), (2, 2.5)], &[a, b]), Verdict::Fails);
        // a tie is not lower
        assert_eq!(verdict(&[(0, 2.0), (1, 1.0), (2, 1.0)], &[a, b]), Verdict::Mixed);
        assert_eq!(verdict(&[(0, 5.0), (1, 1.0), (2, 9.0)], &[a, b]), Verdict::Mixed);
        // divergence is infinitely bad: a diverged improved run loses, a diverged baseline loses
        assert_eq!(verdict(&[(0, inf), (1, inf), (2, inf)], &[a, b]), Verdict::Fails);
        let bd: &[(u32, f64)] = &[(0, inf), (1, inf), (2, inf)];
        assert_eq!(verdict(&[(0, 1e9), (1, 1e9), (2, 1e9)], &[bd]), Verdict::Holds);
        // both diverged: not lower
        assert_eq!(verdict(&[(0, inf)], &[bd]), Verdict::Fails);
        // only common seeds count: seed 7 has no baseline, seed 2 none in b
        let b2: &[(u32, f64)] = &[(0, 3.0), (1, 3.0)];
        assert_eq!(verdict(&[(0, 1.0), (1, 1.0), (2, 99.0), (7, 99.0)], &[a, b2]), Verdict::Holds);
        assert_eq!(verdict(&[(7, 1.0)], &[a]), Verdict::NotApplicable);
        assert_eq!(verdict(&[], &[a]), Verdict::NotApplicable);
    }

    #[test]
    fn median_and_range() {
        assert_eq!(median_range(&[3.0, 1.0, 2.0]), (2.0, 1.0, 3.0));
        assert_eq!(median_range(&[4.0, 1.0]), (2.5, 1.0, 4.0));
        assert_eq!(median_range(&[1.0, f64::INFINITY, f64::INFINITY]), (f64::INFINITY, 1.0, f64::INFINITY));
        assert!(median_range(&[]).0.is_nan());
    }
}

//! `cargo xtask validate`: run the fixtures, print a table, write `target/validate/report.json`.

use crate::fixtures::{self, BoxError, Fixture};
use crate::paths;
use serde::Serialize;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

/// Arguments of `cargo xtask validate`.
#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// Run only the fixtures marked quick (the CI set; well under 5 minutes on 2 cores).
    #[arg(long)]
    pub quick: bool,
    /// Run only fixtures whose name contains NAME.
    #[arg(long, value_name = "NAME")]
    pub filter: Option<String>,
}

/// One row of `target/validate/report.json`.
#[derive(Debug, Serialize)]
pub struct FixtureReport {
    /// Fixture name.
    pub name: String,
    /// Generator and parameters (or fixture file) used.
    pub input: String,
    /// Expected value.
    pub expected: f64,
    /// Measured value (`null` when the computation failed or was not finite).
    pub measured: Option<f64>,
    /// Allowed absolute deviation (a relative tolerance is multiplied by |expected|).
    pub tolerance: f64,
    /// The tolerance as specified (`±1e-12`, `±1e-15 rel`).
    pub tolerance_spec: String,
    /// Whether the fixture passed.
    pub passed: bool,
    /// Where the expected value comes from.
    pub source: String,
    /// Wall time of the computation.
    pub seconds: f64,
    /// The error, when the computation returned one (or panicked).
    pub error: Option<String>,
}

/// Run the selected fixtures. `Ok(false)` when any failed.
pub fn run(args: &ValidateArgs) -> Result<bool, BoxError> {
    let selected: Vec<Fixture> = fixtures::all()
        .into_iter()
        .filter(|f| !args.quick || f.quick)
        .filter(|f| args.filter.as_deref().is_none_or(|pat| f.name.contains(pat)))
        .collect();
    if selected.is_empty() {
        return Err("no fixture matches the selection".into());
    }
    let width = selected.iter().map(|f| f.name.len()).max().unwrap_or(4).max(4);
    println!(
        "{:<width$}  {:>14}  {:>14}  {:>16}  {:<6}  {:>8}",
        "name", "expected", "measured", "tolerance", "result", "seconds"
    );
    let mut reports = Vec::with_capacity(selected.len());
    for fixture in &selected {
        let report = run_one(fixture);
        let measured = match (&report.measured, &report.error) {
            (Some(m), _) => fmt_num(*m),
            (None, Some(_)) => "error".to_string(),
            (None, None) => "not finite".to_string(),
        };
        println!(
            "{:<width$}  {:>14}  {:>14}  {:>16}  {:<6}  {:>8.3}",
            report.name,
            fmt_num(report.expected),
            measured,
            report.tolerance_spec,
            if report.passed { "pass" } else { "FAIL" },
            report.seconds
        );
        if let Some(e) = &report.error {
            println!("{:<width$}    error: {e}", "");
        }
        reports.push(report);
    }
    let failed = reports.iter().filter(|r| !r.passed).count();
    let dir = paths::target_dir().join("validate");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let path = dir.join("report.json");
    let json = serde_json::to_vec_pretty(&reports)?;
    mesh_core::io::write_atomic(&path, &json)?;
    println!("\nreport: {}", path.display());
    println!("validate: {} passed, {} failed", reports.len() - failed, failed);
    Ok(failed == 0)
}

/// Run one fixture, turning an error or a panic into a failed row.
fn run_one(fixture: &Fixture) -> FixtureReport {
    let start = Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| (fixture.measure)()));
    let seconds = start.elapsed().as_secs_f64();
    let (measured, error) = match outcome {
        Ok(Ok(m)) => (Some(m), None),
        Ok(Err(e)) => (None, Some(error_chain(e.as_ref()))),
        Err(panic) => (None, Some(format!("panicked: {}", panic_message(panic.as_ref())))),
    };
    let tolerance = fixture.tolerance.bound(fixture.expected);
    let passed = measured.is_some_and(|m| fixture.tolerance.passes(m, fixture.expected));
    FixtureReport {
        name: fixture.name.clone(),
        input: fixture.input.clone(),
        expected: fixture.expected,
        measured: measured.filter(|m| m.is_finite()),
        tolerance,
        tolerance_spec: fixture.tolerance.describe(),
        passed,
        source: fixture.source.to_string(),
        seconds,
        error,
    }
}

/// An error and its sources joined by ": " (a source already printed by its parent is skipped).
fn error_chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut out = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let text = s.to_string();
        if !out.ends_with(&text) {
            out = format!("{out}: {text}");
        }
        source = s.source();
    }
    out
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = panic.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = panic.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".to_string()
    }
}

/// Compact number formatting for the table: integers as integers, else 6 significant digits.
fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    if v == v.trunc() && v.abs() < 1e12 {
        return format!("{v:.0}");
    }
    if (1e-3..1e6).contains(&v.abs()) {
        let s = format!("{v:.6}");
        return s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    format!("{v:.4e}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::Tolerance;

    fn fixture(
        tol: Tolerance,
        f: impl Fn() -> Result<f64, BoxError> + Send + Sync + 'static,
    ) -> Fixture {
        Fixture::new("t", "input", 2.0, tol, "test", true, f)
    }

    #[test]
    fn compares_with_the_tolerance() {
        assert!(run_one(&fixture(Tolerance::Abs(0.1), || Ok(2.05))).passed);
        assert!(!run_one(&fixture(Tolerance::Abs(0.1), || Ok(2.2))).passed);
        assert!(run_one(&fixture(Tolerance::Rel(0.1), || Ok(1.81))).passed);
        assert!(!run_one(&fixture(Tolerance::Rel(0.1), || Ok(1.79))).passed);
        assert!(!run_one(&fixture(Tolerance::Abs(1.0), || Ok(f64::NAN))).passed);
    }

    #[test]
    fn errors_and_panics_fail_with_the_message() {
        let r = run_one(&fixture(Tolerance::Abs(1.0), || Err("boom".into())));
        assert!(!r.passed);
        assert_eq!(r.error.as_deref(), Some("boom"));
        assert!(r.measured.is_none());
        let r = run_one(&fixture(Tolerance::Abs(1.0), || panic!("kaput")));
        assert!(!r.passed);
        assert_eq!(r.error.as_deref(), Some("panicked: kaput"));
    }

    #[test]
    fn numbers_are_compact() {
        assert_eq!(fmt_num(2.0), "2");
        assert_eq!(fmt_num(-1.0), "-1");
        assert_eq!(fmt_num(12.566370614359172), "12.566371");
        assert_eq!(fmt_num(2.5e-8), "2.5000e-8");
        assert_eq!(Tolerance::Abs(0.0).describe(), "exact");
        assert_eq!(Tolerance::Abs(f64::from(f32::EPSILON)).describe(), "±1.192e-7");
        assert_eq!(Tolerance::Rel(1e-15).describe(), "±1e-15 rel");
    }

    #[test]
    fn fixture_names_are_unique_and_every_area_has_quick_ones() {
        let all = crate::fixtures::all();
        let mut names: Vec<&str> = all.iter().map(|f| f.name.as_str()).collect();
        names.sort_unstable();
        let n = names.len();
        names.dedup();
        assert_eq!(names.len(), n, "duplicate fixture names");
        for area in ["chi/", "loops/", "area/", "cotan/", "mass/", "roundtrip/", "cmc/"] {
            assert!(all.iter().any(|f| f.quick && f.name.starts_with(area)), "{area}");
        }
        assert!(all.iter().all(|f| !f.source.is_empty() && !f.input.is_empty()));
    }
}

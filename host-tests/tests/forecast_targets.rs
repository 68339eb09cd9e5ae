//! The time-to-slip forecast against the `SlipRisk` threshold on loads the study generates
//! (`forecast_study::ramp_set`, the seed of `soleguard-forecast-study`), with the monitor's
//! default settings and the shipped circle table:
//!
//! - on ramps that reach `u = 1` within 120 ms of leaving `u = 0.3` the median lead of
//!   `slip_imminent` is at least twice `SlipRisk`'s;
//! - on every slip ramp `slip_imminent` is up no later than `SlipRisk` at each exact onset;
//! - on steady plateaus at or below `u = 0.9` with 0.5 % and with 2 % sensor noise it raises no
//!   more warning episodes than `SlipRisk`.
//!
//! The figures are printed (`--nocapture`); the study (`docs/monitor.md`) has them for more
//! settings and for the rises to plateaus, where the last target is not met (see there).

use soleguard::monitor::ForecastSettings;
use soleguard_host_tests::forecast_study::{
    LeadReport, RampKind, leads, median, ramp_recording, ramp_set, run,
};

/// The seed `soleguard-forecast-study` uses by default.
const SEED: u64 = 20261222;

fn score(case: &soleguard_host_tests::forecast_study::RampCase) -> LeadReport {
    let rec = ramp_recording(case);
    let s = ForecastSettings::default();
    let stream = run(&rec, s).expect("the circle table ships");
    leads(&stream, f64::from(s.horizon_s))
}

#[test]
fn fast_ramps_are_warned_twice_as_early_and_never_later() {
    let cases: Vec<_> = ramp_set(SEED)
        .into_iter()
        .filter(|c| c.kind == RampKind::Slip)
        .collect();
    let (mut imminent, mut risk, mut later, mut onsets) = (Vec::new(), Vec::new(), 0, 0);
    for case in &cases {
        let r = score(case);
        for o in &r.onsets {
            onsets += 1;
            let (a, b) = (
                o.slip_imminent_lead_s.unwrap_or(f64::NEG_INFINITY),
                o.slip_risk_lead_s.unwrap_or(f64::NEG_INFINITY),
            );
            later += usize::from(a < b - 1e-9);
            if case.slip_time_from_0_3() <= 0.120 + 1e-9 {
                imminent.extend(o.slip_imminent_lead_s);
                risk.extend(o.slip_risk_lead_s);
            }
        }
    }
    let (mi, mr) = (median(&imminent).unwrap(), median(&risk).unwrap());
    println!(
        "{} slip ramps, {onsets} onsets, {later} warned later than SlipRisk; fast ramps: {} \
         leads, median slip_imminent {:.1} ms, SlipRisk {:.1} ms ({:.2}x)",
        cases.len(),
        imminent.len(),
        mi * 1e3,
        mr * 1e3,
        mi / mr
    );
    assert!(onsets >= cases.len(), "every slip ramp slips: {onsets}");
    assert_eq!(later, 0);
    assert!(
        mi >= 2.0 * mr,
        "median lead {mi} s against SlipRisk's {mr} s"
    );
}

#[test]
fn steady_plateaus_raise_no_more_warnings_than_slip_risk() {
    for noise in [0.005, 0.020] {
        let cases: Vec<_> = ramp_set(SEED)
            .into_iter()
            .filter(|c| {
                matches!(c.kind, RampKind::Steady(p) if p <= 0.9 + 1e-9)
                    && (c.noise - noise).abs() < 1e-9
            })
            .collect();
        assert!(!cases.is_empty());
        let (mut imminent, mut risk, mut onsets) = (0, 0, 0);
        for case in &cases {
            let r = score(case);
            // At 2 % noise a sample of a plateau at 0.9 can reach the limit (σ of `u` is about
            // 0.03): the exact model's onsets are counted, not excluded.
            onsets += r.onsets.len();
            imminent += r.slip_imminent_warnings;
            risk += r.slip_risk_warnings;
        }
        println!(
            "steady plateaus at {:.1} % noise: {} loads, warning episodes slip_imminent {imminent}, \
             SlipRisk {risk}; exact slip onsets {onsets}",
            noise * 100.0,
            cases.len()
        );
        // The plateaus at and above the SlipRisk threshold raise it: the comparison means
        // something.
        assert!(risk > 0);
        assert!(imminent <= risk, "{imminent} > {risk} at {noise}");
    }
}

/// `soleguard-replay` on the bundled traces: every stance reports its forecast warnings and
/// `SlipRisk`'s, and a slipping stance its leads, `slip_imminent` never later than `SlipRisk`; the
/// text summary has one forecast line per stance.
#[test]
fn the_replay_reports_each_stances_forecast() {
    use soleguard_host_tests::tracegen::Scenario;
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut onsets = 0;
    for s in Scenario::ALL {
        let csv = root.join("traces").join(format!("{}.csv", s.name()));
        let args = [
            csv.to_str().unwrap().to_string(),
            "--sole".into(),
            s.sole_arg(),
            "--mu".into(),
            s.mu().to_string(),
        ];
        let run = |json: bool| {
            let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_soleguard-replay"));
            c.args(&args);
            if json {
                c.arg("--json");
            }
            let out = c.output().unwrap();
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            String::from_utf8(out.stdout).unwrap()
        };
        let v: serde_json::Value = serde_json::from_str(&run(true)).unwrap();
        let stances = v["stances"].as_array().unwrap();
        assert!(!stances.is_empty(), "{}", s.name());
        let mut slipped = false;
        for st in stances {
            let f = &st["forecast"];
            let n = |k: &str| f[k].as_u64().unwrap_or_else(|| panic!("{k}: {f}"));
            let (warnings, risk) = (n("warnings"), n("slip_risk_warnings"));
            assert!(n("false_warnings") <= warnings && n("slip_risk_false_warnings") <= risk);
            for o in f["onsets"].as_array().unwrap() {
                onsets += 1;
                slipped = true;
                let lead = o["slip_imminent_lead_s"].as_f64().unwrap();
                let risk_lead = o["slip_risk_lead_s"].as_f64().unwrap_or(f64::NEG_INFINITY);
                assert!(lead >= risk_lead - 1e-9, "{}: {o}", s.name());
            }
            if let Some(t) = f["first_onset_s"].as_f64() {
                assert_eq!(f["onsets"][0]["t_s"].as_f64(), Some(t));
                assert_eq!(f["lead_s"], f["onsets"][0]["slip_imminent_lead_s"]);
                assert!(warnings >= 1);
            }
        }
        assert_eq!(slipped, s.slip_expected(), "{}", s.name());
        let text = run(false);
        assert_eq!(
            text.lines()
                .filter(|l| l.trim_start().starts_with("slip_imminent:"))
                .count(),
            stances.len(),
            "{}: {text}",
            s.name()
        );
    }
    assert!(onsets >= 3, "{onsets}");
}

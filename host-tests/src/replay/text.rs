//! The human-readable summary: exact model and monitor side by side, overall and per stance.

use super::{InputFrame, JsonSummary, Origin, ReplayOptions, point_text};

/// The human-readable summary of `j` (a run with options `o`): exact model and (when it ran) the
/// monitor side by side, overall and per stance; the tables' guarantee, loudly when it failed.
pub fn summary_table(j: &JsonSummary, o: &ReplayOptions) -> String {
    {
        let f = &j.overall;
        let opt = |x: Option<f64>| x.map_or("-".to_string(), |t| format!("{t:.3} s"));
        let mut out = String::new();
        let placement = match o.frame {
            InputFrame::Sensor(_) => String::new(),
            InputFrame::Ground {
                origin, belt_speed, ..
            } => {
                let mut p = match origin {
                    Origin::At(c) => format!(", sole centre at {} m", point_text(c)),
                    Origin::Auto => ", sole centre per stance (auto)".to_string(),
                };
                if belt_speed != 0.0 {
                    p.push_str(&format!(", belt {belt_speed} m/s"));
                }
                p
            }
        };
        out.push_str(&format!(
            "sole {:?}, mu = {}, Fz_min = {} N (maxima over Fz > {} N){placement}\n",
            o.sole, o.mu, o.fz_min, j.loaded_above_fz_n
        ));
        if let Some(t0) = j.start_time_s.filter(|t| *t != 0.0) {
            let epoch = j.start_time_epoch_ns.map_or(String::new(), |ns| {
                format!(", {ns} ns since the Unix epoch")
            });
            out.push_str(&format!(
                "times are seconds from the first sample (recorded at {t0} s{epoch})\n"
            ));
        }
        let mon = j.monitor_limit != "none";
        let monitor_head = if mon {
            format!("monitor ({})", j.monitor_limit)
        } else {
            "monitor (not run)".to_string()
        };
        out.push_str(&format!(
            "{:<28}{:>18}  {:>24}\n",
            "", "exact model", monitor_head
        ));
        let m = |s: String| if mon { s } else { "-".into() };
        let row = |out: &mut String, name: &str, e: String, mo: String| {
            out.push_str(&format!("{name:<28}{e:>18}  {mo:>24}\n"));
        };
        row(
            &mut out,
            "samples",
            j.samples.to_string(),
            m(j.samples.to_string()),
        );
        row(
            &mut out,
            "stances",
            j.stance_count.to_string(),
            String::new(),
        );
        row(
            &mut out,
            "first slip",
            opt(f.exact_first_slip_s),
            m(opt(f.first_slip_s)),
        );
        row(
            &mut out,
            "first tip",
            opt(f.exact_first_tip_s),
            m(opt(f.first_tip_s)),
        );
        let at = |u: f64, t: Option<f64>| match t {
            Some(t) => format!("{u:.3} @ {t:.3} s"),
            None => "-".to_string(),
        };
        row(
            &mut out,
            "max u (loaded)",
            at(
                f.exact_max_utilization.unwrap_or(0.0),
                f.exact_max_utilization_t_s,
            ),
            m(at(f.max_utilization, f.max_utilization_t_s)),
        );
        row(
            &mut out,
            "max mu_required (loaded)",
            f.exact_max_mu_required
                .map_or("-".to_string(), |m| format!("{m:.3}")),
            m(format!("{:.3}", f.max_mu_required)),
        );
        row(
            &mut out,
            "out of the model's range",
            f.exact_out_of_range_samples
                .map_or("-".to_string(), |n| n.to_string()),
            String::new(),
        );
        row(
            &mut out,
            "loaded, not judged",
            String::new(),
            format!(
                "{} of {} ({:.2} %)",
                j.faults.fault_samples,
                j.faults.loaded_samples,
                100.0 * j.faults.fault_share
            ),
        );
        let count = |c: Option<usize>| c.map_or("-".to_string(), |c| c.to_string());
        for (name, c) in [
            ("table/exact disagreements", j.table_exact_disagreements),
            ("table u below exact", j.table_under_exact_samples),
            ("exact slipping, table not", j.table_missed_slip_samples),
        ] {
            row(&mut out, name, String::new(), m(count(c)));
        }
        let guarantee = match j.table_guarantee_held {
            Some(true) => "held".to_string(),
            Some(false) => "VIOLATED".to_string(),
            None => "not checked".to_string(),
        };
        row(&mut out, "table guarantee", String::new(), m(guarantee));
        out.push_str("seconds in state:\n");
        for (k, v) in f.exact_seconds_in_state.iter().flatten() {
            out.push_str(&format!("  exact   {k:<24}{v:>10.3}\n"));
        }
        if mon {
            for (k, v) in &f.seconds_in_state {
                out.push_str(&format!("  monitor {k:<24}{v:>10.3}\n"));
            }
        }
        if !j.stances.is_empty() {
            out.push_str(&format!(
                "stances (exact | {monitor_head}):\n  {:>3} {:>15} {:>20} {:>7} {:>9} {:>9} | {:>7} {:>9} {:>9}\n",
                "#", "loaded (s)", "sole centre (m)", "max u", "slip", "tip", "max u", "slip", "tip"
            ));
            for st in &j.stances {
                let g = &st.figures;
                let t = |x: Option<f64>| x.map_or("-".to_string(), |t| format!("{t:.3}"));
                out.push_str(&format!(
                    "  {:>3} {:>15} {:>20} {:>7} {:>9} {:>9} | {:>7} {:>9} {:>9}\n",
                    st.index,
                    format!("{:.3}-{:.3}", st.start_s, st.end_s),
                    st.origin_m.map_or("-".to_string(), point_text),
                    g.exact_max_utilization_t_s
                        .map_or("-".to_string(), |_| format!(
                            "{:.3}",
                            g.exact_max_utilization.unwrap_or(0.0)
                        )),
                    t(g.exact_first_slip_s),
                    t(g.exact_first_tip_s),
                    m(g.max_utilization_t_s
                        .map_or("-".to_string(), |_| format!("{:.3}", g.max_utilization))),
                    m(t(g.first_slip_s)),
                    m(t(g.first_tip_s)),
                ));
                if let Some(f) = &st.forecast {
                    out.push_str(&format!("      {}\n", forecast_text(f)));
                }
            }
            if j.stance_count > j.stances.len() {
                out.push_str(&format!(
                    "  … and {} more stances (all of them in --json)\n",
                    j.stance_count - j.stances.len()
                ));
            }
        }
        for w in j
            .warnings
            .iter()
            .filter(|w| w.starts_with("GUARANTEE") || w.starts_with("TOO MANY FAULTS"))
        {
            out.push_str(&format!("\n!!! {w}\n"));
        }
        out
    }
}

/// One stance's forecast figures: warnings (false ones), `SlipRisk`'s, the first onset's leads.
fn forecast_text(f: &crate::forecast_study::StanceForecast) -> String {
    let false_text = |n: Option<usize>| n.map_or(String::new(), |n| format!(" ({n} false)"));
    let ms = |x: Option<f64>| x.map_or("-".to_string(), |l| format!("{:.1} ms", l * 1e3));
    let onset = match f.first_onset_s {
        Some(t) => format!(
            "; first exact slip {t:.3} s: lead {} (SlipRisk {})",
            ms(f.lead_s),
            ms(f.slip_risk_lead_s)
        ),
        None => String::new(),
    };
    format!(
        "slip_imminent: {} warnings{} | SlipRisk: {}{}{onset}",
        f.warnings,
        false_text(f.false_warnings),
        f.slip_risk_warnings,
        false_text(f.slip_risk_false_warnings),
    )
}

//! `soleguard-eval` with `"model": "table"`: the table answers against the exact ones.

use soleguard_host_tests::eval::answer_line;

fn get(line: &str, key: &str) -> f64 {
    let v = answer_line(line);
    v.get(key)
        .and_then(|x| x.as_f64())
        .unwrap_or_else(|| panic!("{line} → {v}"))
}

#[test]
fn table_limits_bracket_the_exact_ones_and_utilization_agrees() {
    for sole in [
        r#"{"rect": {"l": 0.104, "w": 0.0708}}"#,
        r#"{"circle": {"r": 0.12}}"#,
    ] {
        let base = format!(
            r#""sole": {sole}, "mu": 0.6, "fz": 176.4, "zmp": [0.02, -0.01], "pressure": "clipped""#
        );
        let lim = r#""query": {"limits": {"f": [20, -30]}}"#;
        let exact_max = get(&format!("{{{base}, {lim}}}"), "mz_max");
        let exact_min = get(&format!("{{{base}, {lim}}}"), "mz_min");
        let line = format!(r#"{{{base}, "model": "table", {lim}}}"#);
        let (tmin, tmax) = (get(&line, "mz_min"), get(&line, "mz_max"));
        // Conservative: the table's interval lies inside the exact one, and is not far off.
        assert!(
            tmax <= exact_max && tmin >= exact_min,
            "{sole}: {tmin} {tmax} vs {exact_min} {exact_max}"
        );
        assert!(tmax - tmin > 0.8 * (exact_max - exact_min), "{sole}");
        let util = format!(
            r#""query": {{"utilization": {{"f": [20, -30], "mz": {}}}}}"#,
            0.5 * exact_max
        );
        let ue = get(&format!("{{{base}, {util}}}"), "utilization");
        let ut = get(
            &format!(r#"{{{base}, "model": "table", {util}}}"#),
            "utilization",
        );
        assert!(ut >= ue - 1e-3 && ut <= ue + 0.05, "{sole}: {ut} vs {ue}");
    }
}

#[test]
fn table_errors() {
    let base = r#""sole": {"circle": {"r": 0.12}}, "mu": 0.6, "fz": 176.4, "model": "table", "pressure": "clipped""#;
    // The rim band (96.7 % of the radius) is answered, never below the exact model.
    let rim = |model: &str| {
        let v = answer_line(&format!(
            r#"{{"sole": {{"circle": {{"r": 0.12}}}}, "mu": 0.6, "fz": 176.4, "model": "{model}", "pressure": "clipped", "zmp": [0.116, 0], "query": {{"utilization": {{"f": [10, 0], "mz": 0.5}}}}}}"#
        ));
        v["utilization"].as_f64().unwrap_or_else(|| panic!("{v}"))
    };
    let (ut, ue) = (rim("table"), rim("exact"));
    assert!(ut >= ue * (1.0 - 1e-6) && ut <= ue * 1.1, "{ut} vs {ue}");
    // Outside the sole: an error.
    let v = answer_line(&format!(
        r#"{{{base}, "zmp": [0.121, 0], "query": {{"utilization": {{"f": [1, 0], "mz": 0}}}}}}"#
    ));
    assert!(v["error"].is_string(), "{v}");
    let v = answer_line(&format!(
        r#"{{{base}, "zmp": [0, 0], "query": {{"translation": {{"v": [1, 0]}}}}}}"#
    ));
    assert!(v["error"].as_str().unwrap().contains("only"), "{v}");
}

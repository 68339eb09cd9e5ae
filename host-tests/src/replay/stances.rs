//! A recording split into stances: runs of loaded samples, each claiming the samples around it.

/// One stance: a run of loaded samples, and the samples around it that it claims.
#[derive(Clone, Debug, PartialEq)]
pub struct Stance {
    /// 0-based index in the recording.
    pub index: usize,
    /// The run of samples with `Fz > fz_min / 2` (at least one above `fz_min`).
    pub loaded: std::ops::Range<usize>,
    /// The samples judged with this stance's sole placement: from half-way through the gap
    /// before the run to half-way through the gap after it (the whole file's ends included).
    pub samples: std::ops::Range<usize>,
    /// Ground-frame data: the sole centre (m, sole axes, relative to the data origin) at the
    /// run's first sample; `None` for sensor-frame data (the sole moves with the sensor).
    pub origin: Option<[f64; 2]>,
}

/// Splits a recording into stances by its vertical force `fz` (N): runs of samples with
/// `fz > fz_min / 2` that reach above `fz_min` (the monitor's contact hysteresis), each claiming
/// the samples up to half-way to its neighbours. `origin` is left `None`.
pub fn find_stances(fz: &[f64], fz_min: f64) -> Vec<Stance> {
    let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
    let mut i = 0;
    while i < fz.len() {
        if fz[i] > fz_min / 2.0 {
            let start = i;
            while i < fz.len() && fz[i] > fz_min / 2.0 {
                i += 1;
            }
            if fz[start..i].iter().any(|&f| f > fz_min) {
                runs.push(start..i);
            }
        } else {
            i += 1;
        }
    }
    let n = runs.len();
    (0..n)
        .map(|k| {
            let from = if k == 0 {
                0
            } else {
                (runs[k - 1].end + runs[k].start) / 2
            };
            let to = if k + 1 == n {
                fz.len()
            } else {
                (runs[k].end + runs[k + 1].start) / 2
            };
            Stance {
                index: k,
                loaded: runs[k].clone(),
                samples: from..to,
                origin: None,
            }
        })
        .collect()
}

//! A recording split into stances: runs of loaded samples, each claiming the samples around it,
//! found in one streaming pass ([`StanceScanner`]) that also places the sole of each stance
//! (`--origin auto`: a trimmed estimate of the centre of the centre of pressure's range, robust
//! to outlier samples, [`CopSamples`]).

use super::frame::{InputFrame, Origin, shift};
use soleguard::Wrench;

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
    /// Time of the run's first sample (s).
    pub start_s: f64,
    /// Time of the run's last sample (s).
    pub end_s: f64,
    /// The run's peak `Fz` (N), robust to spikes: its 98th percentile ([`TRIM`]).
    pub peak_fz: f64,
    /// The run's largest `Fz` (N).
    pub max_fz: f64,
}

/// Fraction of the samples left out at each end by the trimmed estimates (peak `Fz`, centre of
/// pressure range): a stance of 50 samples or more ignores its most extreme sample on each side.
pub const TRIM: f64 = 0.02;

/// How many samples per stance the trimmed estimates keep: beyond it every other one is dropped
/// and then only every second, fourth, … sample is kept, so memory stays bounded.
pub const MAX_KEPT: usize = 1 << 16;

/// A stance's loaded samples as the trimmed estimates see them: `Fz` (N) and the centre of
/// pressure (m; `None` where undefined), uniformly thinned beyond [`MAX_KEPT`].
#[derive(Clone, Debug, Default)]
pub struct CopSamples {
    kept: Vec<(f64, Option<[f64; 2]>)>,
    stride: usize,
    seen: usize,
}

impl CopSamples {
    /// Adds one sample.
    pub fn push(&mut self, fz: f64, cop: Option<[f64; 2]>) {
        if self.stride == 0 {
            self.stride = 1;
        }
        if self.seen.is_multiple_of(self.stride) {
            self.kept.push((fz, cop));
            if self.kept.len() >= MAX_KEPT {
                let mut k = 0;
                self.kept.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
                self.stride *= 2;
            }
        }
        self.seen += 1;
    }

    /// The peak `Fz` with the top [`TRIM`] left out (N; 0 without samples).
    pub fn peak(&self) -> f64 {
        let mut fz: Vec<f64> = self
            .kept
            .iter()
            .map(|k| k.0)
            .filter(|f| !f.is_nan())
            .collect();
        if fz.is_empty() {
            return 0.0;
        }
        fz.sort_by(f64::total_cmp);
        fz[fz.len() - 1 - trimmed(fz.len())]
    }

    /// The sole centre: per axis, the middle of the centre of pressure's range over the samples
    /// with `Fz` above a quarter of [`Self::peak`], [`TRIM`] left out at each end; `[0, 0]`
    /// when no such sample has a centre of pressure.
    pub fn centre(&self) -> [f64; 2] {
        let peak = self.peak();
        let heavy: Vec<[f64; 2]> = self
            .kept
            .iter()
            .filter(|(fz, _)| peak > 0.0 && *fz > 0.25 * peak)
            .filter_map(|(_, c)| *c)
            .filter(|c| c[0].is_finite() && c[1].is_finite())
            .collect();
        if heavy.is_empty() {
            return [0.0, 0.0];
        }
        let k = trimmed(heavy.len());
        let mid = |axis: usize| {
            let mut v: Vec<f64> = heavy.iter().map(|c| c[axis]).collect();
            v.sort_by(f64::total_cmp);
            (v[k] + v[v.len() - 1 - k]) / 2.0
        };
        [mid(0), mid(1)]
    }
}

/// How many of `n` sorted values the trimmed estimates leave out at each end.
fn trimmed(n: usize) -> usize {
    ((n as f64) * TRIM).floor() as usize
}

/// Splits a recording into stances by its vertical force `fz` (N): runs of samples with
/// `fz > fz_min / 2` that reach above `fz_min` (the monitor's contact hysteresis), each claiming
/// the samples up to half-way to its neighbours. `origin` is left `None`, times are the sample
/// indices.
pub fn find_stances(fz: &[f64], fz_min: f64) -> Vec<Stance> {
    let mut s = StanceScanner::new(
        InputFrame::Sensor(soleguard::Mounting::aligned(0.0)),
        fz_min,
    );
    for (i, &f) in fz.iter().enumerate() {
        s.push_fz(i as f64, f, None);
    }
    s.finish()
        .into_iter()
        .map(|st| Stance { origin: None, ..st })
        .collect()
}

/// The run being read.
#[derive(Debug)]
struct OpenRun {
    start: usize,
    start_s: f64,
    end_s: f64,
    reached: bool,
    max_fz: f64,
    cop: CopSamples,
}

/// Finds the stances of a recording read once, sample by sample, in bounded memory: a stance is
/// settled ([`Self::settled`]) as soon as the next one's loaded run is found, so at most two are
/// held, and [`MAX_KEPT`] samples of the current one at most.
#[derive(Debug)]
pub struct StanceScanner {
    frame: InputFrame,
    fz_min: f64,
    n: usize,
    open: Option<OpenRun>,
    /// Closed stances not yet settled (their `samples` end not known yet).
    stances: std::collections::VecDeque<Stance>,
    /// Stances settled so far.
    settled: usize,
    /// Where the next settled stance's samples start.
    next_start: usize,
}

impl StanceScanner {
    /// A scanner for data in `frame` with contact threshold `fz_min` (N).
    pub fn new(frame: InputFrame, fz_min: f64) -> Self {
        StanceScanner {
            frame,
            fz_min,
            n: 0,
            open: None,
            stances: std::collections::VecDeque::new(),
            settled: 0,
            next_start: 0,
        }
    }

    /// Adds the next sample: its time (s) and its wrench with the frame's axes, sign and
    /// mounting applied but the sole not yet placed ([`InputFrame::unplaced`]).
    pub fn push(&mut self, t: f64, w: &Wrench) {
        let fz = w.force[2];
        let loaded = fz > self.fz_min / 2.0;
        let t0 = self.open.as_ref().map_or(t, |run| run.start_s);
        let cop = if loaded {
            self.belt_cop(w, t, t0)
        } else {
            None
        };
        self.push_fz(t, fz, cop);
    }

    /// The centre of pressure in the belt's frame, where `--origin auto` needs it.
    fn belt_cop(&self, w: &Wrench, t: f64, t0: f64) -> Option<[f64; 2]> {
        match self.frame {
            InputFrame::Ground {
                origin: Origin::Auto,
                belt_speed,
                ..
            } => shift(w, [-belt_speed * (t - t0), 0.0]).zmp(),
            _ => None,
        }
    }

    fn push_fz(&mut self, t: f64, fz: f64, cop: Option<[f64; 2]>) {
        let i = self.n;
        self.n += 1;
        if fz > self.fz_min / 2.0 {
            let run = self.open.get_or_insert_with(|| OpenRun {
                start: i,
                start_s: t,
                end_s: t,
                reached: false,
                max_fz: fz,
                cop: CopSamples::default(),
            });
            run.end_s = t;
            run.reached |= fz > self.fz_min;
            run.max_fz = run.max_fz.max(fz);
            run.cop.push(fz, cop);
        } else {
            self.close(i);
        }
    }

    /// Ends the open run before sample `end`.
    fn close(&mut self, end: usize) {
        let Some(run) = self.open.take() else {
            return;
        };
        if !run.reached {
            return;
        }
        let origin = match self.frame {
            InputFrame::Sensor(_) => None,
            InputFrame::Ground {
                origin: Origin::At(c),
                ..
            } => Some(c),
            InputFrame::Ground {
                origin: Origin::Auto,
                ..
            } => Some(run.cop.centre()),
        };
        self.stances.push_back(Stance {
            index: self.settled + self.stances.len(),
            loaded: run.start..end,
            samples: 0..0,
            origin,
            start_s: run.start_s,
            end_s: run.end_s,
            peak_fz: run.cop.peak(),
            max_fz: run.max_fz,
        });
    }

    /// Samples read so far.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// The stances settled since the last call, in order: each claims the samples up to
    /// half-way to its neighbours, and is settled once its next neighbour's run is found.
    pub fn settled(&mut self) -> Vec<Stance> {
        let mut out = Vec::new();
        while self.stances.len() >= 2 {
            let next = self.stances[1].loaded.start;
            if let Some(st) = self.settle(Some(next)) {
                out.push(st);
            }
        }
        out
    }

    /// Settles the first pending stance, its samples ending half-way to `next` (the next
    /// stance's first loaded sample), or at the end of the recording.
    fn settle(&mut self, next: Option<usize>) -> Option<Stance> {
        let mut st = self.stances.pop_front()?;
        let end = next.map_or(self.n, |s| (st.loaded.end + s) / 2);
        st.samples = self.next_start..end;
        self.next_start = end;
        self.settled += 1;
        Some(st)
    }

    /// The stances not returned by [`Self::settled`] yet, the recording having ended: each
    /// claiming the samples up to half-way to its neighbours.
    pub fn finish(mut self) -> Vec<Stance> {
        self.close(self.n);
        let mut out = self.settled();
        out.extend(self.settle(None));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_reaching_the_threshold_are_stances() {
        let fz = [0.0, 15.0, 30.0, 15.0, 0.0, 0.0, 15.0, 0.0, 25.0, 25.0];
        let s = find_stances(&fz, 20.0);
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].loaded.clone(), s[0].samples.clone()), (1..4, 0..6));
        assert_eq!((s[1].loaded.clone(), s[1].samples.clone()), (8..10, 6..10));
        assert_eq!((s[0].peak_fz, s[0].max_fz), (30.0, 30.0));
    }

    /// One spike among 600 samples moves neither the peak nor the centre.
    #[test]
    fn trimmed_estimates_ignore_one_outlier() {
        let mut c = CopSamples::default();
        for i in 0..600 {
            let x = -0.05 + 0.1 * i as f64 / 599.0;
            c.push(700.0, Some([x, 0.01]));
        }
        let (peak, centre) = (c.peak(), c.centre());
        c.push(3000.0, Some([0.5, -0.3]));
        assert_eq!(c.peak(), peak);
        let moved = c.centre();
        assert!((moved[0] - centre[0]).abs() < 1e-3 && (moved[1] - centre[1]).abs() < 1e-9);
        assert!(centre[0].abs() < 1e-3, "{centre:?}");
    }

    #[test]
    fn thinning_keeps_memory_bounded() {
        let mut c = CopSamples::default();
        for i in 0..(5 * MAX_KEPT) {
            c.push(500.0, Some([i as f64, 0.0]));
        }
        assert!(c.kept.len() < MAX_KEPT);
        let mid = c.centre()[0] / (5 * MAX_KEPT) as f64;
        assert!((mid - 0.5).abs() < 0.01, "{mid}");
    }
}

//! What looks wrong with the data or the options, with the option that fixes it; and the loud
//! warning when the tables' guarantee fails on the recording.

use super::run::{Comparison, ExactState, Record};
use super::stances::Stance;
use super::summary::{Faults, StanceSummary};
use super::{InputFrame, Origin, ReplayOptions, point_text};
use soleguard::Sole;

/// Whole-recording counts the warnings need.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Tally {
    /// Samples loaded above the contact threshold.
    pushing: usize,
    /// Samples with `Fz` below minus the contact threshold.
    pulling: usize,
    /// Samples.
    samples: usize,
}

impl Tally {
    pub(super) fn add(&mut self, fz: f64, fz_min: f64) {
        self.samples += 1;
        self.pushing += usize::from(fz > fz_min);
        self.pulling += usize::from(fz < -fz_min);
    }
}

/// Per-stance counts the warnings need, over the stance's loaded run.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct StanceNotes {
    /// Loaded samples the model could judge (not out of its range).
    judged: usize,
    /// Of those, the ones with the ZMP off the sole.
    tipping: usize,
    /// Samples above a quarter of the peak whose centre of pressure is farther from the stance's
    /// sole centre than the sole's length (`--origin auto` only).
    outliers: usize,
    /// The first of them: time (s) and distance (m).
    first_outlier: Option<(f64, f64)>,
}

impl StanceNotes {
    pub(super) fn add(&mut self, o: &ReplayOptions, st: &Stance, r: &Record) {
        let fz = r.ground.force[2];
        if fz > o.fz_min && r.exact != ExactState::OutOfRange {
            self.judged += 1;
            self.tipping += usize::from(r.exact == ExactState::Tipping);
        }
        let auto = matches!(
            o.frame,
            InputFrame::Ground {
                origin: Origin::Auto,
                ..
            }
        );
        if auto
            && fz > 0.25 * st.peak_fz
            && let Some(p) = r.ground.zmp()
        {
            let d = p[0].hypot(p[1]);
            if d > sole_length(&o.sole) {
                self.outliers += 1;
                self.first_outlier.get_or_insert((r.t, d));
            }
        }
    }
}

/// The sole's length (m): the diameter, twice the half-length, twice a polygon's largest reach.
fn sole_length(sole: &Sole) -> f64 {
    match *sole {
        Sole::Rectangle { l, .. } => 2.0 * l,
        Sole::Circle { r } => 2.0 * r,
        Sole::Polygon(_) => 2.0 * sole.extent().1,
    }
}

/// A stance a warning names as its example.
#[derive(Clone, Copy, Debug)]
struct Example {
    index: usize,
    start_s: f64,
    end_s: f64,
    origin: Option<[f64; 2]>,
}

impl Example {
    fn of(st: &Stance) -> Self {
        Example {
            index: st.index,
            start_s: st.start_s,
            end_s: st.end_s,
            origin: st.origin,
        }
    }
}

/// The per-stance warnings' counts over the stances so far, each with its first example (the
/// stances themselves are not kept: memory stays flat in their number).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct StanceWarnings {
    /// Stances seen.
    stances: usize,
    /// Mostly tipping: how many, the first and its (tipping, judged) samples.
    tipping: usize,
    first_tipping: Option<(Example, usize, usize)>,
    /// With outliers far from the automatic sole centre: how many, the first and its notes.
    far: usize,
    first_far: Option<(Example, StanceNotes)>,
    /// With an `Fz` spike: how many, the first and its (largest, peak) `Fz`.
    spikes: usize,
    first_spike: Option<(Example, f64, f64)>,
    /// With the centre of pressure running backwards by more than the sole's length.
    back: usize,
    first_back: Option<(Example, f64)>,
}

impl StanceWarnings {
    /// Adds one finished stance: its notes and its summary.
    pub(super) fn add(
        &mut self,
        o: &ReplayOptions,
        st: &Stance,
        n: &StanceNotes,
        summary: &StanceSummary,
    ) {
        self.stances += 1;
        let ex = Example::of(st);
        if 2 * n.tipping > n.judged {
            self.tipping += 1;
            self.first_tipping.get_or_insert((ex, n.tipping, n.judged));
        }
        if n.outliers > 0 {
            self.far += 1;
            self.first_far.get_or_insert((ex, *n));
        }
        if st.max_fz > 2.0 * st.peak_fz {
            self.spikes += 1;
            self.first_spike.get_or_insert((ex, st.max_fz, st.peak_fz));
        }
        if let Some(d) = summary.cop_travel_x_m
            && d < -sole_length(&o.sole)
        {
            self.back += 1;
            self.first_back.get_or_insert((ex, d));
        }
    }
}

/// What looks wrong, as sentences with the option that fixes it: the table's `u` below the exact
/// model's (the guarantee broken: first and loud); loaded samples that could not be judged (loud
/// above the allowed share); most loaded samples pulling (`Fz < 0`: the action-force sign,
/// `--negate`); most loaded samples of a stance tipping (the sole misplaced: `--origin`,
/// `--axes`, `--sole`); samples far from a stance's automatic sole centre or `Fz` spikes
/// (outliers the trimmed estimate left out); the centre of pressure running backwards by more
/// than the sole's length within a stance (a treadmill: `--belt-speed`).
pub(super) fn warnings(
    o: &ReplayOptions,
    sw: &StanceWarnings,
    tally: &Tally,
    comparison: Option<&Comparison>,
    faults: &Faults,
) -> Vec<String> {
    let ground = matches!(o.frame, InputFrame::Ground { .. });
    let mut out = Vec::new();
    let fault_note = fault_warning(faults);
    if let Some(c) = comparison
        && let Some((t, ut, ue)) = c.first_under
    {
        out.push(format!(
            "GUARANTEE VIOLATED: on {} samples the table's utilization is below the exact \
             model's (first at {t} s: u {ut:.6} against {ue:.6}); {} samples have the exact \
             limit slipping and the table not. The table under-reports on this sole: do not \
             trust it here, replay with --limit exact and report the recording. Exit status 3 \
             (--allow-under-exact: exit 0)",
            c.under_exact, c.missed_slip
        ));
    }
    out.extend(fault_note);
    let (pushing, pulling) = (tally.pushing, tally.pulling);
    if tally.samples > 0 && pushing == 0 && pulling == 0 && faults.loaded_samples == 0 {
        out.push(format!(
            "none of the {} samples has |Fz| above {} N: nothing was judged. Check the units \
             (newtons), the frame (--frame, the mounting's rotation or --axes) and --fz-min",
            tally.samples, o.fz_min
        ));
    }
    if pulling > pushing {
        out.push(if ground {
            format!(
                "{pulling} of {} samples with |Fz| > {} N have Fz < 0 (the monitor's \
                     Fault(Pulling)): the file seems to hold the force the foot exerts on the \
                     ground (the action force, some plates' sign); --negate turns it into the \
                     ground reaction on the foot (or check --axes: sole z is up)",
                pulling + pushing,
                o.fz_min
            )
        } else {
            format!(
                "{pulling} of {} samples with |Fz| > {} N have Fz < 0 after the mounting \
                     (the monitor's Fault(Pulling)): check the mounting's rotation (the sensor \
                     axis along the leg) and the sign of the sensor's force",
                pulling + pushing,
                o.fz_min
            )
        });
    }
    let count = sw.stances;
    if let Some((st, t, n)) = sw.first_tipping {
        let hint = match o.frame {
            InputFrame::Sensor(_) => {
                "check the mounting (offset_m: the sensor origin in the sole frame; rotation) \
                     and --sole"
                    .to_string()
            }
            InputFrame::Ground {
                origin: Origin::At(c),
                ..
            } => format!(
                "the sole centre --origin {},{} may be far from where the foot stood; \
                     --origin auto places it on each stance's centre of pressure (also check \
                     --axes and --sole)",
                c[0], c[1]
            ),
            InputFrame::Ground {
                origin: Origin::Auto,
                ..
            } => "check --axes (sole x forward, y left, z up), --sole (half-length x \
                      half-width) and, on a treadmill, --belt-speed"
                .to_string(),
        };
        let centre = st.origin.map_or(String::new(), |c| {
            format!(", sole centre {} m", point_text(c))
        });
        out.push(format!(
            "{} of {count} stances are mostly Tipping (the ZMP off the sole), e.g. stance {} \
             ({:.3}-{:.3} s{centre}: {t} of {n} loaded samples): {hint}",
            sw.tipping, st.index, st.start_s, st.end_s,
        ));
    }
    let length = sole_length(&o.sole);
    if let Some((st, n)) = sw.first_far
        && let Some((t, d)) = n.first_outlier
    {
        out.push(format!(
            "{} of {count} stances have samples far from their automatic sole centre, e.g. stance {} \
             ({:.3}-{:.3} s, sole centre {} m): {} samples above a quarter of its peak Fz have \
             the centre of pressure more than the sole's length ({length} m) away, the first at \
             {t:.4} s ({d:.3} m): outliers (a spike, a second foot on the plate?), left out of \
             --origin auto's trimmed estimate; check them, or give --origin X,Y",
            sw.far,
            st.index,
            st.start_s,
            st.end_s,
            point_text(st.origin.unwrap_or_default()),
            n.outliers,
        ));
    }
    if let Some((st, max_fz, peak_fz)) = sw.first_spike {
        out.push(format!(
            "{} of {count} stances have a Fz spike, e.g. stance {} ({:.3}-{:.3} s): {:.1} N, more \
             than twice the stance's peak {:.1} N (its 98th percentile): a sensor glitch? The \
             spike is judged like any sample, but --origin auto and the stance's figures leave \
             it out of the peak",
            sw.spikes, st.index, st.start_s, st.end_s, max_fz, peak_fz,
        ));
    }
    if ground && let Some((st, d)) = sw.first_back {
        let (t0, t1) = (st.start_s, st.end_s);
        let belt = match o.frame {
            InputFrame::Ground { belt_speed, .. } => belt_speed,
            InputFrame::Sensor(_) => 0.0,
        };
        let fix = if belt == 0.0 {
            "a treadmill? give the belt speed with --belt-speed M/S (the belt moving \
                 along sole -x); or the walking direction is -x: check --axes"
                .to_string()
        } else {
            format!(
                "with --belt-speed {belt} the belt's frame still runs backwards: the \
                     belt may be faster, or the walking direction is -x (check --axes)"
            )
        };
        out.push(format!(
            "{} of {count} stances have the centre of pressure running backwards by more \
                 than the sole's length ({length} m), e.g. stance {} ({t0:.3}-{t1:.3} s): \
                 {:.3} m: {fix}",
            sw.back, st.index, -d
        ));
    }
    out
}

/// The warning about loaded samples that could not be judged, loud (`TOO MANY FAULTS`, exit
/// status 4) above the allowed share; `None` when every loaded sample was judged.
fn fault_warning(f: &Faults) -> Option<String> {
    let beyond = (f.beyond_f32_samples > 0).then(|| {
        format!(
            "; {} samples have an input value beyond f32's range (±3.4e38), the monitor's \
             number type: a unit or decoding error? (a Wrench topic carrying WrenchStamped \
             bytes reads as such numbers)",
            f.beyond_f32_samples
        )
    });
    if f.fault_samples == 0 {
        return beyond.map(|b| b.trim_start_matches("; ").to_string());
    }
    let kinds: Vec<String> = f.by_kind.iter().map(|(k, n)| format!("{k} {n}")).collect();
    let share = 100.0 * f.fault_share;
    let head = if f.exceeded() {
        format!(
            "TOO MANY FAULTS: {share:.2} % of the loaded samples could not be judged, more than \
             the {} % allowed (--max-fault-percent): the figures below describe the rest only. \
             Exit status 4. ",
            100.0 * f.max_fault_share
        )
    } else {
        String::new()
    };
    Some(format!(
        "{head}{} of {} loaded samples ({share:.2} %) could not be judged ({}): they are in no \
         maximum and no first slip or tip{}",
        f.fault_samples,
        f.loaded_samples,
        kinds.join(", "),
        beyond.unwrap_or_default()
    ))
}

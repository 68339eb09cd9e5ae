//! What looks wrong with the data or the options, with the option that fixes it.

use super::{ExactState, InputFrame, Origin, Record, Replay, Stance, point_text};
use soleguard::Sole;

impl Replay {
    /// The ZMP's travel along sole x over stance `st` (see [`StanceSummary::cop_travel_x_m`]).
    pub fn cop_travel_x(&self, st: &Stance) -> Option<f64> {
        let run = &self.records[st.loaded.clone()];
        let peak = run.iter().map(|r| r.ground.force[2]).fold(0.0, f64::max);
        let mut heavy = run
            .iter()
            .filter(|r| r.ground.force[2] > 0.25 * peak)
            .filter_map(|r| r.ground.zmp());
        let first = heavy.next()?;
        let last = heavy.next_back().unwrap_or(first);
        Some(last[0] - first[0])
    }

    /// What looks wrong, as sentences with the option that fixes it: most loaded samples pulling
    /// (`Fz < 0`: the action-force sign, `--negate`), most loaded samples of a stance tipping
    /// (the sole misplaced: `--origin`, `--axes`, `--sole`), the centre of pressure running backwards by
    /// more than the sole's length within a stance (a treadmill: `--belt-speed`).
    pub fn warnings(&self) -> Vec<String> {
        let o = &self.options;
        let ground = matches!(o.frame, InputFrame::Ground { .. });
        let mut out = Vec::new();
        let pushing = self.records.iter().filter(|r| self.loaded(r)).count();
        let pulling = self
            .records
            .iter()
            .filter(|r| r.ground.force[2] < -o.fz_min)
            .count();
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
        // Per stance: a sole misplaced in one stance of several is a majority there only.
        let judged = |st: &Stance| -> (usize, usize) {
            let loaded: Vec<&Record> = self.records[st.loaded.clone()]
                .iter()
                .filter(|r| self.loaded(r) && r.exact != ExactState::OutOfRange)
                .collect();
            let tipping = loaded
                .iter()
                .filter(|r| r.exact == ExactState::Tipping)
                .count();
            (tipping, loaded.len())
        };
        let tipping: Vec<(&Stance, (usize, usize))> = self
            .stances
            .iter()
            .map(|st| (st, judged(st)))
            .filter(|(_, (t, n))| 2 * t > *n)
            .collect();
        if let Some((st, (t, n))) = tipping.first() {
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
                "{} of {} stances are mostly Tipping (the ZMP off the sole), e.g. stance {} \
                 ({:.3}-{:.3} s{centre}: {t} of {n} loaded samples): {hint}",
                tipping.len(),
                self.stances.len(),
                st.index,
                self.records[st.loaded.start].t,
                self.records[st.loaded.end - 1].t,
            ));
        }
        if ground {
            let length = match o.sole {
                Sole::Rectangle { l, .. } => 2.0 * l,
                Sole::Circle { r } => 2.0 * r,
                Sole::Polygon(_) => 2.0 * o.sole.extent().1,
            };
            let back: Vec<(&Stance, f64)> = self
                .stances
                .iter()
                .filter_map(|st| Some((st, self.cop_travel_x(st)?)))
                .filter(|(_, d)| *d < -length)
                .collect();
            if let Some((st, d)) = back.first() {
                let (t0, t1) = (
                    self.records[st.loaded.start].t,
                    self.records[st.loaded.end - 1].t,
                );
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
                    "{} of {} stances have the centre of pressure running backwards by more \
                     than the sole's length ({length} m), e.g. stance {} ({t0:.3}-{t1:.3} s): \
                     {:.3} m: {fix}",
                    back.len(),
                    self.stances.len(),
                    st.index,
                    -d
                ));
            }
        }
        out
    }
}

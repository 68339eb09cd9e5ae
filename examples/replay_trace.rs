//! Replays a bundled ankle F/T trace through the monitor and prints its events.
//!
//! ```sh
//! cargo run --release --example replay_trace                      # traces/turn-fast-mu025.csv
//! cargo run --release --example replay_trace -- traces/walk-rect.csv
//! ```
//!
//! A trace is `traces/NAME.csv` (`t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm`: seconds, and the wrench
//! the leg exerts on the foot in sensor axes) with `traces/NAME.mounting.toml` beside it: the
//! sensor mounting, and in `[generator]` the sole and μ the trace was made for. Both are read
//! by hand here (a few lines each) so the example needs nothing but soleguard; the full tool
//! with the exact model alongside is `soleguard-replay` (host-tests/README.md).

use soleguard::{Config, Monitor, Mounting, Sample, Sole, State, Wrench, tables};
use std::error::Error;

fn main() -> Result<(), Box<dyn Error>> {
    let csv_path = std::env::args().nth(1).unwrap_or_else(|| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/traces/turn-fast-mu025.csv").into()
    });
    let mounting_path = csv_path.replace(".csv", ".mounting.toml");
    let toml = std::fs::read_to_string(&mounting_path)
        .map_err(|e| format!("{mounting_path}: {e} (each trace needs its mounting file)"))?;

    let numbers = |key: &str| -> Result<Vec<f32>, String> {
        let line = toml
            .lines()
            .find(|l| l.split('=').next().map(str::trim) == Some(key))
            .ok_or(format!("{mounting_path}: no `{key}`"))?;
        let value = line.split_once('=').map_or("", |(_, v)| v);
        value
            .split([',', '[', ']'])
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(|s| {
                s.parse()
                    .map_err(|_| format!("{mounting_path}: `{key}`: `{s}` is not a number"))
            })
            .collect()
    };
    let text = |key: &str| -> Result<String, String> {
        let line = toml
            .lines()
            .find(|l| l.split('=').next().map(str::trim) == Some(key))
            .ok_or(format!("{mounting_path}: no `{key}`"))?;
        Ok(line
            .split_once('=')
            .map_or("", |(_, v)| v)
            .trim()
            .trim_matches('"')
            .to_owned())
    };

    let q = numbers("rotation")?;
    let (offset, centre) = (numbers("offset_m")?, numbers("mass_centre_m")?);
    if q.len() != 9 || offset.len() != 3 || centre.len() != 3 {
        return Err(format!("{mounting_path}: rotation needs 3×3 numbers, offsets 3").into());
    }
    let mounting = Mounting {
        rotation: [[q[0], q[1], q[2]], [q[3], q[4], q[5]], [q[6], q[7], q[8]]],
        offset: [offset[0], offset[1], offset[2]],
        mass_below: numbers("mass_below_kg")?[0],
        mass_centre: [centre[0], centre[1], centre[2]],
    };
    // `sole = "circle:R"` or `"rect:LxW"` (half-sizes, m).
    let sole_text = text("sole")?;
    let sole = match sole_text.split_once(':') {
        Some(("circle", r)) => Sole::circle(r.parse::<f32>()?)?,
        Some(("rect", lw)) => {
            let (l, w) = lw.split_once('x').ok_or("rect:LxW")?;
            Sole::rectangle(l.parse::<f32>()?, w.parse::<f32>()?)?
        }
        _ => {
            return Err(
                format!("{mounting_path}: sole `{sole_text}`: circle:R or rect:LxW").into(),
            );
        }
    };
    let mu: f32 = text("mu")?.parse()?;

    let limit = tables::shipped_for(sole).ok_or("no shipped table for this sole")?;
    let mut foot: Monitor<_> = Monitor::new(Config::new(limit, sole, mu, mounting))?;

    let csv = std::fs::read_to_string(&csv_path).map_err(|e| format!("{csv_path}: {e}"))?;
    println!("{csv_path}: sole {sole_text}, mu {mu}");
    let (mut samples, mut slipping, mut max_u) = (0, 0, 0.0f32);
    for (i, line) in csv.lines().enumerate().skip(1) {
        let v: Vec<f64> = line
            .split(',')
            .map(|s| s.trim().parse())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{csv_path}, line {}: {e}", i + 1))?;
        if v.len() != 7 {
            return Err(format!("{csv_path}, line {}: need 7 columns", i + 1).into());
        }
        let f = |k: usize| v[k] as f32;
        let status = foot.update(Sample {
            t: (v[0] * 1e6).round() as u32, // wrapping µs
            wrench: Wrench::new([f(1), f(2), f(3)], [f(4), f(5), f(6)]),
            saturated: false,
        });
        samples += 1;
        max_u = max_u.max(status.utilization);
        if matches!(status.state, State::Slipping(_)) {
            slipping += 1;
        }
        for e in foot.drain_events() {
            println!(
                "{:9.4} s  {:?} -> {:?}  zmp ({:+.4}, {:+.4}) m  u {:.3}  mu_required {:.3}",
                e.t as f64 * 1e-6,
                e.from,
                e.to,
                e.zmp[0],
                e.zmp[1],
                e.utilization,
                e.mu_required
            );
        }
    }
    println!(
        "{samples} samples, {slipping} of them Slipping, max u {max_u:.3}, {} events dropped",
        foot.dropped_events()
    );
    Ok(())
}

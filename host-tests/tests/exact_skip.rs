//! The replay computes the exact model's `u` only where it can change the summary (the rest
//! decided by bounds, `replay::exact_bounds`): the bounds hold on random loads over the sole,
//! rim band included, and the summary is the same, bit for bit, as with `u` on every sample
//! (`--exact-every-sample`) on every bundled trace (slips, tips, swing phases).

use soleguard::{Contact, PressureLaw, Sole, Wrench};
use soleguard_host_tests::replay::exact_bounds;
use std::path::PathBuf;
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// xorshift64*: the same loads every run.
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
}

#[test]
fn the_bounds_hold_on_random_loads() {
    let soles = [
        Sole::rectangle(0.104, 0.0708).unwrap(),
        Sole::circle(0.12).unwrap(),
        soleguard_host_tests::figures::shoe_hexagon(),
    ];
    let mut rng = Rng(0x0005_eedb_00d5);
    let (mut checked, mut decided) = (0, 0);
    for sole in soles {
        let (_, reach) = sole.extent();
        while checked < 3000 * (1 + soles.iter().position(|s| *s == sole).unwrap()) {
            let zmp = [rng.range(-reach, reach), rng.range(-reach, reach)];
            if sole.tip_margin(zmp) <= 0.0 {
                continue;
            }
            let fz = rng.range(20.0, 2000.0);
            let Ok(c) = Contact::new(sole, 0.6, fz, zmp, PressureLaw::Clipped) else {
                continue;
            };
            let scale = rng.range(0.01, 3.0) * 0.6 * fz;
            let f = [rng.range(-1.0, 1.0) * scale, rng.range(-1.0, 1.0) * scale];
            let mz = rng.range(-1.0, 1.0) * scale * reach;
            let Ok(u) = c.utilization(f, mz) else {
                continue;
            };
            let g = Wrench::new([f[0], f[1], fz], [0.0, 0.0, mz]);
            let (lo, hi) = exact_bounds(&c, &g, zmp).expect("bounds");
            assert!(
                lo <= u && u <= hi,
                "{sole:?} zmp {zmp:?} f {f:?} mz {mz}: {lo} {u} {hi}"
            );
            checked += 1;
            decided += usize::from(hi <= 1.0 || lo > 1.0);
        }
    }
    // The bounds decide the state of many loads (else they would save nothing).
    assert!(decided > checked / 4, "{decided} of {checked}");
}

#[test]
fn the_summary_is_the_same_with_u_on_every_sample() {
    let traces = std::fs::read_dir(repo().join("traces"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect::<Vec<_>>();
    assert!(traces.len() >= 5);
    for trace in traces {
        let toml = std::fs::read_to_string(trace.with_extension("mounting.toml")).unwrap();
        let generator = toml.split("[generator]").nth(1).unwrap();
        let field = |k: &str| {
            generator
                .lines()
                .find_map(|l| l.trim().strip_prefix(k)?.trim().strip_prefix('='))
                .unwrap()
                .trim()
                .trim_matches('"')
                .to_string()
        };
        let (sole, mu) = (field("sole"), field("mu"));
        let run = |extra: &[&str]| {
            let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
                .arg(&trace)
                .args(["--sole", &sole, "--mu", &mu, "--json"])
                .args(extra)
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            out.stdout
        };
        let (skip, every) = (run(&[]), run(&["--exact-every-sample"]));
        assert!(skip == every, "{}", trace.display());
        let limit_exact = (
            run(&["--limit", "exact"]),
            run(&["--limit", "exact", "--exact-every-sample"]),
        );
        assert!(limit_exact.0 == limit_exact.1, "{}", trace.display());
    }
}

//! `soleguard-tracegen`: writes the synthetic ankle F/T traces (sensor frame) and their mounting files.
//!
//! `soleguard-tracegen --all traces/` regenerates the bundled traces; `--scenario NAME --out FILE`
//! writes one (`FILE` and `FILE` with `.csv` replaced by `.mounting.toml`).

use clap::Parser;
use soleguard_host_tests::mounting_file::mounting_path;
use soleguard_host_tests::tracegen::{BUNDLED_SEED, Scenario, generate};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    version,
    about = "Synthesise ankle F/T traces of the paper's turning gait, a rectangular-foot walk and a \
             shoe-sole walk with a spin"
)]
struct Args {
    /// Write every bundled scenario into this folder (as NAME.csv + NAME.mounting.toml).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenario", "out"])]
    all: Option<PathBuf>,
    /// Scenario: turn-slow-mu060, turn-fast-mu025, turn-fast-mu025-comp, walk-rect,
    /// walk-shoe-spin-mu030, walk-chamfer-spin-mu030.
    #[arg(long, required_unless_present = "all")]
    scenario: Option<String>,
    /// Output CSV path (the mounting goes next to it).
    #[arg(long, required_unless_present = "all")]
    out: Option<PathBuf>,
    /// Noise seed.
    #[arg(long, default_value_t = BUNDLED_SEED)]
    seed: u64,
}

fn write(s: Scenario, seed: u64, csv: &Path) -> std::io::Result<()> {
    let g = generate(s, seed);
    std::fs::write(csv, g.csv())?;
    let toml = mounting_path(csv);
    std::fs::write(&toml, g.mounting_toml())?;
    eprintln!(
        "wrote {} ({} samples) and {}",
        csv.display(),
        g.samples.len(),
        toml.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let a = Args::parse();
    let result = if let Some(dir) = a.all {
        std::fs::create_dir_all(&dir).and_then(|()| {
            Scenario::ALL
                .into_iter()
                .try_for_each(|s| write(s, a.seed, &dir.join(format!("{}.csv", s.name()))))
        })
    } else {
        let name = a.scenario.unwrap_or_default();
        let Some(s) = Scenario::from_name(&name) else {
            let names: Vec<_> = Scenario::ALL.iter().map(|s| s.name()).collect();
            eprintln!(
                "error: unknown scenario `{name}` (one of: {})",
                names.join(", ")
            );
            return ExitCode::from(2);
        };
        write(s, a.seed, &a.out.unwrap_or_default())
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

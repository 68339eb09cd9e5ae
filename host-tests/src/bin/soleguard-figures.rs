//! `soleguard-figures [DIR]`: regenerates the paper's Figs. 5–9 and 11–13 as PNGs (default
//! `docs/figures/`) from the exact model.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let dir = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("docs/figures"));
    match soleguard_host_tests::figures::write_figures(&dir) {
        Ok(files) => {
            for f in files {
                println!("{}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

//! `soleguard-eval`: JSON-lines front end to the exact model.
//!
//! Reads one JSON request per line from stdin and writes one JSON answer per line to stdout, in
//! order, flushed line by line; see `soleguard_host_tests::eval` for the format. Bad lines
//! (including empty ones) get `{"error": "..."}` and the tool goes on.
#![forbid(unsafe_code)]

fn main() {
    let stdin = std::io::stdin().lock();
    let stdout = std::io::stdout().lock();
    if let Err(e) = soleguard_host_tests::eval::run(stdin, stdout) {
        // A closed stdout (the reader went away) ends the tool quietly.
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            eprintln!("soleguard-eval: {e}");
            std::process::exit(1);
        }
    }
}

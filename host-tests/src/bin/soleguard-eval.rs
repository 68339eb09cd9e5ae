//! `soleguard-eval`: JSON-lines front end to the exact model (issue 2).
fn main() {}

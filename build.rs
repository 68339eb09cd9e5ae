//! Precomputes the friction-limit tables from the specs in `tables/*.toml` (plus
//! `$SOLEGUARD_TABLES_DIR/*.toml` if set) with the exact model, certified through the lookup the
//! firmware runs: the generator crate `soleguard-gen` does the work
//! ([`soleguard_gen::build_script::run`]; switches and cache in `tables/README.md`).
//!
//! Output: `$OUT_DIR/tables.rs` (included by `src/tables.rs`) and one `$OUT_DIR/table_<name>.rs`
//! per spec. A normal build writes nothing else; a spec whose certified error exceeds its budget
//! fails the build with the worst point.

fn main() {
    soleguard_gen::build_script::run();
}

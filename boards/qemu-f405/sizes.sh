#!/usr/bin/env bash
# Flash attribution of the firmware ELF, from its symbol table (host tool, after `cargo build
# --release`; `cargo run --release` has built it):
#   monitor code = `update_table` (the per-sample path: Monitor::update with the table lookup
#     inlined) + every function of the `soleguard` crate left out of line (config and table
#     validation, axis search), exact-model code excluded;
#   table NAME = the `soleguard::tables::NAME_*` statics (values, 1/σ line, axes);
#   exact-model code = `update_exact` + `soleguard::model` / `ExactLimit` functions (benchmark only).
# Usage: boards/qemu-f405/sizes.sh [elf]
set -euo pipefail
cd "$(dirname "$0")"
elf="${1:-target/thumbv7em-none-eabihf/release/soleguard-qemu-f405}"
nm="$(rustc --print sysroot)/lib/rustlib/x86_64-unknown-linux-gnu/bin/llvm-nm"
[ -x "$nm" ] || nm=llvm-nm  # llvm-tools component missing: the one on PATH
# Table names as build.rs derives them from the spec files: tables/rect-paper.toml -> RECT_PAPER.
names="$(for f in ../../tables/*.toml; do basename "$f" .toml; done | tr 'a-z-' 'A-Z_' | tr '\n' ' ')"
"$nm" --print-size --size-sort --radix=d -C "$elf" | awk -v names="$names" '
  BEGIN { n = split(names, table_names, " ") }
  NF >= 4 {
    size = $2 + 0; type = $3; name = $4; for (i = 5; i <= NF; i++) name = name " " $i
    if (type ~ /[tT]/ && (name ~ /update_exact/ || name ~ /^soleguard::(model|exact_limit)/ || name ~ /ExactLimit/)) exact += size
    else if (type ~ /[tT]/ && (name ~ /update_table/ || name ~ /^soleguard::/)) { mon += size; printf "  monitor %6d  %s\n", size, name }
    else if (type ~ /[rR]/ && name ~ /^soleguard::tables::/) {
      t = name; sub(/^soleguard::tables::/, "", t); sub(/::h[0-9a-f]+$/, "", t)
      best = ""
      for (i = 1; i <= n; i++) {
        k = table_names[i]
        if ((t == k || index(t, k "_") == 1) && length(k) > length(best)) best = k
      }
      if (best == "") best = t
      tab[best] += size; printf "  table   %6d  %s\n", size, name
    }
  }
  END {
    printf "monitor code: %d B\n", mon
    for (t in tab) printf "table %s: %d B; monitor code + this table: %d B\n", t, tab[t], mon + tab[t]
    printf "exact-model code (benchmark only): %d B\n", exact
  }'

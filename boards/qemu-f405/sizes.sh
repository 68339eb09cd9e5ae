#!/usr/bin/env bash
# Flash attribution of the firmware ELF (host tool, after `cargo build --release`):
#   monitor code = the out-of-line per-sample path `update_table` (Monitor::update with the table
#   lookup inlined) + every other function of the `soleguard` crate left out of line;
#   tables = the shipped table statics of `soleguard::tables`; traces = the replay data.
# Usage: boards/qemu-f405/sizes.sh [elf]
set -euo pipefail
cd "$(dirname "$0")"
elf="${1:-target/thumbv7em-none-eabihf/release/soleguard-qemu-f405}"
nm="$(rustc --print sysroot)/lib/rustlib/x86_64-unknown-linux-gnu/bin/llvm-nm"
"$nm" --print-size --size-sort -C "$elf" | awk '
  NF >= 4 {
    size = strtonum("0x" $2); type = $3; name = $4; for (i = 5; i <= NF; i++) name = name " " $i
    if (type ~ /[tT]/ && (name ~ /update_table/ || (name ~ /^soleguard::/ && name !~ /ExactLimit|exact_limit|model::/))) { mon += size; printf "  monitor  %6d  %s\n", size, name }
    else if (type ~ /[tT]/ && (name ~ /update_exact/ || name ~ /soleguard::(model|exact_limit)/ || name ~ /ExactLimit/)) { exact += size }
    else if (type ~ /[rR]/ && name ~ /^soleguard::tables::|^soleguard::limit_table/) { tab += size; printf "  table    %6d  %s\n", size, name }
    else if (type ~ /[rR]/ && name ~ /TRACES|trace::/) { tr += size }
  }
  END {
    printf "monitor code %d B, tables %d B, monitor + tables %d B; exact-model code %d B; traces %d B\n", mon, tab, mon + tab, exact, tr
  }'

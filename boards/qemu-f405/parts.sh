#!/usr/bin/env bash
# Where one sample's instructions go, part by part (host tool: python3, qemu-system-arm and
# binutils-arm-none-eabi, `scripts/setup.sh arm qemu`). Boots the ELF in probe mode (src/probe.rs:
# semihosting command line `probe TRACE INDEX [given]`), logs the executed translation blocks
# (QEMU `-d in_asm,exec,nochain`), takes the instructions between the two probe markers and
# attributes each, by its inline chain (`arm-none-eabi-addr2line -i`), to the first part below
# it belongs to; instructions of no monitor function are the harness (call, sample copy, drain).
# With `given` the probed update is the monitor-only twin (the table's answer given, no lookup):
# the figures docs/measurements.md gives for the monitor's own path.
# Usage: boards/qemu-f405/parts.sh ELF TRACE INDEX [given]
#   e.g. parts.sh target/thumbv7em-none-eabihf/release/soleguard-qemu-f405 walk-chamfer-spin-mu030 2993 given
set -euo pipefail
elf="${1:?usage: parts.sh ELF TRACE INDEX [given]}"
trace="${2:?trace name}"
index="${3:?sample index}"
extra="${4:-}"
for tool in python3 arm-none-eabi-objdump arm-none-eabi-addr2line qemu-system-arm; do
  command -v "$tool" >/dev/null || { echo "parts.sh: $tool missing (scripts/setup.sh arm qemu)" >&2; exit 127; }
done
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
semi="enable=on,target=native,arg=soleguard,arg=probe,arg=$trace,arg=$index"
[ -n "$extra" ] && semi="$semi,arg=$extra"
arm-none-eabi-objdump -d -C --no-show-raw-insn "$elf" >"$tmp/dis.txt"
timeout 300 qemu-system-arm -cpu cortex-m4 -machine netduinoplus2 -nographic \
  -semihosting-config "$semi" -icount shift=0 -kernel "$elf" \
  -d in_asm,exec,nochain -D "$tmp/qemu.log" </dev/null >/dev/null \
  || { echo "parts.sh: probe run of $trace sample $index failed" >&2; exit 1; }
python3 - "$tmp" "$elf" "$trace" "$index" "$extra" "$(dirname "$0")" <<'PY'
import collections, re, sys
tmp, elf, trace, index, extra, here = sys.argv[1:]
sys.path.insert(0, here)
from probelog import inline_chains, read
_, _, _, _, executed = read("parts.sh", f"{tmp}/dis.txt", f"{tmp}/qemu.log")
chains = inline_chains(elf, executed)
# First match wins, in this order (a tip margin inlined into `measure` is the tip margin).
parts = [
    ("transform (sensor -> sole)", r"SensorToSole|wrench::rotate|wrench::cross"),
    ("range check", r"Monitor.*::in_range"),
    ("time check", r"Monitor.*::check_time"),
    ("tip margin", r"SoleGeometry.*::tip_margin"),
    ("forecast", r"forecast::Forecast"),
    ("debounce and levels (judge, slip kind, state)", r"Monitor.*::judge|Debounced|level_at_or_above|level_below|classify_slip"),
    ("chatter", r"ChatterWatch"),
    ("events (state compare, queue push)", r"Monitor.*::transition|push_event|EventQueue"),
    ("traction sqrt", r"fastmath"),
    ("table lookup", r"limit_table|tables::"),
    ("measure: 1/Fz, ZMP, the limit's answer, u", r"Monitor.*::measure|covered|GivenLimit"),
    ("update plumbing (prologue, contact, Status)", r"Monitor.*::update|update_given|update_table|update_polygon_table"),
]
per = collections.Counter()
for x in executed:
    ch = chains.get(x, [])
    part = next((name for name, pat in parts if any(re.search(pat, f) for f in ch)),
                "harness (call, sample copy, event drain)")
    per[part] += 1
what = "monitor only (the table's answer given)" if extra == "given" else "table monitor"
print(f"parts: {trace} sample {index}, {what}: {len(executed)} instructions executed")
for name, n in per.most_common():
    print(f"parts: {n:5d}  {name}")
PY

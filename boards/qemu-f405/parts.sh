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
python3 - "$tmp" "$elf" "$trace" "$index" "$extra" <<'PY'
import collections, re, subprocess, sys
tmp, elf, trace, index, extra = sys.argv[1:]
funcs = []
for line in open(f"{tmp}/dis.txt"):
    if m := re.match(r"^([0-9a-f]{8}) <(.*)>:$", line):
        funcs.append((int(m.group(1), 16), m.group(2)))
funcs.sort()
marker = [a for a, n in funcs if n.endswith("probe_marker")]
if len(marker) != 1:
    sys.exit(f"parts.sh: expected one probe_marker symbol, found {len(marker)}")
mstart = marker[0]
mend = next(a for a, _ in funcs if a > mstart)
blocks, seq, cur = {}, [], None
addr = re.compile(r"^0x([0-9a-f]{8}):")
for line in open(f"{tmp}/qemu.log"):
    if line.startswith("IN:"):
        cur = []
    elif (m := addr.match(line)) and cur is not None:
        cur.append(int(m.group(1), 16))
    elif line.startswith("Trace"):
        if cur:
            blocks[cur[0]], cur = cur, None
        seq.append(int(line.split("[")[1].split("/")[1], 16))
runs = []
for i in (i for i, pc in enumerate(seq) if mstart <= pc < mend):
    if runs and runs[-1][1] == i - 1:
        runs[-1][1] = i
    else:
        runs.append([i, i])
if len(runs) < 2:
    sys.exit("parts.sh: the probe markers were not executed")
executed = [a for pc in seq[runs[-2][1] + 1 : runs[-1][0]] for a in blocks.get(pc, [])]
out = subprocess.run(["arm-none-eabi-addr2line", "-a", "-i", "-f", "-C", "-e", elf],
                     input="\n".join(f"0x{a:x}" for a in sorted(set(executed))),
                     capture_output=True, text=True).stdout.split("\n")
chains, a, i = {}, None, 0
while i < len(out):
    if out[i].startswith("0x"):
        a = int(out[i], 16); chains[a] = []; i += 1
    elif a is not None and i + 1 < len(out):
        chains[a].append(out[i]); i += 2
    else:
        i += 1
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

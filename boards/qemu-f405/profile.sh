#!/usr/bin/env bash
# Instruction profile of the per-sample path under QEMU (developer tool; needs python3 and
# arm-none-eabi-addr2line from binutils-arm-none-eabi). Logs every executed translation block of
# `update_table` and the soleguard functions it calls out of line (QEMU `-d in_asm,exec,nochain`
# with `-dfilter`), weights each instruction address by its execution count, and sums per
# function over the inline chain (a function's figure includes what was inlined into it).
# Figures are instructions per `update_table` call (the replay + benchmark make 2 calls/sample).
# PROFILE_FN=update_constant profiles the monitor with the constant slip limit instead.
# Usage: [PROFILE_LINES=1] [PROFILE_FN=...] boards/qemu-f405/profile.sh [elf]   (after cargo build --release;
# PROFILE_LINES=1 adds a per-source-line breakdown)
set -euo pipefail
cd "$(dirname "$0")"
elf="${1:-target/thumbv7em-none-eabihf/release/soleguard-qemu-f405}"
# llvm-nm of the toolchain's llvm-tools component, else the one on PATH.
nm="$(rustc --print sysroot)/lib/rustlib/x86_64-unknown-linux-gnu/bin/llvm-nm"
[ -x "$nm" ] || nm=llvm-nm
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# Address ranges: update_table and every out-of-line soleguard function.
ranges="$("$nm" --print-size --radix=x -C "$elf" | awk -v fn="${PROFILE_FN:-update_table}" '
  $3 ~ /[tT]/ && ($0 ~ fn || $4 ~ /^soleguard::/) && $0 !~ /model::|ExactLimit|validate/ {
    printf "%s0x%s+0x%s", sep, $1, $2; sep = "," }')"
timeout 300 qemu-system-arm -cpu cortex-m4 -machine netduinoplus2 -nographic \
  -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" \
  -d in_asm,exec,nochain -dfilter "$ranges" -D "$tmp/qemu.log" >/dev/null || true
python3 - "$tmp" "$elf" <<'PY'
import collections, os, re, subprocess, sys
tmp, elf = sys.argv[1], sys.argv[2]
blocks, cur, runs = {}, None, collections.Counter()
insn = re.compile(r"^0x([0-9a-f]{8}):")
for line in open(f"{tmp}/qemu.log"):
    if line.startswith("IN:"):
        cur = []
    elif (m := insn.match(line)) and cur is not None:
        cur.append(int(m.group(1), 16))
    elif line.startswith("Trace"):
        pc = int(line.split("[")[1].split("/")[1], 16)
        if cur:
            blocks[cur[0]], cur = cur, None
        runs[pc] += 1
count = collections.Counter()
for pc, n in runs.items():
    for a in blocks.get(pc, []):
        count[a] += n
addrs = sorted(count)
out = subprocess.run(["arm-none-eabi-addr2line", "-a", "-i", "-f", "-C", "-e", elf],
                     input="\n".join(f"0x{a:x}" for a in addrs), capture_output=True, text=True).stdout
# Per address: the inline chain, innermost first, as (function, file:line) pairs.
chains, where, a, lines = {}, {}, None, out.split("\n")
i = 0
while i < len(lines):
    if lines[i].startswith("0x"):
        a = int(lines[i], 16); chains[a] = []; i += 1
    elif a is not None and i + 1 < len(lines):
        chains[a].append(re.sub(r"::h[0-9a-f]{16}$", "", lines[i]))
        where.setdefault(a, lines[i + 1].split("/")[-1].split(" ")[0])
        i += 2
    else:
        i += 1
total = collections.Counter()
calls = 0
for addr, n in count.items():
    for f in dict.fromkeys(chains.get(addr, [])):
        total[f] += n
fn = os.environ.get("PROFILE_FN", "update_table")
entry = min(a for a in addrs if any(fn in f for f in chains.get(a, [])))
calls = count[entry]
print(f"{calls} {fn} calls, {sum(count.values()) / max(calls, 1):.0f} instructions per call")
for f, n in total.most_common(30):
    print(f"{n / max(calls, 1):8.1f}  {f}")
# Per source line (innermost inlined location), with PROFILE_LINES=1.
if os.environ.get("PROFILE_LINES"):
    per_line = collections.Counter()
    for addr, n in count.items():
        per_line[where.get(addr, "?")] += n
    print("-- per source line (innermost) --")
    for f, n in per_line.most_common(60):
        print(f"{n / max(calls, 1):8.1f}  {f}")
PY

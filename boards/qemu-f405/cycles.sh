#!/usr/bin/env bash
# Cycle estimate of the worst contact samples (host tool, needs python3 and
# arm-none-eabi-objdump + arm-none-eabi-addr2line from binutils-arm-none-eabi, `scripts/setup.sh arm`).
#
# The measured run (`cargo run --release`, run.sh) logs the worst contact sample per sole shape
# ("worst circle: TRACE sample N ...", "worst rectangle: ...", "worst polygon: ..."). For each,
# this script boots the same ELF again in probe mode (semihosting command line `probe TRACE N`,
# src/probe.rs): the firmware replays TRACE up to sample N and runs that sample's update + event
# drain once between two calls of `probe_marker`. QEMU logs every executed translation block (`-d in_asm,exec,nochain`);
# the blocks between the markers, mapped to the ELF's disassembly, give the instructions that
# sample executes, one by one: their count (compared with the SysTick figure), the `vdiv.f32` and
# `vsqrt.f32` among them, loads, stores, taken branches, and the functions (inlined ones included)
# the path went through.
#
# Cycle model (Cortex-M4F, zero-wait-state memory; an estimate, not a measurement):
#   cycles ≈ instructions + 13·(vdiv + vsqrt)            (vdiv.f32 / vsqrt.f32 14 cycles, others 1)
#   upper  ≈ that + 1 per single load + 1 per register of a multiple load/store + 2 per taken branch
#            (LDR 2 cycles, LDM/POP/VLDM N+1, pipeline refill on a taken branch)
# Usage: boards/qemu-f405/cycles.sh [elf [log]]   (without a log, runs the firmware once to get one)
set -euo pipefail
cd "$(dirname "$0")"
elf="${1:-${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/soleguard-qemu-f405}"
log="${2:-}"
for tool in python3 arm-none-eabi-objdump arm-none-eabi-addr2line qemu-system-arm; do
  command -v "$tool" >/dev/null || { echo "cycles.sh: $tool missing (scripts/setup.sh arm qemu)" >&2; exit 127; }
done
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
if [ -z "$log" ]; then
  log="$tmp/run.log"
  ./run.sh "$elf" >"$log" 2>&1 || { echo "cycles.sh: the measured run failed" >&2; exit 1; }
fi
arm-none-eabi-objdump -d -C --no-show-raw-insn "$elf" >"$tmp/dis.txt"
found=0
while read -r shape trace index instructions; do
  found=1
  timeout 300 qemu-system-arm -cpu cortex-m4 -machine netduinoplus2 -nographic \
    -semihosting-config "enable=on,target=native,arg=soleguard,arg=probe,arg=$trace,arg=$index" \
    -icount shift=0 -kernel "$elf" -d in_asm,exec,nochain -D "$tmp/qemu.log" </dev/null >/dev/null \
    || { echo "cycles.sh: probe run of $trace sample $index failed" >&2; exit 1; }
  python3 - "$tmp" "$elf" "$shape" "$trace" "$index" "$instructions" <<'PY'
import collections, re, subprocess, sys
tmp, elf, shape, trace, index, measured = sys.argv[1:]
sys.path.insert(0, ".")  # the board folder: cycles.sh runs from it
from probelog import inline_chains, read
insns, funcs, blocks, window, executed = read("cycles.sh", f"{tmp}/dis.txt", f"{tmp}/qemu.log")
count = collections.Counter()
def regs(ops):
    """Registers in a register list `{r4, r5-r7}` (1 for a single-register access)."""
    if "{" not in ops:
        return 1
    n = 0
    for r in re.sub(r"\s", "", ops.split("{", 1)[1].split("}")[0]).split(","):
        lo, _, hi = r.partition("-")
        n += int(hi[1:]) - int(lo[1:]) + 1 if hi else 1
    return n
for a in executed:
    mn, ops = insns.get(a, ("?", ""))
    base = mn.split(".")[0]
    count["total"] += 1
    if base in ("vdiv",): count["vdiv"] += 1
    if base in ("vsqrt",): count["vsqrt"] += 1
    if base.startswith("v"): count["fp"] += 1
    if re.match(r"^(ldr|ldm|pop|vldr|vldm|vpop)", mn):
        if re.match(r"^(ldm|pop|vldm|vpop)", mn):
            count["multi_load_regs"] += regs(ops)
        else:
            count["loads"] += 1
    elif re.match(r"^(str|stm|push|vstr|vstm|vpush)", mn):
        if re.match(r"^(stm|push|vstm|vpush)", mn):
            count["multi_store_regs"] += regs(ops)
        else:
            count["stores"] += 1
# Taken branches: a block whose successor does not start right after its last instruction.
sizes = {}
addrs = sorted(insns)
for i, a in enumerate(addrs[:-1]):
    sizes[a] = addrs[i + 1] - a
taken = 0
for pc, nxt in zip(window, window[1:] + [None]):
    last = blocks.get(pc, [pc])[-1]
    if nxt is not None and nxt != last + sizes.get(last, 2):
        taken += 1
n = count["total"]
div = count["vdiv"] + count["vsqrt"]
est = n + 13 * div
upper = est + count["loads"] + count["multi_load_regs"] + count["multi_store_regs"] + 2 * taken
print(f"cycles: {shape} worst {trace} sample {index}: {n} instructions executed (call + update + "
      f"event drain; SysTick measured {measured}): vdiv.f32 {count['vdiv']}, vsqrt.f32 {count['vsqrt']}, "
      f"FP {count['fp']}, loads {count['loads']} + {count['multi_load_regs']} registers in LDM/POP/VLDM, "
      f"stores {count['stores']} + {count['multi_store_regs']} registers in STM/PUSH, taken branches {taken}")
print(f"cycles: {shape} estimate = {n} + 13*{div} (vdiv/vsqrt 14 cycles, all else 1) = {est} cycles "
      f"= {est / 168:.2f} us at 168 MHz; with 2-cycle loads, N+1 LDM/STM and 3-cycle taken branches: "
      f"{upper} cycles = {upper / 168:.2f} us")
# Static mix of the out-of-line per-sample function (everything it inlines), for comparison:
# `update_polygon_table` for a polygon sole (the monitor with room for its vertices).
fn_name = "::update_polygon_table" if shape == "polygon" else "::update_table"
ut = [a for a, n in funcs if n.endswith(fn_name)]
if ut:
    end = next(a for a, _ in funcs if a > ut[0])
    body = [insns[a][0].split(".")[0] for a in insns if ut[0] <= a < end]
    print(f"cycles: {shape} static: {fn_name[2:]} is {len(body)} instructions in flash, "
          f"{body.count('vdiv')} vdiv.f32 and {body.count('vsqrt')} vsqrt.f32 in it; "
          f"this sample executed {len(set(a for a in executed if ut[0] <= a < end))} of them")
# The functions the path went through (inline frames included), instructions per function.
chains = inline_chains(elf, executed)
per = collections.Counter()
for x in executed:
    for f in dict.fromkeys(chains.get(x, [])):
        per[f] += 1
interesting = [f for f, _ in per.most_common() if re.search(r"limit_table|tables::|monitor::|fastmath", f)]
def short(f):
    """`<soleguard::a::B<L> as T>::m` -> `a::B::m`: no generics, no crate prefix."""
    f = re.sub(r"^<(.*?) as [^>]*>", r"\1", f)
    while re.search(r"<[^<>]*>", f):
        f = re.sub(r"<[^<>]*>", "", f)
    return f.replace("soleguard::", "")
print(f"cycles: {shape} path (instructions per function, inlined callees included): "
      + ", ".join(f"{short(f)} {per[f]}" for f in interesting[:16]))
PY
done < <(sed -n 's/.*worst \(circle\|rectangle\|polygon\): \([^ ]*\) sample \([0-9]*\) t=[0-9]*us: \([0-9]*\) instructions.*/\1 \2 \3 \4/p' "$log")
[ "$found" -eq 1 ] || { echo "cycles.sh: no 'worst circle:' / 'worst rectangle:' / 'worst polygon:' line in $log" >&2; exit 1; }

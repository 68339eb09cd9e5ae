#!/usr/bin/env bash
# Cargo runner: boots the firmware ELF on QEMU's netduinoplus2 (STM32F405, Cortex-M4F) and decodes
# its defmt log on the host. The exit status is the firmware's (semihosting exit), or 124 when the
# 120 s timeout fired, or defmt-print's if decoding failed.
#   run.sh ELF         the demo: every trace's transitions and a summary line
#   run.sh ELF bench   the benchmark (`cargo run --release -- bench`): the per-sample figures;
#                      the words after ELF reach the firmware as its semihosting command line.
#   -icount shift=0: one guest instruction per nanosecond of virtual time, so SysTick counts
#   executed instructions repeatably (see src/cycles.rs).
# After a passing benchmark, `cycles.sh` estimates the cycles of the worst contact samples the run
# logged (instruction mix from QEMU's execution log; needs python3 and binutils-arm-none-eabi,
# skipped with a note when they are missing or SOLEGUARD_CYCLES=0). Its outcome never changes
# the exit status.
set -uo pipefail
elf="${1:?usage: run.sh <elf> [bench]}"
shift
# The firmware's command line: argv[0], then the words given here.
semi="enable=on,target=native,arg=soleguard"
for word in "$@"; do semi="$semi,arg=$word"; done
command -v qemu-system-arm >/dev/null || { echo "run.sh: qemu-system-arm missing; run scripts/setup.sh qemu" >&2; exit 127; }
command -v defmt-print >/dev/null || { echo "run.sh: defmt-print missing; run scripts/setup.sh defmt" >&2; exit 127; }
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
start=$(date +%s%N)
timeout 120 qemu-system-arm -cpu cortex-m4 -machine netduinoplus2 -nographic \
  -semihosting-config "$semi" -icount shift=0 -kernel "$elf" </dev/null \
  | defmt-print -e "$elf" | tee "$log"
status=("${PIPESTATUS[@]}")
ms=$(( ($(date +%s%N) - start) / 1000000 ))
printf "run.sh: qemu exit status %s, wall time %d.%03d s\n" "${status[0]}" $((ms / 1000)) $((ms % 1000)) >&2
[ "${status[0]}" -ne 0 ] && exit "${status[0]}"
[ "${status[1]}" -ne 0 ] && exit "${status[1]}"
if [ "${1:-}" = bench ] && [ "${SOLEGUARD_CYCLES:-1}" != 0 ]; then
  missing=""
  for tool in python3 arm-none-eabi-objdump arm-none-eabi-addr2line; do
    command -v "$tool" >/dev/null || missing="$missing $tool"
  done
  if [ -n "$missing" ]; then
    echo "cycles: skipped (missing:$missing; scripts/setup.sh arm)"
  else
    "$(dirname "$0")/cycles.sh" "$elf" "$log" || echo "cycles: cycles.sh failed (the run itself passed)"
  fi
fi
exit 0

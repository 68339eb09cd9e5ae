#!/usr/bin/env bash
# Builds the C-ABI test program against the soleguard static library and runs it.
#   run.sh host   host gcc + the host static library
#   run.sh arm    arm-none-eabi-gcc + the thumbv7em-none-eabihf static library, run under QEMU
#                 (netduinoplus2, semihosting exit code); also checks the firmware has no panic path
#                 and prints the flash soleguard adds (with vs without the soleguard calls).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
target_dir="${CARGO_TARGET_DIR:-$root/target}"
out="$target_dir/c-abi"
mkdir -p "$out"
cd "$root"
# The bundled traces, as C data for monitor_test.c.
shopt -s nullglob
traces=(traces/*.csv)
# On the MCU the traces share 1 MiB of flash with the program: at most 21000 samples (588 KB).
[ "${1:-}" = arm ] && export MAX_SAMPLES=21000
bash "$here/traces2c.sh" "$out/bundled_traces.h" "${traces[@]}"

case "${1:-}" in
  host)
    cargo build --locked -p soleguard-ffi --profile ffi
    lib="$target_dir/ffi/libsoleguard_ffi.a"
    gcc -std=c11 -Wall -Wextra -Werror -pedantic -O2 -I ffi/include -I "$out" \
      "$here/monitor_test.c" "$lib" -lm -lpthread -ldl -o "$out/monitor_test"
    "$out/monitor_test"
    ;;
  arm)
    cargo build --locked -p soleguard-ffi --profile ffi --target thumbv7em-none-eabihf
    lib="$target_dir/thumbv7em-none-eabihf/ffi/libsoleguard_ffi.a"
    flags=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16)
    cflags=(-std=c11 -Wall -Wextra -Werror -O2 -ffunction-sections -fdata-sections -I ffi/include -I "$out")
    ldflags=(--specs=rdimon.specs -nostartfiles -T "$here/arm/netduinoplus2.ld" -Wl,--gc-sections
      -Wl,-z,noexecstack)
    arm-none-eabi-gcc "${flags[@]}" "${cflags[@]}" "${ldflags[@]}" \
      "$here/monitor_test.c" "$here/arm/startup.c" "$lib" -lm -o "$out/monitor_test.elf"
    arm-none-eabi-size "$out/monitor_test.elf"
    # No panic path may survive in the linked firmware (the panic handler is only kept if reached).
    if arm-none-eabi-nm -C "$out/monitor_test.elf" | grep -Ei 'panic|rust_begin_unwind'; then
      echo "c-abi: the firmware links a panic path (symbols above)" >&2
      exit 1
    fi
    # Flash and RAM soleguard adds: the size probe with and without its soleguard calls.
    for v in with without; do
      def=(); [ $v = with ] && def=(-DWITH_SOLEGUARD)
      arm-none-eabi-gcc "${flags[@]}" "${cflags[@]}" "${def[@]}" "${ldflags[@]}" \
        "$here/arm/size_probe.c" "$here/arm/startup.c" "$lib" -lm -o "$out/size_probe_$v.elf"
    done
    arm-none-eabi-size "$out/size_probe_with.elf" "$out/size_probe_without.elf"
    read -r tw dw bw _ < <(arm-none-eabi-size "$out/size_probe_with.elf" | tail -1)
    read -r to do bo _ < <(arm-none-eabi-size "$out/size_probe_without.elf" | tail -1)
    timeout 60 qemu-system-arm -cpu cortex-m4 -machine netduinoplus2 -nographic \
      -semihosting-config enable=on,target=native -kernel "$out/size_probe_with.elf"
    echo "c-abi: soleguard adds $(( (tw + dw) - (to + do) )) bytes of flash (text+data) and $(( (dw + bw) - (do + bo) )) bytes of RAM (one monitor)"
    timeout 60 qemu-system-arm -cpu cortex-m4 -machine netduinoplus2 -nographic \
      -semihosting-config enable=on,target=native -kernel "$out/monitor_test.elf"
    ;;
  *)
    echo "usage: $0 host|arm" >&2
    exit 2
    ;;
esac

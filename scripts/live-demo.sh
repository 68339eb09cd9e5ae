#!/usr/bin/env bash
# Watch a foot live without hardware: the emulated STM32F405 (QEMU netduinoplus2) replays a
# bundled trace through the monitor at the trace's sample rate and writes a status frame per
# sample on its UART (USART1, reached over TCP); soleguard-live reads it and serves it to
# Foxglove on ws://127.0.0.1:8765 (open the layout tools/live/foxglove-layout.json). The trace
# loops until Ctrl-C.
#
#   scripts/live-demo.sh [TRACE]          live, until Ctrl-C (default walk-shoe-spin-mu030)
#   scripts/live-demo.sh --check [TRACE]  bounded, for CI: one pass with a board reset (QEMU
#                                         system_reset) 1.5 s in; fails unless soleguard-live
#                                         saw the reset, lost nothing and decoded every frame of
#                                         the pass after it
# Environment: SOLEGUARD_UART_PORT (TCP port of the board's UART; default: a free one),
# SOLEGUARD_WS (WebSocket address, default 127.0.0.1:8765; the check uses a free port).
set -euo pipefail
cd "$(dirname "$0")/.."

check=0
trace=walk-shoe-spin-mu030
for a in "$@"; do
  case "$a" in
    --check) check=1 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    -*) echo "live-demo.sh: unknown option $a" >&2; exit 2 ;;
    *) trace="$a" ;;
  esac
done
mounting="traces/$trace.mounting.toml"
[ -f "$mounting" ] || { echo "live-demo.sh: no trace $trace (traces/*.csv)" >&2; exit 2; }
sole=$(sed -n 's/^sole = "\(.*\)"$/\1/p' "$mounting")

bash scripts/setup.sh qemu defmt
(cd boards/qemu-f405 && cargo build --locked --release -q)
fw_target=$(cd boards/qemu-f405 && cargo metadata --locked --format-version 1 --no-deps \
  | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
elf="$fw_target/thumbv7em-none-eabihf/release/soleguard-qemu-f405"
cargo build --locked --release -q -p soleguard-live
live_target=$(cargo metadata --locked --format-version 1 --no-deps \
  | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
live="$live_target/release/soleguard-live"

# A free TCP port: the kernel's choice through python3, else a random one nothing answers on.
free_port() {
  if command -v python3 >/dev/null; then
    python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'
    return
  fi
  local p
  while :; do
    p=$((20000 + RANDOM % 40000))
    (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null || { echo "$p"; return; }
  done
}
uart_port="${SOLEGUARD_UART_PORT:-$(free_port)}"
work="$(mktemp -d)"
qemu_pid=""
cleanup() {
  [ -n "$qemu_pid" ] && kill "$qemu_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

loops=0
monitor=(-monitor none)
if [ "$check" = 1 ]; then
  loops=1
  mon_port=$(free_port)
  monitor=(-monitor "tcp:127.0.0.1:$mon_port,server=on,wait=off")
fi
# wait=on: the board starts when soleguard-live has connected, so no frame is written into the
# void; nodelay: each frame leaves at once, as on a UART (no Nagle). No -icount: SysTick follows
# the host clock and paces the stream in real time.
timeout "$([ "$check" = 1 ] && echo 60 || echo 1d)" qemu-system-arm -cpu cortex-m4 \
  -machine netduinoplus2 -display none "${monitor[@]}" \
  -semihosting-config "enable=on,target=native,arg=soleguard,arg=stream,arg=$trace,arg=$loops" \
  -serial "tcp:127.0.0.1:$uart_port,server=on,wait=on,nodelay=on" -kernel "$elf" </dev/null \
  > >(defmt-print -e "$elf" > "$work/board.log" 2>&1) &
qemu_pid=$!

if [ "$check" = 0 ]; then
  ws="${SOLEGUARD_WS:-127.0.0.1:8765}"
  echo "live-demo: board streaming $trace on tcp 127.0.0.1:$uart_port; in Foxglove: Open" \
       "connection, Foxglove WebSocket, ws://$ws, then import the layout" \
       "tools/live/foxglove-layout.json. Ctrl-C ends." >&2
  "$live" --tcp "127.0.0.1:$uart_port" --ws "$ws" --sole "$sole" --rate 1000 --retry-ms 100 \
    || true
  exit 0
fi

# The check: soleguard-live until the board's connection ends (QEMU exits after its pass).
start=$(date +%s%N)
"$live" --tcp "127.0.0.1:$uart_port" --ws 127.0.0.1:0 --sole "$sole" --rate 1000 \
  --retry-ms 50 --exit-on-eof --out-mcap "$work/live.mcap" > "$work/summary.json" 2> "$work/live.log" &
live_pid=$!
# The reset, 1.5 s into the stream.
( sleep 1.5; exec 3<>"/dev/tcp/127.0.0.1/$mon_port" && echo system_reset >&3 && sleep 0.2 ) \
  2>/dev/null || echo "live-demo: could not reach the QEMU monitor for the reset" >&2
set +e
wait "$live_pid"; live_status=$?
wait "$qemu_pid"; qemu_status=$?
set -e
qemu_pid=""
ms=$(( ($(date +%s%N) - start) / 1000000 ))
cat "$work/board.log" >&2
cat "$work/live.log" >&2
summary=$(cat "$work/summary.json")
echo "live-demo: soleguard-live summary: $summary" >&2
[ "$live_status" = 0 ] || { echo "live-demo: soleguard-live failed ($live_status)" >&2; exit 1; }
[ "$qemu_status" = 0 ] || { echo "live-demo: the board failed ($qemu_status)" >&2; exit 1; }
field() { sed -n "s/.*\"$1\":\([0-9.]*\).*/\1/p" <<<"$summary"; }
samples=$(sed -n 's/.*stream: [^,]*, \([0-9]*\) samples.*/\1/p' "$work/board.log" | tail -1)
sent=$(sed -n 's/.*stream: \([0-9]*\) status frames sent.*/\1/p' "$work/board.log" | tail -1)
fail=""
[ -n "$samples" ] && [ "$sent" = "$samples" ] || fail="$fail board sent ${sent:-?} of ${samples:-?} frames;"
# Frames of the interrupted pass plus the whole pass after the reset.
[ "$(field frames)" -ge "${samples:-1}" ] || fail="$fail frames $(field frames) < $samples;"
for f in crc_errors dropped out_of_order; do
  [ "$(field "$f")" = 0 ] || fail="$fail $f $(field "$f");"
done
[ "$(field truncated)" -le 1 ] || fail="$fail truncated $(field truncated) (at most the frame the reset cut);"
[ "$(field resets)" = 1 ] || fail="$fail resets $(field resets) (expected the one system_reset);"
grep -q "reset: sample time went back" "$work/live.log" || fail="$fail no reset link event;"
[ -s "$work/live.mcap" ] || fail="$fail no MCAP recording;"
if [ -n "$fail" ]; then
  echo "live-demo: FAILED:$fail" >&2
  exit 1
fi
echo "live-demo: ok: $trace streamed by the emulated board, reset survived, $(field frames) frames, no loss ($ms ms)" >&2

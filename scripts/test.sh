#!/usr/bin/env bash
# The whole test suite: library and host tests, firmware builds for every board, C-ABI tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh host arm qemu

echo "== host: library, exact model, tables, monitor, tools" >&2
cargo test --workspace --release

echo "== library builds for the MCU (no std leak), with and without defmt" >&2
cargo build -p soleguard --release --target thumbv7em-none-eabihf
cargo build -p soleguard --release --target thumbv7em-none-eabihf --features defmt

echo "== firmware builds for every board" >&2
for b in boards/*/; do
  [ -f "$b/Cargo.toml" ] && (cd "$b" && cargo build --release)
done

echo "== C ABI: the C test program against the static library, on the host and under QEMU" >&2
bash ffi/tests/c/run.sh host
bash ffi/tests/c/run.sh arm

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

echo "== ADS131M06 driver: mock-bus framing tests on the host, build for the MCU" >&2
(cd boards/ads131m06 && cargo test --release && cargo build --release --target thumbv7em-none-eabihf)

echo "== ankle board firmware (STM32F405RG) flash/RAM size" >&2
arm-none-eabi-size boards/ankle-f405/target/thumbv7em-none-eabihf/release/ankle-f405

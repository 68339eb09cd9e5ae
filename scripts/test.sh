#!/usr/bin/env bash
# The whole test suite: library and host tests, firmware builds for every board, C-ABI tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh host arm qemu

# The committed, certified tables (tables/generated/, tables/REPORT.md) are what the generator
# makes from the specs now: one fresh build of every table (~2 min), compared byte for byte.
# On failure: `SOLEGUARD_BLESS_TABLES=1 cargo build -p soleguard --release` and commit.
echo "== tables: the committed certified tables are current" >&2
SOLEGUARD_REGENERATE_TABLES=1 cargo build --locked -p soleguard --release

echo "== host: library, exact model, tables, monitor, tools" >&2
cargo test --locked --workspace --release

echo "== library builds for the MCU (no std leak), with and without defmt" >&2
cargo build --locked -p soleguard --release --target thumbv7em-none-eabihf
cargo build --locked -p soleguard --release --target thumbv7em-none-eabihf --features defmt

echo "== firmware builds for every board" >&2
for b in boards/*/; do
  [ -f "$b/Cargo.toml" ] && (cd "$b" && cargo build --locked --release)
done

# boards/panic-check linking (above) proves the monitor's update path has no panic;
# the check can fail: a deliberate out-of-bounds index must break the link.
if out=$(cd boards/panic-check && cargo build --locked --release --features self-test 2>&1); then
  echo "panic-check: the self-test linked, so the check proves nothing" >&2
  exit 1
elif grep -q soleguard_panic_path_survived <<<"$out"; then
  echo "panic-check: the self-test correctly failed to link" >&2
else
  echo "$out" >&2
  echo "panic-check: the self-test failed for another reason" >&2
  exit 1
fi

echo "== C ABI: the C test program against the static library, on the host and under QEMU" >&2
bash ffi/tests/c/run.sh host
bash ffi/tests/c/run.sh arm

echo "== ADS131M06 driver: mock-bus framing tests on the host, build for the MCU" >&2
(cd boards/ads131m06 && cargo test --locked --release && cargo build --locked --release --target thumbv7em-none-eabihf)

echo "== ankle board firmware (STM32F405RG) flash/RAM size" >&2
ankle_target=$(cd boards/ankle-f405 && cargo metadata --locked --format-version 1 --no-deps \
  | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
arm-none-eabi-size "$ankle_target/thumbv7em-none-eabihf/release/ankle-f405"

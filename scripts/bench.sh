#!/usr/bin/env bash
# The benchmark on the emulated STM32F405 (QEMU netduinoplus2): installs what is missing
# (qemu-system-arm, defmt-print, binutils-arm-none-eabi for the cycle estimate), builds the
# firmware and runs it in benchmark mode: every trace replayed and checked against the exact
# model as in the demo, then instructions per sample and per contact sample (each sample timed
# alone), the contact wrench cone and ellipsoid baselines, the exact model, flash, RAM, stack,
# and the cycle estimate of the worst contact sample per sole shape.
# Exit status: the firmware's (0 = the replay matched the expected events).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh qemu defmt arm
cd boards/qemu-f405
exec cargo run --locked --release -- bench

#!/usr/bin/env bash
# The README's main command: installs what is missing (qemu-system-arm, defmt-print), builds the
# firmware and replays the bundled traces through the monitor on an emulated STM32F405 (QEMU
# netduinoplus2), printing each trace's state transitions and a summary line. The instruction
# counts: scripts/bench.sh.
# Exit status: the firmware's (0 = the run matched the expected events).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh qemu defmt
cd boards/qemu-f405
exec cargo run --locked --release

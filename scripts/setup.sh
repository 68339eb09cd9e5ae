#!/usr/bin/env bash
# Installs what soleguard's commands need on a fresh Debian machine, or says exactly what is missing.
# Usage: scripts/setup.sh [host|arm|qemu|defmt]...   (no argument: everything)
set -euo pipefail
cd "$(dirname "$0")/.."

want=("$@")
[ ${#want[@]} -eq 0 ] && want=(host arm qemu defmt)

need_apt=()
for w in "${want[@]}"; do
  case "$w" in
    host) [ -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ] || need_apt+=(fonts-dejavu-core) ;;  # plot labels
    arm) command -v arm-none-eabi-gcc >/dev/null || need_apt+=(gcc-arm-none-eabi binutils-arm-none-eabi libnewlib-arm-none-eabi) ;;
    qemu) command -v qemu-system-arm >/dev/null || need_apt+=(qemu-system-arm) ;;
    defmt) ;;
    *) echo "setup.sh: unknown component '$w'" >&2; exit 2 ;;
  esac
done

if [ ${#need_apt[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${need_apt[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  if ! { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need_apt[@]}" >/dev/null; }; then
    echo "setup: could not install ${need_apt[*]}; install them with: apt-get install ${need_apt[*]}" >&2
    exit 1
  fi
fi

# The pinned toolchain (rust-toolchain.toml) brings the thumbv7em-none-eabihf target; make sure.
if ! rustup target list --installed 2>/dev/null | grep -q thumbv7em-none-eabihf; then
  rustup target add thumbv7em-none-eabihf
fi

for w in "${want[@]}"; do
  if [ "$w" = defmt ]; then
    # Pinned to the defmt 1.x in use by the boards.
    DEFMT_PRINT_VERSION=1.2.0
    if ! command -v defmt-print >/dev/null || ! defmt-print --version 2>/dev/null | grep -q "$DEFMT_PRINT_VERSION"; then
      echo "setup: installing defmt-print $DEFMT_PRINT_VERSION (takes a few minutes once)" >&2
      cargo install --locked defmt-print --version "$DEFMT_PRINT_VERSION" >&2
    fi
  fi
done

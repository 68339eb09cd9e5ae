#!/bin/bash
# Wall time, CPU and peak RSS of soleguard-replay for 1e5, 1e6 and 1e7 samples, with the tables
# alone (--no-exact) and with the exact comparison: traces/walk-rect.csv (5 s, four steps)
# repeated with continuing time. Usage: bash scripts/bench-replay.sh [DIR] (data and results in
# DIR, default a fresh temporary folder; the 1e7 file is 517 MB).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-$(mktemp -d)}
mkdir -p "$out"
cargo build --release -q -p soleguard-host-tests --bin soleguard-replay
bin=${CARGO_TARGET_DIR:-target}/release/soleguard-replay
for n in 1e5 1e6 1e7; do
  python3 - "$n" "$out/bench-$n.csv" <<'PY'
import sys
n, path = int(float(sys.argv[1])), sys.argv[2]
rows = [l.split(',', 1)[1] for l in open('traces/walk-rect.csv').read().split('\n')[1:] if l]
with open(path, 'w') as f:
    f.write('t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n')
    for i in range(n):
        f.write(f'{i / 1000:.3f},{rows[i % len(rows)]}\n')
PY
  cp traces/walk-rect.mounting.toml "$out/bench-$n.mounting.toml"
  for mode in --no-exact ""; do
    tag=$n${mode:-exact}
    /usr/bin/time -v "$bin" "$out/bench-$n.csv" --sole rect:0.104x0.0708 --mu 0.6 --json $mode \
      > "$out/$tag.json" 2> "$out/$tag.time"
    echo "$n ${mode:-with-exact} load $(cut -d' ' -f1 /proc/loadavg):" \
      "$(grep -E 'User time|System time|Elapsed|Maximum resident' "$out/$tag.time" | sed 's/.*: //' | tr '\n' ' ')"
  done
done

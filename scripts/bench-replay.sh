#!/bin/bash
# Wall time, CPU, samples per second (of wall and of CPU time) and peak RSS of soleguard-replay
# for 1e5, 1e6 and 1e7 samples, with the tables alone (--no-exact) and with the exact comparison
# (the exact model's u only where it can change the summary, as without per-sample outputs):
# traces/walk-rect.csv (5 s, four steps) repeated with continuing time. The load average is
# printed beside each run: on a machine shared with other builds the wall time is the CPU time
# spread over the cores left, so samples per CPU second is the figure that compares.
# Usage: bash scripts/bench-replay.sh [DIR] [COUNTS] (data and results in DIR, default a fresh
# temporary folder; COUNTS default "1e5 1e6 1e7"; the 1e7 file is 517 MB).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-$(mktemp -d)}
mkdir -p "$out"
cargo build --locked --release -q -p soleguard-host-tests --bin soleguard-replay
bin=${CARGO_TARGET_DIR:-target}/release/soleguard-replay
for n in ${2:-1e5 1e6 1e7}; do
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
    python3 - "$n" "${mode:-with-exact}" "$(cut -d' ' -f1 /proc/loadavg)" "$out/$tag.time" <<'PY'
import sys
n, mode, load, path = float(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]
t = {}
for line in open(path):
    k, _, v = line.strip().rpartition(': ')
    t[k] = v
wall = t['Elapsed (wall clock) time (h:mm:ss or m:ss)'].split(':')
wall = sum(float(x) * 60 ** i for i, x in enumerate(reversed(wall)))
cpu = float(t['User time (seconds)']) + float(t['System time (seconds)'])
rss = int(t['Maximum resident set size (kbytes)']) / 1024
print(f'{n:.0e} {mode:10} load {load}: wall {wall:.2f} s, CPU {cpu:.2f} s, '
      f'{n / wall / 1e3:.0f} k samples/s wall, {n / cpu / 1e3:.0f} k samples/CPU-s, '
      f'peak RSS {rss:.1f} MB')
PY
  done
done

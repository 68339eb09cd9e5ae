"""What one probed sample executed (host helper of cycles.sh and parts.sh, python3).

The firmware in probe mode (src/probe.rs) runs the probed update between two calls of
`probe_marker`; QEMU logged every executed translation block (`-d in_asm,exec,nochain`).
"""
import re
import subprocess
import sys


def read(tool, dis_path, log_path):
    """`(insns, funcs, blocks, window, executed)` of an objdump disassembly and a QEMU log:
    `insns` address -> (mnemonic, operands), `funcs` the sorted function symbols (address,
    name), `blocks` block pc -> its instruction addresses, `window` the block pcs executed
    between the last two marker calls, `executed` their instruction addresses in order.
    Exits with `tool`'s name on a log without the markers."""
    insns, funcs = {}, []
    for line in open(dis_path):
        if m := re.match(r"^([0-9a-f]{8}) <(.*)>:$", line):
            funcs.append((int(m.group(1), 16), m.group(2)))
        elif m := re.match(r"^\s*([0-9a-f]+):\t(\S+)\s*(.*)$", line):
            insns[int(m.group(1), 16)] = (m.group(2), m.group(3))
    marker = [a for a, n in funcs if n.endswith("probe_marker")]
    if len(marker) != 1:
        sys.exit(f"{tool}: expected one probe_marker symbol, found {len(marker)}")
    funcs.sort()
    mstart = marker[0]
    mend = next(a for a, _ in funcs if a > mstart)
    # Translation blocks (pc -> instruction addresses) and the executed sequence.
    blocks, seq, cur = {}, [], None
    addr = re.compile(r"^0x([0-9a-f]{8}):")
    for line in open(log_path):
        if line.startswith("IN:"):
            cur = []
        elif (m := addr.match(line)) and cur is not None:
            cur.append(int(m.group(1), 16))
        elif line.startswith("Trace"):
            if cur:
                blocks[cur[0]], cur = cur, None
            seq.append(int(line.split("[")[1].split("/")[1], 16))
    # The two marker calls: the last two runs of consecutive marker blocks.
    runs = []
    for i in (i for i, pc in enumerate(seq) if mstart <= pc < mend):
        if runs and runs[-1][1] == i - 1:
            runs[-1][1] = i
        else:
            runs.append([i, i])
    if len(runs) < 2:
        sys.exit(f"{tool}: the probe markers were not executed")
    window = seq[runs[-2][1] + 1 : runs[-1][0]]
    executed = [a for pc in window for a in blocks.get(pc, [])]
    if not executed:
        sys.exit(f"{tool}: no instructions between the probe markers")
    return insns, funcs, blocks, window, executed


def inline_chains(elf, addresses):
    """Address -> the function names of its inline chain, innermost first
    (`arm-none-eabi-addr2line -i`), without the `::h…` hash suffixes."""
    out = subprocess.run(["arm-none-eabi-addr2line", "-a", "-i", "-f", "-C", "-e", elf],
                         input="\n".join(f"0x{a:x}" for a in sorted(set(addresses))),
                         capture_output=True, text=True).stdout.split("\n")
    chains, a, i = {}, None, 0
    while i < len(out):
        if out[i].startswith("0x"):
            a = int(out[i], 16)
            chains[a] = []
            i += 1
        elif a is not None and i + 1 < len(out):
            chains[a].append(re.sub(r"::h[0-9a-f]{16}$", "", out[i]))
            i += 2
        else:
            i += 1
    return chains

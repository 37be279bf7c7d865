"""Two builds of `examples/large_pipeline` side by side on one dump: each stage's CPU and wall
time and the peak memory, the two binaries run in turns REPS times (default 3), medians, with
the load average before and after (the machine is shared: CPU times are the steadier figure).

    cargo build --release --example large_pipeline && cp target/release/examples/large_pipeline /tmp/lp-after
    python3 benches/peers/side.py /tmp/lp-before /tmp/lp-after DUMP [REPS]
"""
import subprocess, statistics, sys, re
bins = {"before": sys.argv[1], "after": sys.argv[2]}
dump = sys.argv[3]; reps = int(sys.argv[4]) if len(sys.argv) > 4 else 3
rows = {k: {} for k in bins}; peak = {k: [] for k in bins}
load = [open('/proc/loadavg').read().split()[0]]
for r in range(reps):
    for k, b in bins.items():
        out = subprocess.run([b, dump], capture_output=True, text=True).stdout
        for line in out.splitlines():
            m = re.match(r"(\w+)\s+([\d.]+) s\s+cpu\s+([\d.]+) s\s+peak RSS\s+([\d.]+) MB \(\s*(\d+) B", line)
            if m:
                rows[k].setdefault(m.group(1), []).append((float(m.group(3)), float(m.group(2))))
                last = int(m.group(5))
        peak[k].append(last)
load.append(open('/proc/loadavg').read().split()[0])
print(f"load average {load[0]} before, {load[1]} after the runs; {reps} runs of each in turns")
print(f"{'stage':14s} {'CPU before':>10s} {'CPU after':>10s} {'ratio':>6s} {'wall before':>11s} {'wall after':>10s}")
for st in rows["before"]:
    cb = statistics.median(c for c, w in rows["before"][st]); ca = statistics.median(c for c, w in rows["after"][st])
    wb = statistics.median(w for c, w in rows["before"][st]); wa = statistics.median(w for c, w in rows["after"][st])
    print(f"{st:14s} {cb:10.2f} {ca:10.2f} {cb/ca if ca else float('nan'):6.2f} {wb:11.3f} {wa:10.3f}")
tb = [sum(c for c, w in v) for v in zip(*rows['before'].values())]
ta = [sum(c for c, w in v) for v in zip(*rows['after'].values())]
print(f"{'sum of stages':14s} {statistics.median(tb):10.2f} {statistics.median(ta):10.2f}")
print("peak B/particle before", peak["before"], "after", peak["after"])

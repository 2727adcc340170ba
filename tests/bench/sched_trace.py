#!/usr/bin/env python3
"""Why a real-time loop thread was late, from the kernel's scheduler trace.

Reads an ftrace text dump of sched_switch and sched_waking events recorded with the record-tgid
option (monitor_bench.sh MONITOR_BENCH_TRACE=1 records one per run) and, for each loop thread
named by its process id (the loop runs on the process's main thread), prints one JSON line:
  waits_on_own_threads  times the loop thread slept until another thread of its own process woke
                        it (a mutex or condition that thread held: Fast DDS's event,
                        flow-controller or receive threads), with the total and p99 in us, and
                        the thread ids that woke it most
  timer_wake_jitter_us  |period - 1 ms| between the timer wake-ups that end its sleeps, of ticks
                        that ended within their period, p50 / p99: late when the timer interrupt
                        itself came late to its CPU
  late_timer_cpu_tasks  what ran on the CPU at the timer wake-ups more than 300 us late
  wakeup_latency_us     from being woken to running, p50 / p99
Usage: sched_trace.py TRACE_TXT PID [PID ...]
"""
import collections
import json
import re
import sys

LINE = re.compile(r"^\s*(.+?)-(\d+)\s+\(\s*(\d+|-+)\)\s+\[(\d+)\]\s+(\S+)\s+([\d.]+): (\w+): (.*)$")
FIELD = re.compile(r"(\w+)=(\S+)")


def pct(values, q):
    if not values:
        return None
    v = sorted(values)
    return round(v[min(len(v) - 1, int(q * (len(v) - 1)))], 1)


def analyse(path, pids):
    s = {p: {"out": None, "woken": None, "waits": [], "timer": [], "late": collections.Counter(),
             "latency": []} for p in pids}
    for line in open(path, errors="replace"):
        m = LINE.match(line)
        if not m:
            continue
        comm, tid, tgid, _cpu, flags, ts, event, rest = m.groups()
        ts = float(ts)
        f = dict(FIELD.findall(rest))
        if event == "sched_switch":
            prev, nxt = int(f.get("prev_pid", -1)), int(f.get("next_pid", -1))
            if prev in s:
                s[prev]["out"] = ts
            if nxt in s and s[nxt]["woken"] is not None:
                s[nxt]["latency"].append((ts - s[nxt]["woken"]) * 1e6)
                s[nxt]["woken"] = None
        elif event == "sched_waking":
            target = int(f.get("pid", -1))
            if target not in s:
                continue
            t = s[target]
            t["woken"] = ts
            in_irq = any(c in flags for c in "hsH")  # a timer (or other interrupt) woke it
            if in_irq:
                # (when its sleep began: a tick that overran its period slept for a later one)
                t["timer"].append((ts, comm, t["out"]))
            elif tgid.isdigit() and int(tgid) == target and int(tid) != target and t["out"] is not None:
                t["waits"].append(((ts - t["out"]) * 1e6, int(tid)))
            t["out"] = None
    out = {}
    for p, t in s.items():
        # consecutive timer wake-ups of ticks that ended within their period (the sleep between
        # them began less than 1 ms after the first)
        periods = [((b[0] - a[0]) * 1e6, b[1]) for a, b in zip(t["timer"], t["timer"][1:])
                   if b[2] is not None and b[2] - a[0] < 0.001]
        jitter = [abs(d - 1000.0) for d, _ in periods]
        late = collections.Counter(c for d, c in periods if d - 1000.0 > 300.0)
        waits = [w for w, _ in t["waits"]]
        out[p] = {
            "waits_on_own_threads": {
                "count": len(waits), "total_ms": round(sum(waits) / 1000.0, 1),
                "over_200us": sum(1 for w in waits if w > 200.0), "p99_us": pct(waits, 0.99),
                "by_thread": collections.Counter(tid for _, tid in t["waits"]).most_common(3)},
            "timer_wake_jitter_us": {"p50": pct(jitter, 0.5), "p99": pct(jitter, 0.99)},
            "late_timer_cpu_tasks": late.most_common(5),
            "wakeup_latency_us": {"p50": pct(t["latency"], 0.5), "p99": pct(t["latency"], 0.99)},
        }
    return out


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    result = analyse(sys.argv[1], [int(a) for a in sys.argv[2:]])
    print(json.dumps({str(k): v for k, v in result.items()}))

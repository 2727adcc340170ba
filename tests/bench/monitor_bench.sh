#!/usr/bin/env bash
# Benchmark of what watching costs the loop: the 1 kHz real-time loop (exo_sim, exo_controller and
# exo_record, which logs both loops' timing) alone, against the same with exo_monitor attached
# with everything on (--mcap and --csv recording, the dashboard open in Debian's chromium, a
# Foxglove client subscribed to every topic); the two alternate, REPETITIONS times each, in one
# run. Prints per configuration the medians over repetitions of the simulator's and the
# controller's period jitter p99 and their overruns (deadline misses), the ratios, their work per
# tick and, of it, the time in DDS writes (publish_us: what each reader costs the loop's thread),
# and the monitor's CPU use per 1,000 samples/s it took.
# MONITOR_ATTACH picks what is attached (words of "mcap csv dashboard foxglove"; "" for the
# monitor with no client and no recording).
# MONITOR_BENCH_TRACE=1 (root, tracefs): records the kernel's scheduler events of each run and
# prints why the loop threads were late (tests/bench/sched_trace.py): how often and how long
# they waited for another thread of their own process, how late their timer wake-ups came and
# what ran on the CPU then.
# Usage: monitor_bench.sh BUILD_DIR MODELS_DIR NODE_DIR [REPETITIONS (default 3)] [SECONDS (default 10)]
# Build with the release preset for figures worth quoting (build/release).
set -euo pipefail
build=$1 models=$2 node_dir=$3
reps=${4:-3} secs=${5:-10}
tmp=$(mktemp -d)
pids=()
tracefs=
cleanup() {
  if [ -n "$tracefs" ]; then  # the tracer as it was
    echo 0 > "$tracefs/tracing_on"
    echo "$saved_events" > "$tracefs/set_event"
    echo "$saved_kb" > "$tracefs/buffer_size_kb"
    echo "$saved_tgid" > "$tracefs/options/record-tgid"
  fi
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  [ -n "${MONITOR_BENCH_KEEP:-}" ] || rm -rf "$tmp"
}
trap cleanup EXIT
scenario=$models/scenarios/quiet_standing_exo_zero_torque.yaml
export EXO_DDS_DOMAIN=$((20 + ($$ + 29) % 90))
# what is attached in the "with" runs (MONITOR_ATTACH): default everything
attach=${MONITOR_ATTACH-mcap csv dashboard foxglove}
rt=()
if chrt -f 1 true 2>/dev/null; then rt=(--rt-priority 20); fi
# MONITOR_BENCH_PIN=1: the loop (exo_sim, exo_controller) on the last CPU, everything that watches
# it (exo_record, exo_monitor, chromium, node) on the others, in both configurations: what a bench
# machine without a PREEMPT_RT kernel does. 0 (the default): no affinity set.
pin=${MONITOR_BENCH_PIN:-0}
loop_cpu=(); watch_cpu=()
if [ "$pin" = 1 ]; then
  n=$(nproc)
  [ "$n" -ge 2 ] || { echo "monitor_bench: MONITOR_BENCH_PIN=1 needs 2 CPUs or more" >&2; exit 2; }
  loop_cpu=(taskset -c $((n - 1))); watch_cpu=(taskset -c 0-$((n - 2)))
fi
command -v node > /dev/null && [ -x /usr/bin/chromium ] || { echo "monitor_bench: needs Node.js and /usr/bin/chromium (scripts/setup.sh)" >&2; exit 77; }
here=$(cd "$(dirname "$0")" && pwd)
trace=${MONITOR_BENCH_TRACE:-0}
if [ "$trace" = 1 ]; then
  for t in /sys/kernel/tracing /sys/kernel/debug/tracing; do [ -w "$t/tracing_on" ] && { tracefs=$t; break; }; done
  [ -n "$tracefs" ] || { echo "monitor_bench: MONITOR_BENCH_TRACE=1 needs a writable tracefs (root; mount -t tracefs nodev /sys/kernel/tracing)" >&2; exit 2; }
  saved_events=$(cat "$tracefs/set_event")
  saved_kb=$(sed 's/.*expanded: \([0-9]*\).*/\1/' "$tracefs/buffer_size_kb")
  saved_tgid=$(cat "$tracefs/options/record-tgid")
  echo 0 > "$tracefs/tracing_on"
  echo 100000 > "$tracefs/buffer_size_kb"   # per CPU: a 10 s run is about 40 MB of events
  echo "sched:sched_switch sched:sched_waking" > "$tracefs/set_event"
  echo 1 > "$tracefs/options/record-tgid"
fi

clk=$(getconf CLK_TCK)
cpu_s() { awk -v t="$clk" '{print ($14 + $15) / t}' "/proc/$1/stat"; }

one_run() {  # one_run DIR with|without
  local d=$1 mode=$2
  mkdir -p "$d"
  if [ "$mode" = with ]; then
    local rec_args=()
    [[ " $attach " == *" mcap "* ]] && rec_args+=(--mcap "$d/mon.mcap")
    [[ " $attach " == *" csv "* ]] && rec_args+=(--csv "$d/csv")
    # shellcheck disable=SC2086
    "${watch_cpu[@]}" "$build/bin/exo_monitor" --port 0 --foxglove-port 0 "${rec_args[@]}" ${MONITOR_ARGS:-} 2> "$d/mon.err" & mon=$!; pids+=($mon)
    for _ in $(seq 100); do grep -q "Foxglove bridge at" "$d/mon.err" && break; sleep 0.1; done
    http=$(sed -n 's|.*dashboard at http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$d/mon.err")
    fox=$(sed -n 's|.*Foxglove bridge at ws://127.0.0.1:\([0-9]*\) .*|\1|p' "$d/mon.err")
    page=; fox_client=
    echo "(no dashboard)" > "$d/page.out"; echo "(no Foxglove client)" > "$d/fox.out"
    if [[ " $attach " == *" dashboard "* ]]; then
      "${watch_cpu[@]}" node "$node_dir/attach.mjs" dashboard "http://127.0.0.1:$http/" $((secs + 4)) > "$d/page.out" 2>&1 & page=$!; pids+=($page)
    fi
    if [[ " $attach " == *" foxglove "* ]]; then
      "${watch_cpu[@]}" node "$node_dir/attach.mjs" foxglove "ws://127.0.0.1:$fox" $((secs + 3)) > "$d/fox.out" 2>&1 & fox_client=$!; pids+=($fox_client)
    fi
    sleep 3   # chromium up and drawing before the loop starts
  fi
  if [ -n "$tracefs" ]; then echo > "$tracefs/trace"; echo 1 > "$tracefs/tracing_on"; fi
  "${watch_cpu[@]}" "$build/bin/exo_record" --scenario "$scenario" --out "$d/rec" --realtime > /dev/null 2>&1 & rec=$!; pids+=($rec)
  "${loop_cpu[@]}" "$build/bin/exo_controller" --hardware dds --scenario "$scenario" --realtime --exit-with-sim "${rt[@]}" 2> "$d/ctl.err" & ctl=$!; pids+=($ctl)
  local c0=0
  [ "$mode" = with ] && c0=$(cpu_s "$mon")
  local w0; w0=$(date +%s.%N)
  local sim_args=(--scenario "$scenario" --realtime --wait-recorder --wait-controller --duration-s "$secs" "${rt[@]}")
  if [ -n "$tracefs" ]; then  # its pid for the trace
    "${loop_cpu[@]}" "$build/bin/exo_sim" "${sim_args[@]}" 2> "$d/sim.err" & sim=$!; pids+=($sim)
    wait "$sim"
    echo 0 > "$tracefs/tracing_on"
  else
    "${loop_cpu[@]}" "$build/bin/exo_sim" "${sim_args[@]}" 2> "$d/sim.err"
  fi
  wait "$ctl" || true; wait "$rec" || true
  if [ "$mode" = with ]; then
    local c1 w1; c1=$(cpu_s "$mon"); w1=$(date +%s.%N)
    echo "$c0 $c1 $w0 $w1" > "$d/cpu"
    for p in $page $fox_client; do wait "$p" || true; done   # the clients' own time is up
    kill -INT "$mon"; wait "$mon" || true
  fi
  if [ -n "$tracefs" ]; then  # after the CPU figures: reading 40 MB of trace takes seconds
    python3 "$here/sched_trace.py" "$tracefs/trace" "$sim" "$ctl" > "$d/sched.json"
    echo "{\"sim\": $sim, \"controller\": $ctl}" > "$d/pids.json"
  fi
}

for i in $(seq "$reps"); do
  one_run "$tmp/without_$i" without
  one_run "$tmp/with_$i" with
  echo "repetition $i done" >&2
done

python3 - "$tmp" "$reps" "$secs" <<'PY'
import csv, glob, os, re, statistics, sys
tmp, reps, secs = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])

def pct(rows, column, q):
    v = sorted(float(r[column]) for r in rows)
    return v[int(q * (len(v) - 1))]

def figures(d):
    out = {}
    for who in ("sim", "controller"):
        rows = [r for r in csv.DictReader(open(f"{d}/rec/timing_{who}.csv")) if r["period_us"] != "0.00"]
        out[who] = {"p99": pct(rows, "jitter_us", 0.99), "overruns": int(rows[-1]["overruns"]),
                    "missed": int(rows[-1]["inputs_missed"]),
                    "work": pct(rows, "compute_us", 0.5), "work99": pct(rows, "compute_us", 0.99),
                    "pub": pct(rows, "publish_us", 0.5), "pub99": pct(rows, "publish_us", 0.99)}
    return out

res = {m: [figures(f"{tmp}/{m}_{i}") for i in range(1, reps + 1)] for m in ("without", "with")}
print(f"monitor_bench: {reps} repetitions of {secs:.0f} s at 1 kHz, alternating; attached: {os.environ.get('MONITOR_ATTACH', 'mcap csv dashboard foxglove') or 'nothing'}; "
      f"{'loop pinned to the last CPU, watchers to the others' if os.environ.get('MONITOR_BENCH_PIN') == '1' else 'no CPU pinning'}; medians:")
med = {}
for m in ("without", "with"):
    for who in ("sim", "controller"):
        f = med[(m, who)] = {k: statistics.median(r[who][k] for r in res[m]) for k in res[m][0][who]}
        runs = ", ".join(f"{r[who]['p99']:.0f} us/{r[who]['overruns']}" for r in res[m])
        print(f"  {m:8s} monitor: {who:10s} jitter p99 {f['p99']:7.1f} us, overruns {f['overruns']:5.0f}, inputs missed {f['missed']:5.0f},"
              f" work per tick p50 {f['work']:6.1f} us p99 {f['work99']:6.1f} us, of it DDS writes p50 {f['pub']:5.1f} us p99 {f['pub99']:5.1f} us"
              f"   (runs: {runs})")
for who in ("sim", "controller"):
    a, b = med[("without", who)], med[("with", who)]
    d = {k: b[k] - a[k] for k in a}
    print(f"  {who:10s}: jitter p99 with / without {b['p99'] / a['p99']:.2f}; overruns {d['overruns']:+.0f};"
          f" work per tick p50 {d['work']:+.1f} us, p99 {d['work99']:+.1f} us;"
          f" DDS writes per tick p50 {d['pub']:+.1f} us, p99 {d['pub99']:+.1f} us")
loads = []
for i in range(1, reps + 1):
    d = f"{tmp}/with_{i}"
    c0, c1, w0, w1 = map(float, open(f"{d}/cpu").read().split())
    err = open(f"{d}/mon.err").read()
    rates = [sum(float(x) for x in re.findall(r" (\d+)/s", line)) for line in err.splitlines() if line.startswith("exo_monitor: run ") and "/s" in line]
    rate = max(rates) if rates else 6000.0
    cpu = 100.0 * (c1 - c0) / (w1 - w0)
    loads.append((cpu, rate))
    page = open(f"{d}/page.out").read().strip(); fox = open(f"{d}/fox.out").read().strip()
    print(f"  with {i}: monitor CPU {cpu:.1f} % of a core at {rate:.0f} samples/s ({cpu / rate * 1000:.2f} % per 1,000 samples/s); {page}; {fox}")
print(f"  monitor CPU per 1,000 samples/s (median): {statistics.median(c / r * 1000 for c, r in loads):.2f} % of a core")
if os.path.exists(f"{tmp}/with_1/sched.json"):
    import collections, json
    print("  scheduler trace: the loop thread's waits for its own process's other threads and its timer wake-ups' jitter (medians over runs),"
          " what ran on its CPU when a timer wake-up came over 300 us late (summed over runs)")
    for m in ("without", "with"):
        for who in ("sim", "controller"):
            rows, late = [], collections.Counter()
            for i in range(1, reps + 1):
                pid = str(json.load(open(f"{tmp}/{m}_{i}/pids.json"))[who])
                r = json.load(open(f"{tmp}/{m}_{i}/sched.json"))[pid]
                rows.append(r)
                late.update({c: n for c, n in r["late_timer_cpu_tasks"]})
            med = lambda f: statistics.median(f(r) for r in rows)
            print(f"  {m:8s} monitor: {who:10s} waits {med(lambda r: r['waits_on_own_threads']['count']):6.0f}"
                  f" ({med(lambda r: r['waits_on_own_threads']['total_ms']):7.1f} ms, {med(lambda r: r['waits_on_own_threads']['over_200us']):5.0f} over 200 us);"
                  f" timer wake jitter p99 {med(lambda r: r['timer_wake_jitter_us']['p99'] or 0):6.0f} us;"
                  f" on the CPU at timer wake-ups over 300 us late: {', '.join(f'{c} {n}' for c, n in late.most_common(4)) or 'none'}")
PY

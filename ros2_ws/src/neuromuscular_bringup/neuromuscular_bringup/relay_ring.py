"""Transport-floor benchmark: a ring of N trivial rclpy relay processes in lock-step.

Process ``i`` subscribes to ``/ring/hop_{i}`` and republishes every message unchanged on
``/ring/hop_{(i+1) % N}``. Process 0 is the driver: it publishes step k, waits until k has
come back around the ring, then publishes k+1 -- the same one-message-in-flight pattern as
the real lock-step graph, with the graph's QoS (:func:`neuromuscular_common.qos.lockstep_qos`)
and a payload of the graph's size (a Float64MultiArray of 10 doubles). What it measures is the
floor of DDS + rclpy per exchange step on this machine: no model work happens anywhere.
With N=2 it is the plain DDS round trip between two processes.

Command line::

    python -m neuromuscular_bringup.relay_ring relay --index I --count N --executor events|single
                                                     [--steps S --warmup W]   (driver: I=0)
    python -m neuromuscular_bringup.relay_ring ring --processes N --steps S --executor events
    python -m neuromuscular_bringup.relay_ring bench --processes 5 --steps 3000

The driver prints one JSON line (steps, wall seconds, steps/s, mean/p50/p99 round-trip ms)
and then sends a stop message (data[0] < 0) around the ring; every relay forwards it and
exits (or exits on SIGTERM). Readiness and every wait time out (30 s) with a clear error.

From Python, :func:`run_ring` starts the N processes (own session each, loopback discovery,
the given ROS_DOMAIN_ID), returns the driver's result as a dict and always stops the ring.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from neuromuscular_common.errors import RuntimeFailure

from .environment import stop_process_groups

TIMEOUT_S = 30.0
PAYLOAD_DOUBLES = 10
DEFAULT_WARMUP = 100
STOP_GRACE_S = 3.0


class RingError(RuntimeFailure):
    """The ring could not start or complete; the message says which process and why."""


def hop_topic(i: int) -> str:
    return f"/ring/hop_{i}"


def _machine_cpu_s() -> tuple[float, float]:
    """(busy, total) CPU seconds of the whole machine so far, from /proc/stat (Linux)."""
    try:
        with open("/proc/stat") as f:
            fields = [float(x) for x in f.readline().split()[1:]]
    except (OSError, ValueError):
        return (float("nan"), float("nan"))
    hz = os.sysconf("SC_CLK_TCK")
    total = sum(fields[:8])  # user nice system idle iowait irq softirq steal
    return ((total - fields[3] - fields[4]) / hz, total / hz)


def _percentile(sorted_values: list[float], q: float) -> float:
    """Nearest-rank percentile of an already sorted, non-empty list."""
    rank = max(1, min(len(sorted_values), int(-(-q * len(sorted_values) // 100))))
    return sorted_values[rank - 1]


# ----------------------------------------------------------------------------- the processes

def relay_main(index: int, count: int, executor_kind: str, steps: int, warmup: int,
               timeout_s: float = TIMEOUT_S) -> int:
    """One ring process (the driver when ``index == 0``); returns the exit code."""
    from neuromuscular_common.node_runtime import ensure_loopback_discovery, make_executor

    ensure_loopback_discovery()
    import rclpy
    from rclpy.duration import Duration
    from std_msgs.msg import Float64MultiArray

    from neuromuscular_common.qos import lockstep_qos

    name = f"relay_ring {index}/{count}"
    if count < 2 or not 0 <= index < count or steps < 1 or warmup < 0:
        print(f"[{name}] error: need count >= 2, 0 <= index < count, steps >= 1, warmup >= 0",
              file=sys.stderr, flush=True)
        return 2
    t_created = time.monotonic()
    rclpy.init(args=[])
    stop = {"signal": None}
    signal.signal(signal.SIGTERM, lambda signum, _frame: stop.__setitem__("signal", signum))

    node = rclpy.create_node(f"ring_relay_{index}")
    qos = lockstep_qos()
    pub = node.create_publisher(Float64MultiArray, hop_topic((index + 1) % count), qos)
    state: dict[str, Any] = {"done": False}
    driver = index == 0

    if driver:
        total = warmup + steps
        filler = [float(j) for j in range(1, PAYLOAD_DOUBLES)]
        rtts_ns: list[int] = []
        state.update(k=0, sent_ns=0, t0_ns=0, t_end_ns=0, unexpected=0, stop_sent=False,
                     stop_back=False, first_rtt_ms=None, cpu0=0.0, cpu1=0.0,
                     machine0=(0.0, 0.0), machine1=(0.0, 0.0))

        def send(k: int) -> None:
            msg = Float64MultiArray()
            msg.data = [float(k)] + filler
            state["k"] = k
            state["sent_ns"] = time.perf_counter_ns()
            if k == warmup:
                state["machine0"] = _machine_cpu_s()
                state["cpu0"] = time.process_time()
                state["t0_ns"] = time.perf_counter_ns()
                state["sent_ns"] = state["t0_ns"]
            pub.publish(msg)

        def on_return(msg: Float64MultiArray) -> None:
            now = time.perf_counter_ns()
            value = msg.data[0] if len(msg.data) else float("nan")
            if state["stop_sent"]:
                if value < 0:
                    state["stop_back"] = True
                return
            if value != state["k"]:
                state["unexpected"] += 1  # a duplicate/stale sample: not the step in flight
                return
            k = state["k"]
            if k == 0:
                state["first_rtt_ms"] = (now - state["sent_ns"]) / 1e6
            if k >= warmup:
                rtts_ns.append(now - state["sent_ns"])
            if k + 1 < total:
                send(k + 1)
            else:
                state["t_end_ns"] = now
                state["cpu1"] = time.process_time()
                state["machine1"] = _machine_cpu_s()
                state["done"] = True

        sub = node.create_subscription(Float64MultiArray, hop_topic(0), on_return, qos)
    else:
        state.update(cpu0=None, cpu1=None)

        def on_message(msg: Float64MultiArray) -> None:
            pub.publish(msg)
            value = msg.data[0] if len(msg.data) else 0.0
            if value == warmup and state["cpu0"] is None:
                state["cpu0"] = time.process_time()  # the measured window starts
            elif value < 0:
                state["cpu1"] = time.process_time()
                state["done"] = True

        sub = node.create_subscription(Float64MultiArray, hop_topic(index), on_message, qos)

    executor = make_executor(executor_kind)
    executor.add_node(node)
    code = 0
    try:
        # Readiness (ready_s counts from rclpy.init): our publisher is matched to the next
        # hop's subscriber, our subscription to the previous hop's publisher (matched counts),
        # and the graph shows that publisher (node.count_publishers).
        deadline = t_created + timeout_s
        while not (pub.get_subscription_count() >= 1 and sub.get_publisher_count() >= 1
                   and node.count_publishers(sub.topic_name) >= 1):
            if stop["signal"] is not None:
                return 130
            if time.monotonic() > deadline:
                raise RingError(
                    f"not ready after {timeout_s:.0f} s: {pub.topic_name} has "
                    f"{pub.get_subscription_count()} matched subscriber(s), {sub.topic_name} has "
                    f"{sub.get_publisher_count()} matched publisher(s) -- is every ring process "
                    "running on the same ROS_DOMAIN_ID with loopback discovery?")
            time.sleep(0.005)
        ready_s = time.monotonic() - t_created

        if driver:
            send(0)
        while rclpy.ok() and stop["signal"] is None and not state["done"]:
            executor.spin_once(timeout_sec=0.1)
            if driver and not state["done"] and \
                    time.perf_counter_ns() - state["sent_ns"] > timeout_s * 1e9:
                raise RingError(f"step {state['k']} did not come back around the {count}-process "
                                f"ring within {timeout_s:.0f} s (a relay died or never matched)")
        if stop["signal"] is not None:
            return 130

        if driver:
            # Stop the relays: the stop message travels the ring like a step.
            msg = Float64MultiArray()
            msg.data = [-1.0] + filler
            state["stop_sent"] = True
            pub.publish(msg)
            end = time.monotonic() + STOP_GRACE_S
            while not state["stop_back"] and time.monotonic() < end and stop["signal"] is None:
                executor.spin_once(timeout_sec=0.05)
            rtts = sorted(r / 1e6 for r in rtts_ns)
            wall_s = (state["t_end_ns"] - state["t0_ns"]) / 1e9
            machine_busy = state["machine1"][0] - state["machine0"][0]
            machine_total = state["machine1"][1] - state["machine0"][1]
            result = {
                "processes": count,
                "executor": executor_kind,
                "executor_class": type(executor).__name__,
                "steps": len(rtts),
                "warmup": warmup,
                "payload_doubles": PAYLOAD_DOUBLES,
                "wall_s": round(wall_s, 6),
                "steps_per_s": round(len(rtts) / wall_s, 1) if wall_s > 0 else None,
                "rtt_mean_ms": round(statistics.fmean(rtts), 4) if rtts else None,
                "rtt_p50_ms": round(_percentile(rtts, 50), 4) if rtts else None,
                "rtt_p99_ms": round(_percentile(rtts, 99), 4) if rtts else None,
                "rtt_max_ms": round(rtts[-1], 4) if rtts else None,
                "hop_mean_us": round(1000 * statistics.fmean(rtts) / count, 1) if rtts else None,
                "first_rtt_ms": round(state["first_rtt_ms"], 3)
                if state["first_rtt_ms"] is not None else None,
                "ready_s": round(ready_s, 3),
                "unexpected_samples": state["unexpected"],
                # CPU seconds in the measured window: this process, and the whole machine
                # (run_ring adds the relays' own, so the rest is other load on the machine).
                "driver_cpu_s": round(state["cpu1"] - state["cpu0"], 4),
                "machine_busy_cpu_s": round(machine_busy, 3),
                "machine_cpu_capacity_s": round(machine_total, 3),
                "ring_stopped": state["stop_back"],
                "fastdds_builtin_transports": os.environ.get("FASTDDS_BUILTIN_TRANSPORTS",
                                                             "default"),
                "rmw": os.environ.get("RMW_IMPLEMENTATION", "default"),
            }
            print(json.dumps(result), flush=True)
        else:
            pub.wait_for_all_acked(Duration(seconds=2))  # let the stop message reach the next hop
            if state["cpu0"] is not None and state["cpu1"] is not None:
                cpu_s = round(state["cpu1"] - state["cpu0"], 4)
                print(json.dumps({"index": index, "cpu_s": cpu_s}), flush=True)
    except RingError as exc:
        print(f"[{name}] error: {exc}", file=sys.stderr, flush=True)
        code = 1
    except KeyboardInterrupt:
        code = 130
    finally:
        try:
            executor.shutdown()
        except Exception:  # noqa: BLE001 - best effort on the way out
            pass
        node.destroy_node()
        rclpy.try_shutdown()
    return code


# ----------------------------------------------------------------------------- the launcher

def ring_environment(domain_id: int, extra_env: dict[str, str] | None = None) -> dict[str, str]:
    """The environment for every ring process: loopback discovery, ``domain_id``, and the
    workspace packages importable.

    Uses :func:`neuromuscular_bringup.environment.ros_environment` when ``ros2_ws/install``
    exists, and always puts the source folders ``ros2_ws/src/<pkg>`` first on PYTHONPATH:
    the install holds copies, which may predate this module, and the ring must run the same
    code as the caller."""
    src = Path(__file__).resolve().parents[2]
    env: dict[str, str]
    if (src.parent / "install").is_dir():
        from neuromuscular_bringup.environment import ros_environment

        env = ros_environment(domain_id)
    else:
        env = dict(os.environ)
    paths = [str(p) for p in sorted(src.iterdir()) if (p / "package.xml").exists()]
    env["PYTHONPATH"] = os.pathsep.join(
        paths + [x for x in env.get("PYTHONPATH", "").split(os.pathsep) if x and x not in paths])
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["PYTHONUNBUFFERED"] = "1"
    env.update(extra_env or {})
    return env


def _tail(path: Path, lines: int = 8) -> str:
    try:
        text = path.read_text(errors="replace").rstrip().splitlines()
    except OSError:
        return ""
    return "\n".join("    " + line for line in text[-lines:])


def run_ring(n_processes: int, steps: int, executor: str, domain_id: int, *,
             warmup: int = DEFAULT_WARMUP, extra_env: dict[str, str] | None = None,
             timeout_s: float | None = None) -> dict:
    """Run one ring of ``n_processes`` processes for ``steps`` measured steps (after
    ``warmup`` unmeasured ones) and return the driver's result dict.

    ``extra_env`` is added to every process's environment (e.g.
    ``{"FASTDDS_BUILTIN_TRANSPORTS": "UDPv4"}``). ``timeout_s`` bounds the whole run (default:
    start-up + 30 s + 20 ms per step); on a failure :class:`RingError` names the process and
    shows its last log lines. The processes are always stopped before this returns.
    """
    if n_processes < 2:
        raise ValueError("a ring needs at least 2 processes")
    if steps < 1 or warmup < 0:
        raise ValueError("need steps >= 1 and warmup >= 0")
    if executor not in ("events", "single"):
        raise ValueError(f"executor must be 'events' or 'single', not {executor!r}")
    env = ring_environment(domain_id, extra_env)
    budget = timeout_s if timeout_s is not None else 2 * TIMEOUT_S + 0.02 * (steps + warmup)
    procs: list[subprocess.Popen] = []
    logs: list[tuple[Path, Path]] = []
    with tempfile.TemporaryDirectory(prefix="relay_ring_") as tmp:
        try:
            # Relays first, the driver last: it only starts stepping once it is matched anyway.
            for index in list(range(1, n_processes)) + [0]:
                out, err = Path(tmp) / f"{index}.out", Path(tmp) / f"{index}.err"
                cmd = [sys.executable, "-m", "neuromuscular_bringup.relay_ring", "relay",
                       "--index", str(index), "--count", str(n_processes), "--executor", executor,
                       "--steps", str(steps), "--warmup", str(warmup)]
                with open(out, "wb") as fo, open(err, "wb") as fe:
                    procs.append(subprocess.Popen(cmd, env=env, stdout=fo, stderr=fe,
                                                  stdin=subprocess.DEVNULL, start_new_session=True))
                logs.append((out, err))
            driver, (driver_out, driver_err) = procs[-1], logs[-1]
            try:
                code = driver.wait(timeout=budget)
            except subprocess.TimeoutExpired:
                raise RingError(f"the {n_processes}-process ring did not finish within "
                                f"{budget:.0f} s; driver log:\n{_tail(driver_err)}") from None
            if code != 0:
                dead = [f"  relay {i + 1} exited with {p.returncode}:\n{_tail(logs[i][1])}"
                        for i, p in enumerate(procs[:-1]) if p.poll() is not None and p.returncode]
                raise RingError(f"the ring driver exited with code {code}:\n{_tail(driver_err)}"
                                + ("\n" + "\n".join(dead) if dead else ""))
            lines = [ln for ln in driver_out.read_text(errors="replace").splitlines()
                     if ln.startswith("{")]
            if not lines:
                raise RingError(f"the ring driver printed no result:\n{_tail(driver_err)}")
            result = json.loads(lines[-1])
            # The relays exit by themselves on the stop message; give them a moment.
            end = time.monotonic() + STOP_GRACE_S
            for proc in procs[:-1]:
                try:
                    proc.wait(timeout=max(0.0, end - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass
            result["relay_exit_codes"] = [p.poll() for p in procs[:-1]]
            relay_cpu = []
            for out, _err in logs[:-1]:
                for line in out.read_text(errors="replace").splitlines():
                    if line.startswith("{") and '"cpu_s"' in line:
                        relay_cpu.append(json.loads(line)["cpu_s"])
            if len(relay_cpu) == n_processes - 1:
                ring_cpu = result["driver_cpu_s"] + sum(relay_cpu)
                result["ring_cpu_s"] = round(ring_cpu, 3)
                # CPU the rest of the machine used meanwhile: > ~0.1 x wall means the numbers
                # were taken on a busy machine.
                result["other_cpu_s"] = round(result["machine_busy_cpu_s"] - ring_cpu, 3)
            result["extra_env"] = dict(extra_env or {})
            return result
        finally:
            stop_process_groups([(p, signal.SIGTERM) for p in procs], 3.0)


# ----------------------------------------------------------------------------- the benchmark

def bench(processes: int, steps: int, domain_id: int, *, warmup: int = DEFAULT_WARMUP,
          repeat: int = 1, compare_transports: bool = False,
          extra_env: dict[str, str] | None = None) -> list[dict]:
    """The benchmark table: events and single executors, N=2 (the DDS round trip) and
    N=``processes``; with ``compare_transports`` also N=``processes`` events over UDPv4 only
    (FASTDDS_BUILTIN_TRANSPORTS=UDPv4, no shared memory). Each row is the run with the median
    steps/s of ``repeat`` runs, plus ``steps_per_s_all``."""
    configs = [(kind, n, dict(extra_env or {})) for kind in ("events", "single")
               for n in sorted({2, processes})]
    if compare_transports:
        configs.append(("events", processes,
                        dict(extra_env or {}, FASTDDS_BUILTIN_TRANSPORTS="UDPv4")))
    rows = []
    for kind, n, env in configs:
        runs = [run_ring(n, steps, kind, domain_id, warmup=warmup, extra_env=env)
                for _ in range(repeat)]
        runs.sort(key=lambda r: r["steps_per_s"])
        row = dict(runs[len(runs) // 2])
        row["steps_per_s_all"] = [r["steps_per_s"] for r in runs]
        rows.append(row)
    return rows


def format_table(rows: list[dict]) -> str:
    head = (f"{'what':<22} {'exec':<7} {'N':>2} {'transport':<9} {'steps':>6} {'steps/s':>8} "
            f"{'mean ms':>8} {'p50 ms':>7} {'p99 ms':>7} {'max ms':>7} {'hop us':>7} {'ring%':>6} "
            f"{'other%':>6}  all steps/s")
    out = [head, "-" * len(head)]
    for r in rows:
        what = "DDS round-trip" if r["processes"] == 2 else f"{r['processes']}-process ring"
        transport = r.get("extra_env", {}).get("FASTDDS_BUILTIN_TRANSPORTS",
                                               r.get("fastdds_builtin_transports", "default"))
        ring_pct = 100 * r.get("ring_cpu_s", float("nan")) / r["wall_s"]
        other_pct = 100 * r.get("other_cpu_s", float("nan")) / r["wall_s"]
        out.append(f"{what:<22} {r['executor']:<7} {r['processes']:>2} {transport:<9} "
                   f"{r['steps']:>6} {r['steps_per_s']:>8.1f} {r['rtt_mean_ms']:>8.3f} "
                   f"{r['rtt_p50_ms']:>7.3f} {r['rtt_p99_ms']:>7.3f} {r['rtt_max_ms']:>7.3f} "
                   f"{r['hop_mean_us']:>7.1f} {ring_pct:>6.0f} {other_pct:>6.0f}  "
                   f"{r.get('steps_per_s_all', [r['steps_per_s']])}")
    out.append("ring% / other%: CPU used by the ring's processes / by everything else on the "
               "machine during the measured window, in % of one core (capacity "
               f"{100 * (os.cpu_count() or 1)}%).")
    return "\n".join(out)


def _env_pairs(pairs: list[str]) -> dict[str, str]:
    env = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep:
            raise SystemExit(f"--env wants KEY=VALUE, not {pair!r}")
        env[key] = value
    return env


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m neuromuscular_bringup.relay_ring",
                                     description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    relay = sub.add_parser("relay", help="one ring process (index 0 is the driver)")
    relay.add_argument("--index", type=int, required=True)
    relay.add_argument("--count", type=int, required=True)
    relay.add_argument("--executor", choices=("events", "single"), default="events")
    relay.add_argument("--steps", type=int, default=3000)
    relay.add_argument("--warmup", type=int, default=DEFAULT_WARMUP)
    relay.add_argument("--timeout", type=float, default=TIMEOUT_S)
    domain_default = int(os.environ.get("ROS_DOMAIN_ID", "80"))
    ring = sub.add_parser("ring", help="run one ring and print its JSON result")
    ring.add_argument("--processes", type=int, default=5)
    ring.add_argument("--steps", type=int, default=3000)
    ring.add_argument("--warmup", type=int, default=DEFAULT_WARMUP)
    ring.add_argument("--executor", choices=("events", "single"), default="events")
    ring.add_argument("--domain", type=int, default=domain_default)
    ring.add_argument("--env", action="append", default=[], metavar="KEY=VALUE")
    bench_p = sub.add_parser("bench", help="the table: events/single x N=2/N=processes")
    bench_p.add_argument("--processes", type=int, default=5)
    bench_p.add_argument("--steps", type=int, default=3000)
    bench_p.add_argument("--warmup", type=int, default=DEFAULT_WARMUP)
    bench_p.add_argument("--repeat", type=int, default=1)
    bench_p.add_argument("--domain", type=int, default=domain_default)
    bench_p.add_argument("--compare-transports", action="store_true",
                         help="add an N=processes events row with FASTDDS_BUILTIN_TRANSPORTS=UDPv4")
    bench_p.add_argument("--env", action="append", default=[], metavar="KEY=VALUE")
    bench_p.add_argument("--json", action="store_true", help="also print every row as JSON")
    args = parser.parse_args(argv)

    if args.command == "relay":
        return relay_main(args.index, args.count, args.executor, args.steps, args.warmup,
                          args.timeout)
    try:
        if args.command == "ring":
            print(json.dumps(run_ring(args.processes, args.steps, args.executor, args.domain,
                                      warmup=args.warmup, extra_env=_env_pairs(args.env))))
            return 0
        rows = bench(args.processes, args.steps, args.domain, warmup=args.warmup,
                     repeat=args.repeat, compare_transports=args.compare_transports,
                     extra_env=_env_pairs(args.env))
    except RingError as exc:
        print(f"relay_ring: {exc}", file=sys.stderr)
        return 1
    print(format_table(rows))
    if args.json:
        for row in rows:
            print(json.dumps(row))
    return 0


if __name__ == "__main__":
    sys.exit(main())

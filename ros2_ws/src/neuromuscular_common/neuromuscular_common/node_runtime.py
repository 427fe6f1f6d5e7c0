"""Running a graph node the same way everywhere: init, environment, executor, clean exit.

``run(factory)`` is each executable's ``main``: it refuses to start without
``ROS_AUTOMATIC_DISCOVERY_RANGE`` set (it defaults it to LOCALHOST so DDS stays on loopback),
spins the node with the events executor when rclpy has it, exits 0 when the node reports it
is done, 1 on an error (printed with the node's name), 2 on a parameter error or other bad
input (:class:`~neuromuscular_common.errors.BadInput`, one line, no traceback), and 130 on
Ctrl-C/SIGTERM. An unexpected exception is a bug: it is printed with its traceback (exit 1).

Test hook (tests only, never set in production): with ``NMLOOP_TEST_HANG_AT_START=<node
name>`` in its environment, that node's process initializes rclpy and then hangs before
creating its node, until SIGINT/SIGTERM (the start-up hang the graph must name). With
``NMLOOP_TEST_HANG_AT_EXIT=<node name>`` that node, once it has finished normally and closed
(the recorder: its bag), hangs instead of exiting, deaf to SIGINT/SIGTERM, until SIGKILL (the
hang at exit the graph must bound).
"""
from __future__ import annotations

import os
import signal
import sys
import time
from typing import Any, Callable

from .errors import EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_RUNTIME_FAILURE, BadInput, RuntimeFailure
from .parameters import ParameterError

#: A node never generates message code, but rosidl_generator_py's ``__init__`` (which the
#: message modules import for ``import_type_support``) also imports its generator (lark, the
#: IDL parser: ≈ 0.15 s of every node's start-up), inside ``try: … except ImportError``. None
#: in sys.modules makes that one import fail at once, as Python's import system defines it.
sys.modules.setdefault("rosidl_generator_py.generate_py_impl", None)

DISCOVERY_ENV = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
#: At a normal end, how long (s, all publishers together) to wait for the last messages to be
#: acknowledged before the node is destroyed.
FLUSH_BUDGET_S = 1.0
#: TEST ONLY: the node named here hangs at start-up / at exit (see the module docstring).
TEST_HANG_AT_START_ENV = "NMLOOP_TEST_HANG_AT_START"
TEST_HANG_AT_EXIT_ENV = "NMLOOP_TEST_HANG_AT_EXIT"


def ensure_loopback_discovery() -> None:
    """Keep DDS discovery on loopback unless the user chose otherwise explicitly."""
    for key, value in DISCOVERY_ENV.items():
        os.environ.setdefault(key, value)


def make_executor(kind: str = "events") -> Any:
    """An rclpy executor: ``events`` (rclpy.experimental.EventsExecutor) or ``single``."""
    if kind == "events":
        try:
            from rclpy.experimental import EventsExecutor

            return EventsExecutor()
        except ImportError:  # pragma: no cover - older rclpy
            pass
    from rclpy.executors import SingleThreadedExecutor

    return SingleThreadedExecutor()


def run(factory: Callable[[], Any], name: str, args: list[str] | None = None) -> int:
    """Create the node with ``factory()`` and spin it until it is done or interrupted.

    With ``NMLOOP_PROFILE=DIR`` in the environment the node runs under cProfile and writes
    ``DIR/<name>.prof`` (used by the benchmarks to see where a step's time goes).
    """
    profile_dir = os.environ.get("NMLOOP_PROFILE")
    if profile_dir:
        import cProfile

        profiler = cProfile.Profile()
        code = profiler.runcall(_run, factory, name, args)
        os.makedirs(profile_dir, exist_ok=True)
        profiler.dump_stats(os.path.join(profile_dir, f"{name}.prof"))
        return code
    return _run(factory, name, args)


def _run(factory: Callable[[], Any], name: str, args: list[str] | None) -> int:
    """Create the node with ``factory()`` and spin it until it is done or interrupted.

    The node may expose ``done`` (bool) to end the spin with exit code 0, and ``error``
    (str or None) to end it with exit code 1.
    """
    ensure_loopback_discovery()
    import rclpy
    from rclpy.task import Future
    from rclpy.signals import SignalHandlerOptions

    # rclpy's own SIGINT handler would raise inside a running callback and shut the context
    # down before close() runs; SIGINT and SIGTERM instead end the spin between callbacks.
    rclpy.init(args=args if args is not None else sys.argv,
               signal_handler_options=SignalHandlerOptions.NO)
    stop = {"signal": None}

    def on_signal(signum, _frame):
        stop["signal"] = signum

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    node = None
    code = 0
    try:
        if os.environ.get(TEST_HANG_AT_START_ENV) == name:  # TEST ONLY (module docstring)
            while stop["signal"] is None:
                time.sleep(0.05)
            return EXIT_INTERRUPTED
        node = factory()
        executor = make_executor(os.environ.get("NMLOOP_EXECUTOR", "events"))
        executor.add_node(node)
        finished = Future()

        def watch() -> None:  # 20 Hz: the spin itself stays in the executor, not in Python
            if not finished.done() and (stop["signal"] is not None or getattr(node, "error", None)
                                        or getattr(node, "done", False)):
                finished.set_result(True)

        watchdog = node.create_timer(0.05, watch)
        while not finished.done():
            executor.spin_until_future_complete(finished, timeout_sec=0.5)
            watch()
        node.destroy_timer(watchdog)
        if getattr(node, "error", None):
            print(f"[{name}] error: {node.error}", file=sys.stderr, flush=True)
            code = EXIT_RUNTIME_FAILURE
        if stop["signal"] is not None:
            code = EXIT_INTERRUPTED
    except BadInput as exc:
        kind = "parameter error" if isinstance(exc, ParameterError) else "bad input"
        print(f"[{name}] {kind}: {exc}", file=sys.stderr, flush=True)
        code = EXIT_BAD_INPUT
    except RuntimeFailure as exc:
        print(f"[{name}] error: {exc}", file=sys.stderr, flush=True)
        code = EXIT_RUNTIME_FAILURE
    except KeyboardInterrupt:
        code = EXIT_INTERRUPTED
    except Exception as exc:  # noqa: BLE001 - report any crash with the node's name
        import traceback

        traceback.print_exc()
        print(f"[{name}] crashed: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
        code = 1
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            if close:
                close()
            # After a signal the graph is being torn down: whoever would acknowledge is
            # leaving too, so do not wait for acknowledgements that may never come.
            _flush_publishers(node, 0.0 if stop["signal"] is not None else FLUSH_BUDGET_S)
            if os.environ.get(TEST_HANG_AT_EXIT_ENV) == name and code == 0:  # TEST ONLY
                _hang_until_killed(name)
            node.destroy_node()
        rclpy.try_shutdown()
        if os.environ.get("NMLOOP_REPORT_CPU"):
            import resource

            usage = resource.getrusage(resource.RUSAGE_SELF)
            print(f"[{name}] cpu {usage.ru_utime + usage.ru_stime:.3f} s", flush=True)
    return code


def _hang_until_killed(name: str) -> None:
    """TEST ONLY (``NMLOOP_TEST_HANG_AT_EXIT``): never return; only SIGKILL ends it."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    print(f"[{name}] test hook: hanging at exit", file=sys.stderr, flush=True)
    while True:
        time.sleep(1.0)


def _flush_publishers(node: Any, budget_s: float) -> None:
    """Give reliable messages already published up to ``budget_s`` seconds in all (not per
    publisher) to be acknowledged before the publishers are destroyed (destroying them drops
    what is still in flight). A subscriber that died never acknowledges, so the wait is
    bounded by one shared deadline."""
    from rclpy.duration import Duration

    deadline = time.monotonic() + budget_s
    for publisher in list(getattr(node, "publishers", [])):
        left = deadline - time.monotonic()
        if left <= 0.0:
            return
        try:
            publisher.wait_for_all_acked(Duration(seconds=left))
        except Exception:  # noqa: BLE001 - best effort at shutdown
            pass

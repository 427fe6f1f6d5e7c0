"""Running a graph node the same way everywhere: init, environment, executor, clean exit.

``run(factory)`` is each executable's ``main``: it refuses to start without
``ROS_AUTOMATIC_DISCOVERY_RANGE`` set (it defaults it to LOCALHOST so DDS stays on loopback),
spins the node with the events executor when rclpy has it, exits 0 when the node reports it
is done, 1 on an error (printed with the node's name), 2 on a parameter error, and 130 on
Ctrl-C/SIGTERM.
"""
from __future__ import annotations

import os
import signal
import sys
from typing import Any, Callable

from .parameters import ParameterError

DISCOVERY_ENV = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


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

    The node may expose ``done`` (bool) to end the spin with exit code 0, and ``error``
    (str or None) to end it with exit code 1.
    """
    ensure_loopback_discovery()
    import rclpy

    rclpy.init(args=args if args is not None else sys.argv)
    stop = {"signal": None}

    def on_signal(signum, _frame):
        stop["signal"] = signum

    signal.signal(signal.SIGTERM, on_signal)
    node = None
    code = 0
    try:
        node = factory()
        executor = make_executor(os.environ.get("NMLOOP_EXECUTOR", "events"))
        executor.add_node(node)
        while rclpy.ok() and stop["signal"] is None:
            executor.spin_once(timeout_sec=0.1)
            if getattr(node, "error", None):
                print(f"[{name}] error: {node.error}", file=sys.stderr, flush=True)
                code = 1
                break
            if getattr(node, "done", False):
                break
        if stop["signal"] is not None:
            code = 130
    except ParameterError as exc:
        print(f"[{name}] parameter error: {exc}", file=sys.stderr, flush=True)
        code = 2
    except KeyboardInterrupt:
        code = 130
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
            node.destroy_node()
        rclpy.try_shutdown()
    return code

"""GraphNode: an rclpy node whose every message carries its run, and that hears only its run.

Every node of the graph derives from :class:`GraphNode` instead of ``rclpy.node.Node``. It
declares the ``run_id`` parameter (nmloop starts every node with its run's id; empty for a
node started by hand) and changes two things of the node, so the node's own code does not
change:

* ``create_publisher``: a JointState or Float64MultiArray publisher stamps the run id on
  every message it publishes (:mod:`.run_identity`);
* ``create_subscription``: before the node's callback sees a message, its run id is checked
  (a raw subscription's from the CDR bytes; a ``/clock`` subscription by the number of
  publishers, Clock having no field for it). A message of another run is never passed on:
  the node sets ``error`` (the runtime stops it, exit 1) with a line naming the topic, the
  foreign run id and the topic's publishers.
"""
from __future__ import annotations

import time
from typing import Any, Callable

from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from .run_identity import (RUN_ID_PARAMETER, ForeignMessage, RunCheck, array_run_id,
                           cdr_array_run_id, cdr_joint_state_run_id, check_run_id,
                           joint_state_run_id, set_array_run_id, set_joint_state_run_id)
from .parameters import ParameterError


class RunPublisher:
    """A publisher that writes the run id into each message before publishing it; every
    other attribute is the rclpy publisher's."""

    def __init__(self, publisher: Any, run_id: str, stamp: Callable[[Any, str], Any]) -> None:
        self._publisher, self._run_id, self._stamp = publisher, run_id, stamp

    def publish(self, msg: Any) -> None:
        self._publisher.publish(self._stamp(msg, self._run_id))

    def __getattr__(self, name: str) -> Any:
        return getattr(self._publisher, name)


#: at most how long a node waits for discovery to name a foreign message's publisher (s)
NAMING_WAIT_S = 2.0

_STAMPERS = {JointState: set_joint_state_run_id, Float64MultiArray: set_array_run_id}
_READERS = {JointState: joint_state_run_id, Float64MultiArray: array_run_id}
_RAW_READERS = {JointState: cdr_joint_state_run_id, Float64MultiArray: cdr_array_run_id}


class GraphNode(Node):
    """``rclpy.node.Node`` for the graph's nodes; see the module docstring.

    Attributes:
        run_id: the ``run_id`` parameter (empty: started by hand).
        error: None, or why the node must stop (the runtime exits 1 with it).
    """

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        self.error: str | None = None
        self._run_check: RunCheck | None = None   # set below; rclpy's own topics come first
        self._foreign: ForeignMessage | None = None  # the first foreign message, being named
        super().__init__(node_name, **kwargs)
        run_id = self.declare_parameter(RUN_ID_PARAMETER, "").value
        try:
            check_run_id(run_id)
        except ValueError as exc:
            raise ParameterError(str(exc)) from None
        self.run_id: str = run_id
        self._run_check = RunCheck(run_id, self._publisher_names)

    def _publisher_names(self, topic: str) -> list[str]:
        try:
            infos = self.get_publishers_info_by_topic(topic)
        except Exception:  # noqa: BLE001 - only for the error message
            return []
        return [f"{i.node_namespace.rstrip('/')}/{i.node_name}" for i in infos]

    def refuse(self, exc: ForeignMessage) -> None:
        """Stop the node on a foreign message (the first one is the one reported). The
        message is dropped at once; the error is set once discovery has named the topic's
        publishers, or after :data:`NAMING_WAIT_S` (a fresh publisher's node name comes after
        it), so that the error names who sent it."""
        if self.error or self._foreign is not None:
            return
        self._foreign = exc
        started = time.monotonic()

        def name_them() -> None:
            if self.error:
                timer.cancel()
                return
            if self._run_check.publishers_named(exc.topic) \
                    or time.monotonic() - started > NAMING_WAIT_S:
                timer.cancel()
                self.error = self._run_check.explain(exc)

        timer = self.create_timer(0.05, name_them)

    # -- publishers -----------------------------------------------------------------------
    def create_publisher(self, msg_type: Any, topic: str, *args: Any, **kwargs: Any) -> Any:
        publisher = super().create_publisher(msg_type, topic, *args, **kwargs)
        stamp = _STAMPERS.get(msg_type)
        if stamp is None or self._run_check is None:
            return publisher
        return RunPublisher(publisher, self.run_id, stamp)

    # -- subscriptions --------------------------------------------------------------------
    def create_subscription(self, msg_type: Any, topic: str, callback: Callable, *args: Any,
                            raw: bool = False, **kwargs: Any) -> Any:
        if self._run_check is None:
            return super().create_subscription(msg_type, topic, callback, *args, raw=raw,
                                               **kwargs)
        check = self._run_check
        if msg_type is Clock:
            def checked(msg: Any) -> None:
                if self.error or self._foreign is not None:
                    return
                try:
                    check.check_single_publisher(topic, self.count_publishers(topic))
                except ForeignMessage as exc:
                    self.refuse(exc)
                    return
                callback(msg)
        else:
            read = (_RAW_READERS if raw else _READERS).get(msg_type)
            if read is None:
                return super().create_subscription(msg_type, topic, callback, *args, raw=raw,
                                                   **kwargs)

            def checked(msg: Any) -> None:
                if self.error or self._foreign is not None:
                    return
                try:
                    check.check(topic, read(msg))
                except ForeignMessage as exc:
                    self.refuse(exc)
                    return
                except ValueError as exc:
                    self.refuse(ForeignMessage(f"{topic}: unreadable message: {exc}", topic))
                    return
                callback(msg)
        return super().create_subscription(msg_type, topic, checked, *args, raw=raw, **kwargs)

"""The QoS every lock-step topic uses (publishers, subscribers and the recorder alike).

Reliable, so no step is lost; transient-local with a deep history, so a subscriber that
matches a moment after its publisher's first messages still receives them (start-up race);
the depth bounds memory and is far beyond the lag the lock-step barrier allows.
"""
from __future__ import annotations

LOCKSTEP_DEPTH = 2000


def lockstep_qos():
    """The QoS profile of every graph topic (imports rclpy lazily)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=LOCKSTEP_DEPTH,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)

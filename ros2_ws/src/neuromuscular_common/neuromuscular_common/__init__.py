"""Shared conventions: stamped/labelled Float64MultiArray layout, topic names, QoS, sim-time delay lines, lock-step step assembly and barrier."""

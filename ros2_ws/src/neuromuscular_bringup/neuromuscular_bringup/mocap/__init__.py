"""Motion capture into the graph (P 2.2; issue "From motion capture to spinal maps").

ROS-free modules, one concept each:

* :mod:`.recording` — a marker recording in memory (labels × frames × xyz, metres, NaN =
  missing) and its analog channels; :class:`.recording.MocapError` for every expected failure.
* :mod:`.readers` — C3D (``ezc3d``), TRC (OpenSim's marker text) and rosbag2 bags of
  ``mocap4r2_msgs/msg/Markers`` (:mod:`.mocap4r2`) into a recording.
* :mod:`.frames` — the Vicon → model frame transform (P 2.12–2.13).
* :mod:`.gaps` — short gaps filled, long gaps refused (naming marker and frames).
* :mod:`.filters` — the 6 Hz zero-phase low-pass for joint angles (P 2.3.3).
* :mod:`.mapping` — the marker-mapping YAML file (recorded marker → model marker, frame, gaps, EMG).
* :mod:`.importer` — ``nmloop import FILE --mapping MAP --out BAG``: a bag with
  ``/mocap/markers`` (model markers × [x, y, z], m, model frame) and ``/mocap/emg``.
* :mod:`.tasks` — generated macaque tasks (centre-out, reach–grasp–return) as Vicon-like data.
"""

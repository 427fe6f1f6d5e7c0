"""The nmloop command: run scenarios as multi-process graphs, record/replay rosbag2 bags, report, benchmark."""

"""A node's start-up imports what it runs, not the message generator (node_runtime)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[2]


def test_a_node_process_creates_its_node_without_importing_the_idl_parser():
    code = ("import sys\n"
            "import neuromuscular_common.node_runtime\n"
            "import rclpy\n"
            "rclpy.init()\n"
            "node = rclpy.create_node('import_probe')\n"
            "import rosidl_generator_py\n"
            "print('lark' in sys.modules, hasattr(rosidl_generator_py, 'generate_py'),\n"
            "      callable(rosidl_generator_py.import_type_support))\n"
            "node.destroy_node(); rclpy.shutdown()\n")
    path = os.pathsep.join(str(p) for p in sorted(SRC.iterdir()) if (p / "package.xml").exists())
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         env={**os.environ, "PYTHONPATH": path})
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["False", "False", "True"]

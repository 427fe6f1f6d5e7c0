"""The two kinds of expected failure, shared by ``nmloop`` and the nodes (ROS-free).

Every expected failure is one of two kinds, and its message names what failed (the file,
topic, parameter, value or process), so that it can be printed as one or a few lines with no
traceback:

* :class:`BadInput` (exit code :data:`EXIT_BAD_INPUT`, 2): what the user gave cannot be used —
  a bag that does not read, a scenario, body, case, parameter or muscle that does not exist, a
  value of the wrong type, an output path that exists or cannot be written. The project's
  input errors derive from it (``ParameterError``, ``BodyError``, ``ScenarioError``,
  ``BagError``).
* :class:`RuntimeFailure` (exit code :data:`EXIT_RUNTIME_FAILURE`, 1): the input was fine but
  the run failed — a node died, hung at start-up or stopped answering mid-run (``GraphError``).

Anything else is a bug and keeps its traceback. ``nmloop`` maps the classes to exit codes in
one place (``neuromuscular_bringup.cli.EXIT_CODES``); a node's runtime maps them the same way
(``neuromuscular_common.node_runtime``).
"""
from __future__ import annotations

EXIT_RUNTIME_FAILURE = 1  #: the run failed (a node died or hung, a write failed)
EXIT_BAD_INPUT = 2        #: the input cannot be used (also argparse's code for a bad command line)
EXIT_INTERRUPTED = 130    #: Ctrl-C / SIGINT / SIGTERM


class NmloopError(Exception):
    """An expected failure whose message names the file, topic, parameter or process."""


class BadInput(NmloopError, ValueError):
    """Input that cannot be used (exit code 2)."""


class RuntimeFailure(NmloopError, RuntimeError):
    """A run that failed on good input (exit code 1)."""

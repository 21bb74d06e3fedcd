"""Shared helpers of the contactplan Python tests.

ctest sets PYTHONPATH (the build tree's package), CONTACTPLAN_SOURCE_DIR and
CONTACTPLAN_CLI (the contactplan command-line binary of the same build).
"""

import json
import os
import pathlib
import subprocess

import numpy as np

import contactplan

SOURCE_DIR = pathlib.Path(
    os.environ.get("CONTACTPLAN_SOURCE_DIR",
                   pathlib.Path(__file__).resolve().parents[2]))
PLANAR_HAND = SOURCE_DIR / "tasks" / "planar_hand_ball.yaml"


def cli_path():
    """The CLI binary: $CONTACTPLAN_CLI, else <build>/apps/contactplan."""
    if "CONTACTPLAN_CLI" in os.environ:
        return pathlib.Path(os.environ["CONTACTPLAN_CLI"])
    build = pathlib.Path(contactplan.__file__).resolve().parents[2]
    return build / "apps" / "contactplan"


def vector_arg(x):
    """A vector as the CLI's --q0 / --u text (round-trip exact)."""
    return ",".join(repr(float(v)) for v in x)


def run_cli_sim(task, q0, u, steps, derivatives=False, overrides=()):
    """Runs `contactplan sim TASK --json` and returns its step objects."""
    cli = cli_path()
    if not cli.exists():
        raise FileNotFoundError(
            f"contactplan CLI not found at {cli}; set CONTACTPLAN_CLI")
    command = [str(cli), "sim", str(task), "--json", f"--steps={steps}",
               f"--q0={vector_arg(q0)}", f"--u={vector_arg(u)}"]
    if derivatives:
        command.append("--derivatives")
    for override in overrides:
        command.append(f"--set={override}")
    out = subprocess.run(command, check=True, capture_output=True, text=True)
    return [json.loads(line) for line in out.stdout.splitlines() if line]


def central_difference(f, x, eps):
    """Columns (f(x + eps e_j) - f(x - eps e_j)) / (2 eps)."""
    x = np.asarray(x, dtype=np.float64)
    columns = []
    for j in range(x.size):
        dx = np.zeros_like(x)
        dx[j] = eps
        columns.append((f(x + dx) - f(x - dx)) / (2.0 * eps))
    return np.stack(columns, axis=1)

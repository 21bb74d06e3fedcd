"""Step the planar hand and check B = dq+/du against finite differences.

Run from the build tree (or after `cmake --install`):

    PYTHONPATH=build/release/python /usr/bin/python3 \
        examples/python/planar_hand_step.py

Exits non-zero when the analytic B and the central differences disagree.
"""

import os
import pathlib
import sys

import numpy as np

import contactplan

SOURCE_DIR = pathlib.Path(
    os.environ.get("CONTACTPLAN_SOURCE_DIR",
                   pathlib.Path(__file__).resolve().parents[2]))


def main():
    task_file = SOURCE_DIR / "tasks" / "planar_hand_ball.yaml"
    task = contactplan.Task.load(task_file)
    model = task.model
    print(model, "coordinates", model.coordinate_names)

    simulator = contactplan.Simulator(model)  # The task's smoothed step.
    q = model.q_start
    u = model.u_start + np.array([0.05, 0.07, -0.05, -0.07])  # Squeeze.
    step = simulator.step_with_derivatives(q, u)
    print("status", step.status, "after", step.iterations, "iterations")
    for contact in step.contacts:
        print(f"  {contact.geom_a:>12} - {contact.geom_b:<6} "
              f"phi {contact.phi:+.4f} m")
    print("q_next", np.array2string(step.q_next, precision=4))

    eps = 1e-6
    B_fd = np.empty_like(step.B)
    for j in range(model.nq_r):
        du = np.zeros(model.nq_r)
        du[j] = eps
        B_fd[:, j] = (simulator.step(q, u + du).q_next -
                      simulator.step(q, u - du).q_next) / (2 * eps)
    error = np.max(np.abs(step.B - B_fd))
    scale = np.max(np.abs(B_fd))
    print(f"max |B - B_fd| = {error:.2e} (max |B_fd| = {scale:.2e})")
    if step.status != "solved" or error > 1e-5 * max(scale, 1.0):
        print("B does not match its finite differences", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

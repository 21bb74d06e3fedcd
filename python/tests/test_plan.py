"""contactplan.plan: local planning validated in MuJoCo, checked against
independent paths (a Simulator rollout, execute_in_mujoco, the CLI)."""

import json
import math
import subprocess
import unittest

import numpy as np

import contactplan
from common import PLANAR_HAND, SOURCE_DIR, cli_path

PUSHER = SOURCE_DIR / "tasks" / "planar_pusher_box.yaml"


def planar_errors(q_object, target):
    """Position and orientation error of a planar object pose (x, y, θ)."""
    position = math.hypot(q_object[0] - target[0], q_object[1] - target[1])
    dtheta = math.remainder(q_object[2] - target[2], 2 * math.pi)
    return position, abs(math.degrees(dtheta))


class PlanTest(unittest.TestCase):
    def test_mpc_observations_are_the_open_loop_mujoco_execution(self):
        task = contactplan.Task.load(PLANAR_HAND)
        result = contactplan.plan(task)
        self.assertEqual(result.planner, "mpc")
        self.assertEqual(result.u.shape[1], task.model.nq_r)
        self.assertEqual(result.q.shape, (result.u.shape[0] + 1, task.model.nq))
        # The closed loop stepped MuJoCo one step at a time; executing the same inputs open loop
        # from the start must give the same states (MuJoCo is deterministic).
        executed = contactplan.execute_in_mujoco(task.model, task.model.q_start, result.u,
                                                 settle_time=0.5)
        np.testing.assert_allclose(result.q, executed.q[:-1], atol=1e-9)
        np.testing.assert_allclose(result.validation.q, executed.q, atol=1e-9)
        # The verdict follows from the settled state and the tolerances.
        obj = task.model.objects[0]
        settled = executed.q[-1][obj.q_index:obj.q_index + obj.nq]
        position, orientation = planar_errors(settled, result.object_target)
        self.assertAlmostEqual(result.validation.position_error_m, position, places=9)
        self.assertAlmostEqual(result.validation.orientation_error_deg, orientation, places=6)
        self.assertEqual(result.validation.success,
                         position <= result.validation.position_tolerance_m
                         and orientation <= result.validation.orientation_tolerance_deg)
        # The task's default goal (0.5 rad) is reached.
        self.assertTrue(result.validation.success, (position, orientation))

    def test_trajopt_states_are_the_cqdc_rollout_of_its_inputs(self):
        task = contactplan.Task.load(PUSHER, overrides=["planner.iterations=4"])
        result = contactplan.plan(task, planner="trajopt")
        self.assertEqual(result.planner, "trajopt")
        self.assertLessEqual(len(result.iterations), 4)
        rollout = contactplan.Simulator(task.model).rollout(task.model.q_start, result.u)
        self.assertEqual(rollout.status, "solved")
        np.testing.assert_allclose(result.q, rollout.q, atol=1e-9)
        accepted = [it for it in result.iterations if it.accepted]
        for it in accepted:
            self.assertLess(it.candidate_cost, it.cost)

    def test_agrees_with_the_command_line(self):
        task = contactplan.Task.load(PUSHER)
        result = contactplan.plan(task, plant="cqdc")
        run = subprocess.run([str(cli_path()), "plan", str(PUSHER), "--plant", "cqdc", "--json"],
                             capture_output=True, text=True, check=False)
        self.assertIn(run.returncode, (0, 1), run.stderr)
        cli = json.loads(run.stdout)
        self.assertEqual(cli["status"], result.status)
        self.assertEqual(cli["validation"]["success"], result.validation.success)
        np.testing.assert_allclose(np.array(cli["inputs"]), result.u, atol=1e-12)
        self.assertAlmostEqual(cli["validation"]["position_error_m"],
                               result.validation.position_error_m, places=12)

    def test_bad_input_raises_input_error(self):
        task = contactplan.Task.load(PUSHER)
        with self.assertRaises(contactplan.InputError) as error:
            contactplan.plan(task, planner="rrt")
        self.assertEqual(error.exception.field, "planner")
        with self.assertRaises(contactplan.InputError):
            contactplan.plan(task, model="linear")
        with self.assertRaises(contactplan.InputError):
            contactplan.plan(task, plant="drake")
        with self.assertRaises(contactplan.InputError):
            contactplan.plan(task, settle_time=-1.0)
        # At most 60 s, as `contactplan plan --settle`; checked before planning.
        for settle_time in (60.5, float("inf"), float("nan")):
            with self.subTest(settle_time=settle_time):
                with self.assertRaises(contactplan.InputError) as error:
                    contactplan.plan(task, settle_time=settle_time)
                self.assertEqual(error.exception.field, "settle_time")
        # A model or plant that is not a string is bad input too.
        with self.assertRaises(contactplan.InputError) as error:
            contactplan.plan(task, model=3)
        self.assertEqual(error.exception.field, "model")
        with self.assertRaises(contactplan.InputError) as error:
            contactplan.plan(task, plant=["mujoco"])
        self.assertEqual(error.exception.field, "plant")
        with self.assertRaises(contactplan.InputError):
            contactplan.plan("tasks/planar_pusher_box.yaml")


if __name__ == "__main__":
    unittest.main()

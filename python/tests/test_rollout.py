"""Rollouts, randomized smoothing, MuJoCo execution and GIL release."""

import bisect
import sys
import threading
import time
import unittest

import numpy as np

import contactplan
from common import PLANAR_HAND, run_cli_sim

SQUEEZE = np.array([-0.05, -0.7, 0.05, 0.7])


def planar_hand(overrides=None):
    return contactplan.Task.load(PLANAR_HAND, overrides).model


class RolloutTest(unittest.TestCase):

    def test_rollout_equals_cli_trajectory(self):
        model = planar_hand()
        steps = 6
        result = contactplan.Simulator(model).rollout(
            model.q_start, np.tile(SQUEEZE, (steps, 1)))
        expected = run_cli_sim(PLANAR_HAND, model.q_start, SQUEEZE, steps)
        self.assertEqual(result.status, "solved")
        self.assertEqual((result.steps, result.failed_step), (steps, -1))
        self.assertEqual(result.q.shape, (steps + 1, model.nq))
        self.assertEqual(result.u.shape, (steps, model.nq_r))
        self.assertEqual(result.q.dtype, np.float64)
        self.assertTrue(result.q.flags["C_CONTIGUOUS"])
        np.testing.assert_allclose(result.q[1:],
                                   [s["q_next"] for s in expected],
                                   rtol=0, atol=1e-12)
        for lam, step in zip(result.lambda_, expected):
            np.testing.assert_allclose(lam, step["lambda"], rtol=0,
                                       atol=1e-12)

    def test_rollout_equals_repeated_steps(self):
        model = planar_hand()
        rng = np.random.default_rng(0)
        U = model.u_start + 0.05 * rng.standard_normal((8, model.nq_r))
        simulator = contactplan.Simulator(model)
        result = simulator.rollout(model.q_start, U)
        q = model.q_start
        for k in range(len(U)):
            q = simulator.step(q, U[k]).q_next
            np.testing.assert_array_equal(result.q[k + 1], q)

    def test_empty_input_sequence_returns_the_start(self):
        model = planar_hand()
        result = contactplan.Simulator(model).rollout(
            model.q_start, np.zeros((0, model.nq_r)))
        self.assertEqual(result.q.shape, (1, model.nq))
        self.assertEqual(result.u.shape, (0, model.nq_r))

    def test_batch_rollout_equals_single_rollouts(self):
        model = planar_hand()
        rng = np.random.default_rng(1)
        U = model.u_start + 0.05 * rng.standard_normal((3, 5, model.nq_r))
        Q0 = np.tile(model.q_start, (3, 1))
        batch = contactplan.batch_rollout(model, Q0, U, threads=2)
        simulator = contactplan.Simulator(model)
        self.assertEqual(len(batch), 3)
        for i, result in enumerate(batch):
            np.testing.assert_array_equal(result.q,
                                          simulator.rollout(Q0[i], U[i]).q)

    def test_batch_of_empty_input_sequences_returns_the_starts(self):
        model = planar_hand()
        Q0 = np.tile(model.q_start, (2, 1))
        batch = contactplan.batch_rollout(model, Q0,
                                          np.zeros((2, 0, model.nq_r)))
        single = contactplan.Simulator(model).rollout(
            model.q_start, np.zeros((0, model.nq_r)))
        self.assertEqual(len(batch), 2)
        for i, result in enumerate(batch):
            self.assertEqual(result.steps, 0)
            self.assertEqual(result.status, single.status)
            self.assertEqual(result.u.shape, (0, model.nq_r))
            np.testing.assert_array_equal(result.q, Q0[i][None])

    def test_bad_inputs_raise_value_error(self):
        model = planar_hand()
        simulator = contactplan.Simulator(model)
        with self.assertRaisesRegex(ValueError, r"'U'.*shape"):
            simulator.rollout(model.q_start, np.zeros((3, 5)))
        with self.assertRaisesRegex(ValueError, r"'U'.*shape"):
            simulator.rollout(model.q_start, model.u_start)
        U = np.tile(model.u_start, (4, 1))
        U[2, 1] = np.nan
        with self.assertRaisesRegex(ValueError, r"U\[2\]"):
            simulator.rollout(model.q_start, U)
        with self.assertRaisesRegex(ValueError, "'q0'"):
            simulator.rollout(np.zeros(2), U)
        with self.assertRaisesRegex(ValueError, "one input sequence"):
            contactplan.batch_rollout(model, np.tile(model.q_start, (2, 1)),
                                      np.zeros((3, 1, model.nq_r)))


class GilReleaseTest(unittest.TestCase):

    def test_another_thread_runs_during_a_long_rollout(self):
        # A worker stamps the clock as fast as it can. Were the GIL held by
        # the rollout, the worker could only run within one switch interval
        # of the call's start or end: its stamps would miss the middle half
        # of a call that lasts many switch intervals (20 000 planar-hand steps:
        # about 50 ms, against the 10 ms it must exceed).
        model = planar_hand()
        simulator = contactplan.Simulator(model)
        U = np.tile(SQUEEZE, (20000, 1))
        switch_interval = sys.getswitchinterval()
        sys.setswitchinterval(1e-3)
        self.addCleanup(sys.setswitchinterval, switch_interval)
        stamps = []
        running = threading.Event()
        stop = threading.Event()

        def stamp():
            running.set()
            while not stop.is_set():
                stamps.append(time.perf_counter())

        worker = threading.Thread(target=stamp)
        worker.start()
        running.wait()
        begin = time.perf_counter()
        result = simulator.rollout(model.q_start, U)
        end = time.perf_counter()
        stop.set()
        worker.join()
        self.assertEqual(result.steps, 20000)
        duration = end - begin
        self.assertGreater(duration, 10 * sys.getswitchinterval(),
                           "rollout too short to tell; lengthen it")
        lo = bisect.bisect_left(stamps, begin + 0.25 * duration)
        hi = bisect.bisect_right(stamps, end - 0.25 * duration)
        self.assertGreater(hi - lo, 0,
                           f"no worker progress during the middle of a "
                           f"{duration:.3f} s rollout")


class RandomizedSmoothingTest(unittest.TestCase):

    def test_results_are_deterministic_for_any_thread_count(self):
        model = planar_hand()
        simulator = contactplan.Simulator(model, {"mode": "exact"})
        four = simulator.randomized_smoothing(model.q_start, SQUEEZE,
                                              samples=16, sigma=0.05, seed=3,
                                              threads=4)
        one = simulator.randomized_smoothing(model.q_start, SQUEEZE,
                                             samples=16, sigma=0.05, seed=3,
                                             threads=1)
        self.assertEqual(one.used_samples + one.failed_samples, 16)
        for field in ("q_next", "B", "lambda_", "dlambda_du"):
            np.testing.assert_array_equal(getattr(one, field),
                                          getattr(four, field))
        self.assertEqual(one.q_next.shape, (model.nq,))
        self.assertEqual(one.B.shape, (model.nq, model.nq_r))
        self.assertEqual(one.B.dtype, np.float64)

    def test_zeroth_order_estimate_is_available(self):
        model = planar_hand()
        simulator = contactplan.Simulator(model, {"mode": "exact"})
        result = simulator.randomized_smoothing(
            model.q_start, SQUEEZE, samples=32, estimator="zeroth_order")
        self.assertEqual(result.B.shape, (model.nq, model.nq_r))

    def test_bad_options_raise_value_error(self):
        model = planar_hand()
        simulator = contactplan.Simulator(model)
        with self.assertRaisesRegex(ValueError, "sigma"):
            simulator.randomized_smoothing(model.q_start, SQUEEZE, sigma=0.0)
        with self.assertRaisesRegex(ValueError, "samples"):
            simulator.randomized_smoothing(model.q_start, SQUEEZE, samples=0)
        with self.assertRaisesRegex(ValueError, "estimator"):
            simulator.randomized_smoothing(model.q_start, SQUEEZE,
                                           estimator="second_order")
        for field, value in (("samples", "x"), ("samples", 2.5),
                             ("sigma", "x")):
            with self.subTest(field=field, value=value):
                with self.assertRaises(contactplan.InputError) as caught:
                    simulator.randomized_smoothing(model.q_start, SQUEEZE,
                                                   **{field: value})
                self.assertEqual(caught.exception.field, field)


class MujocoExecutionTest(unittest.TestCase):

    def test_execution_samples_every_step(self):
        model = planar_hand()
        U = np.tile(model.u_start, (5, 1))
        result = contactplan.execute_in_mujoco(model, model.q_start, U)
        self.assertEqual(result.status, "ok")
        self.assertEqual(result.q.shape, (6, model.nq))
        self.assertEqual(result.q.dtype, np.float64)
        self.assertGreater(result.mujoco_steps, 0)
        np.testing.assert_array_equal(result.q[0], model.q_start)

    def test_bad_inputs_raise_value_error(self):
        model = planar_hand()
        with self.assertRaisesRegex(ValueError, "'U'"):
            contactplan.execute_in_mujoco(model, model.q_start, np.zeros(4))
        with self.assertRaisesRegex(ValueError, "timestep"):
            contactplan.execute_in_mujoco(model, model.q_start,
                                          np.zeros((1, 4)), timestep=-1.0)
        # settle_time in [0, 60] s, the bound of `contactplan plan --settle`.
        for settle_time in (-1.0, 60.5, 1e300, float("inf"), float("nan")):
            with self.subTest(settle_time=settle_time):
                with self.assertRaises(contactplan.InputError) as caught:
                    contactplan.execute_in_mujoco(
                        model, model.q_start, np.tile(model.u_start, (1, 1)),
                        settle_time=settle_time)
                self.assertEqual(caught.exception.field, "settle_time")

    def test_settle_adds_the_settled_sample(self):
        model = planar_hand()
        U = np.tile(model.u_start, (2, 1))
        result = contactplan.execute_in_mujoco(model, model.q_start, U,
                                               settle_time=0.2)
        self.assertEqual(result.status, "ok")
        self.assertEqual(result.q.shape, (4, model.nq))

    def test_wall_time_limit_bounds_the_settle(self):
        model = planar_hand()
        U = np.tile(model.u_start, (1, 1))
        result = contactplan.execute_in_mujoco(model, model.q_start, U,
                                               settle_time=60.0,
                                               max_wall_time_s=1e-3)
        self.assertEqual(result.status, "time_limit")
        self.assertEqual(result.q.shape, (2, model.nq))  # No settled state.
        self.assertLess(result.mujoco_steps, 60000)


if __name__ == "__main__":
    unittest.main()

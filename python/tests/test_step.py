"""Simulator.step / step_with_derivatives against the CLI and numpy."""

import unittest

import numpy as np

import contactplan
from common import PLANAR_HAND, central_difference, run_cli_sim

# Fingers pressed into the ball: three active contacts.
SQUEEZE = np.array([-0.05, -0.7, 0.05, 0.7])
CLI_TOLERANCE = 1e-12


def planar_hand(overrides=None):
    return contactplan.Task.load(PLANAR_HAND, overrides).model


class StepMatchesCliTest(unittest.TestCase):

    def assert_step_matches(self, result, expected):
        for field, actual in [("q_next", result.q_next), ("u", result.u),
                              ("lambda", result.lambda_)]:
            np.testing.assert_allclose(actual, expected[field], rtol=0,
                                       atol=CLI_TOLERANCE, err_msg=field)
        self.assertEqual(result.status, expected["status"])
        self.assertEqual(result.solver_status, expected["solver_status"])
        self.assertEqual(result.iterations, expected["iterations"])
        self.assertEqual(len(result.contacts), len(expected["contacts"]))
        for contact, json_contact in zip(result.contacts,
                                         expected["contacts"]):
            self.assertEqual(contact.geom_a, json_contact["geom_a"])
            self.assertEqual(contact.geom_b, json_contact["geom_b"])
            self.assertAlmostEqual(contact.phi, json_contact["phi"],
                                   delta=CLI_TOLERANCE)
            np.testing.assert_allclose(contact.n_W, json_contact["n_W"],
                                       atol=CLI_TOLERANCE)

    def test_step_equals_cli_json(self):
        for mode in ("smoothed", "exact"):
            with self.subTest(mode=mode):
                overrides = {"sim.mode": mode}
                model = planar_hand(overrides)
                simulator = contactplan.Simulator(model)
                q = model.q_start
                expected = run_cli_sim(PLANAR_HAND, q, SQUEEZE, 1,
                                       overrides=[f"sim.mode={mode}"])[0]
                result = simulator.step(q, SQUEEZE)
                self.assert_step_matches(result, expected)
                self.assertFalse(result.has_derivatives)
                self.assertIsNone(result.B)

    def test_derivatives_equal_cli_json(self):
        model = planar_hand()
        simulator = contactplan.Simulator(model)
        expected = run_cli_sim(PLANAR_HAND, model.q_start, SQUEEZE, 1,
                               derivatives=True)[0]
        result = simulator.step_with_derivatives(model.q_start, SQUEEZE)
        self.assert_step_matches(result, expected)
        for field in ("A", "B", "dlambda_du"):
            np.testing.assert_allclose(getattr(result, field),
                                       np.array(expected[field]), rtol=0,
                                       atol=CLI_TOLERANCE, err_msg=field)

    def test_repeated_steps_equal_cli_trajectory(self):
        model = planar_hand()
        simulator = contactplan.Simulator(model)
        expected = run_cli_sim(PLANAR_HAND, model.q_start, SQUEEZE, 5)
        q = model.q_start
        for k, step in enumerate(expected):
            with self.subTest(step=k):
                result = simulator.step(q, SQUEEZE)
                np.testing.assert_allclose(q, step["q"], atol=CLI_TOLERANCE)
                self.assert_step_matches(result, step)
                q = result.q_next


class StepShapesTest(unittest.TestCase):

    def test_arrays_have_documented_shapes_and_dtypes(self):
        model = planar_hand()
        result = contactplan.Simulator(model).step_with_derivatives(
            model.q_start, SQUEEZE)
        self.assertEqual(result.status, "solved")
        self.assertEqual(result.tangent_dim, 1)
        n_lambda = sum(1 for c in result.contacts
                       if c.lambda_index >= 0) * (1 + result.tangent_dim)
        expected = {"q_next": (model.nq,), "u": (model.nq_r,),
                    "v": (model.nv,), "lambda_": (n_lambda,),
                    "A": (model.nq, model.nq), "B": (model.nq, model.nq_r),
                    "dlambda_du": (n_lambda, model.nq_r)}
        for field, shape in expected.items():
            array = getattr(result, field)
            self.assertEqual(array.shape, shape, field)
            self.assertEqual(array.dtype, np.float64, field)
            self.assertTrue(array.flags["C_CONTIGUOUS"], field)
            self.assertTrue(array.flags["OWNDATA"], field)
        self.assertIs(result.B, result.B)  # One copy, then shared.
        for contact in result.contacts:
            self.assertEqual(contact.J_c.shape, (3, model.nv))
            self.assertEqual(contact.p_WA.shape, (3,))
            np.testing.assert_allclose(contact.p_WB - contact.p_WA,
                                       contact.phi * contact.n_W, atol=1e-12)

    def test_results_survive_later_steps(self):
        model = planar_hand()
        simulator = contactplan.Simulator(model)
        first = simulator.step(model.q_start, SQUEEZE)
        kept = first.q_next.copy()
        simulator.step(model.q_start, model.u_start)
        np.testing.assert_array_equal(first.q_next, kept)

    def test_lambda_index_locates_the_contacts_of_the_step(self):
        # Frozen objects (mass_scale 0) leave the contacts without a robot
        # side (the ball on its support) out of the step, as planar steps
        # leave the out-of-plane ones: lambda_index is -1 for those and
        # numbers the blocks of lambda_ for the others.
        model = planar_hand()
        for mass_scale in (1.0, 0.0):
            result = contactplan.Simulator(
                model, {"mass_scale": mass_scale}).step(model.q_start, SQUEEZE)
            self.assertEqual(result.status, "solved", mass_scale)
            rows = 1 + result.tangent_dim
            indices = sorted(c.lambda_index for c in result.contacts
                             if c.lambda_index >= 0)
            self.assertEqual(indices,
                             list(range(0, result.lambda_.size, rows)),
                             mass_scale)
            for contact in result.contacts:
                no_robot = contact.category in ("object-environment",
                                                "object-object")
                if mass_scale == 0.0 and no_robot:
                    self.assertEqual(contact.lambda_index, -1)
        frozen = contactplan.Simulator(model, {"mass_scale": 0.0}).step(
            model.q_start, SQUEEZE)
        self.assertTrue(any(c.category == "object-environment"
                            for c in frozen.contacts))

    def test_derivatives_are_present_exactly_when_has_derivatives(self):
        model = planar_hand()
        result = contactplan.Simulator(model).step_with_derivatives(
            model.q_start, SQUEEZE)
        self.assertTrue(result.has_derivatives)
        for field in ("A", "B", "dlambda_du"):
            self.assertIsNotNone(getattr(result, field), field)
        plain = contactplan.Simulator(model).step(model.q_start, SQUEEZE)
        self.assertFalse(plain.has_derivatives)
        for field in ("A", "B", "dlambda_du"):
            self.assertIsNone(getattr(plain, field), field)
        # The docstring states that contract, not "when the step solved".
        doc = contactplan.Simulator.step_with_derivatives.__doc__
        self.assertIn("has_derivatives", doc)
        self.assertNotIn("when the step solved", doc)

    def test_lists_are_accepted_as_arrays(self):
        model = planar_hand()
        simulator = contactplan.Simulator(model)
        from_lists = simulator.step(list(model.q_start), list(SQUEEZE))
        from_arrays = simulator.step(model.q_start, SQUEEZE)
        np.testing.assert_array_equal(from_lists.q_next, from_arrays.q_next)


class DerivativesMatchFiniteDifferencesTest(unittest.TestCase):

    def test_B_matches_central_differences_of_q_next(self):
        model = planar_hand()
        simulator = contactplan.Simulator(model)
        result = simulator.step_with_derivatives(model.q_start, SQUEEZE)
        B_fd = central_difference(
            lambda u: simulator.step(model.q_start, u).q_next, SQUEEZE, 1e-6)
        np.testing.assert_allclose(result.B, B_fd, rtol=1e-4, atol=1e-6)

    def test_dlambda_du_matches_central_differences_of_lambda(self):
        model = planar_hand()
        simulator = contactplan.Simulator(model)
        result = simulator.step_with_derivatives(model.q_start, SQUEEZE)
        D_fd = central_difference(
            lambda u: simulator.step(model.q_start, u).lambda_, SQUEEZE, 1e-6)
        np.testing.assert_allclose(result.dlambda_du, D_fd, rtol=1e-4,
                                   atol=1e-6)

    def test_A_with_dJ_dq_matches_central_differences(self):
        # A holds M_o and the gravity force fixed (sim/cqdc.h); both are
        # constant for the planar ball, so only the solver tolerance and the
        # ∂J/∂q differencing separate A from the finite differences.
        model = planar_hand()
        options = contactplan.SimulatorOptions.from_task(model)
        options.include_dJ_dq = True
        simulator = contactplan.Simulator(model, options)
        result = simulator.step_with_derivatives(model.q_start, SQUEEZE)
        A_fd = central_difference(
            lambda q: simulator.step(q, SQUEEZE).q_next, model.q_start, 1e-6)
        np.testing.assert_allclose(result.A, A_fd, rtol=1e-4, atol=1e-4)


class WarmStartTest(unittest.TestCase):

    def test_warm_steps_equal_cold_ones(self):
        # The warm start changes where Newton starts, not where it ends: the
        # same steps to the Newton tolerance, along a rollout and for nearby
        # commands from one state (as a planner's candidates are), the latter
        # with fewer Newton steps.
        model = planar_hand()
        cold = contactplan.Simulator(model)
        warm = contactplan.Simulator(model, {"warm_start": True})
        self.assertTrue(warm.options.warm_start)
        self.assertFalse(cold.options.warm_start)

        def assert_same(a, b):
            self.assertEqual(b.status, "solved")
            np.testing.assert_allclose(b.q_next, a.q_next, rtol=0, atol=1e-9)
            # λ = (2/κ)·w/(w0² − ‖w_t‖²) amplifies the O(λ_Newton) error in v.
            np.testing.assert_allclose(b.lambda_, a.lambda_, rtol=1e-6,
                                       atol=1e-9)

        q_cold = q_warm = model.q_start
        for k in range(6):
            a, b = cold.step(q_cold, SQUEEZE), warm.step(q_warm, SQUEEZE)
            with self.subTest(rollout_step=k):
                assert_same(a, b)
            q_cold, q_warm = a.q_next, b.q_next
        warm.clear_warm_start()
        cold_iterations = warm_iterations = 0
        for k in range(6):
            u = SQUEEZE * (1.0 + 1e-3 * k)
            a, b = cold.step(model.q_start, u), warm.step(model.q_start, u)
            with self.subTest(command=k):
                assert_same(a, b)
            cold_iterations += a.iterations
            warm_iterations += b.iterations
        self.assertLess(warm_iterations, cold_iterations)

    def test_clear_warm_start_restores_the_cold_step(self):
        model = planar_hand()
        cold = contactplan.Simulator(model)
        warm = contactplan.Simulator(model, {"warm_start": True})
        q = model.q_start
        first = cold.step(q, SQUEEZE)
        warm.step(q, SQUEEZE)
        self.assertEqual(warm.step(q, SQUEEZE).iterations, 0)
        warm.clear_warm_start()
        again = warm.step(q, SQUEEZE)
        self.assertEqual(again.iterations, first.iterations)
        np.testing.assert_array_equal(again.q_next, first.q_next)


class OptionsTest(unittest.TestCase):

    def test_none_dict_and_object_options(self):
        model = planar_hand()
        self.assertEqual(contactplan.Simulator(model).options.cone, "pyramid")
        exact = contactplan.Simulator(model, {"mode": "exact", "kappa": 10.0})
        self.assertEqual(exact.options.mode, "exact")
        self.assertEqual(exact.options.kappa, 10.0)
        self.assertEqual(exact.options.cone, "pyramid")  # From the task.
        options = contactplan.SimulatorOptions(mode="exact", cone="icecream")
        self.assertEqual(contactplan.Simulator(model, options).options.cone,
                         "icecream")

    def test_invalid_options_raise_value_error(self):
        model = planar_hand()
        with self.assertRaisesRegex(ValueError, "mode"):
            contactplan.SimulatorOptions(mode="fast")
        with self.assertRaisesRegex(ValueError, "kappa"):
            contactplan.Simulator(model, {"kappa": -1.0})
        with self.assertRaisesRegex(ValueError, "bogus"):
            contactplan.Simulator(model, {"bogus": 1})
        options = contactplan.SimulatorOptions()
        with self.assertRaisesRegex(ValueError, "mass_scale"):
            options.mass_scale = float("nan")
        with self.assertRaises(ValueError):
            contactplan.Simulator(model, "exact")

    def test_option_values_of_the_wrong_type_raise_input_error(self):
        model = planar_hand()
        for key, value in (("kappa", "x"), ("mode", 1), ("warm_start", "x")):
            with self.subTest(key=key):
                with self.assertRaises(contactplan.InputError) as caught:
                    contactplan.Simulator(model, {key: value})
                self.assertEqual(caught.exception.field, f"options['{key}']")
        with self.assertRaises(contactplan.InputError):
            contactplan.batch_rollout(model, model.q_start[None],
                                      np.zeros((1, 1, model.nq_r)),
                                      options={"kappa": "x"})


class StepInputErrorTest(unittest.TestCase):

    def setUp(self):
        self.model = planar_hand()
        self.simulator = contactplan.Simulator(self.model)

    def test_wrong_length_raises_value_error_naming_the_argument(self):
        with self.assertRaisesRegex(ValueError, "'q'.*expected 7"):
            self.simulator.step(np.zeros(6), self.model.u_start)
        with self.assertRaisesRegex(ValueError, "'u'.*expected 4"):
            self.simulator.step_with_derivatives(self.model.q_start,
                                                 np.zeros(5))

    def test_non_finite_entries_raise_value_error(self):
        q = self.model.q_start
        q[1] = np.nan
        with self.assertRaisesRegex(ValueError, "ball.y.*not finite"):
            self.simulator.step(q, self.model.u_start)
        u = self.model.u_start
        u[0] = np.inf
        with self.assertRaisesRegex(ValueError, "left_j0"):
            self.simulator.step(self.model.q_start, u)

    def test_wrong_shape_or_type_raises_value_error(self):
        with self.assertRaisesRegex(ValueError, "shape"):
            self.simulator.step(self.model.q_start.reshape(1, 7),
                                self.model.u_start)
        with self.assertRaises(ValueError):
            self.simulator.step(["a"] * 7, self.model.u_start)
        with self.assertRaises(ValueError):
            self.simulator.step(None, self.model.u_start)

    def test_simulator_still_works_after_an_error(self):
        with self.assertRaises(ValueError):
            self.simulator.step(np.zeros(3), self.model.u_start)
        result = self.simulator.step(self.model.q_start, self.model.u_start)
        self.assertEqual(result.status, "solved")


if __name__ == "__main__":
    unittest.main()

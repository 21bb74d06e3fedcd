"""Task.load and Model: fields, shapes, dtypes, overrides and input errors."""

import pathlib
import unittest

import numpy as np

import contactplan
from common import PLANAR_HAND, SOURCE_DIR


class TaskLoadTest(unittest.TestCase):

    def test_model_dimensions_and_names_follow_the_task(self):
        task = contactplan.Task.load(PLANAR_HAND)
        model = task.model
        self.assertEqual(task.name, "planar_hand_ball")
        self.assertEqual(task.objects, ["ball"])
        self.assertEqual((model.nq, model.nv, model.nq_o, model.nv_o,
                          model.nq_r), (7, 7, 3, 3, 4))
        self.assertEqual(model.object_names, ["ball"])
        self.assertEqual(model.robot_joint_names, task.robot_joints)
        self.assertEqual(model.coordinate_names[:3],
                         ["ball.x", "ball.y", "ball.theta"])
        self.assertEqual(model.coordinate_names[3:], task.robot_joints)
        self.assertEqual(model.objects[0].kind, "planar")
        self.assertEqual([j.q_index for j in model.robot_joints],
                         [3, 4, 5, 6])
        self.assertEqual(model.task.name, task.name)

    def test_arrays_have_documented_shapes_and_dtypes(self):
        model = contactplan.Task.load(PLANAR_HAND).model
        for name, shape in [("q_start", (7,)), ("u_start", (4,)),
                            ("K_r", (4,)), ("gravity", (3,))]:
            array = getattr(model, name)
            self.assertEqual(array.shape, shape, name)
            self.assertEqual(array.dtype, np.float64, name)
            self.assertTrue(array.flags["C_CONTIGUOUS"], name)
        np.testing.assert_array_equal(model.q_start,
                                      [0, 0.25, 0, -0.1, -0.77, 0.1, 0.77])
        np.testing.assert_array_equal(model.u_start, model.q_start[3:])
        np.testing.assert_array_equal(model.K_r, [50, 25, 50, 25])
        np.testing.assert_array_equal(model.gravity, [0, -9.81, 0])

    def test_overrides_dict_and_strings_change_fields(self):
        task = contactplan.Task.load(
            str(PLANAR_HAND),
            overrides={"sim.h": 0.05, "sim.mode": "exact",
                       "start.q_r": [-0.2, -0.7, 0.2, 0.7],
                       "contact.robot_environment": True})
        self.assertEqual(task.sim.h, 0.05)
        self.assertEqual(task.model.h, 0.05)
        self.assertEqual(task.sim.mode, "exact")
        np.testing.assert_array_equal(task.model.q_start[3:],
                                      [-0.2, -0.7, 0.2, 0.7])
        same = contactplan.Task.load(PLANAR_HAND,
                                     ["sim.h=0.05", "sim.mode=exact"])
        self.assertEqual((same.sim.h, same.sim.mode), (0.05, "exact"))

    def test_numpy_scalars_and_0d_arrays_are_scalar_overrides(self):
        for value in (np.array(0.05), np.float64(0.05), np.array(0.05)[()]):
            with self.subTest(value=repr(value)):
                task = contactplan.Task.load(PLANAR_HAND, {"sim.h": value})
                self.assertEqual(task.sim.h, 0.05)
        task = contactplan.Task.load(
            PLANAR_HAND, {"sim.randomized_samples": np.array(16),
                          "sim.mode": np.array("exact")})
        self.assertEqual(task.sim.randomized_samples, 16)
        self.assertEqual(task.sim.mode, "exact")

    def test_path_like_is_accepted(self):
        task = contactplan.Task.load(pathlib.Path(PLANAR_HAND))
        self.assertTrue(task.file.endswith("planar_hand_ball.yaml"))
        self.assertTrue(pathlib.Path(task.model_file).exists())

    def test_every_task_in_the_repository_loads(self):
        for path in sorted((SOURCE_DIR / "tasks").glob("*.yaml")):
            with self.subTest(task=path.name):
                model = contactplan.Task.load(path).model
                self.assertEqual(model.q_start.shape, (model.nq,))
                self.assertEqual(len(model.coordinate_names), model.nq)


class TaskLoadErrorTest(unittest.TestCase):

    def test_missing_file_raises_value_error_naming_it(self):
        with self.assertRaises(ValueError) as caught:
            contactplan.Task.load("no/such/task.yaml")
        self.assertIsInstance(caught.exception, contactplan.InputError)
        self.assertIn("no/such/task.yaml", str(caught.exception))
        self.assertEqual(caught.exception.file, "no/such/task.yaml")

    def test_unknown_override_key_raises_value_error(self):
        with self.assertRaisesRegex(ValueError, "sim.bogus"):
            contactplan.Task.load(PLANAR_HAND, {"sim.bogus": 1})

    def test_invalid_override_value_raises_value_error(self):
        with self.assertRaisesRegex(ValueError, "sim.h") as caught:
            contactplan.Task.load(PLANAR_HAND, {"sim.h": -1.0})
        self.assertEqual(caught.exception.field, "sim.h")
        with self.assertRaisesRegex(ValueError, "sim.h"):
            contactplan.Task.load(PLANAR_HAND, {"sim.h": float("nan")})

    def test_malformed_overrides_raise_value_error(self):
        with self.assertRaises(ValueError):
            contactplan.Task.load(PLANAR_HAND, ["sim.h"])
        with self.assertRaises(ValueError):
            contactplan.Task.load(PLANAR_HAND, "sim.h=0.1")
        with self.assertRaises(ValueError):
            contactplan.Task.load(PLANAR_HAND, {1: 0.1})
        with self.assertRaises(ValueError):
            contactplan.Task.load(PLANAR_HAND, {"sim.h": object()})


class DocumentationTest(unittest.TestCase):

    def test_every_public_callable_has_a_docstring(self):
        for name in contactplan.__all__:
            item = getattr(contactplan, name)
            if name == "__version__":
                continue
            with self.subTest(name=name):
                self.assertTrue(item.__doc__, name)
            for attribute, member in vars(item).items() if isinstance(
                    item, type) else []:
                if attribute.startswith("_"):
                    continue
                if not callable(member) and not isinstance(member, property):
                    continue
                with self.subTest(name=f"{name}.{attribute}"):
                    self.assertTrue(getattr(member, "__doc__", None))
        for constructor in (contactplan.Simulator.__init__,
                            contactplan.SimulatorOptions.__init__):
            self.assertTrue(constructor.__doc__)


if __name__ == "__main__":
    unittest.main()

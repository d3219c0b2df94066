"""The package's messages: the bytes each call puts into a reply, and what
a tick, a welcome and an end become (docs/protocol.md). Run with
``python3 -m unittest discover -s python/tests``; with the environment
variable MARIE_TEST_NO_NUMPY=1 NumPy is hidden first, as if absent.
"""

import json
import math
import os
import sys
import unittest

if os.environ.get("MARIE_TEST_NO_NUMPY") == "1":
    sys.modules["numpy"] = None  # type: ignore[assignment]  # import numpy now fails

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import marie  # noqa: E402
from marie import calls  # noqa: E402


def frame(call):
    """The reply frame of one call, as the module sends it."""
    return marie.encode({"v": 1, "type": "reply", "seq": 7, "calls": [call]})


class Calls(unittest.TestCase):
    def test_bicycle_bytes(self):
        self.assertEqual(
            frame(calls.bicycle(2, 0.5, 0.5, curvature=0.25)),
            b'{"v":1,"type":"reply","seq":7,"calls":[{"call":"bicycle","length":2.0,'
            b'"velocity":0.5,"acceleration":0.5,"curvature":0.25,"curvature_rate":0.0}]}',
        )

    def test_wheelchair_bytes(self):
        self.assertEqual(
            frame(calls.wheelchair(0.3, angle=math.pi / 2)),
            b'{"v":1,"type":"reply","seq":7,"calls":[{"call":"wheelchair","length":0.0,'
            b'"angle":1.5707963267948966,"velocity":0.0,"acceleration":0.3,"turn_rate":0.0,'
            b'"turn_acceleration":0.0}]}',
        )

    def test_stop_reset_set_pose(self):
        self.assertEqual(calls.stop(), {"call": "stop", "acceleration": 0.0})
        self.assertEqual(calls.reset(), {"call": "reset", "exceptions": ["front", "rear", "left", "right", "following"]})
        self.assertEqual(calls.reset("bumpers")["exceptions"], ["front", "rear", "left", "right"])
        self.assertEqual(calls.reset(["following", "front"])["exceptions"], ["front", "following"])
        self.assertEqual(calls.reset(0x12)["exceptions"], ["rear", "following"])
        self.assertEqual(
            json.loads(frame(calls.set_pose(1, -2, 0.5)))["calls"][0],
            {"call": "set_pose", "x": 1.0, "y": -2.0, "theta": 0.5},
        )

    def test_pmc_calls(self):
        self.assertEqual(
            frame(calls.pmc_start(5)),
            b'{"v":1,"type":"reply","seq":7,"calls":[{"call":"pmc","fn":"start","axis_mask":5}]}',
        )
        self.assertEqual(
            calls.pmc_load_trajectory(2, "position", 20000, 4000, position=-1500, relative=True),
            {"call": "pmc", "fn": "load_trajectory", "axis": 2, "mode": "position",
             "acceleration": 20000.0, "velocity": 4000.0, "position": -1500, "relative": True},
        )
        self.assertEqual(
            calls.pmc_set_filter(1, 160, 2, 200, 1000, 0.001024),
            {"call": "pmc", "fn": "set_filter", "axis": 1, "kp": 160, "ki": 2, "kd": 200,
             "il": 1000, "derivative_interval": 0.001024},
        )
        self.assertEqual(calls.pmc_stop(0, "motor_off"), {"call": "pmc", "fn": "stop", "axis": 0, "kind": "motor_off"})
        self.assertEqual(calls.pmc_define_home(3), {"call": "pmc", "fn": "define_home", "axis": 3})
        self.assertEqual(calls.pmc_set_index_position(1)["fn"], "set_index_position")
        self.assertEqual(
            calls.pmc_set_breakpoint(0, 1 << 20),
            {"call": "pmc", "fn": "set_breakpoint", "axis": 0, "position": 1048576, "relative": False},
        )
        self.assertEqual(
            calls.pmc_set_position_error_limit(2, 32767, stop=True),
            {"call": "pmc", "fn": "set_position_error_limit", "axis": 2, "ticks": 32767, "stop": True},
        )
        self.assertEqual(calls.pmc_reset_status(1, 255)["bits"], 255)

    def test_refusals_name_the_field(self):
        cases = [
            (lambda: calls.bicycle(1, math.nan, 0.5), "bicycle: 'velocity' must be finite"),
            (lambda: calls.bicycle(math.inf, 0.5, 0.5), "bicycle: 'length' must be finite"),
            (lambda: calls.bicycle(1, "fast", 0.5), "bicycle: 'velocity' must be a number"),
            (lambda: calls.bicycle(1, True, 0.5), "bicycle: 'velocity' must be a number"),
            (lambda: calls.set_pose(0, 0, -math.inf), "set_pose: 'theta' must be finite"),
            (lambda: calls.pmc_start(0), "pmc start: 'axis_mask' must be in [1, 15]"),
            (lambda: calls.pmc_start(16), "pmc start: 'axis_mask' must be in [1, 15]"),
            (lambda: calls.pmc_define_home(4), "pmc define_home: 'axis' must be in [0, 3]"),
            (lambda: calls.pmc_set_filter(0, 32768, 0, 0, 0, 0.001), "'kp' must be in [0, 32767]"),
            (lambda: calls.pmc_set_filter(0, 1.5, 0, 0, 0, 0.001), "'kp' must be an integer"),
            (lambda: calls.pmc_load_trajectory(0, "torque", 1, 1), "'mode' must be one of position, velocity"),
            (lambda: calls.pmc_load_trajectory(0, "position", 1, 1, position=2**31), "'position' must be in"),
            (lambda: calls.pmc_stop(0, "hard"), "'kind' must be one of smooth, abrupt, motor_off"),
            (lambda: calls.pmc_reset_status(0, 256), "'bits' must be in [0, 255]"),
            (lambda: calls.reset(["nose"]), "unknown name 'nose'"),
            (lambda: calls.reset(32), "mask 32 outside 0..31"),
        ]
        for fn, text in cases:
            with self.assertRaises(ValueError) as cm:
                fn()
            self.assertIn(text, str(cm.exception))

    def test_numpy_scalars_are_numbers(self):
        if not marie.HAVE_NUMPY:
            self.skipTest("NumPy hidden")
        import numpy as np

        self.assertEqual(calls.bicycle(np.float64(1.5), np.float32(0.5), 1)["length"], 1.5)


class Frames(unittest.TestCase):
    def test_encode_refuses_nan_and_size(self):
        with self.assertRaises(marie.ProtocolError):
            marie.encode({"v": 1, "type": "reply", "seq": 0, "x": math.nan})
        with self.assertRaises(marie.ProtocolError) as cm:
            marie.encode({"v": 1, "type": "reply", "seq": 0, "log": "x" * marie.MAX_BYTES})
        self.assertIn("over the limit of 65536", str(cm.exception))

    def test_decode_checks(self):
        for bad, text in [
            (b"[1]", "not a JSON object"),
            (b'{"v":2,"type":"tick"}', "protocol version 2"),
            (b'{"v":true,"type":"tick"}', "protocol version True"),
            (b'{"v":1}', "no 'type'"),
            (b'{"v":1,"type":"tick","x":NaN}', "NaN and infinity are refused"),
            (b'{"v":1,', "not JSON"),
            (b'\xff{"v":1}', "not UTF-8"),
        ]:
            with self.assertRaises(marie.ProtocolError) as cm:
                marie.decode(bad)
            self.assertIn(text, str(cm.exception))
        with self.assertRaises(marie.ProtocolError):
            marie.decode(b" " * (marie.MAX_SERVER_BYTES + 1))


TICK = {
    "v": 1, "type": "tick", "seq": 3, "tick": 0.3, "now": 0.32,
    "pose": {"x": 1.5, "y": -0.25, "theta": 0.125, "v": 0.5, "omega": 0.0625, "time": 0.3},
    "status": {"time": 0.3, "speed": 0.5, "acceleration": 0, "curvature": 0.125,
               "turn_rate": 0.0625, "remaining": 1.75, "knuckle_angle": 0.08,
               "segment_active": True, "exceptions": ["front", "following"], "bumpers": ["front"]},
    "events": [{"t": 0.29, "kind": "bumper", "zone": 0, "axis": -1, "detail": "front bumper"},
               {"t": 0.3, "kind": "following_error", "zone": -1, "axis": 2, "detail": "steer"}],
    "events_lost": 2,
    "sensors": {
        "sonar3": {"robot": "cart1", "sensor": "sonar3", "type": "sonar", "t": 0.25,
                   "mount": {"x": 0.8, "y": 0.1, "z": 0.3, "yaw": 0.2617993878},
                   "range": None, "threshold": 0.01, "nechoes": 0},
        "sonar4": {"robot": "cart1", "sensor": "sonar4", "type": "sonar", "t": 0.25,
                   "mount": {"x": 0.8, "y": 0, "z": 0.3, "yaw": 0},
                   "range": 1.234, "threshold": 0.01, "nechoes": 2},
        "laser": {"robot": "cart1", "sensor": "laser", "type": "laser", "t": 0.2,
                  "mount": {"x": 0.5, "y": 0, "z": 0.4, "yaw": 0},
                  "ranges": [1.5, None, 2.25], "intensities": [0.5, 0, 1],
                  "angles": [-0.1, 0, 0.1]},
        "front": {"robot": "cart1", "sensor": "front", "type": "collision", "t": 0.3,
                  "mount": {"x": 0, "y": 0, "z": 0, "yaw": 0}, "zone": "front",
                  "contact": True, "obstacle": "box1", "other_robot": None},
    },
    "pmc": [{"axis": 0, "position": 120, "desired_position": 125, "velocity": 1000.5,
             "desired_velocity": 1001, "integration_sum": -3, "output": 0.25, "status": 128,
             "index_position": 7,
             "filter": {"kp": 160, "ki": 2, "kd": 200, "il": 1000, "derivative_interval": 0.001024}}],
    "truth": {"x": 1.51, "y": -0.24, "theta": 0.12, "v": 0.49, "omega": 0.06,
              "steer_left": 0.1, "steer_right": 0.09, "contact": True},
    "refused": [{"index": 1, "call": "bicycle", "code": -2, "error": "blocked by the front bumper"}],
}


class Ticks(unittest.TestCase):
    def setUp(self):
        self.t = marie.Tick.from_json(marie.decode(json.dumps(TICK).encode()))

    def test_times_pose_status(self):
        t = self.t
        self.assertEqual((t.seq, t.tick, t.now), (3, 0.3, 0.32))
        self.assertEqual(t.pose, marie.Pose(1.5, -0.25, 0.125, 0.5, 0.0625, 0.3))
        self.assertEqual(t.status.remaining, 1.75)
        self.assertTrue(t.status.segment_active)
        self.assertEqual(t.status.exceptions, ("front", "following"))
        self.assertEqual(t.status.bumpers, ("front",))

    def test_events(self):
        t = self.t
        self.assertEqual(len(t.events), 2)
        self.assertEqual((t.events[0].kind, t.events[0].zone, t.events[0].zone_name), ("bumper", 0, "front"))
        self.assertEqual((t.events[1].axis, t.events[1].zone_name), (2, None))
        self.assertEqual(t.events_lost, 2)

    def test_sensors(self):
        s = self.t.sensors
        self.assertEqual(s["sonar3"].range, math.inf)  # no echo: null
        self.assertEqual(s["sonar4"].range, 1.234)
        self.assertEqual(s["sonar4"].nechoes, 2)
        self.assertEqual(s["sonar3"].mount, marie.Mount(0.8, 0.1, 0.3, 0.2617993878))
        laser = s["laser"]
        self.assertEqual(list(laser.ranges), [1.5, math.inf, 2.25])
        self.assertEqual(list(laser.angles), [-0.1, 0.0, 0.1])
        if marie.HAVE_NUMPY:
            import numpy as np

            self.assertIsInstance(laser.ranges, np.ndarray)
            self.assertEqual(laser.ranges.dtype, np.float64)
            self.assertEqual(int(np.isinf(laser.ranges).sum()), 1)
        else:
            self.assertIsInstance(laser.ranges, tuple)
        self.assertEqual((s["front"].zone, s["front"].contact, s["front"].obstacle), ("front", True, "box1"))

    def test_pmc_truth_refused(self):
        a = self.t.pmc[0]
        self.assertEqual((a.position, a.desired_position, a.status, a.index_position), (120, 125, 128, 7))
        self.assertEqual(a.filter, marie.Filter(160, 2, 200, 1000, 0.001024))
        self.assertEqual(self.t.truth.steer_right, 0.09)
        self.assertTrue(self.t.truth.contact)
        r = self.t.refused[0]
        self.assertEqual((r.index, r.call, r.code), (1, "bicycle", -2))

    def test_absent_parts(self):
        t = marie.Tick.from_json({"v": 1, "type": "tick", "seq": 0, "tick": 0, "now": 0})
        self.assertIsNone(t.pose)
        self.assertIsNone(t.status)
        self.assertEqual((t.events, t.sensors, t.pmc, t.refused), ((), {}, (), ()))

    def test_bad_ticks_name_the_field(self):
        for patch, text in [
            ({"seq": "3"}, "tick: 'seq' is not an integer"),
            ({"now": None, "tick": "x"}, "tick: 'tick' is not a number"),
            ({"pose": {"x": 0, "y": 0}}, "pose: no 'theta'"),
            ({"events": [{"t": 0}]}, "tick: events[0]: no 'kind'"),
            ({"status": {"segment_active": 1}}, "status: 'segment_active' is not true or false"),
            ({"sensors": {"laser": [1.5]}}, "tick: sensors: 'laser' is not an object"),
        ]:
            d = dict(TICK, **patch)
            with self.assertRaises(marie.ProtocolError) as cm:
                marie.Tick.from_json(d)
            self.assertIn(text, str(cm.exception))
        # A reading is made when it is first asked for: its faults show then.
        for ranges, text in [([1, "a"], "'ranges'[1] is not a number: 'a'"),
                             ([1, True], "'ranges'[1] is not a number: True")]:
            t = marie.Tick.from_json(dict(TICK, sensors={"laser": {"type": "laser", "ranges": ranges}}))
            self.assertEqual(list(t.sensors), ["laser"])
            with self.assertRaises(marie.ProtocolError) as cm:
                t.sensors["laser"]
            self.assertIn("sensors: 'laser': " + text, str(cm.exception))

    def test_welcome_and_end(self):
        w = marie.Welcome.from_json({
            "v": 1, "type": "welcome", "name": "traj", "robot": "cart1", "robot_index": 0,
            "rate": 10, "latency": 0.1, "phase": 0, "physics_dt": 0.001, "duration": 20,
            "seed": 1, "vcart_period": 0.01, "pmc_sample_period": 0.000256,
            "sensors": [{"name": "laser", "kind": "laser", "x": 0.75, "y": 0, "z": 0.3, "yaw": 0},
                        {"name": "sonar0", "kind": "sonar"}],
            "outline": [[-0.2, -0.3], [0.8, -0.3], [0.8, 0.3], [-0.2, 0.3]],
            "limits": {"max_speed": 1.5, "max_curvature": 1.0772},
            "subscribe": ["pose", "status", "events"], "truth": False})
        self.assertEqual((w.name, w.robot, w.rate, w.latency, w.vcart_period), ("traj", "cart1", 10.0, 0.1, 0.01))
        self.assertEqual([s.name for s in w.sensors], ["laser", "sonar0"])
        self.assertEqual((w.sensors[0].mount.x, w.sensors[0].mount.z), (0.75, 0.3))
        self.assertIsNone(w.sensors[1].mount)
        self.assertEqual(w.outline[1], (0.8, -0.3))
        self.assertEqual(w.limits["max_speed"], 1.5)
        with self.assertRaises(marie.ProtocolError):
            marie.Welcome.from_json({"name": "x", "outline": [[0, "a"]]})
        self.assertEqual(w.subscribe, ("pose", "status", "events"))
        e = marie.End.from_json({"v": 1, "type": "end", "reason": "fault", "time": 4.5})
        self.assertEqual((e.reason, e.time), ("fault", 4.5))


if __name__ == "__main__":
    unittest.main()

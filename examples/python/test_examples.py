"""The robot-behaviour examples against the real pmf-server, on real photos.

Run by ctest (label integration) with Debian's /usr/bin/python3
(python3-grpcio, python3-opencv). Starts build/bin/pmf-server on
127.0.0.1:0 with a temporary data dir, runs each example as a robot team
would (a subprocess with --server), and asserts what it prints against
labels.txt, what a person sees in the photos.

Environment (ctest sets them; the defaults suit a run by hand):
  PMF_SERVER_BIN       pmf-server              (default <repo>/build/bin/pmf-server)
  PMF_RECORD_TURN_BIN  pmf-record-turn         (default <repo>/build/bin/pmf-record-turn)
  PMF_PYTHON_DIR       the generated stubs     (default <repo>/build/python)
  PMF_CACHE_DIR        the data, as in scripts/setup
"""

import os
import pathlib
import re
import shlex
import subprocess
import sys
import tempfile
import time
import unittest

import cv2
import numpy

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(REPO / "tests" / "integration"))
from python_interop_test import PmfServer, cache_root  # noqa: E402

STARTUP_TIMEOUT_S = 120.0  # [s] the server loads its models before serving
EXAMPLE_TIMEOUT_S = 300.0  # [s] one example run; registering a turn takes ~15 s here
# [s] A bad input path must end an example at once; waiting out a call's
# deadline (30 s by default) is a hang. Python, gRPC and OpenCV load in
# ~1.3 s on an idle 2-core machine; 15 s leaves room for a machine shared with
# builds (load 8 on 2 cores: about 4x that; at 5 s this test failed once at
# load ~7, output not kept, and this bound is the part of it load alone can
# break) while staying clear of the 30 s deadline it tells apart.
BAD_INPUT_TIMEOUT_S = 15.0


def load_labels():
    labels = {}
    for line in (HERE / "labels.txt").read_text().splitlines():
        if line.strip() and not line.lstrip().startswith("#"):
            words = shlex.split(line)
            labels.setdefault(words[0], []).append(words[1:])
    return labels


LABELS = load_labels()
DATA = cache_root() / "data"


class ExamplesTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        cls._dir = tempfile.TemporaryDirectory(prefix="pmf-examples-")
        cls.work = pathlib.Path(cls._dir.name)
        binary = os.environ.get("PMF_SERVER_BIN", str(REPO / "build" / "bin" / "pmf-server"))
        cls.server = PmfServer(binary, cls.work)
        try:
            cls.address = f"127.0.0.1:{cls.server.wait_for_port(STARTUP_TIMEOUT_S)}"
        except BaseException:
            cls.server.stop()
            cls._dir.cleanup()
            raise

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        cls._dir.cleanup()

    def run_example(self, script, *args):
        """The example's stdout lines; fails the test on a non-zero exit."""
        env = dict(os.environ)
        env["PYTHONPATH"] = os.environ.get("PMF_PYTHON_DIR", str(REPO / "build" / "python"))
        result = subprocess.run(
            [sys.executable, str(HERE / script), "--server", self.address, *map(str, args)],
            capture_output=True, text=True, timeout=EXAMPLE_TIMEOUT_S, env=env, check=False)
        self.assertEqual(result.returncode, 0,
                         f"{script} failed:\n{result.stderr}\nserver:\n{self.server.log_tail()}")
        print(f"$ {script} ...\n{result.stdout}", end="")
        return result.stdout.splitlines()

    def run_bad_input(self, bad_path, script, *args):
        """Runs an example given a bad file or folder: it must fail at once, saying why in one line."""
        env = dict(os.environ)
        env["PYTHONPATH"] = os.environ.get("PMF_PYTHON_DIR", str(REPO / "build" / "python"))
        command = [sys.executable, str(HERE / script), "--server", self.address, *map(str, args)]
        start = time.monotonic()
        try:
            result = subprocess.run(command, capture_output=True, text=True, env=env,
                                    timeout=BAD_INPUT_TIMEOUT_S, check=False)
        except subprocess.TimeoutExpired:
            self.fail(f"{shlex.join(command)}: still running after {BAD_INPUT_TIMEOUT_S:g} s")
        elapsed = time.monotonic() - start
        lines = result.stderr.strip().splitlines()
        print(f"$ {script} ... {bad_path.name}: exit {result.returncode} in {elapsed:.1f} s: "
              f"{result.stderr.strip()}")
        self.assertNotEqual(result.returncode, 0, shlex.join(command))
        self.assertEqual(len(lines), 1, f"{shlex.join(command)}: one line, got:\n{result.stderr}")
        self.assertTrue(lines[0].startswith(f"{script}: cannot read {bad_path}"), lines[0])
        self.assertEqual(result.stdout, "", "nothing done before the input was checked")

    def bad_images(self):
        """A missing file, a folder where a file should be (root reads a mode-000 file, so
        that is the unreadable file here), and a text file that is no image."""
        bad = self.work / "bad"
        (bad / "folder.jpg").mkdir(parents=True, exist_ok=True)
        (bad / "notes.jpg").write_text("not an image\n")
        return [bad / "missing.jpg", bad / "folder.jpg", bad / "notes.jpg"]

    def test_a_bad_image_path_stops_each_example_at_once(self):
        good = DATA / "face-api" / "sample1.jpg"
        for bad in self.bad_images():
            with self.subTest(bad=bad.name):
                self.run_bad_input(bad, "describe_room.py", good, bad)
                self.run_bad_input(bad, "who_wants_to_talk.py", good, bad)
                self.run_bad_input(bad, "go_to_caller.py", good, bad)
                self.run_bad_input(bad, "greet_guests.py", good, bad)
                self.run_bad_input(bad, "greet_guests.py", "--learn", f"Ada={bad}", good)

    def turn_dir(self, name, colour=True, depth="16-bit"):
        """A one-frame turn folder: frame.png (a real photo, or text) and its frame.depth.png
        (16-bit millimetres, 8-bit, or none)."""
        folder = self.work / "turns" / name
        folder.mkdir(parents=True, exist_ok=True)
        photo = cv2.imread(str(DATA / "opencv" / "basketball1.png"))
        self.assertIsNotNone(photo, "run scripts/setup")
        if colour:
            cv2.imwrite(str(folder / "frame.png"), photo)
        else:
            (folder / "frame.png").write_text("not an image\n")
        height, width = photo.shape[:2]
        if depth == "16-bit":
            cv2.imwrite(str(folder / "frame.depth.png"),
                        numpy.full((height, width), 1000, numpy.uint16))
        elif depth == "8-bit":
            cv2.imwrite(str(folder / "frame.depth.png"), numpy.full((height, width), 1, numpy.uint8))
        return folder

    def test_a_bad_turn_or_frame_stops_follow_target_at_once(self):
        good = self.turn_dir("good")
        turns = self.work / "turns"
        (turns / "empty").mkdir(parents=True, exist_ok=True)
        not_an_image = self.turn_dir("not-an-image", colour=False)
        no_depth = self.turn_dir("no-depth", depth=None)
        eight_bit = self.turn_dir("8-bit-depth", depth="8-bit")
        # (TURN_DIR, the file or folder the message must name)
        cases = [(turns / "missing", turns / "missing"), (turns / "empty", turns / "empty"),
                 (not_an_image, not_an_image / "frame.png"),
                 (no_depth, no_depth / "frame.depth.png"),
                 (eight_bit, eight_bit / "frame.depth.png")]
        for turn, named in cases:
            with self.subTest(turn=turn.name):
                self.run_bad_input(named, "follow_target.py", "--register", "floral shirt", turn)
        for bad in self.bad_images():
            with self.subTest(frame=bad.name):
                self.run_bad_input(bad, "follow_target.py", "--register", "floral shirt", good,
                                   good / "frame.png", bad)
                self.run_bad_input(bad, "follow_target.py", "--model", "any", bad)

    def test_greets_the_learned_guest_by_name(self):
        for photo, x, y, w, h, name in LABELS["greet"]:
            image = cv2.imread(str(DATA / photo))
            self.assertIsNotNone(image, f"{DATA / photo}: run scripts/setup")
            x, y, w, h = map(int, (x, y, w, h))
            alone = self.work / f"{name}-alone.jpg"
            cv2.imwrite(str(alone), image[y:y + h, x:x + w])
            mirrored = self.work / f"mirrored-{pathlib.Path(photo).name}"
            cv2.imwrite(str(mirrored), cv2.flip(image, 1))
            lines = self.run_example("greet_guests.py", "--learn", f"{name}={alone}", mirrored)
            self.assertTrue(lines[0].startswith(f"learned {name} "), lines)
            greetings = [line.split(": ", 1)[1] for line in lines[1:]]
            # Left to right: she is the rightmost person in the mirrored photo.
            self.assertEqual(greetings[-1], f"Hello, {name}!", lines)
            self.assertNotIn(f"Hello, {name}!", greetings[:-1], "one guest greeted once")

    def test_describes_the_people_left_to_right(self):
        for photo, count, leftmost, rightmost in LABELS["describe"]:
            lines = self.run_example("describe_room.py", DATA / photo)
            self.assertEqual(lines[0], f"I see {count} people.", lines)
            people = lines[1:]
            self.assertEqual(len(people), int(count), lines)
            self.assertTrue(people[0].startswith("On my left: "), people)
            self.assertTrue(people[-1].startswith("On my right: "), people)
            for words, sentence in ((leftmost, people[0]), (rightmost, people[-1])):
                for word in words.split(","):
                    self.assertIn(word, sentence)
            for line in people:
                self.assert_the_robots_point_of_view(line)

    def assert_the_robots_point_of_view(self, line):
        """The robot speaks: it is "me", never "you", and the side its line starts
        with is the side its sentence names."""
        self.assertNotRegex(line, r"\byou", "one point of view, the robot's")
        prefix, sentence = line.split(": ", 1)
        said = {"On my left": "on my left", "On my right": "on my right"}.get(prefix)
        if said is None:
            self.assertEqual(prefix, "Ahead of me", line)
            self.assertNotRegex(sentence, r"on my (left|right)", line)
        else:
            self.assertIn(said, sentence, line)

    def test_goes_to_the_person_who_calls(self):
        for photo, side in LABELS["caller"]:
            lines = self.run_example("go_to_caller.py", DATA / photo)
            bearings = [float(m.group(1)) for m in
                        (re.search(r"calling: .* at ([+-]\d+) deg", line) for line in lines) if m]
            # One caller, on that side (bearing > 0 is the robot's, the image's,
            # left), and the robot turns toward her.
            self.assertEqual(len(bearings), 1, lines)
            self.assertEqual(bearings[0] < 0, side == "right", f"no caller on the {side}: {lines}")
            turn = re.search(r"turn ([+-]\d+) deg, then drive \d+\.\d\d m", lines[-1])
            self.assertTrue(turn, lines)
            self.assertEqual(float(turn.group(1)) < 0, side == "right", lines)
        photos = [DATA / photo for photo in LABELS["nobody"][0]]
        lines = self.run_example("go_to_caller.py", *photos)
        self.assertEqual(lines, [f"{p.name}: nobody is calling" for p in photos])

    def test_lists_who_wants_to_talk(self):
        for photo, count in LABELS["talk"]:
            lines = self.run_example("who_wants_to_talk.py", DATA / photo)
            noun = "person wants" if count == "1" else "people want"
            self.assertIn(f"{count} {noun} to talk:", lines)
            listed = [line for line in lines if line.startswith("  zone ")]
            self.assertEqual(len(listed), int(count), lines)
            for line in listed:
                self.assertIn("looking at me", line)
                self.assertNotRegex(line, r"\byou", "one point of view, the robot's")

    def record_turn(self, *args):
        """pmf-record-turn's exit code, stdout and stderr."""
        tool = os.environ.get("PMF_RECORD_TURN_BIN", str(REPO / "build" / "bin" / "pmf-record-turn"))
        result = subprocess.run([tool, *map(str, args)], capture_output=True, text=True,
                                timeout=120, check=False)
        return result.returncode, result.stdout, result.stderr

    def recorded(self):
        """The demonstration turn (pmf-record-turn demo), made once."""
        recorded = self.work / "recorded"
        if not (recorded / "stereo" / "calibration.yml").exists():
            code, _, stderr = self.record_turn("demo", recorded)
            self.assertEqual(code, 0, stderr)
        return recorded

    def test_record_turn_prints_its_usage_and_rejects_bad_arguments(self):
        code, stdout, stderr = self.record_turn("--help")
        self.assertEqual((code, stderr), (0, ""))
        self.assertTrue(stdout.startswith("usage: pmf-record-turn"), stdout)
        code, stdout, _ = self.record_turn("demo", "--help")
        self.assertEqual(code, 0)
        self.assertTrue(stdout.startswith("usage: pmf-record-turn"), stdout)
        missing = self.work / "no-such-folder"
        (self.work / "not-yaml.yml").write_text("not a calibration\n")
        for args, message in (
                ((), "which command?"),
                ((self.work / "out",), f"unknown command '{self.work / 'out'}'"),
                (("demo",), "demo takes OUT_DIR"),
                (("stereo", "--fast"), "unknown option '--fast'"),
                (("calibrate", "--board", "9by6", missing, missing, "c.yml"), "--board takes"),
                (("stereo", missing / "c.yml", missing, missing, self.work / "t"),
                 f"stereo calibration file {missing / 'c.yml'} not found"),
                (("stereo", self.work / "not-yaml.yml", missing, missing, self.work / "t"),
                 f"stereo calibration {self.work / 'not-yaml.yml'} is not OpenCV FileStorage YAML"),
                (("stereo", self.recorded() / "stereo" / "calibration.yml", missing, missing,
                  self.work / "t"), f"cannot read {missing}: No such file or directory"),
                (("demo", self.work / "not-yaml.yml"), "cannot make folder")):
            with self.subTest(args=args):
                code, stdout, stderr = self.record_turn(*args)
                self.assertNotEqual(code, 0, stderr)
                self.assertEqual(stdout, "")
                self.assertTrue(stderr.startswith(f"pmf-record-turn: {message}"), stderr)
                self.assertEqual(len(stderr.splitlines()), 1, f"one line: {stderr}")

    def test_registers_a_turn_made_from_a_stereo_pair(self):
        # The documented route (docs/following.md, "Recording a turn"): a stereo
        # recording -> pmf-record-turn stereo -> follow_target.py --register.
        stereo = self.recorded() / "stereo"
        turn = self.work / "from-stereo"
        code, stdout, stderr = self.record_turn("stereo", stereo / "calibration.yml",
                                                stereo / "left", stereo / "right", turn)
        self.assertEqual(code, 0, stderr)
        self.assertRegex(stdout, rf"^36 frames in {re.escape(str(turn))}, \d+ % of the pixels")
        depth = cv2.imread(str(turn / "frame100.depth.png"), cv2.IMREAD_UNCHANGED)
        self.assertEqual((depth.dtype.name, depth.ndim), ("uint16", 2))
        # The shirt is 1 m away (1000 mm) in the middle of the first frame, facing the camera.
        centre = depth[200:280, 280:360]
        self.assertAlmostEqual(float(numpy.median(centre[centre > 0])), 1000.0, delta=30.0)
        lines = self.run_example("follow_target.py", "--register", "shirt from stereo", turn)
        match = re.match(r"^registered shirt from stereo: model [0-9a-f-]{36} \((\d+) model", lines[0])
        self.assertTrue(match, lines)
        self.assertGreaterEqual(int(match.group(1)), 10, "most of the turn's front half is kept")

    def test_follows_the_registered_target_then_stops(self):
        recorded = self.recorded()
        for photo, side in LABELS["target"]:
            scene = recorded / "scene" / (pathlib.Path(photo).stem + ".png")
            gone = recorded / "scene" / "messi5.png"
            lines = self.run_example("follow_target.py", "--register", "floral shirt",
                                     recorded / "turn", *[scene] * 4, *[gone] * 16)
            self.assertRegex(lines[0], r"^registered floral shirt: model [0-9a-f-]{36} ")
            answers = [re.match(r"t [\d.]+ s  (\w+) .*v (-?[\d.]+) m/s", line) for line in lines[1:]]
            self.assertTrue(all(answers), lines)
            states = [a.group(1) for a in answers]
            speeds = [float(a.group(2)) for a in answers]
            self.assertEqual(states[:4], ["FOUND"] * 4, lines)
            for line in lines[1:5]:
                y = float(re.search(r"target \([\d.]+, ([+-][\d.]+)\) m", line).group(1))
                self.assertEqual(y < 0, side == "right", f"he stands on the {side}: {line}")
            self.assertGreater(speeds[3], 0.0, "2 m away: drive towards him")
            self.assertEqual(states[4], "PREDICTED", "gone: drive to where he was heading")
            self.assertEqual(states[-1], "LOST")
            self.assertEqual(speeds[-1], 0.0, "stopped after losing him")


if __name__ == "__main__":
    unittest.main(verbosity=2)

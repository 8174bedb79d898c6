"""The robot-behaviour examples against the real pmf-server, on real photos.

Run by ctest (label integration) with Debian's /usr/bin/python3
(python3-grpcio, python3-opencv). Starts build/bin/pmf-server on
127.0.0.1:0 with a temporary data dir, runs each example as a robot team
would (a subprocess with --server), and asserts what it prints against
labels.txt, what a person sees in the photos.

Environment (ctest sets them; the defaults suit a run by hand):
  PMF_SERVER_BIN       pmf-server              (default <repo>/build/bin/pmf-server)
  PMF_RECORD_TURN_BIN  pmf-record-turn         (default <repo>/build/tests/pmf-record-turn)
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
import unittest

import cv2

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(REPO / "tests" / "integration"))
from python_interop_test import PmfServer, cache_root  # noqa: E402

STARTUP_TIMEOUT_S = 120.0  # [s] the server loads its models before serving
EXAMPLE_TIMEOUT_S = 300.0  # [s] one example run; registering a turn takes ~15 s here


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
                self.assertIn("looking at you", line)

    def test_follows_the_registered_target_then_stops(self):
        tool = os.environ.get("PMF_RECORD_TURN_BIN", str(REPO / "build" / "tests" / "pmf-record-turn"))
        recorded = self.work / "recorded"
        subprocess.run([tool, str(recorded)], check=True, capture_output=True, timeout=120)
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

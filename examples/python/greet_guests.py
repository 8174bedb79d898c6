#!/usr/bin/env python3
"""Greet known guests by name.

    greet_guests.py [--learn NAME=PHOTO]... IMAGE... [--server ADDR]

--learn teaches the server a guest's face first (LearnFace: the one usable
face in PHOTO gets NAME; the gallery keeps it in the server's data dir, so a
guest is learned once, not every run). Then each IMAGE, a frame of the
robot's camera, goes to Analyze with the face stage, and every person whose
face the gallery knows by name is greeted:

    frame1.jpg: Hello, Ada!
    frame1.jpg: (someone whose face I cannot see well enough yet)

On the robot, IMAGE is a camera frame and print() is the robot's speech
(NAOqi: ALTextToSpeech.say). A guest seen again within a minute is not
greeted twice.
"""

import argparse
import pathlib
import sys

import grpc

import pmf_robot
from pmf_robot import common_pb2, people_service_pb2

REGREET_AFTER_FRAMES = 600  # ~1 min at 10 Hz: greet the same guest again after this


def guests(learn_args):
    """(name, photo path, photo bytes) of each --learn NAME=PHOTO, every photo read."""
    found = []
    for item in learn_args:
        name, sep, photo = item.partition("=")
        if not sep or not name or not photo:
            pmf_robot.fail(f"--learn takes NAME=PHOTO, not {item!r}", code=2)
        found.append((name, photo, pmf_robot.read_image(photo)))
    return found


def learn(stub, options, name, photo, image):
    request = people_service_pb2.LearnFaceRequest(
        name=name, image=common_pb2.ImageData(encoded=image))
    try:
        identity = stub.LearnFace(request, **options)
    except grpc.RpcError as error:
        pmf_robot.fail(f"cannot learn {name} from {photo}: {error.code().name}: {error.details()}")
    print(f"learned {identity.name} ({identity.identity_id}, "
          f"{identity.num_embeddings} embeddings)")


def greetings(response):
    """What to say for one frame: a line per person, known guests by name."""
    lines = []
    for person in sorted(response.people, key=lambda p: p.bbox.x):
        if not person.HasField("face"):
            lines.append(("", "(someone whose face I cannot see well enough yet)"))
        elif person.face.name:
            lines.append((person.face.identity_id, f"Hello, {person.face.name}!"))
        else:
            lines.append(("", "Hello! I don't think we have met."))
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    pmf_robot.add_server_arguments(parser)
    parser.add_argument("--learn", action="append", default=[], metavar="NAME=PHOTO",
                        help="learn the face in PHOTO as NAME before greeting")
    parser.add_argument("images", nargs="*", help="camera frames (JPEG or PNG)")
    args = parser.parse_args()
    # Every photo and frame is read before the first call: a bad path stops here.
    to_learn = guests(args.learn)
    images = pmf_robot.read_images(args.images)
    stub = pmf_robot.people_stub(pmf_robot.connect(args))
    options = pmf_robot.call_options(args)
    for name, photo, image in to_learn:
        learn(stub, options, name, photo, image)

    last_greeted = {}  # identity id -> frame index
    for index, (path, image) in enumerate(zip(args.images, images)):
        request = people_service_pb2.AnalyzeRequest(
            image=image, features=[common_pb2.FEATURE_FACE])
        try:
            response = stub.Analyze(request, **options)
        except grpc.RpcError as error:
            pmf_robot.call_failed(error)
        for identity, line in greetings(response):
            if identity and index - last_greeted.get(identity, -REGREET_AFTER_FRAMES) < \
                    REGREET_AFTER_FRAMES:
                continue  # greeted a moment ago
            if identity:
                last_greeted[identity] = index
            print(f"{pathlib.Path(path).name}: {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Describe the people in the room.

    describe_room.py IMAGE... [--server ADDR]

Each IMAGE (a camera frame) goes through StreamAnalyze on one stream, so the
server's tracker gathers the people over the frames; then ListTrackedPeople
and DescribePerson turn each tracked person into a sentence, left to right
as the robot sees them:

    I see 3 people.
    On my left: a person in a black shirt and maroon trousers, sitting, looking at
    me, 2.1 metres ahead of me, slightly on my left
    Ahead of me: a person in a black shirt and dark gray trousers, 2.5 metres ahead of me

The robot speaks, so everything is said from its point of view: "me" is the
robot and "my left" is the robot's (the image's) left. Positions are the
robot frame's (x forward, y left, metres; bearing > 0 on the robot's left),
from one camera parallel to the ground.
"""

import argparse
import math
import sys
import uuid

import grpc

import pmf_robot
from pmf_robot import people_service_pb2

# [deg] People within this bearing of the optical axis are "ahead of me": the
# server's own limit for its sentence's "ahead of me" (docs/api.md, DescribePerson).
AHEAD_DEG = 8.0


def side(bearing_rad):
    """Where the person is, from the robot's point of view (bearing > 0: its left)."""
    degrees = math.degrees(bearing_rad)
    if degrees >= AHEAD_DEG:
        return "On my left"
    if degrees <= -AHEAD_DEG:
        return "On my right"
    return "Ahead of me"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    pmf_robot.add_server_arguments(parser)
    parser.add_argument("images", nargs="+", help="camera frames (JPEG or PNG), in order")
    args = parser.parse_args()
    images = pmf_robot.read_images(args.images)  # a bad path stops here, not mid-stream
    stub = pmf_robot.people_stub(pmf_robot.connect(args))
    stream_id = f"describe-room-{uuid.uuid4()}"  # a tracker of our own
    options = pmf_robot.call_options(args, stream_id)  # every call is on this stream
    try:
        for _ in stub.StreamAnalyze(pmf_robot.stream_requests(images, stream_id), **options):
            pass  # the tracker keeps what we need; the answers are read below
        tracked = stub.ListTrackedPeople(
            people_service_pb2.ListTrackedPeopleRequest(stream_id=stream_id), **options).people
        # Left to right as the robot sees them: bearing from large (left) to small.
        people = sorted(tracked, key=lambda p: -p.last_seen_as.position.bearing)
        print(f"I see {len(people)} {'person' if len(people) == 1 else 'people'}.")
        for person in people:
            sentence = pmf_robot.describe(stub, options, stream_id, person.track_id)
            print(f"{side(person.last_seen_as.position.bearing)}: {sentence}")
        stub.ResetTracker(people_service_pb2.ResetTrackerRequest(stream_id=stream_id), **options)
    except grpc.RpcError as error:
        pmf_robot.call_failed(error)
    return 0


if __name__ == "__main__":
    sys.exit(main())

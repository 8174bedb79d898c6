#!/usr/bin/env python3
"""Go to the person who calls.

    go_to_caller.py IMAGE... [--server ADDR] [--stop-short M]

Each IMAGE (a camera frame) goes to Analyze for positions and arm gestures.
A person with either arm in GESTURE_CALL (a hand raised: forearm up, wrist
above the shoulder) is calling; of several, the nearest is chosen. Prints the
goal in the robot frame (x forward, y left, metres; the camera parallel to
the ground) and the motion to reach it, stopping --stop-short before them:

    frame1.jpg: calling: 1.5 m at +11 deg (x 1.45, y +0.28)
    frame1.jpg: calling: 1.6 m at -20 deg (x 1.46, y -0.54)
    frame1.jpg: going to the nearest, 1.5 m at +11 deg (x 1.45, y +0.28)
    frame1.jpg: turn +11 deg, then drive 0.98 m
    frame2.jpg: nobody is calling

On the robot the goal goes to the navigation stack (NAOqi: ALNavigation.
navigateTo(x, y) after the turn) instead of print().
"""

import argparse
import math
import pathlib
import sys

import grpc

import pmf_robot
from pmf_robot import common_pb2, people_pb2, people_service_pb2

FEATURES = [common_pb2.FEATURE_POSITION, common_pb2.FEATURE_GESTURES]


def is_calling(person):
    return people_pb2.GESTURE_CALL in (person.left_arm, person.right_arm)


def where(position):
    return (f"{position.distance:.1f} m at {math.degrees(position.bearing):+.0f} deg "
            f"(x {position.x:.2f}, y {position.y:+.2f})")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    pmf_robot.add_server_arguments(parser)
    parser.add_argument("--stop-short", type=float, default=0.5, metavar="M",
                        help="[m] stop this far before the caller (default 0.5)")
    parser.add_argument("images", nargs="+", help="camera frames (JPEG or PNG)")
    args = parser.parse_args()
    images = pmf_robot.read_images(args.images)  # every frame checked before the first call
    stub = pmf_robot.people_stub(pmf_robot.connect(args))
    options = pmf_robot.call_options(args)
    for path, image in zip(args.images, images):
        name = pathlib.Path(path).name
        request = people_service_pb2.AnalyzeRequest(image=image, features=FEATURES)
        try:
            response = stub.Analyze(request, **options)
        except grpc.RpcError as error:
            pmf_robot.call_failed(error)
        callers = [p for p in response.people if is_calling(p) and p.position.distance > 0]
        if not callers:
            print(f"{name}: nobody is calling")
            continue
        for caller in sorted(callers, key=lambda p: -p.position.bearing):  # left to right
            print(f"{name}: calling: {where(caller.position)}")
        goal = min(callers, key=lambda p: p.position.distance).position
        print(f"{name}: going to the nearest, {where(goal)}")
        drive = max(0.0, goal.distance - args.stop_short)
        print(f"{name}: turn {math.degrees(goal.bearing):+.0f} deg, then drive {drive:.2f} m")
    return 0


if __name__ == "__main__":
    sys.exit(main())

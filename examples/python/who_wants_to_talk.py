#!/usr/bin/env python3
"""Who wants to talk to me? (social cues)

    who_wants_to_talk.py IMAGE... [--server ADDR] [--max-zone Z]

Each IMAGE (a camera frame, in order) goes through one StreamAnalyze stream.
After the last frame, the people who face the robot (Person.attention), or
wave at it (Person.waving), within engagement zone --max-zone (default 2:
nearer than 2.5 m, within 45 degrees of the camera's axis) are listed,
nearest first, with the server's sentence for each:

    2 people want to talk:
      zone 1: a person in a black shirt, ..., looking at me, 1.4 metres ahead of me
    frame3.jpg: SOCIAL_EVENT_ENTERED_ZONE 1 (track 3f2a)

The zone and waving events of every frame are printed as they come.
"""

import argparse
import pathlib
import sys
import uuid

import grpc

import pmf_robot
from pmf_robot import people_service_pb2


FRAME_MS = 100  # [ms] recorded time between frames: 10 frames a second


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    pmf_robot.add_server_arguments(parser)
    parser.add_argument("--max-zone", type=int, default=2, choices=(1, 2, 3),
                        help="farthest engagement zone that counts (default 2)")
    parser.add_argument("images", nargs="+", help="camera frames (JPEG or PNG), in order")
    args = parser.parse_args()
    images = pmf_robot.read_images(args.images)  # a bad path stops here, not mid-stream
    stub = pmf_robot.people_stub(pmf_robot.connect(args))
    stream_id = f"who-wants-to-talk-{uuid.uuid4()}"
    options = pmf_robot.call_options(args, stream_id)  # every call is on this stream
    try:
        last = None
        requests = pmf_robot.stream_requests(images, stream_id, FRAME_MS)
        for image, response in zip(args.images, stub.StreamAnalyze(requests, **options)):
            for event in response.events:
                kind = people_service_pb2.SocialEventKind.Name(event.kind)
                print(f"{pathlib.Path(image).name}: {kind} {event.zone} "
                      f"(track {event.track_id[:4]})")
            last = response
        keen = [p for p in last.people
                if 0 < p.zone <= args.max_zone and (p.attention.attending or p.waving)]
        keen.sort(key=lambda p: p.position.distance)
        noun = "person wants" if len(keen) == 1 else "people want"
        print(f"{len(keen)} {noun} to talk:")
        for person in keen:
            sentence = pmf_robot.describe(stub, options, stream_id, person.track_id)
            print(f"  zone {person.zone}: {sentence}")
        stub.ResetTracker(people_service_pb2.ResetTrackerRequest(stream_id=stream_id), **options)
    except grpc.RpcError as error:
        pmf_robot.call_failed(error)
    return 0


if __name__ == "__main__":
    sys.exit(main())

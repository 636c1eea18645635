#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_targets/mission_server.rs: real protocol sessions (uploads,
downloads, clears, a stall, a busy second ground station) as the bytes that target reads.

The target draws its choices from `arbitrary::Unstructured` (arbitrary 1.5): an integer in a
range takes just enough bytes big-endian and reduces them modulo the range's size; a plain
integer or float takes its size in bytes little-endian. Each helper below mirrors one helper of
the target, in the same order; change both together. Run from fuzz/: python3 seeds/mission_server.py
"""
import os
import struct

LOCAL_NED, MISSION_FRAME = 1, 2
NAV_WAYPOINT, NAV_DOCK = 16, 45100
FENCE_VERTEX_INCLUSION, FENCE_CIRCLE_INCLUSION, RALLY_POINT = 5001, 5003, 5100


def in_range(value, start, end):
    """int_in_range(start..=end) giving `value` (wrapping, like the crate)."""
    delta = end - start
    offset = value - start
    n = 0
    while n < 8 and (delta >> (8 * n)) > 0:
        n += 1
    return offset.to_bytes(n, "big")


def config(timeout_ms=1000, retries=5, map_on=True, geo_on=True):
    b = in_range(timeout_ms, 0, 3000) + in_range(retries, 0, 6)
    b += struct.pack("<dd", 0.9, 0.2)  # FlatEarth origin (rad)
    b += bytes([0, 1, 0, 0])  # dock margin 0.1, last waypoint with yaw docks, quay 1.0, 1000 items
    b += bytes([0 if map_on else 3, 1 if geo_on else 0])
    return b


def step(dt_ms, peer, msg):
    return bytes([0]) + in_range(dt_ms, 0, 2500) + bytes([1, peer]) + msg


def poll(dt_ms):
    return bytes([0]) + in_range(dt_ms, 0, 2500) + bytes([0])


def small(v):
    return bytes([0]) + in_range(v, 0, 8)


MISSION, FENCE, RALLY, ALL = bytes([0]), bytes([5]), bytes([7]), bytes([8])


def count(n, t):
    return bytes([0]) + small(n) + t + bytes(4)


def param(v):
    if v != v:  # NaN
        return bytes([0])
    if v == 0:
        return bytes([1])
    if v == int(v) and 0 <= v <= 6:
        return bytes([2]) + in_range(int(v), 0, 6)
    if v == int(v) and -180 <= v <= 180:
        return bytes([5]) + in_range(int(v), -180, 180)
    return bytes([6]) + struct.pack("<f", v)


def metres(m):
    return bytes([0]) + in_range(round(m * 1e4), -10_000, 270_000)


COMMANDS = {NAV_WAYPOINT: 0, NAV_DOCK: 2, FENCE_VERTEX_INCLUSION: 5, FENCE_CIRCLE_INCLUSION: 7, RALLY_POINT: 8}


def item(seq, command, params, north_m, east_m, t):
    b = bytes([3, COMMANDS[command], 0]) + small(seq) + bytes([int(seq == 0), 1])
    b += b"".join(param(p) for p in params)
    return b + metres(north_m) + metres(east_m) + param(0.0) + t


def request(seq, t):
    return bytes([9]) + small(seq) + t + bytes([1])


def ack(t):
    return bytes([10, 0]) + t + bytes(4)


def clear(t):
    return bytes([11]) + t


NAN = float("nan")
GCS, OTHER = 0, 1
SEEDS = {
    "upload_waypoint_and_dock_then_download": config()
    + step(0, GCS, count(2, MISSION))
    + step(40, GCS, item(0, NAV_WAYPOINT, [0, 0.5, 0, NAN], 8.0, 10.0, MISSION))
    + step(40, GCS, item(1, NAV_DOCK, [0, NAN, NAN, 90], 17.42, 9.3, MISSION))
    + step(100, GCS, bytes([8]) + MISSION)
    + step(40, GCS, request(0, MISSION))
    + step(40, GCS, request(1, MISSION))
    + step(40, GCS, ack(MISSION)),
    "fence_polygon_and_circle": config()
    + step(0, GCS, count(4, FENCE))
    + step(30, GCS, item(0, FENCE_VERTEX_INCLUSION, [3, 0, 0, 0], 2.0, 2.0, FENCE))
    + step(30, GCS, item(1, FENCE_VERTEX_INCLUSION, [3, 0, 0, 0], 2.0, 20.0, FENCE))
    + step(30, GCS, item(2, FENCE_VERTEX_INCLUSION, [3, 0, 0, 0], 20.0, 20.0, FENCE))
    + step(30, GCS, item(3, FENCE_CIRCLE_INCLUSION, [2, 0, 0, 0], 8.0, 10.0, FENCE)),
    "rally_then_clear_all_from_another_station": config(geo_on=False)
    + step(0, GCS, count(1, RALLY))
    + step(30, GCS, item(0, RALLY_POINT, [0, 0, 0, 0], 8.0, 10.0, RALLY))
    + step(500, OTHER, clear(ALL)),
    "stalled_upload_times_out": config(timeout_ms=1000, retries=2)
    + step(0, GCS, count(3, MISSION))
    + step(20, GCS, item(0, NAV_WAYPOINT, [0, 0, 0, NAN], 8.0, 10.0, MISSION))
    + poll(1000) + poll(1000) + poll(1000) + poll(1000),
    "second_station_denied_while_one_uploads": config(map_on=False)
    + step(0, GCS, count(2, MISSION))
    + step(10, OTHER, count(1, MISSION))
    + step(10, GCS, item(0, NAV_WAYPOINT, [0, 0, 0, NAN], 3.0, 4.0, MISSION))
    + step(10, GCS, item(0, NAV_WAYPOINT, [0, 0, 0, NAN], 3.0, 4.0, MISSION))
    + step(10, GCS, item(1, NAV_WAYPOINT, [0, 0, 0, 45], 6.0, 4.0, MISSION)),
}

if __name__ == "__main__":
    out = os.path.join("corpus", "mission_server")
    os.makedirs(out, exist_ok=True)
    for name, data in SEEDS.items():
        with open(os.path.join(out, name), "wb") as f:
            f.write(data)

#!/usr/bin/env python3
"""Writes the seed corpora of test/fuzz (committed; rerun only to change them).

  python3 test/fuzz/make_seeds.py

fuzz_urdf_front_end: every URDF of the project (robots, test models, the bad-URDF
cases) behind the "BASE TIP" line the target expects. fuzz_link_decoder: valid
sample and command datagrams for 6 and 7 joints, encoded here from the layout in
port/include/hitflux/port/wire.hpp (independently of the C++ encoder). The
controller and box-QP targets read their bytes as values (fuzz_support.hpp), so
their seeds are reproducible pseudo-random bytes with the selector bytes set to
reach every robot, control mode and problem size.
"""
import pathlib
import random
import re
import struct
import zlib

root = pathlib.Path(__file__).resolve().parents[2]
corpus = root / "test" / "fuzz" / "corpus"


def write(target, name, data):
    d = corpus / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data)


def urdf_seeds():
    for urdf in sorted((root / "codegen" / "robots").glob("*.urdf")):
        config = (urdf.with_suffix(".codegen")).read_text()
        base = re.search(r"^base = (\S+)", config, re.M).group(1)
        tip = re.search(r"^tip = (\S+)", config, re.M).group(1)
        write("fuzz_urdf_front_end", urdf.stem, f"{base} {tip}\n".encode() + urdf.read_bytes())
    for urdf in sorted((root / "test" / "urdf").rglob("*.urdf")):
        text = urdf.read_text(errors="replace")
        links = re.findall(r'<link name="([^"]+)"', text)
        base, tip = ("base", "tip") if "bad" in urdf.parts or len(links) < 2 else (links[0], links[-1])
        write("fuzz_urdf_front_end", ("bad_" if "bad" in urdf.parts else "") + urdf.stem,
              f"{base} {tip}\n".encode() + urdf.read_bytes())


def datagram(n, message_type, payload):
    total = 12 + len(payload) + 4
    head = struct.pack("<IBBBBI", 0x584C4648, 1, n, message_type, 0, total)
    body = head + payload
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)


def decoder_seeds():
    rng = random.Random(8)
    for n in (6, 7):
        for session in range(5):
            vectors = [rng.uniform(-2.0, 2.0) for _ in range(4 * n)]
            payload = struct.pack("<BBBBBBBBIdq", session, rng.randrange(4), rng.choice((1, 3)),
                                  rng.choice((1, 2, 5)), rng.randrange(2), 0, 0, 0,
                                  rng.randrange(2**32), 0.001, rng.randrange(2**62))
            payload += struct.pack(f"<{4 * n}d", *vectors)
            write("fuzz_link_decoder", f"sample{n}_session{session}", b"\x00" + datagram(n, 1, payload))
        for has_torque in (0, 1):
            vectors = [rng.uniform(-2.0, 2.0) for _ in range(2 * n)]
            payload = struct.pack("<BBBBI", has_torque, 0, 0, 0, rng.randrange(2**32))
            payload += struct.pack(f"<{2 * n}d", *vectors)
            write("fuzz_link_decoder", f"command{n}_torque{has_torque}", b"\x00" + datagram(n, 2, payload))
    write("fuzz_link_decoder", "short", b"\x01" + bytes(20))


def byte_seeds():
    rng = random.Random(7)
    for robot in (0, 1):  # iiwa7, testarm6 (low bit of the first byte)
        for mode in range(5):
            for motion in (0, 1):
                data = bytearray(rng.randrange(256) for _ in range(8000))
                data[0] = robot
                data[1] = mode
                data[2] = motion
                write("fuzz_controller", f"robot{robot}_mode{mode}_motion{motion}", bytes(data))
    for size in range(7):
        for form in range(3):
            data = bytearray(rng.randrange(256) for _ in range(400))
            data[0] = size
            data[1] = form
            write("fuzz_box_qp", f"n{size + 1}_form{form}", bytes(data))


urdf_seeds()
decoder_seeds()
byte_seeds()

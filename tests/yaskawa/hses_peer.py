#!/usr/bin/env python3
"""An independent HSES client: the acceptance's "any client built from the published tables".

Written from shared/reference/hses.md alone (section 2 for the header, section 3 for the commands,
3.1 for the status bits, 3.2 for the position block), with nothing but the standard library's
socket and struct. It shares no code with seamtrack's C++ codec, so a controller that satisfies
both has been read the same way twice.

Against a controller (yrc-sim, or a real YRC1000 in remote mode) it
  1. reads the status (0x72, instance 1, attribute 0, Get_Attribute_All),
  2. reads the robot's Cartesian position (0x75, instance 101: R1 in the base frame),
  3. writes position variable P005 (0x7F, Set_Attribute_All, a 52-byte block): the position read,
     shifted by +12.345 mm in X,
  4. reads P005 back (0x7F, Get_Attribute_All) and checks it is the block written, byte for byte,
  5. reads the status with instance 2, which does not exist, and checks the error reply's form
     (status 0x1F, one word of added status, 0xA001; section 2, the S5 example).

usage: hses_peer.py HOST PORT [--timeout SECONDS]
Exit codes: 0 every check passed, 1 a check failed or the controller did not answer, 2 usage.
"""

import argparse
import socket
import struct
import sys

# Section 2: bytes 0-23 are common to requests and replies.
COMMON = struct.Struct("<4sHHBBBBI8s")  # identifier, header size, data size, reserved (3),
#                                         division, ACK, request ID, block number, "99999999"
REQUEST_TAIL = struct.Struct("<HHBBH")  # command, instance, attribute, service, padding
REPLY_TAIL = struct.Struct("<BBBBHH")  # service, status, added-status size, padding,
#                                        added status, padding
HEADER_SIZE = 32
ROBOT_CONTROL = 1
SINGLE_REPLY_BLOCK = 0x80000000

GET_ATTRIBUTE_ALL = 0x01
SET_ATTRIBUTE_ALL = 0x02

# Section 3.1.
DATA1_BITS = {0: "step", 1: "one cycle", 2: "continuous", 3: "running", 4: "safe operation",
              5: "teach", 6: "play", 7: "remote"}
DATA2_BITS = {1: "hold (pendant)", 2: "hold (external)", 3: "hold (command)", 4: "alarm",
              5: "error", 6: "servo on"}

# Section 3.2: five u32 header words, then eight i32 axes.
BLOCK_HEADER = struct.Struct("<5I")
BASE_FRAME = 16


class CheckFailed(Exception):
    pass


class Controller:
    """One socket, one request outstanding, replies matched by request ID."""

    def __init__(self, host, port, timeout):
        self.address = (socket.gethostbyname(host), port)
        self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.socket.settimeout(timeout)
        self.request_id = 0
        self.attempts = 3  # reads only: every request of this script is safe to repeat

    def request(self, command, instance, attribute, service, data=b""):
        """Returns (status, added_status_size, added_status, data) of the reply."""
        for _ in range(self.attempts):
            self.request_id = (self.request_id + 1) % 256
            datagram = (COMMON.pack(b"YERC", HEADER_SIZE, len(data), 3, ROBOT_CONTROL, 0,
                                    self.request_id, 0, b"99999999")
                        + REQUEST_TAIL.pack(command, instance, attribute, service, 0) + data)
            self.socket.sendto(datagram, self.address)
            reply = self._receive(self.request_id)
            if reply is not None:
                return self._parse(reply, service)
        raise CheckFailed(f"command 0x{command:02X}: no reply from {self.address[0]}:"
                          f"{self.address[1]} in {self.attempts} attempts")

    def _receive(self, request_id):
        while True:
            try:
                reply, sender = self.socket.recvfrom(1024)
            except socket.timeout:
                return None
            if sender != self.address or len(reply) < HEADER_SIZE:
                continue
            if reply[11] == request_id:  # a late reply to an earlier attempt is skipped
                return reply

    @staticmethod
    def _parse(reply, service):
        (identifier, header_size, data_size, reserved, division, ack, _, block,
         nines) = COMMON.unpack_from(reply, 0)
        reply_service, status, added_size, _, added, _ = REPLY_TAIL.unpack_from(reply, 24)
        problems = []
        if identifier != b"YERC":
            problems.append(f"identifier {identifier!r}")
        if header_size != HEADER_SIZE:
            problems.append(f"header size {header_size}")
        if data_size != len(reply) - HEADER_SIZE:
            problems.append(f"data size {data_size} for {len(reply) - HEADER_SIZE} bytes")
        if reserved != 3 or nines != b"99999999":
            problems.append("reserved fields")
        if division != ROBOT_CONTROL:
            problems.append(f"division {division}")
        if ack != 1:
            problems.append(f"ACK {ack}")
        if block != SINGLE_REPLY_BLOCK:
            problems.append(f"block number 0x{block:08X}")
        if reply_service != service + 0x80:
            problems.append(f"service 0x{reply_service:02X} for a request of 0x{service:02X}")
        if problems:
            raise CheckFailed("malformed reply header: " + ", ".join(problems))
        return status, added_size, added, reply[HEADER_SIZE:]

    def expect_success(self, what, command, instance, attribute, service, data=b""):
        status, _, added, payload = self.request(command, instance, attribute, service, data)
        if status != 0:
            raise CheckFailed(f"{what}: status 0x{status:02X}, added status 0x{added:04X}")
        return payload


def bits(word, names):
    return [name for bit, name in names.items() if word >> bit & 1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("host")
    parser.add_argument("port", type=int)
    parser.add_argument("--timeout", type=float, default=1.0, help="seconds per attempt")
    args = parser.parse_args()
    controller = Controller(args.host, args.port, args.timeout)
    try:
        status = controller.expect_success("status read", 0x72, 1, 0, GET_ATTRIBUTE_ALL)
        if len(status) != 8:
            raise CheckFailed(f"status read: {len(status)} data bytes, expected 8")
        data1, data2 = struct.unpack("<II", status)
        print(f"status: Data1 0x{data1:02X}, Data2 0x{data2:02X}: "
              + ", ".join(bits(data1, DATA1_BITS) + bits(data2, DATA2_BITS)))

        block = controller.expect_success("position read", 0x75, 101, 0, GET_ATTRIBUTE_ALL)
        if not 44 <= len(block) <= 52 or len(block) % 4:
            raise CheckFailed(f"position read: {len(block)} data bytes, expected 44-52")
        data_type, form, tool, user_frame, _ = BLOCK_HEADER.unpack_from(block, 0)
        axes = struct.unpack_from(f"<{(len(block) - 20) // 4}i", block, 20)
        if data_type != BASE_FRAME:
            raise CheckFailed(f"position read: data type {data_type}, expected 16 (base frame)")
        x, y, z = (a / 1000 for a in axes[:3])
        rx, ry, rz = (a / 10000 for a in axes[3:6])
        print(f"position ({len(block)} bytes): X {x:.3f} Y {y:.3f} Z {z:.3f} mm, "
              f"Rx {rx:.4f} Ry {ry:.4f} Rz {rz:.4f} deg, tool {tool}, user frame {user_frame}, "
              f"form 0x{form:02X}")

        written = (BLOCK_HEADER.pack(BASE_FRAME, form, 0, 0, 0)
                   + struct.pack("<8i", axes[0] + 12345, *axes[1:6], 0, 0))
        reply = controller.expect_success("P005 write", 0x7F, 5, 0, SET_ATTRIBUTE_ALL, written)
        if reply:
            raise CheckFailed(f"P005 write: {len(reply)} data bytes in the reply, expected none")
        back = controller.expect_success("P005 read", 0x7F, 5, 0, GET_ATTRIBUTE_ALL)
        if back != written:
            raise CheckFailed(f"P005 read back {back.hex()}, wrote {written.hex()}")
        print(f"P005: wrote X {(axes[0] + 12345) / 1000:.3f} mm and read the same 52 bytes back")

        status, added_size, added, payload = controller.request(0x72, 2, 0, GET_ATTRIBUTE_ALL)
        if (status, added_size, added, payload) != (0x1F, 1, 0xA001, b""):
            raise CheckFailed(f"status read of instance 2: status 0x{status:02X}, size "
                              f"{added_size}, added status 0x{added:04X}, {len(payload)} data "
                              "bytes; expected 0x1F, 1, 0xA001, none")
        print("status read of instance 2: refused with 0x1F / 0xA001 (instance error)")
    except CheckFailed as failure:
        print(f"hses_peer: FAILED: {failure}", file=sys.stderr)
        return 1
    print(f"hses_peer: OK against {args.host}:{args.port}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

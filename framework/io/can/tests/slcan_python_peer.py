#!/usr/bin/python3
"""python-can's slcan interface as the host side of a pty, for can_tests (slcan_test.cpp).

Usage: slcan_python_peer.py <pty slave> <bitrate> <frames to receive>

Opens the slave with can.Bus(interface="slcan"), sends a fixed set of frames, prints `ready`, then
receives the given number of frames and prints each, then shuts the bus down (python-can writes C).
Frames are printed as `sent|recv id=0x123 ext=0 rtr=0 dlc=3 data=112233`, from python-can's own
Message fields, so the C++ side compares its decoder's and encoder's view with python-can's.
Exit code 3: python-can or pyserial is missing (the test skips).
"""
import sys

try:
    import can
    import serial  # noqa: F401  (python-can's slcan interface needs it)
except ImportError as e:
    print(f"missing {e.name}", flush=True)
    sys.exit(3)


def show(direction, m):
    data = bytes(m.data).hex().upper() if not m.is_remote_frame else ""
    print(f"{direction} id=0x{m.arbitration_id:X} ext={int(m.is_extended_id)} "
          f"rtr={int(m.is_remote_frame)} dlc={m.dlc} data={data}", flush=True)


def main():
    path, bitrate, expected = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    bus = can.Bus(interface="slcan", channel=path, bitrate=bitrate, sleep_after_open=0)
    try:
        frames = [
            can.Message(arbitration_id=0x123, is_extended_id=False, data=[0x11, 0x22, 0x33]),
            can.Message(arbitration_id=0x18FF1234, is_extended_id=True, data=[0xDE, 0xAD]),
            can.Message(arbitration_id=0x321, is_extended_id=False, is_remote_frame=True, dlc=2),
            can.Message(arbitration_id=0x7FF, is_extended_id=False, data=[]),
            can.Message(arbitration_id=0x621, is_extended_id=False,
                        data=[0x2F, 0x00, 0x20, 0x00, 0x01, 0x00, 0x00, 0xFF]),
            can.Message(arbitration_id=0x1ABCDEF0, is_extended_id=True, is_remote_frame=True, dlc=8),
        ]
        for m in frames:
            bus.send(m)
            show("sent", m)
        print("ready", flush=True)
        for _ in range(expected):
            m = bus.recv(timeout=3.0)
            if m is None:
                print("timeout", flush=True)
                return 1
            show("recv", m)
    finally:
        bus.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Starts yrc-sim on a free port, runs the independent peer (hses_peer.py) against it, stops it.

usage: run_peer_against_yrc_sim.py YRC_SIM HSES_PEER [YRC_SIM_OPTION ...]
yrc-sim gets --port 0 and the options given; its first line of stdout is the port it bound.
Exit code: the peer's (0 when every check passed), or 1 when yrc-sim misbehaved.
"""

import select
import signal
import subprocess
import sys

START_TIMEOUT_S = 10
PEER_TIMEOUT_S = 30
STOP_TIMEOUT_S = 5


def fail(message, simulator=None):
    print(f"run_peer_against_yrc_sim: {message}", file=sys.stderr)
    if simulator is not None and simulator.poll() is None:
        simulator.kill()
        simulator.wait()
    return 1


def main():
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    yrc_sim, peer, options = sys.argv[1], sys.argv[2], sys.argv[3:]
    simulator = subprocess.Popen([yrc_sim, "--port", "0", *options], stdout=subprocess.PIPE,
                                 text=True)
    ready, _, _ = select.select([simulator.stdout], [], [], START_TIMEOUT_S)
    line = simulator.stdout.readline() if ready else ""
    if not line.strip().isdigit():
        return fail(f"yrc-sim printed no port within {START_TIMEOUT_S} s (got {line!r})",
                    simulator)
    port = line.strip()
    print(f"yrc-sim listens on 127.0.0.1:{port}")
    try:
        result = subprocess.run([sys.executable, peer, "127.0.0.1", port],
                                timeout=PEER_TIMEOUT_S, check=False)
    except subprocess.TimeoutExpired:
        return fail(f"the peer did not finish within {PEER_TIMEOUT_S} s", simulator)
    simulator.send_signal(signal.SIGTERM)
    try:
        rest, _ = simulator.communicate(timeout=STOP_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return fail(f"yrc-sim did not stop within {STOP_TIMEOUT_S} s of SIGTERM", simulator)
    print(rest, end="")
    if simulator.returncode != 0:
        return fail(f"yrc-sim exited with {simulator.returncode} after SIGTERM")
    if "requests" not in rest:
        return fail("yrc-sim printed no counters when it stopped")
    return result.returncode


if __name__ == "__main__":
    sys.exit(main())

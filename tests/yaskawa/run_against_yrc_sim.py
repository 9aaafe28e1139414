#!/usr/bin/env python3
"""Starts yrc-sim on a free port, runs a command against it, stops it.

usage: run_against_yrc_sim.py YRC_SIM [YRC_SIM_OPTION ...] -- COMMAND [ARG ...]
yrc-sim gets --port 0 and the options given; its first line of stdout is the port it bound.
In COMMAND, {port} becomes that port, and {params} a YAML file `host: 127.0.0.1, port: PORT`
(for `seamtrack plugins --check yaskawa-hses.so --params {params}`).
Exit code: the command's (0 when every check passed), or 1 when yrc-sim misbehaved.
"""

import os
import select
import tempfile
import signal
import subprocess
import sys

START_TIMEOUT_S = 10
PEER_TIMEOUT_S = 30
STOP_TIMEOUT_S = 5


def fail(message, simulator=None):
    print(f"run_against_yrc_sim: {message}", file=sys.stderr)
    if simulator is not None and simulator.poll() is None:
        simulator.kill()
        simulator.wait()
    return 1


def main():
    if "--" not in sys.argv[2:]:
        print(__doc__, file=sys.stderr)
        return 2
    split = sys.argv.index("--", 2)
    yrc_sim, options, command = sys.argv[1], sys.argv[2:split], sys.argv[split + 1:]
    simulator = subprocess.Popen([yrc_sim, "--port", "0", *options], stdout=subprocess.PIPE,
                                 text=True)
    ready, _, _ = select.select([simulator.stdout], [], [], START_TIMEOUT_S)
    line = simulator.stdout.readline() if ready else ""
    if not line.strip().isdigit():
        return fail(f"yrc-sim printed no port within {START_TIMEOUT_S} s (got {line!r})",
                    simulator)
    port = line.strip()
    print(f"yrc-sim listens on 127.0.0.1:{port}")
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as params:
        params.write(f"host: 127.0.0.1\nport: {port}\n")
    command = [a.replace("{port}", port).replace("{params}", params.name) for a in command]
    try:
        result = subprocess.run(command, timeout=PEER_TIMEOUT_S, check=False)
    except subprocess.TimeoutExpired:
        return fail(f"{command[0]} did not finish within {PEER_TIMEOUT_S} s", simulator)
    finally:
        os.unlink(params.name)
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

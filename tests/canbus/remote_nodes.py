"""Run emulated nodes on a bus in their own process (helper of test_can_remote.py).

    python remote_nodes.py --bus remote:ws://127.0.0.1:PORT --duration 10 --nodes left.handle_x

Prints READY once the bus is open, then runs paced to the wall clock and prints a JSON summary.
"""

from __future__ import annotations

import argparse
import json
import sys

from bench.canbus import load_binding, open_bus
from bench.nodes import NodeHost, default_nodes
from bench.testing import FakePlant


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--bus", required=True)
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--nodes", default="", help="comma-separated node roles (default: all)")
    args = p.parse_args()
    plant = FakePlant()
    binding = load_binding()
    nodes = default_nodes(plant, binding)
    if args.nodes:
        keep = set(args.nodes.split(","))
        nodes = [n for n in nodes if n.role in keep]
    with NodeHost(open_bus(args.bus), plant, binding=binding, nodes=nodes) as host:
        print("READY", flush=True)
        host.run_realtime(args.duration, 0.001)
        s = host.port.stats
        print(
            json.dumps(
                {
                    "received": s.received,
                    "accepted": s.accepted,
                    "sent": s.sent,
                    "rejected": dict(s.rejected),
                }
            ),
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

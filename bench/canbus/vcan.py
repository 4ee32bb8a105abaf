"""Bring up a SocketCAN virtual interface (``bench vcan-up [NAME]``).

Runs ``ip link add dev NAME type vcan`` and ``ip link set up NAME`` (with sudo when not root and
sudo is there). Where the kernel has no vcan module (containers, WSL1, macOS) it says so and
exits with status 1; the socketcan tests then skip with that reason. See README.md in this
package for the CI recipe.
"""

from __future__ import annotations

import argparse
import logging
import os
import shutil
import subprocess
import sys

from bench.errors import BusError

log = logging.getLogger(__name__)


def interface_exists(name: str = "vcan0") -> bool:
    return os.path.exists(f"/sys/class/net/{name}")


def _run(cmd: list[str]) -> subprocess.CompletedProcess[str]:
    if os.geteuid() != 0 and shutil.which("sudo"):
        cmd = ["sudo", "-n", *cmd]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=20, check=False)


def vcan_up(name: str = "vcan0") -> None:
    """Create and raise vcan interface ``name``; BusError with the reason when impossible."""
    if not sys.platform.startswith("linux"):
        raise BusError(f"vcan needs Linux SocketCAN; this is {sys.platform}")
    if shutil.which("ip") is None:
        raise BusError("the 'ip' command (iproute2) is not installed")
    if not interface_exists(name):
        if shutil.which("modprobe"):
            _run(["modprobe", "vcan"])  # may fail inside containers; 'ip link add' tells
        res = _run(["ip", "link", "add", "dev", name, "type", "vcan"])
        if res.returncode != 0 and not interface_exists(name):
            err = (res.stderr or res.stdout).strip()
            hint = ""
            if "Operation not permitted" in err or "password" in err:
                hint = " (needs root or CAP_NET_ADMIN)"
            elif "Unknown device type" in err or "not supported" in err.lower():
                hint = " (this kernel has no vcan module: load it with 'modprobe vcan' on the host)"
            raise BusError(f"cannot create {name}: {err}{hint}")
    res = _run(["ip", "link", "set", "up", name])
    if res.returncode != 0:
        raise BusError(f"cannot bring {name} up: {(res.stderr or res.stdout).strip()}")
    log.info("%s is up", name)


def main(argv: list[str] | None = None) -> int:
    """``bench vcan-up [NAME]``: 0 when NAME is up, 1 with the reason when it cannot be."""
    p = argparse.ArgumentParser(prog="bench vcan-up", description=__doc__.splitlines()[0])
    p.add_argument("name", nargs="?", default="vcan0", help="interface name (default vcan0)")
    args = p.parse_args(argv)
    try:
        vcan_up(args.name)
    except BusError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"{args.name} is up")
    return 0


if __name__ == "__main__":
    sys.exit(main())

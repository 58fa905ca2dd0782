"""The hook ``tvo serve`` runs after each change, as a script an operator installs: it asks
Nav2's mask server to load the new mask and exits non-zero unless Nav2 answers that it did.

``ros2 service call`` exits 0 whatever the response's ``result`` says (and prints the whole
map), so a shell hook built on it never tells ``tvo serve`` that a load failed, and the
service's retry never fires. This one reads ``result`` (``nav2_msgs/srv/LoadMap``:
``RESULT_SUCCESS`` is 0) with rclpy.
"""

from __future__ import annotations

from .params import SPEED_LOAD_SERVICE, load_service

TEMPLATE = '''#!/usr/bin/env python3
"""tvo serve hook for Nav2 {distro}: load tvo's keepout mask ($TVO_KEEPOUT) into {service},
and its speed mask ($TVO_SPEED, when the schedule has slow zones) into {speed_service}.

Exits 0 only when Nav2 answers RESULT_SUCCESS, so tvo serve retries a load that failed.
Written by `tvo nav2 hook --distro {distro}`; run with the ROS environment sourced.
"""

import os
import sys

import rclpy
from nav2_msgs.srv import LoadMap

SERVICE = os.environ.get("TVO_LOAD_MAP_SERVICE", "{service}")
SPEED_SERVICE = os.environ.get("TVO_LOAD_SPEED_SERVICE", "{speed_service}")
WAIT_S = float(os.environ.get("TVO_HOOK_WAIT_S", "10"))


def load(node, service, url):
    """Ask ``service`` to load ``url``; an error message, or None when Nav2 loaded it."""
    client = node.create_client(LoadMap, service)
    if not client.wait_for_service(timeout_sec=WAIT_S):
        return f"{{service}} is not available after {{WAIT_S:g}} s"
    request = LoadMap.Request()
    request.map_url = url
    future = client.call_async(request)
    rclpy.spin_until_future_complete(node, future, timeout_sec=WAIT_S)
    response = future.result()
    if response is None:
        return f"no answer from {{service}} within {{WAIT_S:g}} s"
    if response.result != LoadMap.Response.RESULT_SUCCESS:
        return f"{{service}} did not load {{url}}: result {{response.result}}"
    return None


def main() -> int:
    mask = os.environ.get("TVO_KEEPOUT")
    if not mask:
        print("tvo hook: TVO_KEEPOUT is not set (run me from tvo serve --hook)", file=sys.stderr)
        return 2
    loads = [(SERVICE, mask)]
    if os.environ.get("TVO_SPEED"):  # the schedule has slow zones: their speed mask too
        loads.append((SPEED_SERVICE, os.environ["TVO_SPEED"]))
    rclpy.init()
    node = rclpy.create_node("tvo_keepout_hook")
    try:
        for service, url in loads:
            why = load(node, service, url)
            if why is not None:
                print(f"tvo hook: {{why}}", file=sys.stderr)
                return 1
        return 0
    finally:
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    sys.exit(main())
'''


def hook_script(distro: str) -> str:
    """The hook's text for ``distro`` (its mask server's service name)."""
    return TEMPLATE.format(distro=distro, service=load_service(distro), speed_service=SPEED_LOAD_SERVICE)

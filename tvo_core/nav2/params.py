"""Nav2 parameters that make a robot obey tvo's keepout mask, right for each release.

Read from ros-navigation/navigation2 at the commits in :data:`RELEASES` (``declare_parameter``
and ``declare_or_get_parameter`` in ``map_server.cpp``, ``costmap_filter_info_server.cpp``,
``costmap_filter.cpp``, ``lifecycle_manager.cpp``, ``vector_object_server.cpp``; the node names
of ``nav2_bringup/launch/keepout_zone_launch.py`` where the release has it):

* Humble and Jazzy bring up no keepout nodes; the names are those of Nav2's keepout tutorial
  (``filter_mask_server``, ``costmap_filter_info_server``, ``lifecycle_manager_costmap_filters``).
* Kilted, Lyrical and Rolling bring them up as ``keepout_filter_mask_server``,
  ``keepout_costmap_filter_info_server`` under ``lifecycle_manager_keepout_zone``.
* The Vector Object server exists in Lyrical and Rolling only. It is a lifecycle node: the
  lifecycle manager must list it; the filter info server's ``mask_topic`` names its map topic.
* The keepout filter takes ``type: 0`` with ``base`` 0 and ``multiplier`` 1 (it warns otherwise).
* The speed filter (``SpeedFilter``) runs in the global costmap only, as Nav2's bringup has it
  (it publishes the limit the controller server reads on ``speed_limit``); its servers have the
  names of Kilted's ``speed_zone_launch.py`` in every release (Humble and Jazzy bring none up).
  Its filter info's ``type``, ``base`` and ``multiplier`` are tvo's fixed encoding for the
  schedule's unit (:mod:`.speed_mask`), so the mask's values are the limits.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..errors import UsageError
from ..maps.nav2_rules import Rules

#: The filter info topic and the mask topic tvo's parameters use (Kilted's bringup names them so).
INFO_TOPIC = "keepout_costmap_filter_info"
MASK_TOPIC = "keepout_filter_mask"
VO_TOPIC = "vo_map"
SPEED_INFO_TOPIC = "speed_costmap_filter_info"
SPEED_MASK_TOPIC = "speed_filter_mask"
SPEED_MASK_SERVER = "speed_filter_mask_server"
SPEED_INFO_SERVER = "speed_costmap_filter_info_server"
SPEED_LIFECYCLE_MANAGER = "lifecycle_manager_speed_zone"


@dataclass(frozen=True)
class Release:
    """One Nav2 release, as its sources name things."""

    name: str
    branch: str
    commit: str
    mask_server: str
    info_server: str
    lifecycle_manager: str
    map_rules: Rules
    vector_objects: bool


_TUTORIAL = ("filter_mask_server", "costmap_filter_info_server", "lifecycle_manager_costmap_filters")
_BRINGUP = ("keepout_filter_mask_server", "keepout_costmap_filter_info_server", "lifecycle_manager_keepout_zone")

RELEASES: dict[str, Release] = {
    "humble": Release("humble", "humble", "3c3db59d6969d8ecee8e68468693d006397f4a0c", *_TUTORIAL, "humble", False),
    # Jazzy reads maps by the current rules from 1.3.7 on (earlier Jazzy installs: --nav2 humble).
    "jazzy": Release("jazzy", "jazzy", "f4108e5b1c2bce804a1aa0c7be6673a8eb4a1501", *_TUTORIAL, "current", False),
    "kilted": Release("kilted", "kilted", "71a1d84f49dc48e226c96619188ee12054824ff3", *_BRINGUP, "current", False),
    "lyrical": Release("lyrical", "lyrical", "aa3dab8da45be5f899342f2f9002189aa4874a90", *_BRINGUP, "current", True),
    "rolling": Release("rolling", "main", "a3a97043ee93d92fe8d70ec56d183933169beb1c", *_BRINGUP, "current", True),
}
DISTROS = tuple(RELEASES)


def release(distro: str) -> Release:
    try:
        return RELEASES[distro]
    except KeyError:
        raise UsageError(f"--distro {distro!r}: expected one of {', '.join(DISTROS)}") from None


def keepout_params(
    distro: str,
    *,
    keepout_yaml: str,
    vector_objects: bool = False,
    speed_yaml: str | None = None,
    speed_info: dict[str, float | int] | None = None,
) -> dict[str, Any]:
    """The parameter file's contents: the mask server (or, with ``vector_objects``, the Vector
    Object server's place in the lifecycle), the filter info server, the lifecycle manager and
    the keepout filter in both costmaps; with ``speed_yaml``, the speed filter's servers, their
    lifecycle manager and the speed filter in the global costmap, read with ``speed_info``."""
    rel = release(distro)
    if vector_objects and not rel.vector_objects:
        raise UsageError(
            f"the Vector Object server is in Nav2 Lyrical and Rolling only, not {distro}: use the raster keepout mask"
        )
    out: dict[str, Any] = {}
    if vector_objects:
        mask_topic, nodes = VO_TOPIC, ["vector_object_server", rel.info_server]
    else:
        mask_topic, nodes = MASK_TOPIC, [rel.mask_server, rel.info_server]
        out[rel.mask_server] = {
            "ros__parameters": {"yaml_filename": keepout_yaml, "topic_name": MASK_TOPIC, "frame_id": "map"}
        }
    out[rel.info_server] = {
        "ros__parameters": {
            "type": 0,
            "filter_info_topic": INFO_TOPIC,
            "mask_topic": mask_topic,
            "base": 0.0,
            "multiplier": 1.0,
        }
    }
    out[rel.lifecycle_manager] = {"ros__parameters": {"autostart": True, "node_names": nodes}}
    keepout_filter = {"plugin": "nav2_costmap_2d::KeepoutFilter", "enabled": True, "filter_info_topic": INFO_TOPIC}
    for costmap in ("global_costmap", "local_costmap"):
        out[costmap] = {costmap: {"ros__parameters": {"filters": ["keepout_filter"], "keepout_filter": keepout_filter}}}
    if speed_yaml is not None:
        assert speed_info is not None
        out.update(_speed_servers(speed_yaml, speed_info))
        costmap = out["global_costmap"]["global_costmap"]["ros__parameters"]
        costmap["filters"] = ["keepout_filter", "speed_filter"]
        costmap["speed_filter"] = {
            "plugin": "nav2_costmap_2d::SpeedFilter",
            "enabled": True,
            "filter_info_topic": SPEED_INFO_TOPIC,
            "speed_limit_topic": "speed_limit",
        }
    return out


def _speed_servers(speed_yaml: str, info: dict[str, float | int]) -> dict[str, Any]:
    return {
        SPEED_MASK_SERVER: {
            "ros__parameters": {"yaml_filename": speed_yaml, "topic_name": SPEED_MASK_TOPIC, "frame_id": "map"}
        },
        SPEED_INFO_SERVER: {
            "ros__parameters": {
                "type": int(info["type"]),
                "filter_info_topic": SPEED_INFO_TOPIC,
                "mask_topic": SPEED_MASK_TOPIC,
                "base": float(info["base"]),
                "multiplier": float(info["multiplier"]),
            }
        },
        SPEED_LIFECYCLE_MANAGER: {
            "ros__parameters": {"autostart": True, "node_names": [SPEED_MASK_SERVER, SPEED_INFO_SERVER]}
        },
    }


def load_service(distro: str) -> str:
    """The mask server's ``nav2_msgs/srv/LoadMap`` service, which a hook calls after each change."""
    return f"/{release(distro).mask_server}/load_map"


SPEED_LOAD_SERVICE = f"/{SPEED_MASK_SERVER}/load_map"

"""ROS 2 parameter files as Nav2's own are written: block mappings, lists on one line."""

from __future__ import annotations

from typing import Any

import yaml


class _Dumper(yaml.SafeDumper):
    """Mappings in block style, sequences in flow style (``[a, b]``), keys in the order given,
    and never an anchor or alias (``&id001``), which rcl's parameter parser does not read."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def _flow_list(dumper: yaml.SafeDumper, value: list[Any]) -> yaml.Node:
    return dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=True)


_Dumper.add_representer(list, _flow_list)


def ros_yaml(params: dict[str, Any]) -> str:
    """``params`` as ROS parameter YAML (``node: {ros__parameters: {...}}``), text for a file."""
    return yaml.dump(params, Dumper=_Dumper, sort_keys=False, default_flow_style=False, width=100)

"""The robot: the paper's diff-drive model, a path follower and missions on a schedule."""

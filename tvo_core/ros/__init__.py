"""What ROS consumes: keepout masks and merged maps for Nav2 and map_server."""

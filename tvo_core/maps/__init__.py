"""Maps: the occupancy grid, ROS map files and pixel geometry."""

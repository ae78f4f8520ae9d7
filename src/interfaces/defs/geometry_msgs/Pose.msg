# A representation of pose in free space, composed of position and orientation.

Point position
Quaternion orientation

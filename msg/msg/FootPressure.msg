# Readings of the force sensors under one sole.
#
# header.stamp: when the forces were sampled; header.frame_id: the sole frame (e.g. l_sole).
# forces: one normal force per sensor, in newtons, >= 0, in the order of the sensor frames
# named in the node's parameters (sensors.left_frames / sensors.right_frames).
std_msgs/Header header
float64[] forces

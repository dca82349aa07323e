# An estimate of a pose and velocity in free space.
# pose: in the frame header.frame_id; twist: in the frame child_frame_id.
std_msgs/Header header
string child_frame_id
geometry_msgs/PoseWithCovariance pose
geometry_msgs/TwistWithCovariance twist

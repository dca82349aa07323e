# The transforms of one message on /tf or /tf_static.
geometry_msgs/TransformStamped[] transforms

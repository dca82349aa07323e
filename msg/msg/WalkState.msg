# State of the pta_walker controller, published on ~/state every control tick.
# All positions are in header.frame_id (odom: fixed at the start pose, on the ground,
# x forward, y left, z up), in metres.
std_msgs/Header header

uint8 PHASE_STAND = 0
uint8 PHASE_START = 1
uint8 PHASE_SINGLE_SUPPORT = 2
uint8 PHASE_DOUBLE_SUPPORT = 3
uint8 PHASE_STOP = 4
uint8 PHASE_HALT = 5
uint8 PHASE_CATCH = 6
# PHASE_START: weight shift from a stand; PHASE_STOP: final double support into a stand;
# PHASE_HALT: the walk halted because a fall was predicted (feet down, hip lowered; a stand
# follows, and a new walk needs a zero command first; /diagnostics says why).
# PHASE_CATCH: a push was recognised (imu) and is caught: the swing foot steps to the capture
# point (support is the stance foot), then the hip settles between the feet (support both);
# a stand follows, from which a walk still requested goes on.
uint8 phase
# stand, start, single, double, stop, halt or catch
string phase_name

uint8 SUPPORT_BOTH = 0
uint8 SUPPORT_LEFT = 1
uint8 SUPPORT_RIGHT = 2
uint8 support

# Number of single-support phases begun since start-up.
uint32 step_index
# Seconds since the current phase began, and its planned duration (a late touchdown extends a
# single-support phase beyond it).
float64 time_in_phase
float64 phase_duration

# True while foot-pressure data is fresh: touchdown detection and ZMP feedback are active.
# False: the node walks open loop on the planned timing.
bool sensors_live
# The swing sole is loaded (touchdown detected, with hysteresis).
bool swing_contact

# ZMP measured from the loaded sensors (centre of pressure); NaN when sensors are not live.
geometry_msgs/Point zmp_measured
# ZMP of the planned motion (paper Eq. 2-3 over all URDF links).
geometry_msgs/Point zmp_model
# Signed distance from the ZMP to the edge of the support polygon (positive inside), using the
# measured ZMP when sensors are live, the model ZMP otherwise.
float64 stability_margin
# The same for the model ZMP alone.
float64 model_margin

# Targets of this tick: base_link origin and the two sole frames.
geometry_msgs/Point hip_target
geometry_msgs/Point left_foot_target
geometry_msgs/Point right_foot_target
# Hip shift currently applied by the ZMP feedback.
geometry_msgs/Vector3 hip_feedback_offset

"""Topic names of the graph: every node and tool takes its names from here."""

CLOCK = "/clock"
JOINT_STATES = "/joint_states"                 # JointState: q, q_dot, applied joint torque
REFERENCE_JOINT_STATES = "/reference/joint_states"  # JointState: reference trajectory
CNS_COMMAND = "/cns/command"  # muscles x [alpha_drive, stiffness, static_gain, dynamic_gain, delayed_gain]
MUSCLE_KINEMATICS = "/muscle/kinematics"       # muscles x [length, velocity, stretch, stretch_velocity]
MUSCLE_STATE = "/muscle/state"                 # muscles x [force, activation, fibre_length, ...]
MUSCLE_JOINT_TORQUES = "/muscle/joint_torques"  # JointState effort: muscle torque per joint
MUSCLE_JOINT_DAMPING = "/muscle/joint_damping"  # joints x joints: B = -dtau/dqdot, N m s/rad (hill_mtu)
REFLEX_DRIVE = "/reflex/drive"                 # muscles x [spindle_output, ..., reflex_drive]
AFFERENT_TYPES = ("ia", "ii", "ib")
AFFERENT_RATES = "/afferents/rates"            # muscles x [ia, ii, ib], imp/s
SPINAL_ACTIVITY = "/spinal/activity"           # segments x [ia, ii, ib], imp/s
RECORDER_PROGRESS = "/nmloop/recorder_progress"  # [] x [] stamped: last fully recorded step
PLANT_PROGRESS = "/plant/progress"   # [arm_dynamics] x [step, last_step, wall_s] (wall since step 0)
# Torso scenarios (K ch. 3 and 5)
CNS_JOINT_TORQUES = "/cns/joint_torques"       # JointState effort: body-axes torque N from the CNS (K ch. 3)
CNS_LYAPUNOV = "/cns/lyapunov"                 # [lyapunov] x [V, V_dot] (K 3.74, 3.79)
CNS_PLANE_CONTROL = "/cns/plane_control"       # planes x [reference_position, reference_velocity, bias, feedback, command]
PLANT_REACTION = "/plant/reaction"             # [base] x [fx, fy, fz], N, inertial axes (K 3.57)
PLANT_CONSTRAINT = "/plant/constraint"         # [theta2_stop] x [torque, in_contact], N m (K 3.83-3.91)
# Motion capture (P 2.2; nmloop import)
MOCAP_MARKERS = "/mocap/markers"               # model markers x [x, y, z], m, model frame
MOCAP_EMG = "/mocap/emg"                       # EMG channels x [emg], as recorded (V), analog rate
# Computed muscle control (P 2.16-2.19; nmloop replay of a marker bag)
CNS_RESERVE_TORQUES = "/cns/reserve_torques"   # JointState effort: reserve torque acting over the step, N m
CNS_FILTERED_REFERENCE = "/cns/filtered_reference"  # JointState: q_exp, q_dot_exp, q_ddot_exp (6 Hz, zero phase)
FORWARD_JOINT_STATES = "/forward/joint_states"  # JointState: q̃¹ of a forward-dynamics run (nmloop report)

JOINT_STATE_TYPE = "sensor_msgs/msg/JointState"
ARRAY_TYPE = "std_msgs/msg/Float64MultiArray"
CLOCK_TYPE = "rosgraph_msgs/msg/Clock"


def graph_topics() -> dict[str, str]:
    """Every topic the neuromuscular graph publishes, with its message type."""
    topics = {
        CLOCK: CLOCK_TYPE,
        JOINT_STATES: JOINT_STATE_TYPE,
        REFERENCE_JOINT_STATES: JOINT_STATE_TYPE,
        CNS_COMMAND: ARRAY_TYPE,
        MUSCLE_KINEMATICS: ARRAY_TYPE,
        MUSCLE_STATE: ARRAY_TYPE,
        MUSCLE_JOINT_TORQUES: JOINT_STATE_TYPE,
        REFLEX_DRIVE: ARRAY_TYPE,
        AFFERENT_RATES: ARRAY_TYPE,
        SPINAL_ACTIVITY: ARRAY_TYPE,
    }
    return topics


#: Every topic any scenario publishes, with its type (a scenario records its own subset).
ALL_TOPICS = {**graph_topics(), MUSCLE_JOINT_DAMPING: ARRAY_TYPE,
              CNS_JOINT_TORQUES: JOINT_STATE_TYPE, CNS_LYAPUNOV: ARRAY_TYPE,
              CNS_PLANE_CONTROL: ARRAY_TYPE, PLANT_REACTION: ARRAY_TYPE,
              PLANT_CONSTRAINT: ARRAY_TYPE, PLANT_PROGRESS: ARRAY_TYPE,
              MOCAP_MARKERS: ARRAY_TYPE, MOCAP_EMG: ARRAY_TYPE,
              CNS_RESERVE_TORQUES: JOINT_STATE_TYPE, CNS_FILTERED_REFERENCE: JOINT_STATE_TYPE}

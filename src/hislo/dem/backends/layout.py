"""Index constants shared by the Python driver and the numba kernels.

``ip`` (int64 parameters), ``fp`` (float64 parameters), ``istat`` (int64 status written
by the kernels) and the 21-number rigid pose of a mesh are flat arrays; these names say
which entry is which.
"""

# ip: integer parameters
IP_MODEL = 0          # contact model (0 linear, 1 Hertz-Mindlin)
IP_NO_TENSION = 1     # 1: normal force clipped at zero
IP_ROLLING = 2        # 1: rolling resistance on
IP_NCHUNK = 3         # number of particle chunks (fixed: results independent of threads)
IP_MAXW = 4           # wall-contact slots per particle
IP_MAXC = 5           # touching triangles examined per particle and step
IP_RECORD_EVERY = 6   # tracker sample every k-th step
N_IP = 7

# fp: float parameters
FP_DT = 0             # time step [s]
FP_G = 1              # gravity (3) [m/s^2]
FP_SKIN = 4           # Verlet skin [m]
FP_VMAX = 5           # runaway speed [m/s]
FP_OVERLAP = 6        # largest overlap / smaller radius [-]
FP_DOM_LO = 7         # domain lower corner (3) [m]
FP_DOM_HI = 10        # domain upper corner (3) [m]
FP_LOCAL_DAMPING = 13  # PFC local damping alpha [-]
FP_MATCH = 14         # wall-contact continuation radius / particle radius [-]
N_FP = 15

# istat: status
IS_STEPS_DONE = 0     # steps completed by this call
IS_ERR_CODE = 1
IS_ERR_INDEX = 2      # internal (sorted) particle index
IS_NREBUILD = 3       # neighbour-list rebuilds so far
IS_STEP = 4           # global step counter
IS_REC_COUNT = 5      # tracker samples written into the record arrays of this call
IS_ERR_AUX = 6        # extra detail (pair index, wall slot, axis)
IS_GROW = 7
N_IS = 8

# rigid pose of a mesh: x_world = R x_ref + T; wall velocity v = v_c + omega x (x - c)
POSE_R = 0            # rotation matrix, row major (9)
POSE_T = 9            # translation (3) [m]
POSE_OMEGA = 12       # angular velocity (3) [rad/s]
POSE_C = 15           # current position of the rotation centre (3) [m]
POSE_VC = 18          # velocity of the rotation centre (3) [m/s]
N_POSE = 21

STATUS_OK = 0
STATUS_GROW = 1
STATUS_ERROR = 2

ERR_NAN = 1
ERR_SPEED = 2
ERR_OVERLAP_PAIR = 3
ERR_OVERLAP_WALL = 4
ERR_DOMAIN = 5
ERR_TOO_MANY_WALL_CONTACTS = 6

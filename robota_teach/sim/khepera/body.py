"""The Khepera's body: geometry, motion and sensor constants (choices in docs/khepera-sim.md)."""

from __future__ import annotations

import math

# --- body and drive ---------------------------------------------------------------------------
ROBOT_RADIUS = 2.75  # cm (diameter 5.5)
WHEELBASE = 5.3  # cm between the wheels
CRUISE_SPEED = 8.0  # cm/s, each wheel, forwards/backwards
TURN_WHEEL_SPEED = 2.0  # cm/s, each wheel (opposite directions) when turning
WHEEL_NOISE = 0.03  # relative std-dev of each wheel's travel, per motion
DISCRETE_DISTANCE = 1.0  # cm per discrete forward/backward
DISCRETE_TURN = math.radians(5.0)  # per discrete turn
MAX_SUBSTEP = 0.5  # cm of travel between collision checks
ACTUATOR_TICKS = 10  # ticks an arm or gripper movement takes (0.5 s at 50 ms)

# --- IR proximity (Enki-like response curve) -----------------------------------------------------
IR_ANGLES_DEG = (90.0, 45.0, 10.0, -10.0, -45.0, -90.0, -170.0, 170.0)  # KiKS order, + is left
IR_ANGLES = tuple(math.radians(a) for a in IR_ANGLES_DEG)
IR_RANGE = 10.0  # cm from the sensor
IR_M, IR_X0, IR_C = 1200.0, -0.9, 7.0  # f(x) = m (c - x0^2) / (x^2 - 2 x0 x + c)
IR_RAY_OFFSETS = (math.radians(-15.0), 0.0, math.radians(15.0))
IR_RAY_WEIGHTS = (0.25, 0.5, 0.25)
IR_NOISE_ABS = 2.0  # counts
IR_NOISE_REL = 0.03  # of the noiseless value
IR_MAX = 1023
IR_FLOOR = 15  # readings at or below this are treated as "nothing seen" by the state vector

# --- ambient light ------------------------------------------------------------------------------
AMBIENT_DARK = 500.0  # reading with no light
AMBIENT_SPAN = 450.0  # a sensor facing a lamp at zero distance reads DARK - SPAN = 50
LIGHT_D0 = 30.0  # cm; intensity 1 / (1 + (d / D0)^2)
LIGHT_DIFFUSE = 0.2  # share of light a sensor gets whatever way it faces
AMBIENT_NOISE = 4.0  # counts
LIGHT_FLOOR = 20.0  # a drop below dark smaller than this is not light
LIGHT_REL_FLOOR = 12.0  # drop above the least-lit sensor's that counts as facing the lamp
LIGHT_MAX_DISTANCE = 150.0  # cm, reported when no light is detected

# --- gripper ------------------------------------------------------------------------------------
OBJECT_RADIUS = 1.5  # cm, a film canister
GRIP_REACH = 3.0  # cm beyond the body within which an object sits between the fingers
GRIP_HALF_WIDTH = 1.0  # cm of lateral misalignment the fingers tolerate
DROP_MARGIN = 1.5  # cm beyond a container's rim that still drops into it
RESISTIVITY = {"plastic": 0.9, "copper": 0.1}  # normalised reading, 0 = nothing held
RESISTIVITY_NOISE = 0.01

# --- K213 camera and containers -----------------------------------------------------------------
CAMERA_PIXELS = 64
CAMERA_FOV = math.radians(36.0)
PIXEL_ANGLE = CAMERA_FOV / CAMERA_PIXELS
CONTAINER_RADIUS = 6.0  # cm
BAR_UNIT = 1.2  # cm; a barcode entry n is a dark bar n units wide, bars one unit apart
GREY_BACKGROUND = 170.0
GREY_CONTAINER = 220.0
GREY_BAR = 30.0
CAMERA_NOISE = 6.0
BAR_DARK_BELOW = 100  # pixels darker than this grey level belong to a bar

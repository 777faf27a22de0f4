"""An oracle for the bus check that shares no code with the daemon: it decodes the operation-control
frames of a candump log itself, maps motor positions to linkage angles with the config's actuation
map and solves forward kinematics its own way, from the model in docs/kinematics.md (§2 Joint
model, §3 the three stages are nested), not from src/kinematics.

The daemon's FK solves a different formulation; this one is Newton's method on the three leg
constraints a_i(theta_i) . R(rpy) v_i0 = 0 directly in roll, pitch and yaw, started from the
previous pose (the home branch, checked on every solution). Pure Python: the guest has no numpy.

  poses(config, capture_lines) -> [(line_index, (roll, pitch, yaw))], one per frame after which all
  three motors have a commanded position, as bus_limit_check reports them with --poses."""

import math

POSITION_RANGE = {"RS00": 12.57, "RS01": 12.57, "RS02": 12.57, "RS03": 12.57, "RS04": 12.57,
                  "RS05": 12.57, "RS06": 12.57}  # ± rad of the 16-bit position field (protocol §4)
HOME_THETA = (0.0, 4 * math.pi / 3, 2 * math.pi / 3)


def rotation(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll), rows."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    return ((cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
            (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
            (-sp, cp * sr, cp * cr))


def apply(m, v):
    return tuple(sum(m[r][c] * v[c] for c in range(3)) for r in range(3))


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


class Wrist:
    def __init__(self, geometry):
        theta0 = math.atan2(geometry["R1"], geometry["h"])
        self.s0, self.c0 = math.sin(theta0), math.cos(theta0)
        self.platform = [(-math.sin(t), math.cos(t), 0.0) for t in HOME_THETA]  # v_i0

    def middle_axis(self, theta):  # a_i
        return (self.s0 * math.cos(theta), self.s0 * math.sin(theta), -self.c0)

    def residuals(self, thetas, rpy):
        r = rotation(*rpy)
        return [dot(self.middle_axis(t), apply(r, v)) for t, v in zip(thetas, self.platform)]

    def on_home_branch(self, thetas, rpy):
        """cos phi_i = v_i . u_i > 0 on every leg."""
        r = rotation(*rpy)
        return all(dot((-math.sin(t), math.cos(t), 0.0), apply(r, v)) > 0
                   for t, v in zip(thetas, self.platform))

    def forward(self, thetas, start):
        rpy = list(start)
        for _ in range(50):
            f = self.residuals(thetas, rpy)
            if max(abs(x) for x in f) < 1e-13:
                break
            h = 1e-7
            jacobian = []
            for k in range(3):
                up, down = list(rpy), list(rpy)
                up[k] += h
                down[k] -= h
                fu, fd = self.residuals(thetas, up), self.residuals(thetas, down)
                jacobian.append([(a - b) / (2 * h) for a, b in zip(fu, fd)])  # column k
            step = solve([[jacobian[c][r] for c in range(3)] for r in range(3)], f)
            rpy = [x - s for x, s in zip(rpy, step)]
        if max(abs(x) for x in self.residuals(thetas, rpy)) > 1e-10 or \
                not self.on_home_branch(thetas, rpy):
            return None
        return tuple(rpy)


def determinant(m):
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def solve(m, b):
    """x with m x = b, by Cramer's rule."""
    d = determinant(m)
    columns = []
    for k in range(3):
        mk = [[b[r] if c == k else m[r][c] for c in range(3)] for r in range(3)]
        columns.append(determinant(mk) / d)
    return columns


def thetas_of(config, motor_positions):
    """theta = theta_home + M^-1 (d * (motor - o)) (docs/kinematics.md §3)."""
    motors = config["motors"]
    matrix = config.get("actuation", {}).get("matrix", [[1, 0, 0], [-1, 1, 0], [0, -1, 1]])
    q = [m.get("direction", 1) * (p - m.get("zero_offset", 0.0))
         for m, p in zip(motors, motor_positions)]
    delta = solve(matrix, q)
    return [h + d for h, d in zip(HOME_THETA, delta)]


def operation_position(line, motor_id, position_range):
    """The commanded position of a type-1 frame to motor_id in a candump -L line, else None."""
    fields = line.split()
    if len(fields) < 3 or "#" not in fields[2]:
        return None
    ident, data = fields[2].split("#", 1)
    if len(ident) != 8 or len(data) < 4:
        return None
    can_id = int(ident, 16)
    if can_id >> 24 != 1 or can_id & 0xFF != motor_id:
        return None
    code = int(data[0:4], 16)
    return min(max(code * 2 * position_range / 65535 - position_range, -position_range),
               position_range)


def poses(config, lines):
    wrist = Wrist(config["geometry"])
    motors = config["motors"]
    commanded = [None, None, None]
    previous = None
    found = []
    for index, line in enumerate(lines):
        changed = False
        for i, m in enumerate(motors):
            p = operation_position(line, m["id"], POSITION_RANGE[m["model"]])
            if p is not None:
                commanded[i] = p
                changed = True
        if not changed or None in commanded:
            continue
        thetas = thetas_of(config, commanded)
        start = previous or (0.0, 0.0, sum(t - h for t, h in zip(thetas, HOME_THETA)) / 3)
        rpy = wrist.forward(thetas, start)
        found.append((index, rpy))
        if rpy is not None:
            previous = rpy
    return found

"""KITTI pose files for the analysis scripts (plain Python, no numpy): 3x4 rows as 4x4 lists,
products, rigid inverses, rotation vectors in degrees, unit quaternions."""
import math


def load(path):
    out = []
    for line in open(path):
        v = [float(x) for x in line.split()]
        out.append([v[0:4], v[4:8], v[8:12], [0, 0, 0, 1]])
    return out


def write(path, poses):
    with open(path, "w") as f:
        for T in poses:
            f.write(" ".join("%.9e" % T[r][c] for r in range(3) for c in range(4)) + "\n")


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def inv(a):
    R = [[a[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(R[i][k] * a[k][3] for k in range(3)) for i in range(3)]
    return [R[0] + [t[0]], R[1] + [t[1]], R[2] + [t[2]], [0, 0, 0, 1]]


def relative(poses, i):
    """P_{i-1}^-1 P_i."""
    return mul(inv(poses[i - 1]), poses[i])


def rotvec(m):
    """The rotation vector of m's rotation, radians (x pitch, y yaw, z roll in KITTI's camera frame)."""
    tr = m[0][0] + m[1][1] + m[2][2]
    th = math.acos(max(-1, min(1, (tr - 1) / 2)))
    v = [m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1]]
    s = math.sin(th)
    k = th / (2 * s) if s > 1e-12 else 0.5
    return [x * k for x in v]


def rotvec_deg(m):
    return [x * 180 / math.pi for x in rotvec(m)]


def quaternion(m):
    """(w, x, y, z) of a rotation within 90 deg of the identity."""
    w = math.sqrt(max(0.0, 1 + m[0][0] + m[1][1] + m[2][2])) / 2
    return [w, (m[2][1] - m[1][2]) / (4 * w), (m[0][2] - m[2][0]) / (4 * w), (m[1][0] - m[0][1]) / (4 * w)]


def from_quaternion(q, t):
    w, x, y, z = q
    R = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return [R[0] + [t[0]], R[1] + [t[1]], R[2] + [t[2]], [0, 0, 0, 1]]

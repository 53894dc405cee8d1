#!/usr/bin/env python3
"""How the devkit-precision goldens in test/data/metrics/ were made (test_metrics_devkit.cpp).

  python3 test/data/metrics/make_devkit_golden.py [KITTI_REF_FOLDER, default analysis/reference]
  python3 test/data/metrics/make_devkit_golden.py --decompose [PATH]   (prints, writes nothing)

For each case (a real ground truth NN and a seed S) it writes
  NN_float_walk_seedS.txt         the result trajectory: the ground truth with a random-walk drift,
                                  composed in float32 as an estimator with float matrices does, and
                                  NOT re-orthonormalised (its rotations drift off orthonormal, to
                                  2.9e-5 for 04 and 2.6e-4 for 03, so pwclo_eval's double mode
                                  orthonormalises them, with a warning, while the devkit and the
                                  devkit mode take them as given)
  NN_float_walk_seedS.devkit.txt  every record of the KITTI devkit's evaluate_odometry.cpp on it,
                                  the per-length means and the pooled means (saveStats), for the
                                  benchmark's lengths 100..800 m step 10 and for 10..80 m step 5

This is an independent re-implementation of the devkit's procedure (pure standard library; numpy is
not installed on the project's machines). What is float and what is double is the devkit's
(matrix.h: FLOAT is double; loadPoses reads "%lf"; evaluate_odometry.cpp declares float where
it says float):
  double  the numbers read from the pose files, every 4x4 matrix, Matrix::inv (Gauss-Jordan with
          full pivoting into an identity right-hand side, inv_devkit below), Matrix::operator*
          (sum over k from 0, mul_devkit), hence dG = inv(G_f) G_last, dP = inv(P_f) P_last and
          E = inv(dP) dG; "- 1.0" and "0.5 *" in rotationError; 0.1 * num_frames and
          len / (0.1 * num_frames) in the speed (then stored as float);
  float   trajectoryDistances: dx = (double difference) -> float, dx*dx + dy*dy + dz*dz, sqrt and
          the running sum; lastFrameFromSegmentLength: dist[f] + len and the comparison;
          rotationError: a, b, c = E00, E11, E22, a + b + c, d, the clamp and acos;
          translationError: dx, dy, dz = E03, E13, E23, their squares, sums and sqrt;
          r_err / len, t_err / len; the sums and the division by the count in saveStats and
          saveErrorPlots.
Float32 arithmetic is emulated exactly: each float operation is done in double and rounded to
float32 (f32, via struct). For +, -, *, / and sqrt of float32 operands the double result rounded
to float32 is the correctly rounded float32 result (53 >= 2 * 24 + 2 bits), which is what a float
operation gives. (In the devkit's C++, sqrt and acos of a float are the float overloads, which
libstdc++'s <math.h> declares.) acos is the C library's acosf (through ctypes), as the devkit's
acos(float) calls: glibc 2.36's acosf is not correctly rounded (a C loop over every float x in
[0.5, 1] found acosf(x) != (float)acos((double)x) for 189144 of them), so the golden r_err are
those of the glibc acosf of Debian 12.

The result trajectory: frame 0 is the ground truth's; then for each frame pair the ground truth's
relative motion rel = rigid_inverse(G_{i-1}) G_i (double; [R^T -R^T t], the inverse an odometry
takes, so that rel carries the ground truth's ~1.5e-7 non-orthonormality, which composition adds
up: 04 ends 2.9e-5 off orthonormal, 03 2.6e-4, as composed estimates drift), its translation
scaled by a bias (1 +- 1 %) and jittered (sigma 1 cm in x and z), turned about y by a yaw bias
(+-2e-4 rad) plus noise (sigma 5e-4 rad) (kitti_ref.perturb's drift model), rounded to float32 and composed in
float32: P_i = P_{i-1} rel (each product and sum rounded to float32). Written as %.9e of the
float32 values (the devkit reads them back as doubles, as pwclo_eval and this script do).

The tests do not run this script; they read its output.
"""
import ctypes, ctypes.util, math, os, random, struct, sys

DECOMPOSE = "--decompose" in sys.argv[1:]
_args = [a for a in sys.argv[1:] if a != "--decompose"]
sys.path.insert(0, _args[0] if _args else os.path.join(os.path.dirname(__file__), "../../../analysis/reference"))
import kitti_ref as K

HERE = os.path.dirname(os.path.abspath(__file__))
GT_DIR = os.path.join(HERE, "../../../data/kitti_gt_poses")
CASES = [("04", 42), ("03", 7)]
SETTINGS = [((100, 200, 300, 400, 500, 600, 700, 800), 10), ((10, 20, 30, 40, 50, 60, 70, 80), 5)]

_libm = ctypes.CDLL(ctypes.util.find_library("m"))
_libm.acosf.restype = ctypes.c_float
_libm.acosf.argtypes = [ctypes.c_float]


def f32(x):
    """x rounded to the nearest float32 (ties to even), as a Python float."""
    return struct.unpack("f", struct.pack("f", x))[0]


def acosf(x):
    return _libm.acosf(x)


# ---- the result trajectory: a drift composed in float32 --------------------------------------

def mul_f32(a, b):
    return [[f32(f32(f32(f32(a[i][0] * b[0][j]) + f32(a[i][1] * b[1][j])) + f32(a[i][2] * b[2][j]))
                 + f32(a[i][3] * b[3][j])) for j in range(4)] for i in range(4)]


def rigid_inverse(m):
    """[R^T  -R^T t; 0 1]: the inverse an odometry or a pose tool takes for a rigid transform."""
    R = [[m[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(R[i][k] * m[k][3] for k in range(3)) for i in range(3)]
    return [R[0] + [t[0]], R[1] + [t[1]], R[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]


def float_walk(gt, seed):
    rng = random.Random(seed)
    bias_yaw, bias_fwd = rng.uniform(-2e-4, 2e-4), rng.uniform(0.99, 1.01)
    out = [[[f32(v) for v in row] for row in gt[0]]]
    for a, b in zip(gt, gt[1:]):
        rel = K.mul(rigid_inverse(a), b)
        for i in range(3):
            rel[i][3] *= bias_fwd
        rel[0][3] += rng.gauss(0, 0.01)
        rel[2][3] += rng.gauss(0, 0.01)
        rel = K.mul(rel, K.rot_y(bias_yaw + rng.gauss(0, 5e-4)))
        out.append(mul_f32(out[-1], [[f32(v) for v in row] for row in rel]))
    return out


def save(poses, path):
    with open(path, "w") as f:
        for p in poses:
            f.write(" ".join("%.9e" % p[i][j] for i in range(3) for j in range(4)) + "\n")


# ---- the devkit's Matrix arithmetic (double) -------------------------------------------------

def inv_devkit(m):
    """Matrix::inv: Gauss-Jordan elimination with full pivoting on A = m, applied to B = I."""
    n = 4
    A = [list(map(float, row)) for row in m]
    B = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    pivoted = [0] * n
    for _ in range(n):
        big, prow, pcol = 0.0, -1, -1
        for j in range(n):
            if pivoted[j] == 1:
                continue
            for k in range(n):
                if pivoted[k] == 0 and abs(A[j][k]) >= big:  # the last of equal maxima wins
                    big, prow, pcol = abs(A[j][k]), j, k
        pivoted[pcol] += 1
        if prow != pcol:
            A[prow], A[pcol] = A[pcol], A[prow]
            B[prow], B[pcol] = B[pcol], B[prow]
        if abs(A[pcol][pcol]) < 1e-20:
            raise ValueError("singular")
        s = 1.0 / A[pcol][pcol]
        A[pcol][pcol] = 1.0
        A[pcol] = [x * s for x in A[pcol]]
        B[pcol] = [x * s for x in B[pcol]]
        for r in range(n):
            if r == pcol:
                continue
            g = A[r][pcol]
            A[r][pcol] = 0.0
            A[r] = [x - y * g for x, y in zip(A[r], A[pcol])]
            B[r] = [x - y * g for x, y in zip(B[r], B[pcol])]
    return B


def mul_devkit(a, b):
    c = [[0.0] * 4 for _ in range(4)]
    for i in range(4):
        for j in range(4):
            for k in range(4):
                c[i][j] += a[i][k] * b[k][j]
    return c


# ---- evaluate_odometry.cpp -------------------------------------------------------------------

def distances(gt):
    d = [0.0]
    for p1, p2 in zip(gt, gt[1:]):
        dx, dy, dz = (f32(p1[r][3] - p2[r][3]) for r in range(3))
        s = f32(f32(f32(dx * dx) + f32(dy * dy)) + f32(dz * dz))
        d.append(f32(d[-1] + f32(math.sqrt(s))))
    return d


def last_frame(d, first, length):
    threshold = f32(d[first] + length)
    return next((i for i in range(first, len(d)) if d[i] > threshold), -1)


def rotation_error(E):
    a, b, c = f32(E[0][0]), f32(E[1][1]), f32(E[2][2])
    d = f32(0.5 * (f32(f32(a + b) + c) - 1.0))
    return acosf(max(min(d, 1.0), -1.0))


def translation_error(E):
    dx, dy, dz = f32(E[0][3]), f32(E[1][3]), f32(E[2][3])
    return f32(math.sqrt(f32(f32(f32(dx * dx) + f32(dy * dy)) + f32(dz * dz))))


def sequence_errors(gt, res, lengths, step):
    d = distances(gt)
    out = []
    for first in range(0, len(gt), step):
        for length in lengths:
            length = f32(length)
            last = last_frame(d, first, length)
            if last < 0:
                continue
            dG = mul_devkit(inv_devkit(gt[first]), gt[last])
            dP = mul_devkit(inv_devkit(res[first]), res[last])
            E = mul_devkit(inv_devkit(dP), dG)
            r, t = rotation_error(E), translation_error(E)
            speed = f32(length / (0.1 * f32(last - first + 1)))
            out.append((first, last, length, f32(t / length), f32(r / length), speed))
    return out


def mean(records):
    """saveStats / saveErrorPlots: float sums in record order, divided by the float count."""
    t = r = 0.0
    for rec in records:
        t, r = f32(t + rec[3]), f32(r + rec[4])
    n = f32(len(records))
    return f32(t / n), f32(r / n)


def orthonormality(P):
    R = [row[:3] for row in P[:3]]
    err = max(abs(sum(R[k][i] * R[k][j] for k in range(3)) - (i == j)) for i in range(3) for j in range(3))
    det = (R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) - R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0])
           + R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]))
    return max(err, abs(det - 1.0))


# ---- --decompose: double mode against devkit mode, the orthonormalisation and float apart ----

def nearest_rotation(R):
    """The nearest orthonormal matrix (the SVD one): Newton's polar iteration R <- (R + R^-T) / 2."""
    for _ in range(30):
        det = (R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) - R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0])
               + R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]))
        cof = [[R[(i + 1) % 3][(j + 1) % 3] * R[(i + 2) % 3][(j + 2) % 3] - R[(i + 1) % 3][(j + 2) % 3] * R[(i + 2) % 3][(j + 1) % 3]
                for j in range(3)] for i in range(3)]
        R = [[0.5 * (R[i][j] + cof[i][j] / det) for j in range(3)] for i in range(3)]
    return R


def orthonormalised(P):
    R = nearest_rotation([row[:3] for row in P[:3]])
    return [R[0] + [P[0][3]], R[1] + [P[1][3]], R[2] + [P[2][3]], [0.0, 0.0, 0.0, 1.0]]


def double_errors(gt, res, lengths):
    """The same procedure in double throughout (no float rounding)."""
    d = [0.0]
    for a, b in zip(gt, gt[1:]):
        d.append(d[-1] + math.dist([a[i][3] for i in range(3)], [b[i][3] for i in range(3)]))
    out = []
    for first in range(0, len(gt), 10):
        for length in lengths:
            last = next((i for i in range(first, len(d)) if d[i] > d[first] + length), -1)
            if last < 0:
                continue
            E = mul_devkit(inv_devkit(mul_devkit(inv_devkit(res[first]), res[last])),
                           mul_devkit(inv_devkit(gt[first]), gt[last]))
            t = math.sqrt(E[0][3] ** 2 + E[1][3] ** 2 + E[2][3] ** 2)
            c = max(-1.0, min(1.0, (E[0][0] + E[1][1] + E[2][2] - 1) / 2))
            out.append((first, last, length, t / length, math.acos(c) / length))
    return out


def decompose():
    lengths = SETTINGS[0][0]
    for seq, seed in CASES:
        gt = K.load(os.path.join(GT_DIR, seq + ".txt"))
        res = K.load(os.path.join(HERE, "%s_float_walk_seed%d.txt" % (seq, seed)))
        fixed = [orthonormalised(P) if orthonormality(P) > 1e-5 else P for P in res]  # as pwclo_eval
        for label, recs in [("double, orthonormalised (~ the double mode)", double_errors(gt, fixed, lengths)),
                            ("double, as given", double_errors(gt, res, lengths)),
                            ("devkit float, orthonormalised", sequence_errors(gt, fixed, lengths, 10)),
                            ("devkit float, as given (the devkit)", sequence_errors(gt, res, lengths, 10))]:
            n = len(recs)
            print("%s %-44s t_rel %.6f %%  r_rel %.6f deg/100 m  (%d records, %d with r_err 0)"
                  % (seq, label, 100 * sum(r[3] for r in recs) / n, sum(r[4] for r in recs) / n * 18000 / math.pi,
                     n, sum(r[4] == 0.0 for r in recs)))


def main():
    for seq, seed in CASES:
        gt = K.load(os.path.join(GT_DIR, seq + ".txt"))
        name = "%s_float_walk_seed%d" % (seq, seed)
        path = os.path.join(HERE, name + ".txt")
        save(float_walk(gt, seed), path)
        res = K.load(path)  # read back as double, as the devkit
        errs = [orthonormality(P) for P in res]
        with open(os.path.join(HERE, name + ".devkit.txt"), "w") as f:
            f.write("# make_devkit_golden.py: the KITTI devkit's evaluate_odometry.cpp on %s.txt against the\n"
                    "# ground truth data/kitti_gt_poses/%s.txt. Float32 values as %%.9g (each names one float).\n"
                    "# %d poses, %d with a rotation off orthonormal by more than 1e-5 (worst %.3g)\n"
                    % (name, seq, len(res), sum(e > 1e-5 for e in errs), max(errs)))
            for lengths, step in SETTINGS:
                recs = sequence_errors(gt, res, lengths, step)
                f.write("setting %s %d\n" % (",".join(str(x) for x in lengths), step))
                f.write("# record first_frame last_frame length t_err(m/m) r_err(rad/m) speed(m/s)\n")
                for rec in recs:
                    f.write("record %d %d %.9g %.9g %.9g %.9g\n" % rec)
                f.write("# length L records t_err r_err (saveErrorPlots: |len - L| < 1, kept with >= 3 records)\n")
                for length in lengths:
                    sub = [rec for rec in recs if abs(rec[2] - length) < 1.0]
                    if len(sub) > 2:
                        f.write("length %.9g %d %.9g %.9g\n" % ((length, len(sub)) + mean(sub)))
                f.write("# stats records t_err r_err (saveStats; stats.txt prints them with %f)\n")
                f.write("stats %d %.9g %.9g\n" % ((len(recs),) + mean(recs)))
                print(name, lengths[0], "..", lengths[-1], "step", step, len(recs), "records, stats %.9g %.9g" % mean(recs))


if __name__ == "__main__":
    decompose() if DECOMPOSE else main()

#!/usr/bin/env python3
"""Reference values of the repository's robots computed by Pinocchio, independently of the Rust code.

Each robot is built in Pinocchio from its table alone: the D-H tables joint by joint from the
D-H numbers as docs/conventions.md defines them, the URDF by Pinocchio's own URDF parser. For a
few fixed states (listed in `states()` below) it writes `tests/data/pinocchio/<robot>.json` with
A, B, C, g, b, the end-effector pose, the Jacobian, Jdot qd and, for arms with six or more
joints at well-conditioned states, the operational-space Lambda, mu and p. `tests/pinocchio.rs`
compares the numeric reference and the generated code against these files.

    python3 scripts/pinocchio/reference.py            # rewrite tests/data/pinocchio/*.json
    python3 scripts/pinocchio/reference.py --check    # recompute, compare with the committed files
    python3 scripts/pinocchio/reference.py --out DIR  # write elsewhere

Needs Python >= 3.11 (tomllib) and Pinocchio (`pip install pin`). See README.md beside this file.
Nothing here imports or runs the repository's Rust code.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import re
import sys
import tomllib
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "tests" / "data" / "pinocchio"

# The robots, by the names `js10 eval --robot` and `js10::with_generated_robot!` use.
ROBOTS = {
    "js10": "js10-dynamics/js10.toml",
    "puma560-akb": "robots/puma560-akb.toml",
    "lbr7": "robots/lbr7.toml",
    "scara": "robots/scara.toml",
    "planar-2r": "robots/planar-2r.toml",
    "ur5": "robots/ur5.urdf",
}

# Lambda, mu and p are written only where J A^-1 J^T is this well conditioned (1-norm condition
# number), far below the controller's damping threshold of 1e5: there the exact inverse loses at
# most four digits, which the comparison's tolerance covers.
TASK_CONDITION_LIMIT = 1e4

# --------------------------------------------------------------------------------------------
# Elementary transforms. Right angles give exact 0 and +-1 entries (cos(pi/2) is 6e-17 in
# floating point); the D-H tables write their twists in degrees, where 90 is exact.


def cos_sin(angle: float) -> tuple[float, float]:
    c, s = math.cos(angle), math.sin(angle)
    snap = lambda x: 0.0 if abs(x) < 1e-15 else (math.copysign(1.0, x) if abs(abs(x) - 1.0) < 1e-15 else x)
    return snap(c), snap(s)


def rot_x(angle: float) -> pin.SE3:
    c, s = cos_sin(angle)
    return pin.SE3(np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]), np.zeros(3))


def rot_y(angle: float) -> pin.SE3:
    c, s = cos_sin(angle)
    return pin.SE3(np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]), np.zeros(3))


def rot_z(angle: float) -> pin.SE3:
    c, s = cos_sin(angle)
    return pin.SE3(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), np.zeros(3))


def trans(x: float, y: float, z: float) -> pin.SE3:
    return pin.SE3(np.eye(3), np.array([x, y, z], dtype=float))


def rpy(roll: float, pitch: float, yaw: float) -> pin.SE3:
    """Roll, pitch, yaw about the fixed x, y, z axes (URDF's rpy): R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return rot_z(yaw) * rot_y(pitch) * rot_x(roll)


# --------------------------------------------------------------------------------------------
# D-H tables


class Built:
    """A Pinocchio model with its end-effector frame and the joints' position limits (SI)."""

    def __init__(self, model: pin.Model, tip: int, limits: list[tuple[float, float] | None], kinds: list[str]):
        self.model = model
        self.tip = tip
        self.limits = limits
        self.kinds = kinds


def from_dh_table(path: Path) -> Built:
    """Builds a D-H table joint by joint.

    Standard (distal) D-H:  T(i-1, i) = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
    Modified (Craig) D-H:   T(i-1, i) = Rx(alpha_(i-1)) Tx(a_(i-1)) Rz(theta_i) Tz(d_i),
    where row i of the table holds (alpha_(i-1), a_(i-1), d_i).
    theta_i = q_i + offset_i (revolute), d_i = q_i + offset_i (prismatic). Link i is attached to
    D-H frame i; its centre of mass is in frame i, its inertia about the centre of mass in axes
    parallel to frame i.

    A Pinocchio joint moves about (along) the z axis of its own frame, so each D-H transform is
    split around its Rz(q) (Tz(q)) factor, which commutes with the Rz(theta) and Tz(d) next to it:
    standard: J_i = frame (i-1) * Rz(offset) Tz(d) Rz(q) and frame i = J_i * Tx(a) Rx(alpha);
    modified: J_i = frame (i-1) * Rx(alpha) Tx(a) Rz(offset) Tz(d) Rz(q) and frame i = J_i
    (a prismatic joint: Rz(theta) Tz(offset) Tz(q) in place of Rz(offset) Tz(d) Rz(q)).
    """
    table = tomllib.loads(path.read_text())
    convention = table["convention"]
    if convention not in ("standard", "modified"):
        raise SystemExit(f"{path}: convention {convention!r} is not a D-H convention")
    unit = table["angle_unit"]
    angle = (lambda v: math.radians(v)) if unit == "deg" else (lambda v: float(v))
    joints, links = table["joints"], table["links"]
    if len(joints) != len(links):
        raise SystemExit(f"{path}: {len(joints)} joints but {len(links)} links")

    model = pin.Model()
    model.name = table["name"]
    model.gravity.linear = np.array(table.get("gravity", [0.0, 0.0, -9.81]), dtype=float)
    parent = 0
    # The D-H frame (i-1) in the Pinocchio joint frame J_(i-1): identity at the base.
    frame_in_joint = pin.SE3.Identity()
    limits, kinds, armature = [], [], []
    for i, (j, link) in enumerate(zip(joints, links)):
        kind = j["kind"]
        alpha, a = angle(j.get("alpha", 0.0)), float(j.get("a", 0.0))
        offset = j.get("offset", 0.0)
        if kind == "revolute":
            fixed_rz, fixed_tz, offset_rz, offset_tz = 0.0, float(j.get("d", 0.0)), angle(offset), 0.0
        elif kind == "prismatic":
            fixed_rz, fixed_tz, offset_rz, offset_tz = angle(j.get("theta", 0.0)), 0.0, 0.0, float(offset)
        else:
            raise SystemExit(f"{path}: joint {i + 1}: kind {kind!r}")
        # The constant factors next to the joint's motion: Rz(theta or offset) Tz(d or offset).
        constant = rot_z(fixed_rz + offset_rz) * trans(0.0, 0.0, fixed_tz + offset_tz)
        if convention == "standard":
            placement = frame_in_joint * constant
            after = trans(a, 0.0, 0.0) * rot_x(alpha)
        else:
            placement = frame_in_joint * rot_x(alpha) * trans(a, 0.0, 0.0) * constant
            after = pin.SE3.Identity()
        # For a prismatic joint the constant Tz(offset) sits before the motion Tz(q); for a
        # revolute joint of the standard convention Tz(d) may sit on either side of Rz(q) (they
        # commute): it is kept in `placement`, before the motion, for both conventions.
        joint_model = pin.JointModelRZ() if kind == "revolute" else pin.JointModelPZ()
        jid = model.addJoint(parent, joint_model, placement, f"joint{i + 1}")
        inertia = np.array(
            [
                [link["inertia"]["xx"], link["inertia"].get("xy", 0.0), link["inertia"].get("xz", 0.0)],
                [link["inertia"].get("xy", 0.0), link["inertia"]["yy"], link["inertia"].get("yz", 0.0)],
                [link["inertia"].get("xz", 0.0), link["inertia"].get("yz", 0.0), link["inertia"]["zz"]],
            ],
            dtype=float,
        )
        body = pin.Inertia(float(link["mass"]), np.array(link["com"], dtype=float), inertia)
        # The body's inertia is given in D-H frame i = J_i * after.
        model.appendBodyToJoint(jid, after.act(body), pin.SE3.Identity())
        gear = float(j.get("gear_ratio", j.get("G", 1.0)))
        jm = float(j.get("rotor_inertia", j.get("Jm", 0.0)))
        armature.append(gear * gear * jm)
        position = j.get("limits", {}).get("position")
        if position is None:
            limits.append(None)
        elif kind == "revolute":
            limits.append((angle(position[0]), angle(position[1])))
        else:
            limits.append((float(position[0]), float(position[1])))
        kinds.append(kind)
        frame_in_joint = after
        parent = jid

    tool = table.get("tool", {})
    tool_rpy = [angle(v) for v in tool.get("rpy", [0.0, 0.0, 0.0])]
    tool_tf = trans(*tool.get("translation", [0.0, 0.0, 0.0])) * rpy(*tool_rpy)
    tip = model.addFrame(pin.Frame("end_effector", parent, frame_in_joint * tool_tf, pin.FrameType.OP_FRAME))
    model.armature = np.array(armature)
    return Built(model, tip, limits, kinds)


# --------------------------------------------------------------------------------------------
# URDF

RIGHT_ANGLE_SNAP = 1e-5


def snap_rpy(text: str) -> str:
    """Rewrites every `rpy` angle within 1e-5 rad of a multiple of 90 degrees as that multiple in
    full double precision. URDF files write pi/2 with a few digits (1.570796325, 1.8e-9 short);
    the repository's URDF importer takes such angles as exact right angles (README, URDF), so the
    reference must too. Pinocchio's parser reads the rewritten text."""

    def fix(value: str) -> str:
        v = float(value)
        k = round(v / (math.pi / 2))
        return repr(k * (math.pi / 2)) if abs(v - k * math.pi / 2) <= RIGHT_ANGLE_SNAP else value

    return re.sub(r'rpy="([^"]*)"', lambda m: 'rpy="' + " ".join(fix(x) for x in m.group(1).split()) + '"', text)


def from_urdf(path: Path, snap: bool = True) -> Built:
    """Pinocchio's URDF parser on the file (fixed base; fixed joints merged by Pinocchio). The end
    effector is the chain's last link. URDF has no gravity: Pinocchio's default (0, 0, -9.81) is
    the repository's default too."""
    text = path.read_text()
    if "<js10" in text:
        raise SystemExit(f"{path}: has <js10 .../> extensions (gravity, rotor inertia) this script does not read")
    model = pin.buildModelFromXML(snap_rpy(text) if snap else text)
    # The chain's last link: the child of the last joint in the file order of a serial chain.
    links = re.findall(r'<child\s+link="([^"]+)"', text)
    tip = model.getFrameId(links[-1])
    limits, kinds = [], []
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        kind = "prismatic" if joint.shortname().startswith("JointModelP") else "revolute"
        kinds.append(kind)
        if joint.nq == 2:  # continuous: (cos, sin), unbounded
            limits.append(None)
        else:
            lo, hi = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
            limits.append((float(lo), float(hi)) if hi > lo and math.isfinite(lo) and math.isfinite(hi) else None)
    return Built(model, tip, limits, kinds)


def build(name: str, snap: bool = True) -> Built:
    path = ROOT / ROBOTS[name]
    return from_urdf(path, snap) if path.suffix == ".urdf" else from_dh_table(path)


# --------------------------------------------------------------------------------------------
# States


def states(name: str, built: Built) -> list[tuple[list[float], list[float]]]:
    """Eight fixed states (q, qd) per robot, in the units of `js10 eval` (rad, rad/s; m, m/s).

    0: q = 0 at rest; 1: q = 0 moving; for the JS-10, 2 is its documented home
    (0, -100, -150, 0, 70, 0) deg at rest and 3 the home moving; the rest are spread over the
    joint range (within the table's position limits, [-pi, pi] where it gives none, [0, 0.3] m
    for a prismatic joint without limits) by a fixed low-discrepancy formula. Values are rounded
    to 6 decimals so that they read well and pass through text exactly."""
    n = len(built.kinds)
    out = []
    moving = [round(1.5 * math.sin(1.3 + 2.1 * i), 6) for i in range(n)]
    out.append(([0.0] * n, [0.0] * n))
    out.append(([0.0] * n, moving))
    if name == "js10":
        home = [round(math.radians(v), 12) for v in (0.0, -100.0, -150.0, 0.0, 70.0, 0.0)]
        out.append((home, [0.0] * n))
        out.append((home, [round(0.8 * math.cos(0.7 + 1.9 * i), 6) for i in range(n)]))
    golden = (math.sqrt(5.0) - 1.0) / 2.0
    k = 0
    while len(out) < 8:
        k += 1
        q = []
        for i in range(n):
            lim = built.limits[i]
            if lim is None:
                lim = (-math.pi, math.pi) if built.kinds[i] == "revolute" else (0.0, 0.3)
            lo, hi = max(lim[0], -math.pi), min(lim[1], math.pi)
            u = (0.5 + k * golden + i * math.sqrt(2.0)) % 1.0
            # Keep 2 % away from the limits.
            q.append(round(lo + (hi - lo) * (0.02 + 0.96 * u), 6))
        qd = [round(2.0 * math.sin(0.9 * k + 2.3 * i + 0.4), 6) for i in range(n)]
        out.append((q, qd))
    return out


def configuration(built: Built, q: list[float]) -> np.ndarray:
    """Pinocchio's configuration vector: a continuous joint is stored as (cos q, sin q)."""
    model = built.model
    x = pin.neutral(model)
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        qi = q[joint.idx_v]
        if joint.nq == 2:
            x[joint.idx_q], x[joint.idx_q + 1] = math.cos(qi), math.sin(qi)
        else:
            x[joint.idx_q] = qi
    return x


# --------------------------------------------------------------------------------------------
# Quantities


def quantities(built: Built, q_list: list[float], qd_list: list[float]) -> dict:
    model = built.model
    data = model.createData()
    n = model.nv
    q = configuration(built, q_list)
    qd = np.array(qd_list, dtype=float)
    zero = np.zeros(n)

    # A: CRBA fills the upper triangle (armature on the diagonal included).
    upper = pin.crba(model, data, q).copy()
    a = np.triu(upper) + np.triu(upper, 1).T
    g = pin.computeGeneralizedGravity(model, data, q).copy()
    # b: the RNEA with qdd = 0 on the same model without gravity.
    no_gravity = pin.Model(model)
    no_gravity.gravity.linear = np.zeros(3)
    nd = no_gravity.createData()
    b = pin.rnea(no_gravity, nd, q, qd, zero).copy()
    check("rnea(q, qd, 0) = b + g", pin.rnea(model, model.createData(), q, qd, zero), b + g)

    # B and C through the Christoffel symbols of the first kind G_ijk: Pinocchio's Coriolis matrix
    # is C(q, v) = sum_k v_k Gamma_k with Gamma_k[i][j] = G_ijk, so one call per unit velocity.
    gamma = []
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1.0
        gamma.append(pin.computeCoriolisMatrix(model, model.createData(), q, e).copy())
    gamma = np.array(gamma)  # gamma[k][i][j] = G_ijk
    for k in range(n):  # symmetric in j, k: these are Christoffel symbols
        for j in range(n):
            check("G_ijk = G_ikj", gamma[k][:, j], gamma[j][:, k])
    check("C(q, qd) qd = b", pin.computeCoriolisMatrix(model, model.createData(), q, qd) @ qd, b)
    centrifugal = np.array([[gamma[j][i][j] for j in range(n)] for i in range(n)])
    pairs = [(j, k) for j in range(n) for k in range(j + 1, n)]
    coriolis = np.array([[2.0 * gamma[k][i][j] for (j, k) in pairs] for i in range(n)]).reshape(n, len(pairs))
    # The same by polarization of the RNEA's b (b is a quadratic form in qd).
    bias = lambda v: pin.rnea(no_gravity, nd, q, v, zero).copy()
    unit = np.eye(n)
    for j in range(n):
        check("C column = b(e_j)", centrifugal[:, j], bias(unit[j]))
    for p, (j, k) in enumerate(pairs):
        check("B column = b(e_j + e_k) - b(e_j) - b(e_k)", coriolis[:, p], bias(unit[j] + unit[k]) - bias(unit[j]) - bias(unit[k]))

    # Kinematics at the end-effector point, base (world) axes: LOCAL_WORLD_ALIGNED.
    frame = built.tip
    pin.forwardKinematics(model, data, q, qd, zero)
    pin.updateFramePlacements(model, data)
    pose = data.oMf[frame]
    jac = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED).copy()
    pin.forwardKinematics(model, data, q, qd, zero)
    pin.updateFramePlacements(model, data)
    # Pinocchio's frame acceleration is spatial; the classical acceleration of the point adds
    # w x v (linear part); the angular parts are equal.
    v = pin.getFrameVelocity(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
    acc = pin.getFrameAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
    jdot_qdot = np.concatenate([acc.linear + np.cross(v.angular, v.linear), acc.angular])
    classical = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
    check("classical acceleration", jdot_qdot, np.concatenate([classical.linear, classical.angular]))
    pin.computeJointJacobiansTimeVariation(model, data, q, qd)
    jdot = pin.getFrameJacobianTimeVariation(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
    check("Jdot qd by the Jacobian's time variation", jdot @ qd, jdot_qdot)
    check("J qd = frame velocity", jac @ qd, np.concatenate([v.linear, v.angular]))

    out = {
        "q": q_list,
        "qd": qd_list,
        "A": a.tolist(),
        "B": coriolis.tolist(),
        "C": centrifugal.tolist(),
        "g": g.tolist(),
        "b": b.tolist(),
        "J": jac.tolist(),
        "position": pose.translation.tolist(),
        "rotation": pose.rotation.tolist(),
        "jdot_qdot": jdot_qdot.tolist(),
    }
    # Operational space (Khatib 1987, paper eqs. 9-11) of the full 6-D task.
    if n >= 6:
        a_inv_jt = np.linalg.solve(a, jac.T)
        s = jac @ a_inv_jt
        try:
            condition = float(np.linalg.norm(s, 1) * np.linalg.norm(np.linalg.inv(s), 1))
        except np.linalg.LinAlgError:
            condition = math.inf
        # null where J A^-1 J^T is singular to working precision.
        out["task_condition"] = condition if math.isfinite(condition) else None
        if condition <= TASK_CONDITION_LIMIT:
            lam = np.linalg.inv(s)
            lam = (lam + lam.T) / 2.0
            jbar_t = lam @ a_inv_jt.T
            out["Lambda"] = lam.tolist()
            out["mu"] = (jbar_t @ b - lam @ jdot_qdot).tolist()
            out["p"] = (jbar_t @ g).tolist()
    return out


def check(what: str, x: np.ndarray, y: np.ndarray) -> None:
    """Pinocchio against itself by a second route: a wrong reading of its API fails here."""
    scale = max(1.0, float(np.max(np.abs(y))) if np.size(y) else 1.0)
    err = float(np.max(np.abs(np.asarray(x) - np.asarray(y)))) / scale
    if not err <= 1e-12:
        raise SystemExit(f"internal check failed: {what}: {err:.3e}")


def document(name: str) -> dict:
    built = build(name)
    doc = {
        "robot": name,
        "table": ROBOTS[name],
        "generator": "scripts/pinocchio/reference.py",
        "pinocchio_version": pin.__version__,
        "numpy_version": np.__version__,
        "python_version": sys.version.split()[0],
        "date": datetime.date.today().isoformat(),
        "conventions": "docs/conventions.md: A, B (pairs (1,2), (1,3), ..., (n-1,n)), C, g (the torque that holds the arm), "
        "b = B [qd qd] + C [qd^2]; J, position, rotation and jdot_qdot of the end effector in base axes, "
        "rows linear then angular; Lambda, mu, p of the full 6-D task where its condition number is at most "
        f"{TASK_CONDITION_LIMIT:g}",
        "states": [quantities(built, q, qd) for q, qd in states(name, built)],
    }
    if ROBOTS[name].endswith(".urdf"):
        # How much the 9-digit right angles of the file matter (they are snapped, see snap_rpy).
        raw = from_urdf(ROOT / ROBOTS[name], snap=False)
        worst = 0.0
        for state in doc["states"]:
            other = quantities(raw, state["q"], state["qd"])
            for key in ("A", "g", "b", "J", "position", "rotation", "jdot_qdot"):
                x, y = np.array(other[key]), np.array(state[key])
                scale = float(np.max(np.abs(y)))
                if scale > 0:
                    worst = max(worst, float(np.max(np.abs(x - y))) / scale)
        doc["unsnapped_right_angles_max_relative_difference"] = worst
    return doc


def compare(doc: dict, committed: dict) -> list[str]:
    """Differences beyond 1e-13 relative (per quantity, to its largest entry) between two runs."""
    problems = []
    if len(doc["states"]) != len(committed["states"]):
        return [f"{doc['robot']}: {len(doc['states'])} states, committed {len(committed['states'])}"]
    for s, (new, old) in enumerate(zip(doc["states"], committed["states"])):
        if set(new) != set(old):
            problems.append(f"{doc['robot']} state {s}: keys {sorted(new)} vs committed {sorted(old)}")
            continue
        for key in new:
            if new[key] is None or old[key] is None:
                if new[key] is not old[key]:
                    problems.append(f"{doc['robot']} state {s} {key}: {new[key]} vs committed {old[key]}")
                continue
            x, y = np.array(new[key], dtype=float), np.array(old[key], dtype=float)
            if x.shape != y.shape:
                problems.append(f"{doc['robot']} state {s} {key}: shape {x.shape} vs committed {y.shape}")
                continue
            scale = float(np.max(np.abs(y))) if y.size else 0.0
            err = float(np.max(np.abs(x - y))) / scale if scale > 0 else float(np.max(np.abs(x))) if x.size else 0.0
            tol = 1e-9 if key == "task_condition" else 1e-13
            if not err <= tol:
                problems.append(f"{doc['robot']} state {s} {key}: relative difference {err:.3e} > {tol:g}")
    return problems


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=OUT, help="directory for <robot>.json (default: tests/data/pinocchio)")
    parser.add_argument("--check", action="store_true", help="recompute and compare with the committed files; write nothing")
    parser.add_argument("robots", nargs="*", default=list(ROBOTS), help="robot names (default: all)")
    args = parser.parse_args()
    problems = []
    for name in args.robots:
        if name not in ROBOTS:
            parser.error(f"unknown robot {name!r}; known: {', '.join(ROBOTS)}")
        doc = document(name)
        if args.check:
            path = OUT / f"{name}.json"
            committed = json.loads(path.read_text())
            found = compare(doc, committed)
            problems += found
            note = "" if committed["pinocchio_version"] == doc["pinocchio_version"] else f" (committed with Pinocchio {committed['pinocchio_version']})"
            print(f"{name}: {'reproduced' if not found else 'DIFFERS'} with Pinocchio {doc['pinocchio_version']}{note}")
        else:
            args.out.mkdir(parents=True, exist_ok=True)
            path = args.out / f"{name}.json"
            path.write_text(json.dumps(doc, indent=1) + "\n")
            print(f"wrote {path} ({len(doc['states'])} states)")
    for p in problems:
        print(p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

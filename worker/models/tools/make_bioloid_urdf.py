#!/usr/bin/env python3
"""Writes worker/models/bioloid.urdf, the thesis's 19-DoF Bioloid (28 bodies, 57 boxes).

Why a generator: the limb geometry comes from the published Type A model, whose link frames are
rotated by multiples of 90 degrees. Running its forward kinematics here turns every box into a
world-aligned box at the zero pose, mirrors the right side into the left exactly, and sums box
inertias, so no hand-typed number can break the mirror symmetry or the mass budget.
Sources (shared/reference/bioloid.md): section 1.2/1.3 (Type A geometry, robkwan/bioloid_ros2
typea.urdf with the hip rpy of typea_pos.urdf), 1.5 (bkop segment masses), 1.6 (mass budget),
2 (AX-12 size and mass). Run: python3 worker/models/tools/make_bioloid_urdf.py > worker/models/bioloid.urdf
"""
import math
import sys

PI = math.pi


# ----- tiny linear algebra (no numpy on the build machines) -----
def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def matvec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def add(a, b):
    return [a[i] + b[i] for i in range(3)]


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = [[1, 0, 0], [0, cr, -sr], [0, sr, cr]]
    ry = [[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]
    rz = [[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]
    return matmul(rz, matmul(ry, rx))


def clean(v, eps=1e-12):
    return [0.0 if abs(x) < eps else x for x in v]


# ----- Type A right side, frames as published (section 1.2), metres -----
# name: (parent, joint xyz, joint rpy); the hip yaw rpy is typea_pos.urdf's (0, pi, pi/2).
TYPEA = {
    "torso": (None, (0, 0, 0), (0, 0, 0)),
    "shoulder_swing": ("torso", (0, -0.032, 0), (PI / 2, PI / 2, 0)),
    "upper_arm": ("shoulder_swing", (0, 0.014, 0.044), (0, -PI / 2, 0)),
    "lower_arm": ("upper_arm", (0.0675, 0, 0), (0, 0, 0)),
    "hand": ("lower_arm", (0, 0, 0), (0, 0, 0)),
    "hip_twist": ("torso", (0, -0.0385, -0.0655), (0, PI, PI / 2)),
    "hip_lateral": ("hip_twist", (0, 0, 0.05), (-PI / 2, 0, 0)),
    "upper_leg": ("hip_lateral", (0, 0, 0), (PI / 2, 0, -PI / 2)),
    "lower_leg": ("upper_leg", (0.075, 0.0145, 0), (0, 0, 0)),
    "ankle_swing": ("lower_leg", (0.071, -0.0145, 0), (PI, 0, 0)),
    "ankle_lateral": ("ankle_swing", (0, 0, 0), (-PI / 2, 0, 0)),
    "foot": ("ankle_lateral", (0, 0, 0), (0, 0, 0)),
}
# Collision boxes per Type A link: (size xyz, centre xyz) in that link's frame (section 1.2).
TYPEA_BOXES = {
    "shoulder_swing": [((0.052, 0.039, 0.036), (0, 0.006, 0.0375))],
    "upper_arm": [((0.054, 0.033, 0.044), (0.0148, 0, 0)), ((0.047, 0.033, 0.052), (0.0555, 0, 0))],
    "lower_arm": [((0.058, 0.033, 0.044), (0.017, 0, 0))],
    "hand": [((0.0131, 0.0265, 0.044), (0.039, 0, 0)), ((0.0575, 0.0175, 0.035), (0.0701, -0.0077, 0))],
    "hip_twist": [((0.029, 0.083, 0.0405), (0.0008, 0.02, 0.041))],
    "hip_lateral": [((0.04, 0.051, 0.0721), (0, -0.0135, 0.02))],
    "upper_leg": [((0.065, 0.03, 0.049), (0.0214, 0, 0)), ((0.04, 0.0371, 0.049), (0.0675, 0.0065, 0))],
    "lower_leg": [((0.033, 0.051, 0.044), (0, -0.0135, 0)), ((0.067, 0.03, 0.049), (0.0492, -0.0145, 0))],
    "ankle_swing": [((0.051, 0.0721, 0.04), (-0.0135, -0.0167, 0))],
    "ankle_lateral": [((0.0405, 0.029, 0.083), (0.009, 0, -0.016))],
    "foot": [((0.009, 0.061, 0.101), (0.0277, 0, 0))],
}


def typea_world():
    """World rotation and position of every Type A link at its zero pose (torso origin = 0)."""
    out = {}
    for name in TYPEA:
        chain = []
        n = name
        while n is not None:
            chain.append(n)
            n = TYPEA[n][0]
        rot = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
        pos = [0.0, 0.0, 0.0]
        for n in reversed(chain):
            _, xyz, r = TYPEA[n]
            pos = add(pos, matvec(rot, list(xyz)))
            rot = matmul(rot, rpy(*r))
        out[name] = (rot, pos)
    return out


def world_boxes(link, tw):
    rot, pos = tw[link]
    boxes = []
    for size, centre in TYPEA_BOXES[link]:
        c = add(pos, matvec(rot, list(centre)))
        s = [abs(x) for x in matvec([[abs(v) for v in row] for row in rot], list(size))]
        boxes.append((clean(s), clean(c)))
    return boxes


# ----- the thesis robot -----
# Heights above the sole in the zero pose. Type A puts the shoulder axes 293.7 mm above the sole
# (section 1.3); the Humboldt robot's waist servo adds WAIST_M between pelvis and upper torso so
# the shoulders come to the thesis's 34 cm (section "How the thesis's counts fit", [ESTIMATE]).
TYPEA_SHOULDER_Z = 0.2937
WAIST_M = 0.0463
SHOULDER_Z = TYPEA_SHOULDER_Z + WAIST_M


class Box:
    def __init__(self, size, centre, note, mass=None):
        self.size, self.centre, self.note, self.mass = list(size), list(centre), note, mass


class Link:
    def __init__(self, name, origin, mass, note):
        self.name, self.origin, self.mass, self.note = name, list(origin), mass, note
        self.boxes = []


def leg_z(p):
    """Type A leg point (torso frame) to this robot's world frame: legs keep Type A heights."""
    return [p[0], p[1], p[2] + TYPEA_SHOULDER_Z]


def arm_z(p):
    return [p[0], p[1], p[2] + SHOULDER_Z]


def split_box(size, centre):
    """Two boxes side by side along the longest side: one per AX-12 of a two-servo block."""
    k = max(range(3), key=lambda i: size[i])
    half = list(size)
    half[k] = size[k] / 2
    a, b = list(centre), list(centre)
    a[k] -= size[k] / 4
    b[k] += size[k] / 4
    return (half, a), (half, b)


def build():
    tw = typea_world()
    links, joints = [], []

    def link(name, origin, mass, note):
        l = Link(name, origin, mass, note)
        links.append(l)
        return l

    # Pelvis (root): Type A's lower torso box holds both hip yaw servos; its origin, the "hip"
    # that tasks track, is the midpoint of the two hip yaw axes (228.2 mm above the sole).
    hip_yaw_r = leg_z(tw["hip_twist"][1])
    pelvis = link("pelvis", [0, 0, hip_yaw_r[2]], 0.290,
                  "[ESTIMATE] section 1.6: 2 hip yaw + waist AX-12 (3 x 54.6 g, section 2) + frame, cables")
    pelvis.boxes += [
        Box((0.065, 0.099, 0.043), leg_z((-0.00625, 0, -0.0648)), "Type A torso lower box (section 1.2)", 0.0718),
        Box((0.040, 0.032, 0.050), (0, -0.0385, hip_yaw_r[2] + 0.004), "r hip yaw AX-12 32x50x40 mm (section 2)", 0.0546),
        Box((0.040, 0.032, 0.050), (0, 0.0385, hip_yaw_r[2] + 0.004), "l hip yaw AX-12 (section 2)", 0.0546),
    ]
    lower_top = leg_z((0, 0, -0.0648 + 0.0215))[2]
    upper_bottom = arm_z((0, 0, -0.015 - 0.03175))[2]
    waist_z = upper_bottom + 0.0005
    pelvis.boxes += [
        Box((0.040, 0.032, upper_bottom - lower_top), (-0.004, 0, (lower_top + upper_bottom) / 2),
            "waist AX-12 upright, height fills the [ESTIMATE] 46.3 mm module", 0.0546),
        Box((0.050, 0.060, 0.004), (-0.004, 0, lower_top + 0.002), "[ESTIMATE] waist servo bracket", 0.0544),
    ]

    # Upper torso: Type A chest and head boxes, plus what the thesis robot carries (all [ESTIMATE]
    # placements; masses complete the 2.3 kg of section 2 of the thesis / section 1.6 here).
    torso = link("torso", [0, 0, waist_z], 0.8314,
                 "[ESTIMATE] section 1.6: remainder of 2.3 kg after limbs, pelvis and boards")
    torso.boxes += [
        Box((0.0905, 0.103, 0.0635), arm_z((-0.019, 0, -0.015)), "Type A chest box, frame + CM-5 + cables", 0.2322),
        Box((0.054, 0.033, 0.044), arm_z((-0.0122, 0, 0.035)), "Type A head box", 0.040),
        Box((0.030, 0.040, 0.030), arm_z((0.004, 0, 0.072)), "[ESTIMATE] camera", 0.040),
        Box((0.040, 0.025, 0.020), arm_z((-0.012, -0.0125, 0.0585)), "[ESTIMATE] camera pan servo (thesis ch. 2)", 0.030),
        Box((0.040, 0.025, 0.020), arm_z((-0.012, 0.0125, 0.0585)), "[ESTIMATE] camera tilt servo (thesis ch. 2)", 0.030),
        Box((0.016, 0.080, 0.110), arm_z((-0.0725, 0, -0.005)), "[ESTIMATE] PDA on the back (thesis fig. 2.1)", 0.170),
        Box((0.020, 0.045, 0.050), arm_z((-0.0665, -0.0235, -0.0365)), "[ESTIMATE] battery pack 1", 0.090),
        Box((0.020, 0.045, 0.050), arm_z((-0.0665, 0.0235, -0.0365)), "[ESTIMATE] battery pack 2", 0.090),
        Box((0.032, 0.040, 0.050), arm_z((0, -0.032, 0)), "r shoulder pitch AX-12 (section 2)", 0.0546),
        Box((0.032, 0.040, 0.050), arm_z((0, 0.032, 0)), "l shoulder pitch AX-12 (section 2)", 0.0546),
    ]
    joints.append(("waist", "revolute", "pelvis", "torso", (0, 0, 1), (-1.57, 1.57),
                   "waist AX-12 (ID 19) [ESTIMATE] axis and range; positive turns the upper body left"))

    # Limbs: (this link, Type A links merged into it, parent, joint, Type A joint link, mass, note)
    arm = [
        ("shoulder", ["shoulder_swing"], "torso", "shoulder_pitch", "shoulder_swing", 0.01125, "bkop az1M 11.25 g (section 1.5)"),
        ("upper_arm", ["upper_arm"], "shoulder", "shoulder_roll", "upper_arm", 0.0692, "bkop arm 2 with servo 69.2 g (section 1.5)"),
        ("forearm", ["lower_arm", "hand"], "upper_arm", "elbow", "lower_arm", 0.0718, "bkop arm 3 with servo 71.8 g (section 1.5)"),
    ]
    leg = [
        ("hip_yaw_link", ["hip_twist"], "pelvis", "hip_yaw", "hip_twist", 0.01475, "bkop l1M 14.75 g (section 1.5)"),
        ("hip_roll_link", ["hip_lateral"], "hip_yaw_link", "hip_roll", "hip_lateral", 0.12329, "bkop l2AM 123.29 g, 2 servos (section 1.5)"),
        ("thigh", ["upper_leg"], "hip_roll_link", "hip_pitch", "upper_leg", 0.02891, "bkop l3M 28.91 g (section 1.5)"),
        ("shank", ["lower_leg"], "thigh", "knee", "lower_leg", 0.07906, "bkop l4AM 79.06 g with knee servo (section 1.5)"),
        ("ankle_link", ["ankle_swing"], "shank", "ankle_pitch", "ankle_swing", 0.12329, "bkop l5AM 123.29 g, 2 servos (section 1.5)"),
        ("foot", ["ankle_lateral", "foot"], "ankle_link", "ankle_roll", "ankle_lateral", 0.03575, "bkop l6M 35.75 g (section 1.5)"),
    ]
    # Axes for the RIGHT side in the world frame at the zero pose; the left side uses the mirror
    # rule (x, y, z) -> (-x, y, -z) so equal angles give mirror-image poses (see file header).
    right_axis = {
        "shoulder_pitch": (0, 1, 0), "shoulder_roll": (0, 0, 1), "elbow": (0, 0, 1),
        "hip_yaw": (0, 0, -1), "hip_roll": (-1, 0, 0), "hip_pitch": (0, 1, 0), "knee": (0, 1, 0),
        "ankle_pitch": (0, 1, 0), "ankle_roll": (-1, 0, 0),
    }
    limits = {
        "shoulder_pitch": ((-2.6, 2.6), "AX-12 range +-150 deg (section 2); T-pose arm turns about itself"),
        "shoulder_roll": ((-1.5, 1.5), "Type A +-1.5 (section 1.2)"),
        "elbow": ((-1.77, 1.77), "Type A +-1.77 (section 1.2)"),
        "hip_yaw": ((-0.8, 0.8), "Type A typea.urdf +-0.8 (section 1.2)"),
        "hip_roll": ((-0.8, 0.8), "Type A +-0.8 (section 1.2)"),
        "hip_pitch": ((-2.0, 2.0), "Type A typea.urdf +-2 (section 1.2)"),
        "knee": ((0.0, 2.0), "Type A [-2, 0], sign turned so flexion is positive (section 1.2)"),
        "ankle_pitch": ((-2.0, 0.4), "Type A [-0.4, 2.0], sign turned: the large side lifts the toes (section 1.2)"),
        "ankle_roll": ((-0.8, 0.8), "Type A +-0.8 (section 1.2)"),
    }

    def side_links(side, mirror, chain, zfun):
        sign = -1 if mirror else 1
        for name, parts, parent, joint, jlink, mass, note in chain:
            lname = f"{side}_{name}"
            jp = zfun(tw[jlink][1])
            jp = [jp[0], sign * jp[1], jp[2]]
            l = link(lname, jp, mass, note)
            for part in parts:
                pieces = world_boxes(part, tw)
                for size, c in pieces:
                    c = zfun(c)
                    c = [c[0], sign * c[1], c[2]]
                    if part in ("hip_lateral", "ankle_swing"):
                        for s2, c2 in split_box(size, c):
                            l.boxes.append(Box(s2, c2, f"Type A {part} box split per servo (section 1.2)"))
                    else:
                        l.boxes.append(Box(size, c, f"Type A {part} box (section 1.2)"))
            ax = right_axis[joint]
            if mirror:
                ax = (-ax[0], ax[1], -ax[2])
            ppar = parent if parent in ("torso", "pelvis") else f"{side}_{parent}"
            joints.append((f"{side}_{joint}", "revolute", ppar, lname, ax, limits[joint][0], limits[joint][1]))

    for side, mirror in (("r", False), ("l", True)):
        side_links(side, mirror, arm, arm_z)
    for side, mirror in (("r", False), ("l", True)):
        side_links(side, mirror, leg, leg_z)

    # Order the servo joints as the AX-12 IDs 1..19 (section 1.3 map, waist = 19).
    order = ["r_shoulder_pitch", "l_shoulder_pitch", "r_shoulder_roll", "l_shoulder_roll", "r_elbow",
             "l_elbow", "r_hip_yaw", "l_hip_yaw", "r_hip_roll", "l_hip_roll", "r_hip_pitch", "l_hip_pitch",
             "r_knee", "l_knee", "r_ankle_pitch", "l_ankle_pitch", "r_ankle_roll", "l_ankle_roll", "waist"]
    byname = {j[0]: j for j in joints}
    joints = [byname[n] for n in order]

    # Acceleration boards: 8, two axes each (thesis ch. 2). Placements are [ESTIMATE]s after
    # figure 2.1 ("acceleration sensor board at shoulder"): both shoulders, chest, pelvis, both
    # thighs, both shanks. Every board lies flat so its x/y are the robot's forward/left axes.
    board_size = (0.030, 0.030, 0.004)
    board_mass = 0.008
    byl = {l.name: l for l in links}

    def top_of(l):
        return max(b.centre[2] + b.size[2] / 2 for b in l.boxes)

    def front_of(l):
        return max(b.centre[0] + b.size[0] / 2 for b in l.boxes)

    boards = []
    for side, sign in (("r", -1), ("l", 1)):
        sh = byl[f"{side}_shoulder"]
        b = sh.boxes[0]
        boards.append((f"accel_{side}_shoulder", sh.name, [b.centre[0], b.centre[1], top_of(sh) + 0.002]))
    ch = torso.boxes[0]
    boards.append(("accel_torso", "torso", [ch.centre[0] + 0.02, 0.0, ch.centre[2] + ch.size[2] / 2 + 0.002]))
    pb = pelvis.boxes[0]
    boards.append(("accel_pelvis", "pelvis", [pb.centre[0] + pb.size[0] / 2 + 0.002, 0.0, pb.centre[2]]))
    for side, sign in (("r", -1), ("l", 1)):
        th = byl[f"{side}_thigh"]
        c = th.boxes[0].centre
        boards.append((f"accel_{side}_thigh", th.name, [front_of(th) + 0.002, c[1], c[2]]))
    for side, sign in (("r", -1), ("l", 1)):
        sk = byl[f"{side}_shank"]
        c = sk.boxes[1].centre
        boards.append((f"accel_{side}_shank", sk.name, [front_of(sk) + 0.002, c[1], c[2]]))
    for name, parent, centre in boards:
        l = link(name, centre, board_mass, "[ESTIMATE] 30x30 mm sensor PCB, 8 g")
        l.boxes.append(Box(board_size, centre, "[ESTIMATE] board outline"))
        joints.append((f"{name}_joint", "fixed", parent, name, None, None, "board mount [ESTIMATE]"))
    return links, joints, byl


def box_inertia(m, s):
    return [m * (s[1] ** 2 + s[2] ** 2) / 12, m * (s[0] ** 2 + s[2] ** 2) / 12, m * (s[0] ** 2 + s[1] ** 2) / 12]


def inertial(l):
    """Mass split over the link's boxes (explicit masses where given, else by volume)."""
    fixed = sum(b.mass for b in l.boxes if b.mass is not None)
    free = [b for b in l.boxes if b.mass is None]
    vol = sum(b.size[0] * b.size[1] * b.size[2] for b in free)
    masses = []
    for b in l.boxes:
        if b.mass is not None:
            masses.append(b.mass)
        else:
            masses.append((l.mass - fixed) * b.size[0] * b.size[1] * b.size[2] / vol)
    assert abs(sum(masses) - l.mass) < 1e-9, l.name
    com = [sum(m * b.centre[i] for m, b in zip(masses, l.boxes)) / l.mass for i in range(3)]
    I = [[0.0] * 3 for _ in range(3)]
    for m, b in zip(masses, l.boxes):
        d = sub(b.centre, com)
        bi = box_inertia(m, b.size)
        for i in range(3):
            I[i][i] += bi[i]
            for j in range(3):
                I[i][j] += m * ((d[0] ** 2 + d[1] ** 2 + d[2] ** 2) * (i == j) - d[i] * d[j])
    return com, I


def f(x):
    return f"{x:.6g}"


def v(xs):
    return " ".join(f(x) for x in clean(xs))


def write(links, joints, byl):
    out = []
    w = out.append
    total = sum(l.mass for l in links)
    nboxes = sum(len(l.boxes) for l in links)
    w('<?xml version="1.0"?>')
    w("<!--")
    w("  The Bioloid of the thesis (Hein 2007, ch. 2/3.3): 19 AX-12 servos, 28 rigid bodies, 57 boxes.")
    w("  GENERATED by worker/models/tools/make_bioloid_urdf.py; edit that script, not this file.")
    w("")
    w(f"  Totals [derived]: {len(links)} links with mass, {nboxes} collision boxes, mass {total:.4f} kg,")
    w(f"  shoulder-pitch axes {SHOULDER_Z * 1000:.1f} mm above the sole in the zero pose.")
    w("")
    w("  Frames: +x forward, +y the robot's left, +z up. Every link frame is parallel to the world")
    w("  frame in the zero pose and sits on its parent joint's axis; xyz below are metres.")
    w("  Sources, as in shared/reference/bioloid.md: [Type A] = robkwan/bioloid_ros2 typea.urdf joint")
    w("  positions and boxes (its section 1.2/1.3; hip rpy from typea_pos.urdf), [bkop] = measured")
    w("  segment masses (section 1.5), [AX-12] = servo size/mass (section 2), [ESTIMATE] = no source.")
    w("  Inertias [derived]: each link's mass spread over its boxes (explicit box masses in the")
    w("  generator for pelvis and torso, otherwise by volume) and summed about the link's CoM.")
    w("")
    w("  Zero pose: legs straight, arms stretched sideways (the Bioloid's home pose, section 1.3).")
    w("  Servo joints appear first, in AX-12 ID order 1..19 (section 1.3; waist = ID 19).")
    w("  Sign conventions (positive angle, both sides, because left axes are the right axes mirrored")
    w("  by (x, y, z) -> (-x, y, -z), so equal angles give mirror-image poses):")
    w("    pitch joints (shoulder_pitch, hip_pitch, knee, ankle_pitch) turn about +y: the part below")
    w("      the joint swings backwards; knee flexion is positive, ankle pitch positive = toes down,")
    w("      hip pitch negative = leg forward;")
    w("    roll joints (hip_roll, ankle_roll) about -x on the right, +x on the left: the part below")
    w("      moves outwards (hip abduction is positive);")
    w("    hip_yaw: toes turn outwards; shoulder_roll and elbow (T-pose, vertical axes): the arm or")
    w("      forearm swings forwards; waist: upper body turns left (counter-clockwise seen from above).")
    w("  Zero angles here are this model's, not the RoboPlus 512 positions of the real robot.")
    w("")
    w("  Acceleration boards (convention read by worker/sim): a link named accel_* attached by a")
    w("  fixed joint is a two-axis board; its local x and y are the two sensor axes. The 8 boards")
    w("  sit on both shoulders (thesis fig. 2.1), chest, pelvis, thighs and shanks [ESTIMATE].")
    w("-->")
    w('<robot name="bioloid_simloid">')
    w("")
    lmap = {l.name: l for l in links}
    for j in joints:
        name, typ, parent, child = j[0], j[1], j[2], j[3]
        po, co = lmap[parent].origin, lmap[child].origin
        xyz = sub(co, po)
        if typ == "revolute":
            ax, lim, note = j[4], j[5], j[6]
            w(f'  <!-- {name}: limits {note} -->')
            w(f'  <joint name="{name}" type="revolute">')
            w(f'    <parent link="{parent}"/>')
            w(f'    <child link="{child}"/>')
            w(f'    <origin xyz="{v(xyz)}" rpy="0 0 0"/>')
            w(f'    <axis xyz="{v(ax)}"/>')
            w(f'    <limit lower="{f(lim[0])}" upper="{f(lim[1])}" effort="1.62" velocity="5.34"/>')
            w("  </joint>")
        else:
            w(f'  <!-- {name}: {j[6]} -->')
            w(f'  <joint name="{name}" type="fixed">')
            w(f'    <parent link="{parent}"/>')
            w(f'    <child link="{child}"/>')
            w(f'    <origin xyz="{v(xyz)}" rpy="0 0 0"/>')
            w("  </joint>")
    w("")
    for l in links:
        com, I = inertial(l)
        w(f'  <!-- {l.name}: mass {l.note} -->')
        w(f'  <link name="{l.name}">')
        w("    <inertial>")
        w(f'      <origin xyz="{v(sub(com, l.origin))}" rpy="0 0 0"/>')
        w(f'      <mass value="{f(l.mass)}"/>')
        w(f'      <inertia ixx="{f(I[0][0])}" ixy="{f(I[0][1])}" ixz="{f(I[0][2])}" '
          f'iyy="{f(I[1][1])}" iyz="{f(I[1][2])}" izz="{f(I[2][2])}"/>')
        w("    </inertial>")
        for b in l.boxes:
            w(f"    <!-- {b.note} -->")
            w("    <collision>")
            w(f'      <origin xyz="{v(sub(b.centre, l.origin))}" rpy="0 0 0"/>')
            w(f'      <geometry><box size="{v(b.size)}"/></geometry>')
            w("    </collision>")
        w("  </link>")
    w("</robot>")
    return "\n".join(out) + "\n", total, nboxes


def main():
    links, joints, byl = build()
    text, total, nboxes = write(links, joints, byl)
    sys.stdout.write(text)
    tw = typea_world()
    # Consistency with section 1.3 (Type A world joint positions, right side, mm).
    expect = {"upper_arm": (14, -76, 0), "lower_arm": (14, -143.5, 0), "hip_twist": (0, -38.5, -65.5),
              "hip_lateral": (0, -38.5, -115.5), "lower_leg": (-14.5, -38.5, -190.5),
              "ankle_swing": (0, -38.5, -261.5)}
    for k, e in expect.items():
        p = [x * 1000 for x in tw[k][1]]
        assert all(abs(p[i] - e[i]) < 1e-6 for i in range(3)), (k, p, e)
    sole = min(b.centre[2] - b.size[2] / 2 for l in links for b in l.boxes)
    print(f"links {len(links)} boxes {nboxes} mass {total:.4f} sole {sole:.6f}", file=sys.stderr)


if __name__ == "__main__":
    main()

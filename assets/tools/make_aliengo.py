#!/usr/bin/env python3
"""Writes glissade's robot description (assets/aliengo.urdf, assets/belly_shell.obj).

The figures come from the upstream Aliengo description (unitree_ros, BSD-3-Clause), passed as
the first argument. What this script changes, and why:

* the massless `base` link and the 1 g `imu_link` are dropped (a massless root pins a rapier
  robot in the air; the IMU sits at the trunk origin anyway);
* every rotor (a fixed child link of trunk, hip or thigh) is folded into its parent link with
  the parallel-axis theorem, so the robot has 4 x 4 + 2 bodies instead of 30;
* joints get the names LF/RF/LH/RH x HAA/HFE/KFE (hip abduction, hip flexion, knee flexion);
  the hip flexion joint, `continuous` upstream, becomes `revolute` with the hardware range
  -120 deg .. +240 deg quoted by the upstream xacro;
* collision shapes are primitives without rotations (boxes written in the link frame);
* every actuated joint gets the joint losses identified on the real robot (armature,
  viscous damping, Coulomb friction) in `<dynamics damping friction armature>`;
* the belly shell is added: a fixed child of the trunk, a smooth convex hull (flat bottom,
  elliptical rounded sides, nose and tail), 0.6 kg spread over its surface.

Only the standard library is used. Run: python3 assets/tools/make_aliengo.py REF.urdf assets/
"""

import math
import sys
import xml.etree.ElementTree as ET

# Joint losses identified on the real Aliengo (iit-DLSLab simple-robot-identification-isaaclab,
# robot_model/aliengo/isaaclab_identified_parameters.py; shared/notes/actuators.md), rounded to
# three figures: per joint (armature kg m^2, viscous damping N m s/rad, Coulomb friction N m),
# in leg order LF, RF, LH, RH. URDF's <dynamics> carries damping and friction; `armature` is
# glissade's extra attribute on the same element (MuJoCo's name for reflected rotor inertia).
LEGS_ORDER = ["LF", "RF", "LH", "RH"]
IDENTIFIED = {
    "HAA": [(0.00172, 0.275, 0.400), (0.00267, 0.269, 0.425), (0.00320, 0.285, 0.366), (0.00177, 0.312, 0.656)],
    "HFE": [(0.0139, 0.241, 0.335), (0.0134, 0.256, 0.311), (0.0134, 0.260, 0.298), (0.0136, 0.269, 0.327)],
    "KFE": [(0.0151, 0.302, 0.429), (0.0152, 0.304, 0.312), (0.0144, 0.306, 0.380), (0.0145, 0.291, 0.565)],
}

UPSTREAM_LEGS = {"FL": "LF", "FR": "RF", "RL": "LH", "RR": "RH"}
JOINT_SUFFIX = {"hip": "HAA", "thigh": "HFE", "calf": "KFE"}

# Belly shell, trunk frame (metres). Top face glued to the trunk box bottom (z = -0.056).
SHELL_TOP_Z = -0.056
SHELL_DEPTH = 0.060  # bottom at 0.116 m below the trunk origin
SHELL_TOP_HALF = (0.320, 0.090)  # half-length, half-width where it meets the trunk
SHELL_BOTTOM_HALF = (0.200, 0.050)  # flat bottom plate (the contact patch on a rigid ramp)
SHELL_MASS = 0.6  # kg, thin composite shell
SHELL_OUTLINE_EXPONENT = 4.0  # superellipse: rounded-rectangle outline
SHELL_RINGS = 7
SHELL_OUTLINE_POINTS = 32


def vec(text):
    return [float(v) for v in text.split()]


def inertia_matrix(el):
    g = {k: float(el.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    return [
        [g["ixx"], g["ixy"], g["ixz"]],
        [g["ixy"], g["iyy"], g["iyz"]],
        [g["ixz"], g["iyz"], g["izz"]],
    ]


def read_inertial(link):
    inertial = link.find("inertial")
    origin = inertial.find("origin")  # absent means the link origin (URDF default)
    rpy = vec(origin.get("rpy", "0 0 0")) if origin is not None else [0.0] * 3
    assert all(abs(a) < 1e-12 for a in rpy), "inertial rotations are not supported"
    return {
        "mass": float(inertial.find("mass").get("value")),
        "com": vec(origin.get("xyz")) if origin is not None else [0.0] * 3,
        "inertia": inertia_matrix(inertial.find("inertia")),
    }


def combine(bodies):
    """Mass, centre of mass and inertia about it of point-located bodies [(mass, com, I_com)]."""
    mass = sum(m for m, _, _ in bodies)
    com = [sum(m * c[i] for m, c, _ in bodies) / mass for i in range(3)]
    total = [[0.0] * 3 for _ in range(3)]
    for m, c, inertia in bodies:
        d = [c[i] - com[i] for i in range(3)]
        dd = sum(x * x for x in d)
        for i in range(3):
            for j in range(3):
                total[i][j] += inertia[i][j] + m * ((dd if i == j else 0.0) - d[i] * d[j])
    return mass, com, total


def superellipse(half_x, half_y, n_points, exponent):
    pts = []
    for k in range(n_points):
        t = 2.0 * math.pi * k / n_points
        c, s = math.cos(t), math.sin(t)
        x = half_x * math.copysign(abs(c) ** (2.0 / exponent), c)
        y = half_y * math.copysign(abs(s) ** (2.0 / exponent), s)
        pts.append((x, y))
    return pts


def shell_mesh():
    """Rings from the flat bottom (theta = 0) to the top (theta = pi/2), elliptical profile."""
    vertices, faces = [], []
    for r in range(SHELL_RINGS):
        theta = 0.5 * math.pi * r / (SHELL_RINGS - 1)
        hx = SHELL_BOTTOM_HALF[0] + (SHELL_TOP_HALF[0] - SHELL_BOTTOM_HALF[0]) * math.sin(theta)
        hy = SHELL_BOTTOM_HALF[1] + (SHELL_TOP_HALF[1] - SHELL_BOTTOM_HALF[1]) * math.sin(theta)
        z = -SHELL_DEPTH * math.cos(theta)
        for x, y in superellipse(hx, hy, SHELL_OUTLINE_POINTS, SHELL_OUTLINE_EXPONENT):
            vertices.append((x, y, z))
    n = SHELL_OUTLINE_POINTS
    for r in range(SHELL_RINGS - 1):
        for k in range(n):
            a, b = r * n + k, r * n + (k + 1) % n
            c, d = a + n, b + n
            faces += [(a, c, b), (b, c, d)]
    bottom = len(vertices)
    vertices.append((0.0, 0.0, -SHELL_DEPTH))
    top = len(vertices)
    vertices.append((0.0, 0.0, 0.0))
    for k in range(n):
        faces.append((bottom, k, (k + 1) % n))
        last = (SHELL_RINGS - 1) * n
        faces.append((top, last + (k + 1) % n, last + k))
    return vertices, faces


def shell_mass_properties(vertices, faces):
    """Thin shell of uniform areal density over the closed surface (triangle-centroid lumps)."""
    lumps, area_total = [], 0.0
    for f in faces:
        p = [vertices[i] for i in f]
        u = [p[1][i] - p[0][i] for i in range(3)]
        v = [p[2][i] - p[0][i] for i in range(3)]
        cross = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        area = 0.5 * math.sqrt(sum(c * c for c in cross))
        centroid = [sum(q[i] for q in p) / 3.0 for i in range(3)]
        lumps.append((area, centroid))
        area_total += area
    zero = [[0.0] * 3 for _ in range(3)]
    bodies = [(SHELL_MASS * a / area_total, c, zero) for a, c in lumps]
    return combine(bodies) + (area_total,)


def fmt(x):
    if abs(x) < 1e-10:  # centroid-sampling round-off, not a figure
        x = 0.0
    return f"{x:.9g}"


def inertial_xml(mass, com, inertia, indent):
    i = inertia
    return (
        f'{indent}<inertial>\n'
        f'{indent}  <origin xyz="{" ".join(fmt(c) for c in com)}" rpy="0 0 0"/>\n'
        f'{indent}  <mass value="{fmt(mass)}"/>\n'
        f'{indent}  <inertia ixx="{fmt(i[0][0])}" ixy="{fmt(i[0][1])}" ixz="{fmt(i[0][2])}" '
        f'iyy="{fmt(i[1][1])}" iyz="{fmt(i[1][2])}" izz="{fmt(i[2][2])}"/>\n'
        f'{indent}</inertial>\n'
    )


def collision_xml(geometry, xyz, indent):
    return (
        f'{indent}<collision>\n'
        f'{indent}  <origin xyz="{xyz}" rpy="0 0 0"/>\n'
        f'{indent}  <geometry>{geometry}</geometry>\n'
        f'{indent}</collision>\n'
    )


def main(reference, out_dir):
    root = ET.parse(reference).getroot()
    links = {l.get("name"): l for l in root.findall("link")}
    joints = {j.get("name"): j for j in root.findall("joint")}

    def child_rotor(parent, rotor):
        joint = joints[f"{rotor}_joint"]
        assert joint.find("parent").get("link") == parent
        r = read_inertial(links[rotor])
        offset = vec(joint.find("origin").get("xyz"))
        return (r["mass"], [offset[i] + r["com"][i] for i in range(3)], r["inertia"])

    def link_with_rotors(name, rotors):
        own = read_inertial(links[name])
        parts = [(own["mass"], own["com"], own["inertia"])]
        parts += [child_rotor(name, rotor) for rotor in rotors]
        return combine(parts)

    out = []
    out.append('<?xml version="1.0"?>\n')
    out.append(
        "<!-- glissade's Unitree Aliengo, written by assets/tools/make_aliengo.py from the figures\n"
        "     of unitreerobotics/unitree_ros robots/aliengo_description (BSD-3-Clause,\n"
        "     Copyright (c) 2016-2022 HangZhou YuShu TECHNOLOGY CO.,LTD.). Rotors folded into their\n"
        "     parent links, massless links removed, belly shell added. Units: m, kg, rad, N m. -->\n"
    )
    out.append('<robot name="aliengo_glissade">\n')

    trunk = link_with_rotors("trunk", [f"{u}_hip_rotor" for u in UPSTREAM_LEGS])
    out.append('  <link name="trunk">\n')
    out.append(inertial_xml(*trunk, "    "))
    out.append(collision_xml('<box size="0.647 0.15 0.112"/>', "0 0 0", "    "))
    out.append("  </link>\n")

    vertices, faces = shell_mesh()
    shell_m, shell_com, shell_i, shell_area = shell_mass_properties(vertices, faces)
    out.append('  <link name="belly_shell">\n')
    out.append(inertial_xml(shell_m, shell_com, shell_i, "    "))
    out.append(collision_xml('<mesh filename="belly_shell.obj"/>', "0 0 0", "    "))
    out.append("  </link>\n")
    out.append('  <joint name="belly_shell_fixed" type="fixed">\n')
    out.append(f'    <origin xyz="0 0 {fmt(SHELL_TOP_Z)}" rpy="0 0 0"/>\n')
    out.append('    <parent link="trunk"/>\n    <child link="belly_shell"/>\n  </joint>\n')

    total = trunk[0] + shell_m
    for up, leg in UPSTREAM_LEGS.items():
        side = 1.0 if leg[0] == "L" else -1.0
        hip = link_with_rotors(f"{up}_hip", [f"{up}_thigh_rotor"])
        thigh = link_with_rotors(f"{up}_thigh", [f"{up}_calf_rotor"])
        calf = read_inertial(links[f"{up}_calf"])
        foot = read_inertial(links[f"{up}_foot"])
        bodies = {
            "hip": (hip, f'<cylinder radius="0.046" length="0.0418"/>', f"0 {fmt(side * 0.083)} 0"),
            "thigh": (thigh, '<box size="0.043 0.0374 0.25"/>', "0 0 -0.125"),
            "calf": ((calf["mass"], calf["com"], calf["inertia"]), '<box size="0.016 0.0208 0.25"/>', "0 0 -0.125"),
        }
        parent = "trunk"
        for part in ("hip", "thigh", "calf"):
            (mass, com, inertia), geometry, xyz = bodies[part]
            total += mass
            upstream = joints[f"{up}_{part}_joint"]
            limit = upstream.find("limit")
            lower, upper = limit.get("lower"), limit.get("upper")
            if part == "thigh":
                lower, upper = fmt(math.radians(-120.0)), fmt(math.radians(240.0))
            cyl = part == "hip"
            out.append(f'  <link name="{leg}_{part}">\n')
            out.append(inertial_xml(mass, com, inertia, "    "))
            if cyl:
                # The cylinder axis is the link's y axis: URDF cylinders are z-aligned, so rotate.
                out.append(
                    f'    <collision>\n      <origin xyz="{xyz}" rpy="1.5707963267948966 0 0"/>\n'
                    f"      <geometry>{geometry}</geometry>\n    </collision>\n"
                )
            else:
                out.append(collision_xml(geometry, xyz, "    "))
            out.append("  </link>\n")
            out.append(f'  <joint name="{leg}_{JOINT_SUFFIX[part]}" type="revolute">\n')
            out.append(f'    <origin xyz="{upstream.find("origin").get("xyz")}" rpy="0 0 0"/>\n')
            out.append(f'    <parent link="{parent}"/>\n    <child link="{leg}_{part}"/>\n')
            out.append(f'    <axis xyz="{upstream.find("axis").get("xyz")}"/>\n')
            out.append(
                f'    <limit lower="{lower}" upper="{upper}" effort="{limit.get("effort")}" '
                f'velocity="{limit.get("velocity")}"/>\n'
            )
            armature, damping, friction = IDENTIFIED[JOINT_SUFFIX[part]][LEGS_ORDER.index(leg)]
            out.append(
                f'    <dynamics damping="{damping}" friction="{friction}" armature="{armature}"/>\n'
            )
            out.append("  </joint>\n")
            parent = f"{leg}_{part}"
        total += foot["mass"]
        out.append(f'  <link name="{leg}_foot">\n')
        out.append(inertial_xml(foot["mass"], foot["com"], foot["inertia"], "    "))
        out.append(collision_xml('<sphere radius="0.0265"/>', "0 0 0", "    "))
        out.append("  </link>\n")
        out.append(f'  <joint name="{leg}_foot_fixed" type="fixed">\n')
        out.append(f'    <origin xyz="{joints[f"{up}_foot_fixed"].find("origin").get("xyz")}" rpy="0 0 0"/>\n')
        out.append(f'    <parent link="{leg}_calf"/>\n    <child link="{leg}_foot"/>\n  </joint>\n')
    out.append("</robot>\n")

    with open(f"{out_dir}/aliengo.urdf", "w") as f:
        f.write("".join(out))
    with open(f"{out_dir}/belly_shell.obj", "w") as f:
        f.write("# glissade belly shell (assets/tools/make_aliengo.py), metres, belly_shell link frame\n")
        for v in vertices:
            f.write("v " + " ".join(fmt(c) for c in v) + "\n")
        for a, b, c in faces:
            f.write(f"f {a + 1} {b + 1} {c + 1}\n")
    print(f"total mass {total:.4f} kg; shell {shell_m:.3f} kg, area {shell_area:.4f} m^2, "
          f"com {[round(c, 4) for c in shell_com]}, inertia diag "
          f"{[round(shell_i[i][i], 6) for i in range(3)]}; trunk with rotors {trunk[0]:.3f} kg")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])

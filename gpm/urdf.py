"""URDF of the GPM2002's three serial chains, written from a :class:`~gpm.params.RobotParams`.

The URDF describes a tree: ``base -> a_i -> La_i -> b_i -> Lb_i -> tip_i`` for i = 1, 2, 3,
all revolute about z (SPEC.md section 1, Fig. 1). The loop is closed afterwards by constraints
(:mod:`gpm.robot`). Each link's centre of mass lies on its axis (x of its joint frame) at the
distance of Table 1; its inertia about z is Table 1's. The in-plane dynamics do not depend on
Ixx and Iyy: they are set to Izz, which satisfies the triangle inequalities of a physical body.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from gpm.params import GPM2002, LinkParams, RobotParams

ROBOT_NAME = "gpm2002"


def _fmt(x: float) -> str:
    return repr(float(x))


def _link(name: str, link: LinkParams) -> str:
    j = _fmt(link.inertia)
    return (
        f'  <link name="{name}">\n'
        "    <inertial>\n"
        f'      <origin xyz="{_fmt(link.com)} 0 0" rpy="0 0 0"/>\n'
        f'      <mass value="{_fmt(link.mass)}"/>\n'
        f'      <inertia ixx="{j}" ixy="0" ixz="0" iyy="{j}" iyz="0" izz="{j}"/>\n'
        "    </inertial>\n"
        "  </link>\n"
    )


def _revolute(name: str, parent: str, child: str, x: float, y: float) -> str:
    return (
        f'  <joint name="{name}" type="revolute">\n'
        f'    <parent link="{parent}"/>\n'
        f'    <child link="{child}"/>\n'
        f'    <origin xyz="{_fmt(x)} {_fmt(y)} 0" rpy="0 0 0"/>\n'
        '    <axis xyz="0 0 1"/>\n'
        '    <limit lower="-1e4" upper="1e4" effort="1e4" velocity="1e4"/>\n'
        "  </joint>\n"
    )


def write_urdf(params: RobotParams = GPM2002) -> str:
    """URDF text of the three serial chains for a parameter set.

    Args:
        params: Geometry and link data; the paper's GPM2002 by default.

    Returns:
        The URDF document. Joints ``a{i}`` (active, at A_i) and ``b{i}`` (passive elbow, at
        distance l on La_i); frames ``tip{i}`` at distance l on Lb_i (the end-effector point O).
    """
    parts = [
        '<?xml version="1.0"?>\n',
        f"<!-- Written by gpm.urdf.write_urdf; SI units; {ROBOT_NAME} three serial chains. -->\n",
        f'<robot name="{ROBOT_NAME}">\n',
        '  <link name="base"/>\n',
    ]
    l = params.length
    for i, ((xa, ya), la, lb) in enumerate(
        zip(params.base, params.links_a, params.links_b, strict=True), start=1
    ):
        parts.append(_revolute(f"a{i}", "base", f"La{i}", xa, ya))
        parts.append(_link(f"La{i}", la))
        parts.append(_revolute(f"b{i}", f"La{i}", f"Lb{i}", l, 0.0))
        parts.append(_link(f"Lb{i}", lb))
        parts.append(
            f'  <joint name="tip{i}_joint" type="fixed">\n'
            f'    <parent link="Lb{i}"/>\n'
            f'    <child link="tip{i}"/>\n'
            f'    <origin xyz="{_fmt(l)} 0 0" rpy="0 0 0"/>\n'
            "  </joint>\n"
            f'  <link name="tip{i}"/>\n'
        )
    parts.append("</robot>\n")
    return "".join(parts)


def urdf_path() -> Path:
    """Path of the shipped ``gpm2002.urdf``, package data of :mod:`gpm` (``gpm/data/``).

    In the source tree ``gpm/data/gpm2002.urdf`` is a link to the source file
    ``urdf/gpm2002.urdf`` at the repository's top; the wheel ships the file itself.
    """
    return Path(str(resources.files("gpm") / "data" / "gpm2002.urdf"))

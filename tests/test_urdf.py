"""The URDF writer (gpm.urdf) and the committed urdf/gpm2002.urdf: they carry the parameters."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import closed_form as cf
import numpy as np
import pinocchio as pin
from conftest import PROPERTY, active_torques, ee_velocities, joint_velocities, reachable_points
from hypothesis import given

import gpm
from gpm.urdf import urdf_path

REPO = Path(__file__).resolve().parent.parent

CUSTOM = gpm.RobotParams(
    base=((0.0, 0.30), (0.50, 0.0), (0.52, 0.62)),
    length=0.30,
    links_a=(
        gpm.LinkParams(mass=2.0, com=0.10, inertia=0.020),
        gpm.LinkParams(mass=1.5, com=0.12, inertia=0.015),
        gpm.LinkParams(mass=1.0, com=-0.02, inertia=0.010),  # centre of mass behind the joint
    ),
    links_b=(
        gpm.LinkParams(mass=0.8, com=0.15, inertia=0.008),
        gpm.LinkParams(mass=0.6, com=0.10, inertia=0.005),
        gpm.LinkParams(mass=0.5, com=0.14, inertia=0.004),
    ),
)
CUSTOM_ROBOT = gpm.Robot(CUSTOM)


def test_committed_urdf_is_what_write_urdf_writes():
    committed = (REPO / "urdf" / "gpm2002.urdf").read_text()
    assert committed == gpm.write_urdf()
    assert committed == gpm.write_urdf(gpm.GPM2002)
    assert urdf_path().read_text() == committed


def _xyz(elem: ET.Element) -> tuple[float, ...]:
    return tuple(float(v) for v in elem.find("origin").get("xyz").split())


def test_urdf_text_carries_every_parameter():
    """Parse the XML by hand: joint origins (base, l), masses, COM offsets and inertias."""
    root = ET.fromstring(gpm.write_urdf(CUSTOM))
    joints = {j.get("name"): j for j in root.iter("joint")}
    links = {k.get("name"): k for k in root.iter("link")}
    l = CUSTOM.length
    for i in range(3):
        n = i + 1
        assert joints[f"a{n}"].get("type") == joints[f"b{n}"].get("type") == "revolute"
        assert joints[f"a{n}"].find("parent").get("link") == "base"
        assert _xyz(joints[f"a{n}"]) == (*CUSTOM.base[i], 0.0)
        assert _xyz(joints[f"b{n}"]) == (l, 0.0, 0.0)
        assert _xyz(joints[f"tip{n}_joint"]) == (l, 0.0, 0.0)
        for j in (f"a{n}", f"b{n}"):
            assert joints[j].find("axis").get("xyz") == "0 0 1"
        for name, link in ((f"La{n}", CUSTOM.links_a[i]), (f"Lb{n}", CUSTOM.links_b[i])):
            inertial = links[name].find("inertial")
            assert float(inertial.find("mass").get("value")) == link.mass
            assert _xyz(inertial) == (link.com, 0.0, 0.0)
            assert float(inertial.find("inertia").get("izz")) == link.inertia


def test_pinocchio_model_of_custom_params():
    """The loaded model: joint placements and spatial inertias (mass, COM lever, rotational inertia)."""
    model = CUSTOM_ROBOT.model
    l = CUSTOM.length
    for i in range(3):
        ja, jb = model.getJointId(f"a{i + 1}"), model.getJointId(f"b{i + 1}")
        np.testing.assert_array_equal(model.jointPlacements[ja].translation, [*CUSTOM.base[i], 0.0])
        np.testing.assert_array_equal(model.jointPlacements[jb].translation, [l, 0.0, 0.0])
        for j, link in ((ja, CUSTOM.links_a[i]), (jb, CUSTOM.links_b[i])):
            inertia = model.inertias[j]
            assert inertia.mass == link.mass
            np.testing.assert_array_equal(inertia.lever, [link.com, 0.0, 0.0])
            np.testing.assert_allclose(inertia.inertia[2, 2], link.inertia, rtol=1e-15)
    # the default robot loads the committed file, whose model is the same as the written text's
    a = gpm.Robot().model
    b = pin.buildModelFromXML(gpm.write_urdf())
    for j in range(1, a.njoints):
        np.testing.assert_array_equal(
            a.inertias[j].toDynamicParameters(), b.inertias[j].toDynamicParameters()
        )
        np.testing.assert_array_equal(a.jointPlacements[j].translation, b.jointPlacements[j].translation)


@PROPERTY
@given(
    p=reachable_points(params=CUSTOM), dp=ee_velocities(), dtheta=joint_velocities(), tau_a=active_torques()
)
def test_custom_params_reach_the_dynamics(p, dp, dtheta, tau_a):
    """Another base, length and masses: IK, M, C dtheta, A and forward dynamics follow the closed form."""
    theta = CUSTOM_ROBOT.inverse_kinematics(p)
    np.testing.assert_allclose(cf.angle_diff(theta, cf.ik(CUSTOM, p)), 0.0, rtol=0, atol=1e-13)
    np.testing.assert_allclose(
        CUSTOM_ROBOT.mass_matrix(theta), cf.mass_matrix(CUSTOM, theta), rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(
        CUSTOM_ROBOT.coriolis_matrix(theta, dtheta) @ dtheta,
        cf.coriolis(CUSTOM, theta, dtheta) @ dtheta,
        rtol=0,
        atol=1e-12,
    )
    np.testing.assert_allclose(
        CUSTOM_ROBOT.constraint_jacobian(theta), cf.A(CUSTOM, theta), rtol=0, atol=1e-12
    )
    dth = cf.velocity_map(CUSTOM, theta) @ dp
    ddtheta = CUSTOM_ROBOT.forward_dynamics(theta, dth, tau_a)
    expected, _ = cf.kkt_forward_dynamics(CUSTOM, theta, dth, tau_a)
    np.testing.assert_allclose(ddtheta, expected, rtol=0, atol=1e-10 * max(1.0, np.abs(expected).max()))
    # and it differs from the GPM2002's: the writer did not fall back to the defaults
    assert np.abs(cf.mass_matrix(CUSTOM, theta) - cf.mass_matrix(gpm.GPM2002, theta)).max() > 1e-3

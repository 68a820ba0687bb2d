"""Shared fixtures and hypothesis strategies of the whole test suite.

Strategies (import them with ``from conftest import reachable_points, ...``):
    reachable_points(min_sine=0.1, params=GPM2002) -> points (2,) [m] reachable by all three
        chains with |sin(tb_i - ta_i)| >= min_sine for every chain (margin from singularities).
    ee_velocities(max_speed=1.0) -> end-effector velocities dp (2,) [m/s], |dp| <= max_speed.
    ee_accelerations(max_acc=10.0) -> end-effector accelerations ddp (2,) [m/s^2].
    joint_velocities(max_rate=10.0) -> any dtheta (6,) [rad/s] (not necessarily loop-consistent).
    joint_accelerations(max_acc=100.0) -> any ddtheta (6,) [rad/s^2].
    active_torques(max_torque=5.0) -> tau_a (3,) [N m].

``PROPERTY`` is the settings profile of the model's property tests: 200 examples, no deadline.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, settings
from hypothesis import strategies as st

import gpm

# CI runs the same examples every time (HYPOTHESIS_PROFILE=ci, .ci/run); a local run explores anew
settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

PROPERTY = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.fixture(scope="module")
def dask_client():
    """A Dask client on an in-process LocalCluster (2 workers of 1 thread), one per test module;
    skips the module's Dask tests when ``distributed`` (the ``dask`` extra) is not installed."""
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0"
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        yield client


@pytest.fixture(scope="session")
def robot() -> gpm.Robot:
    """The paper's GPM2002 (read-only: do not mutate its params or modes)."""
    return gpm.Robot()


def _chain_sine(params: gpm.RobotParams, p: np.ndarray, i: int) -> float:
    """|sin(tb_i - ta_i)| = 2 u sqrt(1 - u^2), u = d_i / 2l (eqs 1-3: tb_i - ta_i = -2 m_i arccos u)."""
    u = math.hypot(p[0] - params.base[i][0], p[1] - params.base[i][1]) / params.reach
    return 2.0 * u * math.sqrt(max(0.0, 1.0 - u * u))


def _ray_exit(params: gpm.RobotParams, c: np.ndarray, direction: np.ndarray, rho: float) -> float:
    """Smallest t > 0 where c + t direction leaves one of the disks |x - A_i| <= rho."""
    t = np.inf
    for xa, ya in params.base:
        w = c - np.array([xa, ya])
        b = float(w @ direction)
        t = min(t, -b + math.sqrt(b * b - (w @ w - rho * rho)))
    return t


@st.composite
def reachable_points(draw, min_sine: float = 0.1, params: gpm.RobotParams = gpm.GPM2002) -> np.ndarray:
    """A point (2,) [m] inside all three reach disks, with every |sin(tb_i - ta_i)| >= min_sine.

    Drawn uniformly in area in polar coordinates about the centroid of the base joints, out to the
    disks |p - A_i| <= 2 l u_max, where 2 u_max sqrt(1 - u_max^2) = min_sine (stretched-chain
    margin); the near-folded side (u small) is then filtered, which rejects almost nothing.
    The centroid must lie inside those disks (true for the GPM2002 and nearby geometries).
    """
    u_max = math.sqrt(0.5 * (1.0 + math.sqrt(1.0 - min_sine**2)))
    c = np.mean(np.asarray(params.base), axis=0)
    phi = draw(st.floats(0.0, 2.0 * math.pi, exclude_max=True))
    s = draw(st.floats(0.0, 1.0))
    direction = np.array([math.cos(phi), math.sin(phi)])
    p = c + math.sqrt(s) * _ray_exit(params, c, direction, params.reach * u_max) * (1.0 - 1e-9) * direction
    assume(all(_chain_sine(params, p, i) >= min_sine for i in range(3)))
    return p


def _vectors(n: int, bound: float) -> st.SearchStrategy[np.ndarray]:
    return st.lists(st.floats(-bound, bound), min_size=n, max_size=n).map(np.array)


def ee_velocities(max_speed: float = 1.0) -> st.SearchStrategy[np.ndarray]:
    """End-effector velocity dp (2,) [m/s] with |dp| <= max_speed (the paper runs 0.2, 0.5 m/s)."""
    return st.tuples(st.floats(0.0, max_speed), st.floats(0.0, 2.0 * math.pi)).map(
        lambda rp: rp[0] * np.array([math.cos(rp[1]), math.sin(rp[1])])
    )


def ee_accelerations(max_acc: float = 10.0) -> st.SearchStrategy[np.ndarray]:
    """End-effector acceleration ddp (2,) [m/s^2], each component within max_acc (paper: 4, 10)."""
    return _vectors(2, max_acc)


def joint_velocities(max_rate: float = 10.0) -> st.SearchStrategy[np.ndarray]:
    """Joint velocities dtheta (6,) [rad/s], independent (not constrained by A dtheta = 0)."""
    return _vectors(6, max_rate)


def joint_accelerations(max_acc: float = 100.0) -> st.SearchStrategy[np.ndarray]:
    """Joint accelerations ddtheta (6,) [rad/s^2], independent."""
    return _vectors(6, max_acc)


def active_torques(max_torque: float = 5.0) -> st.SearchStrategy[np.ndarray]:
    """Active-joint torques tau_a (3,) [N m]."""
    return _vectors(3, max_torque)

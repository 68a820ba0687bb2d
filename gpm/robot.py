"""The GPM2002 as a Pinocchio model of three serial chains closed by loop constraints.

Pinocchio loads the URDF tree (:mod:`gpm.urdf`); the loop closure of eq 18 is declared with two
``RigidConstraintModel`` point constraints (tip of chain 2, and of chain 3, on the tip of chain 1),
expressed in ``LOCAL_WORLD_ALIGNED`` so that their x, y rows are dH/dq of eq 18. The z rows of a
3-D point constraint are identically zero on this planar mechanism and are dropped.

Coordinates. Pinocchio's ``q`` holds, per chain, the base angle and the elbow's relative angle:
q = [ta1, tb1 - ta1, ta2, tb2 - ta2, ta3, tb3 - ta3]; the paper's theta (SPEC.md section 1)
holds absolute angles. Both are related by a constant matrix, q = T theta, hence v = T dtheta,
a = T ddtheta, and, by invariance of power tau_q^T v = tau^T dtheta, tau = T^T tau_q. So
M = T^T M_q T, C = T^T C_q T and A = A_q T.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from gpm import kinematics as kin
from gpm.errors import InputError, SingularityError
from gpm.forward_kinematics import ForwardKinematics, forward_kinematics
from gpm.params import GPM2002, RobotParams
from gpm.singularity import Singularity, singularity
from gpm.urdf import urdf_path, write_urdf
from gpm.validation import as_array, as_points, in_range, shown

CONSTRAINT_ROWS = np.array([0, 1, 3, 4])
"""Rows x, y of the two 3-D point constraints, in the order of H in eq 18."""

CLOSURE_TOL = 1e-5
"""Largest loop-closure residual |H| [m] (eq 18) of a pose given to the dynamics: the plant drifts
by at most ~1e-6 m, measured angles close to ~1e-7 m; a larger |H| is not a pose of the mechanism."""


def _as_modes(modes: npt.ArrayLike) -> np.ndarray:
    """Working modes (3,) of eq 1, each +1 or -1, or :class:`InputError`."""
    try:
        m = np.asarray(modes, dtype=float)
    except (TypeError, ValueError):
        m = np.empty(0)
    if m.shape != (3,) or not np.all(np.isin(m, (-1.0, 1.0))):
        raise InputError(
            f"modes must be three values in {{+1, -1}}, got {shown(modes)}",
            name="modes",
            value=modes,
            expected="(3,) of +-1",
        )
    return m


class Robot:
    """The closed-chain GPM2002 (or any parameter set of the same architecture).

    Args:
        params: Geometry and link data; the paper's GPM2002 (SPEC.md section 1, Table 1) by default.
        modes: Working mode of each chain, +1 for the paper's "+ arccos" of eq 1, or -1.
        singular_tol: A chain counts as singular where |sin(tb_i - ta_i)| is below this.

    Attributes:
        params: The parameter record.
        model: Pinocchio model of the open tree, loaded from URDF.
        data: Its Pinocchio data.
        constraint_models: The two loop closures (``RigidConstraintModel``).
        constraint_datas: Their data.
        T: 6x6 matrix with q = T theta.
    """

    def __init__(
        self,
        params: RobotParams | None = None,
        modes: npt.ArrayLike = (1, 1, 1),
        singular_tol: float = 1e-6,
    ) -> None:
        self.params = GPM2002 if params is None else params
        if not isinstance(self.params, RobotParams):
            raise InputError(
                f"params must be a gpm.RobotParams, got {type(params).__name__}",
                name="params",
                value=params,
                expected="gpm.RobotParams",
            )
        self.modes = _as_modes(modes)
        self.singular_tol = in_range("singular_tol", singular_tol, 0.0, 1.0, "", meaning="a |sin| threshold")
        if self.params == GPM2002:
            self.model = pin.buildModelFromUrdf(str(urdf_path()))
        else:
            self.model = pin.buildModelFromXML(write_urdf(self.params))
        self.data = self.model.createData()
        self.T = np.zeros((6, 6))
        # q[ia[i]] = ta_i (active joint i), q[ib[i]] = tb_i - ta_i (elbow i's relative angle)
        self.ia = [self.model.joints[self.model.getJointId(f"a{i + 1}")].idx_q for i in range(3)]
        self.ib = [self.model.joints[self.model.getJointId(f"b{i + 1}")].idx_q for i in range(3)]
        for i, (ia, ib) in enumerate(zip(self.ia, self.ib, strict=True)):
            self.T[ia, i] = 1.0
            self.T[ib, 3 + i] = 1.0
            self.T[ib, i] = -1.0
        self.T_inv = np.linalg.inv(self.T)
        self._lower = np.tril_indices(6, -1)
        self.tip_frames = [self.model.getFrameId(f"tip{i + 1}") for i in range(3)]
        elbow = [self.model.getJointId(f"b{i + 1}") for i in range(3)]
        tip = pin.SE3(np.eye(3), np.array([self.params.length, 0.0, 0.0]))
        self.constraint_models = [
            pin.RigidConstraintModel(
                pin.ContactType.CONTACT_3D,
                self.model,
                elbow[0],
                tip,
                elbow[k],
                tip,
                pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
            )
            for k in (1, 2)
        ]
        self.constraint_datas = [cm.createData() for cm in self.constraint_models]
        pin.initConstraintDynamics(self.model, self.data, self.constraint_models, self.constraint_datas)
        # mu > 0: the zero z rows make the 6x6 constraint Jacobian rank 4 (PINOCCHIO4.md).
        self.prox_settings = pin.ProximalSettings(1e-12, 1e-12, 20)

    # ---------------------------------------------------------------- coordinates
    @staticmethod
    def _rows(x: npt.ArrayLike, name: str) -> np.ndarray:
        """x (6,) or (N, 6) as a finite float array of the same shape."""
        arr, batched = as_points(x, 6, name)
        return arr if batched else arr[0]

    def to_q(self, theta: npt.ArrayLike) -> np.ndarray:
        """Pinocchio coordinates q = T theta of (6,) or (N, 6) angles; also v from dtheta, a from ddtheta."""
        return np.ascontiguousarray(self._rows(theta, "theta") @ self.T.T)

    def from_q(self, q: npt.ArrayLike) -> np.ndarray:
        """Paper angles theta = T^-1 q of (6,) or (N, 6); also dtheta from v, ddtheta from a."""
        return self._rows(q, "q") @ self.T_inv.T

    def tau_from_pin(self, tau_q: npt.ArrayLike) -> np.ndarray:
        """Generalized forces in paper coordinates, tau = T^T tau_q [N m], (6,) or (N, 6)."""
        return self._rows(tau_q, "tau_q") @ self.T

    def tau_to_pin(self, tau: npt.ArrayLike) -> np.ndarray:
        """Generalized forces in Pinocchio coordinates, tau_q = T^-T tau [N m], (6,) or (N, 6)."""
        return self._rows(tau, "tau") @ self.T_inv

    # ---------------------------------------------------------------- kinematics
    def inverse_kinematics(self, p: npt.ArrayLike, modes: npt.ArrayLike | None = None) -> np.ndarray:
        """Joint angles of end-effector points (eqs 1-4).

        Args:
            p: Point (2,) or points (N, 2) [m].
            modes: Working modes (3,) overriding the robot's.

        Returns:
            theta (6,) or (N, 6) [rad].

        Raises:
            WorkspaceError: a point is out of reach of a chain (names point, chain, d and 2 l).
        """
        pts, batched = as_points(p, 2, "p")
        m = self.modes if modes is None else _as_modes(modes)
        theta = kin.inverse_kinematics(self.params, pts, m)
        return theta if batched else theta[0]

    def forward_kinematics(self, theta_a: npt.ArrayLike) -> ForwardKinematics:
        """End-effector and passive angles from the three active angles [rad].

        Args:
            theta_a: Active angles (3,), or a batch (N, 3) [rad] (e.g. a run's encoder log).

        Returns:
            The record, with fields (2,), (6,), float, tuple for one sample, or (N, 2), (N, 6),
            (N,), (N, 2) for a batch.
        """
        ta, batched = as_points(theta_a, 3, "theta_a")
        return forward_kinematics(self.params, ta if batched else ta[0], self.modes)

    def end_effector(self, theta: npt.ArrayLike) -> np.ndarray:
        """Tip of chain 1, O (2,) [m], computed by Pinocchio's frame kinematics."""
        pin.framesForwardKinematics(self.model, self.data, self._q(theta, "theta"))
        return self.data.oMf[self.tip_frames[0]].translation[:2].copy()

    def velocity_map(self, theta: npt.ArrayLike) -> np.ndarray:
        """G(theta) (6, 2) with dtheta = G dp and A G = 0 [rad/m].

        Raises:
            SingularityError: a chain is at (or within ``singular_tol`` of) an inverse singularity.
        """
        th = as_array(theta, (6,), "theta")
        return kin.velocity_map(self.params, th[None], self.singular_tol)[0]

    def joint_trajectory(
        self, p: npt.ArrayLike, dp: npt.ArrayLike, ddp: npt.ArrayLike
    ) -> kin.JointTrajectory:
        """theta, dtheta, ddtheta (N, 6) from p [m], dp [m/s], ddp [m/s^2] (N, 2), analytically."""
        pts, _ = as_points(p, 2, "p")
        vel, _ = as_points(dp, 2, "dp")
        acc, _ = as_points(ddp, 2, "ddp")
        if not (pts.shape == vel.shape == acc.shape):
            raise InputError(
                f"p, dp, ddp must have equal shapes, got {pts.shape}, {vel.shape}, {acc.shape}",
                name="p, dp, ddp",
                value=(pts.shape, vel.shape, acc.shape),
            )
        return kin.joint_trajectory(self.params, pts, vel, acc, self.modes, self.singular_tol)

    def singularity(self, theta: npt.ArrayLike) -> Singularity:
        """Conditioning of the active-joint Jacobian and of each two-chain sub-mechanism."""
        return singularity(self.params, as_array(theta, (6,), "theta"))

    # ---------------------------------------------------------------- dynamics
    def _q(self, x: npt.ArrayLike, name: str) -> np.ndarray:
        """One sample (6,) in Pinocchio coordinates, T x (angles, rates or accelerations)."""
        return self.T @ as_array(x, (6,), name)

    @staticmethod
    def _finite(out: np.ndarray, what: str, **inputs: np.ndarray) -> np.ndarray:
        """``out``, or :class:`InputError` when the inputs overflowed it (not finite)."""
        if np.all(np.isfinite(out)):
            return out
        sizes = ", ".join(f"max |{k}| = {np.max(np.abs(v)):.3g}" for k, v in inputs.items())
        raise InputError(
            f"{what} is not finite for {sizes}: the inputs are beyond double precision for this model",
            name=what,
            value=inputs,
            expected="inputs whose products stay finite",
        )

    def mass_matrix(self, theta: npt.ArrayLike) -> np.ndarray:
        """M(theta) (6x6, eq 16) [kg m^2], from Pinocchio's CRBA."""
        Mq = pin.crba(self.model, self.data, self._q(theta, "theta"))
        Mq[self._lower] = Mq.T[self._lower]  # crba fills the upper triangle only
        return self.T.T @ Mq @ self.T

    def coriolis_matrix(self, theta: npt.ArrayLike, dtheta: npt.ArrayLike) -> np.ndarray:
        """C(theta, dtheta) (6x6, eq 17) [kg m^2/s], from Pinocchio (M ddtheta + C dtheta = tau)."""
        q, v = self._q(theta, "theta"), self._q(dtheta, "dtheta")
        C = self.T.T @ pin.computeCoriolisMatrix(self.model, self.data, q, v) @ self.T
        return self._finite(C, "coriolis_matrix", dtheta=v)

    def inverse_dynamics(
        self, theta: npt.ArrayLike, dtheta: npt.ArrayLike, ddtheta: npt.ArrayLike
    ) -> np.ndarray:
        """D = M ddtheta + C dtheta (6,) [N m] of the open chains (eqs 15-17, eq 24's D), by RNEA.

        Gravity is along -z, normal to the plane of motion: it exerts no torque about the z axes.
        """
        q, v, a = self._q(theta, "theta"), self._q(dtheta, "dtheta"), self._q(ddtheta, "ddtheta")
        D = self.T.T @ pin.rnea(self.model, self.data, q, v, a)
        return self._finite(D, "inverse_dynamics", dtheta=v, ddtheta=a)

    def constraint_residual(self, theta: npt.ArrayLike) -> np.ndarray:
        """H(theta) (4,, eq 18) [m]: tip 1 minus tip 2, tip 1 minus tip 3, from frame kinematics."""
        pin.framesForwardKinematics(self.model, self.data, self._q(theta, "theta"))
        o1, o2, o3 = (self.data.oMf[f].translation[:2] for f in self.tip_frames)
        return np.concatenate([o1 - o2, o1 - o3])

    def check_closure(self, theta: npt.ArrayLike, tol: float = CLOSURE_TOL) -> np.ndarray:
        """theta (6,) if it closes the loops, |H(theta)| <= tol [m] (eq 18), else :class:`InputError`."""
        th = as_array(theta, (6,), "theta")
        h = float(np.max(np.abs(kin.loop_residual(self.params, th[None]))))
        if not h <= tol:
            raise InputError(
                f"theta={th.round(9)} rad does not close the loops: |H|={h:.3g} m > {tol:.3g} m (eq 18); "
                f"use inverse_kinematics or forward_kinematics for consistent angles",
                name="theta",
                value=th,
                expected=f"|H(theta)| <= {tol:g} m",
            )
        return th

    def _constraint_jacobian_q(self, q: np.ndarray) -> np.ndarray:
        pin.computeJointJacobians(self.model, self.data, q)
        for cm, cd in zip(self.constraint_models, self.constraint_datas, strict=True):
            cm.calc(self.model, self.data, cd)  # else getConstraintsJacobian is stale
        J = pin.getConstraintsJacobian(self.model, self.data, self.constraint_models, self.constraint_datas)
        return J[CONSTRAINT_ROWS]

    def constraint_jacobian(self, theta: npt.ArrayLike) -> np.ndarray:
        """A(theta) = dH/dtheta (4x6, eqs 19-20) [m/rad], from Pinocchio's constraint Jacobian."""
        return self._constraint_jacobian_q(self._q(theta, "theta")) @ self.T

    def projector(self, theta: npt.ArrayLike) -> np.ndarray:
        """P = I - A^T (A M^-1 A^T)^-1 A M^-1 (eq 22), which annihilates A^T lambda."""
        A = self.constraint_jacobian(theta)
        M = self.mass_matrix(theta)
        MinvAt = np.linalg.solve(M, A.T)
        S = A @ MinvAt
        cond = float(np.linalg.cond(S))
        if cond > 1e12:
            raise SingularityError(
                f"A M^-1 A^T is singular (condition number {cond:.3g}) at theta={np.asarray(theta).round(9)}",
                theta=np.asarray(theta, dtype=float),
                measure=cond,
                tolerance=1e12,
            )
        return np.eye(6) - A.T @ np.linalg.solve(S, MinvAt.T)

    def constrained_inverse_inertia(self, theta: npt.ArrayLike, pinocchio: bool = False) -> np.ndarray:
        """K = M^-1 P (6x6) [1/(kg m^2)]: ddtheta = K tau on the constraint manifold (eqs 15, 20, 22),
        M^-1 - M^-1 A^T (A M^-1 A^T)^-1 A M^-1; with ``pinocchio`` in Pinocchio's coordinates,
        K_q = T K T^T (a = K_q tau_q)."""
        K = np.linalg.solve(self.mass_matrix(theta), self.projector(theta))
        return self.T @ K @ self.T.T if pinocchio else K

    def forward_dynamics(
        self,
        theta: npt.ArrayLike,
        dtheta: npt.ArrayLike,
        tau_a: npt.ArrayLike,
        elbow_torque: npt.ArrayLike | None = None,
    ) -> np.ndarray:
        """Constrained accelerations ddtheta (6,) [rad/s^2] for active torques tau_a (3,) [N m].

        Solves M ddtheta + C dtheta = tau + A^T lambda with A ddtheta + dA dtheta = 0 (eq 15,
        no friction; eq 18 twice differentiated) by Pinocchio's ``constraintDynamics``.
        ``elbow_torque`` (3,) [N m], default none, is a torque of each elbow joint on Lb_i,
        with its reaction on La_i (e.g. minus the elbow's friction): tau gains -elbow_torque_i
        on ta_i and +elbow_torque_i on tb_i (the generalized force of a torque on tb_i - ta_i).

        Raises:
            InputError: theta does not close the loops (:meth:`check_closure`), bad shapes or
                values, or inputs so large that the result is not finite.
            SingularityError: two or more chains are singular, so A loses rank.
        """
        th = self.check_closure(theta)
        tau = np.zeros(6)
        tau[:3] = as_array(tau_a, (3,), "tau_a")
        if elbow_torque is not None:
            te = as_array(elbow_torque, (3,), "elbow_torque")
            tau[:3] -= te
            tau[3:] = te
        sines = np.abs(kin.chain_sines(th[None])[0])
        if np.count_nonzero(sines < self.singular_tol) > 1:
            # A = [[J1, -J2, 0], [J1, 0, -J3]] keeps rank 4 unless two singular chains have
            # parallel images (their links all collinear): only then is lambda not unique.
            sigma = float(np.linalg.svd(self.constraint_jacobian(th), compute_uv=False)[-1])
            if sigma < self.singular_tol * self.params.length:
                chains = tuple((np.flatnonzero(sines < self.singular_tol) + 1).tolist())
                raise SingularityError(
                    f"chains {list(chains)} are singular at theta={th.round(9)}: the loop-closure Jacobian "
                    f"A loses rank (smallest singular value {sigma:.3g} m/rad), the constraint force is "
                    f"not unique",
                    chains=chains,
                    theta=th,
                    measure=sigma,
                    tolerance=self.singular_tol * self.params.length,
                )
        v = self._q(dtheta, "dtheta")
        a = pin.constraintDynamics(
            self.model,
            self.data,
            self.T @ th,
            v,
            self.T_inv.T @ tau,
            self.constraint_models,
            self.constraint_datas,
            self.prox_settings,
        )
        return self._finite(self.T_inv @ a, "forward_dynamics", dtheta=v, tau_a=tau)

    def __repr__(self) -> str:
        return f"Robot(params={self.params!r}, modes={tuple(int(m) for m in self.modes)})"

"""Event-driven integration of the exact stick-slip law (issue 13): the tests' independent truth.

Independent of :mod:`gpm.stick_slip` and :mod:`gpm.coulomb_kick` (no shared code, no Pinocchio):
the paper's closed form (SPEC.md section 3, eqs 12-17, the constants of eqs 9 and 14 from
``closed_form.chain_constants``) in absolute angles theta, the loop closed exactly by charts: the
state is one chain's (ta_c, u_c = tb_c - ta_c) and their rates, the end effector
p = A_c + l e(ta_c) + l e(ta_c + u_c), the other chains from p by eqs 1-4. Reduced dynamics with
dtheta = P dx, ddtheta = P ddx + beta (beta: ddtheta at ddx = 0):
(P^T M P) ddx = P^T (tau - sum_k f_k s_k - C dtheta - M beta), s_k the element rows (active:
e_ta_i, elbow: e_tb_i - e_ta_i), w_k = s_k . dtheta.

Friction law (set-valued at w = 0): f_k = c_k + k_k w_k + s_k sign(w_k), c the offset d, s = fs,
k = fv.

Modes, integrated by scipy ``solve_ivp`` (DOP853, tight tolerances) over each control period
(torques held), with terminal events, so that every transition falls at its own instant (not on a
step boundary):

- FREE(sigma): every dry element slips with the sign sigma_k; events w_k = 0 (slip -> stick
  candidate), each looking only for the crossing against its sign.
- STUCK(k): element k held (its chart coordinate fixed, 1 DOF z left), the holding torque f_k
  from the fixed coordinate's row; events f_k - c_k = +-s_k (breakaway), dz = 0 (the whole
  mechanism at rest) and w_j = 0 for the slipping ones.
- LOCKED: at rest, held torques feasible (a linear program, scipy ``linprog``): nothing moves until
  the torques change (the next period).

At every transition the next mode is chosen at the acceleration level (the accelerations of the
elements at zero velocity must agree with the mode's signs, a stuck element's torque must lie in
its box): all candidates are checked and exactly one must be consistent (Pfeiffer and Glocker,
"Multibody Dynamics with Unilateral Contacts", 1996, the event-driven scheme for stick-slip).
Its own error is about 1e-15 m on the paths of the tests (tolerances 1e-11 / 1e-13).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import closed_form
import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import linprog

FREE, STUCK, LOCKED = "free", "stuck", "locked"


@dataclass
class ElementSpec:
    """A frictional element: kind "a" (active ta_i) or "e" (elbow tb_i - ta_i) of chain i."""

    kind: str
    chain: int
    c: float
    s: float
    k: float


@dataclass
class Mode:
    kind: str
    sigma: dict = field(default_factory=dict)  # element index -> +1 / -1 (slipping dry elements)
    stuck: int | None = None


class ClosedChain:
    """Closed-form kinematics and dynamics of the GPM2002 (SPEC.md), one pose at a time."""

    def __init__(self, params) -> None:
        self.l = float(params.length)
        self.base = np.asarray(params.base, dtype=float)
        self.base_xy = tuple((float(x), float(y)) for x, y in params.base)
        self.reach = 2.0 * self.l
        self.abg = [tuple(row) for row in closed_form.chain_constants(params).tolist()]  # eqs 9, 14

    # ------------------------------------------------------------ kinematics
    def tip(self, th, i: int = 0) -> np.ndarray:
        l = self.l
        return (
            self.base[i]
            + l * np.array([math.cos(th[i]), math.sin(th[i])])
            + l * np.array([math.cos(th[3 + i]), math.sin(th[3 + i])])
        )

    def ik(self, p, near=None) -> np.ndarray:
        """Eqs 1-4 (mode +1); tb_i returned within pi of ta_i (continuous elbow angles)."""
        th = np.empty(6)
        l = self.l
        x, y = float(p[0]), float(p[1])
        for i, (xa, ya) in enumerate(self.base_xy):
            rx, ry = x - xa, y - ya
            d = math.hypot(rx, ry)
            ta = math.atan2(ry, rx) + math.acos(min(d / self.reach, 1.0))
            if near is not None:
                ta += 2.0 * math.pi * round((near[i] - ta) / (2.0 * math.pi))
            xb, yb = xa + l * math.cos(ta), ya + l * math.sin(ta)
            tb = math.atan2(y - yb, x - xb)
            tb = ta + (math.pi - (math.pi - (tb - ta)) % (2.0 * math.pi))
            th[i], th[3 + i] = ta, tb
        return th

    def from_chart(self, c: int, x, near) -> np.ndarray:
        """theta from chain c's (ta_c, u_c): the end effector, then eqs 1-4 for the other chains."""
        ta, tb = x[0], x[0] + x[1]
        l = self.l
        p = self.base[c] + l * np.array([math.cos(ta) + math.cos(tb), math.sin(ta) + math.sin(tb)])
        th = self.ik(p, near)
        th[c], th[3 + c] = ta, tb
        return th

    def maps(self, c: int, th, dx):
        """(P (6, 2) with dtheta = P dx, beta (6,), dtheta (6,)) in chain c's chart.

        Per chain, [dta_i, dtb_i] = J_i^-1 dp with J_i^-1 = [[cos tb, sin tb], [-cos ta, -sin ta]]
        / (l sin(tb - ta)) (eq 4 differentiated), and beta from dJ_i dq_i = -l (e(ta) dta^2 +
        e(tb) dtb^2); scalar arithmetic (this is the reference's inner loop).
        """
        l = self.l
        cos, sin = math.cos, math.sin
        ta, tb = th[c], th[3 + c]
        sa, ca, sb, cb = sin(ta), cos(ta), sin(tb), cos(tb)
        # dp / d(ta_c, u_c) = l [e'(ta) + e'(tb), e'(tb)], e'(t) = (-sin t, cos t)
        j00, j01 = -l * (sa + sb), -l * sb
        j10, j11 = l * (ca + cb), l * cb
        dta_c, dtb_c = dx[0], dx[0] + dx[1]
        dp0, dp1 = j00 * dx[0] + j01 * dx[1], j10 * dx[0] + j11 * dx[1]
        bp0 = -l * (ca * dta_c * dta_c + cb * dtb_c * dtb_c)  # ddp at ddx = 0
        bp1 = -l * (sa * dta_c * dta_c + sb * dtb_c * dtb_c)
        P = np.zeros((6, 2))
        beta = np.zeros(6)
        dth = np.zeros(6)
        for i in range(3):
            if i == c:
                continue
            ti, ui = th[i], th[3 + i]
            si, ci, su, cu = sin(ti), cos(ti), sin(ui), cos(ui)
            k = 1.0 / (l * sin(ui - ti))
            r0 = k * (cu * dp0 + su * dp1)  # J_i^-1 dp
            r1 = -k * (ci * dp0 + si * dp1)
            dth[i], dth[3 + i] = r0, r1
            P[i] = (k * (cu * j00 + su * j10), k * (cu * j01 + su * j11))
            P[3 + i] = (-k * (ci * j00 + si * j10), -k * (ci * j01 + si * j11))
            g0 = bp0 + l * (ci * r0 * r0 + cu * r1 * r1)
            g1 = bp1 + l * (si * r0 * r0 + su * r1 * r1)
            beta[i], beta[3 + i] = k * (cu * g0 + su * g1), -k * (ci * g0 + si * g1)
        dth[c], dth[3 + c] = dta_c, dtb_c
        P[c], P[3 + c] = (1.0, 0.0), (1.0, 1.0)
        return P, beta, dth

    def M(self, th) -> np.ndarray:
        M = np.zeros((6, 6))
        for i, (a, b, g) in enumerate(self.abg):
            M[i, i], M[3 + i, 3 + i] = a, b
            M[i, 3 + i] = M[3 + i, i] = g * math.cos(th[i] - th[3 + i])
        return M

    def Cdth(self, th, dth) -> np.ndarray:
        out = np.zeros(6)
        for i, (_, _, g) in enumerate(self.abg):
            s = g * math.sin(th[i] - th[3 + i])
            out[i] = s * dth[3 + i] * dth[3 + i]
            out[3 + i] = -s * dth[i] * dth[i]
        return out


class EventDrivenReference:
    """Integrates the exact law event by event (module docstring).

    ``run(theta0, torques, period)`` from rest at theta0 (6,) under held torques (N, 3) [N m];
    returns theta (N+1, 6), dtheta (N+1, 6) at the period boundaries and the list of transitions.
    """

    def __init__(
        self,
        params,
        elements: list[ElementSpec],
        rtol: float = 1e-11,
        atol: float = 1e-13,
        max_step: float = np.inf,
    ) -> None:
        self.cc = ClosedChain(params)
        self.max_step = max_step
        self.els = elements
        self.dry = [k for k, e in enumerate(elements) if e.s > 0.0]
        self.rtol, self.atol = rtol, atol
        self.rows = []
        for e in elements:
            s = np.zeros(6)
            if e.kind == "a":
                s[e.chain] = 1.0
            else:
                s[3 + e.chain], s[e.chain] = 1.0, -1.0
            self.rows.append(s)
        self.events_log: list = []

    # ------------------------------------------------------------ forces and accelerations
    def _friction(self, dth, mode: Mode, skip=None) -> np.ndarray:
        """Generalised friction sum_k f_k s_k (without element ``skip``)."""
        out = np.zeros(6)
        for k, e in enumerate(self.els):
            if k == skip:
                continue
            i = e.chain
            w = dth[i] if e.kind == "a" else dth[3 + i] - dth[i]
            f = e.c + e.k * w
            if e.s > 0.0:
                f += e.s * mode.sigma.get(k, 0.0)
            if e.kind == "a":
                out[i] += f
            else:
                out[3 + i] += f
                out[i] -= f
        return out

    def _reduced(self, c, th, dx, tau6, mode, skip=None):
        P, beta, dth = self.cc.maps(c, th, dx)
        M = self.cc.M(th)
        F = P.T @ (tau6 - self._friction(dth, mode, skip) - self.cc.Cdth(th, dth) - M @ beta)
        return P, beta, dth, P.T @ M @ P, F

    def _chart(self, th) -> int:
        return int(np.argmax([abs(math.sin(th[3 + i] - th[i])) for i in range(3)]))

    def _element_chart(self, k: int) -> tuple[int, int]:
        """(chain, fixed chart coordinate) holding element k still: ta (0) or u (1)."""
        e = self.els[k]
        return e.chain, (0 if e.kind == "a" else 1)

    def _stuck_accel(self, k, th, dth, tau6, mode):
        """1-DOF motion with element k held: (ddz, f_k total, chart, free index)."""
        c, fixed = self._element_chart(k)
        free = 1 - fixed
        dx = np.array([dth[c], dth[3 + c] - dth[c]])
        _, _, _, Mx, F = self._reduced(c, th, dx, tau6, mode, skip=k)
        ddz = F[free] / Mx[free, free]
        fk = F[fixed] - Mx[fixed, free] * ddz
        return ddz, fk, c, free

    # ------------------------------------------------------------ mode selection
    def _lock_feasible(self, th, tau6) -> bool:
        """Exists f in the dry boxes (smooth elements contribute c_k) with P^T (tau - sum f s) = 0
        at rest: a linear feasibility program."""
        if not self.dry:
            return False
        c = self._chart(th)
        P, _, _ = self.cc.maps(c, th, np.zeros(2))
        rhs = P.T @ tau6
        for k, e in enumerate(self.els):
            if e.s == 0.0:
                rhs = rhs - P.T @ (e.c * self.rows[k])
        A = np.column_stack([P.T @ self.rows[k] for k in self.dry])
        bounds = [(self.els[k].c - self.els[k].s, self.els[k].c + self.els[k].s) for k in self.dry]
        res = linprog(np.zeros(len(self.dry)), A_eq=A, b_eq=rhs, bounds=bounds, method="highs")
        return res.status == 0

    def _select(self, th, dth, tau6, at_rest: bool, zeros: list | None, mode: Mode) -> Mode:
        """The consistent mode at an instant (module docstring). Not at rest: ``zeros`` are the
        elements at zero velocity (the one whose rate just vanished, and the held one if any),
        ``mode`` gives the signs of the others; each zero element may be the held one, or slip
        with either sign, and its acceleration must agree."""
        if not at_rest:
            others = {j: g for j, g in mode.sigma.items() if j not in zeros}
            cands = []
            for held in [*zeros, None]:
                rest = [j for j in zeros if j != held]
                for bits in range(2 ** len(rest)):
                    sig = dict(others)
                    sig.update({j: (1.0 if bits >> i & 1 else -1.0) for i, j in enumerate(rest)})
                    if held is None:
                        m = Mode(FREE, sig)
                        acc = self._accels(th, dth, tau6, m)
                    else:
                        m = Mode(STUCK, sig, held)
                        ddz, fk, c, free = self._stuck_accel(held, th, dth, tau6, m)
                        if abs(fk - self.els[held].c) > self.els[held].s:
                            continue
                        P, beta, _ = self.cc.maps(c, th, np.array([dth[c], dth[3 + c] - dth[c]]))
                        acc = P[:, free] * ddz + beta
                    if all(sig[j] * (self.rows[j] @ acc) > 0.0 for j in rest):
                        cands.append(m)
            return self._one(cands, th)
        if self._lock_feasible(th, tau6):
            return Mode(LOCKED)
        cands = []
        zeros6 = np.zeros(6)
        for k in self.dry:
            c, fixed = self._element_chart(k)
            free = 1 - fixed
            P, _, _ = self.cc.maps(c, th, np.zeros(2))
            for direction in (1.0, -1.0):
                sig = {}
                ok = True
                for j in self.dry:
                    if j == k:
                        continue
                    rate = self.rows[j] @ P[:, free] * direction
                    if rate == 0.0:
                        ok = False
                    sig[j] = 1.0 if rate > 0.0 else -1.0
                if not ok:
                    continue
                m = Mode(STUCK, sig, k)
                ddz, fk, _, _ = self._stuck_accel(k, th, zeros6, tau6, m)
                if ddz * direction > 0.0 and abs(fk - self.els[k].c) <= self.els[k].s:
                    cands.append(m)
        for bits in range(2 ** len(self.dry)):
            sig = {k: (1.0 if bits >> j & 1 else -1.0) for j, k in enumerate(self.dry)}
            m = Mode(FREE, sig)
            acc = self._accels(th, zeros6, tau6, m)
            if all(sig[k] * (self.rows[k] @ acc) > 0.0 for k in self.dry):
                cands.append(m)
        return self._one(cands, th)

    def _accels(self, th, dth, tau6, mode) -> np.ndarray:
        """ddtheta (6,) of the 2-DOF motion in ``mode`` (FREE)."""
        c = self._chart(th)
        dx = np.array([dth[c], dth[3 + c] - dth[c]])
        P, beta, _, Mx, F = self._reduced(c, th, dx, tau6, mode)
        return P @ np.linalg.solve(Mx, F) + beta

    def _one(self, cands, th) -> Mode:
        if len(cands) != 1:
            raise RuntimeError(f"{len(cands)} consistent modes at theta={th}: {cands}")
        return cands[0]

    # ------------------------------------------------------------ integration of one mode
    def _integrate(self, th, dth, tau6, mode: Mode, t0: float, t1: float):
        """Integrate ``mode`` from t0 until t1 or its first event; returns (t, th, dth, event)."""
        near = th.copy()
        if mode.kind == FREE:
            c = self._chart(th)
            y0 = np.array([th[c], th[3 + c] - th[c], dth[c], dth[3 + c] - dth[c]])

            def state(y):
                thy = self.cc.from_chart(c, y[:2], near)
                return thy, y[2:]

            def rhs(t, y):
                thy, dx = state(y)
                _, _, _, Mx, F = self._reduced(c, thy, dx, tau6, mode)
                (m00, m01), (m10, m11) = Mx.tolist()
                f0, f1 = F.tolist()
                det = m00 * m11 - m01 * m10
                return np.array([dx[0], dx[1], (m11 * f0 - m01 * f1) / det, (m00 * f1 - m10 * f0) / det])

            events = []
            for k, g in mode.sigma.items():

                def ev(t, y, k=k):
                    thy, dx = state(y)
                    P, _, _ = self.cc.maps(c, thy, dx)
                    return float(self.rows[k] @ (P @ dx))

                ev.terminal, ev.direction = True, -g
                events.append(ev)
            tags = [("zero", k) for k in mode.sigma]

            def full(y):
                thy, dx = state(y)
                _, _, dthy = self.cc.maps(c, thy, dx)
                return thy, dthy
        else:  # STUCK
            k = mode.stuck
            c, fixed = self._element_chart(k)
            free = 1 - fixed
            xfix = (th[c], th[3 + c] - th[c])[fixed]
            xfree = (th[c], th[3 + c] - th[c])[free]
            dz0 = (dth[c], dth[3 + c] - dth[c])[free]
            y0 = np.array([xfree, dz0])

            def chart_x(y):
                x = np.empty(2)
                x[fixed], x[free] = xfix, y[0]
                dx = np.zeros(2)
                dx[free] = y[1]
                return x, dx

            def rhs(t, y):
                x, dx = chart_x(y)
                thy = self.cc.from_chart(c, x, near)
                _, _, _, Mx, F = self._reduced(c, thy, dx, tau6, mode, skip=k)
                return np.array([y[1], F[free] / Mx[free, free]])

            def fk_minus(t, y, sgn):
                x, dx = chart_x(y)
                thy = self.cc.from_chart(c, x, near)
                _, _, _, Mx, F = self._reduced(c, thy, dx, tau6, mode, skip=k)
                fk = F[fixed] - Mx[fixed, free] * F[free] / Mx[free, free]
                return fk - self.els[k].c - sgn * self.els[k].s

            up = lambda t, y: fk_minus(t, y, 1.0)  # noqa: E731
            dn = lambda t, y: fk_minus(t, y, -1.0)  # noqa: E731
            stop = lambda t, y: y[1]  # noqa: E731
            up.terminal, up.direction = True, 1.0
            dn.terminal, dn.direction = True, -1.0
            moving = dz0 if dz0 != 0.0 else rhs(t0, y0)[1]  # from rest: the sign of ddz
            stop.terminal, stop.direction = True, (-1.0 if moving > 0 else 1.0)
            events = [up, dn, stop]
            tags = [("break", 1.0), ("break", -1.0), ("rest", None)]
            for j, g in mode.sigma.items():  # a slipping element's lever can change sign on the way

                def ev(t, y, j=j):
                    x, dx = chart_x(y)
                    thy = self.cc.from_chart(c, x, near)
                    P, _, _ = self.cc.maps(c, thy, dx)
                    return float(self.rows[j] @ (P @ dx))

                ev.terminal, ev.direction = True, -g
                events.append(ev)
                tags.append(("zero", j))

            def full(y):
                x, dx = chart_x(y)
                thy = self.cc.from_chart(c, x, near)
                _, _, dthy = self.cc.maps(c, thy, dx)
                return thy, dthy

        sol = solve_ivp(
            rhs,
            (t0, t1),
            y0,
            method="DOP853",
            rtol=self.rtol,
            atol=self.atol,
            events=events,
            max_step=self.max_step,
        )
        if sol.status == -1:
            raise RuntimeError(sol.message)
        if sol.status == 1:
            for j, (te, ye) in enumerate(zip(sol.t_events, sol.y_events, strict=True)):
                if len(te):
                    thy, dthy = full(ye[0])
                    return float(te[0]), thy, dthy, tags[j]
        thy, dthy = full(sol.y[:, -1])
        return t1, thy, dthy, None

    # ------------------------------------------------------------ the run
    def run(self, theta0, torques, period: float, dtheta0=None, controller=None):
        """From theta0 (and dtheta0, default rest) under held torques (N, 3) [N m], or, with
        ``controller(t, theta_a) -> torques [N m]``, closed loop for len(torques) periods."""
        th = np.array(theta0, float)
        dth = np.zeros(6) if dtheta0 is None else np.array(dtheta0, float)
        mode = None
        TH, DTH, MODES = [th.copy()], [dth.copy()], []
        for n, tm in enumerate(torques):
            t0, t1 = n * period, (n + 1) * period
            if controller is not None:
                tm = controller(t0, th[:3])
            tau6 = np.zeros(6)
            tau6[:3] = tm
            if mode is None or mode.kind == LOCKED:
                dth[:] = 0.0
                mode = self._select(th, dth, tau6, True, None, Mode(FREE))
                self.events_log.append((t0, "start", mode))
            elif mode.kind == STUCK:  # a torque jump may break the stuck element away
                k = mode.stuck
                _, fk, _, _ = self._stuck_accel(k, th, dth, tau6, mode)
                if abs(fk - self.els[k].c) > self.els[k].s:
                    sig = dict(mode.sigma)
                    sig[k] = 1.0 if fk > self.els[k].c else -1.0
                    mode = Mode(FREE, sig)
                    self.events_log.append((t0, "break at period start", mode))
            t = t0
            count = 0
            while mode.kind != LOCKED and t < t1:
                t, th, dth, ev = self._integrate(th, dth, tau6, mode, t, t1)
                if ev is None:
                    break
                count += 1
                if count > 200:
                    raise RuntimeError(f"too many events in period {n}")
                kind, k = ev
                if kind == "zero":
                    dth_k = self.rows[k] @ dth
                    zeros = [k] if mode.kind == FREE else [k, mode.stuck]
                    mode = self._select(th, dth, tau6, False, zeros, mode)
                    self.events_log.append((t, f"zero {k} (rate {dth_k:.1e})", mode))
                elif kind == "break":
                    sig = dict(mode.sigma)
                    sig[mode.stuck] = k
                    mode = Mode(FREE, sig)
                    self.events_log.append((t, "break", mode))
                else:  # at rest
                    dth[:] = 0.0
                    mode = self._select(th, dth, tau6, True, None, mode)
                    self.events_log.append((t, "rest", mode))
            TH.append(th.copy())
            DTH.append(dth.copy())
            MODES.append(mode.kind)
        return np.array(TH), np.array(DTH), MODES

"""The plant's stepper with exact dry friction (eq 23 without regularisation): stick-slip.

The law, per frictional element k (an active joint, eq 23 with Table 2's d, fs, fv; or an elbow's
relative angle tb_i - ta_i, d = 0, with the plant's passive Coulomb and viscous friction), of rate
w_k:

    f_k = d_k + fv_k w_k + fs_k sign(w_k)        while it slips (w_k != 0),
    f_k in [d_k - fs_k, d_k + fs_k]              while it sticks (w_k = 0),

and while stuck f_k is whatever keeps w_k = 0: a joint sticks while the torque it needs to stay
still lies within d_k -+ fs_k (the offset d, a board drift, acts as a constant torque; Karnopp 1985,
"Computer simulation of stick-slip friction in mechanical dynamic systems", J. Dyn. Syst. Meas.
Control 107, states the same law for simulation). The slip branch is :func:`gpm.friction.friction`
with the exact sign.

The scheme is the regularised plant's drift-kick-drift (:mod:`gpm.integrator`: q_m = q + h v / 2,
a kick v -> v', q' = q_m + h v' / 2, the half drifts of consecutive steps merged) with the kick
taken as in Moreau's time stepping (:mod:`gpm.coulomb_kick`): the smooth forces (motor torques,
Coriolis, drift control, the offsets d, the viscous terms) explicit, the Coulomb impulses
implicit, so that stick, slip and every transition between them are decided exactly within the
0.5 ms step (Stewart and Trinkle 1996; Acary and Brogliato, "Numerical Methods for Nonsmooth
Dynamical Systems", 2008, ch. 10). Per step:

1. *trial*: one ``constraintDynamics`` (the two closures, Baumgarte drift control) with each
   slipping element's Coulomb torque at its current sign, a stuck element's at zero;
2. *fast path*: if every dry element slips and keeps its sign over the step, the trial is the
   exact kick (the Coulomb torque is constant on the step); the usual case (on circle-0.2, 95 %
   of the steps under the paper's PD, 99.4 % under the augmented PD with the QP);
3. otherwise the *exact kick*: the elements' Delassus matrix W = S K S^T and the columns K S^T
   of the constrained inverse inertia from the KKT inverse that the trial has just factorised
   (no second solve), the free velocity v_f = v_trial + K S^T psi_trial, and the exact impulses
   of :func:`gpm.coulomb_kick.solve_kick`; v' = v_f - K S^T psi.

Exactness of sticking. A stuck element's end rate is written as an exact 0.0, a locked
mechanism's whole velocity as zeros, so the drift leaves their angles exactly unchanged
(q + h * 0.0 == q): a held joint does not move at all. Stuck-ness is the state itself (an element
sticks iff its rate is exactly 0.0): no hidden mode is kept. While the mechanism is locked at the
start of a control period neither the state nor the held torques change over it, so the lock test
is done once and the period skipped (bit for bit what stepping it gives), cached while the torques
stay the same.

Viscous terms. ``viscous_at="midpoint"`` (default) takes the viscous torques at w + h a_prev / 2,
an explicit prediction of the step's mean rate from the previous step's acceleration (zero for a
stuck element); with fv / J ~ 20-30 1/s the viscous term carries most of the plant's first-order
error, and this removes most of it. ``"start"`` takes them at the step's start rate, as the
regularised plant does. The prediction needs the previous step's acceleration, kept between calls
and used only when the velocity given is the array last returned, unchanged.

Friction reported (:meth:`StickSlip.advance`, :meth:`StickSlip.friction_at`): per element at the
period's start, eq 23 at its rate if it moves; if it sticks, the holding torque of the first step
(d_k + psi_k / h), and for a statically indeterminate hold (three or more elements stuck) the
minimum-norm one (:func:`gpm.static_hold.holding_forces`).
"""

from __future__ import annotations

from collections.abc import Sequence
from operator import itemgetter, mul

import numpy as np
import pinocchio as pin
from scipy.linalg.blas import daxpy

from gpm.coulomb_kick import LOCK, factor, solve_kick
from gpm.errors import ParameterError
from gpm.friction import JointFriction, friction
from gpm.static_hold import holding_forces

VISCOUS_AT = ("midpoint", "start")
"""Where the viscous torques are taken in a step: the predicted mid-step rate, or the start rate."""


class StickSlip:
    """Advances a closed chain by one control period under held motor torques, exact dry friction.

    Args:
        model: Pinocchio model (open tree).
        data: Its data, owned by this stepper.
        cmodels: Loop closures (``RigidConstraintModel``, with the drift-control gains).
        cdatas: Their data.
        prox: Proximal settings of ``constraintDynamics``.
        elements: The frictional elements (:class:`gpm.friction.JointFriction`, one per velocity
            coordinate at most); fs > 0 makes an element dry.
        motor_dofs: Velocity coordinates of the motor torques, in the order of ``tm``.
        dt: Plant step h [s].
        substeps: Steps per control period.
        dof: The mechanism's degrees of freedom (nv minus the independent closure rows), 1 or 2.
        viscous_at: "midpoint" or "start" (module docstring).
        report: Velocity coordinates whose friction torques are returned, in that order (zero
            where there is no element); default the elements' own.

    Attributes:
        counts: Diagnostics: steps taken on the fast path, exact kicks, locked periods skipped,
            kicks decided by the rounding fallback.
    """

    def __init__(
        self,
        model: pin.Model,
        data: pin.Data,
        cmodels: object,
        cdatas: object,
        prox: pin.ProximalSettings,
        elements: Sequence[JointFriction],
        motor_dofs: Sequence[int],
        dt: float,
        substeps: int,
        dof: int,
        viscous_at: str = "midpoint",
        report: Sequence[int] | None = None,
    ) -> None:
        if viscous_at not in VISCOUS_AT:
            raise ParameterError(
                f"viscous_at={viscous_at!r} must be one of {VISCOUS_AT}",
                name="viscous_at",
                value=viscous_at,
                expected=f"one of {VISCOUS_AT}",
            )
        if dof not in (1, 2):
            raise ParameterError(
                f"dof={dof!r}: the exact kick handles mechanisms of 1 or 2 degrees of freedom",
                name="dof",
                value=dof,
                expected="1 or 2",
            )
        dofs = [e.index for e in elements]
        if len(set(dofs)) != len(dofs):
            raise ParameterError(
                f"one frictional element per velocity coordinate, got coordinates {dofs}",
                name="elements",
                value=dofs,
                expected="distinct indices",
            )
        self.model, self.data, self.cmodels, self.cdatas, self.prox = model, data, cmodels, cdatas, prox
        self.nv = model.nv
        self.h, self.dof = float(dt), int(dof)
        self.predict = 0.5 if viscous_at == "midpoint" else 0.0  # w + predict (w - w_prev)
        self.elements = tuple(JointFriction(*e) for e in elements)
        self.dry = tuple(e for e in self.elements if e.fs > 0.0)
        self.smooth = tuple(e for e in self.elements if e.fs == 0.0)
        self.dry_dofs = tuple(e.index for e in self.dry)
        self.motor_dofs = tuple(motor_dofs)
        # per element, for the step loop: (coordinate, its motor's place in tm (len(tm): none), d,
        # fs, fv, the viscous prediction folded into the kernel's offset and slope:
        # d + fs sign(w) + fv (w + c (w - w_prev)) = (d - c fv w_prev) + fs sign(w) + (1 + c) fv w)
        c, nm = self.predict, len(self.motor_dofs)
        place = {d: k for k, d in enumerate(self.motor_dofs)}
        self._dry_loop = tuple(
            (e.index, place.get(e.index, nm), e.d, e.fs, c * e.fv, (1.0 + c) * e.fv) for e in self.dry
        )
        self._smooth_loop = tuple(
            (e.index, place.get(e.index, nm), e.d, c * e.fv, (1.0 + c) * e.fv) for e in self.smooth
        )
        # motors on a coordinate without friction: (coordinate, place in tm)
        self.bare_motors = tuple((d, k) for k, d in enumerate(self.motor_dofs) if d not in dofs)
        self.drifts = (self.h,) * (int(substeps) - 1) + (0.5 * self.h,)
        self.counts = {"fast_steps": 0, "kicks": 0, "locked_periods": 0, "fallbacks": 0}
        report = dofs if report is None else list(report)
        if not set(dofs) <= set(report):
            raise ParameterError(
                f"report={report} must list every element's coordinate {dofs}",
                name="report",
                value=report,
                expected=f"a superset of {dofs}",
            )
        self._slots = tuple(report.index(i) for i in dofs)  # element j -> its place in the record
        self._record = tuple((k, *e) for k, e in zip(self._slots, self.elements, strict=True))
        dd = self.dry_dofs
        self._take = itemgetter(*dd) if len(dd) > 1 else (lambda row: tuple(row[d] for d in dd))  # S row
        self._slot = {i: report.index(i) for i in dofs}
        self._nreport = len(report)
        self._buf = np.zeros(self.nv)
        self._last: tuple | None = None  # (v array, its values, the previous step's) last returned
        self._lock: tuple | None = None  # (state and torques, friction) of the last locked period

    # ------------------------------------------------------------------ one control period
    def advance(self, q: np.ndarray, v: np.ndarray, tm: Sequence[float], tau: object = None) -> tuple:
        """One control period under held motor torques ``tm`` [N m] (``tau``, the regularised
        plant's buffer, is accepted and ignored).

        Args:
            q: Configuration (nv,), Pinocchio coordinates, C-contiguous float64 (updated in place).
            v: Velocity (nv,), the same (updated in place, or replaced by a new array).
            tm: Motor torques on ``motor_dofs`` [N m], held over the period.
            tau: Ignored.

        Returns:
            (q, v, friction): the state at the period's end, and the friction torques at its
            start [N m] (module docstring) on the ``report`` coordinates.
        """
        h, nv, buf = self.h, self.nv, self._buf
        tq = (*tm, 0.0)  # the motor torques, and 0 for an element without a motor
        for d, k in self.bare_motors:
            buf[d] = tq[k]
        vl = v.tolist()
        last = self._last  # the previous step's rates, if v is the state last returned
        vp = last[2] if last is not None and v is last[0] and vl == last[1] else vl
        if self.dry and not any(vl):  # at rest: locked for the whole period?
            f = self._locked_friction(q, v, vl, tm)
            if f is not None:
                self.counts["locked_periods"] += 1
                self._last = (v, vl, vl)
                return q, v, f
        record = [0.0] * self._nreport  # eq 23 at t_k
        for slot, i, d, fs, fv in self._record:
            record[slot] = friction(vl[i], d, fs, fv)
        solve, model, data, cms, cds, prox = (
            pin.constraintDynamics, self.model, self.data, self.cmodels, self.cdatas, self.prox,
        )  # fmt: skip
        dry, smooth, dry_dofs = self._dry_loop, self._smooth_loop, self.dry_dofs
        fast = 0
        q = daxpy(v, q, nv, 0.5 * h)
        for step, drift in enumerate(self.drifts):
            moving = True
            for i, m, d, fs, fc, f1 in dry:  # Coulomb at the current sign (eq 23); none if stuck
                w = vl[i]
                if w != 0.0:
                    buf[i] = tq[m] - friction(w, d - fc * vp[i], fs, f1)
                else:
                    buf[i] = tq[m] - d
                    moving = False
            for i, m, d, fc, f1 in smooth:
                buf[i] = tq[m] - friction(vl[i], d - fc * vp[i], 0.0, f1)
            a = solve(model, data, q, v, buf, cms, cds, prox)
            if moving:  # the trial kick, in place; kept if every dry element keeps its sign
                v = daxpy(a, v, nv, h)
                vn = v.tolist()
                for i in dry_dofs:
                    if vn[i] * vl[i] <= 0.0:  # stops or reverses within the step
                        moving = False
                        break
                else:
                    fast += 1
                    q = daxpy(v, q, nv, drift)
                    vp, vl = vl, vn
                    continue
                v = np.array(vl)  # undone: the exact kick below
            vn, held, locked = self._kick(vl, a.tolist())
            if step == 0:
                for j, f in held.items():
                    record[j] = f
            if locked:  # the rest of the period repeats this kick exactly: v = 0, q fixed
                v, vp, vl = np.zeros(nv), [0.0] * nv, [0.0] * nv
                break
            v = np.array(vn)
            q = daxpy(v, q, nv, drift)
            vp, vl = vl, vn
        self.counts["fast_steps"] += fast
        self._last = (v, vl, vp)
        return q, v, tuple(record)

    def friction_at(self, q: np.ndarray, v: np.ndarray, tm: Sequence[float]) -> tuple[float, ...]:
        """The friction torques [N m] at the state (q, v) under held ``tm``, as :meth:`advance`
        reports them for a period starting there (the stepper's state is kept)."""
        saved = (self._last, self._lock, dict(self.counts))
        try:
            return self.advance(np.array(q, dtype=float), np.array(v, dtype=float), tm)[2]
        finally:
            self._last, self._lock, self.counts = saved

    # ------------------------------------------------------------------ the exact kick
    def _kick(self, vl: list[float], al: list[float]) -> tuple[list[float], dict[int, float], bool]:
        """The exact kick after a trial (rates vl, trial accelerations al at the step's midpoint).

        Returns:
            (v' as a list, the holding torque d + psi / h of each element stuck at the step's start
            (its place in the record -> N m), whether the mechanism locked).
        """
        self.counts["kicks"] += 1
        h, nv, dry = self.h, self.nv, self.dry
        kinv = self.data.constraint_chol.inverse()  # KKT inverse at the trial's configuration
        nc = kinv.shape[0] - nv
        take = self._take
        KS = [take(row) for row in kinv[nc:, nc:].tolist()]  # K S^T (nv, m) [1/(kg m^2)]
        psi0, stuck0, lines, sector = [], [], [], []
        for j, (i, _, fs, _) in enumerate(dry):  # the trial's impulses, and the likely candidates
            w, wt = vl[i], vl[i] + h * al[i]
            psi0.append(0.0 if w == 0.0 else (fs * h if w > 0.0 else -fs * h))
            if w == 0.0:
                stuck0.append(j)
            elif w * wt < 0.0:
                lines.append(j)  # reverses within the step
            sector.append(1.0 if wt >= 0.0 else -1.0)
        vf = [x + h * a + sum(map(mul, row, psi0)) for x, a, row in zip(vl, al, KS, strict=True)]
        ws = [vf[d] for d in self.dry_dofs]
        bs = factor([KS[d] for d in self.dry_dofs])
        sg = [e.fs * h for e in dry]
        can_lock = len(bs[0]) == self.dof
        kick = solve_kick(bs, ws, sg, can_lock, stuck0 + lines, sector, len(stuck0) == len(dry))
        if kick.fallback:
            self.counts["fallbacks"] += 1
        psi = kick.psi
        if psi is None:  # a static lock: the minimum-norm holding torques (output only)
            psi = self._holding_impulses(bs, kick.z, stuck0)
        held = {self._slot[dry[j].index]: dry[j].d + psi[j] / h for j in stuck0}
        if kick.kind == LOCK:
            return [0.0] * nv, held, True
        vn = [x - sum(map(mul, row, psi)) for x, row in zip(vf, KS, strict=True)]
        for j in kick.stuck:
            vn[self.dry_dofs[j]] = 0.0
        return vn, held, False

    def _holding_impulses(self, bs: list, z: tuple, needed: list[int]) -> list[float]:
        """Impulses psi (m,) of the minimum-norm total holding friction d + psi / h in the boxes
        that stops the mechanism (sum_k psi_k c_k = -z); zeros if no element's hold is reported."""
        if not needed:
            return [0.0] * len(bs)
        h, dry = self.h, self.dry
        x = [-zi / h for zi in z]
        for e, b in zip(dry, bs, strict=True):  # sum_k f_k c_k = -z / h + sum_k d_k c_k
            for i, bi in enumerate(b):
                x[i] += e.d * bi
        f = holding_forces(x, bs, [e.d - e.fs for e in dry], [e.d + e.fs for e in dry])
        return [(fk - e.d) * h for fk, e in zip(f, dry, strict=True)]

    def _locked_friction(
        self, q: np.ndarray, v: np.ndarray, vl: list[float], tm: Sequence[float]
    ) -> tuple[float, ...] | None:
        """The friction record of a period spent locked from rest, or None if the mechanism
        does not lock under these torques (cached while the state and torques stay the same)."""
        key = (q.tobytes(), tuple(tm))
        if self._lock is not None and self._lock[0] == key:
            return self._lock[1]
        buf, tq = self._buf, (*tm, 0.0)
        for i, m, d, *_ in self._dry_loop + self._smooth_loop:  # at rest: offsets (Coulomb implicit)
            buf[i] = tq[m] - d
        al = pin.constraintDynamics(self.model, self.data, q, v, buf, self.cmodels, self.cdatas, self.prox)
        kicks = self.counts["kicks"]
        _, held, locked = self._kick(vl, al.tolist())
        self.counts["kicks"] = kicks  # a test, not a step
        if not locked:
            self._lock = None
            return None
        record = [0.0] * self._nreport
        for slot, (_, d, _, _) in zip(self._slots, self.elements, strict=True):
            record[slot] = d  # eq 23 at rest (smooth elements), replaced by the holding torques
        for j, f in held.items():
            record[j] = f
        self._lock = (key, tuple(record))
        return self._lock[1]

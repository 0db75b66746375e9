"""Independent implementation of the brake pressure servo valve model (TSBPSV and
prototype), written from validation/MODEL.md and the paper (Zhang et al., Processes 2021,
9, 979) alone, to check the FMU.

State layout (MODEL.md, "System and states"), N_b brake and N_r return segments:

    0 theta, 1 theta', 2 pL, 3 xv (xc), 4 xv', 5 y, 6 y', 7 xj, 8 xj', 9 pcj,
    brake node pressures (N_b + 1, port B first), brake segment flows (N_b),
    return node pressures (N_r + 1, port H first), return segment flows (N_r)

Parameter values are read from modelDescription/BrakePressureServoValve.xml (the same
table as MODEL.md). SI units, gauge pressures.
"""

import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from typing import Any

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
XML = os.path.join(REPO, "modelDescription", "BrakePressureServoValve.xml")

TSBPSV, PROTOTYPE = 1, 2

# Regularisation widths (MODEL.md, "Contacts, exactly" and "Regularisation").
EPS_OPENING = 1e-8  # metering openings, cone lift in Eq 11 and in the flow force [m]
W_STOP = 1e-9  # onset of the spool, piston and cone stops [m]
W_STOP_ARMATURE = 1e-8  # onset of the armature stop [rad]
DP_NOZZLE = 1e4  # laminar transition of the jet nozzle flow Qs [Pa] (Eq 16)
V2_MIN = 1e-12  # |v| = sqrt(v^2 + 1e-12) in the line's Reynolds number [m2/s2]


def read_parameters(path: str = XML) -> dict[str, float | int | bool]:
    """{name: value} of every parameter in the model description (start values)."""
    root = ET.parse(path).getroot()
    out = {}
    for v in root.iter("Variable"):
        if v.get("causality") != "parameter":
            continue
        t, s = v.get("type"), v.get("start")
        if t == "Boolean":
            out[v.get("name")] = s == "true"
        else:
            out[v.get("name")] = int(s) if t in ("Integer", "Enumeration") else float(s)
    return out


def read_inputs(path: str = XML) -> dict[str, float]:
    """{name: start value} of every input in the model description (0 where none is given)."""
    root = ET.parse(path).getroot()
    return {v.get("name"): float(v.get("start") or 0.0) for v in root.iter("Variable") if v.get("causality") == "input"}


# --- smooth primitives ----------------------------------------------------------------


def pos(z: float, eps: float) -> float:
    """Positive part, a C1 parabola over |z| < eps."""
    if z >= eps:
        return z
    if z <= -eps:
        return 0.0
    return (z + eps) * (z + eps) / (4.0 * eps)


def dpos(z: float, eps: float) -> float:
    """Derivative of pos."""
    if z >= eps:
        return 1.0
    if z <= -eps:
        return 0.0
    return (z + eps) / (2.0 * eps)


def upper_stop(x: float, v: float, limit: float, k: float, c: float, w: float) -> float:
    d = x - limit
    return -(k * pos(d, w) + c * v * dpos(d, w))


def lower_stop(x: float, v: float, limit: float, k: float, c: float, w: float) -> float:
    d = limit - x
    return k * pos(d, w) - c * v * dpos(d, w)


class Oil:
    """Compressibility of the oil with entrained air whose bubbles hold vapour (MODEL.md,
    "Air release and cavitation"), per unit volume at gauge pressure p, with the air's
    partial pressure z = p + p_atm - p_v and z0 = p_atm - p_v:

        S(p) = (1 - a) p / beta + a (1 - (z0/z)^(1/n))        stored volume
        c(p) = dS/dp = (1 - a)/beta + a/(n z) (z0/z)^(1/n)    compliance

    and below z_f = 1 Pa the compliance continued linearly with its slope at z_f."""

    def __init__(self, beta: float, air: float, n: float, p_atm: float, p_vapour: float) -> None:
        self.cl = (1.0 - air) / beta
        self.a, self.n = air, n
        self.z0 = p_atm - p_vapour
        self.zf = 1.0
        gf = (self.z0 / self.zf) ** (1.0 / n)
        self.cf = air * gf / (n * self.zf)  # gas compliance at the floor
        self.kf = (1.0 + 1.0 / n) / self.zf  # -(dc/dz)/c there
        self.sf = air * (1.0 - gf)

    def compliance(self, p: float) -> float:
        z = p + self.z0
        if z >= self.zf:
            return self.cl + self.a / (self.n * z) * (self.z0 / z) ** (1.0 / self.n)
        return self.cl + self.cf * (1.0 + self.kf * (self.zf - z))

    def stored(self, p: float) -> float:
        z = p + self.z0
        if z >= self.zf:
            return self.cl * p + self.a * (1.0 - (self.z0 / z) ** (1.0 / self.n))
        d = self.zf - z
        return self.cl * p + self.sf - self.cf * (d + 0.5 * self.kf * d * d)


def turbulent(dp: float, dp_tr: float) -> float:
    """dp / (dp^2 + dp_tr^2)^(1/4): sqrt(dp) law with a laminar region (sign of dp)."""
    return dp / math.sqrt(math.sqrt(dp * dp + dp_tr * dp_tr))


def jet_drop(dp: float, dp_tr: float) -> float:
    """Pressure drop driving a metering jet, for its steady flow force (MODEL.md):
    |dp| when turbulent, dp^2/dp_tr in the laminar region."""
    return dp * dp / math.sqrt(dp * dp + dp_tr * dp_tr)


# --- the model ------------------------------------------------------------------------


class Model:
    def __init__(self, valve: int = TSBPSV, params: dict[str, float] | None = None, **overrides: float) -> None:
        p = dict(read_parameters() if params is None else params)
        p.update(overrides)
        self.p = p
        self.valve = int(valve)
        assert self.valve in (TSBPSV, PROTOTYPE)
        self.nb = int(p["brake_line.segments"])
        self.nr = int(p["return_line.segments"])
        nb, nr = self.nb, self.nr

        # indices
        self.i_pb0 = 10
        self.i_qb = self.i_pb0 + nb + 1
        self.i_pr0 = self.i_qb + nb
        self.i_qr = self.i_pr0 + nr + 1
        self.n = self.i_qr + nr
        self.i_pbrake = self.i_pb0 + nb  # actuator chamber (brake line's last node)
        self.i_prelief = self.i_pr0 + nr  # relief valve inlet (return line's last node)

        rho, beta, nu = p["oil.rho"], p["oil.beta"], p["oil.nu"]
        self.rho, self.beta, self.nu, self.mu = rho, beta, nu, rho * nu
        self.sq = math.sqrt(2.0 / rho)
        # line nodes and the relief control chamber; the pilot load pressure (a pressure
        # difference) keeps the constant beta
        self.oil = Oil(beta, p["oil.air_fraction"], p["oil.polytropic_index"], p["oil.p_atm"], p["oil.p_vapour"])

        if not p["torque_motor.Ka"] > p["torque_motor.Km"]:
            raise ValueError("Ka <= Km: the armature is statically unstable")

        # stops: k and critical damping c = 2 sqrt(k m)
        self.k_arm = 50.0 * 21.5
        self.c_arm = 2.0 * math.sqrt(self.k_arm * p["torque_motor.Ja"])
        m_spool = p["spool.Mv"] if self.valve == TSBPSV else p["prototype.Mc"]
        self.m_spool = m_spool
        self.k_sp = 2e7
        self.c_sp = 2.0 * math.sqrt(self.k_sp * m_spool)
        self.k_pi = 1e9
        self.c_pi = 2.0 * math.sqrt(self.k_pi * p["actuator.Mg"])
        self.k_rv = 1e7
        self.c_rv = 2.0 * math.sqrt(self.k_rv * p["relief_valve.Mj"])

        # lines
        def line(prefix: str, n: int, v_end: float) -> dict[str, Any]:
            d, L = p[prefix + ".d"], p[prefix + ".L"]
            area = math.pi * d * d / 4.0
            seg = L / n  # segment length
            vseg = area * seg
            vols = [vseg] * (n + 1)
            vols[0] = 0.5 * vseg + p[prefix + ".V_port"]
            vols[n] = 0.5 * vseg + v_end
            return dict(d=d, area=area, seg=seg, inertance=rho * seg / area, vols=vols, volume=area * L)

        v_line_b = math.pi * p["brake_line.d"] ** 2 / 4.0 * p["brake_line.L"]
        self.V_act = p["actuator.Vgb"] - v_line_b
        if self.V_act <= 0:
            raise ValueError("Vgb is smaller than the brake line's volume")
        self.bl = line("brake_line", nb, self.V_act)
        self.rl = line("return_line", nr, p["relief_valve.Vh"])

        # relief valve
        a = p["relief_valve.alpha"]
        self.sin_a, self.sincos_a = math.sin(a), math.sin(a) * math.cos(a)
        self.Rc = math.pi * p["relief_valve.delta"] ** 4 / (128.0 * self.mu * p["relief_valve.l"])
        self.nozzle = p["jet_pipe.Cd_nozzle"] * math.pi / 4.0 * p["jet_pipe.d_nozzle"] ** 2 * self.sq
        self.xj_quiescent, self.xj0 = self._relief_preload()

        self.nominal = self._nominal()

    # -- pieces used by the right-hand side and the initial state ------------------------

    def nozzle_flow(self, ps: float, ph: float) -> float:
        return self.nozzle * turbulent(ps - ph, DP_NOZZLE)

    def relief_area(self, xj: float) -> float:
        xp = pos(xj, EPS_OPENING)
        return math.pi * (self.p["relief_valve.D"] - xp * self.sincos_a) * xp * self.sin_a

    def relief_flow(self, xj: float, p_in: float) -> float:
        p = self.p
        return p["relief_valve.Cdj"] * self.relief_area(xj) * self.sq * turbulent(p_in, p["relief_valve.dp_tr"])

    def _relief_preload(self) -> tuple[float, float]:
        """xj0 from the quiescent flow (MODEL.md, "Preload"): the jet nozzle flow at p_ref
        into p_set, the lift that passes it at p_set (Eq 10-11), Eq 13 at rest."""
        p = self.p
        pset = p["relief_valve.p_set"]
        q = self.nozzle_flow(p["jet_pipe.p_ref"], pset)
        lo, hi = 0.0, p["relief_valve.x_max"]
        for _ in range(200):  # bisection: the flow rises monotonically with the lift
            mid = 0.5 * (lo + hi)
            if self.relief_flow(mid, pset) < q:
                lo = mid
            else:
                hi = mid
        xj = 0.5 * (lo + hi)
        xj0 = (pset * p["relief_valve.Aj"] - p["relief_valve.ks"] * xj * pset) / p["relief_valve.Kj"] - xj
        return xj, xj0

    def jet_coefficients(self, ps: float) -> tuple[float, float]:
        p = self.p
        pref = p["jet_pipe.p_ref"]
        pse = max(ps, 0.02 * pref)
        kq = p["jet_pipe.kq"] * math.sqrt(pse / pref)
        kc = p["jet_pipe.kc"] * math.sqrt(pref / pse)
        return kq, kc

    def current_eff(self, i: float) -> float:
        imax = self.p["torque_motor.i_max"]
        return i / (1.0 + (i / (1.5 * imax)) ** 8) ** 0.125

    def _nominal(self) -> np.ndarray:
        nom = np.empty(self.n)
        nom[0:10] = [1e-3, 1.0, 1e7, 1e-4, 0.1, 1e-2, 0.1, 1e-4, 0.1, 1e6]
        nom[self.i_pb0 : self.i_qb] = 1e7
        nom[self.i_qb : self.i_pr0] = 1e-4
        nom[self.i_pr0 : self.i_qr] = 1e6
        nom[self.i_qr : self.n] = 1e-5
        return nom

    # -- right-hand side -----------------------------------------------------------------

    def rhs(self, t: float, x: Sequence[float] | np.ndarray, i: float, ps: float, F_load: float = 0.0) -> list[float]:
        """dx/dt at state x for current i, supply ps and load force F_load."""
        p = self.p
        x = x.tolist() if isinstance(x, np.ndarray) else list(x)
        nb, nr = self.nb, self.nr
        beta, sq = self.beta, self.sq
        th, om, pL, xv, vv, y, vy, xj, vj, pcj = x[:10]
        pb = x[self.i_pb0 : self.i_qb]
        qb = x[self.i_qb : self.i_pr0]
        pr = x[self.i_pr0 : self.i_qr]
        qr = x[self.i_qr : self.n]
        pB, pH, pbrake, pin = pb[0], pr[0], pb[nb], pr[nr]
        proto = self.valve == PROTOTYPE
        dx = [0.0] * self.n

        # torque motor (Eq 1-2)
        Kfg, rf = p["prototype.Kfg"], p["prototype.r_f"]
        T_fb = Kfg * rf * (rf * th + xv) if proto else 0.0
        tmax = p["torque_motor.theta_max"]
        T_stop = upper_stop(th, om, tmax, self.k_arm, self.c_arm, W_STOP_ARMATURE) + lower_stop(
            th, om, -tmax, self.k_arm, self.c_arm, W_STOP_ARMATURE
        )
        Td = p["torque_motor.Kt"] * self.current_eff(i) + p["torque_motor.Km"] * th
        dx[0] = om
        dx[1] = (Td - p["torque_motor.Ba"] * om - p["torque_motor.Ka"] * th - T_fb + T_stop) / p["torque_motor.Ja"]

        # jet pipe (Eq 3-4)
        kq, kc = self.jet_coefficients(ps)
        z = kq * p["jet_pipe.r"] * th
        Lsat = kc * p["jet_pipe.recovery"] * ps
        Qf = z / (1.0 + (z / Lsat) ** 8) ** 0.125 - kc * pL
        A1 = p["spool.A1"]
        dx[2] = beta / p["jet_pipe.Vcv"] * (Qf - A1 * vv)

        # metering edges (Eq 6-7) and the steady flow force of their jets (MODEL.md)
        W, u, Cd, dptr = p["spool.W"], p["spool.underlap"], p["spool.Cd"], p["spool.dp_tr"]
        A_PB, A_BH = W * pos(u + xv, EPS_OPENING), W * pos(u - xv, EPS_OPENING)
        Q_PB = Cd * A_PB * sq * turbulent(ps - pB, dptr)
        Q_BH = Cd * A_BH * sq * turbulent(pB - pH, dptr)
        kff = 2.0 * Cd * p["spool.Cv"] * math.cos(p["spool.jet_angle"])
        F_flow = kff * (A_BH * jet_drop(pB - pH, dptr) - A_PB * jet_drop(ps - pB, dptr))

        # power spool (Eq 5 or Eq 17)
        xmax = p["spool.x_max"]
        F_stop = upper_stop(xv, vv, xmax, self.k_sp, self.c_sp, W_STOP) + lower_stop(
            xv, vv, -xmax, self.k_sp, self.c_sp, W_STOP
        )
        if proto:
            F = (
                A1 * pL
                - (pB - pH) * p["prototype.Ac"]
                + p["prototype.A_h"] * pH
                - Kfg * (rf * th + xv)
                - 2.0 * p["prototype.Kc"] * xv
                - p["prototype.Bc"] * vv
                + F_flow
                + F_stop
            )
        else:
            A2 = p["spool.A2"]
            F = (
                pL * A1
                + pH * A2
                - pB * A2
                - p["spool.Bv"] * vv
                - p["spool.K"] * (xv + p["spool.x_v0"])
                + F_flow
                + F_stop
            )
        dx[3] = vv
        dx[4] = F / self.m_spool

        QL = Q_PB - Q_BH
        # nozzle flow (Eq 16)
        Qs = self.nozzle_flow(ps, pH)

        # actuator (Eq 8-9)
        ymax = p["actuator.y_max"]
        Fy = (upper_stop(y, vy, ymax, self.k_pi, self.c_pi, W_STOP)
              + lower_stop(y, vy, 0.0, self.k_pi, self.c_pi, W_STOP))
        dx[5] = vy
        dx[6] = (
            p["actuator.Ag"] * pbrake
            - F_load
            - (p["actuator.Bg"] + p["actuator.B_seal"]) * vy
            - p["actuator.Kg"] * y
            + Fy
        ) / p["actuator.Mg"]
        Q_out_b = p["actuator.Ag"] * vy + p["actuator.Cb"] * pbrake

        # relief valve (Eq 10-15)
        Qa = self.relief_flow(xj, pin)
        Qc = self.Rc * (pin - pcj)
        Aj = p["relief_valve.Aj"]
        xjmax = p["relief_valve.x_max"]
        Fj = (upper_stop(xj, vj, xjmax, self.k_rv, self.c_rv, W_STOP)
              + lower_stop(xj, vj, 0.0, self.k_rv, self.c_rv, W_STOP))
        dx[7] = vj
        dx[8] = (
            pcj * Aj
            - p["relief_valve.Kj"] * (xj + self.xj0)
            - p["relief_valve.ks"] * pos(xj, EPS_OPENING) * pin
            - p["relief_valve.Bj"] * vj
            + Fj
        ) / p["relief_valve.Mj"]
        dx[9] = (Qc - Aj * vj) / (p["relief_valve.Vcj"] * self.oil.compliance(pcj))

        # lines
        self._line(dx, self.bl, pb, qb, QL, Q_out_b, self.i_pb0, self.i_qb)
        self._line(dx, self.rl, pr, qr, Q_BH + Qs, Qa + Qc, self.i_pr0, self.i_qr)
        return dx

    def _line(
        self,
        dx: list[float],
        ln: dict[str, Any],
        pn: list[float],
        qs: list[float],
        q_in: float,
        q_out: float,
        ip: int,
        iq: int,
    ) -> None:
        n = len(qs)
        vols, oil = ln["vols"], self.oil
        flows = [q_in] + qs + [q_out]
        for k in range(n + 1):
            dx[ip + k] = (flows[k] - flows[k + 1]) / (vols[k] * oil.compliance(pn[k]))
        d, area, seg, inert = ln["d"], ln["area"], ln["seg"], ln["inertance"]
        c = self.mu * seg / (2.0 * d * d)
        for k in range(n):
            v = qs[k] / area
            Re = math.sqrt(v * v + V2_MIN) * d / self.nu
            fRe = (64.0**4 + (0.316 * Re**0.75) ** 4) ** 0.25
            dx[iq + k] = (pn[k] - pn[k + 1] - fRe * c * v) / inert

    # -- structure ---------------------------------------------------------------------

    def sparsity(self) -> np.ndarray:
        """Structural Jacobian pattern: S[i, j] = 1 where dx_i/dt may depend on x_j."""
        n, S = self.n, np.zeros((self.n, self.n), dtype=bool)
        nb, nr = self.nb, self.nr
        pb = lambda k: self.i_pb0 + k  # noqa: E731
        qb = lambda k: self.i_qb + k - 1  # segment k = 1..N  # noqa: E731
        pr = lambda k: self.i_pr0 + k  # noqa: E731
        qr = lambda k: self.i_qr + k - 1  # noqa: E731

        def dep(i: int, *js: int) -> None:
            for j in js:
                S[i, j] = True

        dep(0, 1)
        dep(1, 0, 1)
        dep(2, 0, 2, 4)
        dep(3, 4)
        dep(4, 2, 3, 4, pb(0), pr(0))
        if self.valve == PROTOTYPE:
            dep(1, 3)
            dep(4, 0)
        dep(5, 6)
        dep(6, 5, 6, pb(nb))
        dep(7, 8)
        dep(8, 7, 8, 9, pr(nr))
        dep(9, 9, 8, pr(nr))
        # brake line
        dep(pb(0), 3, pb(0), pr(0), qb(1))
        for k in range(1, nb):
            dep(pb(k), pb(k), qb(k), qb(k + 1))  # own pressure: the compliance
        dep(pb(nb), qb(nb), 6, pb(nb))
        for k in range(1, nb + 1):
            dep(qb(k), pb(k - 1), pb(k), qb(k))
        # return line
        dep(pr(0), 3, pb(0), pr(0), qr(1))
        for k in range(1, nr):
            dep(pr(k), pr(k), qr(k), qr(k + 1))
        dep(pr(nr), qr(nr), 7, pr(nr), 9)
        for k in range(1, nr + 1):
            dep(qr(k), pr(k - 1), pr(k), qr(k))
        assert S.shape == (n, n)
        return S

    def column_groups(self) -> list[np.ndarray]:
        """Columns of the sparsity pattern in groups that share no row (greedy colouring):
        one pair of evaluations per group gives all their columns of the Jacobian."""
        if getattr(self, "_groups", None) is None:
            S = self.sparsity()
            groups, rows = [], []
            for j in range(self.n):
                for g, r in zip(groups, rows, strict=True):
                    if not np.any(r & S[:, j]):
                        g.append(j)
                        r |= S[:, j]
                        break
                else:
                    groups.append([j])
                    rows.append(S[:, j].copy())
            self._groups = [np.array(g) for g in groups]
            self._S = S
        return self._groups

    def jacobian(
        self, t: float, x: np.ndarray, i: float, ps: float, F_load: float = 0.0, rel: float = 1e-6
    ) -> np.ndarray:
        """Dense Jacobian by central differences over the column groups of the sparsity
        pattern, increment rel * max(|x_j|, nominal_j)."""
        groups, S = self.column_groups(), self._S
        J = np.zeros((self.n, self.n))
        h = rel * np.maximum(np.abs(x), self.nominal)
        for g in groups:
            xp, xm = x.copy(), x.copy()
            xp[g] += h[g]
            xm[g] -= h[g]
            d = np.array(self.rhs(t, xp, i, ps, F_load)) - np.array(self.rhs(t, xm, i, ps, F_load))
            for j in g:
                rows = S[:, j]
                J[rows, j] = d[rows] / (2.0 * h[j])
        return J

    def flows(self, x: Sequence[float] | np.ndarray, ps: float) -> tuple[float, float, float]:
        """(Q_brake, Q_relief, Q_supply) at one state: the load flow QL = Q_PB - Q_BH into
        port B (Eq 7), the cone flow Qa to tank (Eq 10-11) and what the supply gives, the
        P1->B edge and the jet nozzle (Eq 16): the only two paths from port P (MODEL.md,
        "System and states")."""
        p = self.p
        xv, pB, pH, xj, pin = x[3], x[self.i_pb0], x[self.i_pr0], x[7], x[self.i_prelief]
        W, u, Cd, dptr = p["spool.W"], p["spool.underlap"], p["spool.Cd"], p["spool.dp_tr"]
        Q_PB = Cd * W * pos(u + xv, EPS_OPENING) * self.sq * turbulent(ps - pB, dptr)
        Q_BH = Cd * W * pos(u - xv, EPS_OPENING) * self.sq * turbulent(pB - pH, dptr)
        return Q_PB - Q_BH, self.relief_flow(xj, pin), Q_PB + self.nozzle_flow(ps, pH)

    def outputs(self, x: np.ndarray, ps: float | None = None) -> dict[str, np.ndarray]:
        """The FMU's outputs, from a state (or an array of states, n x m); the flows need
        the supply pressure `ps` (default: the start value of the input p_supply)."""
        x = np.asarray(x)
        ps = read_inputs()["p_supply"] if ps is None else ps
        cols = x.reshape(self.n, -1).T
        q = np.array([self.flows(c, ps) for c in cols]).T.reshape((3,) + x.shape[1:])
        return {
            "p_brake": x[self.i_pbrake],
            "p_port_B": x[self.i_pb0],
            "p_return": x[self.i_pr0],
            "p_relief": x[self.i_prelief],
            "p_pilot": x[2],
            "x_spool": x[3],
            "theta": x[0],
            "y_piston": x[5],
            "v_piston": x[6],
            "Q_brake": q[0],
            "Q_relief": q[1],
            "x_relief": x[7],
            "Q_supply": q[2],
        }

    # -- initial state ---------------------------------------------------------------------

    def guess(self, i: float, ps: float) -> np.ndarray:
        """Analytic steady state of Eq 1-5 / 17-19 as a first guess."""
        p = self.p
        x = np.zeros(self.n)
        kq, kc = self.jet_coefficients(ps)
        Kt, Ka, Km = p["torque_motor.Kt"], p["torque_motor.Ka"], p["torque_motor.Km"]
        A1 = p["spool.A1"]
        ph = p["relief_valve.p_set"]
        ie = self.current_eff(i)

        def pilot(th: float) -> float:
            z = kq * p["jet_pipe.r"] * th
            L = kc * p["jet_pipe.recovery"] * ps
            return z / (1.0 + (z / L) ** 8) ** 0.125 / kc

        if self.valve == TSBPSV:
            th = Kt * ie / (Ka - Km)
            pL = pilot(th)
            A2, K, xv0 = p["spool.A2"], p["spool.K"], p["spool.x_v0"]
            dp = (A1 * pL - K * xv0) / A2
            if dp > 0:  # regulating near null
                xv, pbr = 0.0, ph + dp
            else:  # spring holds the spool towards B->H
                xv, pbr = max((A1 * pL - K * xv0) / K, -p["spool.x_max"]), ph
        else:
            Kfg, rf = p["prototype.Kfg"], p["prototype.r_f"]
            th = Kt * ie / (Ka - Km + Kfg * rf * rf)
            pL = pilot(th)
            xv = 0.0
            pbr = ph + (A1 * pL + p["prototype.A_h"] * ph - Kfg * rf * th) / p["prototype.Ac"]
            pbr = max(pbr, ph)
        x[0], x[2], x[3] = th, pL, xv
        x[5] = p["actuator.Ag"] * pbr / p["actuator.Kg"]
        x[7], x[9] = self.xj_quiescent, ph
        x[self.i_pb0 : self.i_qb] = pbr
        x[self.i_qb : self.i_pr0] = p["actuator.Cb"] * pbr
        x[self.i_pr0 : self.i_qr] = ph
        x[self.i_qr : self.n] = self.nozzle_flow(ps, ph)
        return x

    def equilibrium(
        self, i: float = 0.0, ps: float | None = None, F_load: float = 0.0, tol: float = 1e-9, maxit: int = 100
    ) -> np.ndarray:
        """f(x, u) = 0 by damped Newton on the nominal-scaled system (finite-difference
        Jacobian), from the analytic guess; the residual is |f_i| / nominal_i. The supply `ps`
        defaults to the start value of the input p_supply."""
        ps = read_inputs()["p_supply"] if ps is None else ps
        nom = self.nominal
        # pressure rates in liquid units (times beta * c(p)): the flow imbalance, which does
        # not vanish near the vapour pressure as the rate does (MODEL.md, "Initial state")
        press = list(range(self.i_pb0, self.i_qb)) + list(range(self.i_pr0, self.i_qr)) + [9]

        def F(z: np.ndarray) -> np.ndarray:
            x = z * nom
            f = np.array(self.rhs(0.0, x, i, ps, F_load))
            for k in press:
                f[k] *= self.beta * self.oil.compliance(x[k])
            return f / nom

        z = self.guess(i, ps) / nom
        r = F(z)
        for _ in range(maxit):
            if np.max(np.abs(r)) <= tol:
                return z * nom
            J = np.empty((self.n, self.n))
            for j in range(self.n):
                h = 1e-7 * max(1.0, abs(z[j]))
                zp = z.copy()
                zp[j] += h
                J[:, j] = (F(zp) - r) / h
            dz = np.linalg.solve(J, -r)
            lam, n0 = 1.0, np.linalg.norm(r)
            while lam > 1e-6:
                zn = z + lam * dz
                rn = F(zn)
                if np.all(np.isfinite(rn)) and np.linalg.norm(rn) < n0:
                    break
                lam *= 0.5
            z, r = zn, rn
        raise RuntimeError(f"equilibrium: no convergence, residual {np.max(np.abs(r)):.3e}")

#!/usr/bin/env python3
"""`make validate`: rollcage against closed forms and the CommonRoad vehicle models.

1. Writes the CommonRoad BMW 320i parameter set (``parameters_vehicle2``) and the
   manoeuvres to ``target/validation/commonroad_input.json``.
2. Runs ``rollcage-validate`` (Rust): the closed-form checks for the project's and the
   paper's readings, and the manoeuvres with rollcage configured from that parameter set.
3. Runs the same manoeuvres with the CommonRoad KS, ST and MB models (scipy odeint, as
   the package's own example script does), compares, plots (docs/validation/*.png) and
   writes docs/validation.md. Exits 1 when a check of the project's readings fails.
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import dataclasses  # noqa: E402
from scipy.integrate import odeint  # noqa: E402
from vehiclemodels.init_ks import init_ks  # noqa: E402
from vehiclemodels.init_mb import init_mb  # noqa: E402
from vehiclemodels.init_st import init_st  # noqa: E402
from vehiclemodels.parameters_vehicle2 import parameters_vehicle2  # noqa: E402
from vehiclemodels.vehicle_dynamics_ks import vehicle_dynamics_ks  # noqa: E402
from vehiclemodels.vehicle_dynamics_mb import vehicle_dynamics_mb  # noqa: E402
from vehiclemodels.vehicle_dynamics_st import vehicle_dynamics_st  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
G = 9.81  # the CommonRoad models' gravity
V_REF = 15.0  # speed at which rollcage's cornering stiffness is matched to the ST model's

# The CommonRoad example test (scripts/test_vehicle.py, `cornering_left(0.15, 0)`):
# 15 m/s, front wheel angle rising at 0.15 rad/s, no acceleration, 1 s, 0.01 s grid.
STEER_RAMP = {"name": "steer_ramp", "kind": "steer_ramp", "v0": 15.0, "steer_rate": 0.15, "duration": 1.0}
# Steady-state circles: (speed m/s, front wheel angle rad); lateral acceleration
# v^2 delta / L from 0.2 g to 0.71 g.
CIRCLES = [(10.0, 0.05), (10.0, 0.10), (15.0, 0.04), (20.0, 0.02), (20.0, 0.04), (30.0, 0.01), (30.0, 0.02)]
CIRCLE_DURATION = 15.0
# The example's straight braking at 0.7 g from 15 m/s, for 2 s (stop at 2.18 s).
BRAKING = {"name": "braking", "kind": "braking", "v0": 15.0, "decel": 0.7 * G, "duration": 2.0}


def circle_name(v, d):
    return f"circle_v{v:g}_d{d:g}"


def manoeuvres():
    out = [STEER_RAMP, BRAKING]
    for v, d in CIRCLES:
        out.append({"name": circle_name(v, d), "kind": "circle", "v0": v, "delta": d, "duration": CIRCLE_DURATION})
    return out


def to_plain(obj):
    """The parameter dataclasses as plain dicts of numbers (for the Rust side)."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    return obj


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    cols = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {c: data[:, i] for i, c in enumerate(cols)}


# ---------------------------------------------------------------- CommonRoad models
def simulate(model, p, x0, t, u_of):
    """odeint of a CommonRoad model with input u_of(x) (constant or state feedback)."""
    f = {"KS": vehicle_dynamics_ks, "ST": vehicle_dynamics_st, "MB": vehicle_dynamics_mb}[model]
    return odeint(lambda x, _t: f(x, u_of(x), p), x0, t, rtol=1e-8, atol=1e-9)


def reference_runs(p):
    """Every manoeuvre with KS, ST and MB: {name: {model: dict of arrays}}."""
    out = {}

    def pack(model, t, x):
        if model == "KS":
            # KS: [x, y, delta, v, psi], reference point the rear axle; report the CoM.
            psi = x[:, 4]
            xs = x[:, 0] + p.b * np.cos(psi)
            ys = x[:, 1] + p.b * np.sin(psi)
            r = x[:, 3] / (p.a + p.b) * np.tan(x[:, 2])
            return {"t": t, "x": xs, "y": ys, "yaw": psi, "yaw_rate": r, "beta": np.arctan(np.tan(x[:, 2]) * p.b / (p.a + p.b)), "roll": None, "speed": x[:, 3]}
        if model == "ST":
            return {"t": t, "x": x[:, 0], "y": x[:, 1], "yaw": x[:, 4], "yaw_rate": x[:, 5], "beta": x[:, 6], "roll": None, "speed": x[:, 3]}
        return {
            "t": t, "x": x[:, 0], "y": x[:, 1], "yaw": x[:, 4], "yaw_rate": x[:, 5],
            "beta": np.arctan2(x[:, 10], x[:, 3]),
            # MB's roll angle is negative when the body leans out of a left turn; rollcage
            # follows ISO 8855 (positive = right side down): negate it.
            "roll": -x[:, 6], "speed": np.hypot(x[:, 3], x[:, 10]),
        }

    def initial(delta0, v0):
        s = [0.0, 0.0, delta0, v0, 0.0, 0.0, 0.0]
        # KS's reference point is the rear axle: start it b behind the CoM.
        ks = init_ks([-p.b, 0.0, delta0, v0, 0.0])
        return {"KS": ks, "ST": init_st(list(s)), "MB": init_mb(list(s), p)}

    t = np.arange(0.0, STEER_RAMP["duration"] + 1e-9, 0.01)
    x0 = initial(0.0, STEER_RAMP["v0"])
    out["steer_ramp"] = {m: pack(m, t, simulate(m, p, x0[m], t, lambda x: [STEER_RAMP["steer_rate"], 0.0])) for m in ("KS", "ST", "MB")}

    t = np.arange(0.0, BRAKING["duration"] + 1e-9, 0.01)
    x0 = initial(0.0, BRAKING["v0"])
    out["braking"] = {m: pack(m, t, simulate(m, p, x0[m], t, lambda x: [0.0, -BRAKING["decel"]])) for m in ("KS", "ST", "MB")}

    t = np.arange(0.0, CIRCLE_DURATION + 1e-9, 0.01)
    for v, d in CIRCLES:
        x0 = initial(d, v)
        runs = {}
        for m in ("KS", "ST"):
            runs[m] = pack(m, t, simulate(m, p, x0[m], t, lambda x: [0.0, 0.0]))
        # MB loses speed to tyre drag in a turn: hold it with the same proportional law
        # as the rollcage driver (2 m/s^2 per m/s).
        runs["MB"] = pack("MB", t, simulate("MB", p, x0["MB"], t, lambda x, v=v: [0.0, 2.0 * (v - math.hypot(x[3], x[10]))]))
        out[circle_name(v, d)] = runs
    return out


ROLL_WHY = ("rollcage rolls its whole mass about the contact points (R8): roll moment m a_y h_cg on the springs' roll stiffness "
            "K_s T^2 / 2 per axle (41.8 kN m/rad) less the m g h_cg lean term, 0.0176 rad per m/s^2; MB rolls only the sprung mass about "
            "its roll axes, adds auxiliary torsion stiffness and tyre vertical compliance. 35 % for these modelling differences")

# ---------------------------------------------------------------- checks
class Checks:
    def __init__(self):
        self.rows = []

    def add(self, cid, group, quantity, unit, ref, vals, tol, why, known=None):
        """vals: {"project": v, "paper": v}; tol: ("rel", f) | ("abs", a)."""
        kind, amount = tol
        row = {"id": cid, "group": group, "quantity": quantity, "unit": unit, "reference": ref, "why": why, "known": known}
        for variant, v in vals.items():
            err = v - ref
            ok = math.isfinite(v) and (abs(err) <= amount * abs(ref) if kind == "rel" else abs(err) <= amount)
            row[variant] = {"value": v, "error": err, "pass": bool(ok)}
        row["tolerance"] = f"±{100 * amount:g} %" if kind == "rel" else f"±{amount:g} {unit}"
        self.rows.append(row)


def at(series, t):
    return float(np.interp(t, series["t"], series["x_arr"])) if False else None


def interp(ts, ys, t):
    return float(np.interp(t, ts, ys))


def compare(ref, rc, checks):
    """The CommonRoad comparisons. rc: {name: {variant: dict of arrays}}."""
    # --- steering ramp. Its kinematic demand v^2 delta / L reaches 1.33 g at 1 s, beyond
    # the tyres' mu = 1.05: KS and ST (linear tyres, no limit) are valid references only
    # in the linear range, so they are compared at 0.5 s; MB, whose tyres saturate, at 1 s.
    T_LINEAR = 0.5
    tol = {
        "KS": ("no tyre slip: KS turns as soon as the wheels steer, so it leads every dynamic model by the yaw-rate build-up lag tau (about 0.05-0.06 s at 15 m/s). "
               "Under a ramp a lag tau costs tau / t of the yaw rate and 2 tau / t of the heading: 10-12 % and 20-25 % at 0.5 s. The heading tolerance was 15 % at first and is 30 % "
               "because KS, not rollcage, is the outlier there: ST, which has tyres, agrees with rollcage within 5 %", 0.15, 0.30, 0.25),
        "ST": ("same mass, inertia, axle positions and, by construction (Ka), the same cornering stiffness at 15 m/s; both tyres linear and without relaxation; rollcage adds roll and pitch on springs and Ackermann geometry", 0.05, 0.05, 0.10),
        "MB": ("MB adds Pacejka tyres with load sensitivity, wheel spin dynamics, lateral compliance of tyre and suspension (K_lt) and auxiliary roll stiffness", 0.10, 0.10, 0.15),
    }
    for model, (why, tol_r, tol_h, tol_p) in tol.items():
        T = STEER_RAMP["duration"] if model == "MB" else T_LINEAR
        r = ref["steer_ramp"][model]
        def val(key):
            return {v: interp(rc["steer_ramp"][v]["t_s"], rc["steer_ramp"][v][key], T) for v in ("project", "paper")}
        ry = interp(r["t"], r["yaw_rate"], T)
        checks.add(f"ramp.{model}.yaw_rate", "commonroad_ramp", f"yaw rate at {T:g} s vs {model}", "rad/s", ry, val("yaw_rate_radps"), ("rel", tol_r), why)
        checks.add(f"ramp.{model}.heading", "commonroad_ramp", f"heading at {T:g} s vs {model}", "rad", interp(r["t"], r["yaw"], T), val("yaw_rad"), ("rel", tol_h), why)
        xr, yr = interp(r["t"], r["x"], T), interp(r["t"], r["y"], T)
        pos = {}
        for v in ("project", "paper"):
            s = rc["steer_ramp"][v]
            pos[v] = math.hypot(interp(s["t_s"], s["x_m"], T) - xr, interp(s["t_s"], s["y_m"], T) - yr)
        checks.add(f"ramp.{model}.position", "commonroad_ramp", f"CoM position error at {T:g} s vs {model}", "m", 0.0, pos, ("abs", tol_p), why)
    r = ref["steer_ramp"]["MB"]
    checks.add(
        "ramp.MB.roll", "commonroad_ramp", "roll angle at 1 s vs MB", "rad", interp(r["t"], r["roll"], T),
        {v: interp(rc["steer_ramp"][v]["t_s"], rc["steer_ramp"][v]["roll_rad"], T) for v in ("project", "paper")},
        ("rel", 0.35),
        ROLL_WHY,
    )
    # --- steady circles: mean of the last 2 s
    for v0, d in CIRCLES:
        name = circle_name(v0, d)
        ay = v0 * v0 * d / (0.0 + 2.579)
        label = f"{v0:g} m/s, delta {d:g} rad (a_y {ay / G:.2f} g)"
        def last(arr_t, arr):
            m = arr_t >= CIRCLE_DURATION - 2.0
            return float(np.mean(arr[m]))
        rcv = {v: last(rc[name][v]["t_s"], rc[name][v]["yaw_rate_radps"]) for v in ("project", "paper")}
        for model in ("KS", "ST", "MB"):
            r = ref[name][model]
            known = None
            if model == "MB" and ay > 0.4 * G:
                known = "MB's load-sensitive Pacejka tyres lose cornering stiffness at the more heavily loaded outer wheels and saturate; rollcage's lateral force is linear in load (R4), so it stays neutral"
            checks.add(
                f"circle.{name}.{model}.yaw_rate", "commonroad_circle", f"steady yaw rate vs {model}, {label}", "rad/s",
                last(r["t"], r["yaw_rate"]), rcv,
                ("rel", {"KS": 0.03, "ST": 0.03, "MB": 0.10}[model]),
                {
                    "KS": "rollcage's steady state is neutral (every tyre runs at slip 1 / (Ka mu R), R4), so its yaw rate is the kinematic v tan(delta) / L; 3 % for the CoM-versus-rear-axle radius and Ackermann",
                    "ST": "the ST model with C_Sf = C_Sr and static loads is neutral too (understeer gradient 0), r = v delta / L; 3 % as for KS plus tan(delta) versus delta",
                    "MB": "MB's tyres are nonlinear and load-sensitive; in their linear range (a_y < 0.4 g) it stays within 10 % of neutral",
                }[model],
                known,
            )
        r = ref[name]["ST"]
        checks.add(
            f"circle.{name}.ST.beta", "commonroad_circle", f"steady body slip angle vs ST, {label}", "rad",
            last(r["t"], r["beta"]), {v: last(rc[name][v]["t_s"], rc[name][v]["beta_rad"]) for v in ("project", "paper")},
            ("abs", 0.01),
            "beta = l_r / R - alpha_r; rollcage's rear slip 1 / (Ka mu R) equals ST's a_y / (mu C_S g) only at 15 m/s (the v^2 cornering law), so beta departs by up to l_r/R-sized amounts away from 15 m/s: 0.01 rad",
            known=None if abs(v0 - V_REF) < 1e-9 else "the v^2 cornering law: rollcage's cornering stiffness grows as (v / 15 m/s)^2, ST's is constant",
        )
        r = ref[name]["MB"]
        checks.add(
            f"circle.{name}.MB.roll", "commonroad_circle", f"steady roll angle vs MB, {label}", "rad",
            last(r["t"], r["roll"]), {v: last(rc[name][v]["t_s"], rc[name][v]["roll_rad"]) for v in ("project", "paper")},
            ("rel", 0.35),
            ROLL_WHY,
        )
    # --- straight braking
    r = ref["braking"]
    T = BRAKING["duration"]
    for model in ("KS", "ST", "MB"):
        rx = interp(r[model]["t"], r[model]["x"], T)
        checks.add(
            f"braking.{model}.distance", "commonroad_braking", f"distance braking 2 s at 0.7 g from 15 m/s vs {model}", "m", rx,
            {v: interp(rc["braking"][v]["t_s"], rc["braking"][v]["x_m"], T) for v in ("project", "paper")},
            ("rel", 0.02 if model != "MB" else 0.05),
            "KS/ST integrate a = -0.7 g exactly; rollcage's brake supplies 0.7 m g while the tyres have grip (R5 hold), less the pitch transient at brake onset: 2 %; MB builds its brake force through wheel slip: 5 %",
        )


# ---------------------------------------------------------------- plots
def plots(ref, rc, cf_series_dir, outdir):
    os.makedirs(outdir, exist_ok=True)
    styles = {"KS": ":", "ST": "--", "MB": "-."}
    # steer ramp
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    for m, r in ref["steer_ramp"].items():
        ax[0].plot(r["x"], r["y"], styles[m], label=m)
        ax[1].plot(r["t"], r["yaw_rate"], styles[m], label=m)
        if r["roll"] is not None:
            ax[2].plot(r["t"], np.degrees(r["roll"]), styles[m], label=m)
    for v, c in (("project", "k"), ("paper", "tab:red")):
        s = rc["steer_ramp"][v]
        ax[0].plot(s["x_m"], s["y_m"], c, label=f"rollcage ({v})")
        ax[1].plot(s["t_s"], s["yaw_rate_radps"], c, label=f"rollcage ({v})")
        ax[2].plot(s["t_s"], np.degrees(s["roll_rad"]), c, label=f"rollcage ({v})")
    ax[0].set(xlabel="x (m)", ylabel="y (m)", title="15 m/s, steer rate 0.15 rad/s: path")
    ax[1].set(xlabel="t (s)", ylabel="yaw rate (rad/s)", title="yaw rate")
    ax[2].set(xlabel="t (s)", ylabel="roll (deg, + right side down)", title="roll")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "steer_ramp.png"), dpi=90)
    plt.close(fig)
    # circles: yaw rate and roll vs lateral acceleration
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for m in ("KS", "ST", "MB"):
        xs, ys, rolls = [], [], []
        for v0, d in CIRCLES:
            r = ref[circle_name(v0, d)][m]
            k = r["t"] >= CIRCLE_DURATION - 2
            xs.append(v0 * v0 * d / 2.579 / G)
            ys.append(np.mean(r["yaw_rate"][k]) / (v0 * math.tan(d) / 2.579))
            rolls.append(np.degrees(np.mean(r["roll"][k])) if r["roll"] is not None else np.nan)
        ax[0].plot(xs, ys, "o", label=m, mfc="none")
        if m == "MB":
            ax[1].plot(xs, rolls, "o", label=m, mfc="none")
    for v, c in (("project", "k"), ("paper", "tab:red")):
        xs, ys, rolls = [], [], []
        for v0, d in CIRCLES:
            s = rc[circle_name(v0, d)][v]
            k = s["t_s"] >= CIRCLE_DURATION - 2
            xs.append(v0 * v0 * d / 2.579 / G)
            ys.append(np.mean(s["yaw_rate_radps"][k]) / (v0 * math.tan(d) / 2.579))
            rolls.append(np.degrees(np.mean(s["roll_rad"][k])))
        ax[0].plot(xs, ys, "x", color=c, label=f"rollcage ({v})")
        ax[1].plot(xs, rolls, "x", color=c, label=f"rollcage ({v})")
    ax[0].set(xlabel="nominal a_y = v^2 delta / L (g)", ylabel="yaw rate / kinematic v tan(delta) / L", title="steady circles: yaw-rate gain")
    ax[1].set(xlabel="nominal a_y (g)", ylabel="roll (deg)", title="steady circles: roll")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "circles.png"), dpi=90)
    plt.close(fig)
    # braking
    fig, ax = plt.subplots(figsize=(6, 4))
    for m, r in ref["braking"].items():
        ax.plot(r["t"], r["speed"], styles[m], label=m)
    for v, c in (("project", "k"), ("paper", "tab:red")):
        s = rc["braking"][v]
        ax.plot(s["t_s"], s["speed_mps"], c, label=f"rollcage ({v})")
    ax.set(xlabel="t (s)", ylabel="speed (m/s)", title="straight braking at 0.7 g from 15 m/s")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "braking_commonroad.png"), dpi=90)
    plt.close(fig)
    # closed-form series
    def load(name):
        path = os.path.join(cf_series_dir, name + ".csv")
        return read_csv(path) if os.path.exists(path) else None
    fig, ax = plt.subplots(2, 3, figsize=(15, 8))
    for v, c in (("project", "k"), ("paper", "tab:red")):
        s = load(f"bounce.{v}")
        if s is not None:
            ax[0, 0].plot(s["t_s"], s["z_m"] * 100, c, label=f"rollcage ({v})")
        s = load(f"jump.{v}")
        if s is not None:
            k = (s["x_m"] > -5) & (s["x_m"] < 35)
            ax[0, 1].plot(s["x_m"][k], s["z_m"][k], c, label=f"rollcage ({v})")
        s = load(f"coast.{v}")
        if s is not None:
            ax[0, 2].plot(s["t_s"], s["speed_mps"], c, label=f"rollcage ({v})")
        s = load(f"top_speed.{v}")
        if s is not None:
            ax[1, 2].plot(s["t_s"], s["speed_mps"], c, label=f"rollcage ({v})")
        for surf, mk in (("asphalt", "-"), ("wet_asphalt", "--"), ("snow", ":")):
            s = load(f"skidpad.{surf}.{v}")
            if s is not None:
                ax[1, 0].plot(s["speed_mps"], s["ay_mps2"], mk, color=c, lw=0.8, label=f"{surf} ({v})")
                ax[1, 1].plot(s["t_s"], s["radius_m"], mk, color=c, lw=0.8, label=f"{surf} ({v})")
    t = np.linspace(0, 4, 400)
    zeta, f = 0.35, 1.4
    wd = 2 * math.pi * f * math.sqrt(1 - zeta**2)
    ax[0, 0].plot(t, -5 * np.exp(-zeta * 2 * math.pi * f * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t)), "c--", label="1-DOF closed form")
    ax[0, 0].set(xlabel="t (s)", ylabel="heave (cm)", title="bounce after a 5 cm push (sedan)")
    ax[0, 1].set(xlabel="x (m)", ylabel="CoM z (m)", title="ramp jump 10 m x 1.5 m at 20 m/s")
    ax[0, 2].set(xlabel="t (s)", ylabel="speed (m/s)", title="coast-down 30 -> 20 m/s")
    for surf, mu in (("asphalt", 0.9), ("wet_asphalt", 0.6), ("snow", 0.2)):
        ax[1, 0].axhline(mu * 9.80665, color="c", lw=0.6)
    ax[1, 0].set(xlabel="speed (m/s)", ylabel="v * yaw rate (m/s^2)", title="skidpad 45.72 m (lines: mu g)")
    ax[1, 1].axhline(45.72, color="c", lw=0.6)
    ax[1, 1].set(xlabel="t (s)", ylabel="distance from centre (m)", title="skidpad: radius held, then lost")
    ax[1, 2].set(xlabel="t (s)", ylabel="speed (m/s)", title="top speed (spec-sheet car)")
    for a in ax.flat:
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "closed_forms.png"), dpi=90)
    plt.close(fig)


def braking_plot(cf, outdir):
    rows = [c for c in cf if c["group"] == "braking"]
    names = sorted({c["id"].split(".")[1] for c in rows}, key=lambda n: [c["id"] for c in rows].index(f"braking.{n}.distance"))
    fig, ax = plt.subplots(figsize=(7, 4))
    xs = np.arange(len(names))
    get = lambda n, v, k: next(c[k] for c in rows if c["id"] == f"braking.{n}.distance" and c["variant"] == v)
    ax.bar(xs - 0.27, [get(n, "project", "reference") for n in names], 0.27, label="v^2 / (2 mu g)")
    ax.bar(xs, [get(n, "project", "value") for n in names], 0.27, label="rollcage (project)")
    ax.bar(xs + 0.27, [get(n, "paper", "value") for n in names], 0.27, label="rollcage (paper)")
    ax.set_xticks(xs, names)
    ax.set(ylabel="stopping distance from 100 km/h (m)", title="braking on Wong's surfaces")
    ax.legend()
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "braking_surfaces.png"), dpi=90)
    plt.close(fig)


# ---------------------------------------------------------------- the document
SECTIONS = {
    "statics": ("Static wheel loads and sag",
        "Lever rule on level ground: front axle load `W l_r / L`, rear `W l_f / L`, split evenly left/right; "
        "sag = corner load / Ks (Hooke). Source: T. D. Gillespie, *Fundamentals of Vehicle Dynamics* (SAE, 1992), ch. 2, static axle loads. "
        "Sedan preset (60/40), settled 10 s."),
    "bounce": ("Bounce frequency and damping ratio",
        "One-degree-of-freedom heave: damped frequency `f_d = f sqrt(1 - zeta^2)`, damping ratio from the half-period logarithmic decrement "
        "`delta = pi zeta / sqrt(1 - zeta^2)`. Source: S. S. Rao, *Mechanical Vibrations* (5th ed., 2011), sec. 2.6 (free vibration with viscous damping, logarithmic decrement). "
        "Sedan tuned to 1.4 Hz, zeta 0.35; pushed down 5 cm, stepped at 1/2000 s."),
    "jump": ("Drop and ramp jump",
        "Free fall `t = sqrt(2 h / g)`; projectile from the lip: speed `v_lip = sqrt(v0^2 - 2 g h)` (energy, coasting without drag), "
        "launch angle `theta = atan(h / l)`, airtime `t = (v_z + sqrt(v_z^2 + 2 g H)) / g` for a fall H from the lip's CoM height to droop height, "
        "range `v_x t`, apex `v_z^2 / (2 g)`. Source: D. Halliday, R. Resnick, J. Walker, *Fundamentals of Physics* (10th ed.), ch. 4 (projectile motion) and ch. 8 (energy). "
        "Sedan without drag, 10 m x 1.5 m ramp (`scenes::ramp_jump`) at 20 m/s."),
    "braking": ("Straight braking on five surfaces",
        "`d = v0^2 / (2 mu g)` from 100 km/h with drag and rolling resistance off. Friction: peak coefficients of J. Y. Wong, *Theory of Ground Vehicles* "
        "(3rd ed., 2001), Table 1.3 (dry asphalt 0.8-0.9, wet 0.5-0.7, gravel 0.6, hard-packed snow 0.2, ice 0.1), the core's `Surface` constants. "
        "Peak (not sliding) values are the right reference because R5's friction circle is an ideal anti-lock brake."),
    "turning": ("Low-speed turning radius",
        "Ackermann geometry: the rear axle's path radius `R = L / tan(delta)` (delta of the virtual centre wheel). Source: Gillespie, ch. 6, low-speed turning, eq. (6-1) (small-angle form L / delta). "
        "Sedan at 1.5 m/s."),
    "skidpad": ("Steady-state skidpad, 45.72 m (150 ft)",
        "Constant-radius method of ISO 4138: the speed rises by 0.2 m/s^2 from half the limit speed; the steady lateral acceleration a car can hold on a flat circle "
        "is bounded by `a_y <= mu g` (Gillespie, ch. 6, cornering at the friction limit; Wong, sec. 1.4). Measured as `v * yaw rate`, 0.5 s average, while the car "
        "has stayed within 2 % of the radius since the end of the 10 s turn-in. Beyond it the car must leave the circle. "
        "The driver is pure pursuit 8 m ahead plus an integral of the radial error (see `closed_form::circle_controls`)."),
    "coast": ("Coast-down 30 -> 20 m/s",
        "Road load `m dv/dt = -(Kr v^2 + c_rr m g)` (Gillespie, ch. 4, rolling resistance and aerodynamic drag; coast-down per SAE J2263) integrates to "
        "`t = m / sqrt(Kr R) [atan(v0 sqrt(Kr/R)) - atan(v1 sqrt(Kr/R))]` and `x = m / (2 Kr) ln((Kr v0^2 + R) / (Kr v1^2 + R))`, R = c_rr m g. Sedan preset."),
    "top_speed": ("Top speed",
        "The paper's propulsion is a constant force `mu E` (eq. (7)), so `m dv/dt = mu E - c_rr m g - Kr v^2` has the asymptote "
        "`v_top = sqrt((mu E - c_rr m g) / Kr)`. The car is `VehicleParams::from_spec(VehicleSpec::default())` (210 km/h), full throttle for 150 s."),
    "slopes": ("Standing on and climbing slopes",
        "A braked car (all four wheels) stands, and an all-wheel-drive car with enough force climbs, while `tan(theta) <= mu` (Wong, sec. 3.1, "
        "tractive effort limited by `mu W cos(theta)` against the grade resistance `W sin(theta)`). Gravel (mu 0.6, 30.96 deg); the steepest angle found by bisection over "
        "[15.5, 43.3] deg (a value at either end means at or beyond it). Climbing car: AWD, E = 2 m g, no rolling resistance or drag."),
    "commonroad_ramp": ("CommonRoad: the documented steering ramp",
        "The CommonRoad example test (`scripts/test_vehicle.py`, `cornering_left(0.15, 0)`, Althoff and Wuersching, *CommonRoad: Vehicle Models*, 2020, sec. 11): "
        "15 m/s, front wheel angle rising at 0.15 rad/s from 0, no acceleration, 1 s. KS, ST and MB with `parameters_vehicle2` (BMW 320i). "
        "By 1 s the kinematic demand `v^2 delta / L` is 1.33 g, beyond the tyres' peak friction 1.05: KS (no tyres) and ST (linear tyres without a limit) "
        "keep turning harder, MB and rollcage saturate. KS and ST are therefore compared at 0.5 s, inside their range of validity, and MB at 1 s."),
    "commonroad_circle": ("CommonRoad: steady-state circles",
        "Fixed front wheel angle from the start, speed held (ST, KS: a = 0 holds it exactly; MB and rollcage: proportional speed control), mean of the last 2 s of 15 s."),
    "commonroad_braking": ("CommonRoad: straight braking",
        "The example's braking: 0.7 g from 15 m/s for 2 s (standstill at 2.18 s). rollcage: full pedal with `brake_force = 0.7 m g`, front share T_sb = 0.66."),
}


def fmt(x):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    a = abs(x)
    if a == 0:
        return "0"
    if a >= 1000:
        return f"{x:.0f}"
    if a >= 100:
        return f"{x:.1f}"
    if a >= 10:
        return f"{x:.2f}"
    if a >= 0.01:
        return f"{x:.3f}"
    return f"{x:.2e}"


def err_text(ref, v):
    if v is None or not math.isfinite(v):
        return "-"
    if ref != 0:
        return f"{100 * (v - ref) / abs(ref):+.1f} %"
    return f"{fmt(v - ref)}"


def status(ok, known):
    if ok:
        return "pass"
    return "departs (known)" if known else "**FAIL**"


def write_doc(cf, cr_checks, mapping, timings, outpath):
    by_id = {}
    for c in cf:
        by_id.setdefault(c["id"], {})[c["variant"]] = c
    rows = []
    for cid, d in by_id.items():
        p, q = d["project"], d.get("paper", {})
        rows.append({
            "group": p["group"], "quantity": p["quantity"], "unit": p["unit"], "reference": p["reference"],
            "project": p["value"], "paper": q.get("value"), "tolerance": p["tolerance"], "why": p["why"],
            "pass_project": p["pass"], "pass_paper": q.get("pass"), "known": None,
        })
    for c in cr_checks.rows:
        rows.append({
            "group": c["group"], "quantity": c["quantity"], "unit": c["unit"], "reference": c["reference"],
            "project": c["project"]["value"], "paper": c["paper"]["value"], "tolerance": c["tolerance"], "why": c["why"],
            "pass_project": c["project"]["pass"], "pass_paper": c["paper"]["pass"], "known": c["known"],
        })
    n_pass = sum(r["pass_project"] for r in rows)
    n_known = sum((not r["pass_project"]) and bool(r["known"]) for r in rows)
    n_fail = len(rows) - n_pass - n_known
    n_paper = sum(bool(r["pass_paper"]) for r in rows)
    L = []
    L.append("# Validation\n")
    L.append("Generated by `make validate` (`validation/validate.py` over `crates/rollcage-validate`); do not edit by hand. "
             "Each row compares rollcage with a reference: a closed form of textbook physics, or a CommonRoad vehicle model "
             "(`commonroad-vehicle-models` 3.0.2, BMW 320i parameter set). Every run uses a 1/240 s step. "
             "\"rollcage\" is the project's readings (`ModelReadings::default()`), \"paper\" the literal ones (`ModelReadings::paper()`), "
             "run through the same checks; only the project's readings must pass. "
             "\"departs (known)\" marks a documented simplification of the model (see *Where rollcage departs*), not counted as a failure.\n")
    L.append(f"**Summary:** {len(rows)} checks; project readings: {n_pass} pass, {n_known} depart for a documented reason, {n_fail} fail. "
             f"Paper readings: {n_paper} of {len(rows)} pass.\n")
    L.append("The quick subset (the closed-form checks, Rust only, a few seconds) runs in `make test` as `make validate-quick` and as the "
             "test `crates/rollcage-validate/tests/closed_forms.rs`; the CommonRoad part needs the Python environment and runs only in `make validate`.\n")
    groups = []
    for r in rows:
        if r["group"] not in groups:
            groups.append(r["group"])
    for g in groups:
        title, text = SECTIONS.get(g, (g, ""))
        L.append(f"## {title}\n")
        L.append(text + "\n")
        L.append("| quantity | reference | rollcage | error | paper | error | tolerance | rollcage | paper |")
        L.append("|---|---|---|---|---|---|---|---|---|")
        whys = []
        for r in rows:
            if r["group"] != g:
                continue
            L.append(f"| {r['quantity']} ({r['unit']}) | {fmt(r['reference'])} | {fmt(r['project'])} | {err_text(r['reference'], r['project'])} | "
                     f"{fmt(r['paper'])} | {err_text(r['reference'], r['paper'])} | {r['tolerance']} | {status(r['pass_project'], r['known'])} | "
                     f"{'pass' if r['pass_paper'] else 'fail'} |")
            if r["why"] not in whys:
                whys.append(r["why"])
            if r["known"] and not r["pass_project"] and r["known"] not in whys:
                whys.append("Known departure: " + r["known"])
        L.append("")
        L.append("Tolerances: " + " ".join(w if w.endswith(".") else w + "." for w in whys) + "\n")
        if g == "braking":
            L.append("![braking](validation/braking_surfaces.png)\n")
        if g == "slopes":
            L.append("![closed forms](validation/closed_forms.png)\n")
        if g == "commonroad_ramp":
            L.append("![steer ramp](validation/steer_ramp.png)\n")
        if g == "commonroad_circle":
            L.append("![circles](validation/circles.png)\n")
        if g == "commonroad_braking":
            L.append("![braking CommonRoad](validation/braking_commonroad.png)\n")
    L.append("## Configuring rollcage from the CommonRoad parameters\n")
    L.append("`rollcage_validate::commonroad::map_parameters` reads `parameters_vehicle2()` as the package gives it:\n")
    L.append("| rollcage | from CommonRoad | value |")
    L.append("|---|---|---|")
    m = mapping
    L.append(f"| `mass` | m (total) | {fmt(m['mass_kg'])} kg |")
    L.append(f"| wheel mounts x | a (CoM to front axle), b (to rear axle) | +{fmt(m['com_behind_front_axle_m'])} / -{fmt(m['wheelbase_m'] - m['com_behind_front_axle_m'])} m |")
    L.append(f"| wheel mounts y | T_f, T_r | {fmt(m['front_track_m'])} / {fmt(m['rear_track_m'])} m |")
    L.append(f"| CoM height | h_cg | at static ride height |")
    L.append(f"| `inertia_b` | diag(I_Phi_s, I_y_s, I_z) (sprung mass; ST uses I_z as the whole car's) | {', '.join(fmt(x) for x in m['inertia_diag_kgm2'])} kg m^2 |")
    L.append(f"| `wheel_radius` | R_w | {fmt(m['wheel_radius_m'])} m |")
    L.append(f"| `suspension_frequency_hz` | sqrt(K_sf / m_corner) / 2 pi front, K_sr rear, averaged | {fmt(m['suspension_frequency_hz'])} Hz (front {fmt(m['frequency_front_rear_hz'][0])}, rear {fmt(m['frequency_front_rear_hz'][1])}) |")
    L.append(f"| `suspension_damping_ratio` | K_sdf, K_sdr on the corner masses, averaged | {fmt(m['suspension_damping_ratio'])} (front {fmt(m['damping_front_rear'][0])}, rear {fmt(m['damping_front_rear'][1])}) |")
    L.append(f"| `max_steer_angle` | steering.max | {fmt(m['max_steer_angle_rad'])} rad |")
    L.append(f"| `tyre_grip` on Kf = 1 | tire.p_dy1 (the ST model's mu) | {fmt(m['tyre_grip'])} |")
    L.append(f"| `cornering_constant` Ka | C_S g / v_ref^2, C_S = -p_ky1 / p_dy1, v_ref = {fmt(m['v_ref_mps'])} m/s | {fmt(m['cornering_constant_per_m'])} 1/m |")
    L.append(f"| `brake_front_share` | T_sb | {fmt(m['brake_front_share'])} |")
    L.append("| `drag_constant`, `rolling_resistance` | (none in KS/ST/MB) | 0 |")
    L.append("| `drive` | rear (BMW 320i; MB's T_se = 0) | rear |\n")
    L.append("Ka: eq. (5) gives each tyre the cornering stiffness `Ka mu (F_z / g) v^2` (N/rad); the ST model's axle has `mu C_S F_z`. "
             f"They are equal at one speed: `Ka = C_S g / v_ref^2`; per unit load both are {fmt(m['st_stiffness_per_load_per_rad'])} 1/rad at {fmt(m['v_ref_mps'])} m/s, "
             "and rollcage's grows as `(v / v_ref)^2` (below the 5 m/s cornering floor it stays at its 5 m/s value).\n")
    L.append("## Where rollcage departs, and why\n")
    L.append("- **The v^2 cornering law (eq. (5)).** Cornering stiffness grows with the square of speed, so in a steady turn every tyre runs at the slip "
             "angle `1 / (Ka mu R)` whatever the speed, and because the force is proportional to each wheel's load (R4) front and rear slip alike: "
             "rollcage is exactly neutral-steer at every speed. The ST model with the BMW set (C_Sf = C_Sr) is neutral too, so yaw rates agree; "
             "body slip angles agree only near v_ref (15 m/s). A real car's stiffness is roughly constant with speed and it understeers; MB shows that once its tyres leave their linear range.\n"
             "- **Stiffness scales with Kf.** Eq. (5) multiplies the stiffness by the surface's friction, so on snow (Kf 0.2) the tyres need five times the slip "
             "of asphalt for the same force (0.27 rad on the skidpad). The yaw mode becomes slow and lightly damped; the skidpad driver needs an integral "
             "term to hold the radius there. The scenario crate's `steady_state_circle` driver (pure pursuit from the heading, no integral) runs 4-8 % wide on snow for this reason.\n"
             "- **No tyre relaxation, no load sensitivity, no combined-slip shape.** Forces follow slip instantly and linearly in load up to the friction "
             "circle (R5), where they saturate flat. MB's Pacejka tyres lose stiffness under load and fall off past the peak.\n"
             "- **Roll from springs only.** No anti-roll bars or auxiliary roll stiffness; the lateral forces act at the contact points (R8), so the roll "
             "moment is `m a_y h`. MB's negative auxiliary torsion stiffness makes it roll more.\n"
             "- **One rigid body.** No unsprung masses, tyre vertical springs or wheel spin dynamics: brake and drive forces appear at once (R5's hold), "
             "where MB builds them through wheel slip.\n"
             "- **Jumps.** The CoM's arc is exactly ballistic once the last wheel leaves; the point-launch reference misses the lip's pitch-down (the rear wheels keep pushing for 0.09 s while the front hangs free).\n")
    L.append("## What each paper reading changes\n")
    L.append("The paper column runs `ModelReadings::paper()`: R1 three-contact plane, R2 body-linear damping velocity, R5 without the friction cap "
             "(tyre forces are the bare closed forms, the brake a constant force against the travel), no cornering speed floor.\n"
             "- **R5 (friction limit)** is what most rows show: the paper's brake stops the car in the same 28 m on every surface (its force is "
             "`brake_force`, not `mu m g`), the skidpad's lateral acceleration exceeds `mu g` (eq. (5) grows without bound), the brake holds on no "
             "slope steeper than its chatter allows and the AWD car climbs beyond `atan(mu)`.\n"
             "- **Cornering floor 0**: the slip needed at walking pace grows as `1 / v^2`, so the low-speed turning radius drifts from the geometry.\n"
             "- **R1, R2** change nothing on flat ground in heave (pure heave has no roll or pitch rate for R2 to miss; on a plane R1 is exact); "
             "they show in the jump (the three-contact plane under the ramp's edge) and in roll and pitch transients.\n")
    with open(outpath, "w") as f:
        f.write("\n".join(L))
    return n_fail


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--bin", default=os.path.join(ROOT, "target", "debug", "rollcage-validate"))
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "validation"))
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "validation.md"))
    args = ap.parse_args()
    t0 = time.time()
    os.makedirs(args.out, exist_ok=True)
    p = parameters_vehicle2()
    vehicle = to_plain(p)
    inp = os.path.join(args.out, "commonroad_input.json")
    with open(inp, "w") as f:
        json.dump({"v_ref": V_REF, "vehicle": vehicle, "manoeuvres": manoeuvres()}, f, indent=1)
    proc = subprocess.run([args.bin, "--out", args.out, "--commonroad", inp], capture_output=True, text=True)
    sys.stdout.write(proc.stdout)
    sys.stderr.write(proc.stderr)
    if proc.returncode not in (0, 1):
        sys.exit(proc.returncode)
    t_rust = time.time() - t0
    with open(os.path.join(args.out, "closed_form.json")) as f:
        cf = json.load(f)["checks"]
    with open(os.path.join(args.out, "commonroad", "mapping.json")) as f:
        mapping = json.load(f)
    rc = {}
    for m in manoeuvres():
        rc[m["name"]] = {v: read_csv(os.path.join(args.out, "commonroad", f"{m['name']}.{v}.csv")) for v in ("project", "paper")}
    ref = reference_runs(p)
    t_ref = time.time() - t0 - t_rust
    checks = Checks()
    compare(ref, rc, checks)
    figdir = os.path.join(os.path.dirname(args.doc), "validation")
    plots(ref, rc, os.path.join(args.out, "series"), figdir)
    braking_plot(cf, figdir)
    timings = f"rollcage {t_rust:.0f} s, CommonRoad models {t_ref:.0f} s, on the machine that generated it"
    n_fail = write_doc(cf, checks, mapping, timings, args.doc)
    for c in checks.rows:
        p_ = c["project"]
        mark = "yes" if p_["pass"] else ("known" if c["known"] else "NO")
        print(f"{c['id']:<40} ref {fmt(c['reference']):>10} rollcage {fmt(p_['value']):>10} paper {fmt(c['paper']['value']):>10} {c['tolerance']:>12} {mark}")
    print(f"validate: {n_fail} failed; wrote {os.path.relpath(args.doc, ROOT)} in {time.time() - t0:.0f} s")
    sys.exit(1 if n_fail else 0)


if __name__ == "__main__":
    main()

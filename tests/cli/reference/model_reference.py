#!/usr/bin/env python3
"""An independent, deliberately plain implementation of docs/model.md in pure Python.

Written from the spec, not from the C++: explicit rotation matrices R3 R1 R3 for
the orbit, acos angles in degrees for the tracker tests, and Python's own random
module for the retarget draws. It checks stplace end to end:

  * deterministic cases (no retargeting): every T_rel within 0.002;
  * Monte Carlo cases: every T_rel within 4 combined standard errors.

Usage: model_reference.py STPLACE_BINARY   (exit status 0 when everything agrees)
"""
import json
import math
import random
import subprocess
import sys
import tempfile

R_E = 6378.137e3
MU = 398600.4418e9
J2 = 1.08262668e-3
YEAR = 365.2422


def days_since_j2000(y, mo, d, h=0, mi=0, s=0.0):
    # Fliegel-Van Flandern Julian day number, then the fraction of the day.
    a = (14 - mo) // 12
    yy = y + 4800 - a
    mm = mo + 12 * a - 3
    jdn = d + (153 * mm + 2) // 5 + 365 * yy + yy // 4 - yy // 100 + yy // 400 - 32045
    return jdn - 0.5 + (h * 3600 + mi * 60 + s) / 86400.0 - 2451545.0


def sun_almanac(n):
    L = 280.460 + 0.9856474 * n
    g = math.radians(357.528 + 0.9856003 * n)
    lam = math.radians(L + 1.915 * math.sin(g) + 0.020 * math.sin(2 * g))
    eps = math.radians(23.439 - 4e-7 * n)
    return [math.cos(lam), math.cos(eps) * math.sin(lam), math.sin(eps) * math.sin(lam)]


def sun_paper(n, year):
    a = 2 * math.pi * (n - days_since_j2000(year, 3, 21)) / 365.0
    dl = math.radians(23.5)
    return [math.cos(a), math.sin(a) * math.cos(dl), math.sin(a) * math.sin(dl)]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def unit(a):
    n = math.sqrt(dot(a, a))
    return [x / n for x in a]


def matmul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def matvec(A, v):
    return [dot(row, v) for row in A]


def transpose(A):
    return [[A[j][i] for j in range(3)] for i in range(3)]


def R1(x):
    c, s = math.cos(x), math.sin(x)
    return [[1, 0, 0], [0, c, s], [0, -s, c]]


def R3(x):
    c, s = math.cos(x), math.sin(x)
    return [[c, s, 0], [-s, c, 0], [0, 0, 1]]


def angle_deg(a, b):
    return math.degrees(math.acos(max(-1.0, min(1.0, dot(unit(a), unit(b))))))


def kepler(M, e):
    E = M if e < 0.8 else math.pi
    for _ in range(100):
        dE = (E - e * math.sin(E) - M) / (1 - e * math.cos(E))
        E -= dE
        if abs(dE) < 1e-14:
            break
    return E


class Reference:
    def __init__(self, p):
        self.p = p
        o = p["orbit"]
        hp = o["perigee_altitude_km"] * 1e3
        ha = o.get("apogee_altitude_km", o["perigee_altitude_km"]) * 1e3
        rp, ra = R_E + hp, R_E + ha
        self.a = (rp + ra) / 2
        self.e = (ra - rp) / (ra + rp)
        m = p.get("models", {})
        preset = p.get("preset", "default")
        self.sun_model = m.get("sun", "paper" if preset == "paper" else "almanac")
        self.j2 = m.get("j2", True)
        self.j2_mm = m.get("j2_mean_motion", preset != "paper") and self.j2
        self.blind_in_eclipse = m.get("sun_blinding_in_eclipse", preset == "paper")
        ep = p.get("epoch", "2026-03-21T00:00:00Z")
        self.year = int(ep[0:4])
        self.n0 = days_since_j2000(int(ep[0:4]), int(ep[5:7]), int(ep[8:10]), int(ep[11:13]),
                                   int(ep[14:16]), float(ep[17:19]))
        n = math.sqrt(MU / self.a ** 3)
        pp = self.a * (1 - self.e ** 2)
        q = J2 * (R_E / pp) ** 2
        if o["inclination_deg"] == "sso":
            self.i = math.acos(-(2 * math.pi / (YEAR * 86400)) / (1.5 * n * q))
        else:
            self.i = math.radians(o["inclination_deg"])
        ci = math.cos(self.i)
        self.dO = -1.5 * n * q * ci if self.j2 else 0.0
        self.dw = 0.75 * n * q * (5 * ci * ci - 1) if self.j2 else 0.0
        self.dM = n * (1 + 0.75 * q * math.sqrt(1 - self.e ** 2) * (3 * ci * ci - 1)) if self.j2_mm else n
        if "ltan_h" in o:
            s = self.sun(self.n0)
            alpha = math.atan2(s[1], s[0])
            self.O0 = alpha + math.radians(15 * (o["ltan_h"] - 12))
        else:
            self.O0 = math.radians(o.get("raan_deg", 0))
        self.w0 = math.radians(o.get("arg_perigee_deg", 0))
        self.M0 = math.radians(o.get("mean_anomaly_deg", 0))
        sim = p.get("simulation", {})
        self.step = sim.get("step_s", 10)
        self.K = int(math.floor(sim.get("duration_s", 86400) / self.step + 1e-9))
        self.R = sim.get("replications", 16)
        self.spread = sim.get("epoch_spread_days", 0)
        att = p.get("attitude", {})
        im = att.get("imaging", {})
        self.imaging = im.get("enabled", True)
        self.hmin = math.radians(im.get("min_sun_elevation_deg", 10))
        self.rho = math.radians(im.get("max_off_nadir_deg", 30))
        self.interval = im.get("retarget_interval_s", 60)
        sp = att.get("sun_pointing", {})
        self.sun_pointing = sp.get("enabled", True)
        self.panel = unit(sp.get("panel_normal_body", [0, 0, -1]))
        self.secondary = unit(sp.get("secondary_body", [1, 0, 0]))
        self.trackers = []
        for t in p["trackers"]:
            if "boresight_body" in t:
                e = unit(t["boresight_body"])
            else:
                az, el = math.radians(t["az_deg"]), math.radians(t["el_deg"])
                e = [math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), -math.sin(el)]
            fov = t.get("fov_deg", 20)
            s = t.get("sun_exclusion_deg", (fov + t.get("sun_margin_deg", 50)) / 2)
            x = t.get("earth_exclusion_deg", (fov + t.get("earth_margin_deg", 20)) / 2)
            self.trackers.append((e, s, x, t.get("atmosphere_km", 0) * 1e3))

    def sun(self, n):
        return sun_almanac(n) if self.sun_model == "almanac" else sun_paper(n, self.year)

    def state(self, t):
        O = self.O0 + self.dO * t
        w = self.w0 + self.dw * t
        M = self.M0 + self.dM * t
        E = kepler(math.fmod(M, 2 * math.pi), self.e)
        nu = 2 * math.atan2(math.sqrt(1 + self.e) * math.sin(E / 2), math.sqrt(1 - self.e) * math.cos(E / 2))
        r = self.a * (1 - self.e * math.cos(E))
        h = math.sqrt(MU * self.a * (1 - self.e ** 2))
        r_pf = [r * math.cos(nu), r * math.sin(nu), 0]
        v_pf = [-MU / h * math.sin(nu), MU / h * (self.e + math.cos(nu)), 0]
        Q = matmul(matmul(transpose(R3(O)), transpose(R1(self.i))), transpose(R3(w)))
        return matvec(Q, r_pf), matvec(Q, v_pf)

    def run(self, rng_seed):
        """Per-tracker lists of per-replication T_rel."""
        results = [[] for _ in self.trackers]
        rng = random.Random(rng_seed)
        for rep in range(self.R):
            t0 = rep * self.spread * 86400.0 / self.R
            sky = [0] * len(self.trackers)
            was_imaging = False
            entry_k = 0
            j = 0
            C_LB = None
            for k in range(self.K):
                t = t0 + k * self.step
                S = self.sun(self.n0 + t / 86400.0)
                r, v = self.state(t)
                rn = math.sqrt(dot(r, r))
                rs = dot(r, S)
                perp = [ri - rs * si for ri, si in zip(r, S)]
                eclipse = rs < 0 and dot(perp, perp) < R_E * R_E
                z = [-x / rn for x in r]
                y = [-x for x in unit(cross(r, v))]
                x = cross(y, z)
                S_L = [dot(x, S), dot(y, S), dot(z, S)]
                if self.imaging and dot(unit(r), S) >= math.sin(self.hmin):
                    draw = False
                    if not was_imaging:
                        entry_k, j, draw = k, 1, True
                    elif self.interval > 0 and (k - entry_k) * self.step >= j * self.interval - 1e-6:
                        draw = True
                        j = int(math.floor(((k - entry_k) * self.step + 1e-6) / self.interval)) + 1
                    if draw:
                        if self.rho == 0:
                            th = ga = 0.0
                        else:
                            while True:
                                th = rng.uniform(-self.rho, self.rho)
                                ga = rng.uniform(-self.rho, self.rho)
                                if math.tan(th) ** 2 + math.tan(ga) ** 2 < math.tan(self.rho) ** 2:
                                    break
                        ct, st, cg, sg = math.cos(th), math.sin(th), math.cos(ga), math.sin(ga)
                        Ry = [[ct, 0, st], [0, 1, 0], [-st, 0, ct]]
                        Rx = [[1, 0, 0], [0, cg, -sg], [0, sg, cg]]
                        C_img = matmul(Ry, Rx)
                    was_imaging = True
                    C = C_img
                else:
                    was_imaging = False
                    if eclipse or not self.sun_pointing:
                        C = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
                    else:
                        xl = [1, 0, 0]
                        if math.sqrt(dot(cross(S_L, xl), cross(S_L, xl))) < 1e-9:
                            xl = [0, 1, 0]
                        def triad(u, w):
                            a1 = unit(u)
                            a2 = unit(cross(a1, w))
                            a3 = unit(cross(a1, cross(a1, w)))
                            return [[a1[i], a2[i], a3[i]] for i in range(3)]
                        C = matmul(triad(S_L, xl), transpose(triad(self.panel, self.secondary)))
                S_B = matvec(transpose(C), S_L)
                N_B = matvec(transpose(C), [0, 0, 1])
                for ti, (e, s, xtra, atm) in enumerate(self.trackers):
                    sun_blind = angle_deg(e, S_B) <= s and (not eclipse or self.blind_in_eclipse)
                    rho_e = math.degrees(math.asin(min(1.0, (R_E + atm) / rn)))
                    earth = angle_deg(e, N_B) < rho_e + xtra
                    if not sun_blind and not earth:
                        sky[ti] += 1
            for ti in range(len(self.trackers)):
                results[ti].append(sky[ti] / self.K)
        return results


def mean_se(values):
    m = sum(values) / len(values)
    if len(values) < 2:
        return m, 0.0
    var = sum((v - m) ** 2 for v in values) / (len(values) - 1)
    return m, math.sqrt(var / len(values))


CASES = [
    # (name, problem, deterministic?)
    ("circular nadir-only polar", {
        "epoch": "2026-09-01T00:00:00Z",
        "orbit": {"perigee_altitude_km": 600, "inclination_deg": 90, "raan_deg": 200},
        "simulation": {"duration_s": 86400, "step_s": 20, "replications": 1},
        "attitude": {"imaging": {"enabled": False}, "sun_pointing": {"enabled": False}},
        "trackers": [{"az_deg": 0, "el_deg": 90}, {"az_deg": -90, "el_deg": 0, "sun_exclusion_deg": 60},
                     {"az_deg": 0, "el_deg": 10}, {"az_deg": 90, "el_deg": -20, "earth_exclusion_deg": 5}]}, True),
    ("SSO sun pointing, imaging without retargeting", {
        "orbit": {"perigee_altitude_km": 500, "inclination_deg": "sso", "ltan_h": 10.5},
        "simulation": {"duration_s": 86400, "step_s": 20, "replications": 1},
        "attitude": {"imaging": {"max_off_nadir_deg": 0}},
        "trackers": [{"az_deg": -90, "el_deg": 20}, {"az_deg": -40, "el_deg": 40},
                     {"az_deg": 150, "el_deg": 30, "sun_exclusion_deg": 25, "earth_exclusion_deg": 10}]}, True),
    ("elliptical, atmosphere, other panel axis", {
        "epoch": "2026-06-21T00:00:00Z",
        "orbit": {"perigee_altitude_km": 300, "apogee_altitude_km": 1500, "inclination_deg": 63.4,
                  "raan_deg": 120, "arg_perigee_deg": 90, "mean_anomaly_deg": 10},
        "simulation": {"duration_s": 86400, "step_s": 20, "replications": 1},
        "attitude": {"imaging": {"max_off_nadir_deg": 0, "min_sun_elevation_deg": 20},
                     "sun_pointing": {"panel_normal_body": [0, 1, 0], "secondary_body": [0, 0, 1]}},
        "trackers": [{"az_deg": 0, "el_deg": 45, "atmosphere_km": 50}, {"az_deg": 120, "el_deg": 10},
                     {"boresight_body": [-1, -1, -1]}]}, True),
    ("paper preset, sun pointing off", {
        "preset": "paper",
        "orbit": {"perigee_altitude_km": 700, "inclination_deg": 98.2, "raan_deg": 30},
        "simulation": {"duration_s": 86400, "step_s": 20, "replications": 1},
        "attitude": {"imaging": {"max_off_nadir_deg": 0}, "sun_pointing": {"enabled": False}},
        "trackers": [{"az_deg": 90, "el_deg": 30, "sun_exclusion_deg": 50}, {"az_deg": -90, "el_deg": 30},
                     {"az_deg": 0, "el_deg": 0}]}, True),
    ("retargeting Monte Carlo, spread over a year", {
        "orbit": {"perigee_altitude_km": 420, "inclination_deg": 51.6},
        "simulation": {"duration_s": 21600, "step_s": 20, "replications": 16, "epoch_spread_days": 365},
        "attitude": {"imaging": {"max_off_nadir_deg": 30, "retarget_interval_s": 60}},
        "trackers": [{"az_deg": 90, "el_deg": 35}, {"az_deg": 180, "el_deg": 20}]}, False),
]


def main():
    binary = sys.argv[1]
    failures = 0
    for name, problem, deterministic in CASES:
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            json.dump(problem, f)
            path = f.name
        out = subprocess.run([binary, "evaluate", "--json", path], capture_output=True, text=True, check=True)
        ours = json.loads(out.stdout)
        ref = Reference(problem).run(rng_seed=12345)
        for ti, t in enumerate(ours["trackers"]):
            m, se = mean_se(ref[ti])
            if deterministic:
                ok = abs(t["t_rel"] - m) <= 0.002
                detail = f"reference {m:.5f}, stplace {t['t_rel']:.5f}"
            else:
                combined = math.hypot(se, t["t_rel_se"] or 0.0)
                ok = abs(t["t_rel"] - m) <= 4 * combined
                detail = f"reference {m:.5f} +- {se:.5f}, stplace {t['t_rel']:.5f} +- {t['t_rel_se']:.5f}"
            print(f"{'ok  ' if ok else 'FAIL'} {name}, {t['name']}: {detail}")
            failures += not ok
    print(f"{sum(len(c[1]['trackers']) for c in CASES) - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

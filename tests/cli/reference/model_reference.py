#!/usr/bin/env python3
"""An independent, deliberately plain implementation of docs/model.md in pure Python.

Written from the spec, not from the C++, section by section:

  * 1-10: explicit rotation matrices R3 R1 R3 for the orbit, acos angles in degrees
    for the tracker tests, Python's own random module for the retarget draws;
  * 11-13: the Moon from ERFA's eraMoon98 and eraPmat06 through ctypes at every step
    (no sampling, no interpolation), the limb point nearest the boresight for the lit
    and the dark limb, the conical shadow's disc overlap;
  * 14: rest-to-rest eigen-axis slews (axis and angle from the relative rotation's
    quaternion, Rodrigues' formula along the bang-coast-bang profile), the inertial
    body rate, the trackers' rate limit and re-acquisition;
  * 15: each delivering set's fused attitude covariance (a 3 x 3 adjugate inverse,
    the symmetric cubic's roots);
  * 16: the structure's clearance from an OFF mesh (the central projection of every
    triangle: inside it, or the spherical arcs of its edges);
  * 17: radiators (Sun-free, the plate-to-sphere view factor), geostationary relay
    antennas (line of sight past the grazing height, the cone, contacts and gaps),
    solar panels.

It checks stplace end to end:

  * deterministic cases (no retargeting): every T_rel, Sun-blinded, Earth-blocked,
    Moon-blinded and rate-limited fraction, and at_least, within 0.002; the outages
    (count, longest, mean) for every m; `accuracy` (met within 0.002, the mean and the
    95th percentile of the worst-direction error within 1e-6 of their value); every
    device measure (fractions and means within 0.002, contacts within 2 %, the longest
    gap within 0.002 of the duration); each tracker's structure clearance margin within
    1e-6 deg (the central projection of every triangle, spherical arcs for its edges);
  * Monte Carlo cases: every T_rel within 4 combined standard errors;
  * `check`: the umbra and penumbra fractions of the first orbit and the Moon's
    illuminated fraction at the epoch;
  * `timeline`: the Moon's direction from the satellite at every step within 0.005 deg
    of the exact one, and its hidden flag.

Usage: model_reference.py STPLACE_BINARY   (exit status 0 when everything agrees)
"""
import ctypes
import ctypes.util
import json
import math
import pathlib
import random
import subprocess
import sys
import tempfile

R_E = 6378.137e3
MU = 398600.4418e9
OMEGA_E = 7.2921150e-5  # rad/s, the Earth's rotation (IERS nominal)
J2 = 1.08262668e-3
YEAR = 365.2422
AU = 149597870.7e3
R_SUN = 696000e3

_erfa = ctypes.CDLL(ctypes.util.find_library("erfa") or "liberfa.so.1")


def moon_mean_of_date(n):
    """The Moon's geocentric position (m), mean equator and equinox of date, at n days
    after J2000 (docs/model.md 11: eraMoon98 in GCRS, rotated by eraPmat06)."""
    pv = (ctypes.c_double * 6)()
    P = (ctypes.c_double * 9)()
    _erfa.eraMoon98(ctypes.c_double(2451545.0), ctypes.c_double(n), pv)
    _erfa.eraPmat06(ctypes.c_double(2451545.0), ctypes.c_double(n), P)
    g = [pv[i] * AU for i in range(3)]
    return [sum(P[3 * i + j] * g[j] for j in range(3)) for i in range(3)]


def sun_distance_au(n, model):
    """docs/model.md 13: the almanac's Sun distance; the paper Sun is 1 au away."""
    if model != "almanac":
        return 1.0
    g = math.radians(357.528 + 0.9856003 * n)
    return 1.00014 - 0.01671 * math.cos(g) - 0.00014 * math.cos(2 * g)


def visible_sun_fraction(r, r_sun):
    """The conical shadow (Montenbruck and Gill 3.4.2): the visible fraction of the disc."""
    d = [s - x for s, x in zip(r_sun, r)]
    a = math.asin(R_SUN / math.sqrt(dot(d, d)))
    b = math.asin(R_E / math.sqrt(dot(r, r)))
    c = math.radians(angle_deg([-x for x in r], d))
    if c >= a + b:
        return 1.0
    if c <= b - a:
        return 0.0
    if c <= a - b:
        return 1 - b * b / (a * a)
    x = (c * c + a * a - b * b) / (2 * c)
    y = math.sqrt(max(0.0, a * a - x * x))
    A = a * a * math.acos(x / a) + b * b * math.acos((c - x) / b) - c * y
    return 1 - A / (math.pi * a * a)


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


def axis_angle(R):
    """The unit axis and angle in [0, pi] of the rotation matrix R (via its quaternion)."""
    tr = R[0][0] + R[1][1] + R[2][2]
    cands = [tr, R[0][0], R[1][1], R[2][2]]
    i = cands.index(max(cands))
    if i == 0:
        w = math.sqrt(1 + tr) / 2
        q = [w, (R[2][1] - R[1][2]) / (4 * w), (R[0][2] - R[2][0]) / (4 * w), (R[1][0] - R[0][1]) / (4 * w)]
    else:
        a, b, c = i - 1, i % 3, (i + 1) % 3
        x = math.sqrt(1 + 2 * R[a][a] - tr) / 2
        q = [0.0] * 4
        q[1 + a] = x
        q[1 + b] = (R[b][a] + R[a][b]) / (4 * x)
        q[1 + c] = (R[c][a] + R[a][c]) / (4 * x)
        q[0] = (R[c][b] - R[b][c]) / (4 * x)
    if q[0] < 0:
        q = [-x for x in q]
    vn = math.sqrt(q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
    if vn < 1e-15:
        return [1.0, 0.0, 0.0], 0.0
    return [x / vn for x in q[1:]], 2 * math.atan2(vn, q[0])


def rotation(axis, theta):
    """Rodrigues: the active rotation by theta about the unit axis."""
    c, s_ = math.cos(theta), math.sin(theta)
    x, y, z = axis
    K = [[0, -z, y], [z, 0, -x], [-y, x, 0]]
    K2 = matmul(K, K)
    return [[(1 if i == j else 0) + s_ * K[i][j] + (1 - c) * K2[i][j] for j in range(3)] for i in range(3)]


def read_off(path, unit_m):
    """An OFF mesh's triangles (polygons fan-triangulated), metres."""
    words = []
    with open(path) as f:
        for line in f:
            words += line.split("#")[0].split()
    assert words[0] == "OFF"
    nv, nf = int(words[1]), int(words[2])
    at = 4
    vertices = []
    for _ in range(nv):
        vertices.append([float(w) * unit_m for w in words[at:at + 3]])
        at += 3
    triangles = []
    for _ in range(nf):
        n = int(words[at])
        idx = [int(w) for w in words[at + 1:at + 1 + n]]
        at += 1 + n
        for i in range(1, n - 1):
            triangles.append((vertices[idx[0]], vertices[idx[i]], vertices[idx[i + 1]]))
    return triangles


def point_segment_distance(p, a, b):
    ab = [y - x for x, y in zip(a, b)]
    u = max(0.0, min(1.0, dot([y - x for x, y in zip(a, p)], ab) / dot(ab, ab))) if dot(ab, ab) > 0 else 0.0
    q = [x + u * y for x, y in zip(a, ab)]
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(p, q)))


def point_triangle_distance(p, tri):
    a, b, c = tri
    n = cross([y - x for x, y in zip(a, b)], [y - x for x, y in zip(a, c)])
    nn = math.sqrt(dot(n, n))
    edges = min(point_segment_distance(p, a, b), point_segment_distance(p, b, c), point_segment_distance(p, c, a))
    if nn == 0:
        return edges
    n = [x / nn for x in n]
    h = dot([y - x for x, y in zip(a, p)], n)
    q = [x - h * y for x, y in zip(p, n)]  # p projected on the plane
    inside = all(dot(cross([y - x for x, y in zip(u, v)], [y - x for x, y in zip(u, q)]), n) >= 0
                 for u, v in ((a, b), (b, c), (c, a)))
    return abs(h) if inside else edges


def arc_distance_deg(e, a, b):
    """The angle from unit e to the great-circle arc from unit a to unit b (< 180 deg)."""
    n = cross(a, b)
    if math.sqrt(dot(n, n)) < 1e-15:
        return min(angle_deg(e, a), angle_deg(e, b))
    n = unit(n)
    ep = [x - dot(e, n) * y for x, y in zip(e, n)]
    if math.sqrt(dot(ep, ep)) > 1e-15 and dot(cross(a, ep), n) >= 0 and dot(cross(ep, b), n) >= 0:
        return math.degrees(math.asin(min(1.0, abs(dot(e, n)))))
    return min(angle_deg(e, a), angle_deg(e, b))


def structure_distance_deg(e, p, triangles):
    """docs/model.md 16: the least angle from the boresight e to the triangles' central
    projections on the unit sphere around p (180 deg when none is left), triangles within
    0.01 m of p left out."""
    best = 180.0
    for tri in triangles:
        if point_triangle_distance(p, tri) < 0.01:
            continue
        a, b, c = (unit([x - y for x, y in zip(v, p)]) for v in tri)
        orientation = dot(a, cross(b, c))
        if orientation != 0:
            sgn = 1 if orientation > 0 else -1
            if all(sgn * dot(e, cross(u, v)) >= 0 for u, v in ((a, b), (b, c), (c, a))):
                return 0.0  # the boresight's ray meets the triangle
        best = min(best, arc_distance_deg(e, a, b), arc_distance_deg(e, b, c), arc_distance_deg(e, c, a))
    return best


def inverse3(A):
    """The inverse of a 3 x 3 matrix by its adjugate."""
    (a, b, c), (d, e, f), (g, h, i) = A
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    adj = [[e * i - f * h, c * h - b * i, b * f - c * e],
           [f * g - d * i, a * i - c * g, c * d - a * f],
           [d * h - e * g, b * g - a * h, a * e - b * d]]
    return [[x / det for x in row] for row in adj]


def symmetric_eigenvalues3(A):
    """The eigenvalues of a symmetric 3 x 3 matrix (the trigonometric solution of the
    characteristic cubic)."""
    p1 = A[0][1] ** 2 + A[0][2] ** 2 + A[1][2] ** 2
    q = (A[0][0] + A[1][1] + A[2][2]) / 3
    if p1 == 0:
        return [A[0][0], A[1][1], A[2][2]]
    p2 = sum((A[i][i] - q) ** 2 for i in range(3)) + 2 * p1
    p = math.sqrt(p2 / 6)
    B = [[(A[i][j] - (q if i == j else 0)) / p for j in range(3)] for i in range(3)]
    detB = (B[0][0] * (B[1][1] * B[2][2] - B[1][2] * B[2][1]) - B[0][1] * (B[1][0] * B[2][2] - B[1][2] * B[2][0])
            + B[0][2] * (B[1][0] * B[2][1] - B[1][1] * B[2][0]))
    phi = math.acos(max(-1.0, min(1.0, detB / 2))) / 3
    e1 = q + 2 * p * math.cos(phi)
    e3 = q + 2 * p * math.cos(phi + 2 * math.pi / 3)
    return [e1, 3 * q - e1 - e3, e3]


def angle_deg(a, b):
    return math.degrees(math.acos(max(-1.0, min(1.0, dot(unit(a), unit(b))))))


def body_direction(spec, key):
    """A unit vector in body axes from spec[key] or from az_deg/el_deg (docs/model.md 5)."""
    if key in spec:
        return unit(spec[key])
    az, el = math.radians(spec["az_deg"]), math.radians(spec["el_deg"])
    return [math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), -math.sin(el)]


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
        # Section 19: yaw steering turns imaging, eclipse and nadir about nadir onto the
        # ground track over the Earth turning at OMEGA_E about z_I.
        self.yaw = att.get("yaw_steering", False)
        im = att.get("imaging", {})
        self.imaging = im.get("enabled", True)
        self.hmin = math.radians(im.get("min_sun_elevation_deg", 10))
        self.rho = math.radians(im.get("max_off_nadir_deg", 30))
        self.interval = im.get("retarget_interval_s", 60)
        slew = att.get("slew")
        self.slew = (math.radians(slew["max_rate_deg_s"]), math.radians(slew["max_accel_deg_s2"])) if slew else None
        sp = att.get("sun_pointing", {})
        self.sun_pointing = sp.get("enabled", True)
        self.panel = unit(sp.get("panel_normal_body", [0, 0, -1]))
        self.secondary = unit(sp.get("secondary_body", [1, 0, 0]))
        self.trackers = []
        for t in p["trackers"]:
            e = body_direction(t, "boresight_body")
            fov = t.get("fov_deg", 20)
            s = t.get("sun_exclusion_deg", (fov + t.get("sun_margin_deg", 50)) / 2)
            x = t.get("earth_exclusion_deg", (fov + t.get("earth_margin_deg", 20)) / 2)
            self.trackers.append({"e": e, "sun": s, "lit": x, "dark": t.get("earth_dark_exclusion_deg", x),
                                  "atm": t.get("atmosphere_km", 0) * 1e3, "moon": t.get("moon_exclusion_deg"),
                                  "moon_min": t.get("moon_min_illumination", 0.0),
                                  "max_rate": math.radians(t["max_rate_deg_s"]) if "max_rate_deg_s" in t else None,
                                  # c = ceil(T_a / step) (docs/model.md 14)
                                  "reacq_steps": math.ceil(t["reacquisition_s"] / self.step - 1e-9)
                                  if t.get("reacquisition_s", 0) > 0 else 0,
                                  "noise": (t["noise_cross_arcsec"], t["noise_roll_arcsec"])
                                  if "noise_cross_arcsec" in t else None})
        self.devices = []
        for d in p.get("devices", []):
            self.devices.append({"name": d["name"], "type": d["type"], "d": body_direction(d, "normal_body"),
                                 "margin": d.get("sun_margin_deg", 0.0),
                                 "relays": [math.radians(x) for x in d.get("relay_longitudes_deg", [])],
                                 "cone": d.get("cone_half_angle_deg"), "graze": d.get("graze_km", 100.0) * 1e3})
        # Section 16: each tracker's clearance margin from the mesh (degrees; None without one).
        self.structure_margin = [None] * len(self.trackers)
        sc = p.get("spacecraft", {})
        if "mesh" in sc:
            unit_m = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254}[sc.get("mesh_unit", "m")]
            triangles = read_off(sc["mesh"], unit_m)
            for ti, t in enumerate(p["trackers"]):
                fov = t.get("fov_deg", 20)
                clearance = t.get("structure_clearance_deg", fov / 2)
                distance = structure_distance_deg(self.trackers[ti]["e"], t["position_m"], triangles)
                self.structure_margin[ti] = distance - clearance
        acc = p.get("accuracy")
        self.accuracy = None
        if acc is not None:
            self.accuracy = (acc["requirement_arcsec"], acc.get("sigma_multiple", 3.0))
        self.conical = m.get("eclipse", "cylindrical") == "conical"
        self.with_moon = any(t["moon"] is not None for t in self.trackers)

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

    def period_s(self):
        return 2 * math.pi / math.sqrt(MU / self.a ** 3)

    def shadow(self, t, r, S):
        """(in eclipse, visible fraction of the Sun's disc) at time t, position r (m)."""
        if self.conical:
            n = self.n0 + t / 86400.0
            nu = visible_sun_fraction(r, [sun_distance_au(n, self.sun_model) * AU * s for s in S])
            return nu == 0.0, nu
        rs = dot(r, S)
        perp = [ri - rs * si for ri, si in zip(r, S)]
        eclipse = rs < 0 and dot(perp, perp) < R_E * R_E
        return eclipse, 0.0 if eclipse else 1.0

    def moon(self, t, r):
        """(unit direction from the satellite, inertial; hidden behind the Earth;
        illuminated fraction) at time t (docs/model.md 11)."""
        n = self.n0 + t / 86400.0
        moon_I = moon_mean_of_date(n)
        m = unit([a - b for a, b in zip(moon_I, r)])
        hidden = angle_deg(m, [-x for x in r]) < math.degrees(math.asin(R_E / math.sqrt(dot(r, r))))
        illumination = (1 - math.cos(math.radians(angle_deg(moon_I, self.sun(n))))) / 2
        return m, hidden, illumination

    def run(self, rng_seed):
        """Per-tracker lists of per-replication fractions: T_rel, Sun-blinded,
        Earth-blocked, Moon-blinded; and per replication the at-least fractions."""
        results = [{"t_rel": [], "sun": [], "earth": [], "moon": [], "rate": []} for _ in self.trackers]
        self.set_steps = {}
        # Per device, per replication: its fractions and means; the panels' pooled means.
        self.device_results = [{"sun_free": [], "view": [], "linked": [], "contacts": [], "gap": [],
                                "power": [], "sunlit_sum": 0.0, "sunlit_n": 0, "mode_sum": {}, "mode_n": {}}
                               for _ in self.devices]
        at_least = []
        all_runs = [[] for _ in self.trackers]  # per m - 1: every replication's outage runs, steps
        rng = random.Random(rng_seed)
        for rep in range(self.R):
            t0 = rep * self.spread * 86400.0 / self.R
            T = len(self.trackers)
            sky, sun_n, earth_n, moon_n = [0] * T, [0] * T, [0] * T, [0] * T
            covered = [0] * T
            runs = [[] for _ in range(T)]  # per m - 1: the outage runs' lengths in steps
            open_run = [0] * T
            rate_n = [0] * T
            sets = {}  # the delivering set of trackers -> its steps (docs/model.md 15)
            dev_sum = [{"sun_free": 0, "view": 0.0, "linked": 0, "contacts": 0, "gap": 0, "open_gap": 0,
                        "was_linked": False, "power": 0.0} for _ in self.devices]
            # Steps since each tracker last failed (sky and rate limit); the steps before
            # the replication count as clear (docs/model.md 14).
            clear_run = [10 ** 9] * T
            was_imaging = False
            entry_k = 0
            j = 0
            mode_prev = None
            C_prev = None  # the attitude flown at the previous step
            slew_state = None  # (t_k0, C_0, axis, phi, T)
            for k in range(self.K):
                t = t0 + k * self.step
                S = self.sun(self.n0 + t / 86400.0)
                r, v = self.state(t)
                rn = math.sqrt(dot(r, r))
                eclipse, _ = self.shadow(t, r, S)
                z = [-x / rn for x in r]
                y = [-x for x in unit(cross(r, v))]
                x = cross(y, z)
                S_L = [dot(x, S), dot(y, S), dot(z, S)]
                slewing_now = slew_state is not None and t - slew_state[0] < slew_state[4] - 1e-9
                drew = False
                if self.imaging and dot(unit(r), S) >= math.sin(self.hmin):
                    mode = "imaging"
                    draw = False
                    if not was_imaging:
                        entry_k, j, draw = k, 1, True
                    elif self.interval > 0 and (k - entry_k) * self.step >= j * self.interval - 1e-6:
                        # A periodic draw that falls inside a slew is skipped (no random numbers).
                        draw = not slewing_now
                        j = int(math.floor(((k - entry_k) * self.step + 1e-6) / self.interval)) + 1
                    drew = draw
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
                    mode = "eclipse" if eclipse else ("sun_pointing" if self.sun_pointing else "nadir")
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
                if self.yaw and mode != "sun_pointing":
                    w = [v[0] + OMEGA_E * r[1], v[1] - OMEGA_E * r[0], v[2]]  # v - omega_E z x r
                    wx, wy = dot(x, w), dot(y, w)
                    h = math.hypot(wx, wy)
                    c, s_ = (wx / h, wy / h) if h > 0 else (1.0, 0.0)
                    C = matmul([[c, -s_, 0], [s_, c, 0], [0, 0, 1]], C)
                # Section 14: C is the commanded attitude C*_k; a draw or a change of mode starts
                # a rest-to-rest eigen-axis slew from the attitude flown at k - 1.
                h_norm = math.sqrt(dot(cross(r, v), cross(r, v)))
                w_LI = [0.0, -h_norm / (rn * rn), 0.0]
                turning = None  # (axis, theta') while a slew is under way
                if self.slew is not None:
                    if k > 0 and (drew or mode != mode_prev):
                        slew_state = self.start_slew(t, C_prev, C)
                    if slew_state is not None and t - slew_state[0] < slew_state[4] - 1e-9:
                        t0s, C0, axis, phi, Ts = slew_state
                        theta, theta_dot = self.profile(t - t0s, phi, Ts)
                        C = matmul(C0, rotation(axis, theta))
                        turning = (axis, theta_dot)
                mode_prev, C_prev = mode, C
                C_BL = transpose(C)
                with_L = matvec(C_BL, w_LI)  # the body turning with L
                if turning is not None:
                    rate = [turning[1] * a + b for a, b in zip(turning[0], with_L)]
                else:  # holding: the orbit rate, zero in sun pointing
                    rate = [0.0, 0.0, 0.0] if mode == "sun_pointing" else with_L
                rate_norm = math.sqrt(dot(rate, rate))
                S_B = matvec(C_BL, S_L)
                N_B = matvec(C_BL, [0, 0, 1])
                if self.with_moon:
                    m_I, moon_hidden, moon_k = self.moon(t, r)
                    M_B = matvec(C_BL, [dot(x, m_I), dot(y, m_I), dot(z, m_I)])
                c_k = 0
                delivering = []
                for ti, tr in enumerate(self.trackers):
                    e = tr["e"]
                    sun_blind = angle_deg(e, S_B) <= tr["sun"] and (not eclipse or self.blind_in_eclipse)
                    R_a = R_E + tr["atm"]
                    rho_e = math.degrees(math.asin(min(1.0, R_a / rn)))
                    # The limb point nearest e: P = -R_a n + d u (docs/model.md 12).
                    en = dot(e, N_B)
                    across = [a - en * b for a, b in zip(e, N_B)]
                    lit = True
                    if math.sqrt(dot(across, across)) >= 1e-12:
                        u = unit(across)
                        d = math.sqrt(max(0.0, rn * rn - R_a * R_a))
                        P = [-R_a * a + d * b for a, b in zip(N_B, u)]
                        lit = dot(P, S_B) > 0
                    earth = angle_deg(e, N_B) < rho_e + (tr["lit"] if lit else tr["dark"])
                    moon_blind = (tr["moon"] is not None and not moon_hidden and moon_k >= tr["moon_min"]
                                  and angle_deg(e, M_B) <= tr["moon"])
                    sun_n[ti] += sun_blind
                    earth_n[ti] += earth
                    moon_n[ti] += moon_blind
                    over = tr["max_rate"] is not None and rate_norm > tr["max_rate"]
                    rate_n[ti] += over
                    obstructed = self.structure_margin[ti] is not None and self.structure_margin[ti] < 0
                    clear = not sun_blind and not earth and not moon_blind and not over and not obstructed
                    clear_run[ti] = clear_run[ti] + 1 if clear else 0
                    if clear and clear_run[ti] >= tr["reacq_steps"] + 1:
                        sky[ti] += 1
                        c_k += 1
                        delivering.append(ti)
                sets[tuple(delivering)] = sets.get(tuple(delivering), 0) + 1
                for di, dev in enumerate(self.devices):
                    self.device_step(dev, dev_sum[di], self.device_results[di], t, r, rn, x, y, z, C_BL,
                                     S_B, N_B, eclipse, mode)
                for m in range(T):
                    if c_k > m:
                        covered[m] += 1
                        if open_run[m]:
                            runs[m].append(open_run[m])
                        open_run[m] = 0
                    else:
                        open_run[m] += 1
            for ti in range(T):
                results[ti]["t_rel"].append(sky[ti] / self.K)
                results[ti]["sun"].append(sun_n[ti] / self.K)
                results[ti]["earth"].append(earth_n[ti] / self.K)
                results[ti]["moon"].append(moon_n[ti] / self.K)
                results[ti]["rate"].append(rate_n[ti] / self.K)
            for m in range(T):  # a run cut by the window's end counts
                if open_run[m]:
                    runs[m].append(open_run[m])
                all_runs[m] += runs[m]
            at_least.append([c / self.K for c in covered])
            for key, n in sets.items():
                self.set_steps[key] = self.set_steps.get(key, 0) + n
            orbits = self.K * self.step / self.period_s()
            for di, dsum in enumerate(dev_sum):
                res = self.device_results[di]
                res["sun_free"].append(dsum["sun_free"] / self.K)
                res["view"].append(dsum["view"] / self.K)
                res["linked"].append(dsum["linked"] / self.K)
                res["contacts"].append(dsum["contacts"] / orbits)
                res["gap"].append(max(dsum["gap"], dsum["open_gap"]) * self.step)
                res["power"].append(dsum["power"] / self.K)
        self.outages = [{"m": m + 1, "count": len(r), "longest_s": max(r, default=0) * self.step,
                         "mean_s": sum(r) * self.step / len(r) if r else 0.0} for m, r in enumerate(all_runs)]
        return results, at_least

    def device_step(self, dev, acc, res, t, r, rn, x, y, z, C_BL, S_B, N_B, eclipse, mode):
        """One step of a device (docs/model.md 17) into its sums; C_BL rotates L into B."""
        d = dev["d"]
        if dev["type"] == "radiator":
            acc["sun_free"] += eclipse or angle_deg(d, S_B) > 90 + dev["margin"]
            H = rn / R_E
            phi = math.radians(angle_deg(d, N_B))
            edge = math.asin(1 / H)
            if phi <= math.pi / 2 - edge:
                F = math.cos(phi) / H ** 2
            elif phi >= math.pi / 2 + edge:
                F = 0.0
            else:
                s_ = math.sqrt(H * H - 1)
                F = (0.5 - math.asin(s_ / (H * math.sin(phi))) / math.pi
                     + (math.cos(phi) * math.acos(-s_ / math.tan(phi))
                        - s_ * math.sqrt(max(0.0, 1 - H * H * math.cos(phi) ** 2))) / (math.pi * H * H))
            acc["view"] += F
        elif dev["type"] == "relay_antenna":
            gmst = math.radians(280.46061837 + 360.98564736629 * (self.n0 + t / 86400.0))
            linked = False
            for lon in dev["relays"]:
                rel = [42164.17e3 * math.cos(lon + gmst), 42164.17e3 * math.sin(lon + gmst), 0.0]
                seg = [a - b for a, b in zip(rel, r)]
                # The segment's least distance from the Earth's centre.
                u = max(0.0, min(1.0, -dot(r, seg) / dot(seg, seg)))
                closest = [a + u * b for a, b in zip(r, seg)]
                clear = math.sqrt(dot(closest, closest)) > R_E + dev["graze"]
                to_rel_B = matvec(C_BL, [dot(x, seg), dot(y, seg), dot(z, seg)])
                linked = linked or (clear and angle_deg(d, to_rel_B) <= dev["cone"])
            acc["linked"] += linked
            if linked and not acc["was_linked"]:
                acc["contacts"] += 1
            if linked:
                acc["gap"] = max(acc["gap"], acc["open_gap"])
                acc["open_gap"] = 0
            else:
                acc["open_gap"] += 1
            acc["was_linked"] = linked
        else:  # solar panel
            power = 0.0 if eclipse else max(0.0, dot(d, S_B))
            acc["power"] += power
            if not eclipse:
                res["sunlit_sum"] += power
                res["sunlit_n"] += 1
            res["mode_sum"][mode] = res["mode_sum"].get(mode, 0.0) + power
            res["mode_n"][mode] = res["mode_n"].get(mode, 0) + 1

    def accuracy_measures(self):
        """docs/model.md 15 from the steps spent in each delivering set: (met fraction, mean
        worst-direction 1-sigma error over steps with a tracker, its 95th percentile by
        nearest rank over every step, infinite ones included), arcsec."""
        requirement, multiple = self.accuracy
        total = sum(self.set_steps.values())
        met = 0
        worst_sum = worst_n = 0
        worst_of = []
        for V, n in self.set_steps.items():
            if not V:
                worst_of.append((math.inf, n))
                continue
            J = [[0.0] * 3 for _ in range(3)]
            for i in V:
                e = self.trackers[i]["e"]
                sc, sr = self.trackers[i]["noise"]
                for a in range(3):
                    for b in range(3):
                        J[a][b] += ((1.0 if a == b else 0.0) - e[a] * e[b]) / sc ** 2 + e[a] * e[b] / sr ** 2
            P = inverse3(J)
            worst = math.sqrt(max(symmetric_eigenvalues3(P)))
            if isinstance(requirement, list):
                ok = all(multiple * math.sqrt(P[j][j]) <= requirement[j] for j in range(3))
            else:
                ok = multiple * worst <= requirement
            met += n if ok else 0
            worst_sum += worst * n
            worst_n += n
            worst_of.append((worst, n))
        worst_of.sort()
        rank, seen, p95 = math.ceil(0.95 * total), 0, math.inf
        for w, n in worst_of:
            seen += n
            if seen >= rank:
                p95 = w
                break
        return met / total, worst_sum / worst_n if worst_n else math.inf, p95

    def start_slew(self, t, C0, CT):
        """(t_k0, C_0, unit axis in body axes, angle phi, duration T) of the slew C0 -> CT."""
        axis, phi = axis_angle(matmul(transpose(C0), CT))
        w, al = self.slew
        if phi >= w * w / al:
            Ts = phi / w + w / al
        else:
            Ts = 2 * math.sqrt(phi / al)
        return (t, C0, axis, phi, Ts)

    def profile(self, tau, phi, Ts):
        """Bang-coast-bang: the angle turned after tau seconds and its rate."""
        w, al = self.slew
        if phi >= w * w / al:
            ta = w / al
            if tau < ta:
                return 0.5 * al * tau * tau, al * tau
            if tau < Ts - ta:
                return 0.5 * al * ta * ta + w * (tau - ta), w
        elif tau < Ts / 2:
            return 0.5 * al * tau * tau, al * tau
        return phi - 0.5 * al * (Ts - tau) ** 2, al * (Ts - tau)

    def first_orbit_shadow(self):
        """Umbra and penumbra fractions of one Keplerian period from the epoch at 1 s."""
        P = self.period_s()
        N = math.ceil(P)
        umbra = penumbra = 0
        for j in range(N):
            r, _ = self.state(float(j))
            _, nu = self.shadow(float(j), r, self.sun(self.n0 + j / 86400.0))
            umbra += nu == 0.0
            penumbra += 0.0 < nu < 1.0
        return umbra / N, penumbra / N


CHECKS = [0]


def mark(ok):
    """The verdict's tag for one comparison, counted."""
    CHECKS[0] += 1
    return "ok  " if ok else "FAIL"


def mean_se(values):
    m = sum(values) / len(values)
    if len(values) < 2:
        return m, 0.0
    var = sum((v - m) ** 2 for v in values) / (len(values) - 1)
    return m, math.sqrt(var / len(values))


MESH = str(pathlib.Path(__file__).resolve().parents[3] / "problems" / "meshes" / "smallsat_bus.off")

CASES = [
    # (name, problem, deterministic?)
    ("circular nadir-only polar", {
        "epoch": "2026-09-01T00:00:00Z",
        "orbit": {"perigee_altitude_km": 600, "inclination_deg": 90, "raan_deg": 200},
        "simulation": {"duration_s": 86400, "step_s": 20, "replications": 1},
        "attitude": {"imaging": {"enabled": False}, "sun_pointing": {"enabled": False}},
        "trackers": [{"az_deg": 0, "el_deg": 90}, {"az_deg": -90, "el_deg": 0, "sun_exclusion_deg": 60},
                     {"az_deg": 0, "el_deg": 10}, {"az_deg": 90, "el_deg": -20, "earth_exclusion_deg": 5}]}, True),
    ("yaw steering: a 786 km SSO push-broom, nadir imaging and nadir, no Sun pointing", {
        "orbit": {"perigee_altitude_km": 786, "inclination_deg": "sso", "ltan_h": 22.5},
        "simulation": {"duration_s": 86400, "step_s": 20, "replications": 1},
        "attitude": {"yaw_steering": True, "imaging": {"max_off_nadir_deg": 0},
                     "sun_pointing": {"enabled": False}},
        "trackers": [{"az_deg": 0, "el_deg": 25, "sun_exclusion_deg": 50},
                     {"az_deg": 90, "el_deg": 15, "sun_exclusion_deg": 60},
                     {"az_deg": -90, "el_deg": 35, "sun_exclusion_deg": 70, "earth_exclusion_deg": 10}]}, True),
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
    # The datasheet model (docs/model.md 11-13). Full Moons at 2026-03-03 and 2026-08-28
    # (both total lunar eclipses), a new Moon at 2026-02-17 (an annular solar eclipse).
    ("Moon, lit and dark limb, conical: nadir-only polar at full Moon", {
        "epoch": "2026-03-02T12:00:00Z",
        "orbit": {"perigee_altitude_km": 600, "inclination_deg": 90, "raan_deg": 200},
        "models": {"eclipse": "conical"},
        "simulation": {"duration_s": 172800, "step_s": 30, "replications": 1},
        "attitude": {"imaging": {"enabled": False}, "sun_pointing": {"enabled": False}},
        "trackers": [{"az_deg": 0, "el_deg": -5, "moon_exclusion_deg": 25, "earth_dark_exclusion_deg": 5},
                     {"az_deg": 90, "el_deg": 0, "moon_exclusion_deg": 30, "earth_exclusion_deg": 24,
                      "earth_dark_exclusion_deg": 2, "atmosphere_km": 60},
                     {"az_deg": -90, "el_deg": 10, "moon_exclusion_deg": 40, "moon_min_illumination": 0.5,
                      "sun_exclusion_deg": 45},
                     {"az_deg": 180, "el_deg": -8, "earth_dark_exclusion_deg": 0}]}, True),
    ("Moon, dark limb, conical: SSO sun pointing and imaging at full Moon", {
        "epoch": "2026-08-27T18:00:00Z",
        "orbit": {"perigee_altitude_km": 500, "inclination_deg": "sso", "ltan_h": 10.5},
        "models": {"eclipse": "conical"},
        "simulation": {"duration_s": 86400, "step_s": 20, "replications": 1},
        "attitude": {"imaging": {"max_off_nadir_deg": 0}},
        "trackers": [{"az_deg": -90, "el_deg": 20, "moon_exclusion_deg": 25, "earth_dark_exclusion_deg": 8},
                     {"az_deg": 150, "el_deg": 10, "moon_exclusion_deg": 20, "earth_exclusion_deg": 30,
                      "earth_dark_exclusion_deg": 10},
                     {"az_deg": 30, "el_deg": -10, "moon_exclusion_deg": 35, "earth_exclusion_deg": 20,
                      "earth_dark_exclusion_deg": 5, "atmosphere_km": 40}]}, True),
    ("Moon at new Moon, dark limb, conical: elliptical, paper Sun", {
        "preset": "paper",
        "epoch": "2026-02-16T00:00:00Z",
        "orbit": {"perigee_altitude_km": 400, "apogee_altitude_km": 2000, "inclination_deg": 63.4,
                  "raan_deg": 120, "arg_perigee_deg": 270},
        "models": {"eclipse": "conical"},
        "simulation": {"duration_s": 172800, "step_s": 30, "replications": 1},
        "attitude": {"imaging": {"max_off_nadir_deg": 0}, "sun_pointing": {"enabled": False}},
        "trackers": [{"az_deg": 0, "el_deg": 0, "moon_exclusion_deg": 30, "earth_dark_exclusion_deg": 3},
                     {"az_deg": 0, "el_deg": 0, "moon_exclusion_deg": 30, "moon_min_illumination": 0.02,
                      "earth_dark_exclusion_deg": 3},
                     {"az_deg": 200, "el_deg": 5, "moon_exclusion_deg": 15, "earth_exclusion_deg": 35,
                      "earth_dark_exclusion_deg": 15}]}, True),
    ("Moon and dark limb, retargeting Monte Carlo", {
        "epoch": "2026-03-01T00:00:00Z",
        "orbit": {"perigee_altitude_km": 500, "inclination_deg": "sso", "ltan_h": 10.5},
        "simulation": {"duration_s": 21600, "step_s": 20, "replications": 12, "epoch_spread_days": 6},
        "attitude": {"imaging": {"max_off_nadir_deg": 30, "retarget_interval_s": 60}},
        "trackers": [{"az_deg": -90, "el_deg": 20, "moon_exclusion_deg": 25, "earth_dark_exclusion_deg": 5},
                     {"az_deg": 180, "el_deg": 15, "moon_exclusion_deg": 25, "earth_dark_exclusion_deg": 5}]},
     False),
    # Attitude knowledge (docs/model.md 15): the ASC heads' noise, a scalar requirement
    # and a per-axis one.
    ("attitude knowledge, worst direction: SSO sun pointing and imaging", {
        "orbit": {"perigee_altitude_km": 500, "inclination_deg": "sso", "ltan_h": 10.5},
        "simulation": {"duration_s": 86400, "step_s": 20, "replications": 1},
        "attitude": {"imaging": {"max_off_nadir_deg": 0}},
        # 3 sigma within 5.55 arcsec: the pair (0, 1), worst 1.875 arcsec 1 sigma, just fails.
        "accuracy": {"requirement_arcsec": 5.55},
        "trackers": [{"az_deg": -90, "el_deg": 20, "noise_cross_arcsec": 1.4, "noise_roll_arcsec": 13},
                     {"az_deg": -20, "el_deg": 35, "noise_cross_arcsec": 1.4, "noise_roll_arcsec": 13},
                     {"az_deg": 150, "el_deg": 30, "noise_cross_arcsec": 2, "noise_roll_arcsec": 20,
                      "sun_exclusion_deg": 45}]}, True),
    ("attitude knowledge per axis, slews and re-acquisition", {
        "orbit": {"perigee_altitude_km": 600, "inclination_deg": 97.8, "raan_deg": 40},
        "simulation": {"duration_s": 43200, "step_s": 10, "replications": 1},
        "attitude": {"imaging": {"max_off_nadir_deg": 0},
                     "slew": {"max_rate_deg_s": 1.0, "max_accel_deg_s2": 0.05}},
        # 2 sigma within (30, 5, 15) arcsec: head 0 alone meets it about every axis (11.3, 1.4,
        # 6.6 arcsec 1 sigma) though its worst direction is 13 arcsec; head 1 alone does not.
        "accuracy": {"requirement_arcsec": [30, 5, 15], "sigma_multiple": 2},
        "trackers": [{"az_deg": 0, "el_deg": 30, "noise_cross_arcsec": 1.4, "noise_roll_arcsec": 13,
                      "reacquisition_s": 30},
                     {"az_deg": 90, "el_deg": 30, "noise_cross_arcsec": 1.4, "noise_roll_arcsec": 13,
                      "max_rate_deg_s": 0.3}]}, True),
    # The spacecraft's own structure (docs/model.md 16): problems/meshes/smallsat_bus.off, a
    # 1.0 x 1.0 x 1.2 m bus with two deployed wings and a mast, heads on its -Y face.
    ("structure: the shipped bus mesh, heads clear, near and blocked", {
        "orbit": {"perigee_altitude_km": 500, "inclination_deg": "sso", "ltan_h": 10.5},
        "simulation": {"duration_s": 43200, "step_s": 20, "replications": 1},
        "attitude": {"imaging": {"max_off_nadir_deg": 0}},
        "spacecraft": {"mesh": MESH},
        "trackers": [{"az_deg": -90, "el_deg": 30, "position_m": [0.3, -0.55, 0.2], "structure_clearance_deg": 12},
                     {"az_deg": -90, "el_deg": -20, "position_m": [0.3, -0.55, 0.2]},
                     {"az_deg": -60, "el_deg": 10, "position_m": [-0.3, -0.55, 0.3], "structure_clearance_deg": 5},
                     {"az_deg": 180, "el_deg": 40, "position_m": [-0.55, 0.0, 0.0], "fov_deg": 16},
                     # On the -Y face itself: the triangle under it (within 0.01 m) is its mount and
                     # left out; the face's others, in the same plane, are 10 deg from the
                     # boresight: obstructed, margin -2 deg.
                     {"az_deg": -90, "el_deg": -80, "position_m": [0.2, -0.5, 0.1], "structure_clearance_deg": 12},
                     # Within 12 deg of the wing's edge but not on it: obstructed, margin -8.3 deg.
                     {"az_deg": -140, "el_deg": 45, "position_m": [0.0, -0.55, -0.3],
                      "structure_clearance_deg": 12}]}, True),
    # The devices (docs/model.md 17): radiators, relay antennas, solar panels.
    ("devices: radiators, relays, panels on SSO sun pointing and imaging", {
        "orbit": {"perigee_altitude_km": 500, "inclination_deg": "sso", "ltan_h": 10.5},
        "simulation": {"duration_s": 86400, "step_s": 20, "replications": 1},
        "attitude": {"imaging": {"max_off_nadir_deg": 0}},
        "trackers": [{"az_deg": -90, "el_deg": 20}],
        "devices": [{"name": "RAD1", "type": "radiator", "az_deg": -90, "el_deg": 0, "sun_margin_deg": 5},
                    {"name": "RAD2", "type": "radiator", "az_deg": 180, "el_deg": -30},
                    {"name": "ANT1", "type": "relay_antenna", "az_deg": 0, "el_deg": 80,
                     "relay_longitudes_deg": [9.0, 31.0], "cone_half_angle_deg": 65},
                    {"name": "ANT2", "type": "relay_antenna", "normal_body": [1, 0, -1],
                     "relay_longitudes_deg": [-60.0], "cone_half_angle_deg": 40, "graze_km": 300},
                    {"name": "PAN1", "type": "solar_panel", "az_deg": 0, "el_deg": 90},
                    {"name": "PAN2", "type": "solar_panel", "az_deg": 90, "el_deg": 10}]}, True),
    ("devices on an elliptical orbit, conical shadow, nadir hold", {
        "epoch": "2026-06-21T00:00:00Z",
        "orbit": {"perigee_altitude_km": 600, "apogee_altitude_km": 8000, "inclination_deg": 63.4,
                  "raan_deg": 120, "arg_perigee_deg": 270},
        "models": {"eclipse": "conical"},
        "simulation": {"duration_s": 86400, "step_s": 30, "replications": 1},
        "attitude": {"imaging": {"max_off_nadir_deg": 0}, "sun_pointing": {"enabled": False}},
        "trackers": [{"az_deg": 0, "el_deg": 60}],
        "devices": [{"name": "RAD1", "type": "radiator", "az_deg": 45, "el_deg": -60},
                    {"name": "ANT1", "type": "relay_antenna", "az_deg": 0, "el_deg": 0,
                     "relay_longitudes_deg": [0.0, 120.0, -120.0], "cone_half_angle_deg": 50},
                    {"name": "PAN1", "type": "solar_panel", "az_deg": 30, "el_deg": 30}]}, True),
    # Slews and the trackers' rate limit (docs/model.md 14).
    ("slews, rate limits, re-acquisition: SSO sun pointing and imaging", {
        "orbit": {"perigee_altitude_km": 500, "inclination_deg": "sso", "ltan_h": 10.5},
        "simulation": {"duration_s": 86400, "step_s": 5, "replications": 1},
        "attitude": {"imaging": {"max_off_nadir_deg": 0, "retarget_interval_s": 60},
                     "slew": {"max_rate_deg_s": 1.0, "max_accel_deg_s2": 0.05}},
        "trackers": [{"az_deg": -90, "el_deg": 20, "max_rate_deg_s": 0.5, "reacquisition_s": 30},
                     {"az_deg": 150, "el_deg": 30, "max_rate_deg_s": 0.2},
                     {"az_deg": 30, "el_deg": 50, "reacquisition_s": 62, "sun_exclusion_deg": 45}]}, True),
    ("slews, the orbit rate against a tight limit: polar, sun pointing and eclipse", {
        "epoch": "2026-06-21T00:00:00Z",
        "orbit": {"perigee_altitude_km": 700, "inclination_deg": 90, "raan_deg": 80},
        "simulation": {"duration_s": 43200, "step_s": 4, "replications": 1},
        "attitude": {"imaging": {"enabled": False},
                     "sun_pointing": {"panel_normal_body": [0, 1, 0], "secondary_body": [0, 0, 1]},
                     "slew": {"max_rate_deg_s": 0.5, "max_accel_deg_s2": 0.01}},
        "trackers": [{"az_deg": 0, "el_deg": 60, "max_rate_deg_s": 0.05, "reacquisition_s": 20},
                     {"az_deg": 180, "el_deg": 10, "max_rate_deg_s": 0.3},
                     {"az_deg": 90, "el_deg": 40}]}, True),
    ("slews and a rate limit, retargeting Monte Carlo", {
        "orbit": {"perigee_altitude_km": 500, "inclination_deg": "sso", "ltan_h": 10.5},
        "simulation": {"duration_s": 21600, "step_s": 5, "replications": 12, "epoch_spread_days": 30},
        "attitude": {"imaging": {"max_off_nadir_deg": 30, "retarget_interval_s": 90},
                     "slew": {"max_rate_deg_s": 1.5, "max_accel_deg_s2": 0.2}},
        "trackers": [{"az_deg": -90, "el_deg": 25, "max_rate_deg_s": 1.0, "reacquisition_s": 20},
                     {"az_deg": 180, "el_deg": 20}]}, False),
    ("retargeting Monte Carlo, spread over a year", {
        "orbit": {"perigee_altitude_km": 420, "inclination_deg": 51.6},
        "simulation": {"duration_s": 21600, "step_s": 20, "replications": 16, "epoch_spread_days": 365},
        "attitude": {"imaging": {"max_off_nadir_deg": 30, "retarget_interval_s": 60}},
        "trackers": [{"az_deg": 90, "el_deg": 35}, {"az_deg": 180, "el_deg": 20}]}, False),
]


def evaluate_case(binary, name, problem, deterministic):
    """The number of disagreements between stplace's `evaluate` and the reference."""
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(problem, f)
        path = f.name
    out = subprocess.run([binary, "evaluate", "--json", path], capture_output=True, text=True, check=True)
    ours = json.loads(out.stdout)
    reference = Reference(problem)
    ref, ref_at_least = reference.run(rng_seed=12345)
    failures = 0
    for ti, t in enumerate(ours["trackers"]):
        if deterministic:
            keys = [("t_rel", "t_rel"), ("sun_blinded", "sun"), ("earth_blocked", "earth")]
            margin = reference.structure_margin[ti]
            if margin is not None:
                ok = abs(t["structure_clearance_deg"] - margin) <= 1e-6
                print(f"{mark(ok)} {name}, {t['name']} structure_clearance_deg: reference "
                      f"{margin:.6f}, stplace {t['structure_clearance_deg']:.6f}")
                failures += not ok
            if "moon_blinded" in t:
                keys.append(("moon_blinded", "moon"))
            if "rate_limited" in t:
                keys.append(("rate_limited", "rate"))
            for key, rkey in keys:
                m = ref[ti][rkey][0]
                ok = abs(t[key] - m) <= 0.002
                print(f"{mark(ok)} {name}, {t['name']} {key}: reference {m:.5f}, stplace {t[key]:.5f}")
                failures += not ok
        else:
            m, se = mean_se(ref[ti]["t_rel"])
            combined = math.hypot(se, t["t_rel_se"] or 0.0)
            ok = abs(t["t_rel"] - m) <= 4 * combined
            print(f"{mark(ok)} {name}, {t['name']}: reference {m:.5f} +- {se:.5f}, "
                  f"stplace {t['t_rel']:.5f} +- {t['t_rel_se']:.5f}")
            failures += not ok
    for di, dev in enumerate(reference.devices):
        o = ours["devices"][di]
        res = reference.device_results[di]
        if dev["type"] == "radiator":
            checks = [("sun_free", res["sun_free"]), ("earth_view_factor", res["view"])]
        elif dev["type"] == "relay_antenna":
            checks = [("linked", res["linked"]), ("contacts_per_orbit", res["contacts"])]
        else:
            checks = [("power_factor", res["power"])]
        for key, values in checks:
            m, se = mean_se(values)
            if deterministic:
                tol = 0.002 if key != "contacts_per_orbit" else 0.02 * max(1.0, m)
            else:
                tol = 4 * math.hypot(se, o.get(key + "_se") or 0.0)
            ok = abs(o[key] - m) <= tol
            print(f"{mark(ok)} {name}, {dev['name']} {key}: reference {m:.5f}, stplace {o[key]:.5f}")
            failures += not ok
        if deterministic and dev["type"] == "relay_antenna":
            gap = max(res["gap"])
            ok = abs(o["longest_gap_s"] - gap) <= 0.002 * reference.K * reference.step
            print(f"{mark(ok)} {name}, {dev['name']} longest_gap_s: reference {gap:.0f}, "
                  f"stplace {o['longest_gap_s']:.0f}")
            failures += not ok
        if deterministic and dev["type"] == "solar_panel":
            r_sunlit = res["sunlit_sum"] / res["sunlit_n"] if res["sunlit_n"] else 0.0
            pairs = [("power_factor_sunlit", r_sunlit, o["power_factor_sunlit"])]
            for mode_name, v in o["power_factor_by_mode"].items():
                n_ = res["mode_n"].get(mode_name, 0)
                pairs.append((f"power_factor_by_mode.{mode_name}", res["mode_sum"].get(mode_name, 0.0) / n_ if n_ else 0.0, v))
            for key, r_, v in pairs:
                ok = abs(v - r_) <= 0.002
                print(f"{mark(ok)} {name}, {dev['name']} {key}: reference {r_:.5f}, stplace {v:.5f}")
                failures += not ok
    if deterministic and reference.accuracy is not None:
        met, mean_worst, p95 = reference.accuracy_measures()
        a = ours["accuracy"]
        theirs_p95 = math.inf if a["p95_worst_arcsec"] == "inf" else a["p95_worst_arcsec"]
        for key, r, o, tol in (("met", met, a["met"], 0.002),
                               ("mean_worst_arcsec", mean_worst, a["mean_worst_arcsec"], 1e-6 * mean_worst),
                               ("p95_worst_arcsec", p95, theirs_p95, 1e-6 * p95)):
            ok = (o == r) if math.isinf(r) else abs(o - r) <= tol
            print(f"{mark(ok)} {name}, accuracy {key}: reference {r:.6g}, stplace {o:.6g}")
            failures += not ok
    if deterministic:
        for m, value in enumerate(ours["joint"]["at_least"]):
            r = ref_at_least[0][m]
            ok = abs(value - r) <= 0.002
            print(f"{mark(ok)} {name}, at least {m + 1}: reference {r:.5f}, stplace {value:.5f}")
            failures += not ok
        # The outages of one replication: the same runs, so the same counts and lengths
        # but for a run or two whose edge step decides differently (0.002 of the steps).
        slack = 0.002 * reference.K
        for o, r in zip(ours["joint"]["outages"], reference.outages):
            ok = (abs(o["count"] - r["count"]) <= max(2, 0.02 * r["count"])
                  and abs(o["longest_s"] - r["longest_s"]) <= slack * reference.step
                  and abs(o["mean_s"] - r["mean_s"]) <= max(1e-9, 0.02 * r["mean_s"]))
            print(f"{mark(ok)} {name}, outages m={o['m']}: reference {r['count']} runs, longest "
                  f"{r['longest_s']:.0f} s, mean {r['mean_s']:.1f} s; stplace {o['count']}, {o['longest_s']:.0f} s, "
                  f"{o['mean_s']:.1f} s")
            failures += not ok
    return failures, path, reference


def check_case(binary, name, ref, path):
    """`check`: the first orbit's umbra and penumbra (conical) and the Moon's illumination."""
    out = subprocess.run([binary, "check", "--json", path], capture_output=True, text=True, check=True)
    ours = json.loads(out.stdout)
    failures = 0
    if ref.conical:
        umbra, penumbra = ref.first_orbit_shadow()
        # One second of the orbit is 1 / N; the fractions may differ by a sample or two.
        tol = 2.5 / math.ceil(ref.period_s())
        for key, r in (("umbra_fraction", umbra), ("penumbra_fraction", penumbra)):
            ok = abs(ours[key] - r) <= tol
            print(f"{mark(ok)} {name}, check {key}: reference {r:.6f}, stplace {ours[key]:.6f}")
            failures += not ok
    if ref.with_moon:
        _, _, k = ref.moon(0.0, ref.state(0.0)[0])
        ok = abs(ours["moon_illumination"] - k) <= 1e-6
        print(f"{mark(ok)} {name}, check moon_illumination: reference {k:.6f}, "
              f"stplace {ours['moon_illumination']:.6f}")
        failures += not ok
    return failures


def timeline_case(binary, name, ref, path):
    """`timeline`: the Moon from the satellite (inertial unit vector) at every step within
    0.005 deg of the exact direction (stplace interpolates between exact positions), and
    the hidden flag wherever the Moon is not within 0.01 deg of the Earth's limb."""
    out = subprocess.run([binary, "timeline", path], capture_output=True, text=True, check=True)
    lines = out.stdout.strip().splitlines()
    head = lines[0].split(",")
    col = {k: i for i, k in enumerate(head)}
    worst, flags_wrong = 0.0, 0
    for line in lines[1:]:
        v = line.split(",")
        t = float(v[col["t_s"]])
        r, _ = ref.state(t)
        m, hidden, _ = ref.moon(t, r)
        ours = [float(v[col[k]]) for k in ("moon_x", "moon_y", "moon_z")]
        worst = max(worst, angle_deg(m, ours))
        margin = angle_deg(m, [-x for x in r]) - math.degrees(math.asin(R_E / math.sqrt(dot(r, r))))
        if abs(margin) > 0.01 and int(v[col["moon_hidden"]]) != int(hidden):
            flags_wrong += 1
    # The CSV prints nine decimals: about 1e-7 deg of rounding.
    ok = worst <= 0.005 and flags_wrong == 0
    print(f"{mark(ok)} {name}, timeline Moon: worst {worst:.2e} deg from the exact direction "
          f"over {len(lines) - 1} steps, {flags_wrong} hidden flags wrong")
    return 0 if ok else 1


def main():
    binary = sys.argv[1]
    failures = 0
    for name, problem, deterministic in CASES:
        f, path, reference = evaluate_case(binary, name, problem, deterministic)
        failures += f
        if reference.conical or reference.with_moon:
            failures += check_case(binary, name, reference, path)
        if reference.with_moon:
            failures += timeline_case(binary, name, reference, path)
    print(f"{CHECKS[0] - failures} of {CHECKS[0]} comparisons agree, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

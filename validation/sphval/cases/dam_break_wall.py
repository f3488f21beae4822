"""Case dam_break_wall: the MARIN dam break on a wall (Zhou et al. 1999, Buchner 2002).

A column H = 0.6 m high and L = 1.2 m long against the back wall of a 3.22 m tank runs
down the floor and hits the far wall.  Compared in the publications' variables
t sqrt(g/H), h/H and p/(rho g H): the water heights at H1 (x = 2.725 m) and H2 (x = 2.228 m)
against Zhou et al., the pressure on the far wall at y = 0.16 m against Zhou et al. and
Buchner's P1, and at y = 0.584 m against Buchner's P2, each read by a 90 mm sensor face whose
top is at that height (Adami et al. 2012's placement; sensor_face).  Marrone et al.'s (2011) delta-SPH and
Abdolmaleki et al.'s (2004) Fluent VOF curves are drawn thin and grey; they are no metric.

Zhou's digitised curves have an arbitrary time origin.  They are put on the experiment's
own clock by one physical event recorded in both Zhou's and Buchner's series of the same
test: the first impact on the far wall, the moment the wall pressure at y = 0.16 m first
reaches IMPACT_LEVEL rho g H (zhou_time_offset).  The simulation plays no part in it.
"""

from __future__ import annotations

from typing import Dict, List, Mapping, Tuple

import numpy as np
import pandas as pd

from sphval import analysis
from sphval.cases import common
from sphval import known
from sphval.metrics import Tolerance, crossing_time, curve_rows, moving_average, peak, peak_reached, row
from sphval.params import Param, at_least, positive, within
from sphval.reference import EXPERIMENT, NUMERICAL, Reference

NAME = "dam_break_wall"
TITLE = "Dam break on a wall (Zhou et al. 1999, Buchner 2002)"
SUMMARY = ("The MARIN dam break: a 0.6 m x 1.2 m column in a 3.22 m tank hits the far wall. Water heights "
           "at H1 and H2 and the wall pressure p/(rho g H) at y = 0.16 m and 0.584 m against t sqrt(g/H), "
           "against Zhou et al. (1999) and Buchner (2002); Marrone et al.'s delta-SPH and a Fluent VOF grey.")

PARAMETERS: Dict[str, Param] = {
    "H": Param(0.6, "m", "water column height", positive),
    "L": Param(1.2, "m", "water column length (from the back wall)", positive),
    "tank_length": Param(3.22, "m", "from the back wall to the impacted wall", positive),
    "tank_height": Param(1.2, "m", "height of the walls (the run-up jet stays below ~2H; the MARIN roof is "
                         "not modelled)", positive),
    "H1_x": Param(2.725, "m", "abscissa of height gauge H1 (0.495 m before the impacted wall)", positive),
    "H2_x": Param(2.228, "m", "abscissa of height gauge H2 (0.992 m before the impacted wall)", positive),
    "P1_y": Param(0.16, "m", "top of the P1 sensor face: the height of the sensor of Zhou et al. and Buchner's P1, "
                  "with the face below it, as in Adami et al. (2012)", positive),
    "P2_y": Param(0.584, "m", "top of the P2 sensor face (Buchner's P2, as placed in TrixiParticles' set-up)", positive),
    "sensor_size": Param(0.09, "m", "height of a wall pressure sensor's face (Zhou et al.'s 90 mm transducer): the "
                         "sensor reads the mean pressure over [P_y - sensor_size, P_y]; 0 makes it a point at P_y",
                         at_least(0.0)),
    "sensor_points": Param(10, "1", "MLS probes evenly spread over a sensor face (a dry one reads 0)", at_least(1)),
    "probe_inset": Param(2.0, "h", "wall pressure probes sit this far inside the fluid from the wall face "
                         "(the MLS fit needs fluid on both sides; with dynamic boundary particles the fluid "
                         "keeps about 1.5 dx off the wall particles under impact)", at_least(0.0)),
    "probe_support": Param(1.0, "kernel supports", "reach of the wall pressure probes: their MLS fit weighs the "
                           "fluid within this many kernel supports, by the kernel stretched as much; 2 with "
                           "probe_inset = 0 reads the fluid at the face of a gap-free (adami, mdbc) wall, as "
                           "TrixiParticles' sensor does (twice the smoothing length)", within(1.0, 4.0)),
    "profile_top": Param(0.3, "m", "top of the pressure profile along the impacted wall (a diagnostic figure, no "
                         "metric): where on the wall the first impact's load sits, against the sensor face",
                         positive),
    "profile_points": Param(25, "1", "MLS probes of that profile, evenly from the floor to profile_top, at the "
                            "sensors' inset", at_least(2)),
    "H_over_dx": Param(60, "1", "particles over the column height (set by the resolution)", at_least(4)),
    "t_end": Param(8.0, "sqrt(H/g)", "end time (Buchner's curves end at 7.3)", positive),
    "output_interval": Param(0.1, "sqrt(H/g)", "time between frames", positive),
    "probe_interval": Param(0.004, "sqrt(H/g)", "time between probe samples (1 ms at H = 0.6 m)", positive),
    "pressure_filter": Param(1.0, "4H/c0", "moving-average width applied to the simulated pressure, in acoustic "
                             "periods 4H/c0 of the weakly-compressible column (0.2 sqrt(H/g) = 0.05 s at "
                             "c0 = 20 sqrt(gH), H = 0.6 m): the period of the column's quarter-wave mode, the "
                             "ripple of the model's artificial sound speed, which a window of one period cancels "
                             "(a moving average's first zero is at 1/width); 0 leaves the pressure raw",
                             at_least(0.0)),
    "arrival_level": Param(0.05, "H", "a gauge's first wave arrival: the water height first reaches this",
                           positive),
    "gauge_spacing": Param(1.0, "dx", "spacing of the stacked gauges that find every wet stretch of a gauge "
                           "line (a plunging wave leaves air below it)", at_least(0.25)),
    **common.numerics(coefsound=20.0),
}
RESOLUTION_PARAM = "H_over_dx"
RESOLUTIONS = {"coarse": 30, "default": 60, "fine": 120}
VARIANTS = {"": {}}

_D = "dam_break_wall/"
_ZHOU = "Z. Q. Zhou, J. O. De Kat and B. Buchner (1999), 7th Int. Conf. Numer. Ship Hydrodyn., Nantes"
_BUCH = "B. Buchner (2002), Green water on ship-type offshore structures, PhD thesis, TU Delft"
_MARR = "S. Marrone et al. (2011), Comput. Methods Appl. Mech. Engrg. 200, 1526-1542"
_ABDO = "K. Abdolmaleki, K. P. Thiagarajan, M. T. Morris-Thomas (2004), 15th AFMC, Sydney"
REFERENCES = [
    Reference("Zhou 1999 H1", _D + "zhou_1999_H1_x2p725m_openmps.csv", _ZHOU, EXPERIMENT,
              "Zhou et al. 1999 (time aligned)", "H1 height: metrics"),
    Reference("Zhou 1999 H2", _D + "zhou_1999_H2_x2p228m_openmps.csv", _ZHOU, EXPERIMENT,
              "Zhou et al. 1999 (time aligned)", "H2 height: metrics"),
    Reference("Zhou 1999 P", _D + "zhou_1999_P_wall_y0p16m_openmps.csv", _ZHOU, EXPERIMENT,
              "Zhou et al. 1999, y = 0.16 m (time aligned)", "wall pressure: metrics; its first impact sets "
              "the time origin of all Zhou curves"),
    Reference("Buchner 2002 P1", _D + "buchner_2002_P1_y0p16m_trixiparticles.csv", _BUCH, EXPERIMENT,
              "Buchner 2002, P1", "wall pressure at y = 0.16 m: metrics; the experiment's clock"),
    Reference("Buchner 2002 P2", _D + "buchner_2002_P2_y0p584m_trixiparticles.csv", _BUCH, EXPERIMENT,
              "Buchner 2002, P2", "wall pressure at y = 0.584 m: metrics"),
    Reference("Buchner 2002 P1 (pysph)", _D + "buchner_2002_P1_pysph.csv", _BUCH, EXPERIMENT,
              "Buchner 2002, P1 (pysph digitisation)", "scatter of the digitisations only"),
    Reference("Marrone 2011 P1", _D + "marrone_2011_fig_P1_digitised_trixiparticles_NUMERICAL.csv", _MARR,
              NUMERICAL, "delta-SPH, Marrone et al. 2011", "P1: another code, drawn grey"),
    Reference("Marrone 2011 P2", _D + "marrone_2011_fig_P2_digitised_trixiparticles_NUMERICAL.csv", _MARR,
              NUMERICAL, "delta-SPH, Marrone et al. 2011", "P2: another code, drawn grey"),
    Reference("Abdolmaleki 2004 H1", _D + "abdolmaleki_2004_fluent_H1_openmps_NUMERICAL.csv", _ABDO, NUMERICAL,
              "Fluent VOF, Abdolmaleki et al. 2004", "H1: another code, drawn grey"),
    Reference("Abdolmaleki 2004 H2", _D + "abdolmaleki_2004_fluent_H2_openmps_NUMERICAL.csv", _ABDO, NUMERICAL,
              "Fluent VOF, Abdolmaleki et al. 2004", "H2: another code, drawn grey"),
    Reference("Abdolmaleki 2004 P", _D + "abdolmaleki_2004_fluent_P_openmps_NUMERICAL.csv", _ABDO, NUMERICAL,
              "Fluent VOF, Abdolmaleki et al. 2004", "P: another code, drawn grey"),
]
_REF = {r.key: r for r in REFERENCES}

IMPACT_LEVEL = 0.25  # p/(rho g H): above the pre-impact digitisation noise of both series (< 0.16)
# The first peak's time is when the pressure first reaches this fraction of the first peak
# (metrics.peak_reached), not when it is largest: after the filter, a simulated P1 ripples by
# 1.6-3.5% (std) of its plateau, so on a curve whose first peak is no higher than its plateau
# the time of the max jumps by up to the window's length (1) with the ripple, where this one
# stays on the rise.  1 - 0.95 is twice the ripple's typical std (docs/validation.md).
PEAK_FRACTION = 0.95
WINDOWS = {"H1": (0.0, 8.0), "H2": (0.0, 8.0), "P1": (2.0, 7.3), "P2": (3.0, 7.5)}  # t sqrt(g/H)

TOLERANCES = {
    # the agreement published codes reach on the same metrics, computed by the same functions
    # on the same windows (docs/validation.md lists every number)
    "height_nrmse": Tolerance(0.27, "water height RMS error over Zhou's range, t sqrt(g/H) in [0, 8]: "
                              "Abdolmaleki et al.'s Fluent VOF scores 0.22 (H1) and 0.27 (H2) against the "
                              "aligned Zhou curves (no SPH height curves were found)"),
    "height_max": Tolerance(0.75, "largest height error over Zhou's range: the returning plunging wave passes "
                            "the gauges at a time sensitive to everything; Fluent scores 0.49 and 0.73"),
    "arrival": Tolerance(0.25, "first arrival at a gauge (t sqrt(g/H), sim - Zhou): Fluent arrives 0.14 "
                         "(H1) and 0.19 (H2) late; the alignment itself is uncertain by ~0.06"),
    "p1_nrmse": Tolerance(0.25, "P1 RMS error over the experiment's range, t sqrt(g/H) in [2, 7.3]: Marrone "
                          "et al.'s delta-SPH (H/dx = 40-320) scores 0.18-0.21 against Buchner and 0.15-0.18 "
                          "against Zhou; the two digitisations of Buchner differ by 0.06"),
    "p1_max": Tolerance(0.55, "P1 largest error over the range: delta-SPH reaches 0.43-0.45 (Buchner) and "
                        "0.44-0.52 (Zhou), at the second peak near t sqrt(g/H) = 6"),
    "p2_nrmse": Tolerance(0.30, "P2 RMS error over Buchner's (small: 0.26) range in [3, 7.5]: delta-SPH "
                          "scores 0.14-0.29"),
    "p2_max": Tolerance(1.0, "P2 largest error over the range: delta-SPH reaches 0.64-0.98"),
    "peak": Tolerance(0.25, "first impact peak magnitude, (sim - exp)/exp: impact peaks repeat to about "
                      "20-30% between identical experiments (Lobovsky et al. 2014); delta-SPH is within 3%"),
    "peak_time": Tolerance(0.25, "time at which P1 first reaches 95% of its first impact peak (t sqrt(g/H), "
                           "sim - exp): delta-SPH (H/dx = 40, 80, 320) is 0.07-0.12 late against Buchner and "
                           "0.02-0.07 against Zhou"),
}

# Rows that fail for a stated reason (sphval.known): still measured and shown failing
KNOWN_FAILURES = (
    known.rows("default", "P1 pressure p/(rho g H)", [("Buchner 2002 P1", "first peak time (95% reached), sim - exp")],
               "the simulated first impact loads the wall below the sensor's face: P1 rises to a plateau, "
               "with no first peak above it, 0.30 late",
               "at y = 0.16 m De Courcy et al. (2024, CMAME 420, 116700) delta-SPH and TrixiParticles' WCSPH "
               "(H/dx = 400) read within 0.07 of sph2d at t sqrt(g/H) = 2.8-5.0, where Buchner's P1 is 0.1-0.6 "
               "higher; Abdolmaleki et al.'s Fluent VOF has no first peak either (docs/validation.md)")
    + known.rows("coarse", "P1 pressure p/(rho g H)",
                 [(ref, met) for ref in ("Buchner 2002 P1", "Zhou 1999 P")
                  for met in ("nrmse", "max_error", "first peak time (95% reached), sim - exp")],
                 "at H/dx = 30 the tongue reaching the wall is two particles thick and the sensor's particles "
                 "go into tension before the impact",
                 "the rows pass at the default resolution (H/dx = 60) but for the peak time above; the "
                 "published delta-SPH runs (Marrone et al. 2011, reference_data) start at H/dx = 40")
    + known.rows("coarse", "H2 height h/H", [("Zhou 1999 H2", "nrmse")],
                 "at H/dx = 30 the returning wave at t sqrt(g/H) > 7 is too thick (0.9 against 0.5)",
                 "passes at the default resolution; Fluent VOF scores 0.265 against the same curve")
)


def check(params: Mapping) -> List[str]:
    H, L, T = float(params["H"]), float(params["L"]), float(params["tank_length"])
    top = float(params["tank_height"])
    out = []
    if L >= T:
        out.append(f"L = {L:g} m: the column must be shorter than the tank (tank_length = {T:g} m)")
    if top <= H:
        out.append(f"tank_height = {top:g} m must exceed the column height H = {H:g} m")
    for k in ("H1_x", "H2_x"):
        out.append(common.inside(k, float(params[k]), 0.0, T))
    size = float(params["sensor_size"])
    for k in ("P1_y", "P2_y"):
        out.append(common.inside(k, float(params[k]), size, top))
    out.append(common.inside("profile_top", float(params["profile_top"]), 0.0, top))
    return [c for c in out if c]


def _dx(params) -> float:
    return float(params["H"]) / int(params["H_over_dx"])


def _stack(params) -> np.ndarray:
    """The y0 of the stacked gauges of one line: from h up to the wall top, every
    gauge_spacing dx."""
    dx = _dx(params)
    h = float(params["h_over_dx"]) * dx
    return np.arange(h, float(params["tank_height"]), float(params["gauge_spacing"]) * dx)


SENSORS = ("P1", "P2")


def sensor_face(params: Mapping, name: str) -> np.ndarray:
    """The heights of the probes of one wall sensor: sensor_points evenly over its face
    [P_y - sensor_size, P_y] (the middle of each of as many equal stretches).  The face is
    below P_y, not centred on it, as in Adami, Hu & Adams (2012), who place the numerical
    sensor so after Greco (2001) showed the shift agrees better and reported the measurement's
    uncertainties (their note, as quoted in TrixiParticles' validation set-up)."""
    top, size, n = float(params[f"{name}_y"]), float(params["sensor_size"]), int(params["sensor_points"])
    return top - size + size * (np.arange(n) + 0.5) / n


def wall_profile(params: Mapping) -> Dict[str, float]:
    """The wall-profile probes, name -> height: profile_points evenly over [0, profile_top] (the
    middle of each of as many equal stretches), on the impacted wall at the sensors' inset."""
    top, n = float(params["profile_top"]), int(params["profile_points"])
    return {f"W_{k:02d}": top * (k + 0.5) / n for k in range(n)}


PROFILE_TIMES = (2.6, 2.7, 2.8, 3.0, 3.3)  # t sqrt(g/H): the first impact's rise, Buchner's first peak, the plateau


def sensor_mean(readings: np.ndarray) -> np.ndarray:
    """A sensor's reading from its probes' (samples x probes): the mean over its face, a dry
    probe (NaN: no fluid in its support) counting as 0, the gauge pressure of the air, and so
    does a face that is dry all over: a transducer in air reads 0, not nothing.  (Leaving the
    dry samples out would let the moving average carry the first wet samples half a window
    back in time, and let a late arrival escape the curve metrics.)"""
    return np.nan_to_num(np.asarray(readings, dtype=float), nan=0.0).mean(axis=1)


def build(params: Mapping, plugins=None, plugin_params=None):
    H, g, tscale, _ = common.scales(params, "H")
    dx = _dx(params)
    h = float(params["h_over_dx"]) * dx
    layers = int(params["layers"])
    top = float(params["tank_height"])
    bx, by, length = common.tank(float(params["tank_length"]), top, dx, layers)
    fx, fy, _, height = common.block(0.0, float(params["L"]), H, dx)
    xp = length - float(params["probe_inset"]) * h
    sup = float(params["probe_support"])
    probes = {f"{name}_{k:02d}": (xp, float(y), sup) for name in SENSORS
              for k, y in enumerate(sensor_face(params, name))}
    probes["P1_point"] = (xp, float(params["P1_y"]), sup)
    probes.update({name: (xp, y, sup) for name, y in wall_profile(params).items()})
    gauges = {}
    for name in ("H1", "H2"):
        x = float(params[f"{name}_x"])
        for k, y0 in enumerate(_stack(params)):
            gauges[f"{name}_{k:03d}"] = (x, float(y0), top)
    margin = (layers + 2) * dx
    return common.assemble(
        params, (bx, by), (fx, fy), dx, height,
        domain=(-margin, length + margin, -margin, top + 2 * H),
        t_end=float(params["t_end"]) * tscale, output_interval=float(params["output_interval"]) * tscale,
        probe_interval=float(params["probe_interval"]) * tscale, pressure_probes=probes, height_gauges=gauges,
        title=f"dam break on a wall (Zhou/Buchner), H = {H:g} m, H/dx = {params['H_over_dx']}",
        plugins=plugins, plugin_params=plugin_params, wall_normals=common.tank_normals(bx, by, length))


def wet_stretches(y0: np.ndarray, readings: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """From stacked gauges on one line (starting heights y0, ascending; readings of shape
    samples x gauges, each the height of the continuous water above its y0, 0 when dry
    there): (wetted length, first layer, top) per sample.  The wetted length is the total
    length of the union of the wet stretches [y0_k, y0_k + reading_k] plus the part below
    the lowest gauge when it is wet (what a wave wire measures: air below a plunging jet is
    not water); the first layer is the lowest gauge's water height (the floor's continuous
    layer); the top is the highest wet point."""
    r = np.nan_to_num(np.asarray(readings, dtype=float), nan=0.0)
    y0 = np.asarray(y0, dtype=float)
    n = r.shape[0]
    wet = r > 0
    first = np.where(wet[:, 0], y0[0] + r[:, 0], 0.0)
    total = first.copy()
    reach = first.copy()  # the highest point covered so far
    top = first.copy()
    for k in range(1, y0.size):
        lo = np.full(n, y0[k])
        hi = lo + r[:, k]
        w = wet[:, k]
        add = np.where(w, np.maximum(hi - np.maximum(lo, reach), 0.0), 0.0)
        total += add
        reach = np.where(w, np.maximum(reach, hi), reach)
        top = np.where(w, np.maximum(top, hi), top)
    return total, first, top


def zhou_time_offset(params: Mapping) -> Dict[str, float]:
    """The clock shift of Zhou's curves: Zhou's raw time of the first impact at y = 0.16 m
    minus Buchner's P1 time of the same event (the first time the pressure reaches
    IMPACT_LEVEL rho g H), Buchner's P1 being timed from the gate release (Marrone et al.
    2011, TrixiParticles).  The second impact peak checks it."""
    H, g, tscale, pscale = common.scales(params, "H")
    z = _REF["Zhou 1999 P"].load().to_numpy()
    b = _REF["Buchner 2002 P1"].load().to_numpy()
    t_zhou = crossing_time(z[:, 0], z[:, 1] / pscale, IMPACT_LEVEL)
    T_buch = crossing_time(b[:, 0], b[:, 1], IMPACT_LEVEL)
    offset = t_zhou - T_buch * tscale
    # cross-check: the second (larger) peak, after the first impact has passed
    pz, tz = peak(z[:, 0], z[:, 1] / pscale, t_zhou + 2.5 * tscale, t_zhou + 4.0 * tscale)
    pb, tb = peak(b[:, 0], b[:, 1], T_buch + 2.5, T_buch + 4.0)
    return dict(offset_s=offset, zhou_impact_raw_s=t_zhou, buchner_impact_T=T_buch,
                second_peak_zhou_T=(tz - offset) / tscale, second_peak_buchner_T=tb,
                second_peak_zhou=pz, second_peak_buchner=pb)


def zhou_aligned(key: str, params: Mapping) -> pd.DataFrame:
    """A Zhou curve in t sqrt(g/H) on the experiment's clock, and h/H or p/(rho g H)."""
    H, g, tscale, pscale = common.scales(params, "H")
    off = zhou_time_offset(params)["offset_s"]
    d = _REF[key].load().to_numpy()
    y = d[:, 1] / (pscale if key.endswith(" P") else H)
    return pd.DataFrame({"T": (d[:, 0] - off) / tscale, "y": y})


def acoustic_period(params: Mapping) -> float:
    """The period 4H/c0 of the water column's quarter-wave acoustic mode, in sqrt(H/g): the
    ripple of the weakly-compressible model.  Water's own sound speed, 1480 m/s, is about 30
    times c0 = 20 sqrt(gH) at H = 0.6 m: the experiment's mode is 30 times faster (1.6 ms)."""
    H, g, tscale, _ = common.scales(params, "H")
    return 4.0 * H / common.sound_speed(params, H) / tscale


def analyse(out_h5: str, params: Mapping) -> Dict[str, pd.DataFrame]:
    H, g, tscale, pscale = common.scales(params, "H")
    pr = analysis.probes(out_h5)
    T = pr.time / tscale
    heights = pd.DataFrame({"t_s": pr.time, "T": T})
    y0 = _stack(params)
    for name in ("H1", "H2"):
        cols = [f"{name}_{k:03d}" for k in range(y0.size)]
        total, first, top = wet_stretches(y0, pr.height[cols].to_numpy())
        heights[f"{name}_h_over_H"] = total / H
        heights[f"{name}_first_layer_over_H"] = first / H
        heights[f"{name}_top_over_H"] = top / H
    width = float(params["pressure_filter"]) * acoustic_period(params)
    pressure = pd.DataFrame({"t_s": pr.time, "T": T})
    n = int(params["sensor_points"])
    raws = {name: sensor_mean(pr.pressure[[f"{name}_{k:02d}" for k in range(n)]].to_numpy()) for name in SENSORS}
    raws["P1_point"] = sensor_mean(pr.pressure[["P1_point"]].to_numpy())
    for name, raw in raws.items():
        pressure[f"{name}_raw"] = raw / pscale
        pressure[name] = moving_average(T, raw / pscale, width)
    wall = pd.DataFrame({"t_s": pr.time, "T": T})
    for name in wall_profile(params):  # filtered as the sensors are, a dry probe reading 0
        wall[name] = moving_average(T, sensor_mean(pr.pressure[[name]].to_numpy()) / pscale, width)
    return {"heights": heights, "pressure": pressure, "wall": wall}


def metrics(series: Mapping[str, pd.DataFrame], params: Mapping, resolution: str) -> List[dict]:
    hs, ps = series["heights"], series["pressure"]
    rows = []
    level = float(params["arrival_level"])
    for name in ("H1", "H2"):
        z = zhou_aligned(f"Zhou 1999 {name}", params)
        key = f"Zhou 1999 {name}"
        rows += curve_rows(NAME, resolution, f"{name} height h/H", key, hs["T"], hs[f"{name}_h_over_H"],
                           z["T"], z["y"], WINDOWS[name], TOLERANCES["height_nrmse"], TOLERANCES["height_max"])
        t_sim = crossing_time(hs["T"], hs[f"{name}_h_over_H"], level)
        t_exp = crossing_time(z["T"], z["y"], level)
        rows.append(row(NAME, resolution, f"{name} height h/H", key, f"arrival T (h = {level:g} H), sim - exp",
                        t_sim - t_exp, TOLERANCES["arrival"], sim=t_sim, ref=t_exp, unit="t sqrt(g/H)"))
    p1_refs = [("Buchner 2002 P1", _REF["Buchner 2002 P1"].load().to_numpy()),
               ("Zhou 1999 P", zhou_aligned("Zhou 1999 P", params).to_numpy())]
    for key, ref in p1_refs:
        rows += curve_rows(NAME, resolution, "P1 pressure p/(rho g H)", key, ps["T"], ps["P1"], ref[:, 0],
                           ref[:, 1], WINDOWS["P1"], TOLERANCES["p1_nrmse"], TOLERANCES["p1_max"])
        T_imp = crossing_time(ref[:, 0], ref[:, 1], IMPACT_LEVEL)
        pe, te = peak_reached(ref[:, 0], ref[:, 1], T_imp, T_imp + 1.0, PEAK_FRACTION)
        T_sim = crossing_time(ps["T"], ps["P1"], IMPACT_LEVEL)
        p_s, t_s = peak_reached(ps["T"], ps["P1"], T_sim, T_sim + 1.0, PEAK_FRACTION)
        rows.append(row(NAME, resolution, "P1 pressure p/(rho g H)", key, "first peak, (sim - exp) / exp",
                        (p_s - pe) / pe, TOLERANCES["peak"], sim=p_s, ref=pe, unit="p/(rho g H)"))
        rows.append(row(NAME, resolution, "P1 pressure p/(rho g H)", key, "first peak time (95% reached), sim - exp",
                        t_s - te, TOLERANCES["peak_time"], sim=t_s, ref=te, unit="t sqrt(g/H)"))
    b2 = _REF["Buchner 2002 P2"].load().to_numpy()
    rows += curve_rows(NAME, resolution, "P2 pressure p/(rho g H)", "Buchner 2002 P2", ps["T"], ps["P2"],
                       b2[:, 0], b2[:, 1], WINDOWS["P2"], TOLERANCES["p2_nrmse"], TOLERANCES["p2_max"])
    return rows


def SNAPSHOTS(params: Mapping) -> List[float]:
    _, _, tscale, _ = common.scales(params, "H")
    return [T * tscale for T in (1.5, 3.0, 5.7)]


def figures_for(runs, outdir: str) -> List[tuple]:
    from sphval import figures  # matplotlib only when drawing

    runs = sorted([r for r in runs if r.ok], key=lambda r: list(RESOLUTIONS).index(r.resolution))
    if not runs:
        return []
    params = runs[0].params
    headline = next((r for r in runs if r.resolution == "default"), runs[-1])  # the dashed extras
    out = []
    for name, x in (("H1", params["H1_x"]), ("H2", params["H2_x"])):
        fig, ax = figures.new(f"Water height at {name} (x = {float(x):g} m)", "t sqrt(g/H)", "h / H")
        ab = _REF[f"Abdolmaleki 2004 {name}"].load()
        figures.other_code(ax, ab.iloc[:, 0], ab.iloc[:, 1], _REF[f"Abdolmaleki 2004 {name}"].label)
        z = zhou_aligned(f"Zhou 1999 {name}", params)
        figures.experiment(ax, z["T"], z["y"], _REF[f"Zhou 1999 {name}"].label, 0)
        for r in runs:
            h = r.series("heights")
            figures.simulation(ax, h["T"], h[f"{name}_h_over_H"], f"sph2d wetted length ({r.resolution_text})",
                               r.resolution, figures.SIM_COLOURS[0])
        hh = headline.series("heights")
        ax.plot(hh["T"], hh[f"{name}_first_layer_over_H"], lw=0.8, ls="--", color=figures.SIM_COLOURS[1],
                label=f"sph2d first layer only ({headline.resolution_text})")
        ax.set_xlim(0, float(params["t_end"]))
        ax.set_ylim(0, 1.0)
        out.append((figures.save(fig, f"{outdir}/dam_break_wall_{name}.png"),
                    f"Water height h/H at {name} against t sqrt(g/H): Zhou et al. (markers, on the experiment's "
                    "clock), sph2d's wetted length along the gauge line (lines) and its continuous first layer "
                    "only (dashed: misses the plunging wave's jet), Fluent VOF thin grey."))
    for name, yy in (("P1", params["P1_y"]), ("P2", params["P2_y"])):
        lo = float(yy) - float(params["sensor_size"])
        fig, ax = figures.new(f"Pressure on the impacted wall, {name}: sensor over y = {lo:.3g}-{float(yy):g} m",
                              "t sqrt(g/H)", "p / (rho g H)")
        m = _REF[f"Marrone 2011 {name}"].load()
        figures.other_code(ax, m.iloc[:, 0], m.iloc[:, 2], _REF[f"Marrone 2011 {name}"].label + ", H/dx = 40")
        if name == "P1":
            ab = _REF["Abdolmaleki 2004 P"].load()
            ax.plot(ab.iloc[:, 0], ab.iloc[:, 1], lw=0.7, ls=":", color="0.5", label=_REF["Abdolmaleki 2004 P"].label)
            z = zhou_aligned("Zhou 1999 P", params)
            figures.experiment(ax, z["T"], z["y"], _REF["Zhou 1999 P"].label, 1, "0.35")
        b = _REF[f"Buchner 2002 {name}"].load()
        figures.experiment(ax, b.iloc[:, 0], b.iloc[:, 1], _REF[f"Buchner 2002 {name}"].label, 0)
        for r in runs:
            p = r.series("pressure")
            figures.simulation(ax, p["T"], p[name], f"sph2d ({r.resolution_text}, filtered)", r.resolution,
                               figures.SIM_COLOURS[0])
        if name == "P1":
            p = headline.series("pressure")
            ax.plot(p["T"], p["P1_point"], lw=0.8, ls="--", color=figures.SIM_COLOURS[1],
                    label=f"sph2d at the point y = {float(yy):g} m, no metric ({headline.resolution_text})")
        ax.set_xlim(1.5, float(params["t_end"]))
        ax.set_ylim(-0.3, 1.6 if name == "P1" else 0.8)
        out.append((figures.save(fig, f"{outdir}/dam_break_wall_{name}.png"),
                    f"Wall pressure p/(rho g H) at {name} against t sqrt(g/H): experiments as markers (Zhou on the "
                    "experiment's clock), sph2d as lines (the mean of MLS pressures a little inside the fluid over "
                    "the sensor's face, below its nominal height as in Adami et al. 2012, moving average over "
                    "one acoustic period 4H/c0 of the model's column), delta-SPH and Fluent thin grey; for P1 "
                    "also sph2d at the nominal height alone (dashed, no metric)."))
    wall = headline.series("wall")
    if wall is not None:
        out.append(_profile_figure(headline, wall, outdir))
    return out


def _profile_figure(run, wall: pd.DataFrame, outdir: str) -> tuple:
    """The pressure along the impacted wall at PROFILE_TIMES (one run), the P1 sensor's face
    shaded, and Buchner's P1 at the same instants drawn at the face's middle."""
    from sphval import figures

    params = run.params
    probes = wall_profile(params)
    y = list(probes.values())
    top, size = float(params["P1_y"]), float(params["sensor_size"])
    b = _REF["Buchner 2002 P1"].load().to_numpy()
    fig, ax = figures.new(f"Pressure along the impacted wall during the first impact ({run.resolution_text})",
                          "p / (rho g H)", "y (m)")
    ax.axhspan(top - size, top, color="0.9", zorder=0, label=f"P1 sensor face, y = {top - size:.3g}-{top:g} m")
    for k, T in enumerate(PROFILE_TIMES):
        colour = figures.SIM_COLOURS[k % len(figures.SIM_COLOURS)]
        p = [np.interp(T, wall["T"], wall[name]) for name in probes]
        ax.plot(p, y, color=colour, lw=1.4, label=f"sph2d, t sqrt(g/H) = {T:g}")
        ax.plot([np.interp(T, b[:, 0], b[:, 1])], [top - 0.5 * size], "o", mfc="none", mec=colour, ms=6,
                mew=1.2, zorder=5)
    ax.plot([], [], "o", mfc="none", mec="k", label="Buchner 2002 P1 at the same instant (drawn mid-face)")
    ax.set_ylim(0, float(params["profile_top"]))
    return (figures.save(fig, f"{outdir}/dam_break_wall_P1_profile.png"),
            "Where the first impact's load sits: sph2d's pressure along the impacted wall (MLS probes at the "
            "sensors' inset, filtered as P1) at five instants of the rise, against the P1 sensor's face (shaded) "
            "and Buchner's P1 at the same instants (circles, same colours). docs/validation.md, Known failures, "
            "compares the pressure at y = 0.16 m with two other SPH codes.")


def snapshot_figure(run, outdir: str):
    from sphval import figures

    H, g, tscale, pscale = common.scales(run.params, "H")
    T = float(run.params["tank_length"])
    return figures.snapshots(
        run.out_h5, SNAPSHOTS(run.params), f"{outdir}/dam_break_wall_snapshots.png",
        f"Dam break on a wall ({run.resolution_text}): particles coloured by p / (rho g H)",
        lambda t: f"t sqrt(g/H) = {t / tscale:.2f}", pscale, "p / (rho g H)", (-0.05, T / H + 0.05),
        (-0.05, float(run.params["tank_height"]) / H), length_scale=H, length_label="x / H", y_label="y / H")

"""Stability where the shading methods fail (glsl_fixedfunc.tools.stability).

Each measurement of ``glsl-fixedfunc stability`` with small parameters, and the
bounds its figures must keep: lost highlights, temporal stability, unnormalized
normals against the truth and against Mesa, numerical edge cases, continuity.
The bounds were chosen from measurements (llvmpipe, Mesa 22.3) with a margin;
each test's docstring gives the measured figures.
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest

from glsl_fixedfunc.cli import build_parser, main
from glsl_fixedfunc.tools import stability
from glsl_fixedfunc.verify.analytic import AnalyticRenderer
from glsl_fixedfunc.verify.reference import ReferenceRenderer

with tempfile.TemporaryDirectory() as _d:
    EDGE_CASES = [c.name for c in stability.edge_cases(Path(_d))]


@pytest.fixture(scope="module")
def analytic():
    with AnalyticRenderer() as a:
        yield a


@pytest.fixture(scope="module")
def reference():
    with ReferenceRenderer() as r:
        yield r


# ------------------------------------------------------------ lost highlights


@pytest.fixture(scope="module")
def highlights(renderer, analytic):
    return stability.lost_highlights(
        renderer, analytic, (0, 1, 3, 5), quad_cells=(1, 4, 16, 64), size=96
    )


@pytest.mark.parametrize("case", ["sphere", "quad"])
def test_phong_captures_the_highlight_at_every_level(highlights, case):
    """Measured: 1.000-1.004 on the sphere (the interpolated, renormalized normal
    passes through the half vector inside the face), 1.000 on the quad (exact)."""
    phong = highlights[case]["modes"]["phong"]["peak_ratio"]
    assert all(0.95 <= p <= 1.02 for p in phong), phong


@pytest.mark.parametrize("case", ["sphere", "quad"])
def test_gouraud_loses_the_highlight_and_recovers_with_tessellation(highlights, case):
    """Measured sphere 0.000, 0.033, 0.808, 0.990; quad 0.000, 0.290, 0.919, 0.989:
    the vertices around the peak see (n.h)^50 of a normal 37 degrees (sphere) or
    56 degrees (quad) away."""
    g = highlights[case]["modes"]["gouraud"]["peak_ratio"]
    assert g[0] <= 0.05, g
    assert all(b >= a - 1e-3 for a, b in zip(g, g[1:])), f"not rising: {g}"
    assert g[-1] >= 0.97, g


def test_renormalization_is_what_keeps_phongs_peak(highlights):
    """Without renormalization the interpolated normal at the face centre is the
    mean of three unit normals, of length l, and the peak is l^50: exactly
    Gouraud's loss (the three vertices are symmetric about the centre)."""
    e = highlights["sphere"]
    raw = e["phong_unrenormalized_peak_ratio"]
    gouraud = e["modes"]["gouraud"]["peak_ratio"]
    assert raw[0] < 0.01
    assert np.allclose(raw, gouraud, atol=0.01), (raw, gouraud)
    assert raw[-1] > 0.95


def test_flat_spreads_the_highlight_over_the_face(highlights):
    """On the sphere the face facing the half vector has n.h = 1 everywhere: flat
    shading shows the full peak over the whole face (measured 3.49 times the
    truth's integrated highlight at 20 triangles); on the quad the provoking
    vertex is far from the peak and flat loses it like Gouraud."""
    sphere = highlights["sphere"]["modes"]["flat"]
    assert min(sphere["peak_ratio"]) >= 0.95
    assert sphere["energy_ratio"][0] >= 2.0
    assert abs(sphere["energy_ratio"][-1] - 1.0) <= 0.05
    assert highlights["quad"]["modes"]["flat"]["peak_ratio"][0] <= 0.05


# ------------------------------------------------------------------- temporal


@pytest.fixture(scope="module")
def motion(renderer, analytic):
    return stability.temporal(renderer, analytic, frames=31, step_deg=1.0, size=64)


@pytest.mark.parametrize("what", ["light", "object"])
def test_phong_peak_is_steadier_than_gouraud(motion, what):
    """Largest frame-to-frame peak change, measured: moving light Phong 0.0033
    (the truth's own 0.0034) vs Gouraud 0.019; moving object 0.0005 vs 0.045."""
    s = motion[what]["summary"]
    assert s["phong"]["max_step_change"] * 3 < s["gouraud"]["max_step_change"], s
    assert s["phong"]["mean_step_change"] * 3 < s["gouraud"]["mean_step_change"], s
    assert s["phong"]["max_step_change"] <= s["truth"]["max_step_change"] + 0.002


@pytest.mark.parametrize("what", ["light", "object"])
def test_phong_tracks_the_true_peak_and_gouraud_pops(motion, what):
    """Measured: Phong within 0.003 of the true peak in every frame; Gouraud's peak
    swings over 0.21-0.22 (truth: 0.013 for the moving light, 0 for the turning
    sphere) and is up to 0.30 below the truth."""
    s = motion[what]["summary"]
    assert s["phong"]["max_peak_error"] <= 0.01
    assert s["phong"]["peak_range"] <= s["truth"]["peak_range"] + 0.005
    assert s["gouraud"]["peak_range"] >= 0.1
    assert s["gouraud"]["max_peak_error"] >= 0.1
    assert len(motion[what]["peak"]["gouraud"]) == 31


# -------------------------------------------------------------------- normals


@pytest.fixture(scope="module")
def scaled_normals(renderer, analytic, oracle):
    return stability.normals(renderer, analytic, oracle, size=64)


@pytest.mark.parametrize(
    "key", [f"{s} / {n}" for s in stability.SCALINGS for n in ("none", "normalize", "rescale")]
)
def test_normals_agree_with_mesa(scaled_normals, key):
    """At most 1 LSB on 99.9 % of the pixels and identical coverage, flat and
    Gouraud (measured: 0 LSB everywhere), and the same brightness."""
    c = scaled_normals["cases"][key]
    for mode in stability.FIXED_MODES:
        w = c["agreement"][mode]
        assert w["coverage_diff"] == 0, w
        assert w["share_over_1"] <= 0.001, w
        assert abs(c["ours"][mode]["ratio"] - c["mesa"][mode]["ratio"]) <= 0.005
    for mode in stability.MODES:
        assert c["ours"][mode]["finite"]


@pytest.mark.parametrize(
    "key", [f"{s} / {n}" for s in stability.SCALINGS for n in ("none", "normalize", "rescale")]
)
def test_normals_follow_the_spec_for_their_mode(scaled_normals, key):
    """Against the analytic sphere lit with the same normalize mode, every mode is
    within tessellation error (measured mean 0.03-1.2 LSB); a uniform scale gives
    the predicted factor (1 / s without normalization, 1 with either mode)."""
    c = scaled_normals["cases"][key]
    for mode in stability.MODES:
        assert c["ours"][mode]["vs_spec_mean_error_lsb"] <= 2.0, c["ours"][mode]
    expected = c["expected_factor"]
    if expected is not None:
        for mode in stability.MODES:
            assert abs(c["ours"][mode]["ratio"] / expected - 1.0) <= 0.01, c["ours"][mode]


def test_unnormalized_normals_too_bright_and_too_dark(scaled_normals):
    """Uniform 0.5 without normalization doubles n.L (measured 1.997 Gouraud),
    uniform 2 halves it (0.499); a scale of 0.5 along z is too bright without
    normalization (1.67) and too dark with GL_RESCALE_NORMAL (0.84), which only
    fixes uniform scales; GL_NORMALIZE is right everywhere."""
    cases = scaled_normals["cases"]

    def ratio(key: str, mode: str = "gouraud") -> float:
        return cases[key]["ours"][mode]["ratio"]

    for mode in stability.MODES:
        assert 1.97 <= ratio("uniform 0.5 / none", mode) <= 2.03
        assert 0.49 <= ratio("uniform 2 / none", mode) <= 0.51
    assert ratio("non-uniform (1, 1, 0.5) / none") >= 1.5
    assert ratio("non-uniform (1, 1, 0.5) / rescale") <= 0.9
    assert 1.05 <= ratio("non-uniform (1, 0.5, 1) / rescale") <= 1.3
    for key, c in cases.items():
        if c["normalize"] == "normalize":
            for mode in stability.MODES:
                assert abs(ratio(key, mode) - 1.0) <= 0.01, key
        # Mesa is too bright or too dark by the same factor
        assert abs(c["mesa"]["gouraud"]["ratio"] - ratio(key)) <= 0.005, key


# ------------------------------------------------------------ numerical edges


@pytest.fixture(scope="module")
def edges(renderer, reference, analytic, oracle):
    return stability.numerical_edges(renderer, reference, analytic, oracle, size=48)


def test_edge_cases_cover_the_issue(edges):
    names = " ".join(edges["cases"])
    for word in (
        "shininess 0",
        "shininess 128",
        "n.L = 0",
        "zero-area",
        "sliver",
        "zero-length normals",
        "light at a vertex",
        "spot cutoff",
        "fog start = end",
        "coordinates at 0.0001",
        "coordinates at 10000",
        "near/far ratio 1e6",
    ):
        assert word in names, word
    assert isinstance(edges["mesh_vn_normals_honoured"], bool)


@pytest.mark.parametrize("name", EDGE_CASES)
def test_edge_case(edges, name):
    """No NaN or Inf in the float color or the depth of any mode; the spec's image
    (float64 reference, or the exact plane for Phong where a light lies in the
    plane) within 1 LSB on 99.9 % of pixels with identical coverage, and the
    case's closed form; Mesa's image where Mesa defines the result."""
    c = edges["cases"][name]
    for mode, rec in c["modes"].items():
        if "error" in rec:
            assert rec["error"], f"{mode}: drawn where a clear error was expected"
            assert "NaN" in rec["error"] or "finite" in rec["error"]
            continue
        assert rec["finite"], f"{mode}: NaN or Inf in the float target"
        assert rec["enough_covered"], f"{mode}: {rec['covered']} pixels: the case is not reached"
        assert rec["spec"]["agrees"], (mode, rec["spec"])
        if "closed_form" in rec:
            assert rec["closed_form"]["passed"], (mode, rec["closed_form"])
        if "vs_unit_scale" in rec:
            assert rec["vs_unit_scale"]["agrees"], (mode, rec["vs_unit_scale"])
        if "mesa" in rec and c["mesa_expectation"] == "defined":
            assert rec["mesa"]["status"] == "agrees", (mode, rec["mesa"])
    assert c["ok"]


def test_every_edge_case_passes(edges):
    assert edges["ok"], [n for n, c in edges["cases"].items() if not c["ok"]]


def test_mesa_departures_are_recorded_not_counted(edges):
    """Shininess 0 with an attenuated light is the documented departure (Mesa's
    (n.L)^(n.L)); a light at a vertex with attenuation makes Mesa's distance
    NaN-derived. Both are recorded with their figures, and the renderer still
    gives the spec's image there."""
    known = edges["cases"]["shininess 0, attenuated light"]
    for mode in stability.FIXED_MODES:
        m = known["modes"][mode]["mesa"]
        assert m["status"] in ("agrees",) or m["status"].startswith("known departure")
        assert known["modes"][mode]["spec"]["agrees"]
    undefined = edges["cases"]["light at a vertex, attenuated"]
    for mode in stability.FIXED_MODES:
        m = undefined["modes"][mode]["mesa"]
        assert m["status"] == "agrees" or m["status"].startswith("undefined in Mesa")
    assert known["ok"] and undefined["ok"]


# ----------------------------------------------------------------- continuity


@pytest.fixture(scope="module")
def smooth(renderer):
    return stability.continuity(renderer, deltas=(1e-3, 1e-2), size=64)


def test_continuity_within_the_derivative_bounds(smooth):
    """Every change is at most bound * delta + float noise, where the bound is the
    largest derivative of equation 2.2 (lipschitz_bounds). Measured per unit
    against the bound: light direction 0.91-1.02 / 2.35, point light 0.31-0.35 /
    0.81, diffuse 1.00 / 1, specular 0.96-1.00 / 1, shininess 0.0045 / 0.0046."""
    assert smooth["ok"]
    for mode, per in smooth["modes"].items():
        for name, rows in per.items():
            for row in rows:
                assert row["coverage_diff"] == 0, (mode, name, row)
                assert row["max_change"] <= row["bound_per_unit"] * row["delta"] + 2e-6, (
                    mode,
                    name,
                    row,
                )
                # the 8-bit image moves by at most the float change plus one rounding
                assert row["max_change_lsb"] <= math.ceil(row["max_change"] * 255) + 1


def test_continuity_is_linear_in_the_perturbation(smooth):
    """The change per unit of perturbation is the same at 1e-3 and 1e-2 (measured
    within 1 %): no step, no threshold, in any mode."""
    for mode, per in smooth["modes"].items():
        for name, rows in per.items():
            small, large = rows[0]["change_per_unit"], rows[1]["change_per_unit"]
            assert 0.8 <= small / large <= 1.25, (mode, name, small, large)


def test_lipschitz_bounds_are_the_analytic_maxima():
    b = stability.lipschitz_bounds()
    s = stability.CONTINUITY_MATERIAL.shininess
    phi = np.linspace(0.0, math.pi / 2, 200001)
    slope = np.max(s * np.cos(phi) ** (s - 1.0) * np.sin(phi))
    assert b["light_angle_per_rad"] == pytest.approx(0.4 + 0.5 * slope, rel=1e-6)
    x = np.linspace(1e-9, 1.0, 200001)
    assert b["shininess"] == pytest.approx(0.5 * np.max(-(x**s) * np.log(x)), rel=1e-6)


# ------------------------------------------------------------------------ cli


def test_cli_registers_stability():
    args = build_parser().parse_args(["stability"])
    assert args.out == "stability-out"
    assert args.quick is False
    assert args.handler is stability._cmd_stability


def test_cli_quick_writes_report_and_charts(tmp_path, capsys):
    out = tmp_path / "stab"
    assert main(["stability", "--quick", "--out", str(out)]) == 0
    for name in ("report.json", "lost_highlights.png", "temporal.png", "normals.png"):
        assert (out / name).stat().st_size > 0, name
    report = json.loads((out / "report.json").read_text())
    for section in ("lost_highlights", "temporal", "normals", "numerical_edges", "continuity"):
        assert section in report
    assert report["checks"] and all(report["checks"].values()), report["checks"]
    assert (out / "lost_highlights.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    printed = capsys.readouterr()
    assert "lost highlight" in printed.out and "numerical edges: ok" in printed.out
    # progress on stderr: each measurement as it starts, with the time so far
    lines = printed.err.splitlines()
    assert lines[0].startswith("[0/5]") and lines[0].endswith("lost_highlights ...")
    assert lines[-1].startswith("[5/5]") and lines[-1].endswith("done") and len(lines) == 6


def test_cli_exit_status_1_when_an_edge_case_fails(monkeypatch, tmp_path, capsys):
    fake = {"numerical_edges": {"ok": False, "size": 8, "cases": {}}, "checks": {}}
    monkeypatch.setattr(stability, "run", lambda out, quick, progress: fake)
    assert main(["stability", "--out", str(tmp_path)]) == 1
    assert "FAILED" in capsys.readouterr().out

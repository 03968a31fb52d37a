"""The extraction's static samples (docs/jsbsim.md, "Sampling") are the lift the model makes in
flight at the same alpha, Mach and elevator (issue 19): at zero alpha-dot (a static state's
unbalanced accelerations give JSBSim an alpha-dot, and the model's C_L_adot term a lift the
flight does not have), in the configuration flown (gear up, engines running: the OV-10's gear
and propeller drag, the Fokker 50's propwash lift), the elevator held even where the
flight-control system writes its -deg form (the Short S.23). Each test's aircraft is the light
test aircraft (tests/data/jsbsim/light) with one term added. Needs the `jsbsim` extra."""

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("jsbsim", reason="the jsbsim extra: pip install 'alpha69[jsbsim]'")

from alpha69.sim.world.jsbsim_aircraft import Sampler, extract, format_toml  # noqa: E402

DEG = math.pi / 180
LIGHT = Path(__file__).parent / "data" / "jsbsim" / "light" / "light.xml"
H, MACH = 10000.0, 0.3


def _variant(tmp_path, name: str, axis: str, function: str, fcs: str = "") -> str:
    """The light aircraft with ``function`` added to its ``axis`` (and ``fcs`` to its pitch
    channel), as NAME/NAME.xml."""
    text = LIGHT.read_text().replace('name="light"', f'name="{name}"')
    head = f'<axis name="{axis}">'
    assert head in text
    text = text.replace(head, head + function, 1)
    if fcs:
        text = text.replace("</channel>", fcs + "</channel>", 1)
    d = tmp_path / name
    d.mkdir()
    (d / f"{name}.xml").write_text(text)
    return str(d / f"{name}.xml")


def _clean_cz(alpha):
    """The light aircraft's body-z coefficient: C_L = 0.1 + 4.5 alpha, C_D = 0.02 + 0.8 alpha^2."""
    return -(0.1 + 4.5 * alpha) * np.cos(alpha) - (0.02 + 0.8 * alpha ** 2) * np.sin(alpha)


def _rate_term(name, prop, value):
    return (f'<function name="aero/coefficient/{name}"><product><property>aero/qbar-psf'
            '</property><property>metrics/Sw-sqft</property><property>aero/ci2vel</property>'
            f'<property>{prop}</property><value>{value}</value></product></function>')


def test_static_samples_hold_alpha_dot_at_zero(tmp_path):
    # C_L_adot 20 and C_L_q 10 per rad: a static state at 8 deg has alpha-dot -0.23 rad/s
    # (its lift exceeds the weight), which moved the sampled C_z by 0.019; a pitch-rate
    # sample's alpha-dot is its q, which made C_z_q -30 instead of the model's -10
    xml = _variant(tmp_path, "adot", "LIFT",
                   _rate_term("CLadot", "aero/alphadot-rad_sec", 20.0)
                   + _rate_term("CLq", "velocities/q-aero-rad_sec", 10.0))
    s = Sampler(xml)
    for a in (0.0, 4.0, 8.0, 12.0):
        assert s.sample(H, MACH, a * DEG)["cz"] == pytest.approx(_clean_cz(a * DEG), abs=5e-4)
    d = extract(xml, mach_range=(0.28, 0.32), altitudes=[H])
    assert d["C_z_q"] == pytest.approx(-10.0, abs=0.2)


def test_static_samples_fly_the_flights_configuration(tmp_path):
    # the OV-10's drag reads its gear (down until commanded up) and its propeller at idle
    # (0.07 below 5 % throttle): the flights fly gear up and at power; at 8 deg the sample's
    # C_z moved by 0.12 sin(8 deg) = 0.017 in the parked configuration
    gear = ('<function name="aero/coefficient/CDgear"><product><property>aero/qbar-psf'
            '</property><property>metrics/Sw-sqft</property><property>gear/gear-pos-norm'
            '</property><value>0.05</value></product></function>')
    prop = ('<function name="aero/coefficient/CDprop"><product><property>aero/qbar-psf'
            '</property><property>metrics/Sw-sqft</property><table><independentVar>'
            'fcs/throttle-pos-norm</independentVar><tableData>0.0 0.07\n0.05 0.0\n1.0 0.0'
            '</tableData></table></product></function>')
    s = Sampler(_variant(tmp_path, "parked", "DRAG", gear + prop))
    for a in (0.0, 8.0):
        assert s.sample(H, MACH, a * DEG)["cz"] == pytest.approx(_clean_cz(a * DEG), abs=5e-4)


def test_propwash_lift_sees_the_running_propeller(tmp_path):
    # the Fokker 50's lift reads its propellers' thrust coefficient: with the engines stopped
    # (never started) its static samples saw a windmilling C_T (-1.25) and a lift 0.064 below
    # the flight's (0.6 deg); started, the C_T is the running propeller's (positive)
    wash = ('<function name="aero/force/Lift_propwash"><product><property>aero/qbar-psf'
            '</property><property>metrics/Sw-sqft</property><property>'
            'propulsion/engine[0]/thrust-coefficient</property><value>2.0</value></product>'
            '</function>')
    s = Sampler(_variant(tmp_path, "wash", "LIFT", wash))
    d = s.sample(H, MACH, 4 * DEG)
    ct = s.fdm["propulsion/engine[0]/thrust-coefficient"]
    assert ct > 0.005 and s.fdm["propulsion/engine[0]/propeller-rpm"] > 1000
    assert d["cz"] == pytest.approx(_clean_cz(4 * DEG) - 2.0 * ct * math.cos(4 * DEG),
                                    abs=5e-4)


def test_elevator_held_where_the_fcs_writes_its_degrees(tmp_path):
    # the Short S.23's pitch channel also writes fcs/elevator-pos-deg, which JSBSim keeps as
    # one value with the -rad form the lift reads: driving -rad alone, the flight-control
    # system put it back to the stick's (C_z_de 0, refused)
    deg = ('<pure_gain name="fcs/elevator-deg"><input>fcs/elevator-control</input>'
           '<gain>57.29578</gain><output>fcs/elevator-pos-deg</output></pure_gain>')
    s = Sampler(_variant(tmp_path, "degs", "LIFT", "", fcs=deg))
    base, up = s.sample(H, MACH, 2 * DEG), s.sample(H, MACH, 2 * DEG, de=0.05)
    assert up["de"] == pytest.approx(0.05)
    assert (up["cz"] - base["cz"]) / 0.05 == pytest.approx(-0.4, abs=2e-3)
    assert "C_m_de -1.2 per rad" in s.sf.convention


def test_a_flap_the_fcs_makes_from_the_aileron_is_the_flap_channel(tmp_path):
    # the F-16's lift reads fcs/flaperon-mix-rad, which its flight-control system makes from the
    # aileron (its summer adds both sides: the trailing-edge flap cancels): no flap command
    # moves it, and in flight it moves both ways; it is the trace's flap, its increment sampled
    # with the node held (J-15)
    lift = ("<function name='aero/force/Lift_flaperon'><product><property>aero/qbar-psf</property>"
            "<property>metrics/Sw-sqft</property><property>fcs/flaperon-mix-rad</property>"
            "<value>0.35</value></product></function>")
    mix = ("<pure_gain name='fcs/flaperon-mix-rad'><input>fcs/aileron-cmd-norm</input>"
           "<gain>-0.5</gain></pure_gain>")
    xml = _variant(tmp_path, "flaperon", "LIFT", lift, fcs=mix)
    d = extract(xml, mach_range=(0.28, 0.32), altitudes=[H])
    fl = d["flap"]
    assert fl["both_ways"] and fl["df_ref_deg"] == pytest.approx(10.0)
    # body-z: -0.35 per rad of lift, times cos(alpha) at 0 deg
    assert fl["dcz0"] / math.radians(fl["df_ref_deg"]) == pytest.approx(-0.35, rel=0.02)
    assert "df_deg = [-40, 40]" in format_toml(d)

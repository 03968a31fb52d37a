"""The trim where JSBSim's own cannot find a steady flight (docs/jsbsim.md "The trim",
interpretations J-10, J-11): the engines run in flight before the flight is solved on JSBSim's
forces (JSBSim's trim runs them at a standstill, where a propeller does not spin up), the
throttle searched for level flight, the aileron and rudder balancing a propeller's torque, and
static states that do not depend on the state before. Needs the `jsbsim` extra."""

import math

import pytest

pytest.importorskip("jsbsim", reason="the jsbsim extra: pip install 'alpha69[jsbsim]'")

from alpha69.sim.world import jsbsim_glide as jg  # noqa: E402
from alpha69.sim.world import jsbsim_trim as jt  # noqa: E402
from alpha69.sim.world.jsbsim_model import (has_property, open_model, quiet,  # noqa: E402
                                             set_throttle)

DEG = math.pi / 180


def _flies_steadily(fdm, seconds=1.0):
    """The largest |udot|, |wdot| (ft/s^2) over ``seconds`` of flight from the model's state."""
    worst = 0.0
    with quiet():
        for _ in range(round(seconds / jt.DT)):
            fdm.run()
            worst = max(worst, abs(fdm["accelerations/udot-ft_sec2"]),
                        abs(fdm["accelerations/wdot-ft_sec2"]))
    return worst


def test_the_root_finder_keeps_its_bracket_in_few_steps():
    calls = []

    def line(x):
        calls.append(x)
        return 3.0 * x - 1.0
    assert jg._bisect(line, -1.0, 1.0) == pytest.approx(1 / 3, abs=1e-9)
    assert len(calls) <= 5                    # bisection took 32 to 2^-30
    step = jg._bisect(lambda x: -1.0 if x < 0.3 else 1.0, -1.0, 1.0)   # a jump: still found
    assert step == pytest.approx(0.3, abs=1e-6)
    assert jg._bisect(lambda x: x * x + 1.0, -1.0, 1.0) is None       # no sign change


def test_a_static_state_does_not_depend_on_the_one_before():
    # the X-24B's elevator gain is scheduled on the elevator's own position: two run_ic passes
    # left it at -0.035..-0.190 rad for one command, by the state before; settled, one value
    fdm = jt._setup("x24b", 25000.0, 0.503, 0.0, jt.DT)
    out = []
    with quiet():
        for before in (-1.0, 0.0, 1.0):
            jg._state(fdm, 25000.0, 0.503, 0.29, 0.0, before)
            jg._state(fdm, 25000.0, 0.503, 0.29, 0.0, -0.05)
            out.append(fdm["accelerations/qdot-rad_sec2"])
    assert max(out) - min(out) < 1e-5


def test_the_throttle_moves_flightgears_lever_too():
    # FlightGear moves fcs/throttle-cmd-norm and /controls/engines/engine/throttle from one
    # lever; the P-51D's manifold-pressure hold reads the lever
    fdm = jt._setup("p51d", 6000.0, 0.311, 0.0, jt.DT)
    set_throttle(fdm, 0.6)
    assert fdm["fcs/throttle-cmd-norm"] == pytest.approx(0.6)
    assert has_property(fdm, "/controls/engines/engine/throttle")
    assert fdm["/controls/engines/engine/throttle"] == pytest.approx(0.6)


def test_engines_run_in_flight_give_their_thrust_and_keep_their_fuel():
    # JSBSim's trim, which runs the engines at a standstill, leaves the P-51D's at 790 rpm and
    # 44 lb; run in flight it gives 3,600 lb. The X-24B's rocket gives its 44,800 lb
    # (fuel_freeze starved it: 0 lb) and its tanks are filled back
    fdm, failure, _ = jt._attempt("p51d", 6000.0, 0.311, 0.0, jt.DT)
    assert failure is not None and jg._thrust(fdm) < 100.0
    set_throttle(fdm, 1.0)
    settled, lo, hi = jg.spin_up(fdm, 6000.0, 0.311, jt.DT)
    assert settled and 3000.0 < lo <= hi < 4000.0
    fdm = jt._setup("x24b", 25000.0, 0.356, 0.0, jt.DT)
    def tanks():
        return [fdm[f"propulsion/tank[{i}]/contents-lbs"] for i in range(8)
                if has_property(fdm, f"propulsion/tank[{i}]/contents-lbs")]
    fuel = tanks()
    set_throttle(fdm, 1.0)
    settled, lo, _ = jg.spin_up(fdm, 25000.0, 0.356, jt.DT)
    assert settled and lo > 3 * fdm["inertia/weight-lbs"]
    assert len(fuel) >= 2 and tanks() == pytest.approx(fuel)      # fuel and oxidizer


def test_the_p51d_climbs_steadily_its_torque_balanced():
    # no JSBSim trim (its throttle moves nothing in JSBSim's trim and its propeller does not
    # spin up there); with the engine run in flight: a steady climb at full power (its
    # manifold-pressure hold reads FlightGear's /engines/engine/mp-inhg, 0 here: the throttle
    # stays open), the propeller's torque (pdot -0.7 rad/s^2) held by aileron and rudder
    fdm, tp = jt.trim("p51d", 6000.0, 0.311)
    assert 15.0 < tp.gamma < 30.0
    assert abs(fdm["accelerations/pdot-rad_sec2"]) < 0.01
    assert abs(fdm["accelerations/rdot-rad_sec2"]) < 0.01
    assert abs(tp.aileron_cmd) > 0.1
    assert _flies_steadily(fdm) < jg.HOLD_ACCEL


def test_level_flight_at_the_throttle_its_engines_hold():
    # the Boeing 314's four engines take seconds to reach their thrust (JSBSim's trim: NaN
    # throttle); run in flight, level flight at part throttle
    fdm, tp = jt.trim("Boeing314", 6000.0, 0.287)
    assert 0.5 < tp.throttle < 0.95
    assert abs(tp.gamma) < 0.5
    assert _flies_steadily(fdm) < jg.HOLD_ACCEL


def test_a_turboprop_glides_at_idle_and_is_found_once(monkeypatch):
    # JSBSim 1.3 restarts a turboprop at its idle N1 on the first step after run_ic: the POGO's
    # 60 lb at full throttle became 460 lb within a second; at idle it holds
    jt._FLOWN.clear()
    fdm, tp = jt.trim("pogo-jsbsim", 15000.0, 0.388)
    assert tp.throttle == pytest.approx(0.0, abs=1e-6)
    assert -10.0 < tp.gamma < -1.0
    assert _flies_steadily(fdm) < jg.HOLD_ACCEL
    # the pilot's probes trim there again: the flight found is set up again, not searched for

    def searched(*a, **k):
        raise AssertionError("searched again")
    monkeypatch.setattr(jt, "flown", searched)
    monkeypatch.setattr(jt, "_attempt", searched)
    fdm, again = jt.trim("pogo-jsbsim", 15000.0, 0.388)
    assert (again.gamma, again.elevator_cmd) == (tp.gamma, tp.elevator_cmd)
    assert again.alpha == pytest.approx(tp.alpha, abs=1e-9)
    assert _flies_steadily(fdm) < jg.HOLD_ACCEL


def test_no_steady_flight_is_one_line_with_the_measured_cause():
    # the X-24B's glide with its rocket off (it cannot throttle below 40 %, 102 % of its weight):
    # the balance its elevator gives is a jump of its flight-control system, not a steady flight
    fdm = jt._setup("x24b", 25000.0, 0.503, 0.0, jt.DT)
    with quiet():
        alpha, gamma, why = jg._at_throttle(fdm, 25000.0, 0.503, jt.DT, 0.0)
    assert alpha is None and "\n" not in why
    assert why.startswith("the balance found with its engines run in flight is not steady "
                          "(udot ") and "qdot" in why and "elevator command" in why


def test_an_elevator_that_cannot_balance_is_named():
    # the F-22's fly-by-wire law at a static state: its elevator at its -30 deg limit whatever
    # the command (qdot +6.6 to +5.8 rad/s^2 over the command's range)
    fdm = jt._setup("f22", 25000.0, 0.548, 0.0, jt.DT)
    with quiet():
        why = jg._why_none(fdm, 25000.0, 0.548)
    assert why.startswith("the elevator's command range moves qdot only from +6.")
    assert "cannot balance the pitching moment" in why


def test_level_flight_with_the_engines_run_in_flight_before_a_descent():
    # the Cessna 310 at 6,000 ft, Mach 0.216: JSBSim's level trim fails on udot (its engines at
    # a standstill) and JSBSim's descent trims at 12.6 deg; with the engines run in flight it
    # flies level at part throttle, which the fleet takes first (a cruise rather than a dive)
    fdm, tp = jt.trim("c310", 6000.0, 0.216)
    assert tp.gamma == 0.0 and 0.3 < tp.throttle < 0.95
    assert abs(fdm["velocities/h-dot-fps"]) < 1.0
    assert _flies_steadily(fdm) < jg.HOLD_ACCEL


def test_a_model_with_flightgear_properties_keeps_its_time_step():
    # the Dr.I reads FlightGear properties (made at 0, J-4): the run_ic that found them missing
    # left JSBSim's integration suspended, and the Dr.I, Fokker 50 and Fokker 100 flew frozen
    fdm = open_model("dr1")
    assert fdm["simulation/dt"] == pytest.approx(jt.DT)
    t0 = fdm["simulation/sim-time-sec"]
    with quiet():
        fdm.run_ic()
        fdm.run()
    assert fdm["simulation/sim-time-sec"] == pytest.approx(t0 + jt.DT)


def test_every_axis_jsbsim_could_not_trim_is_named():
    # the F-22's full trim failed on all six axes; the refusal named only the lateral three
    # (vdot, pdot, rdot), as if its longitudinal trim had held
    log = "".join(f"  {c:<20}: 0.5    {a} : {v} Tolerance: 1e-03  Failed\n" for c, a, v in (
        ("Angle of Attack", "wdot", "2.42e+01"), ("Throttle", "udot", "2.29e+00"),
        ("Pitch Trim", "qdot", "6.07e+00"), ("Roll Angle", "vdot", "-5.16e-01"),
        ("Ailerons", "pdot", "-8.07e+00"), ("Rudder", "rdot", "3.83e-01")))
    assert jt._trim_why(log) == ("; residuals wdot 2.42e+01, udot 2.29e+00, qdot 6.07e+00, "
                                 "vdot -5.16e-01, pdot -8.07e+00, rdot 3.83e-01")

import math

import pytest

from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.settings import ControllerSettings, GraspSettings
from quadshake_cli.handshake.state_machine import HandshakeStateMachine
from quadshake_cli.handshake.trajectory import height_on_axis

P_NOM = (0.17, -0.1, -0.2)
NOMINAL = (-0.7, -0.4, -0.2)


def run(machine, tau_at, steps, pitch=-0.4):
    states, targets = [], []
    for i in range(steps):
        targets.append(machine.target())
        states.append(machine.advance(tau_at(i), pitch))
    return states, targets


def test_waiting_shaking_returning_done_with_the_commanded_sinusoid():
    hs = Handshake(4.0, 1.5, 120.0, duration_s=3.0)
    m = HandshakeStateMachine(hs, P_NOM, ControllerSettings(), GraspSettings(), return_s=1.0)
    grasp_step = 2500

    def tau(i):
        return NOMINAL if i < grasp_step else tuple(2 * t for t in NOMINAL)

    states, targets = run(m, tau, 2500 + 20 + 3000 + 1000 + 5)
    assert m.grasp_s == pytest.approx((grasp_step + 20) / 1000)
    first_shake = states.index("shaking")
    assert first_shake == grasp_step + 19
    assert states.count("shaking") == 3000
    assert states.count("returning") == 1000
    assert states[-1] == "done"
    # While waiting: nominal paw, waiting stiffness.
    assert targets[100].p_d == P_NOM and targets[100].stiffness == 200.0
    # While shaking: z = a·sin(2πft) along the shake axis, at the handshake's stiffness.
    shake = [t for t in targets if t.state == "shaking"]
    z = [height_on_axis(t.p_d, P_NOM, -0.4) for t in shake]
    assert max(z) == pytest.approx(0.04, abs=1e-4)
    assert min(z) == pytest.approx(-0.04, abs=1e-4)
    t_q = 1 / (4 * 1.5)  # a quarter period: the first peak
    assert z[round(t_q * 1000)] == pytest.approx(0.04, abs=1e-6)
    assert all(t.stiffness == 120.0 for t in shake)
    # The lateral coordinate never moves.
    assert all(t.p_d[1] == P_NOM[1] for t in targets)
    # Returning glides back to nominal and ends at the waiting stiffness.
    ret = [t for t in targets if t.state == "returning"]
    assert ret[-1].p_d == pytest.approx(P_NOM, abs=1e-5)
    assert ret[-1].stiffness == pytest.approx(200.0, abs=0.2)
    # No jump: consecutive targets differ by less than the peak speed 2πfa·dt.
    steps = [math.dist(a.p_d, b.p_d) for a, b in zip(targets, targets[1:], strict=False)]
    assert max(steps) < 2 * math.pi * 1.5 * 0.04 * 0.001 * 1.05


def test_no_shake_without_a_grasp():
    m = HandshakeStateMachine(
        Handshake(4.0, 1.5, 120.0), P_NOM, ControllerSettings(), GraspSettings()
    )
    states, _ = run(m, lambda i: NOMINAL, 10_000)
    assert set(states) == {"waiting"}
    assert m.grasp_s is None
    assert m.waited_s == pytest.approx(10.0)


def test_passive_handshake_holds_the_paw_still_at_its_stiffness():
    m = HandshakeStateMachine(
        Handshake(0.0, 0.0, 30.0), P_NOM, ControllerSettings(), GraspSettings()
    )
    _, targets = run(m, lambda i: NOMINAL if i < 2100 else (2, 2, 2), 4000)
    shake = [t for t in targets if t.state == "shaking"]
    assert shake and all(t.p_d == P_NOM and t.stiffness == 30.0 for t in shake)

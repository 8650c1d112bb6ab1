"""The virtual hand: a simulated person who reaches for the paw, grasps it, shakes and lets go.

Model (world frame, SI units), integrated at the control rate beside the physics:

* The hand + forearm is a point mass m held by the arm, a spring–damper (k_arm, c_arm) towards the
  person's intended hand position x_ref(t). The person carries their own arm's weight, except a share
  ``load_share`` of it that rests on the paw.
* Grasping closes a stiff grip, a spring–damper (k_grip, c_grip) between the hand and the foot; its
  reaction is applied to the foot as an external force. Right after closing, the person takes hold:
  x_ref glides ``grasp_pull_cm`` down (the little tug that loads the paw, and that trips the grasp rule).
* The person's own motion: x_ref = anchor + A(t)·sin φ·ẑ, with an adaptive-frequency phase
  oscillator (after Righetti, Buchli & Ijspeert 2006) driven by the partner's motion as the person
  perceives it (F): φ̇ = ω + K·F·cos φ',  ω̇ = K·F·cos φ' + (ω_pref − ω)/τ_ω,  K = entrainment·K_MAX,
  where φ' is the oscillator's phase at the perceived moment plus the uncompensated part of the
  delay, (1 − anticipation)·ω·delay. Once F locks the phase, ω settles at (τ_ω·ω_robot + ω_pref) /
  (τ_ω + 1 s): part of the way to the robot's frequency.
* Perception: the paw's height relative to where it was grasped, ``delay_s`` late, around its running
  mean, minus an efference copy — the person's prediction of how their own motion moves the paw
  (a gain and a phase lag on their own sin φ, first guessed from how far the paw followed the tug,
  then learned by normalised LMS over EFFERENCE_LEARNING_S). Without it the paw's echo of the
  person's own motion dominates F and drags ω down (0.3–0.5 Hz in a 3 s shake at entrainment 0.5–0.8,
  with a passive robot); with it a passive robot leaves ω within ~0.1 Hz of the preference. The
  coupling is attended to from the end of the tug on, with the same ramp as the own motion.
  A passive person (amplitude 0) moves nothing of their own but still follows the robot through
  the arm's compliance.
* When the robot stops shaking, the person notices ``delay_s`` later, stops, and lets go
  ``release_after_s`` after that; the hand then leaves the paw.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

#: Largest phase-coupling gain (rad/s) at entrainment = 1: locks to ±1 Hz of the preferred frequency.
K_MAX_RADPS = 4.0 * math.pi
#: Time constant (s) pulling the oscillator's frequency back to the person's preference.
FREQUENCY_MEMORY_S = 2.0
#: Time constant (s) of the running mean / amplitude estimate of the perceived paw motion.
PERCEPTION_S = 0.4
#: Time constant (s) over which the person learns how their own motion moves the paw (efference copy).
EFFERENCE_LEARNING_S = 1.0
#: Paw displacement (m) that gives a unit drive to the oscillator, and the largest drive.
DRIVE_SCALE_M = 0.01
DRIVE_MAX = 2.0
#: Seconds over which the person's own amplitude ramps up, and down when stopping.
RAMP_S = 0.3
GRIP_CLOSE_S = 0.03  # s, grip stiffness ramps in
PULL_S = 0.15  # s, the tug after grasping
GRAVITY_MPS2 = 9.81

IDLE, REACHING, HOLDING, GONE = "idle", "reaching", "holding", "gone"


@dataclass(frozen=True)
class HandParams:
    """One person's hand, arm and habits.

    preferred_frequency_hz: Hz; amplitude_cm: cm, 0 = passive; mass_kg: hand + forearm, kg;
    stiffness_npm: arm stiffness, N/m; damping_nspm: arm damping, N·s/m; delay_s: sensorimotor delay,
    s; entrainment: 0…1 share of K_MAX coupling; anticipation: 0…1 share of the delay compensated;
    reach_after_s: s from the robot's ready cue to the start of the reach; reach_s: s the reach
    takes; grasp_pull_cm: cm, downward tug when taking hold; load_share: 0…1 share of the hand's
    weight left on the paw; grip_stiffness_npm / grip_damping_nspm: the grip, N/m, N·s/m;
    release_after_s: s from noticing the stop to letting go.
    """

    preferred_frequency_hz: float = 1.6
    amplitude_cm: float = 4.0
    mass_kg: float = 1.5
    stiffness_npm: float = 300.0
    damping_nspm: float = 22.5
    delay_s: float = 0.12
    entrainment: float = 0.2
    anticipation: float = 0.7
    reach_after_s: float = 0.3
    reach_s: float = 0.5
    grasp_pull_cm: float = 2.0
    load_share: float = 0.2
    grip_stiffness_npm: float = 3000.0
    grip_damping_nspm: float = 30.0
    release_after_s: float = 0.2

    @property
    def is_passive(self) -> bool:
        return self.amplitude_cm == 0.0

    def as_dict(self) -> dict[str, float]:
        return asdict(self)

    def with_preference(self, amplitude_cm: float, frequency_hz: float) -> HandParams:
        """The same person preferring another amplitude (cm) and frequency (Hz)."""
        from dataclasses import replace

        return replace(self, amplitude_cm=amplitude_cm, preferred_frequency_hz=frequency_hz)

    @classmethod
    def sample(cls, rng: np.random.Generator, passive_share: float = 0.15) -> HandParams:
        """A plausible person: frequency 1.2–3 Hz, amplitude 2–8 cm (0 with passive_share),
        mass 1–2 kg, arm stiffness 100–600 N/m, damping 0.05–0.1 s × stiffness, delay 0.1–0.15 s,
        entrainment 0.2–0.8."""
        stiffness = float(rng.uniform(100.0, 600.0))
        passive = bool(rng.random() < passive_share)
        amplitude = 0.0 if passive else float(rng.uniform(2.0, 8.0))
        return cls(
            preferred_frequency_hz=float(rng.uniform(1.2, 3.0)),
            amplitude_cm=amplitude,
            mass_kg=float(rng.uniform(1.0, 2.0)),
            stiffness_npm=stiffness,
            damping_nspm=float(rng.uniform(0.05, 0.1)) * stiffness,
            delay_s=float(rng.uniform(0.1, 0.15)),
            entrainment=float(rng.uniform(0.2, 0.8)),
            anticipation=float(rng.uniform(0.4, 1.0)),
            reach_after_s=float(rng.uniform(0.2, 1.0)),
            reach_s=float(rng.uniform(0.4, 0.8)),
            grasp_pull_cm=float(rng.uniform(1.0, 3.0)),
            load_share=float(rng.uniform(0.1, 0.3)),
        )

    @classmethod
    def of_virtual_subject(cls, seed: int) -> HandParams:
        """The hand of the virtual subject with this seed: the one definition every command uses."""
        from quadshake_cli.seeds import Purpose, generator

        return cls.sample(generator(seed, Purpose.VIRTUAL_HAND))


def _minimum_jerk(u: float) -> float:
    u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
    return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)


class VirtualHand:
    """The hand's state through one handshake; call :meth:`step` once per control step.

    rest: where the hand waits before reaching (m, world); dt_s: step (s); rng: the trial-to-trial
    variation (±5 % frequency and amplitude, the reach start).
    """

    def __init__(
        self,
        params: HandParams,
        rest: tuple[float, float, float],
        dt_s: float,
        rng: np.random.Generator,
    ) -> None:
        self.params = params
        self.dt_s = dt_s
        self.state = IDLE
        self.x = list(rest)
        self.v = [0.0, 0.0, 0.0]
        self._rest = tuple(rest)
        self.freq_hz = params.preferred_frequency_hz * float(rng.uniform(0.95, 1.05))
        self.amp_m = params.amplitude_cm / 100.0 * float(rng.uniform(0.95, 1.05))
        self.reach_start_s = math.inf
        self._reach_after = params.reach_after_s * float(rng.uniform(0.8, 1.2))
        self.grasp_s: float | None = None
        self.release_s: float | None = None
        self._stop_seen_s = math.inf
        self.anchor = (0.0, 0.0, 0.0)
        self.ref = list(rest)
        self.own_z_m = math.nan  # the person's own vertical motion, m, relative to the anchor
        # oscillator
        self.phase = 0.0
        self.omega = 2.0 * math.pi * self.freq_hz
        self._omega_pref = self.omega
        self._gain = params.entrainment * K_MAX_RADPS
        self._lag_rad_per_omega = (1.0 - params.anticipation) * params.delay_s
        n = max(1, round(params.delay_s / dt_s))
        self._delay_line = [(0.0, 0.0, 0.0)] * n
        self._delay_i = 0
        self._perceive_a = dt_s / PERCEPTION_S
        self._mean = 0.0
        # efference copy: paw motion per unit of own motion, in phase and in quadrature
        self._w_sin = 0.0
        self._w_cos = 0.0
        # normalised LMS step: the weights settle in EFFERENCE_LEARNING_S (own motion's power a²/2)
        power = 0.5 * self.amp_m * self.amp_m
        self._lms_rate = dt_s / EFFERENCE_LEARNING_S / power if power > 0.0 else 0.0
        self._pull_m = params.grasp_pull_cm / 100.0
        self._dt_per_kg = dt_s / params.mass_kg
        #: what the person perceives of the partner's motion (m), after the efference copy
        self.felt_m = 0.0
        #: the oscillator's frequency (Hz) when the person noticed the robot stop
        self.frequency_at_stop_hz: float | None = None
        self._omega_sum = 0.0
        self._omega_n = 0
        self._power = 0.0
        self._envelope = 0.0
        self._grip_force_z = 0.0
        self._weight_n = params.load_share * params.mass_kg * GRAVITY_MPS2

    # -- events from the robot -----------------------------------------------------------------
    def cue(self, t_s: float) -> None:
        """The robot is ready (paw up, detector armed): the person reaches a little later."""
        if self.state == IDLE:
            self.reach_start_s = t_s + self._reach_after

    def robot_stopped(self, t_s: float) -> None:
        """The robot has stopped shaking at t_s; the person notices delay_s later."""
        self._stop_seen_s = min(self._stop_seen_s, t_s + self.params.delay_s)

    @property
    def preferred_frequency_hz(self) -> float:
        """This trial's preferred frequency (Hz): the person's, with its ±5 % variation."""
        return self._omega_pref / (2.0 * math.pi)

    @property
    def shaking_frequency_hz(self) -> float:
        """Mean frequency (Hz) of the person's oscillator while their own motion was fully on
        (NaN if it never was): their preference, pulled towards the partner's by entrainment."""
        return self._omega_sum / self._omega_n / (2.0 * math.pi) if self._omega_n else math.nan

    @property
    def attached(self) -> bool:
        return self.state == HOLDING

    # -- one control step ------------------------------------------------------------------------
    def step(self, t_s: float, foot: tuple, foot_v: tuple) -> tuple[float, float, float] | None:
        """Advance to t_s + dt; foot position (m) / velocity (m/s) in the world.

        Returns the force (N, world) the hand puts on the foot this step, or None when not holding.
        """
        state = self.state
        if state == HOLDING:
            return self._hold(t_s, foot, foot_v)
        p = self.params
        if state == IDLE:
            if t_s >= self.reach_start_s:
                self.state = REACHING
                self.reach_start_s = t_s
            return None
        if state == REACHING:
            u = _minimum_jerk((t_s - self.reach_start_s) / p.reach_s)
            for i in range(3):
                self.x[i] = self._rest[i] + (foot[i] - self._rest[i]) * u
                self.ref[i] = self.x[i]
            if u >= 1.0:
                self.state = HOLDING
                self.grasp_s = t_s
                self.x = list(foot)
                self.v = list(foot_v)
                self.anchor = tuple(foot)
                self.ref = list(foot)
                self.own_z_m = 0.0
                self._mean = 0.0  # the perceived paw height is relative to the anchor
            return None
        return None  # GONE

    def _hold(self, t_s: float, foot: tuple, foot_v: tuple) -> tuple[float, float, float] | None:
        p = self.params
        dt = self.dt_s
        held = t_s - self.grasp_s  # type: ignore[operator]
        anchor_z = self.anchor[2]
        amp = self.amp_m
        # perception, delay_s late: the paw's height relative to where the grasp was, around its
        # running mean, with the phase and envelope the person's own motion had at that moment
        line, i = self._delay_line, self._delay_i
        seen, seen_phase, seen_env = line[i]
        line[i] = (foot[2] - anchor_z, self.phase, self._envelope)
        i += 1
        self._delay_i = 0 if i == len(line) else i
        if held < p.delay_s:
            seen = 0.0
        self._mean += self._perceive_a * (seen - self._mean)
        felt = seen - self._mean
        if amp > 0.0 and seen_env > 0.0:
            # efference copy: the person predicts how their own motion moves the paw (a gain and
            # a phase, learned by normalised LMS) and perceives only what is left, the partner's
            # own motion; otherwise their own echo would drag their frequency
            es = amp * seen_env * math.sin(seen_phase)
            ec = amp * seen_env * math.cos(seen_phase)
            felt -= self._w_sin * es + self._w_cos * ec
            mu = self._lms_rate * felt
            self._w_sin += mu * es
            self._w_cos += mu * ec
        self.felt_m = felt

        # the person's rhythm runs from the grasp; their own motion, and their attention to the
        # partner's, ramp in after the tug and out when they see the robot stop
        stopping = t_s >= self._stop_seen_s
        target_env = 0.0 if (stopping or held < PULL_S + p.delay_s) else 1.0
        env = self._envelope
        if env == 0.0 and target_env == 1.0 and not stopping and self._w_sin == 0.0 and amp > 0.0:
            # the tug was their own move too: how far the paw followed it is their first guess
            # of how far it follows their own motion
            g = -seen / self._pull_m if self._pull_m != 0.0 else 0.0
            self._w_sin = 0.0 if g < 0.0 else (1.0 if g > 1.0 else g)
        drive = felt * (env / DRIVE_SCALE_M)
        drive = -DRIVE_MAX if drive < -DRIVE_MAX else (DRIVE_MAX if drive > DRIVE_MAX else drive)
        if env != target_env:
            step_env = dt / RAMP_S
            self._envelope = env = (
                min(target_env, env + step_env)
                if env < target_env
                else max(target_env, env - step_env)
            )
        # phase of the perceived moment, advanced by the part of the delay the person does not
        # compensate (anticipation 1: compares with the phase it had then → locks without lag)
        omega = self.omega
        if env == 1.0:
            self._omega_sum += omega
            self._omega_n += 1
        coupling = self._gain * drive * math.cos(seen_phase + self._lag_rad_per_omega * omega)
        self.phase += (omega + coupling) * dt
        self.omega = omega + (coupling + (self._omega_pref - omega) / FREQUENCY_MEMORY_S) * dt
        own = amp * env * math.sin(self.phase)
        pull = self._pull_m if held >= PULL_S else self._pull_m * _minimum_jerk(held / PULL_S)
        ref = self.ref
        prev_ref_z = ref[2]
        ref[2] = anchor_z - pull + own
        ref_vz = (ref[2] - prev_ref_z) / dt
        self.own_z_m = own

        # release
        grip = 1.0 if held >= GRIP_CLOSE_S else held / GRIP_CLOSE_S
        if stopping:
            if self.frequency_at_stop_hz is None:
                self.frequency_at_stop_hz = self.omega / (2.0 * math.pi)
            since = t_s - self._stop_seen_s - p.release_after_s
            if since > 0.0:
                grip *= max(0.0, 1.0 - since / GRIP_CLOSE_S)
                if grip <= 0.0:
                    self.state = GONE
                    self.release_s = t_s
                    self.own_z_m = math.nan
                    return None

        # dynamics: semi-implicit Euler of the hand mass
        kg, cg = p.grip_stiffness_npm * grip, p.grip_damping_nspm * grip
        ka, ca = p.stiffness_npm, p.damping_nspm
        x, v = self.x, self.v
        x0, x1, x2 = x
        v0, v1, v2 = v
        gx = kg * (foot[0] - x0) + cg * (foot_v[0] - v0)
        gy = kg * (foot[1] - x1) + cg * (foot_v[1] - v1)
        gz = kg * (foot[2] - x2) + cg * (foot_v[2] - v2)
        k = self._dt_per_kg
        v0 += (gx + ka * (ref[0] - x0) - ca * v0) * k
        v1 += (gy + ka * (ref[1] - x1) - ca * v1) * k
        v2 += (gz + ka * (ref[2] - x2) + ca * (ref_vz - v2) - self._weight_n) * k
        v[0], v[1], v[2] = v0, v1, v2
        x[0], x[1], x[2] = x0 + v0 * dt, x1 + v1 * dt, x2 + v2 * dt
        self._grip_force_z = gz
        return (-gx, -gy, -gz)
